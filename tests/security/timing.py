"""Timing for the linear-time tests: a ratio of CPU times, never a wall-clock limit.

The tests compare how the cost grows with the input (linear ~4x for 4x the input, quadratic ~16x). On a loaded
CI machine wall-clock time also counts the time other processes held the CPU, which made a linear scan look
9.7x at load average 11. So the figure is this process's CPU time (``time.process_time``), the small and the
large input are timed in alternation (both see the same conditions), and the best of a few runs of each counts.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


def _cpu_time(fn: Callable[[], Any]) -> float:
    t0 = time.process_time()
    fn()
    return time.process_time() - t0


def time_ratio(large: Callable[[], Any], small: Callable[[], Any], repeat: int = 5) -> float:
    """Best CPU time of ``large`` over best CPU time of ``small``, the two timed in alternation."""
    small()  # warm up (imports, caches) outside the timing
    best_large = best_small = float("inf")
    for _ in range(repeat):
        best_small = min(best_small, _cpu_time(small))
        best_large = min(best_large, _cpu_time(large))
    return best_large / best_small
