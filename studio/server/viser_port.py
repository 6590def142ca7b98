"""viser's internal port: bound to 127.0.0.1 on a random port, and its websocket (which drives the
panels and gizmos) opened only by the front server's proxy.

Binding to loopback keeps other machines out, not other programs or web pages on this one: a page
anywhere can open ``ws://127.0.0.1:<port>`` (websockets know no same-origin rule) and a rebinding
name can reach it too. So the proxy adds a secret header, which no browser can set on a websocket,
and a connection without it is closed before viser builds a client for it. viser (its static files
on that port excepted) has no hook for this before the handshake; the check is the first of its
low-level connect callbacks, which run before any message of the client is read.
"""

from __future__ import annotations

import contextlib
import io
import logging
import secrets
from collections.abc import Callable
from typing import Any

import viser

from studio.server import tls

#: The header the proxy adds to every websocket it opens to viser.
PROXY_HEADER = "X-Studio-Proxy"


class _NotTheProxy(Exception):
    """A websocket on viser's port without the proxy's secret (ends viser's handler, silently)."""


class _QuietRefusals(logging.Filter):
    """websockets logs a handler's exception as an error with a traceback: not for these."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not (record.exc_info and isinstance(record.exc_info[1], _NotTheProxy))


def start_viser(on_refused: Callable[[], None]) -> tuple[viser.ViserServer, str]:
    """viser on 127.0.0.1 at a free port, taking websockets only with the secret; returns the
    server and the secret for :data:`PROXY_HEADER`. ``on_refused`` is called per refused socket."""
    secret = secrets.token_urlsafe(32)
    # viser prints its own (internal) address unconditionally: users must open ours instead
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    infra = server._websock_server
    logging.getLogger("websockets.server").addFilter(_QuietRefusals())

    async def check(conn: Any) -> None:
        raw = infra._live_connections.get(conn.client_id)
        request = getattr(raw, "request", None)
        given = request.headers.get(PROXY_HEADER) if request is not None else None
        if tls.token_matches(given, secret):
            return
        on_refused()
        infra._client_state_from_id.pop(conn.client_id, None)
        infra._live_connections.pop(conn.client_id, None)
        if raw is not None:
            await raw.close(1008, "studio: open the studio's own port, not viser's")
        raise _NotTheProxy  # no further connect callback runs: no client, no panels, no control

    infra._client_connect_cb.insert(0, check)
    return server, secret
