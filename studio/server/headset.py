"""The headset's connections: the websocket ``/xr/ws`` and WebRTC (``/api/rtc``, ``/api/rtc/offer``),
and the laptop UI's feed panel watching over WebRTC (``/api/rtc/watch``).

Either way a headset gets an identity of its own from the server (control too, if nobody holds
it) and drives one robot of the scene (``?robot=K`` on the socket, ``"robot"`` in the offer; the
first by default), and its messages (:mod:`studio.server.xr`'s schema) take one path: decoded, validated
(``seq`` must advance, poses in range), counted by reason when rejected, and put on the control
loop's input only while it holds control. Over the websocket it also reads the feed (a
:class:`~studio.server.feed.FeedClient`) and gets its status four times a second; over WebRTC the
video track and the data channel (:mod:`studio.server.rtc`) carry them.
"""

from __future__ import annotations

import asyncio
import contextlib
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from aiohttp import WSMsgType, web

from studio.errors import InputError
from studio.operator import OperatorInput
from studio.server import rtc, wire
from studio.server.actions import Studio
from studio.server.control import Action, Actor
from studio.server.feed import Feed, FeedClient
from studio.server.replies import HEARTBEAT_S, bad_request, read_body, socket_error
from studio.server.xr import MAX_MESSAGE_BYTES, XRClientStats, check_sample, parse_pose, parse_pose_binary

#: How often a websocket headset gets its status (s): often enough for the ending gesture's progress.
STATUS_S = 0.25


@dataclass(frozen=True)
class _Link:
    """A WebRTC headset as :class:`studio.server.rtc.Peers` sees it."""

    receive: Callable[[str | bytes], None]
    status: Callable[[], dict[str, Any]]
    close: Callable[[], None]


