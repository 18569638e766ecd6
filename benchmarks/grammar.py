"""Grammar benchmark: a facade recipe on many extruded footprints.

Run: ``python benchmarks/grammar.py [--n 1000 10000]``. For each count, rectangular
footprints (5-30 m) are extruded to 6-15 m and every wall goes through the recipe

1. ``Split(y)`` into a 3.5 m ground floor and 3 m floors (``Repeat([Floating(3)])``),
2. ``Split(x)`` into window tiles ``Repeat([Floating(1), 1.2, Floating(1)])``,
3. ``Split(y)`` of the window column: sill 0.9 m, window 1.4 m, lintel,
4. ``Inset`` of the windows by 0.06 m (frames), ``Opening`` of the glass by 0.2 m,

each step rebuilding every building's closed shell. Prints the time per step, per
building, the faces made per second, the peak RSS, and the ratio to the baseline in the
same run: ``FaceExtrusion`` of the same footprints (the bulk kernel operation).
The reference for scale: CityEngine's PRT with its example facade rule takes 180-300 ms
per building on this machine.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _util import peak_rss_mb, row

import pgcad
from pgcad import Floating, Inset, Opening, Repeat, ShapeType, Split
from pgcad.build import faces_from_polygons

T = ShapeType


def recipe(n: int, seed: int = 1) -> dict[str, float]:
    """Run the recipe on ``n`` footprints; return seconds per step and counts."""
    rng = np.random.default_rng(seed)
    x = np.arange(n) * 40.0
    w, d = rng.uniform(5, 30, n), rng.uniform(5, 30, n)
    h = rng.uniform(6, 15, n)
    polys = shapely.box(x, 0, x + w, d)
    out: dict[str, float] = {}
    with pgcad.Model() as m:
        t0 = time.perf_counter()
        fp = faces_from_polygons(polys)
        body = pgcad.FaceExtrusion("Mass", fp).set_value(pgcad.PerShape(h)).apply()
        out["extrude"] = time.perf_counter() - t0
        shells = body.of_type(T.SHELL)
        walls = shells.unfold(T.FACE).labeled(Location="Side")
        faces0 = m.count(T.FACE)
        steps = [
            (
                "floors",
                lambda s: Split("Floors", s, axis="y").set_value([3.5, Repeat([Floating(3.0)])]),
            ),
            (
                "tiles",
                lambda s: Split("Tiles", s).set_value(
                    [Repeat([Floating(1.0), 1.2, Floating(1.0)])]
                ),
            ),
            ("sills", lambda s: Split("Sills", s, axis="y").set_value([0.9, 1.4, Floating(0.5)])),
            ("frames", lambda s: Inset("Frames", s).set_value(0.06)),
            ("openings", lambda s: Opening("Windows", s).set_value(0.2)),
        ]
        pick = {
            "floors": lambda r: r.of_type(T.FACE).labeled(Operation="Floors"),
            "tiles": lambda r: r.of_type(T.FACE).labeled(Operation="Tiles", PatternIndex=1),
            "sills": lambda r: r.of_type(T.FACE).labeled(Operation="Sills", SplitIndex=1),
            "frames": lambda r: r.of_type(T.FACE).labeled(Location="Inner"),
        }
        current = walls
        last = None
        for name, make in steps:
            t0 = time.perf_counter()
            res = make(current).apply()
            out[name] = time.perf_counter() - t0
            if name in pick:
                current = pick[name](res)
            last = res
        assert last is not None
        final = last.of_type(T.SHELL)
        out["buildings"] = float(len(final))
        out["closed"] = float(sum(final.labeled(Operation="Windows").volumes > 0))
        out["windows"] = float(len(current))
        out["faces"] = float(m.count(T.FACE) - faces0)
        out["faces_per_building"] = float(np.mean([len(s.faces) for s in final[:50]]))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, nargs="+", default=[1000, 10000])
    args = ap.parse_args()
    widths = (10, 10, 10, 10, 10, 10, 10, 12, 12, 12, 10)
    print(
        row(
            "n",
            "extrude",
            "floors",
            "tiles",
            "sills",
            "frames",
            "openings",
            "ms/bldg",
            "faces/s",
            "vs extrude",
            "RSS MiB",
            widths=widths,
        )
    )
    for n in args.n:
        r = recipe(n)
        total = sum(r[k] for k in ("floors", "tiles", "sills", "frames", "openings"))
        print(
            row(
                n,
                *(
                    f"{r[k]:.3f}"
                    for k in ("extrude", "floors", "tiles", "sills", "frames", "openings")
                ),
                f"{1000 * total / n:.3f}",
                f"{r['faces'] / total:,.0f}",
                f"{total / r['extrude']:.1f}x",
                f"{peak_rss_mb():.0f}",
                widths=widths,
            )
        )
        print(
            f"   {int(r['buildings'])} closed buildings rebuilt, {int(r['windows'])} windows, "
            f"{r['faces_per_building']:.0f} faces per building"
        )


if __name__ == "__main__":
    main()
