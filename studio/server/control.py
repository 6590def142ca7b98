"""Who may act: one client drives a robot at a time, everyone else watches.

This is the one gate every state-changing action passes (a neck drag, a gizmo, a grip, a record or
policy command, a dataset, robot or scene change, a poses stream, taking or handing over control),
whichever socket or endpoint it came in on:

- Identities are issued here, never taken from a client: an :class:`Actor` per viser client
  (``ui:<viser's id>``), per headset socket (``xr:<n>``) and per API client (``api:<n>``), each with
  a secret ``credential``. A connection the server itself tells apart (viser's socket, a headset's
  socket) is its own proof; a second channel (the feed socket ``/ui/ws``, an HTTP request) proves
  whose it is with the credential, which only that client was shown.
- :meth:`Control.allow` lets the holder of control do anything and anyone known take control;
  anything else raises :class:`Refused` (counted by action and reason), so a watcher reads but
  never acts.
- A scene with several robots has a holder per robot (``robot``: its index, 0 for the only robot
  of most scenes): one identity, and control of each robot apart, so two operators each drive
  their own and neither can act on the other's.
"""

from __future__ import annotations

import secrets
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum

from studio.errors import StudioError
from studio.server import tls, wire

#: API clients remembered at most (the oldest one not in control is forgotten first).
MAX_API_ACTORS = 16


class Action(StrEnum):
    """What an actor asks to do. Every action needs control but :attr:`TAKE`."""

    TAKE = "take"  # take control (from whoever holds it)
    HAND_OVER = "hand_over"  # give control to another actor
    RELEASE = "release"  # give control up
    DRIVE = "drive"  # headset poses
    LOOK = "look"  # drag-to-look, look straight ahead
    ARMS = "arms"  # the wrist gizmos
    GRIP = "grip"
    RECORD = "record"  # start, stop, discard, re-record; the task name
    DATASET = "dataset"  # where episodes go
    REPLAY = "replay"
    POLICY = "policy"  # start, stop, reset a rollout
    TRAIN = "train"  # start or stop training
    SWITCH = "switch"  # another robot or scene


@dataclass(frozen=True)
class Actor:
    """An identity the server issued. ``key`` ("ui:3", "xr:1", "api:2") is public (``/api/state``
    shows the holder's); ``credential`` is a secret only this client was given."""

    kind: str
    number: int
    label: str
    credential: str = field(repr=False, compare=False)

    @property
    def key(self) -> str:
        return f"{self.kind}:{self.number}"


@dataclass(frozen=True)
class Holder:
    """Who controls: ``key`` identifies the connection ("ui:3", "xr:1"); ``label`` is for people."""

    key: str
    label: str
    since: float


class Refused(StudioError):
    """An action the gate does not allow; ``reason`` is its code (``not_in_control``, ...)."""

    def __init__(self, reason: str, message: str) -> None:
        super().__init__(f"{reason}: {message}")
        self.reason = reason


