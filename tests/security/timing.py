"""Timing for the linear-time tests: the best of a few runs (the tests compare ratios, never wall-clock limits)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


def best_time(fn: Callable[[], Any], repeat: int = 5) -> float:
    """The shortest of ``repeat`` runs of ``fn`` [s] (the least disturbed by other work on the machine)."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best
