"""WebRTC for the headset: the stereo feed as one video track, poses on a data channel.

The websocket ``/xr/ws`` sends every frame as a JPEG over TCP, with no congestion control beyond
"newest frame only"; across the internet that stalls on loss and floods a thin link. Here the
camera's newest pair, left | right side by side (as the websocket sends it), goes as one video
track (VP8 or H.264: the encoder's own rate control, and keyframes when the receiver reports loss;
aiortc does both, and :class:`SteadyEncoder` spaces out what costs a keyframe), and the page's messages (:mod:`studio.server.xr`'s schema, the same text)
come on one data channel the page opens unordered and without retransmission: a late pose is
worth nothing, and the next one supersedes it. The server answers on the same channel with the
headset's status.

Each frame sent is also announced on the data channel (``{"type": "frame", "pts", "stamp",
"seq", "marker"}``): the capture time (the camera's ``perf_counter`` clock, s) of the RTP timestamp
``pts`` (90 kHz, counted from the peer's first frame; the RTP stream adds a random origin the page
finds by matching, see ``web/ui/rtc.js``), so a page knows how old what it draws is, as the
websocket's frame header tells it.

Signalling is one request to the studio's own server (``POST /api/rtc/offer``: the page's offer
in, the answer out, every candidate gathered first, so there is no trickle); ``GET /api/rtc``
tells the page the ICE servers (STUN/TURN, ``studio serve --ice-server``) to use. With none, only
host candidates are gathered: enough on one machine or a LAN; across NATs a TURN server (or a
tunnel) is needed, see the README.

A :class:`Link` is what the server behind a peer is: the headset's identity, validation and
control path are the websocket's (:mod:`studio.server.headset` builds both).
The laptop UI's feed panel only watches: ``POST /api/rtc/watch`` (a :class:`Watcher`)
answers an offer with the same track and a channel that takes acknowledgements and pings, and no
headset, no identity, no control; its look pad and shortcuts stay on ``/ui/ws`` (reliable and in
order, as accumulated drags need), which sends no JPEGs while the page takes the track.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import math
import time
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
from aiortc.codecs.h264 import H264Encoder
from aiortc.codecs.vpx import Vp8Encoder
from aiortc.exceptions import InvalidStateError
from aiortc.rtp import is_rtcp
from av.frame import Frame

from studio.camera import StereoFrame
from studio.errors import InputError
from studio.server import wire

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
#: A page starved of CPU (the viser page under software WebGL at load 12 on 2 cores) was seen to
#: run no timer for over 10 s.
SILENT_S = 20.0
#: The longest a peer may take from the answer to its data channel (s): ICE, DTLS and SCTP take a
#: few round trips, and on a loaded machine seconds; the page gives up sooner (web/ui/feed.js).
CONNECT_S = 30.0
#: The shortest time between two keyframes the receiver asks for (s): on a lossy link nearly
#: every keyframe loses a packet, so each answered request brings the next (see SteadyEncoder).
KEYFRAME_MIN_S = 1.0
#: The shortest time between two changes of the encoder's bitrate (s), and the smallest change
#: made (a fraction): aiortc builds a new encoder, and so sends a keyframe, for each change.
RATE_HOLD_S = 4.0
RATE_STEP = 0.25
#: The link's loss (a fraction of the video's packets, from the receiver's reports) from which each
#: packet is sent twice (:class:`Copies`), measured over ``COPY_WINDOW_S`` of at least
#: ``COPY_MIN_PACKETS`` packets; copies are kept while a ``COPY_HOLD_S`` of them still loses a packet.
COPY_LOSS = 0.01
COPY_WINDOW_S = 5.0
COPY_MIN_PACKETS = 50
COPY_HOLD_S = 30.0
#: How often the sender's statistics are read for the receiver's reports (s).
COPY_POLL_S = 1.0
#: ``studio serve --rtc-copies``: send copies when the link loses packets, always, or never.
COPY_MODES = ("auto", "on", "off")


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

    def receive(self, message: str | bytes) -> None:
        """One message from the page (JSON: pose, ack, control; bytes: a binary pose):
        validated and applied, or counted."""

    def status(self) -> dict[str, Any] | None:
        """The status message the page shows (None: nothing to tell)."""

    def close(self) -> None:
        """The peer is gone: forget the headset."""


class StereoTrack(MediaStreamTrack):
    """The camera's newest stereo pair, left | right, once per new camera frame."""

    kind = "video"

    def __init__(
        self,
        latest: Callable[[], StereoFrame | None],
        demand: Callable[[], None],
        on_frame: Callable[[int, StereoFrame], None] = lambda pts, f: None,
    ) -> None:
        super().__init__()
        self._latest, self._demand, self._on_frame = latest, demand, on_frame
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
        self._on_frame(self._pts, f)
        return frame


