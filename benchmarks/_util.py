"""Shared helpers of the benchmark scripts: timing with medians and peak RSS."""

from __future__ import annotations

import resource
import statistics
import time
from collections.abc import Callable
from typing import Any


def peak_rss_mb() -> float:
    """Peak resident set size of this process so far, in MiB."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def timed(fn: Callable[[], Any], repeat: int = 1) -> tuple[float, Any]:
    """Median wall time in seconds over ``repeat`` runs, and the last result."""
    times = []
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def row(*cols: Any, widths: tuple[int, ...] = ()) -> str:
    """One fixed-width table row."""
    w = widths or tuple(14 for _ in cols)
    return " ".join(f"{c!s:>{n}}" for c, n in zip(cols, w, strict=False))
