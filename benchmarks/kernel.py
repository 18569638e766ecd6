"""Kernel benchmark.

Run: ``python benchmarks/kernel.py [--max 1000000]`` for the bulk part: extrusion, label
selection and triangulation of N unit squares, with the time of each step and the peak
RSS of the process (each N runs in a fresh subprocess so RSS is per size). Targets
(2-core machine): 10^6 faces extruded with expression values and all labels <= 3 s and
<= 2.5 GB peak; the label selection over the resulting edges <= 1 s; triangulation of
10^6 faces <= 1 s.

``python benchmarks/kernel.py --part per-shape|labels|end-to-end|import|all`` runs the
per-shape parts (issue 9), each against its baseline in the same run:

* ``per-shape``: a vertex, a 6-corner face (convex and L-shaped) and a face with a hole
  built one at a time from their vertices (validation included), against shapely's
  per-object construction plus ``is_valid``. Target: ratio <= 1. Timings are the best
  of many short interleaved trials (the machine is shared).
* ``labels``: per-shape ``add_label`` and ``labels.get`` at 10^3, 10^4 and 10^5 shapes,
  also on shapes made by an operation from per-shape-labelled inputs (target: constant
  per-call cost whatever the model size).
* ``end-to-end``: 2x10^4 footprints built the paper's way (Vertex -> Wire -> Face, one
  label per face), extruded with ``F.normal * F.label("height")``, side faces selected,
  against its bulk twin (``faces_from_rings`` with per-face labels).
* ``import``: ``import pgcad`` against ``import numpy, shapely`` (target < 0.3 s).
* ``instructions``: the per-shape faces again, counted in CPU instructions under
  valgrind's callgrind (deterministic, whatever else the machine runs): each case runs
  N times in a fresh interpreter, minus the same interpreter running no case.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time

import numpy as np
from _util import peak_rss_mb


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


def _interleaved(fns: dict, n: int = 200, trials: int = 25) -> dict:
    """Best per-call time (us) of each function over interleaved trials of ``n`` calls."""
    best = {k: float("inf") for k in fns}
    for _ in range(trials):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            best[k] = min(best[k], (time.perf_counter() - t0) / n * 1e6)
    return best


#: The per-shape rings (plain floats), shared by the timed and the counted parts.
RINGS = {
    "HEX": [
        (10 * math.cos(k * math.pi / 3) + 3, 10 * math.sin(k * math.pi / 3) + 1) for k in range(6)
    ],
    "LSHAPE": [(0.0, 0.0), (10.0, 0.0), (10.0, 4.0), (4.0, 4.0), (4.0, 9.0), (0.0, 9.0)],
    "OUTER": [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)],
    "HOLE": [(4.0, 4.0), (6.0, 4.0), (6.0, 6.0), (4.0, 6.0)],
}


def per_shape() -> None:
    import shapely

    import pgcad
    from pgcad import Face, Vertex, Wire

    hexagon, lshape, outer, hole = (RINGS[k] for k in ("HEX", "LSHAPE", "OUTER", "HOLE"))

    def face(ring):  # type: ignore[no-untyped-def]
        return lambda: Face(Wire([Vertex(x, y, 0.0) for x, y in ring], closed=True))

    def holed() -> None:
        Face(
            Wire([Vertex(x, y, 0.0) for x, y in outer], closed=True),
            [Wire([Vertex(x, y, 0.0) for x, y in hole], closed=True)],
        )

    import trimesh

    with pgcad.Model():
        base = Face(Wire([Vertex(x, y, 0.0) for x, y in outer], closed=True))
        box = list(pgcad.FaceExtrusion("E", [base]).set_value(1.0).apply().first.faces)
        tm = trimesh.creation.box()
        tv, tf = tm.vertices.copy(), tm.faces.copy()
        labelled = [Face(Wire([Vertex(x, y, 0.0) for x, y in outer], closed=True))]
        labelled[0].add_label(height=3.0)
        t = _interleaved(
            {
                "edge": lambda: pgcad.Edge(Vertex(0.0, 0.0, 0.0), Vertex(1.0, 2.0, 3.0)),
                "shapely_linestring": lambda: shapely.LineString([(0, 0, 0), (1, 2, 3)]).is_valid,
                "shell_of_box": lambda: pgcad.Shell(box).is_closed,
                "trimesh_box": lambda: trimesh.Trimesh(tv, tf, process=False).is_watertight,
                "add_label": lambda: base.add_label(height=3.0),
                "labels_get": lambda: labelled[0].labels.get("height"),
                "vertex": lambda: Vertex(1.0, 2.0, 3.0),
                "shapely_point": lambda: shapely.Point(1.0, 2.0, 3.0).is_valid,
                "face_hexagon": face(hexagon),
                "shapely_hexagon": lambda: shapely.Polygon(hexagon).is_valid,
                "face_lshape": face(lshape),
                "shapely_lshape": lambda: shapely.Polygon(lshape).is_valid,
                "face_with_hole": holed,
                "shapely_with_hole": lambda: shapely.Polygon(outer, [hole]).is_valid,
            }
        )
    print("per-shape construction, best of interleaved trials (us per object)")
    for ours, theirs in (
        ("vertex", "shapely_point"),
        ("face_hexagon", "shapely_hexagon"),
        ("face_lshape", "shapely_lshape"),
        ("face_with_hole", "shapely_with_hole"),
        ("edge", "shapely_linestring"),
        ("shell_of_box", "trimesh_box"),
        ("add_label", "shapely_hexagon"),
        ("labels_get", "shapely_hexagon"),
    ):
        print(
            f"  {ours:<16} {t[ours]:9.1f}   {theirs:<18} {t[theirs]:9.1f}"
            f"   ratio {t[ours] / t[theirs]:5.2f}"
        )


def labels_part() -> None:
    from pgcad import FaceExtrusion, ShapeType

    print("per-shape labels (us per call)")
    print(f"  {'n':>7} {'add_label':>10} {'get':>8} {'get_derived':>12}")
    for n in (10**3, 10**4, 10**5):
        faces = unit_squares(n)
        shapes = list(faces)
        t0 = time.perf_counter()
        for i, f in enumerate(shapes):
            f.add_label(height=float(i % 7 + 1))
        add = (time.perf_counter() - t0) / n * 1e6
        sample = shapes[:: max(1, n // 2000)]
        t0 = time.perf_counter()
        for f in sample:
            f.labels.get("height")
        get = (time.perf_counter() - t0) / len(sample) * 1e6
        shells = FaceExtrusion("E", faces).set_value(1.0).apply().of_type(ShapeType.SHELL)
        derived = list(shells)[:: max(1, n // 500)]
        t0 = time.perf_counter()
        for s_ in derived:
            s_.labels.get("height")
        get_d = (time.perf_counter() - t0) / len(derived) * 1e6
        print(f"  {n:>7} {add:>10.1f} {get:>8.1f} {get_d:>12.1f}")


def _footprints(n: int) -> list[list[tuple[float, float]]]:
    """Rectangles and L-shapes on a grid (4 and 6 corners)."""
    rng = np.random.default_rng(7)
    k = int(np.ceil(np.sqrt(n)))
    out = []
    for i in range(n):
        x0, y0 = (i % k) * 30.0, (i // k) * 30.0
        w, d = rng.uniform(8, 20, 2).tolist()
        if i % 3 == 0:
            c, e = w / 2, d / 2
            out.append(
                [
                    (x0, y0),
                    (x0 + w, y0),
                    (x0 + w, y0 + e),
                    (x0 + c, y0 + e),
                    (x0 + c, y0 + d),
                    (x0, y0 + d),
                ]
            )
        else:
            out.append([(x0, y0), (x0 + w, y0), (x0 + w, y0 + d), (x0, y0 + d)])
    return out


def end_to_end(n: int = 20_000) -> None:
    import pgcad
    from pgcad import F, Face, FaceExtrusion, ShapeType, Vertex, Wire
    from pgcad.build import faces_from_rings

    rings = _footprints(n)
    heights = [float(3 + i % 10) for i in range(n)]
    expected = sum(
        abs(
            0.5
            * sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(r, r[1:] + r[:1], strict=True))
        )
        * h
        for r, h in zip(rings, heights, strict=True)
    )
    value = F.normal * F.label("height")
    note = ""

    def run(build):  # type: ignore[no-untyped-def]
        nonlocal value, note
        with pgcad.Model():
            t0 = time.perf_counter()
            faces = build()
            t1 = time.perf_counter()
            try:
                out = FaceExtrusion("E", faces).set_value(value).apply()
                vol = float(out.of_type(ShapeType.SHELL).volumes.sum())
                if not np.isclose(vol, expected, rtol=1e-9):
                    raise ValueError(f"volume {vol:.6g} != {expected:.6g}")
            except Exception as e:  # F broadcasting is another helper's work in progress
                note = f'F.normal * F.label("height") failed ({e}); used F.label("height")'
                value = F.label("height")
                out = FaceExtrusion("E", faces).set_value(value).apply()
            t2 = time.perf_counter()
            side = out.unfold(ShapeType.FACE).labeled(Location="Side")
            t3 = time.perf_counter()
            return t1 - t0, t2 - t1, t3 - t2, len(side)

    def paper():  # type: ignore[no-untyped-def]
        faces = []
        for r, h in zip(rings, heights, strict=True):
            f = Face(Wire([Vertex(x, y, 0.0) for x, y in r], closed=True))
            f.add_label(height=h)
            faces.append(f)
        return pgcad.ShapeList(faces)

    def bulk():  # type: ignore[no-untyped-def]
        pos = np.array([(x, y, 0.0) for r in rings for x, y in r])
        return faces_from_rings(
            pos, [len(r) for r in rings], np.ones(n, int), labels=[{"height": h} for h in heights]
        )

    b = run(bulk)
    p = run(paper)
    print(f"end to end, {n} footprints (s): build, extrude, select side faces, total")
    for name, r in (("paper's way", p), ("bulk twin", b)):
        print(f"  {name:<12} {r[0]:8.3f} {r[1]:8.3f} {r[2]:8.3f} {sum(r[:3]):8.3f}  sides={r[3]}")
    print(f"  ratio paper/bulk {sum(p[:3]) / sum(b[:3]):.2f}")
    if note:
        print(f"  note: {note}")


def import_time() -> None:
    def t(code: str) -> float:
        out = subprocess.run(
            [
                sys.executable,
                "-c",
                f"import time; t=time.perf_counter(); {code}; print(time.perf_counter()-t)",
            ],
            capture_output=True,
            text=True,
            check=True,
        )
        return float(out.stdout)

    base = min(t("import numpy, shapely") for _ in range(3))
    ours = min(t("import pgcad") for _ in range(3))
    print(f"import pgcad {ours:.3f} s, import numpy+shapely {base:.3f} s, ratio {ours / base:.2f}")


_CASES = {
    "face_hexagon": "Face(Wire([Vertex(x, y, 0.0) for x, y in HEX], closed=True))",
    "shapely_hexagon": "shapely.Polygon(HEX).is_valid",
    "face_lshape": "Face(Wire([Vertex(x, y, 0.0) for x, y in LSHAPE], closed=True))",
    "shapely_lshape": "shapely.Polygon(LSHAPE).is_valid",
    "face_with_hole": (
        "Face(Wire([Vertex(x, y, 0.0) for x, y in OUTER], closed=True),"
        " [Wire([Vertex(x, y, 0.0) for x, y in HOLE], closed=True)])"
    ),
    "shapely_with_hole": "shapely.Polygon(OUTER, [HOLE]).is_valid",
}

_SETUP = """
import sys, shapely, pgcad
from pgcad import Face, Vertex, Wire
{rings}
with pgcad.Model():
    for _ in range(int(sys.argv[1])):
        {case}