@dataclass
class VideoCounts:
    """What every peer's video encoder has done (summed; ``/api/stats`` ``rtc.video``)."""

    frames: int = 0  # frames encoded
    keyframes: int = 0  # of them keyframes: asked for, or a new encoder's first
    restarts: int = 0  # new encoders (a bitrate change)
    requests: int = 0  # keyframes the receivers asked for (picture loss)
    deferred: int = 0  # of them not answered at once (KEYFRAME_MIN_S)
    rate_changes: int = 0  # receivers' bitrate estimates followed (each a new encoder)
    rate_held: int = 0  # those not followed (RATE_HOLD_S, RATE_STEP)
    bitrate: int = 0  # what the newest encoder aims at (bit/s)
    bitrate_asked: int = 0  # the newest estimate a receiver sent (bit/s)
    copying: int = 0  # peers sending each video packet twice now (Copies)
    copies_started: int = 0  # times a peer began to
    copied: int = 0  # video packets sent a second time

    def as_dict(self) -> dict[str, int]:
        return dict(self.__dict__)


class SteadyEncoder:
    """aiortc's encoder (VP8 or H.264), with what costs a keyframe spaced out.

    aiortc answers every picture-loss report with a keyframe, and every change of the
    receiver's bitrate estimate by over 10 % with a new encoder (whose first frame is a
    keyframe too). A keyframe is several times a frame's size; on a lossy link (3 %) nearly every
    one loses a packet, the receiver asks again, and the keyframes crowd out the frames. Here a
    request is answered at most every ``KEYFRAME_MIN_S`` (one that comes sooner is answered when
    that time has passed, not dropped), and the bitrate follows the estimate only by steps of
    ``RATE_STEP`` at most every ``RATE_HOLD_S``. Mixed before the aiortc class it wraps (its
    ``_base``); ``clock`` is a parameter for the tests.
    """

    _base: type[Vp8Encoder] | type[H264Encoder]
    codec: Any

    def __init__(self, counts: VideoCounts, clock: Callable[[], float] = time.monotonic) -> None:
        super().__init__()
        self.counts, self._clock = counts, clock
        self._key_at = self._rate_at = -math.inf
        self._key_due = False
        counts.bitrate = self.target_bitrate

    @property
    def _rate(self) -> Any:
        """The aiortc class's own ``target_bitrate`` (the property this one stands before)."""
        return vars(self._base)["target_bitrate"]

    @property
    def target_bitrate(self) -> int:
        return int(self._rate.__get__(self))

    @target_bitrate.setter
    def target_bitrate(self, bitrate: int) -> None:
        self.counts.bitrate_asked = int(bitrate)
        now, current = self._clock(), self.target_bitrate
        if now - self._rate_at < RATE_HOLD_S or abs(bitrate - current) <= RATE_STEP * current:
            self.counts.rate_held += 1
            return
        self._rate.__set__(self, bitrate)
        if self.target_bitrate != current:  # not clamped back to where it was
            self._rate_at = now
            self.counts.rate_changes += 1
            self.counts.bitrate = self.target_bitrate

    def encode(self, frame: Frame, force_keyframe: bool = False) -> tuple[list[bytes], int]:
        now, counts = self._clock(), self.counts
        if force_keyframe:
            counts.requests += 1
        force = False
        if force_keyframe or self._key_due:
            force = now - self._key_at >= KEYFRAME_MIN_S
            counts.deferred += int(force_keyframe and not force)
            self._key_due = not force
        before = self.codec
        out = self._base.encode(self, frame, force)  # type: ignore[arg-type]
        restarted = self.codec is not before
        counts.frames += 1
        counts.restarts += int(restarted and before is not None)
        if force or restarted:  # a new encoder's first frame is a keyframe as well
            self._key_at, self._key_due = now, False
            counts.keyframes += 1
        return out


