"""Where a robot's hands can put a towel pinch: the arm IK's position error (cm, left / right)
for the folding grasp's pinch point (its ``offset``, fingers tilted ``pitch`` down, palm down,
fingers along +x, turned ``yaw`` deg inward as the grasp's own ``yaw`` turns them) placed at x
(m, in front of the robot), y = +-Y (the left hand at +Y, the right at -Y: the towel's corners;
a negative Y crosses the hands over, to ask whether one hand can fold the towel across) and a
height above the towel on the table (m), each solved from the rest posture as the control loop
solves it, tick after tick (200 ticks: 3.3 s at 60 Hz, restarts from the rest posture included).
0.0 is reached; more is how far short the hand stops::

    PYTHONPATH=. python benchmarks/pinch_reach.py --robot h1_inspire --pitch 0 15 30 45 \\
        --above 0 0.05 0.10
    PYTHONPATH=. python benchmarks/pinch_reach.py --pitch 30 --above 0 0.1 --y 0.17 0 -0.17 --yaw 0 45
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools

import numpy as np

from studio.evaluate import prepare_episode, scripted_operator
from studio.frames import pose
from studio.scripted import ClothGrasp, FoldingOperator


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robot", default="h1_inspire")
    ap.add_argument("--pitch", type=float, nargs="+", default=[0.0, 15.0, 30.0, 45.0], help="deg")
    ap.add_argument("--above", type=float, nargs="+", default=[0.0, 0.05, 0.10], help="m over the towel")
    ap.add_argument("--yaw", type=float, nargs="+", default=[0.0], help="deg: the fingers turned inward")
    ap.add_argument("--x", type=float, nargs=3, default=[0.24, 0.56, 0.03], help="from, to, step (m)")
    ap.add_argument(
        "--y", type=float, nargs="+", default=[0.17], help="the left pinch's y (m); the right's is -y"
    )
    a = ap.parse_args()
    loops, run, _ = prepare_episode("folding", a.robot, 0)
    op = scripted_operator(run, loops[0])
    g = op.grasp
    assert isinstance(op, FoldingOperator) and isinstance(g, ClothGrasp)
    ik = loops[0].ik
    assert run.cloth is not None
    z = float(run.cloth.vertices(run.backend.data)[:, 2].mean())  # a vertex's centre, on the table
    xs = np.arange(*a.x)

    u, v = np.eye(3)[0], np.eye(3)[1]

    def target(k: int, p: np.ndarray, pitch: float, yaw: float) -> np.ndarray:
        """The end effector's pose that puts hand k's pinch at p, as the plan computes it (no
        inset), its fingers turned ``yaw`` inward (either fold)."""
        op.grasp = dataclasses.replace(g, pitch=pitch, inset=(0.0, 0.0), inset_again=0.0, yaw=(yaw, yaw))
        pos, R = op._pose(k, p + np.array([0.0, 0.0, g.press]), 1.0, u, v)
        return pose(R, pos)

    print(
        f"{a.robot}: IK position error (cm, left/right), pinch at y (left) and -y (right), z {z - g.press:.3f} m + above"
    )
    print("yaw  pitch  above      y  " + " ".join(f"x {x:.2f}".rjust(9) for x in xs))
    for yaw, pitch, dz, y in itertools.product(a.yaw, a.pitch, a.above, a.y):
        cells = []
        for x in xs:
            ik.reset()
            T = np.stack(
                [target(k, np.array([x, (1 - 2 * k) * y, z - g.press + dz]), pitch, yaw) for k in range(2)]
            )
            for _ in range(200):
                r = ik.solve(T)
            cells.append(f"{r.position_error[0] * 100:4.1f}/{r.position_error[1] * 100:4.1f}")
        print(f"{yaw:3.0f}  {pitch:5.0f}  {dz:5.2f}  {y:+5.2f}  " + " ".join(c.rjust(9) for c in cells))


if __name__ == "__main__":
    main()
