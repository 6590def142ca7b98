"""Collecting scripted demonstrations: through the whole stack into a dataset, resumable without
duplicates, each episode replaying to the outcome it recorded; the pick heatmap's trials."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from studio.cli import main
from studio.collect import CollectConfig, CollectError, ReplayCheck, collect, outcome_of, verify
from studio.dataset import DATA_PATH, LeRobotDataset
from studio.errors import RobotSpecError, StudioError
from studio.evaluate import evaluate, pooled, run_episode
from studio.heatmap import cell_edges, heatmap, trials
from studio.plots import heatmap_grid, save_heatmap
from studio.recorder import Recorder
from studio.tasks import ObjectResult, TaskError, load_task

H1 = "h1_standin"
SMALL = {"width": 64, "height": 48}


def _config(root: Path, **kw) -> CollectConfig:
    return CollectConfig(**{"robot": H1, "episodes": 1, "objects": 1, "dataset": root, **SMALL, **kw})


@pytest.fixture(scope="module")
def one_can(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A collected dataset: one H1 episode of one can."""
    root = tmp_path_factory.mktemp("collect") / "ds"
    collect(_config(root), progress=None)
    return root


def test_a_collected_episode_replays_to_the_same_outcome(tmp_path: Path):
    """Two cans on H1: the episode stores its seed and per-can outcome, and its replay from the
    recorded initial state, judged again by the task, ends the same."""
    root = tmp_path / "ds"
    (ep,) = collect(_config(root, objects=2, seed=3), progress=None)
    assert ep.ended_by_gesture and len(ep.objects) == 2
    ds = LeRobotDataset(root)
    meta = ds.episode_meta(0)
    assert meta["seed"] == 3
    stored = outcome_of(meta)
    assert [(r.object, r.stages) for r in stored] == [(r.object, r.stages) for r in ep.objects]
    assert len(json.loads(meta["advanced_at"])) == 2
    (check,) = verify(root)
    assert check.same, (check.recorded, check.replayed)
    assert check.state_error < 1e-5, "the replay is the demonstration, to the dataset's float32"
    assert all(r.stages["pick"] for r in check.replayed), "the scripted operator picks both cans"
    # the comparison does tell outcomes apart
    other = [
        ObjectResult(r.object, r.kind, r.spawned_at, {**r.stages, "pick": not r.stages["pick"]})
        for r in stored
    ]
    assert not ReplayCheck(0, 3, stored, other, 0.0).same


