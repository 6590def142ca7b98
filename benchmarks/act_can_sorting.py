"""End to end on this machine: scripted can-sorting demonstrations on H1 -> a tiny (or small)
ACT trained on the CPU within a time budget -> ``studio eval`` with the trained policy over
seeded episodes, beside the paper's table (H1 can sorting: pick 92 %, place 88 %).

    python benchmarks/act_can_sorting.py --dataset /tmp/cs20 [--episodes 20] [--minutes 60]
        [--steps 20000] [--stride 3] [--chunk 30] [--eval-episodes 20] [--out /tmp/act_cs]

A dataset that does not exist yet is collected first (``studio collect``, the scripted operator
through the whole stack); one that exists is used as it is.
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

PAPER = {"pick": 0.92, "place": 0.88}


def _studio(*args: str) -> None:
    cmd = [sys.executable, "-m", "studio.cli", *args]
    print("$ studio " + " ".join(args), flush=True)
    subprocess.run(cmd, check=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--dataset", type=Path, required=True)
    ap.add_argument(
        "--episodes", type=int, default=20, help="demonstrations to collect if the dataset is new"
    )
    ap.add_argument("--out", type=Path, default=Path("/tmp/act_cs"))
    ap.add_argument("--config", default="tiny")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--minutes", type=float, default=60.0)
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--stride", type=int, default=1, help="recorded frames between policy steps")
    ap.add_argument("--chunk", type=int, default=None)
    ap.add_argument("--eval-episodes", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1000, help="evaluation seeds (unseen in collection)")
    args = ap.parse_args()
    t0 = time.time()
    if not (args.dataset / "meta" / "info.json").exists():
        _studio(
            "collect",
            "--task",
            "can_sorting",
            "--robot",
            "h1_inspire",
            "--episodes",
            str(args.episodes),
            "--seed",
            "0",
            "--dataset",
            str(args.dataset),
        )
    t_collect = time.time() - t0
    run = args.out / "policy"
    if not (run / "last.pt").exists():
        _studio(
            "train",
            "--dataset",
            str(args.dataset),
            "--out",
            str(run),
            "--config",
            args.config,
            "--steps",
            str(args.steps),
            "--minutes",
            str(args.minutes),
            "--batch",
            str(args.batch),
            "--stride",
            str(args.stride),
            *(["--chunk", str(args.chunk)] if args.chunk else []),
            "--device",
            "cpu",
        )
    t_train = time.time() - t0 - t_collect
    _studio(
        "eval",
        "--task",
        "can_sorting",
        "--robot",
        "h1_inspire",
        "--episodes",
        str(args.eval_episodes),
        "--seed",
        str(args.seed),
        "--operator",
        str(run / "last.pt"),
        "--out",
        str(args.out / "eval"),
    )
    t_eval = time.time() - t0 - t_collect - t_train
    res = json.loads((args.out / "eval" / "results.json").read_text())
    summary = {
        "dataset": str(args.dataset),
        "collect_s": round(t_collect),
        "train_s": round(t_train),
        "eval_s": round(t_eval),
        "rates": res["rates"],
        "paper": PAPER,
        "objects": res["objects"],
    }
    print(json.dumps(summary, indent=2))
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
