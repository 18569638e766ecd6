"""The reader's polygon recovery: coplanar triangles merged back into faces with holes."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from pgcad.io.report import ImportReport

__all__ = ["Polygons", "flatten_rings", "polygons_of", "split_refused"]


class Polygons(NamedTuple):
    """The planar polygons :func:`polygons_of` recovers from triangles.

    Attributes
    ----------
    positions : (c, 3) float64
        Ring corners, ring after ring.
    ring_lengths : (r,) int64
    rings_per_face : (k,) int64
        Outer ring first, then holes.
    node : (k,) int64
        The entry (node or feature) of each face.
    material : (k,) int64
        The material slot of each face (-1 none).
    uvs : (c, 2) float64
        Per-corner UVs (NaN where none).
    precision : (k,) float64
        How far a corner of each face may be off its true position (the largest
        rounding of its triangles' corners).
    cluster : (k,) int64
        The triangle cluster each face came from.
    triangle_cluster : (t,) int64
        The cluster of each input triangle (-1: left out as degenerate).

    Examples
    --------
    >>> P = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.0]])
    >>> z = np.zeros(2, np.int64)
    >>> pg = polygons_of(P, np.full((4, 3), np.nan), None, np.array([[0, 1, 2], [0, 2, 3]]),
    ...                  z, z, True, precision=np.full(4, 1e-7))
    >>> pg.rings_per_face.tolist(), pg.precision.tolist(), pg.triangle_cluster.tolist()
    ([1], [1e-07], [0, 0])
    """

    positions: NDArray[np.float64]
    ring_lengths: NDArray[np.int64]
    rings_per_face: NDArray[np.int64]
    node: NDArray[np.int64]
    material: NDArray[np.int64]
    uvs: NDArray[np.float64]
    precision: NDArray[np.float64]
    cluster: NDArray[np.int64]
    triangle_cluster: NDArray[np.int64]


def _frame(n: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Two unit vectors spanning the plane of normal ``n`` (x, y, n right-handed)."""
    nx, ny, nz = (float(c) for c in n)
    ln = (nx * nx + ny * ny + nz * nz) ** 0.5
    nx, ny, nz = nx / ln, ny / ln, nz / ln
    ax, ay, az = abs(nx), abs(ny), abs(nz)
    # x = n x e for the axis e along n's smallest component
    if ax <= ay and ax <= az:
        x = (0.0, nz, -ny)
    elif ay <= az:
        x = (-nz, 0.0, nx)
    else:
        x = (ny, -nx, 0.0)
    lx = (x[0] ** 2 + x[1] ** 2 + x[2] ** 2) ** 0.5
    x0, x1, x2 = x[0] / lx, x[1] / lx, x[2] / lx
    y = (ny * x2 - nz * x1, nz * x0 - nx * x2, nx * x1 - ny * x0)
    return np.array([x0, x1, x2]), np.array(y)


