"""Scripted operators for tasks: they plan in the operator's space and drive the real stack.

A scripted operator produces what a headset sends (head pose, wrist poses and 25-joint hands in
WebXR frames), so its demonstrations go through exactly the path a person's do: retargeting,
IK, safety, simulation. It looks where it works (the neck follows its head), grasps by closing
its fingers (the synthetic hand's curl, or a thumb-index pinch), and ends an episode with the
ending gesture. Every operator is a :class:`PlannedOperator`: a timed plan per object, in parts
that each look at how the one before went.

The can-sorting operator takes each can with the hand on its bin's side: the hand comes down
beside the can, palm toward it, closes, lifts, carries it over the bin, opens, and goes back.
The unloading operator uses both hands: the right takes the tube out of its slot from above,
hands it over in front of the chest, and the left sets it down on the spot. The can-insertion
operator takes each can in a thumb-index pinch, lifts it, looks at where the can sits in its
hand (as a person does before a fit with 1 cm to spare), carries it over its slot, lowers it
in, lets go and goes back. The folding operator works a towel (a flex) with both hands, each on
its side: thumb and index pressed into the towel by each far corner and closed bunch it into the
pinch (nothing slides under a towel lying flat), the corners go up, over the near corners and
down; the folded towel is slid to the table's edge by its near corners, and the near corners are
carried over the fold's ends (folded in half again). The hand-over operators are a pair, one
per robot of a two-robot scene, each in its own robot's frame: the giver picks the can and holds
it out over the table, the taker closes its gripper on it, the giver lets go and withdraws, the
taker sets the can down on its mark; fixed part slots on the shared simulated clock keep them in
step. Where the hands hold an object is data (``[grasp.<robot>]`` in the
task's ``task.toml``), and so is which operator a task takes (its ``operator``:
:data:`OPERATORS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, Literal

import mujoco
import numpy as np
import pinocchio as pin

from studio.frames import pose, robot_to_xr, rot
from studio.operator import OperatorInput, hand_input
from studio.robot import SIDES
from studio.sim import robot_prefix
from studio.tasks import TaskRun
from studio.teleop import TeleopLoop

_SPOTS = ((0.0, 0.0), (0.04, 0.04), (0.04, -0.04), (-0.03, 0.04), (-0.03, -0.04))
#: the most a scripted operator misses on purpose (m, :class:`CanSortingOperator` ``miss``)
MAX_MISS = 0.1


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
    # the fingers tilted down (deg) round the object's centre: an arm whose wrist bends little
    # (the real H1's) reaches a can on the table with its fingers pointing down a little
    pitch: float = 0.0
    # where the hand lets a can go: its centre from the bin's centre, forward, toward the middle
    # and up (m; can sorting), and how far the cans of a bin spread round it (x, y: fractions of
    # the spots' spread): a short arm drops them along the near wall
    drop: tuple[float, float, float] = (0.02, 0.04, 0.22)
    spread: tuple[float, float] = (1.0, 1.0)
    # can insertion: how far the can is lifted before it travels, and its bottom's height over
    # the slot's floor where the hand lets it go (m)
    lift: float = 0.14
    release: float = 0.02
    # can insertion: how much of the can's lean in the pinch the hand turns out before the carry
    # (0..1: turned round the can so that it hangs upright), and whether the hand stops over the
    # slot, and again once lowered, to see where the can's bottom is and move it (upright) over
    # the slot's middle
    upright: float = 0.0
    aim: bool = False

    def __post_init__(self) -> None:
        if self.style not in ("side", "behind", "inside"):
            raise ValueError(f"unknown grasp style {self.style!r}; styles: behind, inside, side")
        if self.fingers not in ("curl", "pinch"):
            raise ValueError(f"unknown grasp fingers {self.fingers!r}; fingers: curl, pinch")
        if not (0.0 <= self.closure <= 1.0):
            raise ValueError(f"grasp closure {self.closure} must be within 0..1")
        if not (0.0 <= self.upright <= 1.0):
            raise ValueError(f"grasp upright {self.upright} must be within 0..1")

    def tilted(self, R: np.ndarray, off: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A hand orientation ``R`` (fingers along its x, level) and ``off`` (the object's centre
        minus the end-effector, world) turned by ``pitch``, fingers down, round the object's
        centre: (orientation, offset)."""
        if not self.pitch:
            return R, off
        fingers = R[:, 0]
        axis = np.cross(fingers, np.array([0.0, 0.0, -1.0]))  # turning fingers toward down
        n = float(np.linalg.norm(axis))
        if n < 1e-9:
            return R, off
        turn = pin.exp3(axis / n * math.radians(self.pitch))
        return turn @ R, turn @ off

    def hold(self, side: int) -> tuple[np.ndarray, np.ndarray]:
        """Orientation and offset (object centre minus end-effector) of hand ``side`` (0 left,
        1 right: y mirrored) holding the object: palm toward it from its side, fingers forward
        ("side"); level from behind, jaws sideways ("behind"); turned by ``pitch``."""
        s = 1.0 if side == 0 else -1.0
        off = np.array([self.offset[0], s * self.offset[1], self.offset[2]])
        return self.tilted(rot("x", -s * math.pi / 2) if self.style == "side" else np.eye(3), off)

    def out(self, side: int) -> np.ndarray:
        """The way (3,) hand ``side`` comes in along and goes back out: ``approach`` from beside
        the object ("side"), from behind it ("behind")."""
        s, a = (1.0 if side == 0 else -1.0), self.approach
        return np.array([0.0, s * a, 0.0]) if self.style == "side" else np.array([-a, 0.0, 0.0])

    def curl_pinch(self, closure: float) -> tuple[float, float]:
        """The synthetic hand's curl and pinch (0..1) for a hand closed this much."""
        if self.fingers == "pinch":
            return 0.0, closure
        # a gripper follows the thumb-index distance: close it with a pinch too
        return closure, closure if self.style == "behind" else 0.0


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

    def curl_pinch(self, closure: float) -> tuple[float, float]:
        """The synthetic hand's curl and pinch (0..1) for a hand closed this much: every finger."""
        return closure, 0.0


