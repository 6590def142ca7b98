"""Tasks as data: seeded resets, and success detectors that say yes and no where they should."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from studio.robot import RobotSpec
from studio.sim import MujocoBackend
from studio.tasks import TaskError, TaskRun, list_tasks, load_task


@pytest.fixture
def run(spec: RobotSpec) -> TaskRun:
    task = load_task("can_sorting")
    return TaskRun(task, MujocoBackend(spec, task.scene), spec.name)


def _settle(run: TaskRun, seconds: float = 0.6) -> None:
    for _ in range(round(seconds / run.backend.timestep)):
        mujoco.mj_step(run.backend.model, run.backend.data)


def test_tasks_load_and_name_what_is_valid():
    assert "can_sorting" in list_tasks()
    t = load_task("can_sorting")
    assert t.stages == ("pick", "place") and t.objects("h1_inspire") == 10 and t.objects("gr1_gripper") == 6
    with pytest.raises(TaskError, match=r"tasks: .*can_sorting"):
        load_task("no_such_task")
    with pytest.raises(TaskError, match=r"robot for task"):
        t.objects("nao")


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


def test_a_layout_puts_the_objects_it_names_where_it_says(run: TaskRun):
    run.reset(0, layout=[("green", 0.40, 0.05), ("red", 0.49, -0.05)])
    name, kind = run.current_object()  # type: ignore[misc]
    assert kind == "green" and run.results[0].spawned_at == (0.40, 0.05)
    np.testing.assert_allclose(run._pos(name), (0.40, 0.05, run.spec.spawn[2]))
    run.next_object()
    assert run.current_object()[1] == "red" and run.results[1].spawned_at == (0.49, -0.05)  # type: ignore[index]
    run.next_object()
    assert run.done
    with pytest.raises(TaskError, match=r"task can_sorting: unknown kind 'blue'; kinds: green, red"):
        run.reset(0, layout=[("blue", 0.4, 0.0)])
