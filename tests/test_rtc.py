"""The WebRTC options and offers, without a server (studio/server/rtc.py)."""

from __future__ import annotations

import asyncio
import concurrent.futures
import time

import av
import numpy as np
import pytest
from aiortc import RTCPeerConnection
from aiortc.codecs.vpx import VpxPayloadDescriptor

from studio.camera import StereoFrame
from studio.errors import InputError
from studio.server import rtc
from studio.server.rtc import IceServer, Peers, SteadyVp8, VideoCounts, Watcher, parse_offer


def test_ice_servers_are_stun_or_turn_urls_and_turn_carries_its_user() -> None:
    assert IceServer.parse("stun:stun.example.org:3478").as_dict() == {"urls": "stun:stun.example.org:3478"}
    turn = IceServer.parse("turn:studio:p%40ss:word@relay.example.org:3478?transport=tcp")
    assert turn == IceServer("turn:relay.example.org:3478?transport=tcp", "studio", "p@ss:word")
    assert turn.as_dict() == {
        "urls": "turn:relay.example.org:3478?transport=tcp",
        "username": "studio",
        "credential": "p@ss:word",
    }
    for bad in (
        "relay.example.org",
        "http://x",
        "turn:relay.example.org",
        "turn:user@relay",
        "stun:",
        "turn:u:p@",
    ):
        with pytest.raises(InputError) as e:
            IceServer.parse(bad)
        assert str(e.value).startswith("ice:"), bad


def test_an_offer_is_an_sdp_with_video_and_a_data_channel() -> None:
    sdp = "v=0\r\nm=video 9 UDP/TLS/RTP/SAVPF 96\r\nm=application 9 UDP/DTLS/SCTP webrtc-datachannel\r\n"
    assert parse_offer({"type": "offer", "sdp": sdp}).sdp == sdp
    for body, reason in (
        ([], "shape"),
        ({"type": "answer", "sdp": sdp}, "shape"),
        ({"type": "offer"}, "sdp"),
        ({"type": "offer", "sdp": "x" + sdp}, "sdp"),
        ({"type": "offer", "sdp": sdp + "a" * 70_000}, "sdp"),
        ({"type": "offer", "sdp": "v=0\r\nm=video 9 UDP/TLS/RTP/SAVPF 96\r\n"}, "sdp"),
    ):
        with pytest.raises(InputError) as e:
            parse_offer(body)
        assert str(e.value).startswith(reason + ":"), body


def test_a_watcher_takes_acknowledgements_and_pings_and_counts_the_rest() -> None:
    peers = Peers((), lambda: None, lambda: None)
    w = Watcher(peers)
    st = peers.stats()
    assert (st["watchers"], st["watcher_frames"], st["watcher_rejected"]) == (1, 0, {})
    for m in (
        '{"type": "ack", "seq": 3}',
        '{"type": "ping"}',
        '{"type": "pose", "seq": 1}',
        "{",
        '{"type": "ack"}',
    ):
        w.receive(m)
    assert w.status() is None  # nothing to tell a page that only watches
    st = peers.stats()
    assert st["watcher_frames"] == 1
    assert sum(st["watcher_rejected"].values()) == 3 and "type" in st["watcher_rejected"], st
    w.close()
    w.close()  # a peer closes once, however many ways it ends
    assert peers.stats()["watchers"] == 0


class _Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def _frame(k: int) -> av.VideoFrame:
    img = np.full((48, 64, 3), (k * 7) % 255, np.uint8)
    img[:, (k * 3) % 64] = 255  # something moves
    f = av.VideoFrame.from_ndarray(img, format="rgb24")
    f.pts, f.time_base = k * 3000, rtc.Fraction(1, rtc.VIDEO_CLOCK)
    return f


def _is_keyframe(payloads: list[bytes]) -> bool:
    _, data = VpxPayloadDescriptor.parse(payloads[0])
    return data[0] & 1 == 0  # VP8's frame tag: bit 0 clear on a key frame


