"""Degenerate roofs cost only themselves: zero heights, duplicate corners, an overhang
that closes a short edge, a far-away face in the batch; never an exception, every
failure a labelled fallback of that footprint alone."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pgcad
from pgcad import ShapeType
from pgcad.build import faces_from_polygons, faces_from_rings
from pgcad.geometry import shell_volumes
from pgcad.ops.base import PerShape
from pgcad.ops.roof import KINDS, STATUSES, Roof, RoofConstruction, skeleton_available
from tests.roofs.checks import check_roofs, roof_tops
from tests.roofs.test_heights import footprint, valid_polygons

pytestmark = pytest.mark.skipif(
    not skeleton_available(), reason="pgcad._core.skeleton_batch missing"
)

RECT = np.array([[0, 0], [12, 0], [12, 7], [0, 7]], float)
#: A V-shaped notch with a flat bottom 1 m wide: the mitred overhang below closes it
#: exactly (its two bottom corners meet).
NOTCH = np.array([(0, 0), (10, 0), (10, 6), (6, 6), (5.5, 4), (4.5, 4), (4, 6), (0, 6)], float)
NOTCH_CLOSING_OVERHANG = 0.640388203202207


def _faces(rings, m=None):  # type: ignore[no-untyped-def]
    m = m or pgcad.Model()
    pos = np.concatenate([np.column_stack([r, np.zeros(len(r))]) for r in rings])
    return faces_from_rings(pos, [len(r) for r in rings], np.ones(len(rings), np.int64), model=m)


def _roofs(faces, values):  # type: ignore[no-untyped-def]
    return RoofConstruction("R", faces).set_value(PerShape(values)).apply().of_type(ShapeType.SHELL)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("height", [0.0, 1e-12, 1e-9, 5e-6])
def test_zero_height_gives_a_closed_flat_roof_of_zero_thickness(kind, height):
    faces = _faces([RECT])
    m = faces.model
    roofs = _roofs(faces, [Roof(kind, height=height)])
    sh = roofs.first
    assert sh.labels.get("RoofStatus") == "ZeroHeight"
    assert sh.labels.get("RoofFallback") == (None if kind == "flat" else "flat")
    assert sh.labels.get("RoofKind") == kind
    check_roofs(m, faces, roofs, [height], zero_ok=True)
    assert roof_tops(m, faces.indices, roofs.indices)[0] == 0.0
    assert sorted(map(str, sh.faces.label_values("RoofPart"))) == ["Flat", "None"]


def test_a_small_height_is_not_zero():
    """1e-5 of the footprint's size is a real (very low) roof of the requested kind."""
    faces = _faces([RECT])
    for kind in KINDS:
        roofs = _roofs(faces, [Roof(kind, height=1e-4)])
        assert roofs.first.labels.get("RoofStatus") in (None, "NoGableEnd")
        check_roofs(faces.model, faces, roofs, [1e-4])


def test_negative_or_nan_heights_are_refused():
    for h in (-1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="height"):
            Roof("gabled", height=h)


@pytest.mark.parametrize("kind", KINDS)
def test_one_degenerate_roof_costs_only_itself(kind):
    rng = np.random.default_rng(1)
    rings = [RECT * rng.uniform(0.5, 2.0) + rng.uniform(-200, 200, 2) for _ in range(100)]
    heights = rng.uniform(2, 6, 100)
    heights[37] = 1e-9
    faces = _faces(rings)
    roofs = _roofs(faces, [Roof(kind, height=h) for h in heights])
    status = roofs.label_values("RoofStatus").tolist()
    assert status[37] == "ZeroHeight"
    assert all(s in (None, "NoGableEnd") for i, s in enumerate(status) if i != 37)
    check_roofs(faces.model, faces, roofs, heights, zero_ok=True)
    # the 99 others are what they are alone
    alone = _faces([r for i, r in enumerate(rings) if i != 37])
    ref = _roofs(alone, [Roof(kind, height=h) for i, h in enumerate(heights) if i != 37])
    others = np.delete(shell_volumes(faces.model, roofs.indices), 37)
    np.testing.assert_allclose(others, shell_volumes(alone.model, ref.indices), rtol=1e-12)


