"""Bulk builders and scopes."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings

import pgcad
from pgcad.build import faces_from_polygons, faces_from_rings
from pgcad.testing import rectilinear_polygons, ring_area


def test_polygons_with_holes_and_labels(model):
    polys = [
        shapely.box(0, 0, 10, 10).difference(shapely.box(2, 2, 4, 4)),
        shapely.box(20, 0, 21, 3),
    ]
    fs = faces_from_polygons(polys, z=[0.0, 5.0], labels=[{"Id": "a"}, {"Id": "b"}])
    assert fs.areas.tolist() == [96.0, 3.0]
    assert fs[1].centroid.z == 5.0 and len(fs[0].holes) == 1
    assert fs.label_values("Id").tolist() == ["a", "b"]
    with pytest.raises(pgcad.GeometryError, match="polygon 0 is not a valid Polygon"):
        faces_from_polygons([shapely.Polygon([(0, 0), (2, 2), (2, 0), (0, 2)])])


def test_rings_validation(model):
    with pytest.raises(pgcad.GeometryError, match="ring with 2 corners"):
        faces_from_rings(np.zeros((2, 3)), [2], [1])
    with pytest.raises(pgcad.GeometryError, match="non-finite"):
        faces_from_rings(np.array([[0, 0, 0], [1, 0, np.nan], [0, 1, 0]]), [3], [1])
    with pytest.raises(pgcad.GeometryError, match="not planar"):
        faces_from_rings(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 1]]), [4], [1])
    assert model.count(pgcad.ShapeType.FACE) == 0


@settings(max_examples=40, deadline=None)
@given(rectilinear_polygons())
def test_face_area_matches_shoelace(ring):
    with pgcad.Model():
        f = faces_from_rings(np.column_stack([ring, np.zeros(len(ring))]), [len(ring)], [1]).first
        assert f.area == pytest.approx(ring_area(ring))
        lo, hi = ring.min(0), ring.max(0)
        sx, sy, sz = f.scope.size
        assert sz == 0 and sx * sy >= f.area - 1e-9
        # x along the first edge: axis-aligned rings have an axis-aligned scope.
        assert sorted([sx, sy]) == pytest.approx(sorted(hi - lo))


def test_scope_of_shell_and_edge(model):
    from tests.conftest import ring_wire

    f = pgcad.Face(ring_wire([[0, 0], [4, 0], [4, 2], [0, 2]]))
    shell = pgcad.FaceExtrusion("E", [f]).set_value(3.0).apply().last
    sc = shell.scope
    assert sorted(sc.size) == pytest.approx([2, 3, 4])
    e = f.edges.first
    assert e.scope.size == pytest.approx((4, 0, 0))
    assert np.allclose(sc.to_local([sc.origin])[0], 0)
