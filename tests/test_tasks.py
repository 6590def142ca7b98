"""Tasks as data: seeded resets, and success detectors that say yes and no where they should."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from studio.robot import RobotSpec, load_robot
from studio.sim import SCENES_DIR, MujocoBackend
from studio.tasks import TaskError, TaskRun, list_tasks, load_task


@pytest.fixture
def run(spec: RobotSpec) -> TaskRun:
    task = load_task("can_sorting")
    return TaskRun(task, MujocoBackend(spec, task.scene), spec.name)


def _settle(run: TaskRun, seconds: float = 0.6) -> None:
    for _ in range(round(seconds / run.backend.timestep)):
        mujoco.mj_step(run.backend.model, run.backend.data)


@pytest.fixture
def insertion() -> TaskRun:
    task = load_task("can_insertion")
    return TaskRun(task, MujocoBackend(load_robot("h1_inspire"), task.scene), "h1_inspire")


def test_tasks_load_and_name_what_is_valid():
    assert {"can_sorting", "can_insertion"} <= set(list_tasks())
    t = load_task("can_sorting")
    assert t.stages == ("pick", "place") and t.objects("h1_inspire") == 10 and t.objects("gr1_gripper") == 6
    assert t.order == "shuffled" and t.upright is None and t.operator == "sorting"
    ins = load_task("can_insertion")
    assert ins.stages == ("pick", "insert") and ins.objects("h1_inspire") == 6 and ins.order == "listed"
    (kind,) = ins.kinds
    assert [kind.target_of(o) for o in kind.objects] == [f"slot_{k}" for k in range(6)]
    with pytest.raises(TaskError, match=r"tasks: .*can_sorting"):
        load_task("no_such_task")
    with pytest.raises(TaskError, match=r"robot for task"):
        t.objects("nao")
    with pytest.raises(TaskError, match=r"gr1_gripper.*: h1_inspire"):
        ins.objects("gr1_gripper")


def test_a_kind_needs_a_known_region_for_each_object(tmp_path: Path):
    text = (SCENES_DIR / "can_insertion" / "task.toml").read_text()
    for bad, match in (
        (text.replace('"slot_4", "slot_5"]', '"slot_4"]'), r"6 objects but 5 targets"),
        (text.replace('"slot_4", "slot_5"]', '"slot_4", "slot_9"]'), r"unknown region .*'slot_9'.*slot_0"),
    ):
        (tmp_path / "t").mkdir(exist_ok=True)
        (tmp_path / "t" / "task.toml").write_text(bad)
        with pytest.raises(TaskError, match=match):
            load_task("t", tmp_path)


def test_reset_is_deterministic_for_a_seed(spec: RobotSpec, run: TaskRun):
    other = TaskRun(run.spec, MujocoBackend(spec, run.spec.scene), spec.name)
    run.reset(7)
    other.reset(7)
    np.testing.assert_array_equal(run.backend.data.qpos, other.backend.data.qpos)
    assert [o for o, _ in run._order] == [o for o, _ in other._order]
    other.reset(8)
    assert run.results[0].spawned_at != other.results[0].spawned_at
    kinds = [k.name for _, k in run._order]
    assert len(kinds) == run.n_objects and kinds.count("red") == kinds.count("green")


def test_detectors_say_no_for_a_can_on_the_table(run: TaskRun):
    run.reset(0)
    _settle(run)
    run.step()
    assert run.results[0].stages == {"pick": False, "place": False} and run.current == 0


def test_pick_is_detected_when_the_can_is_lifted(run: TaskRun):
    run.reset(1)
    name, _ = run.current_object()  # type: ignore[misc]
    a = run._adr[name][0]
    run.backend.data.qpos[a + 2] += 0.1  # held 10 cm up (by hand, for the test)
    mujoco.mj_forward(run.backend.model, run.backend.data)
    run.step()
    assert run.results[0].stages["pick"] and not run.results[0].stages["place"]


@pytest.mark.parametrize("right_bin", [True, False])
def test_place_is_detected_only_in_the_right_bin(run: TaskRun, right_bin: bool):
    run.reset(2)
    name, kind = run.current_object()  # type: ignore[misc]
    target = next(k.target for k in run.spec.kinds if (k.name == kind) == right_bin)
    c = run.backend.data.xpos[run._region_body[target]]
    run._place(name, (float(c[0]), float(c[1]), float(c[2]) + 0.07))  # dropped into that bin
    _settle(run)
    run.step()
    assert run.results[0].stages["place"] is right_bin
    assert run.current == 1, "the next can comes when this one rests in a bin"
    assert run.current_object() is not None


def test_an_episode_ends_after_every_can(run: TaskRun):
    run.reset(3)
    spots = [(-0.045, -0.045), (0.045, -0.045), (-0.045, 0.045), (0.045, 0.045), (0.0, 0.0)]
    placed = {"bin_left": 0, "bin_right": 0}
    for _ in range(run.n_objects):
        name, kind = run.current_object()  # type: ignore[misc]
        target = next(k.target for k in run.spec.kinds if k.name == kind)
        c = run.backend.data.xpos[run._region_body[target]]
        dx, dy = spots[placed[target]]
        placed[target] += 1
        run._place(name, (float(c[0]) + dx, float(c[1]) + dy, float(c[2]) + 0.07))
        _settle(run, 0.4)
        run.step()
    assert run.done and run.rates() == {"pick": 0.0, "place": 1.0}


def test_the_scripted_operator_sorts_through_the_whole_stack(spec: RobotSpec):
    """Operator poses (WebXR frames) -> retarget -> IK -> safety -> sim: two cans picked and sorted
    (the H1 hand from the bin's side, the GR-1 gripper from behind)."""
    from studio.evaluate import run_episode

    o = run_episode("can_sorting", spec.name, seed=0, objects=2)
    assert len(o.objects) == 2
    assert all(r.stages["pick"] for r in o.objects), o.objects
    assert all(r.stages["place"] for r in o.objects), o.objects


# -- can insertion (H1): six cans into six slots in a set order --


def test_insertion_reset_is_deterministic_for_a_seed(insertion: TaskRun):
    task = insertion.spec
    other = TaskRun(task, MujocoBackend(load_robot("h1_inspire"), task.scene), "h1_inspire")
    insertion.reset(5)
    other.reset(5)
    np.testing.assert_array_equal(insertion.backend.data.qpos, other.backend.data.qpos)
    assert [o for o, _ in insertion._order] == [f"can_{k}" for k in range(6)], "the set order"
    assert insertion.target() == "slot_0"
    other.reset(6)
    assert insertion.results[0].spawned_at != other.results[0].spawned_at
    (x0, x1), (y0, y1), _ = task.spawn
    for seed in range(20):  # every can appears within the spawn rectangle, standing
        other.reset(seed)
        x, y = other.results[0].spawned_at
        assert x0 <= x <= x1 and y0 <= y <= y1 and other.tilt("can_0") == 0.0


def _in_slot(run: TaskRun, slot: str, tilt_deg: float = 0.0) -> None:
    """Stand the can in play on the floor of ``slot`` (by hand, for the test), tilted about x."""
    name, _ = run.current_object()  # type: ignore[misc]
    c = run.region_pos(slot)
    run._place(name, (float(c[0]), float(c[1]), float(c[2]) + run.half_height(name) + 0.001))
    if tilt_deg:
        a = run._adr[name][0]
        h = np.radians(tilt_deg) / 2
        run.backend.data.qpos[a + 3 : a + 7] = (np.cos(h), np.sin(h), 0.0, 0.0)
        mujoco.mj_forward(run.backend.model, run.backend.data)


def test_insert_is_detected_for_a_can_standing_in_its_slot(insertion: TaskRun):
    insertion.reset(0)
    _in_slot(insertion, "slot_0")
    _settle(insertion)
    assert insertion.tilt("can_0") < 1.0
    insertion.step()
    assert insertion.results[0].stages == {"pick": False, "insert": True}
    assert insertion.current == 1 and insertion.target() == "slot_1", "the next can comes, for the next slot"
    np.testing.assert_allclose(
        insertion.position("can_0")[:2], insertion.region_pos("slot_0")[:2], atol=0.011
    )


@pytest.mark.parametrize("where", ["table", "wrong_slot", "on_the_walls", "tilted"])
def test_insert_is_not_detected_elsewhere(insertion: TaskRun, where: str):
    insertion.reset(1)
    name, _ = insertion.current_object()  # type: ignore[misc]
    if where == "wrong_slot":
        _in_slot(insertion, "slot_1")
    elif where == "on_the_walls":  # lying across the holder, over its own slot
        c = insertion.region_pos("slot_0")
        insertion._place(name, (float(c[0]), float(c[1]), float(c[2]) + 0.07))
        a = insertion._adr[name][0]
        insertion.backend.data.qpos[a + 3 : a + 7] = (np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0)
        mujoco.mj_forward(insertion.backend.model, insertion.backend.data)
    elif where == "tilted":  # in its slot but leaning 30 degrees (held still, by hand)
        _in_slot(insertion, "slot_0", tilt_deg=30.0)
    if where != "tilted":
        _settle(insertion)
    insertion.step()
    assert insertion.results[0].stages["insert"] is False, insertion.position(name)
    if where == "tilted":  # the same can upright there does count: only the tilt was wrong
        _in_slot(insertion, "slot_0")
        insertion.step()
        assert insertion.results[0].stages["insert"] is True


def test_insertion_pick_is_detected_when_the_can_is_lifted(insertion: TaskRun):
    insertion.reset(2)
    _settle(insertion, 0.2)
    insertion.step()
    assert insertion.results[0].stages == {"pick": False, "insert": False}
    a = insertion._adr["can_0"][0]
    insertion.backend.data.qpos[a + 2] += 0.1  # held 10 cm up (by hand, for the test)
    mujoco.mj_forward(insertion.backend.model, insertion.backend.data)
    insertion.step()
    assert insertion.results[0].stages == {"pick": True, "insert": False}


def test_the_scripted_operator_inserts_through_the_whole_stack():
    """Operator poses (WebXR frames, a thumb-index pinch) -> retarget -> IK -> safety -> sim: two
    cans picked and inserted, upright, into the first two slots of the set order."""
    from studio.evaluate import run_episode

    o = run_episode("can_insertion", "h1_inspire", seed=0, objects=2)
    assert [r.target for r in o.objects] == ["slot_0", "slot_1"]
    assert all(r.stages["pick"] for r in o.objects), o.objects
    assert all(r.stages["insert"] for r in o.objects), o.objects
