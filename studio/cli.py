"""The ``studio`` command: one entry point with subcommands (``studio --help``)."""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import tyro

from studio.config import DEFAULT_ROBOT, ServeConfig, SessionConfig
from studio.errors import StudioError
from studio.robot import list_robots

_SESSION, _SERVE = SessionConfig(), ServeConfig()  # the defaults (frozen: safe to share)


def serve(
    session: Annotated[SessionConfig, tyro.conf.OmitArgPrefixes] = _SESSION,
    server: Annotated[ServeConfig, tyro.conf.OmitArgPrefixes] = _SERVE,
) -> None:
    """Run the studio: the browser UI, the headset page and the API on one port.

    Args:
        session: the robot, its scene, its camera feed and where recordings go.
        server: where the studio listens, and what its panels start with.
    """
    from studio.server.app import serve as run_server

    run_server(session, server)


def replay(
    dataset: tyro.conf.Positional[Path], episode: int = 0, headless: bool = False, port: int = 8012
) -> None:
    """Replay a recorded episode on the simulated robot.

    Opens the studio on the dataset's robot and scene with the episode in the replay panel
    (play, pause, scrub; the recorded feed beside the live render). ``--headless`` replays as
    fast as possible and prints how closely the joints follow the recording.

    Args:
        dataset: a dataset directory written by the studio.
        episode: which episode.
        headless: no UI: replay, compare with the recording, print the error.
        port: the public port (with the UI).
    """
    from studio.dataset import LeRobotDataset
    from studio.replay import Replayer
    from studio.robot import load_robot
    from studio.sim import MujocoBackend

    ds = LeRobotDataset(dataset)
    meta = ds.info.get("studio")
    if not isinstance(meta, dict):
        raise StudioError(f"{dataset} was not recorded by the studio (no robot and scene in info.json)")
    robot_name, scene, rate = str(meta["robot"]), str(meta["scene"]), float(meta.get("control_rate", 60.0))
    if headless:
        spec = load_robot(robot_name)
        res = Replayer(ds, episode, MujocoBackend(spec, scene), rate).run()
        e = res.error
        print(
            f"{robot_name} in {scene}, episode {episode}: {len(e)} frames at {ds.fps} fps; joint error vs "
            f"recording p50 {np.median(e):.2e}, max {e.max():.2e} (rad or m)"
        )
        return
    h, w = ds.features["observation.images.left"]["shape"][:2]
    serve(
        SessionConfig(
            robot=robot_name,
            scene=scene,
            width=w,
            height=h,
            render_rate=float(ds.fps),
            rate=rate,
            dataset=str(dataset),
        ),
        ServeConfig(port=port, replay=episode),
    )


