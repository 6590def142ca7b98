"""The fixed-rate teleoperation loop: latest operator input -> joint targets -> robot.

Each tick: hands -> retarget (per hand), head -> neck, wrists -> bimanual IK, then the safety
filter and the backend. The loop owns its state (filters, warm starts, last targets). Anything
it cannot use is rejected and counted by reason, and the affected part holds still.
"""

from __future__ import annotations

import threading
import time
from collections import Counter, deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from studio import timing
from studio.cpus import RunDelay, claim_loop_cpu
from studio.frames import rot, wrist_target, xr_to_robot
from studio.hands import keypoints_in_wrist, synthetic_hand
from studio.ik import BimanualIK, IKConfig
from studio.kinematics import frame_id
from studio.neck import NeckMapper
from studio.operator import InputSlot, OperatorInput, check_hand, check_pose
from studio.retarget import HandRetargeter
from studio.robot import SIDES, RobotSpec
from studio.safety import GuardConfig, SafetyFilter, TargetGuard
from studio.sim import RobotBackend

#: The least a real-time (SCHED_FIFO) loop sleeps between two ticks, even when behind (s).
FIFO_YIELD_S = 0.0005


@dataclass(frozen=True)
class LoopConfig:
    """rate: control rate (Hz). stale_after: input older than this holds the robot (s).
    guard: the target limits of the safety model (:mod:`studio.safety`). max_catch_up: ticks
    the loop replays after a hiccup before it drops them instead. settle_ticks: after this many
    ticks with unchanged targets (and the arms on them) the IK is not run again until a target
    moves. realtime: the loop thread asks for SCHED_FIFO (:func:`studio.cpus.claim_loop_cpu`)."""

    rate: float = 60.0
    stale_after: float = 0.5
    guard: GuardConfig = field(default_factory=GuardConfig)
    max_catch_up: int = 6
    settle_ticks: int = 120
    realtime: bool = False

    def __post_init__(self) -> None:
        if not (1.0 <= self.rate <= 1000.0):
            raise ValueError(f"rate {self.rate} Hz must be within 1..1000")


@dataclass(frozen=True)
class TickInfo:
    """What one tick did. command: action sent (nu,). tracking_error: (2,) metres, end-effector
    to its filtered target. held: parts that held still this tick."""

    command: np.ndarray
    tracking_error: np.ndarray
    compute_ms: float
    held: tuple[str, ...]


@dataclass(frozen=True)
class TickSample:
    """The robot at one tick, taken after the command was sent and before time advanced: the
    state observed, the action applied from it, and the operator input behind that action.

    tick: tick number. time: backend clock (s). q, qd: joint positions and velocities in the
    action layout. action: the command sent from this state (nu,). sim_state: the backend's
    full state (a simulator; None on hardware). input: the operator sample used, or None.
    """

    tick: int
    time: float
    q: np.ndarray
    qd: np.ndarray
    action: np.ndarray
    sim_state: np.ndarray | None
    input: OperatorInput | None


