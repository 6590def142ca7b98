"""The MuJoCo backend: a scene composed with a robot through MjSpec, behind a small interface.

``RobotBackend`` is what the teleop loop talks to (read joint state, send joint targets, let time
pass); a hardware driver implements the same three calls. The sim adds position actuators (gains
from robot.toml) in action order, joint equalities for the hand coupling, gravity compensation,
two eye cameras from the camera spec, and keeps the robot from colliding with itself (its
drawn-only geoms, contype = conaffinity = 0, collide with nothing).
"""

from __future__ import annotations

import contextlib
import threading
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import mujoco
import numpy as np

from studio import frames
from studio.config import DEFAULT_SCENE
from studio.errors import SceneError, unknown
from studio.robot import RobotSpec, load_robot, tomllib

SCENES_DIR = Path(__file__).resolve().parent.parent / "scenes"
EYES = ("left", "right")
#: What a simulator state vector holds: everything mj_step needs to continue exactly (physics,
#: controls, warm start).
STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
# Robot geoms collide with the scene (conaffinity 3 there) and with another robot's, never with
# their own robot's: robot k's geoms carry bit 2 (the scene's) and a bit of their own, 4 << k,
# and take the other robots' bits (robot_collision).
_SCENE_BIT = 2


def robot_collision(index: int, n_robots: int) -> tuple[int, int]:
    """(contype, conaffinity) of the geoms of a scene's ``index``-th robot of ``n_robots``."""
    own = 4 << index
    others = sum(4 << j for j in range(n_robots) if j != index)
    return _SCENE_BIT | own, others


@dataclass(frozen=True)
class JointState:
    """q, qd: action layout (rad, m; per second). time: backend clock, s."""

    q: np.ndarray
    qd: np.ndarray
    time: float


class RobotBackend(Protocol):
    """What the teleop loop needs from a robot, simulated or real."""

    spec: RobotSpec

    def read(self) -> JointState: ...

    def command(self, q: np.ndarray) -> None: ...

    def advance(self, dt: float) -> None: ...

    def sim_state(self) -> np.ndarray | None:
        """The full simulator state (a simulator only; hardware returns None)."""
        ...


def list_scenes(scenes_dir: Path = SCENES_DIR) -> list[str]:
    return sorted(p.parent.name for p in scenes_dir.glob("*/scene.xml"))


def scene_path(name_or_path: str | Path, scenes_dir: Path = SCENES_DIR) -> Path:
    p = Path(name_or_path)
    if p.suffix == ".xml" and p.exists():
        return p
    if (p / "scene.xml").exists():
        return p / "scene.xml"
    q = scenes_dir / str(name_or_path) / "scene.xml"
    if not q.exists():
        raise SceneError(unknown("scene", str(name_or_path), list_scenes(scenes_dir)))
    return q


#: a scene that holds more than one robot lists them beside its scene.xml (see scene_robots)
ROBOTS_FILE = "robots.toml"


def scene_robots(scene: str | Path | None) -> list[tuple[str, Placement]] | None:
    """The robots a scene holds, from its ``robots.toml`` (None: the scene takes whichever one
    robot it is given). Each ``[[robots]]`` entry names a robot (``name``) and, except the
    first (at the origin facing +x, as scenes are authored), where it stands: ``position``
    (m, world) and ``yaw`` (degrees)."""
    if scene is None:
        return None
    path = scene_path(scene).parent / ROBOTS_FILE
    if not path.exists():
        return None
    try:
        entries = tomllib.loads(path.read_text())["robots"]
        out = []
        for k, e in enumerate(entries):
            if not isinstance(e, dict) or not isinstance(e.get("name"), str):
                raise SceneError(f"robot {k}: give its name")
            if k == 0 and ("position" in e or "yaw" in e):
                raise SceneError("the first robot stands at the origin facing +x: give it no position or yaw")
            pos = tuple(float(x) for x in e.get("position", (0.0, 0.0, 0.0)))
            yaw = float(e.get("yaw", 0.0))
            if len(pos) != 3 or not np.all(np.isfinite([*pos, yaw])):
                raise SceneError(f"robot {k}: position must be three finite numbers and yaw finite")
            out.append((e["name"], Placement((pos[0], pos[1], pos[2]), yaw)))
        if not out:
            raise SceneError("no robots listed")
        return out
    except (OSError, KeyError, TypeError, ValueError, tomllib.TOMLDecodeError) as e:
        raise SceneError(f"{path}: {e}") from e
    except SceneError as e:
        raise SceneError(f"{path}: {e}") from e


