"""Tasks: a scene plus what to do in it, as data (``scenes/<task>/task.toml``).

A task says which objects take part and where they wait, where each appears (seeded random
placement on reset), which region each kind of object must end in, and the sub-stages whose
success it detects from the simulator state. :class:`TaskRun` plays one episode on a backend:
``reset(seed)`` arranges the scene, ``step()`` (between control ticks) detects sub-stage
successes, brings on the next object, and says when the episode is over.

One object is in play at a time (the paper's can sorting: "cans appear one at a time"). Each
stage is judged per object by one of a few detectors (``[success.judge]``): ``lifted`` (risen
clear of where it appeared), ``handed_over`` (held by the receiving hand alone), ``placed`` (at
rest inside its region) and ``released`` (placed, and touched by no hand). Can sorting's
``pick`` and ``place`` are ``lifted`` and ``placed``, can insertion's ``pick`` and ``insert``
too. The episode's rate for a stage is successes over objects. An object appears at a random
point of a square, or in one of a few slots. A kind may give each of its objects its own region
(``targets``, the can insertion's set order of slots, with ``order = "listed"``), and the
stages judged at rest in a region may also ask for the object to stand upright (``upright``).
In a scene of several robots the detectors see every robot's hands, each named by its side after
its robot's prefix (``"left"``, ``"r1/right"``): ``handed_over`` may pass an object from one
robot to another (the handover task), ``released`` counts any robot's hand.

A task with a ``[cloth]`` (towel folding) has one object, a 2-D flex (:mod:`studio.cloth`): one
episode, one towel, laid flat with a seeded shift and turn. Its stages are judged from the flex
vertices by cloth judges, each with its own ``[success.<stage>]`` (:class:`ClothCheck`): ``raised``
(named vertices rose clear of where they lay), ``folded`` (named pairs of vertices lie together,
the towel covers a range of its flat area, let go on the table) and ``at_edge`` (folded so, its
centroid within a band inside a table edge). Folding's stages are lift, fold, move and
fold_again (the paper's second "fold"; stage names are keys, so they cannot repeat), judged in
order (``sequential``): a stage counts only once the one before it has.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import mujoco
import numpy as np

from studio.cloth import Cloth, ClothError, ClothSpec
from studio.errors import StudioError, unknown
from studio.robot import RobotSpec
from studio.sim import SCENES_DIR, MujocoBackend, robot_prefix

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


class TaskError(StudioError):
    """A task definition that does not fit its scene, or an unknown task."""


#: Judges of an object with a free joint (a can, a tube).
JUDGES: tuple[str, ...] = ("lifted", "handed_over", "placed", "released")
#: Judges that read a cloth's vertices (a task with ``[cloth]``); their settings are the stage's
#: own table, ``[success.<stage>]`` (:class:`ClothCheck`).
CLOTH_JUDGES: tuple[str, ...] = ("raised", "folded", "at_edge")
#: Stages judged without a ``[success.judge]`` entry.
DEFAULT_JUDGES: dict[str, str] = {"pick": "lifted", "place": "placed", "insert": "placed"}


@dataclass(frozen=True)
class Kind:
    """A kind of object (a colour of can) and the region it must end in; or, with ``targets``,
    the region of each of its objects (``targets[j]`` for ``objects[j]``)."""

    name: str
    objects: tuple[str, ...]
    target: str
    targets: tuple[str, ...] = ()

    def target_of(self, name: str) -> str:
        return self.targets[self.objects.index(name)] if self.targets else self.target


@dataclass(frozen=True)
class Region:
    """An axis-aligned box around a body's origin (half-extents, m)."""

    body: str
    half: tuple[float, float, float]


@dataclass(frozen=True)
class ClothCheck:
    """What a cloth stage asks (``[success.<stage>]``), m and fractions.

    raised: the ``points`` rose ``height`` above where they lay. folded: each pair of points lies
    together (within ``within``), the cloth covers a ``footprint`` range of its flat area and lies
    on the table let go (every vertex within ``flat`` of the height it lay at, above or below,
    and no hand touching it). at_edge: as folded in
    footprint and flatness, with the centroid ``band`` (min, max) inside the line through
    ``edge`` whose normal ``outward`` points off the table.
    """

    points: tuple[str, ...] = ()
    height: float = 0.05
    pairs: tuple[tuple[str, str], ...] = ()
    within: float = 0.04
    footprint: tuple[float, float] = (0.0, 1.5)
    flat: float | None = None
    edge: tuple[float, float] | None = None
    outward: tuple[float, float] = (-1.0, 0.0)
    band: tuple[float, float] = (0.0, 0.1)


