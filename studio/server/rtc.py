"""WebRTC for the headset: the stereo feed as one video track, poses on a data channel.

The websocket ``/xr/ws`` sends every frame as a JPEG over TCP, with no congestion control beyond
"newest frame only"; across the internet that stalls on loss and floods a thin link. Here the
camera's newest pair, left | right side by side (as the websocket sends it), goes as one video
track (VP8 or H.264: the encoder's own rate control, and keyframes when the receiver reports loss;
aiortc does both), and the page's messages (:mod:`studio.server.xr`'s schema, the same text)
come on one data channel the page opens unordered and without retransmission: a late pose is
worth nothing, and the next one supersedes it. The server answers on the same channel with the
headset's status.

Signalling is one request to the studio's own server (``POST /api/rtc/offer``: the page's offer
in, the answer out, every candidate gathered first, so there is no trickle); ``GET /api/rtc``
tells the page the ICE servers (STUN/TURN, ``studio serve --ice-server``) to use. With none, only
host candidates are gathered: enough on one machine or a LAN; across NATs a TURN server (or a
tunnel) is needed, see the README.

A :class:`Link` is what the server behind a peer is: the headset's identity, validation and
control path are the websocket's (:mod:`studio.server.headset` builds both).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
from collections.abc import Callable, Coroutine, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Protocol
from urllib.parse import unquote

import av
import numpy as np
from aiortc import (
    MediaStreamTrack,
    RTCConfiguration,
    RTCDataChannel,
    RTCIceServer,
    RTCPeerConnection,
    RTCSessionDescription,
)
from aiortc.exceptions import InvalidStateError

from studio.camera import StereoFrame
from studio.errors import InputError

log = logging.getLogger("studio.server.rtc")
#: The RTP clock of video (Hz).
VIDEO_CLOCK = 90_000
#: How often the track looks for the camera's next frame (s).
POLL_S = 0.005
#: The longest offer accepted (characters): a real one is a few kilobytes.
MAX_SDP = 64 * 1024
STATUS_S = 0.25
#: A peer not heard from this long is gone (the page sends at least a ping a second): a closed
#: tab sends no goodbye, and ICE's own consent checks take half a minute to notice.
SILENT_S = 10.0


@dataclass(frozen=True)
class IceServer:
    """One STUN or TURN server, as ``studio serve --ice-server`` names it:
    ``stun:host[:port]`` or ``turn[s]:user:password@host[:port][?transport=udp|tcp]``."""

    url: str
    username: str | None = None
    credential: str | None = None

    @classmethod
    def parse(cls, text: str) -> IceServer:
        """Raises InputError for anything but a stun:, turn: or turns: URL (TURN with its user)."""
        scheme, sep, rest = text.partition(":")
        if not sep or scheme not in ("stun", "stuns", "turn", "turns") or not rest:
            raise InputError(f"ice: {text!r} is not a stun:, turn: or turns: URL")
        user = password = None
        if "@" in rest:
            auth, _, rest = rest.rpartition("@")
            user, _, password = auth.partition(":")
            user, password = unquote(user), unquote(password)
        if scheme.startswith("turn") and not (user and password):
            raise InputError(f"ice: a TURN server needs its user: turn:USER:PASSWORD@{rest}")
        if not rest or "@" in rest:
            raise InputError(f"ice: {text!r} names no host")
        return cls(f"{scheme}:{rest}", user, password)

    def as_dict(self) -> dict[str, str]:
        """As a page's RTCIceServer."""
        d = {"urls": self.url}
        if self.username is not None and self.credential is not None:
            d |= {"username": self.username, "credential": self.credential}
        return d


class Link(Protocol):
    """The server's side of one headset: what it is told, what it says, when it leaves."""

    def receive(self, text: str) -> None:
        """One message from the page (pose, ack, control): validated and applied, or counted."""

    def status(self) -> dict[str, Any]:
        """The status message the page shows."""

    def close(self) -> None:
        """The peer is gone: forget the headset."""


class StereoTrack(MediaStreamTrack):
    """The camera's newest stereo pair, left | right, once per new camera frame."""

    kind = "video"

    def __init__(self, latest: Callable[[], StereoFrame | None], demand: Callable[[], None]) -> None:
        super().__init__()
        self._latest, self._demand = latest, demand
        self._last_seq: int | None = None
        self._t0: float | None = None
        self._pts = -1
        self.sent = 0

    async def recv(self) -> av.VideoFrame:
        while True:
            self._demand()  # the camera renders while someone watches
            f = self._latest()
            if f is not None and f.seq != self._last_seq:
                break
            await asyncio.sleep(POLL_S)
        self._last_seq = f.seq
        if self._t0 is None:
            self._t0 = f.stamp
        # the capture time as the RTP clock; a new camera (another robot) must not step it back
        self._pts = max(self._pts + 1, round((f.stamp - self._t0) * VIDEO_CLOCK))
        frame = av.VideoFrame.from_ndarray(np.concatenate([f.images[0], f.images[1]], axis=1), format="rgb24")
        frame.pts = self._pts
        frame.time_base = Fraction(1, VIDEO_CLOCK)
        self.sent += 1
        return frame


