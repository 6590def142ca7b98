"""LAN mode's login: one-time pairing codes traded for per-device session cookies.

The URL the server prints (and the QR codes it shows) carry a pairing code. A code works once: the
device that opens it gets a cookie with a secret of its own, the code is spent, and a new one takes
its place (printed, and shown to signed-in browsers). A URL that leaks after use (a screenshot, a
browser history, a shoulder) opens nothing. Everything is compared in constant time, as bytes, so
no token or cookie (non-ASCII included) can do more than fail. All of it lives in memory: a
restart signs every device out.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

from studio.server import tls

#: Unspent codes kept at most (the oldest is dropped first), and sessions at most.
MAX_CODES = 32
MAX_SESSIONS = 256


class Pairing:
    """Pairing codes and the sessions they opened. Thread-safe."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._codes: list[str] = []
        self._sessions: list[str] = []
        self._listeners: list[Callable[[str], None]] = []

    def code(self) -> str:
        """A fresh one-time pairing code."""
        code = tls.new_token()
        with self._lock:
            self._codes.append(code)
            del self._codes[:-MAX_CODES]
        return code

    def redeem(self, given: str) -> str | None:
        """Spend a pairing code: the new session's secret (for its cookie), or None."""
        with self._lock:
            spent = _find(given, self._codes)
            if spent is None:
                return None
            self._codes.remove(spent)
            session = tls.new_token()
            self._sessions.append(session)
            del self._sessions[:-MAX_SESSIONS]
        for fn in list(self._listeners):
            fn(spent)
        return session

    def signed_in(self, cookie: str | None) -> bool:
        """Whether a session cookie is one this server issued."""
        with self._lock:
            return _find(cookie, self._sessions) is not None

    def on_redeem(self, fn: Callable[[str], None]) -> None:
        """Call ``fn(code)`` whenever a code is spent (to show its replacement)."""
        self._listeners.append(fn)


def _find(given: str | None, secrets: list[str]) -> str | None:
    found = None
    for s in secrets:  # every one compared, so the time tells nothing
        if tls.token_matches(given, s):
            found = s
    return found
