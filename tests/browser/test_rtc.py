"""WebRTC for the headset (studio/server/rtc.py): signalling refusals, a peer in Python, and the
headset page (IWER) over WebRTC and over its websocket fallback, against a real server."""

from __future__ import annotations

import asyncio
import itertools
import json
import time
import urllib.error
import urllib.request

import numpy as np
import pytest

from tests.browser import test_xr
from tests.browser.conftest import ARTIFACTS, open_page, run_async, start_server, stop_server
from tests.browser.test_ui import controller, drag, feed_box, neck, take_control
from tests.browser.test_xr import IWER, SETUP, _each_eye_its_own_image, engage

pytestmark = pytest.mark.browser
server = test_xr.server  # the headset tests' server: eye markers, its own dataset


def _post(server, path: str, body: bytes, headers: dict[str, str] | None = None) -> tuple[int, dict]:
    req = urllib.request.Request(
        server.url + path, body, {"Content-Type": "application/json", **(headers or {})}, method="POST"
    )
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def _headsets(server) -> list[dict]:
    return list(server.get("api/stats")["xr"].values())


def test_the_signalling_endpoint_refuses_what_is_not_an_offer(server):
    assert server.get("api/rtc") == {"ice_servers": []}  # default: host candidates only
    cases = [
        (b"not json", "json"),
        (json.dumps({"type": "answer", "sdp": "v=0"}).encode(), "shape"),
        (json.dumps({"type": "offer", "sdp": 42}).encode(), "sdp"),
        (json.dumps({"type": "offer", "sdp": "hello"}).encode(), "sdp"),
        (json.dumps({"type": "offer", "sdp": "v=0\r\nm=video 9 UDP/TLS/RTP/SAVPF 96\r\n"}).encode(), "sdp"),
        # an SDP with both sections aiortc still cannot answer (no ICE credentials, no fingerprint)
        (
            json.dumps({"type": "offer", "sdp": "v=0\r\nm=video 9 X 96\r\nm=application 9 X x\r\n"}).encode(),
            "sdp",
        ),
    ]
    before = len(_headsets(server))
    for path in ("api/rtc/offer", "api/rtc/watch"):  # a headset's, a watching page's
        for body, reason in cases:
            status, answer = _post(server, path, body)
            assert (status, answer["reason"]) == (400, reason), (path, body, answer)
            assert answer["error"]
        # a page on another site cannot open a peer here (the same Origin check as every POST)
        status, answer = _post(server, path, cases[-1][0], {"Origin": "https://evil.example"})
        assert (status, answer["reason"]) == (403, "origin")
    assert len(_headsets(server)) == before  # a refused offer leaves no headset behind
    assert server.get("api/stats")["rtc"]["watchers"] == 0  # nor a watcher


POSE = {
    "v": 1,
    "type": "pose",
    "engaged": True,
    "head": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1.6, 0, 1],
    "hands": {"left": None, "right": None},
}


async def _negotiate(pc, endpoint: str) -> None:
    """Offer to the studio's ``endpoint`` (``api/rtc/offer`` or ``api/rtc/watch``), take its answer."""
    from aiortc import RTCSessionDescription

    await pc.setLocalDescription(await pc.createOffer())
    body = json.dumps({"type": pc.localDescription.type, "sdp": pc.localDescription.sdp}).encode()
    req = urllib.request.Request(endpoint, body, {"Content-Type": "application/json"})

    def post() -> dict:
        with urllib.request.urlopen(req, timeout=30) as r:
            return json.loads(r.read())

    answer = await asyncio.get_running_loop().run_in_executor(None, post)
    await pc.setRemoteDescription(RTCSessionDescription(answer["sdp"], answer["type"]))


