"""A recording's memory over a long take: RSS and Python-allocated bytes while frames come in.

A real h1_inspire loop in can_sorting is ticked with the scripted operator (hands tracked, so
every column is full) for a few seconds; its samples are then fed to a Recorder the way the live
loop feeds it (``on_sample`` every tick at 60 Hz, a frame every 2 ticks: 30 frames a second),
renumbered, for ``--minutes`` of simulated take, as fast as the recorder thread takes them. The
recorder's own thread stores them as in ``studio serve``. Prints per simulated minute the process
RSS and tracemalloc's current bytes; the episode is discarded at the end (saving is not measured).

    python benchmarks/recording_memory.py [--minutes 30] [--json out.json]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import tempfile
import time
import tracemalloc

os.environ.setdefault("MUJOCO_GL", "egl")

from studio.dataset import studio_features
from studio.operator import ScriptedOperator
from studio.recorder import Recorder
from studio.robot import load_robot
from studio.sim import MujocoBackend
from studio.teleop import TeleopLoop

RATE, EVERY = 60, 2


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--robot", default="h1_inspire")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    spec = load_robot(a.robot)
    backend = MujocoBackend(spec, "can_sorting")
    loop = TeleopLoop(spec, backend)
    op = ScriptedOperator.for_loop(loop)
    samples = []
    for i in range(RATE * 4):
        loop.inputs.put(op(i / RATE))
        loop.tick(now=loop.inputs.get().stamp)
        samples.append(loop.samples.get())
    with tempfile.TemporaryDirectory() as tmp:
        hw = (480, 640)
        rec = Recorder(
            f"{tmp}/ds",
            studio_features(spec.action_names, hw, backend.state_size),
            RATE // EVERY,
            hw,
            frame_every=EVERY,
            robot_type=spec.name,
            model=backend.model,
        )
        tracemalloc.start()
        rec.start()
        base_rss, base_py = _rss_mb(), tracemalloc.get_traced_memory()[0] / 2**20
        rows = []
        tick = 0
        t0 = time.perf_counter()
        for minute in range(1, int(a.minutes) + 1):
            for _ in range(RATE * 60):
                s = samples[tick % len(samples)]
                rec.on_sample(dataclasses.replace(s, tick=tick))
                tick += 1
                if tick % 2000 == 0:
                    while rec._queue.qsize() > 500:  # let the recorder thread keep up
                        time.sleep(0.001)
            while rec._queue.qsize():
                time.sleep(0.01)
            rss, py = _rss_mb(), tracemalloc.get_traced_memory()[0] / 2**20
            rows.append(
                {
                    "minute": minute,
                    "frames": rec.status.frames,
                    "rss_mb": rss - base_rss,
                    "py_mb": py - base_py,
                }
            )
            print(
                f"{minute:3d} min  {rec.status.frames:7d} frames  RSS +{rss - base_rss:7.1f} MB  "
                f"python +{py - base_py:7.1f} MB  ({time.perf_counter() - t0:.0f} s)",
                flush=True,
            )
        per_frame = rows[-1]["py_mb"] * 2**20 / max(1, rows[-1]["frames"])
        print(f"python bytes per frame: {per_frame:.0f}")
        rec.discard()
        rec.close()
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"robot": a.robot, "rows": rows, "bytes_per_frame": per_frame}, f, indent=1)


if __name__ == "__main__":
    main()
