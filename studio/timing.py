"""Rates from timestamps: the loop's ticks, the camera's frames, a client's acks, a policy's steps."""

from __future__ import annotations

from collections.abc import Iterable


def rate(times: Iterable[float]) -> float:
    """Events per second over a window of their timestamps (s, oldest first); 0 with fewer than
    two or none apart."""
    t = list(times)
    return (len(t) - 1) / (t[-1] - t[0]) if len(t) >= 2 and t[-1] > t[0] else 0.0
