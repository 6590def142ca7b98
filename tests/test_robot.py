import os
import shutil
import warnings

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from conftest import TINY_ARM, TINY_TOML, TINY_XML, write_tiny_robot

from studio import robot as robot_module
from studio.cli import main
from studio.errors import RobotSpecError, SceneError
from studio.kinematics import frame_id, joint_q_indices, reduced_model
from studio.robot import ROBOTS_DIR, RobotSpecWarning, list_robots, load_robot
from studio.sim import MujocoBackend, list_scenes


def test_builtin_robots_and_action_layouts():
    assert {"h1_inspire", "gr1_gripper"} <= set(list_robots())
    h1, gr1 = load_robot("h1_inspire"), load_robot("gr1_gripper")
    assert h1.nu == 28 and gr1.nu == 19
    for spec, hand, neck in ((h1, 6, 2), (gr1, 1, 3)):
        assert [
            len(spec.groups[g]) for g in ("left_arm", "right_arm", "left_hand", "right_hand", "neck")
        ] == [7, 7, hand, hand, neck]
        # the layout is arms, hands, neck
        assert spec.action_names[:7] == spec.groups["left_arm"]
        assert spec.action_names[-neck:] == spec.groups["neck"]
    # H1 hands (the real Inspire hand's L_/R_ joints): 12 joints, 6 actuated, 6 on linkages
    m = mujoco.MjModel.from_xml_path(str(h1.xml_path))
    left_hand = [m.joint(i).name for i in range(m.njnt) if m.joint(i).name.startswith("L_")]
    assert len(left_hand) == 12
    assert len(h1.hand("left").coupling) == 6
    assert set(h1.groups["left_hand"]) | {c.joint for c in h1.hand("left").coupling} == set(left_hand)


def test_camera_matches_a_crop_of_the_zed_mini_image():
    cam = load_robot("h1_inspire").camera
    assert (cam.width, cam.height, cam.baseline) == (640, 480, 0.063)
    # 102 x 57 degrees over 1280 x 720; the centred 640 x 480 crop:
    fx = 640 / np.tan(np.radians(51))
    fy = 360 / np.tan(np.radians(28.5))
    assert cam.fovx_deg == pytest.approx(np.degrees(2 * np.arctan(320 / fx)))
    assert cam.fovy_deg == pytest.approx(np.degrees(2 * np.arctan(240 / fy)))


def test_unknown_robot_lists_valid_names():
    with pytest.raises(RobotSpecError, match="h1_inspire"):
        load_robot("nope")


def test_user_robot_without_python(tiny_robot):
    spec = load_robot(tiny_robot)
    assert spec.nu == 3 + 3 + 1 + 1 + 1
    backend = MujocoBackend(spec, scene=None)
    for _ in range(100):
        backend.advance(1 / 60)
    assert np.all(np.isfinite(backend.data.qpos))


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('ee_site = "{side}_ee"', 'ee_site = "{side}_hand"', "unknown site 'left_hand'; sites: anchor"),
        ('"{side}_c_joint"]', '"{side}_x_joint"]', "unknown joint 'left_x_joint'"),
        ('kind = "gripper"', 'kind = "claw"', "kinds: dexterous, gripper"),
        ('"thumb-tip", "index', '"thumb-top", "index', "unknown hand joint 'thumb-top'"),
        (
            'coupling = [{ joint = "{side}_grip2_joint", source = "{side}_grip_joint", ratio = 1.0 }]',
            "",
            "neither in the action layout nor coupled: left_grip2_joint",
        ),
        ('"{side}_a_joint" = 0.3', '"{side}_a_joint" = 9.0', "outside the joint ranges"),
        ("[limits.velocity]", "[limits.speed]", "missing key 'velocity'"),
    ],
)
def test_spec_errors_name_what_is_valid(tmp_path, old, new, message):
    assert old in TINY_TOML
    folder = write_tiny_robot(tmp_path / "bad", TINY_TOML.replace(old, new))
    with pytest.raises(RobotSpecError, match=message.replace("(", r"\(").replace("[", r"\[")):
        load_robot(folder)


