"""The 3D Tiles writer's vertex references of faces and shells: the faces' ring corners
are what ``expand`` to vertices gives (same vertices, order and owners), so the tile
writer takes them from one ring pass; other selections keep the walk."""

from __future__ import annotations

import numpy as np

import pgcad
import pgcad.build
from pgcad import ShapeType
from pgcad.geometry import face_corners
from pgcad.io.tiles3d import feature_bounds, write_tile
from pgcad.measure import expand


def _selection() -> pgcad.ShapeList:
    sq = [[0, 0, 0], [4, 0, 0], [4, 4, 0], [0, 4, 0]]
    hole = [[1, 1, 0], [1, 2, 0], [2, 2, 0], [2, 1, 0]]
    tri = [[10, 0, 1], [12, 0, 1], [10, 3, 1]]
    with pgcad.Model() as m:
        faces = pgcad.build.faces_from_rings(np.array(sq + hole + tri, float), [4, 4, 3], [2, 1])
        ring = [pgcad.Vertex(20, 0), pgcad.Vertex(23, 0), pgcad.Vertex(23, 2), pgcad.Vertex(20, 2)]
        base = pgcad.Face(pgcad.Wire(ring, closed=True))
        shells = pgcad.FaceExtrusion("E", [base]).set_value(3.0).apply().of_type(ShapeType.SHELL)
    for k, s in enumerate(shells):
        s.add_label(BuildingId=f"b{k}")
    faces[0].add_label(BuildingId="b0")
    # mixed kinds, out of order, a repeat
    return pgcad.ShapeList.concat([faces[np.array([1])], shells, faces[np.array([0, 1])]], model=m)


def test_ring_corners_are_expand_to_vertices():
    sl = _selection()
    v, owner = expand(sl.model, sl.types, sl.indices, int(ShapeType.VERTEX))
    f, f_owner = expand(sl.model, sl.types, sl.indices, int(ShapeType.FACE))
    corners, ring_len, ring_face, _n = face_corners(sl.model, f)
    assert len(v) == 3 + 4 * 6 + 8 + 3
    assert v.tolist() == corners.tolist()
    assert owner.tolist() == np.repeat(f_owner[ring_face], ring_len).tolist()


def test_write_tile_bounds_are_feature_bounds(tmp_path):
    sl = _selection()
    t = write_tile(tmp_path / "a.glb", sl)
    feature, lo, hi = feature_bounds(sl)
    assert t.features == len(lo) == 3  # b0 (a face and the shell), the triangle alone
    assert np.allclose(t.lo, lo.min(axis=0)) and np.allclose(t.hi, hi.max(axis=0))
    assert (feature >= 0).all()
