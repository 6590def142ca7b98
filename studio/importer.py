"""Import a robot from a URDF or an MJCF: ``studio robots import SOURCE --name NAME``.

The source goes through MuJoCo's own compiler (a URDF's mimic joints become joint equalities
there) and comes out as ``robots/NAME/``: a ``robot.xml`` the studio loads, decimated meshes, a
NOTICE of what was changed and, when the folder has none yet, a ``robot.toml`` skeleton that
lists what is still to fill in. What the import does to the model:

- every joint that no ``keep`` pattern matches is welded (deleted: its child body is fixed to
  its parent), and so is every mimic joint whose source was welded; a kept mimic joint becomes
  a coupling in ``robot.toml`` (``[hand] coupling``) and its equality leaves the MJCF, since
  the studio adds its own from ``robot.toml``;
- a link with no geometry, joint or child (a URDF "frame" such as a fingertip) becomes a site
  of the same name on its parent;
- visual geoms (MuJoCo gives a URDF's ``<visual>`` contype 0, conaffinity 0) go to group 1 and
  never collide; collision geoms go to group 3, which neither the head camera nor the browser
  draws;
- visual meshes are decimated to a face budget shared by the whole robot (in proportion to
  each mesh's faces), collision meshes to a small one each (MuJoCo collides with their convex
  hulls), all written as binary STL under ``meshes/``;
- actuators, sensors, tendons and keyframes are dropped (the studio adds position actuators
  from ``robot.toml``'s gains); a floating base is refused (legs and torso must be welded);
- MJCF fragments (``attach``: ``FILE.xml@BODY``) are attached to named bodies: a neck gimbal
  with its camera, a gripper where the source has no hand.

A recipe (``robots/NAME/import.toml``, the same fields as the command line) rebuilds a robot
from its source with ``studio robots import --recipe robots/NAME/import.toml``.
"""

from __future__ import annotations

import importlib.metadata
import re
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import trimesh

from studio.errors import RobotSpecError
from studio.sim import attach_quiet

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

#: the face budget of a robot's visual meshes together (about 36 ms for a 480x640 stereo pair
#: on two CPU cores at 64k faces, and /api/meshes about 2.7 MB)
DEFAULT_FACES = 60_000
#: faces per collision mesh (MuJoCo collides with the convex hull of what is left)
COLLISION_FACES = 200
VISUAL_GROUP = 1
COLLISION_GROUP = 3

#: side tokens a joint, link or site name may carry, and the robot.toml placeholder for each
SIDE_TOKENS: tuple[tuple[str, str, str], ...] = (
    ("left", "right", "{side}"),
    ("Left", "Right", "{Side}"),
    ("L", "R", "{LR}"),
    ("l", "r", "{lr}"),
)
_HAND_WORDS = ("thumb", "index", "middle", "ring", "pinky", "little", "finger", "gripper", "jaw", "hand")
_NECK_WORDS = ("neck", "head")


