"""Scripted operators for tasks: they plan in the operator's space and drive the real stack.

A scripted operator produces what a headset sends (head pose, wrist poses and 25-joint hands in
WebXR frames), so its demonstrations go through exactly the path a person's do: retargeting,
IK, safety, simulation. It looks where it works (the neck follows its head), grasps by closing
its fingers (the synthetic hand's curl), and ends an episode with the ending gesture.

The can-sorting operator takes each can with the hand on its bin's side: the hand comes down
beside the can, palm toward it, closes, lifts, carries it over the bin, opens, and goes back.
Where the hand holds a can is data (``[grasp.<robot>]`` in the task's ``task.toml``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from studio.frames import pose, robot_to_xr, rot
from studio.operator import OperatorInput, hand_input
from studio.robot import SIDES
from studio.tasks import TaskRun
from studio.teleop import TeleopLoop

_SPOTS = ((0.0, 0.0), (0.03, 0.025), (0.03, -0.025), (-0.02, 0.025), (-0.02, -0.025))


@dataclass(frozen=True)
class Grasp:
    """Where the end-effector goes relative to the object it holds (m, world axes, for the left
    hand; the right hand mirrors y), and the hand's closure while holding (0..1)."""

    offset: tuple[float, float, float]
    closure: float = 1.0
    approach: float = 0.06  # how far out the hand comes down before closing in
    above: float = 0.12  # how high above the grasp the hand arrives
    # "side": palm toward the can from the bin's side, fingers forward (a hand);
    # "behind": level, from behind the can, jaws closing sideways (a gripper)
    style: str = "side"


@dataclass
class _Segment:
    t0: float
    t1: float
    side: int
    start: np.ndarray
    goal: np.ndarray
    curl0: float
    curl1: float
    look: np.ndarray


@dataclass
class CanSortingOperator:
    """Sorts the cans of a :class:`TaskRun`, one at a time, then makes the ending gesture.

    Call ``(t)`` with the simulated time at every tick; it reads where the current can stands
    from the task (a scripted operator sees the scene as a person would).
    """

    run: TaskRun
    loop: TeleopLoop
    grasp: Grasp
    head_height: float = 1.6
    seq: int = 0
    _plan: list[_Segment] = field(default_factory=list)
    _planned_for: int = -1

    def __post_init__(self) -> None:
        self._home = self.loop.ik.forward(self.loop.ik.rest)
        self._anchor = self.loop.anchor[0]
        self._offset = np.asarray(self.loop.spec.arms[0].offset)
        self._head = np.array([0.0, 0.0, self.head_height])
        self._targets = self._home.copy()
        self._curls = np.zeros(2)
        self._look = np.array([0.5, 0.0, 0.9])

    # -- the plan for one can --
    def _plan_can(self, t: float) -> None:
        name, kind = self.run.current_object()  # type: ignore[misc]
        target = next(k.target for k in self.run.spec.kinds if k.name == kind)
        side = 0 if self.run.backend.data.xpos[self.run._region_body[target]][1] > 0 else 1
        s = 1.0 if side == 0 else -1.0
        can = self.run._pos(name)
        bin_c = self.run.backend.data.xpos[self.run._region_body[target]].copy()
        g = self.grasp
        off = np.array([g.offset[0], s * g.offset[1], g.offset[2]])
        if g.style == "side":
            R = rot("x", -s * math.pi / 2)  # palm toward the can, fingers forward
            beside = can - off + np.array([0.0, s * g.approach, 0.0])
        else:
            R = np.eye(3)
            beside = can - off - np.array([g.approach, 0.0, 0.0])
        hold = can - off
        lift = hold + np.array([0.0, 0.0, 0.16])
        # drop each can of a bin on its own spot, so that they do not pile up
        n_in = sum(1 for r in self.run.results[:-1] if r.kind == kind)
        spot = _SPOTS[n_in % len(_SPOTS)]
        # a short drop (cans stay in); the hand holds a can a little behind the planned point
        over_bin = bin_c + np.array([0.02 + spot[0], spot[1], 0.16]) - off
        home = self._home[side]
        steps = [  # (seconds, position, orientation, curl, look at)
            (1.4, beside + np.array([0.0, 0.0, g.above]), R, 0.0, can),
            (0.9, beside, R, 0.0, can),
            (0.7, hold, R, 0.0, can),
            (0.8, hold, R, g.closure, can),
            (0.9, lift, R, g.closure, can),
            (1.6, over_bin, R, g.closure, bin_c),
            (0.7, over_bin, R, 0.0, bin_c),
            (0.6, over_bin + np.array([0.0, 0.0, 0.12]), R, 0.0, bin_c),  # up and out before going back
            (1.2, home[:3, 3], home[:3, :3], 0.0, np.array([0.5, 0.0, 0.9])),
        ]
        self._plan = []
        cur, curl = self._targets[side].copy(), self._curls[side]
        t0 = t
        for dur, p, Rg, c, look in steps:
            goal = pose(Rg, p)
            self._plan.append(_Segment(t0, t0 + dur, side, cur, goal, curl, c, np.asarray(look, float)))
            cur, curl, t0 = goal, c, t0 + dur
        self._planned_for = self.run.current

    def __call__(self, t: float) -> OperatorInput:
        if self.run.done:
            return self._ending(t)
        if self._planned_for != self.run.current:
            self._plan_can(t)
        seg = next((sg for sg in self._plan if sg.t0 <= t < sg.t1), None)
        if seg is not None:
            a = (t - seg.t0) / (seg.t1 - seg.t0)
            a = a * a * (3 - 2 * a)  # smooth start and stop
            T = seg.goal.copy()
            T[:3, 3] = seg.start[:3, 3] + a * (seg.goal[:3, 3] - seg.start[:3, 3])
            R0 = seg.start[:3, :3]  # turn the wrist smoothly, as a person does
            T[:3, :3] = R0 @ pin.exp3(a * pin.log3(R0.T @ seg.goal[:3, :3]))
            self._targets[seg.side] = T
            self._curls[seg.side] = seg.curl0 + a * (seg.curl1 - seg.curl0)
            self._look = seg.look
        return self._input(t, self._targets, self._curls)

    def finished_plan(self, t: float) -> bool:
        """The current can's plan is over (the task then judges it and brings the next)."""
        return bool(self._plan) and t >= self._plan[-1].t1

    def _ending(self, t: float) -> OperatorInput:
        """Both hands open, palms up, held: the ending gesture."""
        T = self._home.copy()
        for k in range(2):
            T[k, :3, :3] = rot("x", math.pi)  # back of the hand down
        return self._input(t, T, np.zeros(2))

    def _input(self, t: float, T_ee: np.ndarray, curls: np.ndarray) -> OperatorInput:
        d = self._look - self._head
        yaw = math.atan2(d[1], d[0])
        pitch = math.atan2(-d[2], math.hypot(d[0], d[1]))
        head = pose(rot("z", yaw) @ rot("y", pitch), self._head)
        hands = []
        for k, side in enumerate(SIDES):
            W = T_ee[k].copy()
            W[:3, 3] = self._head + W[:3, 3] - self._anchor - self._offset  # the wrist mapping, inverted
            c = float(curls[k])
            # a gripper follows the thumb-index distance: close it with a pinch too
            hands.append(hand_input(side, W, curl=c, pinch=c if self.grasp.style == "behind" else 0.0))
        self.seq += 1
        return OperatorInput(robot_to_xr(head), (hands[0], hands[1]), t, self.seq, "scripted")