@dataclass(frozen=True)
class ClothGrasp:
    """How a scripted operator pinches a cloth lying flat (a towel): it presses thumb and index
    into the cloth near a corner and closes them, so that the cloth between them bunches up into
    the pinch (a person's way; nothing can slide under a towel lying on a table).

    offset: where thumb and index meet, in the end-effector's frame, for the left hand (the right
    mirrors y), m. inset: the pinch point from the corner, along the towel's edges: back from the
    corner's end edge, in from its side edge (m). press: the pinch point below the vertex's
    centre (m). pitch: the fingers' tilt down (deg), palm down, fingers along the towel's x.
    closure: 0..1. above: how high the hand arrives (m).
    """

    offset: tuple[float, float, float]
    inset: tuple[float, float] = (0.035, 0.025)
    press: float = 0.010
    pitch: float = 30.0
    closure: float = 1.0
    # the pinch's inset back from the corners it holds in the second fold: the towel folded once
    # is half as deep, so the pinch goes round a line half as far away (m)
    inset_again: float = 0.035
    # the pinch's height over the fold's line as it turns the cloth over, as a fraction of its
    # distance from the line (1: a half circle about it), the first fold and the second
    arc: tuple[float, float] = (1.0, 1.0)
    above: float = 0.10
    hover: float = 0.02  # the pinch's height above its target where the hand aims (m)
    drop: float = 0.0  # and where it lets go, lowered from there (m)
    # where the move leaves the folded towel's near corners: this far inside the table's edge (m)
    inside: float = 0.0
    # how many times the move slides the folded towel: after the first (its near corners to
    # `inside`), each looks where the towel's centroid lies and, if it is more than `settle` (m)
    # inside the table's edge, presses again by the near corners and slides them by what is left
    # and `inside` more (past the edge, for a negative `inside`)
    slides: int = 1
    # how many times the second fold looks where each held point hangs over its target and moves
    # the hand by what is left (its carry's "aim" parts; the first fold aims twice)
    aims_again: int = 0
    settle: float = 0.07
    # the second fold one corner at a time, the other hand's fingertips pressing the towel down
    hold: bool = False
    # how far past its target (the way the fold goes) each fold carries its held points, the
    # first fold and the second: they hang back from the pinch and the towel slides after them as
    # they go down (m)
    overshoot: tuple[float, float] = (0.04, 0.0)
    # how each hand moves while its fingers open to let go of a fold, the first and the second:
    # along the way the fold went, outward (away from the towel's middle) and up (m): fingers
    # opening on the table sweep the cloth they held
    let_go: tuple[tuple[float, float, float], tuple[float, float, float]] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    # letting go of each fold, how long the fingers take to open (s) and how far they turn up
    # meanwhile (deg, about the pinch point: the wrist goes round it): fingers tilted down that
    # open on the table are stopped by it and spring open as the hand rises, flicking the cloth
    opening: tuple[float, float] = (0.6, 0.6)
    turn_up: tuple[float, float] = (0.0, 0.0)
    # each fold's pinch with the fingers turned inward about the vertical (deg: the left hand's
    # toward the robot's right, the right hand's mirrored), the first fold and the second
    yaw: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if self.slides < 1:
            raise ValueError(
                f"grasp slides {self.slides} must be 1 or more (the move slides the towel at least once)"
            )

    def curl_pinch(self, closure: float) -> tuple[float, float]:
        """The synthetic hand's curl and pinch (0..1) for a hand closed this much: thumb and index."""
        return 0.0, closure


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
#: One step of one hand: (seconds, position (3,), orientation (3, 3), curl, point looked at (3,)).
_Step = tuple[float, np.ndarray, np.ndarray, float, np.ndarray]


def _one_hand(side: int, steps: list[_Step]) -> list[_Phase]:
    """The phases of a plan in which hand ``side`` (0 left, 1 right) alone moves."""
    return [(dur, {side: (p, R, c)}, look) for dur, p, R, c, look in steps]


