"""The front server: one public port for the viser UI, the headset page and the JSON API.

viser has no HTTPS, no extra routes and no login, so this aiohttp server owns the port (and TLS
and the pairing in LAN mode; the Host and Origin checks of :mod:`studio.server.origin` in every
mode), serves ``web/``, answers ``/api/...``, streams the stereo feed on ``/ui/ws`` with ack-based
flow control, and proxies everything else (websocket included) to viser on an internal port
(:mod:`studio.server.viser_port`). Into viser's page it injects the overlay script that shows the
feed and turns drags on it into neck motion. Every action passes :class:`~studio.server.control.
Control`'s gate.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import logging
import os
import socket
import ssl
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import aiohttp
import numpy as np
from aiohttp import WSMsgType, web

from studio import timing
from studio.camera import StereoFrame
from studio.config import ServeConfig, SessionConfig
from studio.errors import InputError, StudioError
from studio.geometry import mesh_payload
from studio.paths import choose
from studio.robot import list_robots
from studio.server import network, onboarding, rtc, tls, wire
from studio.server.commands import ControlCommand, PolicyCommand, RecordCommand, parse
from studio.server.control import Action, Actor, Control, Refused
from studio.server.origin import OwnNames, bind_host
from studio.server.pairing import Pairing
from studio.server.tls import TLSFiles
from studio.server.viser_port import PROXY_HEADER, start_viser
from studio.server.xr import MAX_MESSAGE_BYTES, XRClientStats, check_sample, parse_pose
from studio.session import Session
from studio.sim import list_scenes

log = logging.getLogger("studio.server")
T = TypeVar("T")
WEB_DIR = Path(__file__).resolve().parent.parent.parent / "web"
TOKEN_COOKIE = "studio_token"
#: The header an API client proves who it is with (the credential POST /api/control gave it).
CREDENTIAL_HEADER = "X-Studio-Credential"
MAX_BODY_BYTES = 4 * 1024 * 1024  # a POST body
_INJECT = (
    b'<link rel="stylesheet" href="/ui/overlay.css"><script src="/wire.js"></script><script src="/ui/feed.js"></script>'
    b'<script src="/ui/overlay.js" defer></script></head>'
)
# A browser that stops reading (a sleeping laptop, a dead Wi-Fi link) fills its socket's buffers;
# a ping it cannot answer in time drops it, and shutdown gives each socket this long to close.
HEARTBEAT_S = 10.0
CLOSE_TIMEOUT_S = 1.0
_HOP = {
    "connection",
    "keep-alive",
    "transfer-encoding",
    "upgrade",
    "content-length",
    "content-encoding",
    "host",
    PROXY_HEADER.lower(),  # only the proxy sets it
}


@dataclass
class FeedClient:
    """One browser's feed: at most ``window`` frames in flight (sent, not yet acknowledged);
    newer frames replace unsent ones. Two in flight let a client decode one frame while the
    next travels (a client whose decode takes longer than a frame would otherwise idle a round
    trip per frame); latency stays bounded by the window, and a stalled client gets no more."""

    ws: web.WebSocketResponse
    tab: str = ""
    actor: Actor | None = None  # the viser client this page proved it is (its credential)
    event: asyncio.Event = field(default_factory=asyncio.Event)
    inflight: set[int] = field(default_factory=set)
    window: int = 2
    paused: bool = False  # the page takes the feed over WebRTC (rtc.py): no JPEGs here meanwhile
    sent_at: dict[int, float] = field(default_factory=dict)
    last_sent_seq: int = -1
    sent: int = 0
    acked: int = 0
    dropped: int = 0
    latency_ms: deque[float] = field(default_factory=lambda: deque(maxlen=120))
    pose_to_photon_ms: deque[float] = field(default_factory=lambda: deque(maxlen=120))
    rtt_ms: deque[float] = field(default_factory=lambda: deque(maxlen=120))
    ack_times: deque[float] = field(default_factory=lambda: deque(maxlen=60))
    connected_at: float = field(default_factory=time.time)
    frame_capture: dict[int, float] = field(default_factory=dict)

    def stats(self) -> dict[str, Any]:
        fps = timing.rate(self.ack_times)
        lat = np.asarray(self.latency_ms) if self.latency_ms else None
        rtt = np.asarray(self.rtt_ms) if self.rtt_ms else None
        return {
            "tab": self.tab,
            "viser_client": self.actor.number if self.actor is not None else None,
            "fps": round(fps, 2),
            "sent": self.sent,
            "acked": self.acked,
            "dropped": self.dropped,
            "latency_ms_p50": None if lat is None else round(float(np.median(lat)), 2),
            "latency_ms_p95": None if lat is None else round(float(np.percentile(lat, 95)), 2),
            "latency_ms_p99": None if lat is None else round(float(np.percentile(lat, 99)), 2),
            "rtt_ms_p50": None if rtt is None else round(float(np.median(rtt)), 2),
            "pose_to_photon_ms_p50": (
                round(float(np.median(self.pose_to_photon_ms)), 2) if self.pose_to_photon_ms else None
            ),
        }


@dataclass(frozen=True)
class _HeadsetLink:
    """A WebRTC headset as :class:`studio.server.rtc.Peers` sees it (the server's closures)."""

    receive: Callable[[str], None]
    status: Callable[[], dict[str, Any]]
    close: Callable[[], None]


class StudioServer:
    """Everything ``studio serve`` runs in one process."""

    def __init__(self, session_config: SessionConfig, serve: ServeConfig) -> None:
        self.serve_config = serve
        self.session_config = session_config
        self.control = Control()
        self.session: Session = Session(session_config)
        # what a client may switch to: a listed robot or scene by name, or the one the operator
        # started with (its name -> the folder or path it came from)
        self.robots = {n: n for n in list_robots()}
        self.robots.setdefault(self.session.spec.name, str(self.session.spec.root))
        self.scenes = {n: n for n in list_scenes()}
        self.scenes.setdefault(str(session_config.scene), str(session_config.scene))
        self._session_lock = threading.RLock()
        self.clients: dict[int, FeedClient] = {}
        self.xr_clients: dict[int, XRClientStats] = {}
        self._proxied: set[web.WebSocketResponse] = set()  # viser's sockets, through the proxy
        # every message a socket or endpoint rejected, by channel ("xr", "ui", "api/record", ...)
        self.rejected = wire.Rejections()
        self._next_client = 0
        self.pairing: Pairing | None = None  # LAN mode's codes and sessions
        self.names = OwnNames.of(serve.host)  # the Host and Origin requests may name
        self.tls: TLSFiles | None = None
        self.ssl_context: ssl.SSLContext | None = None
        self.url = ""
        self.ui: Any = None
        self._stopping = asyncio.Event()
        self.look: list[float] | None = None  # yaw, pitch from drag-to-look (rad); None: not used yet
        self.rollout: Any = None  # studio.rollout.Rollout while a policy is loaded
        self.training: Any = None  # studio.policy.train.TrainingJob started from the panel
        self.rtc = rtc.Peers(
            tuple(rtc.IceServer.parse(u) for u in serve.ice_server),
            lambda: self.session.camera.latest(),
            lambda: self.session.camera.demand(),
        )

    # -- lifecycle ------------------------------------------------------------------------
    def start_backend(self) -> None:
        from studio.server.ui import StudioUI

        # Sessions (their loop and camera threads) start from this worker, created before this
        # thread lowers its priority, so every loop keeps the normal priority (see _yield_to_the_loop).
        self._starter = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="session")
        self._starter.submit(lambda: None).result()
        self._starter.submit(self.session.start).result()
        self._attach(self.session)
        _yield_to_the_loop()
        self.viser, self._proxy_secret = start_viser(lambda: self.rejected.add("viser_port", "not_the_proxy"))
        self.viser_port = self.viser.get_port()
        self.ui = StudioUI(self.viser, self)
        self.ui.build_scene(self.session)
        if self.serve_config.replay is not None:
            self.ui.replay_loaded(self.session.replay_open(self.serve_config.replay))

    def switch(self, actor: Actor | None, robot: str | None = None, scene: str | None = None) -> None:
        """Stop the current session and start one with another robot and/or scene, each named
        from ``robots`` / ``scenes`` (InputError ``robot_unknown`` / ``scene_unknown`` otherwise)."""
        from dataclasses import replace

        self.control.allow(actor, Action.SWITCH)
        with self._session_lock:
            cfg = replace(
                self.session_config,
                robot=self._named("robot", robot, self.robots) or self.session_config.robot,
                scene=self._named("scene", scene, self.scenes) or self.session_config.scene,
            )
            new = Session(cfg)  # raises before anything stops if the robot or scene is bad
            self._drop_rollout()
            self.session.stop()
            self.session = self._starter.submit(new.start).result()
            self._attach(self.session)
            self.session_config = cfg
            self.look = None
            if self.ui is not None:
                self.ui.build_scene(self.session)

    def _named(self, kind: str, name: str | None, choices: dict[str, str]) -> str | None:
        """``choose`` a name a client gave (None: none given); a refusal is counted under
        ``names`` by its reason, whichever socket, endpoint or panel it came from."""
        return None if name is None else self._checked(lambda: choose(kind, name, choices))

    def _checked(self, check: Callable[[], T]) -> T:
        """``check()``; an InputError it raises (a name refused) is counted under ``names``."""
        try:
            return check()
        except InputError as e:
            self.rejected.add("names", wire.reason(e))
            raise

    def stop(self) -> None:
        with contextlib.suppress(Exception):
            self.viser.stop()
        self._drop_rollout()
        if self.training is not None:
            self.training.stop()
        self.session.stop()

    # -- policies -------------------------------------------------------------------------
    def _drop_rollout(self) -> None:
        if self.rollout is not None:
            self.rollout.stop()
            self.rollout = None

    def checkpoints(self) -> list[str]:
        from studio.policy.train import list_checkpoints

        return [str(p) for p in list_checkpoints(self.serve_config.policies)]

    def policy(
        self,
        actor: Actor | None,
        cmd: PolicyCommand,
        checkpoint: str | None = None,
        m: float | None = None,
        steps: int | None = None,
    ) -> dict[str, Any]:
        """Policy panel and API: status (anyone), start | stop | reset | train | train_stop (control)."""
        if cmd is not PolicyCommand.STATUS:
            training = cmd in (PolicyCommand.TRAIN, PolicyCommand.TRAIN_STOP)
            self.control.allow(actor, Action.TRAIN if training else Action.POLICY)
        if cmd is PolicyCommand.START:
            if checkpoint is None and self.rollout is None:
                raise StudioError("choose a checkpoint to start")
            if checkpoint is not None:
                checkpoint = self._named("checkpoint", checkpoint, {c: c for c in self.checkpoints()})
            if checkpoint is not None and (
                self.rollout is None
                or self.rollout.checkpoint != checkpoint
                or (m is not None and m != self.rollout.runner.aggregator.m)
            ):
                from studio.rollout import Rollout

                self._drop_rollout()
                self.rollout = Rollout(self.session, checkpoint, m=m)
            self.rollout.start()
        elif cmd is PolicyCommand.STOP:
            if self.rollout is not None:
                self.rollout.stop()
        elif cmd is PolicyCommand.RESET:
            if self.rollout is not None:
                self.rollout.reset()
        elif cmd is PolicyCommand.TRAIN:
            from studio.policy.train import TrainingJob

            if self.training is not None and self.training.running:
                raise StudioError(f"already training into {self.training.out}")
            dataset = self.session.recorder.root
            out = self.serve_config.policies / f"{dataset.name}-{time.strftime('%Y%m%d-%H%M%S')}"
            self.training = TrainingJob(dataset, out, int(steps or 2000))
        elif cmd is PolicyCommand.TRAIN_STOP and self.training is not None:
            self.training.stop()
        return self.policy_status()

    def policy_status(self) -> dict[str, Any]:
        return {
            "checkpoints": self.checkpoints(),
            "rollout": self.rollout.status() if self.rollout is not None else None,
            "training": self.training.status() if self.training is not None else None,
        }

    def _attach(self, session: Session) -> None:
        """Let the session's loop rest while nobody looks and nothing records or replays."""
        session.loop.may_rest = lambda: (
            not self.clients
            and not (self.ui is not None and self.ui.panels)
            and not session.busy
            and not (self.rollout is not None and self.rollout.state != "stopped")
        )

    def record(
        self, actor: Actor | None, cmd: RecordCommand, task: str | None = None, dataset: str | None = None
    ) -> dict[str, Any]:
        """Record panel, keyboard and API: status (anyone), start | stop | discard | rerecord |
        toggle, a task or a dataset (control); returns the status."""
        if cmd is not RecordCommand.STATUS or task is not None:
            self.control.allow(actor, Action.RECORD)
        if dataset is not None:
            self.control.allow(actor, Action.DATASET)
        s = self.session
        rec = s.recorder
        # the name checked before anything changes: a refusal leaves the status as it was
        path = None if dataset is None else self._checked(lambda: s.data_root.dataset(dataset))
        if task is not None:
            rec.set_task(str(task)[:200])
        if path is not None and path != rec.root.resolve():
            rec.set_dataset(path)
        if cmd is RecordCommand.START:
            s.record_start()
        elif cmd is RecordCommand.STOP:
            rec.stop()
        elif cmd is RecordCommand.DISCARD:
            rec.discard()
        elif cmd is RecordCommand.RERECORD:
            rec.discard()
            s.record_start()
        elif cmd is RecordCommand.TOGGLE:
            if rec.status.state == "recording":
                rec.stop()
            else:
                s.record_start()
        return rec.status.as_dict()

    # -- http -----------------------------------------------------------------------------
    def make_app(self) -> web.Application:
        app = web.Application(middlewares=[self._guard], client_max_size=MAX_BODY_BYTES)
        app.router.add_get("/api/health", self._health)
        app.router.add_get("/api/state", self._state)
        app.router.add_get("/api/stats", self._stats)
        app.router.add_get("/api/meshes", self._meshes)
        app.router.add_get("/api/clients", self._clients)
        app.router.add_get("/api/record", self._record)
        app.router.add_post("/api/record", self._record)
        app.router.add_get("/api/policy", self._policy)
        app.router.add_post("/api/policy", self._policy)
        app.router.add_get("/api/control", self._control)
        app.router.add_post("/api/control", self._control)
        app.router.add_get("/ca.crt", self._ca)
        app.router.add_get("/wire.js", self._wire_js)
        app.router.add_get("/ui/ws", self._ui_ws)
        app.router.add_get("/xr/ws", self._xr_ws)
        app.router.add_get("/api/rtc", self._rtc_config)
        app.router.add_post("/api/rtc/offer", self._rtc_offer)
        self.rtc.add_routes(app, self._bad_request)
        if (WEB_DIR / "xr" / "index.html").exists():  # the headset page
            app.router.add_get("/xr", self._xr_redirect)
            app.router.add_get("/xr/", self._xr_index)
            app.router.add_static("/xr/", WEB_DIR / "xr")
        app.router.add_static("/ui/", WEB_DIR / "ui")
        app.router.add_route("*", "/{tail:.*}", self._proxy)
        app.on_startup.append(self._on_startup)
        app.on_shutdown.append(self._on_shutdown)
        return app

    async def _on_startup(self, app: web.Application) -> None:
        self._http = aiohttp.ClientSession(auto_decompress=False)
        self._hub = asyncio.create_task(self._feed_hub())

    async def _on_shutdown(self, app: web.Application) -> None:
        self._hub.cancel()
        sockets = [c.ws for c in self.clients.values()] + list(self._proxied)
        await asyncio.gather(*(_close(ws) for ws in sockets), self.rtc.close())
        await self._http.close()

    @web.middleware
    async def _guard(self, request: web.Request, handler: Any) -> web.StreamResponse:
        """Host and Origin first (every mode), then LAN mode's pairing code or session cookie."""
        why = self.names.refuse(request.method, request.scheme, request.headers)
        if why == "host":
            log.warning("refused a request for host %r", request.headers.get("Host", "")[:200])
            return self._refused("guard", why, "studio: the Host is not a name of this server", 403)
        if why == "origin":
            origin = request.headers.get("Origin", "")[:200]
            log.warning("refused a %s from origin %s", request.method, origin)
            return self._refused("guard", why, f"studio: {origin} is not this server's page", 403)
        if self.pairing is not None and request.path != "/ca.crt":
            given = request.query.get("token")
            session = self.pairing.redeem(given) if given is not None else None
            if session is not None:
                # trade the one-time code for a cookie and drop it from the address bar
                target = request.rel_url.without_query_params("token")
                resp = web.HTTPFound(str(target))
                resp.set_cookie(
                    TOKEN_COOKIE,
                    session,
                    httponly=True,
                    secure=True,
                    samesite="Strict",
                    max_age=30 * 24 * 3600,
                )
                raise resp
            if not self.pairing.signed_in(request.cookies.get(TOKEN_COOKIE)):
                return self._refused(
                    "guard",
                    "token",
                    "studio: open a pairing URL printed by `studio serve --lan` (each works once)",
                    401,
                )
        return await handler(request)

    def _refused(self, channel: str, why: str, message: str, status: int = 403) -> web.Response:
        """A refusal (403, or 401 for no sign-in) with its reason, counted under ``channel``."""
        self.rejected.add(channel, why)
        return web.json_response({"error": message, "reason": why}, status=status)

    async def _xr_redirect(self, request: web.Request) -> web.StreamResponse:
        raise web.HTTPFound("/xr/")

    async def _xr_index(self, request: web.Request) -> web.StreamResponse:
        return web.FileResponse(WEB_DIR / "xr" / "index.html")

    async def _health(self, request: web.Request) -> web.Response:
        s = self.session
        return web.json_response(
            {
                "ok": s.camera.error is None,
                "robot": s.spec.name,
                "scene": str(s.config.scene),
                "uptime_s": round(time.time() - s.started_at, 1),
            }
        )

    async def _control(self, request: web.Request) -> web.Response:
        """GET: who controls. POST {"cmd": "take" | "release" | "hand_over", "to"?: key}: take
        (without a credential, as a new API client: the answer holds its ``credential`` for the
        X-Studio-Credential header), give up, or hand control to another client."""
        if request.method == "GET":
            return web.json_response({"control": self._holder()})

        def read(body: dict[str, Any]) -> tuple[ControlCommand, str | None]:
            cmd = parse(ControlCommand, wire.text(body, "cmd"))
            to = wire.text(body, "to", None, max_len=64)
            if cmd is ControlCommand.HAND_OVER and to is None:
                raise InputError("type: to (the key of the client to hand control to) is required")
            return cmd, to

        return await self._act(request, read, self.control_command)

    def control_command(self, actor: Actor | None, cmd: ControlCommand, to: str | None) -> dict[str, Any]:
        """Take, release or hand over control; a take without a credential is a new API client."""
        out: dict[str, Any] = {}
        if cmd is ControlCommand.TAKE:
            if actor is None:
                actor = self.control.issue("api", "API client {n}")
            self.control.take(actor)
            out = {"key": actor.key, "credential": actor.credential}
        elif cmd is ControlCommand.RELEASE:
            self.control.allow(actor, Action.RELEASE)
            assert actor is not None
            self.control.release(actor)
        else:
            assert to is not None
            self.control.hand_over(actor, to)
        return {**out, "control": self._holder()}

    def _holder(self) -> dict[str, str] | None:
        h = self.control.holder
        return None if h is None else {"key": h.key, "label": h.label}

    async def _state(self, request: web.Request) -> web.Response:
        st = self.session.state()
        st["control"] = self._holder()
        return web.json_response(st)

    async def _stats(self, request: web.Request) -> web.Response:
        st = self.session.stats()
        st["clients"] = [c.stats() for c in self.clients.values()]
        st["xr"] = {str(k): v.as_dict() for k, v in self.xr_clients.items()}
        st["rejected"] = self.rejected.as_dict()
        st["rtc"] = self.rtc.stats()
        st["xr_rejected"] = self.rejected.of("xr")  # the headsets', as before
        st["refused"] = self.control.refused.as_dict()  # actions the gate refused, by action
        st["viser_clients"] = len(self.viser.get_clients())
        st["ui_errors"] = dict(self.ui.errors.counts) if self.ui is not None else {}  # logged too
        return web.json_response(st)

    async def _record(self, request: web.Request) -> web.Response:
        """GET: the recorder's status. POST {"cmd": ..., "task"?: ..., "dataset"?: ...}."""
        if request.method == "GET":
            return web.json_response(self.session.recorder.status.as_dict())
        return await self._act(
            request,
            lambda body: (
                parse(RecordCommand, wire.text(body, "cmd", "status")),
                wire.text(body, "task", None),
                wire.text(body, "dataset", None),
            ),
            self.record,
        )

    async def _policy(self, request: web.Request) -> web.Response:
        """GET: checkpoints, rollout and training status. POST {"cmd": start|stop|reset|train|
        train_stop, "checkpoint"?: path, "m"?: float, "steps"?: int}."""
        if request.method == "GET":
            return web.json_response(await asyncio.to_thread(self.policy_status))
        return await self._act(
            request,
            lambda body: (
                parse(PolicyCommand, wire.text(body, "cmd", "status")),
                wire.text(body, "checkpoint", None, max_len=4096),
                wire.number(body, "m", None),
                wire.integer(body, "steps", None, minimum=1),
            ),
            self.policy,
        )

    async def _act(
        self,
        request: web.Request,
        read: Callable[[dict[str, Any]], tuple[Any, ...]],
        action: Callable[..., dict[str, Any]],
    ) -> web.Response:
        """A POST that acts: its body through the one decoder, ``read`` into the action's
        arguments (400 on bad input), then ``action(actor, *args)`` off the event loop, the actor
        being whose credential the request carries: 403 when the gate refuses, 400 "refused" when
        the action refuses or the disk does; answered with its status."""
        try:
            args = read(await self._body(request))
        except InputError as e:
            return self._bad_request(request, e)
        actor = self.control.actor(request.headers.get(CREDENTIAL_HEADER))
        try:
            st = await asyncio.to_thread(action, actor, *args)
        except Refused as e:
            return self._refused(request.path.lstrip("/"), e.reason, str(e))
        except InputError as e:  # a name the action checked (a dataset, a checkpoint): its reason
            return self._bad_request(request, e)
        except (StudioError, ValueError, OSError) as e:  # the action refused, or the disk did
            return self._bad_request(request, e, "refused")
        return web.json_response(st)

    @staticmethod
    async def _body(request: web.Request) -> dict[str, Any]:
        """A POST's JSON object, through the one decoder every socket uses too."""
        try:
            raw = await request.read()
        except web.HTTPRequestEntityTooLarge:
            raise InputError(f"too_large: a body is at most {MAX_BODY_BYTES} bytes") from None
        return wire.decode(raw)

    def _bad_request(self, request: web.Request, e: Exception, why: str | None = None) -> web.Response:
        """400 (413 for a body over the size limit) with the reason, counted under the endpoint's path."""
        why = why or (wire.reason(e) if isinstance(e, InputError) else "refused")
        self.rejected.add(request.path.lstrip("/"), why)
        status = 413 if why == "too_large" else 400
        return web.json_response({"error": str(e), "reason": why}, status=status)

    async def _clients(self, request: web.Request) -> web.Response:
        """Connected browsers: who controls, and what each one's 3-D view camera sees."""
        out = []
        holder = self._holder()
        for cid, c in self.viser.get_clients().items():
            cam = c.camera
            out.append(
                {
                    "client": cid,
                    "controls": holder is not None and holder["key"] == f"ui:{cid}",
                    "camera": {
                        "position": cam.position.tolist(),
                        "wxyz": cam.wxyz.tolist(),
                        "look_at": cam.look_at.tolist(),
                        "fov": float(cam.fov),
                        "aspect": float(cam.aspect),
                        "image_width": int(cam.image_width),
                        "image_height": int(cam.image_height),
                    },
                }
            )
        return web.json_response({"clients": out, "control": holder})

    async def _meshes(self, request: web.Request) -> web.Response:
        """Body meshes (body frame) and current poses, for pages that draw the robot themselves."""
        s = self.session
        pos, quat = s.body_poses()
        bodies = mesh_payload(s.meshes, pos, quat)
        return web.json_response({"robot": s.spec.name, "bodies": bodies})

    async def _ca(self, request: web.Request) -> web.StreamResponse:
        if self.tls is None:
            raise web.HTTPNotFound(text="no local CA: the studio runs without --lan")
        return web.FileResponse(self.tls.ca_cert, headers={"Content-Type": "application/x-x509-ca-cert"})

    async def _wire_js(self, request: web.Request) -> web.Response:
        """The wire formats for the pages (studio.server.wire.js_constants)."""
        return web.Response(
            text=wire.js_constants(), content_type="text/javascript", headers={"Cache-Control": "no-cache"}
        )

    # -- proxy to viser -------------------------------------------------------------------
    async def _proxy(self, request: web.Request) -> web.StreamResponse:
        if request.headers.get("Upgrade", "").lower() == "websocket":
            return await self._proxy_ws(request)
        url = f"http://127.0.0.1:{self.viser_port}{request.rel_url}"
        headers = {k: v for k, v in request.headers.items() if k.lower() not in _HOP}
        if request.path in ("/", "/index.html"):
            headers["Accept-Encoding"] = "identity"  # we rewrite the page: ask for it uncompressed
        async with self._http.request(request.method, url, headers=headers, data=await request.read()) as r:
            body = await r.read()
            out_headers = {k: v for k, v in r.headers.items() if k.lower() not in _HOP}
            if r.headers.get("Content-Encoding", "identity") not in ("identity", ""):
                out_headers["Content-Encoding"] = r.headers["Content-Encoding"]
            if request.path in ("/", "/index.html") and r.status == 200:
                body = body.replace(b"</head>", _INJECT, 1)
                out_headers.pop("Content-Encoding", None)
            return web.Response(status=r.status, body=body, headers=out_headers)

    async def _proxy_ws(self, request: web.Request) -> web.StreamResponse:
        protocols = [
            p.strip() for p in request.headers.get("Sec-WebSocket-Protocol", "").split(",") if p.strip()
        ]
        ws = web.WebSocketResponse(
            protocols=protocols, max_msg_size=64 * 1024 * 1024, compress=False, heartbeat=HEARTBEAT_S
        )
        await ws.prepare(request)
        url = f"ws://127.0.0.1:{self.viser_port}{request.rel_url}"
        self._proxied.add(ws)
        try:
            async with self._http.ws_connect(
                url,
                protocols=protocols,
                max_msg_size=64 * 1024 * 1024,
                compress=0,
                headers={PROXY_HEADER: self._proxy_secret},  # viser's port takes only these
            ) as upstream:
                task = asyncio.create_task(_pipe(upstream, ws))
                try:
                    await _pipe(ws, upstream)
                finally:
                    task.cancel()
        except aiohttp.ClientError as e:
            log.warning("viser websocket proxy: %s", e)
        finally:
            self._proxied.discard(ws)
        await _close(ws)
        return ws

    # -- the feed and the look pad --------------------------------------------------------
    async def _feed_hub(self) -> None:
        """Wake every feed client when the camera has a new frame (polling the latest slot)."""
        last = -1
        cam_id = None
        while True:
            await asyncio.sleep(0.004 if self.clients else 0.1)  # nobody to feed: barely wake
            cam = self.session.camera
            if self.clients:
                cam.demand()
            if id(cam) != cam_id:
                cam_id, last = id(cam), -1
            f = cam.latest()
            if f is not None and f.seq != last:
                last = f.seq
                for c in self.clients.values():
                    c.event.set()

    async def _ui_ws(self, request: web.Request) -> web.StreamResponse:
        ws = web.WebSocketResponse(heartbeat=HEARTBEAT_S, max_msg_size=1 << 20)
        await ws.prepare(request)
        cid = self._next_client
        self._next_client += 1
        client = FeedClient(ws)
        self.clients[cid] = client
        sender = asyncio.create_task(self._feed_sender(client))
        try:
            async for msg in ws:
                if msg.type == WSMsgType.ERROR:  # over the size limit, or a text frame not UTF-8
                    self.rejected.add("ui", _socket_error(msg))
                    break
                try:
                    if msg.type != WSMsgType.TEXT:
                        raise InputError("not_text: messages are JSON text frames")
                    self._on_ui_message(client, wire.decode(msg.data))
                except Refused as e:  # the gate: a watcher's action
                    self.rejected.add("ui", e.reason)
                    await ws.send_json({"type": "error", "reason": e.reason, "error": str(e)})
                except (StudioError, ValueError) as e:  # malformed, or an action the session refused
                    why = wire.reason(e) if isinstance(e, InputError) else "refused"
                    self.rejected.add("ui", why)
                    await ws.send_json({"type": "error", "reason": why, "error": str(e)})
        finally:
            sender.cancel()
            self.clients.pop(cid, None)
        return ws

    def _xr_join(self, transport: str) -> tuple[int, Actor, XRClientStats]:
        """A new headset (either transport): an identity of its own, control if nobody holds it."""
        xid = self._next_client
        self._next_client += 1
        actor = self.control.issue("xr", "headset {n}", xid)  # the socket or peer is its proof
        stats = XRClientStats(transport=transport)
        self.xr_clients[xid] = stats
        self.control.claim_if_free(actor)
        return xid, actor, stats

    def _xr_leave(self, xid: int, actor: Actor) -> None:
        self.clients.pop(xid, None)
        self.xr_clients.pop(xid, None)
        if self.control.is_holder(actor):
            self.session.loop.inputs.clear()  # hold now, not after the staleness timeout
        self.control.forget(actor)

    def _xr_reject(self, stats: XRClientStats, why: str | None) -> None:
        if why is not None:
            stats.rejected[why] += 1
            self.rejected.add("xr", why)

    async def _xr_ws(self, request: web.Request) -> web.StreamResponse:
        """A headset: poses in (validated, counted), frames out (one in flight), control."""
        ws = web.WebSocketResponse(heartbeat=HEARTBEAT_S, max_msg_size=MAX_MESSAGE_BYTES)
        await ws.prepare(request)
        xid, actor, stats = self._xr_join("websocket")
        client = FeedClient(ws, tab=actor.key, actor=actor)
        self.clients[xid] = client
        sender = asyncio.create_task(self._feed_sender(client))
        status = asyncio.create_task(self._xr_status(ws, actor))
        try:
            async for msg in ws:
                if msg.type == WSMsgType.ERROR:  # over the size limit, or a text frame not UTF-8
                    self._xr_reject(stats, _socket_error(msg))
                    break  # aiohttp closes the socket (RFC 6455 says so)
                if msg.type != WSMsgType.TEXT:
                    self._xr_reject(stats, "not_text")
                else:
                    self._xr_reject(stats, self._on_xr_text(client, stats, actor, msg.data))
        finally:
            sender.cancel()
            status.cancel()
            self._xr_leave(xid, actor)
        return ws

    async def _rtc_config(self, request: web.Request) -> web.Response:
        return web.json_response(self.rtc.config())

    async def _rtc_offer(self, request: web.Request) -> web.Response:
        """A headset over WebRTC: its offer in, the answer out; then it is a headset like the
        websocket's (the same identity, validation, counting and control path)."""
        try:
            offer = rtc.parse_offer(await self._body(request))
        except InputError as e:
            return self._bad_request(request, e)
        xid, actor, stats = self._xr_join("webrtc")
        link = _HeadsetLink(
            receive=lambda text: self._xr_reject(stats, self._on_xr_text(None, stats, actor, text)),
            status=lambda: self._xr_status_message(actor),
            close=lambda: self._xr_leave(xid, actor),
        )
        try:
            answer = await self.rtc.answer(offer, link)
        except InputError as e:
            return self._bad_request(request, e)
        return web.json_response({"type": answer.type, "sdp": answer.sdp, "actor": actor.key})

    def _on_xr_text(
        self, client: FeedClient | None, stats: XRClientStats, actor: Actor, data: str
    ) -> str | None:
        """Handle one message of a headset (``client``: its websocket feed, None over WebRTC,
        where the video track paces itself); returns the reason it was rejected, or None."""
        if len(data) > MAX_MESSAGE_BYTES:
            return "too_large"
        try:
            m = wire.decode(data)
            kind = m.get("type")
            if kind == "pose":
                inp = parse_pose(m, time.perf_counter(), source=actor.key)
            elif kind == "ack":
                if client is not None:
                    self._on_ack(client, m)
                else:
                    wire.integer(m, "seq")
                stats.frames += 1
                return None
            elif kind == "control":
                self.control.take(actor)
                return None
            elif kind == "ping":  # still here (WebRTC: a closed tab says nothing)
                return None
            else:
                return "type"
        except InputError as e:
            return wire.reason(e)
        if inp.seq <= stats.last_seq:
            return "seq"  # a replayed or reordered pose must not move the robot back
        bad = check_sample(inp)
        if bad is not None:
            return bad
        stats.on_pose(inp)
        if not self.control.may(actor, Action.DRIVE):
            return "not_in_control"
        self.session.loop.inputs.put(inp)
        return None

    def _xr_status_message(self, actor: Actor) -> dict[str, Any]:
        h = self.control.holder
        loop = self.session.loop
        cam = self.session.spec.camera
        return {
            "type": "status",
            "controls": self.control.is_holder(actor),
            "controller": None if h is None else h.label,
            "robot": self.session.spec.name,
            "held": list(loop.last_held),
            "loop_hz": round(loop.rate(), 1),
            "recording": self.session.recorder.status.as_dict(),
            "fov": [cam.fovx_deg, cam.fovy_deg],  # one eye's image (deg): the quad's size
        }

    async def _xr_status(self, ws: web.WebSocketResponse, actor: Actor) -> None:
        with contextlib.suppress(ConnectionResetError, asyncio.CancelledError):
            while not ws.closed:
                await ws.send_json(self._xr_status_message(actor))
                await asyncio.sleep(0.25)  # often enough to show the ending gesture's progress

    def _on_ui_message(self, c: FeedClient, m: dict[str, Any]) -> None:
        """One decoded /ui/ws message. Raises InputError (malformed) or StudioError (refused)."""
        kind = wire.text(m, "type", "")
        if kind == "hello":  # which viser client this page is: proved by the credential its panel shows
            c.tab = wire.text(m, "tab", "", max_len=1 << 16)[:64]
            c.actor = self.control.actor(wire.text(m, "credential", None, max_len=256))
        elif kind == "ack":
            self._on_ack(c, m)
        elif kind == "look":
            dx, dy = wire.number(m, "dx"), wire.number(m, "dy")
            g = self.serve_config.look_gain
            yaw, pitch = self.look if self.look is not None else self._current_look()
            self.set_look(c.actor, yaw - g * dx, pitch + g * dy)
        elif kind == "look_reset":
            self.set_look(c.actor, 0.0, 0.0)
        elif kind == "record":  # keyboard shortcuts on the laptop
            self.record(c.actor, parse(RecordCommand, wire.text(m, "cmd")))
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

    def _on_ack(self, c: FeedClient, m: dict[str, Any]) -> None:
        """A page drew (or skipped) feed frame ``seq``: the next may go out."""
        seq = wire.integer(m, "seq")
        proc = wire.number(m, "proc_ms", 0.0) / 1e3
        p2p = wire.number(m, "pose_to_photon_ms", None)
        now = time.perf_counter()
        if seq in c.inflight:
            # a page decodes only its newest frame: older ones in flight were skipped there
            c.inflight = {s for s in c.inflight if s > seq}
            c.acked += 1
            c.ack_times.append(now)
            sent = c.sent_at.pop(seq, None)
            cap = c.frame_capture.pop(seq, None)
            if sent is not None and cap is not None:
                rtt = now - sent
                c.rtt_ms.append(rtt * 1e3)
                # capture -> receipt: time until sent, plus half the round trip without the
                # client's decode and draw time
                c.latency_ms.append(((sent - cap) + max(0.0, rtt - proc) / 2) * 1e3)
            if p2p is not None and 0 <= p2p < 60_000:
                c.pose_to_photon_ms.append(p2p)
            c.event.set()

    def _current_look(self) -> tuple[float, float]:
        """Where the neck points now (yaw, pitch), so the first drag starts from there."""
        loop = self.session.loop
        yaw, pitch, _ = loop.neck.look(loop.neck_angles())
        return yaw, pitch

    def set_look(self, actor: Actor | None, yaw: float, pitch: float) -> None:
        """Drag-to-look: head yaw (left positive) and pitch (down positive), rad, within the neck's reach."""
        self.control.allow(actor, Action.LOOK)
        loop = self.session.loop
        # keep the accumulated angles inside what the neck can do, so dragging back responds at once
        yaw, pitch, _ = loop.neck.look(loop.set_look(yaw, pitch))
        self.look = [yaw, pitch]

    async def _feed_sender(self, c: FeedClient) -> None:
        try:
            while not c.ws.closed:
                await c.event.wait()
                c.event.clear()
                f: StereoFrame | None = self.session.camera.latest()
                if f is None or f.jpeg is None or f.seq == c.last_sent_seq or c.paused:
                    continue
                if len(c.inflight) >= c.window:
                    c.dropped += 1 if f.seq > c.last_sent_seq + 1 else 0
                    continue  # wait for an ack: the newest frame goes out then
                header = wire.FEED_HEADER.pack(
                    wire.FEED_MAGIC,
                    f.seq & 0xFFFFFFFF,
                    f.images.shape[2],
                    f.images.shape[1],
                    f.stamp,
                    max(-1, min(f.marker, 2**31 - 1)),
                )
                c.inflight.add(f.seq)
                now = time.perf_counter()
                c.sent_at[f.seq] = now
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

    # -- run ------------------------------------------------------------------------------
    def prepare_tls(self, host: str) -> None:
        """LAN mode: the certificate, the pairing codes, and the names the certificate holds as
        the names requests may use."""
        self.tls = tls.ensure_certificates(network.default_names(), self.serve_config.config_dir)
        self.ssl_context = tls.ssl_context(self.tls)
        self.pairing = Pairing()
        self.pairing.on_redeem(lambda _: self._paired())
        self.names = OwnNames.of(host, self.tls.names)

    def _paired(self) -> None:
        """A device spent a pairing code: show where the next one signs in."""
        assert self.pairing is not None
        code = self.pairing.code()  # good for one device, on either page
        print(
            f"studio: a device signed in. Next device: {self.url}?token={code} "
            f"(a headset: {self.url}xr/?token={code})",
            flush=True,
        )

    def run(self) -> None:
        """Start everything, print where to connect, serve until interrupted."""

        # The loop shares the interpreter with the web server and viser: hand the GIL over more
        # often so a 1 ms tick never waits a whole default 5 ms switch interval behind them.
        sys.setswitchinterval(0.0005)
        cfg = self.serve_config
        host = bind_host(cfg.host, cfg.lan)
        _check_port(host, cfg.port)  # fail before starting the simulator and the renderer
        if cfg.lan:
            self.prepare_tls(host)
        self.start_backend()
        scheme = "https" if self.ssl_context else "http"
        shown = _lan_host() if cfg.lan else ("localhost" if host in ("127.0.0.1", "0.0.0.0") else host)
        self.url = f"{scheme}://{shown}:{cfg.port}/"
        print(self.banner(), flush=True)
        try:
            web.run_app(
                self.make_app(),
                host=host,
                port=cfg.port,
                ssl_context=self.ssl_context,
                print=None,
                access_log=None,
                handle_signals=True,
                # Ctrl-C or SIGTERM: every socket was asked to close in _on_shutdown; a handler
                # still waiting on a client that stopped reading is cancelled after this
                shutdown_timeout=2 * CLOSE_TIMEOUT_S,
            )
        finally:
            self.stop()

    def banner(self) -> str:
        s = self.session
        port = self.serve_config.port
        lines = [
            f"studio: {s.spec.name} in {s.config.scene}, control {s.config.rate:g} Hz, "
            f"camera {s.config.width}x{s.config.height} per eye at {s.config.render_rate:g} Hz"
        ]
        if self.pairing is not None and self.tls is not None:
            headset = f"{self.url}xr/?token={self.pairing.code()}"
            lines += [
                f"open (this machine or the LAN): {self.url}?token={self.pairing.code()}",
                f"headset page: {headset}",
                "each URL signs in one device, once; the next ones are printed here as devices "
                "sign in, and the UI's Headset panel shows one",
                onboarding.qr_ascii(headset),
                f"local CA (install and trust it on the headset): {self.tls.ca_cert}",
                onboarding.trust_instructions(self.url, self.tls.ca_cert, self.serve_config.port),
            ]
            if not self.tls.constrained:
                lines.append(
                    f"warning: the local CA {self.tls.ca_cert} has no name constraints (it was made "
                    "by an older studio), so it could vouch for any site; delete "
                    f"{self.tls.ca_cert.parent} to make a constrained one, then trust it again"
                )
            if self.tls.uncovered:
                lines.append(
                    f"warning: the local CA does not cover {', '.join(self.tls.uncovered)} (made for "
                    f"other names), so the certificate leaves them out; delete {self.tls.ca_cert.parent} "
                    "to make a CA for this machine's names, then trust it again"
                )
        else:
            lines.append(f"open: {self.url}")
            if (WEB_DIR / "xr" / "index.html").exists():
                lines.append(
                    f"headset page: {self.url}xr/ (Vision Pro: studio serve --lan; Quest over USB: "
                    f"adb reverse tcp:{port} tcp:{port}, then http://localhost:{port}/xr/)"
                )
        return "\n".join(lines)