class SteadyVp8(SteadyEncoder, Vp8Encoder):
    _base = Vp8Encoder


class SteadyH264(SteadyEncoder, H264Encoder):
    _base = H264Encoder


class Copies:
    """Each video packet sent twice while the link loses packets.

    A lost packet stalls its frame, and every frame after it, until NACK brings it again: a round
    trip and more (on a 200 ms link with 3 % loss and 3-4 packets a frame, about one frame in nine
    by that count, and the latency p95 is theirs). A second copy of every packet, sent after its
    frame's last one, leaves a frame short only where both copies are lost (0.09 % of packets at
    3 %). The receiver's SRTP drops the copy that comes second as a replay, so it costs bandwidth
    only: the feed's, twice (a few hundred kbit/s here), and the receiver's bitrate estimate, made
    from the queue's delay, sees the copies in the queue.

    ``auto`` (the default) turns copies on when the receiver's reports over ``COPY_WINDOW_S`` say
    ``COPY_LOSS`` of the packets were lost (its reports count what arrived before any retransmission
    and with copies on, what both copies missed), and off when ``COPY_HOLD_S`` of copies lost no
    packet at all (then the link is measured again without them); ``on`` and ``off`` hold.
    :meth:`observe` is the decision, fed the receiver's cumulative counts; :meth:`install` puts the
    copying into the peer's transport (aiortc's, below its sender), :meth:`run` feeds the counts.
    """

    def __init__(
        self, counts: VideoCounts, mode: str = "auto", clock: Callable[[], float] = time.monotonic
    ) -> None:
        if mode not in COPY_MODES:
            raise InputError(f"rtc_copies: one of {', '.join(COPY_MODES)}, not {mode!r}")
        self.counts, self.mode, self._clock = counts, mode, clock
        self.on = False
        self._since = 0.0  # when the state changed, or the hold was renewed
        self._seen: list[tuple[float, int, int]] = []  # (time, packets reported on, lost)
        self._held: list[bytes] = []  # this frame's packets, to send again after its last
        self._ssrc: int | None = None
        if mode == "on":
            self._turn(True)

    def _turn(self, on: bool) -> None:
        if on != self.on:
            self.on = on
            self.counts.copying += 1 if on else -1
            self.counts.copies_started += int(on)
            self._held.clear()
        self._since = self._clock()

    def observe(self, packets: int, lost: int) -> None:
        """A receiver report: ``packets`` of the stream it covers (received + lost), ``lost``
        (both cumulative, as RTCP's receiver report counts them)."""
        now = self._clock()
        if self.mode != "auto" or (self._seen and packets == self._seen[-1][1]):
            return  # held on or off, or the same report again
        self._seen.append((now, packets, lost))
        keep = COPY_HOLD_S if self.on else COPY_WINDOW_S
        while len(self._seen) > 1 and now - self._seen[1][0] >= keep:
            self._seen.pop(0)
        t0, p0, l0 = self._seen[0]
        # the reports since the state changed only: those before speak of the other state
        if t0 < self._since:
            return
        sent, missed = packets - p0, lost - l0
        if not self.on:
            if (
                now - t0 >= COPY_WINDOW_S - COPY_POLL_S
                and sent >= COPY_MIN_PACKETS
                and missed >= COPY_LOSS * sent
            ):
                self._turn(True)
                self._seen = [self._seen[-1]]
        elif now - t0 >= COPY_HOLD_S - COPY_POLL_S:
            if missed > 0:  # a packet both copies missed: the link still loses
                self._since = now
            else:
                self._turn(False)
            self._seen = [self._seen[-1]]

    def install(self, sender: Any) -> bool:
        """Copy ``sender``'s video packets in its DTLS transport from now on (False, with a
        warning: this aiortc's transport is not the one this was written against)."""
        dtls: Any = getattr(sender, "transport", None)
        ice: Any = getattr(dtls, "transport", None)
        if not (hasattr(dtls, "_send_rtp") and hasattr(dtls, "_tx_srtp") and hasattr(ice, "_send")):
            log.warning("the video packets cannot be copied: aiortc's transport is not as expected")
            self._turn(False)
            return False
        self._ssrc = sender._ssrc
        send_rtp = dtls._send_rtp

        async def send(data: bytes) -> None:
            if not self.on or is_rtcp(data) or int.from_bytes(data[8:12], "big") != self._ssrc:
                return await send_rtp(data)  # RTCP, a retransmission, or no copies
            if dtls.state != "connected":
                raise ConnectionError("Cannot send encrypted RTP, not connected")
            protected = dtls._tx_srtp.protect(data)  # once: SRTP refuses to protect one packet twice
            await ice._send(protected)
            self._held.append(protected)
            if data[1] & 0x80:  # the frame's last packet (the marker bit): its copies follow
                held, self._held = self._held, []
                for packet in held:
                    await ice._send(packet)
                self.counts.copied += len(held)

        dtls._send_rtp = send
        return True

    async def run(self, sender: Any, running: Callable[[], bool]) -> None:
        """Feed :meth:`observe` the receiver's reports on ``sender``'s stream while ``running()``."""
        while running():
            await asyncio.sleep(COPY_POLL_S)
            with contextlib.suppress(Exception):  # a sender closing under its statistics
                for s in (await sender.getStats()).values():
                    if s.type == "remote-inbound-rtp" and s.ssrc == self._ssrc:
                        self.observe(s.packetsReceived + s.packetsLost, s.packetsLost)

    def close(self) -> None:
        self._turn(False)


