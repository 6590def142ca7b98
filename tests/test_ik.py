import itertools

import numpy as np
import pytest

from studio.ik import BimanualIK, IKConfig, SE3Filter
from studio.robot import RobotSpec


def _reachable(ik: BimanualIK, rng, spread: float = 0.7, margin: float = 0.1):
    # a pose whose solution keeps `margin` rad from every limit (the real H1's wrist pitch spans
    # only 0.82 rad: a target whose one solution lies on a limit is another test's matter)
    q = np.clip(ik.rest + rng.uniform(-spread, spread, ik.rest.shape), ik.lower + margin, ik.upper - margin)
    return q, ik.forward(q)


def test_converges_on_reachable_random_targets(spec: RobotSpec, rng):
    ik = BimanualIK(spec)
    for _ in range(25):
        _, T = _reachable(ik, rng)
        ik.reset()
        res = ik.solve(T, iterations=200)
        assert res.converged, (res.position_error, res.rotation_error)
        assert np.all(res.position_error < 1e-3) and np.all(res.rotation_error < 0.01)


def test_error_falls_step_by_step(spec: RobotSpec, rng):
    ik = BimanualIK(spec)
    import pinocchio as pin

    for _ in range(5):
        _, T = _reachable(ik, rng, 0.4)
        ik.reset()
        targets = [pin.SE3(t) for t in T]
        norms = []
        for _ in range(12):
            err, _ = ik.step(targets)
            norms.append(np.linalg.norm(err[:, :3]) + 0.5 * np.linalg.norm(err[:, 3:]))
        assert all(b < a for a, b in itertools.pairwise(norms) if a > 1e-7), norms


def test_unreachable_targets_stay_finite_and_inside_limits(spec: RobotSpec):
    ik = BimanualIK(spec)
    T = ik.forward()
    T[:, :3, 3] += np.array([3.0, 0.0, 2.0])  # far beyond reach
    for _ in range(50):
        res = ik.solve(T, filtered=True)
    q = res.q.reshape(2, -1)
    assert np.all(np.isfinite(q))
    assert np.all(q >= ik.lower - 1e-12) and np.all(q <= ik.upper + 1e-12)


def test_nullspace_correction_keeps_error_bounded_near_a_singular_pose(spec: RobotSpec):
    """Drive the arms to their most extended elbow (toward the elbow singularity) and back."""
    import pinocchio as pin

    ik = BimanualIK(spec)
    elbow = [list(a.joints).index(next(j for j in a.joints if "elbow" in j)) for a in spec.arms]
    q_straight = ik.rest.copy()
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(spec.xml_path))
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    shoulders = [d.xanchor[m.joint(a.joints[0]).id] for a in spec.arms]  # fixed: the first joint
    for k in range(2):
        # the elbow angle inside its range that puts the wrist farthest from the shoulder
        lo, hi = ik.lower[k, elbow[k]], ik.upper[k, elbow[k]]
        best, far = lo, -1.0
        for e in np.linspace(lo + 0.02, hi - 0.02, 41):
            q = ik.rest.copy()
            q[k, elbow[k]] = e
            reach = np.linalg.norm(ik.forward(q)[k, :3, 3] - shoulders[k])
            if reach > far:
                best, far = e, reach
        q_straight[k, elbow[k]] = best
    T0, T1 = ik.forward(ik.rest), ik.forward(q_straight)
    worst = 0.0
    mins = []
    for s in np.concatenate([np.linspace(0, 1, 120), np.linspace(1, 0, 120)]):
        T = T0.copy()
        T[:, :3, 3] = (1 - s) * T0[:, :3, 3] + s * T1[:, :3, 3]
        for k in range(2):  # the orientation turns along with the position (geodesic)
            R_rel = pin.log3(T0[k, :3, :3].T @ T1[k, :3, :3])
            T[k, :3, :3] = T0[k, :3, :3] @ pin.exp3(s * R_rel)
        res = ik.solve(T, iterations=3)
        mins.append(res.manipulability.min())
        worst = max(worst, float(res.position_error.max()))
    assert worst < 0.05
    assert min(mins) < IKConfig().manipulability_threshold * 3  # it did pass near the singularity
    np.testing.assert_allclose(ik.forward()[:, :3, 3], T0[:, :3, 3], atol=2e-3)


def test_se3_filter_converges_to_a_still_target():
    f = SE3Filter(0.3)
    from studio.frames import pose, rot

    f(np.eye(4))
    T = pose(rot("z", 1.0), (0.3, 0.1, -0.2))
    for _ in range(60):
        out = f(T)
    np.testing.assert_allclose(out, T, atol=1e-6)


def test_bad_targets_raise(spec):
    ik = BimanualIK(spec)
    T = ik.forward()
    T[0, 0, 3] = np.nan
    with pytest.raises(ValueError, match="finite"):
        ik.solve(T)


def test_a_target_rotation_a_little_off_orthonormal_is_reached_not_a_nan(spec: RobotSpec, rng):
    """A rotation built from rounded components (0.7071 for 1/sqrt 2) is shrunk by about 2e-5:
    Pinocchio's log6 of a shrunken rotation near the identity is NaN, so an arm that reached
    such a target used to end the solve in ``LinAlgError`` (seen on the towel pinch). Targets a
    little off (less than the operator input's 1e-3) are solved as their nearest rotation;
    ones that are not rotations at all are refused."""
    ik = BimanualIK(spec)
    for shrink in (1e-5, 4e-5, 5e-4):
        _, T = _reachable(ik, rng, 0.3)
        T[:, :3, :3] *= 1.0 - shrink
        ik.reset()
        for _ in range(3):
            res = ik.solve(T, iterations=200)
        assert np.all(np.isfinite(res.q)) and res.converged, (shrink, res.position_error)
    T[0, :3, :3] *= 0.9
    with pytest.raises(ValueError, match="rotation"):
        ik.solve(T)
    T[0, :3, :3] = np.diag([1.0, 1.0, -1.0])  # a reflection
    with pytest.raises(ValueError, match="rotation"):
        ik.solve(T)


def test_a_stuck_arm_restarts_from_its_rest_posture():
    """An elbow bent against its limit is a local minimum for DLS (seen after nine scripted cans):
    after ``restart_after`` solves the arm is solved again from rest and reaches its target."""
    from studio.robot import load_robot

    ik = BimanualIK(load_robot("h1_standin"))
    home = ik.forward(ik.rest)
    q = ik.rest.copy()
    q[0] = [0.87, 0.01, -1.24, -0.24, 1.3, -0.77, -0.17]  # where the left arm was stuck
    ik.reset(q.reshape(-1))
    errors = [ik.solve(home).position_error[0] for _ in range(ik.config.restart_after + 5)]
    assert errors[0] > 0.05, "the configuration is a local minimum to begin with"
    assert errors[-1] < 1e-3 and ik.restarts >= 1
