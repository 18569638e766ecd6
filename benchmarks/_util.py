"""Shared helpers of the benchmark scripts: timing with medians and peak RSS."""

from __future__ import annotations

import importlib.util
import resource
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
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


def synthetic_pbf(n: int) -> Path:
    """The synthetic PBF of about ``n`` buildings (``synthetic_osm.py``), written once into
    ``$TMPDIR/pgcad-bench`` and reused."""
    spec = importlib.util.spec_from_file_location(
        "synthetic_osm", Path(__file__).with_name("synthetic_osm.py")
    )
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    folder = Path(tempfile.gettempdir()) / "pgcad-bench"
    path = folder / f"synthetic_v2_{n}.osm.pbf"  # v2: with a header box
    if not path.is_file():
        t = time.perf_counter()
        mod.write(n, path)
        print(f"  (wrote {path.name} in {time.perf_counter() - t:.0f} s)")
    return path