def qpos_of_state(model: mujoco.MjModel, state: np.ndarray) -> np.ndarray:
    """The configuration (nq,) inside a state vector (MuJoCo lays out time, then qpos)."""
    return np.asarray(state, dtype=float)[1 : 1 + model.nq]


def eye_camera_name(eye: str, prefix: str = "") -> str:
    return f"{prefix}{eye}_eye"


@dataclass(frozen=True)
class Placement:
    """Where a robot stands in a scene: its root at ``position`` (m, world), turned ``yaw``
    (degrees, about the vertical) from facing +x. The first robot of a scene stands at the
    origin facing +x, as every scene is authored."""

    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw: float = 0.0

    def quat(self) -> np.ndarray:
        h = np.radians(self.yaw) / 2
        return np.array([np.cos(h), 0.0, 0.0, np.sin(h)])

    def pose(self) -> np.ndarray:
        """The robot's frame in the world's (4, 4): a point ``p`` of the robot's own frame (where
        its model, its IK and its shoulders stand) is at ``pose() @ [p, 1]`` in the world."""
        return frames.pose(frames.rot("z", float(np.radians(self.yaw))), np.asarray(self.position, float))


def robot_prefix(index: int) -> str:
    """How the names of a scene's ``index``-th robot begin in the composed model: the first keeps
    its own names (every one-robot scene), the others get ``r<index>/``."""
    return "" if index == 0 else f"r{index}/"


def build_spec(
    robot: RobotSpec,
    scene: str | Path | None = DEFAULT_SCENE,
    *,
    others: Sequence[tuple[RobotSpec, Placement]] = (),
) -> mujoco.MjSpec:
    """Compose the scene and the robot into one MjSpec (robot root at the world origin), with
    ``others`` (more robots, each where its placement says; names per :func:`robot_prefix`).
    The scene's work moves for the first robot only."""
    if scene is None:
        spec = mujoco.MjSpec()
        spec.option.timestep = 0.002
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        spec.worldbody.add_light(pos=[0.5, -0.5, 2.5], dir=[-0.2, 0.2, -1], castshadow=False)
        task = ""
    else:
        path = scene_path(scene)
        task = path.parent.name  # a scene's folder holds its task
        try:
            spec = mujoco.MjSpec.from_file(str(path))
        except ValueError as e:
            raise SceneError(f"{path}: {e}") from e
    spec.visual.quality.shadowsize = 0
    spec.visual.quality.offsamples = 0
    for r in (robot, *(o for o, _ in others)):
        spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, r.camera.width)
        spec.visual.global_.offheight = max(spec.visual.global_.offheight, r.camera.height)

    shift = work_shift(robot, spec, task)
    if shift.any():
        _move_work(spec, shift)
    # what the tasks read back (MujocoBackend.work_shift)
    spec.add_numeric(name=SHIFT_NUMERIC, data=shift.tolist())

    placed = ((robot, Placement()), *others)
    for k, (r, place) in enumerate(placed):
        _add_robot(spec, r, robot_prefix(k), place, robot_collision(k, len(placed)))
    return spec


