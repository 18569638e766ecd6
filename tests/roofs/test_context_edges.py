"""The footprint edges of roof context read from the model's rings
(:func:`pgcad.roofs.context.outer_edges`): the same numbers shapely gives for the faces'
polygons, bitwise."""

from __future__ import annotations

import numpy as np
import shapely

import pgcad
from pgcad.build import faces_from_polygons, faces_from_rings
from pgcad.roofs.context import outer_edges
from pgcad.spatial import geometries


def _shapely_edges(m, faces):
    polys = geometries(m, int(pgcad.ShapeType.FACE), faces)
    ext = shapely.get_exterior_ring(polys)
    xy, pid = shapely.get_coordinates(ext, return_index=True)
    same = pid[1:] == pid[:-1]
    return xy[:-1][same], xy[1:][same], pid[:-1][same], shapely.is_ccw(ext), shapely.area(polys)


def test_outer_edges_are_shapelys_bitwise():
    rng = np.random.default_rng(5)
    polys = []
    for i in range(300):
        c = rng.uniform(-3000, 3000, 2)
        p = shapely.Point(c).buffer(rng.uniform(2, 30), quad_segs=int(rng.integers(1, 6)))
        if i % 3 == 0:  # a courtyard
            p = p.difference(shapely.Point(c).buffer(1.0, quad_segs=2))
        if i % 5 == 0:
            p = shapely.affinity.rotate(p, rng.uniform(0, 360))
        polys.append(p)
    fs = faces_from_polygons(polys, rng.uniform(0, 20, len(polys)), model=pgcad.Model())
    got = outer_edges(fs.model, fs.indices)
    want = _shapely_edges(fs.model, fs.indices)
    for g, w in zip(got, want, strict=True):
        assert g.shape == w.shape and g.dtype == w.dtype
        assert np.array_equal(g, w)


def test_outer_edges_clockwise_ring():
    cw = np.array([[0, 0, 0], [0, 2, 0], [4, 2, 0], [4, 0, 0]], float)
    fs = faces_from_rings(np.vstack([cw, cw[::-1] + 10]), [4, 4], [1, 1], model=pgcad.Model())
    got, want = outer_edges(fs.model, fs.indices), _shapely_edges(fs.model, fs.indices)
    assert got[3].tolist() == want[3].tolist() == [False, True]
    assert got[4].tolist() == want[4].tolist() == [8.0, 8.0]


def test_outer_edges_unsure_rings_ask_geos(monkeypatch):
    # every ring "unsure": the orientations come from GEOS's own rule, the same
    import pgcad.roofs.context as context

    monkeypatch.setattr(context, "UNSURE_AREA", np.inf)
    asked = []
    is_ccw = shapely.is_ccw
    monkeypatch.setattr(context.shapely, "is_ccw", lambda r: asked.append(len(r)) or is_ccw(r))
    cw = np.array([[0, 0, 0], [0, 2, 0], [4, 2, 0], [4, 0, 0]], float)
    fs = faces_from_rings(np.vstack([cw, cw[::-1] + 10]), [4, 4], [1, 1], model=pgcad.Model())
    got = outer_edges(fs.model, fs.indices)
    assert asked == [2] and got[3].tolist() == [False, True]
