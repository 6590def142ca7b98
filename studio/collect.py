"""Collecting scripted demonstrations into a dataset, resumably, and checking them by replay.

``studio collect`` records episodes of a task with its scripted operator through the same path
a person's take: operator input (WebXR frames) -> retarget -> IK -> safety -> simulation, frames
taken by the :class:`~studio.recorder.Recorder` from the loop's samples, the ending gesture
closing each episode, images rendered from the recorded states when it is saved (they can be
rendered again at any size later: ``studio render-dataset``).

Episode ``i`` is reset with seed ``seed + i``. Each episode's row of ``meta/episodes`` carries
its seed and its task outcome (``studio/seed``, ``studio/outcome``: JSON, one entry per object
with its sub-stage successes; ``studio/advanced_at``: the simulated times at which the next
object was brought on), written with the episode itself, so what is counted always has them.
Rerunning the same command after a kill continues after the last complete episode (the dataset
drops a half-written save when opened), so nothing is duplicated or lost beyond the episode in
progress.

:func:`verify` replays episodes from their recorded initial state with the recorded actions
(:class:`~studio.replay.Replayer`), brings objects on at the recorded times and judges the
replayed simulation with a fresh :class:`~studio.tasks.TaskRun`: the outcome must be the same.

Grasping and dropping cans onto cans is chaotic: a replay that differs from the recording by
float32 rounding (1e-7) was measured to drift by centimetres within 30 s and to flip 1 to 4 of
10 place outcomes an episode, at 30 fps (actions held two ticks) and even at 60. So a collection
records what the robot got exactly: it starts each episode from a state rounded as the dataset
stores it, sends commands rounded the same way, and records every control tick (``fps`` equal
to the control rate, the default); its replay is then the demonstration itself, bit for bit.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import numpy as np
from tqdm import tqdm

from studio.dataset import LeRobotDataset, robot_dataset, studio_features
from studio.errors import StudioError
from studio.evaluate import scripted_operator, task_robots
from studio.recorder import Recorder, record_scene
from studio.replay import Replayer
from studio.robot import load_robot
from studio.scripted import MAX_MISS
from studio.sim import MujocoBackend, backends_in_scene, qpos_of_state
from studio.tasks import ObjectResult, TaskRun, load_task
from studio.teleop import LoopConfig, TeleopLoop

#: simulated seconds an episode may run beyond its objects' time (the ending gesture's hold)
_ENDING_SECONDS = 5.0


class CollectError(StudioError):
    """A collection that cannot go on (a dataset of another robot, task or seed, ...)."""


#: how the scripted operator was told to work (CollectConfig's fields): stored in a dataset's
#: collection settings when not their defaults, and kept by a continued collection
OPERATOR_SETTINGS = ("miss", "look_lag", "hold_look")


@dataclass(frozen=True)
class CollectConfig:
    """What ``studio collect`` records.

    Args:
        task: a task under scenes/ (a folder with task.toml).
        robot: the robot.
        episodes: how many episodes the dataset should hold when done.
        seed: episode i is reset with seed + i.
        dataset: the dataset directory (created, or continued if it holds fewer episodes).
        objects: objects per episode (default: the task's number for this robot).
        width, height: per-eye image size (px).
        fps: frames per second recorded (divides ``rate``; below it a replay holds each action
            for several ticks and is no longer exact).
        rate: control rate (Hz).
        miss: the scripted operator misses half its grasps on purpose by up to this much (m) and
            corrects before it closes (demonstrations of coming back from a near miss; can
            sorting); the misses are drawn from each episode's seed.
        look_lag: seconds: the scripted operator's gaze trails the point it looks at by this time
            constant (0: it looks at once), so the image shows each new object off-centre while
            the hands set out for it.
        hold_look: the scripted operator looks over the table's middle all through (the neck
            holds still), so where an object shows in the image is where it lies.
    """

    task: str = "can_sorting"
    robot: str = "h1_inspire"
    episodes: int = 10
    seed: int = 0
    dataset: Path = Path("datasets/collect")
    objects: int | None = None
    width: int = 160
    height: int = 120
    fps: int = 60
    rate: float = 60.0
    miss: float = 0.0
    look_lag: float = 0.0
    hold_look: bool = False

    def __post_init__(self) -> None:
        if not (0.0 <= self.miss <= MAX_MISS):  # before a dataset is made for it
            raise CollectError(f"miss {self.miss} m must be within 0..{MAX_MISS}")
        if not (0.0 <= self.look_lag <= 5.0):
            raise CollectError(f"look_lag {self.look_lag} s must be within 0..5")
        if self.hold_look and self.look_lag:
            raise CollectError("a held look has no lag: give hold_look or look_lag, not both")
        if self.episodes < 1:
            raise CollectError(f"episodes {self.episodes}: collect at least one")
        if self.objects is not None and self.objects < 1:
            raise CollectError(f"objects {self.objects}: at least one per episode")
        if not (16 <= self.width <= 4096 and 16 <= self.height <= 4096):
            raise CollectError(f"image size {self.width}x{self.height} must be within 16..4096")
        if self.fps < 1 or abs(self.rate / self.fps - round(self.rate / self.fps)) > 1e-9:
            raise CollectError(f"{self.fps} fps does not divide the control rate {self.rate} Hz")

    @property
    def frame_every(self) -> int:
        return round(self.rate / self.fps)


@dataclass(frozen=True)
class CollectedEpisode:
    """One episode recorded by :func:`collect`. seconds: simulated; wall: seconds it took to
    simulate (its save runs meanwhile in the background). ended_by_gesture: False if the
    episode ran out of time before the ending gesture closed it."""

    index: int
    seed: int
    objects: list[ObjectResult]
    frames: int
    seconds: float
    wall: float
    ended_by_gesture: bool


class _StoredPrecision(MujocoBackend):
    """The simulated robot, commanded with float32 values (what the dataset stores), so that a
    replay of the recorded actions sends exactly what it got."""

    def command(self, q: np.ndarray) -> None:
        super().command(np.asarray(q, dtype=np.float32).astype(np.float64))


def _results_json(results: list[ObjectResult]) -> str:
    return json.dumps(
        [
            {"object": r.object, "kind": r.kind, "spawned_at": list(r.spawned_at), "stages": r.stages}
            for r in results
        ]
    )


def outcome_of(meta: dict[str, Any]) -> list[ObjectResult]:
    """The task outcome stored with an episode (its ``studio/outcome`` column)."""
    return [
        ObjectResult(o["object"], o["kind"], (o["spawned_at"][0], o["spawned_at"][1]), dict(o["stages"]))
        for o in json.loads(meta["outcome"])
    ]


def _summary(results: list[ObjectResult], stages: tuple[str, ...]) -> str:
    n = len(results)
    return " ".join(f"{s} {sum(r.stages[s] for r in results)}/{n}" for s in stages)


def _studio_info(ds: LeRobotDataset) -> dict[str, Any]:
    meta = ds.info.get("studio")
    if not isinstance(meta, dict):
        raise CollectError(f"{ds.root} was not recorded by the studio (no robot and scene in meta/info.json)")
    return meta


def _check_existing(root: Path, config: CollectConfig, robot: str, objects: int, scene: str) -> int:
    """The number of complete episodes a dataset holds that this collection continues (0 for a
    new one); raises CollectError where it would not be the same collection. ``robot``: the
    loaded robot's name (``config.robot`` may be a folder)."""
    if not (root / "meta" / "info.json").exists():
        return 0
    ds = LeRobotDataset(root)
    ds.repair()
    info = _studio_info(ds)
    where = f"{root} was recorded"
    if info.get("robot") != robot:
        raise CollectError(
            f"{where} with robot {info.get('robot')!r}, not {robot!r}: collect into it with "
            f"--robot {info.get('robot')} or use another --dataset"
        )
    if info.get("scene") != scene:
        raise CollectError(f"{where} in scene {info.get('scene')!r}; task {config.task} uses {scene!r}")
    c = info.get("collect")
    if not isinstance(c, dict):
        raise CollectError(
            f"{where} by hand (no collection settings in meta/info.json); use another --dataset"
        )
    settings = [("task", config.task), ("objects", objects)]
    for key, want in settings + [(k, getattr(config, k)) for k in OPERATOR_SETTINGS]:
        # an operator setting is stored only when it is not the default (older datasets lack it)
        have = c.get(key, getattr(CollectConfig, key) if key in OPERATOR_SETTINGS else None)
        if have != want:
            raise CollectError(f"{where} with {key} {have!r}, this collection's is {want!r}")
    if ds.fps != config.fps:
        raise CollectError(f"{where} at {ds.fps} fps; continue it with --fps {ds.fps}")
    h, w = ds.features["observation.images.left"]["shape"][:2]
    if (w, h) != (config.width, config.height):
        raise CollectError(f"{where} at {w}x{h} per eye; continue it with --width {w} --height {h}")
    for i, meta in enumerate(ds.episode_metas()):
        seed = meta.get("seed")
        if seed != config.seed + i:
            hint = f"; rerun with --seed {seed - i}" if isinstance(seed, int) else ""
            raise CollectError(f"{where} with seed {seed} for episode {i}, not {config.seed + i}{hint}")
    return ds.num_episodes


