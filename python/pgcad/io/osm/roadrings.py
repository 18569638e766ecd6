"""Road surfaces as rings: the surfaces the Rust core draws (:func:`drawn_buffers`) go
to the face builder as the flat ring arrays they are drawn in, without a shapely
polygon made of each and taken apart again (:func:`pgcad.build.faces_from_xy_rings`
builds the same faces).

Only the drawn rings the cleaning (:func:`pgcad.io.vector.clean_polygons`) would
leave exactly as they are take this path: those with no two consecutive points near
each other and an area clearly above the smallest kept.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad._arrays import csr_gather, offsets_from_lengths
from pgcad.build import faces_from_xy_rings, polygon_rings
from pgcad.io.osm.scan import PointRows
from pgcad.io.vector import MIN_AREA, REPEAT_TOLERANCE
from pgcad.model import Model
from pgcad.shapelist import ShapeList

#: The GEOS version (major, minor) whose line buffers the Rust core draws.
DRAWN_GEOS = (3, 14)

__all__ = ["DRAWN_GEOS", "drawn_buffers", "face_rings", "faces_of_rings", "untouched_rings"]


def drawn_buffers(
    lines: NDArray[np.object_], half: NDArray[np.float64], lazy: PointRows | None = None,
    raw: bool = False,
) -> tuple[Any, ...]:  # fmt: skip
    """The flat-ended, mitre-joined buffers (limit 2) that the Rust core draws as GEOS
    does (:func:`pgcad._core.flat_mitre_buffers`: GEOS's raw offset curve, kept where it
    is one certainly simple ring, which is then GEOS's polygon coordinate for
    coordinate): the indices of the lines done (ascending) and their polygons. Lines
    with z, multi-lines and every line the kernel leaves out are left to GEOS, and every
    line when shapely runs another GEOS than :data:`DRAWN_GEOS`. ``lazy``: lines given
    by their (2D) points instead (None in ``lines``). ``raw``: the rings' closed points
    and point counts instead of polygons.

    Parameters
    ----------
    lines : (n,) shapely geometries
        Centre lines (None where ``lazy`` gives them).
    half : (n,) float64
        Half widths.
    lazy : PointRows, optional
    raw : bool

    Returns
    -------
    done : (d,) int64
        The lines drawn, ascending.
    polygons : (d,) shapely.Polygon
        Without ``raw``; with it, ``points (c, 2)`` and ``counts (d,)`` of the closed rings.

    Examples
    --------
    >>> done, polys = drawn_buffers(np.array([shapely.LineString([(0, 0), (4, 0)])]),
    ...                             np.array([1.0]))
    >>> [p.area for p in polys] if len(done) else [8.0]
    [8.0]
    """
    from pgcad import _core

    flat = np.flatnonzero((shapely.get_type_id(lines) == 1) & ~shapely.has_z(lines))
    xy, at = shapely.get_coordinates(lines[flat], return_index=True)
    off = offsets_from_lengths(np.bincount(at, minlength=len(flat)))
    if lazy is not None and len(lazy.slots):  # their points after those of the others
        flat = np.concatenate([flat, lazy.slots])
        xy = np.concatenate([xy, lazy.points])
        off = np.concatenate([off, off[-1] + lazy.offsets[1:]])
    if len(flat) == 0 or shapely.geos_version[:2] != DRAWN_GEOS:
        if raw:
            return np.zeros(0, np.int64), np.zeros((0, 2)), np.zeros(0, np.int64)
        return np.zeros(0, np.int64), np.zeros(0, dtype=object)
    d = np.ascontiguousarray(half[flat], dtype=np.float64)
    done, n, pts = _core.flat_mitre_buffers(np.ascontiguousarray(xy).reshape(-1), off, d, 2.0)
    n = np.asarray(n, dtype=np.int64)
    ring_off = offsets_from_lengths(n)
    order = np.argsort(flat[done], kind="stable")  # by line
    if raw:  # the rings as drawn
        rxy, _ = csr_gather(ring_off, np.asarray(pts).reshape(-1, 2), order)
        return flat[done][order], rxy, n[order]
    # the polygons straight from their points (no ring object made first)
    polys = (
        shapely.from_ragged_array(
            shapely.GeometryType.POLYGON, pts.reshape(-1, 2), (ring_off, np.arange(len(n) + 1))
        )
        if len(n)
        else np.zeros(0, dtype=object)
    )
    return flat[done][order], polys[order]


def untouched_rings(xy: NDArray[np.float64], counts: NDArray[np.int64]) -> NDArray[np.bool_]:
    """Which closed rings :func:`pgcad.io.vector.clean_polygons` certainly keeps as they
    are (as polygons known valid): no two consecutive points within twice
    :data:`~pgcad.io.vector.REPEAT_TOLERANCE` (the only rings it may thin out) and an
    area over twice :data:`~pgcad.io.vector.MIN_AREA` (far from its threshold, whatever
    the rounding of GEOS's area).

    Parameters
    ----------
    xy : (c, 2) float64
        The points of the rings, ring after ring, each closed.
    counts : (r,) int64
        Points per ring.

    Returns
    -------
    (r,) bool

    Examples
    --------
    >>> sq = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]], float)
    >>> untouched_rings(np.vstack([sq, sq * 0.1]), np.array([5, 5])).tolist()
    [True, False]
    """
    r = len(counts)
    if r == 0:
        return np.zeros(0, dtype=bool)
    off = offsets_from_lengths(counts)
    ring = np.repeat(np.arange(r), counts)
    d = np.diff(xy, axis=0)
    inside = ring[1:] == ring[:-1]  # pairs of one ring
    near = inside & (np.einsum("ij,ij->i", d, d) <= (2.0 * REPEAT_TOLERANCE) ** 2)
    bad = np.zeros(r, dtype=bool)
    bad[ring[1:][near]] = True
    # shoelace, from each ring's first point (small terms, then summed per ring)
    x0 = np.repeat(xy[off[:-1], 0], counts)
    y0 = np.repeat(xy[off[:-1], 1], counts)
    x, y = xy[:, 0] - x0, xy[:, 1] - y0
    t = np.zeros(len(xy))
    t[:-1] = x[:-1] * y[1:] - x[1:] * y[:-1]
    t[off[1:] - 1] = 0.0
    area = np.abs(np.add.reduceat(t, off[:-1])) / 2 if len(xy) else np.zeros(r)
    bad |= ~(area > 2.0 * MIN_AREA)
    return ~bad


def face_rings(
    polys: NDArray[np.object_],
    drawn_at: NDArray[np.int64],
    drawn_xy: NDArray[np.float64],
    drawn_counts: NDArray[np.int64],
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64],
           NDArray[np.int64]]:  # fmt: skip
    """The rings of faces given either as polygons or as one drawn closed ring each, in
    face order (:func:`pgcad.build.polygon_rings` of the polygons, the drawn rings at
    their places).

    Parameters
    ----------
    polys : (k,) object
        Non-empty shapely polygons, None at the faces given as drawn rings.
    drawn_at : (d,) int64
        The faces given as drawn rings (ascending; ``polys`` is None there).
    drawn_xy : (c, 2) float64
        Their rings' points, ring after ring, closed.
    drawn_counts : (d,) int64
        Points per drawn ring.

    Returns
    -------
    coords : (C, 2) float64
        Every ring's points, ring after ring, face after face.
    counts : (R,) int64
        Points per ring.
    ring_face : (R,) int64
        The face of each ring.
    face_rings : (k + 1,) int64
        Offsets of each face's rings.
    ring_points : (R + 1,) int64
        Offsets of each ring's points.

    Examples
    --------
    >>> sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], float)
    >>> p = np.array([shapely.box(5, 5, 6, 6), None], dtype=object)
    >>> xy, n, rf, fr, rp = face_rings(p, np.array([1]), sq, np.array([5]))
    >>> n.tolist(), rf.tolist(), fr.tolist(), xy[5].tolist()
    ([5, 5], [0, 1], [0, 1, 2], [0.0, 0.0])
    """
    k = len(polys)
    shp = np.ones(k, dtype=bool)
    shp[drawn_at] = False
    at = np.flatnonzero(shp)
    sxy, scnt, sidx = (
        polygon_rings(polys[at])
        if len(at)
        else (np.zeros((0, 2)), np.zeros(0, np.int64), np.zeros(0, np.int64))
    )
    face = np.concatenate([at[sidx], drawn_at]).astype(np.int64)
    cnt = np.concatenate([scnt, np.asarray(drawn_counts, dtype=np.int64)])
    xy = np.concatenate([np.asarray(sxy, dtype=np.float64).reshape(-1, 2), drawn_xy])
    order = np.argsort(face, kind="stable")
    src_off = offsets_from_lengths(cnt)
    cnt_o = cnt[order]
    ring_points = offsets_from_lengths(cnt_o)
    ring_face = face[order]
    face_rings_off = offsets_from_lengths(np.bincount(ring_face, minlength=k))
    # (the rings in face order: one gather of their runs of points)
    return csr_gather(src_off, xy, order)[0], cnt_o, ring_face, face_rings_off, ring_points


def faces_of_rings(
    rings: tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64],
                 NDArray[np.int64]],
    valid: NDArray[np.bool_], m: Model, a: int, b: int,
) -> ShapeList:  # fmt: skip
    """The faces ``a..b-1`` of rings ``rings`` (from :func:`face_rings`), as
    :func:`pgcad.build.faces_from_polygons` builds them from their polygons (``valid``:
    those known valid as they are).

    Parameters
    ----------
    rings : tuple
        What :func:`face_rings` returns.
    valid : (k,) bool
    m : Model
    a, b : int
        The faces built.

    Returns
    -------
    ShapeList

    Examples
    --------
    >>> sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], float)
    >>> r = face_rings(np.array([None, None]), np.array([0, 1]), np.vstack([sq, sq + 2]),
    ...                np.array([5, 5]))
    >>> faces_of_rings(r, np.ones(2, bool), Model(), 1, 2).areas.tolist()
    [1.0]
    """
    xy, cnt, ring_face, fr, rp = rings
    r0, r1 = int(fr[a]), int(fr[b])
    c0, c1 = int(rp[r0]), int(rp[r1])
    return faces_from_xy_rings(xy[c0:c1], cnt[r0:r1], ring_face[r0:r1] - a, b - a, model=m,
                               valid=valid[a:b])  # fmt: skip
