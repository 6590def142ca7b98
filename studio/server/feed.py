"""The stereo feed over websockets, and the browser UI's socket ``/ui/ws``.

Every reader (a browser's overlay on ``/ui/ws``, a headset on ``/xr/ws``) is a
:class:`FeedClient` in :attr:`Studio.feeds <studio.server.actions.Studio.feeds>`. One hub task
wakes them all when the camera has a new frame; each reader's sender then sends the newest frame
(header :data:`studio.server.wire.FEED_HEADER`, then the JPEG) if fewer than its window are in
flight, unacknowledged. The page acknowledges each frame it draws, which gives the round trip and
the capture-to-receipt latency. ``/ui/ws`` also carries the page's identity (the credential its
panel shows), the look pad's drags, the keyboard's recording shortcuts, and where the page takes
the feed (``{"type": "feed", "via": "webrtc"}`` pauses the JPEGs while it watches the WebRTC
track).
"""

from __future__ import annotations

import asyncio
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from aiohttp import WSMsgType, web

from studio import timing
from studio.camera import StereoFrame
from studio.errors import InputError, StudioError
from studio.server import wire
from studio.server.actions import Studio
from studio.server.commands import RecordCommand, parse
from studio.server.control import Actor, Refused
from studio.server.replies import HEARTBEAT_S, close, socket_error

#: How many frames a reader may have in flight; see :class:`FeedClient`.
WINDOW = 2
#: A frame that would reach its reader older than this (s since its state was captured: its age
#: when its turn to go out comes, plus the way there, half the round trip the reader's
#: acknowledgements measure, plus ARRIVAL_MARGIN_S), made late on the way out (a pause of this
#: process) rather than by the camera, is not sent: the next one is due within a frame period and
#: will be fresh, and a late picture of the robot misleads the operator more than a moment's
#: wait. A camera and link that are themselves this slow (a loaded machine, a long way) have
#: every frame sent: skipping would not make the next one fresher...
MAX_AGE_S = 0.1
#: the way to a reader varies from frame to frame by about this much (s; the reader's own pauses)
ARRIVAL_MARGIN_S = 0.01
#: ... where "this slow" is a camera whose frames typically take, with the way to the reader,
#: over this share of MAX_AGE_S: a late frame from a faster one is skipped, as the next arrives
#: in time.
SLOW_CAMERA_SHARE = 0.8
#: ... and so has a reader that has had no frame this long (s): a late picture beats a frozen one.
STALE_GRACE_S = 0.5


