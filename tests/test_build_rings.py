"""The rings of polygons read without a shapely object per ring: GEOS's orientation
from the Rust core (where certain) and the faces built from them as from GEOS's rings."""

from __future__ import annotations

import numpy as np
import shapely

import pgcad
from pgcad import _core
from pgcad.build import faces_from_polygons


def _rings(rng: np.random.Generator, n: int) -> list[np.ndarray]:
    """Closed rings of 3 to 11 points: random, on a coarse grid (flat tops, collinear and
    repeated points), nearly collinear, convex either way far from the origin, tiny."""
    out = []
    for i in range(n):
        k = int(rng.integers(3, 12))
        kind = i % 6
        if kind == 0:
            p = rng.normal(0, 10, (k, 2))
        elif kind == 1:
            p = rng.integers(-2, 3, (k, 2)).astype(float)
        elif kind == 2:
            t = np.sort(rng.uniform(0, 1, k))
            p = np.stack([t, t * 0.5 + rng.normal(0, 1e-13, k)], 1)
        elif kind == 3:
            a = np.sort(rng.uniform(0, 2 * np.pi, k))
            a = a if rng.random() < 0.5 else a[::-1]
            p = np.stack([np.cos(a), np.sin(a)], 1) * 5 + rng.uniform(-3e5, 3e5, 2)
        elif kind == 4:
            p = np.repeat(rng.integers(-1, 2, (k, 2)).astype(float), 2, axis=0)
        else:
            p = rng.normal(0, 1e-9, (k, 2)) + 6.6e6
        out.append(np.vstack([p, p[:1]]))
    return out


def test_ring_orientation_is_geos_where_certain() -> None:
    rings = _rings(np.random.default_rng(1), 12000)
    xy = np.concatenate(rings)
    off = np.r_[0, np.cumsum([len(r) for r in rings])].astype(np.int64)
    got = _core.ring_ccw(xy.reshape(-1), off)
    want = shapely.is_ccw(
        shapely.linearrings(xy, indices=np.repeat(np.arange(len(rings)), np.diff(off)))
    )
    sure = got >= 0
    assert sure.sum() > 0.7 * len(rings) and (got[~sure] == -1).all()
    assert (got[sure].astype(bool) == want[sure]).all()
    # each kind of ring is told for certain somewhere, both ways
    assert {0, 1} <= set(got[sure].tolist())
    # too short or not finite: left to GEOS
    short = _core.ring_ccw(np.array([0.0, 0, 1, 0, 0, 0]), np.array([0, 3]))
    nan = _core.ring_ccw(np.array([0.0, 0, 1, np.nan, 1, 1, 0, 0]), np.array([0, 4]))
    assert short.tolist() == [-1] and nan.tolist() == [-1]


def test_faces_run_as_geos_orients_their_polygons() -> None:
    rng = np.random.default_rng(3)
    polys = []
    for i in range(300):
        c = rng.uniform(-1e5, 1e5, 2)
        outer = shapely.box(*(c - 10), *(c + 10))
        holes = [shapely.box(*(c + d - 1), *(c + d + 1)).exterior for d in ([-5, -5], [5, 5])]
        holes = holes[: i % 3]
        p = shapely.Polygon(outer.exterior, holes)
        polys.append(p if i % 2 else shapely.reverse(p))
    polys.append(shapely.Polygon([(0, 0), (4, 0), (4, 1e-13), (0, 1e-13)]))  # near flat
    g = np.array(polys, dtype=object)
    with pgcad.Model() as m:
        fs = faces_from_polygons(g, model=m, on_invalid="skip")
    want = shapely.orient_polygons(g)
    assert len(fs) == len(g) - 1  # (the near-flat one has no area)
    for f, p in zip(fs, want[:-1], strict=True):
        rings = [p.exterior, *p.interiors]
        got = [np.asarray(w.positions)[:, :2] for w in f.wires]
        assert len(got) == len(rings)
        for a, r in zip(got, rings, strict=True):
            assert np.array_equal(a, np.asarray(r.coords)[:-1])
