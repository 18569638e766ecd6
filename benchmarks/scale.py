"""Tiled runs at scale: the cost curve, peak RSS of the whole run, 1 against 2 workers.

Usage: ``python benchmarks/scale.py [N ...] [--tile-size M] [--format .glb]
[--runs single,serial,1,2]``. For each ``N`` (default 10^4) it writes a synthetic PBF of
about N buildings (``benchmarks/synthetic_osm.py``, cached in ``$TMPDIR/pgcad-bench``),
then measures, each in a fresh process so that peaks do not mix:

- ``single``: the single-model run, what ``pgcad city IN -o OUT.glb`` does (the baseline);
- ``serial``: ``pgcad.scale.run`` with ``workers=0`` (tiles one after the other, no Dask);
- ``1``, ``2``: ``pgcad.scale.run`` on a ``LocalCluster`` of 1 and 2 worker processes.

Every tiled run starts without a tile cache, so its time includes the pre-pass (the PBF
read once and cut into tiles, printed apart). Printed per run: wall time, seconds per
building, buildings per second per core used, and the peak RSS of the whole run (this
process and all its children, sampled every 0.1 s), of the largest process and of the
largest child process (a worker); then
the ratios 2 workers / 1 worker and tiled / single.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import psutil


def _synthetic(n: int) -> Path:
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


class _Sampler:
    """Peak RSS of this process plus its children (the whole run), of the largest process,
    and of the largest child (a Dask worker, nanny or the scheduler's process)."""

    def __init__(self) -> None:
        self.total = self.largest = self.child = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def _loop(self) -> None:
        me = psutil.Process()
        while not self._stop.is_set():
            rss = []
            for p in [me, *me.children(recursive=True)]:
                try:
                    rss.append(p.memory_info().rss)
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


def _one(path: Path, how: str, tile_size: float, suffix: str) -> dict:
    """One measured run in this process (called in a fresh subprocess)."""
    out = Path(tempfile.mkdtemp(prefix="pgcad-scale-"))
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
                          workers=workers, cache_dir=out / "cache")  # fmt: skip
                buildings = res.buildings
                extra = {"tiles": len(res.jobs), "failed": len(res.failed),
                         "prepass": (res.cache or {}).get("seconds", 0.0)}  # fmt: skip
            dt = time.perf_counter() - t
    finally:
        shutil.rmtree(out, ignore_errors=True)
    return {"how": how, "seconds": dt, "buildings": buildings, "rss_total": s.total,
            "rss_largest": s.largest, "rss_child": s.child, **extra}  # fmt: skip


def _measure(path: Path, how: str, tile_size: float, suffix: str) -> dict:
    cmd = [sys.executable, __file__, "--one", how, "--tile-size", str(tile_size),
           "--format", suffix, str(path)]  # fmt: skip
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"{how} failed:\n{r.stderr[-3000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("n", nargs="*", default=["10000"])
    ap.add_argument("--tile-size", type=float, default=1000.0)
    ap.add_argument("--format", default=".glb")
    ap.add_argument("--runs", default="single,serial,1,2")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        print(json.dumps(_one(Path(args.n[0]), args.one, args.tile_size, args.format)))
        return
    cores = os.cpu_count() or 1
    print(f"cores: {cores}, load average {os.getloadavg()[0]:.2f}")
    for n in (int(v) for v in args.n):
        path = _synthetic(n)
        print(f"{path.name}: {path.stat().st_size / 1e6:.1f} MB, tiles of {args.tile_size:g} m")
        rows = {}
        for how in args.runs.split(","):
            r = rows[how] = _measure(path, how, args.tile_size, args.format)
            used = max(int(how), 1) if how.isdigit() else 1
            b, dt = r["buildings"], r["seconds"]
            tiles = f", {r['tiles']} tiles, pre-pass {r['prepass']:.1f} s" if "tiles" in r else ""
            print(
                f"  {how:>6}: {dt:7.1f} s, {b:,} buildings, {dt / b * 1e3:.2f} ms/building, "
                f"{b / dt / used:,.0f} buildings/s/core, peak RSS whole run "
                f"{r['rss_total'] / 2**20:,.0f} MB (largest process "
                f"{r['rss_largest'] / 2**20:,.0f} MB, largest worker "
                f"{r['rss_child'] / 2**20:,.0f} MB){tiles}"
            )
        if "1" in rows and "2" in rows:
            print(f"  2 workers / 1 worker: {rows['1']['seconds'] / rows['2']['seconds']:.2f}x")
        if "single" in rows:
            for how in ("serial", "1", "2"):
                if how in rows:
                    ratio = rows[how]["seconds"] / rows["single"]["seconds"]
                    mem = rows[how]["rss_total"] / rows["single"]["rss_total"]
                    print(f"  {how} / single: time {ratio:.2f}x, peak RSS {mem:.2f}x")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
