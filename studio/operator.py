"""Operator input: one timestamped sample of head, wrist and hand poses in WebXR conventions.

Every source (the headset, the browser's gizmos, a scripted operator, a policy) produces the same
``OperatorInput``. ``check_*`` functions validate samples; the loop rejects what fails, counts it
by reason, and holds the robot still.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from studio.frames import pose, robot_to_xr, rot
from studio.hands import NUM_JOINTS, synthetic_hand
from studio.robot import SIDES, Side

if TYPE_CHECKING:
    from studio.teleop import TeleopLoop

#: Hand joints must lie within this distance of the wrist (m): a human hand is about 0.2 m long.
MAX_HAND_SPAN = 0.35
#: Poses must lie within this distance of the XR origin (m).
MAX_RANGE = 10.0
ORTHO_TOL = 1e-3


@dataclass(frozen=True)
class HandInput:
    """One hand. joints: (25, 4, 4) WebXR poses (metres) in WebXR joint order, joint 0 the wrist.
    radii: (25,) metres or None. tracked: the device reports the hand as tracked. pinch: a
    controller's trigger (0..1) standing in for the fingers, or None for tracked fingers."""

    joints: np.ndarray
    radii: np.ndarray | None = None
    tracked: bool = True
    pinch: float | None = None

    @property
    def wrist(self) -> np.ndarray:
        return self.joints[0]


@dataclass(frozen=True)
class OperatorInput:
    """head: (4, 4) WebXR viewer pose. hands: (left, right), each None when absent. stamp:
    time.perf_counter() at capture or arrival (s). seq: sender's sequence number."""

    head: np.ndarray
    hands: tuple[HandInput | None, HandInput | None]
    stamp: float
    seq: int = 0
    source: str = "unknown"
    engaged: bool = True

    def hand(self, side: Side) -> HandInput | None:
        return self.hands[SIDES.index(side)]


def check_pose(T: np.ndarray, what: str) -> str | None:
    """Why a 4x4 pose is unusable (a short reason code), or None if it is fine."""
    T = np.asarray(T)
    if T.shape != (4, 4):
        return "shape"
    if not np.all(np.isfinite(T)):
        return "non_finite"
    R = T[:3, :3]
    if np.max(np.abs(R.T @ R - np.eye(3))) > ORTHO_TOL or np.linalg.det(R) < 0:
        return "rotation"
    if np.any(T[3] != (0, 0, 0, 1)) or np.linalg.norm(T[:3, 3]) > MAX_RANGE:
        return "range"
    return None


def check_hand(hand: HandInput) -> str | None:
    """Why a hand sample is unusable, or None. Untracked hands are reported as 'lost'."""
    if not hand.tracked:
        return "lost"
    J = np.asarray(hand.joints)
    if J.shape != (NUM_JOINTS, 4, 4):
        return "shape"
    if not np.all(np.isfinite(J)):
        return "non_finite"
    R = J[:, :3, :3]
    err = np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(3)).max()
    if err > ORTHO_TOL or np.any(np.linalg.det(R) < 0):
        return "rotation"
    if np.linalg.norm(J[0, :3, 3]) > MAX_RANGE:
        return "range"
    if np.max(np.linalg.norm(J[:, :3, 3] - J[0, :3, 3], axis=1)) > MAX_HAND_SPAN:
        return "hand_geometry"
    if hand.pinch is not None and not (math.isfinite(hand.pinch) and 0.0 <= hand.pinch <= 1.0):
        return "range"
    return None


class InputSlot:
    """The latest operator sample, shared between producers and the control loop."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._value: OperatorInput | None = None
        self.received = 0

    def put(self, value: OperatorInput) -> None:
        with self._lock:
            self._value = value
            self.received += 1

    def get(self) -> OperatorInput | None:
        with self._lock:
            return self._value

    def clear(self) -> None:
        with self._lock:
            self._value = None


def hand_input(side: Side, T_world_wrist: np.ndarray, curl: float = 0.0, pinch: float = 0.0) -> HandInput:
    """A tracked WebXR hand from a robot-convention wrist pose and a synthetic finger pose."""
    joints = T_world_wrist @ synthetic_hand(side, curl, pinch)
    return HandInput(robot_to_xr(joints), np.full(NUM_JOINTS, 0.01), True)


@dataclass
class ScriptedOperator:
    """A headless operator that streams WebXR-format samples.

    It stands with its head at ``head_height`` and holds its wrists where the robot's
    end-effectors are at home (relative to the head, as the wrist mapping expects), then traces
    circles with both wrists, opens and closes both hands, and looks around.

    Args:
        T_home_ee: (2, 4, 4) robot home end-effector poses (left, right), robot world.
        p_anchor: robot head anchor (3,), robot world; ``offset`` the arm mapping offset.
    """

    T_home_ee: np.ndarray
    p_anchor: np.ndarray
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    head_height: float = 1.6
    radius: float = 0.06
    period: float = 4.0
    grip_period: float = 3.0
    look: float = 0.25
    pitch: float = 0.5  # looking down at the table, as the robot's neck does at home
    seq: int = 0
    sim_time: bool = False  # stamp samples with the stream's time t, not the wall clock

    @classmethod
    def for_loop(cls, loop: TeleopLoop, **kw: Any) -> ScriptedOperator:
        """An operator standing in the robot's home pose: wrists at the home end-effectors,
        looking where the home neck looks, so the motion starts without a jump."""
        spec = loop.spec
        _, pitch, _ = loop.neck.look(spec.home[spec.indices("neck")])
        T = loop.ik.forward(loop.ik.rest)
        return cls(T, loop.anchor[0], np.asarray(spec.arms[0].offset), pitch=pitch, **kw)

    def pose_at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Head pose (4, 4), wrist poses (2, 4, 4) in robot convention, and curls (2,) at time t."""
        w = 2 * math.pi * t / self.period
        ramp = min(1.0, t / 1.0)  # start exactly at home, then grow the motion
        head_R = rot("z", ramp * self.look * math.sin(0.5 * w)) @ rot(
            "y", self.pitch - ramp * 0.15 * (1 - math.cos(0.5 * w))
        )
        head = pose(head_R, (0.0, 0.0, self.head_height))
        wrists = np.empty((2, 4, 4))
        for k, s in enumerate((1.0, -1.0)):
            d = ramp * self.radius * np.array([0.5 * math.sin(w), s * (1 - math.cos(w)), math.sin(w)])
            T = self.T_home_ee[k].copy()
            T[:3, :3] = T[:3, :3] @ rot("x", ramp * 0.3 * math.sin(w))
            p_head_wrist = T[:3, 3] - self.p_anchor - self.offset
            T[:3, 3] = head[:3, 3] + p_head_wrist + d
            wrists[k] = T
        curl = ramp * 0.5 * (1 - math.cos(2 * math.pi * t / self.grip_period))
        return head, wrists, np.array([curl, curl])

    def __call__(self, t: float) -> OperatorInput:
        head, wrists, curls = self.pose_at(t)
        self.seq += 1
        hands = tuple(
            hand_input(s, wrists[k], float(curls[k]), float(curls[k]) * 0.3) for k, s in enumerate(SIDES)
        )
        stamp = t if self.sim_time else time.perf_counter()
        return OperatorInput(robot_to_xr(head), (hands[0], hands[1]), stamp, self.seq, "scripted")