def eval(
    task: str = "can_sorting",
    robot: str = DEFAULT_ROBOT,
    episodes: int = 10,
    seed: int = 0,
    operator: str = "scripted",
    out: Path = Path("eval"),
    device: str = "cpu",
    heatmap: bool = False,
    cells: int = 4,
    trials: int = 5,
    objects: int | None = None,
    temporal_m: float | None = None,
) -> None:
    """Run seeded episodes of a task and print the success rate per sub-stage (the paper's table);
    writes OUT/results.json and OUT/results.csv. With --heatmap: pick success over where the
    object appears instead (the paper's generalisation figure), OUT/heatmap.png and heatmap.json.

    Args:
        task: a task under scenes/ (a folder with task.toml).
        robot: the robot (a task whose scene holds its own robots, the handover's two, takes
            those).
        episodes: how many episodes.
        seed: episode i is reset with seed + i.
        operator: "scripted", "default" (the policy the robot ships for the task, under
            robots/NAME/policies/), or a policy checkpoint (a file, or a training folder's last.pt).
        out: where the results go.
        device: where a policy runs (cpu, cuda).
        heatmap: one-object trials over a grid of cells of the spawn area, instead of episodes.
        cells: the heatmap grid is cells x cells.
        trials: heatmap trials a cell, each at a random point of its cell.
        objects: objects per episode (default: the task's number for the robot; fewer make a
            quicker check of a policy, whose every step renders both eyes).
        temporal_m: a policy's temporal aggregation decay m in w_i = exp(-m i), i = 0 the
            oldest prediction (default: the checkpoint's; 0 averages evenly, larger weighs
            the older predictions more, negative the newest).
    """
    from studio.evaluate import evaluate, format_table

    operator = _shipped(operator, robot, task)
    if operator != "scripted" and not Path(operator).exists():
        raise StudioError(f"operator {operator!r} is neither 'scripted' nor a policy checkpoint")
    if operator != "scripted":
        from studio.policy.files import require_torch

        require_torch()
    if heatmap:
        if operator != "scripted":
            raise StudioError("the heatmap runs the scripted operator (policy heatmaps: not yet)")
        from studio.heatmap import format_heatmap
        from studio.heatmap import heatmap as run_heatmap

        hm = run_heatmap(task, robot, cells, trials, seed, out)
        print(format_heatmap(hm))
        print(f"wrote {out / 'heatmap.png'} and {out / 'heatmap.json'}")
        return
    if objects is not None and objects < 1:
        raise StudioError(f"objects {objects}: at least one per episode")
    if temporal_m is not None and (operator == "scripted" or not abs(temporal_m) <= _m_limit()):
        raise StudioError("--temporal-m is a policy's (a checkpoint operator), within -1 and 1")
    result = evaluate(
        task,
        robot,
        episodes,
        seed,
        out,
        operator=operator,
        device=device,
        objects=objects,
        temporal_m=temporal_m,
    )
    print(format_table(result))
    print(f"wrote {out / 'results.json'} and {out / 'results.csv'}")


def _m_limit() -> float:
    from studio.policy.aggregate import M_LIMIT  # torch's side of the studio: only when asked

    return M_LIMIT


def _shipped(operator: str, robot: str, task: str) -> str:
    """``operator`` itself, or for "default" the policy ``robot`` ships for ``task``."""
    if operator != "default":
        return operator
    from studio.policy.files import default_policy
    from studio.robot import load_robot

    spec = load_robot(robot)
    return str(default_policy(spec.root, spec.name, task))


def correct(
    operator: str,
    dataset: Path,
    task: str = "can_sorting",
    robot: str = DEFAULT_ROBOT,
    episodes: int = 10,
    seed: int = 2000,
    pick_s: float = 9.0,
    place_s: float = 15.0,
    objects: int | None = None,
    device: str = "cpu",
) -> None:
    """Run a policy on seeded episodes; where it stalls, the task's scripted operator takes over
    (the headset's takeover path), finishes the object and hands back, and each takeover is
    recorded into DATASET as an episode marked correction. Train on demonstrations plus
    corrections with `studio train --dataset DEMOS DATASET`. Rerun to go on (seeds already run
    are skipped).

    Args:
        operator: the policy checkpoint (a file, a training folder, or "default": the robot's).
        dataset: where the corrections go (at the policy's image size and rate).
        task: a task of one robot.
        robot: the robot.
        episodes: policy episodes to run.
        seed: episode i is reset with seed + i (keep them apart from the demonstrations' and
            the evaluation's).
        pick_s: take over an object not lifted this long (s) after it appeared.
        place_s: take over an object not placed this long after it appeared.
        objects: objects per episode (default: the task's).
        device: where the policy runs.
    """
    from studio.policy.files import require_torch

    require_torch()
    from studio.corrections import Stall
    from studio.corrections import correct as run_correct

    def format_rates(rates: dict[str, float]) -> str:
        return ", ".join(f"{k} {100 * v:.0f} %" for k, v in rates.items())

    checkpoint = _shipped(operator, robot, task)
    s = run_correct(task, robot, checkpoint, episodes, seed, dataset, Stall(pick_s, place_s), device, objects)
    print(
        f"{s['episodes']} episodes, {s['corrections']} corrections ({s['kept']} kept: their object "
        f"through the last stage) into {dataset}; "
        f"with help {format_rates(s['rates_with_help'])}; the policy alone {format_rates(s['rates_alone'])}"
    )