@dataclass
class FeedClient:
    """One reader of the feed: at most ``window`` frames in flight (sent, not yet acknowledged);
    newer frames replace unsent ones. Two in flight let a client decode one frame while the
    next travels (a client whose decode takes longer than a frame would otherwise idle a round
    trip per frame); latency stays bounded by the window, and a stalled client gets no more."""

    ws: web.WebSocketResponse
    tab: str = ""
    actor: Actor | None = None  # the viser client this page proved it is (its credential)
    robot: int = 0  # whose eyes it reads: the scene's robot of that index
    event: asyncio.Event = field(default_factory=asyncio.Event)
    inflight: set[int] = field(default_factory=set)
    window: int = WINDOW
    paused: bool = False  # the page takes the feed over WebRTC (rtc.py): no JPEGs here meanwhile
    sent_at: dict[int, float] = field(default_factory=dict)
    last_sent_seq: int = -1
    sent: int = 0
    acked: int = 0
    dropped: int = 0
    stale: int = 0  # frames not sent for their age (MAX_AGE_S)
    late_slow_camera: int = 0  # frames sent to arrive late: the camera and the way are that slow
    late_grace: int = 0  # ... or because this reader had had no frame for STALE_GRACE_S
    last_sent_at: float = 0.0
    latency_ms: deque[float] = field(default_factory=lambda: deque(maxlen=120))
    pose_to_photon_ms: deque[float] = field(default_factory=lambda: deque(maxlen=120))
    rtt_ms: deque[float] = field(default_factory=lambda: deque(maxlen=120))
    ack_times: deque[float] = field(default_factory=lambda: deque(maxlen=60))
    connected_at: float = field(default_factory=time.time)
    frame_capture: dict[int, float] = field(default_factory=dict)
    transit_ms: deque[float] = field(default_factory=lambda: deque(maxlen=60))  # one way, per ack
    transit_s: float = 0.0  # their median: how long a frame takes to reach this reader

    def stats(self) -> dict[str, Any]:
        fps = timing.rate(self.ack_times)
        lat = np.asarray(self.latency_ms) if self.latency_ms else None
        rtt = np.asarray(self.rtt_ms) if self.rtt_ms else None
        return {
            "tab": self.tab,
            "robot": self.robot,  # whose eyes it reads
            "viser_client": self.actor.number if self.actor is not None else None,
            "fps": round(fps, 2),
            "sent": self.sent,
            "acked": self.acked,
            "dropped": self.dropped,
            "stale": self.stale,
            "late_slow_camera": self.late_slow_camera,
            "late_grace": self.late_grace,
            "latency_ms_p50": None if lat is None else round(float(np.median(lat)), 2),
            "latency_ms_p95": None if lat is None else round(float(np.percentile(lat, 95)), 2),
            "latency_ms_p99": None if lat is None else round(float(np.percentile(lat, 99)), 2),
            "rtt_ms_p50": None if rtt is None else round(float(np.median(rtt)), 2),
            "pose_to_photon_ms_p50": (
                round(float(np.median(self.pose_to_photon_ms)), 2) if self.pose_to_photon_ms else None
            ),
        }

    def too_late(self, f: StereoFrame, now: float, typical_ms: float | None = None) -> bool:
        """Whether ``f`` should not go out at ``now``: it would reach this reader older than
        MAX_AGE_S (its age, ``transit_s`` and ARRIVAL_MARGIN_S), while the camera typically makes a
        frame fast enough for the next to arrive in time (``typical_ms``, its recent median; this
        frame's own time by default: together with the transit under SLOW_CAMERA_SHARE of
        MAX_AGE_S), and this reader had a frame within STALE_GRACE_S. A late frame that goes out
        anyway is counted by why (``late_slow_camera``, ``late_grace``)."""
        if now - f.stamp + self.transit_s + ARRIVAL_MARGIN_S <= MAX_AGE_S:
            return False
        make_s = (f.render_ms + f.encode_ms if typical_ms is None else typical_ms) / 1e3
        if make_s + self.transit_s >= SLOW_CAMERA_SHARE * MAX_AGE_S:
            self.late_slow_camera += 1
            return False
        if now - self.last_sent_at >= STALE_GRACE_S:
            self.late_grace += 1
            return False
        return True

    def on_ack(self, m: dict[str, Any]) -> None:
        """The page drew (or skipped) feed frame ``seq``: the next may go out."""
        seq = wire.integer(m, "seq")
        proc = wire.number(m, "proc_ms", 0.0) / 1e3
        p2p = wire.number(m, "pose_to_photon_ms", None)
        now = time.perf_counter()
        if seq in self.inflight:
            # a page decodes only its newest frame: older ones in flight were skipped there
            self.inflight = {s for s in self.inflight if s > seq}
            self.acked += 1
            self.ack_times.append(now)
            sent = self.sent_at.pop(seq, None)
            cap = self.frame_capture.pop(seq, None)
            if sent is not None and cap is not None:
                rtt = now - sent
                self.rtt_ms.append(rtt * 1e3)
                # capture -> receipt: time until sent, plus half the round trip without the
                # client's decode and draw time
                one_way = max(0.0, rtt - proc) / 2
                self.latency_ms.append(((sent - cap) + one_way) * 1e3)
                self.transit_ms.append(one_way * 1e3)
                self.transit_s = float(np.median(self.transit_ms)) / 1e3
            if p2p is not None and 0 <= p2p < 60_000:
                self.pose_to_photon_ms.append(p2p)
            self.event.set()


