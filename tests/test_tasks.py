"""Tasks as data: seeded resets, and success detectors that say yes and no where they should."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pytest

from studio.robot import RobotSpec, RobotSpecError, load_robot
from studio.sim import MujocoBackend
from studio.tasks import TaskError, TaskRun, list_tasks, load_task
from tests.conftest import edited_task

TASKS = ["can_sorting", "unloading", "can_insertion"]


def _task_run(task: str, spec: RobotSpec, objects: int | None = None) -> TaskRun:
    """A run of ``task`` on ``spec``'s robot; skips robots the task is not made for."""
    t = load_task(task)
    if spec.hands[0].kind not in t.hands:
        pytest.skip(f"{task} needs {t.hands} hands, {spec.name} has a {spec.hands[0].kind}")
    return TaskRun(t, MujocoBackend(spec, t.scene), objects)


@pytest.fixture
def run(spec: RobotSpec) -> TaskRun:
    return _task_run("can_sorting", spec)


def _settle(run: TaskRun, seconds: float = 0.6) -> None:
    for _ in range(round(seconds / run.backend.timestep)):
        mujoco.mj_step(run.backend.model, run.backend.data)


@pytest.fixture
def insertion() -> TaskRun:
    task = load_task("can_insertion")
    return TaskRun(task, MujocoBackend(load_robot("h1_standin"), task.scene))


def test_tasks_load_and_name_what_is_valid():
    assert set(TASKS) <= set(list_tasks())
    t = load_task("can_sorting")
    h1, gr1 = load_robot("h1_standin"), load_robot("gr1_standin")
    assert t.stages == ("pick", "place") and t.objects(h1) == 10 and t.objects(gr1) == 6
    # the GR-1's own grasp replaces the task's fields; the H1 holds as the task says
    assert t.grasp(gr1)["style"] == "behind" and t.grasp(h1) == t.grasp_default
    assert t.judges == {"pick": "lifted", "place": "placed"} and t.operator == "can_sorting"
    assert t.order == "shuffled" and t.upright is None
    u = load_task("unloading")
    assert u.stages == ("extract", "pass", "place") and u.objects(h1) == 4 and len(u.slots) == 4
    assert u.judges == {"extract": "lifted", "pass": "handed_over", "place": "released"}
    assert u.operator == "unloading" and not u.keep_placed
    ins = load_task("can_insertion")
    assert ins.stages == ("pick", "insert") and ins.objects(h1) == 6 and ins.order == "listed"
    assert ins.judges == {"pick": "lifted", "insert": "placed"} and ins.operator == "insertion"
    assert ins.upright == 10.0 and ins.keep_placed
    (kind,) = ins.kinds
    assert [kind.target_of(o) for o in kind.objects] == [f"slot_{k}" for k in range(6)]
    with pytest.raises(TaskError, match=r"tasks: .*can_sorting"):
        load_task("no_such_task")
    with pytest.raises(
        TaskError, match=r"task unloading needs dexterous hands; robot gr1_standin has a gripper"
    ):
        u.objects(gr1)  # its operator hands a tube over from fingers to fingers
    with pytest.raises(TaskError, match=r"needs dexterous hands"):
        ins.grasp(gr1)


def test_a_kind_needs_a_known_region_for_each_object(tmp_path: Path):
    for new, match in (
        ('"slot_4"]', r"6 objects but 5 targets"),
        ('"slot_4", "slot_9"]', r"unknown region .*'slot_9'.*slot_0"),
    ):
        edited_task(tmp_path, "can_insertion", '"slot_4", "slot_5"]', new)
        with pytest.raises(TaskError, match=match):
            load_task("t", tmp_path)


def test_a_stage_without_a_known_judge_is_refused(tmp_path: Path):
    for old, new, match in [
        (
            'pass = "handed_over"',
            'pass = "waved"',
            "stage 'pass': unknown judge 'waved'; judges: handed_over, lifted",
        ),
        ('extract = "lifted"', "", "stage 'extract' has no judge"),
    ]:
        edited_task(tmp_path, "unloading", old, new, name="unloading")
        with pytest.raises(TaskError, match=match):
            load_task("unloading", tmp_path)


