"""The safety model: what may reach the robot from an operator, and how fast.

Two layers, each the only path for what it guards:

1. **Targets** (:class:`TargetGuard`, one per arm, on the end-effector target an operator
   sample asks for: the wrist relative to the head, mapped onto the robot's head anchor; the
   quantity that drives the arm, so a head that jumps while the wrists stay is a jump too):

   - *jumps are held*: a sample farther from the last one taken than ``max_jump`` plus what a
     hand moves (``hand_speed``) since the sample before it is not followed. "Since" is the
     longer of the arrival times' difference and the samples skipped (``seq``) at the fastest
     headset rate (``frame_period``: a burst after a network stall arrives at once), at most
     ``max_gap``. It is taken only once ``jump_accept`` new samples in a row agree with each other
     (each within ``agree`` of the one before): a tracker that re-localised, not one that
     flickers. A jump taken is a re-anchoring (below), so the arm itself never jumps;
   - *re-anchoring anchors on the arm*: on engaging, a hand found again, a reconnect, a change of
     who drives and an accepted jump, the target is put where the end-effector is held (the
     forward kinematics of the last safe command), and follows the operator's motion from there;
   - *reach*: a target farther from its shoulder than the arm reaches (``RobotSpec.reach``, plus
     ``reach_margin`` of it) is pulled back onto that sphere (counted ``reach``);
   - *speed*: the target the IK tracks moves toward the asked one by at most ``max_speed`` (m/s)
     and turns by at most ``max_turn`` (rad/s) a tick, whoever asks (headset, gizmo, script);
   - samples are used once each, in order: a sample whose ``seq`` does not advance over the last
     one from the same source is held (the sockets refuse those too).

2. **Joints** (:class:`SafetyFilter`, on every command to the backend): non-finite values are
   replaced by the previous command, positions clipped to the joint limits and steps to the
   velocity limits. It counts what it changed.

Anything else that cannot be used (a lost hand, a stale or disengaged sample, a bad pose) holds
that part still; see :mod:`studio.teleop`.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from studio.robot import RobotSpec


@dataclass
class SafetyCounters:
    """How often the filter had to intervene, per reason."""

    non_finite: int = 0
    position_clipped: int = 0
    velocity_clipped: int = 0
    commands: int = 0

    def as_dict(self) -> dict[str, int]:
        return dict(self.__dict__)


@dataclass
class SafetyFilter:
    """Holds the last safe command and filters new ones.

    Args:
        spec: robot whose action layout, limits and velocity limits apply.
        margin: fraction of each joint range kept clear of the hard limits.
    """

    spec: RobotSpec
    margin: float = 0.0
    counters: SafetyCounters = field(default_factory=SafetyCounters)

    def __post_init__(self) -> None:
        span = self.spec.upper - self.spec.lower
        self.lower = self.spec.lower + self.margin * span
        self.upper = self.spec.upper - self.margin * span
        self._last = np.clip(self.spec.home.copy(), self.lower, self.upper)

    @property
    def last(self) -> np.ndarray:
        return self._last.copy()

    def reset(self, q: np.ndarray) -> None:
        """Start from a measured configuration (e.g. the robot's state at connect)."""
        q = np.asarray(q, dtype=float)
        self._last = np.clip(np.where(np.isfinite(q), q, self.spec.home), self.lower, self.upper)

    def __call__(self, q_cmd: np.ndarray, dt: float) -> np.ndarray:
        """Filter one command (action layout) for a tick of ``dt`` seconds; returns a safe copy."""
        c = self.counters
        c.commands += 1
        q = np.array(q_cmd, dtype=float, copy=True)
        if q.shape != self._last.shape:
            raise ValueError(f"command has shape {q.shape}, the action layout needs {self._last.shape}")
        bad = ~np.isfinite(q)
        if bad.any():
            c.non_finite += 1
            q[bad] = self._last[bad]
        clipped = np.clip(q, self.lower, self.upper)
        if np.any(clipped != q):
            c.position_clipped += 1
        step = self.spec.velocity * dt
        limited = np.clip(clipped, self._last - step, self._last + step)
        if np.any(np.abs(limited - clipped) > 1e-12):
            c.velocity_clipped += 1
        self._last = limited
        return limited.copy()


@dataclass(frozen=True)
class GuardConfig:
    """The target limits of the safety model (see the module's docstring). Distances in metres,
    speeds per second. The defaults sit above what a person's wrist does (peak speeds about
    1.5 m/s in fast reaching) and what the scripted operators ask, so they bind only on input
    no person produces."""

    max_jump: float = 0.1
    hand_speed: float = 3.0
    max_gap: float = 0.2
    frame_period: float = 1.0 / 120.0
    agree: float = 0.05
    jump_accept: int = 15
    max_speed: float = 2.5
    max_turn: float = 8.0
    reach_margin: float = 0.1

    def __post_init__(self) -> None:
        if not (0 < self.agree < self.max_jump and self.jump_accept >= 1):
            raise ValueError("a guard needs 0 < agree < max_jump and jump_accept >= 1")
        if not (self.max_speed > 0 and self.max_turn > 0 and self.hand_speed >= 0):
            raise ValueError("a guard's speeds must be positive")


def step_toward(T: np.ndarray, goal: np.ndarray, max_step: float, max_turn: float) -> tuple[np.ndarray, bool]:
    """``T`` (4, 4) moved toward ``goal`` by at most ``max_step`` (m) and turned toward it by at
    most ``max_turn`` (rad); returns the pose and whether either limit bound."""
    out = np.array(goal, dtype=float, copy=True)
    d = goal[:3, 3] - T[:3, 3]
    n = float(np.linalg.norm(d))
    limited = n > max_step
    if limited:
        out[:3, 3] = T[:3, 3] + d * (max_step / n)
    w = pin.log3(T[:3, :3].T @ goal[:3, :3])
    a = float(np.linalg.norm(w))
    if a > max_turn:
        out[:3, :3] = T[:3, :3] @ pin.exp3(w * (max_turn / a))
        limited = True
    return out, limited


class TargetGuard:
    """One arm's end-effector target from operator samples, under the safety model.

    Args:
        config: the limits.
        shoulder: (3,) the arm's first joint, world (m); ``reach`` how far its end-effector gets
            from there (m; the config's margin is added).
    """

    def __init__(self, config: GuardConfig, shoulder: np.ndarray, reach: float) -> None:
        self.config = config
        self.shoulder = np.asarray(shoulder, dtype=float)
        self.reach = float(reach) * (1.0 + config.reach_margin)
        self.counts: Counter[str] = Counter()
        self.reanchor()

    def reanchor(self) -> None:
        """The next sample anchors on the arm (engage, reconnect, hand found, handover)."""
        self._last: np.ndarray | None = None
        self._last_t, self._last_seq = 0.0, 0
        self._pending: list[np.ndarray] = []
        self._shift = np.zeros(3)
        self.anchored = False

    def follow(self, T_asked: np.ndarray, T_arm: np.ndarray, stamp: float, seq: int) -> np.ndarray | None:
        """The goal for a new sample ``seq`` asking for ``T_asked`` (4, 4), arrived at ``stamp``
        (s), with the end-effector held at ``T_arm``; None while a jump is held (counted ``jump``). ``anchored`` says whether this
        sample re-anchored (the tracked target then starts from the arm)."""
        c = self.config
        self.anchored = False
        p = T_asked[:3, 3]
        gap = max(stamp - self._last_t, (seq - self._last_seq) * c.frame_period)
        gap = min(max(0.0, gap), c.max_gap)
        self._last_t, self._last_seq = stamp, seq
        reach = c.max_jump + c.hand_speed * gap
        if self._last is not None and float(np.linalg.norm(p - self._last)) > reach:
            agrees = bool(self._pending) and float(np.linalg.norm(p - self._pending[-1])) <= c.agree
            self._pending = [*self._pending, p] if agrees else [p]
            if len(self._pending) < c.jump_accept:
                self.counts["jump"] += 1
                return None
            self.counts["jump_taken"] += 1
            self._last = None  # the tracker is somewhere else now: take it up from the arm
        if self._last is None:
            self._shift = T_arm[:3, 3] - p
            self.anchored = True
        self._last, self._pending = p.copy(), []
        goal = np.array(T_asked, dtype=float, copy=True)
        goal[:3, 3] = self.clamp(p + self._shift)
        return goal

    def clamp(self, p: np.ndarray) -> np.ndarray:
        """``p`` (3,) pulled back within the arm's reach (counted ``reach`` when it is)."""
        d = p - self.shoulder
        n = float(np.linalg.norm(d))
        if n <= self.reach:
            return p
        self.counts["reach"] += 1
        return self.shoulder + d * (self.reach / n)

    def step(self, T: np.ndarray, goal: np.ndarray, dt: float) -> np.ndarray:
        """The tracked target ``T`` one tick of ``dt`` s nearer ``goal``, within the speed limits
        (counted ``speed`` when they bind)."""
        out, limited = step_toward(T, goal, self.config.max_speed * dt, self.config.max_turn * dt)
        if limited:
            self.counts["speed"] += 1
        return out
