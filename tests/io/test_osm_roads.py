"""Road surfaces: the roads the Rust core draws get GEOS's own buffer, byte for byte."""

from __future__ import annotations

import numpy as np
import shapely

from pgcad import _core
from pgcad.io.osm import reader, roadrings
from pgcad.io.osm.scan import PointRows
from pgcad.io.report import ImportReport
from pgcad.io.vector import clean_polygons

GEOS = {"cap_style": "flat", "join_style": "mitre", "mitre_limit": 2.0}


def _polylines(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` lines of 2 to 8 points: random walks, some on a coarse grid (straight runs,
    right angles, hairpins), far from the origin."""
    out = []
    for k in rng.integers(2, 9, n).tolist():
        if rng.random() < 0.5:
            p = np.cumsum(rng.normal(0, 10, (k, 2)), 0)
        else:
            p = np.cumsum(rng.integers(-3, 4, (k, 2)), 0).astype(float) * 2.5
        out.append(shapely.LineString(p + rng.uniform(-3e5, 3e5, 2)))
    return np.array(out, dtype=object)


def test_drawn_buffers_are_geos_buffers() -> None:
    rng = np.random.default_rng(11)
    n = 4000
    p0 = rng.uniform(-3e5, 3e5, (n, 2))
    # one-segment lines from 1e-5 m (left to GEOS) to kilometres, then polylines
    p1 = p0 + rng.normal(0, 1, (n, 2)) * 10 ** rng.uniform(-5, 3, (n, 1))
    lines = np.concatenate([shapely.linestrings(np.stack([p0, p1], 1)), _polylines(rng, n)])
    lines[0] = shapely.multilinestrings([[(0, 0), (3, 0)], [(5, 0), (9, 0)]])
    lines[1] = shapely.linestrings([(0, 0, 1), (5, 0, 1)])  # with z
    lines[2] = shapely.linestrings([(0, 0), (5, 0), (5, 5), (0, 0)])  # a ring
    lines[3] = shapely.linestrings([(0, 0), (10, 0), (0, 1)])  # a hairpin: bevelled
    half = rng.uniform(0.5, 6.0, 2 * n)
    half[4] = 0.0
    want = shapely.buffer(lines, half, **GEOS)
    done, rect = roadrings.drawn_buffers(lines, half)
    if shapely.geos_version[:2] != roadrings.DRAWN_GEOS:  # another GEOS: all left to it
        assert len(done) == 0
        return
    # most lines of either kind are drawn; the odd ones are left to GEOS
    assert (done < n).sum() > n // 2 and (done >= n).sum() > n // 4
    assert not np.isin([0, 1, 2, 3, 4], done).any()
    assert shapely.to_wkb(rect).tolist() == shapely.to_wkb(want[done]).tolist()
    ids = [f"way/{i}" for i in range(2 * n)]
    got, src, sure = reader._road_surfaces(lines, half * 2, ids)
    # lines given by their points (none built) draw the same buffers
    pts = shapely.get_coordinates(lines[n:])
    off = np.r_[0, np.cumsum(shapely.get_num_coordinates(lines[n:]))].astype(np.int64)
    lazy = PointRows(np.arange(n, 2 * n), off, pts)
    some = lines.copy()
    some[n:] = None
    d2, r2 = roadrings.drawn_buffers(some, half, lazy)
    assert d2.tolist() == done.tolist()
    assert shapely.to_wkb(r2).tolist() == shapely.to_wkb(rect).tolist()
    g2, s2, sure2 = reader._road_surfaces(some, half * 2, [f"way/{i}" for i in range(2 * n)], lazy)
    # the same surfaces as from GEOS's buffers of every line, cleaned the same way
    ref, rsrc = clean_polygons(want, ids, ImportReport(), assume_valid=True)
    assert len(ref) > n and src.tolist() == rsrc.tolist()
    assert shapely.to_wkb(got).tolist() == shapely.to_wkb(ref).tolist()
    assert s2.tolist() == rsrc.tolist()
    # the drawn surfaces are flagged valid as they are (faces_from_polygons need not test them)
    assert sure.sum() > n // 2 and np.isin(src[sure], done).all()
    assert shapely.is_valid(got[sure]).all() and sure2.tolist() == sure.tolist()
    assert shapely.to_wkb(g2).tolist() == shapely.to_wkb(ref).tolist()


def test_the_kernel_refuses_inconsistent_arrays() -> None:
    xy = np.array([0.0, 0.0, 1.0, 0.0])
    done, n, pts = _core.flat_mitre_buffers(xy, np.array([0, 2]), np.array([0.5]), 2.0)
    assert done.tolist() == [0] and n.tolist() == [5] and len(pts) == 10
    for args in [(xy, np.array([0, 3]), np.array([0.5])), (xy, np.array([0, 2]), np.zeros(2))]:
        try:
            _core.flat_mitre_buffers(*args, 2.0)
        except ValueError as e:
            assert "offsets" in str(e) or "half" in str(e)
        else:
            raise AssertionError("accepted")


def _near_straight(rng: np.random.Generator, half: np.ndarray) -> np.ndarray:
    """Lines of 3 to 11 points turning by tiny angles (shallow corners), some points
    about the simplification tolerance (``half / 100``) apart, one corner pushed aside
    by about that tolerance."""
    out = []
    for d in half.tolist():
        k = int(rng.integers(3, 12))
        tol = d / 100
        near = rng.random(k - 1) < 0.3
        step = np.where(near, tol * rng.uniform(0.5, 2.0, k - 1), rng.uniform(0.01, 30, k - 1))
        ang = np.cumsum(rng.normal(0, 1, k - 1) * 10 ** rng.uniform(-6, -0.5, k - 1))
        p = np.zeros((k, 2))
        p[1:] = np.cumsum(np.stack([np.cos(ang), np.sin(ang)], 1) * step[:, None], 0)
        p[rng.integers(0, k)] += rng.normal(0, tol, 2)
        out.append(shapely.LineString(p + rng.uniform(-3e5, 3e5, 2)))
    return np.array(out, dtype=object)


def test_shallow_corners_far_from_the_previous_point_are_drawn() -> None:
    # GEOS's input simplifier drops a shallow corner only within its tolerance of the
    # corner before it: the lines with shallow corners farther apart are drawn, as GEOS
    rng = np.random.default_rng(5)
    half = rng.uniform(0.5, 6.0, 4000)
    lines = _near_straight(rng, half)
    done, rect = roadrings.drawn_buffers(lines, half)
    if shapely.geos_version[:2] != roadrings.DRAWN_GEOS:
        assert len(done) == 0
        return
    assert (
        shapely.to_wkb(rect).tolist()
        == shapely.to_wkb(shapely.buffer(lines[done], half[done], **GEOS)).tolist()
    )
    xy = [shapely.get_coordinates(g) for g in lines[done]]
    tol = half[done] / 100

    def shallow(a: np.ndarray, t: float) -> bool:
        for k in range(2, len(a) - 1):
            s, e = a[k - 1], a[k + 1]
            v = e - s
            u = np.clip((a[k] - s) @ v / (v @ v), 0, 1)
            if np.linalg.norm(a[k] - (s + u * v)) < t:
                return True
        return False

    drawn_shallow = sum(shallow(a, t) for a, t in zip(xy, tol.tolist(), strict=True))
    assert drawn_shallow > 300  # (the old rule left every line with a shallow corner to GEOS)
