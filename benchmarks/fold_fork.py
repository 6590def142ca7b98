"""Try variants of the towel-folding plan from one and the same state: run a scripted folding
episode up to a part of its plan (by default the second fold's lift), fork the process there
(POSIX), and in each child replace fields of the grasp (:class:`studio.scripted.ClothGrasp`)
before playing the rest of the episode. Every variant starts from the very same towel, so their
differences are the variant's, not the seed's. Prints, per variant: the stages judged, the
fold_again pairs' distances (cm), the footprint, how far the towel's centroid moved from the
fork (cm), and the variant::

    PYTHONPATH=. MUJOCO_GL=egl python benchmarks/fold_fork.py --seeds 13 0 \\
        --variants '[{}, {"arc": [1.0, 1.0], "overshoot": [0.02, 0.0]}]' --jobs 2

``--variants @FILE`` reads the list from a JSON file. ``--at NAME`` forks before another part
(the last one of that name: ``move``, say, to vary the move and the second fold); ``--trace``
prints the named points each quarter second after the fork, and how far each hand is short of
its target (the arm IK's position error, cm).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from studio.errors import StudioError
from studio.evaluate import prepare_episode, scripted_operator
from studio.scripted import FoldingOperator
from studio.tasks import TaskRun

POINTS = ("near_left", "near_right", "mid_left", "mid_right")


def state(run: TaskRun) -> dict[str, Any]:
    """What the fold_again judge looks at: its pairs (cm), the footprint, the centroid (cm)."""
    assert run.cloth is not None
    p = run.cloth_point
    pairs = [float(np.linalg.norm(p(a) - p(b))) * 100 for a, b in run.spec.checks["fold_again"].pairs]
    c = run.cloth.vertices(run.backend.data).mean(axis=0) * 100
    return {
        "pairs": [round(x, 1) for x in pairs],
        "footprint": round(run.cloth.footprint(run.backend.data), 3),
        "c": c,
    }


def grasp_with(op: FoldingOperator, fields: dict[str, Any]) -> None:
    """The operator's grasp with ``fields`` replaced (lists become tuples, as the task's are)."""

    def tup(v: Any) -> Any:
        return tuple(tup(x) for x in v) if isinstance(v, list) else v

    try:
        op.grasp = dataclasses.replace(op.grasp, **{k: tup(v) for k, v in fields.items()})
    except TypeError as e:
        raise StudioError(f"variant {fields}: {e}") from e


def play(seed: int, robot: str, at: str, variants: list[dict[str, Any]], jobs: int, trace: bool) -> None:
    loops, run, limit = prepare_episode("folding", robot, seed)
    (loop,) = loops
    op = scripted_operator(run, loop)
    assert isinstance(op, FoldingOperator)
    names = op.part_names
    if at not in names:
        raise StudioError(f"no part {at!r} in the folding plan; parts: {', '.join(names)}")
    k = len(names) - 1 - names[::-1].index(at)
    t, mine, c0, running = 0.0, -1, None, 0  # mine: the variant this process plays
    next_trace = 0.0
    while not run.done and t < limit:
        if c0 is None and op.planned == k and op.plans_next(t):
            c0 = state(run)["c"]
            print(f"seed {seed}: fork before part {k} ({at}) at t {t:.2f} s, stages {run.results[-1].stages}")
            for i, fields in enumerate(variants):
                if running >= jobs:
                    os.wait()
                    running -= 1
                if os.fork() == 0:  # the child plays this variant
                    grasp_with(op, fields)
                    mine = i
                    break
                running += 1
            else:  # the parent waits for its children and is done
                for _ in range(running):
                    os.wait()
                return
        loop.tick(op(t), now=t)
        run.step(advance=False)
        if trace and c0 is not None and t >= next_trace:
            next_trace = t + 0.25
            pts = " ".join(f"{n} {np.round(run.cloth_point(n) * 100, 1).tolist()}" for n in POINTS)
            err = np.round(loop.tracking_error * 100, 1).tolist()
            print(f"  variant {mine} t {t:.2f}: {pts}; hands short {err} cm", flush=True)
        if op.finished_plan(t):
            run.next_object()
        t += loop.dt
    if c0 is None:
        print(f"seed {seed}: the episode ended before part {at}")
        return
    s = state(run)
    moved = np.round(s["c"][:2] - c0[:2], 1).tolist()
    print(
        f"seed {seed} variant {mine}: {run.results[-1].stages} pairs {s['pairs']} cm, footprint "
        f"{s['footprint']}, centroid moved {moved} cm; {json.dumps(variants[mine])}",
        flush=True,
    )
    sys.exit(0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--robot", default="h1_inspire")
    ap.add_argument("--at", default="lift", help="fork before the last part of this name")
    ap.add_argument("--variants", default="[{}]", help="a JSON list of grasp field overrides, or @FILE")
    ap.add_argument("--jobs", type=int, default=2, help="variants played at once")
    ap.add_argument("--trace", action="store_true")
    a = ap.parse_args()
    text = Path(a.variants[1:]).read_text() if a.variants.startswith("@") else a.variants
    variants = json.loads(text)
    if not isinstance(variants, list) or not all(isinstance(v, dict) for v in variants):
        raise SystemExit("--variants: a JSON list of objects (grasp field -> value)")
    for seed in a.seeds:
        play(seed, a.robot, a.at, variants, max(1, a.jobs), a.trace)


if __name__ == "__main__":
    main()
