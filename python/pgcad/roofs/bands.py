"""Skeleton bands: the straight skeleton, profile heights and cutting faces into bands.

The Rust straight skeleton (:func:`run_skeleton`, ``pgcad._core.skeleton_batch``) gives
every footprint edge its skeleton face, planar in ``(x, y, t)``. Profiles piecewise
linear in ``t`` (mansard, gambrel, dome, round, onion) need every face cut along the
iso-lines of the breaks (:func:`split_bands`, one pass of ``_core.band_split``); a
half-hipped roof cuts the gabled skeleton at one level and puts the hipped skeleton of the
wavefront on top (:func:`half_hip`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad._arrays import offsets_from_lengths
from pgcad.geometry import ring_next
from pgcad.roofs.footprint import Footprints
from pgcad.roofs.params import F64, I64, P_SLOPE, B
from pgcad.roofs.soup import Pieces, newell, triangulate

__all__ = [
    "Skeleton",
    "avoid_nodes",
    "half_hip",
    "interp_rows",
    "quiet_level",
    "run_skeleton",
    "skeleton_available",
    "split_bands",
    "unimodal_faces",
]


def _skeleton_fn() -> Callable[..., Any]:
    fn = getattr(_core, "skeleton_batch", None)
    if fn is None:
        raise RuntimeError("pgcad._core.skeleton_batch is not available (rebuild the extension)")
    return fn  # type: ignore[no-any-return]


def skeleton_available() -> bool:
    """Whether the Rust straight skeleton is in this build of ``pgcad._core``.

    Examples
    --------
    >>> skeleton_available()
    True
    """
    return hasattr(_core, "skeleton_batch")


@dataclass
class Skeleton:
    """Straight skeletons of a batch of polygons (from :func:`run_skeleton`).

    Attributes
    ----------
    nodes : (n, 3) float64
        ``x, y, t``; each polygon's nodes start with its corners, in corner order.
    node_off : (k + 1,) int64
        Node offsets per polygon.
    face_off : (c + 1,) int64
        Offsets into ``face_nodes`` of each input edge's skeleton face.
    face_nodes : int64
        Global node ids of the faces.
    status : (k,) uint8
        0 solved, 1 solved after a tiny perturbation, 2 failed.

    Examples
    --------
    >>> sq = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float)
    >>> sk = run_skeleton(sq, np.array([4]), np.array([1]), np.ones(4))
    >>> sk.nodes.shape[1], sk.node_off.tolist(), np.diff(sk.face_off).tolist(), sk.status.tolist()
    (3, [0, 5], [3, 3, 3, 3], [0])
    """

    nodes: F64
    node_off: I64
    face_off: I64
    face_nodes: I64
    status: NDArray[np.uint8]


def run_skeleton(uv: F64, L: I64, rpf: I64, w: F64) -> Skeleton:
    """Weighted straight skeletons of polygons (rings ``uv (c, 2)`` of lengths ``L (r,)``,
    ``rpf (k,)`` rings per polygon, edge weights ``w (c,)``).

    Examples
    --------
    >>> sq = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float)
    >>> sk = run_skeleton(sq, np.array([4]), np.array([1]), np.ones(4))
    >>> float(sk.nodes[:, 2].max()), sk.status.tolist()
    (1.0, [0])
    """
    fn = _skeleton_fn()
    out = fn(
        np.ascontiguousarray(uv, dtype=np.float64).reshape(-1),
        offsets_from_lengths(L).astype(np.int64),
        offsets_from_lengths(rpf).astype(np.int64),
        np.ascontiguousarray(w, dtype=np.float64),
    )
    nodes, node_off, face_off, face_nodes, status = out
    nodes = np.asarray(nodes, dtype=np.float64).reshape(-1, 3)
    node_off = np.asarray(node_off, dtype=np.int64)
    face_off = np.asarray(face_off, dtype=np.int64)
    fl = np.diff(face_off)
    npoly = len(node_off) - 1
    # corner -> polygon
    corner_poly = np.repeat(np.repeat(np.arange(npoly), rpf), L)
    face_nodes = np.asarray(face_nodes, dtype=np.int64) + np.repeat(node_off[:-1][corner_poly], fl)
    return Skeleton(nodes, node_off, face_off, face_nodes, np.asarray(status, dtype=np.uint8))


def interp_rows(t: F64, row: I64, T: F64, H: F64) -> F64:
    """Piecewise linear ``H(t)`` with per-row breakpoints ``T (k, K)`` (one pass of the
    Rust core, ``_core.piecewise_linear``).

    Examples
    --------
    >>> interp_rows(np.array([0.5, 2.0]), np.array([0, 0]), np.array([[0.0, 1.0, 3.0]]),
    ...             np.array([[0.0, 2.0, 3.0]])).tolist()
    [1.0, 2.5]
    """
    K = T.shape[1]
    return np.asarray(
        _core.piecewise_linear(
            np.ascontiguousarray(t, dtype=np.float64),
            np.ascontiguousarray(row, dtype=np.int64),
            np.ascontiguousarray(T, dtype=np.float64).reshape(-1),
            np.ascontiguousarray(H, dtype=np.float64).reshape(-1),
            K,
        )
    )


def unimodal_faces(t: F64, corners: I64, ring_len: I64) -> B:
    """Whether ``t`` along each ring rises then falls once (cyclically, plateaus ignored):
    then every level line cuts the (simple, planar) face in one segment, so a
    Sutherland-Hodgman split at any level gives one piece per side.

    Examples
    --------
    >>> t = np.array([0, 1, 2, 1, 0, 1, 0, 1.0])  # a ring rising once, a ring with two peaks
    >>> unimodal_faces(t, np.arange(8), np.array([4, 4])).tolist()
    [True, False]
    """
    R = len(ring_len)
    nx = ring_next(ring_len)
    tc = t[corners]
    scale = np.maximum(np.abs(tc), 1.0)
    dt = tc[nx] - tc
    sg = np.where(dt > 1e-12 * scale, 1, np.where(dt < -1e-12 * scale, -1, 0))
    cring = np.repeat(np.arange(R), ring_len)
    nz = sg != 0
    s2, r2 = sg[nz], cring[nz]
    l2 = np.bincount(r2, minlength=R).astype(np.int64)
    if len(s2) == 0:
        return np.ones(R, dtype=bool)
    changes = np.bincount(r2, s2 != s2[ring_next(l2)], R)
    return changes <= 2


def avoid_nodes(T: F64, t: F64, row: I64) -> F64:
    """Move the interior levels ``T[:, 1:-1]`` that pass within ``1e-4`` of the span from a
    node's time by twice that (levels through, or just beside, skeleton nodes would make
    slivers thinner than the weld radius).

    Examples
    --------
    >>> T = np.array([[0.0, 0.5, 1.0]])  # (k, K) levels; a node at t = 0.50001
    >>> avoid_nodes(T, np.array([0.50001]), np.array([0])).round(6).tolist()
    [[0.0, 0.5002, 1.0]]
    """
    k, K = T.shape
    if K <= 2 or len(t) == 0:
        return T
    span = np.maximum(T[:, -1] - T[:, 0], 1e-12)
    big = float(np.abs(T).max() + np.abs(t).max() + 1.0) * 4.0
    key = row * big + t
    order = np.argsort(key)
    ks = key[order]
    T = T.copy()
    delta = 1e-4 * span
    for _ in range(3):
        lv = T[:, 1:-1]
        q = (np.arange(k)[:, None] * big + lv).reshape(-1)
        pos = np.searchsorted(ks, q)
        lo = ks[np.clip(pos - 1, 0, len(ks) - 1)]
        hi = ks[np.clip(pos, 0, len(ks) - 1)]
        d = np.minimum(np.abs(q - lo), np.abs(q - hi)).reshape(k, K - 2)
        near = d < delta[:, None]
        if not near.any():
            break
        lv = np.where(near, lv + 2 * delta[:, None], lv)
        T[:, 1:-1] = np.minimum(lv, T[:, -1:] - delta[:, None])
    return T


def split_bands(pc: Pieces, T: F64) -> Pieces:
    """Split faces (planar in x, y, t) along ``t = T[:, 1:-1]`` (``T (k, K)`` per roof):
    one piece per band and face (faces whose ``t`` is not unimodal along their ring are
    triangulated first), in one pass of the Rust core (``_core.band_split``; crossing
    points shared by neighbours).

    Examples
    --------
    >>> from pgcad.roofs.soup import Pieces
    >>> P = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0], [1, 1, 1]], float)  # x, y, t
    >>> pc = Pieces(P, np.zeros(5, np.int64), np.array([0, 1, 2, 3, -1]),  # 4 hip triangles
    ...             np.array([0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4]), np.full(4, 3),
    ...             np.zeros(4, np.int64), np.ones(4, np.int64), np.arange(4), np.arange(4))
    >>> out = split_bands(pc, np.array([[0.0, 0.5, 1.0]]))  # cut every face at t = 0.5
    >>> out.ring_len.tolist(), out.face_src.tolist()  # a trapezoid and a triangle per face
    ([4, 3, 4, 3, 4, 3, 4, 3], [0, 0, 1, 1, 2, 2, 3, 3])
    """
    corners, ring_len = pc.corners, pc.ring_len
    conv = unimodal_faces(pc.pts[:, 2], corners, ring_len)
    if not conv.all():
        cf = np.flatnonzero(~conv)
        cring_all = np.repeat(np.arange(len(ring_len)), ring_len)
        sel = np.isin(cring_all, cf)
        tri, tface = triangulate(pc.pts, corners[sel], ring_len[cf])
        keepf = np.flatnonzero(conv)
        pc = pc.faces(
            np.concatenate([keepf, cf[tface]]),
            np.concatenate([corners[conv[cring_all]], tri.reshape(-1)]),
            np.concatenate([ring_len[keepf], np.full(len(tri), 3)]),
        )
    K = T.shape[1]
    newp, pring, corners2, poff, src = _core.band_split(
        np.ascontiguousarray(pc.pts, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(pc.corners, dtype=np.int64),
        offsets_from_lengths(pc.ring_len).astype(np.int64),
        np.ascontiguousarray(pc.face_roof, dtype=np.int64),
        np.ascontiguousarray(T[:, 1:-1], dtype=np.float64).reshape(-1),
        K - 2,
    )
    newroof = pc.face_roof[pring]
    return Pieces(
        np.concatenate([pc.pts, newp.reshape(-1, 3)]),
        np.concatenate([pc.pt_roof, newroof]),
        np.concatenate([pc.pt_corner, np.full(len(newroof), -1, dtype=np.int64)]),
        corners2,
        np.diff(poff),
        pc.face_roof[src],
        pc.part[src],
        pc.face_corner[src],
        pc.face_src[src],
    )


def quiet_level(t: F64, row: I64, tmax: F64, lo: float, hi: float) -> F64:
    """Per row ``(k,)``: the middle of the widest gap between node times inside
    ``[lo, hi] * tmax`` (a level far from skeleton events: no tiny wavefront edges).

    Examples
    --------
    >>> t = np.array([0.0, 0.1, 0.2, 0.8, 1.0])  # node times of one roof
    >>> quiet_level(t, np.zeros(5, np.int64), np.array([1.0]), 0.1, 0.9)  # (k,)
    array([0.5])
    """
    k = len(tmax)
    a, b = lo * tmax, hi * tmax
    inside = (t > a[row]) & (t < b[row])
    tt = np.concatenate([t[inside], a, b])
    rr = np.concatenate([row[inside], np.arange(k), np.arange(k)])
    order = np.lexsort((tt, rr))
    tt, rr = tt[order], rr[order]
    gap = np.where(rr[1:] == rr[:-1], tt[1:] - tt[:-1], -1.0)
    best = np.full(k, -1.0)
    np.maximum.at(best, rr[:-1], gap)
    is_best = (gap == best[rr[:-1]]) & (gap >= 0)
    first = np.full(k, -1, dtype=np.int64)
    pos = np.flatnonzero(is_best)[::-1]
    first[rr[pos]] = pos
    mid = 0.5 * (tt[first] + tt[first + 1])
    return np.where(first >= 0, mid, 0.5 * (a + b))


def _wavefront_rings(pc: Pieces, lev: F64, keepf: B, k: int) -> tuple[list[list[int]], I64, B]:
    """The wavefront at the level ``lev`` (per point ``(p,)``): the directed edges of the
    kept pieces ``keepf (f,)`` along the level, not cancelled by a reverse, chained into
    rings (a Python loop over wavefront points: a few per footprint). Returns the rings
    (point ids), the roof of each ring and per roof ``(k,)`` a failure flag."""
    pts, pt_roof, corners, ring_len = pc.pts, pc.pt_roof, pc.corners, pc.ring_len
    on = np.abs(pts[:, 2] - lev) <= 1e-9 * np.maximum(lev, 1.0)
    cring = np.repeat(np.arange(len(ring_len)), ring_len)
    nx = ring_next(ring_len)
    a, b = corners, corners[nx]
    m = keepf[cring] & on[a] & on[b] & (a != b)
    ea, eb = a[m], b[m]
    NP = len(pts)
    cancel = np.isin(ea * NP + eb, eb * NP + ea)
    ea, eb = ea[~cancel], eb[~cancel]
    # wavefront rings: walk eb -> ea (reverse: the kept region is on the edges' left)
    succ = np.full(NP, -1, dtype=np.int64)
    succ[eb] = ea
    bad_pt = (np.bincount(eb, minlength=NP) > 1) | (np.bincount(ea, minlength=NP) > 1)
    fail = np.zeros(k, dtype=bool)
    np.logical_or.at(fail, pt_roof[np.flatnonzero(bad_pt)], True)
    seen = np.zeros(NP, dtype=bool)
    rings: list[list[int]] = []
    ring_roof: list[int] = []
    for p0 in np.flatnonzero(succ >= 0).tolist():
        if seen[p0] or fail[pt_roof[p0]]:
            continue
        ring = [p0]
        seen[p0] = True
        q = int(succ[p0])
        ok = True
        while q != p0:
            if q < 0 or seen[q]:
                ok = False
                break
            ring.append(q)
            seen[q] = True
            q = int(succ[q])
        if not ok or len(ring) < 3:
            fail[pt_roof[p0]] = True
            continue
        rings.append(ring)
        ring_roof.append(int(pt_roof[p0]))
    return rings, np.asarray(ring_roof, dtype=np.int64), fail


def _wavefront_polygons(
    pts: F64, rings: list[list[int]], rr: I64, k: int, tmax: F64, fail: B
) -> tuple[I64, I64, I64, B]:
    """Group wavefront rings into polygons: every outer ring (positive area) with the
    holes inside it. Returns the ring lengths ``(w,)``, their corners (flat), the polygon
    of each ring (-1: none) and whether each ring is an outer ring; sets ``fail (k,)``
    for roofs whose rings cannot be grouped."""
    lens = np.asarray([len(x) for x in rings], dtype=np.int64)
    flat = np.asarray([i for x in rings for i in x], dtype=np.int64)
    ring_poly = np.full(len(rings), -1, dtype=np.int64)
    outer = np.zeros(len(rings), dtype=bool)
    if not len(rings):
        return lens, flat, ring_poly, outer
    va, _ = newell(np.column_stack([pts[:, :2], np.zeros(len(pts))]), flat, lens)
    outer = va[:, 2] > 0
    nout = np.bincount(rr[outer], minlength=k)
    fail |= (nout == 0) & (tmax > 0)
    oi = np.flatnonzero(outer)
    ring_poly[oi] = np.arange(len(oi))
    holes = np.flatnonzero(~outer)
    one = nout[rr[holes]] == 1
    if one.any():  # the roof's only outer ring
        first_outer = np.full(k, -1, dtype=np.int64)
        first_outer[rr[oi]] = ring_poly[oi]
        ring_poly[holes[one]] = first_outer[rr[holes[one]]]
    if (~one).any():  # several outer rings: the one containing the hole
        import shapely

        starts = offsets_from_lengths(lens)
        for h in holes[~one].tolist():
            q = shapely.Point(pts[flat[starts[h]], :2])
            for o in oi[rr[oi] == rr[h]].tolist():
                poly = shapely.Polygon(pts[flat[starts[o] : starts[o + 1]], :2])
                if poly.contains(q):
                    ring_poly[h] = ring_poly[o]
                    break
        fail[rr[ring_poly < 0]] = True
    return lens, flat, ring_poly, outer


def _hipped_tops(
    pts: F64, rings: list[list[int]], rr: I64, lens: I64, ring_poly: I64, outer: B, fail: B
) -> tuple[F64, I64, I64, I64, I64, I64]:
    """The hipped skeletons of the wavefront polygons of the roofs not failed: new points
    ``(n, 3)`` (``x, y`` and the skeleton time above the level) with their roofs, and
    faces (corners as point ids, new points numbered after ``pts``; lengths; roofs;
    source ids). Sets ``fail`` for roofs whose skeleton failed."""
    NP = len(pts)
    empty = np.zeros(0, np.int64)
    good = ~fail[rr] & (ring_poly >= 0) if len(rings) else np.zeros(0, bool)
    if not good.any():
        return np.zeros((0, 3)), empty, empty, empty, empty, empty
    gr = np.flatnonzero(good)
    gr = gr[np.lexsort((~outer[gr], ring_poly[gr]))]  # rings by polygon, outer ring first
    gl = lens[gr]
    gflat = np.concatenate([np.asarray(rings[i]) for i in gr])
    polys_u, rpf = np.unique(ring_poly[gr], return_counts=True)
    proof = rr[gr][offsets_from_lengths(rpf)[:-1]]  # roof of each polygon
    npoly = len(polys_u)
    sk = run_skeleton(pts[gflat, :2], gl, rpf, np.ones(len(gflat)))
    sk_ok = sk.status < 2
    fail[proof[~sk_ok]] = True
    node_poly = np.repeat(np.arange(npoly), np.diff(sk.node_off))
    local = np.arange(len(sk.nodes)) - sk.node_off[:-1][node_poly]
    ncorner = np.bincount(np.repeat(np.arange(npoly), rpf), weights=gl, minlength=npoly)
    ncorner = ncorner.astype(np.int64)
    cstart = offsets_from_lengths(ncorner)[:-1]
    is_in = local < ncorner[node_poly]
    # map nodes: input ones to existing points, new ones appended
    gid = np.empty(len(sk.nodes), dtype=np.int64)
    gid[is_in] = gflat[cstart[node_poly[is_in]] + local[is_in]]
    newn = np.flatnonzero(~is_in)
    gid[newn] = NP + np.arange(len(newn))
    fl = np.diff(sk.face_off)
    fpoly = np.repeat(np.repeat(np.arange(npoly), rpf), gl)
    fm = (fl >= 3) & sk_ok[fpoly]
    nf = int(fm.sum())
    return (
        sk.nodes[newn].copy(),
        proof[node_poly[newn]],
        gid[sk.face_nodes[np.repeat(fm, fl)]],
        fl[fm],
        proof[fpoly[fm]],
        -(10**9) - np.arange(nf),
    )


def half_hip(fp: Footprints, pc: Pieces, tmax: F64) -> tuple[Pieces, B]:
    """The gabled skeleton ``pc`` (points ``x, y, t``) below a level ``t0`` about half of
    ``tmax (k,)``, the hipped skeleton of the wavefront at ``t0`` above it. Returns the
    pieces with their heights (``tan(pitch) * t`` below, continued above) and per roof
    ``(k,)`` a failure flag (the upper part could not be built).

    Examples
    --------
    >>> from pgcad.roofs.kinds import skeleton_soup
    >>> from pgcad.roofs.soup import check_soup
    >>> rect = np.array([[-3, -1], [3, -1], [3, 1], [-3, 1]], float)
    >>> fp = Footprints(rect, np.array([4]), np.array([0]), np.array([0]), np.arange(4), 1,
    ...                 np.array([45.0]), np.array([np.nan]), np.full((1, 2), np.nan),
    ...                 np.zeros(1, np.int8), "half-hipped")
    >>> s, status, gable, broken = skeleton_soup(fp)  # calls half_hip on the gabled skeleton
    >>> broken.tolist(), check_soup(s, 1)[1].tolist(), check_soup(s, 1)[2].round(4).tolist()
    ([False], [True], [5.9167])
    """
    k = fp.k
    s = np.tan(np.radians(fp.pitch))
    t0 = quiet_level(pc.pts[:, 2], pc.pt_roof, tmax, 0.4, 0.6)  # not through a node
    pc = split_bands(pc, np.stack([np.zeros(k), t0, tmax], 1))
    pts, pt_roof = pc.pts, pc.pt_roof
    lev = t0[pt_roof]
    tol = 1e-9 * np.maximum(lev, 1.0)
    cring = np.repeat(np.arange(len(pc.ring_len)), pc.ring_len)
    above = pts[pc.corners, 2] > lev[pc.corners] + tol[pc.corners]
    keepf = np.bincount(cring, above, len(pc.ring_len)) == 0
    rings, rr, fail = _wavefront_rings(pc, lev, keepf, k)
    lens, _flat, ring_poly, outer = _wavefront_polygons(pts, rings, rr, k, tmax, fail)
    has_ring = np.bincount(rr, minlength=k) > 0 if len(rings) else np.zeros(k, bool)
    fail |= ~has_ring & (tmax > 0)
    newp, nroof, up_c, up_l, up_roof, up_src = _hipped_tops(
        pts, rings, rr, lens, ring_poly, outer, fail
    )
    newp[:, 2] = (s * t0)[nroof] + s[nroof] * newp[:, 2]
    lower = pts.copy()
    lower[:, 2] = s[pt_roof] * pts[:, 2]
    # kept lower pieces (roofs not failed) and the upper faces
    fok = keepf & ~fail[pc.face_roof]
    out = Pieces(
        np.concatenate([lower, newp]),
        np.concatenate([pt_roof, nroof]),
        np.concatenate([pc.pt_corner, np.full(len(nroof), -1, dtype=np.int64)]),
        np.concatenate([pc.corners[fok[cring]], up_c]),
        np.concatenate([pc.ring_len[fok], up_l]),
        np.concatenate([pc.face_roof[fok], up_roof]),
        np.concatenate([pc.part[fok], np.full(len(up_l), P_SLOPE)]),
        np.concatenate([pc.face_corner[fok], np.full(len(up_l), -1, dtype=np.int64)]),
        np.concatenate([pc.face_src[fok], up_src]),
    )
    return out, fail