class Control:
    """Thread-safe: the issued actors, who holds control, the refusals, change listeners."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._holders: dict[int, Holder] = {}  # by robot
        self._actors: dict[str, Actor] = {}
        self._numbers: dict[str, int] = {}
        self._listeners: list[Callable[[], None]] = []
        self.refused = wire.Rejections()  # by action and reason, for /api/stats

    # -- identities -----------------------------------------------------------------------
    def issue(self, kind: str, label: str, number: int | None = None) -> Actor:
        """A new identity. ``number`` is a server-side id (viser's client id); by default the next
        of ``kind``. The label may hold ``{n}`` for the number."""
        with self._lock:
            if number is None:
                number = self._numbers.get(kind, 0)
            self._numbers[kind] = max(self._numbers.get(kind, 0), number + 1)
            actor = Actor(kind, number, label.format(n=number), secrets.token_urlsafe(24))
            self._actors[actor.key] = actor
            if kind == "api":
                self._forget_old_api_actors()
            return actor

    def _forget_old_api_actors(self) -> None:
        api = [a for a in self._actors.values() if a.kind == "api"]
        holders = {h.key for h in self._holders.values()}
        for a in api[: max(0, len(api) - MAX_API_ACTORS)]:
            if a.key not in holders:
                del self._actors[a.key]

    def actor(self, credential: str | None) -> Actor | None:
        """The actor a credential proves, or None (compared in constant time, as bytes)."""
        if not credential:
            return None
        with self._lock:
            actors = list(self._actors.values())
        found = None
        for a in actors:  # every one compared, so the time tells nothing
            if tls.token_matches(credential, a.credential):
                found = a
        return found

    def forget(self, actor: Actor) -> None:
        """The actor's connection is gone: its credential stops working, and it lets go of
        control of every robot it held."""
        with self._lock:
            self._actors.pop(actor.key, None)
            held = [r for r, h in self._holders.items() if h.key == actor.key]
        for r in held:
            self.release(actor, r)

    # -- the gate -------------------------------------------------------------------------
    def allow(self, actor: Actor | None, action: Action, robot: int = 0) -> None:
        """Raise :class:`Refused` unless ``actor`` may do ``action`` on ``robot`` now (and count
        the refusal)."""
        with self._lock:
            known = actor is not None and self._actors.get(actor.key) is actor
            holder = self._holders.get(robot)
        if actor is not None and not known:  # a client gone, or an identity not from here
            self._refuse(action, "unknown_actor", f"{action} needs a client the server knows")
        if actor is not None and (action is Action.TAKE or (holder is not None and holder.key == actor.key)):
            return
        who = "nobody controls the robot" if holder is None else f"{holder.label} controls the robot"
        self._refuse(action, "not_in_control", f"{action} needs control; {who} (take control first)")

    def may(self, actor: Actor | None, action: Action, robot: int = 0) -> bool:
        try:
            self.allow(actor, action, robot)
        except Refused:
            return False
        return True

    def _refuse(self, action: Action, reason: str, message: str) -> None:
        self.refused.add(str(action), reason)
        raise Refused(reason, message)

    # -- control --------------------------------------------------------------------------
    @property
    def holder(self) -> Holder | None:
        """Who controls robot 0 (the only robot of most scenes)."""
        return self.holder_of(0)

    def holder_of(self, robot: int) -> Holder | None:
        with self._lock:
            return self._holders.get(robot)

    def is_holder(self, actor: Actor | None, robot: int = 0) -> bool:
        h = self.holder_of(robot)
        return actor is not None and h is not None and h.key == actor.key

    def take(self, actor: Actor | None, robot: int = 0) -> None:
        """Give control of ``robot`` to ``actor`` (taking it from whoever had it)."""
        self.allow(actor, Action.TAKE, robot)
        assert actor is not None
        with self._lock:
            self._holders[robot] = Holder(actor.key, actor.label, time.time())
        self._notify()

    def hand_over(self, actor: Actor | None, to: str, robot: int = 0) -> None:
        """The holder gives control of ``robot`` to the actor whose key is ``to``."""
        self.allow(actor, Action.HAND_OVER, robot)
        with self._lock:
            other = self._actors.get(to)
        if other is None:
            raise Refused("unknown_actor", f"no client {to[:64]!r} to hand control to")
        with self._lock:
            self._holders[robot] = Holder(other.key, other.label, time.time())
        self._notify()

    def claim_if_free(self, actor: Actor, robot: int = 0) -> bool:
        """Take control of ``robot`` only if nobody holds it; returns whether ``actor`` holds it now."""
        with self._lock:
            h = self._holders.get(robot)
            changed = h is None and self._actors.get(actor.key) is actor
            if changed:
                self._holders[robot] = h = Holder(actor.key, actor.label, time.time())
            held = h is not None and h.key == actor.key
        if changed:
            self._notify()
        return held

    def release(self, actor: Actor, robot: int = 0) -> None:
        """Drop control of ``robot`` if ``actor`` holds it (a client leaving, or giving up)."""
        with self._lock:
            h = self._holders.get(robot)
            if h is None or h.key != actor.key:
                return
            del self._holders[robot]
        self._notify()

    def on_change(self, fn: Callable[[], None]) -> None:
        """Call ``fn()`` whenever the holder of any robot changes (it asks :meth:`holder_of`)."""
        self._listeners.append(fn)

    def _notify(self) -> None:
        for fn in list(self._listeners):
            fn()
