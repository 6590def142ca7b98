"""The feed's rule for late frames: one made late on the way out is skipped for the next, fresh
one; one the camera itself made slowly still goes out, and so does any frame to a reader that has
waited long."""

from __future__ import annotations

import numpy as np
from aiohttp import web

from studio.camera import StereoFrame
from studio.server.feed import ARRIVAL_MARGIN_S, MAX_AGE_S, STALE_GRACE_S, FeedClient


def _frame(stamp: float, render_ms: float = 20.0, encode_ms: float = 5.0) -> StereoFrame:
    return StereoFrame(np.zeros((2, 4, 4, 3), np.uint8), b"jpeg", 0.0, 1, stamp, render_ms, encode_ms)


def test_a_frame_made_late_on_the_way_is_skipped_while_the_reader_has_frames():
    c = FeedClient(web.WebSocketResponse())
    now = 100.0
    c.last_sent_at = now - 0.05
    assert not c.too_late(_frame(now - 0.03), now)  # fresh
    assert c.too_late(_frame(now - MAX_AGE_S - 0.01), now)  # a pause held it: the next is fresh
    # made in 60 ms and held 50 more: the next, made as fast, comes in time
    assert c.too_late(_frame(now - MAX_AGE_S - 0.01, render_ms=55.0), now)
    # the camera itself took nearly the bound: skipping would not bring a fresher one
    assert not c.too_late(_frame(now - MAX_AGE_S - 0.01, render_ms=80.0), now)
    # a reader that has waited past the grace gets the late frame: better than a frozen picture
    c.last_sent_at = now - STALE_GRACE_S - 0.01
    assert not c.too_late(_frame(now - MAX_AGE_S - 0.01), now)
    # an outlier of a fast camera is skipped; a typical frame of a slow one is not
    c.last_sent_at = now - 0.05
    assert c.too_late(_frame(now - MAX_AGE_S - 0.01, render_ms=90.0), now, typical_ms=40.0)
    assert not c.too_late(_frame(now - MAX_AGE_S - 0.01, render_ms=30.0), now, typical_ms=85.0)
    # a frame that would arrive late: its age, the way there (from the acks) and the margin
    c.last_sent_at = now - 0.05
    assert not c.too_late(_frame(now - MAX_AGE_S + ARRIVAL_MARGIN_S + 0.005), now, typical_ms=40.0)
    assert c.too_late(_frame(now - MAX_AGE_S + ARRIVAL_MARGIN_S - 0.005), now, typical_ms=40.0)
    c.transit_s = 0.02  # 20 ms to this reader: a frame 75 ms old would arrive 105 ms old
    assert c.too_late(_frame(now - 0.075), now, typical_ms=40.0)
    assert not c.too_late(_frame(now - 0.06), now, typical_ms=40.0)
    # a long way (60 ms): the camera and the way together cannot do better, every frame goes
    c.transit_s = 0.06
    assert not c.too_late(_frame(now - 0.075), now, typical_ms=40.0)
    c.transit_s = 0.0
    # each late frame that went out anyway is counted by why, and shows in the reader's stats
    assert (c.late_slow_camera, c.late_grace) == (3, 1)
    assert {k: c.stats()[k] for k in ("late_slow_camera", "late_grace")} == {
        "late_slow_camera": 3,
        "late_grace": 1,
    }


def test_the_way_to_a_reader_is_half_its_round_trip_less_its_own_drawing_time():
    import time

    c = FeedClient(web.WebSocketResponse())
    now = time.perf_counter()
    c.inflight, c.sent_at[5], c.frame_capture[5] = {5}, now - 0.04, now - 0.07
    c.on_ack({"seq": 5, "proc_ms": 20.0})  # 40 ms there and back, 20 of them drawing
    assert 0.009 < c.transit_s < 0.015 and c.acked == 1
