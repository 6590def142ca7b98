"""The collector's pauses: the start-up's objects frozen out of its walks, every pass timed."""

from __future__ import annotations

import gc
import threading

from studio import gcpauses


def test_settle_takes_what_lives_on_out_of_the_oldest_generation():
    kept = [[i] for i in range(20_000)]  # long-lived objects the collector tracks
    gc.collect()
    assert any(o is kept[0] for o in gc.get_objects(generation=2))
    try:
        gcpauses.settle()
        assert gc.get_freeze_count() >= len(kept)
        pauses = gcpauses.Pauses()
        try:  # counted once when frozen: counting walks every frozen object
            assert pauses.stats()["gc_frozen"] == gc.get_freeze_count()
        finally:
            pauses.close()
        assert not any(o is kept[0] for o in gc.get_objects(generation=2))  # no pass walks them
        later = [[i] for i in range(1000)]
        gc.collect()
        assert any(o is later[0] for o in gc.get_objects(generation=2))  # what came after still is
    finally:
        gc.unfreeze()


def test_every_pass_is_timed_by_generation():
    pauses = gcpauses.Pauses()
    try:
        before = pauses.stats()
        assert before["gc_passes"] == [0, 0, 0] and before["gc_ms_max"] == 0.0
        gc.collect()
        gc.collect(0)
        st = pauses.stats()
        assert st["gc_passes"][2] == 1 and st["gc_passes"][0] >= 1
        assert st["gc_ms_longest"][2] > 0.0 and st["gc_ms_max"] >= st["gc_ms_longest"][2]
    finally:
        pauses.close()
    assert pauses._on_gc not in gc.callbacks
    gc.collect()
    assert pauses.stats()["gc_passes"][2] == 1  # closed: no longer counting


def test_a_pass_that_begins_while_the_stats_are_read_does_not_hang_the_reader():
    """A collection can start inside the reader's own allocations: with a collection at every
    allocation, reading the stats a thousand times returns (it deadlocked on the reader's lock)."""
    pauses = gcpauses.Pauses()
    done = threading.Event()

    def read() -> None:
        old = gc.get_threshold()
        gc.set_threshold(1)
        try:
            for _ in range(1000):
                pauses.stats()
        finally:
            gc.set_threshold(*old)
        done.set()

    try:
        t = threading.Thread(target=read, daemon=True)
        t.start()
        assert done.wait(30), "the stats reader hung"
        assert sum(pauses.stats()["gc_passes"]) >= 1000
    finally:
        pauses.close()
