"""Recording cost: the control loop's tick while recording, and encode throughput.

A live studio session (loop thread, camera process, scripted operator, feed rendering as if
someone watched) runs for a phase without recording, a phase recording one episode, and the
phase right after, while that episode is encoded and written. Per resolution it prints the loop
rate, tick p50/p99 of each phase, frames recorded and dropped, and the save's throughput.

    python benchmarks/recording.py [--seconds 15] [--sizes 240x320 480x640]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import tempfile
import time
from collections import deque

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

from studio.operator import ScriptedOperator
from studio.session import Session, SessionConfig


def _phase(session: Session, op: ScriptedOperator, t0: float, seconds: float, until=None) -> dict:
    loop = session.loop
    loop.tick_ms.clear()
    loop.tick_times.clear()
    start = time.perf_counter()
    while True:
        now = time.perf_counter()
        if now - start >= seconds and (until is None or until()):
            break
        loop.inputs.put(op(now - t0))
        session.camera.demand()
        time.sleep(1 / 120)
    ticks = np.asarray(loop.tick_ms)
    return {
        "seconds": round(time.perf_counter() - start, 1),
        "loop_hz": round(loop.rate(), 2),
        "tick_ms_p50": round(float(np.median(ticks)), 3),
        "tick_ms_p99": round(float(np.percentile(ticks, 99)), 3),
    }


def run(h: int, w: int, seconds: float) -> dict:
    root = tempfile.mkdtemp(prefix="studio-bench-rec-")
    shutil.rmtree(root)
    s = Session(SessionConfig(width=w, height=h, dataset=root)).start()
    s.loop.tick_ms = deque(maxlen=100_000)
    s.loop.tick_times = deque(maxlen=100_000)
    op = ScriptedOperator.for_loop(s.loop)
    t0 = time.perf_counter()
    try:
        _phase(s, op, t0, 3.0)  # warm up
        base = _phase(s, op, t0, seconds)
        s.record_start()
        rec = _phase(s, op, t0, seconds)
        fut = s.recorder.stop()
        frames, dropped = s.recorder.status.frames, s.recorder.status.dropped
        saving = _phase(s, op, t0, 1.0, until=lambda: fut is None or fut.done())
        _index, save_s = fut.result() if fut is not None else (-1, float("nan"))
    finally:
        s.stop()
        shutil.rmtree(root, ignore_errors=True)
    return {
        "size": f"{h}x{w}",
        "not_recording": base,
        "recording": rec,
        "saving": saving,
        "frames": frames,
        "dropped": dropped,
        "record_fps": s.record_fps,
        "save_s": round(save_s, 2),
        "encode_fps": round(frames / save_s, 1),
        "p99_ratio_recording": round(rec["tick_ms_p99"] / base["tick_ms_p99"], 3),
        "p99_ratio_saving": round(saving["tick_ms_p99"] / base["tick_ms_p99"], 3),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=15.0)
    ap.add_argument("--sizes", nargs="+", default=["240x320", "480x640"])
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    out = []
    for size in args.sizes:
        h, w = (int(x) for x in size.split("x"))
        r = run(h, w, args.seconds)
        out.append(r)
        print(
            f"{r['size']}: tick p99 {r['not_recording']['tick_ms_p99']} ms not recording, "
            f"{r['recording']['tick_ms_p99']} ms recording (x{r['p99_ratio_recording']}), "
            f"{r['saving']['tick_ms_p99']} ms while saving (x{r['p99_ratio_saving']}); loop "
            f"{r['not_recording']['loop_hz']} / {r['recording']['loop_hz']} / {r['saving']['loop_hz']} Hz; "
            f"{r['frames']} frames at {r['record_fps']:.0f} fps ({r['dropped']} dropped); "
            f"saved in {r['save_s']} s = {r['encode_fps']} frames/s (two streams each)"
        )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
