"""Deep copies: the face geometry of moved copies equals the geometry computed afresh."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import Transform, Transformation
from pgcad.build import faces_from_polygons
from pgcad.geometry import face_geometry

MOVES = {
    "translation": Transform.translation((5, 1, 2)),
    "rotation-and-scale": Transform.rotation((1, 2, 3), 33, center=(1, 1, 0))
    @ Transform.scaling(2.5),
    "non-uniform scale": Transform.scaling((1, 2, 3)),
    "mirror": Transform.mirror((1, 0, 0)),
}


@pytest.mark.parametrize("name", list(MOVES))
def test_moved_copies_keep_exact_face_geometry(name: str) -> None:
    with pgcad.Model() as m:
        holed = shapely.Polygon(
            [(0, 0), (4, 0), (4, 4), (2, 1), (0, 4)], [[(0.5, 0.2), (1, 0.2), (1, 0.5)]]
        )
        fs = faces_from_polygons([shapely.box(0, 0, 3, 2), holed])
        shells = pgcad.FaceExtrusion("E", fs).set_value(2.0).apply().of_type(pgcad.ShapeType.SHELL)
        copies = Transformation("M", shells).set_value(MOVES[name]).apply()
    faces = copies.unfold(pgcad.ShapeType.FACE)
    normals, areas, centroids = face_geometry(m, faces.indices)
    np.testing.assert_allclose(m.f_normal.view()[faces.indices], normals, atol=1e-12)
    np.testing.assert_allclose(m.f_area.view()[faces.indices], areas, rtol=1e-12)
    np.testing.assert_allclose(m.f_centroid.view()[faces.indices], centroids, atol=1e-12)
    assert np.all(copies.volumes > 0)


def test_copies_keep_their_materials_and_others_none() -> None:
    from pgcad.material import Material

    with pgcad.Model() as m:
        fs = faces_from_polygons([shapely.box(0, 0, 3, 2), shapely.box(5, 0, 6, 1)])
        brick = m.material_index(Material("brick"))
        m.material_ids(int(pgcad.ShapeType.FACE))[fs.indices[0]] = brick
        plain = faces_from_polygons([shapely.box(9, 0, 10, 1)])
        moved = Transformation("M", fs).set_value(MOVES["translation"]).apply()
        moved_plain = Transformation("P", plain).set_value(MOVES["mirror"]).apply()
    ids = m.material_ids(int(pgcad.ShapeType.FACE))
    assert ids[moved.indices].tolist() == [brick, -1]
    assert ids[moved_plain.indices].tolist() == [-1] and not m.has_materials(
        int(pgcad.ShapeType.FACE), moved_plain.indices
    )


def test_translated_copies_one_shift_or_one_per_shape():
    """Copies moved by one translation for all or one per shape: the points moved."""
    from pgcad.copying import copy_shapes

    with pgcad.Model() as m:
        fs = faces_from_polygons([shapely.box(3 * k, 0, 3 * k + 1, 1) for k in range(70)])
        one = np.tile(np.eye(4), (70, 1, 1))
        one[:, :3, 3] = [0.5, -1.0, 2.0]
        each = one.copy()
        each[:, 2, 3] = np.arange(70.0)
        for mats in (one, each):
            out = copy_shapes(fs, mats)
            cen = m.f_centroid.view()
            assert np.array_equal(cen[out.indices], cen[fs.indices] + mats[:, :3, 3])
            first = m.pos.view()[out[5].outer.vertices[0].index]
            assert np.array_equal(
                first, m.pos.view()[fs[5].outer.vertices[0].index] + mats[5, :3, 3]
            )
