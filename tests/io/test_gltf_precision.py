"""Reading glTF back keeps the faces that are valid at the file's (float32) precision.

Positions in glTF are float32: a small face far from the origin comes back rounded by
about ``6e-8`` of its coordinates, far more than the builders' planarity tolerance for a
face of its size. The reader knows that rounding and checks its faces against it; a
merged polygon refused where coplanar pieces meet at T-junctions is rebuilt.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pgcad
import pgcad.io
from pgcad import ShapeType
from pgcad.build import faces_from_rings
from pgcad.io.gltf import write
from pgcad.validation_batch import validate_rings


def frames(x0: float, n: int = 5) -> np.ndarray:
    """``n`` window frames (a 1.2 x 1.5 m rectangle with an 8 cm border) in tilted
    vertical planes, starting at ``x0``."""
    out = []
    for i in range(n):
        o = np.array([x0 + 7.0 * i, 0.0, 3.0 + i])
        a = 0.3 + 0.1 * i
        u, w = np.array([np.cos(a), np.sin(a), 0.0]), np.array([0.0, 0.0, 1.0])
        out += [o, o + 1.2 * u, o + 1.2 * u + 1.5 * w, o + 1.5 * w]
        out += [o + 0.08 * (u + w), o + 1.12 * u + 0.08 * w, o + 1.12 * u + 1.42 * w,
                o + 0.08 * u + 1.42 * w]  # fmt: skip
    return np.array(out)


@pytest.mark.parametrize(("x0", "center"), [(300.0, False), (3000.0, False), (3000.0, True)])
def test_holed_faces_far_from_origin_round_trip(tmp_path: Path, x0: float, center: bool) -> None:
    """Each frame comes back as one holed face of the same area (refused before: "not
    planar", its corners 1e-5 off a plane the builders held to 1e-7)."""
    m = pgcad.Model()
    fs = faces_from_rings(frames(x0), [4] * 10, [2] * 5, model=m)
    p = write(tmp_path / "f.glb", fs, center=center)
    back = pgcad.io.read(p)
    rep = back.model.meta["import_report"]
    faces = back.unfold(ShapeType.FACE)
    assert rep.n_skipped == 0, rep.summary()
    assert len(faces) == 5
    assert faces.areas.sum() == pytest.approx(fs.areas.sum(), rel=1e-4)
    assert all(len(list(f.wires)) == 2 for f in faces)


def test_far_out_faces_are_not_slivers(tmp_path: Path) -> None:
    """At x = 385000 (2 cm float32 steps) no triangle is taken for a sliver of the scene
    (all were: the degenerate test was relative to the scene's coordinates) and the area
    comes back to within the rounding."""
    m = pgcad.Model()
    fs = faces_from_rings(frames(385000.0), [4] * 10, [2] * 5, model=m)
    p = write(tmp_path / "f.glb", fs, center=False)
    back = pgcad.io.read(p)
    faces = back.unfold(ShapeType.FACE)
    assert back.model.meta["import_report"].n_skipped == 0
    assert faces.areas.sum() == pytest.approx(fs.areas.sum(), rel=1e-2)


def test_precision_only_where_given() -> None:
    """Exact (float64) input keeps the kernel's own tolerance: a face 2e-6 off its plane
    is refused without a precision, accepted with one covering it."""
    bent = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 2e-6]], float)
    assert 0 in validate_rings(bent, [4], [1]).reasons
    assert not validate_rings(bent, [4], [1], precision=[1e-6]).reasons
    assert 0 in validate_rings(bent, [4], [1], precision=[1e-8]).reasons
    with pytest.raises(pgcad.GeometryError):
        faces_from_rings(bent, [4], [1], model=pgcad.Model())


def test_t_junction_polygon_rebuilt(tmp_path: Path) -> None:
    """A wall of a band below a row of tiles (T-junctions along their seam), written
    merged: it comes back as one face with its four holes."""
    m = pgcad.Model()
    band = [[0, 0, 0], [4, 0, 0], [4, 0, 1], [0, 0, 1]]
    tiles = [[[i, 0, 1], [i + 1, 0, 1], [i + 1, 0, 2], [i, 0, 2]] for i in range(4)]
    hole_tiles = [[[i + 0.2, 0, 1.2], [i + 0.8, 0, 1.2], [i + 0.8, 0, 1.8], [i + 0.2, 0, 1.8]]
                  for i in range(4)]  # fmt: skip
    pts = np.array(band + [c for t, h in zip(tiles, hole_tiles, strict=True) for c in t + h], float)
    fs = faces_from_rings(pts, [4] * 9, [1, 2, 2, 2, 2], model=m)
    with m:
        shell = pgcad.Compound(list(fs))
    p = write(tmp_path / "w.glb", pgcad.ShapeList([shell]))
    back = pgcad.io.read(p)
    rep = back.model.meta["import_report"]
    faces = back.unfold(ShapeType.FACE)
    assert rep.n_skipped == 0, rep.summary()
    assert faces.areas.sum() == pytest.approx(fs.areas.sum())
    assert len(faces) == 1 and len(list(faces[0].wires)) == 5
