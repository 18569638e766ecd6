"""Label benchmark: per-shape ``add_label`` and ``labels.get`` at 10^3, 10^4, 10^5 shapes.

Run: ``python benchmarks/labels.py [--max 100000] [--reads 2000]``. Each size runs in a fresh
subprocess (peak RSS per size). Steps, on N unit squares built in bulk:

- ``add_us``: one ``face.add_label(height=..., Name=...)`` per face (per call, microseconds);
- ``get_us``: ``face.labels.get("height")`` on the labelled faces (per read);
- ``extrude_s``: ``FaceExtrusion`` of all N faces (inherits the per-shape labels: the bulk
  copy path);
- ``first_ms``: the first read after the extrusion, which files the operation's new batches
  in the owner index (once; O(labelled shapes / 64) list appends);
- ``out_get_us`` / ``out_exists_us`` / ``out_iter_us``: ``labels.get``, ``labels.exists`` and
  iteration of every label on faces the extrusion created (operation outputs derived from
  per-shape-labelled inputs);
- ``vec_get_s`` / ``vec_sel_s``: the vectorized paths on those outputs
  (``F.label("height")`` over all faces, ``labeled(Location="Side")``);
- ``roof_s`` / ``roof_get_us``: a hipped ``RoofConstruction`` on the same per-shape-labelled
  footprints in the same model, then ``labels.get`` on the roof faces (the case of issue 9).

Target: the per-shape columns stay flat from 10^3 to 10^5 (O(1) per shape, whatever the
history); the last lines print the 10^5 / 10^3 ratio of each per-shape column. ``vs200`` is
the cost of ``labels.get`` on extrusion outputs of this model over that on a 200-footprint
model with the same history, timed alternately in the same process (1.0 = flat);
``add_vs200`` the same for ``add_label``.
"""

from __future__ import annotations

import argparse
import json
import os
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
    return faces_from_rings(pos, np.full(n, 4), np.ones(n, dtype=np.int64), model=pgcad.Model())


def _per(fn, items) -> float:  # type: ignore[no-untyped-def]
    """Microseconds per call of ``fn`` over ``items``."""
    t0 = time.perf_counter()
    for x in items:
        fn(x)
    return (time.perf_counter() - t0) / max(len(items), 1) * 1e6


