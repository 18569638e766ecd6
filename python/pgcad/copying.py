"""Deep copies of shapes (whole sub-topology, labels, materials, UVs), optionally transformed."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import csr_gather
from pgcad.geometry import wire_geometry
from pgcad.labels.batch import type_groups
from pgcad.measure import expand
from pgcad.shapelist import ShapeList

__all__ = ["copy_shapes"]


class _Remap:
    """Map (owner, old index) pairs of one shape type to new indices.

    The new indices number the distinct pairs in sorted order. Where every old index has
    one owner (copies of distinct shapes) and the old indices span a range not much
    larger than their count, a lookup table over that range answers instead of a binary
    search of the pairs (its size bounded by the work, not by the model).
    """

    def __init__(self, owners: NDArray[np.int64], old: NDArray[np.int64], n_old: int, base: int):
        self.n = max(n_old, 1)
        keys = owners * self.n + old
        if len(keys) < 2 or bool((keys[1:] > keys[:-1]).all()):
            self.keys, self.owner, self.old = keys, owners, old  # sorted and distinct already
        else:
            self.keys, first = np.unique(keys, return_index=True)
            self.owner = owners[first]
            self.old = old[first]
        self.new = base + np.arange(len(self.keys), dtype=np.int64)
        self.table: NDArray[np.int64] | None = None
        if len(self.old):
            self.lo = int(self.old.min())
            span = int(self.old.max()) - self.lo + 1
            if span <= 4 * len(self.old) + 64:
                table = np.full(span, -1, dtype=np.int64)
                table[self.old - self.lo] = self.new
                if np.count_nonzero(table >= 0) == len(self.old):  # no old index shared
                    self.table = table

    def __call__(self, owners: NDArray[np.int64], old: NDArray[np.int64]) -> NDArray[np.int64]:
        if self.table is not None:
            return self.table[old - self.lo]
        return self.new[np.searchsorted(self.keys, owners * self.n + old)]


def copy_shapes(shapes: ShapeList, matrices: NDArray[np.float64] | None = None) -> ShapeList:
    """Copy every shape with all its sub-shapes, once per shape of the list.

    Parameters
    ----------
    shapes : ShapeList
        Shapes to copy (in a model).
    matrices : (n, 4, 4) float64, optional
        Affine transform of each shape's copy. Orientation-reversing transforms reverse
        the wires so that faces keep facing outwards.

    Returns
    -------
    ShapeList
        The copies, in the order of ``shapes``; labels, materials and UVs are copied too.

    Examples
    --------
    >>> import numpy as np, pgcad
    >>> sq = [pgcad.Vertex(0, 0), pgcad.Vertex(2, 0), pgcad.Vertex(2, 2), pgcad.Vertex(0, 2)]
    >>> out = pgcad.FaceExtrusion("E", [pgcad.Face(pgcad.Wire(sq, closed=True))]).set_value(3.0)
    >>> shell = out.apply().of_type(pgcad.ShapeType.SHELL).first
    >>> moves = np.eye(4)[None].repeat(2, axis=0)  # (2, 4, 4): stay, then 10 m along x
    >>> moves[1, 0, 3] = 10.0
    >>> copies = copy_shapes(pgcad.ShapeList([shell, shell]), moves)
    >>> copies.volumes.tolist(), [c.centroid.x for c in copies]
    ([12.0, 12.0], [1.0, 11.0])
    """
    m = shapes.model
    t, idx = shapes.types, shapes.indices
    n = len(idx)
    remaps: dict[int, _Remap] = {}
    for st in range(7):
        sub, owner = expand(m, t, idx, st)
        if len(sub):
            remaps[st] = _Remap(owner, sub, m.count(st), m.count(st))
    flip = np.zeros(n, dtype=bool)
    moves = None if matrices is None else _Moves(matrices)
    if moves is not None and not moves.translations:
        flip = np.linalg.det(matrices[:, :3, :3]) < 0  # type: ignore[index]
    # Vertices
    if 0 in remaps:
        r = remaps[0]
        p = np.take(m.pos.view(), r.old, axis=0)  # (row gathers: np.take, the fast way)
        m.add_vertices(p if moves is None else moves.points(p, r.owner))
    if 1 in remaps:
        r = remaps[1]
        ev = np.take(m.ev.view(), r.old, axis=0)
        m.add_edges(np.stack([remaps[0](r.owner, ev[:, 0]), remaps[0](r.owner, ev[:, 1])], 1))
    if 2 in remaps:
        r = remaps[2]
        v, vo = csr_gather(m.w_voff.view(), m.w_v.view(), r.old)
        e, eo = csr_gather(m.w_eoff.view(), m.w_e.view(), r.old)
        vl = np.bincount(vo, minlength=len(r.old))
        el = np.bincount(eo, minlength=len(r.old))
        v_new = remaps[0](r.owner[vo], v)
        e_new = remaps[1](r.owner[eo], e) if len(e) else e
        fl = flip[r.owner]
        if fl.any():
            v_new, e_new = _reverse_rings(v_new, vo, e_new, eo, fl)
        m.add_wires(vl, v_new, el, e_new, m.w_closed.view()[r.old])
    if 3 in remaps:
        r = remaps[3]
        w, wo = csr_gather(m.f_woff.view(), m.f_w.view(), r.old)
        geometry = _moved_geometry(m, r, moves)
        counts, new_wires = np.bincount(wo, minlength=len(r.old)), remaps[2](r.owner[wo], w)
        if geometry[0] is None:
            geometry = wire_geometry(m, counts, new_wires)
        m.add_faces(counts, new_wires, *geometry)
        uv = m.uv_start.view()[r.old]
        if (uv >= 0).any():
            from pgcad.uvs import copy_uvs

            copy_uvs(m, r.old, r.new, reversed_rings=flip[r.owner])
    for st, off, val, add in (
        (4, m.s_foff, m.s_f, m.add_shells),
        (5, m.so_soff, m.so_s, m.add_solids),
    ):
        if st in remaps:
            r = remaps[st]
            c, co = csr_gather(off.view(), val.view(), r.old)
            add(np.bincount(co, minlength=len(r.old)), remaps[st - 1](r.owner[co], c))
    if 6 in remaps:
        r = remaps[6]
        ci, co = csr_gather(m.c_off.view(), m.c_i.view(), r.old)
        ct, _ = csr_gather(m.c_off.view(), m.c_t.view(), r.old)
        new_i = np.empty_like(ci)
        for st in np.unique(ct):
            sel = ct == st
            new_i[sel] = remaps[int(st)](r.owner[co[sel]], ci[sel])
        m.add_compounds(np.bincount(co, minlength=len(r.old)), ct, new_i)
    # Labels and materials follow the copies.
    for st, r in remaps.items():
        m.labels.copy_labels(st, r.old, r.new)
        if m.has_materials(st, r.old):  # (else the copies have none: -1 when read)
            ids = m.material_ids(st)
            ids[r.new] = ids[r.old]
    new_idx = (
        np.array(
            [
                remaps[int(tt)](np.array([k]), np.array([i]))[0]
                for k, (tt, i) in enumerate(zip(t.tolist(), idx.tolist(), strict=True))
            ],
            dtype=np.int64,
        )
        if n < 64
        else _top_level(remaps, t, idx)
    )
    return ShapeList.from_arrays(m, t.copy(), new_idx)


class _Moves:
    """The ``(n, 4, 4)`` transforms of a copy, applied to points of their owners; pure
    translations (the common lift or shift) are added without the matrix products."""

    def __init__(self, matrices: NDArray[np.float64]) -> None:
        self.matrices = matrices
        #: every transform is a pure translation (normals, areas and orientation kept)
        self.translations = bool((matrices[:, :3, :3] == np.eye(3)).all())
        shift = np.ascontiguousarray(matrices[:, :3, 3])
        #: the translations, ``(n, 3)``, or ``(3,)`` when they are all one
        self.shift = shift[0] if len(shift) and bool((shift == shift[0]).all()) else shift

    def points(self, p: NDArray[np.float64], owner: NDArray[np.int64]) -> NDArray[np.float64]:
        """``(k, 3)``: the points ``p`` moved by the transforms of their ``owner``."""
        mat = self.matrices
        if self.translations:
            if self.shift.ndim == 1:  # one shift for all (a constant value): no gather
                return p + self.shift
            return p + np.take(self.shift, owner, axis=0)
        mat = mat[owner]
        return np.einsum("nij,nj->ni", mat[:, :3, :3], p) + mat[:, :3, 3]


def _moved_geometry(m: Any, r: _Remap, moves: _Moves | None) -> tuple[Any, Any, Any]:
    """Normals, areas and centroids of copied faces, when they follow from the originals'
    (plain copies; rotations, translations and uniform scalings): ``(None, None, None)``
    when they must be computed afresh (mirrors, shears, non-uniform scalings)."""
    # (gathers: new arrays, no copy needed; np.take, the fast row gather)
    normals, areas, centroids = (
        np.take(m.f_normal.view(), r.old, axis=0),
        m.f_area.view()[r.old],
        np.take(m.f_centroid.view(), r.old, axis=0),
    )
    if moves is None:
        return normals, areas, centroids
    if moves.translations:
        return normals, areas, moves.points(centroids, r.owner)
    matrices = moves.matrices
    lin = matrices[:, :3, :3]
    gram = np.einsum("nki,nkj->nij", lin, lin)
    s2 = gram[:, 0, 0]
    similar = np.allclose(gram, s2[:, None, None] * np.eye(3), rtol=1e-12, atol=1e-12 * s2.max())
    if not similar or (np.linalg.det(lin) <= 0).any():
        return None, None, None
    mat = matrices[r.owner]
    nrm = np.einsum("nij,nj->ni", mat[:, :3, :3], normals)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    cen = np.einsum("nij,nj->ni", mat[:, :3, :3], centroids) + mat[:, :3, 3]
    return nrm, areas * s2[r.owner], cen


def _top_level(remaps: dict[int, _Remap], t: NDArray[np.int8], idx: NDArray[np.int64]) -> NDArray:
    out = np.empty(len(idx), dtype=np.int64)
    pos = np.arange(len(idx), dtype=np.int64)
    for st, sel in type_groups(t):
        out[sel] = remaps[st](pos[sel], idx[sel])
    return out


def _reverse_rings(
    v: NDArray[np.int64],
    vo: NDArray[np.int64],
    e: NDArray[np.int64],
    eo: NDArray[np.int64],
    flip: NDArray[np.bool_],
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Reverse the vertex and edge order of the wires marked in ``flip``."""
    v, e = v.copy(), e.copy()
    for arr, own in ((v, vo), (e, eo)):
        starts = np.searchsorted(own, np.arange(len(flip)))
        ends = np.searchsorted(own, np.arange(len(flip)), side="right")
        pos = np.arange(len(arr))
        rank = pos - starts[own]
        length = (ends - starts)[own]
        if arr is v:
            # Vertex ring (c0, c1, ..., c_{L-1}) -> (c0, c_{L-1}, ..., c1).
            src = starts[own] + (length - rank) % length
        else:
            src = starts[own] + (length - 1 - rank)
        sel = flip[own]
        arr[sel] = arr.copy()[src[sel]]
    return v, e
