import threading
import time
from dataclasses import replace

import numpy as np
import pytest

from studio.operator import HandInput, OperatorInput, ScriptedOperator
from studio.robot import RobotSpec
from studio.sim import MujocoBackend
from studio.teleop import TeleopLoop

DT = 1 / 60


def make(spec: RobotSpec):
    loop = TeleopLoop(spec, MujocoBackend(spec, None))
    op = ScriptedOperator.for_loop(loop, sim_time=True)
    return loop, op


def run(loop, inputs, late: float = 0.0):
    """Tick once per input, each ``late`` seconds after the input's own stamp."""
    cmds = []
    for inp in inputs:
        info = loop.tick(inp, now=(inp.stamp if inp is not None else time.perf_counter()) + late)
        cmds.append(info.command)
    return np.array(cmds)


def within_limits(spec, cmds, start):
    steps = np.abs(np.diff(np.vstack([start, cmds]), axis=0))
    assert np.all(np.isfinite(cmds))
    assert np.all(cmds >= spec.lower - 1e-9) and np.all(cmds <= spec.upper + 1e-9)
    assert np.all(steps <= spec.velocity * DT + 1e-9)


def test_scripted_operator_drives_the_loop_for_ten_seconds(spec: RobotSpec):
    loop, op = make(spec)
    start = loop.safety.last
    errors, sim_errors = [], []
    cmds = []
    for i in range(600):
        info = loop.tick(op(i * DT), now=i * DT)
        cmds.append(info.command)
        errors.append(info.tracking_error)
        ee = np.stack([loop.backend.data.site(a.ee_site).xpos for a in spec.arms])
        sim_errors.append(np.linalg.norm(ee - loop.targets[:, :3, 3], axis=1))
    errors, sim_errors = np.array(errors), np.array(sim_errors)
    print(
        f"\n{spec.name}: IK error p50 {np.median(errors, 0) * 1e3} mm, max {errors.max(0) * 1e3} mm; "
        f"sim end-effector to target p50 {np.median(sim_errors, 0) * 1e3} mm, max {sim_errors.max(0) * 1e3} mm"
    )
    assert np.all(errors.max(0) < 2e-3)  # IK tracks the filtered target on both hands
    assert np.all(np.median(sim_errors, 0) < 0.03)  # the simulated arm follows within 3 cm
    within_limits(spec, np.array(cmds), start)
    c = loop.safety.counters
    assert c.non_finite == 0 and c.position_clipped == 0 and c.velocity_clipped == 0, c
    assert sum(loop.rejected.values()) == 0
    # the operator's motion reached the robot: the hands opened and closed, the wrists moved
    hands = np.array(cmds)[:, spec.indices("left_hand")]
    assert np.ptp(hands, axis=0).max() > 0.01


def _corrupt_hand(inp: OperatorInput, k: int, fn) -> OperatorInput:
    hands = list(inp.hands)
    hands[k] = fn(hands[k])
    return replace(inp, hands=(hands[0], hands[1]))


def _with_joints(h: HandInput, joints) -> HandInput:
    return replace(h, joints=joints)


def _nan_wrist(h):
    j = h.joints.copy()
    j[0, 0, 3] = np.nan
    return _with_joints(h, j)


def _inf_tip(h):
    j = h.joints.copy()
    j[9, 1, 3] = np.inf
    return _with_joints(h, j)


def _skewed(h):
    j = h.joints.copy()
    j[:, :3, :3] *= 1.2
    return _with_joints(h, j)


def _half_tracked(h):
    j = h.joints.copy()
    j[10:] = np.nan  # the runtime lost half the joints (the page sends null -> NaN)
    return _with_joints(h, j)


def _far(h):
    j = h.joints.copy()
    j[1:, :3, 3] = j[0, :3, 3] + (j[1:, :3, 3] - j[0, :3, 3]) * 20
    return _with_joints(h, j)


def _jump(h):
    j = h.joints.copy()
    j[:, 0, 3] += 1.0  # one metre to the side in one frame
    return _with_joints(h, j)


@pytest.mark.parametrize(
    ("name", "fn", "reason"),
    [
        ("nan", _nan_wrist, "non_finite"),
        ("inf", _inf_tip, "non_finite"),
        ("non_orthonormal", _skewed, "rotation"),
        ("missing", lambda h: None, "lost"),
        ("untracked", lambda h: replace(h, tracked=False), "lost"),
        ("half_tracked", _half_tracked, "non_finite"),
        ("zeroed_joints", lambda h: _with_joints(h, h.joints * 0), "rotation"),
        ("far_out_of_reach", _far, "hand_geometry"),
        ("jump", _jump, "jump"),
    ],
)
def test_bad_hand_input_holds_that_side_and_counts_it(spec: RobotSpec, name, fn, reason):
    loop, op = make(spec)
    good = [op(i * DT) for i in range(90)]
    run(loop, good)
    before = loop.safety.last
    right_arm = spec.indices("right_arm")
    bad = [_corrupt_hand(op((90 + i) * DT), 1, fn) for i in range(10)]
    cmds = run(loop, bad)
    within_limits(spec, cmds, before)
    assert loop.rejected[f"right_{reason}"] == 10, dict(loop.rejected)
    # the right arm holds (only the SE(3) filter settles on the last good target)
    assert np.abs(cmds[-1][right_arm] - cmds[-2][right_arm]).max() < 0.01
    assert loop.rejected.get("left_" + reason, 0) == 0
    # good input again: it resumes without a jump
    cmds = run(loop, [op((100 + i) * DT) for i in range(30)])
    within_limits(spec, cmds[1:], cmds[0])


