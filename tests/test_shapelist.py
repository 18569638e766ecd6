"""ShapeList: sequence, set operations, unfold, sorting and grouping."""

from __future__ import annotations

import pytest

import pgcad
from pgcad import F, ShapeList, ShapeType, create_shape_list


def test_sequence_and_set_operations(model):
    a, b, c, d = (pgcad.Vertex(x, 0) for x in range(4))
    s = ShapeList([a, b, c])
    t = ShapeList([c, d, a])
    assert len(s) == 3 and s[1] == b and s[-1] == c and list(s[1:]) == [b, c]
    assert list(s + t) == [a, b, c, c, d, a]
    assert list(s | t) == [a, b, c, d]
    assert list(s & t) == [a, c]
    assert list(s - t) == [b]
    assert s.first == a and s.last == c
    assert b in s and d not in s
    with pytest.raises(IndexError):
        _ = ShapeList([]).first
    with pytest.raises(IndexError):
        s[3]


def test_mixing_models_is_an_error():
    with pgcad.Model():
        a = pgcad.Vertex(0, 0)
    with pgcad.Model():
        b = pgcad.Vertex(0, 0)
    with pytest.raises(pgcad.PgcadError, match="another model"):
        ShapeList([a, b])


def test_unfold_is_unique_in_first_seen_order(sample_face):
    f = sample_face
    out = pgcad.FaceExtrusion("E", [f]).set_value(1.0).apply()
    edges = create_shape_list(out, ShapeType.EDGE)
    assert len(edges) == len(set(edges))
    assert list(edges)[: len(f.outer.edges)] == list(f.outer.edges)
    assert len(out.unfold(ShapeType.SHELL)) == 1
    assert len(out.unfold(ShapeType.SOLID)) == 0
    verts = f.vertices
    assert list(verts)[: len(f.outer.vertices)] == list(f.outer.vertices)


def test_where_sort_group(model):
    from tests.conftest import ring_wire

    fs = ShapeList([pgcad.Face(ring_wire([[0, 0], [s, 0], [s, s], [0, s]])) for s in (3, 1, 2)])
    assert fs.sort_by(F.area).areas.tolist() == [1, 4, 9]
    assert fs.sort_by(lambda f: f.area, reverse=True).areas.tolist() == [9, 4, 1]
    fs.add_label(lambda f: {"Size": "big" if f.area > 2 else "small"})
    groups = fs.group_by("Size")
    assert list(groups) == ["big", "small"] and len(groups["big"]) == 2
    assert fs.where(lambda f: f.area > 2) == fs.where(F.area > 2)
    assert fs.centroids.shape == (3, 3) and fs.normals[:, 2].tolist() == [1, 1, 1]
    assert fs.sort_by("Size").label_values("Size").tolist() == ["big", "big", "small"]
