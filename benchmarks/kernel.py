"""Kernel benchmark: extrusion, label selection and triangulation of N unit squares.

Run: ``python benchmarks/kernel.py [--max 1000000]``. Prints the time of each step and
the peak RSS of the process (each N runs in a fresh subprocess so RSS is per size).
Targets (2-core machine): 10^6 faces extruded with expression values and all labels
<= 3 s and <= 2.5 GB peak; the label selection over the resulting edges <= 1 s;
triangulation of 10^6 faces <= 1 s.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

import numpy as np


def unit_squares(n: int):  # type: ignore[no-untyped-def]
    """N unit squares on a grid, built in bulk (one face each)."""
    import pgcad
    from pgcad.build import faces_from_rings

    k = int(np.ceil(np.sqrt(n)))
    ij = np.stack(np.divmod(np.arange(n), k), axis=1).astype(float) * 2.0
    corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    xy = (ij[:, None, :] + corners[None]).reshape(-1, 2)
    pos = np.column_stack([xy, np.zeros(len(xy))])
    ring_len = np.full(n, 4)
    return faces_from_rings(pos, ring_len, np.ones(n, dtype=np.int64), model=pgcad.Model())


def run_one(n: int, mode: str) -> dict:
    from _util import peak_rss_mb

    import pgcad
    from pgcad import F, FaceExtrusion, ShapeType

    res: dict = {"n": n, "mode": mode}
    t0 = time.perf_counter()
    faces = unit_squares(n)
    res["build_s"] = time.perf_counter() - t0
    value = (F.area * 3.0) if mode == "expr" else (lambda f: 3.0 * f.area)
    t0 = time.perf_counter()
    out = FaceExtrusion("Extr1", faces).set_value(value).apply()
    res["extrude_s"] = time.perf_counter() - t0
    shells = out.of_type(ShapeType.SHELL)
    t0 = time.perf_counter()
    edges = shells.unfold(ShapeType.EDGE)
    res["unfold_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    side = edges.labeled(Location="Side", RingNumber=0)
    res["select_s"] = time.perf_counter() - t0
    res["edges"] = len(edges)
    res["selected"] = len(side)
    t0 = time.perf_counter()
    _v, tri = faces.triangulate()
    res["triangulate_s"] = time.perf_counter() - t0  # the n input faces
    all_faces = pgcad.ShapeList.all(faces.model, ShapeType.FACE)
    t0 = time.perf_counter()
    _v, tri = all_faces.triangulate()
    res["triangulate_all_s"] = time.perf_counter() - t0  # all 7 n faces of the model
    res["triangles"] = len(tri)
    res["peak_rss_mb"] = peak_rss_mb()  # of the whole process, triangulation included
    return res


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--max", type=int, default=10**6)
    ap.add_argument("--one", nargs=2)
    a = ap.parse_args()
    if a.one:
        print(json.dumps(run_one(int(a.one[0]), a.one[1])))
        return
    cols = [
        "n",
        "mode",
        "extrude_s",
        "unfold_s",
        "select_s",
        "triangulate_s",
        "triangulate_all_s",
        "peak_rss_mb",
    ]
    print(" ".join(f"{c:>14}" for c in cols))
    n = 1000
    while n <= a.max:
        for mode in ("expr", "lambda"):
            p = subprocess.run(
                [sys.executable, __file__, "--one", str(n), mode],
                capture_output=True,
                text=True,
                check=True,
                cwd=__import__("os").path.dirname(__file__),
            )
            r = json.loads(p.stdout.strip().splitlines()[-1])
            print(
                " ".join(
                    f"{r[c]:>14.3f}" if isinstance(r[c], float) else f"{r[c]!s:>14}" for c in cols
                ),
                flush=True,
            )
        n *= 10


if __name__ == "__main__":
    main()
