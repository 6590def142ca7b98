"""Evaluating an operator on a task: seeded episodes, success per sub-stage, the paper's table.

``studio eval`` runs episodes headless through the whole stack (operator input -> retarget ->
IK -> safety -> simulation), each from ``reset(seed + i)``, and reports, per sub-stage, the
fraction of objects for which it succeeded (the paper's tables count the same way: e.g. H1 can
sorting, pick 92 %, place 88 %).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from studio.errors import StudioError, unknown
from studio.robot import load_robot
from studio.scripted import OPERATORS, PlannedOperator
from studio.sim import backends_in_scene, scene_robots
from studio.tasks import ObjectResult, TaskRun, load_task
from studio.teleop import TeleopLoop


@dataclass(frozen=True)
class EpisodeOutcome:
    seed: int
    objects: list[ObjectResult]
    seconds: float


def scripted_operator(
    run: TaskRun,
    loop: TeleopLoop,
    miss: float = 0.0,
    seed: int = 0,
    look_lag: float = 0.0,
    hold_look: bool = False,
) -> PlannedOperator:
    """The scripted operator the task names (its ``operator``: :data:`studio.scripted.OPERATORS`),
    holding as the task's ``[grasp]`` says, with the fields the robot's ``[tasks.<name>] grasp``
    replaces (any field of the operator's grasp type, :class:`~studio.scripted.Grasp`,
    :class:`~studio.scripted.HandoverGrasp` or :class:`~studio.scripted.ClothGrasp`). ``miss``
    (m): the operator misses on purpose and corrects (:class:`~studio.scripted.CanSortingOperator`;
    an operator without it is refused), its misses drawn from ``seed``. ``look_lag`` (s): its gaze
    trails the point it looks at (:attr:`~studio.scripted.PlannedOperator.look_lag`); ``hold_look``:
    it looks over the table's middle all through (:attr:`~studio.scripted.PlannedOperator.hold_look`)."""
    robot = loop.spec.name
    g = run.spec.grasp(loop.spec)
    cls = OPERATORS.get(run.spec.operator)
    if cls is None:
        raise StudioError(
            unknown(f"scripted operator for task {run.spec.name}", run.spec.operator, sorted(OPERATORS))
        )
    fields = {f.name for f in dataclasses.fields(cls.grasp_type)}
    if set(g) - fields:
        raise StudioError(
            f"task {run.spec.name}: unknown grasp field(s) {', '.join(sorted(set(g) - fields))}; fields: {', '.join(sorted(fields))}"
        )
    try:
        kw: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in g.items()}
        grasp = cls.grasp_type(**kw)
    except (TypeError, ValueError) as e:
        raise StudioError(f"task {run.spec.name}: grasp for {robot}: {e}") from e
    if miss and "miss" not in {f.name for f in dataclasses.fields(cls)}:
        raise StudioError(
            f"task {run.spec.name}: its scripted operator ({run.spec.operator}) does not miss on purpose"
        )
    try:
        if not miss:
            return cls(run, loop, grasp, look_lag=look_lag, hold_look=hold_look)
        rng = np.random.default_rng([seed, 0x6D155])
        return cls(run, loop, grasp, miss=miss, rng=rng, look_lag=look_lag, hold_look=hold_look)  # type: ignore[call-arg]
    except ValueError as e:
        raise StudioError(f"task {run.spec.name}: {e}") from e


def task_robots(task: str, robot: str) -> list[str]:
    """The robots an episode of ``task`` takes: those its scene holds (``robots.toml``, a
    hand-over's two), else ``robot`` (a name or a folder)."""
    placed = scene_robots(load_task(task).scene)
    return [robot] if placed is None else [name for name, _ in placed]


def prepare_episode(
    task: str,
    robot: str,
    seed: int,
    max_seconds: float | None = None,
    objects: int | None = None,
    layout: Sequence[tuple[str, float, float]] | None = None,
) -> tuple[list[TeleopLoop], TaskRun, float]:
    """A task reset for ``seed`` on fresh robots and a loop for each, and the episode's time
    limit (s). ``robot`` is a name or a folder, for a scene that takes any one robot; a scene
    that holds its own (``robots.toml``) gets those, in one world, the task judged on the first
    robot's backend (its judges see every robot's hands). The task's per-robot data is looked up
    by each loaded robot's name. :func:`run_episode` plays it; a probe that plays an episode its
    own way starts here (benchmarks/fold_fork.py)."""
    spec_t = load_task(task)
    backends = backends_in_scene(spec_t.scene, [load_robot(n) for n in task_robots(task, robot)])
    loops = [TeleopLoop(b.spec, b) for b in backends]
    run = TaskRun(spec_t, backends[0], len(layout) if layout is not None else objects)
    run.reset(seed, layout)
    for loop in loops:
        loop.reset()
    limit = max_seconds if max_seconds is not None else run.n_objects * spec_t.seconds_per_object
    return loops, run, limit


