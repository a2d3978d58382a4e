"""Timing helpers shared by the benchmark scripts."""

from __future__ import annotations

import time
from typing import Callable


def best(f: Callable[[], object], repeat: int = 7) -> float:
    """Best-of-``repeat`` wall time of ``f()`` in seconds, after one warm-up call."""
    f()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)
