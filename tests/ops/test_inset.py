"""Inset: inner face plus border ring, per-edge distances, growth, errors, rebuilt shells."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import GeometryError, Inset, ShapeType
from pgcad.build import faces_from_polygons

T = ShapeType


def test_inner_plus_border_is_the_face():
    poly = shapely.Polygon([(0, 0), (8, 0), (8, 5), (4, 7), (0, 5)])
    with pgcad.Model():
        f = faces_from_polygons([poly], labels={"Kind": "wall"})
        out = Inset("I", f).set_value(0.5).apply()
        inner, border = out.labeled(Location="Inner"), out.labeled(Location="Border")
        assert len(inner) == 1 and len(border) == 5
        assert inner.areas.sum() + border.areas.sum() == pytest.approx(poly.area)
        assert inner.areas[0] == pytest.approx(poly.buffer(-0.5, join_style="mitre").area)
        assert sorted(border.label_values("SideIndex").tolist()) == [0, 1, 2, 3, 4]
        assert set(out.labeled(Operation="I").label_values("Kind").tolist()) == {"wall"}
        assert np.allclose(inner.normals, f.normals)


def test_per_edge_distances_and_zero_edges():
    with pgcad.Model():
        f = faces_from_polygons([shapely.box(0, 0, 4, 3)])
        out = Inset("I", f).set_value([0.0, 0.5, 0.0, 0.5]).apply()
        e1 = f.first.edges[1].length  # edges 1 and 3 move by 0.5: the other pair shrinks
        other = 12.0 / e1
        inner = out.labeled(Location="Inner").areas[0]
        assert inner == pytest.approx(e1 * (other - 1.0))
        border = out.labeled(Location="Border")
        assert len(border) == 2 and border.areas.sum() == pytest.approx(12.0 - inner)
        assert sorted(border.label_values("SideIndex").tolist()) == [1, 3]


def test_negative_inset_grows():
    with pgcad.Model():
        f = faces_from_polygons([shapely.box(0, 0, 4, 3)])
        out = Inset("I", f).set_value(-1.0).apply()
        assert out.labeled(Location="Inner").areas[0] == pytest.approx(6 * 5)
        assert out.labeled(Location="Border").areas.sum() == pytest.approx(30 - 12)
        assert np.allclose(out.labeled(Location="Border").normals, [0, 0, 1])


def test_errors():
    with pgcad.Model():
        f = faces_from_polygons([shapely.box(0, 0, 4, 3)])
        with pytest.raises(GeometryError, match="collapses"):
            Inset("I", f).set_value(1.6).apply()
        with pytest.raises(GeometryError, match="4 edges but 2"):
            Inset("I", f).set_value([0.1, 0.2]).apply()
        with pytest.raises(GeometryError, match="mixes"):
            Inset("I", f).set_value([0.1, -0.1, 0.1, 0.1]).apply()
        h = faces_from_polygons([shapely.box(0, 0, 4, 3).difference(shapely.box(1, 1, 2, 2))])
        with pytest.raises(GeometryError, match="holes"):
            Inset("I", h).set_value(0.1).apply()


def test_inset_on_wall_rebuilds_shell():
    with pgcad.Model():
        fp = faces_from_polygons([shapely.box(0, 0, 10, 6)])
        box = pgcad.FaceExtrusion("E", fp).set_value(3.0).apply().of_type(T.SHELL)
        walls = box.unfold(T.FACE).labeled(Location="Side")
        out = Inset("I", walls).set_value(0.3).apply()
        s = out.of_type(T.SHELL)
        assert len(s) == 1 and s.first.is_closed
        assert s.first.volume == pytest.approx(180.0)
        # a negative inset does not tile the wall: no shell
        grown = Inset("G", walls).set_value(-0.3).apply()
        assert len(grown.of_type(T.SHELL)) == 0


def test_setback_on_street_edges_of_a_footprint_in_a_shell():
    from pgcad import F, Setback

    with pgcad.Model():
        fp = faces_from_polygons([shapely.box(0, 0, 10, 8)])
        box = pgcad.FaceExtrusion("E", fp).set_value(6.0).apply().of_type(T.SHELL)
        top = box.unfold(T.FACE).labeled(Location="Top")
        out = Setback("SB", top).on(F.centroid.y < 0.5).set_value(2.0).apply()
        strip = out.labeled(Location="Setback")
        rest = out.labeled(Location="Remainder")
        assert strip.areas.tolist() == pytest.approx([20.0])
        assert rest.areas.tolist() == pytest.approx([60.0])
        s = out.of_type(T.SHELL).first
        assert s.is_closed and s.volume == pytest.approx(480.0)
        # all edges by default: a 1 m ring
        ring = Setback("All", top).set_value(1.0).apply().labeled(Location="Setback")
        assert len(ring) == 4 and ring.areas.sum() == pytest.approx(80 - 48)
        with pytest.raises(GeometryError, match=">= 0"):
            Setback("N", top).set_value(-1.0).apply()


def test_setback_with_no_edge_selected_is_a_no_op_on_a_closed_shell():
    """A face none of whose edges meets the condition is left unchanged (it used to build
    zero-width strips and fail the shell rebuild)."""
    import shapely

    from pgcad import Setback, ShapeType
    from pgcad.build import faces_from_polygons

    with pgcad.Model():
        fp = faces_from_polygons([shapely.box(0, 0, 12, 8), shapely.box(20, 0, 30, 8)])
        b = pgcad.FaceExtrusion("M", fp).set_value(6.0).apply().of_type(ShapeType.SHELL)
        tops = b.unfold(ShapeType.FACE).labeled(Location="Top")
        out = Setback("B", tops).set_value(2.0).on(lambda e: False).apply()
        assert len(out) == 2 and not len(out.labeled(Location="Setback"))
        # only the first box's front edge (y = 0, x < 12) moves
        out = (
            Setback("B", tops)
            .set_value(2.0)
            .on(lambda e: e.centroid[1] < 0.1 and e.centroid[0] < 12)
            .apply()
        )
        shells = out.of_type(ShapeType.SHELL)
        assert len(shells) == 1 and shells.first.is_closed
        assert shells.first.volume == pytest.approx(12 * 8 * 6)
        assert float(out.labeled(Location="Setback").areas.sum()) == pytest.approx(24.0)
