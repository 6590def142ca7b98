"""The headset page across an emulated WAN, over WebRTC and over the websocket (issue 18 item 2).

One command, as root (it makes network namespaces)::

    sudo python benchmarks/wan.py                        # 60 s per link and transport, ~10 min
    sudo python benchmarks/wan.py --seconds 20 --links a  # quicker: loopback and link a only

What it builds: two network namespaces, ``studio-wan-s-PID`` (the studio: ``studio serve`` bound
to 127.0.0.1 there) and ``studio-wan-c-PID`` (headless Chromium with the headset page under IWER,
the emulated WebXR device the browser tests inject). They are joined by nothing but this script's
relay: a TUN device in each (10.77.0.1 and 10.77.0.2), and a process that reads every IP packet
from one and writes it to the other after the link's one-way delay (half the round trip each way),
dropping UDP packets (only UDP: the loss the issue names) at the link's loss rate. The rate limit
is the kernel's: a ``tbf`` qdisc on each TUN device (this kernel has no ``netem``). The page opens
``http://localhost:PORT/xr/`` in its namespace; a TCP forwarder there carries the connection over
the link to the studio's namespace, as ``ssh -L`` would (the studio answers loopback names only),
so the websocket crosses the emulated link as TCP, and WebRTC's UDP crosses it directly between
the page's and the studio's host candidates (no STUN/TURN needed on one link). The reference is
the same page in the studio's own namespace on loopback, in the same run. Everything stays inside
the namespaces, which are removed at the end (also on Ctrl-C or a failure).

Links: ``a`` 10 Mbit/s each way, 80 ms round trip, no loss; ``b`` 4 Mbit/s, 200 ms, 3 % loss on
UDP. Transports: ``webrtc`` (the page's default) and ``ws`` (``?transport=ws``).

Measured per link and transport over ``--seconds`` once the page draws (what the page itself
logs: ``StudioFeed.log`` in web/ui/feed.js, when each frame was drawn and when the camera captured
it; the same machine, so one monotonic clock):

- ``fps``: frames drawn per second by the page;
- ``p95_ms``: capture-to-draw latency p95 over the whole window; ``p95_10s_ms`` and
  ``p95_end_ms``: over the 10 s ending at 10 s and the 10 s ending at the end (flatness);
- ``mbit_s``: the feed's bitrate as the page received it (RTP bytes, or websocket messages);
- ``drawn_per_rendered``: frames drawn over frames the studio's camera rendered meanwhile (on two
  shared cores the camera, not the link, often sets the pace; this is the transport's share);
- ``poses_arrived``: poses the studio received over those the page sent;
- ``video``: what the studio's video encoder did meanwhile (``/api/stats`` ``rtc.video``: frames,
  keyframes, new encoders, the page's keyframe requests and those deferred, bitrate changes, and the
  copies: peers sending each packet twice at the end, times they began, packets copied);
- ``studio``: the camera's render and JPEG times and the control loop's rate at the end.

On two cores the page's software WebGL and video decoding (Chromium's GPU process runs at nice
-8) take the CPU the studio's camera would render with, and how much differs from run to run and
link to link. ``--headset-cpus 1`` stands in for a headset with a processor of its own: the page's
browser runs on those CPUs only, the studio and the relay on the others.

Targets, per link against the same transport on loopback: fps >= 90 % of loopback's, p95 <=
loopback's + the round trip + 100 ms, p95 at the end <= 1.2 x p95 at 10 s. Prints a Markdown table
and the JSON (``--json FILE`` writes it too).
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import ctypes
import fcntl
import json
import os
import random
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))  # this checkout's studio (and its tests' IWER set-up), else an installed one
SERVER_IP, CLIENT_IP = "10.77.0.1", "10.77.0.2"
TUN = "wan0"
CLONE_NEWNET = 0x40000000
TUNSETIFF, IFF_TUN, IFF_NO_PI = 0x400454CA, 0x0001, 0x1000


@dataclass(frozen=True)
class Link:
    name: str
    mbit: float
    rtt_ms: float
    udp_loss: float

    def __post_init__(self) -> None:
        if self.mbit <= 0 or self.rtt_ms < 0 or not 0 <= self.udp_loss < 1:
            raise ValueError(f"link {self.name}: rate > 0, round trip >= 0, loss in [0, 1)")


LINKS = {
    "a": Link("a: 10 Mbit/s, 80 ms RTT", 10.0, 80.0, 0.0),
    "b": Link("b: 4 Mbit/s, 200 ms RTT, 3 % UDP loss", 4.0, 200.0, 0.03),
}
#: The bottleneck's queue: tbf holds at most this much delay's worth of packets, then drops.
TBF_LATENCY_MS = 50


def _run(*cmd: str) -> None:
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {r.stderr.strip() or r.stdout.strip()}")


# ---- the relay (its own process: `wan.py _relay ...`) --------------------------------------------
_libc = ctypes.CDLL(None, use_errno=True)


@contextlib.contextmanager
def _netns(name: str) -> Iterator[None]:
    """This thread in network namespace ``name`` (sockets and TUN files made now stay in it)."""
    own = os.open("/proc/self/ns/net", os.O_RDONLY)
    fd = os.open(f"/run/netns/{name}", os.O_RDONLY)
    try:
        if _libc.setns(fd, CLONE_NEWNET) != 0:
            raise OSError(ctypes.get_errno(), f"setns {name}")
        yield
    finally:
        _libc.setns(own, CLONE_NEWNET)
        os.close(fd)
        os.close(own)


def _tun(ns: str, address: str, link: Link | None) -> int:
    """A TUN device in ``ns`` with ``address``/24, rate-limited by tbf (None: not limited)."""
    with _netns(ns):
        fd = os.open("/dev/net/tun", os.O_RDWR | os.O_NONBLOCK)
        fcntl.ioctl(fd, TUNSETIFF, struct.pack("16sH", TUN.encode(), IFF_TUN | IFF_NO_PI))
    _run("ip", "-n", ns, "addr", "add", f"{address}/24", "dev", TUN)
    _run("ip", "-n", ns, "link", "set", TUN, "up", "mtu", "1500")
    if link is not None:
        rate = f"{link.mbit * 1000:.0f}kbit"
        burst = max(4 * 1514, int(link.mbit * 1e6 / 8 * 0.002))  # 2 ms of line rate, a few packets at least
        _run(
            "ip", "netns", "exec", ns, "tc", "qdisc", "replace", "dev", TUN, "root", "tbf",
            "rate", rate, "burst", str(burst), "latency", f"{TBF_LATENCY_MS}ms",
        )  # fmt: skip
    return fd


def _is_udp(pkt: bytes) -> bool:
    version = pkt[0] >> 4
    return (version == 4 and pkt[9] == 17) or (version == 6 and pkt[6] == 17)


async def _pipe(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
    with contextlib.suppress(ConnectionError, OSError):
        while data := await reader.read(1 << 16):
            writer.write(data)
            await writer.drain()
    writer.close()


async def _forward(listen_ns: str, listen: tuple[str, int], connect_ns: str, target: tuple[str, int]) -> None:
    """A TCP forwarder: accepted in one namespace, connected from another (as ssh -L does)."""

    async def on_client(r: asyncio.StreamReader, w: asyncio.StreamWriter) -> None:
        with _netns(connect_ns):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.setblocking(False)
        s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        try:
            await asyncio.get_running_loop().sock_connect(s, target)
        except OSError:
            s.close()
            w.close()
            return
        r2, w2 = await asyncio.open_connection(sock=s)
        w.get_extra_info("socket").setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        await asyncio.gather(_pipe(r, w2), _pipe(r2, w))

    with _netns(listen_ns):
        ls = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    ls.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    ls.bind(listen)
    ls.listen(64)
    ls.setblocking(False)
    server = await asyncio.start_server(on_client, sock=ls)
    await server.serve_forever()


async def _relay(ns_s: str, ns_c: str, port: int, link: Link | None, seed: int) -> None:
    loop = asyncio.get_running_loop()
    fd_s, fd_c = _tun(ns_s, SERVER_IP, link), _tun(ns_c, CLIENT_IP, link)
    rng = random.Random(seed)
    delay = 0.0 if link is None else link.rtt_ms / 2e3
    loss = 0.0 if link is None else link.udp_loss
    counts = {"packets": 0, "udp_dropped": 0}

    def pump(src: int, dst: int) -> None:
        while True:
            try:
                pkt = os.read(src, 1 << 16)
            except BlockingIOError:
                return
            counts["packets"] += 1
            if loss and _is_udp(pkt) and rng.random() < loss:
                counts["udp_dropped"] += 1
                continue
            if delay:
                loop.call_later(delay, _write, dst, pkt)
            else:
                _write(dst, pkt)

    def _write(fd: int, pkt: bytes) -> None:
        with contextlib.suppress(BlockingIOError, OSError):
            os.write(fd, pkt)

    loop.add_reader(fd_s, pump, fd_s, fd_c)
    loop.add_reader(fd_c, pump, fd_c, fd_s)
    tasks = [
        asyncio.create_task(_forward(ns_s, (SERVER_IP, port), ns_s, ("127.0.0.1", port))),
        asyncio.create_task(_forward(ns_c, ("127.0.0.1", port), ns_c, (SERVER_IP, port))),
    ]
    stop = asyncio.Event()
    loop.add_signal_handler(signal.SIGTERM, stop.set)
    loop.add_signal_handler(signal.SIGINT, stop.set)
    await asyncio.sleep(0.2)
    print("ready", flush=True)
    await stop.wait()
    for t in tasks:
        t.cancel()
    print(json.dumps(counts), flush=True)


# ---- the page (its own process in a namespace: `wan.py _client ...`) -----------------------------
def _client(url: str, seconds: float, out: Path) -> None:
    import urllib.request

    from playwright.sync_api import sync_playwright

    from tests.browser.conftest import CHROMIUM, CHROMIUM_ARGS
    from tests.browser.test_xr import IWER, SETUP

    offset = time.time() - time.monotonic()  # the studio's perf_counter is this machine's monotonic clock
    errors: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        ctx = browser.new_context(viewport={"width": 1000, "height": 700})
        ctx.add_init_script(IWER.read_text() + "\n" + SETUP)
        page = ctx.new_page()

        def on_console(m) -> None:
            if m.type == "error":
                errors.append(m.text)

        page.on("console", on_console)
        page.on("pageerror", lambda e: errors.append(str(e)))
        t_end = time.time() + 120
        while True:  # the studio may still be starting, or still hold the last run's headset
            try:
                with urllib.request.urlopen(url.split("/xr/")[0] + "/api/stats", timeout=10) as r:
                    if not json.loads(r.read())["xr"]:
                        break
            except OSError:
                pass
            if time.time() > t_end:
                raise RuntimeError(f"the studio at {url} did not answer, or kept a headset")
            time.sleep(1.0)
        while True:
            try:
                page.goto(url, timeout=20000)
                break
            except Exception:  # Playwright's error for a refused or reset connection
                if time.time() > t_end:
                    raise
                time.sleep(1.0)
        page.wait_for_function("!document.getElementById('enter').disabled", timeout=60000)
        page.click("#enter")
        page.wait_for_function("document.body.dataset.xr === 'running'", timeout=60000)
        page.wait_for_function("window.studioXR.drawn > 5", timeout=90000)

        def sample() -> dict:
            return {
                "t": time.time(),
                "drawn": page.evaluate("window.studioXR.drawn"),
                "bytes": page.evaluate(
                    "async () => window.studioXR.rtc ? await window.studioXR.rtc.bytes() : window.studioXR.rxBytes"
                ),
                "transport": page.evaluate("window.studioXR.transport"),
                "rendered": page.evaluate(
                    "async () => (await (await fetch('/api/stats')).json()).frames_rendered"
                ),
                # what the studio's video encoders did (summed over its peers since it started)
                "video": page.evaluate("async () => (await (await fetch('/api/stats')).json()).rtc.video"),
            }

        s0 = sample()
        time.sleep(seconds)
        s1 = sample()
        log = np.array(page.evaluate("StudioFeed.log"), dtype=float).reshape(-1, 2)
        stats = page.evaluate("async () => (await fetch('/api/stats')).json()")
        held = page.evaluate("window.studioXR.posesHeld")
        browser.close()
    t0_ms, t1_ms = s0["t"] * 1e3, s1["t"] * 1e3
    window = log[(log[:, 0] >= t0_ms) & (log[:, 0] <= t1_ms)]
    age = window[:, 0] - (window[:, 1] + offset) * 1e3

    def p95(lo: float, hi: float) -> float | None:
        sel = age[(window[:, 0] >= lo) & (window[:, 0] <= hi)]
        return round(float(np.percentile(sel, 95)), 1) if len(sel) else None

    dt = s1["t"] - s0["t"]
    headsets = list(stats.get("xr", {}).values())
    rendered_hz = (s1["rendered"] - s0["rendered"]) / dt
    result = {
        "transport": s1["transport"],
        "transport_at_start": s0["transport"],
        "seconds": round(dt, 1),
        "fps": round((s1["drawn"] - s0["drawn"]) / dt, 2),
        "rendered_hz": round(rendered_hz, 2),  # what the studio's camera made meanwhile
        "drawn_per_rendered": round((s1["drawn"] - s0["drawn"]) / dt / rendered_hz, 3)
        if rendered_hz
        else None,
        "frames_timed": len(age),
        "p50_ms": round(float(np.median(age)), 1) if len(age) else None,
        "p95_ms": p95(t0_ms, t1_ms),
        "p95_10s_ms": p95(t0_ms, t0_ms + 10e3),
        "p95_end_ms": p95(t1_ms - 10e3, t1_ms),
        "mbit_s": round((s1["bytes"] - s0["bytes"]) * 8 / dt / 1e6, 3),
        "headsets": headsets,
        # poses the studio received of those the page sent (its last sequence number)
        "poses_arrived": round(headsets[0]["poses"] / headsets[0]["last_seq"], 3)
        if len(headsets) == 1 and headsets[0]["last_seq"]
        else None,
        "poses_held": held,  # not sent: the data channel still queued the one before
        # the studio at the end: the camera's newest render and JPEG times, the control loop's rate
        "studio": {k: stats.get(k) for k in ("render_ms", "encode_ms", "loop_hz", "tick_ms_p99")},
        # the encoders meanwhile: frames, keyframes (asked for or a new encoder's), new encoders,
        # keyframe requests and those deferred, bitrate changes made and held; the newest bitrate;
        # peers sending copies at the end, times copies began, packets copied (rtc.Copies)
        "video": {
            k: v1 - s0["video"].get(k, 0) if k not in ("bitrate", "bitrate_asked", "copying") else v1
            for k, v1 in s1["video"].items()
        },
        "page_errors": errors[:20],
    }
    out.write_text(json.dumps(result))


# ---- the run -----------------------------------------------------------------------------------
def _studio_env() -> dict[str, str]:
    """The environment the children run in: the same ``studio`` this script imports."""
    import studio

    root = str(Path(studio.__file__).resolve().parent.parent)
    path = os.environ.get("PYTHONPATH", "")
    return {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "PYTHONPATH": os.pathsep.join(
        p for p in (root, path) if p
    )}  # fmt: skip


def _pinned(cpus: str | None) -> list[str]:
    """The command prefix that runs a command on ``cpus`` only (none: anywhere)."""
    return [] if cpus is None else ["taskset", "-c", cpus]


def _start_studio(ns: str, port: int, args: argparse.Namespace, log: Path) -> subprocess.Popen[bytes]:
    exe = shutil.which("studio")
    cmd = [*_pinned(args.studio_cpus), *([exe] if exe else [sys.executable, "-m", "studio.cli"])]
    cmd += ["serve", "--port", str(port), "--width", str(args.width), "--height", str(args.height)]
    cmd += ["--render-rate", str(args.render_rate), *args.studio_arg]
    with log.open("wb") as f:
        return subprocess.Popen(
            ["ip", "netns", "exec", ns, *cmd], stdout=f, stderr=subprocess.STDOUT, env=_studio_env(),
            start_new_session=True,
        )  # fmt: skip


def _stop(proc: subprocess.Popen, timeout: float = 15.0) -> None:
    if proc.poll() is not None:
        return
    proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # the process group it was started in, only
        proc.wait(timeout=5)


def _start_relay(
    ns_s: str, ns_c: str, port: int, link: Link | None, seed: int, cpus: str | None
) -> subprocess.Popen[str]:
    spec = "none" if link is None else json.dumps(asdict(link))
    proc = subprocess.Popen(
        [*_pinned(cpus), sys.executable, __file__, "_relay", ns_s, ns_c, str(port), spec, str(seed)],
        stdout=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip
    assert proc.stdout is not None
    line = proc.stdout.readline().strip()
    if line != "ready":
        _stop(proc)
        raise RuntimeError(f"the relay did not start: {line!r}")
    return proc


def _page(ns: str, port: int, transport: str, seconds: float, tmp: Path, cpus: str | None) -> dict:
    out = tmp / f"page-{ns}-{transport}.json"
    query = "?transport=ws" if transport == "ws" else ""
    cmd = [
        *_pinned(cpus),
        sys.executable,
        __file__,
        "_client",
        f"http://localhost:{port}/xr/{query}",
        str(seconds),
        str(out),
    ]
    r = subprocess.run(["ip", "netns", "exec", ns, *cmd], env=_studio_env(), timeout=seconds + 300)
    if r.returncode != 0 or not out.exists():
        raise RuntimeError(f"the page in {ns} ({transport}) failed (exit {r.returncode})")
    return json.loads(out.read_text())


def _flat(row: dict) -> bool | None:
    if not (row["p95_10s_ms"] and row["p95_end_ms"]):
        return None
    return bool(row["p95_end_ms"] <= 1.2 * row["p95_10s_ms"])


def _verdict(row: dict, ref: dict, link: Link) -> dict[str, bool | None]:
    """The three targets, against the same transport on loopback (None: not measurable)."""
    lat = (
        None
        if row["p95_ms"] is None or ref["p95_ms"] is None
        else row["p95_ms"] <= ref["p95_ms"] + link.rtt_ms + 100
    )
    return {"fps": bool(row["fps"] >= 0.9 * ref["fps"]), "latency": lat, "flat": _flat(row)}


def _table(rows: list[dict]) -> str:
    def ok(x: bool | None) -> str:
        return "–" if x is None else ("met" if x else "**missed**")

    lines = [
        "| link | transport | frames drawn/s | camera Hz | drawn / rendered | p50 ms | p95 ms | p95 first 10 s "
        "| p95 last 10 s | Mbit/s | packets copied | poses arrived | fps >= 90 % of loopback "
        "| p95 <= loopback + RTT + 100 ms | p95 flat (<= 1.2x) |",
        "|" + "---|" * 15,
    ]
    for r in rows:
        v = r.get("verdict")
        lines.append(
            f"| {r['link']} | {r['transport']} | {r['fps']} | {r['rendered_hz']} | {r['drawn_per_rendered']} "
            f"| {r['p50_ms']} | {r['p95_ms']} | {r['p95_10s_ms']} | {r['p95_end_ms']} | {r['mbit_s']} "
            f"| {r['video'].get('copied', '–') if r['transport'] == 'webrtc' else '–'} | {r['poses_arrived']} "
            f"| {ok(v['fps']) if v else 'reference'} "
            f"| {ok(v['latency']) if v else 'reference'} | {ok(_flat(r))} |"
        )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=60.0, help="measured per link and transport (s)")
    ap.add_argument("--links", default="ab", help="which links besides loopback: a, b or ab")
    ap.add_argument("--transports", default="webrtc,ws", help="webrtc, ws or both (comma-separated)")
    ap.add_argument("--width", type=int, default=640, help="camera width per eye (px)")
    ap.add_argument("--height", type=int, default=480, help="camera height per eye (px)")
    ap.add_argument("--render-rate", type=float, default=30.0, help="camera rate asked (Hz)")
    ap.add_argument("--port", type=int, default=8712)
    ap.add_argument("--seed", type=int, default=0, help="the relay's loss draws")
    ap.add_argument("--json", type=Path, default=None, help="also write the results here")
    ap.add_argument("--studio-arg", action="append", default=[], help="one more argument to studio serve")
    ap.add_argument(
        "--headset-cpus",
        default=None,
        help="CPUs (taskset's list, e.g. 1) for the page alone; the rest for the studio",
    )
    args = ap.parse_args()
    args.studio_cpus = None
    if args.headset_cpus is not None:
        try:
            page_cpus = {int(c) for c in args.headset_cpus.split(",")}
        except ValueError:
            ap.error(f"--headset-cpus: a comma-separated list of CPU numbers, not {args.headset_cpus!r}")
        rest = sorted(os.sched_getaffinity(0) - page_cpus)
        if not rest or not page_cpus <= os.sched_getaffinity(0):
            ap.error(
                f"--headset-cpus {args.headset_cpus}: leave the studio a CPU, of {sorted(os.sched_getaffinity(0))}"
            )
        args.studio_cpus = ",".join(map(str, rest))
    transports = [t.strip() for t in args.transports.split(",") if t.strip()]
    bad = [t for t in transports if t not in ("webrtc", "ws")] + [k for k in args.links if k not in LINKS]
    if bad or not transports or args.seconds < 12:
        ap.error(
            f"transports: webrtc, ws; links: {', '.join(LINKS)}; seconds >= 12 (got {bad or args.seconds})"
        )
    if os.geteuid() != 0:
        sys.exit("wan.py makes network namespaces: run it as root")
    for tool in ("ip", "tc"):
        if shutil.which(tool) is None:
            sys.exit(f"wan.py needs `{tool}` (iproute2)")

    # a SIGTERM ends the run as Ctrl-C does: through the finally below, which removes the namespaces
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    ns_s, ns_c = f"studio-wan-s-{os.getpid()}", f"studio-wan-c-{os.getpid()}"
    made: list[str] = []
    procs: list[subprocess.Popen] = []
    rows: list[dict] = []
    tmp = Path(tempfile.mkdtemp(prefix="studio-wan-"))
    load_before = os.getloadavg()
    try:
        for ns in (ns_s, ns_c):
            _run("ip", "netns", "add", ns)
            made.append(ns)
            _run("ip", "-n", ns, "link", "set", "lo", "up")
            _run("ip", "netns", "exec", ns, "sysctl", "-qw", "net.ipv6.conf.all.disable_ipv6=1")
        relay = _start_relay(ns_s, ns_c, args.port, None, args.seed, args.headset_cpus)
        procs.append(relay)
        studio = _start_studio(ns_s, args.port, args, tmp / "studio.log")
        procs.append(studio)
        refs: dict[str, dict] = {}
        for key in ["loopback", *args.links]:
            link = LINKS.get(key)
            if link is not None:  # a fresh relay with this link's settings (the TUN devices with it)
                _stop(relay)
                procs.remove(relay)
                relay = _start_relay(ns_s, ns_c, args.port, link, args.seed, args.headset_cpus)
                procs.append(relay)
            for transport in transports:
                print(f"-- {key} {transport} ({args.seconds:.0f} s)", file=sys.stderr, flush=True)
                row = _page(
                    ns_s if link is None else ns_c, args.port, transport, args.seconds, tmp, args.headset_cpus
                )
                row |= {"link": "loopback" if link is None else link.name, "asked": transport}
                if link is None:
                    refs[transport] = row
                else:
                    row["verdict"] = _verdict(row, refs[transport], link)
                rows.append(row)
                print(json.dumps(row), file=sys.stderr, flush=True)
        _stop(relay)
        procs.remove(relay)
        assert relay.stdout is not None
        relay_counts = relay.stdout.read().strip()
    finally:
        signal.signal(
            signal.SIGTERM, signal.SIG_IGN
        )  # a second one (timeout's, a group's) must not cut this short
        for proc in reversed(procs):
            _stop(proc)
        for ns in made:
            subprocess.run(["ip", "netns", "del", ns], check=False)
        studio_log = (tmp / "studio.log").read_text(errors="replace") if (tmp / "studio.log").exists() else ""
        shutil.rmtree(tmp, ignore_errors=True)
    m = re.search(r"studio: (.*)", studio_log)
    result = {
        "studio": m.group(1) if m else None,
        "camera": f"{args.height}x{args.width} per eye, {args.render_rate:g} Hz asked",
        "seconds": args.seconds,
        "load_before": [round(x, 2) for x in load_before],
        "load_after": [round(x, 2) for x in os.getloadavg()],
        "cpus": os.cpu_count(),
        "headset_cpus": args.headset_cpus,  # the page's alone (None: shared with the studio)
        "studio_args": args.studio_arg,
        "tbf_latency_ms": TBF_LATENCY_MS,
        "relay_last_link": relay_counts,
        "rows": rows,
    }
    print(_table(rows))
    print(json.dumps(result, indent=2))
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "_relay":
        ns_s, ns_c, port, spec, seed = sys.argv[2:7]
        lk = None if spec == "none" else Link(**json.loads(spec))
        asyncio.run(_relay(ns_s, ns_c, int(port), lk, int(seed)))
    elif len(sys.argv) > 1 and sys.argv[1] == "_client":
        _client(sys.argv[2], float(sys.argv[3]), Path(sys.argv[4]))
    else:
        main()
