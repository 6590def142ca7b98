"""Scripted collection: time per episode, and whether each episode replays to its outcome.

Collects ``--episodes`` episodes into a fresh dataset (``studio collect``'s path: scripted
operator through the whole stack, recorder, save process) and times them, then replays every
episode from its recorded initial state and judges the replay with the task again
(:func:`studio.collect.verify`). With ``--dataset`` an existing collected dataset is only
replayed and compared (e.g. the one ``studio collect`` wrote).

    python benchmarks/collect.py [--episodes 2] [--objects 10] [--json out.json]
    python benchmarks/collect.py --dataset /tmp/cs20
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

from studio.collect import CollectConfig, collect, verify
from studio.dataset import LeRobotDataset


def replay_check(root: Path) -> dict:
    ds = LeRobotDataset(root)
    t0 = time.perf_counter()
    checks = verify(root, progress=sys.stderr)
    seconds = time.perf_counter() - t0
    stages = ("pick", "place")
    per = [
        {
            "episode": c.index,
            "seed": c.seed,
            "same": c.same,
            "state_error": c.state_error,
            **{f"{s}_recorded": sum(r.stages[s] for r in c.recorded) for s in stages},
            **{f"{s}_replayed": sum(r.stages[s] for r in c.replayed) for s in stages},
        }
        for c in checks
    ]
    objs = [r for c in checks for r in c.recorded]
    return {
        "dataset": str(root),
        "episodes": len(checks),
        "frames": ds.num_frames,
        "fps": ds.fps,
        "same_outcome": sum(c.same for c in checks),
        "objects": len(objs),
        "objects_same": sum(
            a.stages == b.stages for c in checks for a, b in zip(c.recorded, c.replayed, strict=False)
        ),
        "recorded_rates": {s: float(np.mean([r.stages[s] for r in objs])) for s in stages},
        "replay_s_per_episode": round(seconds / max(1, len(checks)), 1),
        "max_state_error": max((c.state_error for c in checks), default=0.0),
        "per_episode": per,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dataset", type=Path, default=None, help="only replay this collected dataset")
    ap.add_argument("--episodes", type=int, default=2)
    ap.add_argument("--objects", type=int, default=None)
    ap.add_argument("--robot", default="h1_inspire")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    out: dict = {}
    root = args.dataset
    tmp = None
    if root is None:
        tmp = Path(tempfile.mkdtemp(prefix="studio-bench-collect-"))
        root = tmp / "ds"
        cfg = CollectConfig(robot=args.robot, episodes=args.episodes, objects=args.objects, dataset=root)
        t0 = time.perf_counter()
        eps = collect(cfg)
        total = time.perf_counter() - t0
        out["collect"] = {
            "robot": args.robot,
            "episodes": len(eps),
            "sim_wall_s_per_episode": round(float(np.mean([e.wall for e in eps])), 1),
            "wall_s_per_episode_with_saves": round(total / len(eps), 1),
            "sim_seconds_per_episode": round(float(np.mean([e.seconds for e in eps])), 1),
            "frames": sum(e.frames for e in eps),
        }
    try:
        out["replay"] = replay_check(root)
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    r = out["replay"]
    print(
        f"{r['episodes']} episodes: replay reaches the recorded outcome in {r['same_outcome']}/{r['episodes']} "
        f"({r['objects_same']}/{r['objects']} objects); recorded pick {100 * r['recorded_rates']['pick']:.0f} %, "
        f"place {100 * r['recorded_rates']['place']:.0f} %; replayed states within {r['max_state_error']:.1e} of "
        f"the recording; {r['replay_s_per_episode']} s a replay"
    )
    if "collect" in out:
        c = out["collect"]
        print(
            f"collect: {c['sim_wall_s_per_episode']} s an episode to simulate, "
            f"{c['wall_s_per_episode_with_saves']} s with its save"
        )
    if args.json:
        args.json.write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
