"""Export benchmark: N extruded and roofed footprints (rectangles, L, T and plus shapes, one
BuildingId each; hipped and gabled roofs in turn) written as GLB (both layouts), OBJ,
CityJSON and CityJSON Sequence (``.city.jsonl``), all from the same model.

Run: ``python benchmarks/export.py [--sizes 10000 100000] [--no-roofs] [--repeat 3]``.
Every (N, format) runs in a fresh subprocess (``--repeat``: rounds of all formats in
turn, the median CPU time's row shown), so the peak RSS printed is that of one export
(model building included). ``glb`` is the default layout (merged into one mesh above
5000 shapes), ``glb-nodes`` a node per shape. ``export_s`` is wall time,
``export_cpu_s`` the process's CPU time (the better figure on a busy machine), ``x_glb``
the CPU time over that of ``glb`` at the same N (the first format of the run is the
baseline). Targets (2-core machine): GLB export of 10^5 buildings <= 2 s; OBJ, CityJSON
and CityJSONSeq each within 2x of GLB (issue 13).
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

_SHAPES = [
    np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float),  # rectangle: 6 faces
    np.array([[0, 0], [1, 0], [1, 0.4], [0.4, 0.4], [0.4, 1], [0, 1]], dtype=float),  # L: 8
    np.array(  # T: 10 faces
        [[0.3, 0], [0.7, 0], [0.7, 0.6], [1, 0.6], [1, 1], [0, 1], [0, 0.6], [0.3, 0.6]],
        dtype=float,
    ),
    np.array(  # plus: 14 faces
        [
            [0.3, 0],
            [0.7, 0],
            [0.7, 0.3],
            [1, 0.3],
            [1, 0.7],
            [0.7, 0.7],
            [0.7, 1],
            [0.3, 1],
            [0.3, 0.7],
            [0, 0.7],
            [0, 0.3],
            [0.3, 0.3],
        ],
        dtype=float,
    ),
]


def footprints(n: int):  # type: ignore[no-untyped-def]
    """N extruded footprints on a grid, cycling through a 10 x 8 m rectangle, an L, a T and
    a plus shape (9.5 faces per building on average: 10^5 buildings are about 10^6 faces),
    heights 3..30 m; labels BuildingId ("B<i>") and Height on each footprint (inherited
    by the shell). Returns the extruded shells."""
    import pgcad
    from pgcad import FaceExtrusion, ShapeType
    from pgcad.build import faces_from_rings

    k = int(np.ceil(np.sqrt(n)))
    ij = np.stack(np.divmod(np.arange(n), k), axis=1).astype(float) * 20.0
    kind = np.arange(n) % len(_SHAPES)
    sizes = np.array([len(s) for s in _SHAPES])
    lengths = sizes[kind]
    start = np.cumsum(lengths) - lengths
    xy = np.empty((int(lengths.sum()), 2))
    size = np.array([10.0, 8.0])
    for j, shape in enumerate(_SHAPES):
        sel = np.flatnonzero(kind == j)
        corners = (ij[sel][:, None, :] + shape[None] * size).reshape(-1, 2)
        xy[(start[sel][:, None] + np.arange(len(shape))).reshape(-1)] = corners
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


def roofed(n: int):  # type: ignore[no-untyped-def]
    """:func:`footprints` with a roof shell on each top face (hipped and gabled in turn;
    the roofs inherit BuildingId): the walls' shells then the roofs' shells."""
    from pgcad import ShapeType
    from pgcad.ops.base import PerShape
    from pgcad.ops.roof import Roof, RoofConstruction

    shells = footprints(n)
    tops = shells.unfold(ShapeType.FACE).labeled(Location="Top")
    kinds = [Roof("hipped"), Roof("gabled")]
    values = PerShape([kinds[i % 2] for i in range(len(tops))])
    roofs = RoofConstruction("Roof", tops).set_value(values).apply().of_type(ShapeType.SHELL)
    return shells + roofs


def run_one(n: int, fmt: str, roofs: bool = True) -> dict:
    from _util import peak_rss_mb

    res: dict = {"n": n, "format": fmt}
    t0 = time.perf_counter()
    shells = roofed(n) if roofs else footprints(n)
    res["build_s"] = time.perf_counter() - t0
    res["faces"] = len(shells.unfold(__import__("pgcad").ShapeType.FACE))
    d = tempfile.mkdtemp()
    path = os.path.join(
        d,
        {
            "glb": "b.glb",
            "glb-nodes": "b.glb",
            "obj": "b.obj",
            "cityjson": "b.city.json",
            "cityjsonseq": "b.city.jsonl",
        }[fmt],
    )
    if fmt.startswith("cityjson"):
        try:
            import pgcad.io.cityjson  # noqa: F401
        except ImportError:
            res["skipped"] = "pgcad.io.cityjson is missing"
            return res
    from pgcad.io import write

    t0, c0 = time.perf_counter(), time.process_time()
    write(path, shells, **({"merge": False} if fmt == "glb-nodes" else {}))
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
    ap.add_argument(
        "--formats", nargs="+", default=["glb", "glb-nodes", "obj", "cityjson", "cityjsonseq"]
    )
    ap.add_argument("--no-roofs", action="store_true", help="extruded footprints only")
    ap.add_argument(
        "--repeat",
        type=int,
        default=1,
        help="rounds of every format, interleaved; the row with the median CPU time is shown",
    )
    ap.add_argument("--one", nargs=2)
    a = ap.parse_args()
    if a.one:
        print(json.dumps(run_one(int(a.one[0]), a.one[1], not a.no_roofs)))
        return
    cols = ["n", "format", "faces", "build_s", "export_s", "export_cpu_s", "x_glb", "size_mb",
            "peak_rss_mb"]  # fmt: skip
    print(" ".join(f"{c:>12}" for c in cols))
    here = os.path.dirname(os.path.abspath(__file__))
    for n in a.sizes:
        base = None
        # rounds of all formats in turn: a busy machine slows every format alike
        runs: dict[str, list[dict]] = {fmt: [] for fmt in a.formats}
        for _round in range(max(a.repeat, 1)):
            for fmt in a.formats:
                p = subprocess.run(
                    [sys.executable, os.path.abspath(__file__), "--one", str(n), fmt]
                    + (["--no-roofs"] if a.no_roofs else []),
                    capture_output=True,
                    text=True,
                    cwd=here,
                )
                if p.returncode != 0:
                    print(f"{n:>12} {fmt:>12} failed: {p.stderr.strip().splitlines()[-1:]}")
                    continue
                runs[fmt].append(json.loads(p.stdout.strip().splitlines()[-1]))
        for fmt in a.formats:
            if not runs[fmt]:
                continue
            done = sorted(runs[fmt], key=lambda r: r.get("export_cpu_s", 0.0))
            r = done[len(done) // 2]
            if "skipped" in r:
                print(f"{n:>12} {fmt:>12} skipped: {r['skipped']}")
                continue
            base = r["export_cpu_s"] if base is None else base
            r["x_glb"] = r["export_cpu_s"] / base
            print(
                " ".join(
                    f"{r[c]:>12.3f}" if isinstance(r[c], float) else f"{r[c]!s:>12}" for c in cols
                ),
                flush=True,
            )


if __name__ == "__main__":
    main()