def _add_robot(
    spec: mujoco.MjSpec, robot: RobotSpec, prefix: str, place: Placement, collision: tuple[int, int]
) -> None:
    """Attach one robot (gravity compensated; its geoms take ``collision``'s contype and
    conaffinity: kept from colliding with itself, not with the scene or another robot), its
    position actuators in action order, its hand couplings and its two eye cameras."""
    rspec = mujoco.MjSpec.from_file(str(robot.xml_path))
    root = rspec.worldbody.first_body()
    for b in _descendants(root):
        b.gravcomp = 1.0
        for g in b.geoms:
            # a geom the robot marks as drawn only stays so: MuJoCo's URDF compiler gives a URDF's
            # <visual> geoms contype = conaffinity = 0 beside the <collision> ones
            if g.contype == 0 and g.conaffinity == 0:
                continue
            g.contype, g.conaffinity = collision
    frame = spec.worldbody.add_frame(pos=list(place.position), quat=place.quat().tolist())
    with attach_quiet():
        frame.attach_body(root, prefix)

    for name, kp, kv, lo, hi in zip(
        robot.action_names, robot.kp, robot.kv, robot.lower, robot.upper, strict=True
    ):
        act = spec.add_actuator(
            name=f"{prefix}{name}_pos", target=prefix + name, trntype=mujoco.mjtTrn.mjTRN_JOINT
        )
        act.set_to_position(kp=float(kp), kv=float(kv))
        act.ctrllimited = 1
        act.ctrlrange = [float(lo), float(hi)]
    for c in robot.couplings():
        spec.add_equality(
            type=mujoco.mjtEq.mjEQ_JOINT,
            name1=prefix + c.joint,
            name2=prefix + c.source,
            data=[c.offset, c.ratio] + [0.0] * 10,
            solref=[0.005, 1.0],
        )

    cam = robot.camera
    site = spec.site(prefix + cam.site)
    body = site.parent
    R_flat = np.zeros(9)
    mujoco.mju_quat2Mat(R_flat, np.asarray(site.quat, dtype=float))
    R_site = R_flat.reshape(3, 3)
    q_cam = np.zeros(4)
    # camera looks along its -z with +y up: -z_cam = x_site, y_cam = z_site
    R_cam = R_site @ np.column_stack([[0, -1, 0], [0, 0, 1], [-1, 0, 0]])
    mujoco.mju_mat2Quat(q_cam, R_cam.reshape(-1))
    for eye, sign in zip(EYES, (1.0, -1.0), strict=True):
        pos = np.asarray(site.pos) + R_site[:, 1] * sign * cam.baseline / 2
        c = body.add_camera(name=eye_camera_name(eye, prefix), pos=pos, quat=q_cam)
        c.fovy = cam.fovy_deg
        c.resolution = [cam.width, cam.height]
        # non-square pixels so that both the horizontal and the vertical field of view hold
        c.sensor_size = [float(cam.width), float(cam.height)]
        fx = (cam.width / 2) / np.tan(np.radians(cam.fovx_deg) / 2)
        fy = (cam.height / 2) / np.tan(np.radians(cam.fovy_deg) / 2)
        c.focal_length = [float(fx), float(fy)]


#: a scene states where its work is for a robot: ``<custom><numeric name="studio_work"
#: data="H LO HI"/></custom>``: the work's height (a table top, m) and how far above it (m) a
#: robot's shoulders may be for the scene's tasks (the band its scripted operators were made in)
WORK_NUMERIC = "studio_work"
SHIFT_NUMERIC = "studio_work_shift"


def scene_work(spec: mujoco.MjSpec) -> tuple[float, float, float] | None:
    """The scene's (work height, lowest, highest shoulder height above it), or None."""
    for n in spec.numerics:
        if n.name == WORK_NUMERIC:
            v = [float(x) for x in n.data]
            if len(v) != 3 or not v[1] <= v[2]:
                raise SceneError(f"numeric {WORK_NUMERIC}: give the work's height, then lowest <= highest")
            return v[0], v[1], v[2]
    return None


def work_lift(robot: RobotSpec, spec: mujoco.MjSpec) -> float:
    """How far the scene's work must rise (m, negative: sink) for the robot's shoulders to stand
    within the scene's band above it: a tall robot gets a taller table, as in a lab."""
    work = scene_work(spec)
    if work is None:
        return 0.0
    height, lo, hi = work
    above = robot.shoulder_height - height
    return round(above - hi if above > hi else (above - lo if above < lo else 0.0), 4)


def work_shift(robot: RobotSpec, spec: mujoco.MjSpec, task: str) -> np.ndarray:
    """How far the scene's work moves for the robot (m, world): up or down by :func:`work_lift`,
    and toward the robot by its ``[tasks.<task>] closer`` (a robot with a short reach or a stiff
    wrist stands nearer the table, as it would in a lab)."""
    return np.array([-robot.closer(task), 0.0, work_lift(robot, spec)])


