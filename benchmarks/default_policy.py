"""The default policy, rebuilt from nothing on this machine: scripted demonstrations of a task
on the real H1 -> the tiny ACT trained on the CPU -> ``studio eval`` on unseen seeds -> shipped
as ``robots/h1_inspire/policies/TASK.pt`` (what ``studio eval --operator default`` and the Policy
panel of a fresh ``studio serve`` take).

    python benchmarks/default_policy.py --work /work/data/act [--task can_sorting] [--episodes 46]
        [--look-lag 1.0] [--jobs 2] [--minutes 60] [--steps 20000] [--eval-episodes 20] [--ship]

The same recipe runs on every task of the robot (``--task can_insertion``, ``--task unloading``);
the summary gives each of the task's stages its success rate.

Every stage resumes: collections go on after their last complete episode (``--jobs`` of them
side by side, seeds 0.. and 500.., ...), training resumes its ``last.pt`` (``--minutes`` is the
budget of this call), an evaluation already written is read back. ``--ship`` copies the trained
policy, without its optimiser state, into the robot's folder. The recipe's reasons are in
benchmarks/RESULTS.md ("ACT on the real H1").
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]
PAPER = {"can_sorting": {"pick": 0.92, "place": 0.88}}  # the paper's Table 2, H1 can sorting
ROBOT = "h1_inspire"


def _studio(*args: str, log: Path | None = None) -> subprocess.Popen[bytes]:
    cmd = [sys.executable, "-m", "studio.cli", *args]
    print("$ studio " + " ".join(args), flush=True)
    out = open(log, "ab") if log is not None else None  # noqa: SIM115 (the child holds it)
    return subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT if out else None, cwd=ROOT)


def _all(procs: list[subprocess.Popen[bytes]]) -> None:
    codes = [p.wait() for p in procs]
    if any(codes):
        sys.exit(f"a step failed (exit codes {codes}); see the logs beside the work folder")


def collect(work: Path, task: str, episodes: int, jobs: int, fps: int, look_lag: float) -> list[Path]:
    parts = [work / f"demos_{j}" for j in range(jobs)]
    each = -(-episodes // jobs)
    _all(
        [
            _studio(
                "collect", "--task", task, "--robot", ROBOT, "--episodes", str(each),
                "--seed", str(500 * j), "--fps", str(fps), "--dataset", str(p),
                *(["--look-lag", str(look_lag)] if look_lag else []),
                log=work / f"collect_{j}.log",
            )
            for j, p in enumerate(parts)
        ]
    )  # fmt: skip
    return parts


def train(work: Path, parts: list[Path], args: argparse.Namespace) -> Path:
    run = work / "policy"
    _all(
        [
            _studio(
                "train", "--dataset", *map(str, parts), "--out", str(run), "--config", "tiny",
                "--chunk", str(args.chunk), "--batch", str(args.batch), "--lr", "1e-3",
                "--lr-schedule", "cosine", "--no-augment", "--steps", str(args.steps),
                "--minutes", str(args.minutes), "--threads", str(args.threads),
                "--save-every", "500", "--keep-every", "2500", "--val-episodes", "2",
                "--device", "cpu", *(["--resume"] if (run / "last.pt").exists() else []),
            )
        ]
    )  # fmt: skip
    return run / "last.pt"


def evaluate(
    work: Path, task: str, checkpoint: Path, episodes: int, seed: int, jobs: int
) -> dict[str, object]:
    """``episodes`` unseen seeds from ``seed``, in ``jobs`` processes; their per-episode results
    put together."""
    each = -(-episodes // jobs)
    outs, procs = [], []
    for j in range(jobs):
        n = min(each, episodes - j * each)
        out = work / f"eval_{seed + j * each}_{n}"
        outs.append(out)
        if n > 0 and not (out / "results.json").exists():
            procs.append(
                _studio(
                    "eval", "--task", task, "--robot", ROBOT, "--episodes", str(n),
                    "--seed", str(seed + j * each), "--operator", str(checkpoint), "--out", str(out),
                    log=work / f"{out.name}.log",
                )
            )  # fmt: skip
    _all(procs)
    per = [
        e
        for o in outs
        if (o / "results.json").exists()
        for e in json.loads((o / "results.json").read_text())["per_episode"]
    ]
    objs = [r for e in per for r in e["objects"]]
    stages = list(objs[0]["stages"]) if objs else []
    return {
        "episodes": len(per),
        "objects": len(objs),
        "rates": {s: sum(bool(r["stages"][s]) for r in objs) / len(objs) for s in stages},
    }


def ship(checkpoint: Path, task: str) -> Path:
    import torch

    from studio.policy.checkpoint import read_checkpoint
    from studio.policy.files import SHIPPED_DIR

    payload = read_checkpoint(checkpoint)
    payload.pop("path", None)
    payload["optimizer"] = None  # half the file, and nothing a rollout needs
    dst = ROOT / "robots" / ROBOT / SHIPPED_DIR / f"{task}.pt"
    dst.parent.mkdir(parents=True, exist_ok=True)
    torch.save(payload, dst)
    print(f"shipped {checkpoint} as {dst} ({dst.stat().st_size / 1e6:.1f} MB)")
    return dst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--work", type=Path, required=True, help="where the datasets, the run and the evaluations go"
    )
    ap.add_argument("--task", default="can_sorting", help="a task under scenes/ the H1 can do")
    ap.add_argument("--episodes", type=int, default=46, help="scripted demonstrations")
    ap.add_argument(
        "--look-lag",
        type=float,
        default=1.0,
        help="s: the demonstrator's gaze trails each new object (0: it looks at once, and the "
        "policy learns the turned view as a shortcut; RESULTS, eighth and ninth sessions)",
    )
    ap.add_argument("--jobs", type=int, default=2, help="collections and evaluations side by side")
    ap.add_argument("--fps", type=int, default=20, help="recorded frames a second: the policy's rate")
    ap.add_argument("--steps", type=int, default=20000, help="optimiser steps (the cosine schedule's end)")
    ap.add_argument("--minutes", type=float, default=60.0, help="training time this call")
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--chunk", type=int, default=30, help="actions a prediction (1.5 s at 20 fps)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--eval-episodes", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1000, help="the first evaluation seed (unseen in collection)")
    ap.add_argument(
        "--ship", action="store_true", help="copy the trained policy into robots/h1_inspire/policies/"
    )
    args = ap.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    parts = collect(args.work, args.task, args.episodes, args.jobs, args.fps, args.look_lag)
    t1 = time.time()
    checkpoint = train(args.work, parts, args)
    t2 = time.time()
    result = evaluate(args.work, args.task, checkpoint, args.eval_episodes, args.seed, args.jobs)
    summary = {
        "task": args.task,
        "datasets": [str(p) for p in parts],
        "seconds": {"collect": round(t1 - t0), "train": round(t2 - t1), "eval": round(time.time() - t2)},
        **result,
        "paper": PAPER.get(args.task),
    }
    print(json.dumps(summary, indent=2))
    (args.work / "summary.json").write_text(json.dumps(summary, indent=2))
    if args.ship:
        ship(checkpoint, args.task)


if __name__ == "__main__":
    main()
