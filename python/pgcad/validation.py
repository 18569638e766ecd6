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
same order): :func:`check_ring` in pure Python for one ring at a time (what ``Face``
calls: no numpy call on a tiny array) and :func:`validate_rings` in numpy for batches
(what the bulk builders call). Simplicity is tested by pairwise segment tests for rings of
up to ``SMALL_RING`` corners and by GEOS for longer ones and for faces with holes, in both.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from pgcad._arrays import offsets_from_lengths
from pgcad.errors import GeometryError

__all__ = [
    "AREA_REL",
    "DUPLICATE_REL",
    "GeometryWarning",
    "PLANAR_REL",
    "SMALL_RING",
    "SPIKE_REL",
    "FaceFix",
    "RingFix",
    "RingValidation",
    "check_face",
    "check_ring",
    "validate_rings",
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

_SPIKE2 = SPIKE_REL * SPIKE_REL


class GeometryWarning(UserWarning):
    """Geometry was repaired (duplicate corners or spikes removed) on construction."""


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


_PAIRS = [_pairs(m) for m in range(SMALL_RING + 1)]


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
                <= _SPIKE2 * (ux * ux + uy * uy + uz * uz) * (vx * vx + vy * vy + vz * vz)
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


def _meet(p: list[Point], q2: list[tuple[float, float]], m: int, i: int, j: int) -> str:
    """Where edges ``i`` and ``j`` of a ring meet, as a message (3-D, on edge ``i``)."""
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
        if cz * cz <= _SPIKE2 * (ux * ux + uy * uy) * vv and ux * vx + uy * vy < 0:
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
        for i, j in _PAIRS[n] if n <= SMALL_RING else ():
            i1, j1 = (i + 1) % n, (j + 1) % n
            if _hit(xs[i], ys[i], xs[i1], ys[i1], xs[j], ys[j], xs[j1], ys[j1]):
                pts = [(x, y, z) for x, y in zip(xs, ys, strict=True)]
                raise GeometryError(_meet(pts, list(zip(xs, ys, strict=True)), n, i, j))
        if n > SMALL_RING:
            q2 = list(zip(xs, ys, strict=True))
            if not shapely.is_simple(shapely.linearrings(q2)):
                why = shapely.is_valid_reason(shapely.Polygon(q2))
                raise GeometryError(f"self-intersects ({why})")
    w = 3 * sz  # the fan's centroid (the sign of the normal cancels out)
    return RingFix(list(range(n)), (0.0, 0.0, nz), area, (x0 + cx / w, y0 + cy / w, z), n)


def check_ring(points: Sequence[Sequence[float]]) -> RingFix:
    """Validate and repair one ring (pure Python; the single-ring twin of
    :func:`validate_rings`).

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
    rx = [x - x0 for x in xs]
    ry = [y - y0 for y in ys]
    rz = [z - z0 for z in zs]
    sx = sy = sz = 0.0
    for ax, ay, az, bx, by, bz in zip(
        rx, ry, rz, rx[1:] + rx[:1], ry[1:] + ry[:1], rz[1:] + rz[:1], strict=True
    ):
        sx += ay * bz - az * by
        sy += az * bx - ax * bz
        sz += ax * by - ay * bx
    vx, vy, vz = sx / 2, sy / 2, sz / 2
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
            for i, j in _PAIRS[m]:
                i1, j1 = (i + 1) % m, (j + 1) % m
                if _hit(us[i], vs[i], us[i1], vs[i1], us[j], vs[j], us[j1], vs[j1]):
                    pts = list(zip(xs, ys, zs, strict=True))
                    raise GeometryError(_meet(pts, list(zip(us, vs, strict=True)), m, i, j))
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
    """Validate and repair a face with holes (pure Python; the twin of
    :func:`validate_rings` for one face: the same verdicts).

    Parameters
    ----------
    rings : sequence of rings of (x, y, z)
        The outer ring, then the holes, each without a repeated closing point.

    Raises
    ------
    GeometryError
        With the same reason :func:`validate_rings` gives.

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
    sx = sy = sz = 0.0
    rx = [x - x0 for x in xs]
    ry = [y - y0 for y in ys]
    rz = [z - z0 for z in zs]
    for ax, ay, az, bx, by, bz in zip(
        rx, ry, rz, rx[1:] + rx[:1], ry[1:] + ry[:1], rz[1:] + rz[:1], strict=True
    ):
        sx += ay * bz - az * by
        sy += az * bx - ax * bz
        sz += ax * by - ay * bx
    vx, vy, vz = sx / 2, sy / 2, sz / 2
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
        raise GeometryError(_hole_reason(poly))
    w_o, c_o = _fan(*clean[0], n)
    flips, total, acc = [], w_o, [c * w_o for c in c_o]
    for c in clean[1:]:
        w, cen = _fan(*c, n)
        flips.append(w > 0)
        total -= abs(w)
        acc = [a - b * abs(w) for a, b in zip(acc, cen, strict=True)]
    centroid = (acc[0] / total, acc[1] / total, acc[2] / total)
    return FaceFix(kept, flips, n, total / 2, centroid, removed)


@dataclass
class RingValidation:
    """The verdict of :func:`validate_rings` on a batch of faces, and the repaired rings of
    the valid ones.

    Attributes
    ----------
    positions : (c', 3) float64
        Corners of the valid faces' rings after repair, ring after ring.
    corner_source : (c',) int64
        Input corner of each kept corner.
    ring_lengths : (r',) int64
        Corners per kept ring.
    rings_per_face : (k',) int64
        Rings per valid face (outer first).
    face_source : (k',) int64
        Input face of each valid face.
    normals : (k', 3) float64
        Unit normal of each valid face's outer ring.
    hole_flip : (r',) bool
        Hole rings wound like their outer ring (to be reversed before storing).
    removed : (k,) int64
        Corners removed per input face (duplicates and spikes).
    reasons : dict of int to str
        Why each refused input face was refused.
    """

    positions: NDArray[np.float64]
    corner_source: NDArray[np.int64]
    ring_lengths: NDArray[np.int64]
    rings_per_face: NDArray[np.int64]
    face_source: NDArray[np.int64]
    normals: NDArray[np.float64]
    hole_flip: NDArray[np.bool_]
    removed: NDArray[np.int64]
    reasons: dict[int, str] = field(default_factory=dict)

    @property
    def ok(self) -> NDArray[np.bool_]:
        """``(k,) bool`` whether each input face is valid."""
        out = np.ones(len(self.removed), dtype=bool)
        out[list(self.reasons)] = False
        return out


def _reduce_rings(
    x: NDArray[np.float64], lengths: NDArray[np.int64], op: np.ufunc
) -> NDArray[np.float64]:
    """``op.reduceat`` of a 1-D ``x`` over consecutive runs of ``lengths`` (empty: 0)."""
    out = np.zeros(len(lengths))
    nz = lengths > 0
    if nz.any():
        starts = offsets_from_lengths(lengths)[:-1]
        out[nz] = op.reduceat(x, starts[nz])
    return out


def _ring_size(p: NDArray[np.float64], lengths: NDArray[np.int64]) -> NDArray[np.float64]:
    ext = [
        _reduce_rings(c, lengths, np.maximum) - _reduce_rings(c, lengths, np.minimum)
        for c in (np.ascontiguousarray(p[:, i]) for i in range(3))
    ]
    return np.maximum(np.maximum(ext[0], ext[1]), ext[2])


def _next_prev(lengths: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    total = int(lengths.sum())
    nxt = np.arange(1, total + 1, dtype=np.int64)
    ends = np.cumsum(lengths)
    nz = lengths > 0
    nxt[ends[nz] - 1] = (ends - lengths)[nz]
    prv = np.arange(-1, total - 1, dtype=np.int64)
    prv[(ends - lengths)[nz]] = ends[nz] - 1
    return nxt, prv


def _clean_batch(
    pos: NDArray[np.float64], lengths: NDArray[np.int64], tol2: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Vectorized :func:`_clean`: kept corner indices and the new ring lengths
    (``tol2`` per ring)."""
    R = len(lengths)
    keep_idx = np.arange(len(pos), dtype=np.int64)
    L = lengths.copy()
    cols = [np.ascontiguousarray(pos[:, i]) for i in range(3)]
    cring = np.repeat(np.arange(R), L)
    while True:
        x, y, z = (c[keep_idx] for c in cols) if len(keep_idx) != len(pos) else cols
        nxt, prv = _next_prev(L)
        dx, dy, dz = x[nxt] - x, y[nxt] - y, z[nxt] - z
        dup = dx * dx + dy * dy + dz * dz > tol2[cring]
        changed = not dup.all()
        if changed:
            keep_idx, cring = keep_idx[dup], cring[dup]
            L = np.bincount(cring, minlength=R)
            x, y, z = (c[keep_idx] for c in cols)
            nxt, prv = _next_prev(L)
            dx, dy, dz = x[nxt] - x, y[nxt] - y, z[nxt] - z
        ux, uy, uz = dx[prv], dy[prv], dz[prv]  # the edge into each corner
        cx = uy * dz - uz * dy
        cy = uz * dx - ux * dz
        cz = ux * dy - uy * dx
        uu = ux * ux + uy * uy + uz * uz
        vv = dx * dx + dy * dy + dz * dz
        spike = (cx * cx + cy * cy + cz * cz <= _SPIKE2 * uu * vv) & (
            ux * dx + uy * dy + uz * dz < 0
        )
        if spike.any():
            changed = True
            keep_idx, cring = keep_idx[~spike], cring[~spike]
            L = np.bincount(cring, minlength=R)
        if not changed:
            return keep_idx, L


def _hit_batch(a: NDArray, b: NDArray, c: NDArray, d: NDArray) -> NDArray[np.bool_]:
    """Vectorized :func:`_hit` over ``(n, 2)`` segment end arrays."""
    ax, ay, bx, by = a[:, 0], a[:, 1], b[:, 0], b[:, 1]
    cx, cy, dx, dy = c[:, 0], c[:, 1], d[:, 0], d[:, 1]
    d1 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    d2 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    d3 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    d4 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    proper = (((d1 > 0) & (d2 < 0)) | ((d1 < 0) & (d2 > 0))) & (
        ((d3 > 0) & (d4 < 0)) | ((d3 < 0) & (d4 > 0))
    )

    def on(p: NDArray, q: NDArray, r: NDArray) -> NDArray[np.bool_]:
        return (
            (np.minimum(p[:, 0], q[:, 0]) <= r[:, 0])
            & (r[:, 0] <= np.maximum(p[:, 0], q[:, 0]))
            & (np.minimum(p[:, 1], q[:, 1]) <= r[:, 1])
            & (r[:, 1] <= np.maximum(p[:, 1], q[:, 1]))
        )

    apart = (
        (np.maximum(ax, bx) < np.minimum(cx, dx))
        | (np.maximum(cx, dx) < np.minimum(ax, bx))
        | (np.maximum(ay, by) < np.minimum(cy, dy))
        | (np.maximum(cy, dy) < np.minimum(ay, by))
    )
    return ~apart & (
        proper
        | ((d1 == 0) & on(c, d, a))
        | ((d2 == 0) & on(c, d, b))
        | ((d3 == 0) & on(a, b, c))
        | ((d4 == 0) & on(a, b, d))
    )


def _small_rings_simple(
    q2: NDArray[np.float64], starts: NDArray[np.int64], m: int
) -> tuple[NDArray[np.bool_], NDArray[np.int64]]:
    """For rings of ``m`` corners starting at ``starts``: simple, and the first bad pair."""
    bad = np.zeros(len(starts), dtype=bool)
    first = np.full(len(starts), -1, dtype=np.int64)
    corners = starts[:, None] + np.arange(m)
    q = q2[corners]  # (g, m, 2)
    e = np.roll(q, -1, axis=1) - q
    eu, ev = e[..., 0], e[..., 1]
    t = np.roll(eu, 1, axis=1) * ev - np.roll(ev, 1, axis=1) * eu
    turns_one_way = (t > 0).all(axis=1) | (t < 0).all(axis=1)
    todo = np.flatnonzero(~turns_one_way | ~_winds_once_batch(eu))
    for k, (i, j) in enumerate(_PAIRS[m]):
        s = starts[todo]
        h = _hit_batch(q2[s + i], q2[s + (i + 1) % m], q2[s + j], q2[s + (j + 1) % m])
        hit = todo[h]
        first[hit[~bad[hit]]] = k
        bad[hit] = True
    return ~bad, first


def _winds_once_batch(eu: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether the edges' u components ``(g, m)`` change sign exactly twice around each
    ring (zeros skipped): with all turns to one side, the ring winds once."""
    g = eu.shape[0]
    nz = eu != 0
    ring = np.repeat(np.arange(g), nz.sum(axis=1))
    signs = eu[nz] > 0
    nxt, _ = _next_prev(np.bincount(ring, minlength=g))
    changes = np.bincount(ring, signs != signs[nxt], minlength=g)
    return np.asarray(changes == 2)


def validate_rings(
    positions: ArrayLike, ring_lengths: ArrayLike, rings_per_face: ArrayLike
) -> RingValidation:
    """Validate and repair the rings of many faces at once (numpy; the batch twin of
    :func:`check_ring`, with identical verdicts).

    Parameters
    ----------
    positions : (c, 3) float64
        Corners of every ring, ring after ring (no repeated closing point).
    ring_lengths : (r,) int
        Corners per ring.
    rings_per_face : (k,) int
        Rings per face, outer ring first.

    Returns
    -------
    RingValidation
        The repaired rings of the valid faces, and why the others were refused.

    Raises
    ------
    GeometryError
        Only if the arrays do not describe faces at all (inconsistent lengths).

    Examples
    --------
    >>> sq = [[0, 0, 0], [4, 0, 0], [4, 4, 0], [0, 4, 0]]
    >>> out = [[5, 5, 0], [6, 5, 0], [6, 6, 0]]  # a "hole" outside its outer ring
    >>> dup = [[0, 0, 0], [1, 0, 0], [1, 0, 0], [0, 1, 0]]
    >>> v = validate_rings(np.array(sq + out + dup, float), [4, 3, 4], [2, 1])
    >>> v.face_source.tolist(), v.removed.tolist(), v.ring_lengths.tolist()
    ([1], [0, 1], [3])
    >>> v.reasons[0]
    'hole 0 is not inside the outer ring'
    """
    pos = np.ascontiguousarray(positions, dtype=np.float64).reshape(-1, 3)
    L = np.asarray(ring_lengths, dtype=np.int64).reshape(-1)
    rpf = np.asarray(rings_per_face, dtype=np.int64).reshape(-1)
    k, R, C = len(rpf), len(L), len(pos)
    if (L < 0).any() or (rpf < 0).any() or int(L.sum()) != C or int(rpf.sum()) != R:
        raise GeometryError(
            f"inconsistent ring arrays: {C} corners for ring lengths summing to {L.sum()}, "
            f"{R} rings for faces needing {rpf.sum()}"
        )
    reasons: dict[int, str] = {}
    if k == 0 or C == 0:
        e = np.zeros(0, np.int64)
        for f in range(k):
            reasons[f] = "has no ring" if rpf[f] == 0 else "the outer ring has no corners"
        return RingValidation(
            np.zeros((0, 3)),
            e,
            e,
            e,
            e,
            np.zeros((0, 3)),
            np.zeros(0, bool),
            np.zeros(k, np.int64),
            reasons,
        )
    ring_face = np.repeat(np.arange(k), rpf)
    cring = np.repeat(np.arange(R), L)
    face_first = offsets_from_lengths(rpf)[:-1]
    is_outer = np.zeros(R, dtype=bool)
    is_outer[face_first[rpf > 0]] = True
    bad: NDArray[np.bool_] = np.asarray(rpf < 1)
    for f in np.flatnonzero(bad).tolist():
        reasons[f] = "has no ring"
    for r in np.flatnonzero(L < 3).tolist():
        f = int(ring_face[r])
        reasons.setdefault(f, f"a ring with {L[r]} corners (a ring needs >= 3)")
        bad[f] = True
    finite: NDArray[np.bool_] = np.asarray(np.isfinite(pos).all(axis=1))
    if not finite.all():
        c = np.flatnonzero(~finite)
        for f, cc in zip(ring_face[cring[c]].tolist(), c.tolist(), strict=True):
            reasons.setdefault(f, f"corner {cc} has non-finite coordinates")
        bad[ring_face[cring[c]]] = True
        pos = np.where(finite[:, None], pos, 0.0)
    # duplicates are judged against the outer ring's size before repair
    size0 = _ring_size(pos, L)[face_first.clip(0, max(R - 1, 0))] if R else np.zeros(k)
    size0 = np.where(rpf > 0, size0, 0.0) if k else size0
    tol = DUPLICATE_REL * size0
    keep, L2 = _clean_batch(pos, L, (tol * tol)[ring_face])
    removed = np.bincount(ring_face, weights=L - L2, minlength=k).astype(np.int64)
    untouched = len(keep) == C  # the usual case: nothing removed
    p = pos if untouched else pos[keep]
    cring2 = np.repeat(np.arange(R), L2)
    short = L2 < 3
    if short.any():
        for r in np.flatnonzero(short).tolist():
            f = int(ring_face[r])
            what = "the outer ring" if is_outer[r] else f"hole {r - face_first[f] - 1}"
            reasons.setdefault(
                f,
                f"{what} is degenerate (zero area): {L2[r]} corners left after removing "
                "duplicates and spikes",
            )
        bad[ring_face[short]] = True
    # vector areas (fan from the first corner of every ring)
    start2 = offsets_from_lengths(L2)[:-1]
    nxt, _ = _next_prev(L2)
    x, y, z = (np.ascontiguousarray(p[:, i]) for i in range(3))
    first_c = start2[cring2]
    ax, ay, az = x - x[first_c], y - y[first_c], z - z[first_c]
    bx, by, bz = ax[nxt], ay[nxt], az[nxt]
    va = np.zeros((R, 3))
    if len(p):
        va[:, 0] = np.bincount(cring2, ay * bz - az * by, R)
        va[:, 1] = np.bincount(cring2, az * bx - ax * bz, R)
        va[:, 2] = np.bincount(cring2, ax * by - ay * bx, R)
    va /= 2
    fo = face_first.clip(0, max(R - 1, 0))
    vo = va[fo]
    area = np.sqrt(vo[:, 0] * vo[:, 0] + vo[:, 1] * vo[:, 1] + vo[:, 2] * vo[:, 2])
    size = size0 if untouched else _ring_size(p, L2)[fo]
    flat = ~(area > AREA_REL * size * size) & ~bad
    for f in np.flatnonzero(flat).tolist():
        reasons.setdefault(f, "the outer ring is degenerate: its area is zero")
    bad |= flat
    nrm = vo / np.where(area > 0, area, 1.0)[:, None]
    # planarity of every corner against its face's outer plane
    cface = ring_face[cring2]
    if len(p):
        o = np.minimum(start2[fo], len(p) - 1)[cface]
        nx, ny, nz = nrm[cface, 0], nrm[cface, 1], nrm[cface, 2]
        dev = np.abs((x - x[o]) * nx + (y - y[o]) * ny + (z - z[o]) * nz)
        off = (dev > PLANAR_REL * np.maximum(size, 1.0)[cface]) & ~bad[cface]
        if off.any():
            for ci in np.flatnonzero(off).tolist():
                f = int(cface[ci])
                if f not in reasons:
                    reasons[f] = (
                        f"not planar: corner {int(keep[ci])} at {tuple(p[ci].tolist())} "
                        f"is {dev[ci]:.3g} off its plane"
                    )
            bad[cface[off]] = True
    # simplicity in the plane of the dominant normal component
    dc = np.argmax(np.abs(nrm), axis=1)[cface]
    qu = np.where(dc == 0, y, np.where(dc == 1, z, x))
    qv = np.where(dc == 0, z, np.where(dc == 1, x, y))
    q2 = np.stack([qu, qv], axis=1)
    single = (rpf == 1) & ~bad
    rs = face_first[single]
    if len(rs):
        Lr = L2[rs]
        for m in np.unique(Lr[Lr <= SMALL_RING]).tolist():
            sel = rs[Lr == m]
            ok, first = _small_rings_simple(q2, start2[sel], m)
            for r, kk in zip(sel[~ok].tolist(), first[~ok].tolist(), strict=True):
                i, j = _PAIRS[m][kk]
                s0 = int(start2[r])
                pr = [tuple(x) for x in p[s0 : s0 + m].tolist()]
                qr = [tuple(x) for x in q2[s0 : s0 + m].tolist()]
                reasons[int(ring_face[r])] = "the outer ring " + _meet(pr, qr, m, i, j)
                bad[ring_face[r]] = True
        big = rs[Lr > SMALL_RING]
        if len(big):
            sel_c = np.isin(cring2, big)
            rings = shapely.linearrings(q2[sel_c], indices=_dense(cring2[sel_c]))
            simple = shapely.is_simple(rings)
            for r, ring in zip(big[~simple].tolist(), rings[~simple], strict=True):
                why = shapely.is_valid_reason(shapely.Polygon(ring))
                reasons[int(ring_face[r])] = f"the outer ring self-intersects ({why})"
                bad[ring_face[r]] = True
    holed = np.flatnonzero((rpf > 1) & ~bad)
    if len(holed):
        sel_r = np.isin(ring_face, holed)
        sel_c = sel_r[cring2]
        rings = shapely.linearrings(q2[sel_c], indices=_dense(cring2[sel_c]))
        rf = ring_face[sel_r]
        _, poly_idx = np.unique(rf, return_inverse=True)
        polys = shapely.polygons(rings, indices=poly_idx.reshape(-1))
        valid = shapely.is_valid(polys)
        for f, poly in zip(holed[~valid].tolist(), polys[~valid], strict=True):
            reasons[f] = _hole_reason(poly)
            bad[f] = True
    ok = ~bad
    face_source = np.flatnonzero(ok)
    ring_ok = ok[ring_face]
    corner_ok = ring_ok[cring2]
    hole_flip = np.zeros(R, dtype=bool)
    if R:
        hole_flip = ~is_outer & (np.einsum("ij,ij->i", va, nrm[ring_face]) > 0)
    return RingValidation(
        positions=np.ascontiguousarray(p[corner_ok]),
        corner_source=keep[corner_ok],
        ring_lengths=L2[ring_ok],
        rings_per_face=rpf[ok],
        face_source=face_source,
        normals=nrm[ok],
        hole_flip=hole_flip[ring_ok],
        removed=removed,
        reasons=dict(sorted(reasons.items())),
    )


def _hole_reason(poly: shapely.Polygon) -> str:
    """Why a polygon with holes is invalid, naming the first hole at fault."""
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


def _dense(ids: NDArray[np.int64]) -> NDArray[np.int64]:
    """Sorted ids renumbered 0, 1, 2, ... (shapely wants every index present)."""
    return np.unique(ids, return_inverse=True)[1].reshape(-1)