def _move_work(spec: mujoco.MjSpec, shift: np.ndarray) -> None:
    """Move every body of the scene by ``shift`` (the floor and lights stay); a body's upright box
    or cylinder that stood on the floor (a table leg) grows or shrinks to reach it still."""
    lift = float(shift[2])
    for body in spec.worldbody.bodies:
        fixed = not any(j.type == mujoco.mjtJoint.mjJNT_FREE for j in body.joints)
        upright = np.allclose(body.quat, [1, 0, 0, 0])
        for g in body.geoms if fixed and upright else ():
            if g.type not in (mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CYLINDER):
                continue
            half = g.size[2] if g.type == mujoco.mjtGeom.mjGEOM_BOX else g.size[1]
            if np.allclose(g.quat, [1, 0, 0, 0]) and abs(body.pos[2] + g.pos[2] - half) < 1e-3:
                k = 2 if g.type == mujoco.mjtGeom.mjGEOM_BOX else 1
                size = np.array(g.size)
                size[k] = half + lift / 2
                g.size = size
                g.pos = np.array(g.pos) + np.array([0.0, 0.0, -lift / 2])
        body.pos = np.array(body.pos) + shift


@contextlib.contextmanager
def attach_quiet() -> Iterator[None]:
    """Attaching the robot without a name prefix (so its names stay as authored) makes MuJoCo warn
    that the model may not save back to XML; that is fine here, other warnings pass through."""
    previous = mujoco.get_mju_user_warning()

    def handler(msg: str) -> None:
        if "empty prefix" not in msg:
            warnings.warn(f"MuJoCo: {msg}", stacklevel=2)

    mujoco.set_mju_user_warning(handler)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*empty prefix.*")
            yield
    finally:
        mujoco.set_mju_user_warning(previous)


def compile_model(
    robot: RobotSpec,
    scene: str | Path | None = DEFAULT_SCENE,
    others: Sequence[tuple[RobotSpec, Placement]] = (),
) -> mujoco.MjModel:
    """Compose and compile; errors name the robots and the scene."""
    try:
        with attach_quiet():
            return build_spec(robot, scene, others=others).compile()
    except ValueError as e:
        names = ", ".join(repr(r.name) for r in (robot, *(o for o, _ in others)))
        raise SceneError(f"cannot compose robot {names} with scene {scene!r}: {e}") from e


def _descendants(body: mujoco.MjsBody) -> list[mujoco.MjsBody]:
    out = [body]
    for child in body.bodies:
        out.extend(_descendants(child))
    return out


class World:
    """A scene and the robots in it, simulated together: one model and its data under one lock.

    Each robot's backend (:meth:`backend`, or a :class:`MujocoBackend` made alone) keeps its own
    clock; physics steps as far as the robot furthest behind has come. Two control loops that
    each advance their own robot by a tick so move time on by one tick, not two, and neither
    robot's time runs ahead of the other's.

    Args:
        robots: each robot with where it stands (the first at the origin facing +x).
        scene: scene name, path, or None for an empty floor.
    """

    def __init__(
        self, robots: Sequence[tuple[RobotSpec, Placement]], scene: str | Path | None = DEFAULT_SCENE
    ) -> None:
        if not robots:
            raise SceneError("a world needs a robot")
        (first, _), others = robots[0], robots[1:]
        self.robots = [r for r, _ in robots]
        self.placements = [p for _, p in robots]
        self.scene = scene
        self.model = compile_model(first, scene, others)
        self.data = mujoco.MjData(self.model)
        self.lock = threading.RLock()
        self.timestep = float(self.model.opt.timestep)
        self._until = [0.0] * len(robots)
        self._backends: dict[int, MujocoBackend] = {}

    def backend(self, index: int) -> MujocoBackend:
        """The ``index``-th robot's backend (made once)."""
        if index not in self._backends:
            MujocoBackend(self.robots[index], world=self, index=index)
        return self._backends[index]

    def add(self, backend: MujocoBackend) -> None:
        """Register the backend of robot ``backend.index`` (each robot has one)."""
        if self._backends.get(backend.index, backend) is not backend:
            raise SceneError(f"robot {backend.index} of this world already has a backend")
        self._backends[backend.index] = backend

    def advance(self, index: int, dt: float) -> None:
        """Robot ``index``'s clock moves on by ``dt``; physics steps to the slowest clock, in
        whole timesteps (a 60 Hz tick is 8 or 9 steps of 2 ms)."""
        with self.lock:
            self._until[index] += dt
            n = round((min(self._until) - self.data.time) / self.timestep)
            if n > 0:
                mujoco.mj_step(self.model, self.data, nstep=n)

    def reset(self) -> None:
        """The scene at its initial state and every robot at home, at rest, the time at 0."""
        with self.lock:
            mujoco.mj_resetData(self.model, self.data)
            for b in self._backends.values():
                b.reset()
            self.sync_clocks()

    def sync_clocks(self) -> None:
        """Every robot's clock at the simulation's time (after a reset or a restored state)."""
        with self.lock:
            self._until = [float(self.data.time)] * len(self._until)


