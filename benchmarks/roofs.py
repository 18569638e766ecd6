"""Roof benchmark: the Rust straight skeleton and the whole RoofConstruction operation.

Run: ``python benchmarks/roofs.py [--n 10000] [--kinds hipped gabled | all] [--repeat 3]
[--no-vertices] [--orientation auto]``. Prints, by vertex count (4, 10, 40, 200), the
median and p99 time per footprint of

* ``_core.skeleton_batch`` called on one footprint at a time (per-footprint latency,
  Python call included) and on a batch (throughput per footprint),
* the whole ``RoofConstruction`` (topology, labels, validation) over batches of 100,

then one operation over ``--n`` (10^4) footprints (half 4, half 10 corners) per kind (the
median of ``--repeat`` runs), and the peak RSS. ``--orientation auto`` instead times
``Roof(kind)`` against ``Roof(kind, orientation="auto")`` on a town of ``--n`` footprints
(terraced rows and detached houses along ``Kind=Road`` streets), alternately, and prints
the ratio and the choices made. To compare two versions of pgcad in the
same minutes, run this script with ``PYTHONPATH`` pointing at each in turn, alternately.
Targets (2-core machine): skeleton median <= 30 us for ~10-vertex footprints; the
whole operation over 10^4 footprints <= 1 s.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _util import peak_rss_mb, row


def footprints(n_vertices: int, count: int, seed: int = 1) -> list[np.ndarray]:
    """``count`` CCW rings of ``n_vertices`` corners: rectangles (4), rectangles with three
    notched corners (10), star-shaped polygons (40, 200)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        if n_vertices == 4:
            w, h = rng.uniform(5, 30, 2)
            r = np.array([[0, 0], [w, 0], [w, h], [0, h]], float)
        elif n_vertices == 10:
            # a rectangle with three corners notched (rectilinear, 10 corners)
            w, h = rng.uniform(12, 30), rng.uniform(10, 25)
            ax, ay, bx, by, cx, cy = rng.uniform(0.15, 0.4, 6) * [w, h, w, h, w, h]
            r = np.array(
                [
                    [0, 0],
                    [w - ax, 0],
                    [w - ax, ay],
                    [w, ay],
                    [w, h - by],
                    [w - bx, h - by],
                    [w - bx, h],
                    [cx, h],
                    [cx, h - cy],
                    [0, h - cy],
                ],
                float,
            )
        else:
            a = np.linspace(0, 2 * np.pi, n_vertices, endpoint=False)
            rad = rng.uniform(8, 12, n_vertices)
            r = np.column_stack([rad * np.cos(a), rad * np.sin(a)])
        out.append(r + rng.uniform(-1000, 1000, 2))
    return out


