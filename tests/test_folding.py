"""Towel folding: a 2-D flex towel, seeded placement, and the four cloth judges (lift, fold,
move, fold_again), each saying yes for a layout set by hand and no for a near miss."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from studio.cloth import hull_area
from studio.robot import load_robot
from studio.sim import MujocoBackend
from studio.tasks import TaskError, TaskRun, load_task
from tests.conftest import edited_task


@pytest.fixture(scope="module")
def backend() -> MujocoBackend:
    return MujocoBackend(load_robot("h1_standin"), load_task("folding").scene)


@pytest.fixture
def run(backend: MujocoBackend) -> TaskRun:
    backend.reset()
    r = TaskRun(load_task("folding"), backend)
    r.reset(0)
    return r


def _fold(run: TaskRun, p: np.ndarray, row: int, lift: float) -> np.ndarray:
    """Fold a layout (n, 3) of the towel toward the robot along the line through vertex row
    ``row`` (of i, as the towel lay), across the towel: what lies beyond the line is mirrored
    onto the near side and raised by ``lift`` (m)."""
    assert run.cloth is not None
    count = run.cloth.spec.count
    u = np.array([np.cos(np.radians(run.yaw)), np.sin(np.radians(run.yaw)), 0.0])  # the towel's x
    line = p.reshape(count[0], count[1], 3)[row].mean(axis=0)
    out = p.copy()
    s = (p - line) @ u
    beyond = s > 1e-9
    out[beyond] -= 2 * s[beyond, None] * u
    out[beyond, 2] += lift
    return out


def _set(run: TaskRun, p: np.ndarray) -> None:
    assert run.cloth is not None
    run.cloth.place(run.backend.data, p)
    mujoco.mj_forward(run.backend.model, run.backend.data)


def _folded(run: TaskRun) -> np.ndarray:
    assert run.cloth is not None
    return _fold(run, run._laid, 4, 2 * run.cloth.radius)


def _moved(run: TaskRun, p: np.ndarray, dx: float) -> np.ndarray:
    q = p.copy()
    q[:, 0] += dx
    return q


def test_the_task_loads_with_four_cloth_stages():
    t = load_task("folding")
    assert t.stages == ("lift", "fold", "move", "fold_again") and t.sequential
    assert t.judges == {"lift": "raised", "fold": "folded", "move": "at_edge", "fold_again": "folded"}
    assert t.cloth is not None and t.cloth.count == (9, 12) and t.operator == "folding"
    assert t.checks["fold_again"].footprint[1] < t.checks["fold"].footprint[0]


def test_a_cloth_task_names_its_points(tmp_path: Path):
    edited_task(tmp_path, "folding", '"far_left", "near_left"]', '"far_left", "nowhere"]')
    with pytest.raises(TaskError, match=r"unknown cloth point 'nowhere'; cloth points: far_left"):
        load_task("t", tmp_path)
    edited_task(tmp_path, "folding", "far_left = [8, 11]", "far_left = [9, 11]")
    with pytest.raises(TaskError, match=r"outside the \(9, 12\) grid"):
        load_task("t", tmp_path)
    edited_task(tmp_path, "folding", "edge = [0.30, 0.0]\n", "")
    with pytest.raises(TaskError, match=r"stage 'move' \(at_edge\) needs an edge"):
        load_task("t", tmp_path)


def test_reset_is_deterministic_for_a_seed(run: TaskRun):
    other = TaskRun(run.spec, MujocoBackend(load_robot("h1_standin"), run.spec.scene))
    run.reset(7)
    other.reset(7)
    np.testing.assert_array_equal(run.backend.data.qpos, other.backend.data.qpos)
    np.testing.assert_array_equal(
        run.cloth.vertices(run.backend.data), other.cloth.vertices(other.backend.data)
    )  # type: ignore[union-attr]
    assert run.results[0].spawned_at == other.results[0].spawned_at and run.current_object() == (
        "towel",
        "cloth",
    )
    other.reset(8)
    assert run.results[0].spawned_at != other.results[0].spawned_at
    c = run.spec.cloth
    assert c is not None
    for seed in range(10):  # laid flat, within the draw, its shape kept
        run.reset(seed)
        v = run.cloth.vertices(run.backend.data)  # type: ignore[union-attr]
        shift = v.mean(axis=0) - run.cloth.centre  # type: ignore[union-attr]
        assert c.x[0] - 1e-9 <= shift[0] <= c.x[1] + 1e-9 and c.y[0] - 1e-9 <= shift[1] <= c.y[1] + 1e-9
        assert c.yaw[0] <= run.yaw <= c.yaw[1]
        assert np.ptp(v[:, 2]) < 1e-9 and abs(run.cloth.footprint(run.backend.data) - 1.0) < 1e-6  # type: ignore[union-attr]


def test_the_towel_lies_still_on_the_table(run: TaskRun):
    before = run.cloth.vertices(run.backend.data)  # type: ignore[union-attr]
    for _ in range(250):
        mujoco.mj_step(run.backend.model, run.backend.data)
    after = run.cloth.vertices(run.backend.data)  # type: ignore[union-attr]
    assert np.max(np.abs(after - before)) < 0.004
    run.step()
    assert run.results[0].stages == dict.fromkeys(run.spec.stages, False)


def test_hull_area_of_a_square():
    xy = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [0.2, 0.9]])
    assert hull_area(xy) == pytest.approx(1.0)


@pytest.mark.parametrize("rise, lifted", [(0.08, True), (0.03, False)])
def test_lift_needs_both_far_corners_up(run: TaskRun, rise: float, lifted: bool):
    p = run._laid.copy()
    c = run.spec.cloth
    assert c is not None
    p[c.index("far_left"), 2] += rise
    _set(run, p)
    run.step(advance=False)
    assert not run.results[0].stages["lift"], "one corner is not enough"
    p[c.index("far_right"), 2] += rise
    _set(run, p)
    run.step(advance=False)
    assert run.results[0].stages["lift"] is lifted


def test_each_stage_says_yes_for_its_layout_in_turn(run: TaskRun):
    """Lifted, folded in half, moved to the edge, folded again: each judged through in order."""
    assert run.cloth is not None
    c, edge = run.cloth.spec, run.spec.checks["move"].edge
    assert edge is not None
    p = run._laid.copy()
    p[[c.index("far_left"), c.index("far_right")], 2] += 0.1
    _set(run, p)
    run.step(advance=False)
    folded = _folded(run)
    _set(run, folded)
    run.step(advance=False)
    assert run.results[0].stages == {"lift": True, "fold": True, "move": False, "fold_again": False}
    assert 0.45 < run.cloth.footprint(run.backend.data) < 0.55
    near = float(folded[:, 0].min())
    moved = _moved(run, folded, edge[0] + 0.005 - near)  # its near edge 5 mm inside the table's
    _set(run, moved)
    run.step(advance=False)
    assert run.results[0].stages["move"] and not run.results[0].stages["fold_again"]
    again = _fold(run, moved, 2, 2 * run.cloth.radius)
    _set(run, again)
    run.step(advance=False)
    assert run.results[0].stages == dict.fromkeys(run.spec.stages, True)
    assert 0.2 < run.cloth.footprint(run.backend.data) < 0.3
    run.step()
    assert run.done, "the final stage ends the episode"


def test_the_towel_mesh_is_mirror_symmetric_with_every_corner_on_a_diagonal(backend: MujocoBackend):
    """A grid whose diagonals all run one way leaves two corners as the tips of lone triangles
    (dog-ears that fold over on their own) and two on diagonals: the scene's mesh mirrors left to
    right (but for its middle column of quads, with 12 vertices across), and each corner is in two
    triangles."""
    m, c = backend.model, load_task("folding").cloth
    assert c is not None
    fid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_FLEX, c.flex)
    adr, n = int(m.flex_elemdataadr[fid]), int(m.flex_elemnum[fid])
    elems = m.flex_elem[adr : adr + 3 * n].reshape(n, 3)
    ny = c.count[1]
    middle = {ny // 2 - 1, ny // 2}
    sides = [e for e in elems if not middle <= {int(v) % ny for v in e}]
    mirror = {frozenset((v // ny) * ny + (ny - 1 - v % ny) for v in e) for e in sides}
    assert mirror == {frozenset(int(v) for v in e) for e in sides} and len(sides) == n - 2 * (c.count[0] - 1)
    for name in ("near_left", "near_right", "far_left", "far_right"):
        assert int(np.sum(elems == c.index(name))) == 2, name


@pytest.mark.parametrize("miss", ["one_corner_short", "still_held", "crumpled", "in_hand", "off_the_edge"])
def test_fold_says_no_for_a_near_miss(run: TaskRun, miss: str, monkeypatch: pytest.MonkeyPatch):
    assert run.cloth is not None
    c = run.cloth.spec
    run.results[0].stages["lift"] = True
    p = _folded(run)
    if miss == "one_corner_short":  # the left corner dropped 6 cm short of its near corner
        p[c.index("far_left"), 0] += 0.06
    elif miss == "in_hand":  # folded, but a hand still touches it
        monkeypatch.setattr(run, "_cloth_in_hand", lambda: True)
    elif miss == "off_the_edge":  # folded, but its near edge (both layers) hangs 6 cm down
        edge = [c.index(name) - k for name in ("near_left", "far_left") for k in range(c.count[1])]
        p[edge, 2] -= 0.06
    elif miss == "still_held":  # folded over, but the corners still up in the hands
        p[[c.index("far_left"), c.index("far_right")], 2] += 0.08
    else:  # corners on corners, but the towel bunched up to a fifth of its area
        centre = p.mean(axis=0)
        p[:, :2] = centre[:2] + 0.35 * (p[:, :2] - centre[:2])
        p[c.index("far_left")] = p[c.index("near_left")]
        p[c.index("far_right")] = p[c.index("near_right")]
    _set(run, p)
    run.step(advance=False)
    assert not run.results[0].stages["fold"]


def test_move_says_no_away_from_the_edge_or_unfolded(run: TaskRun):
    assert run.cloth is not None
    run.results[0].stages.update(lift=True, fold=True)
    _set(run, _folded(run))  # folded where it lay: 6 cm or more from the edge band
    run.step(advance=False)
    assert not run.results[0].stages["move"]
    edge = run.spec.checks["move"].edge
    assert edge is not None
    flat = _moved(run, run._laid, edge[0] + 0.01 - float(run._laid[:, 0].min()))
    _set(run, flat)  # at the edge, but unfolded
    run.step(advance=False)
    assert not run.results[0].stages["move"]


def test_stages_count_only_in_order(run: TaskRun):
    _set(run, _folded(run))  # folded, but never seen lifted: the judge waits for lift
    run.step(advance=False)
    assert run.results[0].stages["fold"] is False


def test_fold_again_says_no_for_a_single_fold(run: TaskRun):
    assert run.cloth is not None
    run.results[0].stages.update(lift=True, fold=True, move=True)
    _set(run, _folded(run))
    run.step(advance=False)
    assert not run.results[0].stages["fold_again"]


def test_the_scripted_operator_pinches_and_lifts_the_towel_through_the_whole_stack():
    """Operator poses (WebXR frames) -> retarget -> IK -> safety -> sim: both hands press thumb
    and index into the towel by its far corners, close and lift them (the first part of the plan;
    a short episode keeps the test quick). Nothing holds the cloth but the fingers' contacts."""
    from studio.evaluate import run_episode, scripted_operator
    from studio.scripted import ClothGrasp, FoldingOperator
    from studio.teleop import TeleopLoop

    t = load_task("folding")
    b = MujocoBackend(load_robot("h1_standin"), t.scene)
    r = TaskRun(t, b)
    op = scripted_operator(r, TeleopLoop(b.spec, b))
    assert type(op) is FoldingOperator and type(op.grasp) is ClothGrasp
    kinds = {int(k) for k in b.model.eq_type}  # the hand couplings and the towel's own edges only
    assert kinds == {int(mujoco.mjtEq.mjEQ_JOINT), int(mujoco.mjtEq.mjEQ_FLEX)}, "nothing welds the cloth"
    o = run_episode("folding", "h1_standin", seed=0, max_seconds=4.8)
    assert o.objects[0].stages["lift"], o.objects[0].stages


