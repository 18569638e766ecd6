"""Road surfaces as drawn rings: the same faces as through shapely polygons."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from pgcad.build import faces_from_polygons, faces_from_xy_rings, polygon_rings
from pgcad.errors import GeometryError
from pgcad.io.osm import reader
from pgcad.io.osm.roadrings import face_rings, faces_of_rings, untouched_rings
from pgcad.model import Model


def _same(a: Model, b: Model) -> None:
    assert np.array_equal(a.pos.view(), b.pos.view())
    assert np.array_equal(a.ev.view(), b.ev.view())
    assert np.array_equal(a.f_area.view(), b.f_area.view())


def _polys() -> list[shapely.Polygon]:
    rng = np.random.default_rng(3)
    out = [shapely.box(0, 0, 4, 2), shapely.box(0, 0, 4, 4).difference(shapely.box(1, 1, 2, 2))]
    out.append(shapely.Polygon([(0, 0), (0, 3), (3, 3), (3, 0)]))  # clockwise
    for _ in range(20):
        c = rng.uniform(0, 100, 2)
        out.append(shapely.Point(*c).buffer(rng.uniform(1, 5), quad_segs=3))
    return out


def test_xy_rings_build_the_polygons_faces() -> None:
    polys = np.array(_polys(), dtype=object)
    xy, n, idx = polygon_rings(polys)
    with Model() as a:
        faces_from_polygons(polys)
    with Model() as b:
        faces_from_xy_rings(xy, n, idx, len(polys))
    _same(a, b)


def test_xy_rings_refuse_as_the_polygons() -> None:
    bow = shapely.Polygon([(0, 0), (2, 2), (2, 0), (0, 2)])
    polys = np.array([shapely.box(0, 0, 1, 1), bow], dtype=object)
    xy, n, idx = polygon_rings(polys)
    with pytest.raises(GeometryError) as e1:
        faces_from_polygons(polys, model=Model())
    with pytest.raises(GeometryError) as e2:
        faces_from_xy_rings(xy, n, idx, 2, model=Model())
    assert str(e1.value) == str(e2.value)


def test_face_rings_mix_polygons_and_drawn_rings() -> None:
    polys = np.array(_polys(), dtype=object)
    at = np.array([0, 3, 4, len(polys) - 1])
    dxy, dn, _ = polygon_rings(polys[at])
    mixed = polys.copy()
    mixed[at] = None
    rings = face_rings(mixed, at, dxy, dn)
    ok = np.zeros(len(polys), bool)
    with Model() as a:
        faces_from_polygons(polys[2:9])
    with Model() as b:
        faces_of_rings(rings, ok, b, 2, 9)
    _same(a, b)
    assert rings[3][-1] == len(rings[1]) and rings[4][-1] == len(rings[0])


def test_untouched_rings_leave_out_what_the_cleaning_may_change() -> None:
    sq = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]], float)
    rep = np.array([[0, 0], [2, 0], [2, 2], [2, 2 + 1e-7], [0, 2], [0, 0]], float)
    got = untouched_rings(np.vstack([sq, sq * 0.2, rep]), np.array([5, 5, 6]))
    assert got.tolist() == [True, False, False]


def test_road_surfaces_as_rings_are_the_polygons() -> None:
    rng = np.random.default_rng(5)
    lines = np.array(
        [shapely.LineString(rng.uniform(0, 200, (4, 2))) for _ in range(40)]
        + [shapely.LineString([(0, 0), (1e-3, 0)])],
        dtype=object,
    )
    widths = np.full(len(lines), 6.0)
    ids = [f"way/{i}" for i in range(len(lines))]
    polys, src, ok = reader._road_surfaces(lines, widths, ids)
    p2, s2, ok2, at, dxy, dn = reader._road_surfaces(lines, widths, ids, rings=True)
    assert np.array_equal(src, s2) and np.array_equal(ok, ok2)
    assert all(p2[i] is None for i in at)
    back = p2.copy()
    off = np.r_[0, np.cumsum(dn)]
    for j, i in enumerate(at.tolist()):
        back[i] = shapely.Polygon(dxy[off[j] : off[j + 1]])
    assert shapely.equals_identical(back, polys).all()
