import numpy as np
import pytest

from studio.camera import CameraStream, StereoRenderer
from studio.robot import RobotSpec
from studio.sim import MujocoBackend, list_scenes


@pytest.mark.parametrize("scene", [*list_scenes(), None])
def test_every_robot_and_scene_loads_resets_and_steps(spec: RobotSpec, scene):
    b = MujocoBackend(spec, scene)
    b.command(spec.home)
    for _ in range(2000):
        b.advance(b.timestep)
    assert np.all(np.isfinite(b.data.qpos)) and np.all(np.isfinite(b.data.qvel))
    np.testing.assert_allclose(b.read().q, spec.home, atol=0.02)
    b.reset()
    np.testing.assert_allclose(b.read().q, spec.home, atol=1e-12)


def test_actuators_follow_commands_and_couplings_hold(spec: RobotSpec, rng):
    b = MujocoBackend(spec, None)
    target = spec.home.copy()
    hand = spec.indices("left_hand")
    target[hand] = spec.lower[hand] + 0.6 * (spec.upper[hand] - spec.lower[hand])
    b.command(target)
    for _ in range(120):
        b.advance(1 / 60)
    np.testing.assert_allclose(b.read().q[hand], target[hand], atol=0.03)
    full = spec.joint_positions(b.read().q)
    for c in spec.hand("left").coupling:
        got = b.data.joint(c.joint).qpos[0]
        assert got == pytest.approx(full[c.joint], abs=0.03)


def test_two_eyes_render_different_non_black_images(spec: RobotSpec):
    b = MujocoBackend(spec)
    r = StereoRenderer(b.model, 160, 120)
    left, right = r.render(b.qpos())
    r.close()
    assert left.shape == (120, 160, 3)
    assert left.mean() > 40 and right.mean() > 40
    assert np.abs(left.astype(int) - right.astype(int)).mean() > 2


def test_camera_stream_hands_out_newest_frames(spec: RobotSpec):
    b = MujocoBackend(spec)
    cam = CameraStream(
        b.model, lambda: (b.qpos(), float(b.data.time), 7), width=80, height=60, rate=50
    ).start()
    try:
        f1 = cam.wait(-1, timeout=20)
        assert f1 is not None and cam.error is None
        f2 = cam.wait(f1.seq, timeout=5)
        assert f2 is not None and f2.seq > f1.seq and f2.marker == 7
        assert f2.jpeg is not None and f2.jpeg[:2] == b"\xff\xd8"
    finally:
        cam.stop()
