"""3D Tiles export benchmark on the generated Helsinki demo, against one merged GLB.

Run: ``python benchmarks/tiles3d.py [--repeat 3] [--max-features 1000]``. Generates the demo
city once, then times (median wall and CPU seconds) the baseline GLB (one merged mesh, a
feature per building) and the tileset (a quadtree of merged GLBs plus tileset.json), and
CityJSON with the city semantics, in this process; prints the ratios to the GLB and the
peak RSS of the process.
"""

from __future__ import annotations

import argparse
import tempfile
import time
import warnings
from pathlib import Path

from _util import peak_rss_mb, row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--max-features", type=int, default=1000)
    args = ap.parse_args()

    import pgcad
    import pgcad.data
    import pgcad.io
    from pgcad.city.generate import generate
    from pgcad.io import tiles3d

    city = generate(pgcad.io.read(pgcad.data.demo_path(), crs="EPSG:32635"))
    shapes = city.shapes
    out = Path(tempfile.mkdtemp(prefix="pgcad-tiles-bench-"))
    jobs = {
        "glb (merged)": lambda: pgcad.io.write(
            out / "city.glb", shapes, group_by="BuildingId", merge=True
        ),
        "3d tiles": lambda: tiles3d.write(
            out / "tileset.json", shapes, max_features=args.max_features
        ),
        "cityjson": lambda: pgcad.io.write(out / "city.city.json", shapes),
    }
    print(f"Helsinki demo: {len(shapes)} shapes, {len(city.groups['buildings'])} building shells")
    print(row("format", "wall_s", "cpu_s", "x glb (cpu)", widths=(14, 10, 10, 12)))
    base = None
    for name, job in jobs.items():
        walls, cpus = [], []
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                job()
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
        wall, cpu = sorted(walls)[len(walls) // 2], sorted(cpus)[len(cpus) // 2]
        base = cpu if base is None else base
        print(row(name, f"{wall:.3f}", f"{cpu:.3f}", f"{cpu / base:.2f}", widths=(14, 10, 10, 12)))
    tiles = sorted((out / "tileset").glob("*.glb"))
    size = sum(t.stat().st_size for t in tiles)
    glb = (out / "city.glb").stat().st_size
    print(f"tiles: {len(tiles)}, {size / 1e6:.1f} MB (glb {glb / 1e6:.1f} MB, x{size / glb:.2f})")
    print(f"peak RSS {peak_rss_mb():.0f} MiB")


if __name__ == "__main__":
    main()