@dataclass(frozen=True)
class TaskSpec:
    name: str
    description: str
    scene: Path
    stages: tuple[str, ...]
    objects_per_episode: int  # a robot may say otherwise ([tasks.<name>] objects in its robot.toml)
    seconds_per_object: float
    spawn: tuple[tuple[float, float], tuple[float, float], float]
    park_origin: tuple[float, float, float]
    park_step: tuple[float, float]
    kinds: tuple[Kind, ...]
    regions: dict[str, Region]
    lifted: float
    at_rest: float
    grasp_default: dict[str, Any]  # how a scripted operator holds (a robot replaces fields of it)
    # spawn in one of these (x, y) slots (m, world) instead of the square, drawn uniformly
    slots: tuple[tuple[float, float], ...] = ()
    judges: dict[str, str] = field(default_factory=lambda: dict(DEFAULT_JUDGES))  # stage -> detector
    # handed_over: from this hand to that one; a hand is its side, after its robot's name prefix
    # in a scene of several robots (studio.sim.robot_prefix: "right", "r1/left")
    hand_over: tuple[str, str] = ("right", "left")
    keep_placed: bool = True  # a placed object stays where it is when the next one comes
    operator: str = "can_sorting"  # which scripted operator plays the task (studio/scripted.py)
    held_for: float = (
        0.0  # handed_over: for this long (s), so that a falling object brushing a hand is no pass
    )
    order: Literal["shuffled", "listed"] = "shuffled"  # objects in random order, or as listed
    # placed, released: the object's axis also within this of vertical (deg)
    upright: float | None = None
    # a cloth task: its one object is this cloth, judged by the stages' checks
    cloth: ClothSpec | None = None
    checks: dict[str, ClothCheck] = field(default_factory=dict)  # stage -> what it asks
    # judged over (placed, lost, timed out), an object stays this long (s) before the next comes
    # (when the task brings them on: a policy's episode, the live studio), as long as its
    # scripted demonstrations wait for the hand to get back to rest
    next_after: float = 0.0
    sequential: bool = False  # a stage counts only once the stage before it has
    hands: tuple[str, ...] = ("dexterous", "gripper")  # the hand kinds its scripted operator works with

    @property
    def final_stage(self) -> str:
        """The last stage: once it succeeds, the object is through (``place``, ``insert``)."""
        return self.stages[-1]

    def check_robot(self, robot: RobotSpec) -> None:
        """Refuse a robot whose hands this task's scripted operator cannot work with."""
        kind = robot.hands[0].kind
        if kind not in self.hands:
            raise TaskError(
                f"task {self.name} needs {' or '.join(self.hands)} hands; robot {robot.name} has a {kind}"
            )

    def objects(self, robot: RobotSpec) -> int:
        """Objects per episode for ``robot`` (its ``[tasks.<name>] objects``, else the task's)."""
        self.check_robot(robot)
        return int(robot.tasks.get(self.name, {}).get("objects", self.objects_per_episode))

    def grasp(self, robot: RobotSpec) -> dict[str, Any]:
        """The scripted operator's grasp for ``robot``: the task's ``[grasp]`` with the fields of
        its ``[grasp.<robot>]`` (a task of several robots, each holding its own way) and then of
        the robot's ``[tasks.<name>] grasp`` in their place."""
        self.check_robot(robot)
        shared = {k: v for k, v in self.grasp_default.items() if not isinstance(v, dict)}
        own = self.grasp_default.get(robot.name, {})
        return {**shared, **own, **robot.tasks.get(self.name, {}).get("grasp", {})}


def list_tasks(scenes_dir: Path = SCENES_DIR) -> list[str]:
    return sorted(p.parent.name for p in scenes_dir.glob("*/task.toml"))