class SampleSlot:
    """The newest :class:`TickSample`; consumers (camera, recorder) wait on it."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._value: TickSample | None = None

    def put(self, sample: TickSample) -> None:
        with self._cond:
            self._value = sample
            self._cond.notify_all()

    def get(self) -> TickSample | None:
        with self._cond:
            return self._value

    def wait(self, pred: Callable[[TickSample], bool], timeout: float) -> TickSample | None:
        """The newest sample once ``pred`` holds for it, or None after ``timeout`` seconds."""
        with self._cond:
            ok = self._cond.wait_for(lambda: self._value is not None and pred(self._value), timeout)
            return self._value if ok else None


class TeleopLoop:
    """Drives a backend from an :class:`InputSlot` at a fixed rate on its own thread.

    ``tick()`` is the whole per-tick computation and can be called directly (tests, benchmarks).
    """

    def __init__(
        self,
        spec: RobotSpec,
        backend: RobotBackend,
        config: LoopConfig | None = None,
        ik_config: IKConfig | None = None,
        *,
        step_backend: bool = True,
    ) -> None:
        self.spec, self.backend = spec, backend
        self.config = config or LoopConfig()
        self.dt = 1.0 / self.config.rate
        self.step_backend = step_backend
        self.inputs = InputSlot()
        self.ik = BimanualIK(spec, ik_config)
        self.retargeters = [HandRetargeter(spec, s) for s in SIDES]
        self.neck = NeckMapper(spec)
        self.safety = SafetyFilter(spec)
        self.guards = [TargetGuard(self.config.guard, spec.shoulders[k], spec.reach[k]) for k in range(2)]
        self._arm_idx = [spec.indices(f"{s}_arm") for s in SIDES]
        self._hand_idx = [spec.indices(f"{s}_hand") for s in SIDES]
        self._neck_idx = spec.indices("neck")
        self._p_anchor = np.stack([self._site(a.anchor_site) for a in spec.arms])
        self._offset = np.array([a.offset for a in spec.arms])
        self.rejected: Counter[str] = Counter()
        self.lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.tick_ms: deque[float] = deque(maxlen=600)
        self.tick_times: deque[float] = deque(maxlen=600)
        # Ticks whose compute took longer than the period: (wall clock, compute ms, of which the
        # loop thread's own CPU ms, and its wait for a CPU in ms: NaN unknown). The rest of a
        # slow tick is spent waiting on the interpreter lock.
        self.slow_ticks: deque[tuple[float, float, float, float]] = deque(maxlen=50)
        # Gaps over two periods between the ends of two ticks: (wall clock, ms, and of it: ms the
        # sleep before the tick woke late, ms taking the loop's lock, the tick's compute ms, ms
        # stepping physics after it). Waking late is the interpreter lock or the CPU; a slow lock
        # is another thread holding the loop.
        self.long_gaps: deque[tuple[float, float, float, float, float, float]] = deque(maxlen=50)
        self._advance_ms = 0.0
        self._cpu0 = 0.0
        self._wait0: float | None = None
        self._run_delay: RunDelay | None = None  # the loop thread's, while it runs
        self.scheduling = "normal"  # the loop thread's: "fifo" where it may run real-time (cpus)
        self.ticks = 0
        self.applied_seq = -1
        self.samples = SampleSlot()
        # called with every tick's sample on the loop's thread (keep them short: a recorder queues)
        self.listeners: list[Callable[[TickSample], None]] = []
        # Set by the server: True while nobody needs the robot live (no client, no recording).
        # The loop then rests once the robot has come to rest, and costs nearly nothing.
        self.may_rest: Callable[[], bool] | None = None
        self.resting = False
        self._ticked_input: OperatorInput | None = None
        self.reset()

    def _site(self, name: str) -> np.ndarray:
        m = self.ik.model
        pin.framesForwardKinematics(m, self.ik.data, pin.neutral(m))
        return self.ik.data.oMf[frame_id(m, name)].translation.copy()

    def reset(self) -> None:
        """Hold the robot where it is: targets from its measured state, filters cleared."""
        q = self.backend.read().q
        self.safety.reset(q)
        arms = np.concatenate([q[i] for i in self._arm_idx])
        self.ik.reset(arms)
        self._targets = self.ik.forward()
        self._goals = self._targets.copy()
        for r, idx in zip(self.retargeters, self._hand_idx, strict=True):
            r.reset(q[idx])
        self._hand_q = [q[i].copy() for i in self._hand_idx]
        self._neck_q = q[self._neck_idx].copy()
        for g in self.guards:
            g.reanchor()
        self._fed: OperatorInput | None = None  # the last sample the guards took
        self._source: str | None = None
        self._seq = -1
        self._command = q.copy()
        self.tracking_error = np.zeros(2)
        self._solved_targets = self._targets.copy()
        self._still_ticks = 0
        # Headset-free commands (browser gizmos, grip control, drag-to-look): applied while no
        # live operator input drives the robot.
        self._grip: list[float | None] = [None, None]
        self._grip_done: list[float | None] = [None, None]
        self._look: np.ndarray | None = None
        self._action: np.ndarray | None = None
        self._action_ticked = False
        self.last_held: tuple[str, ...] = ()

    @property
    def anchor(self) -> np.ndarray:
        """The robot head anchors the wrist mapping uses (2, 3), world, metres."""
        return self._p_anchor.copy()

    @property
    def targets(self) -> np.ndarray:
        """The end-effector targets the IK tracks (2, 4, 4), robot world: they follow
        :attr:`goals` within the safety model's speed limits."""
        return self._targets.copy()

    @property
    def goals(self) -> np.ndarray:
        """Where the targets are going (2, 4, 4), robot world: the last operator sample's or
        gizmo's ask, within reach."""
        return self._goals.copy()

    def set_targets(self, T_world_ee: np.ndarray) -> None:
        """Set the end-effector goals directly (browser gizmos); they stay until changed, and the
        targets move to them within the speed limits."""
        T = np.asarray(T_world_ee, dtype=float)
        for k, g in enumerate(self.guards):
            if check_pose(T[k], "target") is None:
                goal = T[k].copy()
                goal[:3, 3] = g.clamp(goal[:3, 3])
                self._goals[k] = goal
            else:
                self.rejected["target"] += 1

    def set_grip(self, side: str, value: float) -> None:
        """Close a hand (1) or open it (0) through the retargeter, as a synthetic pinch."""
        if side not in SIDES:
            raise ValueError(f"unknown side {side!r}; sides: left, right")
        if not (np.isfinite(value) and 0.0 <= value <= 1.0):
            self.rejected["grip"] += 1
            raise ValueError(f"grip {value!r} must be within 0..1")
        self._grip[SIDES.index(side)] = float(value)

    def grip(self, side: str) -> float | None:
        return self._grip[SIDES.index(side)]

    def set_look(self, yaw: float, pitch: float, roll: float = 0.0) -> np.ndarray:
        """Point the head (rad; yaw left, pitch down positive); returns the neck angles it gives."""
        if not all(np.isfinite(v) for v in (yaw, pitch, roll)):
            self.rejected["look"] += 1
            raise ValueError("look angles must be finite")
        R = rot("z", yaw) @ rot("x", roll) @ rot("y", pitch)
        self._look = self.neck(R)
        return self._look.copy()

    def set_action(self, action: np.ndarray | None) -> None:
        """Drive the robot with joint-position targets in the action layout (a policy), through
        the safety filter, while no live operator input drives it; None stops. The IK and hand
        state follow the action, so an operator who takes over starts from where it left the
        robot (no jump)."""
        if action is None:
            self._action = None
            return
        a = np.asarray(action, dtype=float)
        if a.shape != (self.spec.nu,) or not np.isfinite(a).all():
            self.rejected["action"] += 1
            raise ValueError(f"an action is {self.spec.nu} finite joint positions, not {a.shape}")
        self._action = a.copy()

    @property
    def action_driven(self) -> bool:
        """The last tick's command came from :meth:`set_action` (no live operator)."""
        return self._action_ticked

    def neck_angles(self) -> np.ndarray:
        """The neck command of the last tick (rad)."""
        return self._neck_q.copy()

    def _apply_manual(self) -> None:
        for k in range(2):
            g = self._grip[k]
            if g is not None and g != self._grip_done[k]:
                # a few solves so the low-pass filter settles on the new grip
                for _ in range(3):
                    self._hand_q[k] = self._pinch_to_hand(k, g)
                self._grip_done[k] = g
        if self._look is not None:
            self._neck_q = self._look.copy()

    def _hold_reason(self, inp: OperatorInput | None, now: float) -> str | None:
        if inp is None:
            return "no_input"
        if not inp.engaged:
            return "disengaged"
        if now - inp.stamp > self.config.stale_after:
            return "stale"
        return None

    def tick(self, inp: OperatorInput | None = None, now: float | None = None) -> TickInfo:
        """One control tick from ``inp`` (the slot's latest sample by default)."""
        t0 = time.perf_counter()
        self._cpu0 = time.thread_time()
        self._wait0 = self._run_delay.ms() if self._run_delay is not None else None
        now = t0 if now is None else now
        inp = self.inputs.get() if inp is None else inp
        self._ticked_input = inp
        held: list[str] = []
        reason = self._hold_reason(inp, now)
        if reason is None and inp is not None:
            bad = check_pose(inp.head, "head")
            if bad is not None:
                self.rejected[f"head_{bad}"] += 1
                reason = "head"
        if reason is None and inp is not None and inp is not self._fed:
            if inp.source != self._source:
                self._reanchor_all()  # another operator (a handover, a reconnect) takes up from the arms
                self._source, self._seq = inp.source, -1
            if inp.seq <= self._seq:  # a sample must come after the last one taken
                self.rejected["seq"] += 1
                reason = "seq"
        driven = False
        if reason is not None or inp is None:
            held.append(reason or "no_input")
            if reason != "seq":
                self._reanchor_all()  # the operator may move meanwhile: re-anchor on resuming
            self._apply_manual()
            driven = self._action is not None
        elif inp is not self._fed:  # a new sample (the loop may tick faster than samples come)
            self._fed, self._seq = inp, inp.seq
            self._follow(inp, held)
        else:
            held.extend(self.last_held)  # the same sample again: as it was taken
        self._step_targets()
        # Targets that have not moved for a while, reached: nothing to solve (an idle studio
        # then costs little more than its physics).
        if driven:
            return self._send_action(t0, inp, held)
        if np.array_equal(self._targets, self._solved_targets):
            self._still_ticks += 1
        else:
            self._still_ticks = 0
            self._solved_targets = self._targets.copy()
        if self._still_ticks > self.config.settle_ticks and self.tracking_error.max() < 1e-4:
            arms = self.ik.q.reshape(2, -1)
        else:
            res = self.ik.solve(self._targets, filtered=True)
            self.tracking_error = res.position_error
            arms = res.q.reshape(2, -1)
        cmd = self._command.copy()
        for k in range(2):
            cmd[self._arm_idx[k]] = arms[k]
            cmd[self._hand_idx[k]] = self._hand_q[k]
        cmd[self._neck_idx] = self._neck_q
        self._action_ticked = False
        return self._send(cmd, t0, inp, held)

    def _reanchor_all(self) -> None:
        for g in self.guards:
            g.reanchor()
        self._fed = None

    def _follow(self, inp: OperatorInput, held: list[str]) -> None:
        """Take one new, valid operator sample: the neck, and per hand its goal (through the
        guard) and fingers."""
        T_head = xr_to_robot(inp.head)
        self._neck_q = self.neck(T_head[:3, :3])
        arms = self.ik.forward(np.concatenate([self._command[i] for i in self._arm_idx]))
        for k, side in enumerate(SIDES):
            hand = inp.hands[k]
            why = "lost" if hand is None else check_hand(hand)
            if why is not None or hand is None:
                self.rejected[f"{side}_{why}"] += 1
                held.append(f"{side}_hand")
                self.guards[k].reanchor()
                continue
            Tj = xr_to_robot(hand.joints)
            guard = self.guards[k]
            before = guard.counts.copy()
            T_asked = wrist_target(T_head, Tj[0], self._p_anchor[k], self._offset[k])
            goal = guard.follow(T_asked, arms[k], inp.stamp, inp.seq)
            for why, n in (guard.counts - before).items():
                self.rejected[f"{side}_{why}"] += n
            if goal is None:  # a jump, held until the samples after it agree
                held.append(f"{side}_hand")
                continue
            if guard.anchored:  # take up from where the arm is held: it does not move
                self._targets[k][:3, 3] = arms[k][:3, 3]
            self._goals[k] = goal
            if hand.pinch is not None:
                self._hand_q[k] = self._pinch_to_hand(k, hand.pinch)
            else:
                kp = keypoints_in_wrist(Tj[:, :3, 3], Tj[0])
                self._hand_q[k] = self.retargeters[k](kp).q
        self.applied_seq = inp.seq

    def _step_targets(self) -> None:
        """The targets one tick nearer their goals, within the speed limits."""
        for k, g in enumerate(self.guards):
            if not np.array_equal(self._targets[k], self._goals[k]):
                self._targets[k] = g.step(self._targets[k], self._goals[k], self.dt)

    def _send_action(self, t0: float, inp: OperatorInput | None, held: list[str]) -> TickInfo:
        """A tick driven by :meth:`set_action`: the IK, hands and neck follow the action."""
        assert self._action is not None
        a = self._action
        self.ik.reset(np.concatenate([a[i] for i in self._arm_idx]))
        self._targets = self.ik.forward()
        self._goals = self._targets.copy()
        self._solved_targets = self._targets.copy()
        self._still_ticks = 0
        self.tracking_error = np.zeros(2)
        self._hand_q = [a[i].copy() for i in self._hand_idx]
        self._neck_q = a[self._neck_idx].copy()
        self._action_ticked = True
        return self._send(a.copy(), t0, inp, [*held, "policy"])

    def _send(self, cmd: np.ndarray, t0: float, inp: OperatorInput | None, held: list[str]) -> TickInfo:
        safe = self.safety(cmd, self.dt)
        self._command = safe
        self.backend.command(safe)
        js = self.backend.read()
        sample = TickSample(self.ticks, js.time, js.q, js.qd, safe, self.backend.sim_state(), inp)
        self.samples.put(sample)
        for fn in self.listeners:
            fn(sample)
        ms = (time.perf_counter() - t0) * 1e3
        if ms > self.dt * 1e3:
            w1 = self._run_delay.ms() if self._run_delay is not None else None
            wait = w1 - self._wait0 if w1 is not None and self._wait0 is not None else float("nan")
            self.slow_ticks.append((time.time(), ms, (time.thread_time() - self._cpu0) * 1e3, wait))
        if self.step_backend:
            t_adv = time.perf_counter()
            self.backend.advance(self.dt)
            self._advance_ms = (time.perf_counter() - t_adv) * 1e3
        self.ticks += 1
        self.last_held = tuple(held)
        return TickInfo(safe, self.tracking_error.copy(), ms, tuple(held))

    def _pinch_to_hand(self, k: int, pinch: float) -> np.ndarray:
        """Controller trigger 0..1 to a hand closure through the same retargeter (synthetic hand)."""
        kp = synthetic_hand(SIDES[k], curl=pinch, pinch=pinch)[:, :3, 3]
        return self.retargeters[k](kp).q

    # -- thread ---------------------------------------------------------------------------
    def start(self) -> TeleopLoop:
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="teleop-loop", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
            self._thread = None

    def _run(self) -> None:
        self.scheduling = claim_loop_cpu(realtime=self.config.realtime)
        self._run_delay = RunDelay()
        try:
            self._ticking()
        finally:
            self._run_delay.close()
            self._run_delay = None

    def _ticking(self) -> None:
        next_t = time.perf_counter()
        woke_late = 0.0  # ms the last sleep overran what it asked for
        while not self._stop.is_set():
            if self._should_rest():
                if not self.resting:
                    self.tick_times.clear()  # the rate is of ticking: a rest is not a slow tick
                self.resting = True
                self._stop.wait(0.1)
                next_t = time.perf_counter()
                continue
            self.resting = False
            t_lock = time.perf_counter()
            with self.lock:
                lock_ms = (time.perf_counter() - t_lock) * 1e3
                self._advance_ms = 0.0
                info = self.tick()
            self.tick_ms.append(info.compute_ms)
            now = time.perf_counter()
            if self.tick_times and now - self.tick_times[-1] > 2 * self.dt:
                self.long_gaps.append(
                    (
                        time.time(),
                        (now - self.tick_times[-1]) * 1e3,
                        woke_late,
                        lock_ms,
                        info.compute_ms,
                        self._advance_ms,
                    )
                )
            self.tick_times.append(now)
            next_t += self.dt
            delay = next_t - time.perf_counter()
            if delay < -self.config.max_catch_up * self.dt:
                # Stalled for long (a paused process, a suspended VM): drop the missed ticks rather
                # than replaying them back to back. Shorter hiccups are caught up, keeping the rate.
                next_t, delay = time.perf_counter(), 0.0
            if delay > 0 or self.scheduling == "fifo":
                # a real-time loop that is behind still sleeps a little between ticks: while it
                # runs, nothing of lower priority (the web server, the camera) runs on its core
                asked = max(delay, FIFO_YIELD_S)
                t_sleep = time.perf_counter()
                time.sleep(asked)
                woke_late = (time.perf_counter() - t_sleep - asked) * 1e3
            else:
                woke_late = 0.0

    def _should_rest(self) -> bool:
        """Nobody needs the robot, no operator drives it, and it is still: stop ticking (and
        stepping physics) until that changes. Resting changes nothing the robot would do."""
        if self.may_rest is None or not self.may_rest():
            return False
        inp = self.inputs.get()
        if inp is not self._ticked_input:
            return False  # the last tick has not seen this input (or its absence) yet
        if inp is not None and self._hold_reason(inp, time.perf_counter()) is None:
            return False
        s = self.samples.get()
        return s is not None and float(np.abs(s.qd).max(initial=0.0)) < 1e-3 and self._settled()

    def _settled(self) -> bool:
        return self._still_ticks > self.config.settle_ticks

    def rate(self) -> float:
        """Achieved loop rate over the recent ticks (Hz)."""
        return timing.rate(self.tick_times)
