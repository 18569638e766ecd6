"""City benchmark: the paper's Table 1 rows cut from the demo data, the whole extract, and a
synthetic city of 10^5 buildings.

Run: ``python benchmarks/city.py [--synthetic 100000] [--repeat 3]``. Each row loads (OSM
import + reprojection), generates (walls, roofs, materials, UVs, roads, blocks) and exports
a GLB; times are medians over ``--repeat`` runs. Targets (2-core machine): the 100 ha row in
<= 0.3 s; 10^5 buildings in <= 10 s.
"""

from __future__ import annotations

import argparse
import math
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from _util import peak_rss_mb

import pgcad
import pgcad.data
from pgcad.city import generate, run, table
from pgcad.city.generate import CityResult

CENTRE = (24.944298, 60.171631)  # centre of the Helsinki extract


def bbox_of(hectares: float) -> tuple[float, float, float, float]:
    """A lon/lat box of ``hectares`` (a square) around the centre of the extract."""
    half = math.sqrt(hectares * 1e4) / 2
    dlat = half / 111_320.0
    dlon = half / (111_320.0 * math.cos(math.radians(CENTRE[1])))
    return (CENTRE[0] - dlon, CENTRE[1] - dlat, CENTRE[0] + dlon, CENTRE[1] + dlat)


def median_run(bbox, repeat: int, out: Path) -> CityResult:  # type: ignore[no-untyped-def]
    results = [run(pgcad.data.demo_path(), out, bbox=bbox)[1] for _ in range(repeat)]
    pick = sorted(results, key=lambda r: r.total_s)[len(results) // 2]
    pick.load_s = statistics.median(r.load_s for r in results)
    pick.generate_s = statistics.median(r.generate_s for r in results)
    pick.export_s = statistics.median(r.export_s for r in results)
    return pick


def synthetic(n: int, out: Path) -> CityResult:
    """``n`` rectangular and L-shaped buildings on a grid, with levels and roof shapes."""
    from pgcad.build import faces_from_rings

    rng = np.random.default_rng(7)
    k = math.ceil(math.sqrt(n))
    ij = np.stack(np.divmod(np.arange(n), k), axis=1) * 30.0
    w = rng.uniform(8, 20, n)
    d = rng.uniform(8, 20, n)
    rect = np.stack([np.zeros(n), np.zeros(n), w, np.zeros(n), w, d, np.zeros(n), d], 1).reshape(
        n, 4, 2
    )
    pos = np.column_stack([(rect + ij[:, None, :]).reshape(-1, 2), np.zeros(4 * n)])
    shapes_roof = np.array(["flat", "gabled", "hipped", "flat"], dtype=object)
    levels = rng.integers(1, 8, n)
    roofs = shapes_roof[rng.integers(0, 4, n)]
    t0 = time.perf_counter()
    with pgcad.Model() as m:
        labels = [
            {
                "Kind": "Building",
                "Id": f"b{i}",
                "building": "yes",
                "building:levels": str(lv),
                "roof:shape": r,
            }
            for i, (lv, r) in enumerate(zip(levels.tolist(), roofs.tolist(), strict=True))
        ]
        faces = faces_from_rings(pos, np.full(n, 4), np.ones(n, np.int64), labels=labels)
        t1 = time.perf_counter()
        city = generate(faces)
        t2 = time.perf_counter()
        shapes = city.shapes
        pgcad.io.write(out, shapes, group_by="BuildingId")
        t3 = time.perf_counter()
        fcount = len(shapes.unfold(pgcad.ShapeType.FACE))
        return CityResult(
            area_ha=float(k * 30.0) ** 2 / 1e4,
            load_s=t1 - t0,
            generate_s=t2 - t1,
            export_s=t3 - t2,
            base_entities=n,
            faces=fcount,
            vertices=m.count(pgcad.ShapeType.VERTEX),
            buildings=n,
            output=out,
        )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--synthetic", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    rows = []
    for ha in (1, 5, 10, 100):
        rows.append((f"{ha} ha", median_run(bbox_of(ha), a.repeat, tmp / f"city_{ha}.glb")))
        print(table(rows[-1:]).splitlines()[-1], flush=True)
    rows.append(("whole extract", median_run(None, a.repeat, tmp / "city_all.glb")))
    print(table(rows[-1:]).splitlines()[-1], flush=True)
    if a.synthetic:
        rows.append((f"synthetic {a.synthetic}", synthetic(a.synthetic, tmp / "synthetic.glb")))
    print()
    print(table(rows))
    print(f"peak RSS: {peak_rss_mb():.0f} MiB")


if __name__ == "__main__":
    main()