@dataclass(frozen=True)
class ImportConfig:
    """What ``studio robots import`` does.

    Args:
        source: a URDF (``.urdf``) or MJCF (``.xml``) file, or ``pkg:PACKAGE/PATH`` for a file
            inside an installed Python package (``pkg:fourier_robot_descriptions/...``).
        name: the robot's name and folder (``robots/NAME``).
        keep: regular expressions (full match) of the joints to keep; every other joint is welded
            (an attached fragment's joints are always kept).
        attach: MJCF fragments to attach, each ``FILE.xml@BODY`` (the fragment's top-level bodies
            go under BODY, each at its own pos/quat); paths relative to the recipe.
        sites: sites to add, each ``NAME@BODY:x,y,z`` or ``NAME@BODY:x,y,z:qw,qx,qy,qz`` (m, in
            the body's frame): end-effector sites in the studio's hand convention (x toward the
            fingers, z out of the back of the hand), a torso anchor.
        armature: ``REGEX=VALUE`` rotor inertia (kg m^2) for the kept joints the pattern matches,
            where the source gives none (a URDF cannot); light linkage fingers need some to
            simulate stably under the studio's position servos.
        damping: ``REGEX=VALUE`` joint damping (N m s/rad) the same way.
        faces: the face budget of all visual meshes together.
        collision_faces: the face budget of each collision mesh.
        out: the robots folder the robot is written into.
        license: the source's license file to copy beside the robot (default: a LICENSE found in
            or above the source's folder).
        description: the robot's one-line description (robot.toml skeleton and NOTICE).
        stand: put the source's root link under a new root body ``base`` at the floor, lifted so
            that the robot's lowest point (at the source's zero pose) touches the floor: a
            humanoid whose URDF starts at the pelvis then stands on the studio's floor.
    """

    source: str
    name: str
    keep: tuple[str, ...] = ()
    attach: tuple[str, ...] = ()
    sites: tuple[str, ...] = ()
    armature: tuple[str, ...] = ()
    damping: tuple[str, ...] = ()
    faces: int = DEFAULT_FACES
    collision_faces: int = COLLISION_FACES
    out: Path = Path("robots")
    license: str | None = None
    description: str = ""
    stand: bool = False

    def __post_init__(self) -> None:
        if not re.fullmatch(r"[A-Za-z0-9_\-]+", self.name):
            raise RobotSpecError(f"robot name {self.name!r}: use letters, digits, '_' and '-' only")
        if self.faces < 100 or self.collision_faces < 8:
            raise RobotSpecError(f"face budgets {self.faces}, {self.collision_faces} are too small")
        for p in self.keep:
            try:
                re.compile(p)
            except re.error as e:
                raise RobotSpecError(f"keep pattern {p!r}: {e}") from e
        for a in self.attach:
            if "@" not in a:
                raise RobotSpecError(f"attach {a!r}: write FILE.xml@BODY")
        for st in self.sites:
            _parse_site(st)
        for item in (*self.armature, *self.damping):
            _parse_setting(item)


@dataclass
class ImportReport:
    """What an import did and what is left to do."""

    folder: Path
    welded: list[str] = field(default_factory=list)
    kept: list[str] = field(default_factory=list)
    couplings: list[tuple[str, str, float, float]] = field(default_factory=list)
    sites_from_links: list[str] = field(default_factory=list)
    dropped: list[str] = field(default_factory=list)
    faces_before: int = 0
    faces_after: int = 0
    wrote_skeleton: bool = False
    problems: list[str] = field(default_factory=list)

    def lines(self) -> list[str]:
        out = [
            f"wrote {self.folder / 'robot.xml'}",
            f"kept {len(self.kept)} joints, welded {len(self.welded)}, "
            f"{len(self.couplings)} mimic joints as coupling",
            f"visual meshes: {self.faces_before} faces -> {self.faces_after}",
        ]
        if self.sites_from_links:
            out.append(f"links as sites: {', '.join(self.sites_from_links)}")
        out += [f"dropped: {d}" for d in self.dropped]
        if self.wrote_skeleton:
            out.append(f"wrote a robot.toml skeleton: {self.folder / 'robot.toml'} (fill in the TODOs)")
        if self.problems:
            out.append("robot.toml is not complete yet:")
            out += [f"  - {p}" for p in self.problems]
        else:
            out.append("robot.toml checks out: the robot loads")
        return out


def load_recipe(path: Path, **overrides: Any) -> ImportConfig:
    """An :class:`ImportConfig` from a recipe file; relative paths are the recipe's folder's.

    ``overrides`` (not None) replace the recipe's values (``source`` to import from elsewhere).
    """
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise RobotSpecError(f"{path}: {e}") from e
    known = set(ImportConfig.__dataclass_fields__)
    extra = sorted(set(data) - known)
    if extra:
        raise RobotSpecError(f"{path}: unknown keys {', '.join(extra)}; keys: {', '.join(sorted(known))}")
    base = path.parent
    src = str(data.get("source", ""))
    if src and not src.startswith("pkg:") and not Path(src).is_absolute():
        src = str((base / src).resolve())
    attach = tuple(
        a
        if Path(a.split("@")[0]).is_absolute()
        else str((base / a.split("@")[0]).resolve()) + "@" + a.split("@")[1]
        for a in data.get("attach", [])
    )
    lic = data.get("license")
    if lic and not Path(lic).is_absolute():
        lic = str((base / lic).resolve())
    cfg = ImportConfig(
        source=src,
        name=str(data.get("name", base.name)),
        keep=tuple(data.get("keep", ())),
        attach=attach,
        sites=tuple(data.get("sites", ())),
        armature=tuple(data.get("armature", ())),
        damping=tuple(data.get("damping", ())),
        faces=int(data.get("faces", DEFAULT_FACES)),
        collision_faces=int(data.get("collision_faces", COLLISION_FACES)),
        out=base.parent,
        license=lic,
        description=str(data.get("description", "")),
        stand=bool(data.get("stand", False)),
    )
    return replace(cfg, **{k: v for k, v in overrides.items() if v is not None})