@dataclass
class PlannedOperator:
    """What the scripted operators share: a timed plan of wrist, hand and gaze segments per
    object of a :class:`TaskRun`, played back smoothly as headset samples, then the ending
    gesture.

    Call ``(t)`` with the simulated time at every tick; it reads where the current object stands
    from the task (a scripted operator sees the scene as a person would). A subclass plans part
    ``k`` of an object's plan (``_plan_part``) when part ``k - 1`` is over, so that a later part
    can look at how an earlier one went. Segments of the two hands may overlap in time.
    """

    #: parts of the plan for one object
    parts: ClassVar[int] = 1
    #: the type of ``grasp``, built from the task's ``[grasp.<robot>]`` (studio/evaluate.py)
    grasp_type: ClassVar[type[Grasp] | type[HandoverGrasp] | type[ClothGrasp]] = Grasp

    run: TaskRun
    loop: TeleopLoop
    grasp: Grasp | HandoverGrasp | ClothGrasp
    # keyword-only, so that a subclass's own fields come right after run, loop and grasp
    head_height: float = field(default=1.6, kw_only=True)
    #: seconds: the gaze follows the point it is to look at as a first-order lag of this time
    #: constant (0: it looks there at once, and the neck turns as fast as it can). With a lag the
    #: image shows a new object off-centre while the hands set out for it, as a person whose eyes
    #: trail their reach would see it (demonstrations for a policy that must read the object's
    #: place from the image, not from where the head already points).
    look_lag: float = field(default=0.0, kw_only=True)
    #: the gaze stays on the rest look (over the table's middle) all through, and the neck holds
    #: still: where an object shows in the image is then where it lies on the table, whatever
    #: the hands are doing (demonstrations whose view does not carry the operator's decisions)
    hold_look: bool = field(default=False, kw_only=True)
    seq: int = field(default=0, kw_only=True)
    _plan: list[_Segment] = field(default_factory=list, kw_only=True)
    _planned_for: int = field(default=-1, kw_only=True)
    _part: int = field(default=0, kw_only=True)

    def __post_init__(self) -> None:
        self._home = self.loop.ik.forward(self.loop.ik.rest)
        self._anchor = self.loop.anchor[0]
        self._offset = np.asarray(self.loop.spec.arms[0].offset)
        self._head = np.array([0.0, 0.0, self.head_height])
        self._targets = self._home.copy()
        self._curls = np.zeros(2)
        # the loop's targets are in its robot's own frame (its model stands at its origin) and
        # the task's positions in the world's: where this robot stands turns one into the other
        # (the identity for a scene's first robot)
        self.index = int(getattr(self.loop.backend, "index", 0))
        self._base = self.run.backend.world.placements[self.index].pose()
        self._eye = self._eye_point()
        #: where the operator looks between objects: over the middle of the (raised) table
        self._rest_look = self._local(np.array([0.5, 0.0, 0.9]) + self.run.shift)
        self._look = self._gaze = self._rest_look
        self._gaze_t: float | None = None
        if not 0.0 <= self.look_lag <= 5.0:
            raise ValueError(f"look_lag {self.look_lag} s must be within 0..5")
        if self.hold_look and self.look_lag:
            raise ValueError("a held look has no lag: give hold_look or look_lag, not both")

    def _eye_point(self) -> np.ndarray:
        """Where the robot's camera turns about, in its own frame: the anchor of its last neck
        joint (the camera itself for a robot without a neck). The operator aims its look from
        there, so that what it looks at is in the middle of the robot's view, as a person
        looking through the robot's eyes would have it. (From the operator's own head, 1.6 m
        up at the robot's origin, the real H1's camera, 1.78 m up and 14 cm forward, looked
        15 degrees over a can on the table: the can sat at the bottom edge of the image, and the
        hand closing on it below the edge.)"""
        m, prefix = self.run.backend.model, robot_prefix(self.index)
        d = mujoco.MjData(m)
        d.qpos[:] = self.run.backend.data.qpos
        mujoco.mj_kinematics(m, d)
        neck = self.loop.spec.neck
        if neck.joints:
            p = d.xanchor[m.joint(prefix + neck.joints[-1]).id]
        else:
            p = d.site_xpos[m.site(prefix + neck.camera_site).id]
        return self._local(np.array(p, dtype=float))

    @property
    def n_parts(self) -> int:
        """Parts of the plan for one object (``parts`` unless the grasp says otherwise)."""
        return self.parts

    @property
    def planned(self) -> int:
        """How many parts of the current object's plan are planned so far."""
        return self._part

    def plans_next(self, t: float) -> bool:
        """The call at ``t`` plans the next part of the current object's plan (the plan so far
        is over): the moment to look at the scene as the operator is about to."""
        return self._planned_for == self.run.current and 0 < self._part < self.n_parts and self._over(t)

    def _local(self, p: np.ndarray) -> np.ndarray:
        """A world point (3,) in this robot's frame, where its loop's targets are."""
        R, o = self._base[:3, :3], self._base[:3, 3]
        return R.T @ (np.asarray(p, dtype=float) - o)

    def _plan_part(self, t: float, part: int) -> list[_Phase]:
        """The phases of part ``part`` of the current object's plan, from time ``t``."""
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

    def _over(self, t: float) -> bool:
        """The plan so far is over."""
        return bool(self._plan) and t >= max(sg.t1 for sg in self._plan)

    def __call__(self, t: float) -> OperatorInput:
        if self.run.done:
            return self._ending(t)
        if self._planned_for != self.run.current:  # a new object: plan it from its first part
            self._planned_for, self._part, self._plan = self.run.current, 0, []
        if self._part == 0 or (self._part < self.n_parts and self._over(t)):
            self._append(t, self._plan_part(t, self._part))
            self._part += 1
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

    def take_over(self, T_ee: np.ndarray) -> None:
        """Take over a robot mid-object (a correction, :mod:`studio.corrections`): the hands
        start from ``T_ee`` (2, 4, 4), where the robot's end effectors are in its frame, open,
        and the object in play is planned afresh from its first part at the next call's time."""
        self._targets = np.array(T_ee, dtype=float).copy()
        self._curls = np.zeros(2)
        self._planned_for, self._part, self._plan = -1, 0, []

    def finished_plan(self, t: float) -> bool:
        """The current object's plan is over, every part of it (the task then judges it and
        brings the next)."""
        return self._planned_for == self.run.current and self._part >= self.n_parts and self._over(t)

    def _ending(self, t: float) -> OperatorInput:
        """Both hands open, palms up, held: the ending gesture."""
        T = self._home.copy()
        for k in range(2):
            T[k, :3, :3] = rot("x", math.pi)  # back of the hand down
        return self._input(t, T, np.zeros(2))

    def _follow(self, t: float) -> np.ndarray:
        """Where the gaze is at ``t``: the point looked at, or on its way there from where it
        was (``look_lag``; it starts on the rest look); the rest look itself with ``hold_look``."""
        if self.hold_look:
            self._gaze = self._rest_look.copy()
        elif self.look_lag <= 0.0:
            self._gaze = np.asarray(self._look, dtype=float).copy()
        else:
            dt = 0.0 if self._gaze_t is None else max(0.0, t - self._gaze_t)
            k = 1.0 - math.exp(-dt / self.look_lag)
            self._gaze = self._gaze + k * (self._look - self._gaze)
        self._gaze_t = t
        return self._gaze

    def _input(self, t: float, T_ee: np.ndarray, curls: np.ndarray) -> OperatorInput:
        d = self._follow(t) - self._eye
        yaw = math.atan2(d[1], d[0])
        pitch = math.atan2(-d[2], math.hypot(d[0], d[1]))
        head = pose(rot("z", yaw) @ rot("y", pitch), self._head)
        hands = []
        for k, side in enumerate(SIDES):
            W = T_ee[k].copy()
            W[:3, 3] = self._head + W[:3, 3] - self._anchor - self._offset  # the wrist mapping, inverted
            curl, pinch = self.grasp.curl_pinch(float(curls[k]))
            hands.append(hand_input(side, W, curl=curl, pinch=pinch))
        self.seq += 1
        return OperatorInput(robot_to_xr(head), (hands[0], hands[1]), t, self.seq, "scripted")


@dataclass
class CanSortingOperator(PlannedOperator):
    """Sorts the cans of a :class:`TaskRun`, one at a time, then makes the ending gesture.

    With ``miss`` (m) the operator misses on purpose, half of its grasps, and corrects: the hand
    comes in to a point short of the can (along its way in, by ``miss`` / 2 to ``miss``; forward
    or back and up or down by up to ``miss`` / 2 and ``miss`` / 4), stops there, then moves in
    to the grasp and closes. Demonstrations made so show a hand that stops beside its can and
    goes the rest of the way, which clean ones never do (the data-side remedy for compounding
    errors of DART, Laskey et al. 2017). ``rng`` draws the misses (seed it from the episode's
    seed for a collection that repeats).
    """

    grasp: Grasp
    miss: float = field(default=0.0, kw_only=True)
    rng: np.random.Generator | None = field(default=None, kw_only=True)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (0.0 <= self.miss <= MAX_MISS):
            raise ValueError(f"miss {self.miss} m must be within 0..{MAX_MISS}")
        if self.rng is None:
            self.rng = np.random.default_rng()

    def _missed(self, side: int, hold: np.ndarray) -> np.ndarray | None:
        """Where this grasp's hand stops short of ``hold``, or None (no miss this time)."""
        assert self.rng is not None
        if not self.miss or self.rng.random() < 0.5:
            return None
        way = self.grasp.out(side)
        way = way / max(float(np.linalg.norm(way)), 1e-9)
        m = self.miss
        across = np.array([self.rng.uniform(-m / 2, m / 2), 0.0, self.rng.uniform(-m / 4, m / 4)])
        if abs(way[0]) > 0.5:  # coming in from behind: the error across is sideways
            across = across[[1, 0, 2]]
        return hold + self.rng.uniform(m / 2, m) * way + across

    def _plan_part(self, t: float, part: int) -> list[_Phase]:
        name, kind = self.run.current_object()  # type: ignore[misc]
        bin_c = self.run.region_pos(self.run.target())  # type: ignore[arg-type]
        side = 0 if bin_c[1] > 0 else 1
        s = 1.0 if side == 0 else -1.0
        can = self.run.position(name)
        g = self.grasp
        R, off = g.hold(side)
        beside = can - off + g.out(side)
        hold = can - off
        lift = hold + np.array([0.0, 0.0, 0.16])
        # drop each can of a bin on its own spot, so that they do not pile up
        n_in = sum(1 for r in self.run.results[:-1] if r.kind == kind)
        sx, sy = (a * b for a, b in zip(_SPOTS[n_in % len(_SPOTS)], g.spread, strict=True))
        # a short drop (cans stay in); the hand holds a can a little behind the planned point
        # (by default 4 cm over the walls, 4 cm from the bin's centre toward the middle)
        over_bin = bin_c + np.array([g.drop[0] + sx, sy - s * g.drop[1], g.drop[2]]) - off
        home = self._home[side]
        steps: list[_Step] = [
            (1.4, beside + np.array([0.0, 0.0, g.above]), R, 0.0, can),
            (0.9, beside, R, 0.0, can),
        ]
        short = self._missed(side, hold)
        if short is not None:  # in to a point short of the can, a look, then the rest of the way
            steps += [(0.7, short, R, 0.0, can), (0.3, short, R, 0.0, can), (0.5, hold, R, 0.0, can)]
        else:
            steps.append((0.7, hold, R, 0.0, can))
        steps += [
            (0.8, hold, R, g.closure, can),
            (0.9, lift, R, g.closure, can),
            (1.6, over_bin, R, g.closure, bin_c),
            (0.7, over_bin, R, 0.0, bin_c),
            (0.6, over_bin + np.array([0.0, 0.0, 0.12]), R, 0.0, bin_c),  # up and out before going back
            # back at that height, clear of cans left high in the bin, then down to the rest pose
            (0.8, np.r_[home[:2, 3], over_bin[2] + 0.12], home[:3, :3], 0.0, self._rest_look),
            (0.6, home[:3, 3], home[:3, :3], 0.0, self._rest_look),
        ]
        return _one_hand(side, steps)


