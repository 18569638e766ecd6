"""Tiled runs at scale: time, buildings per second per core, peak RSS; 1 against 2 workers.

Usage: ``python benchmarks/scale.py [N ...] [--tile-size M] [--format .glb]``. For each
``N`` (default 10^4) it writes a synthetic PBF of about N buildings
(``benchmarks/synthetic_osm.py``, cached in ``$TMPDIR/pgcad-bench``), then runs
``pgcad.scale.run`` on it with 1 and with 2 worker processes (and serially in-process,
the baseline without Dask), printing wall time, buildings per second per core, the ratio
2 workers / 1 worker, and the peak RSS of the client and of the largest worker.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import resource
import shutil
import tempfile
import time
from pathlib import Path

import psutil

from pgcad.scale import run


def _synthetic(n: int) -> Path:
    spec = importlib.util.spec_from_file_location(
        "synthetic_osm", Path(__file__).with_name("synthetic_osm.py")
    )
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    folder = Path(tempfile.gettempdir()) / "pgcad-bench"
    path = folder / f"synthetic_{n}.osm.pbf"
    if not path.is_file():
        mod.write(n, path)
    return path


class _PeakWorkers:
    """Samples the RSS of this process's children (the Dask workers) while tiles finish."""

    def __init__(self) -> None:
        self.peak = 0

    def __call__(self, record: dict) -> None:
        for p in psutil.Process().children(recursive=True):
            try:
                self.peak = max(self.peak, p.memory_info().rss)
            except psutil.Error:
                pass


def bench(path: Path, tile_size: float, suffix: str, workers: int) -> tuple[float, int, int]:
    out = Path(tempfile.mkdtemp(prefix="pgcad-scale-"))
    peak = _PeakWorkers()
    try:
        t = time.perf_counter()
        r = run(path, out, tile_size=tile_size, suffix=suffix, workers=workers, on_record=peak)
        dt = time.perf_counter() - t
    finally:
        shutil.rmtree(out, ignore_errors=True)
    if r.failed:
        print(f"  {len(r.failed)} tiles failed: {r.failed[0]['error']}")
    return dt, r.buildings, peak.peak


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int, nargs="*", default=[10_000])
    ap.add_argument("--tile-size", type=float, default=1000.0)
    ap.add_argument("--format", default=".glb")
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    for n in args.n:
        path = _synthetic(n)
        print(f"{path.name}: {path.stat().st_size / 1e6:.1f} MB, tiles of {args.tile_size:g} m")
        rows = {}
        for workers in (0, 1, 2):
            dt, b, peak = bench(path, args.tile_size, args.format, workers)
            rows[workers] = dt
            used = max(workers, 1)
            print(
                f"  workers={workers or 'serial'}: {dt:7.1f} s, {b:,} buildings, "
                f"{b / dt / used:,.0f} buildings/s/core, worker peak RSS {peak / 2**20:,.0f} MB"
            )
        print(f"  2 workers / 1 worker speed-up: {rows[1] / rows[2]:.2f}x (cores here: {cores})")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"client peak RSS {rss:,.0f} MB")


if __name__ == "__main__":
    main()
