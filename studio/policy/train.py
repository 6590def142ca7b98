"""Training ACT on a studio dataset: ``studio train --dataset D``.

AdamW (the backbone at its own learning rate), the paper's augmentations, a progress line with
the loss, checkpoints (``last.pt`` every ``save_every`` steps and at the end, each holding the
configuration, normalisation and optimiser so that ``--resume`` continues exactly), the loss
history as ``losses.csv`` and a ``loss.png`` plot. Several GPUs: launch with PyTorch's own
``torchrun --nproc_per_node N -m studio.cli train ...``; each process then draws its own
batches, gradients are averaged by DistributedDataParallel, and rank 0 writes the files.
"""

from __future__ import annotations

import csv
import math
import os
import shutil
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np
import torch
import torch.distributed as dist
from tqdm import tqdm

from studio.dataset import LeRobotDataset
from studio.errors import spans
from studio.plots import save_losses
from studio.policy.act import ACT
from studio.policy.augment import Augment
from studio.policy.checkpoint import read_checkpoint, save_checkpoint
from studio.policy.config import PolicyConfig, PolicyError
from studio.policy.data import ChunkDataset


@dataclass(frozen=True)
class TrainConfig:
    """dataset: the LeRobot v3 dataset, or several of the same robot and rate (their episodes
    are numbered in the order given). out: where checkpoints and plots go. steps: optimiser
    steps in all. save_every: steps between checkpoints. seed: batches and initialisation.
    device: ``cpu``, ``cuda`` or ``auto``. resume: continue from ``out/last.pt``. episodes: a
    subset of the dataset's episodes (all by default). threads: torch CPU threads (0: torch's
    default). minutes: stop (and checkpoint) once this much training time has passed, even
    before ``steps``. stride: recorded frames between the policy's steps (it then runs at the
    dataset's fps / stride). val_episodes: the last this many episodes are held out, and the
    policy's open-loop L1 on them (``val_l1``, normalised units, no latent: as it runs) is
    written to the history every ``save_every`` steps. keep_every: a copy of the checkpoint
    every this many steps (``step_NNNNNN.pt``), to evaluate the policy along its training.
    init: start from this checkpoint's weights and normalisation (fine-tuning, with a fresh
    optimiser and schedule); the policy's architecture must be the checkpoint's. state_drop:
    joints left out of the state input, by name or by the robot's group (``neck``,
    ``left_hand``); they become the policy's ``state_drop`` indices (a resumed run keeps its
    own)."""

    dataset: Path | tuple[Path, ...]
    out: Path
    steps: int = 2000
    save_every: int = 500
    seed: int = 0
    device: str = "auto"
    resume: bool = False
    episodes: tuple[int, ...] | None = None
    threads: int = 0
    minutes: float | None = None
    stride: int = 1
    val_episodes: int = 0
    keep_every: int | None = None
    init: Path | None = None
    state_drop: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.init is not None and self.resume:
            raise PolicyError(
                "give --init (fine-tune from a checkpoint) or --resume (continue OUT), not both"
            )
        if self.steps < 1 or self.save_every < 1:
            raise PolicyError("steps and save_every must be at least 1")
        if self.stride < 1:
            raise PolicyError("stride must be at least 1")
        if self.val_episodes < 0 or (self.keep_every is not None and self.keep_every < 1):
            raise PolicyError("val_episodes must be at least 0, keep_every at least 1")

    @property
    def datasets(self) -> tuple[Path, ...]:
        return self.dataset if isinstance(self.dataset, tuple) else (self.dataset,)


@dataclass(frozen=True)
class Progress:
    step: int
    steps: int
    loss: float
    l1: float
    kl: float
    seconds: float


def arm_mask(robot: str | None, names: list[str]) -> np.ndarray:
    """1 for the robot's arm joints among the state's ``names``, 0 for the rest."""
    from studio.robot import load_robot

    if robot is None:
        raise PolicyError("state_noise_on arms: the dataset does not say which robot it holds")
    arms = {j for a in load_robot(robot).arms for j in a.joints}
    if not arms & set(names):
        raise PolicyError(f"state_noise_on arms: none of robot {robot}'s arm joints is in the state")
    return np.array([n in arms for n in names], dtype=np.float32)


def drop_indices(robot: str | None, names: list[str], drop: tuple[str, ...]) -> tuple[int, ...]:
    """The state indices of ``drop``: joint names among ``names``, or groups of the robot's."""
    from studio.robot import load_robot

    out: list[int] = []
    spec = None
    for item in drop:
        if item in names:
            out.append(names.index(item))
            continue
        if spec is None:
            if robot is None:
                raise PolicyError(f"state_drop {item!r}: not a joint, and the dataset does not say its robot")
            spec = load_robot(robot)
        if item not in spec.groups:
            raise PolicyError(
                f"state_drop {item!r} is neither a joint of the state nor a group of robot {robot} "
                f"(groups: {', '.join(spec.groups)})"
            )
        if names != list(spec.action_names):
            raise PolicyError(
                f"state_drop {item!r}: the dataset's state is not robot {robot}'s action layout"
            )
        out.extend(int(i) for i in spec.indices(item))
    return tuple(sorted(set(out)))


