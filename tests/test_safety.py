"""The safety model's target layer (studio/safety.py) against hostile and clumsy operator input:
each stream below is one the loop used to follow. Nothing an operator sends moves a target
faster than the limits, out of reach, or by a jump."""

from collections import Counter
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from studio.operator import OperatorInput, ScriptedOperator
from studio.robot import RobotSpec
from studio.safety import GuardConfig, TargetGuard, step_toward
from studio.sim import MujocoBackend
from studio.teleop import TeleopLoop

DT = 1 / 60
G = GuardConfig()


def make(spec: RobotSpec) -> tuple[TeleopLoop, ScriptedOperator]:
    loop = TeleopLoop(spec, MujocoBackend(spec, None))
    return loop, ScriptedOperator.for_loop(loop, sim_time=True)


def shifted(
    inp: OperatorInput, head=(0.0, 0.0, 0.0), wrists=((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
) -> OperatorInput:
    """``inp`` with the head and each hand moved (WebXR axes, m)."""
    h = inp.head.copy()
    h[:3, 3] += head
    hands = []
    for hand, d in zip(inp.hands, wrists, strict=True):
        assert hand is not None
        j = hand.joints.copy()
        j[:, :3, 3] += d
        hands.append(replace(hand, joints=j))
    return replace(inp, head=h, hands=(hands[0], hands[1]))


class Watch:
    """Ticks a loop and checks, every tick, that the targets move within the limits and stay in
    reach. A target may also be put where its arm is held (re-anchoring): the arm is there."""

    def __init__(self, loop: TeleopLoop) -> None:
        self.loop, self.last = loop, loop.targets
        self.begin()

    def __call__(self, inp: OperatorInput | None) -> None:
        loop = self.loop
        arms = [loop.spec.indices(f"{side}_arm") for side in ("left", "right")]
        held = loop.ik.forward(np.concatenate([loop.safety.last[i] for i in arms]))
        loop.tick(inp, now=inp.stamp if inp is not None else 0.0)
        T = loop.targets
        for k, g in enumerate(loop.guards):
            last = self.last[k, :3, 3]
            if np.linalg.norm(T[k, :3, 3] - held[k, :3, 3]) < 1e-12:
                last = held[k, :3, 3]  # re-anchored on the arm
            step = np.linalg.norm(T[k, :3, 3] - last)
            turn = np.linalg.norm(pin.log3(self.last[k, :3, :3].T @ T[k, :3, :3]))
            assert step <= G.max_speed * DT + 1e-9, f"arm {k} moved {step} m in one tick"
            assert turn <= G.max_turn * DT + 1e-9, f"arm {k} turned {turn} rad in one tick"
            assert np.linalg.norm(T[k, :3, 3] - g.shoulder) <= g.reach + 1e-9
        self.moved = np.maximum(self.moved, np.linalg.norm(T[:, :3, 3] - self.start, axis=1))
        self.last = T

    def begin(self) -> None:
        self.start = self.loop.targets[:, :3, 3]
        self.moved = np.zeros(2)


def warmed(spec: RobotSpec) -> tuple[TeleopLoop, ScriptedOperator, Watch]:
    loop, op = make(spec)
    w = Watch(loop)
    for i in range(60):
        w(op(i * DT))
    w.begin()
    return loop, op, w


def test_a_tracker_jumping_every_frame_never_moves_the_arms(spec: RobotSpec):
    loop, op, w = warmed(spec)
    rng = np.random.default_rng(0)
    for i in range(300):
        d = rng.normal(size=(2, 3))
        d *= rng.uniform(0.3, 1.2, size=(2, 1)) / np.linalg.norm(d, axis=1, keepdims=True)
        w(shifted(op((60 + i) * DT), wrists=tuple(map(tuple, d))))
    # no sample was followed: the targets stayed
    assert w.moved.max() < 0.01, w.moved
    assert loop.rejected["left_jump"] + loop.rejected["right_jump"] >= 590
    assert loop.rejected["left_jump_taken"] + loop.rejected["right_jump_taken"] == 0


def test_the_head_moving_a_metre_while_the_wrists_stay_does_not_move_the_targets(spec: RobotSpec):
    """The target is the wrist relative to the head: a head that jumps is a jump of both."""
    loop, op, w = warmed(spec)
    for i in range(240):
        w(shifted(op((60 + i) * DT), head=(1.0, 0.0, 0.0)))
    assert w.moved.max() < 0.15, w.moved  # the operator's circle (up to 13 cm), not the metre
    assert loop.rejected["left_jump"] == loop.rejected["right_jump"] == G.jump_accept - 1


def test_wrists_held_far_ahead_then_a_reconnect_leave_the_arms_where_they_were(spec: RobotSpec):
    loop, op, w = warmed(spec)
    far = ((0.0, 0.0, -3.0), (0.0, 0.0, -3.0))  # 3 m ahead (WebXR -z)
    for i in range(240):
        w(shifted(op((60 + i) * DT), wrists=far))
    assert w.moved.max() < 0.15, w.moved  # taken up from the arms, not followed out
    assert loop.rejected["left_jump_taken"] == loop.rejected["right_jump_taken"] == 1
    # a reconnect (a new source), then seconds of normal poses: the arms follow them from here
    for i in range(300):
        w(replace(op((300 + i) * DT), source="xr:2"))
    assert w.moved.max() < 0.15, w.moved


def test_a_handover_to_an_operator_standing_elsewhere_does_not_move_the_targets(spec: RobotSpec):
    loop, op, w = warmed(spec)
    other = ((0.2, 0.0, 0.0), (0.2, 0.0, 0.0))  # the new operator's wrists are 0.2 m to the side
    for i in range(120):
        w(replace(shifted(op((60 + i) * DT), wrists=other), source="xr:2", seq=i + 1))
    assert w.moved.max() < 0.15, w.moved
    assert loop.rejected["left_jump"] == 0  # not a jump: another operator, anchored on the arms


def test_samples_that_do_not_advance_are_held_and_counted(spec: RobotSpec):
    loop, op, w = warmed(spec)
    late = op(0.0)  # an old sample, replayed: its seq is behind
    fresh = op(61 * DT)
    w(fresh)
    before = loop.goals
    w(replace(late, stamp=fresh.stamp, seq=fresh.seq - 5))
    assert loop.rejected["seq"] == 1 and "seq" in loop.last_held
    assert np.array_equal(loop.goals, before)


def test_a_gizmo_goal_far_out_of_reach_is_pulled_back_and_reached_at_the_speed_limit(spec: RobotSpec):
    loop, _ = make(spec)
    w = Watch(loop)
    w.begin()
    T = loop.targets
    T[0, :3, 3] += (3.0, 0.0, 0.0)
    loop.set_targets(T)
    g = loop.guards[0]
    assert np.linalg.norm(loop.goals[0, :3, 3] - g.shoulder) == pytest.approx(g.reach)
    assert loop.rejected["left_reach"] == 0 and g.counts["reach"] == 1
    for _ in range(6):
        w(None)
    assert w.moved[0] == pytest.approx(6 * G.max_speed * DT, rel=1e-6)  # on its way, at the limit
    for _ in range(30):
        w(None)
    assert np.allclose(loop.targets[0], loop.goals[0])  # and there


@pytest.mark.parametrize("seed", range(6))
def test_no_target_moves_faster_than_the_limits_on_random_hostile_streams(spec: RobotSpec, seed: int):
    """A random mix of what the sockets let through: good motion, jumps of both hands or the
    head, far-off wrists, lost hands, pauses, seq replays, disengaging, handovers and gizmo
    goals anywhere. Every tick is checked by the watch."""
    loop, op = make(spec)
    w = Watch(loop)
    w.begin()
    rng = np.random.default_rng(seed)
    source = "xr:1"
    offset = np.zeros((2, 3))
    for i in range(900):
        inp = op(i * DT)
        r = rng.random()
        if r < 0.02:
            offset = rng.normal(size=(2, 3)) * rng.choice([0.1, 0.5, 3.0])  # the tracker drifts off
        elif r < 0.04:
            offset = np.zeros((2, 3))
        elif r < 0.05:
            source = f"xr:{rng.integers(1, 4)}"
        seq = i + 1
        inp = shifted(inp, wrists=tuple(map(tuple, offset)))
        inp = replace(inp, source=source, seq=seq)
        kind = rng.random()
        if kind < 0.05:
            inp = shifted(inp, head=tuple(rng.normal(size=3)))
        elif kind < 0.08:
            inp = replace(inp, hands=(None, inp.hands[1]))
        elif kind < 0.10:
            inp = replace(inp, seq=max(0, seq - int(rng.integers(1, 20))))
        elif kind < 0.12:
            inp = replace(inp, engaged=False)
        elif kind < 0.14:
            T = loop.targets
            T[rng.integers(0, 2), :3, 3] += rng.normal(size=3) * 2
            loop.set_targets(T)
        w(None if kind > 0.97 else inp)
    c = loop.safety.counters
    assert c.non_finite == 0
    # the stream tried each limit
    counts = sum((g.counts for g in loop.guards), start=Counter())
    assert counts["jump"] > 0 and counts["speed"] > 0 and counts["reach"] > 0, counts
    assert loop.rejected["seq"] > 0


def test_step_toward_limits_distance_and_turn():
    T = np.eye(4)
    goal = np.eye(4)
    goal[:3, 3] = (1.0, 0.0, 0.0)
    goal[:3, :3] = pin.exp3(np.array([0.0, 0.0, 2.0]))
    out, limited = step_toward(T, goal, 0.1, 0.5)
    assert limited and np.allclose(out[:3, 3], (0.1, 0, 0))
    assert np.linalg.norm(pin.log3(out[:3, :3])) == pytest.approx(0.5)
    out, limited = step_toward(T, goal, 2.0, 3.0)
    assert not limited and np.allclose(out, goal)


def test_a_guard_takes_a_jump_only_after_agreeing_samples():
    g = TargetGuard(GuardConfig(jump_accept=3), np.zeros(3), 1.0)
    arm = np.eye(4)
    asked = np.eye(4)
    asked[:3, 3] = (0.1, 0.0, 0.0)
    assert np.allclose(g.follow(asked, arm, 0.0, 0)[:3, 3], 0.0)  # anchored on the arm
    far = asked.copy()
    far[:3, 3] = (0.6, 0.0, 0.0)
    other = asked.copy()
    other[:3, 3] = (0.1, 0.5, 0.0)
    for i, T in enumerate((far, other, far, other)):  # jumping about: never agrees
        assert g.follow(T, arm, 0.01 * (i + 1), i + 1) is None
    assert g.follow(far, arm, 0.05, 5) is None and g.follow(far, arm, 0.06, 6) is None
    assert g.follow(far, arm, 0.07, 7) is not None  # three in a row agree
    assert g.counts["jump_taken"] == 1 and g.anchored
    # a sample after a pause may be farther: a hand moves (hand_speed) meanwhile
    near = far.copy()
    near[:3, 3] += (0.3, 0.0, 0.0)
    assert g.follow(near, arm, 0.12, 8) is None  # 0.3 m in 0.05 s: no hand does that
    assert g.follow(near, arm, 0.32, 9) is not None  # in 0.2 s, it does
    # a burst after a stall: arrived at once, but 30 samples on
    burst = near.copy()
    burst[:3, 3] += (0.3, 0.0, 0.0)
    assert g.follow(burst, arm, 0.32, 39) is not None
