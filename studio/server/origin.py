"""Where a request may come from: this server's own names.

A web page on another site can make a browser send requests here (a ``text/plain`` POST needs no
preflight, a websocket no CORS at all), and a name of the attacker's that resolves to this machine
(DNS rebinding) makes them same-origin for the browser. So every request must name this server in
its ``Host`` (a rebinding page's requests carry the attacker's name), and every state-changing one
(a POST, a websocket) that carries an ``Origin`` must come from this server's own origin. Tools
that are not browsers (curl, scripts) send no Origin and are not held to one.

The names are the loopback names, the address bound, and in LAN mode the names the certificate
holds (the LAN addresses and hostname the server prints).
"""

from __future__ import annotations

import ipaddress
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from urllib.parse import urlsplit

from studio.errors import StudioError

LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")
_WILDCARD = ("0.0.0.0", "::", "")
_SAFE_METHODS = ("GET", "HEAD", "OPTIONS")


def _split(authority: str) -> tuple[str, int | None] | None:
    """``host[:port]`` as (lowercase host without brackets, port), or None when malformed."""
    try:
        u = urlsplit("//" + authority)
        host, port = u.hostname, u.port
    except ValueError:
        return None
    if not host or u.username is not None or u.path or u.query or u.fragment:
        return None
    return host.rstrip("."), port


def _normal(name: str) -> str:
    name = name.strip().lower().removeprefix("[").removesuffix("]").rstrip(".")
    try:
        return str(ipaddress.ip_address(name))
    except ValueError:
        return name


def is_loopback(host: str) -> bool:
    """Whether binding ``host`` keeps the server to this machine."""
    name = _normal(host)
    if name == "localhost":
        return True
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        return False


def bind_host(host: str, lan: bool) -> str:
    """The address to bind. Beyond loopback only with ``--lan`` (HTTPS and a token).

    Raises:
        StudioError: ``host`` reaches beyond this machine and ``lan`` is off: plain HTTP without a
            token would let anyone on the network drive the robot.
    """
    if lan:
        return "0.0.0.0" if host == "127.0.0.1" else host
    if not is_loopback(host):
        raise StudioError(
            f"--host {host} serves beyond this machine, and without --lan that is plain HTTP with no "
            "token: anyone on the network could drive the robot. Use --lan (HTTPS and a token), or a "
            "loopback address (127.0.0.1, ::1, localhost) with an SSH tunnel or adb reverse"
        )
    return host


@dataclass(frozen=True)
class OwnNames:
    """The host names and addresses this server answers to."""

    names: frozenset[str]

    @classmethod
    def of(cls, bound: str, extra: Iterable[str] = ()) -> OwnNames:
        """Loopback names, the bound address (unless a wildcard) and ``extra`` (LAN names)."""
        names = {_normal(n) for n in (*LOOPBACK_NAMES, *extra)}
        if bound not in _WILDCARD:
            names.add(_normal(bound))
        return cls(frozenset(names))

    def host_ok(self, host: str | None) -> bool:
        """A ``Host`` header that names this server (any port: a tunnel may forward another)."""
        parts = _split(host) if host else None
        return parts is not None and _normal(parts[0]) in self.names

    def origin_ok(self, origin: str, scheme: str, host: str) -> bool:
        """An ``Origin`` that is this server's own: ``scheme://host`` of the request itself."""
        try:
            u = urlsplit(origin)
        except ValueError:
            return False
        mine, theirs = _split(host), _split(u.netloc) if u.scheme in ("http", "https") else None
        if mine is None or theirs is None or u.scheme != scheme or u.path not in ("", "/"):
            return False
        default = 443 if scheme == "https" else 80
        return (_normal(theirs[0]), theirs[1] or default) == (_normal(mine[0]), mine[1] or default)

    def refuse(self, method: str, scheme: str, headers: Mapping[str, str]) -> str | None:
        """Why a request must be refused (``host``, ``origin``), or None."""
        host = headers.get("Host")
        if not self.host_ok(host):
            return "host"
        origin = headers.get("Origin")
        acts = method not in _SAFE_METHODS or headers.get("Upgrade", "").lower() == "websocket"
        if acts and origin is not None and not self.origin_ok(origin, scheme, host or ""):
            return "origin"
        return None