def _check_layout(path: Path, payload: dict[str, Any], data: ChunkDataset, advice: str) -> None:
    """Refuse a checkpoint trained on another action layout than the dataset's."""
    trained = list(payload["meta"].get("action_names") or [])
    if trained and trained != data.action_names:
        raise PolicyError(
            f"{path} was trained on robot {payload['meta'].get('robot')!r} ({len(trained)} "
            f"actions); {data.dataset.root} holds robot {data.dataset.recorded_robot!r} "
            f"({len(data.action_names)} actions): {advice}"
        )


def _start_from(model: ACT, path: Path, data: ChunkDataset) -> None:
    """Load ``path``'s weights and normalisation into ``model`` (--init)."""
    init = read_checkpoint(path)
    _check_layout(path, init, data, "fine-tune on its own robot's data")
    try:
        model.load_state_dict(init["model"], strict=True)
    except RuntimeError as e:
        first = str(e).splitlines()[1:2] or [str(e)]
        raise PolicyError(
            f"{path} has another architecture than the one asked for ({first[0].strip()}): give the "
            f"settings it was trained with: {init['config']}"
        ) from e


def lr_factor(schedule: str, step: int, steps: int) -> float:
    """The learning rates' multiplier for optimiser step ``step`` (0-based) of ``steps``:
    1 throughout for ``constant``; ``cosine`` falls from 1 (step 0) to 0 (step ``steps``)."""
    if schedule == "constant":
        return 1.0
    if schedule == "cosine":
        return 0.5 * (1.0 + math.cos(math.pi * min(max(step, 0), steps) / steps))
    raise PolicyError(f"unknown lr_schedule {schedule!r}")


def _device(name: str) -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name.startswith("cuda") and not torch.cuda.is_available():
        raise PolicyError("device cuda asked for, but torch sees no GPU")
    return torch.device(name)


#: the columns of losses.csv; ``val_l1`` only on the rows where the held-out set was measured
HISTORY_FIELDS = ["step", "loss", "l1", "kl", "seconds", "val_l1"]


def read_history(path: Path) -> list[dict[str, float]]:
    """losses.csv as rows of floats (a column a row lacks, as ``val_l1`` mostly, is left out)."""
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items() if v not in ("", None)} for row in csv.DictReader(f)]


def _write_history(history: list[dict[str, float]], out: Path, plot: bool = True) -> None:
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / "losses.csv.partial"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=HISTORY_FIELDS)
        w.writeheader()
        w.writerows(history)
    os.replace(tmp, out / "losses.csv")  # a reader (the policy panel) never sees half a file
    if plot:
        save_losses(history, out / "loss.png")


