"""Placed copies as instances of a prototype: the record :class:`~pgcad.Insert` keeps of
the copies it made, and the check writers run before relying on it.

:func:`record_instances` notes, in ``model.meta``, that shapes are copies of prototype
shapes moved by 4x4 matrices (the prototype: a face or shell of the asset, as stored in
the model). The record is only a hint: a copy may be edited afterwards (or a rolled back
transaction may leave a record of shapes that no longer exist), so
:func:`find_instances` accepts a shape as an instance only when its faces, rings and
corners are exactly those of the prototype moved by the matrix (corner by corner, in the
same order, within a tolerance relative to the copy's size), its faces carry the same
materials as the other instances, none textured, no face has texture coordinates, and the
matrix is a rotation with per-axis positive scales (glTF's TRS). Anything else is not an
instance and is written as plain triangles: a stale record can never produce wrong
geometry.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad._arrays import csr_gather
from pgcad.geometry import face_corners
from pgcad.measure import expand
from pgcad.model import Model
from pgcad.shapetype import ShapeType

__all__ = ["Instances", "InstanceRecord", "find_instances", "record_instances", "trs"]

#: The ``model.meta`` key of the records (a tuple, replaced on each record, so a
#: transaction's rollback restores it with the rest of ``meta``).
META_KEY = "instances"

_FACE = int(ShapeType.FACE)
_SHELL = int(ShapeType.SHELL)

#: Copies compared at once (their corners stay in the cache).
_CHUNK = 2048


@dataclass(frozen=True)
class InstanceRecord:
    """Copies of prototype shapes: ``copy_indices[i, j]`` is prototype ``j`` moved by
    ``matrices[i]``.

    Attributes
    ----------
    proto_types, proto_indices : (a,) int8, int64
        The prototype shapes (faces or shells).
    copy_indices : (k, a) int64
        The copies' indices (each of its prototype's type).
    matrices : (k, 4, 4) float64
        The map of each copy (``world = M @ [p, 1]``).

    Examples
    --------
    >>> r = InstanceRecord(np.array([4], np.int8), np.array([0]), np.array([[1], [2]]),
    ...                    np.stack([np.eye(4)] * 2))
    >>> r.copy_indices.shape, r.matrices.shape
    ((2, 1), (2, 4, 4))
    """

    proto_types: NDArray[np.int8]
    proto_indices: NDArray[np.int64]
    copy_indices: NDArray[np.int64]
    matrices: NDArray[np.float64]


def record_instances(
    model: Model,
    proto_types: NDArray[np.int8],
    proto_indices: NDArray[np.int64],
    copy_indices: NDArray[np.int64],
    matrices: NDArray[np.float64],
) -> None:
    """Note that ``copy_indices[i, j]`` ``(k, a)`` is prototype ``j`` moved by
    ``matrices[i]`` ``(k, 4, 4)`` (see the module docstring; checked when used).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.assets import door
    >>> from pgcad.ops.insert import placed_copies
    >>> d = door()
    >>> mats = np.stack([np.eye(4)] * 2); mats[1, :3, 3] = [5, 0, 0]
    >>> c = placed_copies(d, mats)
    >>> record_instances(d.model, d.types, d.indices, c.indices.reshape(2, -1), mats)
    >>> len(d.model.meta["instances"])
    1
    """
    rec = InstanceRecord(
        np.asarray(proto_types, dtype=np.int8).copy(),
        np.asarray(proto_indices, dtype=np.int64).copy(),
        np.asarray(copy_indices, dtype=np.int64).reshape(len(matrices), -1).copy(),
        np.asarray(matrices, dtype=np.float64).copy(),
    )
    model.meta[META_KEY] = (*model.meta.get(META_KEY, ()), rec)


@dataclass
class Instances:
    """The verified instances among queried shapes (see :func:`find_instances`).

    Attributes
    ----------
    prototype : (n,) int64
        Per queried shape, its prototype (index into ``proto_types``), -1 when it is not
        an instance.
    matrices : (n, 4, 4) float64
        Its matrix (identity for non-instances).
    lo, hi : (3,) float64
        The bounding box of every instance's corners (NaN without instances).
    proto_types, proto_indices : (p,) int8, int64
        The prototypes used.
    proto_faces : list of (f,) int64
        The faces of each prototype (in its own order).
    face_materials : list of (f,) int64
        The model material of each face of every instance of a prototype (the face's
        own, else the instance shape's; -1 for none).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.assets import door
    >>> found = find_instances(door().model, np.array([4], np.int8), np.array([0]))
    >>> found.any, found.prototype.tolist()  # nothing recorded: no instance
    (False, [-1])
    """

    prototype: NDArray[np.int64]
    matrices: NDArray[np.float64]
    lo: NDArray[np.float64]
    hi: NDArray[np.float64]
    proto_types: NDArray[np.int8]
    proto_indices: NDArray[np.int64]
    proto_faces: list[NDArray[np.int64]]
    face_materials: list[NDArray[np.int64]]

    @property
    def any(self) -> bool:
        """Whether any queried shape is an instance."""
        return bool((self.prototype >= 0).any())


def trs(
    matrices: NDArray[np.float64], tol: float = 1e-6
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Translation, rotation and scale of 4x4 affine matrices (``M = T R S``).

    Parameters
    ----------
    matrices : (k, 4, 4) float64
    tol : float
        Largest deviation of the normalised columns from an orthonormal, right-handed
        basis.

    Returns
    -------
    translation : (k, 3) float64
    rotation : (k, 4) float64
        Unit quaternions ``(x, y, z, w)``.
    scale : (k, 3) float64
        Per-axis scales (the columns' lengths).
    ok : (k,) bool
        Whether ``M`` is exactly ``T R S`` (within ``tol``) with positive scales and an
        affine last row.

    Examples
    --------
    >>> m = np.eye(4); m[:3, :3] = [[0, -2, 0], [1, 0, 0], [0, 0, 3]]; m[:3, 3] = [1, 2, 3]
    >>> t, q, s, ok = trs(m[None])
    >>> t.tolist(), q.round(6).tolist(), s.tolist(), ok.tolist()
    ([[1.0, 2.0, 3.0]], [[0.0, 0.0, 0.707107, 0.707107]], [[1.0, 2.0, 3.0]], [True])
    >>> m[0, 0] = 0.5  # sheared: no TRS
    >>> trs(m[None])[3].tolist()
    [False]
    """
    # one pass in the Rust core (numpy's formulas, the same numbers, no temporaries)
    m = np.ascontiguousarray(matrices, dtype=np.float64).reshape(-1, 16)
    t, q, scale, ok = _core.trs_batch(m.reshape(-1), float(tol))
    return t.reshape(-1, 3), q.reshape(-1, 4), scale.reshape(-1, 3), ok


def find_instances(
    model: Model,
    types: NDArray[np.int8],
    indices: NDArray[np.int64],
    tol: float = 1e-6,
    positions: NDArray[np.float64] | None = None,
) -> Instances:
    """The shapes among ``types``/``indices`` ``(n,)`` that are verified instances of a
    recorded prototype (see the module docstring).

    Parameters
    ----------
    model : Model
    types, indices : (n,) int8, int64
        The shapes to look at.
    tol : float
        Largest corner deviation from the prototype's image, relative to the copy's
        size (its largest bounding box side).
    positions : (m, 3) float64, optional
        Positions of the model's vertices to check instead of the model's own (e.g.
        exactly projected ones): each copy's matrix is then fitted (least squares) to
        them, and must map the prototype onto them within ``tol`` and be a TRS.

    Returns
    -------
    Instances

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.assets import window_frame
    >>> wall = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0, 0), pgcad.Vertex(2, 0, 0),
    ...                   pgcad.Vertex(2, 0, 1.5), pgcad.Vertex(0, 0, 1.5)], closed=True))
    >>> out = pgcad.Insert("Win", [wall], window_frame(seated=True)).apply()
    >>> frame = out.of_type(pgcad.ShapeType.SHELL).first
    >>> m = frame.model
    >>> found = find_instances(m, np.array([frame.type]), np.array([frame.index]))
    >>> found.prototype.tolist(), found.lo.round(6).tolist()
    ([0], [0.0, -0.1, 0.0])
    >>> v = frame.faces.unfold(pgcad.ShapeType.VERTEX).indices[0]
    >>> m.pos.writable()[v] += [0.0, 0.0, 0.01]  # a copy edited after the Insert
    >>> find_instances(m, np.array([frame.type]), np.array([frame.index])).prototype.tolist()
    [-1]
    """
    types = np.asarray(types, dtype=np.int8)
    indices = np.asarray(indices, dtype=np.int64)
    n = len(types)
    proto = np.full(n, -1, dtype=np.int64)
    mats = _identities(n)
    lo = np.full(3, np.nan)
    hi = np.full(3, np.nan)
    empty = Instances(proto, mats, lo, hi, np.zeros(0, np.int8), np.zeros(0, np.int64), [], [])
    records: tuple[InstanceRecord, ...] = model.meta.get(META_KEY, ())
    if not records or not n:
        return empty
    # every recorded copy: its shape key, prototype key and row in the records' matrices
    # (the matrices themselves are gathered once, for the candidates)
    ck, pk, rr = [], [], []
    base = 0
    for r in records:
        k, a = r.copy_indices.shape
        pkey = r.proto_types.astype(np.int64) * 2**40
        rows = np.arange(base, base + k)
        if a == 1:  # the usual record: one prototype
            ck.append(pkey[0] + r.copy_indices[:, 0])
            rr.append(rows)
        else:
            ck.append(np.tile(pkey, k) + r.copy_indices.ravel())
            rr.append(np.repeat(rows, a))
        pk.append(np.tile(pkey + r.proto_indices, k))
        base += k
    copy_key, proto_key, rec_row = np.concatenate(ck), np.concatenate(pk), np.concatenate(rr)
    mats_of = [r.matrices for r in records]
    rec_mats = mats_of[0] if len(mats_of) == 1 else np.concatenate(mats_of)
    # the last record of a shape wins (a stale one is caught by the check anyway)
    if len(copy_key) > 1 and not (copy_key[1:] > copy_key[:-1]).all():
        order = np.argsort(copy_key, kind="stable")
        copy_key, proto_key, rec_row = copy_key[order], proto_key[order], rec_row[order]
        last = np.r_[copy_key[1:] != copy_key[:-1], True]
        copy_key, proto_key, rec_row = copy_key[last], proto_key[last], rec_row[last]
    qkey = types.astype(np.int64) * 2**40 + indices
    pos = np.minimum(np.searchsorted(copy_key, qkey), len(copy_key) - 1)
    hit = np.flatnonzero(copy_key[pos] == qkey)
    if not len(hit):
        return empty
    cand_proto = proto_key[pos[hit]]
    cand_mat = np.take(rec_mats, rec_row[pos[hit]], axis=0)
    if positions is None:  # with positions the matrices are fitted (and checked) anew
        ok_trs = trs(cand_mat)[3]
        if not ok_trs.all():
            hit, cand_proto, cand_mat = hit[ok_trs], cand_proto[ok_trs], cand_mat[ok_trs]
    one = bool(len(cand_proto)) and bool((cand_proto == cand_proto[0]).all())
    pkeys = cand_proto[:1] if one else np.unique(cand_proto)
    p_types: list[int] = []
    p_idx: list[int] = []
    p_faces: list[NDArray[np.int64]] = []
    p_mats: list[NDArray[np.int64]] = []
    for key in pkeys.tolist():
        if one:
            h, cm = hit, cand_mat
        else:
            sel = cand_proto == key
            h, cm = hit[sel], cand_mat[sel]
        pt, pi = key // 2**40, key % 2**40
        got = _check(model, pt, pi, types[h], indices[h], cm, tol, positions)
        if got is None:
            continue
        good, faces, fmat, glo, ghi, good_mats = got
        q = h[good]
        proto[q] = len(p_types)
        mats[q] = good_mats
        lo, hi = np.fmin(lo, glo), np.fmax(hi, ghi)
        p_types.append(pt)
        p_idx.append(pi)
        p_faces.append(faces)
        p_mats.append(fmat)
    return Instances(proto, mats, lo, hi, np.array(p_types, dtype=np.int8),
                     np.array(p_idx, dtype=np.int64), p_faces, p_mats)  # fmt: skip


def _check(
    model: Model,
    pt: int,
    pi: int,
    ctypes: NDArray[np.int8],
    cidx: NDArray[np.int64],
    cmat: NDArray[np.float64],
    tol: float,
    positions: NDArray[np.float64] | None = None,
) -> tuple[Any, ...] | None:
    """Which candidate copies of prototype ``(pt, pi)`` are exact images of it: their
    positions among the candidates, the prototype's faces, their materials, the
    good copies' bounds and matrices; None when the prototype itself is unusable."""
    if pt not in (_FACE, int(ShapeType.SHELL)) or not 0 <= pi < model.count(pt):
        return None
    pf, _o = expand(model, np.array([pt], np.int8), np.array([pi], np.int64), _FACE)
    nf = len(pf)
    if not nf or (_uv_start(model, pf) >= 0).any():
        return None
    pverts, pring_len, pring_face, _n = face_corners(model, pf)
    P = model.pos.view()[pverts]
    k = len(cidx)
    good, faces = _copy_faces(model, ctypes, cidx, nf)
    if not good.any():
        return None
    if positions is None:
        # rings, corner counts and corners of every copy checked in one pass over the
        # model's arrays (the recorded matrices as they are)
        frames = _frames(cmat if good.all() else cmat[good])
        same, struct_ok, err = _core.copy_check(
            model.f_woff.view(), model.f_w.view(), model.w_voff.view(), model.w_v.view(),
            model.pos.view().reshape(-1), faces, nf, pring_len, pring_face,
            np.ascontiguousarray(P).reshape(-1), frames.reshape(-1),
        )  # fmt: skip
        if not same.all():
            good[good] = same  # the good copies narrowed to those with the same rings
            if not good.any():
                return None
            faces = faces[np.repeat(same, nf)]
            frames, struct_ok, err = frames[same], struct_ok[same], err[same]
        kk = int(good.sum())
        gi = np.flatnonzero(good)
        M = cmat if kk == k else cmat[gi]  # (cmat is the caller's fresh gather)
    else:
        got = _fitted(model, faces, nf, good, P, pring_len, pring_face, cmat, positions)
        if got is None:
            return None
        faces, kk, gi, M, frames, struct_ok, err = got
    # the copy's size: the prototype's box sides scaled (a bound of its own box's)
    psize = P.max(axis=0) - P.min(axis=0)
    scale = np.sqrt(np.einsum("kij,kij->kj", M[:, :3, :3], M[:, :3, :3]))
    size = (scale * psize).max(axis=1)
    geom_ok = err <= tol * np.maximum(size, 1e-9)
    # materials: the face's own, else the copy shape's; every instance alike, no UVs
    # (material ids compared as stored, int32: no int64 copies of every copy's faces)
    fm = np.take(model.material_ids(_FACE), faces).reshape(kk, nf)
    sm = np.asarray(model.material_ids(int(ctypes[0]))[cidx[gi]])
    if (ctypes != ctypes[0]).any():
        sm = np.array([model.material_ids(int(t))[i] for t, i in
                       zip(ctypes[gi].tolist(), cidx[gi].tolist(), strict=True)])  # fmt: skip
    eff = np.where(fm >= 0, fm, sm[:, None])
    col = model.uv_start.view()
    no_uv: NDArray[np.bool_] = np.ones(kk, dtype=bool)
    if len(col) >= model.count(_FACE):
        no_uv = np.asarray((np.take(col, faces) < 0).reshape(kk, nf).all(axis=1))
    ok = struct_ok & geom_ok & no_uv
    if positions is not None:
        ok &= trs(M)[3]
    if not ok.any():
        return None
    ref = eff[np.flatnonzero(ok)[0]]
    ok &= (eff == ref).all(axis=1)
    mats_used = [model.materials[i] for i in np.unique(ref[ref >= 0]).tolist()]
    if any(mt.texture is not None for mt in mats_used):
        return None  # textured faces get texture coordinates per copy: no instances
    out = np.zeros(k, dtype=bool)
    out[gi[ok]] = True
    # the bounds of the good copies: those of the images of the prototype's distinct
    # points (computed as the copies' corners were, so they are the same numbers)
    H = np.unique(P, axis=0)
    fr = np.ascontiguousarray(frames[ok]).reshape(-1)
    blo, bhi = _core.placed_bounds(np.ascontiguousarray(H).reshape(-1), fr)
    lo, hi = np.array(blo), np.array(bhi)
    return out, pf, ref.astype(np.int64), lo, hi, M[ok]


def _identities(n: int) -> NDArray[np.float64]:
    """``(n, 4, 4)`` identity matrices (``np.eye(4)`` repeated, written without a
    broadcast copy)."""
    out = np.zeros((n, 16))
    out[:, ::5] = 1.0  # the diagonal of each row-major 4 x 4 (a strided write)
    return out.reshape(n, 4, 4)


def _frames(M: NDArray[np.float64]) -> NDArray[np.float64]:
    """``(k, 12)``: each matrix's frame (its translation, then the images of x, y, z)."""
    frames = np.empty((len(M), 4, 3))
    frames[:, 0] = M[:, :3, 3]
    frames[:, 1:] = M[:, :3, :3].transpose(0, 2, 1)
    return frames.reshape(len(M), 12)


def _copy_faces(
    model: Model, ctypes: NDArray[np.int8], cidx: NDArray[np.int64], nf: int
) -> tuple[NDArray[np.bool_], NDArray[np.int64]]:
    """Which copies ``(k,)`` have ``nf`` faces, and the faces of those, copy after copy
    (shells and faces read straight from the model's CSR arrays)."""
    k = len(cidx)
    if k and (ctypes == _SHELL).all():
        off = model.s_foff.view()
        good = off[cidx + 1] - off[cidx] == nf
        rows = cidx if good.all() else cidx[good]
        faces, _o = csr_gather(off, model.s_f.view(), rows)
        return good, faces
    if k and (ctypes == _FACE).all():
        good = np.full(k, nf == 1)
        return good, cidx if nf == 1 else cidx[:0]
    faces, owner = expand(model, ctypes, cidx, _FACE)
    good = np.bincount(owner, minlength=k) == nf
    return good, faces if good.all() else faces[good[owner]]


def _fitted(
    model: Model,
    faces: NDArray[np.int64],
    nf: int,
    good: NDArray[np.bool_],
    P: NDArray[np.float64],
    pring_len: NDArray[np.int64],
    pring_face: NDArray[np.int64],
    cmat: NDArray[np.float64],
    positions: NDArray[np.float64],
) -> tuple[Any, ...] | None:
    """:func:`_check`'s copies with their matrices fitted to ``positions``: the faces,
    count and positions of the copies with the prototype's ring and corner counts, their
    fitted matrices and frames, whether their rings match and their corner errors."""
    C, R = len(P), len(pring_len)
    # ring and corner counts per copy must match before the arrays can be compared
    verts, ring_len, ring_face, _n = face_corners(model, faces)
    copy_of_ring = ring_face // nf
    kk = int(good.sum())
    rings = np.bincount(copy_of_ring, minlength=kk)
    corners = np.bincount(copy_of_ring, weights=ring_len, minlength=kk)
    same = (rings == R) & (corners == C)
    if not same.all():
        good[good] = same  # the good copies narrowed to those with the same counts
        if not good.any():
            return None
        keep_f = np.repeat(same, nf)
        faces = faces[keep_f]
        verts, ring_len, ring_face, _n = face_corners(model, faces)
        kk = int(good.sum())
    gi = np.flatnonzero(good)
    rl = ring_len.reshape(kk, R)
    rf = (ring_face % nf).reshape(kk, R)
    struct_ok = (rl == pring_len).all(axis=1) & (rf == pring_face).all(axis=1)
    M = cmat[gi].copy()
    vk = verts.reshape(kk, C)
    if len(verts) and int(verts.max()) >= len(positions):
        return None
    # fit each copy's affine map to its positions
    A = np.column_stack([P, np.ones(C)])
    pinv = np.linalg.pinv(A)  # (4, C)
    for a in range(0, kk, _CHUNK):
        b = min(a + _CHUNK, kk)
        X = np.matmul(pinv[None], positions[vk[a:b]])  # (b - a, 4, 3)
        M[a:b, :3, :3] = X[:, :3, :].transpose(0, 2, 1)
        M[a:b, :3, 3] = X[:, 3, :]
        M[a:b, 3] = [0.0, 0.0, 0.0, 1.0]
    frames = _frames(M)
    # per copy the largest |corner - placed prototype point| (one pass, no temporaries)
    err = _core.copy_errors(
        np.ascontiguousarray(P).reshape(-1), frames.reshape(-1),
        np.ascontiguousarray(vk).reshape(-1),
        np.ascontiguousarray(positions, dtype=np.float64).reshape(-1),
    )  # fmt: skip
    return faces, kk, gi, M, frames, struct_ok, err


def _uv_start(model: Model, faces: NDArray[np.int64]) -> NDArray[np.int64]:
    col = model.uv_start.view()
    if len(col) < model.count(_FACE):
        return np.full(len(faces), -1, dtype=np.int64)
    return np.asarray(col[faces], dtype=np.int64)
