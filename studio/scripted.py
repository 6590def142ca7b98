"""Scripted operators for tasks: they plan in the operator's space and drive the real stack.

A scripted operator produces what a headset sends (head pose, wrist poses and 25-joint hands in
WebXR frames), so its demonstrations go through exactly the path a person's do: retargeting,
IK, safety, simulation. It looks where it works (the neck follows its head), grasps by closing
its fingers (the synthetic hand's curl), and ends an episode with the ending gesture.

The can-sorting operator takes each can with the hand on its bin's side: the hand comes down
beside the can, palm toward it, closes, lifts, carries it over the bin, opens, and goes back.
The can-insertion operator takes each can in a thumb-index pinch, lifts it, looks at where the
can sits in its hand (as a person does before a fit with 1 cm to spare), carries it over its
slot, lowers it in, lets go and goes back. Where the hand holds a can is data
(``[grasp.<robot>]`` in the task's ``task.toml``), and so is which operator a task takes (its
``operator``: :data:`OPERATORS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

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
    # "behind": level, from behind the can, jaws closing sideways (a gripper);
    # "inside": palm toward the can from its side toward the other hand, thumb down (a pinch)
    style: str = "side"
    # "curl": every finger closes (a power grasp; a gripper also gets the pinch that drives it);
    # "pinch": thumb and index close on each other, the other fingers stay open
    fingers: Literal["curl", "pinch"] = "curl"

    def __post_init__(self) -> None:
        if self.style not in ("side", "behind", "inside"):
            raise ValueError(f"unknown grasp style {self.style!r}; styles: behind, inside, side")
        if self.fingers not in ("curl", "pinch"):
            raise ValueError(f"unknown grasp fingers {self.fingers!r}; fingers: curl, pinch")
        if not (0.0 <= self.closure <= 1.0):
            raise ValueError(f"grasp closure {self.closure} must be within 0..1")


# one step of a plan: (seconds, position (3,), orientation (3, 3), closure, point looked at (3,))
_Step = tuple[float, np.ndarray, np.ndarray, float, np.ndarray]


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
class PlannedOperator:
    """What the scripted operators share: a plan per object, one hand's timed segments, played
    back smoothly as headset samples; then the ending gesture.

    Call ``(t)`` with the simulated time at every tick; it reads where the current object stands
    from the task (a scripted operator sees the scene as a person would). A subclass plans part
    ``k`` of an object's plan (``_plan_part``) when part ``k - 1`` is over, so that a later part
    can look at how an earlier one went.
    """

    run: TaskRun
    loop: TeleopLoop
    grasp: Grasp
    head_height: float = 1.6
    seq: int = 0
    _plan: list[_Segment] = field(default_factory=list)
    _planned_for: int = -1
    _part: int = 0
    parts: int = 1  # parts of the plan for one object

    def __post_init__(self) -> None:
        self._home = self.loop.ik.forward(self.loop.ik.rest)
        self._anchor = self.loop.anchor[0]
        self._offset = np.asarray(self.loop.spec.arms[0].offset)
        self._head = np.array([0.0, 0.0, self.head_height])
        self._targets = self._home.copy()
        self._curls = np.zeros(2)
        self._look = np.array([0.5, 0.0, 0.9])

    def _plan_part(self, t: float, part: int) -> tuple[int, list[_Step]]:
        """The hand (0 left, 1 right) and the steps of part ``part`` of the current object's plan."""
        raise NotImplementedError

    def _set_plan(self, t: float, side: int, steps: list[_Step]) -> None:
        """Segments from where the hand is now through ``steps``, the first starting at ``t``."""
        self._plan = []
        cur, curl = self._targets[side].copy(), self._curls[side]
        t0 = t
        for dur, p, Rg, c, look in steps:
            goal = pose(Rg, p)
            self._plan.append(_Segment(t0, t0 + dur, side, cur, goal, curl, c, np.asarray(look, float)))
            cur, curl, t0 = goal, c, t0 + dur

    def __call__(self, t: float) -> OperatorInput:
        if self.run.done:
            return self._ending(t)
        if self._planned_for != self.run.current:
            self._planned_for, self._part = self.run.current, 0
        if self._part == 0 or (self._part < self.parts and t >= self._plan[-1].t1):
            self._set_plan(t, *self._plan_part(t, self._part))
            self._part += 1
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
        """The current object's plan is over (the task then judges it and brings the next)."""
        return (
            self._planned_for == self.run.current
            and self._part >= self.parts
            and bool(self._plan)
            and t >= self._plan[-1].t1
        )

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
            if self.grasp.fingers == "pinch":
                hands.append(hand_input(side, W, curl=0.0, pinch=c))
            else:  # a gripper follows the thumb-index distance: close it with a pinch too
                hands.append(hand_input(side, W, curl=c, pinch=c if self.grasp.style == "behind" else 0.0))
        self.seq += 1
        return OperatorInput(robot_to_xr(head), (hands[0], hands[1]), t, self.seq, "scripted")


