"""Held-out L1 of training runs against wall minutes and against steps, one line a run, from
each run's ``losses.csv`` (what ``studio train --val-episodes N`` writes):

    python benchmarks/learning_curves.py --runs stereo=ins/policy left=ins/policy_left \
        resnet18=ins/policy_resnet18 --out benchmarks/learning_curves_can_insertion.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

from studio.plots import plt
from studio.policy.train import read_history


def held_out(run: Path) -> tuple[list[float], list[float], list[float]]:
    """(steps, minutes, held-out L1) of the rows of the run's history that have one."""
    rows = [r for r in read_history(run / "losses.csv") if "val_l1" in r]
    if not rows:
        raise SystemExit(f"{run / 'losses.csv'} has no held-out L1 (train with --val-episodes N)")
    return [r["step"] for r in rows], [r["seconds"] / 60 for r in rows], [r["val_l1"] for r in rows]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", nargs="+", required=True, help="NAME=RUN_FOLDER, one a line of the plot")
    ap.add_argument("--out", type=Path, required=True, help="the figure (.png)")
    ap.add_argument("--title", default="held-out L1")
    args = ap.parse_args()
    fig, (by_time, by_step) = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for spec in args.runs:
        name, _, folder = spec.partition("=")
        steps, minutes, l1 = held_out(Path(folder))
        by_time.plot(minutes, l1, marker=".", label=name)
        by_step.plot(steps, l1, marker=".", label=name)
        print(f"{name}: {steps[-1]:.0f} steps, {minutes[-1]:.1f} min, held-out L1 {l1[-1]:.4f}")
    by_time.set(xlabel="training minutes (wall)", ylabel="held-out L1 (normalised)", yscale="log")
    by_step.set(xlabel="optimiser steps")
    for ax in (by_time, by_step):
        ax.grid(True, alpha=0.3)
    by_step.legend()
    fig.suptitle(args.title)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    plt.close(fig)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