class ProgressBar:
    """Training progress on the terminal (tqdm): steps done, the last loss, steps a second and
    the time left. Call it with each :class:`Progress`; ``close`` when training is over."""

    def __init__(self) -> None:
        self._bar: tqdm[Any] | None = None

    def __call__(self, p: Progress) -> None:
        if self._bar is None:
            self._bar = tqdm(total=p.steps, initial=p.step, desc="train", unit="step", dynamic_ncols=True)
        else:
            self._bar.update(p.step - self._bar.n)
        self._bar.set_postfix(loss=f"{p.loss:.4f}", l1=f"{p.l1:.4f}", kl=f"{p.kl:.2g}", refresh=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def train(
    policy: PolicyConfig,
    cfg: TrainConfig,
    on_progress: Callable[[Progress], None] | Literal["bar"] | None = "bar",
    log_every: int = 10,
) -> dict[str, Any]:
    """Train (or resume) and return a summary (steps, final loss, checkpoint path, seconds).
    ``on_progress``: called with each logged step's :class:`Progress`; "bar": a progress bar on
    the terminal (the first process of a distributed run only); None: quiet."""
    distributed = int(os.environ.get("WORLD_SIZE", "1")) > 1
    rank = 0
    device = _device(cfg.device)
    if distributed:
        if device.type == "cuda":
            local = int(os.environ.get("LOCAL_RANK", "0"))
            torch.cuda.set_device(local)
            device = torch.device("cuda", local)
        dist.init_process_group("nccl" if device.type == "cuda" else "gloo")
        rank = dist.get_rank()
    if on_progress == "bar":
        on_progress = ProgressBar() if rank == 0 else None
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    out = cfg.out
    ckpt_path = out / "last.pt"
    payload: dict[str, Any] | None = None
    if cfg.resume:
        if not ckpt_path.exists():
            raise PolicyError(f"nothing to resume: {ckpt_path} does not exist")
        payload = read_checkpoint(ckpt_path)
        policy = PolicyConfig.from_dict(payload["config"])
    elif ckpt_path.exists():
        raise PolicyError(f"{ckpt_path} exists: pass --resume to continue it, or another --out")
    stride = cfg.stride
    if payload is not None:  # a resumed run keeps the rate it was started at
        stride = int(payload["meta"].get("stride", 1))
    episodes = list(cfg.episodes) if cfg.episodes is not None else None
    val: ChunkDataset | None = None
    if cfg.val_episodes:
        if episodes is None:
            episodes = list(range(sum(LeRobotDataset(d).num_episodes for d in cfg.datasets)))
        if cfg.val_episodes >= len(episodes):
            raise PolicyError(
                f"{cfg.val_episodes} held-out episodes leave none of {len(episodes)} to train on"
            )
        episodes, held = episodes[: -cfg.val_episodes], episodes[-cfg.val_episodes :]
        val = ChunkDataset(cfg.datasets, policy, held, stride=stride)
    data = ChunkDataset(cfg.datasets, policy, episodes, stride=stride)
    if payload is not None:
        _check_layout(ckpt_path, payload, data, "resume on its own dataset, or train anew")
        was = payload["meta"].get("episode_ids")  # older checkpoints do not say
        if was is not None and list(was) != data.ids:
            raise PolicyError(
                f"{ckpt_path} trained on episodes {spans(was)}, not {spans(data.ids)}: resume with "
                "the --episodes and --val-episodes it was started with, or train anew"
            )
    elif cfg.state_drop:
        drop = drop_indices(data.dataset.recorded_robot, data.action_names, cfg.state_drop)
        policy = replace(policy, state_drop=drop)
    torch.manual_seed(cfg.seed)
    model = ACT(policy, data.n_joints, load_weights=payload is None).to(device)
    if policy.state_noise_on == "arms":
        model.noise_mask.copy_(torch.as_tensor(arm_mask(data.dataset.recorded_robot, data.action_names)))
    if payload is None and cfg.init is not None:
        _start_from(model, cfg.init, data)
    elif payload is None:
        model.set_stats(*data.stats())
    else:
        model.load_state_dict(payload["model"], strict=True)
        if int(payload["n_joints"]) != data.n_joints:
            raise PolicyError("the dataset's robot differs from the checkpoint's")
    optim = torch.optim.AdamW(model.param_groups(), lr=policy.lr, weight_decay=policy.weight_decay)
    step, history = 0, []
    if payload is not None:
        if payload.get("optimizer") is not None:
            optim.load_state_dict(payload["optimizer"])
        step = int(payload["step"])
        history = list(payload["meta"].get("history", []))
    net: torch.nn.Module = model
    if distributed:
        net = torch.nn.parallel.DistributedDataParallel(
            model, device_ids=[device.index] if device.type == "cuda" else None
        )
    info = data.dataset.info
    studio_info = info.get("studio", {})
    dropped = [data.action_names[i] for i in policy.state_drop]
    meta: dict[str, Any] = {
        "robot": studio_info.get("robot") or info.get("robot_type"),
        "scene": studio_info.get("scene"),
        "action_names": data.action_names,
        "fps": data.fps,
        "stride": data.stride,
        "control_rate": studio_info.get("control_rate"),
        "recorded_hw": list(data.image_hw),
        "dataset": [str(d) for d in cfg.datasets] if len(cfg.datasets) > 1 else str(cfg.datasets[0]),
        "episodes": len(data.episodes),
        "episode_ids": data.ids,
        "val_episodes": cfg.val_episodes,
        "frames": len(data),
        "state_dropped": dropped,
    }
    rng = np.random.default_rng(cfg.seed + 1000 * rank + step)
    gen = torch.Generator().manual_seed(cfg.seed + 1000 * rank + step)
    aug = Augment() if policy.augment else None
    t_start = time.perf_counter()
    seconds0 = history[-1]["seconds"] if history else 0.0
    first = step
    model.train()
    deadline = None if cfg.minutes is None else time.perf_counter() + 60.0 * cfg.minutes
    base_lrs = [policy.lr, policy.lr_backbone][: len(optim.param_groups)]  # the config's, not a decayed one
    while step < cfg.steps:
        f = lr_factor(policy.lr_schedule, step, cfg.steps)
        for g, lr in zip(optim.param_groups, base_lrs, strict=True):
            g["lr"] = lr * f
        b = data.batch(rng.integers(0, len(data), size=policy.batch), rng)
        images = aug(b["images"], gen) if aug is not None else b["images"]
        loss, parts = _loss(net, model, b, images, device)
        optim.zero_grad(set_to_none=True)
        loss.backward()
        optim.step()
        step += 1
        elapsed = seconds0 + time.perf_counter() - t_start
        last = step == cfg.steps or (deadline is not None and time.perf_counter() >= deadline)
        saving = step % cfg.save_every == 0 or last
        if step % log_every == 0 or saving or step == first + 1:
            history.append({"step": step, **parts, "seconds": round(elapsed, 2)})
            if rank == 0:
                _write_history(history, out, plot=False)
                if on_progress is not None:
                    on_progress(Progress(step, cfg.steps, parts["loss"], parts["l1"], parts["kl"], elapsed))
        if rank == 0 and saving:
            if val is not None:
                history[-1]["val_l1"] = held_out_l1(model, val, device)  # this step's row (logged above)
                model.train()
            save_checkpoint(ckpt_path, model, {**meta, "history": history}, optim, step)
            if cfg.keep_every is not None and step % cfg.keep_every == 0:
                shutil.copyfile(ckpt_path, out / f"step_{step:06d}.pt")
            _write_history(history, out)
        if last:
            break
    if isinstance(on_progress, ProgressBar):
        on_progress.close()
    if distributed:
        dist.destroy_process_group()
    return {
        "steps": step,
        "loss": history[-1]["loss"] if history else float("nan"),
        "checkpoint": str(ckpt_path),
        "seconds": history[-1]["seconds"] if history else 0.0,
        "frames": len(data),
        "state_dropped": dropped,
    }


def _loss(
    net: torch.nn.Module, model: ACT, b: dict[str, torch.Tensor], images: torch.Tensor, device: torch.device
) -> tuple[torch.Tensor, dict[str, float]]:
    """The batch's loss; the forward goes through ``net`` (under DDP, the wrapper that
    synchronises gradients)."""
    s, a, pad = b["state"].to(device), b["actions"].to(device), b["is_pad"].to(device)
    pred, mu, logvar = net(s, images.to(device), a, pad)
    return model.loss_terms(pred, mu, logvar, a, pad)


def held_out_l1(
    model: ACT, val: ChunkDataset, device: torch.device, frames: int = 256, batch: int = 32
) -> float:
    """The policy's L1 (normalised units, padding left out) on up to ``frames`` frames spread
    evenly over the held-out episodes, predicted as a rollout predicts: no latent, no
    augmentation. The same frames every time, so that values along a run compare."""
    model.eval()
    idx = np.linspace(0, len(val) - 1, min(frames, len(val))).round().astype(int)
    total, count = 0.0, 0.0
    with torch.no_grad():
        for i in range(0, len(idx), batch):
            b = val.batch(idx[i : i + batch])
            pred, _, _ = model(b["state"].to(device), b["images"].to(device))
            err, n = model.l1_sum(pred, b["actions"].to(device), b["is_pad"].to(device))
            total += float(err)
            count += float(n)
    return round(total / max(count, 1.0), 6)


class TrainingJob:
    """``studio train`` in a child process (the policy panel's Train button): the studio keeps
    its loop to itself, and the loss is read back from the run's ``losses.csv`` as it grows."""

    def __init__(
        self, dataset: Path, out: Path, steps: int, config: str = "tiny", device: str = "auto"
    ) -> None:
        import subprocess

        if not (dataset / "meta" / "info.json").exists():
            raise PolicyError(f"no dataset at {dataset} to train on (record some episodes first)")
        self.dataset, self.out, self.steps = dataset, out, steps
        out.mkdir(parents=True, exist_ok=True)
        self.log = open(out / "train.log", "wb")  # noqa: SIM115 (closed in poll/stop)
        cmd = [
            sys.executable,
            "-m",
            "studio.cli",
            "train",
            "--dataset",
            str(dataset),
            "--out",
            str(out),
            "--config",
            config,
            "--steps",
            str(steps),
            "--save-every",
            str(max(1, min(500, steps // 4))),
            "--device",
            device,
        ]
        preexec = (lambda: os.nice(10)) if hasattr(os, "nice") else None
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT, preexec_fn=preexec)
        self.started = time.time()

    @property
    def running(self) -> bool:
        return self.proc.poll() is None

    def history(self) -> list[dict[str, float]]:
        return read_history(self.out / "losses.csv")

    def status(self) -> dict[str, Any]:
        code = self.proc.poll()
        tail = ""
        if code not in (None, 0):
            tail = (self.out / "train.log").read_text(errors="replace")[-400:]
        h = self.history()
        return {
            "running": code is None,
            "exit_code": code,
            "out": str(self.out),
            "steps": self.steps,
            "step": int(h[-1]["step"]) if h else 0,
            "loss": h[-1]["loss"] if h else None,
            "error": tail.strip().splitlines()[-1] if tail.strip() else None,
        }

    def stop(self) -> None:
        if self.running:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except Exception:
                self.proc.kill()
        self.log.close()