def resolve_source(source: str) -> Path:
    """The file a source names (``pkg:PACKAGE/PATH`` inside an installed package)."""
    if source.startswith("pkg:"):
        pkg, _, rel = source[4:].partition("/")
        try:
            root = resources.files(pkg)
        except ModuleNotFoundError as e:
            raise RobotSpecError(
                f"source {source!r}: package {pkg!r} is not installed (pip install it)"
            ) from e
        path = Path(str(root)) / rel
    else:
        path = Path(source).expanduser()
    if not path.is_file():
        raise RobotSpecError(f"source {source!r}: no such file ({path})")
    return path


def side_template(name: str) -> tuple[str, str] | None:
    """``(template, side)`` for a name carrying a side token (``L_index_joint`` ->
    ``({LR}_index_joint, left)``), or None."""
    for left, right, ph in SIDE_TOKENS:
        for tok, side in ((left, "left"), (right, "right")):
            pat = rf"(^|_){re.escape(tok)}(_|$)"
            m = re.search(pat, name)
            if m:
                return name[: m.start()] + m.group(1) + ph + m.group(2) + name[m.end() :], side
    return None


def import_robot(cfg: ImportConfig) -> ImportReport:
    """Import ``cfg.source`` as ``cfg.out / cfg.name``; see the module docstring.

    Raises:
        RobotSpecError: the source cannot be read or compiled, a floating base, nothing kept,
            an attach target or fragment that does not exist.
    """
    src = resolve_source(cfg.source)
    folder = cfg.out / cfg.name
    report = ImportReport(folder)
    spec = _load_source(src)
    _refuse_free_joints(spec, src)
    if cfg.stand:
        _stand(spec, src)

    for kind, elems in (
        ("actuator", list(spec.actuators)),
        ("sensor", list(spec.sensors)),
        ("tendon", list(spec.tendons)),
        ("keyframe", list(spec.keys)),
    ):
        for e in elems:
            report.dropped.append(f"{kind} {e.name or '(unnamed)'}")
            spec.delete(e)

    attached: set[str] = set()
    for a in cfg.attach:
        attached |= set(_attach(spec, a))
    patterns = [re.compile(p) for p in cfg.keep]
    joints = {j.name: j for j in spec.joints}
    mimic: dict[str, tuple[str, float, float]] = {}
    for eq in list(spec.equalities):
        if eq.type == mujoco.mjtEq.mjEQ_JOINT and eq.name1 in joints and eq.name2 in joints:
            d = np.asarray(eq.data, dtype=float)
            if np.any(np.abs(d[2:5]) > 1e-12):
                raise RobotSpecError(
                    f"{src}: joint {eq.name1!r} follows {eq.name2!r} by a polynomial; only linear"
                )
            mimic[eq.name1] = (eq.name2, float(d[1]), float(d[0]))
        else:
            report.dropped.append(f"equality {eq.name or eq.type}")
        spec.delete(eq)
    kept = {n for n in joints if n not in mimic and (n in attached or any(p.fullmatch(n) for p in patterns))}
    kept |= {n for n, (s, _, _) in mimic.items() if s in kept}
    if not kept:
        raise RobotSpecError(f"{src}: no joint matches keep {list(cfg.keep)}; joints: {', '.join(joints)}")
    for n, j in joints.items():
        if n in kept:
            report.kept.append(n)
        else:
            report.welded.append(n)
            spec.delete(j)
    report.couplings = [(n, s, r, o) for n, (s, r, o) in mimic.items() if n in kept]
    for attr, items in (("armature", cfg.armature), ("damping", cfg.damping)):
        for item in items:
            pattern, value = _parse_setting(item)
            for j in spec.joints:
                if pattern.fullmatch(j.name):
                    setattr(j, attr, value if attr == "armature" else [value, 0.0, 0.0])

    meshdir = _mesh_root(spec, src)
    report.sites_from_links = _frames_to_sites(spec)
    for st in cfg.sites:
        name, body, pos, quat = _parse_site(st)
        b = spec.body(body)
        if b is None:
            raise RobotSpecError(
                f"site {st!r}: no body {body!r}; bodies: {', '.join(x.name for x in spec.bodies)}"
            )
        b.add_site(name=name, pos=list(pos), quat=list(quat), size=[0.008, 0.008, 0.008], group=4)
    _sort_geoms(spec)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "meshes").mkdir(exist_ok=True)
    for old in (folder / "meshes").glob("*.stl"):
        old.unlink()
    report.faces_before, report.faces_after = _decimate_meshes(spec, meshdir, folder / "meshes", cfg)
    abs_meshes = str((folder / "meshes").resolve())
    spec.meshdir = abs_meshes
    spec.modelname = cfg.name
    try:
        with attach_quiet():
            text = spec.to_xml()
    except ValueError as e:
        raise RobotSpecError(f"{src}: the imported model does not compile: {e}") from e
    text = _flatten_frames(text)
    first, _, rest = (
        text.replace(f'meshdir="{abs_meshes}/"', 'meshdir="meshes/"')
        .replace(f'meshdir="{abs_meshes}"', 'meshdir="meshes"')
        .partition("\n")
    )
    note = f"  <!-- imported by `studio robots import` from {src.name}: see NOTICE.md and import.toml -->\n"
    xml = folder / "robot.xml"
    xml.write_text(first + "\n" + note + rest)
    try:
        model = mujoco.MjModel.from_xml_path(str(xml))
    except ValueError as e:
        raise RobotSpecError(f"{src}: the imported model does not compile: {e}") from e
    if model.nbody > 1 and (np.any(model.body_pos[1] != 0) or np.any(model.body_quat[1] != [1, 0, 0, 0])):
        raise RobotSpecError(f"{src}: the root link must sit at the identity (Pinocchio drops its pose)")
    _write_notice(cfg, src, report, folder)
    if not (folder / "robot.toml").exists():
        (folder / "robot.toml").write_text(_skeleton(cfg, model, report))
        report.wrote_skeleton = True
    report.problems = check_robot(folder)
    return report