def test_root_body_must_sit_at_identity(tmp_path):
    folder = write_tiny_robot(tmp_path / "t")
    xml = (
        (folder / "robot.xml")
        .read_text()
        .replace('<body name="base_link">', '<body name="base_link" pos="0 0 1">')
    )
    (folder / "robot.xml").write_text(xml)
    with pytest.raises(RobotSpecError, match="identity"):
        load_robot(folder)


def test_unknown_scene_lists_valid(spec):
    with pytest.raises(SceneError, match="can_sorting"):
        MujocoBackend(spec, scene="nowhere")
    assert "can_sorting" in list_scenes()


def test_builtin_robot_copied_elsewhere_loads_by_path(tmp_path):
    dst = tmp_path / "my_h1"
    shutil.copytree(ROBOTS_DIR / "gr1_gripper", dst)
    assert load_robot(dst).nu == 19


def _tiny_xml(edit=lambda s: s) -> str:
    """The tiny robot's MJCF, with ``edit`` applied to each arm (given the side's text)."""
    arms = edit(TINY_ARM.format(s="left", y=0.15)) + edit(TINY_ARM.format(s="right", y=-0.15))
    return TINY_XML.replace("{arms}", arms)


def test_robots_path_folders_are_searched_first(tmp_path, monkeypatch, capsys):
    """STUDIO_ROBOTS_PATH's folders (os.pathsep-separated) list and load by name before the
    built-in ones: a folder there named like a built-in robot takes its place."""
    write_tiny_robot(tmp_path / "a" / "tiny")
    write_tiny_robot(tmp_path / "b" / "h1_inspire")
    monkeypatch.delenv("STUDIO_ROBOTS_PATH", raising=False)
    with pytest.raises(RobotSpecError, match=r"unknown robot 'tiny'.*STUDIO_ROBOTS_PATH"):
        load_robot("tiny")
    monkeypatch.setenv("STUDIO_ROBOTS_PATH", os.pathsep.join([str(tmp_path / "a"), str(tmp_path / "b")]))
    assert {"tiny", "h1_inspire", "gr1_gripper"} <= set(list_robots())
    assert load_robot("tiny").nu == 9
    assert load_robot("h1_inspire").nu == 9, "the path's h1_inspire comes before the built-in one"
    assert load_robot("gr1_gripper").nu == 19
    assert main(["robots"]) == 0
    assert "tiny" in capsys.readouterr().out


def test_side_placeholders_name_l_r_joints(tmp_path):
    """{LR}, {lr} and {Side} expand like {side}: hand joints named L_/R_ (the real Inspire hand's
    L_index_proximal_joint) form per-side groups, couplings and home poses."""

    def edit(arm: str) -> str:
        side = "left" if 'name="left_a"' in arm else "right"
        for old, new in (
            (f"{side}_grip", f"{side[0].upper()}_grip"),
            (f'site name="{side}_ee"', f'site name="{side.capitalize()}_ee"'),
            (f'site name="{side}_p', f'site name="{side[0]}_p'),
        ):
            arm = arm.replace(old, new)
        return arm

    toml = (
        TINY_TOML.replace('"{side}_grip', '"{LR}_grip')
        .replace('"{side}_ee"', '"{Side}_ee"')
        .replace('["{side}_p1", "{side}_p2"]', '["{lr}_p1", "{lr}_p2"]')
        .replace("[home]\n", '[home]\n"{LR}_grip_joint" = 0.01\n')
    )
    spec = load_robot(write_tiny_robot(tmp_path / "lr", toml, _tiny_xml(edit)))
    assert spec.groups["left_hand"] == ("L_grip_joint",) and spec.groups["right_hand"] == ("R_grip_joint",)
    assert [c.joint for c in spec.couplings()] == ["L_grip2_joint", "R_grip2_joint"]
    assert (spec.arm("left").ee_site, spec.arm("right").ee_site) == ("Left_ee", "Right_ee")
    assert spec.hand("right").vectors[0].origin == "r_p1"
    assert spec.home[spec.indices("right_hand")] == pytest.approx([0.01])
    assert spec.home[spec.indices("left_arm")][0] == pytest.approx(0.3)


