"""Transformation and MaterialApplication."""

from __future__ import annotations

import numpy as np
import pytest

import pgcad
from pgcad import F, Material, MaterialApplication, Transform, Transformation


@pytest.mark.parametrize(
    "transform",
    [
        Transform.translation((5, 0, 1)),
        Transform.rotation((1, 1, 0), 33, center=(1, 2, 3)),
        Transform.scaling(2.0),
        Transform.mirror((1, 0, 0), (3, 0, 0)),
        Transform.translation((1, 0, 0)) @ Transform.rotation((0, 0, 1), 90),
    ],
)
def test_copies_keep_closedness_orientation_and_labels(sample_face, transform):
    shell = pgcad.FaceExtrusion("E", [sample_face]).set_value(2.0).apply().last
    copy = Transformation("T", [shell]).set_value(transform).apply().first
    det = abs(np.linalg.det(transform.matrix[:3, :3]))
    assert copy != shell and copy.is_closed
    assert copy.volume == pytest.approx(shell.volume * det, rel=1e-9)
    assert np.allclose(copy.centroid, transform.apply([shell.centroid])[0])
    assert copy.labels.to_list() == [{"Operation": "E"}, {"Operation": "T"}]
    assert len(copy.edges.labeled(Location="Side")) == len(shell.edges.labeled(Location="Side"))
    assert not (set(copy.vertices) & set(shell.vertices))  # deep copy
    assert shell.volume == pytest.approx(sample_face.area * 2.0)  # original unchanged


def test_per_shape_transform_about_own_centroid(model):
    from tests.conftest import ring_wire

    faces = pgcad.ShapeList(
        [pgcad.Face(ring_wire([[x, 0], [x + 1, 0], [x + 1, 2], [x, 2]])) for x in (0, 5)]
    )
    out = (
        Transformation("R", faces)
        .set_value(lambda f: Transform.rotation((0, 0, 1), 90, center=f.centroid))
        .apply()
    )
    assert np.allclose(out.centroids, faces.centroids)
    assert np.allclose(out.first.scope.size, (2, 1, 0)) or np.allclose(
        out.first.scope.size, (1, 2, 0)
    )


def test_material_application(model):
    from tests.conftest import ring_wire

    faces = pgcad.ShapeList(
        [pgcad.Face(ring_wire([[0, 0], [s, 0], [s, s], [0, s]])) for s in (1, 2, 3)]
    )
    brick = Material("brick", "#a0522d")
    out = MaterialApplication("M", faces).set_condition(F.area > 2).set_value(brick).apply()
    assert [m.name if m else None for m in faces.materials] == [None, "brick", "brick"]
    assert len(out) == 3
    MaterialApplication("M", faces).set_value(
        lambda f: Material(f"m{int(f.area)}", (0.5, 0.5, 0.5))
    ).apply()
    assert faces[2].material.name == "m9"
    with pytest.raises(TypeError, match="Material"):
        MaterialApplication("M", faces).set_value("red").apply()
    with pytest.raises(ValueError, match="metallic"):
        Material("x", metallic=2)


def test_per_shape_matrices_move_as_transforms() -> None:
    """A PerShape of (n, 4, 4) matrices gives the copies Transform values give, bitwise."""
    import shapely

    from pgcad import PerShape
    from pgcad.build import faces_from_polygons

    polys = [shapely.box(i * 3.0, 0, i * 3.0 + 2, 2) for i in range(4)]
    h = [0.1, 2.5, 7.0 / 3.0, 1e-3]
    with pgcad.Model() as m:
        fs = faces_from_polygons(polys)
        mats = np.tile(np.eye(4), (4, 1, 1))
        mats[:, 2, 3] = h
        a = Transformation("A", fs).set_value(PerShape(mats)).apply()
        ts = [Transform.translation((0, 0, z)) for z in h]
        b = Transformation("B", fs).set_value(PerShape(ts)).apply()
        pa = m.pos.view()[a.unfold(pgcad.ShapeType.VERTEX).indices]
        pb = m.pos.view()[b.unfold(pgcad.ShapeType.VERTEX).indices]
        assert np.array_equal(pa, pb) and np.array_equal(pa[:, 2], np.repeat(h, 4))
        with pytest.raises(ValueError, match="finite"):
            Transformation("C", fs).set_value(PerShape(mats[:, :3])).apply()
        mats[0, 0, 0] = np.nan
        with pytest.raises(ValueError, match="finite"):
            Transformation("D", fs).set_value(PerShape(mats)).apply()