def test_the_towel_is_seen_by_the_head_camera_and_meshed_for_the_ui(run: TaskRun) -> None:
    """The head camera draws the towel (its vertices are computed for the render, not left at
    the origin), and the UI gets its triangles and live vertex positions."""
    from studio.camera import StereoRenderer
    from studio.geometry import flex_meshes

    run.reset(0)
    model, data = run.backend.model, run.backend.data
    (towel,) = flex_meshes(model)
    assert towel.faces.shape == (176, 3) and towel.n_vertices == 108 and towel.faces.min() == 0
    v = data.flexvert_xpos[towel.vert_adr : towel.vert_adr + towel.n_vertices]
    assert np.allclose(v[:, 2], v[0, 2]) and 0.27 < np.ptp(v[:, 0]) < 0.31  # flat, 28 cm deep, turned
    r = StereoRenderer(model, 160, 120)
    try:
        images = r.render(data.qpos).astype(int)
    finally:
        r.close()
    red, green, blue = images[..., 0], images[..., 1], images[..., 2]
    towel_blue = (blue > 150) & (red < 110) & (blue > green + 20)
    for k in range(2):  # both eyes
        assert towel_blue[k].mean() > 0.03, f"eye {k}: {towel_blue[k].mean():.3f} of the image is towel"