@dataclass
class UnloadingOperator(PlannedOperator):
    """Unloads the tubes of a :class:`TaskRun`: the giving hand (the task's ``hand_over[0]``)
    comes down beside the tube, closes, pulls it up and carries it, turning palm up, to the
    hand-over point in front of the chest; the other hand comes up under its free end and
    closes, the giver opens and goes home; the receiver turns the tube upright over its spot,
    sets it down, opens, and goes home. Then the ending gesture.

    A person looks again before each part: the hand-over goes to where the tube really lies in
    the giving hand, and the setting down from where it sits in the receiving one.
    """

    parts: ClassVar[int] = 4
    grasp_type: ClassVar[type[Grasp] | type[HandoverGrasp] | type[ClothGrasp]] = HandoverGrasp

    grasp: HandoverGrasp

    @property
    def giver(self) -> str:
        return self.run.spec.hand_over[0]

    def _plan_part(self, t: float, part: int) -> list[_Phase]:
        name, _ = self.run.current_object()  # type: ignore[misc]
        m = self.run.backend.model
        g = self.grasp
        give = SIDES.index(self.giver)
        recv = 1 - give
        out = (1.0, -1.0)  # +y for the left hand, -y for the right: away from the middle
        mirror = np.array([1.0, 1.0 if self.giver == "right" else -1.0, 1.0])
        take, receive = mirror * np.asarray(g.take), mirror * np.asarray(g.receive)
        tube = self.run.position(name)
        axis = self.run.axis(name)
        half, radius = self.run.half_height(name), float(m.geom(name).size[0])
        R = [rot("x", -out[k] * math.pi / 2) for k in range(2)]  # palm toward the middle
        up_R = rot("x", math.pi)  # palm up
        side_g = np.array([0.0, out[give] * g.approach, 0.0])
        side_r = np.array([0.0, out[recv] * g.approach, 0.0])
        up = np.array([0.0, 0.0, 1.0])
        home = self._home
        C = g.closure
        if part == 0:  # take it out and carry it, turning palm up, to the hand-over point
            hold = tube + take
            point = np.asarray(g.point) + self.run.shift
            # where the tube will lie: turned with the hand, from its free end inward
            turn = up_R @ R[give].T
            at_point = point + turn @ take
            free = turn @ np.array([0.0, 0.0, -1.0])  # the tube's lower end, seen from its centre
            held = point + free * (half - g.inset) + receive
            return [
                (1.4, {give: (hold + side_g + g.above * up, R[give], 0.0)}, tube),
                (0.9, {give: (hold + side_g, R[give], 0.0)}, tube),
                (0.6, {give: (hold, R[give], 0.0)}, tube),
                (0.7, {give: (hold, R[give], C)}, tube),
                (1.0, {give: (hold + g.lift * up, R[give], C)}, tube + g.lift * up),
                (1.6, {give: (at_point, up_R, C), recv: (held - g.approach * up, up_R, 0.0)}, point),
            ]
        if part == 1:  # the receiver takes the free end where it is; the giver lets go
            at = self._targets[give].copy()
            if axis @ (tube - at[:3, 3]) < 0:
                axis = -axis  # from the giving hand toward the free end
            held = tube + axis * (half - g.inset) + receive
            return [
                (0.5, {recv: (held - g.approach * up, up_R, 0.0)}, tube),
                (0.7, {recv: (held, up_R, 0.0)}, tube),
                (0.7, {recv: (held, up_R, C)}, tube),
                (0.6, {give: (at[:3, 3], at[:3, :3], 0.0)}, tube),
                (0.6, {give: (at[:3, 3] - g.approach * up, at[:3, :3], 0.0)}, tube),
            ]
        spot = self.run.region_pos(self.run.target())  # type: ignore[arg-type]
        if part == 2:  # the giver goes home; the receiver turns the tube upright over the spot
            T = self._targets[recv]
            grip = T[:3, :3].T @ (tube - T[:3, 3])  # the tube's centre in the hand's frame
            over = spot + up * (half + 0.10) - R[recv] @ grip
            return [
                (
                    1.6,
                    {give: (home[give][:3, 3], home[give][:3, :3], 0.0), recv: (over, R[recv], C)},
                    spot,
                ),
            ]
        # set it down upright on the spot, let go, and go home
        # from the tube's centre down to its lowest point, however it leans in the hand
        below = half * abs(axis[2]) + radius * math.sqrt(max(0.0, 1.0 - axis[2] ** 2))
        grip = self._targets[recv][:3, 3] - tube  # where the hand holds it
        placed = spot + up * (below + g.drop) + grip
        return [
            (1.0, {recv: (placed, R[recv], C)}, spot),
            (0.6, {recv: (placed, R[recv], 0.0)}, spot),
            (0.6, {recv: (placed + side_r, R[recv], 0.0)}, spot),
            (0.5, {recv: (placed + side_r + 0.06 * up, R[recv], 0.0)}, spot),
            (1.2, {recv: (home[recv][:3, 3], home[recv][:3, :3], 0.0)}, self._rest_look),
        ]


