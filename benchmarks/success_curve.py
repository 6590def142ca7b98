"""Closed-loop success against training minutes: the evaluations of one run's checkpoints
(``studio eval --operator RUN/step_NNNNNN.pt --out EVAL``), each placed at the wall minutes its
run's ``losses.csv`` gives for that step, one line a stage of the task:

    python benchmarks/success_curve.py --run runN8 --evals 5000=eval_N8s5000_1000 \
        7500=eval_N8s7500_1000 10000=eval_N8_1000 --out benchmarks/success_curve_can_sorting_h1.png
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from studio.plots import plt
from studio.policy.train import read_history


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", type=Path, required=True, help="the training folder (its losses.csv)")
    ap.add_argument("--evals", nargs="+", required=True, help="STEP=EVAL_FOLDER (its results.json)")
    ap.add_argument("--out", type=Path, required=True, help="the figure (.png)")
    ap.add_argument("--paper", nargs="*", default=["pick=0.92", "place=0.88"], help="STAGE=RATE lines")
    args = ap.parse_args()
    seconds = {int(r["step"]): r["seconds"] for r in read_history(args.run / "losses.csv")}
    points: list[tuple[float, dict[str, float], int]] = []
    for spec in args.evals:
        step, _, folder = spec.partition("=")
        if int(step) not in seconds:
            raise SystemExit(f"{args.run / 'losses.csv'} has no row for step {step}")
        res = json.loads((Path(folder) / "results.json").read_text())
        points.append((seconds[int(step)] / 60, res["rates"], int(res["objects"])))
        rates = ", ".join(f"{k} {100 * v:.0f} %" for k, v in res["rates"].items())
        print(f"step {step}: {seconds[int(step)] / 60:.1f} min, {rates} ({res['objects']} objects)")
    points.sort()
    fig, ax = plt.subplots(figsize=(6, 4))
    for stage in points[0][1]:
        ax.plot([p[0] for p in points], [100 * p[1][stage] for p in points], marker="o", label=stage)
    for spec in args.paper:
        stage, _, rate = spec.partition("=")
        ax.axhline(100 * float(rate), ls=":", lw=1, color="grey")
        ax.text(0.01, 100 * float(rate) + 1, f"paper: {stage}", fontsize=8, color="grey",
                transform=ax.get_yaxis_transform())  # fmt: skip
    ax.set(xlabel="training minutes (wall)", ylabel="success, % of objects", ylim=(0, 100), xlim=(0, None))
    ax.set_title(f"{args.run.name}, closed loop, {points[0][2]} objects a point", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