@dataclass
class CanSortingOperator(PlannedOperator):
    """Sorts the cans of a :class:`TaskRun`, one at a time, then makes the ending gesture."""

    def _plan_part(self, t: float, part: int) -> tuple[int, list[_Step]]:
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
        steps: list[_Step] = [  # (seconds, position, orientation, curl, look at)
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
        return side, steps


@dataclass
class CanInsertionOperator(PlannedOperator):
    """Inserts the cans of a :class:`TaskRun` into their slots, one at a time, held in a
    thumb-index pinch; then makes the ending gesture.

    The plan has two parts. The first takes the can (beside it, in, pinch, lift) and holds still a
    moment; the second starts from where the can then sits in the hand, so that the can, not the
    hand, goes over its slot: the fit leaves 1 cm on each side, more than a pinch holds exactly.
    The hand on the slot's side does the work (the middle column's: the can's side).
    """

    parts: int = 2
    lift: float = 0.14  # how far the can is lifted before it travels (m)
    over: float = 0.09  # the can's bottom above its slot's floor as it arrives (m), over the walls
    release: float = 0.02  # the can's bottom above the floor where the hand lets go (m)

    def _plan_part(self, t: float, part: int) -> tuple[int, list[_Step]]:
        name, _ = self.run.current_object()  # type: ignore[misc]
        slot = self.run.region_pos(self.run.target())  # type: ignore[arg-type]
        can = self.run.position(name)
        if part == 0:
            self._side = self._hand_for(slot, can)
        side = self._side
        s = 1.0 if side == 0 else -1.0
        g = self.grasp
        off = np.array([g.offset[0], s * g.offset[1], g.offset[2]])
        # palm toward the can, fingers forward; thumb up from the outer side, down from the inner
        R = rot("x", (1.0 if g.style == "inside" else -1.0) * s * math.pi / 2)
        if part == 0:
            hold = can - off
            # the open thumb hangs below the index: come in from behind the can, not from its side
            out = np.array(
                [g.approach, 0.0, 0.0]
                if g.style == "inside"
                else [0.0, math.copysign(g.approach, off[1]), 0.0]
            )
            beside = hold - out
            lifted = hold + np.array([0.0, 0.0, self.lift])
            return side, [
                (1.4, beside + np.array([0.0, 0.0, g.above]), R, 0.0, can),
                (0.9, beside, R, 0.0, can),
                (0.7, hold, R, 0.0, can),
                (0.8, hold, R, g.closure, can),
                (0.9, lifted, R, g.closure, can),
                (0.3, lifted, R, g.closure, can),  # still: see where the can sits in the hand
            ]
        # the hand's target that puts the can's centre at p: p minus where the can sits in the hand
        in_hand = can - self._targets[side][:3, 3]
        h = self.run.half_height(name)
        above = slot + np.array([0.0, 0.0, self.over + h]) - in_hand
        down = slot + np.array([0.0, 0.0, self.release + h]) - in_hand
        home = self._home[side]
        return (
            side,
            [
                (1.6, above, R, g.closure, slot),
                (0.9, down, R, g.closure, slot),
                (0.6, down, R, 0.0, slot),  # let go
                (0.6, down + np.array([0.0, 0.0, 0.12]), R, 0.0, slot),  # up and out before going back
                (1.2, home[:3, 3], home[:3, :3], 0.0, np.array([0.5, 0.0, 0.9])),
            ],
        )

    def _hand_for(self, slot: np.ndarray, can: np.ndarray) -> int:
        """The hand on the slot's side; for a slot in the middle, the side whose neighbour in
        the row is still empty (the hand works beside the can), else the can's side."""
        if abs(slot[1]) > 1e-6:
            return 0 if slot[1] > 0 else 1
        final = self.run.spec.final_stage
        filled = [
            self.run.region_pos(r.target)
            for r in self.run.results[:-1]
            if r.stages[final] and r.target in self.run.spec.regions
        ]
        row = [p for p in filled if abs(p[0] - slot[0]) < 0.02]
        left, right = any(p[1] > slot[1] for p in row), any(p[1] < slot[1] for p in row)
        if left != right:
            return 1 if left else 0
        return 0 if can[1] >= 0 else 1


#: The scripted operator for a task's ``operator`` (``task.toml``).
OPERATORS: dict[str, type[PlannedOperator]] = {
    "sorting": CanSortingOperator,
    "insertion": CanInsertionOperator,
}
