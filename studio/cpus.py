"""Which CPUs the studio's parts run on, at what priority, and how long a thread waited for one.

The control loop keeps the first CPU, and with ``studio serve --realtime`` runs there under
SCHED_FIFO at a low real-time priority where the process may (root, CAP_SYS_NICE, or an
``rtprio`` limit: what ros2_control does for its control thread), so that no other thread delays
a tick. It is off by default: on the 2-core test machine, with the browser tests' software
rendering competing, servers with it on sometimes stopped answering for seconds. Most likely the
loop fell behind, caught up tick after tick without sleeping, and so held its core at real-time
priority; not proven. The camera's render
process (with every thread its GL driver starts) runs on the other CPUs. On the 2-core machine
of ``benchmarks/RESULTS.md`` the loop's own work took 2-8 ms a tick while it waited 5-32 ms for
its core behind the web threads and a save process's hundred encoder threads. With one CPU, or off Linux, nothing is pinned.
"""

from __future__ import annotations

import contextlib
import os


def _cpus() -> list[int]:
    try:
        return sorted(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not Linux
        return []


#: The loop thread's SCHED_FIFO priority: low (1-99), above every normal thread. Anything a
#: library makes real-time above it (SVT-AV1 asks for 99) is put back (``dataset``).
LOOP_RT_PRIORITY = 10


def claim_loop_cpu(realtime: bool = True) -> str:
    """Make the calling thread the control loop's: on the first CPU if there are at least two,
    and (``realtime``) SCHED_FIFO where allowed. Returns its scheduling ("fifo" or "normal")."""
    cpus = _cpus()
    if len(cpus) >= 2:
        with contextlib.suppress(OSError):
            os.sched_setaffinity(0, {cpus[0]})  # Linux: pid 0 is the calling thread
    if not realtime:
        return "normal"
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(LOOP_RT_PRIORITY))
    except (AttributeError, OSError):  # not Linux, or not allowed: the normal policy, nice 0
        return "normal"
    return "fifo"


def background_cpus() -> set[int] | None:
    """Every CPU but the loop's, if there are at least two; None leaves the scheduler free."""
    cpus = _cpus()
    return set(cpus[1:]) if len(cpus) >= 2 else None


class RunDelay:
    """The calling thread's time spent runnable but waiting for a CPU, from Linux's schedstat
    (ms since the thread started; None elsewhere). Open it on the thread it measures."""

    def __init__(self) -> None:
        self._fd: int | None = None
        with contextlib.suppress(OSError):
            self._fd = os.open("/proc/thread-self/schedstat", os.O_RDONLY)

    def ms(self) -> float | None:
        if self._fd is None:
            return None
        try:
            return int(os.pread(self._fd, 64, 0).split()[1]) / 1e6
        except (OSError, ValueError, IndexError):
            return None

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
