"""The viser UI behind the front server: every request no other route takes, websockets included,
goes to viser on its internal port (:mod:`studio.server.viser_port`) with the proxy's secret,
the only way in there. Into viser's page it injects the overlay (the stereo feed and its look
pad, ``web/ui/overlay.js``) and the wire constants it reads."""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable
from typing import Any

import aiohttp
from aiohttp import WSMsgType, web

from studio.server.replies import HEARTBEAT_S, close, socket_error
from studio.server.viser_port import PROXY_HEADER

log = logging.getLogger("studio.server.proxy")
#: The largest websocket message passed to a browser (viser sends a robot's meshes in one).
MAX_TO_BROWSER = 64 * 1024 * 1024
#: The largest a browser may send viser (its GUI and camera updates are a few hundred bytes):
#: a socket that sends more is closed (1009) and counted under ``viser`` as ``too_large``.
MAX_FROM_BROWSER = 1024 * 1024
_INJECT = (
    b'<link rel="stylesheet" href="/ui/overlay.css"><script src="/wire.js"></script>'
    b'<script src="/ui/feed.js"></script>'
    b'<script src="/ui/overlay.js" defer></script></head>'
)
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


class ViserProxy:
    """Forward HTTP and websockets to viser at ``127.0.0.1:port()``, proving itself with ``secret()``."""

    def __init__(
        self, port: Callable[[], int], secret: Callable[[], str], reject: Callable[[str], None]
    ) -> None:
        self._port = port
        self._secret = secret
        self._reject = reject  # a browser's message refused, by reason
        self._sockets: set[web.WebSocketResponse] = set()  # viser's, through the proxy
        self._http: aiohttp.ClientSession | None = None

    async def start(self) -> None:
        self._http = aiohttp.ClientSession(auto_decompress=False)

    async def shutdown(self) -> None:
        await asyncio.gather(*(close(ws) for ws in list(self._sockets)))
        if self._http is not None:
            await self._http.close()

    async def handle(self, request: web.Request) -> web.StreamResponse:
        if request.headers.get("Upgrade", "").lower() == "websocket":
            return await self._socket(request)
        assert self._http is not None
        url = f"http://127.0.0.1:{self._port()}{request.rel_url}"
        headers = {k: v for k, v in request.headers.items() if k.lower() not in _HOP}
        page = request.path in ("/", "/index.html")
        if page:
            headers["Accept-Encoding"] = "identity"  # we rewrite the page: ask for it uncompressed
        async with self._http.request(request.method, url, headers=headers, data=await request.read()) as r:
            body = await r.read()
            out_headers = {k: v for k, v in r.headers.items() if k.lower() not in _HOP}
            if r.headers.get("Content-Encoding", "identity") not in ("identity", ""):
                out_headers["Content-Encoding"] = r.headers["Content-Encoding"]
            if page and r.status == 200:
                body = body.replace(b"</head>", _INJECT, 1)
                out_headers.pop("Content-Encoding", None)
            return web.Response(status=r.status, body=body, headers=out_headers)

    async def _socket(self, request: web.Request) -> web.StreamResponse:
        assert self._http is not None
        protocols = [
            p.strip() for p in request.headers.get("Sec-WebSocket-Protocol", "").split(",") if p.strip()
        ]
        ws = web.WebSocketResponse(
            protocols=protocols, max_msg_size=MAX_FROM_BROWSER, compress=False, heartbeat=HEARTBEAT_S
        )
        await ws.prepare(request)
        url = f"ws://127.0.0.1:{self._port()}{request.rel_url}"
        self._sockets.add(ws)
        try:
            async with self._http.ws_connect(
                url,
                protocols=protocols,
                max_msg_size=MAX_TO_BROWSER,
                compress=0,
                headers={PROXY_HEADER: self._secret()},  # viser's port takes only these
            ) as upstream:
                task = asyncio.create_task(_pipe(upstream, ws))
                try:
                    if (why := await _pipe(ws, upstream)) is not None:
                        self._reject(why)
                finally:
                    task.cancel()
        except aiohttp.ClientError as e:
            log.warning("viser websocket proxy: %s", e)
        finally:
            self._sockets.discard(ws)
        await close(ws)
        return ws


async def _pipe(src: Any, dst: Any) -> str | None:
    """Forward websocket messages one way until either side closes; the reason of an error
    ``src`` ended with (a message over its size limit), or None."""
    async for msg in src:
        if msg.type == WSMsgType.BINARY:
            await dst.send_bytes(msg.data)
        elif msg.type == WSMsgType.TEXT:
            await dst.send_str(msg.data)
        elif msg.type == WSMsgType.ERROR:
            return socket_error(msg)
        else:
            break
    return None