def run_one(n: int, reads: int) -> dict:
    from _util import peak_rss_mb

    from pgcad import F, FaceExtrusion, ShapeList, ShapeType

    res: dict = {"n": n}
    faces = unit_squares(n)
    shapes = list(faces)
    rng = np.random.default_rng(0)
    heights = rng.uniform(3, 30, n).tolist()
    t0 = time.perf_counter()
    for f, h in zip(shapes, heights, strict=True):
        f.add_label(height=h, Name="footprint")
    res["add_us"] = (time.perf_counter() - t0) / n * 1e6
    pick = [shapes[i] for i in rng.integers(0, n, min(reads, n)).tolist()]
    res["get_us"] = _per(lambda f: f.labels.get("height"), pick)
    t0 = time.perf_counter()
    out = FaceExtrusion("Extr1", faces).set_value(F.label("height")).apply()
    res["extrude_s"] = time.perf_counter() - t0
    m = faces.model
    created = ShapeList.all(m, ShapeType.FACE)[n:]
    sample = [created[i] for i in rng.integers(0, len(created), reads).tolist()]
    sample_out = sample
    t0 = time.perf_counter()
    created[0].labels.get("height")  # files the new batches in the owner index (once)
    res["first_ms"] = (time.perf_counter() - t0) * 1e3
    res["out_get_us"] = _per(lambda f: f.labels.get("height"), sample)
    res["out_exists_us"] = _per(lambda f: f.labels.exists(Location="Side"), sample)
    res["out_iter_us"] = _per(lambda f: [dict(lab) for lab in f.labels], sample)
    assert sample[0].labels.get("height") is not None
    t0 = time.perf_counter()
    vals = created.label_values("height")
    res["vec_get_s"] = time.perf_counter() - t0
    assert not np.isnan(vals).any()
    t0 = time.perf_counter()
    side = created.labeled(Location="Side")
    res["vec_sel_s"] = time.perf_counter() - t0
    assert len(side) == 4 * n
    res["shells"] = len(out)
    from pgcad.ops.roof import Roof, RoofConstruction

    t0 = time.perf_counter()
    roofs = RoofConstruction("Roof", faces).set_value(Roof("hipped", height=2.0)).apply()
    res["roof_s"] = time.perf_counter() - t0
    roof_faces = roofs.unfold(ShapeType.FACE)
    sample = [roof_faces[i] for i in rng.integers(0, len(roof_faces), reads).tolist()]
    res["roof_get_us"] = _per(lambda f: f.labels.get("height"), sample)
    assert sample[0].labels.get("height") is not None
    res["peak_rss_mb"] = peak_rss_mb()
    # The same history on 200 footprints, read in the same process right after: the ratio
    # of the two read costs does not drift with the machine's load between processes.
    small = unit_squares(200)
    for f, h in zip(small, heights, strict=False):
        f.add_label(height=h, Name="footprint")
    FaceExtrusion("Extr1", small).set_value(F.label("height")).apply()
    small_out = ShapeList.all(small.model, ShapeType.FACE)[200 : 200 + 6 * 200]
    RoofConstruction("Roof", small).set_value(Roof("hipped", height=2.0)).apply()
    small_sample = [small_out[i] for i in rng.integers(0, len(small_out), reads).tolist()]
    res["vs200"] = _alternate(lambda f: f.labels.get("height"), sample_out, small_sample)
    res["add_vs200"] = _alternate(lambda f: f.add_label(Extra=1), shapes[: len(small)], list(small))
    return res


def _alternate(fn, big, small) -> float:  # type: ignore[no-untyped-def]
    """Cost of ``fn`` on shapes of the big model over that on the small one, timed
    alternately (best of 3 each), so that load changes do not bias the ratio."""
    b, s = [], []
    for _ in range(3):
        b.append(_per(fn, big))
        s.append(_per(fn, small))
    return min(b) / min(s)


COLS = [
    "n",
    "add_us",
    "get_us",
    "extrude_s",
    "first_ms",
    "out_get_us",
    "out_exists_us",
    "out_iter_us",
    "vec_get_s",
    "vec_sel_s",
    "roof_s",
    "roof_get_us",
    "vs200",
    "add_vs200",
    "peak_rss_mb",
]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--max", type=int, default=10**5)
    ap.add_argument("--reads", type=int, default=2000)
    ap.add_argument("--one", type=int)
    a = ap.parse_args()
    if a.one:
        print(json.dumps(run_one(a.one, a.reads)))
        return
    print(" ".join(f"{c:>13}" for c in COLS))
    results = []
    n = 1000
    while n <= a.max:
        p = subprocess.run(
            [sys.executable, __file__, "--one", str(n), "--reads", str(a.reads)],
            capture_output=True,
            text=True,
            check=True,
            cwd=os.path.dirname(os.path.abspath(__file__)),
        )
        r = json.loads(p.stdout.strip().splitlines()[-1])
        results.append(r)
        print(
            " ".join(
                f"{r[c]:>13.3f}" if isinstance(r[c], float) else f"{r[c]!s:>13}" for c in COLS
            ),
            flush=True,
        )
        n *= 10
    if len(results) > 1:
        lo, hi = results[0], results[-1]
        print(f"ratio n={hi['n']} / n={lo['n']} (per-shape columns; 1.0 = flat):")
        for c in ("add_us", "get_us", "out_get_us", "out_exists_us", "out_iter_us", "roof_get_us"):
            print(f"  {c:>13}: {hi[c] / lo[c]:.2f}")


if __name__ == "__main__":
    main()
