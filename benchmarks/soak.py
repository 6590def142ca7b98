"""A soak: a headset streaming 60 Hz poses for a long time, the feed read and acknowledged,
episodes recorded back to back. Does anything grow, stall or get lost?

Starts `studio serve` (the default robot and scene, 640 x 480 per eye at 30 Hz), connects a
headset emulated in Python to `/xr/ws` (the scripted operator's poses in the binary form the
headset page sends, every frame acknowledged as the page does; the emulated headset runs at nice
-10 where it may, as the device it stands in for has its own CPU), and, as an API client, records episodes of
``--episode`` seconds back to back (take control, start, hand control to the headset, ..., take
control, stop). Every 5 s it samples the memory of each process in the server's group and
`/api/stats`. Prints one JSON object:

- ``rss_mb``: per process, at the end of warm-up and at the end, and the growth between them;
  ``rss_mb_server_by_minute``: the server process's resident memory once a minute;
- ``gc_ms_max``: the garbage collector's longest pass after warm-up (it stops every thread);
- ``tick_ms_max`` and ``period_ms_max`` after warm-up: the worst tick's compute time and the
  longest gap between two ticks (the period is 16.7 ms at 60 Hz);
- ``frame_age_ms``: capture to receipt of every frame delivered to this reader (same machine:
  both sides read the monotonic clock), p50 / p99 / max after warm-up; ``frames_sent_late``:
  frames the server sent already older than its limit, by why; ``late_frames``: the frames
  received over 100 ms old, each with this reader's own event-loop lag just before it;
- ``episodes``: started, saved by the server, lost.

    python benchmarks/soak.py --minutes 30
    python benchmarks/soak.py --minutes 2 --warmup 30   # a quick check
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import signal
import sys
import time
from pathlib import Path

import aiohttp
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from studio.operator import ScriptedOperator
from studio.robot import load_robot
from studio.server import wire
from studio.server.xr import pose_compact, pose_message
from studio.sim import MujocoBackend
from studio.teleop import TeleopLoop
from tests.browser.conftest import start_server, stop_server


def group_rss_mb(pgid: int) -> dict[str, float]:
    """Resident memory of each process in the group (the server, its render process, the
    recorder's save process), MB, keyed by "pid name"."""
    out: dict[str, float] = {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
            if int(stat.rsplit(")", 1)[1].split()[2]) != pgid:
                continue
            name = stat[stat.index("(") + 1 : stat.rindex(")")]
            for line in (d / "status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    out[f"{d.name} {name}"] = int(line.split()[1]) / 1024
        except (OSError, ValueError, IndexError):
            continue
    return out


def rss_growth(first: dict[str, float], last: dict[str, float]) -> dict[str, dict[str, float | None]]:
    """Per process: MB at the end of warm-up (None if it started later), at the end (None if it
    ended), and the growth of those present at both."""
    out: dict[str, dict[str, float | None]] = {}
    for k in sorted(set(first) | set(last)):
        a, b = first.get(k), last.get(k)
        out[k] = {
            "after_warmup": None if a is None else round(a, 1),
            "end": None if b is None else round(b, 1),
            "growth": None if a is None or b is None else round(b - a, 1),
        }
    return out


async def loop_lag(stop: asyncio.Event, lags: list[tuple[float, float]]) -> None:
    """How late this reader's own event loop wakes from a 10 ms sleep, (time, ms late): a frame
    read late because the reader was busy or waited for a CPU is the reader's delay, not the
    studio's."""
    while not stop.is_set():
        t = time.perf_counter()
        await asyncio.sleep(0.01)
        lags.append((t, (time.perf_counter() - t - 0.01) * 1e3))


def late_frames_report(
    ages: list[tuple[float, float]], lags: list[tuple[float, float]], t_warm: float, limit: float = 100.0
) -> dict:
    """The frames received older than ``limit`` ms after warm-up, and for each the reader's own
    longest event-loop lag over the ``limit`` ms before it arrived."""
    lag_t = np.array([t for t, _ in lags]) if lags else np.zeros(0)
    lag_v = np.array([v for _, v in lags]) if lags else np.zeros(0)
    late = [(t, a) for t, a in ages if t >= t_warm and a > limit]
    worst = []
    for t, a in late:
        sel = (lag_t >= t - a / 1e3) & (lag_t <= t)
        worst.append(float(lag_v[sel].max()) if sel.any() else 0.0)
    warm = lag_v[lag_t >= t_warm] if len(lag_t) else np.zeros(1)
    return {
        "count": len(late),
        "age_ms": [round(a, 1) for _, a in late[:40]],
        "reader_lag_ms_before": [round(w, 1) for w in worst[:40]],
        "reader_lag_ms": {
            "p99": round(float(np.percentile(warm, 99)), 1) if len(warm) else None,
            "max": round(float(warm.max()), 1) if len(warm) else None,
        },
    }


#: The scripted operator's motion repeats every 24 s after its first second (its wrist periods of
#: 4 s, the head's of 8 s and the grip's of 3 s), so one cycle of poses is made before the studio
#: starts: building hand poses took the emulated headset about 40 % of a core, which a real headset
#: spends on its own CPU, not on the studio's.
POSE_HZ, RAMP_S, CYCLE_S = 60, 1.0, 24.0


def pose_cycle(spec_name: str, json_poses: bool) -> list:
    """The poses of the first RAMP_S + CYCLE_S seconds at POSE_HZ, as the page sends them."""
    spec = load_robot(spec_name)
    op = ScriptedOperator.for_loop(TeleopLoop(spec, MujocoBackend(spec)))
    n = round((RAMP_S + CYCLE_S) * POSE_HZ)
    if json_poses:
        return [pose_message(op(k / POSE_HZ), 0.0) for k in range(n)]
    hdr = wire.POSE_HEADER
    return [(hdr.unpack_from(b)[3], b[hdr.size :]) for b in (pose_compact(op(k / POSE_HZ)) for k in range(n))]


def pose_at(cycle: list, k: int, seq: int, t_ms: float) -> bytes | dict:
    """Pose number ``k`` of the endless stream (the cycle repeated after the ramp), stamped."""
    ramp = round(RAMP_S * POSE_HZ)
    p = cycle[k if k < len(cycle) else ramp + (k - ramp) % (len(cycle) - ramp)]
    if isinstance(p, dict):
        return {**p, "seq": seq, "t": t_ms}
    flags, body = p
    return wire.POSE_HEADER.pack(wire.POSE_COMPACT_MAGIC, seq & 0xFFFFFFFF, t_ms, flags) + body


async def headset(url: str, cycle: list, stop: asyncio.Event, ages: list[tuple[float, float]]) -> dict:
    """Poses at 60 Hz from ``cycle`` (:func:`pose_cycle`), frames acknowledged; ``ages`` gets
    (time, capture-to-receipt ms) per frame."""
    sent = 0
    async with aiohttp.ClientSession() as http, http.ws_connect(url.replace("http", "ws", 1) + "xr/ws") as ws:

        async def reader() -> None:
            async for msg in ws:
                if msg.type == aiohttp.WSMsgType.BINARY:
                    now = time.perf_counter()
                    f = dict(
                        zip(
                            (n for n, _ in wire.FEED_FIELDS),
                            wire.FEED_HEADER.unpack_from(msg.data),
                            strict=True,
                        )
                    )
                    ages.append((now, (now - f["capture"]) * 1e3))
                    await ws.send_json(
                        {"v": wire.POSE_SCHEMA, "type": "ack", "seq": f["seq"], "proc_ms": 0.0}
                    )

        task = asyncio.create_task(reader())
        t0 = time.perf_counter()
        while not stop.is_set():
            t = time.perf_counter() - t0
            p = pose_at(cycle, round(t * POSE_HZ), sent + 1, t * 1e3)
            if isinstance(p, dict):
                await ws.send_json(p)
            else:
                await ws.send_bytes(p)
            sent += 1
            await asyncio.sleep(max(0.0, t0 + sent / POSE_HZ - time.perf_counter()))
        task.cancel()
    return {"poses_sent": sent}


def slow_ticks_report(warm: list[dict], events: list[tuple[float, str]], key: str) -> list[dict]:
    """Every tick over the period (``key`` "slow_ticks") or gap between ticks over two periods
    ("long_gaps") seen after warm-up (each ``/api/stats`` holds the last 50):
    its compute and CPU ms, seconds since the last episode start or stop, and how many processes
    the server's group had at the nearest memory sample (3 while a save process works)."""
    seen: dict[float, dict] = {}
    for s in warm:
        for t in s.get(key, []):
            if t["at"] >= warm[0]["wall"]:
                seen[t["at"]] = t
    out = []
    for at, t in sorted(seen.items()):
        before = [(w, e) for w, e in events if w <= at]
        near = min(warm, key=lambda s: abs(s["wall"] - at))
        out.append(
            {
                **t,
                "after": f"{before[-1][1]} +{at - before[-1][0]:.1f} s" if before else None,
                "processes": len(near["rss"]),  # the server, its renderer, and any save process
            }
        )
    return out


def post(url: str, path: str, body: dict, credential: str | None = None) -> dict:
    import urllib.request

    headers = {"Content-Type": "application/json"}
    if credential:
        headers["X-Studio-Credential"] = credential
    req = urllib.request.Request(url + path, json.dumps(body).encode(), headers, method="POST")
    with urllib.request.urlopen(req, timeout=60) as r:
        return json.loads(r.read())


def get(url: str, path: str) -> dict:
    import urllib.request

    with urllib.request.urlopen(url + path, timeout=30) as r:
        return json.loads(r.read())


async def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--warmup", type=float, default=60.0, help="seconds left out of the figures")
    ap.add_argument("--episode", type=float, default=60.0, help="seconds an episode records")
    ap.add_argument("--robot", default="h1_inspire")
    ap.add_argument("--save-wait", type=float, default=120.0, help="seconds to wait for the last saves")
    ap.add_argument(
        "--realtime", action=argparse.BooleanOptionalAction, default=True, help="the loop SCHED_FIFO"
    )
    ap.add_argument(
        "--reader-nice",
        type=int,
        default=-10,
        help="this process's nice once the studio is started: the headset it stands in for has its "
        "own CPU, so its waits for one here should not count as frame age (below 0 needs root)",
    )
    ap.add_argument("--json-poses", action="store_true", help="poses as JSON text, not the page's binary")
    args = ap.parse_args()
    dataset = Path(f"/tmp/soak-{os.getpid()}")
    cycle = pose_cycle(args.robot, args.json_poses)
    server = start_server(
        "--robot",
        args.robot,
        "--width",
        "640",
        "--height",
        "480",
        "--render-rate",
        "30",
        "--dataset",
        str(dataset),
        *(["--realtime"] if args.realtime else []),
    )
    url = server.url
    reader_nice = os.getpriority(os.PRIO_PROCESS, 0)
    try:
        os.setpriority(os.PRIO_PROCESS, 0, args.reader_nice)  # after the studio started: not inherited
        reader_nice = args.reader_nice
    except PermissionError:
        print(f"reader stays at nice {reader_nice}: {args.reader_nice} needs root", file=sys.stderr)
    try:
        server.wait(lambda: server.get("api/health")["ok"], timeout=120, what="health")
        stop = asyncio.Event()
        ages: list[tuple[float, float]] = []
        hs = asyncio.create_task(headset(url, cycle, stop, ages))
        lags: list[tuple[float, float]] = []
        lagger = asyncio.create_task(loop_lag(stop, lags))
        await asyncio.sleep(2.0)
        xr_key = get(url, "api/control")["control"]["key"]  # the headset took control on connect
        t0 = time.perf_counter()
        t_warm, t_end = t0 + args.warmup, t0 + args.minutes * 60
        samples: list[dict] = []
        events: list[tuple[float, str]] = []  # (wall clock, what): episode starts and stops
        started, credential, episode_end = 0, None, 0.0
        while time.perf_counter() < t_end:
            now = time.perf_counter()
            if now >= episode_end:
                credential = post(url, "api/control", {"cmd": "take"}, credential).get(
                    "credential", credential
                )
                if started:
                    events.append((time.time(), "stop"))
                    await asyncio.to_thread(post, url, "api/record", {"cmd": "stop"}, credential)
                events.append((time.time(), "start"))
                post(url, "api/record", {"cmd": "start"}, credential)
                started += 1
                post(url, "api/control", {"cmd": "hand_over", "to": xr_key}, credential)
                episode_end = now + args.episode
            st = await asyncio.to_thread(get, url, "api/stats")
            samples.append({"t": now - t0, "wall": time.time(), "rss": group_rss_mb(server.proc.pid), **st})
            await asyncio.sleep(5.0)
        credential = post(url, "api/control", {"cmd": "take"}, credential).get("credential", credential)
        post(url, "api/record", {"cmd": "stop"}, credential)
        stop.set()
        sent = await hs
        await lagger
        t_saves = time.perf_counter() + args.save_wait  # the saves still running get this long
        while (rec := get(url, "api/record"))["saving"] and time.perf_counter() < t_saves:
            await asyncio.sleep(2.0)
        saved, pending = rec["episodes"], rec["saving"]
        warm = [s for s in samples if s["t"] >= args.warmup]
        age = np.array([a for t, a in ages if t >= t_warm]) if ages else np.zeros(1)
        out = {
            "robot": args.robot,
            "minutes": args.minutes,
            "warmup_s": args.warmup,
            "reader_nice": reader_nice,
            "poses": "json" if args.json_poses else "binary",
            "rss_mb": rss_growth(warm[0]["rss"], samples[-1]["rss"]),
            "rss_mb_server_by_minute": [
                round(v, 1)
                for s in samples[::12]
                for k, v in s["rss"].items()
                if k.split()[0] == str(server.proc.pid)
            ],
            "rss_mb_group": {
                "after_warmup": round(sum(warm[0]["rss"].values()), 1),
                "end": round(sum(samples[-1]["rss"].values()), 1),
            },
            "tick_ms_max": max(s["tick_ms_max"] for s in warm),
            "period_ms_max": max(s["period_ms_max"] for s in warm),
            "loop_hz_min": min(s["loop_hz"] for s in warm),
            "gc_ms_max": max(s["gc_ms_max"] for s in warm),  # the collector's longest pass
            "gc_passes": samples[-1]["gc_passes"],
            "frames_skipped_late": sum(c.get("stale", 0) for c in samples[-1]["clients"]),
            "frames_sent_late": {
                why: sum(c.get(why, 0) for c in samples[-1]["clients"])
                for why in ("late_slow_camera", "late_grace")
            },
            "late_frames": late_frames_report(ages, lags, t_warm),
            "frames_read": len(ages),
            "frame_age_ms": {
                "p50": round(float(np.median(age)), 1),
                "p99": round(float(np.percentile(age, 99)), 1),
                "max": round(float(age.max()), 1),
            },
            "episodes": {
                "started": started,
                "saved": saved,
                "still_saving": pending,
                "lost": started - saved - pending,
                "last_save_s": rec["last_save_s"],
                "error": rec["error"],
            },
            "slow_ticks": slow_ticks_report(warm, events, "slow_ticks"),
            "long_gaps": slow_ticks_report(warm, events, "long_gaps"),
            **sent,
        }
        print(json.dumps(out, indent=1))
    finally:
        stop_server(server)


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))  # stop the server on the way out
    asyncio.run(main())