def run_episode(
    task: str,
    robot: str,
    seed: int,
    max_seconds: float | None = None,
    objects: int | None = None,
    layout: Sequence[tuple[str, float, float]] | None = None,
    watch: Callable[[TaskRun, float], None] | None = None,
    look_lag: float = 0.0,
    hold_look: bool = False,
) -> EpisodeOutcome:
    """One scripted episode, headless, ticking the control loop in simulated time (``objects``:
    a shorter episode than the task's; ``layout``: these objects at these spots, see
    :meth:`TaskRun.reset`; ``watch``: called with the run and the time after every tick, to
    look at the scene as it goes; ``look_lag``: the operators' gaze trails what they look at;
    ``hold_look``: they look over the table's middle all through).
    In a scene of several robots each has its loop and its scripted operator, all ticked at the
    same simulated time (the world steps as far as the slowest robot's clock), and the next
    object comes once every operator's plan is over."""
    loops, run, limit = prepare_episode(task, robot, seed, max_seconds, objects, layout)
    ops = [scripted_operator(run, loop, look_lag=look_lag, hold_look=hold_look) for loop in loops]
    t = 0.0
    while not run.done and t < limit:
        for loop, op in zip(loops, ops, strict=True):
            loop.tick(op(t), now=t)
        run.step(advance=False)
        if watch is not None:
            watch(run, t)
        if all(op.finished_plan(t) for op in ops):
            run.next_object()
        t += loops[0].dt
    return EpisodeOutcome(seed, list(run.results), t)


def run_policy_episode(
    task: str,
    robot: str,
    seed: int,
    runner: Any,
    max_seconds: float | None = None,
    objects: int | None = None,
    corrector: Callable[[TaskRun, TeleopLoop], Any] | None = None,
    watch: Callable[[TaskRun, float], None] | None = None,
) -> EpisodeOutcome:
    """One episode driven by a trained policy (a :class:`studio.policy.runner.PolicyRunner`):
    at every dataset frame the head camera's stereo pair is rendered at the recorded size from
    the simulator, the policy steps, and the loop holds its aggregated action for the frame's
    control ticks (through the safety filter). The task brings on the next object when one is
    placed, lost or timed out. ``corrector(run, loop)``: makes a
    :class:`studio.corrections.Corrector` that takes over where the policy stalls. ``watch``: as
    for :func:`run_episode`."""
    from studio.camera import StereoRenderer

    runner.check_robot(load_robot(robot))
    loops, run, limit = prepare_episode(task, robot, seed, max_seconds, objects)
    if len(loops) != 1:
        raise StudioError(f"task {task}: a policy drives one robot; this task's scene holds {len(loops)}")
    (loop,) = loops
    backend = run.backend
    runner.reset()
    every = max(1, round(loop.config.rate / runner.fps))
    h, w = runner.recorded_hw
    renderer = StereoRenderer(backend.model, w, h)
    fix = corrector(run, loop) if corrector is not None else None
    t, k = 0.0, 0
    try:
        while not run.done and t < limit:
            inp = fix(t) if fix is not None else None
            if inp is not None:  # the operator took over: the policy lets go
                assert fix is not None
                loop.set_action(None)
                loop.tick(inp, now=t)
                fix.on_sample(loop.samples.get())
                k = 0
            else:
                if fix is not None and fix.handed_back:
                    runner.reset()  # its old chunks describe a robot that is no longer there
                if k % every == 0:
                    js = backend.read()
                    loop.set_action(runner.step(js.q, renderer.render(backend.data.qpos)))
                loop.tick(None, now=t)
                k += 1
            run.step(advance=True)
            if watch is not None:
                watch(run, t)
            t += loop.dt
    finally:
        if fix is not None:
            fix.close()
        renderer.close()
    return EpisodeOutcome(seed, list(run.results), t)


