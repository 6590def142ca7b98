"""``studio robots import``: a URDF or MJCF becomes a robot the studio loads."""

import textwrap
import warnings
from pathlib import Path

import mujoco
import numpy as np
import pytest
import trimesh

from studio.cli import main
from studio.errors import RobotSpecError
from studio.importer import ImportConfig, import_robot, side_template
from studio.kinematics import full_model
from studio.robot import load_robot

_LINK = """
  <link name="{name}">
    <inertial><origin xyz="0 0 0"/><mass value="{mass}"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <visual><geometry><mesh filename="meshes/{mesh}.stl"/></geometry></visual>
    <collision><geometry><box size="0.03 0.03 0.03"/></geometry></collision>
  </link>"""
_JOINT = """
  <joint name="{name}" type="revolute">
    <parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/>
    <limit lower="{lo}" upper="{hi}" effort="10" velocity="5"/>{mimic}
  </joint>"""


def _tiny_urdf(tmp: Path) -> Path:
    """A torso on two legs' worth of welded joints, two 2-link arms, L_/R_ hands with a mimic
    finger and a fingertip frame, a neck: 1,280-face sphere meshes to decimate."""
    (tmp / "meshes").mkdir(parents=True, exist_ok=True)
    trimesh.creation.icosphere(subdivisions=3, radius=0.03).export(tmp / "meshes" / "ball.stl")
    links = [
        _LINK.format(name="pelvis", mass=5.0, mesh="ball"),
        _LINK.format(name="torso", mass=5.0, mesh="ball"),
    ]
    joints = [
        _JOINT.format(
            name="waist_joint",
            parent="pelvis",
            child="torso",
            xyz="0 0 0.2",
            axis="0 0 1",
            lo=-1,
            hi=1,
            mimic="",
        )
    ]
    for s, y, S in (("left", 0.2, "L"), ("right", -0.2, "R")):
        chain = [
            (f"{s}_shoulder_joint", "torso", f"{s}_upper", f"0 {y} 0.3", "0 1 0"),
            (f"{s}_elbow_joint", f"{s}_upper", f"{s}_lower", "0 0 -0.25", "0 1 0"),
            (f"{s}_wrist_joint", f"{s}_lower", f"{S}_hand_base", "0 0 -0.25", "1 0 0"),
            (f"{S}_index_proximal_joint", f"{S}_hand_base", f"{S}_index_proximal", "0 0 -0.05", "0 1 0"),
        ]
        for name, parent, child, xyz, axis in chain:
            links.append(_LINK.format(name=child, mass=0.5, mesh="ball"))
            joints.append(
                _JOINT.format(
                    name=name, parent=parent, child=child, xyz=xyz, axis=axis, lo=0, hi=1.5, mimic=""
                )
            )
        links.append(_LINK.format(name=f"{S}_index_distal", mass=0.05, mesh="ball"))
        joints.append(
            _JOINT.format(
                name=f"{S}_index_distal_joint",
                parent=f"{S}_index_proximal",
                child=f"{S}_index_distal",
                xyz="0 0 -0.03",
                axis="0 1 0",
                lo=0,
                hi=2.0,
                mimic=f'<mimic joint="{S}_index_proximal_joint" multiplier="1.3" offset="0"/>',
            )
        )
        links.append(f'<link name="{S}_index_tip"/>')
        joints.append(
            f'<joint name="{S}_index_tip_joint" type="fixed"><parent link="{S}_index_distal"/>'
            f'<child link="{S}_index_tip"/><origin xyz="0 0 -0.02"/></joint>'
        )
    links.append(_LINK.format(name="head", mass=0.5, mesh="ball"))
    joints.append(
        _JOINT.format(
            name="neck_yaw_joint",
            parent="torso",
            child="head",
            xyz="0 0 0.45",
            axis="0 0 1",
            lo=-1,
            hi=1,
            mimic="",
        )
    )
    path = tmp / "tiny.urdf"
    path.write_text('<robot name="tiny">' + "".join(links) + "".join(joints) + "</robot>")
    return path


