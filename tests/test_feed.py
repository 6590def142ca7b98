"""The feed's rule for late frames: one made late on the way out is skipped for the next, fresh
one; one the camera itself made slowly still goes out, and so does any frame to a reader that has
waited long."""

from __future__ import annotations

import numpy as np
from aiohttp import web

from studio.camera import StereoFrame
from studio.server.feed import MAX_AGE_S, STALE_GRACE_S, FeedClient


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
    # each late frame that went out anyway is counted by why, and shows in the reader's stats
    assert (c.late_slow_camera, c.late_grace) == (2, 1)
    assert {k: c.stats()[k] for k in ("late_slow_camera", "late_grace")} == {
        "late_slow_camera": 2,
        "late_grace": 1,
    }
