"""Where the control loop runs and at what priority; a thread's wait for a CPU."""

from __future__ import annotations

import os
import threading
import time

import pytest

from studio import dataset
from studio.cpus import LOOP_RT_PRIORITY, RunDelay, background_cpus, claim_loop_cpu


def _in_thread(fn):
    out: list = []
    t = threading.Thread(target=lambda: out.append(fn()))
    t.start()
    t.join()
    return out[0]


def test_the_loop_thread_takes_the_first_cpu_and_real_time_where_allowed():
    def claim():
        how = claim_loop_cpu()
        return how, os.sched_getscheduler(0), os.sched_getaffinity(0)

    how, policy, cpus = _in_thread(claim)
    assert how in ("fifo", "normal")
    assert (policy == os.SCHED_FIFO) == (how == "fifo")
    everything = sorted(os.sched_getaffinity(0))
    if len(everything) >= 2:
        assert cpus == {everything[0]}
        assert background_cpus() == set(everything[1:])
    assert os.sched_getscheduler(0) != os.SCHED_FIFO  # the caller's own thread is untouched


def test_run_delay_counts_a_threads_wait_for_a_cpu():
    def measure():
        d = RunDelay()
        a = d.ms()
        t_end = time.perf_counter() + 0.05
        while time.perf_counter() < t_end:
            pass
        b = d.ms()
        d.close()
        return a, b, d.ms()

    a, b, closed = _in_thread(measure)
    if a is None:
        pytest.skip("no schedstat here")
    assert b is not None and b >= a >= 0.0
    assert closed is None


def test_an_encoders_bid_for_real_time_is_undone_but_the_loops_priority_stays():
    """SVT-AV1 makes its threads SCHED_FIFO 99 where it may; the writer puts those back and
    leaves a control loop thread of the same process at its own real-time priority."""

    def loop_thread(ready: threading.Event, done: threading.Event, out: list) -> None:
        out.append(claim_loop_cpu())
        ready.set()
        done.wait(10)
        out.append(os.sched_getscheduler(0))

    ready, done, out = threading.Event(), threading.Event(), []
    t = threading.Thread(target=loop_thread, args=(ready, done, out))
    t.start()
    ready.wait(10)
    try:
        if out[0] != "fifo":
            pytest.skip("real-time scheduling is not allowed here")

        def hog() -> int:  # a thread the way the encoder leaves it
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(99))
            dataset._leave_realtime(os.SCHED_OTHER)
            return os.sched_getscheduler(0)

        assert _in_thread(hog) == os.SCHED_OTHER
        assert LOOP_RT_PRIORITY < 99
    finally:
        done.set()
        t.join()
    assert out[1] == os.SCHED_FIFO
