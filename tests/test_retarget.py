import numpy as np
import pytest

from studio.hands import pinch_distance, synthetic_hand
from studio.retarget import HandRetargeter
from studio.robot import SIDES, RobotSpec, load_robot


@pytest.mark.parametrize("side", SIDES)
def test_round_trip_recovers_robot_vectors(spec: RobotSpec, side, rng):
    """random actuated q -> robot vectors / alpha -> retarget -> vectors match within 2 mm."""
    r = HandRetargeter(spec, side, lowpass=1.0)  # the optimiser itself, without the output filter
    errors = []
    for _ in range(40):
        q_true = rng.uniform(r.lower, r.upper)
        human = r.robot_vectors(q_true) / r.alpha
        for _ in range(3):  # a streamed pose held for a few frames, as the loop sees it
            res = r.solve(human)
        errors.append(np.linalg.norm(r.robot_vectors(res.q) - r.alpha * human, axis=1))
    assert np.median(np.concatenate(errors)) < 2e-3


def test_gradient_matches_finite_differences(spec: RobotSpec, rng):
    r = HandRetargeter(spec, "left")
    r._target = r.alpha * r.human_vectors(synthetic_hand("left", 0.4, 0.2)[:, :3, 3])
    q = rng.uniform(r.lower, r.upper)
    g = np.zeros_like(q)
    f0 = r._objective(q, g)
    eps = 1e-7
    g_fd = np.array([(r._objective(q + eps * e, np.zeros(0)) - f0) / eps for e in np.eye(len(q))])
    np.testing.assert_allclose(g, g_fd, rtol=1e-3, atol=1e-6)


@pytest.mark.parametrize("side", SIDES)
def test_gripper_opens_monotonically_with_the_pinch_distance(side):
    r = HandRetargeter(load_robot("gr1_gripper"), side, lowpass=1.0)
    openings, distances = [], []
    for pinch in np.linspace(1.0, 0.0, 12):
        kp = synthetic_hand(side, curl=0.0, pinch=pinch)[:, :3, 3]
        distances.append(pinch_distance(kp))
        for _ in range(5):
            res = r(kp)
        openings.append(res.q[0])
    assert np.all(np.diff(distances) > 0)
    assert np.all(np.diff(openings) >= -1e-6)
    assert openings[0] < 0.005 and openings[-1] > 0.03


@pytest.mark.parametrize("side", SIDES)
def test_dexterous_hand_closes_for_a_fist_and_opens_for_a_flat_hand(side):
    r = HandRetargeter(load_robot("h1_inspire"), side)
    fingers = [
        i for i, j in enumerate(r.hand.joints) if any(f in j for f in ("index", "middle", "ring", "pinky"))
    ]
    assert len(fingers) == 4
    for _ in range(10):
        open_q = r(synthetic_hand(side, curl=0.0)[:, :3, 3]).q
    for _ in range(10):
        fist_q = r(synthetic_hand(side, curl=1.0)[:, :3, 3]).q
    assert np.all(fist_q[fingers] > open_q[fingers] + 0.5)


def test_bad_vectors_raise_and_change_nothing(spec: RobotSpec):
    r = HandRetargeter(spec, "right")
    q0 = r.q
    n = len(r.hand.vectors)
    with pytest.raises(ValueError, match="finite"):
        r.solve(np.full((n, 3), np.nan))
    with pytest.raises(ValueError, match="shape"):
        r.solve(np.zeros((n + 1, 3)))
    np.testing.assert_array_equal(r.q, q0)


def test_far_out_of_reach_keypoints_stay_within_limits(spec: RobotSpec):
    r = HandRetargeter(spec, "left")
    kp = synthetic_hand("left")[:, :3, 3] * 25.0  # a hand 5 m long
    res = r(kp)
    assert np.all(np.isfinite(res.q))
    assert np.all(res.q >= r.lower - 1e-9) and np.all(res.q <= r.upper + 1e-9)
