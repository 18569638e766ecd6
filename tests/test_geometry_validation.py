"""The shared ring validation: one verdict for the pure-Python and the numpy paths."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pgcad import GeometryError
from pgcad.validation import SMALL_RING, check_ring
from pgcad.validation_batch import validate_rings


def _single(points):
    """Verdict of the pure-Python path: (kept, area) or the error message."""
    try:
        fix = check_ring(points)
    except GeometryError as e:
        return "error", str(e)
    return fix.kept, fix.area


def _batch(points):
    v = validate_rings(np.array(points, float).reshape(-1, 3), [len(points)], [1])
    if v.reasons:
        return "error", v.reasons[0]
    return v.corner_source.tolist(), v


coord = st.integers(-6, 6).map(float)
rings_2d = st.lists(st.tuples(coord, coord), min_size=3, max_size=SMALL_RING + 4)
tilt = st.sampled_from([(0.0, 0.0), (0.5, 0.0), (0.25, -0.5)])


@settings(max_examples=400, deadline=None)
@given(rings_2d, tilt)
def test_single_and_batch_paths_agree(ring, slope):
    a, b = slope
    pts = [(x, y, a * x + b * y) for x, y in ring]
    single, batch = _single(pts), _batch(pts)
    assert (single[0] == "error") == (batch[0] == "error"), (single, batch)
    if single[0] != "error":
        assert single[0] == batch[0]


@settings(max_examples=200, deadline=None)
@given(st.lists(rings_2d, min_size=1, max_size=8))
def test_batch_verdicts_do_not_depend_on_the_batch(rings):
    pts = [[(x, y, 0.0) for x, y in r] for r in rings]
    flat = np.array([p for r in pts for p in r], float)
    v = validate_rings(flat, [len(r) for r in pts], np.ones(len(pts), int))
    for i, r in enumerate(pts):
        assert (i in v.reasons) == (_single(r)[0] == "error")


@settings(max_examples=200, deadline=None)
@given(st.integers(3, 40), st.floats(0.1, 1e4), st.floats(-5e6, 5e6))
def test_valid_polygons_keep_their_area(n, r, x0):
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pts = [(x0 + r * math.cos(t), r * math.sin(t), 0.0) for t in a]
    fix = check_ring(pts)
    expected = 0.5 * n * r * r * math.sin(2 * math.pi / n)
    assert fix.area == pytest.approx(expected, rel=1e-6)
    assert fix.kept == list(range(n)) and fix.normal == (0.0, 0.0, 1.0)


@pytest.mark.parametrize(
    ("ring", "kept"),
    [
        ([(0, 0), (4, 0), (4, 0), (4, 3), (0, 3)], [0, 2, 3, 4]),  # consecutive duplicate
        ([(0, 0), (4, 0), (4, 3), (0, 3), (0, 0)], [0, 1, 2, 3]),  # closing point repeated
        ([(0, 0), (4, 0), (6, 0), (4, 0), (4, 3), (0, 3)], [0, 3, 4, 5]),  # spike
        ([(0, 0), (4, 0), (4, 3), (4, 5), (4, 3), (0, 3)], [0, 1, 4, 5]),  # spike
        ([(0, 0), (4, 0), (4, 3), (2, 3), (0, 3)], [0, 1, 2, 3, 4]),  # straight: kept
    ],
)
def test_repairs(ring, kept):
    pts = [(float(x), float(y), 0.0) for x, y in ring]
    assert check_ring(pts).kept == kept
    assert _batch(pts)[0] == kept


@pytest.mark.parametrize(
    ("ring", "message"),
    [
        ([(0, 0), (1, 0), (2, 0)], "degenerate"),
        ([(0, 0), (1, 1), (1, 1), (0, 0)], "degenerate"),
        ([(0, 0), (4, 4), (4, 0), (0, 2)], r"self-intersects: edges 0 and 2 meet at \(1\.33"),
        ([(0, 0), (4, 0), (4, 4), (2, 0), (0, 4)], "self-intersects"),  # touches edge 0
        ([(0, 0), (4, 0), (2, 2), (4, 4), (0, 4), (2, 2)], "self-intersects"),  # figure 8
    ],
)
def test_refusals(ring, message):
    pts = [(float(x), float(y), 0.0) for x, y in ring]
    with pytest.raises(GeometryError, match=message):
        check_ring(pts)
    assert message.split(":")[0].split(" ")[0] in _batch(pts)[1]


def test_long_rings_use_geos_in_both_paths():
    a = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    star = [  # {15/2}: every turn to the left, but it winds twice
        (math.cos(4 * math.pi * i / 15), math.sin(4 * math.pi * i / 15), 0.0) for i in range(15)
    ]
    circle = [(math.cos(t), math.sin(t), 0.0) for t in a]
    assert _single(circle)[0] == list(range(30)) == _batch(circle)[0]
    bowtie = list(circle)
    bowtie[3], bowtie[20] = bowtie[20], bowtie[3]
    assert _single(bowtie)[0] == "error" and _batch(bowtie)[0] == "error"
    assert _single(star)[0] == "error" and _batch(star)[0] == "error"


def test_thresholds_are_per_face_not_per_batch():
    box = [(0, 0, 0), (0.3, 0, 0), (0.3, 0.3, 0), (0, 0.3, 0)]
    far = [(5e6, 0, 0), (5e6 + 10, 0, 0), (5e6 + 10, 10, 0), (5e6, 10, 0)]
    v = validate_rings(np.array(box + far, float), [4, 4], [1, 1])
    assert v.reasons == {} and v.face_source.tolist() == [0, 1]
    tiny = [(0, 0, 0), (1e-4, 0, 0), (1e-4, 1e-4, 0), (0, 1e-4, 0)]
    v = validate_rings(np.array(tiny + far, float), [4, 4], [1, 1])
    assert v.reasons == {}


def test_non_finite_corner_costs_only_its_face():
    sq = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    bad = [(0, 0, 0), (1, np.nan, 0), (0, 1, 0)]
    v = validate_rings(np.array(sq + bad + sq, float), [4, 3, 4], [1, 1, 1])
    assert list(v.reasons) == [1] and "non-finite" in v.reasons[1]
    assert v.face_source.tolist() == [0, 2]


def test_holes_inside_and_oriented():
    outer = [(0, 0, 0), (10, 0, 0), (10, 10, 0), (0, 10, 0)]
    hole_ccw = [(2, 2, 0), (4, 2, 0), (4, 4, 0), (2, 4, 0)]
    outside = [(20, 20, 0), (22, 20, 0), (22, 22, 0)]
    crossing = [(8, 8, 0), (12, 8, 0), (12, 9, 0)]
    v = validate_rings(np.array(outer + hole_ccw, float), [4, 4], [2])
    assert v.reasons == {} and v.hole_flip.tolist() == [False, True]
    for hole in (outside, crossing):
        v = validate_rings(np.array(outer + hole, float), [4, 3], [2])
        assert "hole 0" in v.reasons[0] or "invalid holes" in v.reasons[0]


def test_star_with_all_turns_one_way_is_not_convex():
    hept = [(math.cos(4 * math.pi * i / 7), math.sin(4 * math.pi * i / 7), 0.0) for i in range(7)]
    assert _single(hept)[0] == "error" and _batch(hept)[0] == "error"


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.tuples(coord, coord), min_size=3, max_size=8),
    st.lists(st.lists(st.tuples(coord, coord), min_size=3, max_size=5), min_size=1, max_size=2),
    tilt,
)
def test_face_with_holes_single_and_batch_agree(outer, holes, slope):
    from pgcad.validation import check_face

    a, b = slope
    rings = [[(x, y, a * x + b * y) for x, y in r] for r in [outer, *holes]]
    try:
        fix = check_face(rings)
        single = [k for r in fix.kept for k in r]
    except GeometryError:
        single = None
    flat = np.array([p for r in rings for p in r], float)
    v = validate_rings(flat, [len(r) for r in rings], [len(rings)])
    batch = None if v.reasons else v.corner_source.tolist()
    if single is not None:  # kept positions per ring -> flat corner indices
        starts = np.cumsum([0] + [len(r) for r in rings]).tolist()
        single = [starts[i] + k for i, r in enumerate(fix.kept) for k in r]
    assert single == batch


def _both_paths(fn, arg):
    """``fn(arg)`` through the Rust fast path and through pure Python only."""
    import pgcad.validation as validation

    def run():
        try:
            return fn(arg)
        except GeometryError as e:
            return str(e)

    fast = run()
    with pytest.MonkeyPatch.context() as m:
        m.setattr(validation, "check_flat_ring", lambda points: None)
        m.setattr(validation, "check_flat_face", lambda rings: None)
        slow = run()
    return fast, slow


real = st.floats(-1e3, 1e3, allow_nan=False, allow_subnormal=False)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(real, real), min_size=3, max_size=SMALL_RING + 6), real)
def test_rust_fast_path_equals_the_python_path(ring, z):
    """Bit for bit: the same kept corners, normal, area and centroid, or the same error."""
    fast, slow = _both_paths(check_ring, [(x, y, z) for x, y in ring])
    assert fast == slow


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.tuples(coord, coord), min_size=3, max_size=8),
    st.lists(st.lists(st.tuples(coord, coord), min_size=3, max_size=5), min_size=1, max_size=3),
    st.floats(0.01, 100.0),
)
def test_rust_face_fast_path_equals_the_python_path(outer, holes, scale):
    from pgcad.validation import check_face

    rings = [[(x * scale, y * scale, 1.5) for x, y in r] for r in [outer, *holes]]
    fast, slow = _both_paths(check_face, rings)
    if isinstance(fast, str) or isinstance(slow, str):
        assert fast == slow
    else:
        assert (fast.kept, fast.hole_flip, fast.removed) == (
            slow.kept,
            slow.hole_flip,
            slow.removed,
        )
        assert fast.normal == slow.normal and fast.area == slow.area
        assert fast.centroid == slow.centroid
