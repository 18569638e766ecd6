"""fuse_shells: bodies and their roofs become one closed shell with additive volume."""

from __future__ import annotations

import numpy as np
import pytest

import pgcad
from pgcad import FaceExtrusion, ShapeType
from pgcad.geometry import shell_volumes, shells_closed
from pgcad.ops.fuse import fuse_shells
from pgcad.ops.roof import Roof, RoofConstruction, skeleton_available
from pgcad.testing import lshape


def _bodies(rings, height=3.0):
    m = pgcad.Model()
    with m:
        faces = [
            pgcad.Face(pgcad.Wire([pgcad.Vertex(x, y) for x, y in r], closed=True)) for r in rings
        ]
    out = FaceExtrusion("Body", pgcad.ShapeList(faces)).set_value(height).apply()
    return m, out.of_type(ShapeType.SHELL)


def _rect(x0=0.0, w=8.0, h=5.0):
    return np.array([[x0, 0], [x0 + w, 0], [x0 + w, h], [x0, h]], float)


def test_two_extrusions_stacked_fuse_into_one_box():
    _, low = _bodies([_rect()])
    top = low.unfold(ShapeType.FACE).labeled(Location="Top")
    high = FaceExtrusion("Up", top).set_value(2.0).apply().of_type(ShapeType.SHELL)
    fused = fuse_shells(low.first, high.first)
    assert isinstance(fused, pgcad.Shell)
    assert fused.is_closed
    assert fused.volume == pytest.approx(8 * 5 * 5)
    assert len(fused.faces) == 6 + 6 - 2
    assert fused.labels[-1]["Operation"] == "Fuse"


@pytest.mark.skipif(not skeleton_available(), reason="needs pgcad._core.skeleton_batch")
def test_vectorized_pairs_with_roofs_keep_labels():
    m, bodies = _bodies([_rect(), lshape() + np.array([20.0, 0.0]), _rect(40, 6, 6)])
    tops = bodies.unfold(ShapeType.FACE).labeled(Location="Top")
    roofs = RoofConstruction("R", tops).set_value("gabled").apply().of_type(ShapeType.SHELL)
    fused = fuse_shells(bodies, roofs, tag="House")
    assert len(fused) == 3
    assert shells_closed(m, fused.indices).all()
    np.testing.assert_allclose(
        shell_volumes(m, fused.indices),
        shell_volumes(m, bodies.indices) + shell_volumes(m, roofs.indices),
        rtol=1e-12,
    )
    assert fused.label_values("Operation").tolist() == ["House"] * 3
    assert fused.label_values("RoofKind").tolist() == ["gabled"] * 3
    # the remaining faces are reused, not copied
    assert set(fused.unfold(ShapeType.FACE).indices) <= set(
        bodies.unfold(ShapeType.FACE).indices
    ) | set(roofs.unfold(ShapeType.FACE).indices)


def test_no_coincident_faces_just_joins():
    _, bodies = _bodies([_rect()])
    tops = bodies.unfold(ShapeType.FACE).labeled(Location="Top")
    roofs = RoofConstruction("R", tops).set_value(Roof("flat", overhang=0.5)).apply()
    roof = roofs.of_type(ShapeType.SHELL).first
    fused = fuse_shells(bodies.first, roof)
    assert len(fused.faces) == len(bodies.first.faces) + len(roof.faces)
    assert fused.volume == pytest.approx(bodies.first.volume + roof.volume)


def test_errors():
    _, bodies = _bodies([_rect(), _rect(20)])
    with pytest.raises(ValueError):
        fuse_shells(bodies, bodies[:1])
    with pytest.raises(TypeError):
        fuse_shells(bodies.unfold(ShapeType.FACE)[:2], bodies)


@pytest.mark.skipif(not skeleton_available(), reason="needs pgcad._core.skeleton_batch")
@pytest.mark.parametrize("kind", ["gabled", "hipped", "flat", "pyramidal", "mansard"])
def test_known_closedness_agrees_with_the_test(kind: str) -> None:
    """Extrusions, roofs and fused houses are flagged closed when built; the flags must
    agree with the edge test itself (run on the same shells, bypassing the flags)."""
    from pgcad.geometry import _shells_closed

    m, bodies = _bodies([_rect(), lshape() + np.array([20.0, 0.0]), _rect(40, 6, 6)])
    tops = bodies.unfold(ShapeType.FACE).labeled(Location="Top")
    roofs = RoofConstruction("R", tops).set_value(kind).apply().of_type(ShapeType.SHELL)
    fused = fuse_shells(bodies, roofs)
    for shells in (bodies, roofs, fused):
        flags = m.s_closed.view()[shells.indices]
        assert (flags == 1).all(), (kind, flags)
        assert _shells_closed(m, shells.indices).all()
    # an open shell is found open, then remembered as open
    with m:
        half = pgcad.Shell(list(bodies.first.faces)[:-1])
    assert m.s_closed.view()[half.index] == 0
    assert not half.is_closed
    assert m.s_closed.view()[half.index] == 2


def test_overlapping_parts_fuse_to_their_exact_union():
    """Two overlapping boxes (building parts) fuse to the volume of their union, not the
    sum; touching pairs (a roof on its walls) keep the face-dropping fuse."""
    import shapely

    import pgcad
    from pgcad import ShapeType
    from pgcad.build import faces_from_polygons
    from pgcad.geometry import shell_defect

    with pgcad.Model() as m:
        fp = faces_from_polygons(
            [shapely.box(0, 0, 2, 2), shapely.box(1, 1, 3, 3), shapely.box(10, 0, 12, 2),
             shapely.box(12, 0, 14, 2)],
            labels=[{"Part": "a"}, {"Part": "b"}, {"Part": "c"}, {"Part": "d"}],
        )  # fmt: skip
        s = pgcad.FaceExtrusion("E", fp).set_value(2.0).apply().of_type(ShapeType.SHELL)
        out = pgcad.fuse_shells(s[[0, 2]], s[[1, 3]], tag="Parts")
        assert len(out) == 2
        u, side = out
        assert shell_defect(m, u.index) is None
        assert u.volume == pytest.approx(14.0, rel=1e-12)  # 8 + 8 - 2
        assert sorted(set(u.faces.label_values("Part").tolist())) == ["a", "b"]
        assert u.labels[-1]["Operation"] == "Parts"
        assert side.volume == pytest.approx(16.0)  # side by side: the sum, joined
