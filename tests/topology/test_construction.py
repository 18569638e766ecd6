"""Topology construction by direct references, and the errors of invalid input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pgcad
from pgcad import Compound, Edge, Face, GeometryError, ShapeType, Shell, Solid, Vertex, Wire

from ..conftest import ring_wire


def test_paper_triangle(model):
    W1 = Wire([Vertex(0, 0, 0), Vertex(0, 5, 0), Vertex(5, 0, 0)], closed=True)
    F1 = Face(W1)
    assert F1.area == pytest.approx(12.5)
    assert F1.normal.is_close((0, 0, -1))  # clockwise seen from +z
    assert F1.outer == W1
    assert [v.position for v in W1.vertices] == [
        pgcad.Vector(0, 0, 0),
        pgcad.Vector(0, 5, 0),
        pgcad.Vector(5, 0, 0),
    ]
    assert len(W1.edges) == 3 and W1.is_closed
    assert F1.type is ShapeType.FACE


def test_edges_are_shared_between_wires(model):
    a, b, c, d = Vertex(0, 0), Vertex(1, 0), Vertex(1, 1), Vertex(0, 1)
    f1 = Face(Wire([a, b, c], closed=True))
    f2 = Face(Wire([a, c, d], closed=True))
    shared = f1.edges & f2.edges
    assert len(shared) == 1
    assert set(shared.first.vertices) == {a, c}
    assert model.count(ShapeType.EDGE) == 5


def test_wire_from_edges_orders_vertices(model):
    a, b, c = Vertex(0, 0), Vertex(2, 0), Vertex(0, 2)
    w = Wire([Edge(b, a), Edge(b, c), Edge(c, a)])
    assert w.is_closed
    assert len(w.vertices) == 3
    with pytest.raises(GeometryError, match="not connected"):
        Wire([Edge(a, b), Edge(Vertex(5, 5), Vertex(6, 6))])


def test_holes_are_normalised(model):
    outer = ring_wire([[0, 0], [10, 0], [10, 10], [0, 10]])
    hole_ccw = ring_wire([[4, 4], [6, 4], [6, 6], [4, 6]])
    f = Face(outer, [hole_ccw])
    assert f.area == pytest.approx(96)
    h = f.holes.first
    assert h != hole_ccw  # a reversed wire over the same edges
    assert set(h.edges) == set(hole_ccw.edges)
    assert f.centroid.is_close((5, 5, 0))


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Face(Wire([Vertex(0, 0), Vertex(1, 0)])), "open with 2 vertices"),
        (lambda: Face(ring_wire([[0, 0], [1, 0], [2, 0]])), "zero"),
        (
            lambda: Face(ring_wire([[0, 0], [10, 0], [10, 10], [0, 10], [12, 5]])),
            r"self-intersects: edges 1 and 3 meet at \(10\.0, 5\.83",
        ),
        (
            lambda: Face(
                Wire(
                    [Vertex(0, 0, 0), Vertex(1, 0, 0), Vertex(1, 1, 0), Vertex(0, 1, 1)],
                    closed=True,
                )
            ),
            "not planar",
        ),
        (
            lambda: Face(
                ring_wire([[0, 0], [10, 0], [10, 10], [0, 10]]),
                [ring_wire([[20, 20], [22, 20], [22, 22]])],
            ),
            "hole 0 is not inside",
        ),
        (lambda: Vertex(math.nan, 0, 0), "finite"),
        (lambda: Wire([Vertex(0, 0), Vertex(1, 0)], closed=True), "at least 3"),
        (lambda: Edge(*(lambda v: (v, v))(Vertex(0, 0))), "distinct"),
    ],
)
def test_invalid_construction_says_what_and_where(model, build, message):
    faces_before = model.count(ShapeType.FACE)
    with pytest.raises(GeometryError, match=message):
        build()
    assert model.count(ShapeType.FACE) == faces_before


def test_failed_face_leaves_nothing_half_built(model):
    outer = ring_wire([[0, 0], [10, 0], [10, 10], [0, 10]])
    bad_hole = ring_wire([[20, 20], [22, 20], [22, 22]])
    wires = model.count(ShapeType.WIRE)
    with pytest.raises(GeometryError):
        Face(outer, [bad_hole])
    assert model.count(ShapeType.WIRE) == wires
    assert model.count(ShapeType.FACE) == 0


def test_shell_solid_compound(model):
    f = Face(ring_wire([[0, 0], [2, 0], [2, 3], [0, 3]]))
    out = pgcad.FaceExtrusion("E", [f]).set_value(4.0).apply()
    shell = out.of_type(ShapeType.SHELL).first
    assert shell.is_closed
    solid = Solid(shell)
    assert solid.volume == pytest.approx(24)
    open_shell = Shell(list(shell.faces)[:-1])
    assert not open_shell.is_closed
    with pytest.raises(GeometryError, match="not closed"):
        Solid(open_shell)
    c = Compound([solid, f])
    assert len(c.members) == 2
    assert len(c.faces) == 7
    assert c.shells == pgcad.ShapeList([shell])
    assert len(solid.vertices) == 8


def test_handles_are_values(model):
    v = Vertex(1, 2, 3)
    same = pgcad.ShapeList.all(model, ShapeType.VERTEX).first
    assert same == v and hash(same) == hash(v) and same is not v
    assert {v: 1}[same] == 1


def test_model_context_and_default():
    with pgcad.Model() as m1:
        v = Vertex(0, 0)
        with pgcad.Model() as m2:
            w = Vertex(1, 1)
        assert v.model is m1 and w.model is m2
        assert pgcad.current_model() is m1
    assert pgcad.current_model() is not m1


def test_no_python_object_per_stored_shape(model):
    n = 20000
    from pgcad.build import faces_from_rings

    pos = np.tile(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float), (n, 1))
    pos[:, 0] += np.repeat(np.arange(n) * 2.0, 4)
    faces = faces_from_rings(pos, np.full(n, 4), np.ones(n, np.int64))
    import gc

    before = len(gc.get_objects())
    out = pgcad.FaceExtrusion("E", faces).set_value(1.0).apply()
    after = len(gc.get_objects())
    assert model.count(ShapeType.FACE) == 7 * n
    assert after - before < 1000  # arrays, not objects
    assert len(out) == 2 * n
