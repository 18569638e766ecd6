"""The reader's polygon recovery: coplanar triangles merged back into faces with holes."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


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
) -> tuple[
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.float64],
]:
    """Planar polygons from triangles: ring corners, ring lengths, rings per face, and per
    face its node and material slot (-1 none), plus per-corner UVs (NaN where none)."""
    import shapely

    from pgcad.geometry import cross, normalize

    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    cr = cross(b - a, c - a)
    area2 = np.linalg.norm(cr, axis=1)
    scale = max(float(np.abs(P).max()) if len(P) else 1.0, 1.0)
    keep = area2 > 1e-12 * scale * scale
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
    if slow.any():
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
    return (
        np.concatenate(ring_pts) if ring_pts else np.zeros((0, 3)),
        np.asarray(ring_len, dtype=np.int64),
        np.asarray(rpf, dtype=np.int64),
        np.asarray(fnode, dtype=np.int64),
        np.asarray(fmat, dtype=np.int64),
        np.concatenate(ring_uvs) if ring_uvs else np.zeros((0, 2)),
    )