def test_keyframes_asked_for_are_spaced_out_and_none_is_dropped() -> None:
    clock, counts = _Clock(), VideoCounts()
    enc = SteadyVp8(counts, clock)
    keys = []
    for k, (t, ask) in enumerate(
        [
            (0.0, False),
            (0.1, False),
            (0.2, True),
            (0.5, True),
            (0.9, False),
            (1.05, False),
            (1.1, False),
            (2.5, True),
        ]
    ):
        clock.t = t
        payloads, _ = enc.encode(_frame(k), ask)
        keys.append(_is_keyframe(payloads))
    # the first frame, the asks of 0.2 and 0.5 s answered once at 1.05 s, the ask of 2.5 s at once
    assert keys == [True, False, False, False, False, True, False, True]
    assert (counts.frames, counts.keyframes, counts.requests, counts.deferred) == (8, 3, 3, 2)
    assert counts.restarts == 0


def test_the_bitrate_follows_the_estimate_by_steps_and_not_more_often_than_it_may() -> None:
    clock, counts = _Clock(), VideoCounts()
    enc = SteadyVp8(counts, clock)
    enc.encode(_frame(0))
    start = enc.target_bitrate
    for t, asked in [(0.5, 1_400_000), (1.0, 400_000), (2.0, 1_450_000), (4.4, 1_300_000), (4.6, 400_000)]:
        clock.t = t
        enc.target_bitrate = asked
        enc.encode(_frame(round(t * 10)))
    assert start == 500_000  # aiortc's default
    # 1.4 Mbit/s taken at 0.5 s; 0.4 at 1.0 s held (too soon), 1.45 and 1.3 too small a step;
    # 0.4 at 4.6 s taken: two new encoders, each starting on a keyframe
    assert enc.target_bitrate == 400_000 and counts.bitrate == 400_000
    assert (counts.rate_changes, counts.rate_held, counts.restarts) == (2, 3, 2)
    assert counts.keyframes == 3 and counts.bitrate_asked == 400_000


def test_a_peer_gets_the_steady_encoder_and_the_frames() -> None:
    """An aiortc page (receive-only video, a data channel) against the server's answer: the
    track's frames arrive, encoded by the steady encoder (it counts them)."""
    images = np.zeros((2, 48, 64, 3), np.uint8)
    seq = [0]

    def latest() -> StereoFrame:
        seq[0] += 1
        images[:, :, seq[0] % 64] = 200
        return StereoFrame(images.copy(), None, 0.0, seq[0], time.perf_counter(), 1.0, 0.0)

    class _Link:
        def receive(self, message: str | bytes) -> None: ...

        def status(self) -> None:
            return None

        def close(self) -> None: ...

    async def run() -> tuple[int, dict]:
        peers = Peers((), latest, lambda: None)
        page = RTCPeerConnection()
        page.addTransceiver("video", direction="recvonly")
        page.createDataChannel("studio", ordered=False, maxRetransmits=0)
        got: list[av.VideoFrame] = []
        readers: list[asyncio.Future] = []

        @page.on("track")
        def on_track(track) -> None:
            async def read() -> None:
                while len(got) < 5:
                    got.append(await track.recv())

            readers.append(asyncio.ensure_future(read()))

        await page.setLocalDescription(await page.createOffer())
        answer = await peers.answer(page.localDescription, _Link())
        await page.setRemoteDescription(answer)
        for _ in range(300):
            if len(got) >= 5:
                break
            await asyncio.sleep(0.05)
        await page.close()
        await peers.close()
        return len(got), peers.stats()["video"]

    # a loop of its own on a thread of its own: an earlier test may leave this thread's loop set
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        n, video = pool.submit(lambda: asyncio.run(run())).result(timeout=60)
    assert n >= 5
    assert video["frames"] >= 5 and video["keyframes"] >= 1 and video["bitrate"] == 500_000, video
