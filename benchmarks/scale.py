"""Tiled runs at scale: the cost curve, peak RSS of the whole run, 1 against 2 workers.

Usage: ``python benchmarks/scale.py [N ...] [--tile-size M] [--format .glb]
[--runs single,serial,1,2] [--repeat K] [--warm-cache]``.
For each ``N`` (default 10^4) it writes a synthetic PBF of
about N buildings (``benchmarks/synthetic_osm.py``, cached in ``$TMPDIR/pgcad-bench``),
then measures, each in a fresh process so that peaks do not mix:

- ``single``: the single-model run, what ``pgcad city IN -o OUT.glb`` does (the baseline);
- ``serial``: ``pgcad.scale.run`` with ``workers=0`` (tiles one after the other, no Dask);
- ``1``, ``2``: ``pgcad.scale.run`` on a ``LocalCluster`` of 1 and 2 worker processes.

Every tiled run starts without a tile cache, so its time includes the pre-pass (the PBF
read once and stored for the tiles, printed apart); with ``--warm-cache`` the cache is built once
beforehand and every run reuses it, so that 1 against 2 workers measures the tiles alone,
without the run's serial part. Printed per run: wall time, seconds per
building, the CPU seconds of the whole run (this process and every process it started:
client, scheduler, nannies, workers) per building, buildings per second per core used,
the peak RSS of the whole run (all those processes, sampled every 0.1 s), of the largest
process and of the largest child process (a worker), and the load average around it;
then the ratios 2 workers / 1 worker and tiled / single. With ``--repeat K`` the runs
are interleaved K times (``single, serial, 1, 2, single, ...``) and each figure is the
median, each ratio the median of the K ratios of runs made side by side: on a shared
machine the wall times of one run vary by 2x, the CPU time and the paired ratios less.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import psutil
from _util import synthetic_pbf


class _Sampler:
    """Peak RSS of this process plus its children (the whole run), of the largest process,
    and of the largest child (a Dask worker, nanny or the scheduler's process), and the CPU time
    of each process as last seen (sampled every 0.1 s, the processes listed again every
    second: listing them scans /proc, which at every sample cost the client 4% of a core),
    by depth below this process."""

    def __init__(self) -> None:
        self.total = self.largest = self.child = 0
        self.cpu: dict[int, tuple[int, float]] = {}  # pid: (depth below this process, CPU s)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def _loop(self) -> None:
        me = psutil.Process()
        procs: list[psutil.Process] = [me]
        listed = 0.0
        while not self._stop.is_set():
            rss = []
            if time.monotonic() - listed > 1.0:  # listing scans all of /proc: once a second
                procs, listed = [me, *me.children(recursive=True)], time.monotonic()
            for p in procs:
                try:
                    rss.append(p.memory_info().rss)
                    t = p.cpu_times()
                    depth = 0 if p.pid == me.pid else 1 + (p.ppid() != me.pid)
                    self.cpu[p.pid] = (depth, t.user + t.system)
                except psutil.Error:
                    pass
            self.total = max(self.total, sum(rss))
            self.largest = max(self.largest, max(rss, default=0))
            self.child = max(self.child, max(rss[1:], default=0))
            self._stop.wait(0.1)

    def __enter__(self) -> _Sampler:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()


def _one(path: Path, how: str, tile_size: float, suffix: str, cache: str | None = None) -> dict:
    """One measured run in this process (called in a fresh subprocess); ``cache``: a tile
    cache folder built beforehand (``--warm-cache``), else a new one in the run's folder."""
    out = Path(tempfile.mkdtemp(prefix="pgcad-scale-"))
    load0 = os.getloadavg()[0]
    try:
        with _Sampler() as s:
            t = time.perf_counter()
            if how == "single":  # what `pgcad city IN -o OUT.glb` does
                import numpy as np

                import pgcad.io
                from pgcad.city import generate
                from pgcad.city.generate import writer_options

                city = generate(pgcad.io.read(path))
                target = out / f"city{suffix}"
                pgcad.io.write(target, city.shapes, **writer_options(city, target, {}))
                ids = np.asarray(city.shapes.label_values("BuildingId"), dtype=object)
                buildings = len({b for b in ids.tolist() if b is not None})
                extra: dict = {}
            else:
                from pgcad.scale import run

                workers = 0 if how == "serial" else int(how)
                res = run(path, out / "tiles", tile_size=tile_size, suffix=suffix,
                          workers=workers, cache_dir=cache or out / "cache")  # fmt: skip
                buildings = res.buildings
                failed = [f"{r['name']}: {r['error']}" for r in res.failed]
                extra = {"tiles": len(res.jobs), "failed": len(failed), "errors": failed[:5],
                         "prepass": 0.0 if (res.cache or {}).get("reused") else
                         (res.cache or {}).get("seconds", 0.0)}  # fmt: skip
            dt = time.perf_counter() - t
    finally:
        shutil.rmtree(out, ignore_errors=True)
    # every process of the run has ended (the cluster is closed) and been waited for
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime
    by_depth = [sum(c for d, c in s.cpu.values() if d == k) for k in range(3)]
    # this process (client, scheduler and a LocalCluster's nannies), workers, their children
    extra["cpu_split"] = by_depth
    return {"how": how, "seconds": dt, "cpu": cpu, "buildings": buildings, "rss_total": s.total,
            "rss_largest": s.largest, "rss_child": s.child,
            "load": [load0, os.getloadavg()[0]], **extra}  # fmt: skip


def _measure(path: Path, how: str, tile_size: float, suffix: str, cache: str | None) -> dict:
    cmd = [sys.executable, __file__, "--one", how, "--tile-size", str(tile_size),
           "--format", suffix, str(path), *(["--cache-dir", cache] if cache else [])]  # fmt: skip
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"{how} failed:\n{r.stderr[-3000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def _median(rows: list[dict], key: str) -> float:
    return statistics.median(float(r[key]) for r in rows)


def _paired(a: list[dict], b: list[dict], key: str = "seconds") -> float:
    """The median over repetitions of ``a[i][key] / b[i][key]`` (runs made side by side)."""
    return statistics.median(float(x[key]) / float(y[key]) for x, y in zip(a, b, strict=True))


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("n", nargs="*", default=["10000"])
    ap.add_argument("--tile-size", type=float, default=1000.0)
    ap.add_argument("--format", default=".glb")
    ap.add_argument("--runs", default="single,serial,1,2")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument(
        "--warm-cache", action="store_true",
        help="build each input's tile cache once beforehand: the tiled runs then measure "
        "the tiles alone, without the pre-pass (the run's serial part)",
    )  # fmt: skip
    ap.add_argument("--one", help=argparse.SUPPRESS)
    ap.add_argument("--cache-dir", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        try:
            res = _one(Path(args.n[0]), args.one, args.tile_size, args.format, args.cache_dir)
        except OSError as e:  # a full disk or a missing folder: the machine, not the data
            raise SystemExit(f"the {args.one} run stopped: {e}") from None
        print(json.dumps(res))
        return
    cores = os.cpu_count() or 1
    print(f"cores: {cores}, load average {os.getloadavg()[0]:.2f}")
    hows = args.runs.split(",")
    for n in (int(v) for v in args.n):
        path = synthetic_pbf(n)
        print(f"{path.name}: {path.stat().st_size / 1e6:.1f} MB, tiles of {args.tile_size:g} m")
        rows: dict[str, list[dict]] = {how: [] for how in hows}
        cache = _warm(path, args.tile_size, args.format) if args.warm_cache else None
        for rep in range(args.repeat):
            for how in hows:
                r = _measure(path, how, args.tile_size, args.format, cache)
                rows[how].append(r)
                lo, hi = r["load"]
                c, w, _ = r["cpu_split"]
                print(f"    [{rep + 1}/{args.repeat}] {how:>6}: {r['seconds']:7.1f} s, "
                      f"CPU {r['cpu']:7.1f} s (client {c:.1f}, workers {w:.1f}), "
                      f"load {lo:.1f}-{hi:.1f}")  # fmt: skip
                sys.stdout.flush()
        for how in hows:
            rs = rows[how]
            used = max(int(how), 1) if how.isdigit() else 1
            b, dt, cpu = rs[0]["buildings"], _median(rs, "seconds"), _median(rs, "cpu")
            r = rs[0]
            tiles = (f", {r['tiles']} tiles ({r['failed']} failed), pre-pass "
                     f"{_median(rs, 'prepass'):.1f} s" if "tiles" in r else "")  # fmt: skip
            for e in r.get("errors", []):
                print(f"  failed tile {e}")
            print(
                f"  {how:>6}: {dt:7.1f} s, {b:,} buildings, {dt / b * 1e3:.2f} ms/building, "
                f"CPU {cpu / b * 1e3:.2f} ms/building, {b / dt / used:,.0f} buildings/s/core, "
                f"peak RSS whole run {max(x['rss_total'] for x in rs) / 2**20:,.0f} MB "
                f"(largest process {max(x['rss_largest'] for x in rs) / 2**20:,.0f} MB, "
                f"largest worker {max(x['rss_child'] for x in rs) / 2**20:,.0f} MB){tiles}"
            )
        if "1" in rows and "2" in rows:
            print(f"  2 workers / 1 worker: {_paired(rows['1'], rows['2']):.2f}x faster")
        if "serial" in rows and "1" in rows:
            print(f"  1 worker / serial: time {_paired(rows['1'], rows['serial']):.2f}x, "
                  f"CPU {_paired(rows['1'], rows['serial'], 'cpu'):.2f}x")  # fmt: skip
        if "single" in rows:
            for how in ("serial", "1", "2"):
                if how in rows:
                    ratio = _paired(rows[how], rows["single"])
                    cpu = _paired(rows[how], rows["single"], "cpu")
                    mem = max(x["rss_total"] for x in rows[how]) / max(
                        x["rss_total"] for x in rows["single"]
                    )
                    print(f"  {how} / single: time {ratio:.2f}x, CPU {cpu:.2f}x, "
                          f"peak RSS {mem:.2f}x")  # fmt: skip
        sys.stdout.flush()
        if cache:
            shutil.rmtree(cache, ignore_errors=True)


def _warm(path: Path, tile_size: float, suffix: str) -> str:
    """A tile cache of ``path`` on the runs' grid, built once (its folder)."""
    from pgcad.scale import plan
    from pgcad.scale.cache import build_cache

    folder = tempfile.mkdtemp(prefix="pgcad-cache-")
    t = time.perf_counter()
    build_cache(plan(path, "unused", tile_size=tile_size, suffix=suffix), folder)
    print(f"  (tile cache built beforehand in {time.perf_counter() - t:.1f} s: not in the runs)")
    return folder


if __name__ == "__main__":
    main()
