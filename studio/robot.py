"""Robots as data: ``robots/<name>/robot.xml`` (MJCF) plus ``robots/<name>/robot.toml``.

The MJCF is the one kinematic source for MuJoCo and Pinocchio. The TOML names the joint groups,
end-effector sites, hand retargeting vectors and coupling, camera, limits, gains and home pose.
Strings holding a side placeholder are expanded once for the left side and once for the right,
so both sides share one description: ``{side}`` -> ``left`` / ``right``, ``{Side}`` -> ``Left`` /
``Right``, ``{LR}`` -> ``L`` / ``R``, ``{lr}`` -> ``l`` / ``r`` (``{LR}_index_proximal_joint``
names the real Inspire hand's ``L_index_proximal_joint``). A group whose joint names hold a
placeholder is one group per side (``left_hand``, ``right_hand``).

Robots are found by name in the folders of ``STUDIO_ROBOTS_PATH`` (``os.pathsep``-separated,
searched first) and then in the built-in ``robots/``; a folder path loads the robot there.
Adding a robot adds no Python.
"""

from __future__ import annotations

import math
import os
import sys
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import mujoco
import numpy as np

from studio.errors import RobotSpecError, unknown
from studio.hands import JOINT_NAMES as HUMAN_JOINTS

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

Side = Literal["left", "right"]
SIDES: tuple[Side, Side] = ("left", "right")
ROBOTS_DIR = Path(__file__).resolve().parent.parent / "robots"
#: Folders searched for robots by name before ``ROBOTS_DIR`` (``os.pathsep``-separated).
ROBOTS_PATH_ENV = "STUDIO_ROBOTS_PATH"
#: Side placeholders in robot.toml strings and what each becomes on the left and on the right.
SIDE_PLACEHOLDERS: tuple[tuple[str, str, str], ...] = (
    ("{side}", "left", "right"),
    ("{Side}", "Left", "Right"),
    ("{LR}", "L", "R"),
    ("{lr}", "l", "r"),
)
#: Faces of drawn meshes above which a robot renders slowly (full-resolution CAD meshes draw a
#: stereo pair 5-10x slower than decimated ones and make ``/api/meshes`` about 5x larger).
MESH_FACE_BUDGET = 100_000


class RobotSpecWarning(UserWarning):
    """A robot loads and works, but something about it will cost (speed, size)."""


@dataclass(frozen=True)
class VectorTerm:
    """One retargeting vector: from ``origin`` to ``task`` on the robot and on the human hand.

    ``mode`` "vector" matches the 3-D vector; "length" matches only its length (grippers).
    """

    origin: str
    task: str
    human: tuple[int, int]
    mode: Literal["vector", "length"] = "vector"


@dataclass(frozen=True)
class Coupling:
    """A passive joint driven by an actuated one: ``q[joint] = ratio * q[source] + offset``."""

    joint: str
    source: str
    ratio: float
    offset: float = 0.0


@dataclass(frozen=True)
class ArmSpec:
    side: Side
    joints: tuple[str, ...]
    ee_site: str
    anchor_site: str
    offset: tuple[float, float, float]


@dataclass(frozen=True)
class HandSpec:
    side: Side
    kind: Literal["dexterous", "gripper"]
    joints: tuple[str, ...]
    base_site: str
    alpha: float
    beta: float
    lowpass: float
    vectors: tuple[VectorTerm, ...]
    coupling: tuple[Coupling, ...]


@dataclass(frozen=True)
class NeckSpec:
    joints: tuple[str, ...]
    camera_site: str


@dataclass(frozen=True)
class CameraSpec:
    """Stereo head camera. ``fovy_deg`` is the vertical field of view of one eye's image."""

    site: str
    baseline: float
    width: int
    height: int
    fovy_deg: float
    fovx_deg: float

    def __post_init__(self) -> None:
        if not (0.0 < self.baseline < 0.5):
            raise RobotSpecError(f"camera baseline {self.baseline} m is outside (0, 0.5)")
        if self.width <= 0 or self.height <= 0:
            raise RobotSpecError(f"camera size {self.width}x{self.height} must be positive")


