"""Test helpers for pgcad users and developers: hypothesis strategies of polygons.

Requires ``hypothesis`` (a dev dependency). The strategies give 2D rings as
``(n, 2) float64`` arrays, counter-clockwise, non-self-intersecting.

Examples
--------
>>> from hypothesis import given
>>> @given(rectilinear_polygons())
... def test_ccw(ring):
...     assert ring_area(ring) > 0
>>> test_ccw()
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "convex_polygons",
    "lshape",
    "rectilinear_polygons",
    "ring_area",
    "star_polygons",
    "tshape",
    "ushape",
]


def ring_area(ring: NDArray[np.float64]) -> float:
    """Signed shoelace area of an ``(n, 2)`` ring (positive counter-clockwise).

    Examples
    --------
    >>> ring_area(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]))
    2.0
    >>> ring_area(lshape()[::-1])  # clockwise: negative
    -50.0
    """
    x, y = ring[:, 0], ring[:, 1]
    return float(0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def lshape(w: float = 10, h: float = 8, a: float = 4, b: float = 3) -> NDArray[np.float64]:
    """An L-shaped ring ``(6, 2)``: a ``w x h`` box minus its upper-right ``(w-a) x (h-b)``.

    Examples
    --------
    >>> ring = lshape(10, 8, 4, 3)
    >>> ring.shape, ring.dtype, ring_area(ring)
    ((6, 2), dtype('float64'), 50.0)
    """
    return np.array([[0, 0], [w, 0], [w, b], [a, b], [a, h], [0, h]], dtype=float)


def tshape(w: float = 12, h: float = 10, stem: float = 4, bar: float = 3) -> NDArray[np.float64]:
    """A T-shaped ring ``(8, 2)``.

    Examples
    --------
    >>> ring = tshape()
    >>> ring.shape, ring_area(ring)
    ((8, 2), 64.0)
    """
    x0, x1 = (w - stem) / 2, (w + stem) / 2
    return np.array(
        [
            [x0, 0],
            [x1, 0],
            [x1, h - bar],
            [w, h - bar],
            [w, h],
            [0, h],
            [0, h - bar],
            [x0, h - bar],
        ],
        dtype=float,
    )


def ushape(w: float = 12, h: float = 10, arm: float = 3, base: float = 3) -> NDArray[np.float64]:
    """A U-shaped ring ``(8, 2)``.

    Examples
    --------
    >>> ring = ushape()
    >>> ring.shape, ring_area(ring)
    ((8, 2), 78.0)
    """
    return np.array(
        [[0, 0], [w, 0], [w, h], [w - arm, h], [w - arm, base], [arm, base], [arm, h], [0, h]],
        dtype=float,
    )


def _strategies():  # type: ignore[no-untyped-def]
    from hypothesis import strategies as st

    return st


def rectilinear_polygons(max_steps: int = 6):  # type: ignore[no-untyped-def]
    """Random rectilinear (staircase-union) polygons as ``(n, 2)`` CCW rings.

    Built as the union of a random set of grid rectangles touching the x axis and
    y axis staircase, so the ring is simple; coordinates are integers times a scale.

    Examples
    --------
    >>> from hypothesis import given
    >>> @given(rectilinear_polygons(max_steps=4))
    ... def test_axis_aligned(ring):
    ...     d = np.diff(np.vstack([ring, ring[:1]]), axis=0)
    ...     assert ((d[:, 0] == 0) | (d[:, 1] == 0)).all() and ring_area(ring) > 0
    >>> test_axis_aligned()
    """
    st = _strategies()

    @st.composite
    def build(draw):  # type: ignore[no-untyped-def]
        n = draw(st.integers(1, max_steps))
        widths = draw(st.lists(st.integers(1, 5), min_size=n, max_size=n))
        heights = draw(st.lists(st.integers(1, 6), min_size=n, max_size=n))
        scale = draw(st.sampled_from([0.5, 1.0, 3.0, 10.0]))
        xs = np.cumsum([0, *widths]) * scale
        pts = [(xs[0], 0.0), (xs[-1], 0.0)]
        for i in range(n - 1, -1, -1):
            pts.append((xs[i + 1], heights[i] * scale))
            pts.append((xs[i], heights[i] * scale))
        ring = np.array(pts, dtype=float)
        # Drop collinear / repeated corners.
        keep = []
        m = len(ring)
        for k in range(m):
            a, b, c = ring[k - 1], ring[k], ring[(k + 1) % m]
            if np.allclose(a, b):
                continue
            cr = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
            if abs(cr) > 1e-12:
                keep.append(k)
        return ring[keep]

    return build()


def convex_polygons(min_vertices: int = 3, max_vertices: int = 24):  # type: ignore[no-untyped-def]
    """Random convex polygons (points on an ellipse at sorted random angles).

    Examples
    --------
    >>> from hypothesis import given
    >>> @given(convex_polygons(max_vertices=8))
    ... def test_convex(ring):
    ...     assert ring.ndim == 2 and ring.shape[1] == 2 and 3 <= len(ring) <= 8
    ...     assert ring_area(ring) > 0
    >>> test_convex()
    """
    st = _strategies()

    @st.composite
    def build(draw):  # type: ignore[no-untyped-def]
        n = draw(st.integers(min_vertices, max_vertices))
        angles = sorted(set(draw(st.lists(st.floats(0, 6.28), min_size=n, max_size=n))))
        if len(angles) < 3 or max(np.diff([*angles, angles[0] + 2 * np.pi])) > 3.0:
            angles = list(np.linspace(0, 2 * np.pi, max(n, 3), endpoint=False))
        rx = draw(st.floats(1, 50))
        ry = draw(st.floats(1, 50))
        a = np.array(angles)
        return np.column_stack([rx * np.cos(a), ry * np.sin(a)])

    return build()


def star_polygons(max_vertices: int = 30):  # type: ignore[no-untyped-def]
    """Random star-shaped (radially monotone) simple polygons, often concave.

    Examples
    --------
    >>> from hypothesis import given
    >>> import shapely
    >>> @given(star_polygons(max_vertices=12))
    ... def test_simple(ring):
    ...     assert shapely.Polygon(ring).is_valid and ring_area(ring) > 0
    >>> test_simple()
    """
    st = _strategies()

    @st.composite
    def build(draw):  # type: ignore[no-untyped-def]
        n = draw(st.integers(3, max_vertices))
        radii = np.array(draw(st.lists(st.floats(1, 20), min_size=n, max_size=n)))
        a = np.linspace(0, 2 * np.pi, n, endpoint=False)
        return np.column_stack([radii * np.cos(a), radii * np.sin(a)])

    return build()