async def _python_peer(url: str, messages: list[dict]) -> tuple[dict, tuple[int, int]]:
    """A headset in Python: offer, answer, the feed's first frame, ``messages`` on the channel."""
    from aiortc import RTCPeerConnection

    pc = RTCPeerConnection()
    try:
        pc.addTransceiver("video", direction="recvonly")
        channel = pc.createDataChannel("studio", ordered=False, maxRetransmits=0)
        opened, statuses = asyncio.Event(), []
        channel.on("open", opened.set)
        announced: list[dict] = []  # the frames the track carries, each with its capture time

        def on_message(m: str) -> None:
            msg = json.loads(m)
            (announced if msg["type"] == "frame" else statuses).append(msg)

        channel.on("message", on_message)
        tracks: asyncio.Queue = asyncio.Queue()
        pc.on("track", tracks.put_nowait)
        await _negotiate(pc, url + "api/rtc/offer")
        await asyncio.wait_for(opened.wait(), 20)
        frame = await asyncio.wait_for((await asyncio.wait_for(tracks.get(), 20)).recv(), 30)
        for m in messages:
            channel.send(json.dumps(m))
            await asyncio.sleep(0.05)
        t_end = time.time() + 10
        while not statuses and time.time() < t_end:
            await asyncio.sleep(0.1)
        await asyncio.sleep(0.5)
        assert announced and all(set(a) == {"type", "pts", "stamp", "seq", "marker"} for a in announced)
        # the RTP timestamps count from the first frame and grow with the camera's frames (the
        # channel is unordered: in order of the camera's seq)
        by_seq = sorted(announced, key=lambda a: a["seq"])
        assert by_seq[0]["pts"] >= 0
        assert all(b["pts"] > a["pts"] and b["stamp"] > a["stamp"] for a, b in itertools.pairwise(by_seq))
        return statuses[-1], (frame.width, frame.height)
    finally:
        await pc.close()


def test_a_watcher_over_webrtc_sees_the_feed_and_its_poses_are_checked_but_not_applied(server):
    me = server.take_control()  # someone else drives: the peer is a watcher
    try:
        before = server.get("api/stats")["rejected"].get("xr", {})
        messages = [
            {**POSE, "seq": 1},
            {**POSE, "seq": 1},  # not advancing: refused before the gate
            {**POSE, "seq": 2, "head": [0] * 16},  # not a pose
            {"v": 1, "type": "nonsense"},
            {**POSE, "seq": 3},
        ]
        status, (w, h) = run_async(_python_peer(server.url, messages))
        assert status["type"] == "status" and status["controls"] is False
        assert status["controller"].startswith("API")
        assert (w, h) == (2 * 320, 240)  # the stereo pair, left | right, as one video frame
        after = server.get("api/stats")["rejected"]["xr"]
        grew = {k: v - before.get(k, 0) for k, v in after.items() if v != before.get(k, 0)}
        assert grew.pop("not_in_control") == 2 and grew.pop("seq") == 1 and grew.pop("type") == 1, grew
        assert len(grew) == 1 and next(iter(grew)).startswith("head_"), grew
    finally:
        server.post("api/control", {"cmd": "release"}, me)
    server.wait(lambda: not _headsets(server), timeout=20, what="the peer to be forgotten")


async def _watch_over_webrtc(url: str, seconds: float, during) -> int:
    """A page that only watches (``/api/rtc/watch``), in Python: frames received over ``seconds``,
    with ``during()`` called at their end, while it still watches."""
    from aiortc import RTCPeerConnection

    pc = RTCPeerConnection()
    try:
        pc.addTransceiver("video", direction="recvonly")
        pc.createDataChannel("studio", ordered=False, maxRetransmits=0)
        tracks: asyncio.Queue = asyncio.Queue()
        pc.on("track", tracks.put_nowait)
        await _negotiate(pc, url + "api/rtc/watch")
        track = await asyncio.wait_for(tracks.get(), 20)
        await asyncio.wait_for(track.recv(), 30)
        n, t_end = 0, time.time() + seconds
        while time.time() < t_end:
            await asyncio.wait_for(track.recv(), 10)
            n += 1
        await asyncio.get_running_loop().run_in_executor(None, during)
        return n
    finally:
        await pc.close()


