"""Orientation-aware shells: closed means every edge used once in each direction."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import pgcad
from pgcad import F, Face, GeometryError, ShapeType, Shell, Solid, Vertex, Wire
from pgcad.build import faces_from_polygons
from pgcad.geometry import shell_defect, shells_closed
from pgcad.topology.face import reversed_face

from ..conftest import ring_wire


def _box_faces(model):
    f = Face(ring_wire([[0, 0], [2, 0], [2, 2], [0, 2]]))
    shell = pgcad.FaceExtrusion("E", [f]).set_value(2.0).apply().of_type(ShapeType.SHELL).first
    return list(shell.faces)


def _fresh_closed(model, shells) -> np.ndarray:
    """Closedness recomputed from the faces, ignoring what operations recorded."""
    s = model.s_closed.writable()
    s[shells] = 0
    return shells_closed(model, shells)


def test_box_with_one_face_reversed_is_not_closed(model):
    faces = _box_faces(model)
    bad = [reversed_face(faces[2]), *faces[:2], *faces[3:]]
    shell = Shell(bad)
    assert not shell.is_closed
    assert "not consistently oriented" in shell_defect(model, shell.index)
    with pytest.raises(GeometryError, match=rf"Face#{bad[0].index}"):
        Solid(shell)
    with pytest.raises(GeometryError, match="no volume"):
        _ = shell.volume
    assert np.isnan(pgcad.ShapeList([shell]).volumes[0])


def test_orient_repairs_mixed_orientation_and_turns_outward(model):
    faces = _box_faces(model)
    inward = [reversed_face(f) for f in faces]
    mixed = [inward[0], *faces[1:]]
    for given_faces in (mixed, inward):
        s = Shell(given_faces, orient=True)
        assert s.is_closed and s.volume == pytest.approx(8.0)
        assert Solid(s).volume == pytest.approx(8.0)
    assert Shell(inward).is_closed and Shell(inward).volume == pytest.approx(-8.0)


def test_shell_refuses_faces_without_shared_edge(model):
    a = Face(ring_wire([[0, 0], [1, 0], [0, 1]]))
    b = Face(ring_wire([[5, 5], [6, 5], [5, 6]]))
    with pytest.raises(GeometryError, match="edge-connected"):
        Shell([a, b])
    c = Face(ring_wire([[1, 0], [1, 1], [0, 1]]))  # shares an edge with a
    assert len(Shell([a, c]).faces) == 2
    assert not Shell([a, c]).is_closed


def test_non_manifold_edge_cannot_be_oriented(model):
    a = Face(ring_wire([[0, 0], [1, 0], [0, 1]]))
    b = Face(ring_wire([[1, 0], [1, 1], [0, 1]]))
    c = Face(Wire([Vertex(0, 1, 0), Vertex(1, 0, 0), Vertex(0.5, 0.5, 1)], closed=True))
    with pytest.raises(GeometryError, match="shared by 3 faces"):
        Shell([a, b, c], orient=True)
    assert not Shell([a, b, c]).is_closed


def test_every_operation_builds_closed_outward_shells(model):
    polys = [
        shapely.box(0, 0, 10, 6),
        shapely.box(20, 0, 30, 8).difference(shapely.box(22, 2, 24, 4)),
        shapely.Polygon([(40, 0), (50, 0), (50, 5), (45, 5), (45, 10), (40, 10)]),
    ]
    fs = faces_from_polygons(polys)
    ex = pgcad.FaceExtrusion("E", fs).set_value(3.0).apply().of_type(ShapeType.SHELL)
    assert _fresh_closed(model, ex.indices).all() and (ex.volumes > 0).all()
    tops = ex.unfold(ShapeType.FACE).labeled(Location="Top")
    kinds = ["gable", "hip", "flat", "shed", "pyramid", "half-hipped", "mansard", "gambrel"]
    for kind in kinds:
        out = pgcad.RoofConstruction("R", tops).set_value(pgcad.Roof(kind, height=2.0)).apply()
        roofs = out.of_type(ShapeType.SHELL)
        assert _fresh_closed(model, roofs.indices).all(), kind
        assert (roofs.volumes > 0).all(), kind
    fused = pgcad.fuse_shells(ex, roofs)
    assert _fresh_closed(model, fused.indices).all() and (fused.volumes > 0).all()
    moved = pgcad.Transformation("T", ex).set_value(pgcad.Transform.scaling((-1, 1, 1)))
    copies = moved.apply().of_type(ShapeType.SHELL)
    assert _fresh_closed(model, copies.indices).all() and (copies.volumes > 0).all()


def test_paper_example_literally(model):
    L1 = [Vertex(0, 0, 0), Vertex(0, 5, 0), Vertex(5, 5, 0), Vertex(5, 0, 0)]
    W1 = Wire(L1)
    F1 = Face(W1)
    assert not W1.is_closed and F1.outer.is_closed
    assert F1.area == 25.0 and len(F1.edges) == 4
    assert set(F1.vertices) == set(L1)
    assert set(W1.edges) <= set(F1.edges)  # the closing edge is a normal edge
    shell = pgcad.FaceExtrusion("Extr1", [F1]).set_value(F.area / 5).apply().last
    assert shell.is_closed and shell.volume == pytest.approx(125.0)


@settings(max_examples=30, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(-20, 20), st.integers(-20, 20), st.integers(1, 9), st.integers(1, 9)),
        min_size=1,
        max_size=6,
    ),
    st.floats(0.5, 20),
)
def test_extruded_boxes_properties(boxes, height):
    with pgcad.Model() as m:
        polys = [shapely.box(x, y, x + w, y + d) for x, y, w, d in boxes]
        fs = faces_from_polygons(polys)
        assert fs.areas == pytest.approx([p.area for p in polys])
        shells = pgcad.FaceExtrusion("E", fs).set_value(height).apply().of_type(ShapeType.SHELL)
        assert _fresh_closed(m, shells.indices).all()
        assert shells.volumes == pytest.approx([p.area * height for p in polys])
        # reversing any one face breaks closedness, orient=True repairs it
        first = list(shells.first.faces)
        k = len(boxes) % len(first)
        mixed = [reversed_face(f) if i == k else f for i, f in enumerate(first)]
        assert not Shell(mixed).is_closed
        fixed = Shell(mixed, orient=True)
        assert fixed.is_closed and fixed.volume == pytest.approx(polys[0].area * height)