def load_task(name: str, scenes_dir: Path = SCENES_DIR) -> TaskSpec:
    """Read and check ``scenes/<name>/task.toml``."""
    path = scenes_dir / name / "task.toml"
    if not path.exists():
        raise TaskError(unknown("task", name, list_tasks(scenes_dir)))
    try:
        d: dict[str, Any] = tomllib.loads(path.read_text())
        cloth = _cloth_spec(d["cloth"]) if "cloth" in d else None
        if cloth is not None:  # the cloth's own shift range is where it "appears"
            d.setdefault("spawn", {"x": list(cloth.x), "y": list(cloth.y), "z": 0.0})
            d.setdefault("park", {"origin": [0.0, 0.0, 0.0], "step": [0.0, 0.0]})
            d.setdefault("kinds", [])
            d.setdefault("regions", {})
        spawn = d["spawn"]
        slots = tuple((float(x), float(y)) for x, y in spawn.get("slots", ()))
        if slots:  # the square is the slots' bounding box (for a reader of the spec)
            spawn.setdefault("x", [min(x for x, _ in slots), max(x for x, _ in slots)])
            spawn.setdefault("y", [min(y for _, y in slots), max(y for _, y in slots)])
        judges = {**DEFAULT_JUDGES, **d["success"].get("judge", {})}
        spec = TaskSpec(
            name=str(d["name"]),
            description=str(d.get("description", "")),
            scene=path.parent / "scene.xml",
            stages=tuple(d["stages"]),
            objects_per_episode=_count(d["episode"]["objects"]),
            seconds_per_object=float(d["episode"]["seconds_per_object"]),
            spawn=(tuple(spawn["x"]), tuple(spawn["y"]), float(spawn["z"])),
            park_origin=tuple(d["park"]["origin"]),
            park_step=tuple(d["park"]["step"]),
            kinds=tuple(
                Kind(k["name"], tuple(k["objects"]), str(k.get("target", "")), tuple(k.get("targets", ())))
                for k in d["kinds"]
            ),
            regions={k: Region(v["body"], tuple(v["half"])) for k, v in d["regions"].items()},
            lifted=float(d["success"].get("lifted", 0.0) if cloth else d["success"]["lifted"]),
            at_rest=float(d["success"].get("at_rest", 0.0) if cloth else d["success"]["at_rest"]),
            grasp_default=dict(d.get("grasp", {})),
            slots=slots,
            judges={s: str(judges[s]) for s in d["stages"] if s in judges},
            hand_over=tuple(d["success"].get("hand_over", ("right", "left"))),
            keep_placed=bool(d["episode"].get("keep_placed", True)),
            operator=str(d.get("operator", "can_sorting")),
            held_for=float(d["success"].get("held_for", 0.0)),
            order=d.get("order", "shuffled"),
            upright=float(d["success"]["upright"]) if "upright" in d["success"] else None,
            cloth=cloth,
            checks={s: _check(d["success"].get(s, {})) for s in d["stages"] if cloth is not None},
            sequential=bool(d.get("sequential", False)),
            next_after=float(d["episode"].get("next_after", 0.0)),
            hands=tuple(str(h) for h in d.get("hands", ("dexterous", "gripper"))),
        )
    except (KeyError, TypeError, ValueError, ClothError, tomllib.TOMLDecodeError) as e:
        raise TaskError(f"{path}: {type(e).__name__}: {e}") from e
    for k in spec.kinds:
        if k.targets and len(k.targets) != len(k.objects):
            raise TaskError(
                f"{path}: kind {k.name} has {len(k.objects)} objects but {len(k.targets)} targets"
            )
        for t in k.targets or (k.target,):
            if t not in spec.regions:
                raise TaskError(unknown(f"region for kind {k.name}", t, sorted(spec.regions)))
    valid = CLOTH_JUDGES if spec.cloth is not None else JUDGES
    for stage in spec.stages:
        if stage not in spec.judges:
            raise TaskError(
                f"{path}: stage {stage!r} has no judge; add it to [success.judge] ({', '.join(valid)})"
            )
        if spec.judges[stage] not in valid:
            raise TaskError(f"{path}: stage {stage!r}: " + unknown("judge", spec.judges[stage], valid))
    if (
        len(spec.hand_over) != 2
        or spec.hand_over[0] == spec.hand_over[1]
        or not all(h.rpartition("/")[2] in ("left", "right") for h in spec.hand_over)
    ):
        raise TaskError(
            f'{path}: hand_over {spec.hand_over}; give the two hands, e.g. ["right", "left"] '
            '(or, robots apart, ["left", "r1/right"])'
        )
    if spec.order not in ("shuffled", "listed"):
        raise TaskError(f"{path}: unknown order {spec.order!r}; orders: listed, shuffled")
    if spec.upright is not None and not set(spec.judges.values()) & {"placed", "released"}:
        raise TaskError(f"{path}: upright needs a stage judged placed or released")
    if spec.cloth is not None:
        for stage, check in spec.checks.items():
            if spec.judges[stage] == "at_edge" and check.edge is None:
                raise TaskError(f"{path}: stage {stage!r} (at_edge) needs an edge in [success.{stage}]")
            for name in (*check.points, *(n for pair in check.pairs for n in pair)):
                if name not in spec.cloth.points:
                    raise TaskError(
                        f"{path}: stage {stage!r}: " + unknown("cloth point", name, sorted(spec.cloth.points))
                    )
    return spec


