"""Roof soups: polyhedra as flat arrays (points, rings of point ids, per-face data).

A :class:`Soup` holds the roofs of one batch before they become topology; a
:class:`Pieces` the single-ring roof faces of skeleton kinds while they are cut into
bands. Here too: welding near points (:func:`weld`), making faces planar
(:func:`planar`), triangulation, and the validation (closed and consistently oriented,
positive volume) in one pass of the Rust core (:func:`check_soup`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from pgcad import _core
from pgcad._arrays import offsets_from_lengths
from pgcad.geometry import cross, ring_next
from pgcad.roofs.footprint import Footprints
from pgcad.roofs.params import F64, I64, B

__all__ = [
    "Pieces",
    "Soup",
    "bottom_faces",
    "check_soup",
    "cluster",
    "concat_soups",
    "keep_roofs",
    "newell",
    "planar",
    "triangulate",
    "validate",
    "weld",
]


@dataclass
class Soup:
    """Roof polyhedra of one batch: points, faces (rings of point ids), per-face data.

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    >>> box = np.vstack([sq, sq + [0, 0, 1]])
    >>> rings = [[3, 2, 1, 0], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
    ...          [3, 0, 4, 7]]
    >>> s = Soup(box, np.zeros(8, np.int64), np.full(8, -1), np.ravel(rings),
    ...          np.full(6, 4), np.ones(6, np.int64), np.zeros(6, np.int64),
    ...          np.ones(6, np.int64), np.full(6, -1), np.arange(6))
    >>> _dev, closed, vol = check_soup(s, 1)
    >>> closed.tolist(), vol.round(12).tolist()
    ([True], [1.0])
    """

    pts: F64  # (p, 3) local u, v, h
    pt_roof: I64  # (p,) roof (footprint position in the batch)
    pt_corner: I64  # (p,) footprint corner (batch-local) of boundary points, -1 otherwise
    corners: I64  # flat ring corners (point ids)
    ring_len: I64  # (r,)
    face_rings: I64  # (f,) rings per face
    face_roof: I64  # (f,)
    face_part: I64  # (f,) part codes
    face_corner: I64  # (f,) footprint corner of the edge a face comes from, -1 none
    face_src: I64  # (f,) id of the source face (pieces of one skeleton face share it)


@dataclass
class Pieces:
    """Single-ring roof faces of skeleton kinds (the soup before its bottom faces).

    Attributes
    ----------
    pts : (p, 3) float64
        ``x, y, t`` (skeleton time) while banding, then ``u, v, h``.
    pt_roof, pt_corner : (p,) int64
        The roof of every point; the footprint corner of corner points, -1 otherwise.
    corners : (c,) int64
        Ring corners (point ids), ring after ring.
    ring_len, face_roof, part, face_corner, face_src : (f,) int64
        Per face: its corner count, roof, part code, the footprint corner of the edge it
        comes from (-1 none) and the id of the skeleton face it is a piece of.

    Examples
    --------
    >>> from pgcad.roofs.soup import Pieces
    >>> P = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0], [1, 1, 1]], float)  # x, y, t
    >>> pc = Pieces(P, np.zeros(5, np.int64), np.array([0, 1, 2, 3, -1]),  # 4 hip triangles
    ...             np.array([0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4]), np.full(4, 3),
    ...             np.zeros(4, np.int64), np.ones(4, np.int64), np.arange(4), np.arange(4))
    >>> len(pc.ring_len), pc.pts.shape, int((pc.pt_corner >= 0).sum())
    (4, (5, 3), 4)
    """

    pts: F64
    pt_roof: I64
    pt_corner: I64
    corners: I64
    ring_len: I64
    face_roof: I64
    part: I64
    face_corner: I64
    face_src: I64

    def faces(self, idx: I64, corners: I64, ring_len: I64) -> Pieces:
        """The same points with faces ``corners``/``ring_len`` whose per-face data is
        that of the faces ``idx``.

        Examples
        --------
        >>> P = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0], [1, 1, 1]], float)  # x, y, t
        >>> pc = Pieces(P, np.zeros(5, np.int64), np.array([0, 1, 2, 3, -1]),  # 4 hip triangles
        ...             np.array([0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4]), np.full(4, 3),
        ...             np.zeros(4, np.int64), np.ones(4, np.int64), np.arange(4), np.arange(4))
        >>> one = pc.faces(np.array([2]), pc.corners[6:9], np.array([3]))  # the third triangle
        >>> one.corners.tolist(), one.face_corner.tolist(), len(one.pts)  # same points
        ([2, 3, 4], [2], 5)
        """
        return Pieces(
            self.pts,
            self.pt_roof,
            self.pt_corner,
            corners,
            ring_len,
            self.face_roof[idx],
            self.part[idx],
            self.face_corner[idx],
            self.face_src[idx],
        )


def bottom_faces(fp: Footprints, base_pt: int) -> tuple[I64, I64, I64]:
    """Reversed footprint rings: ``(corners, ring_len, face_rings)`` with point ids
    ``base_pt + corner``.

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "hipped")
    >>> corners, ring_len, face_rings = bottom_faces(fp, 10)  # point ids from 10
    >>> corners.tolist(), ring_len.tolist(), face_rings.tolist()
    ([10, 13, 12, 11], [4], [1])
    """
    c = np.arange(len(fp.uv))
    rev = fp.ring_start[fp.cring] + (fp.L[fp.cring] - fp.j) % fp.L[fp.cring]
    # rings ordered by face, as the footprint's rings already are
    return base_pt + rev[c], fp.L.copy(), fp.rings_per_face


def concat_soups(soups: list[Soup]) -> Soup:
    """The soups one after the other (point ids shifted).

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    >>> rings = [[3, 2, 1, 0], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
    ...          [3, 0, 4, 7]]
    >>> def box(x, roof):
    ...     return Soup(np.vstack([sq, sq + [0, 0, 1]]) + [x, 0, 0], np.full(8, roof),
    ...                 np.full(8, -1), np.ravel(rings), np.full(6, 4), np.ones(6, np.int64),
    ...                 np.full(6, roof), np.ones(6, np.int64), np.full(6, -1), np.arange(6))
    >>> s = concat_soups([box(0, 0), box(5, 1)])  # roof ids are the soups' own
    >>> len(s.pts), int(s.corners.max()), check_soup(s, 2)[1].tolist()
    (16, 15, [True, True])
    """
    if len(soups) == 1:
        return soups[0]
    offp = 0
    parts: dict[str, list[Any]] = {f.name: [] for f in fields(Soup)}
    for s in soups:
        parts["pts"].append(s.pts)
        parts["pt_roof"].append(s.pt_roof)
        parts["pt_corner"].append(s.pt_corner)
        parts["corners"].append(s.corners + offp)
        for k in ("ring_len", "face_rings", "face_roof", "face_part", "face_corner"):
            parts[k].append(getattr(s, k))
        parts["face_src"].append(s.face_src)  # only compared within one roof
        offp += len(s.pts)
    return Soup(**{k: np.concatenate(v) for k, v in parts.items()})


def newell(pts: F64, corners: I64, ring_len: I64) -> tuple[F64, I64]:
    """Vector area of each ring ``(r, 3)`` (fan from its first corner) and the ring of
    each corner ``(c,)``.

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]], float)
    >>> area, ring = newell(sq, np.arange(4), np.array([4]))  # (r, 3), (c,)
    >>> area.tolist(), ring.tolist()
    ([[0.0, 0.0, 4.0]], [0, 0, 0, 0])
    """
    R = len(ring_len)
    cring = np.repeat(np.arange(R), ring_len)
    p = pts[corners]
    anchor = p[offsets_from_lengths(ring_len)[:-1]][cring]
    a = p - anchor
    b = a[ring_next(ring_len)]
    cr = cross(a, b)
    va = np.stack([np.bincount(cring, cr[:, i], R) for i in range(3)], 1) / 2.0
    return va, cring


def check_soup(s: Soup, k: int) -> tuple[F64, B, F64]:
    """One pass of the Rust core over the roofs of a soup (``_core.check_polyhedra``):
    per ring the largest distance of a corner from its plane ``(r,)``, per roof whether
    it is closed (every directed edge once, its reverse once) ``(k,)`` and its volume
    ``(k,)``.

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    >>> rings = [[3, 2, 1, 0], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
    ...          [3, 0, 4, 7]]
    >>> s = Soup(np.vstack([sq, sq + [0, 0, 2]]), np.zeros(8, np.int64), np.full(8, -1),
    ...          np.ravel(rings), np.full(6, 4), np.ones(6, np.int64), np.zeros(6, np.int64),
    ...          np.ones(6, np.int64), np.full(6, -1), np.arange(6))
    >>> deviation, closed, volume = check_soup(s, 1)  # (r,), (k,), (k,)
    >>> float(deviation.max()), closed.tolist(), volume.round(12).tolist()
    (0.0, [True], [2.0])
    """
    if len(s.corners) == 0:
        return np.zeros(0), np.ones(k, dtype=bool), np.zeros(k)
    dev, closed, vol = _core.check_polyhedra(
        np.ascontiguousarray(s.pts, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(s.corners, dtype=np.int64),
        offsets_from_lengths(s.ring_len).astype(np.int64),
        offsets_from_lengths(s.face_rings).astype(np.int64),
        np.ascontiguousarray(s.face_roof, dtype=np.int64),
        k,
    )
    return dev, closed, vol


def validate(s: Soup, k: int, scale: F64, check: tuple[F64, B, F64] | None = None) -> B:
    """Per roof ``(k,)``: closed (every directed edge once, its reverse once) and positive
    volume. (Planarity is ensured by :func:`planar`, which runs before; ``check`` is its
    :func:`check_soup` of this soup, if it made one.)

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    >>> rings = [[3, 2, 1, 0], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
    ...          [3, 0, 4, 7]]
    >>> s = Soup(np.vstack([sq, sq + [0, 0, 1]]), np.zeros(8, np.int64), np.full(8, -1),
    ...          np.ravel(rings), np.full(6, 4), np.ones(6, np.int64), np.zeros(6, np.int64),
    ...          np.ones(6, np.int64), np.full(6, -1), np.arange(6))
    >>> validate(s, 1, np.array([1.0])).tolist()
    [True]
    >>> s.corners = np.ravel([r[::-1] for r in rings])  # inside out: negative volume
    >>> validate(s, 1, np.array([1.0])).tolist()
    [False]
    """
    if len(s.corners) == 0:
        return np.ones(k, dtype=bool)
    _dev, closed, vol = check_soup(s, k) if check is None else check
    return closed & (vol > 1e-9 * np.maximum(scale, 1e-9) ** 3)


def cluster(pts: F64, group: I64, r: F64) -> I64:
    """Cluster labels ``(n,)``: points of one group (``>= 0``; negative: alone) closer than
    ``r`` (per point, in every coordinate) share a label (the smallest member index),
    transitively; one sweep of the Rust core over each group sorted by x
    (``_core.weld_clusters``).

    Examples
    --------
    >>> pts = np.array([[0, 0, 0], [1e-9, 0, 0], [1, 0, 0]], float)
    >>> cluster(pts, np.zeros(3, np.int64), np.full(3, 1e-6)).tolist()  # (n,) int64
    [0, 0, 2]
    """
    return np.asarray(
        _core.weld_clusters(
            np.ascontiguousarray(pts, dtype=np.float64).reshape(-1),
            np.ascontiguousarray(group, dtype=np.int64),
            np.ascontiguousarray(r, dtype=np.float64),
        ),
        dtype=np.int64,
    )


def weld(s: Soup, radius: F64) -> Soup:
    """Merge the points of one roof closer than its ``radius (k,)`` in every coordinate,
    drop repeated ring corners and rings (faces) left with fewer than three.

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    >>> rings = [[3, 2, 1, 0], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
    ...          [3, 0, 4, 7]]
    >>> rings[2][0] = 8  # a ninth point, 1e-9 from point 0: the box is not closed
    >>> pts = np.vstack([sq, sq + [0, 0, 1], [[1e-9, 0, 0]]])
    >>> s = Soup(pts, np.zeros(9, np.int64), np.full(9, -1), np.ravel(rings), np.full(6, 4),
    ...          np.ones(6, np.int64), np.zeros(6, np.int64), np.ones(6, np.int64),
    ...          np.full(6, -1), np.arange(6))
    >>> check_soup(s, 1)[1].tolist(), check_soup(weld(s, np.array([1e-6])), 1)[1].tolist()
    ([False], [True])
    >>> len(weld(s, np.array([1e-6])).pts)
    8
    """
    if len(s.pts) == 0:
        return s
    r = radius[s.pt_roof]
    # footprint corners stay as they are (the bottom face must match the operated face
    # corner for corner, for fuse_shells; consecutive corners closer than the radius were
    # merged before, see pgcad.roofs.footprint.merge_close_corners)
    group = np.where(s.pt_corner < 0, s.pt_roof, -1)  # -1: never welded
    lab = cluster(s.pts, group, r)
    if (lab == np.arange(len(s.pts))).all():
        return s
    first, inv = np.unique(lab, return_inverse=True)
    inv = inv.reshape(-1)
    if len(first) == len(s.pts):
        return s
    corner = np.full(len(first), -1, dtype=np.int64)
    np.maximum.at(corner, inv, s.pt_corner)
    c = inv[s.corners]
    nx = ring_next(s.ring_len)
    keepc = c != c[nx]
    R = len(s.ring_len)
    cring = np.repeat(np.arange(R), s.ring_len)
    ln = np.bincount(cring, keepc, R).astype(np.int64)
    ring_face = np.repeat(np.arange(len(s.face_rings)), s.face_rings)
    fr0 = offsets_from_lengths(s.face_rings)[:-1]
    face_ok = ln[fr0] >= 3
    ring_ok = (ln >= 3) & face_ok[ring_face]
    keepc &= ring_ok[cring]
    face_rings = np.bincount(ring_face[ring_ok], minlength=len(s.face_rings)).astype(np.int64)
    return Soup(
        s.pts[first],
        s.pt_roof[first],
        corner,
        c[keepc],
        ln[ring_ok],
        face_rings[face_ok],
        s.face_roof[face_ok],
        s.face_part[face_ok],
        s.face_corner[face_ok],
        s.face_src[face_ok],
    )


def planar(s: Soup, scale: F64) -> tuple[Soup, tuple[F64, B, F64] | None]:
    """Triangulate the single-ring faces whose corners are more than ``1e-10`` of the
    roof size off their plane (skeleton nodes carry ~1e-12 relative noise; the kernel
    assumes planar faces). Triangles keep their face's part, side and source. Also returns
    the :func:`check_soup` of the result when nothing was triangulated (else ``None``).

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    >>> rings = [[3, 2, 1, 0], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
    ...          [3, 0, 4, 7]]
    >>> pts = np.vstack([sq, sq + [0, 0, 1]])
    >>> pts[6, 2] = 1.5  # lift one top corner: the top is no longer planar
    >>> s = Soup(pts, np.zeros(8, np.int64), np.full(8, -1), np.ravel(rings), np.full(6, 4),
    ...          np.ones(6, np.int64), np.zeros(6, np.int64), np.ones(6, np.int64),
    ...          np.full(6, -1), np.arange(6))
    >>> out, check = planar(s, np.array([1.0]))
    >>> len(s.ring_len), len(out.ring_len), check is None  # the top: two triangles
    (6, 7, True)
    """
    if len(s.corners) == 0:
        return s, None
    k = len(scale)
    check = check_soup(s, k)
    worst = check[0]
    ring_face = np.repeat(np.arange(len(s.face_rings)), s.face_rings)
    single = (s.face_rings == 1)[ring_face]
    tol = 1e-10 * np.maximum(scale, 1.0)[s.face_roof[ring_face]]
    bad_r = single & (worst > tol) & (s.ring_len > 3)
    if not bad_r.any():
        return s, check
    R = len(s.ring_len)
    cring = np.repeat(np.arange(R), s.ring_len)
    br = np.flatnonzero(bad_r)
    tri, tface = triangulate(s.pts, s.corners[bad_r[cring]], s.ring_len[br])
    src_face = ring_face[br][tface]
    keep_f = np.ones(len(s.face_rings), dtype=bool)
    keep_f[ring_face[br]] = False
    kr = keep_f[ring_face]
    idx = np.concatenate([np.flatnonzero(keep_f), src_face])
    out = Soup(
        s.pts,
        s.pt_roof,
        s.pt_corner,
        np.concatenate([s.corners[kr[cring]], tri.reshape(-1)]),
        np.concatenate([s.ring_len[kr], np.full(len(tri), 3)]),
        np.concatenate([s.face_rings[keep_f], np.ones(len(tri), np.int64)]),
        s.face_roof[idx],
        s.face_part[idx],
        s.face_corner[idx],
        s.face_src[idx],
    )
    return out, None


def keep_roofs(s: Soup, keep: B) -> Soup:
    """The soup restricted to roofs ``keep (k,)``, renumbered 0..keep.sum().

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    >>> rings = [[3, 2, 1, 0], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
    ...          [3, 0, 4, 7]]
    >>> def box(x, roof):
    ...     return Soup(np.vstack([sq, sq + [0, 0, 1]]) + [x, 0, 0], np.full(8, roof),
    ...                 np.full(8, -1), np.ravel(rings), np.full(6, 4), np.ones(6, np.int64),
    ...                 np.full(6, roof), np.ones(6, np.int64), np.full(6, -1), np.arange(6))
    >>> s = keep_roofs(concat_soups([box(0, 0), box(5, 1)]), np.array([False, True]))
    >>> len(s.pts), int(s.pt_roof.max()), float(s.pts[:, 0].min())  # the second box: roof 0
    (8, 0, 5.0)
    """
    newid = np.cumsum(keep) - 1
    fk = keep[s.face_roof]
    ring_face = np.repeat(np.arange(len(s.face_rings)), s.face_rings)
    rk = fk[ring_face]
    ck = np.repeat(rk, s.ring_len)
    pk = keep[s.pt_roof]
    pid = np.cumsum(pk) - 1
    return Soup(
        s.pts[pk],
        newid[s.pt_roof[pk]],
        s.pt_corner[pk],
        pid[s.corners[ck]],
        s.ring_len[rk],
        s.face_rings[fk],
        newid[s.face_roof[fk]],
        s.face_part[fk],
        s.face_corner[fk],
        s.face_src[fk],
    )


def triangulate(pts: F64, corners: I64, ring_len: I64) -> tuple[I64, I64]:
    """Triangles of planar faces: ``(tri (t, 3) point ids, tri_face (t,))``.

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]], float)
    >>> tri, tri_face = triangulate(sq, np.arange(4), np.array([4]))
    >>> tri.tolist(), tri_face.tolist()  # (t, 3), (t,)
    ([[0, 1, 2], [0, 2, 3]], [0, 0])
    """
    va, cring = newell(pts, corners, ring_len)
    ax = np.argmax(np.abs(va), axis=1)
    keep = [np.array([1, 2]), np.array([2, 0]), np.array([0, 1])]
    p = pts[corners]
    uv = np.empty((len(corners), 2))
    for a in range(3):
        m = ax[cring] == a
        uv[m] = p[m][:, keep[a]]
    flip = va[np.arange(len(ring_len)), ax] < 0
    uv[flip[cring], 0] *= -1.0
    off = offsets_from_lengths(ring_len)
    tris, toff = _core.triangulate_batch(
        np.ascontiguousarray(uv.reshape(-1)),
        off.astype(np.int64),
        np.arange(len(ring_len) + 1, dtype=np.int64),
    )
    tri3 = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    toff64: I64 = np.asarray(toff, dtype=np.int64)
    tface = np.repeat(np.arange(len(ring_len)), toff64[1:] - toff64[:-1])
    # keep the faces' orientation
    q = uv[tri3]
    ar = (q[:, 1, 0] - q[:, 0, 0]) * (q[:, 2, 1] - q[:, 0, 1]) - (q[:, 1, 1] - q[:, 0, 1]) * (
        q[:, 2, 0] - q[:, 0, 0]
    )
    tri3 = np.where((ar < 0)[:, None], tri3[:, [0, 2, 1]], tri3)
    return corners[tri3], tface
