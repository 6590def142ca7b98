"""A scene of several robots: the world they share, a session per robot, each loop apart."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from studio.config import SessionConfig
from studio.errors import SceneError
from studio.operator import ScriptedOperator
from studio.session import open_sessions
from studio.sim import scene_robots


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
