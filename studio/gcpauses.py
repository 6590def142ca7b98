"""The garbage collector's pauses: kept out of the control loop's way, and measured.

CPython's cyclic collector stops every thread of the process while it runs (it holds the GIL).
A collection of the oldest generation walks every object the process tracks: a running studio
(MuJoCo, viser's scene, aiohttp, the robot's meshes) holds about 170,000 of them, and one such
pass took 200-260 ms on this 2-core machine under load (the control loop misses ten ticks, the
feed's frames go out late). Nearly all of those objects are made at start and live for the run,
so :func:`settle` moves them out of the collector's sight (``gc.freeze``) once the studio has
started (and again after a robot or scene switch): later passes walk only what came after.
:class:`Pauses` times every pass, so ``/api/stats`` shows what the collector still costs.
"""

from __future__ import annotations

import gc
import time
from collections import deque
from typing import Any

#: objects frozen by the last :func:`settle` (``gc.get_freeze_count`` walks every one of them:
#: 15-20 ms with the interpreter lock held, so ``/api/stats`` must not ask it at every poll)
frozen = 0


def settle() -> None:
    """Collect what start-up left behind, then freeze the survivors (the start-up's long-lived
    objects) so that no later collection walks them."""
    global frozen
    gc.collect()
    gc.freeze()
    frozen = gc.get_freeze_count()


class Pauses:
    """Every collection's duration in this process: the longest of the last ``window_s`` seconds
    and since start, by generation, and how many passes.

    No lock: the collector can start inside any allocation of any thread, the reader's own
    included, so a callback that waited on a lock the reader held would wait forever (it did:
    ``/api/stats`` hung the server's event loop when a pass began inside it). The callback runs
    with the interpreter lock held and passes never overlap, so its appends and stores are
    atomic; the reader copies before it looks."""

    def __init__(self, window_s: float = 10.0) -> None:
        self.window_s = window_s
        self._start = 0.0
        self._recent: deque[tuple[float, int, float]] = deque(maxlen=65536)  # (end, generation, ms)
        self.longest = [0.0, 0.0, 0.0]  # ms, by generation, since start
        self.count = [0, 0, 0]
        gc.callbacks.append(self._on_gc)

    def close(self) -> None:
        if self._on_gc in gc.callbacks:
            gc.callbacks.remove(self._on_gc)

    def _on_gc(self, phase: str, info: dict[str, Any]) -> None:
        # the collector runs with the GIL held, one pass at a time: start and stop pair up
        now = time.perf_counter()
        if phase == "start":
            self._start = now
            return
        gen = min(int(info.get("generation", 0)), 2)
        ms = (now - self._start) * 1e3
        self._recent.append((now, gen, ms))
        self.count[gen] += 1
        self.longest[gen] = max(self.longest[gen], ms)

    def stats(self) -> dict[str, Any]:
        since = time.perf_counter() - self.window_s
        while self._recent and self._recent[0][0] < since:
            self._recent.popleft()  # atomic, as the callback's append is
        recent = max((m for end, _, m in _copy(self._recent) if end >= since), default=0.0)
        longest, count = list(self.longest), list(self.count)
        return {
            "gc_ms_max": round(recent, 3),  # the longest pass of the last window_s
            "gc_ms_longest": [round(m, 3) for m in longest],  # since start, by generation
            "gc_passes": count,  # since start, by generation
            "gc_frozen": frozen,  # objects no pass walks (see settle)
        }


def _copy(d: deque[tuple[float, int, float]]) -> list[tuple[float, int, float]]:
    """A copy of ``d`` while a collection may append to it (a copy that saw one raises)."""
    while True:
        try:
            return list(d)
        except RuntimeError:  # deque mutated during iteration
            continue