def check_robot(folder: Path) -> list[str]:
    """What keeps ``folder`` from loading as a robot (empty when it loads)."""
    from studio.robot import load_robot

    try:
        load_robot(folder)
    except RobotSpecError as e:
        return [str(e)]
    return []


def _load_source(src: Path) -> mujoco.MjSpec:
    if src.suffix.lower() == ".urdf":
        try:
            tree = ET.parse(src)
        except ET.ParseError as e:
            raise RobotSpecError(f"{src}: not valid XML: {e}") from e
        root = tree.getroot()
        if root.tag != "robot":
            raise RobotSpecError(f"{src}: a URDF's root element is <robot>, found <{root.tag}>")
        for el in root.findall("mujoco"):
            root.remove(el)
        mj = ET.Element("mujoco")
        ET.SubElement(
            mj,
            "compiler",
            meshdir=str(src.parent),
            discardvisual="false",
            fusestatic="false",
            strippath="false",
            balanceinertia="true",
        )
        root.insert(0, mj)
        for mesh in root.iter("mesh"):
            fn = mesh.get("filename", "")
            if fn.startswith("package://"):
                mesh.set("filename", _package_path(src, fn))
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / src.name
            tree.write(path)
            try:
                return mujoco.MjSpec.from_file(str(path))
            except ValueError as e:
                raise RobotSpecError(f"{src}: MuJoCo cannot read it: {e}") from e
    try:
        return mujoco.MjSpec.from_file(str(src))
    except ValueError as e:
        raise RobotSpecError(f"{src}: MuJoCo cannot read it: {e}") from e