def task_recorder(
    root: Path,
    backend: MujocoBackend,
    task: Any,
    config: CollectConfig,
    how: dict[str, Any],
    end_gesture: bool = True,
) -> Recorder:
    """The recorder of a collection into ``root``: the robot's features at ``config``'s image
    size and rate, the frames rendered from ``backend``'s model when saved, and ``how`` the
    episodes were made stored in meta/info.json (``studio.collect``).

    It returns once the episodes a killed run had finished but not saved (the recorder saves
    what it finds in its spool) are in the dataset, so that what the caller counts next holds
    them: counted before, their seeds would be recorded a second time."""
    spec = backend.spec
    hw = (config.height, config.width)
    recorder = Recorder(
        root,
        studio_features(spec.action_names, hw, backend.state_size),
        config.fps,
        hw,
        frame_every=config.frame_every,
        save_idle=False,  # the collection waits on its saves: idle-class ones stall on a busy machine
        robot_type=spec.name,
        extra_info={
            "studio": {
                "robot": spec.name,
                "index": backend.index,
                "scene": task.scene.parent.name,
                "control_rate": config.rate,
                "camera": {"fovx_deg": spec.camera.fovx_deg, "fovy_deg": spec.camera.fovy_deg},
                "collect": how,
            }
        },
        task=task.description or task.name,
        end_gesture=end_gesture,
        model=backend.model,
        camera_prefix=backend.prefix,
    )
    try:
        recorder.wait_saved(timeout=3600)
        _raise_save_error([recorder])
    except BaseException:
        recorder.close()
        raise
    return recorder


