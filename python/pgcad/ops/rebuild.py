"""Watertight by construction: closed shells rebuilt with operated faces replaced by pieces.

Every face-level grammar operation (split, inset, setback, opening) hands its pieces to
:func:`rebuild_shells`. For every operated face that belongs to a closed shell, the newest
such shell is rebuilt once per operation: its operated faces are replaced by their pieces,
and every face of the result whose edges carry a vertex of a neighbouring face in their
interior (a T-junction: a wall split into floors puts new corners on the edges of the
walls beside it) is rebuilt with those vertices inserted, so that every edge is used by
exactly two faces in opposite directions. The pieces keep their parents' orientation,
so the result is closed and consistently oriented whenever the input shell was.

Faces rebuilt for T-junctions stand for the face they copy: the model remembers that face
(``model.meta["pgcad.face_root"]``), so operating later on the original face, or on one of
its copies, rebuilds the newest shell holding either.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad._arrays import csr_gather, hash_columns, offsets_from_lengths
from pgcad.build import faces_from_rings
from pgcad.errors import GeometryError
from pgcad.geometry import face_corners, quantized_ids, ring_next, shells_closed, unique_rows
from pgcad.model import Model
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["conform_faces", "face_roots", "rebuild_shells", "set_face_roots", "target_shells"]

_ROOT_KEY = "pgcad.face_root"


def face_roots(model: Model, faces: NDArray[np.int64]) -> NDArray[np.int64]:
    """``(k,) int64``: the face each of ``faces`` stands for (itself unless it is a copy
    made for T-junctions).

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [3], [1])
    >>> face_roots(f.model, f.indices).tolist() == f.indices.tolist()
    True
    """
    faces = np.asarray(faces, dtype=np.int64)
    table = model.meta.get(_ROOT_KEY)
    out = faces.copy()
    if table is None:
        return out
    inside = faces < len(table)
    r = table[faces[inside]]
    out[inside] = np.where(r >= 0, r, faces[inside])
    return out


def _set_roots(model: Model, copies: NDArray[np.int64], roots: NDArray[np.int64]) -> None:
    n = model.count(ShapeType.FACE)
    table = model.meta.get(_ROOT_KEY)
    if table is None or len(table) < n:
        grown = np.full(max(n, 16), -1, dtype=np.int64)
        if table is not None:
            grown[: len(table)] = table
        table = grown
    table[copies] = roots
    model.meta[_ROOT_KEY] = table


def set_face_roots(model: Model, copies: NDArray[np.int64], roots: NDArray[np.int64]) -> None:
    """Remember that the new faces ``copies`` stand for the faces ``roots`` (see
    :func:`face_roots`): operating later on either rebuilds the newest shell holding
    one of them.

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [1, 0, 0], [0, 1, 0]] * 2, [3, 3], [1, 1])
    >>> set_face_roots(f.model, f.indices[1:], f.indices[:1])
    >>> (face_roots(f.model, f.indices) == f.indices[0]).all()
    np.True_
    """
    _set_roots(model, np.asarray(copies, dtype=np.int64), face_roots(model, roots))


def target_shells(
    model: Model, operated: NDArray[np.int64], has: NDArray[np.bool_] | None = None
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]] | None:
    """The closed shells an operation on ``operated`` faces rebuilds: for every operated
    face (where ``has``), the newest closed shell holding it or a copy of it.

    Returns
    -------
    None or tuple
        ``None`` when no closed shell holds an operated face; else ``chosen (s,)`` the
        shells, then ``faces (f,)`` and ``owner (f,)`` (position in ``chosen``) of all
        their faces, and ``operated_at (f,)``: the position in ``operated`` of the
        operated face each face stands for (-1 for faces that are kept).

    Examples
    --------
    >>> import pgcad
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0), pgcad.Vertex(0, 2)],
    ...                closed=True))
    >>> box = pgcad.FaceExtrusion("E", [f]).set_value(1.0).apply().of_type(ShapeType.SHELL)
    >>> wall = box.unfold(ShapeType.FACE).labeled(Location="Side", SideIndex=0)
    >>> chosen, faces, owner, at = target_shells(f.model, wall.indices)
    >>> chosen.tolist() == [box.first.index], int((at >= 0).sum())
    (True, 1)
    """
    operated = np.asarray(operated, dtype=np.int64)
    if has is None:
        has = np.ones(len(operated), dtype=bool)
    if not has.any() or model.count(ShapeType.SHELL) == 0:
        return None
    nf = model.count(ShapeType.FACE)
    roots = face_roots(model, operated)
    # root -> operated position (first wins)
    op_of_root = np.full(nf, -1, dtype=np.int64)
    sel = np.flatnonzero(has)[::-1]
    op_of_root[roots[sel]] = sel
    s_f = model.s_f.view()
    s_off = model.s_foff.view()
    sf_roots = face_roots(model, s_f)
    hit = np.flatnonzero(op_of_root[sf_roots] >= 0)
    if not len(hit):
        return None
    hit_shell = np.searchsorted(s_off, hit, side="right") - 1
    cand = np.unique(hit_shell)
    closed = shells_closed(model, cand)
    ok_shell = np.zeros(model.count(ShapeType.SHELL), dtype=bool)
    ok_shell[cand[closed]] = True
    keep = ok_shell[hit_shell]
    hit, hit_shell = hit[keep], hit_shell[keep]
    if not len(hit):
        return None
    # the newest closed shell holding each root
    newest = np.full(nf, -1, dtype=np.int64)
    np.maximum.at(newest, sf_roots[hit], hit_shell)
    chosen = np.unique(newest[sf_roots[hit]])
    faces, owner = csr_gather(s_off, s_f, chosen)
    fr = face_roots(model, faces)
    rep = (op_of_root[fr] >= 0) & (newest[fr] == chosen[owner])
    return chosen, faces, owner, np.where(rep, op_of_root[fr], -1)


def rebuild_shells(
    model: Model,
    operated: NDArray[np.int64],
    piece_offsets: NDArray[np.int64],
    pieces: NDArray[np.int64],
    label: dict[str, Any],
) -> ShapeList:
    """Rebuild the closed shells holding ``operated`` faces with their pieces.

    Parameters
    ----------
    model : Model
        The model of all faces.
    operated : (k,) int64
        Operated faces (their roots are matched against the shells' faces).
    piece_offsets : (k + 1,) int64
        CSR offsets into ``pieces``: the faces replacing ``operated[i]`` (they must tile
        it, with the same orientation). Faces with no pieces are not replaced.
    pieces : (p,) int64
        Replacing faces.
    label : dict
        Label of the rebuilt shells (``Operation=tag``); the old shell's labels are copied
        first.

    Returns
    -------
    ShapeList
        The rebuilt shells, one per closed shell touched, ordered by the old shells.

    Raises
    ------
    GeometryError
        If a rebuilt shell is not closed (the pieces do not tile their faces).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.ops.split import split_faces
    >>> sq = [pgcad.Vertex(0, 0), pgcad.Vertex(2, 0), pgcad.Vertex(2, 2), pgcad.Vertex(0, 2)]
    >>> out = pgcad.FaceExtrusion("E", [pgcad.Face(pgcad.Wire(sq, closed=True))]).set_value(2.0)
    >>> box = out.apply().of_type(ShapeType.SHELL)
    >>> top = box.first.faces.labeled(Location="Top")
    >>> pieces, offsets, flat = split_faces(top, [[1.0, 1.0]], "x", {"Operation": "S"})
    >>> new = rebuild_shells(box.model, top.indices, offsets, flat, {"Operation": "S"})
    >>> new.volumes.tolist(), len(new.first.faces), new.first.is_closed  # the top in 2 pieces
    ([8.0], 7, True)
    """
    operated = np.asarray(operated, dtype=np.int64)
    has = np.diff(piece_offsets) > 0
    empty = ShapeList.of_type_range(model, int(ShapeType.SHELL), 0, 0)
    target = target_shells(model, operated, has)
    if target is None:
        return empty
    chosen, faces, owner, op_pos = target
    rep = op_pos >= 0
    kept_f, kept_o = faces[~rep], owner[~rep]
    rep_op = op_pos[rep]
    # each root replaced once per shell
    pair = np.unique(np.stack([owner[rep], rep_op], 1), axis=0)
    pc, po = csr_gather(piece_offsets, pieces, pair[:, 1])
    all_f = np.concatenate([kept_f, pc])
    all_o = np.concatenate([kept_o, pair[po, 0]])
    order = np.argsort(all_o, kind="stable")
    all_f, all_o = all_f[order], all_o[order]
    keep_f = ~coincident_pairs(model, all_f, all_o)
    all_f, all_o = cancel_coplanar(model, all_f[keep_f], all_o[keep_f])
    all_f = conform_faces(model, all_f, all_o, ~np.isin(all_f, kept_f))
    lengths = np.bincount(all_o, minlength=len(chosen))
    s0 = model.add_shells(lengths, all_f)
    new = np.arange(s0, s0 + len(chosen))
    SHELL = int(ShapeType.SHELL)
    model.labels.copy_labels(SHELL, chosen, new)
    model.labels.add_batch(SHELL, range(s0, s0 + len(chosen)), label)
    closed = shells_closed(model, new)
    if not closed.all():
        bad = int(chosen[np.flatnonzero(~closed)[0]])
        raise GeometryError(
            f"{label.get('Operation', '?')}: Shell#{bad} rebuilt with the pieces is not closed "
            "(the pieces do not tile the operated faces)"
        )
    return ShapeList.of_type_range(model, SHELL, s0, s0 + len(chosen))


def coincident_pairs(
    model: Model, faces: NDArray[np.int64], owner: NDArray[np.int64]
) -> NDArray[np.bool_]:
    """``(n,) bool``: faces of a group with the same corner points as another face of
    the group and the opposite orientation (paired off once each).

    Examples
    --------
    >>> import pgcad.build
    >>> sq = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> fs = pgcad.build.faces_from_rings(sq + sq[::-1] + sq, [4, 4, 4], [1, 1, 1])
    >>> coincident_pairs(fs.model, fs.indices, np.zeros(3, np.int64)).tolist()
    [True, True, False]
    """
    n = len(faces)
    out = np.zeros(n, dtype=bool)
    if n < 2:
        return out
    cen = model.f_centroid.view()[faces]
    area = model.f_area.view()[faces]
    nrm = model.f_normal.view()[faces]
    scale = max(float(np.abs(cen).max()), 1.0)
    q = np.round(cen / (1e-7 * scale)).astype(np.int64)
    qa = np.round(area / (1e-7 * max(float(area.max()), 1.0))).astype(np.int64)
    _first, inv, counts = unique_rows(np.column_stack([owner, q, qa]))
    cand = np.flatnonzero(counts[inv] > 1)
    if not len(cand):
        return out
    verts, ring_len, ring_face, _rn = face_corners(model, faces[cand])
    ids = quantized_ids(model.pos.view()[verts])
    bounds = offsets_from_lengths(np.bincount(np.repeat(ring_face, ring_len), minlength=len(cand)))
    sets: dict[tuple[int, ...], list[int]] = {}
    for i in range(len(cand)):
        key = (int(inv[cand[i]]), *sorted(ids[bounds[i] : bounds[i + 1]].tolist()))
        sets.setdefault(key, []).append(int(cand[i]))
    for group in sets.values():
        used: set[int] = set()
        for a in group:
            for b in group:
                if a < b and a not in used and b not in used and nrm[a] @ nrm[b] < -0.999:
                    used.update((a, b))
        out[list(used)] = True
    return out


def cancel_coplanar(
    model: Model, faces: NDArray[np.int64], owner: NDArray[np.int64]
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Cancel the overlap of coplanar faces of opposite orientation inside each group.

    Two openings side by side give two reveals on the same plane facing each other: a
    zero-thickness wall, where the shell would use an edge four times. Each such face is
    replaced by its part outside the opposite faces of its group (nothing when they
    cover it: coincident pairs vanish), built with shapely in the plane's frame; the
    remainders keep their face's labels and materials.

    Parameters
    ----------
    model : Model
        The model of the faces.
    faces, owner : (n,) int64
        Faces and their groups (shells), sorted by group.

    Returns
    -------
    faces, owner : (m,) int64
        The faces left, with remainders in place of the overlapped faces.

    Examples
    --------
    >>> import pgcad.build
    >>> sq = [[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]]
    >>> half = [[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0]]
    >>> fs = pgcad.build.faces_from_rings(sq + half, [4, 4], [1, 1])
    >>> f, o = cancel_coplanar(fs.model, fs.indices, np.zeros(2, np.int64))
    >>> len(f), float(fs.model.f_area.view()[f[0]])
    (1, 1.0)
    """
    n = len(faces)
    if n < 2:
        return faces, owner
    nrm = model.f_normal.view()[faces]
    cen = model.f_centroid.view()[faces]
    big = np.argmax(np.abs(nrm), axis=1)
    sgn = np.where(nrm[np.arange(n), big] < 0, -1, 1)
    cn = nrm * sgn[:, None]
    off = np.einsum("ij,ij->i", cn, cen)
    scale = max(float(np.abs(cen).max()), 1.0)
    key = np.column_stack(
        [owner, np.round(cn / 1e-7).astype(np.int64), np.round(off / (1e-7 * scale))]
    ).astype(np.int64)
    _first, inv, _counts = unique_rows(key)
    pos = np.bincount(inv, weights=sgn > 0)
    neg = np.bincount(inv, weights=sgn < 0)
    both = (pos > 0) & (neg > 0)
    cand = np.flatnonzero(both[inv])
    if not len(cand):
        return faces, owner
    from pgcad.ops.pieces import build_pieces, face_planes

    # a shared frame per plane: u, v with u x v = the canonical normal
    g = inv[cand]
    c = cn[cand]
    ref = np.where(np.abs(c[:, 2:3]) < 0.9, [[0.0, 0, 1]], [[1.0, 0, 0]])
    u = np.cross(ref, c)
    u /= np.linalg.norm(u, axis=1)[:, None]
    v = np.cross(c, u)
    fp = face_planes(model, faces[cand])
    # face polygons in the shared frame: map the scope frame's corners
    polys = np.empty(len(cand), dtype=object)
    for i in range(len(cand)):
        o, x, y = fp.frames[i, 0], fp.frames[i, 1], fp.frames[i, 2]
        a = np.array([[x @ u[i], y @ u[i]], [x @ v[i], y @ v[i]]])
        polys[i] = shapely.transform(
            fp.polygons[i], lambda p, a=a, o=o, i=i: p @ a.T + [o @ u[i], o @ v[i]]
        )
    out_poly = np.empty(len(cand), dtype=object)
    changed = np.zeros(len(cand), dtype=bool)
    for grp in np.unique(g):
        members = np.flatnonzero(g == grp)
        up = members[sgn[cand[members]] > 0]
        dn = members[sgn[cand[members]] < 0]
        try:
            areas = shapely.area(polys[members])
            if shapely.union_all(polys[up]).area < areas[np.isin(members, up)].sum() - 1e-9 or (
                shapely.union_all(polys[dn]).area < areas[np.isin(members, dn)].sum() - 1e-9
            ):
                continue  # faces overlap on one side: self-intersecting input, left as it is
            for mine, other in ((up, dn), (dn, up)):
                cover = shapely.union_all(polys[other])
                for i in mine:
                    if shapely.intersection(polys[i], cover).area <= 1e-9:
                        continue
                    out_poly[i] = shapely.difference(polys[i], cover)
                    changed[i] = True
        except shapely.errors.GEOSException:  # invalid (self-intersecting) faces
            changed[members] = False
    ch = np.flatnonzero(changed)
    if not len(ch):
        return faces, owner
    # remainders in each face's own orientation: mirror v for faces facing -normal
    frames = np.stack([off[cand][:, None] * c, u, v, c], axis=1)[ch]
    flip = sgn[cand[ch]] < 0
    frames[flip, 2] *= -1
    frames[flip, 3] *= -1
    mirrored = np.array(
        [
            shapely.transform(p, lambda q: q * [1.0, -1.0]) if f else p
            for p, f in zip(out_poly[ch], flip, strict=True)
        ],
        dtype=object,
    )
    pieces, src = build_pieces(model, mirrored, frames, min_area=1e-9 * scale)
    parents = faces[cand[ch]][src]
    FACE = int(ShapeType.FACE)
    model.labels.copy_labels(FACE, parents, pieces.indices)
    mids = model.material_ids(FACE)
    mids[pieces.indices] = mids[parents]
    _set_roots(model, pieces.indices, face_roots(model, parents))
    drop = np.zeros(n, dtype=bool)
    drop[cand[ch]] = True
    new_f = np.concatenate([faces[~drop], pieces.indices])
    new_o = np.concatenate([owner[~drop], owner[cand[ch]][src]])
    order = np.argsort(new_o, kind="stable")
    return new_f[order], new_o[order]


def conform_faces(
    model: Model,
    faces: NDArray[np.int64],
    owner: NDArray[np.int64],
    fresh: NDArray[np.bool_] | None = None,
) -> NDArray[np.int64]:
    """Resolve T-junctions inside groups of faces.

    Parameters
    ----------
    model : Model
        The model of the faces.
    faces : (n,) int64
        Faces, grouped by ``owner``.
    owner : (n,) int64
        Group (shell) of each face; only faces of one group are matched.
    fresh : (n,) bool, optional
        The new faces; when given, the other faces are taken to be conforming among
        themselves (only lines holding an edge of a new face are searched).

    Returns
    -------
    (n,) int64
        ``faces`` with every face that has a vertex of its group lying inside one of its
        edges replaced by a new face with those vertices inserted (labels and materials
        copied).

    Examples
    --------
    >>> import pgcad.build
    >>> fs = pgcad.build.faces_from_rings(
    ...     [[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0],
    ...      [0, 0, 0], [0, -1, 0], [1, -1, 0], [1, 0, 0]], [4, 4], [1, 1])
    >>> out = conform_faces(fs.model, fs.indices, np.zeros(2, np.int64))
    >>> len(pgcad.ShapeList.of_type_range(fs.model, 3, out[0], out[0] + 1).first.vertices)
    5
    """
    faces = np.asarray(faces, dtype=np.int64)
    verts, ring_len, ring_face, _rn = face_corners(model, faces)
    if not len(verts):
        return faces
    P = model.pos.view()[verts]
    nxt = ring_next(ring_len)
    A, B = P, P[nxt]
    cring = np.repeat(np.arange(len(ring_len)), ring_len)
    grp = owner[ring_face[cring]]
    d = B - A
    ln = np.linalg.norm(d, axis=1)
    good = ln > 0
    u = np.zeros_like(d)
    u[good] = d[good] / ln[good, None]
    big = np.argmax(np.abs(u), axis=1)
    sgn = np.where(u[np.arange(len(u)), big] < 0, -1.0, 1.0)
    u *= sgn[:, None]
    ta = np.einsum("ij,ij->i", A, u)
    tb = np.einsum("ij,ij->i", B, u)
    foot = A - ta[:, None] * u
    scale = max(float(np.abs(P).max()), 1.0)
    tol = 1e-6 + 1e-11 * scale
    fresh_c = None if fresh is None else np.asarray(fresh, dtype=bool)[ring_face[cring]]
    cand_e: list[NDArray[np.int64]] = []
    cand_p: list[NDArray[np.int64]] = []
    for shift in (0.0, 0.5):
        e, p = _line_candidates(grp, u, foot, ta, tb, good, nxt, tol, shift, fresh_c)
        cand_e.append(e)
        cand_p.append(p)
    ce = np.concatenate(cand_e)
    cp = np.concatenate(cand_p)
    if not len(ce):
        return faces
    # the candidate point is a corner start (A of corner cp): check it lies on edge ce
    Q = A[cp]
    off = Q - A[ce]
    t = np.einsum("ij,ij->i", off, d[ce]) / ln[ce] ** 2
    dist = np.linalg.norm(off - t[:, None] * d[ce], axis=1)
    span_eps = tol / ln[ce]
    ok = (dist <= tol) & (t > span_eps) & (t < 1 - span_eps)
    ce, cp, t = ce[ok], cp[ok], t[ok]
    if not len(ce):
        return faces
    order = np.lexsort((t, ce))
    ce, cp, t = ce[order], cp[order], t[order]
    dup = np.r_[False, (ce[1:] == ce[:-1]) & ((t[1:] - t[:-1]) * ln[ce[1:]] <= tol)]
    ce, cp = ce[~dup], cp[~dup]
    # rebuild the faces owning an edge with insertions
    cface = ring_face[cring]
    touched = np.unique(cface[ce])
    is_t = np.zeros(len(faces), dtype=bool)
    is_t[touched] = True
    corner_sel = is_t[cface]
    ins_count = np.bincount(ce, minlength=len(P))
    # new corner sequence: each corner, then its insertions
    cidx = np.flatnonzero(corner_sel)
    key_c = np.stack([cidx, np.zeros(len(cidx), np.int64)], 1)
    rank = np.arange(len(ce)) - offsets_from_lengths(np.bincount(ce, minlength=len(P)))[ce]
    key_i = np.stack([ce, rank + 1], 1)
    keys = np.concatenate([key_c, key_i])
    pts = np.concatenate([P[cidx], A[cp]])
    o = np.lexsort((keys[:, 1], keys[:, 0]))
    pts = pts[o]
    rings_sel = np.flatnonzero(is_t[ring_face])
    new_len = (
        ring_len[rings_sel]
        + np.bincount(cring, weights=ins_count, minlength=len(ring_len)).astype(np.int64)[rings_sel]
    )
    rpf = np.bincount(ring_face[rings_sel], minlength=len(faces))[touched]
    new_faces = faces_from_rings(pts, new_len, rpf, model=model).indices
    old = faces[touched]
    FACE = int(ShapeType.FACE)
    model.labels.copy_labels(FACE, old, new_faces)
    mids = model.material_ids(FACE)
    mids[new_faces] = mids[old]
    _set_roots(model, new_faces, face_roots(model, old))
    out = faces.copy()
    out[touched] = new_faces
    return out


def _member(a: NDArray[np.uint64], b: NDArray[np.uint64]) -> NDArray[np.bool_]:
    """``np.isin(a, b)`` by a binary search of each of ``a`` in ``b``'s distinct values
    (``isin`` sorts ``a`` and ``b`` together; ``b`` is the smaller here)."""
    if not len(b):
        return np.zeros(len(a), dtype=bool)
    s = np.unique(b)
    i = np.minimum(np.searchsorted(s, a), len(s) - 1)
    return s[i] == a


def _line_candidates(
    grp: NDArray[np.int64],
    u: NDArray[np.float64],
    foot: NDArray[np.float64],
    ta: NDArray[np.float64],
    tb: NDArray[np.float64],
    good: NDArray[np.bool_],
    nxt: NDArray[np.int64],
    tol: float,
    shift: float,
    fresh: NDArray[np.bool_] | None = None,
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Pairs (edge, corner) whose corner start lies on the edge's line inside its span,
    found by grouping edges by their supporting line (quantized, grid shifted by
    ``shift`` cells) and searching sorted line parameters."""
    qd, qf = 1e-6, 4 * tol
    kd = np.floor(u / qd + shift).astype(np.int64)
    kf = np.floor(foot / qf + shift).astype(np.int64)
    # one hash per supporting line (a collision only adds candidates, checked later)
    h = hash_columns([grp, kd[:, 0], kd[:, 1], kd[:, 2], kf[:, 0], kf[:, 1], kf[:, 2]])
    keep = good
    if fresh is not None:
        # only lines holding an edge of a new face can hold a T-junction
        keep = keep & _member(h, h[fresh & good])
    if shift:
        # the shifted grid only has to rejoin lines the first grid may have cut: those
        # with an edge whose key lies near a cell boundary of the first grid
        fr = np.concatenate([u / qd, foot / qf], axis=1)
        near = (np.abs(fr - np.round(fr)) < 0.1).any(axis=1)
        keep = keep & _member(h, h[near & keep])
    gidx = np.flatnonzero(keep)
    if not len(gidx):
        z = np.zeros(0, dtype=np.int64)
        return z, z
    _u, line = np.unique(h[gidx], return_inverse=True)
    line = np.asarray(line, dtype=np.int64).reshape(-1)
    by_line = np.argsort(line, kind="stable")  # sorted queries search faster
    gidx, line = gidx[by_line], line[by_line]
    nl = int(line.max()) + 1
    # points of a line: the starts and the ends of its edges, parameter along the line
    pt_line = np.concatenate([line, line])
    pt_t = np.concatenate([ta[gidx], tb[gidx]])
    pt_corner = np.concatenate([gidx, nxt[gidx]])
    lo_order = np.argsort(pt_line, kind="stable")
    tmin = np.minimum.reduceat(pt_t[lo_order], np.searchsorted(pt_line[lo_order], np.arange(nl)))
    qt = tol / 8
    span = float((pt_t - tmin[pt_line]).max()) / qt + 64
    M = int(np.ceil(span))
    if nl * M > 2**62:  # pragma: no cover - astronomically large groups
        raise GeometryError("T-junction search: coordinate range too large")
    pk = pt_line * M + np.round((pt_t - tmin[pt_line]) / qt).astype(np.int64)
    order = np.argsort(pk, kind="stable")
    pk, pc = pk[order], pt_corner[order]
    lo_t = np.minimum(ta[gidx], tb[gidx])
    hi_t = np.maximum(ta[gidx], tb[gidx])
    base = line * M
    eps_q = 8
    klo = base + np.round((lo_t - tmin[line]) / qt).astype(np.int64) + eps_q
    khi = base + np.round((hi_t - tmin[line]) / qt).astype(np.int64) - eps_q
    a = np.searchsorted(pk, klo, side="left")
    b = np.searchsorted(pk, khi, side="right")
    cnt = np.maximum(b - a, 0)
    if not cnt.any():
        z = np.zeros(0, dtype=np.int64)
        return z, z
    e = np.repeat(gidx, cnt)
    start = np.repeat(a, cnt)
    within = np.arange(int(cnt.sum())) - np.repeat(offsets_from_lengths(cnt)[:-1], cnt)
    return e, pc[start + within]