"""


def instructions(n: int = 3000) -> None:
    import re
    import shutil

    if shutil.which("valgrind") is None:
        print("instructions: skipped (valgrind is not installed)")
        return

    rings = "\n".join(f"{name} = {ring!r}" for name, ring in RINGS.items())

    def count(case: str, k: int) -> int:
        out = subprocess.run(
            ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", sys.executable,
             "-c", _SETUP.format(case=case, rings=rings), str(k)],
            capture_output=True, text=True, check=True,
        )  # fmt: skip
        return int(re.search(r"Collected : (\d+)", out.stderr).group(1))  # type: ignore[union-attr]

    base = count("pass", n)
    per = {name: (count(code, n) - base) / n for name, code in _CASES.items()}
    print(f"per-shape construction in CPU instructions per object (callgrind, n={n})")
    for ours, theirs in zip(list(per)[::2], list(per)[1::2], strict=True):
        print(f"  {ours:<16} {per[ours]:9.0f}   {theirs:<18} {per[theirs]:9.0f}"
              f"   ratio {per[ours] / per[theirs]:5.2f}")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--max", type=int, default=10**6)
    ap.add_argument("--one", nargs=2)
    ap.add_argument(
        "--part",
        choices=["bulk", "per-shape", "labels", "end-to-end", "import", "instructions", "all"],
        default="bulk",
    )
    a = ap.parse_args()
    parts = {
        "per-shape": per_shape,
        "labels": labels_part,
        "end-to-end": end_to_end,
        "import": import_time,
        "instructions": instructions,
    }
    if a.part != "bulk":
        for name, fn in parts.items():
            if a.part in (name, "all"):
                fn()
        if a.part != "all":
            print(f"peak RSS {peak_rss_mb():.0f} MiB")
            return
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
