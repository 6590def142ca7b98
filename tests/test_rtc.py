"""The WebRTC options and offers, without a server (studio/server/rtc.py)."""

from __future__ import annotations

import pytest

from studio.errors import InputError
from studio.server.rtc import IceServer, Peers, Watcher, parse_offer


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
    assert peers.stats() == {"watchers": 1, "watcher_frames": 0, "watcher_rejected": {}}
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
