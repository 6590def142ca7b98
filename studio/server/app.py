"""The front server: one public port for the viser UI, the headset page and the JSON API.

viser has no HTTPS, no extra routes and no login, so this aiohttp server owns the port (TLS and
the pairing in LAN mode; the Host and Origin checks of :mod:`studio.server.origin` in every
mode) and puts the parts together:

- :mod:`~studio.server.actions`: the studio's session and every action on it, behind the gate
  (:mod:`~studio.server.control`); the API, the sockets and the UI call only this;
- :mod:`~studio.server.api`: ``/api/...``;
- :mod:`~studio.server.feed`: the stereo feed over websockets, and the UI's socket ``/ui/ws``;
- :mod:`~studio.server.headset`: the headset's websocket ``/xr/ws`` and WebRTC
  (:mod:`~studio.server.rtc`);
- :mod:`~studio.server.proxy`: everything else, to viser on its internal port;
- :mod:`~studio.server.ui`: the viser panels.
"""

from __future__ import annotations

import contextlib
import logging
import os
import socket
import ssl
import sys
from pathlib import Path
from typing import Any

from aiohttp import web

from studio import gcpauses
from studio.config import ServeConfig, SessionConfig
from studio.errors import StudioError
from studio.server import network, onboarding, tls, wire
from studio.server.actions import Studio
from studio.server.api import Api
from studio.server.feed import Feed
from studio.server.headset import Headsets
from studio.server.origin import OwnNames, bind_host
from studio.server.pairing import Pairing
from studio.server.proxy import ViserProxy
from studio.server.replies import CLOSE_TIMEOUT_S, MAX_BODY_BYTES, refused
from studio.server.tls import TLSFiles
from studio.server.viser_port import start_viser

log = logging.getLogger("studio.server")
WEB_DIR = Path(__file__).resolve().parent.parent.parent / "web"
TOKEN_COOKIE = "studio_token"


class StudioServer:
    """Everything ``studio serve`` runs in one process: the studio and its web parts."""

    def __init__(self, session_config: SessionConfig, serve: ServeConfig) -> None:
        self.serve_config = serve
        self.studio = Studio(session_config, serve)
        self.feed = Feed(self.studio)
        self.headsets = Headsets(self.studio, self.feed)
        self.api = Api(self.studio, self.headsets, lambda: self.viser)
        self.proxy = ViserProxy(
            lambda: self.viser_port,
            lambda: self._proxy_secret,
            lambda why: self.studio.rejected.add("viser", why),
        )
        self.names = OwnNames.of(serve.host)  # the Host and Origin requests may name
        self.tls: TLSFiles | None = None
        self.ssl_context: ssl.SSLContext | None = None

    @property
    def pairing(self) -> Pairing | None:
        """LAN mode's codes and sessions."""
        return self.studio.pairing

    @property
    def url(self) -> str:
        return self.studio.url

    # -- lifecycle ------------------------------------------------------------------------
    def start_backend(self) -> None:
        from studio.server.ui import StudioUI

        self.studio.start()
        _yield_to_the_loop()  # after the session's threads started: they keep the normal priority
        self.viser, self._proxy_secret = start_viser(
            lambda: self.studio.rejected.add("viser_port", "not_the_proxy")
        )
        self.viser_port = self.viser.get_port()
        ui = self.studio.ui = StudioUI(self.viser, self.studio)
        ui.build_scene(self.studio.sessions)
        if self.serve_config.replay is not None:
            ui.replay_loaded(self.studio.session.replay_open(self.serve_config.replay))
        gcpauses.settle()  # the start-up's long-lived objects out of the collector's way

    def stop(self) -> None:
        with contextlib.suppress(Exception):
            self.viser.stop()
        self.studio.stop()

    # -- http -----------------------------------------------------------------------------
    def make_app(self) -> web.Application:
        app = web.Application(middlewares=[self._guard], client_max_size=MAX_BODY_BYTES)
        self.api.add_routes(app.router)
        app.router.add_get("/ca.crt", self._ca)
        app.router.add_get("/wire.js", self._wire_js)
        app.router.add_get("/ui/ws", self.feed.ui_socket)
        app.router.add_get("/xr/ws", self.headsets.socket)
        app.router.add_get("/api/rtc", self.headsets.rtc_config)
        app.router.add_post("/api/rtc/offer", self.headsets.rtc_offer)
        app.router.add_post("/api/rtc/watch", self.headsets.rtc_watch)
        if (WEB_DIR / "xr" / "index.html").exists():  # the headset page
            app.router.add_get("/xr", self._xr_redirect)
            app.router.add_get("/xr/", self._xr_index)
            app.router.add_static("/xr/", WEB_DIR / "xr")
        app.router.add_static("/ui/", WEB_DIR / "ui")
        app.router.add_route("*", "/{tail:.*}", self.proxy.handle)
        app.on_startup.append(self._on_startup)
        app.on_shutdown.append(self._on_shutdown)
        return app

    async def _on_startup(self, app: web.Application) -> None:
        await self.proxy.start()
        await self.feed.start()

    async def _on_shutdown(self, app: web.Application) -> None:
        await self.feed.shutdown()
        await self.headsets.shutdown()
        await self.proxy.shutdown()

    @web.middleware
    async def _guard(self, request: web.Request, handler: Any) -> web.StreamResponse:
        """Host and Origin first (every mode), then LAN mode's pairing code or session cookie."""
        rejected = self.studio.rejected
        why = self.names.refuse(request.method, request.scheme, request.headers)
        if why == "host":
            log.warning("refused a request for host %r", request.headers.get("Host", "")[:200])
            return refused(rejected, "guard", why, "studio: the Host is not a name of this server", 403)
        if why == "origin":
            origin = request.headers.get("Origin", "")[:200]
            log.warning("refused a %s from origin %s", request.method, origin)
            return refused(rejected, "guard", why, f"studio: {origin} is not this server's page", 403)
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
                return refused(
                    rejected,
                    "guard",
                    "token",
                    "studio: open a pairing URL printed by `studio serve --lan` (each works once)",
                    401,
                )
        return await handler(request)

    async def _xr_redirect(self, request: web.Request) -> web.StreamResponse:
        raise web.HTTPFound("/xr/")

    async def _xr_index(self, request: web.Request) -> web.StreamResponse:
        return web.FileResponse(WEB_DIR / "xr" / "index.html")

    async def _ca(self, request: web.Request) -> web.StreamResponse:
        if self.tls is None:
            raise web.HTTPNotFound(text="no local CA: the studio runs without --lan")
        return web.FileResponse(self.tls.ca_cert, headers={"Content-Type": "application/x-x509-ca-cert"})

    async def _wire_js(self, request: web.Request) -> web.Response:
        """The wire formats for the pages (studio.server.wire.js_constants)."""
        return web.Response(
            text=wire.js_constants(), content_type="text/javascript", headers={"Cache-Control": "no-cache"}
        )

    # -- run ------------------------------------------------------------------------------
    def prepare_tls(self, host: str) -> None:
        """LAN mode: the certificate, the pairing codes, and the names the certificate holds as
        the names requests may use."""
        self.tls = tls.ensure_certificates(network.default_names(), self.serve_config.config_dir)
        self.ssl_context = tls.ssl_context(self.tls)
        self.studio.pairing = Pairing()
        self.studio.pairing.on_redeem(lambda _: self._paired())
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
        self.studio.url = f"{scheme}://{shown}:{cfg.port}/"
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
        s = self.studio.session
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