def test_actuators_in_robot_xml_are_refused(tmp_path):
    xml = _tiny_xml().replace(
        "</worldbody>", '</worldbody>\n  <actuator><position name="a_servo" joint="left_a_joint"/></actuator>'
    )
    with pytest.raises(RobotSpecError, match=r"robot\.xml: has actuators \(a_servo\).*\[gains\].*remove"):
        load_robot(write_tiny_robot(tmp_path / "act", xml=xml))


def test_joints_need_no_suffix_but_no_body_or_site_name(tmp_path):
    """Joints named like the GR-1's (l_shoulder_pitch) load, and the solvers' reduced Pinocchio
    models work with them (site poses as MuJoCo's); a joint named like a body is refused,
    because it would give Pinocchio two frames of one name (buildReducedModel fails)."""

    def rename(text: str) -> str:
        for old, new in (("_a_joint", "_shoulder_pitch"), ("_b_joint", "_elbow"), ("_c_joint", "_wrist")):
            text = text.replace(old, new)
        return text

    spec = load_robot(write_tiny_robot(tmp_path / "gr", rename(TINY_TOML), rename(_tiny_xml())))
    assert spec.groups["left_arm"] == ("left_shoulder_pitch", "left_elbow", "left_wrist")
    q = {n: 0.2 * (k + 1) for k, n in enumerate(spec.groups["left_arm"])}
    model = reduced_model(spec, spec.groups["left_arm"], spec.joint_positions(spec.home))
    data = model.createData()
    qr = pin.neutral(model)
    qr[joint_q_indices(model, list(q))] = list(q.values())
    pin.framesForwardKinematics(model, data, qr)
    mj = mujoco.MjModel.from_xml_path(str(spec.xml_path))
    d = mujoco.MjData(mj)
    for n, v in spec.joint_positions(spec.home).items():
        d.qpos[mj.jnt_qposadr[mj.joint(n).id]] = q.get(n, v)
    mujoco.mj_kinematics(mj, d)
    np.testing.assert_allclose(
        data.oMf[frame_id(model, "left_ee")].translation, d.site("left_ee").xpos, atol=1e-9
    )

    clash = _tiny_xml(lambda arm: arm.replace('joint name="left_b_joint"', 'joint name="left_b"'))
    with pytest.raises(RobotSpecError, match=r"joint\(s\) left_b share their name with a body.*two frames"):
        load_robot(
            write_tiny_robot(tmp_path / "clash", TINY_TOML.replace("{side}_b_joint", "{side}_b"), clash)
        )


TETRA = '<mesh name="tetra" vertex="0 0 0  0.05 0 0  0 0.05 0  0 0 0.05" face="0 2 1  0 1 3  0 3 2  1 2 3"/>'


def test_meshes_over_the_face_budget_warn(tmp_path, monkeypatch):
    """The faces counted are those drawn: a tetrahedron (4 faces) on two geoms is 8; an unused
    mesh does not count."""
    xml = (
        _tiny_xml()
        .replace("<worldbody>", f"<asset>{TETRA}{TETRA.replace('tetra', 'unused')}</asset>\n  <worldbody>")
        .replace('<site name="cam"', '<geom type="mesh" mesh="tetra" mass="0.1"/><site name="cam"')
        .replace('<site name="anchor"/>', '<site name="anchor"/><geom type="mesh" mesh="tetra" mass="0.1"/>')
    )
    folder = write_tiny_robot(tmp_path / "mesh", xml=xml)
    monkeypatch.setattr(robot_module, "MESH_FACE_BUDGET", 8)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_robot(folder)
    monkeypatch.setattr(robot_module, "MESH_FACE_BUDGET", 7)
    with pytest.warns(
        RobotSpecWarning, match=r"robot 'tiny' .* draws 8 mesh faces, over the budget of 7.*decimate"
    ):
        load_robot(folder)
