"""A scene of several robots: the world they share, a session per robot, each loop apart."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from studio.camera import StereoRenderer
from studio.config import SessionConfig
from studio.dataset import IMAGE_KEYS, LeRobotDataset
from studio.errors import SceneError, StudioError
from studio.operator import ScriptedOperator
from studio.rerender import rerender
from studio.robot import load_robot
from studio.session import open_sessions
from studio.sim import qpos_of_state, scene_robots


def test_a_scene_lists_its_robots_and_each_gets_a_session_of_its_own(tmp_path: Path):
    assert scene_robots("can_sorting") is None  # a one-robot scene takes the robot it is given
    placed = scene_robots("handover")
    assert placed is not None and [n for n, _ in placed] == ["h1_inspire", "gr1_gripper"]
    assert placed[1][1].yaw == 180.0
    sessions = open_sessions(SessionConfig(scene="handover", data_root=str(tmp_path), width=64, height=48))
    a, b = sessions
    assert a.world is b.world and a.meshes is b.meshes
    assert (a.spec.name, b.spec.name) == ("h1_inspire", "gr1_gripper")
    # one dataset per robot, under the same data root
    assert a.recorder.root == tmp_path / "handover-0-h1_inspire"
    assert b.recorder.root == tmp_path / "handover-1-gr1_gripper"
    assert a.camera.prefix == "" and b.camera.prefix == "r1/"
    for s in sessions:
        s.recorder.close()


def test_two_loops_in_one_world_each_follow_their_own_operator(tmp_path: Path):
    """The GR-1's operator traces circles, the H1's stands still: only the GR-1 moves, and
    the two loops keep one clock (the world steps as far as the slower robot's)."""
    a, b = open_sessions(SessionConfig(scene="handover", data_root=str(tmp_path), width=64, height=48))
    try:
        ops = [ScriptedOperator.for_loop(s.loop, sim_time=True, radius=r) for s, r in ((a, 0.0), (b, 0.08))]

        def ee(s):  # world positions of both end-effectors
            return np.array([s.site_pose(arm.ee_site)[:3, 3] for arm in s.spec.arms])

        home = [ee(s) for s in (a, b)]
        moved = [0.0, 0.0]  # the farthest each robot's hands went from home
        for i in range(240):  # 4 s at 60 Hz (one circle), the two loops ticking in turn as their threads do
            t = i / 60
            for k, (s, op) in enumerate(zip((a, b), ops, strict=True)):
                s.loop.tick(op(t if s is b else 0.0), now=t)
                moved[k] = max(moved[k], float(np.linalg.norm(ee(s) - home[k], axis=1).max()))
        assert moved[1] > 0.03 and moved[0] < 0.005, moved
        assert a.backend.read().time == pytest.approx(b.backend.read().time)
        assert a.backend.read().time == pytest.approx(4.0, abs=0.02)
    finally:
        for s in (a, b):
            s.recorder.close()


def test_a_bad_robots_file_says_what_is_wrong(tmp_path: Path):
    scene = tmp_path / "two"
    scene.mkdir()
    (scene / "scene.xml").write_text("<mujoco/>")
    (scene / "robots.toml").write_text('[[robots]]\nname = "h1_inspire"\nyaw = 90\n')
    with pytest.raises(SceneError, match="first robot stands at the origin"):
        scene_robots(scene)
    (scene / "robots.toml").write_text(
        '[[robots]]\nname = "h1_inspire"\n[[robots]]\nname = "gr1_gripper"\nposition = [1, 0]\n'
    )
    with pytest.raises(SceneError, match="three finite numbers"):
        scene_robots(scene)


def test_both_robots_record_at_once_each_into_its_own_dataset_on_one_clock(tmp_path: Path):
    """Both operators record together: two datasets (one per robot, its own action layout), the
    same simulated times frame by frame, and each robot's images through its own eyes."""
    sessions = open_sessions(
        SessionConfig(scene="handover", data_root=str(tmp_path), width=64, height=48, render_rate=30)
    )
    try:
        ops = [ScriptedOperator.for_loop(s.loop, sim_time=True, radius=0.06) for s in sessions]
        for s in sessions:
            s.record_start()
        for i in range(60):  # 1 s at 60 Hz, the loops ticking in turn
            for s, op in zip(sessions, ops, strict=True):
                s.loop.tick(op(i / 60), now=i / 60)
        for s in sessions:
            s.recorder.stop()
        for s in sessions:
            s.recorder.wait_saved()
        datasets = [LeRobotDataset(s.recorder.root) for s in sessions]
        assert [d.num_episodes for d in datasets] == [1, 1]
        assert [d.recorded_robot for d in datasets] == ["h1_inspire", "gr1_gripper"]
        frames = [d.frames(0) for d in datasets]
        assert [f["action"].shape[1] for f in frames] == [28, 19]
        assert len(frames[0]["timestamp"]) == len(frames[1]["timestamp"]) >= 25
        np.testing.assert_allclose(frames[0]["timestamp"], frames[1]["timestamp"])
        # the images are each robot's own view (they stand across the table, facing each other)
        state = frames[1]["sim.state"][0]
        model = sessions[0].backend.model
        qpos = qpos_of_state(model, state)
        views = {}
        for name, prefix in (("h1", ""), ("gr1", "r1/")):
            r = StereoRenderer(model, 64, 48, prefix=prefix)
            try:
                views[name] = r.render(qpos)[0].astype(float)
            finally:
                r.close()
        recorded = datasets[1].video(0, IMAGE_KEYS[0])[0].astype(float)
        own, other = (float(np.abs(recorded - views[n]).mean()) for n in ("gr1", "h1"))
        assert own < 0.5 * other, (own, other)
        # `studio render-dataset` on the GR-1's dataset: the whole world's states, its own eyes
        assert datasets[1].info["studio"]["index"] == 1
        assert rerender(sessions[1].recorder.root, tmp_path / "again", 64, 48) == 1
        again = LeRobotDataset(tmp_path / "again").video(0, IMAGE_KEYS[0])[0].astype(float)
        own, other = (float(np.abs(again - views[n]).mean()) for n in ("gr1", "h1"))
        assert own < 0.5 * other, (own, other)
    finally:
        for s in sessions:
            s.recorder.close()


def test_the_robots_collide_with_each_other_and_the_scene_but_not_with_themselves():
    """MuJoCo's filter: two geoms may touch if either's contype meets the other's conaffinity."""
    from studio.sim import World, robot_prefix

    placed = scene_robots("handover")
    assert placed is not None
    world = World([(load_robot(n), p) for n, p in placed], "handover")
    m = world.model

    def solid(k: int) -> list[int]:
        prefix = robot_prefix(k)
        return [
            g
            for g in range(m.ngeom)
            if m.geom_contype[g] | m.geom_conaffinity[g]
            and (m.body(m.geom_bodyid[g]).name.startswith("r1/") == (prefix == "r1/"))
            and m.geom_bodyid[g] != 0
            and m.body(m.geom_bodyid[g]).name not in ("table", "can_red_0", "mark")
        ]

    def may_touch(a: int, b: int) -> bool:
        return bool(m.geom_contype[a] & m.geom_conaffinity[b] or m.geom_contype[b] & m.geom_conaffinity[a])

    h1, gr1 = solid(0), solid(1)
    assert h1 and gr1
    table = m.geom("table_top").id
    assert all(may_touch(g, table) for g in h1 + gr1)  # the scene
    assert may_touch(h1[0], gr1[0]) and all(may_touch(a, b) for a in h1[:20] for b in gr1[:20])
    assert not any(may_touch(a, b) for a in h1 for b in h1[:20])  # never itself
    assert not any(may_touch(a, b) for a in gr1 for b in gr1[:20])


def _neck_policy(path: Path, robot: str, turn: float) -> Path:
    """A tiny ACT whose every action is ``robot``'s home pose with the neck turned by ``turn``."""
    torch = pytest.importorskip("torch")
    from studio.policy.act import ACT
    from studio.policy.checkpoint import save_checkpoint
    from studio.policy.config import PolicyConfig

    spec = load_robot(robot)
    torch.manual_seed(0)
    model = ACT(PolicyConfig.tiny(chunk=8), spec.nu)
    home = np.asarray(spec.home, dtype=float)
    target = home.copy()
    target[spec.indices("neck")[0]] += turn
    with torch.no_grad():
        model.action_head.weight.zero_()
        model.action_head.bias.zero_()
    model.set_stats(home, np.ones(spec.nu), target, np.ones(spec.nu))
    meta = {"action_names": list(spec.action_names), "fps": 30, "robot": spec.name}
    return save_checkpoint(path, model, meta)


def test_each_robot_runs_a_policy_of_its_own_and_a_reset_leaves_the_other_robot_be(tmp_path: Path):
    """The Policy panel and API act on the robot named: the GR-1's policy turns only the GR-1's
    head, the H1's policy is refused for the GR-1, the H1 shows no rollout, and resetting the
    GR-1's scene puts the GR-1 back while the H1 stays where it is and the clock runs on."""
    from studio.config import ServeConfig
    from studio.errors import StudioError
    from studio.server.actions import Studio
    from studio.server.commands import PolicyCommand
    from studio.server.control import Refused
    from tests.conftest import wait_until

    policies = tmp_path / "policies"
    policies.mkdir()
    gr1 = str(_neck_policy(policies / "gr1.pt", "gr1_gripper", 0.3))
    h1 = str(_neck_policy(policies / "h1.pt", "h1_inspire", 0.3))
    app = Studio(
        SessionConfig(scene="handover", data_root=str(tmp_path / "data"), width=64, height=48),
        ServeConfig(policies=policies),
    )
    app.start()
    try:
        a, b = app.sessions
        actor = app.control.issue("api", "API client {n}")
        app.control.take(actor, 1)
        with pytest.raises(StudioError, match="trained on h1_inspire"):
            app.policy(actor, PolicyCommand.START, h1, robot=1)
        with pytest.raises(Refused):  # robot 0's control is not this actor's
            app.policy(actor, PolicyCommand.START, h1, robot=0)
        assert app.rollouts == {}
        neck = b.spec.indices("neck")[0]
        q_a, q_b = a.backend.read().q.copy(), b.backend.read().q.copy()
        st = app.policy(actor, PolicyCommand.START, gr1, robot=1)
        assert st["rollout"]["state"] == "running" and app.policy_status(0)["rollout"] is None
        assert wait_until(lambda: b.backend.read().q[neck] > q_b[neck] + 0.2, 30.0)
        assert np.abs(a.backend.read().q - q_a).max() < 0.01  # the H1 holds still
        # the H1's own policy turns its head meanwhile, then stops there
        app.control.take(actor, 0)
        app.policy(actor, PolicyCommand.START, h1, robot=0)
        h1_neck = a.spec.indices("neck")[0]
        assert wait_until(lambda: a.backend.read().q[h1_neck] > q_a[h1_neck] + 0.2, 30.0)
        app.policy(actor, PolicyCommand.STOP, robot=0)
        a_before, t_before = a.backend.read().q.copy(), a.backend.read().time
        app.policy(actor, PolicyCommand.RESET, robot=1)
        assert np.abs(b.backend.read().q - q_b).max() < 0.02  # the GR-1 is back as it started
        # the H1 is where it was (still settling from its stop), its head turned
        assert np.abs(a.backend.read().q - a_before).max() < 0.05
        assert a.backend.read().q[h1_neck] > q_a[h1_neck] + 0.2
        assert a.backend.read().time >= t_before  # the recordings' clock did not run back
        assert app.policy_status(1)["rollout"]["state"] == "stopped"
    finally:
        app.stop()


def test_a_replay_in_a_scene_of_two_robots_plays_the_whole_scene_as_recorded(tmp_path: Path):
    """Robot 2's take replayed: both loops stop, every frame puts both robots (and the scene) where
    they were, both cameras get the replayed state, recording is refused meanwhile, and closing
    hands both robots back to their operators where they stand."""
    sessions = open_sessions(
        SessionConfig(scene="handover", data_root=str(tmp_path), width=64, height=48, render_rate=30)
    )
    try:
        ops = [ScriptedOperator.for_loop(s.loop, sim_time=True, radius=0.06) for s in sessions]
        sessions[1].record_start()
        for i in range(60):  # 1 s at 60 Hz; robot 1 is driven too but only robot 2 records
            for s, op in zip(sessions, ops, strict=True):
                s.loop.tick(op(i / 60), now=i / 60)
        sessions[1].recorder.stop()
        sessions[1].recorder.wait_saved()
        recorded = LeRobotDataset(sessions[1].recorder.root).frames(0)["sim.state"]
        model = sessions[0].backend.model
        qs = [qpos_of_state(model, st) for st in recorded]
        assert np.abs(qs[-1] - qs[0]).max() > 0.01  # the take moved something

        sessions[0].record_start()  # robot 1's operator records: no replay meanwhile
        with pytest.raises(
            StudioError, match=r"stop recording \(h1_inspire, robot 1 of this scene\) before replaying"
        ):
            sessions[1].replay_open(0)
        sessions[0].recorder.discard()

        rep = sessions[1].replay_open(0)
        assert rep.follow_states
        assert all(s.replaying is sessions[1] for s in sessions)
        with pytest.raises(StudioError, match=r"close the replay before recording"):
            sessions[0].record_start()
        n0 = [s.loop.samples.get().tick for s in sessions]  # type: ignore[union-attr]
        for i in range(1, len(rep)):
            assert rep.step()
            np.testing.assert_allclose(sessions[0].backend.qpos(), qs[i], atol=1e-6)  # both robots, the can
        sessions[1]._publish()
        # every robot's camera is handed the replayed state
        assert all(s.loop.samples.get().tick > n for s, n in zip(sessions, n0, strict=True))  # type: ignore[union-attr]
        rep.seek(5)
        np.testing.assert_allclose(sessions[0].backend.qpos(), qs[5], atol=1e-6)
        sessions[1].replay_close(restart=False)
        assert all(s.replaying is None for s in sessions)
        # back to teleoperation from where the replay left both robots: the targets are there
        for s in sessions:
            ee = np.array([s.site_pose(a.ee_site) for a in s.spec.arms])
            base = s.backend.world.placements[s.index].pose()
            local = np.linalg.inv(base) @ ee
            np.testing.assert_allclose(s.loop.targets[:, :3, 3], local[:, :3, 3], atol=0.02)
    finally:
        for s in sessions:
            s.recorder.close()
