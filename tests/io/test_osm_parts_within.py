"""Building parts certainly in their building (the Rust core's exact orientation signs)
agree with GEOS's DE-9IM matrix wherever they decide."""

from __future__ import annotations

import numpy as np
import shapely

from pgcad import _core
from pgcad.io.osm import reader


def _pairs(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Star-shaped buildings (some far from the origin, some clockwise) and parts made
    of runs of their corners (shared nodes and edges), with a point near the middle of
    an edge (inside or outside by 1e-16 to 1e-8 of the coordinates), near a chord, or
    on an edge's computed midpoint."""
    a, b = [], []
    for i in range(n):
        k = int(rng.integers(4, 12))
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
        r = rng.uniform(5, 20, k)
        c = rng.uniform(-3e5, 3e5, 2) if i % 2 else np.zeros(2)
        poly = shapely.Polygon(np.stack([np.cos(ang) * r, np.sin(ang) * r], 1) + c)
        if not poly.is_valid:
            continue
        poly = shapely.reverse(poly) if i % 3 == 0 else poly
        p = shapely.get_coordinates(poly)[:-1]
        m = len(p)
        for t in range(4):
            j, s = int(rng.integers(0, m)), int(rng.integers(2, m))
            sub = [p[(j + q) % m] for q in range(s + 1)]
            e0, e1 = p[j], p[(j + 1) % m]
            if t == 1:
                d = np.array([e0[1] - e1[1], e1[0] - e0[0]]) / np.linalg.norm(e1 - e0)
                off = rng.choice([-1, 1]) * 10.0 ** rng.uniform(-16, -8) * max(np.abs(c).max(), 1)
                sub = [p[(j + 1 + q) % m] for q in range(s)] + [(e0 + e1) / 2 + d * off]
            elif t == 2:
                sub = [*sub, (sub[0] + sub[-1]) / 2 + rng.normal(0, 1e-12, 2)]
            elif t == 3:
                sub = [e0, (e0 + e1) / 2, np.array(poly.centroid.coords[0])]
            part = shapely.Polygon(sub)
            if part.is_valid and part.area > 1e-9:
                a.append(poly)
                b.append(part)
    return np.array(a, dtype=object), np.array(b, dtype=object)


def test_parts_certainly_within_agree_with_geos() -> None:
    a, b = _pairs(np.random.default_rng(7), 2500)
    k = np.arange(len(a))
    sure = reader._certainly_within(b, a, k, k)
    m = shapely.relate(a, b).tolist()
    within = np.array([x[0] == "2" and x[6] == "F" and x[7] == "F" for x in m])
    assert not (sure & ~within).any()
    assert sure.sum() > 0.5 * within.sum()  # most are decided
    # a part with a hole, and a building with one, are left to GEOS
    holed = shapely.box(0, 0, 10, 10).difference(shapely.box(4, 4, 6, 6))
    small = shapely.box(1, 1, 2, 2)
    got = reader._certainly_within(
        np.array([small, holed, small]), np.array([holed, shapely.box(-1, -1, 11, 11)]),
        np.array([0, 1, 2]), np.array([1, 1, 0]),
    )  # fmt: skip
    assert got.tolist() == [True, False, False]


def test_rectilinear_parts_agree_with_geos() -> None:
    # buildings of grid boxes (exact collinear edges, reflex corners) and grid parts
    rng = np.random.default_rng(9)
    a, b = [], []
    for i in range(1500):
        c = rng.uniform(-3e5, 3e5, 2) if i % 2 else np.zeros(2)
        x = rng.integers(0, 6, (3, 2))
        w = x + rng.integers(1, 4, (3, 2))
        poly = shapely.union_all(shapely.box(x[:, 0], x[:, 1], w[:, 0], w[:, 1]))
        if poly.geom_type != "Polygon" or len(poly.interiors):
            continue
        poly = shapely.transform(poly, lambda p, c=c: p + c)
        poly = shapely.reverse(poly) if i % 3 == 0 else poly
        for t in range(5):
            y = rng.integers(0, 7, 2)
            part = shapely.box(*y, *(y + rng.integers(1, 4, 2)))
            if t == 4:
                part = shapely.Polygon([(y[0], y[1]), (y[0] + 2, y[1]), (y[0], y[1] + 2)])
            a.append(poly)
            b.append(shapely.transform(part, lambda p, c=c: p + c))
    a_, b_ = np.array(a, dtype=object), np.array(b, dtype=object)
    k = np.arange(len(a_))
    sure = reader._certainly_within(b_, a_, k, k)
    m = shapely.relate(a_, b_).tolist()
    within = np.array([x[0] == "2" and x[6] == "F" and x[7] == "F" for x in m])
    assert not (sure & ~within).any() and sure.sum() > 0.5 * within.sum()


def test_the_kernel_refuses_inconsistent_arrays() -> None:
    sq = np.array([0.0, 0, 4, 0, 4, 4, 0, 4, 0, 0])
    one, off = np.array([0]), np.array([0, 5])
    assert _core.rings_in_rings(sq, off, sq, off, one, one).tolist() == [True]
    for args in [(sq, np.array([0, 4]), sq, off, one, one), (sq, off, sq, off, one, np.array([1]))]:
        try:
            _core.rings_in_rings(*args)
        except ValueError as e:
            assert "off" in str(e) or "pairs" in str(e)
        else:
            raise AssertionError("accepted")
