"""Tasks: a scene plus what to do in it, as data (``scenes/<task>/task.toml``).

A task says which objects take part and where they wait, where each appears (seeded random
placement on reset), which region each kind of object must end in, and the sub-stages whose
success it detects from the simulator state. :class:`TaskRun` plays one episode on a backend:
``reset(seed)`` arranges the scene, ``step()`` (between control ticks) detects sub-stage
successes, brings on the next object, and says when the episode is over.

One object is in play at a time (the paper's can sorting: "cans appear one at a time"). The
stages ``pick`` (lifted off the table) and ``place`` (at rest inside its kind's region) are
judged per object; the episode's rate for a stage is successes over objects. A kind may instead
give each of its objects its own region (``targets``, the can insertion's set order of slots);
its last stage is then called ``insert`` and may also ask for the object to stand upright.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import mujoco
import numpy as np

from studio.errors import StudioError, unknown
from studio.sim import SCENES_DIR, MujocoBackend

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


class TaskError(StudioError):
    """A task definition that does not fit its scene, or an unknown task."""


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
class TaskSpec:
    name: str
    description: str
    scene: Path
    stages: tuple[str, ...]
    objects_per_episode: dict[str, int]
    seconds_per_object: float
    spawn: tuple[tuple[float, float], tuple[float, float], float]
    park_origin: tuple[float, float, float]
    park_step: tuple[float, float]
    kinds: tuple[Kind, ...]
    regions: dict[str, Region]
    lifted: float
    at_rest: float
    grasps: dict[str, dict[str, Any]]  # per robot, for scripted operators
    order: Literal["shuffled", "listed"] = "shuffled"  # objects in random order, or as listed
    upright: float | None = None  # last stage: the object's axis within this of vertical (deg)
    operator: str = "sorting"  # the scripted operator for this task (studio/scripted.py)

    @property
    def final_stage(self) -> str:
        """The stage judged at rest in the target region (``place`` or ``insert``)."""
        return self.stages[-1]

    def objects(self, robot: str) -> int:
        if robot not in self.objects_per_episode:
            raise TaskError(unknown(f"robot for task {self.name}", robot, sorted(self.objects_per_episode)))
        return self.objects_per_episode[robot]


def list_tasks(scenes_dir: Path = SCENES_DIR) -> list[str]:
    return sorted(p.parent.name for p in scenes_dir.glob("*/task.toml"))


def load_task(name: str, scenes_dir: Path = SCENES_DIR) -> TaskSpec:
    """Read and check ``scenes/<name>/task.toml``."""
    path = scenes_dir / name / "task.toml"
    if not path.exists():
        raise TaskError(unknown("task", name, list_tasks(scenes_dir)))
    try:
        d: dict[str, Any] = tomllib.loads(path.read_text())
        spawn = d["spawn"]
        spec = TaskSpec(
            name=str(d["name"]),
            description=str(d.get("description", "")),
            scene=path.parent / "scene.xml",
            stages=tuple(d["stages"]),
            objects_per_episode={str(k): int(v) for k, v in d["episode"]["objects"].items()},
            seconds_per_object=float(d["episode"]["seconds_per_object"]),
            spawn=(tuple(spawn["x"]), tuple(spawn["y"]), float(spawn["z"])),
            park_origin=tuple(d["park"]["origin"]),
            park_step=tuple(d["park"]["step"]),
            kinds=tuple(
                Kind(k["name"], tuple(k["objects"]), str(k.get("target", "")), tuple(k.get("targets", ())))
                for k in d["kinds"]
            ),
            regions={k: Region(v["body"], tuple(v["half"])) for k, v in d["regions"].items()},
            lifted=float(d["success"]["lifted"]),
            at_rest=float(d["success"]["at_rest"]),
            grasps={str(k): dict(v) for k, v in d.get("grasp", {}).items()},
            order=d.get("order", "shuffled"),
            upright=float(d["success"]["upright"]) if "upright" in d["success"] else None,
            operator=str(d.get("operator", "sorting")),
        )
    except (KeyError, TypeError, ValueError, tomllib.TOMLDecodeError) as e:
        raise TaskError(f"{path}: {type(e).__name__}: {e}") from e
    for k in spec.kinds:
        if k.targets and len(k.targets) != len(k.objects):
            raise TaskError(
                f"{path}: kind {k.name} has {len(k.objects)} objects but {len(k.targets)} targets"
            )
        for t in k.targets or (k.target,):
            if t not in spec.regions:
                raise TaskError(unknown(f"region for kind {k.name}", t, sorted(spec.regions)))
    if spec.stages[:1] != ("pick",) or spec.final_stage not in ("place", "insert") or len(spec.stages) != 2:
        raise TaskError(f"{path}: stages {spec.stages}; known: pick, then place or insert")
    if spec.order not in ("shuffled", "listed"):
        raise TaskError(f"{path}: unknown order {spec.order!r}; orders: listed, shuffled")
    return spec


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

    def __init__(
        self, spec: TaskSpec, backend: MujocoBackend, robot: str, objects: int | None = None
    ) -> None:
        self.spec, self.backend = spec, backend
        self.n_objects = spec.objects(robot) if objects is None else objects
        m = backend.model
        self._adr: dict[str, tuple[int, int]] = {}
        for kind in spec.kinds:
            for name in kind.objects:
                jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{name}_free")
                if jid < 0:
                    raise TaskError(f"task {spec.name}: the scene has no free joint {name}_free")
                self._adr[name] = (int(m.jnt_qposadr[jid]), int(m.jnt_dofadr[jid]))
        for kind in spec.kinds:
            if len(kind.objects) < -(-self.n_objects // len(spec.kinds)):
                raise TaskError(f"task {spec.name}: {self.n_objects} objects need more {kind.name} ones")
        self._region_body = {
            k: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, r.body) for k, r in spec.regions.items()
        }
        if min(self._region_body.values()) < 0:
            raise TaskError(f"task {spec.name}: a region's body is not in the scene")
        self.results: list[ObjectResult] = []
        self.current: int = -1
        self._order: list[tuple[str, Kind]] = []

    # -- episode --
    def reset(self, seed: int) -> None:
        """Park every object, draw the episode's order of objects, bring on the first."""
        rng = np.random.default_rng(seed)
        self._rng = rng
        n_k = len(self.spec.kinds)
        per = [self.n_objects // n_k + (1 if k < self.n_objects % n_k else 0) for k in range(n_k)]
        order = [
            (kind.objects[i], kind) for kind, n in zip(self.spec.kinds, per, strict=True) for i in range(n)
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
        return self.current >= len(self._order)

    def next_object(self) -> None:
        """Bring on the next object now (a scripted operator says when it is through)."""
        with self.backend.lock:
            self._next()

    def step(self, advance: bool = True) -> None:
        """Judge the object in play; with ``advance``, bring on the next once it is placed, is
        lost or has timed out."""
        if self.done:
            return
        d = self.backend.data
        final = self.spec.final_stage
        with self.backend.lock:
            name, kind = self._order[self.current]
            target = kind.target_of(name)
            res = self.results[-1]
            p = self._pos(name)
            if not res.stages["pick"] and p[2] > self.spec.spawn[2] + self.spec.lifted:
                res.stages["pick"] = True
            v = float(np.linalg.norm(d.qvel[self._adr[name][1] : self._adr[name][1] + 3]))
            if self.inside(name, target) and v < self.spec.at_rest and self._upright(name):
                res.stages[final] = True
            elif res.stages[final] and not self.inside(name, target):
                res.stages[final] = False  # it bounced out again
            elapsed = float(d.time) - self._spawn_time
            gone = p[2] < 0.5  # fell off the table
            wrong = any(self.inside(name, r) for r in self.spec.regions if r != target)
            over = res.stages[final] or gone or elapsed > self.spec.seconds_per_object
            if advance and (over or (wrong and v < 0.05)):
                self._next()

    def rates(self) -> dict[str, float]:
        """Success rate per stage over the objects judged so far."""
        n = max(1, len(self.results))
        return {s: sum(r.stages[s] for r in self.results) / n for s in self.spec.stages}

    # -- state --
    def inside(self, name: str, region: str) -> bool:
        r = self.spec.regions[region]
        c = self.backend.data.xpos[self._region_body[region]]
        return bool(np.all(np.abs(self._pos(name) - c - np.array([0, 0, r.half[2]])) <= np.array(r.half)))

    def axis(self, name: str) -> np.ndarray:
        """The object's z axis (3,) in world coordinates (a can's axis)."""
        R = np.zeros(9)
        a = self._adr[name][0]
        mujoco.mju_quat2Mat(R, self.backend.data.qpos[a + 3 : a + 7])
        return R.reshape(3, 3)[:, 2].copy()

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
        name, kind = self._order[self.current]
        return name, kind.name

    def _pos(self, name: str) -> np.ndarray:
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
            if not self.inside(name, kind.target_of(name)):
                k = self.spec.kinds.index(kind)
                j = kind.objects.index(name)
                o, step = self.spec.park_origin, self.spec.park_step
                self._place(name, (o[0] + k * step[0], o[1] + j * step[1], o[2]))
        self.current += 1
        if self.done:
            return
        name, kind = self._order[self.current]
        (x0, x1), (y0, y1), z = self.spec.spawn
        x, y = float(self._rng.uniform(x0, x1)), float(self._rng.uniform(y0, y1))
        self._place(name, (x, y, z))
        self._spawn_time = float(self.backend.data.time)
        stages = {s: False for s in self.spec.stages}
        self.results.append(ObjectResult(name, kind.name, (x, y), stages, kind.target_of(name)))