_TOML = """
name = "tiny"
action = ["arm", "hand", "neck"]
[groups]
arm = ["{side}_shoulder_joint", "{side}_elbow_joint", "{side}_wrist_joint"]
hand = ["{LR}_index_proximal_joint"]
neck = ["neck_yaw_joint"]
[arm]
ee_site = "{side}_ee"
anchor_site = "anchor"
[hand]
kind = "dexterous"
base_site = "{side}_ee"
vectors = [{ robot = ["{side}_ee", "{LR}_index_tip"], human = ["wrist", "index-finger-tip"] }]
coupling = [{ joint = "{LR}_index_distal_joint", source = "{LR}_index_proximal_joint", ratio = 1.3 }]
[neck]
camera_site = "cam"
[camera]
site = "cam"
baseline = 0.06
width = 64
height = 48
fovy_deg = 50.0
[limits.velocity]
arm = 3.0
hand = 6.0
neck = 4.0
[gains]
arm = { kp = 100.0, kv = 5.0 }
hand = { kp = 2.0, kv = 0.05 }
neck = { kp = 20.0, kv = 1.0 }
"""


def _config(tmp: Path, **kw) -> ImportConfig:
    base = dict(
        source=str(_tiny_urdf(tmp / "src")),
        name="tiny",
        keep=(r"(left|right)_.*_joint", r"[LR]_.*_joint", "neck_.*"),
        sites=(
            "left_ee@L_hand_base:0,0,0",
            "right_ee@R_hand_base:0,0,0",
            "anchor@torso:0,0,0.45",
            "cam@head:0.05,0,0",
        ),
        faces=1200,
        out=tmp / "robots",
        stand=True,
    )
    base.update(kw)
    return ImportConfig(**base)


def test_a_urdf_imports_into_a_robot_that_loads(tmp_path):
    cfg = _config(tmp_path)
    (tmp_path / "robots" / "tiny").mkdir(parents=True)
    (tmp_path / "robots" / "tiny" / "robot.toml").write_text(_TOML)
    report = import_robot(cfg)
    assert report.problems == [], report.problems
    assert report.welded == ["waist_joint"]
    assert sorted(j for j, _, _, _ in report.couplings) == ["L_index_distal_joint", "R_index_distal_joint"]
    assert set(report.sites_from_links) == {"L_index_tip", "R_index_tip"}
    # a 1,280-face sphere drawn by all 13 links, decimated to the budget of drawn faces
    assert report.faces_before == 13 * 1280 and report.faces_after <= 1_200
    spec = load_robot(tmp_path / "robots" / "tiny")
    m = mujoco.MjModel.from_xml_path(str(spec.xml_path))
    assert m.nu == 0 and m.neq == 0  # the studio adds actuators and the coupling itself
    # joint names and limits are the source's; the robot stands on the floor under a root 'base'
    assert spec.lower[spec.action_names.index("left_elbow_joint")] == 0.0
    assert spec.upper[spec.action_names.index("L_index_proximal_joint")] == 1.5
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    assert m.body(1).name == "base" and d.xpos[m.body("pelvis").id][2] == pytest.approx(
        0.11, abs=1e-3
    )  # the hands hang lowest
    # visual geoms never collide and are drawn; collision geoms are not drawn
    for g in range(m.ngeom):
        visual = m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH
        assert (m.geom_contype[g] == 0 and m.geom_group[g] == 1) if visual else m.geom_group[g] == 3
    # Pinocchio agrees with MuJoCo on every site (sites under welded bodies included)
    model = full_model(spec)
    data = model.createData()
    import pinocchio as pin

    pin.framesForwardKinematics(model, data, pin.neutral(model))
    for i in range(m.nsite):
        np.testing.assert_allclose(
            data.oMf[model.getFrameId(m.site(i).name)].translation,
            d.site_xpos[i],
            atol=1e-6,
            err_msg=m.site(i).name,
        )
    assert (tmp_path / "robots" / "tiny" / "NOTICE.md").read_text().count("waist_joint") == 1