def train(
    dataset: tuple[Path, ...],
    out: Path = Path("policy"),
    config: Literal["tiny", "paper"] = "tiny",
    backbone: Literal["dinov2_vits14", "resnet18", "tiny_cnn"] | None = None,
    backbone_weights: str | None = None,
    freeze_backbone: bool = False,
    cameras: Literal["stereo", "left"] = "stereo",
    steps: int = 2000,
    batch: int | None = None,
    lr: float | None = None,
    chunk: int | None = None,
    image_hw: tuple[int, int] | None = None,
    augment: bool = True,
    save_every: int = 500,
    seed: int = 0,
    device: str = "auto",
    resume: bool = False,
    threads: int = 0,
    minutes: float | None = None,
    stride: int = 1,
    lr_schedule: Literal["constant", "cosine"] = "constant",
    val_episodes: int = 0,
    keep_every: int | None = None,
    keypoints: int | None = None,
    state_noise: float | None = None,
    state_noise_on: Literal["all", "arms"] | None = None,
    state_lag: float | None = None,
    state_lag_on: Literal["stage", "all"] | None = None,
    state_drop: tuple[str, ...] = (),
    init: Path | None = None,
    episodes: tuple[int, ...] = (),
) -> None:
    """Train an ACT policy on a recorded dataset; checkpoints, losses.csv and loss.png go to OUT.

    Args:
        dataset: a LeRobot v3 dataset recorded by the studio, or several of one robot and rate
            (collections run side by side).
        out: the training folder (OUT/last.pt is the checkpoint).
        config: "tiny" (CPU: 3-layer CNN on 64x80) or "paper" (DINOv2 ViT-S/14 on 224x308 stereo,
            hidden 512, 4 + 7 layers, chunk 60: needs a GPU).
        backbone: override the configuration's image encoder (the paper's ablation: resnet18).
        backbone_weights: a local pretrained backbone file (dinov2_vits14_pretrain.pth, or
            torchvision's resnet18 state dict) or an https URL; random initialisation otherwise.
        freeze_backbone: keep the backbone fixed.
        cameras: "stereo" or "left" (single-image ablation).
        steps: optimiser steps in all (with --resume, the total to reach).
        batch: batch size (paper 45, tiny 16).
        lr: learning rate.
        chunk: actions per prediction (paper 60).
        image_hw: the size (height width, px) images are resized to for the policy (tiny 64 80,
            paper 224 308).
        augment: the paper's image augmentations.
        save_every: steps between checkpoints.
        seed: initialisation and batches.
        device: cpu, cuda or auto. Several GPUs: torchrun --nproc_per_node N -m studio.cli train ...
        resume: continue OUT/last.pt.
        threads: torch CPU threads (0: default).
        minutes: stop (and save) after this much training time, even before --steps.
        stride: recorded frames between the policy's steps: 3 on a 60 fps dataset trains a 20 Hz
            policy whose chunk spans three times the motion.
        lr_schedule: "constant" (the paper's) or "cosine": the learning rates fall to 0 at
            --steps (a run stopped sooner by --minutes ends above 0).
        val_episodes: hold out the last this many episodes and write the policy's open-loop L1
            on them (val_l1) to losses.csv at every checkpoint.
        keep_every: keep a copy of the checkpoint every this many steps (OUT/step_NNNNNN.pt).
        keypoints: K spatial-softmax keypoints per camera as the image tokens (0: ACT's grid of
            feature cells).
        state_noise: Gaussian noise (std, normalised units) on the state input while training.
        state_noise_on: "all" joints or the "arms" only.
        state_lag: seconds: while training, the state input comes from a random earlier frame
            up to this far back (the action chunk stays the current one), so the policy must read
            from the image where the motion goes, not from its first centimetres.
        state_lag_on: "stage": only in the first --state-lag seconds of each stage (each new
            object), never before the stage began; "all": half of all frames.
        state_drop: joints left out of the state input (the actions keep them), by name or by
            the robot's group: "neck" makes the policy turn the head from the image, not from
            where the demonstration's head already points.
        init: fine-tune: start from this checkpoint's weights (same architecture settings),
            with a fresh optimiser and --lr-schedule.
        episodes: train on these episodes only, numbered across the datasets in the order given
            (all of them by default); --val-episodes holds out the last of these (success
            against the number of demonstrations: --episodes $(seq 0 12) --val-episodes 2).
    """
    from studio.policy.files import require_torch

    require_torch()
    from studio.policy.config import PolicyConfig
    from studio.policy.train import TrainConfig
    from studio.policy.train import train as run_train

    changes: dict[str, object] = {
        "cameras": cameras,
        "augment": augment,
        "freeze_backbone": freeze_backbone,
        "lr_schedule": lr_schedule,
    }
    for k, v in (
        ("backbone", backbone),
        ("backbone_weights", backbone_weights),
        ("batch", batch),
        ("lr", lr),
        ("chunk", chunk),
        ("image_hw", image_hw),
        ("keypoints", keypoints),
        ("state_noise", state_noise),
        ("state_noise_on", state_noise_on),
        ("state_lag", state_lag),
        ("state_lag_on", state_lag_on),
    ):
        if v is not None:
            changes[k] = v
    policy = PolicyConfig.tiny(**changes) if config == "tiny" else PolicyConfig.paper(**changes)
    summary = run_train(
        policy,
        TrainConfig(
            dataset,
            out,
            steps,
            save_every,
            seed,
            device,
            resume,
            threads=threads,
            minutes=minutes,
            stride=stride,
            val_episodes=val_episodes,
            keep_every=keep_every,
            init=init,
            state_drop=state_drop,
            episodes=episodes or None,
        ),
    )
    print(
        f"trained {summary['steps']} steps on {summary['frames']} frames in {summary['seconds']:.0f} s; "
        f"loss {summary['loss']:.4f}; checkpoint {summary['checkpoint']}"
    )