def test_a_jump_that_persists_is_taken_up_from_where_the_arm_is(spec: RobotSpec):
    """A tracker that re-localised 0.3 m up: held until its samples agree, then followed from
    where the arm is; the arm never goes the 0.3 m."""
    loop, op = make(spec)
    run(loop, [op(i * DT) for i in range(30)])
    start = loop.safety.last
    before = loop.targets[1, :3, 3]
    moved = [
        _corrupt_hand(op((30 + i) * DT), 1, lambda h: _with_joints(h, h.joints + _shift(0.3)))
        for i in range(120)
    ]
    cmds = run(loop, moved)
    within_limits(spec, cmds, start)
    assert loop.rejected["right_jump"] == loop.config.guard.jump_accept - 1
    assert loop.rejected["right_jump_taken"] == 1
    # the operator's circle goes on (6 cm), the 0.3 m does not
    assert np.linalg.norm(loop.targets[1, :3, 3] - before) < 0.15


def _shift(dz: float) -> np.ndarray:
    s = np.zeros((25, 4, 4))
    s[:, 1, 3] = dz  # WebXR +y: up
    return s


@pytest.mark.parametrize("what", ["nan_head", "skew_head", "stale", "disengaged", "none"])
def test_bad_head_or_stale_input_holds_everything(spec: RobotSpec, what):
    loop, op = make(spec)
    run(loop, [op(i * DT) for i in range(60)])
    before = loop.safety.last
    inputs = []
    for i in range(20):
        inp = op((60 + i) * DT)
        if what == "nan_head":
            head = inp.head.copy()
            head[1, 3] = np.nan
            inp = replace(inp, head=head)
        elif what == "skew_head":
            inp = replace(inp, head=inp.head * np.array([[1, 0.2, 0, 1]] * 3 + [[0, 0, 0, 1]]))
        elif what == "disengaged":
            inp = replace(inp, engaged=False)
        inputs.append(None if what == "none" else inp)
    cmds = run(loop, inputs, late=5.0 if what == "stale" else 0.0)
    within_limits(spec, cmds, before)
    assert np.abs(cmds[-1] - cmds[-2]).max() < 1e-3  # settled and still
    if what in ("nan_head", "skew_head"):
        assert loop.rejected[f"head_{'non_finite' if what == 'nan_head' else 'rotation'}"] == 20


def test_threaded_loop_keeps_ticking_through_garbage(spec: RobotSpec):
    loop, op = make(spec)
    loop.start()
    try:
        t_end = time.perf_counter() + 1.0
        i = 0
        while time.perf_counter() < t_end:
            inp = op(i * DT)
            if i % 3 == 0:
                inp = _corrupt_hand(inp, i % 2, _nan_wrist)
            loop.inputs.put(replace(inp, stamp=time.perf_counter()))
            i += 1
            time.sleep(DT)
    finally:
        loop.stop()
    assert loop.ticks > 20
    assert sum(loop.rejected.values()) > 0
    assert np.all(np.isfinite(loop.backend.data.qpos))


@pytest.mark.parametrize("scheduling", ["fifo", "normal"])
def test_a_real_time_loop_that_falls_behind_still_sleeps_between_ticks(
    spec: RobotSpec, scheduling: str, monkeypatch: pytest.MonkeyPatch
):
    """Ticks that take longer than the period: a SCHED_FIFO loop sleeps FIFO_YIELD_S after each
    (while it runs nothing of lower priority gets its core); a normal one catches up at once."""
    import studio.teleop as teleop

    loop, _ = make(spec)
    loop.scheduling = scheduling
    slept: list[float] = []

    class _Time:
        perf_counter = staticmethod(time.perf_counter)

        @staticmethod
        def sleep(s: float) -> None:
            slept.append(s)
            time.sleep(s)

        thread_time = staticmethod(time.thread_time)
        time = staticmethod(time.time)

    real_tick = loop.tick

    def slow_tick(*a, **kw):
        out = real_tick(*a, **kw)
        t_end = time.perf_counter() + 1.5 * loop.dt
        while time.perf_counter() < t_end:
            pass
        return out

    monkeypatch.setattr(teleop, "time", _Time)
    monkeypatch.setattr(loop, "tick", slow_tick)
    stop = threading.Timer(0.5, loop._stop.set)
    stop.start()
    loop._ticking()
    assert loop.ticks > 5
    if scheduling == "fifo":
        assert len(slept) >= loop.ticks - 1 and min(slept) >= teleop.FIFO_YIELD_S, slept
    else:
        assert slept == []  # behind every tick: no sleep


def test_a_long_gap_between_ticks_says_where_its_time_went(spec: RobotSpec):
    """Another thread holding the loop's lock for 80 ms makes a gap of over two periods; the gap
    names that wait (lock_ms), apart from the sleep's overrun and the tick's own compute."""
    loop, op = make(spec)
    loop.inputs.put(replace(op(0.0), stamp=time.perf_counter()))
    loop.start()
    try:
        time.sleep(0.3)
        with loop.lock:
            time.sleep(0.08)
        time.sleep(0.2)
    finally:
        loop.stop()
    gaps = [g for g in loop.long_gaps if g[3] > 50.0]
    assert gaps, list(loop.long_gaps)
    _at, ms, woke_late, lock_ms, tick_ms, physics_ms = gaps[-1]
    assert lock_ms <= ms and 70.0 < ms < 200.0
    assert physics_ms >= 0.0 and tick_ms + physics_ms < ms  # the step follows the tick's compute
    assert woke_late < 50.0  # the wait was the lock, not the sleep