def test_the_loop_does_not_rest_while_a_page_watches_over_webrtc(server):
    """Nobody drives and nothing moves, so the loop rests; but the camera draws a frame every few
    ticks, and a page watching over WebRTC (not a feed client of the websocket) must not get the
    slow frames of a loop that ticks only now and then."""
    server.wait(lambda: server.get("api/stats")["resting"], timeout=30, what="the loop to rest")
    seen = {}

    def during() -> None:
        seen["stats"] = server.get("api/stats")

    frames = run_async(_watch_over_webrtc(server.url, 3.0, during))
    st = seen["stats"]
    assert st["resting"] is False and st["rtc"]["watchers"] == 1, st
    assert st["loop_hz"] > 30, st["loop_hz"]  # it ticks at its rate, not once per camera timeout
    assert frames >= 3, frames
    server.wait(lambda: server.get("api/stats")["resting"], timeout=30, what="the loop to rest again")


def move_hand(page, side: str, axis: str, delta: float, step: float = 0.03) -> None:
    """Move an emulated hand by ``delta`` m along ``axis`` as a hand moves: ``step`` at a time, a
    few frames apart (0.6 m/s). One step of 0.15 m is 18 m/s at a headset's fastest rate, a jump
    by the safety model's own measure, followed or not by how far apart the samples happened to
    arrive (a data channel delivers them bunched)."""
    n = max(1, round(abs(delta) / step))
    for _ in range(n):
        page.evaluate(f"window.__xr.hands.{side}.position.{axis} += {delta / n}")
        page.wait_for_timeout(50)


def _enter(browser, url: str, init: str = ""):
    if not IWER.exists():
        pytest.skip("iwer is not installed (bash .ci/run installs it: npm ci --prefix tests/browser)")
    ctx = browser.new_context(viewport={"width": 1000, "height": 700})
    ctx.add_init_script(init + "\n" + IWER.read_text() + "\n" + SETUP)
    page = ctx.new_page()
    page.goto(url)
    page.wait_for_function("!document.getElementById('enter').disabled", timeout=30000)
    page.click("#enter")
    page.wait_for_function("document.body.dataset.xr === 'running'", timeout=30000)
    return ctx, page


def _drives_and_draws(server, page, transport: str, shot: str) -> None:
    """Connected over ``transport``: it engages, its hand moves the arm, and it draws the feed."""
    page.wait_for_function(f"window.studioXR.transport === '{transport}'", timeout=60000)
    server.wait(lambda: (x := _headsets(server)) and x[0]["poses"] > 30 and x, timeout=60, what="poses")
    assert _headsets(server)[0]["transport"] == transport
    engage(page)
    server.wait(lambda: server.get("api/state")["control"]["key"].startswith("xr:"), what="control")

    def arm():  # the right arm's shoulder and elbow joints, whatever the robot calls them
        j = server.get("api/state")["joints"]
        return np.array(
            [
                q
                for n, q in sorted(j.items())
                if (n.startswith(("right_", "R_")) and "should" in n) or "elbow" in n
            ]
        )

    time.sleep(1.0)
    q0 = arm()
    move_hand(page, "right", "y", 0.15)
    move_hand(page, "right", "z", -0.1)
    server.wait(lambda: np.abs(arm() - q0).max() > 0.1, timeout=30, what="the right arm to move")
    page.wait_for_function("window.studioXR.drawn > 15", timeout=60000)
    x = _headsets(server)[0]
    # acknowledgements go unreliable on WebRTC, like poses: most arrive, not all, and not at once
    assert x["frames"] > 5 and x["rejected"] == {}, x
    if transport == "webrtc":
        assert page.evaluate("window.studioXR.decoded") > 10
    time.sleep(1.0)
    _each_eye_its_own_image(page, shot)  # not a black quad: each eye its own image


def test_the_headset_page_drives_and_draws_over_webrtc(server, browser):
    ctx, page = _enter(browser, server.url + "xr/")
    try:
        _drives_and_draws(server, page, "webrtc", "xr_rtc.png")
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "xr_rtc_page.png"))
    finally:
        ctx.close()
    server.wait(lambda: not _headsets(server), timeout=20, what="the headset to be forgotten")