def collect(
    task: str = "can_sorting",
    robot: str = DEFAULT_ROBOT,
    episodes: int = 10,
    seed: int = 0,
    dataset: Path = Path("datasets/collect"),
    objects: int | None = None,
    width: int = 160,
    height: int = 120,
    fps: int = 60,
    miss: float = 0.0,
    look_lag: float = 0.0,
    hold_look: bool = False,
    verify: bool = False,
) -> None:
    """Record scripted demonstrations of a task into a LeRobot v3 dataset.

    The task's scripted operator works through the whole teleoperation stack, as a person would
    from a headset, and ends each episode with the ending gesture. Episode i uses seed + i and
    stores its seed and task outcome. Rerun the same command after an interruption: it goes on
    after the last complete episode. Images are small by default (every frame keeps its full
    simulator state: `studio render-dataset` draws them again at any size). A task whose scene
    holds its own robots (handover) records them all at once, each into a dataset of its own,
    `DATASET-<k>-<robot>`.

    Args:
        task: a task under scenes/ (a folder with task.toml).
        robot: the robot (not used where the task's scene holds its own).
        episodes: how many episodes the dataset holds when done.
        seed: episode i is reset with seed + i.
        dataset: the dataset directory (created, or continued).
        objects: objects per episode (default: the task's number for the robot).
        width: per-eye image width (px; re-render larger later with `studio render-dataset`).
        height: per-eye image height (px).
        fps: frames recorded per second: every control tick by default, so that a replay of the
            recorded actions is exactly the demonstration (fewer: a replay holds each action
            for several ticks and, contact being chaotic, may end differently).
        miss: the scripted operator misses half its grasps on purpose by up to this much (m),
            stops short of the object and goes the rest of the way before it closes: demonstrations
            of coming back from a near miss, for a policy that must (can sorting; DART-like).
        look_lag: seconds: the scripted operator's gaze trails what it looks at by this time
            constant, so a new object shows off-centre while the hands set out for it.
        hold_look: the scripted operator looks over the table's middle all through and the neck
            holds still, so that where an object shows in the image is where it lies.
        verify: then replay every episode in simulation and check it ends in the same outcome.
    """
    from studio.collect import CollectConfig, dataset_roots
    from studio.collect import collect as run_collect
    from studio.collect import verify as verify_episodes
    from studio.dataset import LeRobotDataset

    cfg = CollectConfig(
        task,
        robot,
        episodes,
        seed,
        dataset,
        objects,
        width,
        height,
        fps,
        miss=miss,
        look_lag=look_lag,
        hold_look=hold_look,
    )
    done = run_collect(cfg)
    roots = dataset_roots(cfg)  # a scene of several robots: one dataset beside `dataset` for each
    n = min(LeRobotDataset(r).num_episodes for r in roots)
    if done:
        wall = np.array([e.wall for e in done])
        print(
            f"collected {len(done)} episodes into {', '.join(map(str, roots))} ({n} in all): "
            f"{wall.mean():.1f} s an episode to simulate (min {wall.min():.1f}, max {wall.max():.1f})"
        )
    if verify:
        checks = verify_episodes(roots[0], list(range(min(n, episodes))), progress=sys.stderr)
        bad = [c.index for c in checks if not c.same]
        print(f"replay reaches the recorded outcome in {len(checks) - len(bad)}/{len(checks)} episodes")
        if bad:
            raise StudioError(f"replayed outcome differs from the recorded one in episodes {bad}")


