"""The figures the studio writes as files, drawn with matplotlib: a policy's loss curve and the
pick heatmap. Off-screen (the Agg canvas): no display is needed, and nothing here opens a window.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only, before pyplot is imported anywhere
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LinearSegmentedColormap

#: red (0) through yellow to green (1): how well a cell of the heatmap went
RATE_COLOURS = LinearSegmentedColormap.from_list(
    "rate", [(0.86, 0.24, 0.24), (0.92, 0.8, 0.2), (0.24, 0.75, 0.3)]
)


def reference_lines(ax: Any, lines: list[tuple[str, float]]) -> None:
    """Dotted grey lines across ``ax`` at each (label, success rate 0..1), labelled at the left:
    a paper's figures beside ours."""
    for label, rate in lines:
        ax.axhline(100 * rate, ls=":", lw=1, color="grey")
        ax.text(0.01, 100 * rate + 1, label, fontsize=8, color="grey", transform=ax.get_yaxis_transform())


def save_losses(history: list[dict[str, float]], path: Path) -> None:
    """The loss curve of a training run (log scale: the total, L1 + KL, the L1 part and, where
    measured, the held-out L1) against the step, as a PNG."""
    fig, ax = plt.subplots(figsize=(7.2, 4.2), dpi=100, layout="constrained")
    try:
        if history:
            steps = [h["step"] for h in history]
            ax.plot(steps, [max(h["loss"], 1e-6) for h in history], label="loss (L1 + KL)", color="tab:blue")
            ax.plot(steps, [max(h["l1"], 1e-6) for h in history], label="L1", color="tab:green")
            val = [h for h in history if "val_l1" in h]
            if val:
                ax.plot(
                    [h["step"] for h in val],
                    [max(h["val_l1"], 1e-6) for h in val],
                    label="held-out L1",
                    color="tab:red",
                    marker="o",
                    markersize=3,
                )
            ax.set_yscale("log")
            ax.legend(loc="upper right")
        ax.set_xlabel("step")
        ax.set_ylabel("loss")
        ax.grid(True, which="major", alpha=0.3)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path)
    finally:
        plt.close(fig)


def heatmap_grid(result: dict[str, Any]) -> np.ndarray:
    """A heatmap's rates as drawn, a top view with the robot's forward (+x) up and its left (+y)
    to the left: ``grid[i, j]`` is the cell i rows from the top (far first), j from the left."""
    rates = np.asarray(result["rates"], float)  # [row along x][col along y], both from the low end
    return rates[::-1, ::-1]


def save_heatmap(result: dict[str, Any], path: Path) -> None:
    """The pick heatmap (:mod:`studio.heatmap`) as a PNG: each cell's rate and trial count, the
    axes in cm of the world (x forward from the robot, y to its left)."""
    grid = heatmap_grid(result)
    n, per = result["cells"], result["trials_per_cell"]
    xe, ye = 100 * np.asarray(result["x_edges_m"]), 100 * np.asarray(result["y_edges_m"])
    fig, ax = plt.subplots(figsize=(6.4, 6.0), dpi=100, layout="constrained")
    try:
        # extent: left edge is the largest y, top edge the largest x
        ax.imshow(
            grid,
            cmap=RATE_COLOURS,
            vmin=0.0,
            vmax=1.0,
            extent=(ye[-1], ye[0], xe[0], xe[-1]),
            aspect="equal",
        )
        # the cells' borders, so that cells of the same rate still read as cells
        ax.hlines(xe[1:-1], ye[-1], ye[0], colors="white", linewidths=1.5)
        ax.vlines(ye[1:-1], xe[0], xe[-1], colors="white", linewidths=1.5)
        for i in range(n):
            for j in range(n):
                cy = (ye[n - j] + ye[n - 1 - j]) / 2  # column j from the left: large y first
                cx = (xe[n - i] + xe[n - 1 - i]) / 2  # row i from the top: large x first
                rate = float(grid[i, j])
                h = xe[1] - xe[0]
                ax.text(
                    cy,
                    cx + 0.1 * h,
                    f"{100 * rate:.0f}%",
                    ha="center",
                    va="center",
                    fontsize=14,
                    weight="bold",
                )
                ax.text(cy, cx - 0.22 * h, f"{round(rate * per)}/{per}", ha="center", va="center", fontsize=9)
        ax.set_xticks(ye)
        ax.set_yticks(xe)
        ax.set_xlabel("y (cm, the robot's left +)")
        ax.set_ylabel("x (cm, forward from the robot)")
        place = f", place {100 * result['place']:.0f} %" if result.get("place") is not None else ""
        ax.set_title(
            f"{result['task']} on {result['robot']}: pick success ({per} trials a cell)\n"
            f"overall pick {100 * result['pick']:.0f} %{place}, seed {result['seed']}",
            fontsize=11,
        )
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path)
    finally:
        plt.close(fig)