@dataclass(frozen=True)
class RobotSpec:
    """Everything the studio knows about one robot, validated against its MJCF.

    Arrays are in the action layout (``action_names``): for the reference robots arms 7 + 7,
    hands, then neck.
    """

    name: str
    description: str
    root: Path
    xml_path: Path
    action_names: tuple[str, ...]
    groups: dict[str, tuple[str, ...]]
    arms: tuple[ArmSpec, ArmSpec]
    hands: tuple[HandSpec, HandSpec]
    neck: NeckSpec
    camera: CameraSpec
    lower: np.ndarray = field(repr=False)
    upper: np.ndarray = field(repr=False)
    velocity: np.ndarray = field(repr=False)
    kp: np.ndarray = field(repr=False)
    kv: np.ndarray = field(repr=False)
    home: np.ndarray = field(repr=False)
    sites: tuple[str, ...] = field(repr=False)
    joint_types: dict[str, str] = field(repr=False)
    #: what differs for this robot on a task, by task name: ``objects`` (per episode) and
    #: ``grasp`` (fields that replace the task's own ``[grasp]``), from ``[tasks.<name>]``
    tasks: dict[str, dict[str, Any]] = field(default_factory=dict, repr=False)
    #: the shoulders' height above the floor (m): the first arm joints' mean height at rest
    shoulder_height: float = 0.0
    #: how far each arm's end-effector gets from its first joint (m, left, right): the most over
    #: sampled configurations of the arm within its limits
    reach: tuple[float, float] = (0.0, 0.0)
    #: the first arm joints' positions at rest (2, 3), m
    shoulders: np.ndarray = field(default_factory=lambda: np.zeros((2, 3)), repr=False)
    #: how far each hand reaches beyond its end-effector site (m, left, right): its farthest site
    hand_length: tuple[float, float] = (0.0, 0.0)
    #: every site's world pose (4, 4) and every joint's position at MuJoCo's zero configuration
    #: (qpos0), for the Pinocchio model's site frames (studio.kinematics.full_model)
    site_poses: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    qpos0: dict[str, float] = field(default_factory=dict, repr=False)

    @property
    def nu(self) -> int:
        """Length of the action vector."""
        return len(self.action_names)

    def indices(self, group: str) -> np.ndarray:
        """Action-vector indices of a group (``left_arm``, ``right_hand``, ``neck``, ...)."""
        if group not in self.groups:
            raise RobotSpecError(unknown("group", group, list(self.groups)))
        return np.array([self.action_names.index(j) for j in self.groups[group]], dtype=int)

    def couplings(self) -> tuple[Coupling, ...]:
        return tuple(c for h in self.hands for c in h.coupling)

    def joint_positions(self, action: np.ndarray) -> dict[str, float]:
        """Every joint's position (coupled ones included) for an action vector, by name."""
        q = {n: float(v) for n, v in zip(self.action_names, action, strict=True)}
        for c in self.couplings():
            q[c.joint] = c.ratio * q[c.source] + c.offset
        return q

    def closer(self, task: str) -> float:
        """How much nearer task ``task``'s work this robot stands than the scene places it (m;
        ``[tasks.<task>] closer``)."""
        return float(self.tasks.get(task, {}).get("closer", 0.0))

    def arm(self, side: Side) -> ArmSpec:
        return self.arms[SIDES.index(side)]

    def hand(self, side: Side) -> HandSpec:
        return self.hands[SIDES.index(side)]


def robot_dirs() -> tuple[Path, ...]:
    """The folders searched for robots by name, in order: ``STUDIO_ROBOTS_PATH``'s, then ``ROBOTS_DIR``."""
    extra = os.environ.get(ROBOTS_PATH_ENV, "")
    return (*(Path(p).expanduser() for p in extra.split(os.pathsep) if p), ROBOTS_DIR)


def _search_dirs(robots_dir: Path | Sequence[Path] | None) -> tuple[Path, ...]:
    if robots_dir is None:
        return robot_dirs()
    return (Path(robots_dir),) if isinstance(robots_dir, (str, Path)) else tuple(Path(d) for d in robots_dir)


def list_robots(robots_dir: Path | Sequence[Path] | None = None) -> list[str]:
    """Names of the robots found by name (folders holding a robot.toml), sorted.

    Args:
        robots_dir: the folder, or folders, to look in (default: :func:`robot_dirs`).
    """
    return sorted({p.parent.name for d in _search_dirs(robots_dir) for p in d.glob("*/robot.toml")})


