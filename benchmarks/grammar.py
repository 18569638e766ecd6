"""Grammar benchmark: facades on many extruded footprints, the LoD3 city recipe, the demo.

Run: ``python benchmarks/grammar.py [--n 1000 10000] [--chain 1000] [--lod3 1000 10000]
[--no-cli]``.

Part 1, facades. Rectangular footprints (5-30 m) extruded to 6-15 m; every wall gets
3.5 m ground floor and 3 m floors, window tiles ``Repeat([Floating(1), 1.2,
Floating(1)])``, sill 0.9 m / window 1.4 m / lintel, windows recessed 0.2 m, each
building staying one closed shell:

* ``Facade`` (:class:`pgcad.Facade`, one bulk pass, each shell rebuilt once) on ``--n``
  footprints;
* the same rule as the generic chain ``Split(y)`` -> ``Split(x)`` -> ``Split(y)`` ->
  ``Opening`` (each step rebuilding every shell) on ``--chain`` footprints (it needs
  about 2.5 GB per 1,000 buildings: keep it small).

Prints the time, CPU time per building, faces made per second, peak RSS, the ratio of
the two, the ratio to the baseline in the same run (``FaceExtrusion`` of the same
footprints) and to CityEngine's PRT with its example facade rule (candler: about 24,000
faces a building, 180-300 ms per building on this machine, 80,000-133,000 faces/s).

Part 2, the LoD3 city recipe (:mod:`pgcad.city.recipes.detail`) on synthetic terraced
streets (rows of 10 houses sharing walls, 2-5 levels, a road in front of each row, some
shops): time and CPU per building, faces per second, peak RSS, and the ratio to the LoD2
default recipe on the same footprints. Part 3, the whole process ``pgcad city --demo
--lod 3`` against ``--lod 2`` (wall time, CPU time and peak RSS of the child process and
of the one it runs the paper's Table 1 in: four squares cut from the extract, beside the
whole extract on a second core).
Each measurement runs in its own process, so every peak RSS is that run's own.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _util import peak_rss_mb, row

import pgcad
from pgcad import Facade, FacadeLayout, Floating, Opening, Repeat, ShapeType, Split
from pgcad.build import faces_from_polygons
from pgcad.geometry import shell_defect
from pgcad.scope import scopes

T = ShapeType


def _footprints(n: int, seed: int = 1) -> tuple[Any, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = np.arange(n) * 40.0
    w, d = rng.uniform(5, 30, n), rng.uniform(5, 30, n)
    return shapely.box(x, 0, x + w, d), rng.uniform(6, 15, n)


def facades(n: int, kind: str) -> dict[str, float]:
    """The facade rule on ``n`` footprints, by ``Facade`` (``kind="bulk"``) or by the
    generic chain (``kind="chain"``); seconds, CPU, faces, closed shells."""
    polys, h = _footprints(n)
    out: dict[str, float] = {}
    with pgcad.Model() as m:
        t0 = time.perf_counter()
        fp = faces_from_polygons(polys)
        body = pgcad.FaceExtrusion("Mass", fp).set_value(pgcad.PerShape(h)).apply()
        out["extrude"] = time.perf_counter() - t0
        shells = body.of_type(T.SHELL)
        walls = shells.unfold(T.FACE).labeled(Location="Side")
        faces0 = m.count(T.FACE)
        t0, c0 = time.perf_counter(), time.process_time()
        if kind == "bulk":
            op = Facade("Facade", walls).set_value(FacadeLayout(ground=3.5, storey=3.0))
            op.apply()
            final, windows = op.rebuilt, len(op.backs)
        else:
            fl = Split("Floors", walls, axis="y").set_value([3.5, Repeat([Floating(3.0)])])
            floors = fl.apply().of_type(T.FACE).labeled(Operation="Floors")
            tl = Split("Tiles", floors).set_value([Repeat([Floating(1.0), 1.2, Floating(1.0)])])
            cols = tl.apply().of_type(T.FACE).labeled(Operation="Tiles", PatternIndex=1)
            # the window column as Facade sizes it: sill min(0.9, 0.3 fl), pane min(1.4, 0.5 fl)
            fl = scopes(cols)[2][:, 1]
            sizes = [[min(0.9, 0.3 * f), min(1.4, 0.5 * f), Floating(0.5)] for f in fl.tolist()]
            pn = Split("Panes", cols, axis="y").set_value(pgcad.PerShape(sizes)).apply()
            panes = pn.of_type(T.FACE).labeled(Operation="Panes", SplitIndex=1)
            res = Opening("Windows", panes).set_value(0.2).apply()
            final, windows = res.of_type(T.SHELL), len(panes)
        out["s"] = time.perf_counter() - t0
        out["cpu"] = time.process_time() - c0
        out["buildings"] = float(len(final))
        out["closed_of_200"] = float(
            sum(shell_defect(m, int(i)) is None for i in final.indices[:200])
        )
        out["windows"] = float(windows)
        out["faces"] = float(m.count(T.FACE) - faces0)
        out["faces_per_building"] = float(np.mean([len(x.faces) for x in final[:50]]))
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
    """``pgcad city --demo --lod N``: wall time, CPU time (user + system, the process and
    the one its Table 1 rows run in) and the peak RSS of each of the two (the CLI runs
    under a wrapper that prints them, so earlier children do not count)."""
    wrapper = (
        "import resource, runpy, sys\n"
        "try:\n    runpy.run_module('pgcad.cli', run_name='__main__')\n"
        "finally:\n"
        "    print('PEAK_RSS_KB', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, "
        "resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, file=sys.stderr)\n"
    )
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-c", wrapper, "city", "--demo", "--lod", str(lod), "-o",
               f"{tmp}/h.glb", "--no-png", "--quiet"]  # fmt: skip
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        out = subprocess.run(cmd, capture_output=True, text=True)
        dt = time.perf_counter() - t0
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode:
        raise SystemExit(f"pgcad city --demo --lod {lod} failed:\n{out.stderr[-3000:]}")
    kb = [ln.split()[1:] for ln in out.stderr.splitlines() if ln.startswith("PEAK_RSS_KB")][-1]
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return {"s": dt, "cpu": cpu, "rss": float(kb[0]) / 1024.0, "rows_rss": float(kb[1]) / 1024.0}


def _prt(ms: float) -> str:
    """The ratio of PRT's 180-300 ms per building to ``ms``."""
    return f"{180 / ms:.0f}-{300 / ms:.0f}x"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, nargs="*", default=[1000, 10000])
    ap.add_argument("--chain", type=int, nargs="*", default=[1000])
    ap.add_argument("--lod3", type=int, nargs="*", default=[1000, 10000])
    ap.add_argument("--no-cli", action="store_true", help="skip pgcad city --demo")
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:  # one measurement, printed as JSON
        kind, n = args.child[0], int(args.child[1])
        if kind in ("bulk", "chain"):
            r = facades(n, kind)
        else:
            r = city_recipe(n, int(kind[-1]))
        r["rss"] = peak_rss_mb()
        print(json.dumps(r))
        return
    w = (8, 10, 8, 9, 11, 10, 12, 11, 10, 9)
    print("Part 1: facades (floors, window tiles, recessed windows), one closed shell each")
    print(row("n", "op", "s", "CPU s", "ms/bldg", "faces/bldg", "faces/s", "vs extrude",
              "vs PRT", "RSS MiB", widths=w))  # fmt: skip
    bulk: dict[int, dict[str, float]] = {}
    for kind, counts in (("bulk", args.n), ("chain", args.chain)):
        for n in (c for c in counts if c > 0):
            r = _child(["--child", kind, str(n)])
            ms = 1000 * r["cpu"] / n
            if kind == "bulk":
                bulk[n] = r
            print(row(n, "Facade" if kind == "bulk" else "chain", f"{r['s']:.3f}",
                      f"{r['cpu']:.3f}", f"{ms:.3f}", f"{r['faces'] / n:.0f}",
                      f"{r['faces'] / r['cpu']:,.0f}", f"{r['cpu'] / r['extrude']:.0f}x",
                      _prt(ms), f"{r['rss']:.0f}", widths=w))  # fmt: skip
            print(f"   {int(r['buildings'])} buildings rebuilt ({int(r['closed_of_200'])} of "
                  f"the first 200 checked closed edge by edge), {int(r['windows'])} windows"
                  + (f"; Facade {r['cpu'] / bulk[n]['cpu']:.0f}x faster (CPU)"
                     if kind == "chain" and n in bulk else ""))  # fmt: skip
    if args.lod3:
        w2 = (8, 10, 10, 10, 10, 12, 10, 10, 10)
        print()
        print("Part 2: the LoD3 city recipe on terraced streets (CPU time; the machine is shared)")
        print(row("n", "LoD2 s", "LoD3 s", "ratio", "LoD3 ms/b", "faces/s", "vs PRT",
                  "RSS2 MiB", "RSS3 MiB", widths=w2))  # fmt: skip
    for n in (c for c in args.lod3 if c > 0):
        r2 = _child(["--child", "lod2", str(n)])
        r3 = _child(["--child", "lod3", str(n)])
        nb = max(r3["buildings"], 1.0)
        ms = 1000 * r3["cpu"] / nb
        print(row(n, f"{r2['cpu']:.2f}", f"{r3['cpu']:.2f}", f"{r3['cpu'] / r2['cpu']:.0f}x",
                  f"{ms:.2f}", f"{r3['faces'] / r3['cpu']:,.0f}", _prt(ms),
                  f"{r2['rss']:.0f}", f"{r3['rss']:.0f}", widths=w2))  # fmt: skip
        steps = r3["steps"]
        assert isinstance(steps, dict)
        top = sorted(steps.items(), key=lambda kv: -kv[1])[:5]
        print(
            f"   wall time LoD3 {r3['s']:.2f} s; {int(nb)} buildings "
            f"({int(r3['closed_of_200'])} of the first 200 closed), "
            f"{r3['faces'] / nb:.0f} faces each; target 0.5 ms per building "
            f"({ms / 0.5:.1f}x off); slowest steps (wall): "
            + ", ".join(f"{k} {v:.2f} s" for k, v in top)
        )
    if not args.no_cli:
        c2, c3 = cli_demo(2), cli_demo(3)
        print()
        for name, c in (
            ("Part 3: pgcad city --demo --lod 2", c2),
            ("        pgcad city --demo --lod 3", c3),
        ):
            print(
                f"{name}: {c['s']:.2f} s wall, {c['cpu']:.2f} s CPU, peak RSS {c['rss']:.0f} MiB "
                f"(the Table 1 rows' process {c['rows_rss']:.0f} MiB)"
            )
        print(f"        --lod 3 takes {c3['s'] / c2['s']:.1f}x the time of --lod 2; target <= 2 s")


if __name__ == "__main__":
    main()