def dataset_roots(config: CollectConfig) -> list[Path]:
    """The datasets ``config`` records into: its ``dataset``, or, for a task whose scene holds
    several robots, one beside it for each (:func:`~studio.dataset.robot_dataset`)."""
    names = task_robots(config.task, config.robot)
    base = config.dataset.expanduser()
    if len(names) == 1:
        return [base]
    return [robot_dataset(base, k, load_robot(n).name) for k, n in enumerate(names)]


def collect(config: CollectConfig, progress: TextIO | None = sys.stderr) -> list[CollectedEpisode]:
    """Record episodes until the dataset holds ``config.episodes``; returns those recorded now.

    A task whose scene holds its own robots (a hand-over's two) records every robot at once, each
    with its scripted operator, into a dataset of its own beside ``config.dataset``
    (:func:`~studio.dataset.robot_dataset`), on the one simulated clock; each episode ends on its
    robot's ending gesture. Resuming goes on from the dataset with the fewest episodes; one that
    already holds an episode recorded again (killed between two saves) is not written twice.

    Raises:
        CollectError, TaskError, RobotSpecError: for an unknown task or robot, or a dataset that
            is not this collection's.
    """
    task = load_task(config.task)
    specs = [load_robot(n) for n in task_robots(config.task, config.robot)]
    objects = config.objects if config.objects is not None else task.objects(specs[0])
    base = config.dataset.expanduser()
    roots = dataset_roots(config)
    scene = task.scene.parent.name

    def count() -> list[int]:
        return [_check_existing(r, config, s.name, objects, scene) for r, s in zip(roots, specs, strict=True)]

    have = count()
    first = min(have)
    if first >= config.episodes:
        if progress is not None:
            print(
                f"{', '.join(map(str, roots))} already hold {first} episodes (asked for {config.episodes}): "
                "nothing to do",
                file=progress,
            )
        return []
    backends = backends_in_scene(task.scene, specs, _StoredPrecision)
    how = {"task": task.name, "objects": objects, "seed": config.seed, "operator": "scripted"}
    how.update({k: getattr(config, k) for k in OPERATOR_SETTINGS if getattr(config, k)})
    recorders: list[Recorder] = []
    bar: tqdm[Any] | None = None
    out: list[CollectedEpisode] = []
    try:
        for b, root in zip(backends, roots, strict=True):
            recorders.append(task_recorder(root, b, task, config, how))
        # counted again: the recorders have saved what a killed collection finished, not saved
        again = count()
        if again != have:
            have, first = again, min(again)
            if progress is not None:
                print(f"{base}: saved the episodes a stopped collection had not", file=progress)
            if first >= config.episodes:
                return []
        if progress is not None and first:
            print(
                f"{base}: {first} episodes there, continuing with episode {first} (seed {config.seed + first})",
                file=progress,
            )
        bar = tqdm(
            total=config.episodes,
            initial=first,
            file=progress,
            disable=progress is None,
            desc="collect",
            unit="episode",
            dynamic_ncols=True,
        )
        for i in range(first, config.episodes):
            # a dataset that already holds episode i (the others lost it to a kill) records it not again
            takes = [r for r, n in zip(recorders, have, strict=True) if n <= i]
            out.append(_collect_one(config, task, backends, recorders, takes, objects, i))
            while any(r.status.saving > 1 for r in recorders):  # at most one episode waits for its save
                time.sleep(0.1)
            _raise_save_error(recorders)
            e = out[-1]
            saving = sum(r.status.saving for r in recorders)
            note = f"last: seed {e.seed} {_summary(e.objects, task.stages)}, saving {saving}"
            bar.set_postfix_str(note, refresh=False)
            bar.update(1)
        for r in recorders:
            r.wait_saved(timeout=3600)
        _raise_save_error(recorders)
    finally:
        for r in recorders:
            r.close()
        if bar is not None:
            bar.close()
    return out