def _trace_boundaries(
    P: NDArray[np.float64],
    T: NDArray[np.int64],
    vid: NDArray[np.int64],
    cluster: NDArray[np.int64],
    want: NDArray[np.bool_],
    nrm: NDArray[np.float64],
) -> (
    tuple[
        NDArray[np.int64],
        NDArray[np.int64],
        NDArray[np.int64],
        NDArray[np.int64],
        NDArray[np.int64],
    ]
    | None
):
    """Polygons of triangle clusters by tracing their boundary edges (vectorized).

    Handles the clusters ``want`` whose boundary is a set of simple rings: one outer ring
    (counter-clockwise about the cluster normal) with any holes, or several outer rings
    without holes. Others (non-manifold edges, rings touching at a vertex, several outer
    rings with holes) are left to the shapely union.

    Returns ring corners (corner indices), ring lengths, rings per face, the cluster of
    each face and the clusters done; None if there is nothing to do.
    """
    from pgcad.geometry import cross

    tri = np.flatnonzero(want[cluster])
    if not len(tri):
        return None
    n_cl = len(want)
    tc = cluster[tri]
    a = T[tri]
    # directed edges (corner from, corner to) and their cluster
    ea = np.concatenate([a[:, 0], a[:, 1], a[:, 2]])
    eb = np.concatenate([a[:, 1], a[:, 2], a[:, 0]])
    ec = np.concatenate([tc, tc, tc])
    va, vb = vid[ea], vid[eb]
    lo, hi = np.minimum(va, vb), np.maximum(va, vb)
    order = np.lexsort((hi, lo, ec))
    k = np.stack([ec, lo, hi], axis=1)[order]
    start = np.ones(len(order), dtype=bool)
    start[1:] = (k[1:] != k[:-1]).any(axis=1)
    gid = np.cumsum(start) - 1
    gsize = np.bincount(gid)
    bad = np.zeros(n_cl, dtype=bool)
    # an undirected edge used twice must be used in both directions, never more than twice
    two = gsize[gid] == 2
    fwd = (va < vb)[order]
    same_dir = np.zeros(len(gsize), dtype=bool)
    g2 = np.flatnonzero(start & two)
    same_dir[gid[g2]] = fwd[g2] == fwd[g2 + 1]
    bad[k[(gsize[gid] > 2) | (two & same_dir[gid]), 0]] = True
    boundary = order[gsize[gid] == 1]
    bc, bva, bvb, bca = ec[boundary], va[boundary], vb[boundary], ea[boundary]
    # successor: the boundary edge of the same cluster leaving the end vertex
    V = int(vid.max()) + 1 if len(vid) else 1
    key_from = bc * V + bva
    key_to = bc * V + bvb
    so = np.argsort(key_from, kind="stable")
    sk = key_from[so]
    dup = np.zeros(len(sk), dtype=bool)
    dup[1:] = sk[1:] == sk[:-1]
    bad[bc[so[dup]]] = True
    pos = np.searchsorted(sk, key_to)
    pos[pos >= len(sk)] = 0
    missing = sk[pos] != key_to
    bad[bc[missing]] = True
    succ = so[pos]
    succ[missing] = np.flatnonzero(missing)
    ok_e = ~bad[bc]
    E = len(bc)
    if not ok_e.any():
        return None
    # cycles: label = smallest edge index of the cycle (pointer jumping)
    label = np.arange(E, dtype=np.int64)
    jump = succ.copy()
    for _ in range(max(1, int(np.ceil(np.log2(max(E, 2))))) + 1):
        label = np.minimum(label, label[jump])
        jump = jump[jump]
    # rank of each edge in its cycle, counted from the cycle's smallest edge
    pred = np.empty(E, dtype=np.int64)
    pred[succ] = np.arange(E)
    head = label == np.arange(E)
    idx = np.arange(E)
    ptr = np.where(head, idx, pred)
    d = np.where(head, 0, 1).astype(np.int64)
    for _ in range(max(1, int(np.ceil(np.log2(max(E, 2))))) + 1):
        d = d + np.where(ptr == idx, 0, d[ptr])
        ptr = ptr[ptr]
    ring_order = np.lexsort((d, label))
    ring_order = ring_order[ok_e[ring_order]]
    lab_o = label[ring_order]
    rstart = np.flatnonzero(np.r_[True, lab_o[1:] != lab_o[:-1]])
    rlen = np.diff(np.r_[rstart, len(ring_order)])
    rcl = bc[ring_order[rstart]]
    corners = bca[ring_order]
    # signed ring area about the cluster normal: > 0 outer, < 0 hole
    pts = P[corners]
    cring = np.repeat(np.arange(len(rlen)), rlen)
    anchor = pts[rstart][cring]
    nxt = np.arange(len(corners)) + 1
    nxt[rstart + rlen - 1] = rstart
    cr = cross(pts - anchor, pts[nxt] - anchor)
    first_tri = np.full(n_cl, -1, dtype=np.int64)
    first_tri[tc[::-1]] = tri[::-1]
    rn = nrm[first_tri[rcl]]
    area = np.bincount(cring, np.einsum("ij,ij->i", cr, rn[cring]), len(rlen)) / 2
    outer = area > 0
    n_out = np.bincount(rcl, outer, n_cl).astype(np.int64)
    n_hole = np.bincount(rcl, ~outer, n_cl).astype(np.int64)
    good_cl = want & ~bad & (n_out >= 1) & ((n_out == 1) | (n_hole == 0))
    keep_r = good_cl[rcl]
    if not keep_r.any():
        return None
    # faces: per good cluster with one outer ring, outer first then holes; clusters with
    # several outer rings (no holes): one face per ring
    rr = np.flatnonzero(keep_r)
    single = n_out[rcl[rr]] == 1
    face_key = np.where(single, rcl[rr], -1 - rr)  # several outers: each ring its own face
    o2 = np.lexsort((~outer[rr], face_key))
    rr = rr[o2]
    fk = face_key[o2]
    fstart = np.flatnonzero(np.r_[True, fk[1:] != fk[:-1]])
    rpf = np.diff(np.r_[fstart, len(rr)])
    fcl = rcl[rr[fstart]]
    cstart = np.r_[0, np.cumsum(rlen)][:-1]
    sel = _ranges(cstart[rr], rlen[rr])
    return corners[sel], rlen[rr], rpf, fcl, np.flatnonzero(good_cl)


