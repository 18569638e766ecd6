"""Irregular multipolygons: the areas filled even-odd all at once are those of one by one."""

from __future__ import annotations

import numpy as np
import shapely

from pgcad.io.osm.pbf import _even_odd, _even_odd_many


def _ring_sets(rng: np.random.Generator, n: int) -> list[list[shapely.Polygon]]:
    """Rings of ``n`` areas: a shell with holes that touch, overlap, lie outside or cross
    themselves (bow ties), a lone ring, and plain courtyards."""
    out = []
    for i in range(n):
        x, y = rng.uniform(0, 1000, 2)
        shell = shapely.box(x, y, x + 40, y + 30)
        rings = [shell]
        for _ in range(int(rng.integers(0, 5))):
            a, b = rng.uniform(0, 30, 2)
            w = rng.uniform(2, 15)
            kind = i % 4
            if kind == 0:  # a bow tie
                rings.append(
                    shapely.Polygon(
                        [
                            (x + a, y + b),
                            (x + a + w, y + b + w),
                            (x + a + w, y + b),
                            (x + a, y + b + w),
                        ]
                    )
                )
            else:  # a box, inside, touching or overlapping the others and the shell
                rings.append(shapely.box(x + a, y + b, x + a + w, y + b + w * 0.7))
        areas = shapely.area(np.array(rings, dtype=object))
        out.append([rings[k] for k in np.argsort(-areas, kind="stable")])
    out.append([shapely.box(0, 0, 1, 1)])  # one ring
    out.append([shapely.box(0, 0, 10, 10), shapely.box(2, 2, 4, 4), shapely.box(6, 6, 8, 8)])
    return out


def test_areas_at_once_are_those_one_by_one() -> None:
    sets = _ring_sets(np.random.default_rng(3), 60)
    flat = np.array([r for s in sets for r in s], dtype=object)
    size = np.array([len(s) for s in sets])
    lo = np.cumsum(size) - size
    got, n_bad = _even_odd_many(flat, lo, lo + size)
    for i, s in enumerate(sets):
        rings = np.array(s, dtype=object)
        want = _even_odd(rings)
        assert shapely.equals_identical(got[i], want), i
        assert n_bad[i] == int((~shapely.is_valid(rings)).sum())
    assert any(n_bad)  # (some rings were invalid: make_valid ran)