@dataclass
class CanInsertionOperator(PlannedOperator):
    """Inserts the cans of a :class:`TaskRun` into their slots, one at a time, held in a
    thumb-index pinch; then makes the ending gesture.

    The plan has two parts. The first takes the can (beside it, in, pinch, lift) and holds still a
    moment; the second starts from where the can then sits in the hand, so that the can, not the
    hand, goes over its slot: the fit leaves 1 cm on each side, more than a pinch holds exactly.
    The hand on the slot's side does the work (the middle column's: the can's side).

    Where the grasp says so (data: ``upright``, ``aim``), the hand first turns round the can so
    that a can leaning in the pinch hangs upright, and the carry, the look over the slot, the
    lowering and a second look are parts of their own, each from where the can's bottom then is:
    an arm at the edge of its reach (the real H1's over the back row) does not go quite where it
    is sent, and a can 1 cm off catches its bottom on a wall.
    """

    parts: ClassVar[int] = 2

    grasp: Grasp
    over: float = 0.09  # the can's bottom above its slot's floor as it arrives (m), over the walls
    _height: float = field(default=0.0, kw_only=True)  # where the can's bottom is aimed, over the floor

    def _steps(self) -> tuple[str, ...]:
        """The plan's parts, in order: the pick, then carry, lower and let go at once; or, aiming,
        each part from where the can then is."""
        if self.grasp.aim:
            return ("pick", "carry", "aim", "lower", "aim", "release")
        return ("pick", "place")

    @property
    def n_parts(self) -> int:
        return len(self._steps())

    def _plan_part(self, t: float, part: int) -> list[_Phase]:
        name, _ = self.run.current_object()  # type: ignore[misc]
        slot = self.run.region_pos(self.run.target())  # type: ignore[arg-type]
        can = self.run.position(name)
        if part == 0:
            self._side = self._hand_for(slot, can)
        side = self._side
        s = 1.0 if side == 0 else -1.0
        g = self.grasp
        C = g.closure
        off = np.array([g.offset[0], s * g.offset[1], g.offset[2]])
        # palm toward the can, fingers forward; thumb up from the outer side, down from the inner
        R, off = g.tilted(rot("x", (1.0 if g.style == "inside" else -1.0) * s * math.pi / 2), off)
        if part == 0:
            hold = can - off
            # the open thumb hangs below the index: come in from behind the can, not from its side
            out = np.array(
                [g.approach, 0.0, 0.0]
                if g.style == "inside"
                else [0.0, math.copysign(g.approach, off[1]), 0.0]
            )
            beside = hold - out
            lifted = hold + np.array([0.0, 0.0, g.lift])
            return _one_hand(
                side,
                [
                    (1.4, beside + np.array([0.0, 0.0, g.above]), R, 0.0, can),
                    (0.9, beside, R, 0.0, can),
                    (0.7, hold, R, 0.0, can),
                    (0.8, hold, R, C, can),
                    (0.9, lifted, R, C, can),
                    (0.3, lifted, R, C, can),  # still: see where the can sits in the hand
                ],
            )
        step = self._steps()[part]
        # aiming, the hand goes on from where it is (an arm at the edge of its reach lags where
        # it was sent, and a target run on past its reach would shake the can loose); else from
        # where it was sent (the can's place in the hand is measured from there)
        T = self._ee(side) if g.aim else self._targets[side]
        h = self.run.half_height(name)
        a = self.run.axis(name)
        bottom = can - h * a  # the middle of the can's bottom, which goes in first
        F = self._straighten(a)
        if step in ("carry", "place"):
            # the hand's target that puts the can's centre at p: p minus where the can sits in the
            # hand (turned upright with it)
            in_hand = F @ (can - T[:3, 3])
            RF = F @ (T[:3, :3] if g.aim else R)
            above = slot + np.array([0.0, 0.0, self.over + h]) - in_hand
            self._height = self.over
            if step == "carry":  # and still: see where the can is now
                return _one_hand(side, [(1.6, above, RF, C, slot), (0.3, above, RF, C, slot)])
            down = slot + np.array([0.0, 0.0, g.release + h]) - in_hand
            return _one_hand(
                side, [(1.6, above, RF, C, slot), (0.9, down, RF, C, slot), *self._let_go(down, RF, slot)]
            )
        if step == "release":
            return _one_hand(side, self._let_go(T[:3, 3], T[:3, :3], slot))
        if step == "lower":
            self._height = g.release
        # the hand moves by what is left between the can's bottom and the slot's middle at the
        # height aimed at, turning round the bottom to stand the can upright again; then still
        miss = slot + np.array([0.0, 0.0, self._height]) - bottom
        moved = bottom + F @ (T[:3, 3] - bottom) + miss
        RF = F @ T[:3, :3]
        return _one_hand(
            side, [(0.9 if step == "lower" else 0.6, moved, RF, C, slot), (0.3, moved, RF, C, slot)]
        )

    def _straighten(self, axis: np.ndarray) -> np.ndarray:
        """The turn (3, 3) that takes ``upright`` of the way from the can's ``axis`` to the vertical
        (the identity for a grasp that leaves the can as it hangs)."""
        turn = np.cross(axis, np.array([0.0, 0.0, 1.0]))
        n = float(np.linalg.norm(turn))
        if not self.grasp.upright or n < 1e-9:
            return np.eye(3)
        return pin.exp3(turn / n * self.grasp.upright * math.atan2(n, float(axis[2])))

    def _ee(self, side: int) -> np.ndarray:
        """Where hand ``side``'s end-effector is now (4, 4), world, as the simulator has it."""
        m, d = self.run.backend.model, self.run.backend.data
        site = m.site(self.loop.spec.arms[side].ee_site).id
        return pose(d.site_xmat[site].reshape(3, 3).copy(), d.site_xpos[site].copy())

    def _let_go(self, p: np.ndarray, R: np.ndarray, slot: np.ndarray) -> list[_Step]:
        """Open the hand at ``p``, rise out and go home."""
        home = self._home[self._side]
        return [
            (0.6, p, R, 0.0, slot),  # let go
            (0.6, p + np.array([0.0, 0.0, 0.12]), R, 0.0, slot),  # up and out before going back
            (1.2, home[:3, 3], home[:3, :3], 0.0, self._rest_look),
        ]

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


@dataclass(frozen=True)
class PassGrasp(Grasp):
    """How one robot of a two-robot hand-over holds the can (a :class:`Grasp`, its offsets in the
    robot's own frame), and where the can is handed over: its centre there (m, world, shared by
    both robots: the task's ``[grasp]`` ``point``). ``lift``: how far the receiver raises the can
    before carrying it off (m); ``drop``: (0, 0, z), the can's bottom over the table where it
    is let go (m)."""

    point: tuple[float, float, float] = (0.55, 0.0, 1.12)
    lift: float = 0.04
    drop: tuple[float, float, float] = (0.0, 0.0, 0.006)