def _csr(rings: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    coords = np.concatenate([r.reshape(-1) for r in rings])
    lens = np.array([len(r) for r in rings])
    ro = np.concatenate([[0], np.cumsum(lens)]).astype(np.int64)
    po = np.arange(len(rings) + 1, dtype=np.int64)
    return coords, ro, po, np.ones(int(lens.sum()))


def bench_skeleton(nv: int, count: int) -> tuple[float, float, float]:
    from pgcad import _core

    rings = footprints(nv, count)
    times = []
    for r in rings:
        c, ro, po, w = _csr([r])
        t0 = time.perf_counter()
        _core.skeleton_batch(c, ro, po, w)
        times.append(time.perf_counter() - t0)
    c, ro, po, w = _csr(rings)
    t0 = time.perf_counter()
    _core.skeleton_batch(c, ro, po, w)
    batch = (time.perf_counter() - t0) / count
    return statistics.median(times), float(np.percentile(times, 99)), batch


def _faces(rings: list[np.ndarray]):  # type: ignore[no-untyped-def]
    import pgcad
    from pgcad.build import faces_from_rings

    pos = np.concatenate([np.column_stack([r, np.zeros(len(r))]) for r in rings])
    return faces_from_rings(
        pos, [len(r) for r in rings], np.ones(len(rings), np.int64), model=pgcad.Model()
    )


def bench_operation(nv: int, count: int, kind: str, batch: int = 100) -> tuple[float, float]:
    from pgcad.ops.roof import Roof, RoofConstruction

    rings = footprints(nv, count, seed=2)
    per = []
    for i in range(0, count, batch):
        faces = _faces(rings[i : i + batch])
        t0 = time.perf_counter()
        RoofConstruction("Roof", faces).set_value(Roof(kind)).apply()
        per.append((time.perf_counter() - t0) / len(faces))
    return statistics.median(per), float(np.percentile(per, 99))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--count", type=int, default=1000, help="footprints per vertex count")
    ap.add_argument("--kinds", nargs="*", default=["hipped", "gabled", "flat", "mansard", "dome"])
    ap.add_argument("--repeat", type=int, default=1, help="runs per kind (the median is printed)")
    ap.add_argument("--no-vertices", action="store_true", help="only the 10^4-footprint runs")
    ap.add_argument(
        "--orientation", choices=["auto"], help="time orientation='auto' against the default"
    )
    args = ap.parse_args()
    if args.orientation:
        kinds = args.kinds if "--kinds" in sys.argv else ["gabled", "skillion"]
        orientation_runs(args.n, kinds, max(args.repeat, 3))
        return
    if args.kinds == ["all"]:
        from pgcad.ops.roof import KINDS

        args.kinds = list(KINDS)
    if not args.no_vertices:
        per_vertex(args.count)
    big_runs(args.n, args.kinds, args.repeat)


def per_vertex(count: int) -> None:
    """Skeleton and whole-operation times per footprint by vertex count."""
    us = 1e6
    print("Rust skeleton (_core.skeleton_batch), time per footprint in us")
    print(row("vertices", "median (1 call)", "p99 (1 call)", "batched", widths=(9, 16, 14, 10)))
    for nv in (4, 10, 40, 200):
        cnt = count if nv < 200 else max(count // 5, 50)
        med, p99, b = bench_skeleton(nv, cnt)
        print(
            row(nv, f"{med * us:.1f}", f"{p99 * us:.1f}", f"{b * us:.1f}", widths=(9, 16, 14, 10))
        )
    print("\nRoofConstruction (hipped), time per footprint in us over batches of 100")
    print(row("vertices", "median", "p99", widths=(9, 10, 10)))
    for nv in (4, 10, 40, 200):
        cnt = count if nv < 200 else max(count // 5, 100)
        med, p99 = bench_operation(nv, cnt, "hipped")
        print(row(nv, f"{med * us:.0f}", f"{p99 * us:.0f}", widths=(9, 10, 10)))


def big_runs(n: int, kinds: list[str], repeat: int) -> None:
    """One operation over ``n`` footprints per kind (median of ``repeat`` runs)."""
    print(f"\n{n} footprints (half rectangles, half 10-corner rectilinear) in one operation")
    from pgcad import ShapeType
    from pgcad.ops.roof import Roof, RoofConstruction

    rings = footprints(4, n // 2, seed=3) + footprints(10, n - n // 2, seed=4)
    for kind in kinds:
        times = []
        for _ in range(repeat):
            faces = _faces(rings)
            t0 = time.perf_counter()
            out = RoofConstruction("Roof", faces).set_value(Roof(kind)).apply()
            times.append(time.perf_counter() - t0)
        shells = out.of_type(ShapeType.SHELL)
        nf = len(shells.unfold(ShapeType.FACE))
        dt = statistics.median(times)
        print(f"  {kind:12s} {dt:6.2f} s  ({nf} faces)  peak RSS {peak_rss_mb():.0f} MiB")


def town(n: int, seed: int = 5):  # type: ignore[no-untyped-def]
    """``n`` footprint faces in a new model: blocks of 8 terraced houses (3 blocks in 4)
    or 8 detached ones, in rows along streets (``Kind=Road`` faces, not operated)."""
    import shapely

    import pgcad
    from pgcad.build import faces_from_polygons

    rng = np.random.default_rng(seed)
    m = pgcad.Model()
    polys, roads = [], []
    per_row = 8  # blocks per street
    nb = -(-n // 8)
    for b in range(nb):
        bx, by = (b % per_row) * 60.0, (b // per_row) * 40.0
        w, d = rng.uniform(4, 8), rng.uniform(7, 12)
        gap = 0.0 if b % 4 else 3.0
        for i in range(8):
            x = bx + i * (w + gap)
            polys.append(shapely.box(x, by, x + w, by + d))
        if b % per_row == 0:
            roads.append(shapely.box(-10, by - 9, per_row * 60.0, by - 2))
    faces = faces_from_polygons(polys[:n], 6.0, model=m)
    faces_from_polygons(roads, 0.0, model=m, labels={"Kind": "Road"})
    return faces


def orientation_runs(n: int, kinds: list[str], repeat: int) -> None:
    """The extra cost of ``orientation="auto"`` over the default on a town of ``n``
    footprints, per kind: medians of ``repeat`` alternate runs and their ratio."""
    from collections import Counter

    from pgcad import ShapeType
    from pgcad.ops.roof import Roof, RoofConstruction

    print(f"{n} footprints (a town: terraced rows, detached houses, streets), one operation")
    w = (12, 12, 10, 7, 14, 0)
    print(row("kind", "default (s)", "auto (s)", "ratio", "extra us/fp", "choices", widths=w))
    for kind in kinds:
        t: dict[str, list[float]] = {"default": [], "auto": []}
        reasons: Counter[str] = Counter()
        for _ in range(repeat):
            for mode in ("default", "auto"):
                faces = town(n)
                value = Roof(kind, orientation="auto" if mode == "auto" else None)
                t0 = time.perf_counter()
                out = RoofConstruction("Roof", faces).set_value(value).apply()
                t[mode].append(time.perf_counter() - t0)
                if mode == "auto":
                    shells = out.of_type(ShapeType.SHELL)
                    reasons = Counter(shells.label_values("RoofOrientationReason").tolist())
        d, a = statistics.median(t["default"]), statistics.median(t["auto"])
        ch = ", ".join(f"{k} {v}" for k, v in sorted(reasons.items()))
        extra = (a - d) / n * 1e6
        print(row(kind, f"{d:.3f}", f"{a:.3f}", f"{a / d:.2f}", f"{extra:.0f}", ch, widths=w))
    print(f"peak RSS {peak_rss_mb():.0f} MiB")


if __name__ == "__main__":
    main()
