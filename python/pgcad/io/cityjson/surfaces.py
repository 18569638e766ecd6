"""The reader's surface repair: holes outside their surface, degenerate and
non-planar surfaces (triangulated) before faces are built.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import csr_gather, offsets_from_lengths
from pgcad.build import ring_checks
from pgcad.geometry import cross, ring_next


def clean_surfaces(
    pos: NDArray[np.float64], L: NDArray[np.int64], rps: NDArray[np.int64]
) -> tuple[
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.bool_],
    dict[str, Any],
]:
    """Make surfaces valid faces for :func:`faces_from_rings`.

    Closing corners and repeated consecutive corners are dropped, holes with < 3 corners
    dropped, surfaces with a degenerate outer ring skipped, non-planar surfaces
    triangulated (each triangle a face). Returns the face arrays (positions, ring lengths,
    rings per face), the input corner of every output corner, each face's surface number,
    whether it is a triangle of a triangulated surface, and counts.
    """
    counts: dict[str, Any] = {"triangulated": 0, "skipped": 0, "dropped_holes": 0,
                              "outside_holes": []}  # fmt: skip
    S = len(rps)
    empty = (np.zeros((0, 3)), np.zeros(0, np.int64), np.zeros(0, np.int64),
             np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, bool), counts)  # fmt: skip
    if S == 0:
        return empty
    R = len(L)
    cring = np.repeat(np.arange(R), L)
    ring_surf = np.repeat(np.arange(S), rps)
    # Repeated consecutive corners (and the closing corner) by position.
    nxt = ring_next(L)
    keep = np.any(pos != pos[nxt], axis=1)
    L2 = np.bincount(cring[keep], minlength=R)
    ring_no = np.arange(R) - np.repeat(offsets_from_lengths(rps)[:-1], rps)
    bad_ring = L2 < 3
    bad_surf = np.zeros(S, dtype=bool)
    bad_surf[ring_surf[bad_ring & (ring_no == 0)]] = True
    counts["dropped_holes"] += int((bad_ring & (ring_no > 0) & ~bad_surf[ring_surf]).sum())
    ring_keep = ~bad_ring & ~bad_surf[ring_surf]
    keep &= ring_keep[cring]
    src = np.flatnonzero(keep)
    pos, cring = pos[keep], cring[keep]
    L = L2[ring_keep]
    ring_surf = ring_surf[ring_keep]
    surf_ids = np.flatnonzero(~bad_surf)
    rps = np.bincount(ring_surf, minlength=S)[surf_ids]
    ring_surf = np.searchsorted(surf_ids, ring_surf)
    counts["skipped"] += int(bad_surf.sum())
    # Holes must lie in their outer ring (in the plane of the outer ring).
    out_h = _holes_outside(pos, L, rps)
    if out_h.any():
        counts["dropped_holes"] += int(out_h.sum())
        counts["outside_holes"] = surf_ids[ring_surf[out_h]].tolist()
        ck = ~out_h[np.repeat(np.arange(len(L)), L)]
        pos, src, L, ring_surf = pos[ck], src[ck], L[~out_h], ring_surf[~out_h]
        rps = np.bincount(ring_surf, minlength=len(rps))
    # Planarity and area, exactly as faces_from_rings checks them (same batch scale).
    ok, planar = _face_checks(pos, L, rps)
    degenerate = ~ok
    counts["skipped"] += int(degenerate.sum())
    nonplanar = ok & ~planar
    good = ok & planar
    ring_good = good[ring_surf]
    c_good = np.repeat(ring_good, L)
    out_pos = [pos[c_good]]
    out_src = [src[c_good]]
    out_L = [L[ring_good]]
    out_rpf = [rps[good]]
    out_surf = [surf_ids[good]]
    out_tri = [np.zeros(int(good.sum()), dtype=bool)]
    if nonplanar.any():
        tp, ts, tc = _triangulate(pos, L, rps, nonplanar)
        tri_ok = _face_checks(tp, np.full(len(ts), 3), np.ones(len(ts), np.int64))[0] \
            if len(ts) else np.zeros(0, bool)  # fmt: skip
        tp = tp.reshape(-1, 3, 3)[tri_ok].reshape(-1, 3)
        out_src.append(src[tc.reshape(-1, 3)[tri_ok].reshape(-1)])
        ts = ts[tri_ok]
        done = np.unique(ts)
        counts["triangulated"] += len(done)
        counts["skipped"] += int(nonplanar.sum()) - len(done)
        out_pos.append(tp)
        out_L.append(np.full(len(ts), 3, np.int64))
        out_rpf.append(np.ones(len(ts), np.int64))
        out_surf.append(surf_ids[np.flatnonzero(nonplanar)][ts] if len(ts) else ts)
        out_tri.append(np.ones(len(ts), dtype=bool))
    fpos = np.concatenate(out_pos)
    fsrc = np.concatenate(out_src)
    fL = np.concatenate(out_L)
    frpf = np.concatenate(out_rpf)
    fsurf = np.concatenate(out_surf)
    ftri = np.concatenate(out_tri)
    # Keep surfaces in their original order (triangles where their surface was).
    order = np.argsort(fsurf, kind="stable")
    if not np.array_equal(order, np.arange(len(order))):
        ring_off = offsets_from_lengths(frpf)
        rings, _ = csr_gather(ring_off, np.arange(len(fL)), order)
        c_off = offsets_from_lengths(fL)
        corners, _ = csr_gather(c_off, np.arange(len(fpos)), rings)
        fsrc = fsrc[corners]
        fpos, fL, frpf, fsurf, ftri = (
            fpos[corners],
            fL[rings],
            frpf[order],
            fsurf[order],
            ftri[order],
        )
    # Re-check the combined batch (its scale may differ) and drop anything still failing.
    ok2, planar2 = _face_checks(fpos, fL, frpf)
    good2 = ok2 & planar2
    if not good2.all():
        counts["skipped"] += int((~good2).sum())
        rk = np.repeat(good2, frpf)
        ck = np.repeat(rk, fL)
        fpos, fsrc = fpos[ck], fsrc[ck]
        fL, frpf, fsurf, ftri = fL[rk], frpf[good2], fsurf[good2], ftri[good2]
    return fpos, fL, frpf, fsrc, fsurf, ftri, counts


def _holes_outside(
    pos: NDArray[np.float64], L: NDArray[np.int64], rps: NDArray[np.int64]
) -> NDArray[np.bool_]:
    """Per ring: a hole not covered by its outer ring (both projected on the plane
    most perpendicular to the outer ring's Newell normal)."""
    import shapely

    R = len(L)
    out = np.zeros(R, dtype=bool)
    ring_face = np.repeat(np.arange(len(rps)), rps)
    multi = rps[ring_face] > 1
    if not multi.any():
        return out
    first = offsets_from_lengths(rps)[:-1]
    cring = np.repeat(np.arange(R), L)
    sel_c = multi[cring]
    p, cr = pos[sel_c], cring[sel_c]
    nxt = ring_next(L)[sel_c]
    c = cross(pos[sel_c], pos[nxt])
    va = np.stack([np.bincount(cr, c[:, i], R) for i in range(3)], 1)
    axis = np.argmax(np.abs(va[first[ring_face]]), axis=1)  # per ring: its outer's axis
    planes = np.array([[1, 2], [2, 0], [0, 1]])
    uv = np.take_along_axis(p, planes[axis[cr]], axis=1)
    rings_r = np.flatnonzero(multi)
    _, idx = np.unique(cr, return_inverse=True)
    with np.errstate(invalid="ignore"):
        polys = shapely.polygons(shapely.linearrings(uv, indices=idx.reshape(-1)))
    slot = np.full(R, -1, dtype=np.int64)
    slot[rings_r] = np.arange(len(rings_r))
    is_hole = np.ones(R, dtype=bool)
    is_hole[first] = False
    holes = rings_r[is_hole[rings_r]]
    outer = slot[first[ring_face[holes]]]
    with np.errstate(invalid="ignore"):
        ok = shapely.covers(shapely.make_valid(polys[outer]), polys[slot[holes]])
    out[holes[~ok]] = True
    return out


def _face_checks(
    pos: NDArray[np.float64], L: NDArray[np.int64], rpf: NDArray[np.int64]
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Per face: a non-degenerate outer ring, and planarity within faces_from_rings'
    tolerance, with margins over the builder's thresholds (area 100x, planarity 2x)."""
    if len(rpf) == 0:
        return np.zeros(0, bool), np.zeros(0, bool)
    checks = ring_checks(pos, L, rpf, area_margin=100.0, planar_margin=2.0)
    return checks.area_ok, checks.planar_ok


def _triangulate(
    pos: NDArray[np.float64], L: NDArray[np.int64], rps: NDArray[np.int64], which: NDArray[np.bool_]
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """Triangles ``(3t, 3)`` of the surfaces ``which`` (projected on their best plane),
    for each triangle the rank of its surface among ``which``, and the corner of ``pos``
    behind every triangle corner."""
    from pgcad import _core

    ring_face = np.repeat(np.arange(len(rps)), rps)
    sel_r = which[ring_face]
    c_sel = np.repeat(sel_r, L)
    p = pos[c_sel]
    Ls = L[sel_r]
    rf = np.searchsorted(np.flatnonzero(which), ring_face[sel_r])
    n = int(which.sum())
    # Newell normal of each outer ring.
    cring = np.repeat(np.arange(len(Ls)), Ls)
    nxt = ring_next(Ls)
    cr = cross(p, p[nxt])
    va = np.stack([np.bincount(cring, cr[:, i], len(Ls)) for i in range(3)], 1)
    first = offsets_from_lengths(np.bincount(rf, minlength=n))[:-1]
    nrm = va[first]
    axis = np.argmax(np.abs(nrm), axis=1)
    planes = np.array([[1, 2], [2, 0], [0, 1]])
    cols = planes[axis][rf[cring]]
    uv = np.take_along_axis(p, cols, axis=1)
    ring_off = offsets_from_lengths(Ls)
    poly_off = offsets_from_lengths(np.bincount(rf, minlength=n))
    tris, tri_off = _core.triangulate_batch(np.ascontiguousarray(uv).reshape(-1), ring_off,
                                            poly_off)  # fmt: skip
    tri = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    toff = np.asarray(tri_off, dtype=np.int64)
    tri_count = toff[1:] - toff[:-1]
    tri_surf = np.repeat(np.arange(n), tri_count)
    if not len(tri):
        return np.zeros((0, 3)), np.zeros(0, np.int64), np.zeros(0, np.int64)
    # Orient every triangle like its surface's normal.
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    flip = np.einsum("ij,ij->i", cross(b - a, c - a), nrm[tri_surf]) < 0
    tri[flip] = tri[flip][:, ::-1]
    return p[tri.reshape(-1)], tri_surf, np.flatnonzero(c_sel)[tri.reshape(-1)]