@dataclass
class HandoverOperator(PlannedOperator):
    """One of the two operators of a hand-over between two robots (the task's ``hand_over``:
    from one robot's hand to another's), by the robot its loop drives: the giver takes the can
    from the table with its hand, lifts it and holds it out at the hand-over ``point``; the
    taker reaches in from its side and closes on it; the giver opens and withdraws; the taker
    carries the can to its target, sets it down, opens and withdraws; then both make the ending
    gesture.

    The two are kept in step by the simulated time they share, not by talking: each part has a
    fixed slot (:attr:`schedule`), the same for both, counted from when the can appeared, and a
    part begins only once the slot before it is over, so the taker reaches in only once the
    giver holds still, and looks (as a person does) at where the can then really is. The
    robot not working in a part holds still.
    """

    #: each part's slot (s), the same for both robots: pick (the giver's), grip (the taker's),
    #: release (the giver's), place (the taker's)
    schedule: ClassVar[tuple[float, ...]] = (7.4, 4.4, 3.2, 6.8)
    parts: ClassVar[int] = len(schedule)
    grasp_type: ClassVar[type[Grasp] | type[HandoverGrasp] | type[ClothGrasp]] = PassGrasp

    grasp: PassGrasp
    _begin: float = field(default=0.0, kw_only=True)

    @property
    def hand(self) -> str:
        """This robot's hand in the hand-over (its side), giving or taking."""
        for h in self.run.spec.hand_over:
            prefix, _, side = h.rpartition("/")
            if (prefix + "/" if prefix else "") == self._prefix:
                return side
        raise ValueError(f"robot {self.index} has no hand in the hand-over {self.run.spec.hand_over}")

    @property
    def _prefix(self) -> str:
        return str(getattr(self.loop.backend, "prefix", ""))

    @property
    def giving(self) -> bool:
        return self.run.spec.hand_over[0] == self._prefix + self.hand

    def _over(self, t: float) -> bool:
        """The slot of the part last planned is over (both robots count the same slots)."""
        return bool(self._plan) and t >= self._begin + float(np.sum(self.schedule[: self._part]))

    def _plan_part(self, t: float, part: int) -> list[_Phase]:
        if part == 0:
            self._begin = t
        name, _ = self.run.current_object()  # type: ignore[misc]
        side = SIDES.index(self.hand)
        phases = (self._give if self.giving else self._take)(part, side, self._local(self.run.position(name)))
        if not phases:  # not this robot's part: hold still where it is
            T = self._targets[side]
            look = self._local(self.run.position(name))
            phases = [(0.3, {side: (T[:3, 3].copy(), T[:3, :3].copy(), float(self._curls[side]))}, look)]
        if sum(dur for dur, _, _ in phases) > self.schedule[part] + 1e-9:
            raise ValueError(f"hand-over part {part} runs past its slot of {self.schedule[part]} s")
        return phases

    def _give(self, part: int, side: int, can: np.ndarray) -> list[_Phase]:
        g, C = self.grasp, self.grasp.closure
        R, off = self.grasp.hold(side)
        up = np.array([0.0, 0.0, 1.0])
        point = self._local(np.asarray(g.point) + self.run.shift)
        home = self._home[side]
        if part == 0:  # down beside the can, in, close, lift and hold it out at the point
            hold = can - off
            beside = hold + self.grasp.out(side)
            return _one_hand(
                side,
                [
                    (1.4, beside + g.above * up, R, 0.0, can),
                    (0.9, beside, R, 0.0, can),
                    (0.7, hold, R, 0.0, can),
                    (0.8, hold, R, C, can),
                    (0.9, hold + 0.10 * up, R, C, can),
                    (1.8, point - off, R, C, point),
                    (0.6, point - off, R, C, point),  # still: the other hand comes
                ],
            )
        if part == 2:  # open, out the way the hand came in, and home
            T = self._targets[side]
            at = T[:3, 3].copy()
            return _one_hand(
                side,
                [
                    (0.8, at, T[:3, :3], 0.0, can),  # open where it is: moving, it drags the can
                    # out the way it came in (sideways, along the open fingers), then up and back:
                    # backing off first, fingertips round the can's far side pull it out of the jaws
                    (0.6, at + self.grasp.out(side), T[:3, :3], 0.0, can),
                    (0.5, at + self.grasp.out(side) + g.approach * (up - T[:3, 0]), T[:3, :3], 0.0, can),
                    (1.2, home[:3, 3], home[:3, :3], 0.0, self._rest_look),
                ],
            )
        return []

    def _take(self, part: int, side: int, can: np.ndarray) -> list[_Phase]:
        g, C = self.grasp, self.grasp.closure
        R, off = self.grasp.hold(side)
        up = np.array([0.0, 0.0, 1.0])
        home = self._home[side]
        if part == 0:  # look at the can being picked, the hand at rest
            return _one_hand(side, [(1.0, home[:3, 3], home[:3, :3], 0.0, can)])
        if part == 1:  # in from its side to where the can is held out, and close on it
            hold = can - off
            out = hold + self.grasp.out(side)
            return _one_hand(
                side,
                [
                    # from a little below: the giver's lowest finger is just above the jaws
                    (1.6, out - 0.03 * up, R, 0.0, can),
                    (0.8, out, R, 0.0, can),
                    (0.8, hold, R, 0.0, can),
                    (0.9, hold, R, C, can),
                ],
            )
        if part == 3:  # up a little, over the target, down, open, back out and home
            T = self._targets[side]
            target = self._local(self.run.region_pos(self.run.target()))  # type: ignore[arg-type]
            name, _ = self.run.current_object()  # type: ignore[misc]
            grip = T[:3, 3] - can  # where the hand holds it (from the can's centre)
            h = self.run.half_height(name)
            placed = target + np.array([0.0, 0.0, h + g.drop[2]]) + grip
            over = placed + 0.08 * up
            back = placed + 2.0 * self.grasp.out(side)
            return _one_hand(
                side,
                [
                    (0.6, T[:3, 3] + g.lift * up, R, C, target),
                    (1.6, over, R, C, target),
                    (0.9, placed, R, C, target),
                    (0.7, placed, R, 0.0, target),
                    # back out until the jaws are clear of the can, up, and home above it (the
                    # jaws reach far ahead of the wrist: going straight home sweeps the can over)
                    (0.7, back, R, 0.0, target),
                    (0.5, back + 0.16 * up, R, 0.0, target),
                    (0.8, np.r_[home[:2, 3], back[2] + 0.16], home[:3, :3], 0.0, self._rest_look),
                    (0.6, home[:3, 3], home[:3, :3], 0.0, self._rest_look),
                ],
            )
        return []


