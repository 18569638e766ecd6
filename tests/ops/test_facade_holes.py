"""Facade(holes=True): each wall one face with its windows as holes, against the pieces."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import Facade, FacadeLayout, ShapeType
from pgcad.build import faces_from_polygons
from pgcad.geometry import shell_defect

T = ShapeType


def _run(polys, heights, holes, **layout):
    m = pgcad.Model()
    with m:
        fp = faces_from_polygons(polys, model=m)
        body = pgcad.FaceExtrusion("E", fp).set_value(pgcad.PerShape(list(heights))).apply()
        shells = body.of_type(T.SHELL)
        walls = shells.unfold(T.FACE).labeled(Location="Side")
        n = len(walls)
        vals = {k: (v(n) if callable(v) else v) for k, v in layout.items()}
        op = Facade("F", walls, verify=True, holes=holes).set_value(FacadeLayout(**vals))
        op.apply()
    return m, shells, op


def _sorted_centroids(m, faces):
    c = np.round(m.f_centroid.view()[faces.indices], 6)
    return sorted(map(tuple, c.tolist()))


@pytest.mark.parametrize("seed", range(5))
def test_holes_match_the_pieces(seed):
    rng = np.random.default_rng(seed)
    polys, heights = [], []
    for i in range(8):
        pts = rng.uniform(0, 18, (7, 2)) + np.array([40.0 * i, 0.0])
        polys.append(shapely.convex_hull(shapely.MultiPoint(pts)))
        heights.append(float(rng.uniform(2.5, 16)))
    door = rng.random(64) < 0.3
    shop = rng.random(64) < 0.3
    lay = {"ground": 3.3, "storey": 2.9, "door": lambda n: door[:n], "shop": lambda n: shop[:n]}
    m1, _s1, pieces = _run(polys, heights, False, **lay)
    m2, _s2, holed = _run(polys, heights, True, **lay)
    assert len(holed.pieces) < len(pieces.pieces)
    assert _sorted_centroids(m1, pieces.backs) == _sorted_centroids(m2, holed.backs)
    assert _sorted_centroids(m1, pieces.reveals) == _sorted_centroids(m2, holed.reveals)
    assert len(holed.rebuilt) == len(pieces.rebuilt) == 8
    for a, b in zip(pieces.rebuilt, holed.rebuilt, strict=True):
        assert shell_defect(m2, b.index) is None
        assert b.volume == pytest.approx(a.volume, rel=1e-12)
        assert b.area == pytest.approx(a.area, rel=1e-12)
    # each holed wall has the area of its pieces; its labels
    assert holed.pieces.areas.sum() == pytest.approx(pieces.pieces.areas.sum(), rel=1e-12)
    assert set(holed.pieces.label_values("Part").tolist()) == {"Wall"}
    assert np.all(np.asarray(holed.pieces.label_values("FloorCount"), dtype=float) >= 1)
    assert holed.pieces.labeled(Operation="F").indices.tolist() == holed.pieces.indices.tolist()


def test_door_is_a_notch_and_windows_are_holes():
    door = np.array([True, False, False, False])
    m, _s, op = _run([shapely.box(0, 0, 10, 8)], [7.0], True, ground=3.5, storey=3.0, door=door)
    front = op.pieces[0]
    wires = list(front.wires)
    kind = np.asarray(op.backs.label_values("Opening"), dtype=object)
    x = m.f_centroid.view()[op.backs.indices, 0]
    assert front.centroid[0] == pytest.approx(10.0)  # the wall x = 10 (8 m wide) has the door
    assert np.sum((kind == "Door") & (x > 9.6)) == 1
    assert len(wires) - 1 == np.sum((kind == "Window") & (x > 9.6)) == 2  # the holes
    assert len(wires[0].vertices) == 8  # four corners and the door's notch
    house = op.rebuilt.first
    bottom = house.faces.labeled(Location="Bottom")
    assert bottom.areas.sum() == pytest.approx(80 - 1.2 * 0.3)
    assert shell_defect(m, house.index) is None


def test_zero_sill_falls_back_to_pieces():
    m, _s, op = _run([shapely.box(0, 0, 10, 8)], [7.0], True, ground=3.5, storey=3.0, sill=0.0)
    assert {"Margin", "Lintel"} <= set(op.pieces.label_values("Part").tolist())
    assert shell_defect(m, op.rebuilt.first.index) is None