def render_dataset(
    dataset: tyro.conf.Positional[Path], out: Path, width: int = 640, height: int = 480
) -> None:
    """Re-render every episode of a simulated dataset at another resolution, into a new dataset.

    Every frame keeps the full simulator state, so its stereo pair can be drawn again exactly as
    the scene stood at that instant: same states, actions and operator input, new images.

    Args:
        dataset: a dataset recorded by the studio in simulation.
        out: the new dataset's directory (must not exist).
        width: per-eye width (px).
        height: per-eye height (px).
    """
    from studio.rerender import rerender

    rerender(dataset, out, width, height, progress=True)


def bench(
    json_path: Annotated[Path | None, tyro.conf.arg(name="json")] = None,
    robots: tuple[str, ...] = (),
    quick: bool = False,
    dex: bool = True,
) -> None:
    """Measure the robot core: retargeting, IK, control tick, physics, rendering, encoding, loop rate.

    Args:
        json_path: also write all figures as one JSON object to this file.
        robots: robots to measure (default: every built-in robot).
        quick: fewer frames (a smoke run, not for reporting).
        dex: include the dex-retargeting comparison when the bench extra is installed.
    """
    from studio import bench as b

    result = b.run(list(robots) or None, quick=quick, dex=dex)
    print(b.format_report(result))
    if json_path is not None:
        json_path.write_text(json.dumps(result, indent=2))
        print(f"\nwrote {json_path}")


def demo(
    robot: str = DEFAULT_ROBOT,
    scene: str = "can_sorting",
    seconds: float = 10.0,
    render: bool = True,
    width: int = 320,
    height: int = 240,
    save: Path | None = None,
) -> None:
    """Drive the robot headless with the scripted operator and report how it tracked.

    Args:
        robot: built-in robot name or a folder with robot.xml + robot.toml.
        scene: scene name or path.
        seconds: how long to run, in real time at the control rate.
        render: run the stereo camera at the same time.
        width: camera width per eye (px).
        height: camera height per eye (px).
        save: write the last stereo frame (side by side) to this JPEG file.
    """
    from studio.camera import CameraStream
    from studio.operator import ScriptedOperator
    from studio.robot import load_robot
    from studio.sim import MujocoBackend
    from studio.teleop import TeleopLoop

    spec = load_robot(robot)
    backend = MujocoBackend(spec, scene)
    loop = TeleopLoop(spec, backend)
    op = ScriptedOperator.for_loop(loop)
    cam = None
    if render:
        cam = CameraStream(
            backend.model,
            lambda: (backend.qpos(), float(backend.data.time), loop.applied_seq),
            width=width,
            height=height,
        ).start()
        if cam.wait(-1, timeout=30) is None:
            raise StudioError(f"the stereo camera did not start: {cam.error}")
    errors = []
    loop.start()
    t0 = time.perf_counter()
    try:
        while (t := time.perf_counter() - t0) < seconds:
            loop.inputs.put(op(t))
            errors.append(loop.tracking_error.copy())
            time.sleep(1 / 60)
    finally:
        loop.stop()
        if cam is not None:
            cam.stop()
    e = np.array(errors) * 1e3
    print(
        f"{spec.name} in {scene}: {loop.ticks} ticks, loop {loop.rate():.2f} Hz, "
        f"tick p50 {np.median(loop.tick_ms):.2f} ms p99 {np.percentile(loop.tick_ms, 99):.2f} ms"
    )
    print(
        f"IK tracking error (mm) left p50 {np.median(e[:, 0]):.3f} max {e[:, 0].max():.3f}, "
        f"right p50 {np.median(e[:, 1]):.3f} max {e[:, 1].max():.3f}"
    )
    print(
        f"safety filter: {loop.safety.counters.as_dict()}; rejected inputs: {dict(loop.rejected) or 'none'}"
    )
    if cam is not None:
        f = cam.latest()
        print(f"camera: {cam.frames} stereo frames at {width}x{height}")
        if save is not None and f is not None and f.jpeg is not None:
            save.write_bytes(f.jpeg)
            print(f"wrote {save}")


