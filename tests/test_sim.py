from pathlib import Path

import mujoco
import numpy as np
import pytest
from conftest import TINY_ARM, TINY_XML, write_tiny_robot

from studio.camera import CameraStream, StereoRenderer
from studio.robot import RobotSpec, load_robot
from studio.sim import MujocoBackend, Placement, World, list_scenes, robot_collision


@pytest.mark.parametrize("scene", [*list_scenes(), None])
def test_every_robot_and_scene_loads_resets_and_steps(spec: RobotSpec, scene):
    b = MujocoBackend(spec, scene)
    b.command(spec.home)
    for _ in range(2000):
        b.advance(b.timestep)
    assert np.all(np.isfinite(b.data.qpos)) and np.all(np.isfinite(b.data.qvel))
    np.testing.assert_allclose(b.read().q, spec.home, atol=0.02)
    b.reset()
    np.testing.assert_allclose(b.read().q, spec.home, atol=1e-12)


def test_actuators_follow_commands_and_couplings_hold(spec: RobotSpec, rng):
    b = MujocoBackend(spec, None)
    target = spec.home.copy()
    hand = spec.indices("left_hand")
    target[hand] = spec.lower[hand] + 0.6 * (spec.upper[hand] - spec.lower[hand])
    b.command(target)
    for _ in range(120):
        b.advance(1 / 60)
    np.testing.assert_allclose(b.read().q[hand], target[hand], atol=0.03)
    full = spec.joint_positions(b.read().q)
    for c in spec.hand("left").coupling:
        got = b.data.joint(c.joint).qpos[0]
        assert got == pytest.approx(full[c.joint], abs=0.03)


def test_two_eyes_render_different_non_black_images(spec: RobotSpec):
    b = MujocoBackend(spec)
    r = StereoRenderer(b.model, 160, 120)
    left, right = r.render(b.qpos())
    r.close()
    assert left.shape == (120, 160, 3)
    assert left.mean() > 40 and right.mean() > 40
    assert np.abs(left.astype(int) - right.astype(int)).mean() > 2


def test_camera_stream_hands_out_newest_frames(spec: RobotSpec):
    b = MujocoBackend(spec)
    cam = CameraStream(
        b.model, lambda: (b.qpos(), float(b.data.time), 7), width=80, height=60, rate=50
    ).start()
    try:
        f1 = cam.wait(-1, timeout=20)
        assert f1 is not None and cam.error is None
        f2 = cam.wait(f1.seq, timeout=5)
        assert f2 is not None and f2.seq > f1.seq and f2.marker == 7
        assert f2.jpeg is not None and f2.jpeg[:2] == b"\xff\xd8"
        # how long a frame typically takes to make: the median of the recent frames' own times
        assert 0.0 < cam.typical_make_ms() < 5000.0
    finally:
        cam.stop()


URDF = """
<robot name="u">
  <mujoco><compiler discardvisual="false"/></mujoco>
  <link name="base">
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
    <collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision>
  </link>
</robot>
"""


def test_drawn_only_geoms_stay_out_of_collisions(tmp_path: Path):
    """A geom the robot's MJCF marks as non-colliding (contype = conaffinity = 0: what MuJoCo's
    URDF compiler makes of a URDF's <visual>) collides with nothing once composed; the others
    collide with the scene but not with the robot."""
    (tmp_path / "u.urdf").write_text(URDF)
    m = mujoco.MjModel.from_xml_path(str(tmp_path / "u.urdf"))
    visual = int(np.argmin(m.geom_size[:, 0]))  # the 0.1 m box is the visual one
    assert (m.geom_contype[visual], m.geom_conaffinity[visual], m.geom_group[visual]) == (0, 0, 1)
    assert (m.geom_contype[1 - visual], m.geom_conaffinity[1 - visual]) == (1, 1)

    xml = TINY_XML.replace("{arms}", TINY_ARM.format(s="left", y=0.15) + TINY_ARM.format(s="right", y=-0.15))
    xml = xml.replace(
        '<site name="anchor"/>',
        '<site name="anchor"/><geom name="drawn" size="0.3" contype="0" conaffinity="0" group="1" density="0"/>',
    )
    model = MujocoBackend(load_robot(write_tiny_robot(tmp_path / "t", xml=xml)), scene=None).model
    robot = [i for i in range(model.ngeom) if model.geom_bodyid[i] != 0]
    drawn = model.geom("drawn").id
    assert (model.geom_contype[drawn], model.geom_conaffinity[drawn]) == (0, 0)
    solid = robot_collision(0, 1)  # the scene's bit and its own; no other robot to collide with
    assert all((model.geom_contype[i], model.geom_conaffinity[i]) == solid for i in robot if i != drawn)