def test_a_skeleton_is_written_and_what_is_missing_is_named(tmp_path, capsys):
    cfg = _config(tmp_path)
    src = cfg.source
    argv = [
        "robots",
        "import",
        src,
        "--name",
        "tiny",
        "--out",
        str(tmp_path / "robots"),
        "--keep",
        "(left|right)_.*_joint",
        "[LR]_.*_joint",
        "neck_.*",
        "--stand",
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(argv) == 0
    out = capsys.readouterr().out
    text = (tmp_path / "robots" / "tiny" / "robot.toml").read_text()
    assert 'arm = ["{side}_shoulder_joint", "{side}_elbow_joint", "{side}_wrist_joint"]' in text
    assert 'hand = ["{LR}_index_proximal_joint"]' in text and 'neck = ["neck_yaw_joint"]' in text
    assert '{ joint = "{LR}_index_distal_joint", source = "{LR}_index_proximal_joint", ratio = 1.3' in text
    assert "robot.toml is not complete yet" in out and "TODO" in out


def test_side_templates_cover_the_usual_namings():
    assert side_template("L_index_proximal_joint") == ("{LR}_index_proximal_joint", "left")
    assert side_template("right_elbow_joint") == ("{side}_elbow_joint", "right")
    assert side_template("l_shoulder_pitch") == ("{lr}_shoulder_pitch", "left")
    assert side_template("arm_Right_joint") == ("arm_{Side}_joint", "right")
    assert side_template("neck_yaw_joint") is None


def test_bad_sources_and_floating_bases_are_refused(tmp_path):
    with pytest.raises(RobotSpecError, match="no such file"):
        import_robot(ImportConfig(source=str(tmp_path / "missing.urdf"), name="x", out=tmp_path))
    free = tmp_path / "free.xml"
    free.write_text(
        '<mujoco><worldbody><body name="b"><freejoint name="f"/><geom size="0.1"/></body>'
        "</worldbody></mujoco>"
    )
    with pytest.raises(RobotSpecError, match="fixed base"):
        import_robot(ImportConfig(source=str(free), name="x", out=tmp_path, keep=(".*",)))
    with pytest.raises(RobotSpecError, match="no joint matches"):
        import_robot(_config(tmp_path, keep=("nothing",)))
    with pytest.raises(RobotSpecError, match="NAME@BODY"):
        _config(tmp_path, sites=("bad",))


def test_actuators_in_an_mjcf_source_are_dropped_and_said(tmp_path):
    src = tmp_path / "arm.xml"
    src.write_text(
        textwrap.dedent("""
        <mujoco><worldbody><body name="root"><body name="link" pos="0 0 0.1">
          <joint name="hinge_joint" axis="0 1 0" range="-1 1"/><geom type="box" size="0.02 0.02 0.1"/>
        </body></body></worldbody>
        <actuator><position name="servo" joint="hinge_joint" kp="10"/></actuator></mujoco>""")
    )
    report = import_robot(ImportConfig(source=str(src), name="arm", out=tmp_path / "robots", keep=(".*",)))
    assert "actuator servo" in report.dropped
    assert mujoco.MjModel.from_xml_path(str(tmp_path / "robots" / "arm" / "robot.xml")).nu == 0


_GR2_TOML = """
name = "gr2"
action = ["arm", "hand", "neck"]
[groups]
arm = ["{side}_shoulder_pitch_joint", "{side}_shoulder_roll_joint", "{side}_shoulder_yaw_joint",
       "{side}_elbow_pitch_joint", "{side}_wrist_yaw_joint", "{side}_wrist_pitch_joint", "{side}_wrist_roll_joint"]
hand = ["{side}_gripper_joint"]
neck = ["head_yaw_joint", "head_pitch_joint"]
[arm]
ee_site = "{side}_ee"
anchor_site = "head_anchor"
[hand]
kind = "gripper"
base_site = "{side}_ee"
vectors = [{ robot = ["{side}_jaw_a_pad", "{side}_jaw_b_pad"], human = ["thumb-tip", "index-finger-tip"], mode = "length" }]
coupling = [{ joint = "{side}_gripper_mimic_joint", source = "{side}_gripper_joint", ratio = 1.0 }]
[neck]
camera_site = "head_camera"
[camera]
site = "head_camera"
baseline = 0.063
width = 64
height = 48
fovy_deg = 57.0
[limits.velocity]
arm = 3.0
hand = 0.25
neck = 4.0
[gains]
arm = { kp = 300.0, kv = 15.0 }
hand = { kp = 400.0, kv = 10.0 }
neck = { kp = 40.0, kv = 2.0 }
"""


def _urdf_in_package(rel: str) -> Path:
    from importlib import resources

    return Path(str(resources.files("fourier_robot_descriptions"))) / rel


def test_a_fourier_gr2_from_its_package_imports_and_pinocchio_agrees_on_every_site(tmp_path):
    """A URDF no recipe was written for (fourier-robot-descriptions' GR-2, no hands: the GR-1's
    grippers attached), from inside its wheel: it loads, and Pinocchio agrees with MuJoCo on every
    site away from the zero pose (the site frames are set at zero)."""
    pytest.importorskip("fourier_robot_descriptions")
    import pinocchio as pin

    from studio.kinematics import configuration

    grippers = Path(__file__).parents[1] / "robots" / "gr1_gripper" / "source"
    (tmp_path / "robots" / "gr2").mkdir(parents=True)
    (tmp_path / "robots" / "gr2" / "robot.toml").write_text(_GR2_TOML)
    cfg = ImportConfig(
        source="pkg:fourier_robot_descriptions/assets/urdf/gr2t2.urdf",
        name="gr2",
        keep=(r"(left|right)_(shoulder|elbow|wrist)_.*_joint", r"head_.*_joint"),
        attach=tuple(f"{grippers / f'gripper_{s}.xml'}@{s}_hand_roll_link" for s in ("left", "right")),
        sites=(
            "left_ee@left_hand_roll_link:0,0,-0.023:0.5,-0.5,0.5,0.5",
            "right_ee@right_hand_roll_link:0,0,-0.023:0.5,0.5,0.5,-0.5",
            "head_anchor@torso_link:0.1,0,0.25",
            "head_camera@camera_link:0.02,0,0",
        ),
        faces=10_000,
        out=tmp_path / "robots",
        stand=True,
    )
    report = import_robot(cfg)
    assert report.problems == [], report.problems
    assert len(report.welded) == 13 and all(
        ("hip" in j or "knee" in j or "ankle" in j or "waist" in j) for j in report.welded
    )
    # the quadric decimator lands near each mesh's share, not on it (measured 10,108 here)
    assert report.faces_before == 186_497 and report.faces_after == pytest.approx(10_000, rel=0.02)
    # the license is the wheel's (in its .dist-info, not beside the URDF)
    assert "Apache License" in (tmp_path / "robots" / "gr2" / "LICENSE").read_text()
    assert "fourier-robot-descriptions" in (tmp_path / "robots" / "gr2" / "NOTICE.md").read_text()
    spec = load_robot(tmp_path / "robots" / "gr2")
    assert spec.nu == 7 + 7 + 1 + 1 + 2
    m = mujoco.MjModel.from_xml_path(str(spec.xml_path))
    d = mujoco.MjData(m)
    model = full_model(spec)
    data = model.createData()
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = {m.joint(i).name: float(rng.uniform(*m.jnt_range[i])) for i in range(m.njnt)}
        for i in range(m.njnt):
            d.qpos[m.jnt_qposadr[i]] = q[m.joint(i).name]
        mujoco.mj_kinematics(m, d)
        pin.framesForwardKinematics(model, data, configuration(model, q))
        for i in range(m.nsite):
            name = m.site(i).name
            assert model.existFrame(name), name
            T = data.oMf[model.getFrameId(name)]
            np.testing.assert_allclose(T.translation, d.site_xpos[i], atol=1e-6, err_msg=name)
            np.testing.assert_allclose(T.rotation, d.site_xmat[i].reshape(3, 3), atol=1e-6, err_msg=name)


def test_the_gr1s_joints_and_limits_are_its_urdfs():
    """robots/gr1_gripper keeps the Fourier GR-1 T1's arm and head joints with the URDF's names,
    axes and limits; its other joints are the authored grippers'."""
    pytest.importorskip("fourier_robot_descriptions")
    import xml.etree.ElementTree as ET

    urdf = ET.parse(_urdf_in_package("assets/urdf/gr1t1.urdf")).getroot()
    revolute = {j.get("name"): j for j in urdf.findall("joint") if j.get("type") == "revolute"}
    spec = load_robot("gr1_gripper")
    m = mujoco.MjModel.from_xml_path(str(spec.xml_path))
    kept = [m.joint(i).name for i in range(m.njnt) if m.joint(i).name in revolute]
    assert sorted(set(m.joint(i).name for i in range(m.njnt)) - set(kept)) == [
        f"{s}_gripper{x}_joint" for s in ("left", "right") for x in ("", "_mimic")
    ]
    assert set(kept) == {n for n in spec.action_names if "gripper" not in n}
    assert all(("hip" in n or "knee" in n or "ankle" in n or "waist" in n) for n in set(revolute) - set(kept))
    for name in kept:
        j, lim = m.joint(name), revolute[name].find("limit")
        assert lim is not None
        assert tuple(m.jnt_range[j.id]) == (float(lim.get("lower")), float(lim.get("upper"))), name
        axis = np.array([float(x) for x in revolute[name].find("axis").get("xyz").split()])  # type: ignore[union-attr]
        # a URDF's axis is in its joint's frame, which is the child link's: MuJoCo's body frame
        np.testing.assert_allclose(m.jnt_axis[j.id], axis, atol=1e-9, err_msg=name)


H1_URDF = (
    Path(__file__).resolve().parents[2] / "shared" / "assets" / "h1_inspire" / "urdf" / "h1_inspire.urdf"
)


def test_the_h1s_joints_and_limits_are_its_urdfs():
    """robots/h1_inspire keeps the Open-TeleVision H1's arm and Inspire hand joints with the URDF's
    names, axes and limits, its mimic joints as the URDF's multipliers; the neck is authored."""
    if not H1_URDF.exists():
        pytest.skip(f"the H1's source is not here ({H1_URDF})")
    import xml.etree.ElementTree as ET

    urdf = ET.parse(H1_URDF).getroot()
    revolute = {j.get("name"): j for j in urdf.findall("joint") if j.get("type") == "revolute"}
    spec = load_robot("h1_inspire")
    m = mujoco.MjModel.from_xml_path(str(spec.xml_path))
    names = {m.joint(i).name for i in range(m.njnt)}
    assert names - set(revolute) == {"neck_yaw_joint", "neck_pitch_joint"}
    assert all(
        ("hip" in n or "knee" in n or "ankle" in n or n == "torso_joint") for n in set(revolute) - names
    )
    for name in names & set(revolute):
        j, lim = m.joint(name), revolute[name].find("limit")
        assert lim is not None
        assert tuple(m.jnt_range[j.id]) == (float(lim.get("lower")), float(lim.get("upper"))), name
        axis = np.array([float(x) for x in revolute[name].find("axis").get("xyz").split()])  # type: ignore[union-attr]
        np.testing.assert_allclose(m.jnt_axis[j.id], axis, atol=1e-9, err_msg=name)
    coupling = {c.joint: (c.source, c.ratio) for c in spec.couplings()}
    for name, j in revolute.items():
        mimic = j.find("mimic")
        if mimic is not None:
            assert coupling[name] == (mimic.get("joint"), float(mimic.get("multiplier"))), name
