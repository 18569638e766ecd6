"""What a tile's size costs: CPU per building and a worker's memory, for several sizes.

Usage: ``python benchmarks/tile_size.py [N] [--sizes 2000,3000,4000,6000] [--repeat K]``.
For the synthetic PBF of about ``N`` buildings (default 10^5, ``benchmarks/synthetic_osm.py``,
cached in ``$TMPDIR/pgcad-bench``) and each tile size, the run's tile cache is built first
(kept in ``$TMPDIR/pgcad-bench``, not timed), then a fresh process runs every tile one after
the other in itself, as one Dask worker would (the worker's process settings made), and prints
the tiles' CPU time per building, wall time and the process's peak RSS (the largest tile's
memory, what a worker needs). The sizes are interleaved ``K`` times (``2000, 3000, ...,
2000, ...``) so that the load of a shared machine falls on all of them alike; the ratio to
the first size is the median of the rounds' ratios.
"""

from __future__ import annotations

import argparse
import json
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _util import synthetic_pbf


def _jobs(path: Path, size: float, out: Path) -> list:
    """The run's tiles over the cache of ``path`` for ``size`` (built by the first call)."""
    from pgcad.scale import plan
    from pgcad.scale.cache import build_cache, cached_jobs

    jobs = plan(path, out / "tiles", tile_size=size, suffix="3dtiles")
    folder, index = build_cache(jobs, path.parent / f"cache-{path.stem}-{size:g}")
    return cached_jobs(jobs, folder, index)


def _one(path: Path, size: float) -> dict:
    """Every tile of one size in this process (called in a fresh subprocess, the cache
    built beforehand, so that the peak is the tiles')."""
    from pgcad.blas import one_blas_thread
    from pgcad.scale.tiles import run_tile
    from pgcad.scale.worker import tune_process

    one_blas_thread()
    tune_process()
    out = Path(tempfile.mkdtemp(prefix="pgcad-tile-size-"))
    try:
        jobs = _jobs(path, size, out)
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        c, t, n = time.process_time(), time.perf_counter(), 0
        for job in jobs:
            n += int(run_tile(job)["buildings"])
        cpu, wall = time.process_time() - c, time.perf_counter() - t
    finally:
        shutil.rmtree(out, ignore_errors=True)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return {"size": size, "tiles": len(jobs), "buildings": n, "cpu": cpu, "wall": wall,
            "peak_mb": peak, "before_mb": before}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("n", nargs="?", default="100000")
    ap.add_argument("--sizes", default="2000,3000,4000,6000")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--one", type=float, help=argparse.SUPPRESS)
    args = ap.parse_args()
    path = synthetic_pbf(int(args.n))
    if args.one is not None:
        print(json.dumps(_one(path, args.one)))
        return
    sizes = [float(s) for s in args.sizes.split(",")]
    for s in sizes:  # the caches, in this process (not in the measured ones)
        _jobs(path, s, Path(tempfile.gettempdir()))
    runs: dict[float, list[dict]] = {s: [] for s in sizes}
    for k in range(args.repeat):
        for s in sizes:
            cmd = [sys.executable, __file__, args.n, "--one", str(s)]
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode != 0:
                raise SystemExit(f"tile size {s:g} failed:\n{r.stderr[-3000:]}")
            res = json.loads(r.stdout.strip().splitlines()[-1])
            runs[s].append(res)
            ms = 1000 * res["cpu"] / res["buildings"]
            print(f"  [{k + 1}/{args.repeat}] {s:6.0f} m: {res['tiles']} tiles, {ms:.3f} ms "
                  f"CPU/building, wall {res['wall']:.1f} s, peak RSS {res['peak_mb']:.0f} MB",
                  flush=True)  # fmt: skip
    first = runs[sizes[0]]
    print(f"{path.name}: tiles' CPU per building and a worker's peak, median of {args.repeat}")
    for s in sizes:
        rs = runs[s]
        ms = statistics.median(1000 * r["cpu"] / r["buildings"] for r in rs)
        ratio = statistics.median(
            (r["cpu"] / r["buildings"]) / (f["cpu"] / f["buildings"])
            for r, f in zip(rs, first, strict=True)
        )
        peak = statistics.median(r["peak_mb"] for r in rs)
        print(f"  {s:6.0f} m: {rs[0]['tiles']:4d} tiles, {ms:.3f} ms/building "
              f"({ratio:.2f}x of {sizes[0]:.0f} m), peak RSS {peak:.0f} MB")  # fmt: skip


if __name__ == "__main__":
    main()