class MujocoBackend:
    """A simulated robot in a scene. Thread-safe: ``lock`` guards ``data``.

    Args:
        spec: the robot.
        scene: scene name, path, or None for an empty floor (a world of its own).
        world: the world it is one of several robots in (then ``scene`` is the world's).
        index: which of the world's robots it is.
    """

    def __init__(
        self,
        spec: RobotSpec,
        scene: str | Path | None = DEFAULT_SCENE,
        *,
        world: World | None = None,
        index: int = 0,
    ) -> None:
        self.world = world if world is not None else World([(spec, Placement())], scene)
        self.spec, self.index = spec, index
        self.world.add(self)
        self.scene = self.world.scene
        self.model, self.data, self.lock = self.world.model, self.world.data, self.world.lock
        #: how far the scene's work was moved for this robot (m, world; sim.work_shift)
        self.work_shift = np.array(self.model.numeric(SHIFT_NUMERIC).data, dtype=float)
        #: how far it was raised for this robot's shoulders (m; sim.work_lift)
        self.work_lift = float(self.work_shift[2])
        #: how this robot's names begin in the model (sim.robot_prefix)
        self.prefix = prefix = robot_prefix(index)
        joint = [self.model.joint(prefix + n).id for n in spec.action_names]
        self._qadr = np.array([self.model.jnt_qposadr[j] for j in joint])
        self._vadr = np.array([self.model.jnt_dofadr[j] for j in joint])
        self._ctrl = np.array([self.model.actuator(f"{prefix}{n}_pos").id for n in spec.action_names])
        self._coupled = [
            (
                self.model.jnt_qposadr[self.model.joint(prefix + c.joint).id],
                self.model.jnt_qposadr[self.model.joint(prefix + c.source).id],
                c.ratio,
                c.offset,
            )
            for c in spec.couplings()
        ]
        own = joint + [self.model.joint(prefix + c.joint).id for c in spec.couplings()]
        #: every joint of the robot (the action's and those coupled to them; the rest is welded)
        self._own_q = np.array([self.model.jnt_qposadr[j] for j in own])
        self._own_v = np.array([self.model.jnt_dofadr[j] for j in own])
        self.timestep = self.world.timestep
        self.reset()

    def reset(self, q: np.ndarray | None = None) -> None:
        """Scene at its initial state, robot at ``q`` (home by default), at rest. In a world of
        several robots only this robot is put back, the others and the scene stay."""
        with self.lock:
            if len(self.world.robots) == 1:
                mujoco.mj_resetData(self.model, self.data)
            q0 = self.spec.home if q is None else np.asarray(q, dtype=float)
            self.data.qpos[self._qadr] = q0
            self.data.qvel[self._vadr] = 0.0
            for dst, src, ratio, offset in self._coupled:
                self.data.qpos[dst] = ratio * self.data.qpos[src] + offset
            self.data.ctrl[self._ctrl] = q0
            mujoco.mj_forward(self.model, self.data)
            self.world.sync_clocks()

    def read(self) -> JointState:
        with self.lock:
            return JointState(
                self.data.qpos[self._qadr].copy(), self.data.qvel[self._vadr].copy(), float(self.data.time)
            )

    def command(self, q: np.ndarray) -> None:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.spec.nu,) or not np.all(np.isfinite(q)):
            raise ValueError(f"command must be finite with shape ({self.spec.nu},)")
        with self.lock:
            self.data.ctrl[self._ctrl] = q

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds pass for this robot (:meth:`World.advance`: whole timesteps, so a
        60 Hz tick is 8 or 9 steps of 2 ms, keeping simulated time in step with the control
        clock; with other robots, as far as the slowest has come)."""
        self.world.advance(self.index, dt)

    def qpos(self) -> np.ndarray:
        """A copy of the full simulator configuration (for renderers and recorders)."""
        with self.lock:
            return self.data.qpos.copy()

    @property
    def state_size(self) -> int:
        return int(mujoco.mj_stateSize(self.model, STATE_SPEC))

    def sim_state(self) -> np.ndarray:
        """The full integration state (time, qpos, qvel, controls, warm start, ...) as one vector: what an
        episode keeps so that it can be restored exactly and re-rendered later."""
        out = np.empty(self.state_size)
        with self.lock:
            mujoco.mj_getState(self.model, self.data, out, STATE_SPEC)
        return out

    def qpos_of(self, state: np.ndarray) -> np.ndarray:
        return qpos_of_state(self.model, state)

    def set_scene_state(self, state: np.ndarray) -> None:
        """Put the scene and this robot back as they were in ``state`` (:meth:`sim_state`). Alone
        in its world, that is :meth:`set_sim_state`; beside other robots, they stay where they
        are, moving as they were, and the time goes on (their operators' arms must not jump, and
        their recordings' clock must not run back)."""
        others = [b for b in self.world._backends.values() if b is not self]
        if not others:
            self.set_sim_state(state)
            return
        with self.lock:
            d = self.data
            now = float(d.time)
            kept = [
                (b, d.qpos[b._own_q].copy(), d.qvel[b._own_v].copy(), d.ctrl[b._ctrl].copy()) for b in others
            ]
            self.set_sim_state(state)
            d.time = now
            for b, q, v, u in kept:
                d.qpos[b._own_q], d.qvel[b._own_v], d.ctrl[b._ctrl] = q, v, u
            mujoco.mj_forward(self.model, d)
            self.world.sync_clocks()

    def set_sim_state(self, state: np.ndarray) -> None:
        """Restore a state from :meth:`sim_state` (the controls are set from the same vector)."""
        state = np.asarray(state, dtype=float)
        if state.shape != (self.state_size,) or not np.all(np.isfinite(state)):
            raise ValueError(f"sim state must be finite with shape ({self.state_size},)")
        with self.lock:
            mujoco.mj_setState(self.model, self.data, state, STATE_SPEC)
            mujoco.mj_forward(self.model, self.data)
            self.world.sync_clocks()


def backends_in_scene(
    scene: str | Path | None, robots: Sequence[RobotSpec], kind: type[MujocoBackend] = MujocoBackend
) -> list[MujocoBackend]:
    """A backend (a ``kind``) for each robot in ``scene``: the one robot given, alone in it; or,
    for a scene that holds its own robots (``robots.toml``), all of them in one world, in the
    scene's order (``robots``: theirs, as loaded), at home, the scene as it starts."""
    placed = scene_robots(scene)
    if placed is None:
        if len(robots) != 1:
            raise SceneError(f"scene {scene} takes one robot, not {len(robots)}")
        return [kind(robots[0], scene)]
    if len(robots) != len(placed):
        raise SceneError(f"scene {scene} holds {len(placed)} robots, not {len(robots)}")
    world = World([(spec, p) for spec, (_, p) in zip(robots, placed, strict=True)], scene)
    out = [kind(spec, world=world, index=k) for k, spec in enumerate(robots)]
    world.reset()
    return out


def backend_in_scene(spec: RobotSpec, scene: str | Path | None, index: int | None = None) -> MujocoBackend:
    """``spec``'s backend in ``scene``: alone in it, or, in a scene that holds its own robots,
    as its robot ``index`` (None: the one named as ``spec``) beside the others
    (:func:`backends_in_scene`). What a dataset recorded in such a scene renders and replays on:
    its states are the whole world's."""
    placed = scene_robots(scene)
    if placed is None:
        return MujocoBackend(spec, scene)
    names = [n for n, _ in placed]
    if index is None:
        found = [k for k, n in enumerate(names) if Path(n).name == spec.name]
        if len(found) != 1:
            raise SceneError(f"scene {scene} holds {', '.join(names)}: say which is {spec.name}")
        index = found[0]
    if not 0 <= index < len(names):
        raise SceneError(f"scene {scene} holds {len(names)} robots, not a robot {index}")
    specs = [spec if k == index else load_robot(n) for k, n in enumerate(names)]
    return backends_in_scene(scene, specs)[index]