def test_with_every_video_packet_sent_twice_the_headset_page_takes_one_of_each_and_draws(browser, tmp_path):
    """``--rtc-copies on`` (rtc.Copies; auto turns it on over a lossy link): Chromium's SRTP drops
    the second copy of each packet, and the page drives the arm and draws each eye its own image."""
    s = start_server("--eye-markers", "--rtc-copies", "on", "--dataset", str(tmp_path / "ds"))
    try:
        s.wait(lambda: s.get("api/health")["ok"], what="health")
        ctx, page = _enter(browser, s.url + "xr/")
        try:
            _drives_and_draws(s, page, "webrtc", "xr_rtc_copies.png")
            got = page.evaluate(
                """async () => {
                  const out = { rtp: 0, datagrams: 0 };
                  (await window.studioXR.rtc.pc.getStats()).forEach((r) => {
                    if (r.type === "inbound-rtp" && r.kind === "video") out.rtp += r.packetsReceived;
                    if (r.type === "transport") out.datagrams += r.packetsReceived;
                  });
                  return out;
                }"""
            )
            video = s.get("api/stats")["rtc"]["video"]
            assert video["copying"] == 1 and video["copied"] > 30, video
            # each video packet came twice and was taken once (the rest: DTLS, SCTP, RTCP)
            assert got["rtp"] > 30 and got["datagrams"] >= 1.8 * got["rtp"], got
        finally:
            ctx.close()
    finally:
        stop_server(s)


@pytest.mark.parametrize(
    ("query", "init"),
    [("?transport=ws", ""), ("", "delete window.RTCPeerConnection;")],
    ids=["forced", "no-webrtc"],
)
def test_without_webrtc_the_page_falls_back_to_the_websocket(server, browser, query, init):
    ctx, page = _enter(browser, server.url + "xr/" + query, init)
    try:
        _drives_and_draws(server, page, "websocket", "xr_ws_fallback.png")
    finally:
        ctx.close()
    server.wait(lambda: not _headsets(server), timeout=20, what="the headset to be forgotten")


# ---- the laptop UI's feed panel (web/ui/overlay.js, sharing web/ui/feed.js with the headset page)


def _panel_shows_each_eye(page) -> None:
    """The feed canvas shows the left image left and the right image right: the top-left corner
    of each half is that eye's test marker (red left, blue right; studio.camera.mark_eyes)."""
    left, right = page.evaluate(
        """() => {
        const c = document.getElementById('sf-canvas'), w = c.width / 2, h = c.height;
        const s = Math.max(4, Math.floor(Math.min(w, h) / 5)), m = 4; // the marker, inset by m
        const mean = (x0) => {
            const d = c.getContext('2d').getImageData(x0 + m, m, s - 2 * m, s - 2 * m).data;
            const rgb = [0, 0, 0];
            for (let i = 0; i < d.length; i += 4) for (let k = 0; k < 3; k++) rgb[k] += d[i + k];
            return rgb.map((v) => v / (d.length / 4));
        };
        return [mean(0), mean(w)];
    }"""
    )
    assert left[0] > 170 and left[1] < 80 and left[2] < 80, left  # red
    assert right[2] > 170 and right[0] < 80 and right[1] < 80, right  # blue


def _ages_ms(page) -> np.ndarray:
    """Capture to draw (ms) of every frame the page logged (same machine: one monotonic clock)."""
    offset = time.time() - time.monotonic()
    log = np.array(page.evaluate("StudioFeed.log"), dtype=float).reshape(-1, 2)
    return log[:, 0] - (log[:, 1] + offset) * 1e3


def via_webrtc(page) -> bool:
    return page.evaluate("window.studioFeed.transport === 'webrtc'")


def _ui_client(server, page) -> dict:
    tab = page.evaluate("sessionStorage.getItem('studio-tab')")
    return next(c for c in server.get("api/stats")["clients"] if c["tab"] == tab)