@pytest.mark.parametrize("task", TASKS)
def test_reset_is_deterministic_for_a_seed(spec: RobotSpec, task: str):
    run, other = _task_run(task, spec), _task_run(task, spec)
    run.reset(7)
    other.reset(7)
    np.testing.assert_array_equal(run.backend.data.qpos, other.backend.data.qpos)
    assert [o for o, _ in run._order] == [o for o, _ in other._order]
    kinds = [k.name for _, k in run._order]
    assert len(kinds) == run.n_objects
    n_kinds = len(run.spec.kinds)
    assert all(
        kinds.count(k.name) in (run.n_objects // n_kinds, -(-run.n_objects // n_kinds))
        for k in run.spec.kinds
    )

    def spawns(r: TaskRun) -> list[tuple[float, float]]:
        while not r.done:
            r.next_object()
        return [o.spawned_at for o in r.results]

    other.reset(8)
    seq7, seq8 = spawns(run), spawns(other)
    assert seq7 != seq8
    run.reset(7)
    assert spawns(run) == seq7
    if run.spec.slots:  # every tube stands in one of the rack's slots
        assert set(seq7) <= set(run.spec.slots)


@pytest.mark.parametrize("task", TASKS)
def test_detectors_say_no_for_an_object_where_it_appeared(spec: RobotSpec, task: str):
    run = _task_run(task, spec)
    run.reset(0)
    _settle(run)
    run.step()
    assert run.results[0].stages == {s: False for s in run.spec.stages} and run.current == 0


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
    # the next can comes once this one has rested in a bin as long as the scripted demonstrations
    # take to get the hand back (the task's next_after), not at once
    assert run.spec.next_after > 0 and run.current == 0
    _settle(run, run.spec.next_after - 0.1)
    run.step()
    assert run.current == 0
    _settle(run, 0.15)
    run.step()
    assert run.current == 1
    assert run.current_object() is not None


def test_an_episode_ends_after_every_can(run: TaskRun):
    run.reset(3)
    spots = [(-0.045, -0.045), (0.045, -0.045), (-0.045, 0.045), (0.045, 0.045), (0.0, 0.0)]
    placed = {"bin_left": 0, "bin_right": 0}
    for i in range(run.n_objects):
        name, kind = run.current_object()  # type: ignore[misc]
        target = next(k.target for k in run.spec.kinds if k.name == kind)
        c = run.backend.data.xpos[run._region_body[target]]
        dx, dy = spots[placed[target]]
        placed[target] += 1
        run._place(name, (float(c[0]) + dx, float(c[1]) + dy, float(c[2]) + 0.07))
        _settle(run, 0.4)
        run.step()
        for _ in range(round(run.spec.next_after / 0.1) + 10):  # judged, then next_after on
            if run.current != i:
                break
            _settle(run, 0.1)
            run.step()
        assert run.current == i + 1
    assert run.done and run.rates() == {"pick": 0.0, "place": 1.0}


#: robot and task pairs whose scripted operator does not yet get two objects through every stage
#: (issue 15: benchmarks/RESULTS.md has the measurements); they run, and pass loudly (XPASS)
NOT_YET: dict[tuple[str, str], str] = {}


@pytest.mark.parametrize("task", TASKS)
def test_the_scripted_operator_works_through_the_whole_stack(spec: RobotSpec, task: str, request):
    """Operator poses (WebXR frames) -> retarget -> IK -> safety -> sim: two objects through every
    stage (can sorting: the H1 hand from the bin's side, the GR-1 gripper from behind the can;
    unloading: out of the rack, handed over, set down on the spot; can insertion: held in a
    thumb-index pinch, inserted upright into its slot)."""
    from studio.evaluate import run_episode

    if spec.hands[0].kind not in load_task(task).hands:
        pytest.skip(f"{task} needs {load_task(task).hands} hands")
    if (spec.name, task) in NOT_YET:
        request.applymarker(pytest.mark.xfail(reason=NOT_YET[spec.name, task], strict=False))
    o = run_episode(task, spec.name, seed=0, objects=2)
    assert len(o.objects) == 2
    for stage in load_task(task).stages:
        assert all(r.stages[stage] for r in o.objects), (stage, o.objects)
    if task == "can_insertion":  # into the first two slots of the set order
        assert [r.target for r in o.objects] == ["slot_0", "slot_1"]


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


# -- tube unloading: each detector says yes for a state set by hand, and no for a near miss --


@pytest.fixture
def unloading() -> TaskRun:
    return _task_run("unloading", load_robot("h1_standin"))


def _tube(run: TaskRun) -> str:
    return run.current_object()[0]  # type: ignore[index]


@pytest.mark.parametrize("rise, extracted", [(0.10, True), (0.05, False)])
def test_extract_needs_the_tube_clear_of_the_rack(unloading: TaskRun, rise: float, extracted: bool):
    unloading.reset(1)
    name = _tube(unloading)
    a = unloading._adr[name][0]
    unloading.backend.data.qpos[a + 2] += rise  # held up by hand, for the test (5 cm is still in its slot)
    mujoco.mj_forward(unloading.backend.model, unloading.backend.data)
    unloading.step()
    assert unloading.results[0].stages == {"extract": extracted, "pass": False, "place": False}


def _against_palm(run: TaskRun, name: str, side: str, gap: float = -0.001) -> np.ndarray:
    """Put the tube along a hand's palm, on its palm side, ``gap`` from its surface (m; negative:
    pressed in). Returns the tube's centre."""
    m, d = run.backend.model, run.backend.data
    body = m.body(f"{side}_hand").id
    palm = next(
        g for g in range(m.ngeom) if m.geom_bodyid[g] == body and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
    )
    R = d.geom_xmat[palm].reshape(3, 3)
    c = d.geom_xpos[palm] - R[:, 2] * (m.geom_size[palm][2] + m.geom(name).size[0] + gap)
    q = np.zeros(4)
    mujoco.mju_mat2Quat(
        q, np.column_stack([R[:, 2], R[:, 0], R[:, 1]]).reshape(-1)
    )  # tube axis along the palm's width
    qa = run._adr[name][0]
    d.qpos[qa : qa + 3], d.qpos[qa + 3 : qa + 7] = c, q
    mujoco.mj_forward(m, d)
    return c


@pytest.mark.parametrize(
    "touching, handed", [(("left",), True), (("right",), False), (("left", "other"), False)]
)
def test_pass_needs_the_left_hand_alone(unloading: TaskRun, touching: tuple[str, ...], handed: bool):
    unloading.reset(2)
    name = _tube(unloading)
    c = _against_palm(unloading, name, touching[0])
    if "other" in touching:  # a second tube, parked, now leaning on this one
        spare = next(o for o in unloading.spec.kinds[0].objects if o != name)
        unloading._place(spare, (float(c[0]), float(c[1]), float(c[2]) - 0.029))
    assert unloading.touched_by(name) == set(touching)
    d, held_for = unloading.backend.data, unloading.spec.held_for
    assert held_for > 0
    unloading.step()
    assert not unloading.results[0].stages["pass"], "not on the first touch: it may be falling past"
    d.time += held_for  # held so for a while
    unloading.step()
    assert unloading.results[0].stages["pass"] is handed


def test_pass_is_not_a_brush_in_passing(unloading: TaskRun):
    unloading.reset(2)
    name = _tube(unloading)
    d = unloading.backend.data
    for _ in range(3):  # touching the left hand, then not, then again: never for long enough at once
        _against_palm(unloading, name, "left")
        unloading.step()
        d.time += 0.6 * unloading.spec.held_for
        unloading._place(name, (0.6, 0.0, 1.4))  # in mid-air, touching nothing
        assert not unloading.touched_by(name)
        unloading.step()
    assert not unloading.results[0].stages["pass"]


@pytest.mark.parametrize(
    "where, placed", [("spot", True), ("beside", False), ("moving", False), ("held", False)]
)
def test_place_needs_the_tube_at_rest_on_the_spot_and_let_go(unloading: TaskRun, where: str, placed: bool):
    unloading.reset(3)
    name = _tube(unloading)
    m, d = unloading.backend.model, unloading.backend.data
    if where == "held":  # against the left palm, with the spot moved under it (a hand at home
        c = _against_palm(unloading, name, "left")  # cannot reach the table)
        m.body_pos[m.body("spot").id] = (c[0], c[1], c[2] - 0.05)
        mujoco.mj_forward(m, d)
        assert unloading.touched_by(name) == {"left"} and unloading.inside(name, "spot")
    else:
        c = d.xpos[unloading._region_body["spot"]].copy()
        dx = 0.1 if where == "beside" else 0.0
        unloading._place(name, (float(c[0]) + dx, float(c[1]), float(c[2]) + 0.0755))  # standing upright
        _settle(unloading, 0.4)
        if where == "moving":
            d.qvel[unloading._adr[name][1]] = 0.2  # sliding at 20 cm/s
    unloading.step(advance=False)
    assert unloading.results[0].stages["place"] is placed
    unloading.step()
    if placed:  # the next tube comes, and the placed one leaves the spot for it
        assert unloading.current == 1 and not unloading.inside(name, "spot")


# -- can insertion (H1): six cans into six slots in a set order --


def test_insertion_reset_is_deterministic_for_a_seed(insertion: TaskRun):
    task = insertion.spec
    other = TaskRun(task, MujocoBackend(load_robot("h1_standin"), task.scene))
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


@pytest.mark.parametrize("task", TASKS)
def test_each_task_names_its_scripted_operator_and_holds_as_its_grasp_says(spec: RobotSpec, task: str):
    from studio.evaluate import scripted_operator
    from studio.scripted import OPERATORS
    from studio.teleop import TeleopLoop

    run = _task_run(task, spec)
    op = scripted_operator(run, TeleopLoop(spec, run.backend))
    assert type(op) is OPERATORS[run.spec.operator]
    assert type(op.grasp) is type(op).grasp_type


def test_upright_needs_a_stage_judged_at_rest(tmp_path: Path):
    edited_task(tmp_path, "can_insertion", 'stages = ["pick", "insert"]', 'stages = ["pick"]')
    with pytest.raises(TaskError, match=r"upright needs a stage judged placed or released"):
        load_task("t", tmp_path)


def test_a_tilted_grasp_turns_the_fingers_down_round_the_object():
    from studio.frames import rot
    from studio.scripted import Grasp

    R0, off = rot("x", -np.pi / 2), np.array([0.09, -0.044, -0.02])  # palm toward the can, left hand
    R, o = Grasp(offset=(0.09, -0.044, -0.02), pitch=30.0).tilted(R0, off)
    assert R[2, 0] == pytest.approx(-np.sin(np.radians(30)))  # the fingers point 30 degrees down
    # the object sits where it did in the hand's frame: the hand turned round it
    np.testing.assert_allclose(R.T @ o, R0.T @ off, atol=1e-12)
    assert Grasp(offset=(0.1, 0.0, 0.0)).tilted(R0, off) == (R0, off)


def test_an_upright_grasp_turns_the_hand_round_a_leaning_can_until_it_stands():
    from types import SimpleNamespace

    from studio.scripted import CanInsertionOperator, Grasp

    axis = np.array([0.05, -0.25, 0.97])
    axis /= np.linalg.norm(axis)  # leaning 15 degrees in the pinch
    straighten = CanInsertionOperator._straighten
    F = straighten(SimpleNamespace(grasp=Grasp(offset=(0.1, 0.0, 0.0), upright=1.0)), axis)
    np.testing.assert_allclose(F @ axis, [0.0, 0.0, 1.0], atol=1e-12)
    half = straighten(SimpleNamespace(grasp=Grasp(offset=(0.1, 0.0, 0.0), upright=0.5)), axis)
    assert np.degrees(np.arccos((half @ axis)[2])) == pytest.approx(0.5 * np.degrees(np.arccos(axis[2])))
    # a grasp that leaves the can as it hangs (the stand-ins') turns nothing
    assert (straighten(SimpleNamespace(grasp=Grasp(offset=(0.1, 0.0, 0.0))), axis) == np.eye(3)).all()
    with pytest.raises(ValueError, match=r"grasp upright 1.5 must be within 0..1"):
        Grasp(offset=(0.1, 0.0, 0.0), upright=1.5)


def test_a_task_out_of_reach_is_reported_before_it_runs(tmp_path: Path):
    scenes = edited_task(tmp_path, "can_sorting", "x = [0.38, 0.50]", "x = [0.38, 1.60]")
    task = load_task("t", scenes)
    with pytest.raises(
        TaskError, match=r"spawn corner \(1\.60, .*\) is \d+\.\d cm out of robot h1_standin's reach"
    ):
        TaskRun(task, MujocoBackend(load_robot("h1_standin"), load_task("can_sorting").scene))


def test_a_tall_robot_gets_the_work_raised_to_its_shoulders():
    """The real H1's shoulders stand 0.59 m above can sorting's table, over the scene's band
    (0.40-0.52): the table and all on it rise by the difference, its legs still on the floor; the
    stand-ins the band was made with keep the table as it is."""
    task = load_task("can_sorting")
    h1 = load_robot("h1_inspire")
    run = TaskRun(task, MujocoBackend(h1, task.scene))
    assert run.lift == pytest.approx(h1.shoulder_height - 0.88 - 0.52, abs=1e-4) and run.lift > 0.05
    m, d = run.backend.model, run.backend.data
    mujoco.mj_forward(m, d)
    top = m.geom("table_top").id
    assert d.geom_xpos[top][2] + m.geom_size[top][2] == pytest.approx(0.88 + run.lift, abs=1e-6)
    legs = [g for g in range(m.ngeom) if m.geom_bodyid[g] == m.body("table").id and g != top]
    assert legs and all(abs(d.geom_xpos[g][2] - m.geom_size[g][2]) < 1e-6 for g in legs)  # on the floor
    assert run.spec.spawn[2] == pytest.approx(task.spawn[2] + run.lift)
    for name in ("h1_standin", "gr1_gripper"):
        assert MujocoBackend(load_robot(name), task.scene).work_lift == 0.0


def test_a_robot_that_stands_closer_gets_the_work_moved_toward_it(tmp_path):
    """``[tasks.<task>] closer`` moves the scene's work (table, bins, where cans appear) toward
    the robot by that much, for that task only; a value out of range is refused, naming it."""
    task = load_task("can_sorting")
    base = load_robot("h1_standin")
    near = replace(base, tasks={"can_sorting": {"closer": 0.04}})
    far_run, near_run = (TaskRun(task, MujocoBackend(r, task.scene)) for r in (base, near))
    assert near_run.shift[0] == pytest.approx(-0.04) and far_run.shift[0] == 0.0
    for r in (far_run, near_run):
        mujoco.mj_forward(r.backend.model, r.backend.data)
    for name in ("table", "bin_left", "bin_right"):
        moved = near_run.backend.data.body(name).xpos - far_run.backend.data.body(name).xpos
        assert moved == pytest.approx([-0.04, 0.0, 0.0], abs=1e-9)
    (x0, x1), _, _ = near_run.spec.spawn
    assert (x0, x1) == pytest.approx((task.spawn[0][0] - 0.04, task.spawn[0][1] - 0.04))
    other = load_task("unloading")
    assert MujocoBackend(near, other.scene).work_shift[0] == 0.0  # another task: where it was
    src = (Path(base.xml_path).parent / "robot.toml").read_text()
    folder = tmp_path / "r"
    shutil.copytree(Path(base.xml_path).parent, folder)
    (folder / "robot.toml").write_text(src + "\n[tasks.can_sorting]\ncloser = 0.5\n")
    with pytest.raises(RobotSpecError, match=r"\[tasks.can_sorting\] closer must be"):
        load_robot(str(folder))


def test_a_missing_operator_stops_short_of_the_can_and_goes_the_rest_of_the_way():
    from studio.errors import StudioError
    from studio.evaluate import scripted_operator
    from studio.teleop import TeleopLoop

    spec = load_robot("h1_inspire")
    run = _task_run("can_sorting", spec)
    run.reset(3)
    loop = TeleopLoop(spec, run.backend)
    clean = scripted_operator(run, loop)
    plans = []
    for seed in (5, 5, 6):
        op = scripted_operator(run, loop, miss=0.03, seed=seed)
        plans.append([op._plan_part(0.0, 0) for _ in range(40)])
    side_steps = plans[0]
    hold = clean._plan_part(0.0, 0)[2][1]  # the clean plan's third step: in to the grasp
    (side,) = hold
    p_hold = hold[side][0]
    way = clean.grasp.out(side) / np.linalg.norm(clean.grasp.out(side))
    missed = 0
    for steps in side_steps:
        assert steps[-8][1][side][0] == pytest.approx(p_hold)  # every grasp closes where a clean one does
        assert steps[-7][1][side][0] == pytest.approx(p_hold)
        assert (steps[-8][1][side][2], steps[-7][1][side][2]) == (0.0, clean.grasp.closure)
        if len(steps) == len(clean._plan_part(0.0, 0)) + 2:
            missed += 1
            short = steps[2][1][side][0]
            d = short - p_hold
            assert 0.015 <= float(d @ way) <= 0.03  # short of the can, on its way in
            assert steps[3][1][side][0] == pytest.approx(short)  # stops there
            assert steps[4][1][side][0] == pytest.approx(p_hold)  # then goes the rest of the way, open
            assert steps[4][1][side][2] == 0.0
        else:
            assert steps[2][1][side][0] == pytest.approx(p_hold)
    assert 8 <= missed <= 32  # about half the grasps
    # the misses repeat for a seed and change with it
    flat = [[float(s[2][1][side][0][1]) for s in plan] for plan in plans]
    assert flat[0] == flat[1] and flat[0] != flat[2]
    with pytest.raises(StudioError, match=r"miss 0.5 m must be within 0..0.1"):
        scripted_operator(run, loop, miss=0.5)
    folding = load_task("folding")
    towel = TaskRun(folding, MujocoBackend(load_robot("h1_standin"), folding.scene))
    with pytest.raises(StudioError, match=r"does not miss on purpose"):
        scripted_operator(towel, TeleopLoop(towel.backend.spec, towel.backend), miss=0.03)


def test_a_gripper_coming_from_behind_misses_sideways_not_along_its_way_in():
    """The GR-1's jaws come in from behind the can (along x): a miss stops M/2..M back along
    that way, and its error across is sideways and up or down, never more along the way."""
    from studio.evaluate import scripted_operator
    from studio.teleop import TeleopLoop

    spec = load_robot("gr1_gripper")
    run = _task_run("can_sorting", spec)
    run.reset(0)
    op = scripted_operator(run, TeleopLoop(spec, run.backend), miss=0.04, seed=2)
    assert op.grasp.style == "behind"
    hold = np.array([0.4, 0.1, 0.8])
    for side in (0, 1):
        way = op.grasp.out(side) / np.linalg.norm(op.grasp.out(side))
        assert abs(way[0]) > 0.5
        ds = [d - hold for d in (op._missed(side, hold) for _ in range(200)) if d is not None]
        assert 60 <= len(ds) <= 140  # about half the grasps
        along = np.array([d @ way for d in ds])
        across = np.array([d - (d @ way) * way for d in ds])
        assert along.min() >= 0.02 - 1e-9 and along.max() <= 0.04 + 1e-9
        assert np.abs(across[:, 1]).max() <= 0.02 + 1e-9 and np.abs(across[:, 1]).max() > 0.01  # sideways
        assert np.abs(across[:, 2]).max() <= 0.01 + 1e-9


@pytest.mark.parametrize("robot", ["h1_inspire", "gr1_gripper"])
def test_the_scripted_operator_looks_at_the_can_through_the_robots_eyes(robot: str):
    """Where the scripted operator looks is in the middle of the robot's view: it aims from the
    robot's neck, not from a person's head 1.6 m up (the real H1's camera, 18 cm higher, then
    looked 15 degrees over the can, which sat at the bottom edge of the image and the closing
    hand below it: demonstrations a policy could not learn the grasp from)."""
    from studio.evaluate import run_episode
    from studio.sim import eye_camera_name

    seen: list[float] = []

    def watch(run: TaskRun, t: float) -> None:
        if t < 2.9:  # from then on the hand is on its way in beside the can, the look on it
            return
        m, d = run.backend.model, run.backend.data
        can = run.position(run.current_object()[0])
        for eye in ("left", "right"):
            cam = m.camera(eye_camera_name(eye)).id
            axis = -d.cam_xmat[cam].reshape(3, 3)[:, 2]
            to_can = can - d.cam_xpos[cam]
            seen.append(float(np.degrees(np.arccos(axis @ to_can / np.linalg.norm(to_can)))))

    run_episode("can_sorting", robot, 1000, max_seconds=3.0, layout=[("red", 0.44, 0.03)], watch=watch)
    assert seen and max(seen) < 6.0, seen  # the eye's half field of view is about 20 degrees


def test_a_lagging_look_shows_the_can_off_centre_while_the_hand_sets_out():
    """With ``look_lag`` 1 s the gaze trails the can: half a second after it appears the can is
    further from the middle of the left eye than with the look at once (which has it within
    6 degrees by then), and by the time the hand closes on it the lagging look has caught up."""
    from studio.evaluate import run_episode
    from studio.sim import eye_camera_name

    def angles(lag: float) -> dict[float, float]:
        seen: dict[float, float] = {}

        def watch(run: TaskRun, t: float) -> None:
            m, d = run.backend.model, run.backend.data
            cam = m.camera(eye_camera_name("left")).id
            axis = -d.cam_xmat[cam].reshape(3, 3)[:, 2]
            to_can = run.position(run.current_object()[0]) - d.cam_xpos[cam]
            seen[round(t, 2)] = float(np.degrees(np.arccos(axis @ to_can / np.linalg.norm(to_can))))

        layout = [("red", 0.30, 0.15)]  # near the robot, to its left: 21 degrees off the rest look
        run_episode(
            "can_sorting", "h1_inspire", 1000, max_seconds=3.0, layout=layout, watch=watch, look_lag=lag
        )
        return seen

    now, lagged = angles(0.0), angles(1.0)
    early = min(now, key=lambda t: abs(t - 0.5))
    assert now[early] < 6.0 and lagged[early] > now[early] + 4.0, (now[early], lagged[early])
    late = max(lagged)
    assert lagged[late] < 6.0, lagged[late]


def test_a_held_look_keeps_the_neck_still_and_the_operator_still_picks():
    """With ``hold_look`` the scripted operator looks over the table's middle all through: once
    the neck has come to that look it holds still while the hand fetches the can (the look at
    the can turns it by a tenth of a radian or more), and the can is picked as before."""
    from studio.evaluate import run_episode

    def neck_range(hold: bool) -> tuple[float, bool]:
        qs: list[list[float]] = []

        def watch(run: TaskRun, t: float) -> None:
            if t >= 1.0:
                d = run.backend.data
                qs.append([float(d.joint(j).qpos[0]) for j in run.backend.spec.groups["neck"]])

        out = run_episode(
            "can_sorting",
            "h1_inspire",
            1000,
            max_seconds=8.0,
            layout=[("red", 0.44, 0.03)],
            watch=watch,
            hold_look=hold,
        )
        q = np.array(qs)
        return float(np.max(q.max(0) - q.min(0))), bool(out.objects[0].stages["pick"])

    held, picked = neck_range(True)
    assert held < 0.01 and picked, (held, picked)
    moved, _ = neck_range(False)
    assert moved > 0.1, moved
