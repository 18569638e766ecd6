"""Fuse of closed shells: touching ones along coincident faces (an extrusion and its
roof), overlapping ones by their exact union."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import csr_gather, hash_columns
from pgcad.geometry import face_corners, quantized_ids, shells_closed
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType
from pgcad.topology.shape import Shape

__all__ = ["fuse_shells"]


def fuse_shells(
    a: ShapeList | Shape,
    b: ShapeList | Shape,
    tag: str = "Fuse",
    rel_tol: float = 1e-9,
) -> Any:
    """Fuse shells pairwise: touching shells by dropping their coincident opposite
    faces, overlapping ones by their exact union.

    Shell ``a[i]`` and ``b[i]`` become one new shell made of the faces (reused, not
    copied) of both, except the pairs of faces, one from each, with the same corner
    points (matched by coordinates with :func:`pgcad.geometry.quantized_ids`) and
    opposite orientation: typically the ``Top`` face of an extrusion and the ``Bottom``
    face of the roof standing on it (``overhang == 0``). The result is closed when both
    inputs are, and its volume is the sum of theirs. Shells without such a pair are
    simply joined (still closed as two components, volumes still add up). Closed shells
    whose bounding boxes share a volume (overlapping building parts) are united with
    :func:`pgcad.ops.boolean.boolean_shells` (manifold3d) instead, so the volume of the
    result is the volume of the union, not the sum; the faces keep their labels.

    Parameters
    ----------
    a, b : Shell or ShapeList of shells
        The same number of shells (a single Shell each for the scalar form).
    tag : str
        ``Operation`` label of the new shells.
    rel_tol : float
        Coordinate tolerance relative to the extent of the points.

    Returns
    -------
    Shell or ShapeList
        A Shell for two Shells, else a ShapeList of ``len(a)`` new shells. The labels of
        ``a[i]`` then of ``b[i]`` are copied onto the new shell, then ``Operation=tag``.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import F, Face, FaceExtrusion, Vertex, Wire, ShapeType
    >>> from pgcad.ops.roof import RoofConstruction
    >>> f = Face(Wire([Vertex(0, 0), Vertex(6, 0), Vertex(6, 4), Vertex(0, 4)], closed=True))
    >>> body = FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> top = body.unfold(ShapeType.FACE).labeled(Location="Top")
    >>> roof = RoofConstruction("R", top).set_value("hipped").apply().of_type(ShapeType.SHELL)
    >>> house = fuse_shells(body.first, roof.first)
    >>> house.is_closed, round(house.volume - body.first.volume - roof.first.volume, 9)
    (True, 0.0)
    >>> len(house.faces) == len(body.first.faces) + len(roof.first.faces) - 2
    True
    """
    scalar = isinstance(a, Shape) and isinstance(b, Shape)
    la = a if isinstance(a, ShapeList) else ShapeList([a])
    lb = b if isinstance(b, ShapeList) else ShapeList([b])
    if len(la) != len(lb):
        raise ValueError(f"fuse_shells: {len(la)} shells against {len(lb)}")
    if la.model is not lb.model:
        raise ValueError("fuse_shells: the shells belong to different models")
    S = int(ShapeType.SHELL)
    if (la.types != S).any() or (lb.types != S).any():
        raise TypeError("fuse_shells takes shells")
    m = la.model
    n = len(la)
    sa, sb = la.indices, lb.indices
    soff, sf = m.s_foff.view(), m.s_f.view()
    fa, oa = csr_gather(soff, sf, sa)
    fb, ob = csr_gather(soff, sf, sb)
    faces = np.concatenate([fa, fb])
    pair = np.concatenate([oa, ob])
    side = np.concatenate([np.zeros(len(fa), np.int8), np.ones(len(fb), np.int8)])
    strict = np.zeros(len(faces), dtype=bool)
    drop = _coincident_opposite(m, faces, pair, side, rel_tol, strict)
    keep = ~drop
    # order: pair by pair, a's faces then b's
    order = np.lexsort((side[keep], pair[keep]))
    kf = faces[keep][order]
    counts = np.bincount(pair[keep], minlength=n)
    # Closed inputs whose only dropped faces are one couple sharing every edge give a
    # closed result (known without testing it); anything else is found on demand.
    n_drop = np.bincount(pair[drop], minlength=n)
    n_strict = np.bincount(pair[drop & strict], minlength=n)
    known = (n_drop == 2) & (n_strict == 2)
    if known.any():
        known[known] = shells_closed(m, sa[known]) & shells_closed(m, sb[known])
    s0 = m.add_shells(counts, kf, closed=known)
    new = np.arange(s0, s0 + n)
    store = m.labels
    store.copy_labels(S, sa, new)
    store.copy_labels(S, sb, new)
    store.add_batch(S, range(s0, s0 + n), {"Operation": tag})
    out = ShapeList.of_type_range(m, S, s0, s0 + n)
    over = np.flatnonzero(_overlapping(m, sa, sb, rel_tol))
    if len(over):
        out = _unite(out, la, lb, over, tag)
    return out[0] if scalar else out


def _overlapping(
    m: Any, sa: NDArray[np.int64], sb: NDArray[np.int64], rel_tol: float
) -> NDArray[np.bool_]:
    """``(n,) bool``: pairs of closed shells whose bounding boxes share a volume (their
    interiors may overlap); boxes meeting in a plane (a roof on its walls) do not."""
    from pgcad.measure import expand

    S = int(ShapeType.SHELL)
    n = len(sa)
    lo = np.zeros((2, n, 3))
    hi = np.zeros((2, n, 3))
    for k, s in enumerate((sa, sb)):
        verts, owner = expand(m, np.full(n, S, np.int8), s, int(ShapeType.VERTEX))
        p = m.pos.view()[verts]
        counts = np.bincount(owner, minlength=n)
        if len(owner) and (counts > 0).all() and (owner[1:] >= owner[:-1]).all():
            start = np.cumsum(counts) - counts  # each shell's vertices one run, in order
            lo[k] = np.minimum.reduceat(p, start, axis=0)
            hi[k] = np.maximum.reduceat(p, start, axis=0)
            continue
        lo[k] = np.inf
        hi[k] = -np.inf
        np.minimum.at(lo[k], owner, p)
        np.maximum.at(hi[k], owner, p)
    ext = float(np.abs(np.concatenate([lo, hi])).max()) if n else 1.0
    eps = max(1e-9, 1e3 * rel_tol * ext)
    thick = np.minimum(hi[0], hi[1]) - np.maximum(lo[0], lo[1])
    out = (thick > eps).all(axis=1)
    if out.any():
        out[out] = shells_closed(m, sa[out]) & shells_closed(m, sb[out])
    return out


def _unite(
    out: ShapeList, la: ShapeList, lb: ShapeList, over: NDArray[np.int64], tag: str
) -> ShapeList:
    """``out`` with the shells of the overlapping pairs ``over`` replaced by the exact
    union of the pair (:func:`pgcad.ops.boolean.boolean_shells`, manifold3d)."""
    from pgcad.ops.boolean import boolean_shells

    m = out.model
    S = int(ShapeType.SHELL)
    idx = out.indices.copy()
    for k in over.tolist():
        u = boolean_shells(la[k : k + 1], lb[k : k + 1], "union", {"Operation": tag})
        new = u.indices[-1:]
        m.labels.copy_labels(S, lb.indices[k : k + 1], new)
        m.labels.add_batch(S, new, {"Operation": tag})
        idx[k] = int(new[0])
    return ShapeList.from_arrays(m, np.full(len(idx), S, np.int8), idx)


def _coincident_opposite(
    m: Any,
    faces: NDArray[np.int64],
    pair: NDArray[np.int64],
    side: NDArray[np.int8],
    rel_tol: float,
    strict: NDArray[np.bool_] | None = None,
) -> NDArray[np.bool_]:
    """Faces (of one side) that have a coincident face of opposite normal on the other
    side of the same pair; both members of each matched couple are flagged."""
    drop = np.zeros(len(faces), dtype=bool)
    if len(faces) == 0:
        return drop
    cand = _same_area_across(m, faces, pair, side, rel_tol)
    if not cand.any():
        return drop
    sub = np.flatnonzero(cand)
    st = np.zeros(len(sub), dtype=bool)
    drop[sub] = _coincident_opposite_exact(m, faces[sub], pair[sub], side[sub], rel_tol, st)
    if strict is not None:
        strict[sub] = st
    return drop


def _same_area_across(
    m: Any,
    faces: NDArray[np.int64],
    pair: NDArray[np.int64],
    side: NDArray[np.int8],
    rel_tol: float,
) -> NDArray[np.bool_]:
    """Cheap filter: faces whose area (within a tolerance covering the corner tolerance)
    is met by a face of the other side of the same pair. Two grids of area cells, the
    second shifted by half a cell, so that two close areas share a cell in one of them."""
    area = m.f_area.view()[faces]
    cen = m.f_centroid.view()[faces]
    amax = float(area.max()) if len(area) else 0.0
    extent = float(np.abs(cen).max()) + np.sqrt(amax) if len(cen) else 1.0
    # corners may move by rel_tol * extent: the area by about that times the perimeter
    cell = max(1e-6 * amax, 64.0 * rel_tol * max(extent, 1.0) * max(np.sqrt(amax), 1e-9), 1e-300)
    out = np.zeros(len(faces), dtype=bool)
    a_side = side == 0
    for shift in (0.0, 0.5):
        q = np.floor(area / cell + shift).astype(np.int64)
        key = pair.astype(np.int64) * (int(q.max()) + 1) + q
        order = np.argsort(key)
        sk = key[order]
        grp = np.cumsum(np.r_[True, sk[1:] != sk[:-1]]) - 1
        n_a = np.bincount(grp, weights=a_side[order])
        n_all = np.bincount(grp)
        both = (n_a > 0) & (n_a < n_all)  # the cell holds faces of both sides
        out[order[both[grp]]] = True
    return out


def _coincident_opposite_exact(
    m: Any,
    faces: NDArray[np.int64],
    pair: NDArray[np.int64],
    side: NDArray[np.int8],
    rel_tol: float,
    strict: NDArray[np.bool_] | None = None,
) -> NDArray[np.bool_]:
    """The coincident opposite couples among candidate faces; ``strict`` (if given) is
    set True for the dropped faces whose couple shares every edge exactly."""
    drop = np.zeros(len(faces), dtype=bool)
    verts, L, ring_face, _ = face_corners(m, faces)
    ids = quantized_ids(m.pos.view()[verts], rel_tol)
    cface = np.repeat(ring_face, L)
    # signature: corner count, smallest id, two sums of the ids (order-free)
    nc = np.bincount(cface, minlength=len(faces))
    h1 = np.bincount(cface, np.mod(ids * 2654435761, 2**31 - 1).astype(np.float64), len(faces))
    h2 = np.bincount(cface, ids.astype(np.float64) ** 2, len(faces))
    mn = np.full(len(faces), np.iinfo(np.int64).max)
    np.minimum.at(mn, cface, ids)
    # one 64-bit hash of the (already order-free, hashed) signature: one sort, not five
    h = hash_columns([pair, nc, mn, h1.astype(np.int64), h2.astype(np.int64)])
    grp = np.unique(h, return_inverse=True)[1].reshape(-1)
    normals = m.f_normal.view()[faces]
    # candidate couples: groups with exactly one face of each side
    g_a = np.full(grp.max() + 1, -1)
    g_b = np.full(grp.max() + 1, -1)
    cnt_a = np.bincount(grp[side == 0], minlength=len(g_a))
    cnt_b = np.bincount(grp[side == 1], minlength=len(g_b))
    ia = np.flatnonzero(side == 0)
    ib = np.flatnonzero(side == 1)
    g_a[grp[ia]] = ia
    g_b[grp[ib]] = ib
    ok = (cnt_a == 1) & (cnt_b == 1)
    ca, cb = g_a[ok], g_b[ok]
    opp = np.einsum("ij,ij->i", normals[ca], normals[cb]) < -1 + 1e-6
    ca, cb = ca[opp], cb[opp]
    drop[ca] = True
    drop[cb] = True
    if strict is not None:
        rings = np.bincount(ring_face, minlength=len(faces))
        strict[ca] = strict[cb] = _reversed_cycles(ids, nc, mn, ca, cb) & (rings[ca] == 1)
    return drop


def _reversed_cycles(
    ids: NDArray[np.int64],
    nc: NDArray[np.int64],
    mn: NDArray[np.int64],
    ca: NDArray[np.int64],
    cb: NDArray[np.int64],
) -> NDArray[np.bool_]:
    """Per couple: whether face ``cb``'s corner ids are face ``ca``'s in reverse cyclic
    order (single rings, each id once): the two faces then share every edge."""
    start = np.cumsum(nc) - nc
    # position of the smallest id in each face (ids of a face are distinct if valid)
    is_min = ids == np.repeat(mn, nc)
    face_of = np.repeat(np.arange(len(nc)), nc)
    n_min = np.bincount(face_of, weights=is_min, minlength=len(nc))
    kmin = np.zeros(len(nc), dtype=np.int64)
    pos = np.flatnonzero(is_min)
    kmin[face_of[pos[::-1]]] = (pos - start[face_of[pos]])[::-1]  # first occurrence wins
    n = nc[ca]
    j = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
    na = np.repeat(n, n)
    a = ids[np.repeat(start[ca], n) + (np.repeat(kmin[ca], n) + j) % na]
    b = ids[np.repeat(start[cb], n) + (np.repeat(kmin[cb], n) - j) % na]
    couple = np.repeat(np.arange(len(ca)), n)
    mismatch = np.bincount(couple, weights=a != b, minlength=len(ca))
    return (mismatch == 0) & (n_min[ca] == 1) & (n_min[cb] == 1) & (nc[ca] == nc[cb])
