"""Closed-loop success of several policies side by side, from their evaluations
(``studio eval --operator CKPT --out EVAL``; one policy's seeds may be split over several folders,
pooled object by object by ``studio.evaluate.pooled``). Prints a markdown table, one row a policy, and draws a figure:
grouped bars, or a line against the labels when every label is a number (success against the
number of demonstrations, say):

    python benchmarks/compare_evals.py --rows "stereo=eval_N10_1000,eval_N10_1010" \
        "left eye=eval_N10L_1000,eval_N10L_1010" --paper "paper, stereo=pick:0.92,place:0.88" \
        --out benchmarks/ablation_can_sorting_h1.png
    python benchmarks/compare_evals.py --rows "23=eval_d23_1000,eval_d23_1010" \
        "46=eval_N10_1000,eval_N10_1010" --xlabel "demonstrations" --out demos.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

from studio.errors import StudioError, spans
from studio.evaluate import pooled
from studio.plots import plt, reference_lines


def parse_rates(text: str) -> dict[str, float]:
    """``pick:0.92,place:0.88`` -> {"pick": 0.92, "place": 0.88}."""
    out = {}
    for part in text.split(","):
        stage, _, rate = part.partition(":")
        out[stage.strip()] = float(rate)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rows", nargs="+", required=True, help="LABEL=EVAL[,EVAL...] (results.json folders)")
    ap.add_argument(
        "--paper", nargs="*", default=[], help="LABEL=STAGE:RATE[,STAGE:RATE] rows from the paper"
    )
    ap.add_argument("--xlabel", default="", help="the axis of numeric labels (a line is drawn against them)")
    ap.add_argument("--title", default="")
    ap.add_argument("--out", type=Path, help="the figure (.png); the table only when left out")
    args = ap.parse_args()

    rows: list[tuple[str, dict[str, float], str]] = []
    for spec in args.rows:
        label, _, folders = spec.partition("=")
        try:
            res = pooled([Path(f) for f in folders.split(",") if f])
        except StudioError as e:
            raise SystemExit(f"{label}: {e}") from None
        seeds = res["seeds"]
        rows.append((label, res["rates"], f"{len(seeds)} seeds ({spans(seeds)}), {res['objects']} objects"))
    paper = [(label, parse_rates(rates)) for label, _, rates in (p.partition("=") for p in args.paper)]
    stages = list(rows[0][1])
    print("| policy | " + " | ".join(stages) + " | evaluated on |")
    print("| --- | " + " | ".join("---" for _ in stages) + " | --- |")
    for label, rates, what in rows:
        print(f"| {label} | " + " | ".join(f"{100 * rates[s]:.1f} %" for s in stages) + f" | {what} |")
    for label, rates in paper:
        print(
            f"| {label} | "
            + " | ".join(f"{100 * rates[s]:.0f} %" if s in rates else "-" for s in stages)
            + " | |"
        )
    if args.out is None:
        return

    numeric = all(label.replace(".", "", 1).isdigit() for label, _, _ in rows)
    fig, ax = plt.subplots(figsize=(6.5, 4))
    if numeric:
        xs = [float(label) for label, _, _ in rows]
        for stage in stages:
            ax.plot(xs, [100 * r[stage] for _, r, _ in rows], marker="o", label=stage)
        reference_lines(
            ax, [(f"{label}: {stage}", rate) for label, rates in paper for stage, rate in rates.items()]
        )
        ax.set(xlabel=args.xlabel, xlim=(0, None))
    else:
        every = [(label, rates, False) for label, rates, _ in rows] + [(label, r, True) for label, r in paper]
        width = 0.8 / len(stages)
        for i, stage in enumerate(stages):
            xs = [j + (i - (len(stages) - 1) / 2) * width for j in range(len(every))]
            hs = [100 * r.get(stage, 0.0) for _, r, _ in every]
            bars = ax.bar(xs, hs, width, label=stage, color=f"C{i}")
            for bar, (_, r, from_paper) in zip(bars, every, strict=True):
                if from_paper:
                    bar.set_hatch("//")
                    bar.set_alpha(0.5)
                if stage in r:
                    ax.text(bar.get_x() + width / 2, bar.get_height() + 1, f"{100 * r[stage]:.0f}",
                            ha="center", fontsize=8)  # fmt: skip
        ax.set_xticks(range(len(every)), [label for label, _, _ in every], fontsize=9)
    ax.set(ylabel="success, % of objects", ylim=(0, 115), yticks=range(0, 101, 20))
    if args.title:
        ax.set_title(args.title, fontsize=10)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(loc="upper center", ncol=len(stages), frameon=False)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