def test_the_folding_plan_can_slide_twice_and_fold_again_one_corner_at_a_time(run: TaskRun):
    """``slides`` repeats the move (a second look and slide), ``hold`` turns the second fold
    into one corner at a time; the default plan is the class's own, and a move is never left out."""
    import dataclasses

    from studio.evaluate import scripted_operator
    from studio.scripted import ClothGrasp, FoldingOperator
    from studio.teleop import TeleopLoop

    op = scripted_operator(run, TeleopLoop(run.backend.spec, run.backend))
    assert isinstance(op, FoldingOperator)
    op.grasp = dataclasses.replace(op.grasp, aims_again=0)
    assert op.part_names == FoldingOperator.steps and op.n_parts == len(FoldingOperator.steps)
    op.grasp = dataclasses.replace(op.grasp, slides=2)
    assert op.part_names.count("move") == 2 and op.n_parts == len(FoldingOperator.steps) + 1
    assert [op._second(k) for k in range(op.n_parts)] == [False] * 7 + [True] * 3
    op.grasp = dataclasses.replace(op.grasp, hold=True)
    assert op.part_names[-4:] == ("move", "move", "corner", "corner")
    with pytest.raises(ValueError, match="slides"):
        ClothGrasp(offset=(0.1, 0.0, 0.0), slides=0)


