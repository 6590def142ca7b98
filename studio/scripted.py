"""Scripted operators for tasks: they plan in the operator's space and drive the real stack.

A scripted operator produces what a headset sends (head pose, wrist poses and 25-joint hands in
WebXR frames), so its demonstrations go through exactly the path a person's do: retargeting,
IK, safety, simulation. It looks where it works (the neck follows its head), grasps by closing
its fingers (the synthetic hand's curl), and ends an episode with the ending gesture.

The can-sorting operator takes each can with the hand on its bin's side: the hand comes down
beside the can, palm toward it, closes, lifts, carries it over the bin, opens, and goes back.
The unloading operator uses both hands: the right takes the tube out of its slot from above,
hands it over in front of the chest, and the left sets it down on the spot. Where the hands
hold an object is data (``[grasp.<robot>]`` in the task's ``task.toml``); the task names its
operator (``operator = ...``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from studio.frames import pose, robot_to_xr, rot
from studio.operator import OperatorInput, hand_input
from studio.robot import SIDES, Side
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


#: One phase of a plan: (seconds, {hand index: (position, orientation, curl)}, point looked at).
_Phase = tuple[float, dict[int, tuple[np.ndarray, np.ndarray, float]], np.ndarray]


@dataclass
class _PlannedOperator:
    """What the scripted operators share: a timed plan of wrist, hand and gaze segments per
    object of a :class:`TaskRun`, played back as headset samples, then the ending gesture.

    Call ``(t)`` with the simulated time at every tick; a subclass's ``_plan_object(t)`` plans
    the current object from where it is in the task (a scripted operator sees the scene as a
    person would). Segments of the two hands may overlap in time.
    """

    run: TaskRun
    loop: TeleopLoop
    # keyword-only, so that a subclass's own fields come right after run and loop
    head_height: float = field(default=1.6, kw_only=True)
    seq: int = field(default=0, kw_only=True)
    _plan: list[_Segment] = field(default_factory=list, kw_only=True)
    _planned_for: int = field(default=-1, kw_only=True)

    def __post_init__(self) -> None:
        self._home = self.loop.ik.forward(self.loop.ik.rest)
        self._anchor = self.loop.anchor[0]
        self._offset = np.asarray(self.loop.spec.arms[0].offset)
        self._head = np.array([0.0, 0.0, self.head_height])
        self._targets = self._home.copy()
        self._curls = np.zeros(2)
        self._look = np.array([0.5, 0.0, 0.9])
        self._pinch = False  # a gripper follows the thumb-index distance: close it with a pinch too

    def _plan_object(self, t: float) -> None:
        raise NotImplementedError

    def _append(self, t: float, phases: list[_Phase]) -> None:
        """Add phases to the plan from time ``t`` (when the plan so far is over), each hand going
        on from where it is."""
        cur = [self._targets[k].copy() for k in range(2)]
        curl = [float(self._curls[k]) for k in range(2)]
        t0 = t
        for dur, moves, look in phases:
            for k, (p, Rg, c) in moves.items():
                goal = pose(Rg, p)
                self._plan.append(
                    _Segment(t0, t0 + dur, k, cur[k], goal, curl[k], c, np.asarray(look, float))
                )
                cur[k], curl[k] = goal, c
            t0 += dur

    def __call__(self, t: float) -> OperatorInput:
        if self.run.done:
            return self._ending(t)
        if self._planned_for != self.run.current:
            self._plan_object(t)
            self._planned_for = self.run.current
        for seg in (sg for sg in self._plan if sg.t0 <= t < sg.t1):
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
        return bool(self._plan) and t >= max(sg.t1 for sg in self._plan)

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
            hands.append(hand_input(side, W, curl=c, pinch=c if self._pinch else 0.0))
        self.seq += 1
        return OperatorInput(robot_to_xr(head), (hands[0], hands[1]), t, self.seq, "scripted")


@dataclass
class CanSortingOperator(_PlannedOperator):
    """Sorts the cans of a :class:`TaskRun`, one at a time, then makes the ending gesture."""

    grasp: Grasp

    def __post_init__(self) -> None:
        super().__post_init__()
        self._pinch = self.grasp.style == "behind"

    # -- the plan for one can --
    def _plan_object(self, t: float) -> None:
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
        self._append(t, [(dur, {side: (p, Rg, c)}, look) for dur, p, Rg, c, look in steps])


@dataclass(frozen=True)
class HandoverGrasp:
    """How a scripted operator passes a long object (a tube) from hand to hand. Offsets are
    end-effector minus object point (m, world axes) with the right hand giving; a left giver
    mirrors y.

    The giving hand takes the object fingers forward, palm toward it (``take``, from its centre),
    pulls it up and turns palm up on the way to the hand-over ``point`` (the object's centre, m,
    world), so that the object lies across the palm; the receiving hand comes up from below,
    palm up, and holds it ``inset`` from its free end (``receive``, from that point of its axis).
    Both hands' thumbs then lie beyond the object's ends, where they cannot push it. The
    receiver turns it upright (palm toward the middle again) to set it down. closure: 0..1.
    """

    take: tuple[float, float, float]
    receive: tuple[float, float, float]
    point: tuple[float, float, float]
    inset: float = 0.035
    closure: float = 1.0
    approach: float = 0.05  # how far out (sideways, or below) a hand comes in from
    above: float = 0.10  # how high above its grasp the giving hand arrives
    lift: float = 0.15  # how far it pulls the object up
    drop: float = 0.006  # the object's bottom above the table when it is let go


@dataclass
class UnloadingOperator(_PlannedOperator):
    """Unloads the tubes of a :class:`TaskRun`: the giving hand comes down beside the tube,
    closes, pulls it up and carries it, turning palm up, to the hand-over point in front of the
    chest; the other hand comes up under its free end and closes, the giver opens and goes home;
    the receiver turns the tube upright over its spot, sets it down, opens, and goes home. Then
    the ending gesture."""

    grasp: HandoverGrasp
    giver: Side = "right"
    _part: int = field(default=0, kw_only=True)

    # A person looks again before each part: the hand-over goes to where the tube really lies in
    # the giving hand, and the setting down from where it sits in the receiving one.
    _PARTS = 4

    def __call__(self, t: float) -> OperatorInput:
        if (
            not self.run.done
            and self._planned_for == self.run.current
            and self._part < self._PARTS
            and super().finished_plan(t)
        ):
            self._plan_part(t)
        return super().__call__(t)

    def finished_plan(self, t: float) -> bool:
        return self._part >= self._PARTS and super().finished_plan(t)

    def _plan_object(self, t: float) -> None:
        self._part = 0
        self._plan = []
        self._plan_part(t)

    def _plan_part(self, t: float) -> None:
        name, kind = self.run.current_object()  # type: ignore[misc]
        target = next(k.target for k in self.run.spec.kinds if k.name == kind)
        m, d = self.run.backend.model, self.run.backend.data
        g = self.grasp
        give = SIDES.index(self.giver)
        recv = 1 - give
        out = (1.0, -1.0)  # +y for the left hand, -y for the right: away from the middle
        mirror = np.array([1.0, 1.0 if self.giver == "right" else -1.0, 1.0])
        take, receive = mirror * np.asarray(g.take), mirror * np.asarray(g.receive)
        tube = self.run._pos(name)
        qa = self.run._adr[name][0]
        axis = _z_axis(d.qpos[qa + 3 : qa + 7])
        half, radius = float(m.geom(name).size[1]), float(m.geom(name).size[0])
        R = [rot("x", -out[k] * math.pi / 2) for k in range(2)]  # palm toward the middle
        up_R = rot("x", math.pi)  # palm up
        side_g = np.array([0.0, out[give] * g.approach, 0.0])
        side_r = np.array([0.0, out[recv] * g.approach, 0.0])
        up = np.array([0.0, 0.0, 1.0])
        home = self._home
        C = g.closure
        phases: list[_Phase]
        if self._part == 0:  # take it out and carry it, turning palm up, to the hand-over point
            hold = tube + take
            point = np.asarray(g.point)
            # where the tube will lie: turned with the hand, from its free end inward
            turn = up_R @ R[give].T
            at_point = point + turn @ take
            free = turn @ np.array([0.0, 0.0, -1.0])  # the tube's lower end, seen from its centre
            held = point + free * (half - g.inset) + receive
            phases = [
                (1.4, {give: (hold + side_g + g.above * up, R[give], 0.0)}, tube),
                (0.9, {give: (hold + side_g, R[give], 0.0)}, tube),
                (0.6, {give: (hold, R[give], 0.0)}, tube),
                (0.7, {give: (hold, R[give], C)}, tube),
                (1.0, {give: (hold + g.lift * up, R[give], C)}, tube + g.lift * up),
                (1.6, {give: (at_point, up_R, C), recv: (held - g.approach * up, up_R, 0.0)}, point),
            ]
        elif self._part == 1:  # the receiver takes the free end where it is; the giver lets go
            at = self._targets[give].copy()
            if axis @ (tube - at[:3, 3]) < 0:
                axis = -axis  # from the giving hand toward the free end
            held = tube + axis * (half - g.inset) + receive
            phases = [
                (0.5, {recv: (held - g.approach * up, up_R, 0.0)}, tube),
                (0.7, {recv: (held, up_R, 0.0)}, tube),
                (0.7, {recv: (held, up_R, C)}, tube),
                (0.6, {give: (at[:3, 3], at[:3, :3], 0.0)}, tube),
                (0.6, {give: (at[:3, 3] - g.approach * up, at[:3, :3], 0.0)}, tube),
            ]
        elif self._part == 2:  # the giver goes home; the receiver turns the tube upright over the spot
            spot = d.xpos[self.run._region_body[target]].copy()
            T = self._targets[recv]
            grip = T[:3, :3].T @ (tube - T[:3, 3])  # the tube's centre in the hand's frame
            over = spot + up * (half + 0.10) - R[recv] @ grip
            phases = [
                (
                    1.6,
                    {give: (home[give][:3, 3], home[give][:3, :3], 0.0), recv: (over, R[recv], C)},
                    spot,
                ),
            ]
        else:  # set it down upright on the spot, let go, and go home
            spot = d.xpos[self.run._region_body[target]].copy()
            # from the tube's centre down to its lowest point, however it leans in the hand
            below = half * abs(axis[2]) + radius * math.sqrt(max(0.0, 1.0 - axis[2] ** 2))
            grip = self._targets[recv][:3, 3] - tube  # where the hand holds it
            placed = spot + up * (below + g.drop) + grip
            phases = [
                (1.0, {recv: (placed, R[recv], C)}, spot),
                (0.6, {recv: (placed, R[recv], 0.0)}, spot),
                (0.6, {recv: (placed + side_r, R[recv], 0.0)}, spot),
                (0.5, {recv: (placed + side_r + 0.06 * up, R[recv], 0.0)}, spot),
                (1.2, {recv: (home[recv][:3, 3], home[recv][:3, :3], 0.0)}, np.array([0.5, 0.0, 0.9])),
            ]
        self._append(t, phases)
        self._part += 1


def _z_axis(quat_wxyz: np.ndarray) -> np.ndarray:
    """The body z axis (3,) of an orientation quaternion (w, x, y, z), world axes."""
    w, x, y, z = (float(v) for v in quat_wxyz)
    return np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