def test_collect_resumes_after_an_interruption_without_duplicates(one_can: Path, tmp_path: Path):
    root = tmp_path / "ds"
    shutil.copytree(one_can, root)
    first = LeRobotDataset(root).frames(0)
    # what a save killed half-way leaves: the next episode's data file and a partial video
    (root / DATA_PATH.format(chunk_index=0, file_index=1)).write_bytes(b"half a parquet file")
    part = root / "videos/observation.images.left/chunk-000/file-001.mp4.partial"
    part.write_bytes(b"half a video")
    (done,) = collect(_config(root, episodes=2), progress=None)
    assert done.index == 1 and done.seed == 1
    ds = LeRobotDataset(root)
    assert ds.num_episodes == 2 and [ds.episode_meta(i)["seed"] for i in range(2)] == [0, 1]
    for k, v in first.items():
        np.testing.assert_array_equal(ds.frames(0)[k], v, err_msg=k)
    assert not part.exists()
    assert collect(_config(root, episodes=2), progress=None) == [], "a complete dataset is left as it is"
    # resumed or not, an episode depends on its seed alone
    straight = tmp_path / "straight"
    collect(_config(straight, seed=1), progress=None)
    a, b = LeRobotDataset(straight).frames(0), ds.frames(1)
    for k in ("action", "observation.state", "sim.state"):
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_collect_counts_the_episodes_a_killed_collection_had_not_saved(
    one_can: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    """A collection killed after an episode finished but before its save began leaves it in the
    spool; the next run saves it and goes on after it, not recording its seed a second time."""
    root = tmp_path / "ds"
    shutil.copytree(one_can, root)
    with monkeypatch.context() as m:  # what a kill at that moment leaves: the save never starts
        m.setattr(Recorder, "_submit", lambda self, spooled, task, meta: None)
        collect(_config(root, episodes=2), progress=None)
    assert LeRobotDataset(root).num_episodes == 1
    assert len(list((root / ".spool").glob("episode-*.json"))) == 1, "episode 1 finished, not saved"
    done = collect(_config(root, episodes=3), progress=None)
    ds = LeRobotDataset(root)
    assert [ds.episode_meta(i)["seed"] for i in range(ds.num_episodes)] == [0, 1, 2]
    assert [e.seed for e in done] == [2]
    assert not list((root / ".spool").glob("episode-*"))


def test_collect_refuses_what_is_not_the_same_collection(one_can: Path, tmp_path: Path):
    with pytest.raises(CollectError, match=r"robot 'h1_standin', not 'gr1_standin'.*--robot h1_standin"):
        collect(_config(one_can, robot="gr1_standin", episodes=2), progress=None)
    with pytest.raises(CollectError, match=r"seed 0 for episode 0, not 5; rerun with --seed 0"):
        collect(_config(one_can, seed=5, episodes=2), progress=None)
    with pytest.raises(CollectError, match=r"objects 1, this collection's is 2"):
        collect(_config(one_can, objects=2, episodes=2), progress=None)
    with pytest.raises(CollectError, match=r"look_lag 0.0, this collection's is 1.0"):
        collect(_config(one_can, episodes=2, look_lag=1.0), progress=None)
    with pytest.raises(CollectError, match=r"look_lag 9.0 s must be within 0..5"):
        _config(one_can, look_lag=9.0)
    with pytest.raises(CollectError, match=r"hold_look False, this collection's is True"):
        collect(_config(one_can, episodes=2, hold_look=True), progress=None)
    with pytest.raises(CollectError, match=r"give hold_look or look_lag, not both"):
        _config(one_can, look_lag=1.0, hold_look=True)
    with pytest.raises(CollectError, match=r"--width 64 --height 48"):
        collect(_config(one_can, episodes=2, width=96), progress=None)
    with pytest.raises(CollectError, match=r"--fps 60"):
        collect(_config(one_can, episodes=2, fps=15), progress=None)
    by_hand = tmp_path / "by_hand"
    shutil.copytree(one_can, by_hand)
    info = json.loads((by_hand / "meta/info.json").read_text())
    del info["studio"]["collect"]
    (by_hand / "meta/info.json").write_text(json.dumps(info))
    with pytest.raises(CollectError, match=r"by hand"):
        collect(_config(by_hand, episodes=2), progress=None)
    with pytest.raises(CollectError, match=r"not collected"):
        verify(by_hand)
    with pytest.raises(TaskError, match=r"tasks: .*can_sorting"):
        collect(_config(tmp_path / "x", task="no_such_task"), progress=None)
    with pytest.raises(RobotSpecError, match=r"robots: .*h1_standin"):
        collect(_config(tmp_path / "x", robot="nao"), progress=None)
    with pytest.raises(CollectError, match=r"does not divide"):
        _config(tmp_path / "x", fps=25)
    assert not (tmp_path / "x").exists()


def test_cli_collect_names_the_error(capsys: pytest.CaptureFixture[str], tmp_path: Path):
    assert main(["collect", "--task", "no_such_task", "--dataset", str(tmp_path / "x")]) == 2
    assert "unknown task 'no_such_task'" in capsys.readouterr().err


def test_cli_eval_runs_episodes_of_fewer_objects(tmp_path: Path):
    """``studio eval --objects 1``: each episode brings on one can, not the task's number."""
    out = tmp_path / "eval"
    assert main(["eval", "--robot", H1, "--episodes", "1", "--objects", "1", "--out", str(out)]) == 0
    result = json.loads((out / "results.json").read_text())
    assert result["objects"] == 1 and len(result["per_episode"][0]["objects"]) == 1
    assert main(["eval", "--robot", H1, "--objects", "0", "--out", str(out)]) == 2
    assert main(["eval", "--robot", H1, "--temporal-m", "0.1", "--out", str(out)]) == 2, "a policy's"
    # a policy's seeds run in parts side by side pool object by object into the one figure
    other = tmp_path / "eval_seed1"
    assert (
        main(["eval", "--robot", H1, "--episodes", "1", "--objects", "1", "--seed", "1", "--out", str(other)])
        == 0
    )
    both = pooled([out, other])
    assert both["seeds"] == [0, 1] and both["objects"] == 2
    two = [json.loads((d / "results.json").read_text())["per_episode"][0]["objects"][0] for d in (out, other)]
    assert both["rates"] == {s: sum(o["stages"][s] for o in two) / 2 for s in result["rates"]}
    with pytest.raises(StudioError, match="seed 0 is in two"):
        pooled([out, out])
    with pytest.raises(StudioError, match="no evaluation at"):
        pooled([out, tmp_path / "none"])


def test_heatmap_trials_fall_inside_their_cells_and_repeat_for_a_seed():
    spec = load_task("can_sorting")
    xe, ye = cell_edges(spec, 4)
    np.testing.assert_allclose(np.diff(xe), 0.03)
    np.testing.assert_allclose(np.diff(ye), 0.03)
    ts = trials(spec, 4, 5, seed=0)
    assert len(ts) == 80 and len({(t.row, t.col) for t in ts}) == 16
    for t in ts:
        assert xe[t.row] <= t.x <= xe[t.row + 1] and ye[t.col] <= t.y <= ye[t.col + 1], t
    assert [t.kind for t in ts].count("red") == 40, "both hands get as many trials"
    assert ts == trials(spec, 4, 5, seed=0)
    other = trials(spec, 4, 5, seed=1)
    assert all((a.x, a.y) != (b.x, b.y) for a, b in zip(ts, other, strict=True))
    # a cell's trials stay where they are with more trials a cell
    assert [t for t in trials(spec, 4, 6, seed=0) if t.k < 5] == ts
    spread = np.array([(t.x - xe[t.row], t.y - ye[t.col]) for t in ts])
    assert spread.min() >= 0 and spread.max() <= 0.03 and spread.std() > 0.005, "spread over the cells"


def test_heatmap_runs_a_trial_through_the_stack_and_draws_it(tmp_path: Path):
    hm = heatmap("can_sorting", H1, cells=1, per_cell=1, seed=0, out=tmp_path, progress=None)
    assert hm["rates"] == [[1.0]] and hm["trials"][0]["pick"], "a can in the spawn square is picked"
    saved = json.loads((tmp_path / "heatmap.json").read_text())
    assert saved["rates"] == hm["rates"] and saved["x_edges_m"] == [0.38, 0.5]
    import cv2

    img = cv2.imread(str(tmp_path / "heatmap.png"))
    assert img is not None and img.shape[0] > 300 and img.shape[1] > 300
    # drawn as the robot sees the table: far (large x) at the top, its left (large y) on the left
    two = {**hm, "cells": 2, "rates": [[0.0, 1.0], [1.0, 0.0]], "x_edges_m": [0.38, 0.44, 0.5]}
    two["y_edges_m"] = [-0.06, 0.0, 0.06]
    grid = heatmap_grid(two)
    # the cell of row 0 (near), col 1 (left) is drawn bottom-left, row 0 col 0 bottom-right
    assert grid[1, 0] == 1.0 and grid[1, 1] == 0.0 and grid[0, 0] == 0.0
    save_heatmap(two, tmp_path / "two.png")
    im = cv2.imread(str(tmp_path / "two.png"))
    reddish = (im[..., 2].astype(int) - im[..., 1] > 80).mean()
    greenish = (im[..., 1].astype(int) - im[..., 2] > 80).mean()
    assert reddish > 0.05 and greenish > 0.05, "failed cells red, good ones green"


def test_eval_and_collect_take_a_robot_folder_as_its_name(one_can: Path, tmp_path: Path):
    """--robot tests/fixtures/robots/h1_standin is the robot named h1_standin: the task's per-robot data (objects,
    grasp) and a dataset's recorded robot are matched by the loaded robot's name."""
    folder = str(Path(__file__).parent / "fixtures" / "robots" / H1)
    o = run_episode("can_sorting", folder, seed=0, max_seconds=0.0)
    assert o.seconds == 0.0
    assert collect(_config(one_can, robot=folder), progress=None) == [], "the same collection, complete"
    result = evaluate("can_sorting", folder, episodes=0, seed=0)
    assert result["robot"] == H1


def test_a_collections_save_process_is_not_idle_class_as_the_live_studios_is(tmp_path: Path):
    """The live studio saves on CPU time nothing else wants (SCHED_IDLE); a collection waits on
    its saves, so its save process runs at the normal priority: an idle-class one stalled a
    collection beside two evaluations for 13 minutes on its second episode."""
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor

    from studio.recorder import _worker_init

    def policy_in_save_process(idle: bool) -> int:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(1, mp_context=ctx, initializer=_worker_init, initargs=(idle,)) as pool:
            return pool.submit(os.sched_getscheduler, 0).result(timeout=120)

    assert policy_in_save_process(True) == os.SCHED_IDLE
    assert policy_in_save_process(False) == os.sched_getscheduler(0) != os.SCHED_IDLE
    assert _collection_recorder(tmp_path).save_idle is False


def _collection_recorder(root: Path):
    """The recorder ``studio collect`` makes (closed again: only its settings are read)."""
    from studio.collect import task_recorder
    from studio.robot import load_robot
    from studio.sim import backends_in_scene

    task = load_task("can_sorting")
    (backend,) = backends_in_scene(task.scene, [load_robot("h1_standin")])
    rec = task_recorder(root / "ds", backend, task, CollectConfig(robot="h1_standin"), {})
    rec.close()
    return rec
