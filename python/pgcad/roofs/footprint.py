"""Footprints in local 2D frames and what is read off them.

:class:`Footprints` holds the rings of ``k`` faces in per-face frames (``u, v`` in the
face's plane, ``h`` along its normal) with the per-face roof parameters as arrays;
:func:`local_frames` makes them from a model's faces. Footprint analysis: sizes, the
longest outer edge, star centres and kernels (pyramids, onions), gable ends
(:func:`gable_edges`), the mitred overhang and the repair of near-duplicate corners.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import offsets_from_lengths
from pgcad.geometry import cross, face_corners, normalize, ring_next
from pgcad.roofs.params import F64, I64, B

__all__ = [
    "Footprints",
    "Frames",
    "gable_edges",
    "kernel_centers",
    "local_frames",
    "longest_outer_edge",
    "merge_close_corners",
    "overhang_offset",
    "scales",
    "star_center",
]


class Frames(NamedTuple):
    """Local frames of ``k`` faces and their corners (from :func:`local_frames`).

    Attributes
    ----------
    P : (c, 3) float64
        World positions of the face corners (rings of face 0 first, outer ring first).
    origin, X, Y, Z : (k, 3) float64
        Frame origin (the face centroid) and orthonormal axes (``Z`` the face normal).
    uv : (c, 2) float64
        Corner coordinates in the frames.
    L, ring_face, ring_no : (r,) int64
        Ring lengths, the face (0..k) of each ring, 0 for outer rings / j for the j-th hole.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.build import faces_from_rings
    >>> wall = np.array([[0, 0, 0], [4, 0, 0], [4, 0, 3], [0, 0, 3]], float)  # a vertical face
    >>> fs = faces_from_rings(wall, [4], [1], model=pgcad.Model())
    >>> fr = local_frames(fs.model, fs.indices)
    >>> fr.P.shape, fr.origin.tolist(), fr.Z.tolist(), fr.uv.shape  # (c, 3), (k, 3), (c, 2)
    ((4, 3), [[2.0, 0.0, 1.5]], [[0.0, -1.0, 0.0]], (4, 2))
    """

    P: F64
    origin: F64
    X: F64
    Y: F64
    Z: F64
    uv: F64
    L: I64
    ring_face: I64
    ring_no: I64

    @property
    def cface(self) -> I64:
        """``(c,)`` the face (0..k) of every corner."""
        return self.ring_face[np.repeat(np.arange(len(self.L)), self.L)]

    @property
    def c_ring_no(self) -> I64:
        """``(c,)`` the ring number (``RingNumber``) of every corner."""
        return self.ring_no[np.repeat(np.arange(len(self.L)), self.L)]

    @property
    def c_j(self) -> I64:
        """``(c,)`` the position of every corner in its ring (``SideIndex``)."""
        cring = np.repeat(np.arange(len(self.L)), self.L)
        return np.arange(len(self.uv)) - offsets_from_lengths(self.L)[:-1][cring]


def local_frames(m: Any, faces: I64) -> Frames:
    """The frames of planar faces ``faces (k,)`` of model ``m``: origin at the centroid,
    ``Z`` the normal, ``X`` the world x axis (or y, for faces nearly facing x) projected
    into the face.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.build import faces_from_rings
    >>> sq = np.array([[0, 0, 0], [4, 0, 0], [4, 2, 0], [0, 2, 0]], float)
    >>> fs = faces_from_rings(sq, [4], [1], model=pgcad.Model())
    >>> fr = local_frames(fs.model, fs.indices)
    >>> fr.uv.tolist(), fr.Z.tolist()
    ([[-2.0, -1.0], [2.0, -1.0], [2.0, 1.0], [-2.0, 1.0]], [[0.0, 0.0, 1.0]])
    """
    verts, L, ring_face, ring_no = face_corners(m, faces)
    P = m.pos.view()[verts]
    Z = m.f_normal.view()[faces]
    origin = m.f_centroid.view()[faces]
    X = np.array([1.0, 0.0, 0.0]) - Z * Z[:, :1]
    weak = np.linalg.norm(X, axis=1) < 0.3
    X[weak] = np.array([0.0, 1.0, 0.0]) - Z[weak] * Z[weak][:, 1:2]
    X = normalize(X)
    Y = cross(Z, X)
    cface = ring_face[np.repeat(np.arange(len(L)), L)]
    rel = P - origin[cface]
    uv = np.column_stack(
        [np.einsum("ij,ij->i", rel, X[cface]), np.einsum("ij,ij->i", rel, Y[cface])]
    )
    return Frames(P, origin, X, Y, Z, uv, L, ring_face, ring_no)


@dataclass
class Footprints:
    """Footprints of ``k`` faces in local frames (``u, v`` along the face, ``h`` along
    its normal), with the roof parameters of each face.

    Attributes
    ----------
    uv : (c, 2) float64
        Corner coordinates; rings of face 0 first, each face's outer ring first.
    L, ring_face, ring_no : (r,) int64
        Ring lengths, the face (0..k) of each ring, 0 outer / j the j-th hole.
    src : (c,) int64
        The corner's index into the operation's corner arrays (:class:`Frames`).
    k : int
        The number of footprints.
    pitch, height : (k,) float64
        Degrees; metres (nan when not given).
    dirv : (k, 2) float64
        Unit ``direction`` vector in the frame (nan rows when not given).
    orient : (k,) int8
        ``orientation``: 0 default, 1 along, 2 across.
    kind : str
        The kind being built.
    radius : (k,) float64, optional
        The weld radius of every footprint: points of one roof closer than this (in every
        coordinate) are one point (:meth:`weld_radius`: by default ``2e-7`` of the
        footprint's size).
    cring, cface, nxt, prv, ring_start, j : int64
        Derived: per corner its ring, face, next and previous corner and position in its
        ring ``(c,)``; the first corner of every ring ``(r,)``.

    Examples
    --------
    >>> sq = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float)
    >>> fp = Footprints(sq, np.array([4]), np.array([0]), np.array([0]), np.arange(4), 1,
    ...                 np.array([30.0]), np.array([np.nan]), np.full((1, 2), np.nan),
    ...                 np.zeros(1, np.int8), "hipped")
    >>> fp.nxt.tolist(), fp.rings_per_face.tolist()
    ([1, 2, 3, 0], [1])
    """

    uv: F64  # (c, 2) corner coordinates
    L: I64  # (r,) ring lengths
    ring_face: I64  # (r,) face (0..k) of each ring
    ring_no: I64  # (r,) 0 outer, j-th hole
    src: I64  # (c,) global corner index (into the operation's corner arrays)
    k: int
    pitch: F64  # (k,) degrees
    height: F64  # (k,) nan when not given
    dirv: F64  # (k, 2) unit direction vector in the frame, nan when not given
    orient: NDArray[np.int8]  # (k,) 0 default, 1 along, 2 across
    kind: str
    radius: F64 | None = None
    cring: I64 = field(init=False)
    cface: I64 = field(init=False)
    nxt: I64 = field(init=False)
    prv: I64 = field(init=False)
    ring_start: I64 = field(init=False)
    j: I64 = field(init=False)

    def __post_init__(self) -> None:
        R = len(self.L)
        self.ring_start = offsets_from_lengths(self.L)[:-1]
        self.cring = np.repeat(np.arange(R), self.L)
        self.cface = self.ring_face[self.cring]
        self.nxt = ring_next(self.L)
        self.prv = np.empty_like(self.nxt)
        self.prv[self.nxt] = np.arange(len(self.nxt))
        self.j = np.arange(len(self.uv)) - self.ring_start[self.cring]

    def subset(self, faces: I64, kind: str | None = None) -> Footprints:
        """The footprints of faces ``faces`` (positions 0..k), renumbered.

        Examples
        --------
        >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)
        >>> two = np.vstack([rect, rect + [10, 0]])  # two footprints
        >>> fp = Footprints(two, np.array([4, 4]), np.array([0, 1]), np.array([0, 0]), np.arange(8),
        ...                 2, np.array([30.0, 45.0]), np.full(2, np.nan), np.full((2, 2), np.nan),
        ...                 np.zeros(2, np.int8), "hipped")
        >>> second = fp.subset(np.array([1]), kind="gabled")
        >>> second.k, second.kind, second.pitch.tolist(), second.src.tolist()
        (1, 'gabled', [45.0], [4, 5, 6, 7])
        """
        fmask = np.zeros(self.k, dtype=bool)
        fmask[faces] = True
        rmask = fmask[self.ring_face]
        cmask = rmask[self.cring]
        newf = np.full(self.k, -1, dtype=np.int64)
        newf[faces] = np.arange(len(faces))
        # keep the order of ``faces``: faces are sorted positions
        return Footprints(
            self.uv[cmask],
            self.L[rmask],
            newf[self.ring_face[rmask]],
            self.ring_no[rmask],
            self.src[cmask],
            len(faces),
            self.pitch[faces],
            self.height[faces],
            self.dirv[faces],
            self.orient[faces],
            kind or self.kind,
            None if self.radius is None else self.radius[faces],
        )

    def weld_radius(self) -> F64:
        """``(k,)`` the weld radius of every footprint (``radius``, or by default 2e-7 of
        the footprint's size).

        Examples
        --------
        >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
        >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
        ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
        ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "hipped")
        >>> fp.weld_radius()  # 2e-7 of the 2 m size
        array([4.e-07])
        """
        if self.radius is None:
            return 2e-7 * np.maximum(scales(self), 1e-3)
        return self.radius

    def without_corners(self, drop: B) -> Footprints:
        """The footprints without the corners ``drop (c,)`` (rings keep their order).

        Examples
        --------
        >>> ring = np.array([[0, 0], [1, 0], [2, 0], [2, 2], [0, 2]], float)  # (1, 0): collinear
        >>> fp = Footprints(ring, np.array([5]), np.array([0]), np.array([0]), np.arange(5), 1,
        ...                 np.array([30.0]), np.array([np.nan]), np.full((1, 2), np.nan),
        ...                 np.zeros(1, np.int8), "hipped")
        >>> out = fp.without_corners(np.array([False, True, False, False, False]))
        >>> out.uv.tolist(), out.L.tolist(), out.src.tolist()
        ([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]], [4], [0, 2, 3, 4])
        """
        keep = ~drop
        return Footprints(
            self.uv[keep],
            np.bincount(self.cring[keep], minlength=len(self.L)).astype(np.int64),
            self.ring_face,
            self.ring_no,
            self.src[keep],
            self.k,
            self.pitch,
            self.height,
            self.dirv,
            self.orient,
            self.kind,
            self.radius,
        )

    @property
    def rings_per_face(self) -> I64:
        """``(k,)`` the number of rings of every footprint."""
        return np.bincount(self.ring_face, minlength=self.k).astype(np.int64)


def scales(fp: Footprints) -> F64:
    """A size per footprint ``(k,)`` (max |coordinate| in the local frame).

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "hipped")
    >>> scales(fp)  # (k,) float64
    array([2.])
    """
    m = np.abs(fp.uv).max(axis=1) if len(fp.uv) else np.zeros(0)
    out = np.zeros(fp.k)
    n = np.bincount(fp.cface, minlength=fp.k)
    if len(m) and (n > 0).all() and (np.diff(fp.cface) >= 0).all():  # corners by face
        out[:] = np.maximum.reduceat(m, offsets_from_lengths(n)[:-1])
    else:
        np.maximum.at(out, fp.cface, m)
    return out


def longest_outer_edge(fp: Footprints) -> tuple[I64, F64]:
    """Per footprint: the corner starting the longest outer-ring edge and its unit vector.

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "gabled")
    >>> corner, direction = longest_outer_edge(fp)
    >>> corner.tolist(), direction.tolist()  # (k,) int64, (k, 2) float64
    ([0], [[1.0, 0.0]])
    """
    e = fp.uv[fp.nxt] - fp.uv
    ln = np.hypot(e[:, 0], e[:, 1])
    ln = np.where(fp.ring_no[fp.cring] == 0, ln, -1.0)
    order = np.lexsort((-ln, fp.cface))
    first = np.searchsorted(fp.cface[order], np.arange(fp.k))
    c = order[first]
    return c, e[c] / np.maximum(ln[c], 1e-300)[:, None]


def star_center(fp: Footprints, kernel: bool = True) -> tuple[F64, F64, B]:
    """Per footprint: a center ``(k, 2)`` (the centroid, else the center of the largest
    inscribed circle), its smallest distance to the edge lines ``(k,)`` and whether the
    footprint is one ring, star-shaped about that center.

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "pyramidal")
    >>> center, clearance, star = star_center(fp)
    >>> center.tolist(), clearance.tolist(), star.tolist()
    ([[0.0, 0.0]], [1.0], [True])
    """
    a = fp.uv
    b = fp.uv[fp.nxt]
    cr = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    area = np.bincount(fp.cface, cr, fp.k) / 2.0
    den = 6.0 * np.where(area != 0, area, 1)
    c = np.column_stack(
        [
            np.bincount(fp.cface, (a[:, 0] + b[:, 0]) * cr, fp.k) / den,
            np.bincount(fp.cface, (a[:, 1] + b[:, 1]) * cr, fp.k) / den,
        ]
    )
    e = b - a
    ln = np.hypot(e[:, 0], e[:, 1])
    scale = scales(fp)
    one = fp.rings_per_face == 1

    def test(center: F64) -> tuple[F64, B]:
        rel = center[fp.cface] - a
        dist = (e[:, 0] * rel[:, 1] - e[:, 1] * rel[:, 0]) / np.maximum(ln, 1e-300)
        good_c = (dist > 1e-6 * np.maximum(scale[fp.cface], 1.0)) | (ln <= 1e-12)
        ok = one & (np.bincount(fp.cface, ~good_c, fp.k) == 0)
        dmin = np.full(fp.k, np.inf)
        np.minimum.at(dmin, fp.cface, np.where(ln > 1e-12, np.nan_to_num(dist, nan=-1.0), np.inf))
        return dmin, ok

    dmin, ok = test(c)
    retry = np.flatnonzero(one & ~ok) if kernel else np.zeros(0, np.int64)
    if len(retry):  # the centroid of the kernel (the points that see the whole footprint)
        c2 = c.copy()
        c2[retry] = kernel_centers(fp, retry)
        d2, ok2 = test(c2)
        use = ok2 & ~ok
        c[use], dmin[use], ok = c2[use], d2[use], ok | ok2
    return c, dmin, ok


def kernel_centers(fp: Footprints, faces: I64) -> F64:
    """Centroids ``(len(faces), 2)`` of the kernels of single-ring footprints (the
    polygon clipped by the inner half-plane of every edge at a reflex corner; nan where
    the kernel is empty). A Python loop over the footprints (shapely per polygon).

    Examples
    --------
    >>> from pgcad.testing import lshape
    >>> ring = lshape() - [5, 4]  # an L: its kernel is the corner square
    >>> fp = Footprints(ring, np.array([len(ring)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(ring)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "pyramidal")
    >>> kernel_centers(fp, np.array([0]))  # (k, 2) float64
    array([[-3. , -2.5]])
    """
    import shapely

    out = np.full((len(faces), 2), np.nan)
    starts = fp.ring_start
    ring_of = np.full(fp.k, -1, dtype=np.int64)
    ring_of[fp.ring_face[::-1]] = np.arange(len(fp.L))[::-1]
    for n, f in enumerate(faces.tolist()):
        r = ring_of[f]
        ring = fp.uv[starts[r] : starts[r] + fp.L[r]]
        poly = shapely.Polygon(ring)
        e = np.roll(ring, -1, axis=0) - ring
        turn = np.roll(e, 1, axis=0)[:, 0] * e[:, 1] - np.roll(e, 1, axis=0)[:, 1] * e[:, 0]
        reflex = np.flatnonzero(turn < 0)
        size = float(np.ptp(ring, axis=0).max()) * 4.0 + 1.0
        ker = poly
        for j in np.unique(np.concatenate([reflex, (reflex - 1) % len(ring)])).tolist():
            p0, d = ring[j], e[j] / max(float(np.hypot(*e[j])), 1e-300)
            nrm = np.array([-d[1], d[0]])  # inward (left) normal
            half = shapely.Polygon(
                [
                    p0 - d * size,
                    p0 + d * size,
                    p0 + d * size + nrm * size,
                    p0 - d * size + nrm * size,
                ]
            )
            ker = shapely.intersection(ker, half)
            if ker.is_empty:
                break
        if not ker.is_empty and ker.area > 0:
            out[n] = np.asarray(ker.centroid.coords[0])
    return out


def gable_edges(
    uv: F64,
    ring_lengths: I64,
    rings_per_face: I64,
    orientation: NDArray[np.int8] | None = None,
    direction: F64 | None = None,
) -> B:
    """Which footprint edges are gable ends (weight 0 in the gabled skeleton).

    The rule works on *runs* (maximal chains of edges within 1.1 degrees of collinear):
    a run is a gable end when both its ends are convex corners, its neighbour runs are
    within 20 degrees of perpendicular to it and at least as long as it (the end of a
    wing that is longer than wide). Where two candidate runs are adjacent, only a run
    strictly shorter than its candidate neighbours stays. Convex single-ring
    quadrilaterals use ``orientation`` instead: the ridge along (default) or across the
    longer pair of opposite sides, or, with ``direction``, the gables on the pair most
    parallel to it. Rectangles get their short sides; L, T, U and ``+`` shapes a gable
    at every wing tip; rings without wing ends (courtyard rings, near-circles) none.

    Parameters
    ----------
    uv : (c, 2) float64
        Ring corners (outer rings counter-clockwise, holes clockwise).
    ring_lengths : (r,) int64
    rings_per_face : (k,) int64
    orientation : (k,) int8, optional
        0 default, 1 along, 2 across.
    direction : (k, 2) float64, optional
        Unit vectors (nan rows: not given).

    Returns
    -------
    (c,) bool
        ``True`` for edges (corner ``i`` to the next corner) that are gable ends.

    Examples
    --------
    >>> from pgcad.testing import lshape
    >>> gable_edges(lshape(), np.array([6]), np.array([1])).nonzero()[0].tolist()
    [1, 4]
    >>> sq = np.array([[0, 0], [4, 0], [4, 10], [0, 10]], float)
    >>> gable_edges(sq, np.array([4]), np.array([1])).nonzero()[0].tolist()
    [0, 2]
    """
    L = np.asarray(ring_lengths, dtype=np.int64)
    rpf = np.asarray(rings_per_face, dtype=np.int64)
    C, R, k = len(uv), len(L), len(rpf)
    ring_face = np.repeat(np.arange(k), rpf)
    ring_start = offsets_from_lengths(L)[:-1]
    cring = np.repeat(np.arange(R), L)
    nxt = ring_next(L)
    prv = np.empty_like(nxt)
    prv[nxt] = np.arange(C)
    e = uv[nxt] - uv
    ln = np.hypot(e[:, 0], e[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        du = e / ln[:, None]
    du = np.nan_to_num(du)
    ep = du[prv]
    sin_c = ep[:, 0] * du[:, 1] - ep[:, 1] * du[:, 0]  # turn at corner c (into edge c)
    cos_c = np.einsum("ij,ij->i", ep, du)
    brk = (np.abs(sin_c) > 0.02) | (cos_c < 0)
    brk &= ln > 0
    # runs: ids from cumsum, edges before a ring's first break join the ring's last run
    rid = np.cumsum(brk) - 1
    pos_in_ring = np.arange(C) - ring_start[cring]
    first_brk = np.full(R, -1, dtype=np.int64)
    bi = np.flatnonzero(brk)[::-1]
    first_brk[cring[bi]] = pos_in_ring[bi]
    if (first_brk < 0).any():  # a ring without a corner: no gable at all in it
        first_brk = np.where(first_brk < 0, 0, first_brk)
    ring_end = ring_start + L - 1
    pre = pos_in_ring < first_brk[cring]
    rid = np.where(pre, rid[ring_end[cring]], rid)
    rid = np.maximum(rid, 0)
    nrun = int(rid.max()) + 1 if C else 0
    # per run: first edge (the break edge), last edge (whose next is a break)
    fe = np.flatnonzero(brk)
    run_first = np.full(nrun, -1, dtype=np.int64)
    run_first[rid[fe]] = fe
    le = np.flatnonzero(brk[nxt])
    run_last = np.full(nrun, -1, dtype=np.int64)
    run_last[rid[le]] = le
    valid = (run_first >= 0) & (run_last >= 0)
    run_first = np.where(valid, run_first, 0)
    run_last = np.where(valid, run_last, 0)
    start = uv[run_first]
    end = uv[nxt[run_last]]
    chord = end - start
    clen = np.hypot(chord[:, 0], chord[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        cu = np.nan_to_num(chord / clen[:, None])
    prev_run = rid[prv[run_first]]
    next_run = rid[nxt[run_last]]
    turn_s = cu[prev_run, 0] * cu[:, 1] - cu[prev_run, 1] * cu[:, 0]
    turn_e = cu[:, 0] * cu[next_run, 1] - cu[:, 1] * cu[next_run, 0]
    cos_p = np.abs(np.einsum("ij,ij->i", cu, cu[prev_run]))
    cos_n = np.abs(np.einsum("ij,ij->i", cu, cu[next_run]))
    nb_min = np.minimum(clen[prev_run], clen[next_run])
    cand = valid & (turn_s > 0.5) & (turn_e > 0.5) & (cos_p < 0.34) & (cos_n < 0.34)
    cand &= clen <= nb_min * (1 + 1e-9)
    cand &= prev_run != next_run
    # adjacent candidates: keep only strictly shorter ones
    tol = 1 - 1e-9
    cp, cn = cand[prev_run], cand[next_run]
    keep_p = ~cp | (clen < clen[prev_run] * tol)
    keep_n = ~cn | (clen < clen[next_run] * tol)
    cand &= keep_p & keep_n
    # convex quadrilaterals (one ring, four runs): orientation rule
    run_ring = cring[run_first]
    runs_per_ring = np.bincount(run_ring[valid], minlength=R)
    convex_run = turn_s > 0.5
    quad_ring = (runs_per_ring == 4) & (rpf[ring_face] == 1)
    quad_ring &= np.bincount(run_ring[valid & convex_run], minlength=R) == 4
    if quad_ring.any():
        qr = np.flatnonzero(quad_ring)
        # the 4 runs of each quad ring in ring order: sort runs by (ring, first edge)
        qsel = np.flatnonzero(valid & quad_ring[run_ring])
        qruns = qsel[np.lexsort((pos_in_ring[run_first[qsel]], run_ring[qsel]))].reshape(-1, 4)
        lens = clen[qruns]
        pair0 = lens[:, 0] + lens[:, 2]
        pair1 = lens[:, 1] + lens[:, 3]
        f = ring_face[qr]
        ori = np.zeros(len(qr), np.int8) if orientation is None else np.asarray(orientation)[f]
        gable0 = np.where(ori == 2, pair0 >= pair1, pair0 <= pair1)  # gables on runs 0, 2
        if direction is not None:
            dv = np.asarray(direction, dtype=float)[f]
            has = np.isfinite(dv[:, 0])
            c0 = np.abs(np.einsum("ij,ij->i", cu[qruns[:, 0]], np.nan_to_num(dv)))
            c1 = np.abs(np.einsum("ij,ij->i", cu[qruns[:, 1]], np.nan_to_num(dv)))
            gable0 = np.where(has, c0 >= c1, gable0)
        cand[qruns.reshape(-1)] = False
        sel = np.where(gable0[:, None], qruns[:, [0, 2]], qruns[:, [1, 3]])
        cand[sel.reshape(-1)] = True
    return cand[rid] & (ln > 0)


def overhang_offset(fp: Footprints, dist: F64) -> tuple[F64, B]:
    """Mitred outward offset of every corner by ``dist (k,)``; and per footprint whether
    the result is a valid polygon with the same corners.

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "hipped")
    >>> out, ok = overhang_offset(fp, np.array([0.5]))  # (c, 2) float64, (k,) bool
    >>> out.tolist(), ok.tolist()
    ([[-2.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-2.5, 1.5]], [True])
    """
    import shapely

    e = fp.uv[fp.nxt] - fp.uv
    ln = np.maximum(np.hypot(e[:, 0], e[:, 1]), 1e-300)
    n = np.column_stack([e[:, 1], -e[:, 0]]) / ln[:, None]  # right normal = outward
    n_in, n_out = n[fp.prv], n
    den = 1.0 + np.einsum("ij,ij->i", n_in, n_out)
    ok_c = den > 0.2
    off = (n_in + n_out) / np.where(ok_c, den, 1.0)[:, None]
    uv = fp.uv + off * dist[fp.cface][:, None]
    ok = np.bincount(fp.cface, ~ok_c, fp.k) == 0
    # rings closed by their first corner (appended after all corners, sorted back per ring)
    pts = np.vstack([uv, uv[fp.ring_start]])
    idx = np.concatenate([fp.cring, np.arange(len(fp.L))])
    order = np.argsort(idx, kind="stable")
    rings = shapely.linearrings(pts[order], indices=idx[order])
    simple = shapely.is_simple(rings)
    ok &= np.bincount(fp.ring_face, ~simple, fp.k) == 0
    # holes must stay inside the outer ring, rings must not touch
    multi = np.flatnonzero((fp.rings_per_face > 1) & ok)
    if len(multi):
        rs = offsets_from_lengths(fp.rings_per_face)
        for f in multi.tolist():
            rr = rings[rs[f] : rs[f + 1]]
            poly = shapely.Polygon(rr[0], list(rr[1:]))
            ok[f] = bool(poly.is_valid)
    return uv, ok


def merge_close_corners(fp: Footprints, radius: F64) -> tuple[Footprints, B]:
    """Merge consecutive corners closer than ``radius (k,)`` (in both coordinates, as
    points are welded) into the last of each run: such corners (duplicates, or made by a
    mitred overhang that closes a short edge) would give zero-length edges, degenerate
    walls and faces whose edges are used more than twice. Rings that would keep fewer
    than three corners are left alone (their roof fails validation and falls back).
    Returns the footprints and per footprint ``(k,)`` whether a corner was merged.

    Examples
    --------
    >>> ring = np.array([[0, 0], [4, 0], [4, 0], [4, 3], [0, 3]], float)
    >>> fp = Footprints(ring, np.array([5]), np.array([0]), np.array([0]), np.arange(5), 1,
    ...                 np.array([30.0]), np.array([np.nan]), np.full((1, 2), np.nan),
    ...                 np.zeros(1, np.int8), "flat")
    >>> out, merged = merge_close_corners(fp, np.array([1e-6]))
    >>> out.src.tolist(), merged.tolist()
    ([0, 2, 3, 4], [True])
    """
    d = np.abs(fp.uv[fp.nxt] - fp.uv).max(axis=1) if len(fp.uv) else np.zeros(0)
    close = d < radius[fp.cface]
    if not close.any():
        return fp, np.zeros(fp.k, dtype=bool)
    left = fp.L - np.bincount(fp.cring, close, len(fp.L)).astype(np.int64)
    close &= (left >= 3)[fp.cring]
    merged = np.bincount(fp.cface, close, fp.k) > 0
    if not close.any():
        return fp, merged
    return fp.without_corners(close), merged
