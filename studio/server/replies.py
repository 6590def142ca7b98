"""What every route and socket of the front server shares: reading a POST body through the one
decoder, answering a refusal or a bad request with its reason (and counting it), and closing
websockets that may have stopped reading."""

from __future__ import annotations

import asyncio
import contextlib
from typing import Any

import aiohttp
from aiohttp import web

from studio.errors import InputError
from studio.server import wire

#: The largest POST body (bytes).
MAX_BODY_BYTES = 4 * 1024 * 1024
#: The header an API client proves who it is with (the credential POST /api/control gave it).
CREDENTIAL_HEADER = "X-Studio-Credential"
# A browser that stops reading (a sleeping laptop, a dead Wi-Fi link) fills its socket's buffers;
# a ping it cannot answer in time drops it, and shutdown gives each socket this long to close.
HEARTBEAT_S = 10.0
CLOSE_TIMEOUT_S = 1.0


async def read_body(request: web.Request) -> dict[str, Any]:
    """A POST's JSON object, through the one decoder every socket uses too."""
    try:
        raw = await request.read()
    except web.HTTPRequestEntityTooLarge:
        raise InputError(f"too_large: a body is at most {MAX_BODY_BYTES} bytes") from None
    return wire.decode(raw)


def refused(
    rejected: wire.Rejections, channel: str, why: str, message: str, status: int = 403
) -> web.Response:
    """A refusal (403, or 401 for no sign-in) with its reason, counted under ``channel``."""
    rejected.add(channel, why)
    return web.json_response({"error": message, "reason": why}, status=status)


def bad_request(
    rejected: wire.Rejections, request: web.Request, e: Exception, why: str | None = None
) -> web.Response:
    """400 (413 for a body over the size limit) with the reason, counted under the endpoint's path."""
    why = why or (wire.reason(e) if isinstance(e, InputError) else "refused")
    rejected.add(request.path.lstrip("/"), why)
    status = 413 if why == "too_large" else 400
    return web.json_response({"error": str(e), "reason": why}, status=status)


async def close(ws: web.WebSocketResponse) -> None:
    """Close a websocket, or give up on it after CLOSE_TIMEOUT_S: a client that stopped reading
    never takes the close frame, and must not hold the server (its shutdown) with it."""
    with contextlib.suppress(TimeoutError, ConnectionError):
        await asyncio.wait_for(ws.close(), CLOSE_TIMEOUT_S)


def socket_error(msg: aiohttp.WSMessage) -> str:
    """The reason of a websocket error aiohttp reports before it closes the socket."""
    code = getattr(msg.data, "code", None)
    return {1009: "too_large", 1007: "utf8"}.get(code, "error") if isinstance(code, int) else "error"
