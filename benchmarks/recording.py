"""Recording cost: the control loop's tick while recording, and encode throughput.

A live studio session (loop thread, camera process, scripted operator, feed rendering as if
someone watched) runs for a phase without recording, a phase recording one episode, and the
phase right after, while that episode is encoded and written. Per resolution it prints the loop
rate, tick p50/p99 of each phase, frames recorded and dropped, and the save's throughput.

    python benchmarks/recording.py [--seconds 10] [--cycles 3] [--sizes 240x320 480x640]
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


def run(h: int, w: int, seconds: float, cycles: int) -> dict:
    """``cycles`` times: a phase not recording, a phase recording one episode, and the phase
    while it is saved; figures per kind of phase are medians over the cycles (this VM's tick
    p99 varies several-fold from one phase to the next by itself)."""
    root = tempfile.mkdtemp(prefix="studio-bench-rec-")
    shutil.rmtree(root)
    s = Session(SessionConfig(width=w, height=h, dataset=root)).start()
    s.loop.tick_ms = deque(maxlen=100_000)
    s.loop.tick_times = deque(maxlen=100_000)
    op = ScriptedOperator.for_loop(s.loop)
    t0 = time.perf_counter()
    phases: dict[str, list[dict]] = {"not_recording": [], "recording": [], "saving": []}
    frames, dropped, save_s = 0, 0, 0.0
    try:
        _phase(s, op, t0, 3.0)  # warm up
        for _ in range(cycles):
            phases["not_recording"].append(_phase(s, op, t0, seconds))
            s.record_start()
            phases["recording"].append(_phase(s, op, t0, seconds))
            fut = s.recorder.stop()
            frames += s.recorder.status.frames
            dropped += s.recorder.status.dropped
            phases["saving"].append(_phase(s, op, t0, 1.0, until=lambda f=fut: f is None or f.done()))
            if fut is not None:
                save_s += fut.result()[1]
    finally:
        s.stop()
        shutil.rmtree(root, ignore_errors=True)

    def med(kind: str, key: str) -> float:
        return round(float(np.median([p[key] for p in phases[kind]])), 3)

    out = {"size": f"{h}x{w}", "cycles": cycles, "phase_s": seconds, "phases": phases}
    for kind in phases:
        out[kind] = {k: med(kind, k) for k in ("loop_hz", "tick_ms_p50", "tick_ms_p99")}
    out |= {
        "frames": frames,
        "dropped": dropped,
        "record_fps": s.record_fps,
        "save_s": round(save_s, 2),
        "encode_fps": round(frames / save_s, 1),
        "p99_ratio_recording": round(
            out["recording"]["tick_ms_p99"] / out["not_recording"]["tick_ms_p99"], 3
        ),
        "p99_ratio_saving": round(out["saving"]["tick_ms_p99"] / out["not_recording"]["tick_ms_p99"], 3),
    }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--cycles", type=int, default=3)
    ap.add_argument("--sizes", nargs="+", default=["240x320", "480x640"])
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    out = []
    for size in args.sizes:
        h, w = (int(x) for x in size.split("x"))
        r = run(h, w, args.seconds, args.cycles)
        out.append(r)
        print(
            f"{r['size']} (medians of {r['cycles']}): tick p99 {r['not_recording']['tick_ms_p99']} ms not recording, "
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
