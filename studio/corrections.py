"""Corrections (beyond the paper): a policy runs a task and, where it stalls, the task's scripted
operator takes over, finishes the object and hands the robot back; each takeover is recorded as
an episode marked ``correction``.

The takeover goes the way a headset's does in the live studio (:mod:`studio.rollout`): operator
input reaches the loop, which lets go of the policy's action and re-anchors on the arms where
the policy left them, so the operator starts from the robot's own pose (the scripted operator
is told that pose, as a person sees it). The correction ends when the task brings on the next
object (or the episode ends); the policy then drives again with a fresh aggregation. A
correction that did not get its object through the task's last stage (the scripted operator,
starting from wherever the policy left the arms, can fail too) is logged but not kept: it
would teach a failure. Training
on the demonstrations plus the corrections (``studio train --dataset DEMOS CORRECTIONS``) teaches
the policy what to do from the states its own mistakes lead to, what demonstrations alone never
show (HG-DAgger's idea, with the scripted operator as the expert).

A policy stalls on an object that is not lifted ``pick_s`` after it appeared, or not placed
``place_s`` after (both well past the scripted operator's own times: it lifts a can 4.7 s after
it appears and places it at 6.3 s).
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

import numpy as np

from studio.errors import StudioError

if TYPE_CHECKING:
    from studio.operator import OperatorInput
    from studio.recorder import Recorder
    from studio.scripted import PlannedOperator
    from studio.tasks import TaskRun
    from studio.teleop import TeleopLoop


@dataclass(frozen=True)
class Stall:
    """When a policy is stuck on the object in play: not lifted (the task's first stage)
    ``pick_s`` seconds after it appeared, or not through the last stage ``place_s`` after."""

    pick_s: float = 9.0
    place_s: float = 15.0

    def __post_init__(self) -> None:
        if not 0 < self.pick_s <= self.place_s:
            raise StudioError(f"stall times: 0 < pick ({self.pick_s}) <= place ({self.place_s}) s")

    def __call__(self, stages: dict[str, bool], age: float) -> bool:
        first, last = next(iter(stages)), list(stages)[-1]
        return (not stages[first] and age > self.pick_s) or (not stages[last] and age > self.place_s)


class Corrector:
    """Watches a policy's episode and takes over where it stalls.

    Call it every control tick with the time; it returns the scripted operator's input while it
    corrects (tick the loop with it and give the tick's sample to :meth:`on_sample`), None while
    the policy drives. ``handed_back`` is True on the first tick after a correction (reset the
    policy's aggregation).

    Args:
        run, loop: the episode's task and the robot's loop. recorder: where corrections go (None:
            correct without recording, to score the policy with help). stall: when to take over.
        meta: stored with each correction episode (the policy, the seed). recorded: objects
            whose takeover the dataset already holds: corrected, not recorded again.
    """

    def __init__(
        self,
        run: TaskRun,
        loop: TeleopLoop,
        recorder: Recorder | None,
        stall: Stall | None = None,
        meta: dict[str, Any] | None = None,
        recorded: frozenset[str] = frozenset(),
    ) -> None:
        self.run, self.loop, self.recorder = run, loop, recorder
        self.stall = stall or Stall()
        self.meta = dict(meta or {})
        # objects whose takeover the dataset already holds (a killed run of this seed saved it):
        # corrected again, the same way, but not recorded twice
        self.recorded = recorded
        self._recording = False
        self.corrections: list[dict[str, Any]] = []  # one per takeover: object, when, outcome
        self.handed_back = False
        self._op: PlannedOperator | None = None
        self._object = -1
        self._seq = 0

    def __call__(self, t: float) -> OperatorInput | None:
        run = self.run
        self.handed_back = False
        if self._op is not None and (run.done or run.current != self._object):
            self._end()
        if self._op is None and not run.done and run.results:
            age = float(run.backend.data.time) - run.spawn_time
            if self.stall(run.results[-1].stages, age):
                self._begin(t)
        if self._op is None:
            return None
        return self._op(t)

    def on_sample(self, sample: Any) -> None:
        if self.recorder is not None and self._recording:
            self.recorder.on_sample(sample)

    def close(self) -> None:
        """End a correction still running (the episode ran out of time)."""
        if self._op is not None:
            self._end()

    def _begin(self, t: float) -> None:
        from studio.evaluate import scripted_operator

        run, loop = self.run, self.loop
        op = scripted_operator(run, loop)
        op.take_over(loop.ik.forward())
        op.seq = self._seq  # its samples come after the last correction's
        self._op, self._object = op, run.current
        name = run.results[-1].object
        self.corrections.append(
            {"object": name, "at": round(t, 2), "stages_before": dict(run.results[-1].stages)}
        )
        if self.recorder is not None and name in self.recorded:
            self.corrections[-1]["recorded_before"] = True
        elif self.recorder is not None:
            self.recorder.start({**self.meta, "correction": True, "object": name})
            self._recording = True

    def _end(self) -> None:
        assert self._op is not None
        self._seq = self._op.seq
        res = self.run.results[self._object] if self._object < len(self.run.results) else None
        after = dict(res.stages) if res is not None else {}
        kept = bool(after.get(self.run.spec.final_stage, False))
        self.corrections[-1].update(stages_after=after, kept=kept)
        self._op = None
        self.handed_back = True
        recording, self._recording = self._recording, False
        if recording and self.recorder is not None and self.recorder.status.state == "recording":
            if kept:
                self.recorder.stop()
            else:
                self.recorder.discard()


#: one line per policy episode run (its seed, outcome and takeovers), beside the dataset's own
#: meta: what a resumed run skips, and the policy's score with help
LOG = "studio_corrections.jsonl"


def _log(root: Path) -> list[dict[str, Any]]:
    p = root / "meta" / LOG
    if not p.exists():
        return []
    return [json.loads(line) for line in p.read_text().splitlines() if line.strip()]


def _recorded(root: Path, done: set[int]) -> dict[int, frozenset[str]]:
    """The takeovers the dataset holds of seeds the log does not (a run killed in the middle of a
    seed saved some of its corrections, not the seed's log line): seed -> objects."""
    from studio.dataset import LeRobotDataset

    if not (root / "meta" / "info.json").exists():
        return {}
    out: dict[int, set[str]] = {}
    for meta in LeRobotDataset(root).episode_metas():
        if meta.get("correction") and meta.get("seed") is not None and int(meta["seed"]) not in done:
            out.setdefault(int(meta["seed"]), set()).add(str(meta["object"]))
    return {s: frozenset(o) for s, o in out.items()}


def correct(
    task: str,
    robot: str,
    checkpoint: str | Path,
    episodes: int,
    seed: int,
    dataset: Path,
    stall: Stall | None = None,
    device: str = "cpu",
    objects: int | None = None,
    progress: TextIO | None = sys.stderr,
) -> dict[str, Any]:
    """Run the policy on ``episodes`` seeded episodes of ``task`` (seed, seed + 1, ...), the
    scripted operator correcting it where it stalls, each correction recorded into ``dataset``
    at the policy's own image size and rate (so that it trains beside its demonstrations).
    Resumes: seeds already run (``meta/studio_corrections.jsonl``) are skipped, and a seed a
    killed run was in the middle of runs again without recording twice the takeovers it had
    saved. Returns the
    run's summary: episodes, corrections, and the success rates the policy reached with help
    and alone (objects no one took over). ``objects``: fewer per episode than the task's."""
    import torch

    from studio.collect import CollectConfig, task_recorder
    from studio.dataset import LeRobotDataset
    from studio.evaluate import run_policy_episode, task_robots
    from studio.policy.runner import PolicyRunner
    from studio.robot import load_robot
    from studio.sim import MujocoBackend
    from studio.tasks import load_task

    if episodes < 1:
        raise StudioError(f"episodes {episodes}: run at least one")
    spec_t = load_task(task)
    if len(task_robots(task, robot)) > 1:
        raise StudioError(f"task {task}: corrections are for a task of one robot")
    spec = load_robot(robot)
    torch.set_num_threads(1)
    runner = PolicyRunner(checkpoint, device)
    runner.check_robot(spec)
    stride = int(runner.payload["meta"].get("stride", 1))
    fps = round(runner.fps * stride)
    h, w = runner.recorded_hw
    root = dataset.expanduser()
    done = {int(e["seed"]) for e in _log(root)}
    if (root / "meta" / "info.json").exists():  # corrections of another robot do not go in
        LeRobotDataset(root).check_layout(spec.name, spec.action_names)
    how = {"task": spec_t.name, "operator": "corrections", "policy": str(checkpoint), "seed": seed}
    config = CollectConfig(task, spec.name, episodes, seed, root, width=w, height=h, fps=fps)
    recorder = task_recorder(root, MujocoBackend(spec, spec_t.scene), spec_t, config, how, end_gesture=False)
    name = Path(checkpoint).name if Path(checkpoint).name != "last.pt" else Path(checkpoint).parent.name
    try:
        recorded = _recorded(root, done)  # the recorder has saved what a killed run had spooled
        for i in range(episodes):
            s = seed + i
            if s in done:
                continue
            make = _Making(recorder, stall, {"seed": s, "policy": name}, recorded.get(s, frozenset()))
            out = run_policy_episode(task, robot, s, runner, objects=objects, corrector=make)
            recorder.wait_saved(timeout=3600)
            if recorder.status.error:
                raise StudioError(recorder.status.error)
            fixes = make.made.corrections if make.made is not None else []
            line = {"seed": s, "objects": [r.__dict__ for r in out.objects], "corrections": fixes}
            with open(root / "meta" / LOG, "a") as f:
                f.write(json.dumps(line) + "\n")
            if progress is not None:
                n = len(out.objects)
                stages = " ".join(f"{k} {sum(r.stages[k] for r in out.objects)}/{n}" for k in spec_t.stages)
                kept = sum(bool(c.get("kept", True)) for c in fixes)
                print(f"seed {s}: {stages} with {len(fixes)} corrections ({kept} kept)", file=progress)
    finally:
        recorder.close()
    return summarise(root, spec_t.stages)


class _Making:
    """Makes an episode's :class:`Corrector` (``run_policy_episode`` builds the run and loop)
    and keeps it, to read its corrections after."""

    def __init__(
        self,
        recorder: Recorder,
        stall: Stall | None,
        meta: dict[str, Any],
        recorded: frozenset[str] = frozenset(),
    ) -> None:
        self.recorder, self.stall, self.meta, self.recorded = recorder, stall, meta, recorded
        self.made: Corrector | None = None

    def __call__(self, run: TaskRun, loop: TeleopLoop) -> Corrector:
        self.made = Corrector(run, loop, self.recorder, self.stall, self.meta, self.recorded)
        return self.made


def summarise(root: Path, stages: tuple[str, ...]) -> dict[str, Any]:
    """What the corrections log says: episodes, corrections, the rates with help and alone."""
    log = _log(root)
    objs = [(o, any(c["object"] == o["object"] for c in e["corrections"])) for e in log for o in e["objects"]]
    alone = [o for o, helped in objs if not helped]
    return {
        "episodes": len(log),
        "corrections": sum(len(e["corrections"]) for e in log),
        # those that got their object through the last stage, recorded (older logs: all were)
        "kept": sum(bool(c.get("kept", True)) for e in log for c in e["corrections"]),
        "objects": len(objs),
        "rates_with_help": {
            k: float(np.mean([o["stages"][k] for o, _ in objs])) if objs else 0.0 for k in stages
        },
        # objects no one took over: what the policy did alone, over all objects
        "rates_alone": {k: sum(o["stages"][k] for o in alone) / max(1, len(objs)) for k in stages},
    }
