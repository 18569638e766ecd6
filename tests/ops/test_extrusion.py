"""FaceExtrusion over every sample face: closed, outward shells with complete labels."""

from __future__ import annotations

import numpy as np
import pytest

import pgcad
from pgcad import F, FaceExtrusion, ShapeList, ShapeType, Vector


def n_corners(face):
    return len(face.outer.vertices) + sum(len(h.vertices) for h in face.holes)


@pytest.mark.parametrize("height", [3.0, -2.0])
def test_extrusion_shell_is_closed_outward_with_volume(sample_face, height):
    f = sample_face
    out = FaceExtrusion("Extr1", [f]).set_value(height).apply()
    assert out[0] == f  # the original, unchanged
    shell = out.of_type(ShapeType.SHELL).first
    assert shell.is_closed
    assert shell.volume == pytest.approx(f.area * abs(height), rel=1e-9)
    c = n_corners(f)
    assert len(shell.faces) == 2 + c
    assert len(shell.edges) == 3 * c
    assert len(shell.vertices) == 2 * c
    # Every face of the shell points away from the shell's centroid side (outward).
    faces = shell.faces
    bottom = faces.labeled(Location="Bottom").first
    top = faces.labeled(Location="Top").first
    assert bottom.normal.is_close(-np.sign(height) * np.asarray(f.normal))
    assert top.centroid.is_close(np.asarray(f.centroid) + height * np.asarray(f.normal))
    assert bottom.area == pytest.approx(f.area)


def test_labels_of_every_created_shape(sample_face):
    f = sample_face
    out = FaceExtrusion("E", [f]).set_value(1.0).apply()
    shell = out.last
    assert [dict(lab) for lab in shell.labels] == [{"Operation": "E"}]
    assert len(f.labels) == 0  # the original gets no new label
    c = n_corners(f)
    rings = 1 + len(f.holes)
    for t, n in ((ShapeType.VERTEX, 2 * c), (ShapeType.EDGE, 3 * c), (ShapeType.FACE, 2 + c)):
        sub = shell.as_list().unfold(t)
        assert len(sub) == n
        assert len(sub.labeled(Operation="E")) == n
    edges = shell.edges
    assert len(edges.labeled(Location="Side")) == c  # vertical edges
    assert len(edges.labeled(Location="Top")) == c
    assert len(edges.labeled(Location="Side", RingNumber=0)) == len(f.outer.vertices)
    sides = shell.faces.labeled(Location="Side")
    assert sorted(sides.label_values("SideIndex").astype(int).tolist()) == sorted(
        [k for r in [f.outer, *f.holes] for k in range(len(r.vertices))]
    )
    wires = shell.wires
    assert len(wires.labeled(Location="Top")) == rings
    for k in range(rings):
        assert len(sides.labeled(RingNumber=k)) == len(([f.outer, *f.holes])[k].vertices)


def test_values_expression_callable_vector(model):
    from tests.conftest import ring_wire

    fs = ShapeList(
        [
            ring_face := pgcad.Face(ring_wire([[0, 0], [2, 0], [2, 2], [0, 2]])),
            pgcad.Face(ring_wire([[5, 0], [6, 0], [6, 1], [5, 1]])),
        ]
    )
    by_expr = FaceExtrusion("A", fs).set_value(F.area * 2).apply().of_type(ShapeType.SHELL)
    assert by_expr.volumes.tolist() == pytest.approx([32.0, 2.0])
    by_fn = FaceExtrusion("B", fs).set_value(lambda f: Vector(1, 0, f.area)).apply()
    assert by_fn.of_type(ShapeType.SHELL).volumes.tolist() == pytest.approx([16.0, 1.0])
    only_big = FaceExtrusion("C", fs).set_condition(F.area > 3).set_value(1.0).apply()
    assert len(only_big.of_type(ShapeType.SHELL)) == 1
    assert only_big[0] != ring_face  # ignored shapes come first
    assert only_big[1] == ring_face


def test_non_faces_are_ignored_and_bad_values_rejected(model):
    from tests.conftest import ring_wire

    v = pgcad.Vertex(9, 9)
    f = pgcad.Face(ring_wire([[0, 0], [2, 0], [2, 2]]))
    out = FaceExtrusion("E", [v, f]).set_value(1.0).apply()
    assert out[0] == v and out[1] == f and out[2].type is ShapeType.SHELL
    faces = model.count(ShapeType.FACE)
    with pytest.raises(pgcad.GeometryError, match="plane"):
        FaceExtrusion("E", [f]).set_value(Vector(1, 0, 0)).apply()
    assert model.count(ShapeType.FACE) == faces  # rolled back
    with pytest.raises(ValueError, match="set_value"):
        FaceExtrusion("E", [f]).apply()


def test_labels_survive_extrusion(model):
    from tests.conftest import ring_wire

    f = pgcad.Face(ring_wire([[0, 0], [2, 0], [2, 2], [0, 2]]))
    f.add_label(BuildingId=7, Kind="Building")
    shell = FaceExtrusion("E", [f]).set_value(1.0).apply().last
    assert shell.labels.get("BuildingId") == 7
    assert all(face.labels.get("BuildingId") == 7 for face in shell.faces)
    assert shell.labels[-1] == {"Operation": "E"}


def test_chained_extrusion_of_top_faces(model):
    from tests.conftest import ring_wire

    f = pgcad.Face(ring_wire([[0, 0], [4, 0], [4, 4], [0, 4]]))
    s1 = FaceExtrusion("E1", [f]).set_value(3.0).apply()
    tops = s1.unfold(ShapeType.FACE).labeled(Operation="E1", Location="Top")
    s2 = FaceExtrusion("E2", tops).set_value(1.0).apply().of_type(ShapeType.SHELL)
    assert s2.first.bbox[1].tolist() == [4, 4, 4]