def _raise_save_error(recorders: list[Recorder]) -> None:
    for r in recorders:
        if r.status.error:
            raise CollectError(r.status.error)


def _collect_one(
    config: CollectConfig,
    task: Any,
    backends: list[MujocoBackend],
    recorders: list[Recorder],
    takes: list[Recorder],
    objects: int,
    index: int,
) -> CollectedEpisode:
    """One episode from a fresh scene and loops (so that it depends on its seed alone), every
    robot's loop ticked in turn at each simulated instant, recorded by ``takes`` of
    ``recorders`` (one per robot) until each has seen its robot's ending gesture."""
    seed = config.seed + index
    t0 = time.perf_counter()
    backends[0].world.reset()
    loops = [TeleopLoop(b.spec, b, LoopConfig(rate=config.rate)) for b in backends]
    run = TaskRun(task, backends[0], objects)
    run.reset(seed)
    # the first state as the dataset stores it: where a replay starts
    backends[0].set_sim_state(backends[0].sim_state().astype(np.float32).astype(np.float64))
    for loop in loops:
        loop.reset()
    ops = [
        scripted_operator(run, loop, config.miss, seed, config.look_lag, config.hold_look) for loop in loops
    ]
    advanced: list[float] = []

    def judge(t: float) -> None:
        if run.done:
            return
        run.step(advance=False)
        if all(op.finished_plan(t) for op in ops):
            run.next_object()
            advanced.append(float(backends[0].data.time))
            for r in takes:
                r.annotate(outcome=_results_json(run.results), advanced_at=json.dumps(advanced))

    last_t, ended = record_scene(
        loops,
        ops,
        [r if r in takes else None for r in recorders],
        objects * task.seconds_per_object + _ENDING_SECONDS,
        after_tick=judge,
        meta={"seed": seed, "outcome": _results_json([]), "advanced_at": "[]"},
    )
    return CollectedEpisode(
        index,
        seed,
        list(run.results),
        max(r.status.frames for r in takes),
        last_t,
        time.perf_counter() - t0,
        ended,
    )