def _ranges(starts: NDArray[np.int64], lengths: NDArray[np.int64]) -> NDArray[np.int64]:
    """Concatenated ``arange(s, s + n)`` for each start and length."""
    total = int(lengths.sum())
    off = np.cumsum(lengths) - lengths
    return np.arange(total, dtype=np.int64) - np.repeat(off - starts, lengths)


def polygons_of(
    P: NDArray[np.float64],
    NRM: NDArray[np.float64],
    UV: NDArray[np.float64] | None,
    T: NDArray[np.int64],
    TM: NDArray[np.int64],
    TN: NDArray[np.int64],
    merge: bool,
    precision: NDArray[np.float64] | None = None,
    union: bool = False,
) -> Polygons:
    """Planar polygons from triangles.

    Parameters
    ----------
    P, NRM : (n, 3) float64
        Corner positions and normals (NaN normals: none).
    UV : (n, 2) float64 or None
    T : (t, 3) int64
        Triangles (corner indices).
    TM, TN : (t,) int64
        Material slot (-1 none) and entry of each triangle.
    merge : bool
        Merge coplanar triangles of one entry and material into polygons (with holes);
        False: one face per triangle.
    precision : (n,) float64, optional
        How far each corner may be off its true position (default 0).
    union : bool
        Merge clusters of more than two triangles by their union in their plane (shapely)
        rather than by tracing their boundary edges: slower, but right where triangles
        meet at T-junctions (a corner of one on an edge of the other), where the traced
        rings run along themselves.

    Returns
    -------
    Polygons

    Examples
    --------
    >>> P = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0.0]])
    >>> T = np.array([[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]])
    >>> z = np.zeros(4, np.int64)
    >>> pg = polygons_of(P, np.full((6, 3), np.nan), None, T, z, z, True)
    >>> pg.ring_lengths.tolist(), pg.rings_per_face.tolist()
    ([6], [1])
    """
    import shapely

    from pgcad.geometry import cross, normalize

    n_in = len(T)
    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    cr = cross(b - a, c - a)
    area2 = np.linalg.norm(cr, axis=1)
    scale = max(float(np.abs(P).max()) if len(P) else 1.0, 1.0)
    prec_v = np.zeros(len(P)) if precision is None else np.asarray(precision, np.float64)
    # degenerate: thinner than the rounding of its corners, or than its own length allows
    # (relative to the triangle, not to the scene: a small face far out is no sliver)
    edge = np.sqrt(np.maximum.reduce([((b - a) ** 2).sum(1), ((c - b) ** 2).sum(1),
                                      ((a - c) ** 2).sum(1)]))  # fmt: skip
    keep = (area2 > 1e-12 * edge * edge) & (area2 > prec_v[T].max(axis=1) * edge)
    T, TM, TN, cr, area2 = T[keep], TM[keep], TN[keep], cr[keep], area2[keep]
    n_geo = cr / area2[:, None]
    n_att = normalize(NRM[T[:, 0]])
    use_att = (np.einsum("ij,ij->i", np.nan_to_num(n_att), n_geo) > 0.999) & (
        (NRM[T] == NRM[T[:, :1]]).all(axis=(1, 2))
    )
    nkey_f = np.where(use_att[:, None], n_att, n_geo)
    nq = np.round(nkey_f * 1e6).astype(np.int64)
    mat_slot = np.where(TM < 0, len(np.unique(TM)) + 10**9, TM)
    if not merge or len(T) == 0:
        cluster = np.arange(len(T))
    else:
        d = np.einsum("ij,ij->i", nkey_f, P[T[:, 0]])
        order = np.lexsort((d, nq[:, 2], nq[:, 1], nq[:, 0], mat_slot, TN))
        keys = np.stack([TN, mat_slot, nq[:, 0], nq[:, 1], nq[:, 2]], axis=1)[order]
        ds = d[order]
        new = np.ones(len(T), dtype=bool)
        new[1:] = (keys[1:] != keys[:-1]).any(axis=1) | (np.diff(ds) > 1e-6 * scale)
        cid = np.cumsum(new) - 1
        cluster = np.empty(len(T), dtype=np.int64)
        cluster[order] = cid
    n_cl = int(cluster.max()) + 1 if len(T) else 0
    cl_prec = np.zeros(n_cl)
    if n_cl:
        np.maximum.at(cl_prec, cluster, prec_v[T].max(axis=1))
    fcl: list[NDArray[np.int64]] = []
    corder = np.argsort(cluster, kind="stable")
    cbounds = np.searchsorted(cluster[corder], np.arange(n_cl + 1))
    ring_pts: list[NDArray[np.float64]] = []
    ring_uvs: list[NDArray[np.float64]] = []
    ring_len: list[int] = []
    rpf: list[int] = []
    fnode: list[int] = []
    fmat: list[int] = []
    # Fast paths (vectorized): single triangles, and two triangles sharing an edge (quads).
    size = np.diff(cbounds)
    first = corder[cbounds[:-1]]
    slow = size > 2
    c1 = np.flatnonzero(size == 1)
    fast_rings = [T[first[c1]]]
    fast_cl = [c1]
    c2 = np.flatnonzero(size == 2)
    vid = np.zeros(0, dtype=np.int64)
    if len(c2) or slow.any():
        rows = np.ascontiguousarray(P).view(np.dtype((np.void, 24))).reshape(-1)
        _u, vid = np.unique(rows, return_inverse=True)
        vid = vid.reshape(-1).astype(np.int64)
    if len(c2):
        A, B = T[first[c2]], T[corder[cbounds[c2] + 1]]
        VA, VB = vid[A], vid[B]
        quad = np.full((len(c2), 4), -1, dtype=np.int64)
        found = np.zeros(len(c2), dtype=bool)
        for r in range(3):
            for k in range(3):
                hit = (
                    ~found
                    & (VB[:, k] == VA[:, (r + 2) % 3])
                    & (VB[:, (k + 1) % 3] == VA[:, (r + 1) % 3])
                    & (VB[:, (k + 2) % 3] != VA[:, r])
                )
                quad[hit] = np.stack(
                    [A[hit, r], A[hit, (r + 1) % 3], B[hit, (k + 2) % 3], A[hit, (r + 2) % 3]], 1
                )
                found |= hit
        slow[c2[~found]] = True
        fast_rings.append(quad[found])
        fast_cl.append(c2[found])
    if slow.any() and not union:
        traced = _trace_boundaries(P, T, vid, cluster, slow, nkey_f)
        if traced is not None:
            corners_t, rlen_t, rpf_t, fcl_t, done = traced
            ring_pts.append(P[corners_t])
            ring_uvs.append(
                UV[corners_t] if UV is not None else np.full((len(corners_t), 2), np.nan)
            )
            ring_len.extend(rlen_t.tolist())
            rpf.extend(rpf_t.tolist())
            fnode.extend(TN[first[fcl_t]].tolist())
            fmat.extend(TM[first[fcl_t]].tolist())
            fcl.append(fcl_t)
            slow[done] = False
    for rings_k, cl in zip(fast_rings, fast_cl, strict=True):
        if not len(cl):
            continue
        corners = rings_k.reshape(-1)
        ring_pts.append(P[corners])
        ring_uvs.append(UV[corners] if UV is not None else np.full((len(corners), 2), np.nan))
        k = rings_k.shape[1]
        ring_len.extend([k] * len(cl))
        rpf.extend([1] * len(cl))
        fnode.extend(TN[first[cl]].tolist())
        fmat.extend(TM[first[cl]].tolist())
        fcl.append(cl)
    for ci in np.flatnonzero(slow).tolist():
        tris = corder[cbounds[ci] : cbounds[ci + 1]]
        t0 = int(tris[0])
        node, mslot = int(TN[t0]), int(TM[t0])
        x, y = _frame(nkey_f[t0])
        cidx, loc = np.unique(T[tris].reshape(-1), return_inverse=True)
        pts3 = P[cidx]
        o = pts3[0]
        uv2 = np.stack([(pts3 - o) @ x, (pts3 - o) @ y], axis=1)
        lookup = dict(zip(map(tuple, uv2.tolist()), cidx.tolist(), strict=True))
        tri2 = uv2[loc.reshape(-1, 3)]
        polys = shapely.polygons(np.concatenate([tri2, tri2[:, :1]], axis=1))
        merged = shapely.union_all(polys)
        parts = [q for q in shapely.get_parts(merged) if q.geom_type == "Polygon" and q.area > 0]
        for poly in parts:
            poly = shapely.orient_polygons(poly)
            rings_here = [poly.exterior, *poly.interiors]
            nr = 0
            for ring in rings_here:
                co = np.asarray(ring.coords)[:-1]
                if len(co) < 3:
                    continue
                idxs = []
                for u, v in co.tolist():
                    q = lookup.get((u, v))
                    idxs.append(-1 if q is None else q)
                ia = np.asarray(idxs)
                p3 = np.where(
                    (ia >= 0)[:, None], P[np.maximum(ia, 0)], o + co[:, :1] * x + co[:, 1:2] * y
                )
                ring_pts.append(p3)
                if UV is not None:
                    ring_uvs.append(np.where((ia >= 0)[:, None], UV[np.maximum(ia, 0)], np.nan))
                else:
                    ring_uvs.append(np.full((len(co), 2), np.nan))
                ring_len.append(len(co))
                nr += 1
            if nr:
                rpf.append(nr)
                fnode.append(node)
                fmat.append(mslot)
                fcl.append(np.array([ci], dtype=np.int64))
    face_cl = np.concatenate(fcl) if fcl else np.zeros(0, dtype=np.int64)
    tri_cl = np.full(n_in, -1, dtype=np.int64)
    tri_cl[np.flatnonzero(keep)] = cluster
    return Polygons(
        np.concatenate(ring_pts) if ring_pts else np.zeros((0, 3)),
        np.asarray(ring_len, dtype=np.int64),
        np.asarray(rpf, dtype=np.int64),
        np.asarray(fnode, dtype=np.int64),
        np.asarray(fmat, dtype=np.int64),
        np.concatenate(ring_uvs) if ring_uvs else np.zeros((0, 2)),
        cl_prec[face_cl],
        face_cl,
        tri_cl,
    )


