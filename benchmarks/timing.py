"""The benchmarks' one timing helper: calls timed one by one after a warm-up, alternated.

Every benchmark figure is built from :func:`samples` (seconds of each call) or
:func:`medians` (their medians). The first, untimed round loads compiled kernels and
caches; in each later round the calls alternate, so that a burst of load on the machine
falls on all of them alike, and their ratio stays fair.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable

__all__ = ["samples", "medians", "median_s", "fmt"]


def samples(calls: list[Callable[[], object]], repeat: int,
            budget: float = math.inf,
            clock: Callable[[], float] = time.perf_counter) -> list[list[float]]:
    """Seconds of each of ``calls`` in each of up to ``repeat`` rounds after one warm-up
    round; fewer rounds (at least 1) when, going by the warm-up round, they would take more
    than ``budget`` seconds together. ``clock``: wall time by default; ``time.process_time``
    for CPU time, which a shared machine stretches less."""
    firsts = []
    for call in calls:
        t0 = clock()
        call()
        firsts.append(clock() - t0)
    rounds = repeat if math.isinf(budget) else int(budget / max(sum(firsts), 1e-9))
    rounds = max(1, min(repeat, rounds))
    out: list[list[float]] = [[] for _ in calls]
    for _ in range(rounds):
        for call, times in zip(calls, out):
            t0 = clock()
            call()
            times.append(clock() - t0)
    return out


def medians(calls: list[Callable[[], object]], repeat: int,
            budget: float = math.inf,
            clock: Callable[[], float] = time.perf_counter) -> list[float]:
    """The median seconds per call of each of ``calls`` (:func:`samples`)."""
    return [statistics.median(times) for times in samples(calls, repeat, budget, clock)]


def median_s(call: Callable[[], object], repeat: int, budget: float = math.inf) -> float:
    """The median seconds of one call (:func:`samples`)."""
    return medians([call], repeat, budget)[0]


def fmt(seconds: float) -> str:
    """Seconds in the unit that suits them: "12.3 us", "4.56 ms", "7.89 s"."""
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} us"
    if seconds < 1.0:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"