@pytest.mark.parametrize("kind", KINDS)
def test_a_far_face_does_not_change_the_others(kind):
    """Tolerances are each roof's own: a face 5,000 km away changes no other roof."""
    rng = np.random.default_rng(2)
    rings = [RECT * rng.uniform(0.02, 2.0) + rng.uniform(-50, 50, 2) for _ in range(20)]
    far = RECT + np.array([5e6, 0.0])
    faces = _faces([*rings, far])
    roofs = _roofs(faces, [Roof(kind)] * 21)
    alone = _faces(rings)
    ref = _roofs(alone, [Roof(kind)] * 20)
    nf = np.diff(faces.model.s_foff.view())
    nf_ref = np.diff(alone.model.s_foff.view())
    assert nf[roofs.indices[:20]].tolist() == nf_ref[ref.indices].tolist()
    np.testing.assert_allclose(
        shell_volumes(faces.model, roofs.indices[:20]),
        shell_volumes(alone.model, ref.indices),
        rtol=1e-12,
    )
    check_roofs(faces.model, faces, roofs, np.full(21, np.inf))


@pytest.mark.parametrize("kind", KINDS)
def test_an_overhang_that_closes_a_short_edge_is_repaired(kind):
    """The mitred overhang makes two consecutive corners meet: they are merged
    (``MergedCorners``), so no edge is used more than twice."""
    faces = _faces([NOTCH])
    roofs = _roofs(faces, [Roof(kind, overhang=NOTCH_CLOSING_OVERHANG)])
    assert roofs.first.labels.get("RoofStatus") in ("MergedCorners", "NoGableEnd")
    check_roofs(faces.model, faces, roofs, [np.inf])
    # the roof keeps its kind (no fallback to a simpler one)
    assert roofs.first.labels.get("RoofFallback") in (None, "hipped", "mansard", "dome")


@pytest.mark.parametrize("kind", KINDS)
def test_duplicate_corners_are_merged(kind):
    ring = np.array([[0, 0], [6, 0], [6, 0], [12, 0], [12, 7], [0, 7]], float)
    try:
        faces = _faces([ring])
    except pgcad.GeometryError:  # pragma: no cover - the face builder refuses them
        pytest.skip("faces with duplicate corners are refused by the face builder")
    roofs = _roofs(faces, [Roof(kind, height=3.0)])
    check_roofs(faces.model, faces, roofs, [3.0])


def test_every_status_is_documented():
    """Every status a roof can carry is in STATUSES and in docs/roofs.md."""
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[2] / "docs" / "roofs.md").read_text()
    for s in STATUSES:
        assert f"`{s}`" in doc, s


@settings(max_examples=40, suppress_health_check=[HealthCheck.too_slow])
@given(
    polys=st.lists(footprint(), min_size=1, max_size=3),
    kind=st.sampled_from(KINDS),
    height=st.one_of(st.none(), st.just(0.0), st.floats(1e-12, 1e4)),
    pitch=st.one_of(st.none(), st.floats(0.01, 89.99)),
    overhang=st.one_of(st.just(0.0), st.floats(0.0, 50.0)),
    direction=st.one_of(st.none(), st.floats(-720, 720)),
    orientation=st.sampled_from([None, "along", "across"]),
)
def test_any_parameters_give_closed_roofs(
    polys, kind, height, pitch, overhang, direction, orientation
):
    """Extreme but legal parameters: never an exception, always closed labelled roofs."""
    polys = valid_polygons(polys)
    if not polys:
        return
    m = pgcad.Model()
    faces = faces_from_polygons(polys, model=m)
    r = Roof(kind, pitch, height, overhang, direction, orientation)
    roofs = _roofs(faces, [r] * len(polys))
    h = np.full(len(polys), np.inf if height is None else height)
    check_roofs(m, faces, roofs, h, zero_ok=True)
    assert set(map(str, roofs.label_values("RoofStatus"))) <= {*STATUSES, "None", "nan"}
