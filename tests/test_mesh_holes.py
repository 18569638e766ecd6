"""Triangles of faces with holes (``triangulate_batch_3d``, the monotone sweep and its
earcut fallback): only ring vertices, every one used, the face covered exactly once,
every triangle non-degenerate and wound like the face normal."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from pgcad import _core
from pgcad.testing import star_polygons


def frame(normal_angle: float, tilt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An orthonormal frame ``(u, v, n)``: a wall facing ``normal_angle`` (radians from
    +x), tilted back by ``tilt`` (0: vertical)."""
    h = np.array([np.cos(normal_angle), np.sin(normal_angle), 0.0])
    u = np.array([-h[1], h[0], 0.0])
    n = np.cos(tilt) * h + np.sin(tilt) * np.array([0.0, 0.0, 1.0])
    v = np.cross(n, u)
    return u, v, n


def check_cover(rings2d: list[np.ndarray], coords: np.ndarray, normal: np.ndarray,
                tris: np.ndarray) -> None:  # fmt: skip
    """The triangles of one face: ``n + 2h - 2`` of them, each wound like ``normal``
    and of positive area, their areas summing to the face's, every ring edge used once
    and every other edge by two triangles, once each way (an exact cover)."""
    n, h = len(coords), len(rings2d) - 1
    t = tris.reshape(-1, 3)
    assert len(t) == n + 2 * h - 2
    assert np.array_equal(np.unique(t), np.arange(n))  # only ring vertices, all of them
    cr = np.cross(coords[t[:, 1]] - coords[t[:, 0]], coords[t[:, 2]] - coords[t[:, 0]])
    area2 = cr @ normal
    scale = np.ptp(coords, axis=0).max() ** 2
    assert (area2 > 1e-12 * scale).all()  # wound like the normal, not degenerate
    face = shapely.Polygon(rings2d[0], rings2d[1:]).area
    assert area2.sum() / 2 == pytest.approx(face, rel=1e-9)
    directed = Counter(
        (int(a), int(b)) for tri in t for a, b in zip(tri, np.roll(tri, -1), strict=True)
    )
    assert max(directed.values()) == 1
    ring_edges, start = set(), 0
    for r in rings2d:
        k = np.arange(start, start + len(r))
        ring_edges |= {frozenset(e) for e in zip(k, np.roll(k, -1), strict=True)}
        start += len(r)
    for a, b in directed:
        if frozenset((a, b)) in ring_edges:
            assert (b, a) not in directed  # a ring edge: one triangle
        else:
            assert (b, a) in directed  # inside: two triangles, opposite ways


def triangulate_one(rings2d: list[np.ndarray], u, v, n, origin) -> tuple[np.ndarray, np.ndarray]:
    """``rings2d`` placed in the plane ``origin + x u + y v`` and triangulated with the
    face normal ``n``: the 3D corners and the triangles."""
    pts = np.vstack(rings2d)
    coords = origin + pts[:, :1] * u + pts[:, 1:] * v
    ring_off = np.r_[0, np.cumsum([len(r) for r in rings2d])].astype(np.int64)
    tris, off = _core.triangulate_batch_3d(
        coords.reshape(-1), np.asarray(n, float), ring_off, np.array([0, len(rings2d)])
    )
    assert off.tolist() == [0, len(tris) // 3]
    return coords, tris


@st.composite
def walls_with_windows(draw):  # type: ignore[no-untyped-def]
    """A wall rectangle (with extra corners on its edges where neighbours meet it) and a
    grid of rectangular windows in it, rings wound either way, as 2D rings."""
    rows, cols = draw(st.integers(1, 6)), draw(st.integers(1, 12))
    cw, ch = draw(st.floats(0.5, 4.0)), draw(st.floats(2.0, 4.0))
    w, hgt = cols * cw, rows * ch
    outer = [(0.0, 0.0), (w, 0.0), (w, hgt), (0.0, hgt)]
    extra = draw(st.lists(st.tuples(st.integers(0, 3), st.floats(0.05, 0.95)), max_size=4))
    for side, t in sorted(set(extra), reverse=True):
        a, b = np.array(outer[side]), np.array(outer[(side + 1) % 4])
        outer.insert(side + 1, tuple(a + t * (b - a)))
    if draw(st.booleans()):
        outer = outer[::-1]
    holes = []
    for r in range(rows):
        for c in range(cols):
            if not draw(st.booleans()) and holes:
                continue
            x0 = c * cw + draw(st.floats(0.05, 0.4)) * cw
            x1 = (c + 1) * cw - draw(st.floats(0.05, 0.4)) * cw
            y0 = r * ch + draw(st.floats(0.05, 0.4)) * ch
            y1 = (r + 1) * ch - draw(st.floats(0.05, 0.4)) * ch
            hole = [(x0, y0), (x0, y1), (x1, y1), (x1, y0)]
            holes.append(hole[::-1] if draw(st.booleans()) else hole)
    return [np.array(outer), *(np.array(h) for h in holes)]


@settings(max_examples=150, deadline=None)
@given(
    walls_with_windows(),
    st.floats(-np.pi, np.pi),
    st.sampled_from([0.0, 0.3, np.pi / 2, -np.pi / 2]),
    st.floats(-1e4, 1e4),
    st.booleans(),
)
def test_walls_with_window_grids(rings, facing, tilt, shift, flip):
    u, v, n = frame(facing, tilt)
    if flip:  # seen from the back: the triangles turn with the normal
        u, n = -u, -n
    origin = np.array([shift, -shift / 3, 7.0])
    coords, tris = triangulate_one(rings, u, v, n, origin)
    check_cover(rings, coords, n, tris)


@settings(max_examples=80, deadline=None)
@given(star_polygons(max_vertices=24), st.integers(1, 5), st.floats(0.05, 0.3))
def test_star_polygons_with_holes(ring, k, size):
    # small square holes around the centre of a star polygon, those inside it kept
    poly = shapely.Polygon(ring)
    c = np.asarray(poly.representative_point().coords[0])
    r = size * np.sqrt(poly.area)
    holes = []
    for i in range(k):
        q = c + 2.5 * r * i * np.array([1.0, 0.3])
        hole = q + np.array([[-1.0, -1.0], [-1.0, 1.0], [1.0, 1.0], [1.0, -1.0]]) * r / 2
        box = shapely.Polygon(hole)
        if poly.contains(box.buffer(1e-9)) and not any(
            box.buffer(1e-9).intersects(shapely.Polygon(h)) for h in holes
        ):
            holes.append(hole)
    rings = [np.asarray(ring), *holes]
    u, v, n = frame(0.4, np.pi / 2)
    coords, tris = triangulate_one(rings, u, v, n, np.zeros(3))
    check_cover(rings, coords, n, tris)


def test_a_hole_touching_the_outer_ring_still_covers_the_face():
    # the earcut fallback: the area and windings, whatever path took it
    rings = [
        np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]),
        np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 1.0]]),
    ]
    u, v, n = frame(0.0, np.pi / 2)
    coords, tris = triangulate_one(rings, u, v, n, np.zeros(3))
    t = tris.reshape(-1, 3)
    cr = np.cross(coords[t[:, 1]] - coords[t[:, 0]], coords[t[:, 2]] - coords[t[:, 0]])
    assert (cr @ n > 0).all()
    assert (cr @ n).sum() / 2 == pytest.approx(16 - 1.5, rel=1e-9)