def test_the_ui_feed_panel_draws_the_video_track_and_its_socket_sends_no_frames(server, browser):
    before = server.get("api/stats")["rtc"]
    ctx, page = open_page(browser, server.url)
    try:
        page.wait_for_function("window.studioFeed.transport === 'webrtc'", timeout=60000)
        page.wait_for_function("window.studioFeed.drawn > 8", timeout=120000)  # slow on a loaded machine
        page.wait_for_function(
            "document.getElementById('sf-state').textContent === 'live (webrtc)'", timeout=60000
        )
        # this page's peer (and, on a starved machine, an attempt it gave up on that the server
        # still counts until the peer's silence ends it: rtc.SILENT_S). At load 12 on 2 cores the
        # viser page was seen to block its main thread 20 s while it built the scene: no ping, the
        # peer dropped, the panel on the websocket until a new peer, 40 s later
        rtc = server.wait(
            lambda: (
                (r := server.get("api/stats")["rtc"])["watchers"] >= before["watchers"] + 1
                and r["watcher_frames"] > before["watcher_frames"] + 2
                and via_webrtc(page)
                and r
            ),
            timeout=120,
            what="a watcher whose acknowledgements arrive",
        )
        assert rtc["watcher_rejected"] == {}, rtc
        assert _headsets(server) == []  # a watcher is no headset: no identity, no control
        for _ in range(3):  # the socket keeps quiet while the track is live
            sessions = page.evaluate("window.studioFeed.rtcSessions")
            sent = _ui_client(server, page)["sent"]
            drawn = page.evaluate("window.studioFeed.drawn")
            page.wait_for_function(f"window.studioFeed.drawn > {drawn + 3}", timeout=60000)
            if page.evaluate("window.studioFeed.rtcSessions") == sessions and via_webrtc(page):
                break  # the same peer all along (on a starved machine a peer may be lost and renewed)
        else:
            pytest.fail("the WebRTC peer never lasted three frames")
        assert _ui_client(server, page)["sent"] == sent
        _panel_shows_each_eye(page)
        # every frame's capture time is known (the RTP origin found) and plausible
        ages = _ages_ms(page)
        # a wrong RTP origin is hours off; a page starved of CPU draws frames seconds old (load 12 on 2 cores)
        assert len(ages) > 3 and 0 < np.median(ages) < 60_000, ages
        # drag-to-look still works: the socket carries it
        take_control(page)
        server.wait(lambda: controller(server) is not None, what="control")
        box, yaw = feed_box(page), neck(server)["neck_yaw_joint"]
        drag(page, box["x"] + box["width"] * 0.3, box["y"] + box["height"] * 0.5, box["width"] * 0.25, 0)
        server.wait(lambda: neck(server)["neck_yaw_joint"] < yaw - 0.05, what="neck yaw to turn right")
    finally:
        ctx.close()
    server.wait(
        lambda: server.get("api/stats")["rtc"]["watchers"] == before["watchers"],
        timeout=60,
        what="the watcher to go",
    )


@pytest.mark.parametrize(
    ("query", "init"),
    [("?transport=ws", ""), ("", "delete window.RTCPeerConnection;")],
    ids=["forced", "no-webrtc"],
)
def test_without_webrtc_the_ui_feed_panel_draws_the_websocket_feed(server, browser, query, init):
    ctx = browser.new_context(viewport={"width": 1280, "height": 800})
    if init:
        ctx.add_init_script(init)
    page = ctx.new_page()
    try:
        page.goto(server.url + query)
        page.wait_for_function(
            "window.studioFeed && window.studioFeed.transport === 'websocket'", timeout=60000
        )
        page.wait_for_function("window.studioFeed.drawn > 8", timeout=120000)  # slow on a loaded machine
        assert page.evaluate("window.studioFeed.rtc") is None
        assert page.evaluate("window.studioFeed.rxBytes") > 0
        page.wait_for_function(
            "document.getElementById('sf-state').textContent === 'live (websocket)'", timeout=60000
        )
        assert server.get("api/stats")["rtc"]["watchers"] == 0
        _panel_shows_each_eye(page)
        ages = _ages_ms(page)
        # a wrong RTP origin is hours off; a page starved of CPU draws frames seconds old (load 12 on 2 cores)
        assert len(ages) > 3 and 0 < np.median(ages) < 60_000, ages
    finally:
        ctx.close()