def find_robot(name_or_path: str | Path, robots_dir: Path | Sequence[Path] | None = None) -> Path:
    """The folder of a robot given by folder path or by name (the first of the search folders
    that holds it, see :func:`robot_dirs`).

    Raises:
        RobotSpecError: for neither, listing the robots there are.
    """
    path = Path(name_or_path).expanduser()
    if (path / "robot.toml").exists():
        return path
    dirs = _search_dirs(robots_dir)
    for d in dirs:
        if (d / str(name_or_path) / "robot.toml").exists():
            return d / str(name_or_path)
    where = ", ".join(str(d) for d in dirs)
    raise RobotSpecError(
        unknown("robot", str(name_or_path), list_robots(dirs))
        + f" (looked in {where}; add folders with {ROBOTS_PATH_ENV})"
    )


def load_robot(name_or_path: str | Path, robots_dir: Path | Sequence[Path] | None = None) -> RobotSpec:
    """Load and validate a robot by name or by folder path.

    Args:
        name_or_path: a robot folder (holding robot.xml and robot.toml), or the name of one in
            the search folders (:func:`robot_dirs`).
        robots_dir: search these folders by name instead.

    Raises:
        RobotSpecError: naming the offending key and what is valid.

    Warns:
        RobotSpecWarning: where the drawn meshes exceed :data:`MESH_FACE_BUDGET` faces.
    """
    path = find_robot(name_or_path, robots_dir)
    xml = path / "robot.xml"
    if not xml.exists():
        raise RobotSpecError(f"{path}: robot.toml needs a robot.xml beside it")
    try:
        data = tomllib.loads((path / "robot.toml").read_text())
    except tomllib.TOMLDecodeError as e:
        raise RobotSpecError(f"{path / 'robot.toml'}: {e}") from e
    try:
        model = mujoco.MjModel.from_xml_path(str(xml))
    except ValueError as e:
        raise RobotSpecError(f"{xml}: MuJoCo cannot load it: {e}") from e
    spec = _build(data, path, xml, model)
    faces = drawn_mesh_faces(model)
    if faces > MESH_FACE_BUDGET:
        warnings.warn(
            f"robot {spec.name!r} ({xml}) draws {faces} mesh faces, over the budget of "
            f"{MESH_FACE_BUDGET}: it will render slowly and its /api/meshes will be large; decimate "
            "its meshes (e.g. `studio robots import ... --faces N`)",
            RobotSpecWarning,
            stacklevel=2,
        )
    return spec


def drawn_mesh_faces(model: mujoco.MjModel) -> int:
    """Faces of the meshes the model's geoms draw (each mesh counted once per geom using it). Geoms
    in groups 3-5 (collision geometry) are not drawn by the head camera or the browser."""
    drawn = (model.geom_type == int(mujoco.mjtGeom.mjGEOM_MESH)) & (model.geom_group <= 2)
    ids = model.geom_dataid[drawn]
    return int(model.mesh_facenum[ids[ids >= 0]].sum())


def _has_side(text: str) -> bool:
    return any(ph in text for ph, _, _ in SIDE_PLACEHOLDERS)


def _expand(value: Any, side: str) -> Any:
    """``value`` (a string, or lists and tables of them) with the side placeholders filled in for
    ``side`` ("left" or "right"; anything else leaves them)."""
    if isinstance(value, str):
        if side in SIDES:
            k = SIDES.index(side)
            for placeholder, *names in SIDE_PLACEHOLDERS:
                value = value.replace(placeholder, names[k])
        return value
    if isinstance(value, list):
        return [_expand(v, side) for v in value]
    if isinstance(value, dict):
        return {_expand(k, side): _expand(v, side) for k, v in value.items()}
    return value


def _req(table: dict[str, Any], key: str, where: str) -> Any:
    if key not in table:
        raise RobotSpecError(f"{where}: missing key {key!r}; present: {', '.join(table) or '(none)'}")
    return table[key]


