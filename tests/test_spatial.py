"""Spatial awareness: index, queries, neighbour-dependent values, ConnectNeighbors, streets."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import pgcad
from pgcad import F, ShapeList, ShapeType
from pgcad.build import faces_from_polygons
from pgcad.ops import ConnectNeighbors, StreetContext


@pytest.fixture
def grid(model):
    boxes = [
        shapely.box(x * 12, y * 12, x * 12 + 10, y * 12 + 10) for x in range(5) for y in range(5)
    ]
    return faces_from_polygons(boxes)


def test_queries(grid):
    centre = grid[12]  # (2, 2)
    assert len(centre.neighbors(2.9)) == 8  # 4 at 2 m across a gap, 4 diagonal at 2.83 m
    assert len(centre.neighbors(2.5)) == 4
    assert len(centre.neighbors(2.0)) == 4
    assert len(grid.within(0.0, of=(25, 25, 0))) == 1
    assert grid.containing((25, 25)) == ShapeList([centre])
    assert len(grid.containing((25, 25, 5))) == 0  # outside the z range
    assert grid.nearest((0, 0), k=2)[0] == grid[0]
    assert len(grid.intersecting(centre)) == 1


def test_index_follows_new_shapes(grid):
    m = grid.model
    assert len(grid[0].neighbors(1.0)) == 0
    extra = faces_from_polygons([shapely.box(10.5, 0, 11.5, 1)])
    assert extra.first in grid[0].neighbors(1.0)
    assert len(pgcad.spatial.index_of(m, ShapeType.FACE).chunks) >= 2


def test_neighbour_dependent_values(grid):
    counts = F.neighbor_count(2.0).evaluate(grid)
    assert counts.reshape(5, 5)[2, 2] == 4 and counts.reshape(5, 5)[0, 0] == 2
    out = pgcad.FaceExtrusion("E", grid).set_value(F.neighbor_count(2.0) * 3 + 1).apply()
    assert sorted(set(out.of_type(ShapeType.SHELL).volumes.round(6))) == [700.0, 1000.0, 1300.0]
    by_lambda = grid.where(lambda f: len(f.neighbors(2.0)) == 4)
    assert by_lambda == grid.where(F.neighbor_count(2.0) == 4)


def test_connect_neighbors(model):
    vs = ShapeList([pgcad.Vertex(x, y) for x in range(3) for y in range(3)])
    out = ConnectNeighbors("Net", vs).set_value(1.01).apply()
    edges = out.of_type(ShapeType.EDGE)
    assert len(edges) == 12
    assert (edges.label_values("Distance") == 1.0).all()
    assert len(edges.labeled(Operation="Net")) == 12


def test_street_context_on_walls(model):
    fp = faces_from_polygons([shapely.box(0, 0, 10, 8)])
    road = pgcad.Wire([pgcad.Vertex(-50, -6), pgcad.Vertex(50, -6)])
    road.add_label(name="Main Street")
    walls = (
        pgcad.FaceExtrusion("E", fp)
        .set_value(6.0)
        .apply()
        .unfold(ShapeType.FACE)
        .labeled(Location="Side")
    )
    StreetContext("Street", walls).set_value(ShapeList([road])).apply()
    front = walls.labeled(Street="Front")
    assert len(front) == 1 and front.first.normal.is_close((0, -1, 0))
    assert front.first.labels.get("StreetDistance") == pytest.approx(6.0)
    assert front.first.labels.get("StreetName") == "Main Street"
    assert len(walls.labeled(Street="Back")) == 1 and len(walls.labeled(Street="Side")) == 2


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.tuples(*[st.integers(-20, 20)] * 2, *[st.integers(0, 6)] * 2), max_size=60),
    st.lists(st.tuples(*[st.integers(-20, 20)] * 2, *[st.integers(0, 6)] * 2), max_size=60),
)
def test_box_pairs_are_the_pairs_of_an_strtree(qs, ts) -> None:  # type: ignore[no-untyped-def]
    """The box pairs of the Rust grid are the pairs an STRtree of the same envelopes
    gives (touching and zero-width boxes included), sorted by query then tree box."""
    from pgcad.spatial import box_pairs

    def boxes(rows):  # type: ignore[no-untyped-def]
        b = np.array([(x, y, x + w, y + h) for x, y, w, h in rows], float).reshape(-1, 4)
        return b / 4.0

    q, t = boxes(qs), boxes(ts)
    i, j = box_pairs(q, t)
    if len(t) and len(q):
        tree = shapely.STRtree([shapely.LineString([b[:2], b[2:]]) for b in t])
        wi, wj = tree.query(shapely.box(q[:, 0], q[:, 1], q[:, 2], q[:, 3]))
        order = np.lexsort((wj, wi))
        wi, wj = wi[order], wj[order]
    else:
        wi = wj = np.zeros(0, np.int64)
    assert i.tolist() == wi.tolist() and j.tolist() == wj.tolist()


def test_points_in_faces_answers_as_geos() -> None:
    """The ray-crossing kernel gives shapely's ``intersects_xy`` of the face polygons,
    for points inside, outside, in holes, on edges and on corners (or says unsure)."""
    from pgcad import _core
    from pgcad.geometry import face_corners
    from pgcad.spatial import geometries

    rng = np.random.default_rng(11)
    polys = []
    for _ in range(40):
        c = rng.uniform(-100, 100, 2)
        p = shapely.Point(c).buffer(rng.uniform(3, 20), quad_segs=int(rng.integers(1, 5)))
        if rng.random() < 0.5:
            p = p.difference(shapely.Point(c).buffer(1.5, quad_segs=1))
        polys.append(p)
    fs = faces_from_polygons(polys, model=pgcad.Model())
    m, faces = fs.model, fs.indices
    verts, L, ring_face, _ = face_corners(m, faces)
    xy = m.pos.view()[verts, :2]
    mid = (xy + xy[np.r_[1 : len(xy), 0]]) / 2  # (some not on their ring: fine)
    pts = np.vstack([rng.uniform(-120, 120, (3000, 2)), xy, mid, [[-1e-300, 0.0]]])
    pi = np.repeat(np.arange(len(pts)), len(faces))
    pf = np.tile(np.arange(len(faces)), len(pts))
    flag = _core.points_in_faces(
        pts.reshape(-1), pi, pf, np.ascontiguousarray(xy).reshape(-1),
        np.concatenate([[0], np.cumsum(L)]), np.searchsorted(ring_face, np.arange(len(faces) + 1)),
    )  # fmt: skip
    want = shapely.intersects_xy(geometries(m, 3, faces)[pf], pts[pi, 0], pts[pi, 1])
    sure = flag >= 0
    assert sure.mean() > 0.99 and want.sum() > 1000
    assert np.array_equal(flag[sure] == 1, want[sure])


def test_box_pairs_few_against_many_same_pairs_in_order() -> None:
    """A few query boxes against many tree boxes (the grid built on the few): the pairs
    and their order (by query, then tree box) are those of the grid of the many."""
    from pgcad import _core
    from pgcad.spatial import box_pairs

    rng = np.random.default_rng(3)
    lo = rng.uniform(0, 100, (2000, 2))
    t = np.hstack([lo, lo + rng.uniform(0, 5, (2000, 2))])
    q = np.hstack([lo[:20], lo[:20] + 3.0])
    i, j = box_pairs(q, t)
    wi, wj = _core.box_pairs(q.reshape(-1), t.reshape(-1))
    assert len(i) > 20 and i.tolist() == wi.tolist() and j.tolist() == wj.tolist()


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_nearest_face_in_plan_answers_as_nearest_in_plan_of_the_face_polygons(seed):
    import shapely.affinity

    from pgcad.spatial import geometries, nearest_face_in_plan, nearest_in_plan

    rng = np.random.default_rng(seed)
    polys = []
    for _ in range(int(rng.integers(1, 12))):
        x, y = rng.uniform(-50, 50, 2)
        w, h = rng.uniform(2, 30, 2)
        p = shapely.box(x, y, x + w, y + h).buffer(float(rng.uniform(0, 3)), quad_segs=2)
        if rng.random() < 0.4:  # a courtyard
            p = p.difference(shapely.box(x + w / 4, y + h / 4, x + w / 2, y + h / 2))
        polys.append(shapely.affinity.rotate(p, float(rng.uniform(0, 90))))
    fs = faces_from_polygons(polys, model=pgcad.Model())
    # points anywhere, on corners (distance 0) and inside faces
    pts = np.vstack([rng.uniform(-90, 90, (60, 2)), fs.model.pos.view()[:5, :2]])
    for d in (np.inf, 10.0):
        want = nearest_in_plan(geometries(fs.model, int(ShapeType.FACE), fs.indices), pts, d)
        got = nearest_face_in_plan(fs.model, fs.indices, pts, d)
        for w, g in zip(want, got, strict=True):
            assert np.array_equal(w, g, equal_nan=True)


def test_nearest_segments_is_every_segment_tried() -> None:
    """The grid search answers as trying every segment (segments, points on them and far
    away, with and without a maximum distance; ties to the lowest segment)."""
    from pgcad import _core

    rng = np.random.default_rng(21)
    a = rng.uniform(-500, 500, (600, 2))
    b = a + rng.normal(0, 8, (600, 2)) * (rng.random((600, 1)) < 0.9)
    p = np.vstack([rng.uniform(-600, 600, (800, 2)), a[:100], [[1e5, 0.0]]])
    d = b - a
    l2 = (d * d).sum(1)
    t = np.where(l2 > 0, ((p[:, None] - a) * d).sum(2) / np.where(l2 > 0, l2, 1), 0).clip(0, 1)
    c = a + t[..., None] * d
    d2 = ((p[:, None] - c) ** 2).sum(2)  # (points, segments), the kernel's own arithmetic
    best = d2.argmin(1)  # (the first of equal minima: the lowest segment)
    for md in (np.inf, 25.0, 0.0):
        seg, dist, closest = _core.nearest_segments(
            a.reshape(-1), np.ascontiguousarray(b).reshape(-1), p.reshape(-1), md
        )
        hit = d2[np.arange(len(p)), best] <= md * md
        assert np.array_equal(seg, np.where(hit, best, -1))
        assert np.array_equal(dist[hit], np.sqrt(d2[np.arange(len(p)), best])[hit])
        assert np.array_equal(closest.reshape(-1, 2)[hit], c[np.arange(len(p)), best][hit])
        assert np.isinf(dist[~hit]).all() and np.isnan(closest.reshape(-1, 2)[~hit]).all()
