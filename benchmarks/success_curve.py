"""Closed-loop success against training minutes: the evaluations of a run's checkpoints
(``studio eval --operator RUN/step_NNNNNN.pt --out EVAL``), each placed at the wall minutes its
run's ``losses.csv`` gives for that step, one line a stage of the task. Several runs go in one
figure, each ``--run`` followed by its ``--evals``; a step's seeds may be split over several
folders (``STEP=EVAL,EVAL``), pooled object by object:

    python benchmarks/success_curve.py --run runN8 --evals 5000=eval_N8s5000_1000 \\
        10000=eval_N8_1000,eval_N8_1010 --run runN10 --evals 10000=eval_N10s10000_1000 \\
        20000=eval_N10_1000,eval_N10_1010 --out benchmarks/success_curve_can_sorting_h1.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

from studio.errors import StudioError
from studio.evaluate import pooled
from studio.plots import plt, reference_lines
from studio.policy.train import read_history


def points(run: Path, evals: list[str]) -> list[tuple[float, dict[str, float], int]]:
    """(wall minutes, rate per stage, objects) of each STEP=EVAL[,EVAL] of ``run``, by minutes."""
    seconds = {int(r["step"]): r["seconds"] for r in read_history(run / "losses.csv")}
    out = []
    for spec in evals:
        step, _, folders = spec.partition("=")
        if int(step) not in seconds:
            raise SystemExit(f"{run / 'losses.csv'} has no row for step {step}")
        try:
            res = pooled([Path(f) for f in folders.split(",") if f])
        except StudioError as e:
            raise SystemExit(f"{run.name} step {step}: {e}") from None
        out.append((seconds[int(step)] / 60, res["rates"], int(res["objects"])))
        rates = ", ".join(f"{k} {100 * v:.1f} %" for k, v in res["rates"].items())
        print(
            f"{run.name} step {step}: {seconds[int(step)] / 60:.1f} min, {rates} ({res['objects']} objects)"
        )
    return sorted(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--run", type=Path, action="append", required=True, help="a training folder (its losses.csv)"
    )
    ap.add_argument("--evals", nargs="+", action="append", required=True,
                    help="STEP=EVAL[,EVAL...] (results.json folders), after their --run")  # fmt: skip
    ap.add_argument("--out", type=Path, required=True, help="the figure (.png)")
    ap.add_argument("--paper", nargs="*", default=["pick=0.92", "place=0.88"], help="STAGE=RATE lines")
    args = ap.parse_args()
    if len(args.run) != len(args.evals):
        raise SystemExit(
            f"{len(args.run)} --run but {len(args.evals)} --evals: give each run its evaluations"
        )
    fig, ax = plt.subplots(figsize=(6.5, 4))
    styles = ["-", "--", "-.", ":"]
    sizes = set()
    for i, (run, evals) in enumerate(zip(args.run, args.evals, strict=True)):
        pts = points(run, evals)
        sizes.update(p[2] for p in pts)
        for j, stage in enumerate(pts[0][1]):
            label = stage if len(args.run) == 1 else f"{run.name}: {stage}"
            ax.plot([p[0] for p in pts], [100 * p[1][stage] for p in pts], marker="o", color=f"C{j}",
                    ls=styles[i % len(styles)], label=label)  # fmt: skip
    reference_lines(ax, [(f"paper: {s}", float(r)) for s, _, r in (p.partition("=") for p in args.paper)])
    ax.set(xlabel="training minutes (wall)", ylabel="success, % of objects", ylim=(0, 100), xlim=(0, None))
    names = ", ".join(r.name for r in args.run)
    each = "-".join(str(n) for n in sorted(sizes))
    ax.set_title(f"{names}, closed loop, {each} objects a point", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
