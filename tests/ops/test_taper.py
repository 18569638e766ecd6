"""Taper: pyramids and hips, closed and outward, labels, refused faces."""

from __future__ import annotations

import pytest
import shapely

import pgcad
from pgcad import GeometryError, ShapeType, Taper
from pgcad.build import faces_from_polygons

T = ShapeType


def test_pyramid_on_a_polygon():
    poly = shapely.Polygon([(0, 0), (6, 0), (7, 4), (3, 7), (-1, 4)])
    with pgcad.Model():
        f = faces_from_polygons([poly], labels={"Kind": "tower"})
        out = Taper("T", f).set_value(5.0).apply()
        s = out.of_type(T.SHELL).first
        assert s.is_closed
        assert s.volume == pytest.approx(poly.area * 5.0 / 3.0)
        sides = s.faces.labeled(Location="Side")
        assert len(sides) == 5 and sorted(sides.label_values("SideIndex").tolist()) == list(
            range(5)
        )
        assert set(s.faces.label_values("Kind").tolist()) == {"tower"}
        assert (sides.normals[:, 2] > 0).all()


def test_ridge_on_an_elongated_rectangle():
    with pgcad.Model():
        f = faces_from_polygons([shapely.box(0, 0, 10, 4)])
        s = Taper("T", f).set_value(2.0).apply().of_type(T.SHELL).first
        assert s.is_closed
        L, W, h = 10.0, 4.0, 2.0
        assert s.volume == pytest.approx(W * h / 6 * (3 * L - W))
        sides = s.faces.labeled(Location="Side")
        assert sorted(len(x.vertices) for x in sides) == [3, 3, 4, 4]
        assert s.faces.positions[:, 2].max() == pytest.approx(2.0)


def test_refused_faces():
    with pgcad.Model():
        f = faces_from_polygons([shapely.box(0, 0, 4, 4)])
        with pytest.raises(GeometryError, match="> 0"):
            Taper("T", f).set_value(0.0).apply()
        holed = faces_from_polygons([shapely.box(0, 0, 4, 4).difference(shapely.box(1, 1, 2, 2))])
        with pytest.raises(GeometryError, match="holes"):
            Taper("T", holed).set_value(1.0).apply()
        u = shapely.Polygon([(0, 0), (10, 0), (10, 10), (9, 10), (9, 1), (1, 1), (1, 10), (0, 10)])
        with pytest.raises(GeometryError, match="star-shaped"):
            Taper("T", faces_from_polygons([u])).set_value(1.0).apply()
