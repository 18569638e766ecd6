"""Split: pattern sizes, pieces that tile faces, labels, rebuilt watertight shells."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import Floating, GeometryError, Relative, Repeat, ShapeType, Split
from pgcad.build import faces_from_polygons
from pgcad.ops.sizes import resolve_pattern

T = ShapeType


def _box(poly=None, h=9.0):
    fp = faces_from_polygons([poly or shapely.box(0, 0, 10, 6)])
    return pgcad.FaceExtrusion("E", fp).set_value(h).apply().of_type(T.SHELL)


def test_resolve_absolute_relative_floating():
    ps = resolve_pattern([1.0, Relative(0.5), Floating(1.0)], 10.0)
    assert [(p.start, p.stop) for p in ps] == [(0.0, 1.0), (1.0, 6.0), (6.0, 10.0)]
    assert not any(p.remainder for p in ps)


def test_resolve_repeat_counts_and_indices():
    ps = resolve_pattern([Repeat([Floating(1.0), 1.2, Floating(1.0)])], 10.0)
    assert len(ps) == 3 * 3
    assert [p.repeat_index for p in ps[:4]] == [0, 0, 0, 1]
    assert [p.pattern_index for p in ps[:3]] == [0, 1, 2]
    assert ps[-1].stop == pytest.approx(10.0)
    w = np.array([p.stop - p.start for p in ps])
    assert np.allclose(w[1::3], 1.2)


def test_resolve_absolute_repeat_leaves_remainder():
    ps = resolve_pattern([Repeat([3.0])], 10.0)
    assert [p.stop - p.start for p in ps] == pytest.approx([3.0, 3.0, 3.0, 1.0])
    assert ps[-1].remainder and ps[-1].repeat_index == -1


def test_sizes_larger_than_scope_are_clipped():
    ps = resolve_pattern([4.0, 8.0, 2.0], 10.0)
    assert [(p.start, p.stop) for p in ps] == [(0.0, 4.0), (4.0, 10.0)]


def test_zero_repeat_width_and_bad_sizes_raise():
    with pytest.raises(GeometryError, match="zero width"):
        resolve_pattern([Repeat([0.0])], 5.0)
    with pytest.raises(GeometryError):
        resolve_pattern([-1.0], 5.0)
    with pytest.raises(GeometryError):
        resolve_pattern(["a"], 5.0)
    with pytest.raises(GeometryError):
        Floating(0.0)


def test_split_faces_labels_and_areas():
    with pgcad.Model():
        walls = _box().unfold(T.FACE).labeled(Location="Side")
        out = Split("S", walls).set_value([Repeat([Floating(2.0)])]).apply()
        pieces = out.of_type(T.FACE).labeled(Operation="S")
        # ignored (none), originals, pieces, shells
        assert out[: len(walls)] == walls
        assert len(pieces) == 5 + 3 + 5 + 3
        assert pieces.areas.sum() == pytest.approx(walls.areas.sum())
        assert set(pieces.label_values("Axis").tolist()) == {"x"}
        wall = walls.where(pgcad.F.area > 80).first  # a 10 m wall
        side = wall.labels[-1]["SideIndex"]
        front = pieces.labeled(SideIndex=side)  # inherited from the wall
        assert front.label_values("SplitIndex").tolist() == [0, 1, 2, 3, 4]
        assert set(front.label_values("SplitCount").tolist()) == {5}
        assert front.label_values("RepeatIndex").tolist() == [0, 1, 2, 3, 4]
        # pieces keep the parent's frame: x along the wall, y up
        sc = front.first.scope
        assert sc.size == pytest.approx((2.0, 9.0, 0.0))
        assert np.allclose(sc.y, [0, 0, 1])
        assert np.allclose(front.normals, wall.normal)


def test_split_rebuilds_one_closed_shell():
    with pgcad.Model():
        box = _box()
        walls = box.unfold(T.FACE).labeled(Location="Side")
        out = Split("S", walls.labeled(SideIndex=0)).set_value([1.0, 2.5, Relative(0.3)]).apply()
        shells = out.of_type(T.SHELL)
        assert len(shells) == 1
        s = shells.first
        assert s.is_closed
        assert s.volume == pytest.approx(box.first.volume)
        assert s.labels[-1]["Operation"] == "S"
        # ground and roof got the new corners (T-junctions resolved)
        assert len(s.faces) == 6 - 1 + 4


def test_split_y_then_x_on_concave_footprint():
    poly = shapely.Polygon([(0, 0), (12, 0), (12, 8), (5, 8), (5, 12), (0, 12)])
    with pgcad.Model():
        box = _box(poly)
        walls = box.unfold(T.FACE).labeled(Location="Side")
        floors = Split("F", walls).set_value([4.0, Repeat([Floating(2.5)])]).set_axis("y").apply()
        tiles = Split("T", floors.of_type(T.FACE).labeled(Operation="F"))
        out = tiles.set_value([Repeat([Floating(1.0), 1.2, Floating(1.0)])]).apply()
        s = out.of_type(T.SHELL).last
        assert s.is_closed and s.volume == pytest.approx(box.first.volume)


def test_split_face_with_hole_and_gable():
    outer = shapely.Polygon(
        [(0, 0), (6, 0), (6, 4), (3, 6), (0, 4)], holes=[[(1, 1), (2, 1), (2, 2), (1, 2)]]
    )
    with pgcad.Model():
        f = faces_from_polygons([outer])
        out = Split("S", f).set_value([Repeat([Floating(1.5)])]).set_axis("y").apply()
        pieces = out.labeled(Operation="S")
        assert pieces.areas.sum() == pytest.approx(outer.area)
        assert len(pieces) == 4


def test_split_bad_axis_and_tiny_face():
    with pgcad.Model():
        f = faces_from_polygons([shapely.box(0, 0, 1e-3, 1e-3)])
        with pytest.raises(ValueError, match="axis"):
            Split("S", f, axis="w")
        out = Split("S", f).set_value([1.0]).apply()  # larger than the scope: one piece
        assert len(out.labeled(Operation="S")) == 1
        assert out.labeled(Operation="S").areas[0] == pytest.approx(1e-6)


def test_split_shell_into_closed_floors_with_caps():
    with pgcad.Model():
        box = _box(shapely.Polygon([(0, 0), (12, 0), (12, 8), (5, 8), (5, 12), (0, 12)]), h=10.0)
        out = Split("Floors", box, axis="z").set_value([4.0, Repeat([Floating(3.0)])]).apply()
        floors = out.of_type(T.SHELL).labeled(Operation="Floors")
        assert len(floors) == 3
        assert all(s.is_closed for s in floors)
        assert floors.volumes.sum() == pytest.approx(box.first.volume)
        area = 12 * 8 + 5 * 4
        assert floors.volumes.tolist() == pytest.approx([4.0 * area, 3.0 * area, 3.0 * area])
        assert [s.labels[-1]["SplitIndex"] for s in floors] == [0, 1, 2]
        caps = floors[0].faces.labeled(Location="Cap")
        assert len(caps) == 1 and caps.areas[0] == pytest.approx(area)
        assert caps.normals[0].tolist() == pytest.approx([0, 0, 1])
        # faces keep the labels of the faces they come from
        assert len(floors[1].faces.labeled(Location="Side")) == 6
        with pytest.raises(GeometryError, match="'z' only"):
            Split("S", box, axis="x").set_value([1.0]).apply()
        walls = box.unfold(T.FACE)
        with pytest.raises(GeometryError, match="'z' splits shells"):
            Split("S", walls, axis="z").set_value([1.0]).apply()
