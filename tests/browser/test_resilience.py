"""A client that reloads, disconnects or stops reading disturbs neither the loop nor the others."""

from __future__ import annotations

import socket
import time

import pytest

from studio.server.feed import FeedClient
from tests.browser.conftest import open_page, start_server, stop_server

pytestmark = pytest.mark.browser


def _stalled_websocket(port: int, path: str, protocol: str | None = None) -> socket.socket:
    """Open a websocket and then never read from it."""
    s = socket.create_connection(("127.0.0.1", port))
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    lines = [
        f"GET {path} HTTP/1.1",
        f"Host: 127.0.0.1:{port}",
        "Upgrade: websocket",
        "Connection: Upgrade",
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==",
        "Sec-WebSocket-Version: 13",
    ]
    if protocol:
        lines.append(f"Sec-WebSocket-Protocol: {protocol}")
    s.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
    return s


def test_reloading_disconnecting_and_stalled_clients_disturb_nothing(server, browser):
    port = int(server.url.rstrip("/").rsplit(":", 1)[1])
    # the watcher takes the feed on /ui/ws (not WebRTC's track), whose flow control is on trial here
    ctx, _watcher = open_page(browser, server.url + "?transport=ws")
    stalled: list[socket.socket] = []
    try:
        server.wait(
            lambda: any(c["acked"] > 5 for c in server.get("api/stats")["clients"]), what="feed frames"
        )
        stats0 = server.get("api/stats")
        mine = max(stats0["clients"], key=lambda c: c["acked"])
        # two clients that stop reading (the feed socket and viser's socket) ...
        stalled.extend([_stalled_websocket(port, "/ui/ws"), _stalled_websocket(port, "/", "viser-v1.1.1")])
        # ... one that reloads over and over, and one that comes and goes
        ctx2, flaky = open_page(browser, server.url)
        t0 = time.time()
        for _ in range(3):
            flaky.reload()
            time.sleep(1.0)
        ctx2.close()
        ctx3, _brief = open_page(browser, server.url)
        ctx3.close()
        time.sleep(3.0)
        elapsed = time.time() - t0
        stats1 = server.get("api/stats")
        # the loop kept ticking at its rate (within a generous margin for this 2-core machine)
        ticks = stats1["ticks"] - stats0["ticks"]
        assert ticks > 0.6 * 60 * elapsed, (ticks, elapsed)
        # the watching browser kept receiving frames all along
        now = next(c for c in stats1["clients"] if c["tab"] == mine["tab"])
        assert now["acked"] > mine["acked"] + 5
        # the stalled feed client (if the heartbeat has not dropped it yet) was sent no more than
        # the frames a client may have in flight: nothing piled up for it
        stuck = [c for c in stats1["clients"] if c["tab"] == ""]
        assert all(c["sent"] <= FeedClient.window for c in stuck), stuck
    finally:
        for s in stalled:
            s.close()
        ctx.close()


def test_clients_that_stopped_reading_neither_linger_nor_hold_the_server_at_exit():
    s = start_server()
    stalled: list[socket.socket] = []
    try:
        s.wait(lambda: s.get("api/health")["ok"], what="health", timeout=60)
        port = int(s.url.rstrip("/").rsplit(":", 1)[1])
        stalled = [_stalled_websocket(port, "/ui/ws"), _stalled_websocket(port, "/", "viser-v1.1.1")]
        s.wait(
            lambda: [c["sent"] for c in s.get("api/stats")["clients"]] == [FeedClient.window],
            what="the stalled client's window of frames",
        )
        # a peer that answers no ping is dropped (the heartbeat's ping, then half as long for the pong)
        s.wait(lambda: not s.get("api/stats")["clients"], timeout=30, what="the stalled client dropped")
        stalled.append(_stalled_websocket(port, "/ui/ws"))
        s.wait(lambda: s.get("api/stats")["clients"], what="a new stalled client")
        # SIGTERM (or Ctrl-C) with stalled clients still connected: the server stops promptly
        t0 = time.time()
        s.proc.terminate()
        s.proc.wait(timeout=15)
        assert time.time() - t0 < 10, time.time() - t0
        assert s.proc.returncode == 0, "".join(s.output)
    finally:
        for sock in stalled:
            sock.close()
        if s.proc.poll() is None:
            stop_server(s)