def _package_path(src: Path, filename: str) -> str:
    """A ``package://PKG/rest`` mesh path as a file: PKG is looked for in and above the URDF."""
    pkg, _, rest = filename[len("package://") :].partition("/")
    for d in [src.parent, *src.parents]:
        for cand in (d / pkg / rest, d / rest):
            if cand.exists():
                return str(cand)
    raise RobotSpecError(f"{src}: mesh {filename!r} not found in or above {src.parent}")


def _refuse_free_joints(spec: mujoco.MjSpec, src: Path) -> None:
    for j in spec.joints:
        if j.type in (mujoco.mjtJoint.mjJNT_FREE, mujoco.mjtJoint.mjJNT_BALL):
            raise RobotSpecError(
                f"{src}: joint {j.name!r} is a {j.type.name.removeprefix('mjJNT_').lower()} joint; "
                "the studio's robots have a fixed base (remove the floating base from the source)"
            )


def _stand(spec: mujoco.MjSpec, src: Path) -> None:
    """Re-root the model at a body ``base`` on the floor, the old root lifted onto its feet."""
    try:
        model = spec.compile()
    except ValueError as e:
        raise RobotSpecError(f"{src}: MuJoCo cannot compile it: {e}") from e
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    lowest = np.inf
    for g in range(model.ngeom):
        R, p = data.geom_xmat[g].reshape(3, 3), data.geom_xpos[g]
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
            mid = model.geom_dataid[g]
            v = model.mesh_vert[model.mesh_vertadr[mid] : model.mesh_vertadr[mid] + model.mesh_vertnum[mid]]
        else:
            c, h = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
            v = c + h * np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        lowest = min(lowest, float((p + v @ R.T)[:, 2].min()))
    old = spec.worldbody.first_body()
    if spec.body("base") is not None:
        raise RobotSpecError(f"{src}: a link is already named 'base'; stand needs that name for the new root")
    spec.copy_during_attach = True
    frame = spec.worldbody.add_body(name="base").add_frame(pos=[0.0, 0.0, -lowest])
    with attach_quiet():
        frame.attach_body(old, "", "")
    spec.delete(old)


def _mesh_root(spec: mujoco.MjSpec, src: Path) -> Path:
    d = Path(spec.meshdir) if spec.meshdir else Path()
    return d if d.is_absolute() else src.parent / d


def _attach(spec: mujoco.MjSpec, item: str) -> list[str]:
    """Attach a fragment (its equalities come along); returns its joints' names."""
    file, _, body_name = item.rpartition("@")
    path = Path(file)
    parent = spec.body(body_name)
    if parent is None:
        raise RobotSpecError(
            f"attach {item!r}: no body {body_name!r}; bodies: {', '.join(b.name for b in spec.bodies)}"
        )
    try:
        frag = mujoco.MjSpec.from_file(str(path))
    except ValueError as e:
        raise RobotSpecError(f"attach {item!r}: {e}") from e
    bodies = list(frag.worldbody.bodies)
    if not bodies:
        raise RobotSpecError(f"attach {item!r}: the fragment has no body")
    for root in bodies:
        frame = parent.add_frame()
        with attach_quiet():
            frame.attach_body(root, "", "")
    return [j.name for j in frag.joints]


