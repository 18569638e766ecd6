"""Vectorized per-shape measures over ``(types, indices)`` arrays of one model.

Every function returns one row per shape; shapes for which a measure has no
meaning get NaN.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad._arrays import csr_gather, offsets_from_lengths
from pgcad.geometry import shell_volumes, shells_closed

if TYPE_CHECKING:
    from pgcad.model import Model

__all__ = ["areas", "centroids", "expand", "lengths", "normals", "volumes"]

_V, _E, _W, _F, _SH, _SO, _C = range(7)


def expand(
    model: Model, types: NDArray[np.int8], idx: NDArray[np.int64], target: int
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """All sub-shapes of type ``target`` (repeats kept), in traversal order.

    Returns the sub-shape indices and, for each, the position in the input of the
    shape it came from. Shapes of a lower type than ``target`` contribute nothing;
    shapes of type ``target`` contribute themselves.

    Parameters
    ----------
    model : Model
    types : ndarray of int8, shape (n,)
        Shape types (``ShapeType`` values).
    idx : ndarray of int64, shape (n,)
        Shape indices.
    target : int
        The sub-shape type wanted.

    Returns
    -------
    indices : ndarray of int64, shape (k,)
        The sub-shapes.
    owner : ndarray of int64, shape (k,)
        Per sub-shape, the position in ``idx`` of the shape it belongs to.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, FaceExtrusion, ShapeType, Vertex, Wire
    >>> with pgcad.Model() as m:
    ...     ring = [Vertex(0, 0, 0), Vertex(2, 0, 0), Vertex(2, 1, 0), Vertex(0, 1, 0)]
    ...     f = Face(Wire(ring, closed=True))
    ...     box = FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> faces, owner = expand(m, box.types, box.indices, int(ShapeType.FACE))
    >>> len(faces), owner.tolist()
    (6, [0, 0, 0, 0, 0, 0])
    """
    t = np.asarray(types, dtype=np.int8)
    i = np.asarray(idx, dtype=np.int64)
    owner = np.arange(len(i), dtype=np.int64)
    identity = True  # owner is still arange: gathers through it are skipped
    while True:
        higher = t > target
        if not higher.any():
            keep = t == target
            if keep.all():
                return i, owner
            return i[keep], owner[keep]
        if higher.all() and (t == t[0]).all():
            # One kind of parent: gathering children row by row keeps the order.
            st = int(t[0])
            t, i, o = _children(model, st, i, target)
            owner = o if identity else owner[o]
            identity = False
            if st != _C and (len(t) == 0 or int(t[0]) == target):
                return i, owner  # children of one type, the target: done
            continue
        kinds = np.unique(t[higher]).tolist()
        csr = _child_csr(model, kinds[0], target) if len(kinds) == 1 else None
        if csr is not None:
            # items of the target and of the one kind just above it: one pass
            mode = np.where(higher, 2, (t == target).astype(np.int64))
            i, o = _core.expand_level(csr[0], csr[1], i, mode)
            return i, (o if identity else owner[o])
        # Mixed kinds: gather per kind, then scatter every child to its item's place
        # (CSR offsets over the items in input order: no sort).
        keep = t == target
        counts = keep.astype(np.int64)
        parts = []
        for st in kinds:
            sel = np.flatnonzero(t == st)
            ct, ci, row = _children(model, int(st), i[sel], target)
            per_row = np.bincount(row, minlength=len(sel))
            counts[sel] = per_row
            parts.append((sel, ct, ci, row, offsets_from_lengths(per_row)[:-1]))
        off = offsets_from_lengths(counts)
        total = int(off[-1])
        nt = np.empty(total, dtype=np.int8)
        ni = np.empty(total, dtype=np.int64)
        no = np.empty(total, dtype=np.int64)
        k = np.flatnonzero(keep)
        nt[off[k]], ni[off[k]], no[off[k]] = t[k], i[k], owner[k]
        for sel, ct, ci, row, row_start in parts:
            dest = off[sel][row] + (np.arange(len(ci)) - row_start[row])
            nt[dest], ni[dest], no[dest] = ct, ci, owner[sel][row]
        t, i, owner = nt, ni, no
        identity = False


def _child_csr(
    model: Model, st: int, target: int
) -> tuple[NDArray[np.int64], NDArray[np.int64]] | None:
    """The CSR arrays (offsets, values) from shapes of type ``st`` to their children
    when these are of type ``target``; None otherwise (or for compounds and edges)."""
    if st == _SO and target == _SH:
        return model.so_soff.view(), model.so_s.view()
    if st == _SH and target == _F:
        return model.s_foff.view(), model.s_f.view()
    if st == _F and target == _W:
        return model.f_woff.view(), model.f_w.view()
    if st == _W and target == _V:
        return model.w_voff.view(), model.w_v.view()
    if st == _W and target == _E:
        return model.w_eoff.view(), model.w_e.view()
    return None


def _children(
    model: Model, st: int, idx: NDArray[np.int64], target: int
) -> tuple[NDArray[np.int8], NDArray[np.int64], NDArray[np.int64]]:
    """Direct children (one level down, towards ``target``) of shapes of type ``st``."""
    if st == _C:
        ci, o = csr_gather(model.c_off.view(), model.c_i.view(), idx)
        ct, _ = csr_gather(model.c_off.view(), model.c_t.view(), idx)
        return ct.astype(np.int8), ci, o
    if st == _SO:
        ci, o = csr_gather(model.so_soff.view(), model.so_s.view(), idx)
        return np.full(len(ci), _SH, np.int8), ci, o
    if st == _SH:
        ci, o = csr_gather(model.s_foff.view(), model.s_f.view(), idx)
        return np.full(len(ci), _F, np.int8), ci, o
    if st == _F:
        ci, o = csr_gather(model.f_woff.view(), model.f_w.view(), idx)
        return np.full(len(ci), _W, np.int8), ci, o
    if st == _W:
        if target == _V:
            ci, o = csr_gather(model.w_voff.view(), model.w_v.view(), idx)
            return np.zeros(len(ci), np.int8), ci, o
        ci, o = csr_gather(model.w_eoff.view(), model.w_e.view(), idx)
        return np.full(len(ci), _E, np.int8), ci, o
    if st == _E:
        ci = model.ev.view()[idx].reshape(-1)
        return np.zeros(len(ci), np.int8), ci, np.repeat(np.arange(len(idx)), 2)
    raise AssertionError(st)


def _by_type(types: NDArray[np.int8], t: int) -> NDArray[np.int64]:
    return np.flatnonzero(types == t)


def areas(model: Model, types: NDArray[np.int8], idx: NDArray[np.int64]) -> NDArray[np.float64]:
    """Area per shape ``(n,)``: faces; shells, solids and compounds sum their faces.

    NaN for shapes without an area (vertices, edges, wires).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, FaceExtrusion, ShapeType, Vertex, Wire
    >>> with pgcad.Model() as m:
    ...     ring = [Vertex(0, 0, 0), Vertex(2, 0, 0), Vertex(2, 1, 0), Vertex(0, 1, 0)]
    ...     f = Face(Wire(ring, closed=True))
    ...     box = FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> areas(m, box.types, box.indices)
    array([22.])
    """
    out = np.full(len(idx), np.nan)
    fa = model.f_area.view()
    sel = _by_type(types, _F)
    out[sel] = fa[idx[sel]]
    higher = np.flatnonzero(types > _F)
    if len(higher):
        faces, owner = expand(model, types[higher], idx[higher], _F)
        out[higher] = np.bincount(owner, weights=fa[faces], minlength=len(higher))
    return out


def normals(model: Model, types: NDArray[np.int8], idx: NDArray[np.int64]) -> NDArray[np.float64]:
    """Unit normal per shape ``(n, 3)`` for faces (NaN rows for other shapes).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, FaceExtrusion, ShapeType, Vertex, Wire
    >>> with pgcad.Model() as m:
    ...     ring = [Vertex(0, 0, 0), Vertex(2, 0, 0), Vertex(2, 1, 0), Vertex(0, 1, 0)]
    ...     f = Face(Wire(ring, closed=True))
    ...     box = FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> top = box.unfold(ShapeType.FACE).labeled(Location="Top")
    >>> normals(m, top.types, top.indices)
    array([[0., 0., 1.]])
    """
    out = np.full((len(idx), 3), np.nan)
    sel = _by_type(types, _F)
    out[sel] = model.f_normal.view()[idx[sel]]
    return out


def centroids(model: Model, types: NDArray[np.int8], idx: NDArray[np.int64]) -> NDArray[np.float64]:
    """Centroid per shape ``(n, 3)``.

    The vertex position, edge midpoint, area centroid of faces, area-weighted centroid
    of the faces of higher shapes, vertex mean of wires.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, FaceExtrusion, ShapeType, Vertex, Wire
    >>> with pgcad.Model() as m:
    ...     ring = [Vertex(0, 0, 0), Vertex(2, 0, 0), Vertex(2, 1, 0), Vertex(0, 1, 0)]
    ...     f = Face(Wire(ring, closed=True))
    ...     box = FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> centroids(m, box.types, box.indices)
    array([[1. , 0.5, 1.5]])
    """
    out = np.full((len(idx), 3), np.nan)
    pos = model.pos.view()
    sel = _by_type(types, _V)
    out[sel] = pos[idx[sel]]
    sel = _by_type(types, _E)
    ev = model.ev.view()[idx[sel]]
    out[sel] = (pos[ev[:, 0]] + pos[ev[:, 1]]) / 2
    sel = _by_type(types, _W)
    if len(sel):
        v, o = csr_gather(model.w_voff.view(), model.w_v.view(), idx[sel])
        cnt = np.bincount(o, minlength=len(sel))[:, None]
        out[sel] = np.stack([np.bincount(o, pos[v][:, k], len(sel)) for k in range(3)], 1) / cnt
    sel = _by_type(types, _F)
    out[sel] = model.f_centroid.view()[idx[sel]]
    higher = np.flatnonzero(types > _F)
    if len(higher):
        faces, o = expand(model, types[higher], idx[higher], _F)
        a = model.f_area.view()[faces]
        c = model.f_centroid.view()[faces]
        tot = np.bincount(o, weights=a, minlength=len(higher))
        with np.errstate(invalid="ignore", divide="ignore"):
            out[higher] = (
                np.stack([np.bincount(o, a * c[:, k], len(higher)) for k in range(3)], 1)
                / tot[:, None]
            )
    return out


def lengths(model: Model, types: NDArray[np.int8], idx: NDArray[np.int64]) -> NDArray[np.float64]:
    """Length per shape ``(n,)``: edges, and wires (sum of their edges); NaN for others.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, FaceExtrusion, ShapeType, Vertex, Wire
    >>> with pgcad.Model() as m:
    ...     ring = [Vertex(0, 0, 0), Vertex(2, 0, 0), Vertex(2, 1, 0), Vertex(0, 1, 0)]
    ...     f = Face(Wire(ring, closed=True))
    ...     box = FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> w = f.outer
    >>> lengths(m, np.array([int(w.type)], np.int8), np.array([w.index]))
    array([6.])
    """
    out = np.full(len(idx), np.nan)
    pos = model.pos.view()
    ev = model.ev.view()
    sel = _by_type(types, _E)
    e = ev[idx[sel]]
    out[sel] = np.linalg.norm(pos[e[:, 1]] - pos[e[:, 0]], axis=1)
    sel = _by_type(types, _W)
    if len(sel):
        edges, o = csr_gather(model.w_eoff.view(), model.w_e.view(), idx[sel])
        e = ev[edges]
        out[sel] = np.bincount(
            o, np.linalg.norm(pos[e[:, 1]] - pos[e[:, 0]], axis=1), minlength=len(sel)
        )
    return out


def volumes(model: Model, types: NDArray[np.int8], idx: NDArray[np.int64]) -> NDArray[np.float64]:
    """Enclosed volume per shape ``(n,)``: shells (signed) and solids (outer minus voids).

    Only closed, consistently oriented shells have a volume: open or misoriented shells
    (and shapes of other types) get NaN, never a wrong number.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, FaceExtrusion, ShapeType, Vertex, Wire
    >>> with pgcad.Model() as m:
    ...     ring = [Vertex(0, 0, 0), Vertex(2, 0, 0), Vertex(2, 1, 0), Vertex(0, 1, 0)]
    ...     f = Face(Wire(ring, closed=True))
    ...     box = FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> volumes(m, box.types, box.indices)
    array([6.])
    """
    out = np.full(len(idx), np.nan)
    sel = _by_type(types, _SH)
    if len(sel):
        closed = shells_closed(model, idx[sel])
        out[sel[closed]] = shell_volumes(model, idx[sel][closed])
    sel = _by_type(types, _SO)
    if len(sel):
        shells, o = csr_gather(model.so_soff.view(), model.so_s.view(), idx[sel])
        v = np.abs(shell_volumes(model, shells))
        first = np.searchsorted(o, np.arange(len(sel)))
        sign = np.full(len(v), -1.0)
        sign[first] = 1.0
        out[sel] = np.bincount(o, weights=v * sign, minlength=len(sel))
    return out
