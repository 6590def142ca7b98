"""The handover task: two robots, one can, handed from the H1's hand to the GR-1's gripper."""

from __future__ import annotations

from pathlib import Path

import pytest

from studio.evaluate import run_episode, scripted_operator, task_robots
from studio.gestures import EndingGesture
from studio.robot import load_robot
from studio.scripted import HandoverOperator
from studio.sim import World, scene_robots
from studio.tasks import TaskError, TaskRun, load_task
from studio.teleop import TeleopLoop


def _world() -> World:
    placed = scene_robots("handover")
    assert placed is not None
    return World([(load_robot(name), place) for name, place in placed], "handover")


def test_the_task_names_each_robots_hands_and_grasps():
    t = load_task("handover")
    assert t.stages == ("pick", "pass", "place")
    assert t.judges == {"pick": "lifted", "pass": "handed_over", "place": "released"}
    assert t.hand_over == ("left", "r1/right")  # from the H1's left hand to the GR-1's right
    assert task_robots("handover", "ignored") == ["h1_inspire", "gr1_gripper"]
    world = _world()
    run = TaskRun(t, world.backend(0))
    assert run.hands == {"left", "right", "r1/left", "r1/right"}
    m = world.model
    bodies = {
        hand: {m.body(int(m.geom_bodyid[g])).name for g in geoms} for hand, geoms in run._hand_geoms.items()
    }
    for hand, names in bodies.items():  # each hand's bodies are its own robot's, on its side
        second = hand.startswith("r1/")
        assert names and all(n.startswith("r1/") == second for n in names), (hand, names)
    assert all(n.startswith("L_") for n in bodies["left"]), bodies["left"]  # the H1's Inspire hand
    assert all(n.startswith("r1/right_") for n in bodies["r1/right"]), bodies[
        "r1/right"
    ]  # the GR-1's gripper
    assert not bodies["r1/right"] & bodies["r1/left"]
    # each robot holds its own way ([grasp.<robot>]), both at the shared hand-over point
    h1, gr1 = (t.grasp(load_robot(n)) for n in ("h1_inspire", "gr1_gripper"))
    assert h1.get("style", "side") == "side" and gr1["style"] == "behind"
    assert h1["point"] == gr1["point"]
    loops = [TeleopLoop(world.robots[k], world.backend(k)) for k in range(2)]
    ops = [scripted_operator(run, loop) for loop in loops]
    assert all(isinstance(op, HandoverOperator) for op in ops)
    assert [(op.hand, op.giving) for op in ops] == [("left", True), ("right", False)]  # type: ignore[attr-defined]
    run.reset(0)
    (name, _) = run.current_object()  # type: ignore[misc]
    assert run.touched_by(name) <= {"other"}  # standing on the table: no stage yet
    assert not any(run.results[-1].stages.values())
    # both plan the can; once the episode is over, both make the ending gesture
    assert not any(EndingGesture().active(op(0.0)) for op in ops)
    run.next_object()
    assert run.done and all(EndingGesture().active(op(1.0)) for op in ops)


def test_a_hand_over_to_a_hand_the_world_lacks_is_refused(tmp_path: Path):
    scene = tmp_path / "handover"
    src = Path(load_task("handover").scene).parent
    scene.mkdir()
    for f in ("scene.xml", "robots.toml"):
        (scene / f).write_text((src / f).read_text())
    text = (src / "task.toml").read_text().replace('"r1/right"]', '"r2/right"]')
    (scene / "task.toml").write_text(text)
    t = load_task("handover", tmp_path)
    with pytest.raises(TaskError, match="r2/right"):
        TaskRun(t, _world().backend(0))
    (scene / "task.toml").write_text(text.replace('["left", "r2/right"]', '["left", "left"]'))
    with pytest.raises(TaskError, match="hand_over"):
        load_task("handover", tmp_path)


def test_the_scripted_pair_hands_the_can_over_and_sets_it_down():
    """Real physics: the H1 picks the can and holds it out, the GR-1 takes it, the H1 lets go
    (the can then touches the GR-1's gripper alone), and the GR-1 sets it down on its mark. The
    pass keeps the two robots' hands apart (they would collide and push each other)."""
    gaps: list[float] = []

    def watch(run: TaskRun, t: float) -> None:
        if round(t * 60) % 4 == 0:
            gaps.append(run.hand_gap(*run.spec.hand_over))

    o = run_episode("handover", "h1_inspire", seed=0, watch=watch)
    (r,) = o.objects
    assert r.stages == {"pick": True, "pass": True, "place": True}, r
    assert min(gaps) > 0.0, f"the H1's hand went {-100 * min(gaps):.1f} cm into the GR-1's gripper"
    assert o.seconds < load_task("handover").seconds_per_object  # done before it timed out


def test_a_hand_over_is_collected_into_a_dataset_per_robot_that_replays_and_renders_again(tmp_path: Path):
    """`studio collect --task handover`: both robots at once, each into its own dataset on the
    one clock, each episode ended by its robot's gesture; replaying both together reaches the
    recorded outcome; a robot's dataset renders again through its own eyes; a rerun after a
    kill that lost one robot's save records that episode again only for that robot."""
    import shutil

    import cv2
    import numpy as np

    from studio.collect import CollectConfig, collect, dataset_roots, verify
    from studio.dataset import IMAGE_KEYS, LeRobotDataset
    from studio.rerender import rerender

    cfg = CollectConfig(task="handover", episodes=1, dataset=tmp_path / "ds", width=64, height=48)
    roots = dataset_roots(cfg)
    assert roots == [tmp_path / "ds-0-h1_inspire", tmp_path / "ds-1-gr1_gripper"]
    (ep,) = collect(cfg, progress=None)
    assert ep.ended_by_gesture and all(ep.objects[0].stages.values()), ep.objects
    a, b = (LeRobotDataset(r) for r in roots)
    assert [a.recorded_robot, b.recorded_robot] == ["h1_inspire", "gr1_gripper"]
    fa, fb = a.frames(0), b.frames(0)
    assert fa["action"].shape[1] == 28 and fb["action"].shape[1] == 19
    n = min(len(fa["timestamp"]), len(fb["timestamp"]))
    assert n > 600
    np.testing.assert_allclose(fa["timestamp"][:n], fb["timestamp"][:n])
    (check,) = verify(roots[1])
    assert check.same and check.state_error < 1e-5, (check.recorded, check.replayed, check.state_error)
    # the GR-1's dataset again, twice the size, still the GR-1's own view (not the H1's)
    assert rerender(roots[1], tmp_path / "big", 128, 96) == 1
    big = LeRobotDataset(tmp_path / "big").video(0, IMAGE_KEYS[0])[0]
    assert big.shape[:2] == (96, 128)
    again = cv2.resize(big, (64, 48), interpolation=cv2.INTER_AREA).astype(float)
    own, other = (float(np.abs(again - d.video(0, IMAGE_KEYS[0])[0].astype(float)).mean()) for d in (b, a))
    assert own < 0.5 * other, (own, other)
    # the H1's save lost: the rerun records the episode again, for the H1 alone
    shutil.rmtree(roots[0])
    assert len(collect(cfg, progress=None)) == 1
    assert [LeRobotDataset(r).num_episodes for r in roots] == [1, 1]
    assert LeRobotDataset(roots[0]).frames(0)["action"].shape == fa["action"].shape
