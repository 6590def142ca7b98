"""Pick success over where the object appears: the paper's generalisation heatmap.

The task's spawn rectangle is cut into ``cells x cells`` cells (can sorting: 12 x 12 cm, 4 x 4
cells of 3 cm). Each trial is a one-object episode with the object at a seeded random point
inside its cell, the scripted operator working through the whole stack; a cell's figure is its
trials' pick success rate. Colours alternate between trials (and cells) so that both hands get
as many trials.

Drawn as a top view with the robot's forward direction (+x) up and its left (+y) to the left,
as the robot sees the table.
"""

from __future__ import annotations

import json
import sys
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any, TextIO

import numpy as np
from tqdm import tqdm

from studio.errors import StudioError
from studio.evaluate import run_episode
from studio.plots import save_heatmap
from studio.robot import load_robot
from studio.tasks import TaskSpec, load_task


@dataclass(frozen=True)
class Trial:
    """One trial: cell (row along x, col along y, both from the low end), its index in the
    cell, the object's kind, where it appears (m, world) and the episode's seed."""

    row: int
    col: int
    k: int
    kind: str
    x: float
    y: float
    seed: int


def cell_edges(spec: TaskSpec, cells: int) -> tuple[np.ndarray, np.ndarray]:
    """Edges of the cells along x and y, (cells + 1,) each (m)."""
    if cells < 1:
        raise StudioError(f"cells {cells}: at least one")
    (x0, x1), (y0, y1), _ = spec.spawn
    return np.linspace(x0, x1, cells + 1), np.linspace(y0, y1, cells + 1)


def trials(spec: TaskSpec, cells: int = 4, per_cell: int = 5, seed: int = 0) -> list[Trial]:
    """The trials of a heatmap, deterministic for a seed: each at a uniform random point of its
    cell, drawn from its own seed (seed, row, col, k), so that a cell's trials do not change when
    the grid's other cells or the trial count do."""
    if per_cell < 1:
        raise StudioError(f"trials per cell {per_cell}: at least one")
    xe, ye = cell_edges(spec, cells)
    kinds = [k.name for k in spec.kinds]
    out = []
    for r in range(cells):
        for c in range(cells):
            for k in range(per_cell):
                ss = np.random.SeedSequence([seed, r, c, k])
                rng = np.random.default_rng(ss)
                x = float(rng.uniform(xe[r], xe[r + 1]))
                y = float(rng.uniform(ye[c], ye[c + 1]))
                kind = kinds[(r * cells + c + k) % len(kinds)]
                out.append(Trial(r, c, k, kind, x, y, int(ss.generate_state(1)[0])))
    return out


def heatmap(
    task: str,
    robot: str,
    cells: int = 4,
    per_cell: int = 5,
    seed: int = 0,
    out: Path | None = None,
    progress: TextIO | None = sys.stderr,
) -> dict[str, Any]:
    """Run every trial; returns (and writes to ``out`` as heatmap.json and heatmap.png) the pick
    rate of each cell. ``rates[r][c]``: row r along x (forward), col c along y (left)."""
    spec = load_task(task)
    robot_spec = load_robot(robot)  # a name or a folder
    spec.check_robot(robot_spec)  # a robot whose hands the task can use
    # the cells where the objects appear for this robot (m, world): a robot that stands nearer
    # the work has it, the spawn area included, moved toward it
    (x0, x1), ys, z = spec.spawn
    dx = -robot_spec.closer(spec.name)
    spec = replace(spec, spawn=((x0 + dx, x1 + dx), ys, z))
    name = robot_spec.name
    xe, ye = cell_edges(spec, cells)
    done = []
    bar = tqdm(
        trials(spec, cells, per_cell, seed),
        file=progress,
        disable=progress is None,
        desc="heatmap",
        unit="trial",
        dynamic_ncols=True,
    )
    for i, t in enumerate(bar):
        o = run_episode(task, robot, t.seed, layout=[(t.kind, t.x, t.y)])
        stages = o.objects[0].stages
        done.append({**asdict(t), **stages})
        if progress is not None:
            bar.write(
                f"trial {i + 1}/{cells * cells * per_cell}: cell ({t.row}, {t.col}) {t.kind} at "
                f"({100 * t.x:.1f}, {100 * t.y:.1f}) cm: "
                + ", ".join(f"{s} {'yes' if v else 'no'}" for s, v in stages.items()),
                file=progress,
            )
    rates = [
        [float(np.mean([d["pick"] for d in done if d["row"] == r and d["col"] == c])) for c in range(cells)]
        for r in range(cells)
    ]
    result: dict[str, Any] = {
        "task": task,
        "robot": name,
        "operator": "scripted",
        "stage": "pick",
        "cells": cells,
        "trials_per_cell": per_cell,
        "seed": seed,
        "x_edges_m": xe.tolist(),
        "y_edges_m": ye.tolist(),
        "rates": rates,
        "pick": float(np.mean([d["pick"] for d in done])),
        "place": float(np.mean([d["place"] for d in done])) if "place" in spec.stages else None,
        "trials": done,
    }
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "heatmap.json").write_text(json.dumps(result, indent=2))
        save_heatmap(result, out / "heatmap.png")
    return result


def format_heatmap(result: dict[str, Any]) -> str:
    """The rates as a table: rows from far (large x) to near, columns from left (large y)."""
    xe, ye, n = result["x_edges_m"], result["y_edges_m"], result["cells"]
    cols = [f"y {100 * ye[c + 1]:+.0f}..{100 * ye[c]:+.0f}" for c in reversed(range(n))]
    lines = [f"{'x (cm)':>10s} " + " ".join(f"{h:>11s}" for h in cols)]
    for r in reversed(range(n)):
        cells = " ".join(f"{100 * result['rates'][r][c]:10.0f}%" for c in reversed(range(n)))
        lines.append(f"{100 * xe[r]:4.0f}..{100 * xe[r + 1]:<4.0f} {cells}")
    lines.append(
        f"(pick success, {result['trials_per_cell']} trials a cell, {n * n * result['trials_per_cell']} in all: "
        f"pick {100 * result['pick']:.0f} %"
        + (f", place {100 * result['place']:.0f} %)" if result["place"] is not None else ")")
    )
    return "\n".join(lines)