@dataclass(frozen=True)
class ReplayCheck:
    """An episode's recorded outcome and the outcome judged on its replay. state_error: the
    largest difference between the replayed and the recorded configuration over all frames
    (every joint and free body coordinate; m, rad or quaternion units)."""

    index: int
    seed: int
    recorded: list[ObjectResult]
    replayed: list[ObjectResult]
    state_error: float

    @property
    def same(self) -> bool:
        def key(rs: list[ObjectResult]) -> list[tuple[str, dict[str, bool]]]:
            return [(r.object, r.stages) for r in rs]

        return key(self.recorded) == key(self.replayed)


def verify(
    dataset: str | Path, episodes: list[int] | None = None, progress: TextIO | None = None
) -> list[ReplayCheck]:
    """Replay collected episodes in simulation and judge each replay with the task again.

    Each replay starts from the episode's recorded first state and sends its recorded actions;
    objects come on at the recorded simulated times, drawn from the episode's seed as when it
    was collected. A dataset of one of a scene's several robots replays with the others' (the
    datasets beside it, :func:`~studio.dataset.robot_dataset`), all at once as they were
    recorded; a robot whose episode ended first holds its last action while the others go on.
    """
    ds = LeRobotDataset(dataset)
    info = _studio_info(ds)
    c = info.get("collect")
    if not isinstance(c, dict):
        raise CollectError(f"{dataset} was not collected by `studio collect` (no task outcome to compare)")
    task = load_task(str(c["task"]))
    specs = [load_robot(n) for n in task_robots(task.name, str(info["robot"]))]
    datasets = [ds] if len(specs) == 1 else _beside(Path(dataset), info, specs)
    backends = backends_in_scene(task.scene, specs)
    rate = float(info.get("control_rate", 60.0))
    which = list(range(min(d.num_episodes for d in datasets))) if episodes is None else episodes
    out = []
    for k, i in enumerate(which):
        meta = ds.episode_meta(i)
        run = TaskRun(task, backends[0], int(c["objects"]))
        run.reset(int(meta["seed"]))
        reps = [Replayer(d, i, b, rate) for d, b in zip(datasets, backends, strict=True)]
        reps[0].seek(0)  # the whole scene's state, every robot's
        world = backends[0]
        pending = list(json.loads(meta["advanced_at"]))
        half_step = 0.5 * world.timestep
        error = 0.0
        for f in range(max(len(r) for r in reps)):
            for r in reps:
                if r.index < len(r):
                    r.step()
                else:  # over: its last action held while the others go on
                    for _ in range(r.ticks_per_frame):
                        r.backend.advance(r.dt)
            if not run.done:
                run.step(advance=False)
                while pending and world.data.time >= pending[0] - half_step:
                    run.next_object()
                    pending.pop(0)
            for r in reps:
                if f + 1 < len(r):
                    q = qpos_of_state(world.model, r.states[f + 1])
                    error = max(error, float(np.abs(world.data.qpos - q).max()))
        while pending and not run.done:  # brought on after the last frame was taken
            run.next_object()
            pending.pop(0)
        check = ReplayCheck(i, int(meta["seed"]), outcome_of(meta), list(run.results), error)
        out.append(check)
        if progress is not None:
            print(
                f"replay {k + 1}/{len(which)} episode {i} (seed {check.seed}): recorded "
                f"{_summary(check.recorded, task.stages)}, replayed {_summary(check.replayed, task.stages)}: "
                + ("same" if check.same else "DIFFERENT")
                + f" (states within {check.state_error:.1e})",
                file=progress,
                flush=True,
            )
    return out


def _beside(dataset: Path, info: dict[str, Any], specs: list[Any]) -> list[LeRobotDataset]:
    """The datasets a collection in a scene of several robots recorded, ``dataset`` among them."""
    index, robot = info.get("index"), str(info["robot"])
    suffix = f"-{index}-{robot}"
    if not isinstance(index, int) or not dataset.name.endswith(suffix):
        raise CollectError(
            f"{dataset}: not named as robot {index} {robot} of its scene's collection (...{suffix})"
        )
    base = dataset.with_name(dataset.name[: -len(suffix)])
    roots = [robot_dataset(base, k, s.name) for k, s in enumerate(specs)]
    missing = [str(r) for r in roots if not (r / "meta" / "info.json").exists()]
    if missing:
        raise CollectError(
            f"{dataset} replays with the other robots' datasets; missing: {', '.join(missing)}"
        )
    return [LeRobotDataset(r) for r in roots]