def parse_offer(body: Any) -> RTCSessionDescription:
    """The page's ``{"type": "offer", "sdp": ...}``. Raises InputError with a reason code."""
    if not isinstance(body, dict) or body.get("type") != "offer":
        raise InputError('shape: the body must be {"type": "offer", "sdp": "..."}')
    sdp = body.get("sdp")
    if not isinstance(sdp, str) or not sdp.startswith("v=0") or len(sdp) > MAX_SDP:
        raise InputError(f"sdp: the offer must be an SDP text (v=0 ...) of at most {MAX_SDP} characters")
    if "m=application" not in sdp or "m=video" not in sdp:
        raise InputError("sdp: the offer needs a video (receive) section and a data channel")
    return RTCSessionDescription(sdp=sdp, type="offer")


class Peers:
    """Every WebRTC peer of this server."""

    def __init__(
        self,
        ice_servers: Sequence[IceServer],
        latest: Callable[[], StereoFrame | None],
        demand: Callable[[], None],
    ) -> None:
        self.ice_servers = tuple(ice_servers)
        self._latest, self._demand = latest, demand
        self._peers: set[RTCPeerConnection] = set()
        self._tasks: set[asyncio.Future[None]] = set()

    def config(self) -> dict[str, Any]:
        """What the page needs before its offer."""
        return {"ice_servers": [s.as_dict() for s in self.ice_servers]}

    async def answer(self, offer: RTCSessionDescription, link: Link) -> RTCSessionDescription:
        """Accept an offer for ``link``: the feed's track added, the page's channel served.

        Raises:
            InputError: an offer aiortc cannot answer (``sdp:`` reason); the link is closed.
        """
        pc = RTCPeerConnection(
            RTCConfiguration(
                iceServers=[RTCIceServer(s.url, s.username, s.credential) for s in self.ice_servers]
            )
        )
        self._peers.add(pc)
        closed = False
        loop = asyncio.get_running_loop()
        heard = loop.time()

        async def close() -> None:
            nonlocal closed
            if not closed:
                closed = True  # the watchdog ends with it
                link.close()
            self._peers.discard(pc)
            await pc.close()

        def on_message(m: str | bytes) -> None:
            nonlocal heard
            heard = loop.time()
            if isinstance(m, str):
                link.receive(m)

        async def watch() -> None:
            while not closed:
                await asyncio.sleep(1.0)
                if loop.time() - heard > SILENT_S:
                    log.warning("a WebRTC headset went silent for %.0f s; closing its peer", SILENT_S)
                    await close()

        self._keep(watch())

        @pc.on("datachannel")
        def on_channel(channel: RTCDataChannel) -> None:
            channel.on("message", on_message)
            task = self._keep(_status(channel, link))

            @channel.on("close")
            def on_close() -> None:
                task.cancel()
                self._keep(close())

        @pc.on("connectionstatechange")
        async def on_state() -> None:
            if pc.connectionState in ("failed", "closed"):
                await close()

        try:
            await pc.setRemoteDescription(offer)
            pc.addTrack(StereoTrack(self._latest, self._demand))
            await pc.setLocalDescription(await pc.createAnswer())
        except Exception as e:  # aiortc says what it cannot take in many ways; the peer is dropped
            await close()
            raise InputError(f"sdp: the offer could not be answered: {e}") from e
        answer = pc.localDescription
        return RTCSessionDescription(sdp=answer.sdp, type=answer.type)

    def _keep(self, coro: Coroutine[Any, Any, None]) -> asyncio.Future[None]:
        """A task held until it ends (the loop keeps only weak references)."""
        task = asyncio.ensure_future(coro)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)
        return task

    async def close(self) -> None:
        for task in list(self._tasks):
            task.cancel()
        await asyncio.gather(*(pc.close() for pc in list(self._peers)), return_exceptions=True)
        self._peers.clear()


async def _status(channel: RTCDataChannel, link: Link) -> None:
    with contextlib.suppress(asyncio.CancelledError, ConnectionError, InvalidStateError):  # it closed
        while channel.readyState != "open":
            await asyncio.sleep(0.05)
        while channel.readyState == "open":
            channel.send(json.dumps(link.status()))
            await asyncio.sleep(STATUS_S)
