"""Corrections: a policy stalls, the scripted operator takes over from where the arms are (no
jump), finishes the object, hands back, and the takeover is recorded as a correction episode
that trains beside the demonstrations; a rerun skips the seeds it ran."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from studio.corrections import Corrector, Stall, correct, summarise
from studio.dataset import LeRobotDataset
from studio.errors import StudioError
from studio.policy.config import PolicyConfig
from studio.policy.data import ChunkDataset
from studio.policy.train import TrainConfig, train
from tests.test_policy import episode_dataset  # noqa: F401 (the fixture)

pytest.importorskip("torch")


def test_a_stall_is_an_object_not_lifted_or_not_placed_in_time():
    stall = Stall(pick_s=5.0, place_s=10.0)
    assert not stall({"pick": False, "place": False}, 4.9)
    assert stall({"pick": False, "place": False}, 5.1)
    assert not stall({"pick": True, "place": False}, 9.9)
    assert stall({"pick": True, "place": False}, 10.1)
    assert not stall({"pick": True, "place": True}, 30.0)
    with pytest.raises(StudioError, match="stall times"):
        Stall(pick_s=10.0, place_s=5.0)


def test_a_stalled_policy_is_corrected_from_where_the_arms_are_and_recorded(
    episode_dataset: Path,  # noqa: F811
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
):
    run_dir = tmp_path / "run"
    train(
        PolicyConfig.tiny(chunk=5, batch=4), TrainConfig(episode_dataset, run_dir, steps=1), on_progress=None
    )
    jumps: list[float] = []
    begin, on_sample = Corrector._begin, Corrector.on_sample

    def watched_begin(self: Corrector, t: float) -> None:
        self._ee0 = self.loop.ik.forward()[:, :3, 3].copy()  # type: ignore[attr-defined]
        begin(self, t)

    def watched_sample(self: Corrector, sample) -> None:
        if getattr(self, "_ee0", None) is not None:
            jumps.append(float(np.abs(self.loop.ik.forward()[:, :3, 3] - self._ee0).max()))  # type: ignore[attr-defined]
            self._ee0 = None  # type: ignore[attr-defined]
        on_sample(self, sample)

    monkeypatch.setattr(Corrector, "_begin", watched_begin)
    monkeypatch.setattr(Corrector, "on_sample", watched_sample)
    out = tmp_path / "corrections"
    s = correct(
        "can_sorting", "h1_standin", run_dir, 1, 2000, out, Stall(1.0, 12.0), objects=1, progress=None
    )
    assert s["episodes"] == 1 and s["corrections"] == 1 and s["objects"] == 1
    assert jumps and max(jumps) < 0.01, "the takeover starts from the arms, not from the operator's home"
    # the untrained policy picks nothing on its own; with the scripted operator's help the can is sorted
    assert s["rates_alone"] == {"pick": 0.0, "place": 0.0}
    assert s["rates_with_help"]["pick"] == 1.0
    ds = LeRobotDataset(out)
    assert (
        ds.num_episodes == 1 and ds.fps == 30
    )  # the policy's rate and size, to train beside its demonstrations
    meta = ds.episode_meta(0)
    assert meta["correction"] is True and meta["seed"] == 2000 and meta["policy"] == "run"
    assert (
        ChunkDataset([episode_dataset, out], PolicyConfig.tiny(chunk=5)).n_joints
        == ds.features["action"]["shape"][0]
    )
    log = [json.loads(x) for x in (out / "meta" / "studio_corrections.jsonl").read_text().splitlines()]
    assert [e["seed"] for e in log] == [2000] and log[0]["corrections"][0]["stages_before"] == {
        "pick": False,
        "place": False,
    }
    # a rerun goes on after the seeds already run
    s = correct(
        "can_sorting", "h1_standin", run_dir, 1, 2000, out, Stall(1.0, 12.0), objects=1, progress=None
    )
    assert s == summarise(out, ("pick", "place")) and LeRobotDataset(out).num_episodes == 1
    # killed after the seed's correction was saved, before its log line: the rerun runs the seed
    # again and corrects it the same way, but does not record the takeover a second time
    logfile = out / "meta" / "studio_corrections.jsonl"
    logfile.write_text("")
    s = correct(
        "can_sorting", "h1_standin", run_dir, 1, 2000, out, Stall(1.0, 12.0), objects=1, progress=None
    )
    assert LeRobotDataset(out).num_episodes == 1 and s["episodes"] == 1 and s["corrections"] == 1
    (again,) = [json.loads(x) for x in logfile.read_text().splitlines()]
    assert again["seed"] == 2000 and again["corrections"][0].get("recorded_before") is True


def test_a_correction_that_does_not_finish_its_object_is_logged_but_not_kept(
    episode_dataset: Path,  # noqa: F811
    tmp_path: Path,
):
    """The episode ends 1.5 s into a takeover, the can not yet placed: the correction is in the
    corrector's log (kept False) and the dataset holds no episode of it."""
    from studio.collect import CollectConfig, task_recorder
    from studio.corrections import _Making
    from studio.evaluate import run_policy_episode
    from studio.policy.runner import PolicyRunner
    from studio.robot import load_robot
    from studio.sim import MujocoBackend
    from studio.tasks import load_task

    run_dir = tmp_path / "run"
    train(
        PolicyConfig.tiny(chunk=5, batch=4), TrainConfig(episode_dataset, run_dir, steps=1), on_progress=None
    )
    spec, task = load_robot("h1_standin"), load_task("can_sorting")
    out = tmp_path / "corrections"
    config = CollectConfig("can_sorting", spec.name, 1, 0, out, width=64, height=48, fps=30)
    recorder = task_recorder(out, MujocoBackend(spec, task.scene), task, config, {}, end_gesture=False)
    make = _Making(recorder, Stall(1.0, 12.0), {"seed": 0})
    try:
        run_policy_episode(
            "can_sorting", spec.name, 0, PolicyRunner(run_dir), max_seconds=2.5, objects=1, corrector=make
        )
        recorder.wait_saved(timeout=120)
    finally:
        recorder.close()
    assert make.made is not None
    (fix,) = make.made.corrections
    assert fix["kept"] is False and fix["stages_after"] == {"pick": False, "place": False}
    assert recorder.status.state != "recording"
    info = out / "meta" / "info.json"
    assert not info.exists() or LeRobotDataset(out).num_episodes == 0
