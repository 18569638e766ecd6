"""The one validation of polygon rings that every face builder shares.

A face is a planar outer ring and holes inside it. Before a face is stored, its rings are
repaired where the repair is unambiguous and refused otherwise:

* consecutive duplicate corners (closer than ``DUPLICATE_REL`` times the face's size) and
  collinear spikes (a corner where the ring turns back on itself) are removed, repeatedly,
  and counted;
* a ring left with fewer than 3 corners, an outer ring of zero area (below
  ``AREA_REL`` times the squared size), a corner farther than ``PLANAR_REL`` times
  ``max(size, 1)`` from the outer ring's plane, a self-intersecting ring, or a hole not
  inside its outer ring (or overlapping another hole) refuses the face.

"Size" is the largest extent of the face's own outer ring: no threshold depends on the
other faces of a batch or on where the face lies.

Two implementations give identical verdicts (the same floating-point operations in the
same order): :func:`check_ring` and :func:`check_face` for one face at a time (what
``Face`` calls: no numpy call on a tiny array; a horizontal ring with nothing to repair,
the usual footprint, is decided by ``pgcad._core.check_flat_ring``, a Rust port of
``_check_flat``, everything else in pure Python) and
:func:`pgcad.validation_batch.validate_rings` in numpy for batches (what the bulk builders
call). Simplicity is tested by pairwise segment tests for rings of
up to ``SMALL_RING`` corners and by GEOS for longer ones and for faces with holes, in both.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import shapely

from pgcad._core import check_flat_face, check_flat_ring
from pgcad.errors import GeometryError

__all__ = [
    "AREA_REL",
    "check_flat_ring",
    "DUPLICATE_REL",
    "GeometryWarning",
    "PLANAR_REL",
    "SMALL_RING",
    "SPIKE_REL",
    "FaceFix",
    "RingFix",
    "RING_PAIRS",
    "SPIKE2",
    "check_face",
    "check_ring",
    "hole_reason",
    "meet_message",
]

#: Corners closer than this times the face's size are duplicates.
DUPLICATE_REL = 1e-9
#: A corner is a spike when the sine of its turning angle is below this and it turns back.
SPIKE_REL = 1e-9
#: An outer ring whose area is at most this times the squared size is degenerate.
AREA_REL = 1e-12
#: Corners may lie this times ``max(size, 1)`` off the outer ring's plane.
PLANAR_REL = 1e-7
#: Rings of at most this many corners are tested for simplicity pair by pair.
SMALL_RING = 12

#: Squared spike threshold (compared with squared sines).
SPIKE2 = SPIKE_REL * SPIKE_REL


class GeometryWarning(UserWarning):
    """Geometry was repaired (duplicate corners or spikes removed) on construction.

    Examples
    --------
    >>> import warnings, pgcad
    >>> vs = [pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)]
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     f = pgcad.Face(pgcad.Wire(vs, closed=True))
    >>> caught[0].category.__name__, len(f.vertices)
    ('GeometryWarning', 3)
    """


Point = tuple[float, float, float]


@dataclass
class RingFix:
    """What :func:`check_ring` found for one valid ring.

    Attributes
    ----------
    kept : list of int
        Positions (in the input) of the corners kept, in order.
    normal : (3,) tuple of float
        Unit normal (right-hand rule of the ring's order).
    area : float
        Area of the ring.
    centroid : (3,) tuple of float
        Area centroid.

    Examples
    --------
    >>> fix = check_ring([(0, 0, 0), (2, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0)])
    >>> fix.kept, fix.area, fix.normal
    ([0, 2, 3, 4], 4.0, (0.0, 0.0, 1.0))
    """

    kept: list[int]
    normal: Point
    area: float
    centroid: Point

    @property
    def removed(self) -> int:
        """Number of corners removed (duplicates and spikes)."""
        return self.input_corners - len(self.kept)

    input_corners: int = 0


def _pairs(m: int) -> list[tuple[int, int]]:
    """The non-adjacent edge pairs of a ring of ``m`` corners (edge i runs i -> i + 1)."""
    return [(i, j) for i in range(m) for j in range(i + 2, m) if not (i == 0 and j == m - 1)]


#: The non-adjacent edge pairs of rings of 0..SMALL_RING corners.
RING_PAIRS = [_pairs(m) for m in range(SMALL_RING + 1)]


def _clean(
    xs: Sequence[float], ys: Sequence[float], zs: Sequence[float], tol2: float
) -> list[int] | None:
    """Remove consecutive duplicates, then spikes, until neither is left; ``None`` when
    nothing is removed (the usual case, one pass)."""
    idx = list(range(len(xs)))
    first = True
    while True:
        m = len(idx)
        px = [xs[i] for i in idx]
        py = [ys[i] for i in idx]
        pz = [zs[i] for i in idx]
        ex = [b - a for a, b in zip(px, px[1:] + px[:1], strict=True)]
        ey = [b - a for a, b in zip(py, py[1:] + py[:1], strict=True)]
        ez = [b - a for a, b in zip(pz, pz[1:] + pz[:1], strict=True)]
        keep = [
            i
            for i, dx, dy, dz in zip(idx, ex, ey, ez, strict=True)
            if dx * dx + dy * dy + dz * dz > tol2
        ]
        changed = len(keep) != m
        if changed:
            idx, m = keep, len(keep)
            px = [xs[i] for i in idx]
            py = [ys[i] for i in idx]
            pz = [zs[i] for i in idx]
            ex = [b - a for a, b in zip(px, px[1:] + px[:1], strict=True)]
            ey = [b - a for a, b in zip(py, py[1:] + py[:1], strict=True)]
            ez = [b - a for a, b in zip(pz, pz[1:] + pz[:1], strict=True)]
        keep = []
        for k in range(m):
            ux, uy, uz = ex[k - 1], ey[k - 1], ez[k - 1]
            vx, vy, vz = ex[k], ey[k], ez[k]
            cx, cy, cz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
            if (
                cx * cx + cy * cy + cz * cz
                <= SPIKE2 * (ux * ux + uy * uy + uz * uz) * (vx * vx + vy * vy + vz * vz)
                and ux * vx + uy * vy + uz * vz < 0
            ):
                changed = True
            else:
                keep.append(idx[k])
        if not changed:
            return None if first else idx
        idx, first = keep, False


def _hit(
    ax: float, ay: float, bx: float, by: float, cx: float, cy: float, dx: float, dy: float
) -> bool:
    """Whether the closed segments ab and cd share a point (bounding boxes, then exact
    orientation tests)."""
    if (
        max(ax, bx) < min(cx, dx)
        or max(cx, dx) < min(ax, bx)
        or max(ay, by) < min(cy, dy)
        or max(cy, dy) < min(ay, by)
    ):
        return False
    d1 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    d2 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    d3 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    d4 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    if ((d1 > 0 and d2 < 0) or (d1 < 0 and d2 > 0)) and (
        (d3 > 0 and d4 < 0) or (d3 < 0 and d4 > 0)
    ):
        return True
    return (
        (d1 == 0 and min(cx, dx) <= ax <= max(cx, dx) and min(cy, dy) <= ay <= max(cy, dy))
        or (d2 == 0 and min(cx, dx) <= bx <= max(cx, dx) and min(cy, dy) <= by <= max(cy, dy))
        or (d3 == 0 and min(ax, bx) <= cx <= max(ax, bx) and min(ay, by) <= cy <= max(ay, by))
        or (d4 == 0 and min(ax, bx) <= dx <= max(ax, bx) and min(ay, by) <= dy <= max(ay, by))
    )


def _convex(us: Any, vs: Any) -> bool:
    """Whether a projected ring is strictly convex and winds once: every turn strictly to
    the same side, and its edges' u components change sign exactly twice (a simple ring,
    no pairwise test needed)."""
    eu = [b - a for a, b in zip(us, us[1:] + us[:1], strict=True)]
    ev = [b - a for a, b in zip(vs, vs[1:] + vs[:1], strict=True)]
    pos = neg = 0
    for k in range(len(eu)):
        t = eu[k - 1] * ev[k] - ev[k - 1] * eu[k]
        if t > 0:
            pos += 1
        elif t < 0:
            neg += 1
        else:
            return False
    if pos and neg:
        return False
    signs = [e > 0 for e in eu if e != 0]
    changes = 0
    for k in range(len(signs)):
        if signs[k - 1] != signs[k]:
            changes += 1
    return changes == 2


def _relative(xs: list[float], ys: list[float], zs: list[float]) -> tuple[list[float], ...]:
    """The corners relative to the first one (as the batch path computes them)."""
    x0, y0, z0 = xs[0], ys[0], zs[0]
    return [x - x0 for x in xs], [y - y0 for y in ys], [z - z0 for z in zs]


def _vector_area(rx: list[float], ry: list[float], rz: list[float]) -> tuple[float, float, float]:
    """Half the Newell sum of a ring of relative corners: the vector area, whose length is
    the area (the same operations, in the same order, as the batch path)."""
    sx = sy = sz = 0.0
    for ax, ay, az, bx, by, bz in zip(
        rx, ry, rz, rx[1:] + rx[:1], ry[1:] + ry[:1], rz[1:] + rz[:1], strict=True
    ):
        sx += ay * bz - az * by
        sy += az * bx - ax * bz
        sz += ax * by - ay * bx
    return sx / 2, sy / 2, sz / 2


def meet_message(p: list[Point], q2: list[tuple[float, float]], m: int, i: int, j: int) -> str:
    """Where edges ``i`` and ``j`` of a ring meet, as a message (3-D, on edge ``i``).

    Examples
    --------
    >>> p = [(0.0, 0.0, 0.0), (2.0, 2.0, 0.0), (2.0, 0.0, 0.0), (0.0, 2.0, 0.0)]
    >>> meet_message(p, [q[:2] for q in p], 4, 0, 2)
    'self-intersects: edges 0 and 2 meet at (1.0, 1.0, 0.0)'
    """
    (ax, ay), (bx, by) = q2[i], q2[(i + 1) % m]
    (cx, cy), (dx, dy) = q2[j], q2[(j + 1) % m]
    den = (bx - ax) * (dy - cy) - (by - ay) * (dx - cx)
    if den != 0:
        t = ((cx - ax) * (dy - cy) - (cy - ay) * (dx - cx)) / den
    else:  # collinear overlap: the first end of edge j on edge i
        span = (bx - ax) ** 2 + (by - ay) ** 2
        t = ((cx - ax) * (bx - ax) + (cy - ay) * (by - ay)) / span if span else 0.0
    t = min(max(t, 0.0), 1.0)
    a, b = p[i], p[(i + 1) % m]
    at = tuple(round(a[c] + t * (b[c] - a[c]), 9) for c in range(3))
    return f"self-intersects: edges {i} and {j} meet at {at}"


def _drop_axis(nx: float, ny: float, nz: float) -> int:
    ax, ay, az = abs(nx), abs(ny), abs(nz)
    if ax >= ay and ax >= az:
        return 0
    return 1 if ay >= az else 2


def _check_flat(xs: Any, ys: Any, z: float, size: float) -> RingFix | None:
    """:func:`check_ring` of a horizontal ring with nothing to repair, in one pass (the
    same floating-point operations as the general path, whose z terms are exact zeros
    here); ``None`` when a corner must be removed (the general path repairs it)."""
    tol = DUPLICATE_REL * size
    tol2 = tol * tol
    n = len(xs)
    x0, y0 = xs[0], ys[0]
    ux, uy = x0 - xs[-1], y0 - ys[-1]
    sz = cx = cy = 0.0
    pos = neg = changes = 0
    first = last = None  # signs of the first and latest edges with a non-zero x
    nxs, nys = xs[1:] + xs[:1], ys[1:] + ys[:1]
    for x, y, x1, y1 in zip(xs, ys, nxs, nys, strict=True):
        vx, vy = x1 - x, y1 - y
        vv = vx * vx + vy * vy
        if not vv > tol2:
            return None
        cz = ux * vy - uy * vx
        if cz * cz <= SPIKE2 * (ux * ux + uy * uy) * vv and ux * vx + uy * vy < 0:
            return None
        if cz > 0:
            pos += 1
        elif cz < 0:
            neg += 1
        if vx != 0:
            s = vx > 0
            if last is None:
                first = s
            elif s != last:
                changes += 1
            last = s
        ax, ay, bx, by = x - x0, y - y0, x1 - x0, y1 - y0
        t = ax * by - ay * bx
        sz += t
        cx += t * (ax + bx)
        cy += t * (ay + by)
        ux, uy = vx, vy
    if last is not None and last != first:
        changes += 1
    vz = sz / 2
    area = math.sqrt(vz * vz)
    if not area > AREA_REL * size * size:
        raise GeometryError("is degenerate: its area is zero")
    nz = vz / area
    if not (pos == n or neg == n) or changes != 2:
        for i, j in RING_PAIRS[n] if n <= SMALL_RING else ():
            i1, j1 = (i + 1) % n, (j + 1) % n
            if _hit(xs[i], ys[i], xs[i1], ys[i1], xs[j], ys[j], xs[j1], ys[j1]):
                pts = [(x, y, z) for x, y in zip(xs, ys, strict=True)]
                raise GeometryError(meet_message(pts, list(zip(xs, ys, strict=True)), n, i, j))
        if n > SMALL_RING:
            q2 = list(zip(xs, ys, strict=True))
            if not shapely.is_simple(shapely.linearrings(q2)):
                why = shapely.is_valid_reason(shapely.Polygon(q2))
                raise GeometryError(f"self-intersects ({why})")
    w = 3 * sz  # the fan's centroid (the sign of the normal cancels out)
    return RingFix(list(range(n)), (0.0, 0.0, nz), area, (x0 + cx / w, y0 + cy / w, z), n)


def check_ring(points: Sequence[Sequence[float]]) -> RingFix:
    """Validate and repair one ring (pure Python; the single-ring twin of
    :func:`pgcad.validation_batch.validate_rings`).

    Parameters
    ----------
    points : list of (x, y, z) tuples
        The ring's corners in order, without a repeated closing point, all finite.

    Returns
    -------
    RingFix
        The corners kept and the ring's normal, area and centroid.

    Raises
    ------
    GeometryError
        The ring is degenerate, not planar or self-intersecting (the message completes
        "the ring ...").

    Examples
    --------
    >>> fix = check_ring([(0, 0, 0), (2, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0)])
    >>> fix.kept, fix.area, fix.normal, fix.removed
    ([0, 2, 3, 4], 4.0, (0.0, 0.0, 1.0), 1)
    """
    n = len(points)
    if n == 0:
        raise GeometryError("has no corners")
    try:
        flat = check_flat_ring(points)  # the horizontal fast path, in the Rust core
    except (TypeError, ValueError):  # not (x, y, z) numbers: the Python path says why
        flat = None
    if flat is not None:
        nz, area, cx, cy, cz = flat
        return RingFix(list(range(n)), (0.0, 0.0, nz), area, (cx, cy, cz), n)
    xs: Any
    ys: Any
    zs: Any
    xs, ys, zs = zip(*points, strict=True)
    zlo, zhi = min(zs), max(zs)
    size = max(max(xs) - min(xs), max(ys) - min(ys), zhi - zlo)
    if zlo == zhi and n >= 3:
        fix = _check_flat(xs, ys, zlo, size)
        if fix is not None:
            return fix
    tol = DUPLICATE_REL * size
    cleaned = _clean(xs, ys, zs, tol * tol)
    if cleaned is None:
        idx = list(range(n))
    else:
        idx = cleaned
        xs, ys, zs = [xs[i] for i in idx], [ys[i] for i in idx], [zs[i] for i in idx]
    m = len(idx)
    if m < 3:
        raise GeometryError(
            f"is degenerate (zero area): {m} corners left after removing duplicates and spikes"
        )
    if cleaned is not None:
        size = max(max(xs) - min(xs), max(ys) - min(ys), max(zs) - min(zs))
    x0, y0, z0 = xs[0], ys[0], zs[0]
    rx, ry, rz = _relative(xs, ys, zs)
    vx, vy, vz = _vector_area(rx, ry, rz)
    area = math.sqrt(vx * vx + vy * vy + vz * vz)
    if not area > AREA_REL * size * size:
        raise GeometryError("is degenerate: its area is zero")
    nx, ny, nz = vx / area, vy / area, vz / area
    ptol = PLANAR_REL * max(size, 1.0)
    for k, (ax, ay, az) in enumerate(zip(rx, ry, rz, strict=True)):
        dev = abs(ax * nx + ay * ny + az * nz)
        if dev > ptol:
            q = (xs[k], ys[k], zs[k])
            raise GeometryError(f"is not planar: corner {idx[k]} at {q} is {dev:.3g} off its plane")
    drop = _drop_axis(nx, ny, nz)
    cols = (xs, ys, zs)
    us, vs = cols[(drop + 1) % 3], cols[(drop + 2) % 3]
    if m <= SMALL_RING:
        if not _convex(us, vs):
            for i, j in RING_PAIRS[m]:
                i1, j1 = (i + 1) % m, (j + 1) % m
                if _hit(us[i], vs[i], us[i1], vs[i1], us[j], vs[j], us[j1], vs[j1]):
                    pts = list(zip(xs, ys, zs, strict=True))
                    raise GeometryError(meet_message(pts, list(zip(us, vs, strict=True)), m, i, j))
    else:
        q2 = list(zip(us, vs, strict=True))
        if not shapely.is_simple(shapely.linearrings(q2)):
            raise GeometryError(f"self-intersects ({shapely.is_valid_reason(shapely.Polygon(q2))})")
    # area centroid of the triangle fan from the first corner
    w = cx = cy = cz = 0.0
    for k in range(1, m - 1):
        ax, ay, az, bx, by, bz = rx[k], ry[k], rz[k], rx[k + 1], ry[k + 1], rz[k + 1]
        t = (ay * bz - az * by) * nx + (az * bx - ax * bz) * ny + (ax * by - ay * bx) * nz
        w += t
        cx += t * (ax + bx)
        cy += t * (ay + by)
        cz += t * (az + bz)
    w *= 3
    return RingFix(idx, (nx, ny, nz), area, (x0 + cx / w, y0 + cy / w, z0 + cz / w), n)


@dataclass
class FaceFix:
    """What :func:`check_face` found for a valid face with holes.

    Attributes
    ----------
    kept : list of list of int
        Per ring (outer first), the positions of the corners kept.
    hole_flip : list of bool
        Per hole, whether it runs like the outer ring (to be reversed).
    normal, area, centroid
        The face's unit normal, area (holes subtracted) and area centroid.
    removed : int
        Corners removed in all rings.

    Examples
    --------
    >>> sq = [(0, 0, 0), (4, 0, 0), (4, 4, 0), (0, 4, 0)]
    >>> hole = [(1, 1, 0), (1, 2, 0), (2, 2, 0), (2, 1, 0)]
    >>> fix = check_face([sq, hole])
    >>> fix.kept, fix.hole_flip, fix.area, fix.removed
    ([[0, 1, 2, 3], [0, 1, 2, 3]], [False], 15.0, 0)
    """

    kept: list[list[int]]
    hole_flip: list[bool]
    normal: Point
    area: float
    centroid: Point
    removed: int


def _fan(xs: Sequence[float], ys: Sequence[float], zs: Sequence[float], n: Point) -> tuple:
    """Signed doubled area along ``n`` and the area centroid of a ring (triangle fan)."""
    x0, y0, z0 = xs[0], ys[0], zs[0]
    w = cx = cy = cz = 0.0
    for k in range(1, len(xs) - 1):
        ax, ay, az = xs[k] - x0, ys[k] - y0, zs[k] - z0
        bx, by, bz = xs[k + 1] - x0, ys[k + 1] - y0, zs[k + 1] - z0
        t = (ay * bz - az * by) * n[0] + (az * bx - ax * bz) * n[1] + (ax * by - ay * bx) * n[2]
        w += t
        cx += t * (ax + bx)
        cy += t * (ay + by)
        cz += t * (az + bz)
    if w == 0:
        return 0.0, (x0, y0, z0)
    return w, (x0 + cx / (3 * w), y0 + cy / (3 * w), z0 + cz / (3 * w))


def check_face(rings: Sequence[Sequence[Sequence[float]]]) -> FaceFix:
    """Validate and repair a face with holes (horizontal faces with rings apart in the
    Rust core, the others in pure Python; the twin of
    :func:`pgcad.validation_batch.validate_rings` for one face: the same verdicts).

    Parameters
    ----------
    rings : sequence of rings of (x, y, z)
        The outer ring, then the holes, each without a repeated closing point.

    Raises
    ------
    GeometryError
        With the same reason :func:`pgcad.validation_batch.validate_rings` gives.

    Examples
    --------
    >>> sq = [(0, 0, 0), (4, 0, 0), (4, 4, 0), (0, 4, 0)]
    >>> hole = [(1, 1, 0), (2, 1, 0), (2, 2, 0), (1, 2, 0)]
    >>> fix = check_face([sq, hole])
    >>> fix.area, fix.hole_flip, fix.normal
    (15.0, [True], (0.0, 0.0, 1.0))
    """
    for r in rings:
        if len(r) < 3:
            raise GeometryError(f"a ring with {len(r)} corners (a ring needs >= 3)")
    try:
        fast = check_flat_face(rings)  # the horizontal fast path, in the Rust core
    except (TypeError, ValueError):  # not (x, y, z) numbers: the Python path says why
        fast = None
    if fast is not None:
        normal, area, centroid, flips = fast
        return FaceFix([list(range(len(r))) for r in rings], flips, normal, area, centroid, 0)
    cols = [tuple(zip(*r, strict=True)) for r in rings]
    xs: Any
    ys: Any
    zs: Any
    xs, ys, zs = cols[0]
    size = max(max(xs) - min(xs), max(ys) - min(ys), max(zs) - min(zs))
    tol = DUPLICATE_REL * size
    kept: list[list[int]] = []
    clean: list[tuple[Sequence[float], Sequence[float], Sequence[float]]] = []
    removed = 0
    for k, (cx_, cy_, cz_) in enumerate(cols):
        idx = _clean(cx_, cy_, cz_, tol * tol)
        if idx is None:
            idx = list(range(len(cx_)))
        else:
            removed += len(cx_) - len(idx)
        if len(idx) < 3:
            what = "the outer ring" if k == 0 else f"hole {k - 1}"
            raise GeometryError(
                f"{what} is degenerate (zero area): {len(idx)} corners left after removing "
                "duplicates and spikes"
            )
        kept.append(idx)
        clean.append(([cx_[i] for i in idx], [cy_[i] for i in idx], [cz_[i] for i in idx]))
    xs, ys, zs = clean[0]
    if removed:
        size = max(max(xs) - min(xs), max(ys) - min(ys), max(zs) - min(zs))
    x0, y0, z0 = xs[0], ys[0], zs[0]
    rx, ry, rz = _relative(xs, ys, zs)
    vx, vy, vz = _vector_area(rx, ry, rz)
    area = math.sqrt(vx * vx + vy * vy + vz * vz)
    if not area > AREA_REL * size * size:
        raise GeometryError("the outer ring is degenerate: its area is zero")
    n = (vx / area, vy / area, vz / area)
    ptol = PLANAR_REL * max(size, 1.0)
    flat = all(min(c[2]) == max(c[2]) == z0 for c in clean)  # deviations are exact zeros
    for k, (qx, qy, qz) in enumerate([] if flat else clean):
        for j in range(len(qx)):
            dev = abs((qx[j] - x0) * n[0] + (qy[j] - y0) * n[1] + (qz[j] - z0) * n[2])
            if dev > ptol:
                q = (qx[j], qy[j], qz[j])
                raise GeometryError(
                    f"not planar: corner {kept[k][j]} of ring {k} at {q} is {dev:.3g} off its plane"
                )
    drop = _drop_axis(*n)
    u, v = (drop + 1) % 3, (drop + 2) % 3
    proj = [list(zip(c[u], c[v], strict=True)) for c in clean]
    poly = shapely.Polygon(proj[0], proj[1:])
    if not poly.is_valid:
        raise GeometryError(hole_reason(poly))
    w_o, c_o = _fan(*clean[0], n)
    flips, total, acc = [], w_o, [c * w_o for c in c_o]
    for c in clean[1:]:
        w, cen = _fan(*c, n)
        flips.append(w > 0)
        total -= abs(w)
        acc = [a - b * abs(w) for a, b in zip(acc, cen, strict=True)]
    centroid = (acc[0] / total, acc[1] / total, acc[2] / total)
    return FaceFix(kept, flips, n, total / 2, centroid, removed)


def hole_reason(poly: shapely.Polygon) -> str:
    """Why a polygon with holes is invalid, naming the first hole at fault.

    Examples
    --------
    >>> outer = [(0, 0), (10, 0), (10, 10), (0, 10)]
    >>> hole_reason(shapely.Polygon(outer, [[(20, 20), (21, 20), (21, 21)]]))
    'hole 0 is not inside the outer ring'
    """
    shell = shapely.Polygon(poly.exterior)
    if not shell.is_valid:
        return f"the outer ring self-intersects ({shapely.is_valid_reason(shell)})"
    for i, h in enumerate(poly.interiors):
        hp = shapely.Polygon(h)
        if not hp.is_valid:
            return f"hole {i} self-intersects ({shapely.is_valid_reason(hp)})"
        if not shell.contains(hp):
            return f"hole {i} is not inside the outer ring"
    return f"invalid holes ({shapely.is_valid_reason(poly)})"
