"""Where does a policy's grasp go wrong? A closed-loop trace beside the scripted operator's.

Runs one seeded episode of can sorting twice, with the scripted operator and with a policy
checkpoint (``studio eval``'s path: ``run_episode`` and ``run_policy_episode``), and prints
every ``--every`` seconds of the first ``--until`` seconds: the object in play and where it
stands, both end effectors (the simulator's sites), how far each hand has closed (the mean of
its joints, rad) and the neck, with the object's stages. Then, per run, where each hand was
when it first closed past ``--closed``, and how far the policy's closing point is from the
scripted operator's (the demonstrations close at the scripted operator's point):

    python benchmarks/act_trace.py --checkpoint runG/last.pt --seed 1000 [--until 12] [--m -0.3]

A policy that closes a few centimetres from where the scripted operator closes, and then
carries on to the bin, has read the can's place roughly and followed its own motion after.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from studio.evaluate import run_episode, run_policy_episode  # noqa: E402
from studio.policy.runner import PolicyRunner  # noqa: E402
from studio.robot import RobotSpec, load_robot  # noqa: E402
from studio.tasks import TaskRun  # noqa: E402

Row = tuple[float, str, np.ndarray, dict[str, np.ndarray], dict[str, float], list[float], dict[str, bool]]


def watcher(spec: RobotSpec, rows: list[Row], every: float) -> Callable[[TaskRun, float], None]:
    names = list(spec.action_names)
    next_t = [0.0]

    def watch(run: TaskRun, t: float) -> None:
        if t + 1e-9 < next_t[0]:
            return
        next_t[0] = t + every
        b = run.backend
        cur = run.current_object()
        can = run.object_position(cur[0]) if cur else np.full(3, np.nan)
        ee = {str(a.side): b.data.site_xpos[b.model.site(a.ee_site).id].copy() for a in spec.arms}
        q = b.read().q
        hands = {
            str(h.side): float(np.mean([q[names.index(j)] for j in h.joints if j in names]))
            for h in spec.hands
        }
        neck = [float(q[names.index(j)]) for j in spec.neck.joints]
        stages = dict(run.results[-1].stages) if run.results else {}
        rows.append((t, cur[0] if cur else "-", can, ee, hands, neck, stages))

    return watch


def show(title: str, rows: list[Row], until: float, closed: float) -> dict[str, np.ndarray]:
    """Print the rows; return where each hand first closed (its end effector), by side."""
    print(title)
    for t, name, can, ee, hands, neck, stages in rows:
        if t > until:
            break
        hs = " ".join(f"{s} {np.round(p, 3)} closed {hands[s]:.2f}" for s, p in ee.items())
        print(f"{t:6.2f} {name:12s} at {np.round(can, 3)} | {hs} | neck {np.round(neck, 2)} {stages}")
    closes = {}
    for side in rows[0][3]:
        hit = next((r for r in rows if r[0] <= until and r[4][side] > closed), None)
        if hit is not None:
            closes[side] = hit[3][side]
            print(f"  {side} hand closed at {hit[0]:.2f} s, its end effector at {np.round(hit[3][side], 3)}")
    return closes


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--task", default="can_sorting")
    ap.add_argument("--robot", default="h1_inspire")
    ap.add_argument(
        "--objects", type=int, default=None, help="objects in the episode (the task's by default)"
    )
    ap.add_argument("--until", type=float, default=12.0, help="seconds of each run to print")
    ap.add_argument("--every", type=float, default=0.25)
    ap.add_argument("--closed", type=float, default=0.5, help="a hand counts as closed past this (rad)")
    ap.add_argument("--m", type=float, default=None, help="temporal aggregation's m (the checkpoint's)")
    args = ap.parse_args()
    torch.set_num_threads(1)
    spec = load_robot(args.robot)
    limit = args.until + 1.0
    runs: list[tuple[str, Any]] = [
        ("scripted operator", None),
        (f"policy {args.checkpoint}", args.checkpoint),
    ]
    closes: list[dict[str, np.ndarray]] = []
    for title, ckpt in runs:
        rows: list[Row] = []
        watch = watcher(spec, rows, args.every)
        if ckpt is None:
            run_episode(args.task, args.robot, args.seed, limit, args.objects, watch=watch)
        else:
            runner = PolicyRunner(ckpt, m=args.m)
            run_policy_episode(args.task, args.robot, args.seed, runner, limit, args.objects, watch=watch)
        closes.append(show(title, rows, args.until, args.closed))
    for side in closes[0].keys() & closes[1].keys():
        off = 100 * (closes[1][side] - closes[0][side])
        print(
            f"the policy's {side} hand closed {float(np.linalg.norm(off[:2])):.1f} cm (x-y) from where the "
            f"scripted operator's did: x {off[0]:+.1f}, y {off[1]:+.1f}, z {off[2]:+.1f} cm"
        )


if __name__ == "__main__":
    main()