def test_the_second_fold_can_aim_and_turn_its_fingers_inward(run: TaskRun):
    """``aims_again`` adds aim parts after the second fold's carry; ``yaw`` turns each hand's
    fingers inward about the vertical, fold by fold (the left hand's toward the robot's right,
    the right's mirrored), the pinch point staying where it was."""
    import dataclasses
    import math

    from studio.evaluate import scripted_operator
    from studio.scripted import FoldingOperator
    from studio.teleop import TeleopLoop

    op = scripted_operator(run, TeleopLoop(run.backend.spec, run.backend))
    assert isinstance(op, FoldingOperator)
    op.grasp = dataclasses.replace(op.grasp, aims_again=2, yaw=(0.0, 45.0), slides=1, hold=False)
    names = op.part_names
    second = names.index("lift", names.index("move"))
    assert names[second - 1 :] == ("move", "lift", "carry", "aim", "aim", "release")
    u, v = np.eye(3)[0], np.eye(3)[1]
    c, s = math.cos(math.radians(op.grasp.pitch)), math.sin(math.radians(op.grasp.pitch))
    corner = np.array([0.4, 0.1, 0.8])
    turned, straight = op.grasp, dataclasses.replace(op.grasp, yaw=(0.0, 0.0))
    for part, turn in ((0, 0.0), (second, math.radians(45.0))):
        op._part = part  # the fold whose pose is asked
        for k, side in enumerate((1.0, -1.0)):  # left, right
            off = np.array([turned.offset[0], side * turned.offset[1], turned.offset[2]])
            op.grasp = straight
            pos0, R0 = op._pose(k, corner, 1.0, u, v)
            op.grasp = turned
            pos, R = op._pose(k, corner, 1.0, u, v)
            fingers = R[:, 0]
            np.testing.assert_allclose(
                fingers, [c * math.cos(turn), -side * c * math.sin(turn), -s], atol=1e-12
            )
            np.testing.assert_allclose(pos + R @ off, pos0 + R0 @ off, atol=1e-12)  # the same pinch point


def test_the_operator_says_when_it_plans_its_next_part(run: TaskRun):
    """``plans_next(t)`` holds on exactly the ticks whose call plans the next part of the plan
    (``planned`` goes up by one), the moment a probe forks the episode (benchmarks/fold_fork.py)."""
    from studio.evaluate import scripted_operator
    from studio.scripted import FoldingOperator
    from studio.teleop import TeleopLoop

    loop = TeleopLoop(run.backend.spec, run.backend)
    run.reset(0)
    loop.reset()
    op = scripted_operator(run, loop)
    assert isinstance(op, FoldingOperator)
    t, seen = 0.0, []
    while t < 8.0:
        due, before = op.plans_next(t), op.planned
        loop.tick(op(t), now=t)
        run.step(advance=False)
        seen.append((due, op.planned - before))
        t += loop.dt
    assert seen[0] == (False, 1)  # the first call plans the first part
    assert sum(due for due, _ in seen) >= 3, "the carry and both aims are planned in 8 s"
    assert all(n == (1 if due else 0) for due, n in seen[1:])