async def _close(ws: web.WebSocketResponse) -> None:
    """Close a websocket, or give up on it after CLOSE_TIMEOUT_S: a client that stopped reading
    never takes the close frame, and must not hold the server (its shutdown) with it."""
    with contextlib.suppress(TimeoutError, ConnectionError):
        await asyncio.wait_for(ws.close(), CLOSE_TIMEOUT_S)


async def _pipe(src: Any, dst: Any) -> None:
    """Forward websocket messages one way until either side closes."""
    async for msg in src:
        if msg.type == WSMsgType.BINARY:
            await dst.send_bytes(msg.data)
        elif msg.type == WSMsgType.TEXT:
            await dst.send_str(msg.data)
        else:
            break


def _socket_error(msg: aiohttp.WSMessage) -> str:
    """The reason of a websocket error aiohttp reports before it closes the socket."""
    code = getattr(msg.data, "code", None)
    return {1009: "too_large", 1007: "utf8"}.get(code, "error") if isinstance(code, int) else "error"


def _yield_to_the_loop(niceness: int = 3) -> None:
    """Lower the priority of this thread and of the web and viser threads it starts from now on.

    Linux scheduling priority is per thread: the control loop and camera threads, started
    before, keep theirs, so the kernel runs a loop tick before any web work that wants the
    same CPU. Nobody needs privileges for this."""

    with contextlib.suppress(AttributeError, OSError):
        os.nice(niceness)


def _check_port(host: str, port: int) -> None:

    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((host, port))
        except OSError as e:
            raise StudioError(f"cannot serve on {host}:{port}: {e.strerror} (try --port)") from e


def _lan_host() -> str:
    addrs = network.lan_addresses()
    return addrs[0] if addrs else socket.gethostname()


def serve(session_config: SessionConfig, serve_config: ServeConfig) -> None:
    bind_host(serve_config.host, serve_config.lan)  # refuse before loading anything
    try:
        StudioServer(session_config, serve_config).run()
    except OSError as e:
        raise StudioError(f"cannot serve on {serve_config.host}:{serve_config.port}: {e}") from e