class Headsets:
    """Every connected headset, on either transport."""

    def __init__(self, studio: Studio, feed: Feed) -> None:
        self.studio = studio
        self.feed = feed
        self.clients: dict[int, XRClientStats] = {}
        self.rtc = rtc.Peers(
            tuple(rtc.IceServer.parse(u) for u in studio.serve_config.ice_server),
            lambda: studio.session.camera.latest(),
            lambda: studio.session.camera.demand(),
            studio.serve_config.rtc_copies,
        )
        studio.rtc_peers = self.rtc  # its loop does not rest while they watch

    def stats(self) -> dict[str, Any]:
        return {str(k): v.as_dict() for k, v in self.clients.items()}

    async def shutdown(self) -> None:
        await self.rtc.close()

    def _join(self, transport: str, robot: int) -> tuple[int, Actor, XRClientStats]:
        """A new headset: an identity of its own, control of its robot if nobody holds it."""
        xid = self.studio.new_client_id()
        actor = self.studio.control.issue("xr", "headset {n}", xid)  # the socket or peer is its proof
        stats = XRClientStats(transport=transport, robot=robot)
        self.clients[xid] = stats
        self.studio.control.claim_if_free(actor, robot)
        return xid, actor, stats

    def _leave(self, xid: int, actor: Actor, robot: int) -> None:
        self.feed.leave(xid)
        self.clients.pop(xid, None)
        control = self.studio.control
        if control.is_holder(actor, robot):
            self.studio.sessions[robot].loop.inputs.clear()  # hold now, not after the staleness timeout
        control.forget(actor)

    def _reject(self, stats: XRClientStats, why: str | None) -> None:
        if why is not None:
            stats.rejected[why] += 1
            self.studio.rejected.add("xr", why)

    # -- the websocket --------------------------------------------------------------------
    async def socket(self, request: web.Request) -> web.StreamResponse:
        """``/xr/ws``: poses in (validated, counted), frames out (one window in flight), control."""
        try:
            robot = self.studio.robot_index(request.query.get("robot"))
        except InputError as e:
            return bad_request(self.studio.rejected, request, e)
        ws = web.WebSocketResponse(heartbeat=HEARTBEAT_S, max_msg_size=MAX_MESSAGE_BYTES)
        await ws.prepare(request)
        xid, actor, stats = self._join("websocket", robot)
        client = FeedClient(ws, tab=actor.key, actor=actor, robot=robot)
        sender = self.feed.serve(xid, client)
        status = asyncio.create_task(self._send_status(ws, actor, robot))
        try:
            async for msg in ws:
                if msg.type == WSMsgType.ERROR:  # over the size limit, or a text frame not UTF-8
                    self._reject(stats, socket_error(msg))
                    break  # aiohttp closes the socket (RFC 6455 says so)
                if msg.type in (WSMsgType.TEXT, WSMsgType.BINARY):  # binary: a pose
                    self._reject(stats, self._on_message(client, stats, actor, msg.data))
                else:
                    self._reject(stats, "not_text")
        finally:
            sender.cancel()
            status.cancel()
            self._leave(xid, actor, robot)
        return ws

    async def _send_status(self, ws: web.WebSocketResponse, actor: Actor, robot: int) -> None:
        with contextlib.suppress(ConnectionResetError, asyncio.CancelledError):
            while not ws.closed:
                await ws.send_json(self.status_message(actor, robot))
                await asyncio.sleep(STATUS_S)

    # -- WebRTC ---------------------------------------------------------------------------
    async def rtc_config(self, request: web.Request) -> web.Response:
        return web.json_response(self.rtc.config())

    async def rtc_offer(self, request: web.Request) -> web.Response:
        """A headset over WebRTC: its offer in, the answer out; then it is a headset like the
        websocket's (the same identity, validation, counting and control path)."""
        rejected = self.studio.rejected
        try:
            body = await read_body(request)
            offer = rtc.parse_offer(body)
            robot = self.studio.robot_index(body.get("robot") if isinstance(body, dict) else None)
        except InputError as e:
            return bad_request(rejected, request, e)
        xid, actor, stats = self._join("webrtc", robot)
        link = _Link(
            receive=lambda m: self._reject(stats, self._on_message(None, stats, actor, m)),
            status=lambda: self.status_message(actor, robot),
            close=lambda: self._leave(xid, actor, robot),
        )
        cam = self.studio.sessions[robot].camera
        try:
            answer = await self.rtc.answer(offer, link, cam.latest, cam.demand)
        except InputError as e:
            return bad_request(rejected, request, e)
        return web.json_response({"type": answer.type, "sdp": answer.sdp, "actor": actor.key})

    async def rtc_watch(self, request: web.Request) -> web.Response:
        """``POST /api/rtc/watch``: a page that only watches the feed of a robot (the body's
        ``"robot"``, the first by default): the track, a channel for acknowledgements, no control."""
        try:
            body = await read_body(request)
            offer = rtc.parse_offer(body)
            robot = self.studio.robot_index(body.get("robot") if isinstance(body, dict) else None)
            cam = self.studio.sessions[robot].camera
            answer = await self.rtc.answer(offer, rtc.Watcher(self.rtc), cam.latest, cam.demand)
        except InputError as e:
            return bad_request(self.studio.rejected, request, e)
        return web.json_response({"type": answer.type, "sdp": answer.sdp})

    # -- one message, either transport ----------------------------------------------------
    def _on_message(
        self, client: FeedClient | None, stats: XRClientStats, actor: Actor, data: str | bytes
    ) -> str | None:
        """Handle one message of a headset (``client``: its websocket feed, None over WebRTC,
        where the video track paces itself): JSON text, or a binary pose; returns the reason it
        was rejected, or None."""
        if len(data) > MAX_MESSAGE_BYTES:
            return "too_large"
        control, robot = self.studio.control, stats.robot
        try:
            if isinstance(data, bytes):
                return self._pose(
                    stats, actor, parse_pose_binary(data, time.perf_counter(), source=actor.key)
                )
            m = wire.decode(data)
            kind = m.get("type")
            if kind == "pose":
                inp = parse_pose(m, time.perf_counter(), source=actor.key)
            elif kind == "ack":
                if client is not None:
                    client.on_ack(m)
                else:
                    wire.integer(m, "seq")
                stats.frames += 1
                return None
            elif kind == "control":
                control.take(actor, robot)
                return None
            elif kind == "ping":  # still here (WebRTC: a closed tab says nothing)
                return None
            else:
                return "type"
        except InputError as e:
            return wire.reason(e)
        return self._pose(stats, actor, inp)

    def _pose(self, stats: XRClientStats, actor: Actor, inp: OperatorInput) -> str | None:
        """A parsed pose onto its robot's loop, if it advances, can drive, and comes from the
        robot's operator; returns the reason it was not, or None."""
        control, robot = self.studio.control, stats.robot
        if inp.seq <= stats.last_seq:
            return "seq"  # a replayed or reordered pose must not move the robot back
        bad = check_sample(inp)
        if bad is not None:
            return bad
        stats.on_pose(inp)
        if not control.may(actor, Action.DRIVE, robot):
            return "not_in_control"
        self.studio.sessions[robot].loop.inputs.put(inp)
        return None

    def status_message(self, actor: Actor, robot: int = 0) -> dict[str, Any]:
        studio = self.studio
        h = studio.control.holder_of(robot)
        session = studio.sessions[robot]
        loop, cam = session.loop, session.spec.camera
        return {
            "type": "status",
            "controls": studio.control.is_holder(actor, robot),
            "controller": None if h is None else h.label,
            "robot": session.spec.name,
            "robot_index": robot,
            "robots": [s.spec.name for s in studio.sessions],
            "held": list(loop.last_held),
            "loop_hz": round(loop.rate(), 1),
            "recording": session.recorder.status.as_dict(),
            "fov": [cam.fovx_deg, cam.fovy_deg],  # one eye's image (deg): the quad's size
        }