def _count(v: Any) -> int:
    if isinstance(v, dict):
        raise ValueError(
            "[episode] objects is one count; what differs per robot goes in its robot.toml ([tasks.<name>] objects)"
        )
    if int(v) < 1:
        raise ValueError(f"[episode] objects {v} must be at least 1")
    return int(v)


def _cloth_spec(c: dict[str, Any]) -> ClothSpec:
    return ClothSpec(
        flex=str(c["flex"]),
        count=(int(c["count"][0]), int(c["count"][1])),
        x=(float(c.get("x", (0, 0))[0]), float(c.get("x", (0, 0))[1])),
        y=(float(c.get("y", (0, 0))[0]), float(c.get("y", (0, 0))[1])),
        yaw=(float(c.get("yaw", (0, 0))[0]), float(c.get("yaw", (0, 0))[1])),
        points={str(k): (int(v[0]), int(v[1])) for k, v in c.get("points", {}).items()},
    )


def _check(c: dict[str, Any]) -> ClothCheck:
    unknown_keys = set(c) - {f for f in ClothCheck.__dataclass_fields__}
    if unknown_keys:
        raise KeyError(f"unknown cloth check field(s) {', '.join(sorted(unknown_keys))}")
    kw: dict[str, Any] = {}
    for k, v in c.items():
        if k == "pairs":
            kw[k] = tuple((str(a), str(b)) for a, b in v)
        elif isinstance(v, list):
            kw[k] = tuple(str(x) if isinstance(x, str) else float(x) for x in v)
        else:
            kw[k] = float(v)
    return ClothCheck(**kw)


def _moved(check: ClothCheck, shift: np.ndarray) -> ClothCheck:
    """A cloth check whose table edge moved with the scene's work."""
    if check.edge is None:
        return check
    return replace(check, edge=(check.edge[0] + float(shift[0]), check.edge[1] + float(shift[1])))


@dataclass
class ObjectResult:
    """One object's outcome. stages: stage -> succeeded."""

    object: str
    kind: str
    spawned_at: tuple[float, float]
    stages: dict[str, bool]
    target: str = ""