@dataclass
class FoldingOperator(PlannedOperator):
    """Folds the towel of a cloth :class:`TaskRun` with both hands, each on its side (the left
    hand the towel's left corners, the right hand the mirror of it), then makes the ending gesture.

    The plan is in parts, each planned from where the towel then lies (a person looks before
    each): pinch two points of the towel and lift them round the fold's line (``lift``: a half
    circle about the line, so that the carried cloth never drags the line along); bring them down
    over the points they are to land on (``carry``); look where each held point hangs and move
    each hand by what is left between it and its target, the two hands apart (``aim``, as a
    person corrects a fold before letting go); lower, let go and rise (``release``). The first
    fold takes the far corners to the near corners, aimed twice; ``move`` presses closed
    fingertips onto the folded towel by its near corners and slides each corner to the table's
    edge; the second fold takes the near corners of the folded towel (both layers) over to the
    fold's ends, away from the robot (toward it, the towel would go over the table's edge),
    aimed ``aims_again`` times (none by default), its fingers turned the grasp's ``yaw`` inward
    (the real H1's hands reach its hover only so). With the
    grasp's ``slides`` the move looks again and slides once more; with its ``hold`` the second
    fold turns one corner at a time (``corner``, the left first) while the other hand's closed
    fingertips press the towel down by its own target.
    """

    #: the plan's parts, in order (with one "move"; ``slides`` repeats it); the fold's points:
    #: (held, target) per fold, (left, right) each
    steps: ClassVar[tuple[str, ...]] = (
        "lift", "carry", "aim", "aim", "release", "move", "lift", "carry", "release",
    )  # fmt: skip
    folds: ClassVar[tuple[tuple[tuple[str, str], tuple[str, str]], ...]] = (
        (("far_left", "far_right"), ("near_left", "near_right")),
        (("near_left", "near_right"), ("mid_left", "mid_right")),
    )
    parts: ClassVar[int] = len(steps)
    grasp_type: ClassVar[type[Grasp] | type[HandoverGrasp] | type[ClothGrasp]] = ClothGrasp

    grasp: ClothGrasp
    _uv: tuple[np.ndarray, np.ndarray] = field(default=(np.eye(3)[0], np.eye(3)[1]), kw_only=True)
    _toward: float = field(default=1.0, kw_only=True)  # +1: the fold carries toward the robot (-u)

    def _steps(self) -> tuple[str, ...]:
        """The plan's parts, in order: :attr:`steps` with its move made ``slides`` times."""
        k = self.steps.index("move")
        if self.grasp.hold:  # the second fold one corner at a time, the other hand holding
            return (*self.steps[:k], *("move",) * self.grasp.slides, "corner", "corner")
        after = self.steps[k + 1 :]
        c = after.index("carry") + 1
        after = (*after[:c], *("aim",) * self.grasp.aims_again, *after[c:])
        return (*self.steps[:k], *("move",) * self.grasp.slides, *after)

    @property
    def n_parts(self) -> int:
        return len(self._steps())

    @property
    def part_names(self) -> tuple[str, ...]:
        """The plan's parts, in order, as :meth:`_plan_part` names them."""
        return self._steps()

    def _second(self, part: int) -> bool:
        """Part ``part`` belongs to the second fold (it comes after the move)."""
        steps = self._steps()
        return part > len(steps) - 1 - steps[::-1].index("move")

    def _fold(self) -> tuple[tuple[str, str], tuple[str, str]]:
        """The current fold's held points and their targets (the second once the towel has moved)."""
        return self.folds[int(self._part >= self._steps().index("move"))]

    def _frame(self) -> tuple[np.ndarray, np.ndarray]:
        """The towel's x (from its near corners to its far side: the far corners, once folded the
        fold's ends) and y (right to left) directions (3,) as it lies now (looked at before a fold
        and the move, and kept through it: held points in the air say little about how it lies)."""
        p = self.run.cloth_point
        folded = self._part >= self._steps().index("move")
        far = ("mid_left", "mid_right") if folded else ("far_left", "far_right")
        u = p(far[0]) + p(far[1]) - p("near_left") - p("near_right")
        u[2] = 0.0
        u /= np.linalg.norm(u)
        return u, np.array([-u[1], u[0], 0.0])

    def _turned(self, k: int, u: np.ndarray, v: np.ndarray, pitch: float) -> np.ndarray:
        """Hand ``k``'s orientation over the towel: palm down, the fingers along ``u`` tilted
        ``pitch`` (deg) down and turned the current fold's ``yaw`` inward (the left hand's toward
        -v, the right's toward +v)."""
        s = 1.0 if k == 0 else -1.0
        yaw = -s * math.radians(self.grasp.yaw[int(self._second(self._part))])
        return np.column_stack([u, v, np.cross(u, v)]) @ rot("z", yaw) @ rot("y", math.radians(pitch))

    def _pose(
        self, k: int, corner: np.ndarray, into: float, u: np.ndarray, v: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Hand ``k``'s end-effector position and orientation that put its pinch point ``inset``
        from ``corner`` (``into``: +1 when the towel lies toward +u of it, -1 toward -u)."""
        g = self.grasp
        s = 1.0 if k == 0 else -1.0  # the towel lies toward -v of a left corner, +v of a right one
        R = self._turned(k, u, v, g.pitch)
        # the towel folded once is half as deep: the second fold holds nearer the edge
        back = g.inset_again if self._second(self._part) else g.inset[0]
        pinch = corner + into * back * u - s * g.inset[1] * v - np.array([0.0, 0.0, g.press])
        off = np.array([g.offset[0], s * g.offset[1], g.offset[2]])
        return pinch - R @ off, R

    def _pinch(self, corners: list[np.ndarray], into: float, look: np.ndarray) -> list[_Phase]:
        """Both hands down onto the towel at ``corners`` (left, right), pressing, and closed."""
        u, v = self._uv
        C = self.grasp.closure
        up = np.array([0.0, 0.0, self.grasp.above])
        at = [self._pose(k, corners[k], into, u, v) for k in range(2)]
        return [
            (1.6, {k: (at[k][0] + up, at[k][1], 0.0) for k in range(2)}, look),
            (0.9, {k: (at[k][0], at[k][1], 0.0) for k in range(2)}, look),
            (0.9, {k: (at[k][0], at[k][1], C) for k in range(2)}, look),
        ]

    def _held(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Where each hand's plan so far ends (position, orientation)."""
        return [(self._targets[k][:3, 3].copy(), self._targets[k][:3, :3].copy()) for k in range(2)]

    def _corner(
        self, part: int, at: list[tuple[np.ndarray, np.ndarray]], hover: np.ndarray, look: np.ndarray
    ) -> list[_Phase]:
        """One hand folds its corner (held point) over to its target while the other presses its
        closed fingertips onto the towel between the fold's line and its own target, holding the
        towel (and, for the second corner, the flap just laid) in place: the left corner first."""
        g, C, w = self.grasp, self.grasp.closure, self._toward
        u, v = self._uv
        p = self.run.cloth_point
        (held, to) = self._fold()
        k = self._steps().index("corner")
        k = part - k  # 0: the left hand folds, 1: the right
        o = 1 - k
        up = np.array([0.0, 0.0, g.above])
        # the holding hand: its fingertips as far in from its target as a pinch is from a corner
        spot = p(to[o]) + w * g.inset[0] * u
        press, Ro = self._pose(o, spot - w * g.inset_again * u, w, u, v)
        a, Rk = self._pose(k, p(held[k]), -w, u, v)
        half = 0.5 * float(np.linalg.norm((at[k][0] - a)[:2]))
        top = 0.5 * (a + at[k][0] + hover) + np.array([0.0, 0.0, g.arc[1] * half])
        down = at[k][0] + hover - np.array([0.0, 0.0, g.hover - g.drop])
        along, out, rise = g.let_go[1]
        s = 1.0 if k == 0 else -1.0
        opened = down - w * along * u + s * out * v + np.array([0.0, 0.0, rise])
        phases: list[_Phase] = [
            (1.6, {o: (press + up, Ro, C)}, look),
            (0.9, {o: (press, Ro, C)}, look),
            (1.6, {k: (a + up, Rk, 0.0)}, look),
            (0.9, {k: (a, Rk, 0.0)}, look),
            (0.9, {k: (a, Rk, C)}, look),
            (1.6, {k: (top, Rk, C)}, look),
            (1.6, {k: (at[k][0] + hover, Rk, C)}, look),
            (0.5, {k: (down, Rk, C)}, look),
            (g.opening[1], {k: (opened, Rk, 0.0)}, look),
            (0.6, {k: (opened + up, Rk, 0.0)}, look),
            (0.6, {o: (press + up, Ro, C)}, look),
        ]
        if part < self.n_parts - 1:
            return phases
        home = {j: (self._home[j][:3, 3], self._home[j][:3, :3], 0.0) for j in range(2)}
        return [*phases, (1.2, home, self._rest_look), (1.0, home, look)]

    def _plan_part(self, t: float, part: int) -> list[_Phase]:
        p = self.run.cloth_point
        look = self.run.position(self.run.cloth.spec.flex)  # type: ignore[union-attr]
        g = self.grasp
        C = g.closure
        (held, to), step = self._fold(), self._steps()[part]
        if step in ("lift", "move", "corner"):
            self._uv = self._frame()
        u, v = self._uv
        if step in ("lift", "corner"):  # which way the fold goes: toward the robot (-u) or away from it
            self._toward = 1.0 if float((p(held[0]) + p(held[1]) - p(to[0]) - p(to[1])) @ u) > 0 else -1.0
        w = self._toward
        # where each hand lets go: its held point over its target, past it by the overshoot
        past = g.overshoot[int(self._second(part))]
        at = [self._pose(k, p(to[k]) - w * past * u, w, u, v) for k in range(2)]
        hover = np.array([0.0, 0.0, g.press + g.hover])
        if step == "lift":  # pinch the held points, lift them over the fold's line
            phases = self._pinch([p(held[0]), p(held[1])], -w, look)
            # a fold turns the held cloth over about the line halfway to where it lands: the pinch
            # goes round it (up to above the line, as high as the line is far), never farther
            # from it than the cloth between them, which would drag the line along
            top = {}
            for k in range(2):
                a, R = phases[-1][1][k][0], phases[-1][1][k][1]
                half = 0.5 * float(np.linalg.norm((at[k][0] - a)[:2]))
                rise = g.arc[int(self._second(part))] * half
                top[k] = (0.5 * (a + at[k][0] + hover) + np.array([0.0, 0.0, rise]), R, C)
            return [*phases, (1.6, top, look)]
        if step == "corner":
            return self._corner(part, at, hover, look)
        if step == "carry":  # down to the target
            return [(1.6, {k: (at[k][0] + hover, at[k][1], C) for k in range(2)}, look)]
        hands = self._held()
        if step == "aim":  # each hand moves by what is left between its held point and its target
            e = [p(to[k]) - p(held[k]) for k in range(2)]
            moves = {k: (hands[k][0] + np.array([e[k][0], e[k][1], 0.0]), hands[k][1], C) for k in range(2)}
            return [(0.6, moves, look), (0.3, moves, look)]
        up = np.array([0.0, 0.0, g.above])
        if step == "release":  # down to the table, let go and rise; after the second fold, go home
            down = [hands[k][0] - np.array([0.0, 0.0, g.hover - g.drop]) for k in range(2)]
            # while the fingers open, each hand moves along the way the fold went, outward (away
            # from the towel's middle) and up: an opening finger sweeps the cloth it lets go of
            second = int(self._second(part))
            along, out, rise = g.let_go[second]
            opened = [
                down[k] - w * along * u + (1.0 if k == 0 else -1.0) * out * v + np.array([0.0, 0.0, rise])
                for k in range(2)
            ]
            turned = [hands[k][1] for k in range(2)]
            if g.turn_up[second]:  # the fingers turn up about the pinch point: the wrist goes round it
                turned = [self._turned(k, u, v, g.pitch - g.turn_up[second]) for k in range(2)]
                for k in range(2):
                    off = np.array([g.offset[0], (1.0 if k == 0 else -1.0) * g.offset[1], g.offset[2]])
                    opened[k] = opened[k] + (hands[k][1] - turned[k]) @ off
            phases = [
                (0.5, {k: (down[k], hands[k][1], C) for k in range(2)}, look),
                (g.opening[second], {k: (opened[k], turned[k], 0.0) for k in range(2)}, look),
                (0.6, {k: (opened[k] + up, turned[k], 0.0) for k in range(2)}, look),
            ]
            if part < self.n_parts - 1:
                return phases
            home = {k: (self._home[k][:3, 3], self._home[k][:3, :3], 0.0) for k in range(2)}
            # home, and a moment's wait there while the towel settles (as a person looks at it)
            return [*phases, (1.2, home, self._rest_look), (1.0, home, look)]
        # move: thumb and index closed in the air, their tips pressed onto the folded towel by its
        # near corners, slide each corner to the table's edge and rise (a pinch closed on the towel
        # would bunch it up)
        check = next(c for c in self.run.spec.checks.values() if c.edge is not None)
        assert check.edge is not None
        n = np.array([*check.outward, 0.0]) / np.linalg.norm(check.outward)
        near = [p("near_left"), p("near_right")]
        at = [self._pose(k, near[k], 1.0, u, v) for k in range(2)]
        edge = np.array([*check.edge, 0.0])
        if part == self._steps().index("move"):  # each corner's way still to go, to `inside` within the edge
            drag = [float((edge - near[k]) @ n) - g.inside for k in range(2)]
        else:  # a second look: the centroid's way still to go, to `settle` within the edge
            left = float((edge - look) @ n) - g.settle
            if left <= 0.0:  # near enough: leave it be
                return [(0.3, {k: (hands[k][0], hands[k][1], C) for k in range(2)}, look)]
            # the fingertips slip: they slide past where the towel is to stop, as the first slide does
            drag = [left - g.inside, left - g.inside]
        slid = [at[k][0] + drag[k] * n for k in range(2)]
        return [
            (1.6, {k: (at[k][0] + up, at[k][1], C) for k in range(2)}, look),
            (0.9, {k: (at[k][0], at[k][1], C) for k in range(2)}, look),
            (1.2, {k: (slid[k], at[k][1], C) for k in range(2)}, look),
            (0.6, {k: (slid[k] + up, at[k][1], C) for k in range(2)}, look),
        ]


#: The scripted operator for a task's ``operator`` (``task.toml``).
OPERATORS: dict[str, type[PlannedOperator]] = {
    "can_sorting": CanSortingOperator,
    "unloading": UnloadingOperator,
    "insertion": CanInsertionOperator,
    "folding": FoldingOperator,
    "handover": HandoverOperator,
}
