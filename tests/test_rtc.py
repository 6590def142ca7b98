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
from studio.server.rtc import Copies, IceServer, Peers, SteadyVp8, VideoCounts, Watcher, parse_offer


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


def test_copies_start_when_the_link_loses_packets_and_stop_when_copies_lose_none() -> None:
    clock, counts = _Clock(), VideoCounts()
    copies = Copies(counts, "auto", clock)
    packets = lost = 0
    last_loss = 0.0
    states = {}

    def second(loss_every: int | None) -> None:
        """One second of 30 packets and a receiver report, a packet lost every ``loss_every``."""
        nonlocal packets, lost, last_loss
        for _ in range(30):
            packets += 1
            if loss_every is not None and packets % loss_every == 0:
                lost += 1
                last_loss = clock.t + 1.0
        clock.t += 1.0
        copies.observe(packets, lost)
        states[round(clock.t)] = copies.on

    for _ in range(10):
        second(None)  # a clean link
    assert not any(states.values())
    for _ in range(10):
        second(33)  # 3 % loss: on within a window
    on_at = min(t for t, on in states.items() if on)
    assert 11 <= on_at <= 16, states
    for _ in range(70):
        second(600)  # what both copies missed: a packet every 20 s, so they stay on
    assert all(states[t] for t in range(on_at, 91))
    for _ in range(40):
        second(None)  # no packet missed for a hold: off, and the link measured again
    off_at = min(t for t, on in states.items() if t > on_at and not on)
    # a hold with no packet missed: it may have begun up to a hold after the last packet missed
    assert last_loss + rtc.COPY_HOLD_S - rtc.COPY_POLL_S <= off_at <= last_loss + 2 * rtc.COPY_HOLD_S, states
    assert (counts.copying, counts.copies_started) == (0, 1)
    copies.observe(packets, lost)  # the same report again: nothing changes
    assert not copies.on


def test_copies_asked_on_or_off_hold_whatever_the_link_does() -> None:
    for mode, on in (("on", True), ("off", False)):
        clock, counts = _Clock(), VideoCounts()
        copies = Copies(counts, mode, clock)
        for k in range(1, 60):
            clock.t = float(k)
            copies.observe(30 * k, (k % 2) * 3 * k)  # lossy, then clean, by turns
            assert copies.on is on
        assert counts.copying == int(on)
        copies.close()
        assert counts.copying == 0
    with pytest.raises(InputError, match="rtc_copies"):
        Copies(VideoCounts(), "sometimes")


def _serve_a_page(copies: str, frames: int) -> tuple[int, dict, dict]:
    """An aiortc page (receive-only video, a data channel) against the server's answer, until
    ``frames`` arrived: how many did, the server's video counts, and the page's statistics."""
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

    async def run() -> tuple[int, dict, dict]:
        peers = Peers((), latest, lambda: None, copies)
        page = RTCPeerConnection()
        page.addTransceiver("video", direction="recvonly")
        page.createDataChannel("studio", ordered=False, maxRetransmits=0)
        got: list[av.VideoFrame] = []
        readers: list[asyncio.Future] = []

        @page.on("track")
        def on_track(track) -> None:
            async def read() -> None:
                while len(got) < frames:
                    got.append(await track.recv())

            readers.append(asyncio.ensure_future(read()))

        await page.setLocalDescription(await page.createOffer())
        answer = await peers.answer(page.localDescription, _Link())
        await page.setRemoteDescription(answer)
        for _ in range(300):
            if len(got) >= frames:
                break
            await asyncio.sleep(0.05)
        await asyncio.sleep(0.2)  # the last frame's copies
        report = {
            s.type: s for s in (await page.getStats()).values() if s.type in ("transport", "inbound-rtp")
        }
        await page.close()
        await peers.close()
        return len(got), peers.stats()["video"], report

    # a loop of its own on a thread of its own: an earlier test may leave this thread's loop set
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        return pool.submit(lambda: asyncio.run(run())).result(timeout=60)


def test_a_peer_gets_the_steady_encoder_and_the_frames() -> None:
    """The track's frames arrive, encoded by the steady encoder (it counts them); on loopback
    nothing is lost, so no packet is sent twice."""
    n, video, _ = _serve_a_page("auto", 5)
    assert n >= 5
    assert video["frames"] >= 5 and video["keyframes"] >= 1 and video["bitrate"] == 500_000, video
    assert (video["copied"], video["copies_started"], video["copying"]) == (0, 0, 0)


def test_with_copies_on_every_video_packet_arrives_twice_and_the_frames_decode() -> None:
    n, video, page = _serve_a_page("on", 10)
    assert n >= 10
    rtp = page["inbound-rtp"].packetsReceived  # the packets the receiver took: each once
    datagrams = page["transport"].packetsReceived  # all that came: the copies too, and DTLS, SCTP, RTCP
    assert video["copied"] >= rtp - 2 and video["copies_started"] == 1 and video["copying"] == 0, video
    assert datagrams >= 2 * rtp - 2, (datagrams, rtp)