def evaluate(
    task: str,
    robot: str,
    episodes: int,
    seed: int,
    out: Path | None = None,
    operator: str = "scripted",
    device: str = "cpu",
    objects: int | None = None,
    max_seconds: float | None = None,
    temporal_m: float | None = None,
) -> dict[str, Any]:
    """Run ``episodes`` seeded episodes with ``operator`` ("scripted" or a policy checkpoint);
    write results.json and results.csv to ``out``. ``objects``, ``max_seconds``: shorter
    episodes than the task's. ``robot``: a name or a folder (results name the robot).
    ``temporal_m``: a policy's temporal aggregation decay (None: the checkpoint's)."""
    stages = load_task(task).stages
    name = "+".join(load_robot(r).name for r in task_robots(task, robot))
    runner = None
    if operator != "scripted":
        import torch

        from studio.policy.runner import PolicyRunner

        # one intra-op thread: a batch-1 step of a small policy gains nothing from more, and
        # evaluations run side by side would spin on each other's cores
        torch.set_num_threads(1)
        runner = PolicyRunner(operator, device, m=temporal_m)
    outcomes = []
    for i in range(episodes):
        if runner is None:
            o = run_episode(task, robot, seed + i, max_seconds, objects)
        else:
            o = run_policy_episode(task, robot, seed + i, runner, max_seconds, objects)
        outcomes.append(o)
        done = {s: np.mean([r.stages[s] for r in o.objects]) for s in stages}
        print(
            f"episode {i + 1}/{episodes} (seed {seed + i}): "
            + ", ".join(f"{s} {100 * v:.0f} %" for s, v in done.items()),
            file=sys.stderr,
        )
    objs = [r for o in outcomes for r in o.objects]
    rates = {s: float(np.mean([r.stages[s] for r in objs])) if objs else 0.0 for s in stages}
    result = {
        "task": task,
        "robot": name,
        "operator": operator,
        "episodes": episodes,
        "seed": seed,
        "objects": len(objs),
        "rates": rates,
        **({"temporal_m": runner.aggregator.m} if runner is not None else {}),
        "per_episode": [
            {"seed": o.seed, "seconds": round(o.seconds, 1), "objects": [r.__dict__ for r in o.objects]}
            for o in outcomes
        ],
    }
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "results.json").write_text(json.dumps(result, indent=2))
        with open(out / "results.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["task", "robot", "operator", "episodes", "objects", *stages])
            w.writerow([task, name, operator, episodes, len(objs), *(f"{rates[s]:.3f}" for s in stages)])
    return result


def pooled(folders: Sequence[Path]) -> dict[str, Any]:
    """The evaluations written to ``folders`` (``studio eval --out``) as one: rate per stage over
    every object of every episode, the objects and the seeds. One policy's seeds are often run in
    parts side by side; pooled object by object they give the figure one run would have. Refuses
    evaluations of different tasks, robots or operators, and a seed in two of them, so a pooled
    figure never mixes two settings or counts an episode twice."""
    counts: dict[str, int] = {}
    objects = 0
    seeds: list[int] = []
    setting: tuple[str, str, str] | None = None
    for folder in folders:
        path = Path(folder) / "results.json"
        if not path.is_file():
            raise StudioError(f"no evaluation at {folder} (studio eval --out writes results.json there)")
        res = json.loads(path.read_text())
        this = (res["task"], res["robot"], res["operator"])
        if setting is not None and this != setting:
            raise StudioError(f"{folder}: {this}, not {setting} as the evaluations before it")
        setting = this
        for ep in res["per_episode"]:
            if ep["seed"] in seeds:
                raise StudioError(f"{folder}: seed {ep['seed']} is in two of the evaluations pooled")
            seeds.append(ep["seed"])
            for obj in ep["objects"]:
                objects += 1
                for stage, ok in obj["stages"].items():
                    counts[stage] = counts.get(stage, 0) + int(bool(ok))
    if setting is None or not objects:
        raise StudioError(f"no objects evaluated in {', '.join(map(str, folders)) or 'no folders'}")
    return {
        "task": setting[0],
        "robot": setting[1],
        "operator": setting[2],
        "objects": objects,
        "seeds": sorted(seeds),
        "rates": {s: n / objects for s, n in counts.items()},
    }


def format_table(result: dict[str, Any]) -> str:
    stages = list(result["rates"])
    w = max(12, len(result["robot"]))  # a hand-over's robots: "h1_inspire+gr1_gripper"
    head = f"{'task':14s} {'robot':{w}s} " + " ".join(f"{s:>8s}" for s in stages)
    row = f"{result['task']:14s} {result['robot']:{w}s} " + " ".join(
        f"{100 * result['rates'][s]:7.0f}%" for s in stages
    )
    return (
        f"{head}\n{row}\n({result['episodes']} episodes, {result['objects']} objects, seed {result['seed']})"
    )
