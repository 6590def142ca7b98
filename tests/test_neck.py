import numpy as np

from studio.frames import rot
from studio.neck import NeckMapper
from studio.robot import RobotSpec


def test_neck_follows_the_head_within_limits(spec: RobotSpec):
    neck = NeckMapper(spec)
    # which neck joint turns about which axis is the robot's data (neck_* on the stand-ins and
    # the H1's gimbal, head_* on the GR-1), not its names
    yaw, pitch = neck.sequence.index("z"), neck.sequence.index("y")
    q = neck(rot("z", 0.4))  # look left
    assert q[yaw] > 0.39 and abs(q[pitch]) < 1e-9
    q = neck(rot("y", 0.3))  # look down
    assert q[pitch] > 0.29 and abs(q[yaw]) < 1e-9
    q = neck(rot("z", 0.3) @ rot("y", 0.2))
    np.testing.assert_allclose(q[[yaw, pitch]], [0.3, 0.2], atol=1e-9)
    q = neck(rot("z", 3.0) @ rot("y", 1.5))  # beyond every limit
    assert np.all(q <= neck.upper) and np.all(q >= neck.lower)
    np.testing.assert_allclose(q[[yaw, pitch]], neck.upper[[yaw, pitch]])
    if "x" in neck.sequence:
        roll = neck.sequence.index("x")
        q = neck(rot("z", 0.2) @ rot("x", 0.25) @ rot("y", 0.1))
        np.testing.assert_allclose(q[[yaw, roll, pitch]], [0.2, 0.25, 0.1], atol=1e-9)
        np.testing.assert_allclose(neck.look(q), [0.2, 0.1, 0.25], atol=1e-9)
    q = neck(rot("z", 0.3) @ rot("y", 0.2))
    np.testing.assert_allclose(neck.look(q)[:2], [0.3, 0.2], atol=1e-9)