def robots() -> None:
    """List the robots found by name (STUDIO_ROBOTS_PATH's folders, then the built-in ones) and
    their action layouts."""
    from studio.robot import load_robot

    for name in list_robots():
        spec = load_robot(name)
        print(f"{name:14s} action {spec.nu:2d}  {spec.description}")


def robots_import(
    source: Annotated[str | None, tyro.conf.Positional] = None,
    name: str | None = None,
    keep: tuple[str, ...] = (),
    attach: tuple[str, ...] = (),
    site: tuple[str, ...] = (),
    faces: int | None = None,
    stand: bool = False,
    out: Path = Path("robots"),
    recipe: Path | None = None,
) -> None:
    """Import a URDF or MJCF as robots/NAME: joints not kept welded, mimic joints as coupling,
    meshes decimated, a robot.toml skeleton where there is none, checked at the end.

    Args:
        source: the URDF or MJCF file (or pkg:PACKAGE/PATH inside an installed package); with
            --recipe, imports from here instead of the recipe's source.
        name: the robot's name (its folder under --out).
        keep: regular expressions of the joints to keep (full match); the others are welded.
        attach: MJCF fragments to attach, FILE.xml@BODY.
        site: sites to add, NAME@BODY:x,y,z or NAME@BODY:x,y,z:qw,qx,qy,qz (m, body frame).
        faces: the face budget of the drawn meshes together.
        stand: put the robot on its feet on the floor under a new root body 'base'.
        out: the robots folder to write into.
        recipe: an import.toml holding these settings (robots/NAME/import.toml).
    """
    from studio.errors import RobotSpecError
    from studio.importer import DEFAULT_FACES, ImportConfig, import_robot, load_recipe

    if recipe is not None:
        cfg = load_recipe(recipe, source=source, faces=faces)
    else:
        if source is None or name is None:
            raise RobotSpecError("robots import needs SOURCE and --name (or --recipe FILE)")
        cfg = ImportConfig(
            source=source,
            name=name,
            keep=keep,
            attach=attach,
            sites=site,
            faces=faces or DEFAULT_FACES,
            out=out,
            stand=stand,
        )
    for line in import_robot(cfg).lines():
        print(line)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:2] == ["robots", "import"]:
        try:
            tyro.cli(robots_import, args=argv[2:], prog="studio robots import")
        except StudioError as e:
            print(f"studio: error: {e}", file=sys.stderr)
            return 2
        return 0
    commands: dict[str, Callable[..., None]] = {
        "serve": serve,
        "demo": demo,
        "bench": bench,
        "robots": robots,
        "replay": replay,
        "render-dataset": render_dataset,
        "correct": correct,
        "eval": eval,
        "collect": collect,
        "train": train,
    }
    try:
        tyro.extras.subcommand_cli_from_dict(
            commands, args=argv, prog="studio", description="Teleoperation studio for humanoid robots."
        )
    except StudioError as e:
        print(f"studio: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