def steady_encoder(mime_type: str, counts: VideoCounts) -> SteadyEncoder | None:
    """The :class:`SteadyEncoder` for a negotiated codec (None: one it does not wrap)."""
    kinds: dict[str, type[SteadyVp8] | type[SteadyH264]] = {"video/vp8": SteadyVp8, "video/h264": SteadyH264}
    kind = kinds.get(mime_type.lower())
    return None if kind is None else kind(counts)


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
        copies: str = "auto",
    ) -> None:
        if copies not in COPY_MODES:
            raise InputError(f"rtc_copies: one of {', '.join(COPY_MODES)}, not {copies!r}")
        self.ice_servers = tuple(ice_servers)
        self.copies = copies
        self._latest, self._demand = latest, demand
        self._peers: set[RTCPeerConnection] = set()
        self._tasks: set[asyncio.Future[None]] = set()
        self.watchers = 0  # pages watching the feed over WebRTC now (Watcher)
        self.watcher_frames = 0  # frames they acknowledged
        self.watcher_rejected: dict[str, int] = {}  # what they sent that was refused, by reason
        self.video = VideoCounts()  # what the peers' encoders did

    def __len__(self) -> int:
        """Peers now, from their offer until they close."""
        return len(self._peers)

    def config(self) -> dict[str, Any]:
        """What the page needs before its offer."""
        return {"ice_servers": [s.as_dict() for s in self.ice_servers]}

    async def answer(
        self,
        offer: RTCSessionDescription,
        link: Link,
        latest: Callable[[], StereoFrame | None] | None = None,
        demand: Callable[[], None] | None = None,
    ) -> RTCSessionDescription:
        """Accept an offer for ``link``: the feed's track added (from ``latest`` and ``demand``:
        another robot's camera; the peers' own by default), the page's channel served.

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

        copies = Copies(self.video, self.copies)

        async def close() -> None:
            nonlocal closed
            if not closed:
                closed = True  # the watchdog ends with it
                link.close()
                copies.close()
            self._peers.discard(pc)
            await pc.close()

        def on_message(m: str | bytes) -> None:
            nonlocal heard
            heard = loop.time()
            link.receive(m)  # JSON text, or a binary pose

        async def watch() -> None:
            while not closed:
                await asyncio.sleep(1.0)
                limit = SILENT_S if channels else CONNECT_S  # silence counts once its channel is open
                if loop.time() - heard > limit:
                    what = "went silent" if channels else "opened no data channel"
                    log.warning("a WebRTC peer %s for %.0f s; closing it", what, limit)
                    await close()

        self._keep(watch())

        channels: list[RTCDataChannel] = []

        def on_frame(pts: int, f: StereoFrame) -> None:
            # the capture time of the RTP timestamp `pts` (see the module's docstring)
            msg = json.dumps(
                {"type": "frame", "pts": pts, "stamp": f.stamp, "seq": f.seq, "marker": f.marker}
            )
            for channel in channels:
                if channel.readyState == "open":
                    with contextlib.suppress(ConnectionError, InvalidStateError):
                        channel.send(msg)

        @pc.on("datachannel")
        def on_channel(channel: RTCDataChannel) -> None:
            nonlocal heard
            heard = loop.time()
            channels.append(channel)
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
            sender = pc.addTrack(StereoTrack(latest or self._latest, demand or self._demand, on_frame))
            await pc.setLocalDescription(await pc.createAnswer())
            self._steady(pc, sender)
            if self.copies != "off" and copies.install(sender):
                self._keep(copies.run(sender, lambda: not closed))
        except Exception as e:  # aiortc says what it cannot take in many ways; the peer is dropped
            await close()
            raise InputError(f"sdp: the offer could not be answered: {e}") from e
        answer = pc.localDescription
        return RTCSessionDescription(sdp=answer.sdp, type=answer.type)

    def _steady(self, pc: RTCPeerConnection, sender: Any) -> None:
        """Give ``sender`` a :class:`SteadyEncoder` for the codec the answer chose, before its
        first frame (aiortc makes its own encoder only when it has none)."""
        codecs = [c for t in pc.getTransceivers() if t.sender is sender for c in t._codecs]
        sent = next((c for c in codecs if c.mimeType.lower() != "video/rtx"), None)
        encoder = None if sent is None else steady_encoder(sent.mimeType, self.video)
        if encoder is None or not hasattr(sender, "_RTCRtpSender__encoder"):
            log.warning("the video encoder stays aiortc's own: %s", sent and sent.mimeType)
            return
        sender._RTCRtpSender__encoder = encoder

    def _keep(self, coro: Coroutine[Any, Any, None]) -> asyncio.Future[None]:
        """A task held until it ends (the loop keeps only weak references)."""
        task = asyncio.ensure_future(coro)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)
        return task

    def stats(self) -> dict[str, Any]:
        """The watchers' counts (peers now, their acknowledged frames, what they sent that was
        refused) and the video encoders' (:class:`VideoCounts`)."""
        return {
            "watchers": self.watchers,
            "watcher_frames": self.watcher_frames,
            "watcher_rejected": self.watcher_rejected,
            "video": self.video.as_dict(),
        }

    async def close(self) -> None:
        for task in list(self._tasks):
            task.cancel()
        await asyncio.gather(*(pc.close() for pc in list(self._peers)), return_exceptions=True)
        self._peers.clear()


