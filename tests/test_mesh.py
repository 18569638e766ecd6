"""Batch triangulation: triangle areas sum to face areas, windings follow normals."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pgcad
from pgcad.build import faces_from_rings
from pgcad.testing import convex_polygons, rectilinear_polygons, star_polygons


def tri_areas(v, t):
    return np.linalg.norm(np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]), axis=1) / 2


def check(shapes):
    from pgcad.mesh import triangulate_faces

    faces = shapes.unfold(pgcad.ShapeType.FACE)
    mesh = triangulate_faces(faces.model, faces.indices)
    a = tri_areas(mesh.vertices, mesh.triangles)
    per_face = np.bincount(mesh.triangle_face, a, minlength=len(faces))
    assert per_face == pytest.approx(faces.areas, rel=1e-9, abs=1e-9)
    t = mesh.triangles
    n = np.cross(
        mesh.vertices[t[:, 1]] - mesh.vertices[t[:, 0]],
        mesh.vertices[t[:, 2]] - mesh.vertices[t[:, 0]],
    )
    assert (np.einsum("ij,ij->i", n, faces.normals[mesh.triangle_face]) > -1e-12).all()


def test_sample_faces_and_their_extrusions(sample_face):
    out = pgcad.FaceExtrusion("E", [sample_face]).set_value(3.0).apply()
    check(out)
    v, t = sample_face.triangulate()
    assert len(t) == len(v) - 2 + 2 * len(sample_face.holes)


@settings(max_examples=60, deadline=None)
@given(
    st.one_of(rectilinear_polygons(), convex_polygons(), star_polygons()),
    st.floats(-50, 50),
    st.floats(0.1, 20),
)
def test_random_polygons(ring, z, height):
    with pgcad.Model():
        pos = np.column_stack([ring, np.full(len(ring), z)])
        faces = faces_from_rings(pos, [len(ring)], [1])
        check(faces)
        check(pgcad.FaceExtrusion("E", faces).set_value(height).apply())


def test_many_faces_one_call(model):
    n = 5000
    sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    pos = np.tile(sq, (n, 1)) + np.repeat(np.arange(n)[:, None] * [2.0, 0, 0], 4, axis=0)
    faces = faces_from_rings(pos, np.full(n, 4), np.ones(n, np.int64))
    v, t = faces.triangulate()
    assert t.shape == (2 * n, 3) and v.shape == (4 * n, 3)


def test_holes_only_triangulates_the_holed_faces_alone():
    from pgcad.mesh import triangulate_faces

    with pgcad.Model() as m:
        rings = [
            [[0, 0, 0], [4, 0, 0], [4, 4, 0], [0, 4, 0]],  # a square with two holes
            [[1, 1, 0], [1, 2, 0], [2, 2, 0], [2, 1, 0]],
            [[2.5, 2.5, 0], [2.5, 3, 0], [3, 3, 0], [3, 2.5, 0]],
            [[5, 0, 0], [9, 0, 0], [9, 1, 0], [6, 1, 0], [6, 3, 0], [5, 3, 0]],  # an L
            [[0, 5, 1], [4, 5, 1], [4, 9, 1], [0, 9, 1]],  # a square with one hole
            [[1, 6, 1], [1, 7, 1], [2, 7, 1], [2, 6, 1]],
        ]
        faces = faces_from_rings([p for r in rings for p in r], [len(r) for r in rings],
                                 [3, 1, 2])  # fmt: skip
        idx = faces.indices[[1, 0, 2, 1]]  # in any order, a face twice
        full = triangulate_faces(m, idx)
        part = triangulate_faces(m, idx, holes_only=True)
    for name in ("vertices", "corner_face", "corner_vertex", "face_normals"):
        assert np.array_equal(getattr(full, name), getattr(part, name)), name
    holed = np.isin(full.triangle_face, [1, 2])
    assert part.triangle_face.tolist() == full.triangle_face[holed].tolist()
    assert np.array_equal(part.triangles, full.triangles[holed])
    assert set(part.triangle_face.tolist()) == {1, 2}  # the L has none