@pytest.mark.parametrize("robot", ["h1_inspire", "gr1_gripper"])
def test_the_camera_leaves_out_what_its_eyes_cannot_see_and_draws_the_same(robot: str):
    """Geoms outside both eyes' frusta are not drawn (a real robot's legs and back: most of its
    triangles), and the pair is pixel for pixel what drawing everything gives; the simulator's
    model is not changed."""
    backend = MujocoBackend(load_robot(robot), "can_sorting")
    m, d = backend.model, backend.data
    mujoco.mj_forward(m, d)
    before = m.geom_group.copy()
    r = StereoRenderer(m, 160, 120)
    culled = r.render(d.qpos.copy())
    hidden = r.model.geom_group != before
    assert hidden.sum() >= 10 and (m.geom_group == before).all()
    legs = [
        g
        for g in range(m.ngeom)
        if any(k in m.body(m.geom_bodyid[g]).name for k in ("knee", "shank")) and before[g] < 3
    ]
    assert legs and hidden[legs].all()
    r._cull = lambda: None  # type: ignore[method-assign]  # draw everything
    r.model.geom_group[:] = before
    assert np.array_equal(r.render(d.qpos.copy()), culled)


def test_two_robots_share_one_world_each_driven_only_by_its_own_commands():
    """The H1 and the GR-1 across a table: one model, each backend commands and reads its own
    joints, each robot's eyes are its own, and time moves as far as the slower robot's clock."""
    h1, gr1 = load_robot("h1_inspire"), load_robot("gr1_gripper")
    world = World([(h1, Placement()), (gr1, Placement((1.3, 0.0, 0.0), 180.0))], "can_sorting")
    a, b = world.backend(0), world.backend(1)
    assert world.backend(1) is b and b.prefix == "r1/" and a.prefix == ""
    np.testing.assert_allclose(a.read().q, h1.home, atol=1e-12)
    np.testing.assert_allclose(b.read().q, gr1.home, atol=1e-12)
    # the second robot's root stands where it was placed, turned to face the first
    pelvis = int(world.model.jnt_bodyid[world.model.joint("r1/" + gr1.action_names[0]).id])
    while world.model.body_parentid[pelvis] != 0:
        pelvis = int(world.model.body_parentid[pelvis])
    assert world.data.xpos[pelvis][0] == pytest.approx(1.3, abs=1e-6)
    np.testing.assert_allclose(world.data.xmat[pelvis].reshape(3, 3)[:, 0], [-1, 0, 0], atol=1e-6)

    # only robot b's right arm is asked to move: a stays where it is
    target = gr1.home.copy()
    arm = gr1.indices("right_arm")
    target[arm[0]] += 0.4
    a.command(h1.home)
    b.command(target)
    for _ in range(60):  # both loops' ticks: physics moves on once per pair
        a.advance(1 / 60)
        b.advance(1 / 60)
    assert world.data.time == pytest.approx(1.0, abs=world.timestep)
    assert abs(b.read().q[arm[0]] - target[arm[0]]) < 0.05
    np.testing.assert_allclose(a.read().q, h1.home, atol=0.02)
    # one robot ahead of the other does not move time on
    t = world.data.time
    a.advance(0.5)
    assert world.data.time == pytest.approx(t)
    b.advance(0.5)
    assert world.data.time == pytest.approx(t + 0.5, abs=world.timestep)

    # each robot's eyes: both render, and they see different things
    views = []
    for backend in (a, b):
        r = StereoRenderer(world.model, 96, 72, prefix=backend.prefix)
        views.append(r.render(backend.qpos())[0].astype(int))
        r.close()
    assert min(v.mean() for v in views) > 30
    assert np.abs(views[0] - views[1]).mean() > 10
