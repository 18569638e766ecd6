"""Grammar benchmark: a facade recipe on many extruded footprints.

Run: ``python benchmarks/grammar.py [--n 1000 10000] [--lod3 1000 10000] [--no-cli]``.

Part 1, the facade steps. For each count, rectangular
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

Part 2, the LoD3 city recipe (:mod:`pgcad.city.recipes.detail`) on synthetic terraced
streets (rows of 10 houses sharing walls, 2-5 levels, a road in front of each row, some
shops): time per building, faces per second, peak RSS, and the ratio to the LoD2 default
recipe on the same footprints. Part 3, the whole process ``pgcad city --demo --lod 3``
against ``--lod 2`` (wall time and peak RSS of the child process). Each measurement runs
in its own process, so every peak RSS is that run's own.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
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
        cpu0 = time.process_time()
        for name, make in steps:
            t0 = time.perf_counter()
            res = make(current).apply()
            out[name] = time.perf_counter() - t0
            if name in pick:
                current = pick[name](res)
            last = res
        out["cpu"] = time.process_time() - cpu0
        assert last is not None
        final = last.of_type(T.SHELL)
        out["buildings"] = float(len(final))
        out["closed"] = float(sum(final.labeled(Operation="Windows").volumes > 0))
        out["windows"] = float(len(current))
        out["faces"] = float(m.count(T.FACE) - faces0)
        out["faces_per_building"] = float(np.mean([len(s.faces) for s in final[:50]]))
    return out


def terraces(n: int, seed: int = 2) -> tuple[list[shapely.Polygon], list[dict[str, object]]]:
    """``n`` footprints in rows of 10 terraced houses, and a road polygon per row; the
    OSM-like tags of each (``Kind``, ``Id``, ``building``, ``building:levels``, ...)."""
    rng = np.random.default_rng(seed)
    polys: list[shapely.Polygon] = []
    tags: list[dict[str, object]] = []
    rows = (n + 9) // 10
    per_line = 20
    for r in range(rows):
        ox, oy = (r % per_line) * 140.0, (r // per_line) * 40.0
        x = ox
        for k in range(min(10, n - 10 * r)):
            w, d = rng.uniform(6, 12), rng.uniform(9, 14)
            polys.append(shapely.box(x, oy, x + w, oy + d))
            t: dict[str, object] = {"Kind": "Building", "Id": f"way/{10 * r + k}",
                                    "building": "house" if k % 3 else "yes",
                                    "building:levels": str(int(rng.integers(2, 6)))}  # fmt: skip
            if k == 4:
                t["shop"] = "bakery"
            tags.append(t)
            x += w
        polys.append(shapely.box(ox - 5, oy - 12, ox + 130, oy - 4))
        tags.append({"Kind": "Road", "Id": f"way/r{r}", "highway": "residential"})
    return polys, tags


def city_recipe(n: int, lod: int) -> dict[str, float]:
    """Run the default (LoD2) or LoD3 recipe on ``n`` terraced footprints."""
    from pgcad.city import City
    from pgcad.city.recipes import default, detail

    polys, tags = terraces(n)
    with pgcad.Model() as m:
        shapes = faces_from_polygons(polys, labels=tags)
        faces0 = m.count(T.FACE)
        city = City(m)
        t0, c0 = time.perf_counter(), time.process_time()
        (detail.recipe if lod == 3 else default.recipe)(shapes, city)
        dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        b = city.groups["buildings"].of_type(T.SHELL)
        closed = float(np.count_nonzero([s.is_closed for s in b[:200]]))
        return {"s": dt, "faces": float(m.count(T.FACE) - faces0), "buildings": float(len(b)),
                "closed_of_200": closed, "rss": peak_rss_mb(), "cpu": cpu,
                "steps": city.timings}  # type: ignore[dict-item]  # fmt: skip


def _child(args: list[str]) -> dict[str, float]:
    """Run this script on one measurement in a fresh process; its JSON result."""
    out = subprocess.run([sys.executable, __file__, *args], capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"{' '.join(args)} failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def cli_demo(lod: int) -> dict[str, float]:
    """``pgcad city --demo --lod N``: wall time and peak RSS of the whole process (the
    CLI runs under a wrapper that prints its own peak RSS, so earlier children do not
    count)."""
    wrapper = (
        "import resource, runpy, sys\n"
        "try:\n    runpy.run_module('pgcad.cli', run_name='__main__')\n"
        "finally:\n"
        "    print('PEAK_RSS_KB', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, "
        "file=sys.stderr)\n"
    )
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-c", wrapper, "city", "--demo", "--lod", str(lod), "-o",
               f"{tmp}/h.glb", "--no-png", "--quiet"]  # fmt: skip
        t0 = time.perf_counter()
        out = subprocess.run(cmd, capture_output=True, text=True)
        dt = time.perf_counter() - t0
    if out.returncode:
        raise SystemExit(f"pgcad city --demo --lod {lod} failed:\n{out.stderr[-3000:]}")
    kb = [ln.split()[1] for ln in out.stderr.splitlines() if ln.startswith("PEAK_RSS_KB")]
    return {"s": dt, "rss": float(kb[-1]) / 1024.0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, nargs="*", default=[1000, 10000])
    ap.add_argument("--lod3", type=int, nargs="*", default=[1000, 10000])
    ap.add_argument("--no-cli", action="store_true", help="skip pgcad city --demo")
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:  # one measurement, printed as JSON
        kind, n = args.child[0], int(args.child[1])
        r = recipe(n) if kind == "facade" else city_recipe(n, int(kind[-1]))
        r["rss"] = peak_rss_mb()
        print(json.dumps(r))
        return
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
        r = _child(["--child", "facade", str(n)])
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
                f"{r['rss']:.0f}",
                widths=widths,
            )
        )
        print(
            f"   {int(r['buildings'])} closed buildings rebuilt, {int(r['windows'])} windows, "
            f"{r['faces_per_building']:.0f} faces per building; CPU "
            f"{1000 * r['cpu'] / n:.1f} ms per building (the machine is shared: wall time "
            "includes waiting)"
        )
    if args.lod3:
        w2 = (8, 10, 10, 10, 12, 10, 10, 10)
        print()
        print(row("n", "LoD2 s", "LoD3 s", "ratio", "LoD3 ms/b", "faces/s", "RSS2 MiB",
                  "RSS3 MiB", widths=w2))  # fmt: skip
    for n in args.lod3:
        r2 = _child(["--child", "lod2", str(n)])
        r3 = _child(["--child", "lod3", str(n)])
        nb = max(r3["buildings"], 1.0)
        print(row(n, f"{r2['s']:.2f}", f"{r3['s']:.2f}", f"{r3['s'] / r2['s']:.1f}x",
                  f"{1000 * r3['s'] / nb:.2f}", f"{r3['faces'] / r3['s']:,.0f}",
                  f"{r2['rss']:.0f}", f"{r3['rss']:.0f}", widths=w2))  # fmt: skip
        steps = r3["steps"]
        assert isinstance(steps, dict)
        top = sorted(steps.items(), key=lambda kv: -kv[1])[:5]
        print(
            f"   CPU: LoD2 {r2['cpu']:.2f} s, LoD3 {r3['cpu']:.2f} s "
            f"({1000 * r3['cpu'] / nb:.1f} ms per building, {r3['cpu'] / r2['cpu']:.0f}x LoD2)"
        )
        print(
            f"   {int(nb)} buildings ({int(r3['closed_of_200'])} of the first 200 closed); "
            "slowest LoD3 steps: " + ", ".join(f"{k} {v:.2f} s" for k, v in top)
        )
    if not args.no_cli:
        c2, c3 = cli_demo(2), cli_demo(3)
        print()
        print(f"pgcad city --demo --lod 2: {c2['s']:.2f} s, {c2['rss']:.0f} MiB peak RSS")
        print(
            f"pgcad city --demo --lod 3: {c3['s']:.2f} s, {c3['rss']:.0f} MiB peak RSS "
            f"({c3['s'] / c2['s']:.1f}x the time of --lod 2; target <= 2 s)"
        )


if __name__ == "__main__":
    main()
