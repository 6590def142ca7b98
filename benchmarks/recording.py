"""Recording cost: the control loop's tick while recording, and encode throughput.

A live studio session (loop thread, camera process, feed rendering as if someone watched) runs
``cycles`` times through a block without recording, a block recording one episode, and the block
right after, while that episode is encoded and written. The operator's stream is computed before
the run and replayed (a scripted operator computed live held the GIL about twice as long as the
loop itself and so measured the harness, not the studio). Per resolution it prints the loop rate
and the tick p50/p99 of all ticks of each kind of block pooled, the p99's ratio to not recording
with a bootstrap interval over the blocks (this VM's p99 wanders several-fold from one block to
the next: short blocks, interleaved, pooled), frames recorded and dropped, and save throughput.

    python benchmarks/recording.py [--seconds 5] [--cycles 8] [--sizes 240x320 480x640]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import shutil
import tempfile
import time
from collections import deque

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

from studio.operator import ScriptedOperator
from studio.session import Session, SessionConfig

SEND_HZ = 120  # the operator's stream, as a headset sends it


class Stream:
    """The scripted operator's inputs, computed once over a whole period of its motion (the head
    turns with twice the arms' period, the grip has its own: 8 s and 3 s by default, 24 s in all),
    after its 1 s ramp, and replayed in a loop, stamped as they are sent."""

    def __init__(self, op: ScriptedOperator) -> None:
        ms = math.lcm(round(2000 * op.period), round(1000 * op.grip_period))
        self.inputs = [op(1.0 + k / SEND_HZ) for k in range(ms * SEND_HZ // 1000)]
        self.i = 0

    def send(self, session: Session) -> None:
        inp = self.inputs[self.i % len(self.inputs)]
        session.loop.inputs.put(dataclasses.replace(inp, stamp=time.perf_counter(), seq=self.i))
        self.i += 1


def _phase(session: Session, stream: Stream, seconds: float, until=None) -> dict:
    loop = session.loop
    loop.tick_ms.clear()
    loop.tick_times.clear()
    start = time.perf_counter()
    while True:
        now = time.perf_counter()
        if now - start >= seconds and (until is None or until()):
            break
        stream.send(session)
        session.camera.demand()
        time.sleep(1 / SEND_HZ)
    ticks = np.asarray(loop.tick_ms)
    return {
        "seconds": round(time.perf_counter() - start, 1),
        "loop_hz": round(loop.rate(), 2),
        "tick_ms_p50": round(float(np.median(ticks)), 3),
        "tick_ms_p99": round(float(np.percentile(ticks, 99)), 3),
        "ticks": ticks,
    }


def _p99(blocks: list[np.ndarray]) -> float:
    return float(np.percentile(np.concatenate(blocks), 99))


def _ratio_interval(kind: list[np.ndarray], base: list[np.ndarray], n: int = 2000) -> tuple[float, float]:
    """5th and 95th percentiles of the pooled-p99 ratio, blocks resampled with replacement."""
    rng = np.random.default_rng(0)
    r = [
        _p99([kind[i] for i in rng.integers(len(kind), size=len(kind))])
        / _p99([base[i] for i in rng.integers(len(base), size=len(base))])
        for _ in range(n)
    ]
    return round(float(np.percentile(r, 5)), 3), round(float(np.percentile(r, 95)), 3)


def run(h: int, w: int, seconds: float, cycles: int) -> dict:
    """``cycles`` times: a block not recording, a block recording one episode, and the block
    while it is saved; tick figures pool every tick of a kind of block."""
    root = tempfile.mkdtemp(prefix="studio-bench-rec-")
    shutil.rmtree(root)
    s = Session(SessionConfig(width=w, height=h, dataset=root)).start()
    s.loop.tick_ms = deque(maxlen=100_000)
    s.loop.tick_times = deque(maxlen=100_000)
    stream = Stream(ScriptedOperator.for_loop(s.loop))
    phases: dict[str, list[dict]] = {"not_recording": [], "recording": [], "saving": []}
    frames, dropped, save_s = 0, 0, 0.0
    try:
        _phase(s, stream, 3.0)  # warm up
        for _ in range(cycles):
            phases["not_recording"].append(_phase(s, stream, seconds))
            s.record_start()
            phases["recording"].append(_phase(s, stream, seconds))
            fut = s.recorder.stop()
            frames += s.recorder.status.frames
            dropped += s.recorder.status.dropped
            phases["saving"].append(_phase(s, stream, 1.0, until=lambda f=fut: f is None or f.done()))
            if fut is not None:
                save_s += fut.result()[1]
    finally:
        s.stop()
        shutil.rmtree(root, ignore_errors=True)

    blocks = {kind: [p.pop("ticks") for p in ps] for kind, ps in phases.items()}
    out: dict = {"size": f"{h}x{w}", "cycles": cycles, "phase_s": seconds, "phases": phases}
    for kind, bs in blocks.items():
        pooled = np.concatenate(bs)
        out[kind] = {
            "loop_hz": round(float(np.median([p["loop_hz"] for p in phases[kind]])), 2),
            "ticks": int(pooled.size),
            "tick_ms_p50": round(float(np.median(pooled)), 3),
            "tick_ms_p99": round(float(np.percentile(pooled, 99)), 3),
        }
    base = out["not_recording"]["tick_ms_p99"]
    for kind in ("recording", "saving"):
        out[f"p99_ratio_{kind}"] = round(out[kind]["tick_ms_p99"] / base, 3)
        out[f"p99_ratio_{kind}_90"] = _ratio_interval(blocks[kind], blocks["not_recording"])
    out |= {
        "frames": frames,
        "dropped": dropped,
        "record_fps": s.record_fps,
        "save_s": round(save_s, 2),
        "encode_fps": round(frames / save_s, 1),
    }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--cycles", type=int, default=8)
    ap.add_argument("--sizes", nargs="+", default=["240x320", "480x640"])
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    out = []
    for size in args.sizes:
        h, w = (int(x) for x in size.split("x"))
        r = run(h, w, args.seconds, args.cycles)
        out.append(r)
        print(
            f"{r['size']} ({r['cycles']} cycles, ticks pooled): tick p99 "
            f"{r['not_recording']['tick_ms_p99']} ms not recording, {r['recording']['tick_ms_p99']} ms "
            f"recording (x{r['p99_ratio_recording']}, 90 % {r['p99_ratio_recording_90']}), "
            f"{r['saving']['tick_ms_p99']} ms while saving (x{r['p99_ratio_saving']}, "
            f"90 % {r['p99_ratio_saving_90']}); p50 {r['not_recording']['tick_ms_p50']} / "
            f"{r['recording']['tick_ms_p50']} / {r['saving']['tick_ms_p50']} ms; loop "
            f"{r['not_recording']['loop_hz']} / {r['recording']['loop_hz']} / {r['saving']['loop_hz']} Hz; "
            f"{r['frames']} frames at {r['record_fps']:.0f} fps ({r['dropped']} dropped); "
            f"saved in {r['save_s']} s = {r['encode_fps']} frames/s (two streams each)"
        )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