def _build(data: dict[str, Any], root: Path, xml: Path, model: mujoco.MjModel) -> RobotSpec:
    where = str(root / "robot.toml")
    joint_names = [model.joint(i).name for i in range(model.njnt)]
    site_names = [model.site(i).name for i in range(model.nsite)]
    body_names = [model.body(i).name for i in range(model.nbody)]
    for i in range(model.njnt):
        if int(model.jnt_type[i]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
            raise RobotSpecError(f"{xml}: joint {joint_names[i]!r} is not a hinge or slide (fixed base only)")
    # Pinocchio makes a frame of every body, joint and site: a joint named like a body or a site
    # gives two frames of one name, and buildReducedModel fails ("Several frames match the filter").
    clashes = sorted(set(joint_names) & (set(body_names) | set(site_names)))
    if clashes:
        raise RobotSpecError(
            f"{xml}: joint(s) {', '.join(clashes)} share their name with a body or a site; Pinocchio "
            "would make two frames of one name (rename the joints, e.g. with a '_joint' suffix)"
        )
    if model.nu > 0:
        actuators = [model.actuator(i).name or f"#{i}" for i in range(model.nu)]
        raise RobotSpecError(
            f"{xml}: has actuators ({', '.join(actuators)}); the studio adds its own position "
            "actuators from robot.toml [gains], one per action joint: remove them from robot.xml"
        )
    if model.nbody > 1 and (np.any(model.body_pos[1] != 0) or np.any(model.body_quat[1] != [1, 0, 0, 0])):
        raise RobotSpecError(f"{xml}: the root body must sit at the identity (Pinocchio drops its pose)")

    def joint(name: str, ctx: str) -> str:
        if name not in joint_names:
            raise RobotSpecError(f"{where}: {ctx}: " + unknown("joint", name, joint_names))
        return name

    def site(name: str, ctx: str) -> str:
        if name not in site_names:
            raise RobotSpecError(f"{where}: {ctx}: " + unknown("site", name, site_names))
        return name

    raw_groups = _req(data, "groups", where)
    groups: dict[str, tuple[str, ...]] = {}
    for g, names in raw_groups.items():
        per_side = any(_has_side(n) for n in names)
        for s in SIDES if per_side else ("",):
            key = f"{s}_{g}" if per_side else g
            groups[key] = tuple(joint(_expand(n, s), f"groups.{g}") for n in names)
    for needed in ("left_arm", "right_arm", "left_hand", "right_hand", "neck"):
        if needed not in groups:
            raise RobotSpecError(
                f"{where}: groups must define arm, hand ({{side}}) and neck; have {list(groups)}"
            )

    action_names: list[str] = []
    for g in _req(data, "action", where):
        keys = [k for k in (f"left_{g}", f"right_{g}", g) if k in groups]
        if not keys:
            raise RobotSpecError(f"{where}: action: " + unknown("group", g, list(raw_groups)))
        for k in keys:
            action_names.extend(groups[k])
    if len(set(action_names)) != len(action_names):
        raise RobotSpecError(f"{where}: a joint appears twice in the action layout")

    arm_t = _req(data, "arm", where)
    hand_t = _req(data, "hand", where)
    arms = []
    hands = []
    for s in SIDES:
        a = _expand(arm_t, s)
        offset = [float(x) for x in a.get("offset", [0.0, 0.0, 0.0])]
        if len(offset) != 3:
            raise RobotSpecError(f"{where}: arm.offset must have 3 numbers (metres), got {offset}")
        arms.append(
            ArmSpec(
                s,
                groups[f"{s}_arm"],
                site(_req(a, "ee_site", "arm"), "arm.ee_site"),
                site(_req(a, "anchor_site", "arm"), "arm.anchor_site"),
                (offset[0], offset[1], offset[2]),
            )
        )
        h = _expand(hand_t, s)
        kind = _req(h, "kind", "hand")
        if kind not in ("dexterous", "gripper"):
            raise RobotSpecError(f"{where}: hand.kind {kind!r}; kinds: dexterous, gripper")
        vectors = []
        for v in _req(h, "vectors", "hand"):
            o, t = v["robot"]
            hn = []
            for jn in v["human"]:
                if jn not in HUMAN_JOINTS:
                    raise RobotSpecError(
                        f"{where}: hand.vectors: " + unknown("hand joint", jn, list(HUMAN_JOINTS))
                    )
                hn.append(HUMAN_JOINTS.index(jn))
            mode = v.get("mode", "vector")
            if mode not in ("vector", "length"):
                raise RobotSpecError(f"{where}: hand.vectors mode {mode!r}; modes: vector, length")
            vectors.append(VectorTerm(site(o, "hand.vectors"), site(t, "hand.vectors"), (hn[0], hn[1]), mode))
        coupling = tuple(
            Coupling(
                joint(c["joint"], "hand.coupling"),
                joint(c["source"], "hand.coupling"),
                float(c["ratio"]),
                float(c.get("offset", 0.0)),
            )
            for c in h.get("coupling", [])
        )
        for c in coupling:
            if c.source not in groups[f"{s}_hand"]:
                raise RobotSpecError(f"{where}: coupling source {c.source!r} is not an actuated hand joint")
        hands.append(
            HandSpec(
                s,
                kind,
                groups[f"{s}_hand"],
                site(_req(h, "base_site", "hand"), "hand.base_site"),
                float(h.get("alpha", 1.0)),
                float(h.get("beta", 0.0)),
                float(h.get("lowpass", 1.0)),
                tuple(vectors),
                coupling,
            )
        )

    coupled = {c.joint for h in hands for c in h.coupling}
    loose = [n for n in joint_names if n not in action_names and n not in coupled]
    if loose:
        raise RobotSpecError(f"{where}: joints neither in the action layout nor coupled: {', '.join(loose)}")

    neck_t = _req(data, "neck", where)
    neck = NeckSpec(groups["neck"], site(_req(neck_t, "camera_site", "neck"), "neck.camera_site"))
    for n in neck.joints:
        axis = model.jnt_axis[model.joint(n).id]
        if np.sum(np.abs(axis) > 1e-9) != 1:
            raise RobotSpecError(f"{xml}: neck joint {n!r} axis {axis} must be a principal axis")

    cam_t = _req(data, "camera", where)
    width, height = int(cam_t["width"]), int(cam_t["height"])
    fovx, fovy = _crop_fov(
        cam_t.get("source_fov_deg"), cam_t.get("source_size"), width, height, cam_t.get("fovy_deg")
    )
    camera = CameraSpec(
        site(cam_t["site"], "camera.site"), float(cam_t["baseline"]), width, height, fovy, fovx
    )

    ids = [model.joint(n).id for n in action_names]
    lower = model.jnt_range[ids, 0].copy()
    upper = model.jnt_range[ids, 1].copy()
    if not np.all(model.jnt_limited[ids]):
        bad = [n for n, i in zip(action_names, ids, strict=True) if not model.jnt_limited[i]]
        raise RobotSpecError(f"{xml}: every action joint needs a range; unlimited: {', '.join(bad)}")

    def per_group(table: dict[str, Any], key: str | None, ctx: str) -> np.ndarray:
        out = np.zeros(len(action_names))
        for g in ("arm", "hand", "neck"):
            if g not in table:
                raise RobotSpecError(f"{where}: {ctx} needs arm, hand and neck; have {list(table)}")
            val = table[g] if key is None else _req(table[g], key, f"{ctx}.{g}")
            for k in (f"left_{g}", f"right_{g}", g):
                if k in groups:
                    out[[action_names.index(j) for j in groups[k]]] = float(val)
        return out

    velocity = per_group(_req(_req(data, "limits", where), "velocity", "limits"), None, "limits.velocity")
    gains = _req(data, "gains", where)
    kp = per_group(gains, "kp", "gains")
    kv = per_group(gains, "kv", "gains")
    if np.any(velocity <= 0) or np.any(kp <= 0):
        raise RobotSpecError(f"{where}: velocity limits and kp must be positive")

    home = np.clip(np.zeros(len(action_names)), lower, upper)
    for s in SIDES:
        for k, v in _expand(data.get("home", {}), s).items():
            if k not in action_names:
                raise RobotSpecError(f"{where}: home: " + unknown("action joint", k, action_names))
            home[action_names.index(k)] = float(v)
    if np.any(home < lower - 1e-9) or np.any(home > upper + 1e-9):
        raise RobotSpecError(f"{where}: home pose lies outside the joint ranges")

    types = {
        n: (
            "slide" if int(model.jnt_type[model.joint(n).id]) == int(mujoco.mjtJoint.mjJNT_SLIDE) else "hinge"
        )
        for n in joint_names
    }
    return RobotSpec(
        name=str(data.get("name", root.name)),
        description=str(data.get("description", "")),
        root=root,
        xml_path=xml,
        action_names=tuple(action_names),
        groups=groups,
        arms=(arms[0], arms[1]),
        hands=(hands[0], hands[1]),
        neck=neck,
        camera=camera,
        lower=lower,
        upper=upper,
        velocity=velocity,
        kp=kp,
        kv=kv,
        home=home,
        sites=tuple(site_names),
        joint_types=types,
        tasks=_tasks(data.get("tasks", {}), where),
        **_reach(model, arms, home, action_names),
    )


def _reach(model: mujoco.MjModel, arms: list[ArmSpec], home: np.ndarray, action: list[str]) -> dict[str, Any]:
    """Shoulder positions and height, each arm's reach (seeded sampling), and the sites' poses at
    the zero configuration, from the model."""
    d = mujoco.MjData(model)
    mujoco.mj_kinematics(model, d)
    site_poses = {}
    for i in range(model.nsite):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = d.site_xmat[i].reshape(3, 3), d.site_xpos[i]
        site_poses[model.site(i).name] = T
    qpos0 = {model.joint(i).name: float(d.qpos[model.jnt_qposadr[i]]) for i in range(model.njnt)}
    for n, v in zip(action, home, strict=True):
        d.qpos[model.jnt_qposadr[model.joint(n).id]] = v
    mujoco.mj_kinematics(model, d)
    shoulders = np.array([d.xanchor[model.joint(a.joints[0]).id] for a in arms])
    hand = []
    for a in arms:
        site = model.site(a.ee_site).id
        root = int(model.site_bodyid[site])
        inside = [i for i in range(model.nsite) if _descends(model, int(model.site_bodyid[i]), root)]
        hand.append(max(float(np.linalg.norm(d.site_xpos[i] - d.site_xpos[site])) for i in inside))
    rng = np.random.default_rng(0)
    reach = []
    for k, a in enumerate(arms):
        ids = [model.joint(n).id for n in a.joints]
        adr = model.jnt_qposadr[ids]
        lo, hi = model.jnt_range[ids, 0], model.jnt_range[ids, 1]
        site = model.site(a.ee_site).id
        far = 0.0
        for _ in range(400):
            d.qpos[adr] = rng.uniform(lo, hi)
            mujoco.mj_kinematics(model, d)
            far = max(far, float(np.linalg.norm(d.site_xpos[site] - shoulders[k])))
        reach.append(far)
    return {
        "shoulders": shoulders,
        "shoulder_height": float(shoulders[:, 2].mean()),
        "reach": (reach[0], reach[1]),
        "hand_length": (hand[0], hand[1]),
        "site_poses": site_poses,
        "qpos0": qpos0,
    }


def _descends(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return body == root


def _tasks(table: Any, where: str) -> dict[str, dict[str, Any]]:
    """``[tasks.<name>]``: per task, ``objects`` (a positive count), ``grasp`` (a table) and
    ``closer`` (m: how much nearer the scene's work the robot stands)."""
    if not isinstance(table, dict):
        raise RobotSpecError(f"{where}: [tasks] must be a table of tasks")
    out: dict[str, dict[str, Any]] = {}
    for name, t in table.items():
        if not isinstance(t, dict) or set(t) - {"objects", "grasp", "closer"}:
            raise RobotSpecError(f"{where}: [tasks.{name}] takes objects, grasp and closer")
        closer = t.get("closer", 0.0)
        if not isinstance(closer, int | float) or isinstance(closer, bool) or not -0.2 <= closer <= 0.2:
            raise RobotSpecError(
                f"{where}: [tasks.{name}] closer must be a number of metres within -0.2..0.2"
            )
        if "objects" in t and (not isinstance(t["objects"], int) or t["objects"] < 1):
            raise RobotSpecError(f"{where}: [tasks.{name}] objects must be a positive integer")
        if "grasp" in t and not isinstance(t["grasp"], dict):
            raise RobotSpecError(f"{where}: [tasks.{name}] grasp must be a table")
        out[str(name)] = dict(t)
    return out


def _crop_fov(source_fov: Any, source_size: Any, width: int, height: int, fovy: Any) -> tuple[float, float]:
    """Field of view (x, y) in degrees of a centred width x height crop of a source image."""
    if fovy is not None:
        fy = float(fovy)
        return math.degrees(2 * math.atan(math.tan(math.radians(fy) / 2) * width / height)), fy
    if source_fov is None or source_size is None:
        raise RobotSpecError("camera needs fovy_deg, or source_fov_deg with source_size")
    (fovx_s, fovy_s), (w_s, h_s) = source_fov, source_size
    if width > w_s or height > h_s:
        raise RobotSpecError(f"camera crop {width}x{height} is larger than the source {w_s}x{h_s}")
    fx = (w_s / 2) / math.tan(math.radians(fovx_s) / 2)
    fy = (h_s / 2) / math.tan(math.radians(fovy_s) / 2)
    return (math.degrees(2 * math.atan((width / 2) / fx)), math.degrees(2 * math.atan((height / 2) / fy)))
