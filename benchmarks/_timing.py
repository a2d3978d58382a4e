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


def row(label: str, ours: float, theirs: "float | None" = None, target: "str | None" = None) -> None:
    """Prints one benchmark line: our time, the peer's and their ratio, and the target."""
    line = f"{label:<52} pointillist {ours * 1e3:9.2f} ms"
    if theirs is not None:
        line += f"   scipy {theirs * 1e3:9.1f} ms   ratio {theirs / ours:7.1f}x"
    if target:
        line += f"   (target {target})"
    print(line, flush=True)
