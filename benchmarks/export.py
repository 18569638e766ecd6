"""Export benchmark: N extruded footprints (rectangles and L-shapes, one BuildingId each)
written as GLB, CityJSON (when ``pgcad.io.cityjson`` exists) and OBJ.

Run: ``python benchmarks/export.py [--sizes 10000 100000]``. Every (N, format) runs in a
fresh subprocess, so the peak RSS printed is that of one export (model building included).
Target (2-core machine): GLB export of 10^5 buildings (~10^6 faces) <= 2 s. ``export_s`` is
wall time, ``export_cpu_s`` the process's CPU time (the better figure on a busy machine).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

_RECT = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
_L = np.array([[0, 0], [1, 0], [1, 0.4], [0.4, 0.4], [0.4, 1], [0, 1]], dtype=float)


def footprints(n: int):  # type: ignore[no-untyped-def]
    """N extruded footprints on a grid: even ones 10 x 8 m rectangles, odd ones L-shapes
    (6 corners), heights 3..30 m; labels BuildingId ("B<i>") and Height on each footprint
    (inherited by the shell). Returns the extruded shells."""
    import pgcad
    from pgcad import FaceExtrusion, ShapeType
    from pgcad.build import faces_from_rings

    k = int(np.ceil(np.sqrt(n)))
    ij = np.stack(np.divmod(np.arange(n), k), axis=1).astype(float) * 20.0
    is_l = np.arange(n) % 2 == 1
    size = np.array([10.0, 8.0])
    n_r, n_l = int((~is_l).sum()), int(is_l.sum())
    rect = (ij[~is_l][:, None, :] + _RECT[None] * size).reshape(-1, 2)
    ell = (ij[is_l][:, None, :] + _L[None] * size).reshape(-1, 2)
    # Interleave in building order: corners of building i are contiguous.
    lengths = np.where(is_l, 6, 4)
    xy = np.empty((int(lengths.sum()), 2))
    start = np.cumsum(lengths) - lengths
    cr = np.repeat(start[~is_l], 4) + np.tile(np.arange(4), n_r)
    cl = np.repeat(start[is_l], 6) + np.tile(np.arange(6), n_l)
    xy[cr], xy[cl] = rect, ell
    xy += np.array([500000.0, 4_400_000.0])  # UTM-like magnitudes
    pos = np.column_stack([xy, np.zeros(len(xy))])
    m = pgcad.Model()
    m.crs = "EPSG:32635"
    faces = faces_from_rings(pos, lengths, np.ones(n, dtype=np.int64), model=m)
    heights = 3.0 + (np.arange(n) % 10) * 3.0
    m.labels.add_batch(
        int(ShapeType.FACE),
        faces.indices,
        {"BuildingId": np.array([f"B{i}" for i in range(n)], dtype=object), "Height": heights},
    )
    out = FaceExtrusion("Extr1", faces).set_value(pgcad.F.label("Height")).apply()
    return out.of_type(ShapeType.SHELL)


def run_one(n: int, fmt: str) -> dict:
    from _util import peak_rss_mb

    res: dict = {"n": n, "format": fmt}
    t0 = time.perf_counter()
    shells = footprints(n)
    res["build_s"] = time.perf_counter() - t0
    res["faces"] = len(shells.unfold(__import__("pgcad").ShapeType.FACE))
    d = tempfile.mkdtemp()
    path = os.path.join(d, {"glb": "b.glb", "obj": "b.obj", "cityjson": "b.city.json"}[fmt])
    if fmt == "cityjson":
        try:
            import pgcad.io.cityjson  # noqa: F401
        except ImportError:
            res["skipped"] = "pgcad.io.cityjson is missing"
            return res
    from pgcad.io import write

    t0, c0 = time.perf_counter(), time.process_time()
    write(path, shells)
    res["export_s"] = time.perf_counter() - t0
    # CPU time of this process: what the export costs when the machine is shared.
    res["export_cpu_s"] = time.process_time() - c0
    res["size_mb"] = sum(os.path.getsize(os.path.join(d, f)) for f in os.listdir(d)) / 2**20
    res["peak_rss_mb"] = peak_rss_mb()
    for f in os.listdir(d):
        os.unlink(os.path.join(d, f))
    os.rmdir(d)
    return res


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[10**4, 10**5])
    ap.add_argument("--formats", nargs="+", default=["glb", "cityjson", "obj"])
    ap.add_argument("--one", nargs=2)
    a = ap.parse_args()
    if a.one:
        print(json.dumps(run_one(int(a.one[0]), a.one[1])))
        return
    cols = ["n", "format", "faces", "build_s", "export_s", "export_cpu_s", "size_mb", "peak_rss_mb"]
    print(" ".join(f"{c:>12}" for c in cols))
    here = os.path.dirname(os.path.abspath(__file__))
    for n in a.sizes:
        for fmt in a.formats:
            p = subprocess.run(
                [sys.executable, os.path.abspath(__file__), "--one", str(n), fmt],
                capture_output=True,
                text=True,
                cwd=here,
            )
            if p.returncode != 0:
                print(f"{n:>12} {fmt:>12} failed: {p.stderr.strip().splitlines()[-1:]}")
                continue
            r = json.loads(p.stdout.strip().splitlines()[-1])
            if "skipped" in r:
                print(f"{n:>12} {fmt:>12} skipped: {r['skipped']}")
                continue
            print(
                " ".join(
                    f"{r[c]:>12.3f}" if isinstance(r[c], float) else f"{r[c]!s:>12}" for c in cols
                ),
                flush=True,
            )


if __name__ == "__main__":
    main()