def _flatten_frames(text: str) -> str:
    """The MJCF with every ``<frame>`` folded into its children's poses (attaching makes frames;
    Pinocchio's MJCF parser does not read them)."""
    root = ET.fromstring(text)

    def fold(parent: ET.Element) -> None:
        for i, child in enumerate(list(parent)):
            if child.tag != "frame":
                fold(child)
                continue
            odd = [a for a in ("euler", "axisangle", "xyaxes", "zaxis") if a in child.attrib]
            pf = np.array([float(x) for x in child.get("pos", "0 0 0").split()])
            qf = np.array([float(x) for x in child.get("quat", "1 0 0 0").split()])
            parent.remove(child)
            for k, grand in enumerate(list(child)):
                odd += [a for a in ("euler", "axisangle", "xyaxes", "zaxis") if a in grand.attrib]
                if odd:
                    raise RobotSpecError(f"cannot fold a frame with {', '.join(odd)}: use pos/quat")
                pc = np.array([float(x) for x in grand.get("pos", "0 0 0").split()])
                qc = np.array([float(x) for x in grand.get("quat", "1 0 0 0").split()])
                R = np.zeros(9)
                mujoco.mju_quat2Mat(R, qf)
                q = np.zeros(4)
                mujoco.mju_mulQuat(q, qf, qc)
                grand.set("pos", " ".join(f"{x:.9g}" for x in pf + R.reshape(3, 3) @ pc))
                grand.set("quat", " ".join(f"{x:.9g}" for x in q))
                parent.insert(i + k, grand)
            fold(parent)
            return

    fold(root)
    ET.indent(root, "  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def _parse_setting(item: str) -> tuple[re.Pattern[str], float]:
    """``REGEX=VALUE`` as (compiled pattern, value)."""
    pattern, eq, value = item.rpartition("=")
    try:
        if not eq:
            raise ValueError(item)
        return re.compile(pattern), float(value)
    except (ValueError, re.error) as e:
        raise RobotSpecError(f"joint setting {item!r}: write REGEX=VALUE ({e})") from e


def _parse_site(item: str) -> tuple[str, str, tuple[float, ...], tuple[float, ...]]:
    """``NAME@BODY:x,y,z[:qw,qx,qy,qz]`` as (name, body, pos, quat)."""
    try:
        head, *rest = item.split(":")
        name, body = head.split("@")
        pos = tuple(float(x) for x in rest[0].split(","))
        quat = tuple(float(x) for x in rest[1].split(",")) if len(rest) > 1 else (1.0, 0.0, 0.0, 0.0)
    except (ValueError, IndexError) as e:
        raise RobotSpecError(f"site {item!r}: write NAME@BODY:x,y,z or NAME@BODY:x,y,z:qw,qx,qy,qz") from e
    if len(pos) != 3 or len(quat) != 4 or len(rest) > 2 or not name or not body:
        raise RobotSpecError(f"site {item!r}: write NAME@BODY:x,y,z or NAME@BODY:x,y,z:qw,qx,qy,qz")
    return name, body, pos, quat


def _frames_to_sites(spec: mujoco.MjSpec) -> list[str]:
    """Links with nothing in them become sites on their parents (fingertip frames)."""
    out = []
    root = spec.worldbody.first_body()
    for b in list(spec.bodies):
        if b is spec.worldbody or b.name == (root.name if root else None):
            continue
        if (
            list(b.geoms)
            or list(b.joints)
            or list(b.bodies)
            or list(b.sites)
            or list(b.cameras)
            or b.mass > 1e-6
        ):
            continue
        parent = b.parent
        parent.add_site(name=b.name, pos=list(b.pos), quat=list(b.quat), size=[0.005, 0.005, 0.005], group=4)
        out.append(b.name)
        spec.delete(b)
    return out


def _sort_geoms(spec: mujoco.MjSpec) -> None:
    for g in spec.geoms:
        if g.contype == 0 and g.conaffinity == 0:
            g.group = VISUAL_GROUP
        else:
            g.group = COLLISION_GROUP
            g.rgba = [0.8, 0.3, 0.3, 0.4]


def _decimate_meshes(spec: mujoco.MjSpec, meshdir: Path, out: Path, cfg: ImportConfig) -> tuple[int, int]:
    """Decimate every mesh into ``out``; returns the faces drawn before and after (a mesh that two
    geoms draw counts twice)."""
    used: dict[str, set[int]] = {}
    uses: dict[str, int] = {}  # drawn geoms per mesh: the budget is on the faces drawn
    for g in spec.geoms:
        if g.type == mujoco.mjtGeom.mjGEOM_MESH:
            used.setdefault(g.meshname, set()).add(int(g.group))
            uses[g.meshname] = uses.get(g.meshname, 0) + int(g.group == VISUAL_GROUP)
    loaded: dict[str, trimesh.Trimesh] = {}
    for m in list(spec.meshes):
        if m.name not in used:
            spec.delete(m)
            continue
        if not m.file:
            raise RobotSpecError(f"mesh {m.name!r} has no file (inline meshes are not imported)")
        path = Path(m.file) if Path(m.file).is_absolute() else meshdir / m.file
        try:
            tm = trimesh.load(path, force="mesh", process=True)
        except (OSError, ValueError) as e:
            raise RobotSpecError(f"mesh {m.name!r}: cannot read {path}: {e}") from e
        if not isinstance(tm, trimesh.Trimesh) or len(tm.faces) == 0:
            raise RobotSpecError(f"mesh {m.name!r}: {path} holds no triangles")
        loaded[m.name] = tm
    visual = {n for n, groups in used.items() if VISUAL_GROUP in groups and n in loaded}
    before = sum(uses[n] * len(loaded[n].faces) for n in visual)
    share = _share(
        {n: len(loaded[n].faces) for n in visual}, {n: uses[n] for n in visual}, cfg.faces, floor=60
    )
    after = 0
    for m in list(spec.meshes):
        tm = loaded[m.name]
        target = share[m.name] if m.name in visual else cfg.collision_faces
        if len(tm.faces) > target:
            tm = _simplify(tm, target)
        if m.name in visual:
            after += uses[m.name] * len(tm.faces)
        fname = re.sub(r"[^A-Za-z0-9_.\-]", "_", m.name) + ".stl"
        tm.export(out / fname)
        m.file = fname
    return before, after


def _share(faces: dict[str, int], uses: dict[str, int], budget: int, floor: int) -> dict[str, int]:
    """Faces to keep per mesh: one scale for all, so that the faces drawn add up to ``budget``; no
    mesh below ``floor`` faces (or its own count) nor above its own count."""

    def keep(scale: float) -> dict[str, int]:
        return {n: min(f, max(min(f, floor), int(scale * f))) for n, f in faces.items()}

    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = (lo + hi) / 2
        if sum(uses[n] * k for n, k in keep(mid).items()) > budget:
            hi = mid
        else:
            lo = mid
    return keep(lo)


def _simplify(tm: trimesh.Trimesh, faces: int) -> trimesh.Trimesh:
    try:
        out = tm.simplify_quadric_decimation(face_count=faces)
    except (ImportError, ModuleNotFoundError) as e:  # pragma: no cover - a dependency
        raise RobotSpecError(
            "decimating meshes needs fast-simplification (pip install fast-simplification)"
        ) from e
    return out if len(out.faces) > 0 else tm


def _write_notice(cfg: ImportConfig, src: Path, report: ImportReport, folder: Path) -> None:
    lic = Path(cfg.license) if cfg.license else _find_license(src) or _package_license(cfg.source)
    dist = _distribution(cfg.source)
    if lic is not None and lic.is_file():
        shutil.copyfile(lic, folder / "LICENSE")
    lines = [
        f"# {cfg.name}: imported by `studio robots import`",
        "",
        f"{cfg.description}".strip() or "(no description)",
        "",
        f"Source: `{cfg.source}` ({src.name}"
        + (f", {dist.metadata['Name']} {dist.version}" if dist is not None else "")
        + "); its license is in `LICENSE` beside this file"
        if lic is not None
        else f"Source: `{cfg.source}` ({src.name}); no license file was found beside it: check its terms.",
        "",
        "What was changed from the source:",
        "",
        f"- joints welded (fixed), not in the studio's action: {', '.join(report.welded) or 'none'}",
        "- mimic joints kept as coupling (robot.toml) instead of MJCF equalities: "
        + (", ".join(f"{j} = {r:g} * {s} + {o:g}" for j, s, r, o in report.couplings) or "none"),
        f"- empty links made sites: {', '.join(report.sites_from_links) or 'none'}",
        f"- visual meshes decimated with fast-simplification (quadric): {report.faces_before} faces to "
        f"{report.faces_after}; collision meshes to at most {cfg.collision_faces} faces each; all as binary STL",
        "- visual geoms in group 1 with collisions off; collision geoms in group 3 (not drawn)",
        *(f"- joint armature {a} (kg m^2), none in the source" for a in cfg.armature),
        *(f"- joint damping {a} (N m s/rad), none in the source" for a in cfg.damping),
        *(f"- {d} removed" for d in report.dropped),
        *(f"- attached `{Path(a.split('@')[0]).name}` to body `{a.split('@')[1]}`" for a in cfg.attach),
        "",
        "Rebuild: `studio robots import --recipe robots/" + cfg.name + "/import.toml` (see the recipe).",
        "",
    ]
    (folder / "NOTICE.md").write_text("\n".join(lines))


def _distribution(source: str) -> importlib.metadata.Distribution | None:
    """The installed distribution a ``pkg:PACKAGE/PATH`` source comes from (None for a file)."""
    if not source.startswith("pkg:"):
        return None
    pkg = source[4:].partition("/")[0]
    for name in importlib.metadata.packages_distributions().get(pkg, []):
        try:
            return importlib.metadata.distribution(name)
        except importlib.metadata.PackageNotFoundError:
            continue
    return None


def _package_license(source: str) -> Path | None:
    """The license file a ``pkg:`` source's distribution installed (a wheel keeps it in its
    ``.dist-info``, not beside the package's files)."""
    dist = _distribution(source)
    if dist is None:
        return None
    for f in dist.files or []:
        if f.name.split(".")[0].upper() in ("LICENSE", "LICENCE", "COPYING"):
            path = Path(str(dist.locate_file(f)))
            if path.is_file():
                return path
    return None


def _find_license(src: Path) -> Path | None:
    for d in [src.parent, *src.parents][:4]:
        for name in ("LICENSE", "LICENSE.txt", "LICENSE.md", "COPYING"):
            if (d / name).is_file():
                return d / name
    return None


def _skeleton(cfg: ImportConfig, model: mujoco.MjModel, report: ImportReport) -> str:
    """A robot.toml with the groups guessed from the joint names and TODOs for the rest."""
    coupled = {j for j, _, _, _ in report.couplings}
    groups: dict[str, list[str]] = {"arm": [], "hand": [], "neck": []}
    for i in range(model.njnt):
        n = model.joint(i).name
        if n in coupled:
            continue
        t = side_template(n)
        low = n.lower()
        if t is None:
            group = "neck" if any(w in low for w in _NECK_WORDS) else "TODO"
            groups.setdefault(group, [])
            if n not in groups[group]:
                groups[group].append(n)
            continue
        tmpl, _ = t
        group = "hand" if any(w in low for w in _HAND_WORDS) else "arm"
        if tmpl not in groups[group]:
            groups[group].append(tmpl)

    def q(xs: list[str]) -> str:
        return "[" + ", ".join(f'"{x}"' for x in xs) + "]"

    coupling = []
    for j, s, r, o in report.couplings:
        tj, ts = side_template(j), side_template(s)
        if tj and ts and tj[1] == "left":
            coupling.append(f'  {{ joint = "{tj[0]}", source = "{ts[0]}", ratio = {r:g}, offset = {o:g} }},')
    sites = [model.site(i).name for i in range(model.nsite)]
    lines = [
        f"# {cfg.name}: written by `studio robots import`; fill in every TODO, then `studio robots`",
        "# checks it. Strings with {side}, {Side}, {LR} or {lr} are expanded for both sides.",
        f'name = "{cfg.name}"',
        f'description = "{cfg.description}"',
        'action = ["arm", "hand", "neck"]',
        "",
        "[groups]  # guessed from the joint names: check each",
        *(f"{g} = {q(v)}" for g, v in groups.items()),
        "",
        "[arm]",
        'ee_site = "TODO"      # a site on each wrist; sites: ' + ", ".join(sites),
        'anchor_site = "TODO"  # a site fixed on the torso at about eye height',
        "",
        "[hand]",
        'kind = "dexterous"  # or "gripper"',
        'base_site = "TODO"',
        "vectors = []  # TODO: { robot = [site, site], human = [joint, joint] } per vector",
        "coupling = [",
        *coupling,
        "]",
        "",
        "[neck]",
        'camera_site = "TODO"',
        "",
        "[camera]",
        'site = "TODO"',
        "baseline = 0.063",
        "width = 640",
        "height = 480",
        "fovy_deg = 57.0",
        "",
        "[limits.velocity]  # rad/s",
        "arm = 3.0",
        "hand = 6.0",
        "neck = 4.0",
        "",
        "[gains]",
        "arm = { kp = 300.0, kv = 15.0 }",
        "hand = { kp = 4.0, kv = 0.08 }",
        "neck = { kp = 40.0, kv = 2.0 }",
        "",
    ]
    return "\n".join(lines)