class Feed:
    """The feed's hub and senders, and the browser UI's socket."""

    def __init__(self, studio: Studio) -> None:
        self.studio = studio
        self._hub: asyncio.Task[None] | None = None

    @property
    def clients(self) -> dict[int, FeedClient]:
        """The feed's readers, by viser client id: the studio holds them (``Studio.feeds``), so
        that its stats and handovers see them; the feed only adds and drops them."""
        return self.studio.feeds

    async def start(self) -> None:
        self._hub = asyncio.create_task(self._run_hub())

    async def shutdown(self) -> None:
        if self._hub is not None:
            self._hub.cancel()
        await asyncio.gather(*(close(c.ws) for c in list(self.clients.values())))

    def serve(self, cid: int, client: FeedClient) -> asyncio.Task[None]:
        """Register a reader and start its sender (cancel the task and ``leave`` when it goes)."""
        self.clients[cid] = client
        return asyncio.create_task(self._sender(client))

    def leave(self, cid: int) -> None:
        self.clients.pop(cid, None)

    async def _run_hub(self) -> None:
        """Wake every reader when its robot's camera has a new frame (polling the latest slots)."""
        last: dict[int, int] = {}  # by camera (id): the newest frame's seq readers were woken for
        while True:
            await asyncio.sleep(0.004 if self.clients else 0.1)  # nobody to feed: barely wake
            sessions = self.studio.sessions
            for k, session in enumerate(sessions):
                readers = [c for c in self.clients.values() if c.robot == k]
                if not readers:
                    continue
                cam = session.camera
                cam.demand()
                f = cam.latest()
                if f is not None and f.seq != last.get(id(cam), -1):
                    last[id(cam)] = f.seq
                    for c in readers:
                        c.event.set()
            if len(last) > 2 * len(sessions):  # cameras of sessions switched away from
                live = {id(s.camera) for s in sessions}
                last = {i: q for i, q in last.items() if i in live}

    async def _sender(self, c: FeedClient) -> None:
        try:
            while not c.ws.closed:
                await c.event.wait()
                c.event.clear()
                sessions = self.studio.sessions
                cam = sessions[min(c.robot, len(sessions) - 1)].camera
                f: StereoFrame | None = cam.latest()
                if f is None or f.jpeg is None or f.seq == c.last_sent_seq or c.paused:
                    continue
                if len(c.inflight) >= c.window:
                    c.dropped += 1 if f.seq > c.last_sent_seq + 1 else 0
                    continue  # wait for an ack: the newest frame goes out then
                now = time.perf_counter()
                if c.too_late(f, now, cam.typical_make_ms()):
                    c.stale += 1
                    c.last_sent_seq = f.seq  # this one is skipped: wait for the next
                    continue
                header = wire.FEED_HEADER.pack(
                    wire.FEED_MAGIC,
                    f.seq & 0xFFFFFFFF,
                    f.images.shape[2],
                    f.images.shape[1],
                    f.stamp,
                    max(-1, min(f.marker, 2**31 - 1)),
                )
                c.inflight.add(f.seq)
                c.sent_at[f.seq] = now
                c.last_sent_at = now
                c.frame_capture[f.seq] = f.stamp
                if len(c.sent_at) > 8:  # forget frames whose ack never came (a reload)
                    for k in sorted(c.sent_at)[:-8]:
                        c.sent_at.pop(k, None)
                        c.frame_capture.pop(k, None)
                c.last_sent_seq = f.seq
                c.sent += 1
                await c.ws.send_bytes(header + f.jpeg)
        except (ConnectionResetError, asyncio.CancelledError):
            pass

    # -- the browser UI's socket ----------------------------------------------------------
    async def ui_socket(self, request: web.Request) -> web.StreamResponse:
        """``/ui/ws``: the feed out; the page's hello, acks, drags and shortcuts in."""
        ws = web.WebSocketResponse(heartbeat=HEARTBEAT_S, max_msg_size=1 << 20)
        await ws.prepare(request)
        cid = self.studio.new_client_id()
        client = FeedClient(ws)
        sender = self.serve(cid, client)
        rejected = self.studio.rejected
        try:
            async for msg in ws:
                if msg.type == WSMsgType.ERROR:  # over the size limit, or a text frame not UTF-8
                    rejected.add("ui", socket_error(msg))
                    break
                try:
                    if msg.type != WSMsgType.TEXT:
                        raise InputError("not_text: messages are JSON text frames")
                    self._on_ui_message(client, wire.decode(msg.data))
                except Refused as e:  # the gate: a watcher's action
                    rejected.add("ui", e.reason)
                    await ws.send_json({"type": "error", "reason": e.reason, "error": str(e)})
                except (StudioError, ValueError) as e:  # malformed, or an action the session refused
                    why = wire.reason(e) if isinstance(e, InputError) else "refused"
                    rejected.add("ui", why)
                    await ws.send_json({"type": "error", "reason": why, "error": str(e)})
        finally:
            sender.cancel()
            self.leave(cid)
        return ws

    def _on_ui_message(self, c: FeedClient, m: dict[str, Any]) -> None:
        """One decoded /ui/ws message. Raises InputError (malformed) or StudioError (refused)."""
        kind = wire.text(m, "type", "")
        studio = self.studio
        if kind == "hello":  # which viser client this page is: proved by the credential its panel shows
            c.tab = wire.text(m, "tab", "", max_len=1 << 16)[:64]
            c.actor = studio.control.actor(wire.text(m, "credential", None, max_len=256))
            c.robot = studio.driven_by(c.actor)  # the robot its panel chose
            c.event.set()
        elif kind == "ack":
            c.on_ack(m)
        elif kind == "look":
            studio.drag_look(c.actor, wire.number(m, "dx"), wire.number(m, "dy"), c.robot)
        elif kind == "look_reset":
            studio.set_look(c.actor, 0.0, 0.0, c.robot)
        elif kind == "record":  # keyboard shortcuts on the laptop
            studio.record(c.actor, parse(RecordCommand, wire.text(m, "cmd")), robot=c.robot)
        elif kind == "feed":  # where the page takes the feed: this socket, or WebRTC's track
            via = wire.text(m, "via")
            if via not in ("websocket", "webrtc"):
                raise InputError(f"via: the feed goes via 'websocket' or 'webrtc', not {via[:64]!r}")
            c.paused = via == "webrtc"
            c.event.set()
        else:
            raise InputError(
                f"type: unknown message type {kind[:64]!r}; types: hello, ack, look, look_reset, record, feed"
            )