class Watcher:
    """A page that watches the feed: acknowledgements and pings on its channel, nothing else."""

    def __init__(self, peers: Peers) -> None:
        self._peers = peers
        self._open = True
        peers.watchers += 1

    def receive(self, message: str | bytes) -> None:
        try:
            m = wire.decode(message)  # bytes: UTF-8 JSON or refused
            kind = wire.text(m, "type")
            if kind == "ack":
                wire.integer(m, "seq")
                self._peers.watcher_frames += 1
            elif kind != "ping":
                raise InputError(f"type: unknown message type {kind[:64]!r}; a watcher sends: ack, ping")
        except InputError as e:
            why = wire.reason(e)
            self._peers.watcher_rejected[why] = self._peers.watcher_rejected.get(why, 0) + 1

    def status(self) -> None:
        return None

    def close(self) -> None:
        if self._open:
            self._open = False
            self._peers.watchers -= 1


async def _status(channel: RTCDataChannel, link: Link) -> None:
    with contextlib.suppress(asyncio.CancelledError, ConnectionError, InvalidStateError):  # it closed
        while channel.readyState != "open":
            await asyncio.sleep(0.05)
        while channel.readyState == "open":
            status = link.status()
            if status is not None:
                channel.send(json.dumps(status))
            await asyncio.sleep(STATUS_S)