def flatten_rings(
    pos: NDArray[np.float64],
    ring_len: NDArray[np.int64],
    rpf: NDArray[np.int64],
    precision: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """Project the corners of faces that merging made non-planar onto their plane.

    A merged polygon joins triangles coplanar to within the merge's tolerance; a face
    whose corners are off its (mean) plane by more than half the builders' planarity
    tolerance (relative to the face's size, or covering its ``precision``, see
    :func:`pgcad.validation_batch.validate_rings`) has them moved onto it. The others are
    left untouched: their corners stay bit-identical to the neighbours' so closed shells
    stay closed.

    Parameters
    ----------
    pos : (c, 3) float64
        Ring corners, ring after ring.
    ring_len : (r,) int64
    rpf : (k,) int64
        Rings per face (outer first).
    precision : (k,) float64, optional
        How far each face's corners may be off their true position (default 0).

    Returns
    -------
    (c, 3) float64
        ``pos`` itself when nothing moved, else a moved copy.

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 1e-3], [0, 1, 0]])
    >>> out = flatten_rings(sq, np.array([4]), np.array([1]))
    >>> bool(np.abs(out - sq).max() > 0)
    True
    >>> flat = sq * [1, 1, 0]
    >>> flatten_rings(flat, np.array([4]), np.array([1])) is flat
    True
    """
    from pgcad.geometry import cross, normalize, ring_next
    from pgcad.validation import PLANAR_REL
    from pgcad.validation_batch import PRECISION_PLANAR

    if len(pos) == 0:
        return pos
    k, R = len(rpf), len(ring_len)
    ring_face = np.repeat(np.arange(k), rpf)
    cring = np.repeat(np.arange(R), ring_len)
    cface = ring_face[cring]
    rstart = np.cumsum(ring_len) - ring_len
    outer = np.zeros(R, dtype=bool)
    outer[np.cumsum(rpf) - rpf] = True
    oc = outer[cring]
    anchor = pos[rstart][cring]
    cr = cross(pos - anchor, pos[ring_next(ring_len)] - anchor)
    nrm = normalize(np.stack([np.bincount(cface[oc], cr[oc, j], k) for j in range(3)], 1))
    cnt = np.bincount(cface[oc], minlength=k)
    mid = (
        np.stack([np.bincount(cface[oc], pos[oc, j], k) for j in range(3)], 1).astype(np.float64)
        / np.maximum(cnt, 1)[:, None]
    )
    dev = np.einsum("ij,ij->i", pos - mid[cface], nrm[cface])
    lo = np.full((k, 3), np.inf)
    hi = np.full((k, 3), -np.inf)
    np.minimum.at(lo, cface[oc], pos[oc])
    np.maximum.at(hi, cface[oc], pos[oc])
    size = np.where(np.isfinite(hi - lo), hi - lo, 0.0).max(axis=1)
    prec = np.zeros(k) if precision is None else np.asarray(precision, np.float64)
    tol = 0.5 * np.maximum(PLANAR_REL * np.maximum(size, 1.0), PRECISION_PLANAR * prec)
    bad = np.zeros(k, dtype=bool)
    bad[cface[np.abs(dev) > tol[cface]]] = True
    if not bad.any():
        return pos
    fix = bad[cface]
    out = pos.copy()
    out[fix] -= dev[fix, None] * nrm[cface[fix]]
    return out


def split_refused(
    pg: Polygons,
    P: NDArray[np.float64],
    NRM: NDArray[np.float64],
    UV: NDArray[np.float64] | None,
    T: NDArray[np.int64],
    TM: NDArray[np.int64],
    TN: NDArray[np.int64],
    precision: NDArray[np.float64],
    report: ImportReport,
    ids: list[str],
) -> Polygons:
    """Merged polygons the face builders would refuse, taken apart again.

    Merging joins every coplanar triangle of an entry; where the pieces meet at
    T-junctions (a facade's bands and tiles: one piece's corner on the other's edge) the
    traced rings run along themselves and the polygon is refused, though the pieces
    make a good face. The triangles of a refused polygon are merged again by their union
    (``polygons_of(union=True)``), and those of a union still refused are kept as
    triangles; each is reported as ``repaired`` ("merged face rebuilt"). What is still
    refused then is refused by the builder (and reported there).

    Parameters
    ----------
    pg : Polygons
        The merged polygons of ``T`` (``polygons_of(..., merge=True)``).
    P, NRM, UV, T, TM, TN, precision
        The arguments ``pg`` was made from.
    report : ImportReport
        Receives the splits.
    ids : list of str
        The report id of each entry.

    Returns
    -------
    Polygons
        ``pg`` with the refused polygons replaced by their pieces (after the kept ones).

    Examples
    --------
    >>> from pgcad.io.report import ImportReport
    >>> P = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0.0]])
    >>> T, z = np.array([[0, 1, 2], [0, 2, 3]]), np.zeros(2, np.int64)
    >>> pg = polygons_of(P, np.full((4, 3), np.nan), None, T, z, z, True)
    >>> split_refused(pg, P, P, None, T, z, z, np.zeros(4), ImportReport(), ["a"]) is pg
    True
    """
    from pgcad.validation_batch import validate_rings

    for union in (True, False):
        flat = flatten_rings(pg.positions, pg.ring_lengths, pg.rings_per_face, pg.precision)
        v = validate_rings(flat, pg.ring_lengths, pg.rings_per_face, precision=pg.precision)
        if not v.reasons:
            return pg
        bad_f = np.fromiter(v.reasons, dtype=np.int64)
        bad_cl = np.unique(pg.cluster[bad_f])
        tri = np.flatnonzero(np.isin(pg.triangle_cluster, bad_cl) & (pg.triangle_cluster >= 0))
        sub = polygons_of(P, NRM, UV, T[tri], TM[tri], TN[tri], union, precision, union=union)
        how = "by the union of its triangles" if union else "as its triangles"
        for f in bad_f.tolist():
            why = f"{how}: {v.reasons[f]}"
            report.repair(ids[int(pg.node[f])], "merged face rebuilt", why)
        keep_f = ~np.isin(pg.cluster, bad_cl)
        pg = _join(pg, keep_f, sub, tri)
    return pg


def _join(
    pg: Polygons, keep_f: NDArray[np.bool_], sub: Polygons, tri: NDArray[np.int64]
) -> Polygons:
    """The faces ``keep_f`` of ``pg`` then all of ``sub`` (made from triangles ``tri``)."""
    ring_face = np.repeat(np.arange(len(pg.rings_per_face)), pg.rings_per_face)
    keep_r = keep_f[ring_face]
    keep_c = np.repeat(keep_r, pg.ring_lengths)
    off = int(pg.cluster.max()) + 1 if len(pg.cluster) else 0
    tcl = pg.triangle_cluster.copy()
    tcl[tri] = np.where(sub.triangle_cluster >= 0, sub.triangle_cluster + off, -1)
    return Polygons(
        np.concatenate([pg.positions[keep_c], sub.positions]),
        np.concatenate([pg.ring_lengths[keep_r], sub.ring_lengths]),
        np.concatenate([pg.rings_per_face[keep_f], sub.rings_per_face]),
        np.concatenate([pg.node[keep_f], sub.node]),
        np.concatenate([pg.material[keep_f], sub.material]),
        np.concatenate([pg.uvs[keep_c], sub.uvs]),
        np.concatenate([pg.precision[keep_f], sub.precision]),
        np.concatenate([pg.cluster[keep_f], sub.cluster + off]),
        tcl,
    )