class TaskRun:
    """One episode of a task on a MuJoCo backend (call from the thread that steps it)."""

    def __init__(self, spec: TaskSpec, backend: MujocoBackend, objects: int | None = None) -> None:
        # the task as placed for this robot: where objects appear moves with the scene's work
        #: how far the scene's work was moved for this robot (m, world; studio.sim.work_shift)
        self.shift = backend.work_shift.copy()
        #: how far it was raised for this robot's shoulders (m; studio.sim.work_lift)
        self.lift = float(self.shift[2])
        dx = 0.0 if spec.cloth is not None else float(self.shift[0])  # a cloth's range is its own shift
        (x0, x1), (y0, y1), z = spec.spawn
        spec = replace(spec, spawn=((x0 + dx, x1 + dx), (y0, y1), z + self.lift))
        spec = replace(spec, checks={s: _moved(c, self.shift) for s, c in spec.checks.items()})
        self.spec, self.backend = spec, backend
        self._over_since: float | None = None  # when the object in play was first judged over
        self.n_objects = spec.objects(backend.spec) if objects is None else objects
        m = backend.model
        self.cloth: Cloth | None = None
        if spec.cloth is not None:
            try:
                self.cloth = Cloth(m, spec.cloth)
            except ClothError as e:
                raise TaskError(f"task {spec.name}: {e}") from e
            self.n_objects = 1  # one cloth, one episode
        self._adr: dict[str, tuple[int, int]] = {}
        for kind in spec.kinds:
            for name in kind.objects:
                jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{name}_free")
                if jid < 0:
                    raise TaskError(f"task {spec.name}: the scene has no free joint {name}_free")
                self._adr[name] = (int(m.jnt_qposadr[jid]), int(m.jnt_dofadr[jid]))
        n_kinds = len(spec.kinds)
        for kind in spec.kinds:
            if len(kind.objects) < -(-self.n_objects // n_kinds):
                raise TaskError(f"task {spec.name}: {self.n_objects} objects need more {kind.name} ones")
        # geoms of each object and of each hand of every robot in the world (the subtree of the
        # body holding the hand's base site), for the detectors that look at contacts; a hand is
        # named by its side after its robot's prefix ("left"; "r1/right")
        self._object_geoms = {
            name: _subtree_geoms(m, int(m.jnt_bodyid[m.joint(f"{name}_free").id])) for name in self._adr
        }
        world = backend.world
        self._hand_geoms = {
            robot_prefix(k) + h.side: _subtree_geoms(
                m, int(m.site_bodyid[m.site(robot_prefix(k) + h.base_site).id])
            )
            for k, robot in enumerate(world.robots)
            for h in robot.hands
        }
        for h in spec.hand_over if "handed_over" in spec.judges.values() else ():
            if h not in self._hand_geoms:
                raise TaskError(
                    f"task {spec.name}: " + unknown("hand to hand over", h, sorted(self._hand_geoms))
                )
        self._any_hand_geom = np.array(sorted(set().union(*self._hand_geoms.values())))
        self._region_body = {
            k: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, r.body) for k, r in spec.regions.items()
        }
        if min(self._region_body.values(), default=0) < 0:
            raise TaskError(f"task {spec.name}: a region's body is not in the scene")
        self.results: list[ObjectResult] = []
        self.current: int = -1
        self._held_since: float | None = None  # since when the receiving hand alone holds the object
        self._order: list[tuple[str, Kind]] = []
        self._layout: list[tuple[str, float, float]] | None = None
        self._check_reach()

    def _check_reach(self) -> None:
        """Up front: every place an object appears and every target region (the point of its
        top nearest the hand's shoulder: an object goes in anywhere over it) is within reach of a
        hand (an arm's reach from its shoulder plus its hand's length), of any robot in the world
        (a hand-over's target may be for the receiving robot alone), else a TaskError that names
        the place and how far out it is of the nearest hand."""
        m = self.backend.model
        world = self.backend.world
        # each hand: its robot, its side and its shoulder (m, world: the robot where it stands)
        arms = [
            (robot, k, (place.pose() @ np.r_[robot.shoulders[k], 1.0])[:3])
            for robot, place in zip(world.robots, world.placements, strict=True)
            for k in range(2)
        ]
        d = mujoco.MjData(m)
        mujoco.mj_kinematics(m, d)
        (x0, x1), (y0, y1), z = self.spec.spawn
        points = [
            (f"spawn corner ({x:.2f}, {y:.2f}, {z:.2f})", np.array([x, y, z]))
            for x in (x0, x1)
            for y in (y0, y1)
        ]
        if self.spec.slots:
            points = [
                (f"spawn slot ({x:.2f}, {y:.2f}, {z:.2f})", np.array([x, y, z])) for x, y in self.spec.slots
            ]
        if self.cloth is not None:
            c = self.cloth
            points = [(f"cloth point {p}", c.rest[c.spec.index(p)]) for p in c.spec.points]
        # a place: its centre, its axes and its half-extents along their x and y (a point: none)
        places = [(label, p, np.eye(3), np.zeros(2)) for label, p in points]
        if self.cloth is None:
            for name, body in self._region_body.items():  # over its top, at its nearest point
                R, half = d.xmat[body].reshape(3, 3), np.asarray(self.spec.regions[name].half)
                places.append((f"region {name}", d.xpos[body] + R[:, 2] * half[2], R, half[:2]))
        worst: tuple[float, str, int] | None = None
        for label, p, R, h in places:
            out = []
            for r, k, s in arms:
                near = p + R[:, :2] @ np.clip((R.T @ (s - p))[:2], -h, h)
                out.append(float(np.linalg.norm(near - s)) - r.reach[k] - r.hand_length[k])
            a = int(np.argmin(out))
            if out[a] > 0 and (worst is None or out[a] > worst[0]):
                worst = (out[a], label, a)
        if worst is not None:
            gap, label, a = worst
            r, k, _ = arms[a]
            side = ("left", "right")[k]
            raise TaskError(
                f"task {self.spec.name}: {label} is {100 * gap:.1f} cm out of robot {r.name}'s reach "
                f"(its {side} hand gets {r.reach[k] + r.hand_length[k]:.2f} m from its shoulder)"
            )

    # -- episode --
    def reset(self, seed: int, layout: Sequence[tuple[str, float, float]] | None = None) -> None:
        """Park every object, draw the episode's order of objects, bring on the first.

        Args:
            seed: the episode's seed (order of objects and where each appears).
            layout: instead of drawing them, these objects in this order: (kind name, x, y) of
                each, where it appears (m, world), e.g. a probe of one spot.
        """
        rng = np.random.default_rng(seed)
        self._rng = rng
        if self.cloth is not None:
            self._reset_cloth(rng, layout)
            return
        self._layout = list(layout) if layout is not None else None
        if self._layout is not None:
            kinds = {k.name: k for k in self.spec.kinds}
            used = dict.fromkeys(kinds, 0)
            order = []
            for name, _, _ in self._layout:
                if name not in kinds:
                    raise TaskError(f"task {self.spec.name}: " + unknown("kind", name, sorted(kinds)))
                if used[name] >= len(kinds[name].objects):
                    raise TaskError(
                        f"task {self.spec.name}: more than {used[name]} {name} objects in the layout"
                    )
                order.append((kinds[name].objects[used[name]], kinds[name]))
                used[name] += 1
        else:
            n_kinds = len(self.spec.kinds)
            per = [
                self.n_objects // n_kinds + (1 if k < self.n_objects % n_kinds else 0) for k in range(n_kinds)
            ]
            order = [
                (kind.objects[i], kind)
                for kind, n in zip(self.spec.kinds, per, strict=True)
                for i in range(n)
            ]
            if self.spec.order == "shuffled":
                rng.shuffle(order)
        self._order = order
        self.results = []
        self.current = -1
        with self.backend.lock:
            for k, kind in enumerate(self.spec.kinds):
                for j, name in enumerate(kind.objects):
                    o, step = self.spec.park_origin, self.spec.park_step
                    self._place(name, (o[0] + k * step[0], o[1] + j * step[1], o[2]))
            self._next()

    @property
    def done(self) -> bool:
        return self.current >= (1 if self.cloth is not None else len(self._order))

    def next_object(self) -> None:
        """Bring on the next object now (a scripted operator says when it is through)."""
        with self.backend.lock:
            if self.cloth is not None:
                self.current += 1  # the one towel is through: the episode is over
            else:
                self._next()

    def step(self, advance: bool = True) -> None:
        """Judge the object in play; with ``advance``, bring on the next once it is placed, is
        lost or has timed out."""
        if self.done:
            return
        d = self.backend.data
        final = self.spec.final_stage
        if self.cloth is not None:
            with self.backend.lock:
                self._judge_cloth()
                res = self.results[-1]
                elapsed = float(d.time) - self._spawn_time
                if advance and (res.stages[final] or elapsed > self.spec.seconds_per_object):
                    self.current += 1
            return
        with self.backend.lock:
            name, kind = self._order[self.current]
            target = kind.target_of(name)
            res = self.results[-1]
            p = self._pos(name)
            v = float(np.linalg.norm(d.qvel[self._adr[name][1] : self._adr[name][1] + 3]))
            for stage in self.spec.stages:
                judge = self.spec.judges[stage]
                if judge == "lifted":
                    if not res.stages[stage] and p[2] > self.spec.spawn[2] + self.spec.lifted:
                        res.stages[stage] = True
                elif judge == "handed_over":
                    if self.touched_by(name) != {self.spec.hand_over[1]}:
                        self._held_since = None
                    elif self._held_since is None:
                        self._held_since = float(d.time)
                    if (
                        self._held_since is not None
                        and float(d.time) - self._held_since >= self.spec.held_for
                    ):
                        res.stages[stage] = True
                elif self.inside(name, target) and v < self.spec.at_rest and self._upright(name):
                    if judge == "placed" or not self.touched_by(name) & self.hands:
                        res.stages[stage] = True
                elif res.stages[stage] and not self.inside(name, target):
                    res.stages[stage] = False  # it bounced out again
            elapsed = float(d.time) - self._spawn_time
            gone = p[2] < 0.5  # fell off the table
            wrong = any(self.inside(name, r) for r in self.spec.regions if r != target)
            over = res.stages[final] or gone or elapsed > self.spec.seconds_per_object or (wrong and v < 0.05)
            if not over:
                self._over_since = None
                return
            if self._over_since is None:
                self._over_since = float(d.time)
            if advance and float(d.time) - self._over_since >= self.spec.next_after:
                self._next()

    @property
    def spawn_time(self) -> float:
        """The simulated time (s) at which the object in play appeared."""
        return self._spawn_time

    def rates(self) -> dict[str, float]:
        """Success rate per stage over the objects judged so far."""
        n = max(1, len(self.results))
        return {s: sum(r.stages[s] for r in self.results) / n for s in self.spec.stages}

    # -- state --
    def inside(self, name: str, region: str) -> bool:
        r = self.spec.regions[region]
        c = self.backend.data.xpos[self._region_body[region]]
        return bool(np.all(np.abs(self._pos(name) - c - np.array([0, 0, r.half[2]])) <= np.array(r.half)))

    @property
    def hands(self) -> set[str]:
        """The hands of the world's robots, as :meth:`touched_by` names them."""
        return set(self._hand_geoms)

    def touched_by(self, name: str) -> set[str]:
        """What object ``name`` touches now (from the simulator's contacts): "left" and "right"
        for the hands (after their robot's prefix for a second robot: "r1/left"), "other" for
        anything else (the table, a rack, another object, an arm)."""
        d = self.backend.data
        own = self._object_geoms[name]
        out: set[str] = set()
        for c in d.contact[: d.ncon]:
            g1, g2 = int(c.geom1), int(c.geom2)
            if (g1 in own) == (g2 in own):
                continue
            other = g2 if g1 in own else g1
            side = next((s for s, gs in self._hand_geoms.items() if other in gs), None)
            out.add(side if side is not None else "other")
        return out

    def hand_gap(self, a: str, b: str, within: float = 0.05) -> float:
        """The smallest distance between two hands (as :meth:`touched_by` names them; m, at most
        ``within``; negative: they overlap). Two robots' hands collide (studio.sim) and push
        each other when they meet: a hand-over checks with this that its operators kept them
        apart."""
        m, d = self.backend.model, self.backend.data
        solid = [
            [g for g in sorted(self._hand_geoms[h]) if m.geom_contype[g] or m.geom_conaffinity[g]]
            for h in (a, b)
        ]
        ft = np.zeros(6)
        return min(
            (mujoco.mj_geomDistance(m, d, g1, g2, within, ft) for g1 in solid[0] for g2 in solid[1]),
            default=within,
        )

    def axis(self, name: str) -> np.ndarray:
        """The object's z axis (3,) in world coordinates (a can's, a tube's), from its
        orientation quaternion (w, x, y, z)."""
        a = self._adr[name][0]
        w, x, y, z = (float(v) for v in self.backend.data.qpos[a + 3 : a + 7])
        return np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])

    def tilt(self, name: str) -> float:
        """The angle between the object's z axis and the vertical (deg)."""
        return float(np.degrees(np.arccos(np.clip(self.axis(name)[2], -1.0, 1.0))))

    def _upright(self, name: str) -> bool:
        return self.spec.upright is None or self.tilt(name) <= self.spec.upright

    def target(self) -> str | None:
        """The region the object in play must end in."""
        if self.done or self.current < 0:
            return None
        name, kind = self._order[self.current]
        return kind.target_of(name)

    def position(self, name: str) -> np.ndarray:
        """World position (3,) of an object's centre (m)."""
        return self._pos(name)

    def half_height(self, name: str) -> float:
        """Half the height of an upright object (m): its first geom's extent along its z axis."""
        m = self.backend.model
        g = int(m.body_geomadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)])
        return float(m.geom_aabb[g][5])

    def region_pos(self, region: str) -> np.ndarray:
        """World position (3,) of a region's body origin (m)."""
        return self.backend.data.xpos[self._region_body[region]].copy()

    def current_object(self) -> tuple[str, str] | None:
        if self.done or self.current < 0:
            return None
        if self.cloth is not None:
            return self.cloth.spec.flex, "cloth"
        name, kind = self._order[self.current]
        return name, kind.name

    # -- a cloth --
    def _reset_cloth(
        self, rng: np.random.Generator, layout: Sequence[tuple[str, float, float]] | None
    ) -> None:
        """Lay the cloth flat, shifted and turned by a seeded draw (``layout``: one entry, (name,
        dx, dy): this shift and no turn)."""
        assert self.cloth is not None
        c = self.cloth.spec
        if layout is not None:
            if len(layout) != 1:
                raise TaskError(f"task {self.spec.name}: a layout of one cloth, (name, dx, dy)")
            dx, dy, yaw = float(layout[0][1]), float(layout[0][2]), 0.0
        else:
            dx, dy = float(rng.uniform(*c.x)), float(rng.uniform(*c.y))
            yaw = float(rng.uniform(*c.yaw))
        with self.backend.lock:
            self.cloth.place(self.backend.data, self.cloth.laid(dx, dy, yaw))
            mujoco.mj_forward(self.backend.model, self.backend.data)
            self._laid = self.cloth.vertices(self.backend.data)
            self._spawn_time = float(self.backend.data.time)
        self._order = []
        self.current = 0
        centre = self._laid.mean(axis=0)
        self.yaw = yaw
        self.results = [
            ObjectResult(
                c.flex, "cloth", (float(centre[0]), float(centre[1])), dict.fromkeys(self.spec.stages, False)
            )
        ]

    def _judge_cloth(self) -> None:
        """Judge every stage not yet through (in order, with ``sequential``); a stage, once
        through, stays so (a towel folded and then moved is still folded once)."""
        res = self.results[-1]
        for k, stage in enumerate(self.spec.stages):
            if res.stages[stage]:
                continue
            if self.spec.sequential and k > 0 and not res.stages[self.spec.stages[k - 1]]:
                break
            res.stages[stage] = self.cloth_check(stage)

    def cloth_check(self, stage: str) -> bool:
        """Whether the cloth now meets what ``stage`` asks (its judge and ``[success.<stage>]``)."""
        assert self.cloth is not None
        d, ch, judge = self.backend.data, self.spec.checks[stage], self.spec.judges[stage]
        v = self.cloth.vertices(d)
        if judge == "raised":
            return all(
                v[self.cloth.spec.index(p), 2] - self._laid[self.cloth.spec.index(p), 2] >= ch.height
                for p in ch.points
            )
        lo, hi = ch.footprint
        if not lo <= self.cloth.footprint(d) <= hi:
            return False
        if ch.flat is not None and np.max(np.abs(v[:, 2] - self._laid[:, 2])) > ch.flat:
            return False
        for a, b in ch.pairs:
            if np.linalg.norm(v[self.cloth.spec.index(a)] - v[self.cloth.spec.index(b)]) > ch.within:
                return False
        if self._cloth_in_hand():  # let go: a towel still in a hand is not folded yet
            return False
        if judge == "at_edge":
            assert ch.edge is not None  # load_task refuses an at_edge stage without one
            n = np.asarray(ch.outward) / np.linalg.norm(ch.outward)
            inside = float((np.asarray(ch.edge) - v[:, :2].mean(axis=0)) @ n)
            return ch.band[0] <= inside <= ch.band[1]
        return True

    def _cloth_in_hand(self) -> bool:
        """A hand touches the cloth now (a contact between the flex and a hand's geom)."""
        d = self.backend.data
        n = d.ncon
        flex, geom = d.contact.flex[:n], d.contact.geom[:n]
        on_cloth = (flex[:, 0] >= 0) | (flex[:, 1] >= 0)
        return bool(np.any(on_cloth & np.isin(geom, self._any_hand_geom).any(axis=1)))

    def cloth_point(self, name: str) -> np.ndarray:
        """A named cloth vertex's position (3,), world, m."""
        assert self.cloth is not None
        return self.cloth.point(self.backend.data, name)

    def object_position(self, name: str) -> np.ndarray:
        """Where object ``name`` stands now (3,), world, m (a cloth: its vertices' mean)."""
        return self._pos(name).copy()

    def _pos(self, name: str) -> np.ndarray:
        if self.cloth is not None and name == self.cloth.spec.flex:
            return self.cloth.vertices(self.backend.data).mean(axis=0)
        a = self._adr[name][0]
        return np.array(self.backend.data.qpos[a : a + 3])

    def _place(self, name: str, p: tuple[float, float, float]) -> None:
        qa, va = self._adr[name]
        d = self.backend.data
        d.qpos[qa : qa + 3] = p
        d.qpos[qa + 3 : qa + 7] = (1.0, 0.0, 0.0, 0.0)
        d.qvel[va : va + 6] = 0.0
        mujoco.mj_forward(self.backend.model, d)

    def _next(self) -> None:
        if self.current >= 0 and self.current < len(self._order):
            # the judged object leaves the table (a placed one may stay in its bin)
            name, kind = self._order[self.current]
            if not (self.spec.keep_placed and self.inside(name, kind.target_of(name))):
                k = self.spec.kinds.index(kind)
                j = kind.objects.index(name)
                o, step = self.spec.park_origin, self.spec.park_step
                self._place(name, (o[0] + k * step[0], o[1] + j * step[1], o[2]))
        self.current += 1
        if self.done:
            return
        name, kind = self._order[self.current]
        (x0, x1), (y0, y1), z = self.spec.spawn
        if self._layout is not None:
            x, y = self._layout[self.current][1:]
        elif self.spec.slots:
            x, y = self.spec.slots[int(self._rng.integers(len(self.spec.slots)))]
        else:
            x, y = float(self._rng.uniform(x0, x1)), float(self._rng.uniform(y0, y1))
        self._place(name, (x, y, z))
        self._spawn_time = float(self.backend.data.time)
        self._held_since = None
        self._over_since = None
        stages = {s: False for s in self.spec.stages}
        self.results.append(ObjectResult(name, kind.name, (x, y), stages, kind.target_of(name)))


def _subtree_geoms(model: mujoco.MjModel, body: int) -> frozenset[int]:
    """Ids of the geoms on ``body`` and every body below it."""
    bodies = {body}
    for b in range(body + 1, model.nbody):  # MuJoCo numbers a body after its parent
        if int(model.body_parentid[b]) in bodies:
            bodies.add(b)
    return frozenset(g for g in range(model.ngeom) if int(model.geom_bodyid[g]) in bodies)
