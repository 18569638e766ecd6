"""The writer's geometry encoding in bulk: CityJSON ``boundaries`` and semantic ``values``
of every object as JSON texts, from flat arrays (no Python loop per face or ring).

The faces to write come object after object, shell after shell (see
:func:`pgcad.io.cityjson.objects.collect_faces`); the rings kept after quantization and
the vertex id of each kept corner are flat arrays. Each geometry kind is one call of
:func:`pgcad._core.json_int_lists` with the CSR offsets of its nesting levels
(rings -> surfaces -> shells -> solids -> geometry). Faces without a ring left
(collapsed) are left out, and so are shells and solids left empty, exactly as the
nested-list code did.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad._arrays import unique_first
from pgcad.io.cityjson.common import dumps

#: Geometry kinds by nesting depth (surfaces, shells of surfaces, solids of shells).
_KINDS = {"MultiSurface": 0, "CompositeSurface": 0, "Solid": 1, "MultiSolid": 2}


@dataclass
class Texts:
    """JSON texts of objects in one buffer: object ``k``'s text is piece ``codes[k]`` of
    ``blob`` (cut at the CSR ``offsets``), none when the code is -1. Pieces may be
    shared (a table of distinct texts).

    Examples
    --------
    >>> t = Texts(b"[1][2,3]", np.array([0, 3, 8]), np.array([1, -1, 0]))
    >>> t.tolist()
    [b'[2,3]', None, b'[1]']
    """

    blob: bytes | NDArray[np.uint8]  # bytes, or a uint8 array (a kernel's buffer)
    offsets: NDArray[np.int64]  # (pieces + 1,)
    codes: NDArray[np.int64]  # (objects,)

    def tolist(self) -> list[bytes | None]:
        """The text of every object (None: none)."""
        b = self.blob if isinstance(self.blob, bytes) else self.blob.tobytes()
        o = self.offsets.tolist()
        return [None if c < 0 else b[o[c] : o[c + 1]] for c in self.codes.tolist()]

    @staticmethod
    def table(texts: list[bytes], codes: NDArray[np.int64]) -> Texts:
        """Texts picked from the list ``texts`` by ``codes`` (-1: none).

        Examples
        --------
        >>> Texts.table([b"a", b"bc"], np.array([1, 1, -1])).tolist()
        [b'bc', b'bc', None]
        """
        off = np.zeros(len(texts) + 1, dtype=np.int64)
        np.cumsum([len(t) for t in texts], out=off[1:])
        return Texts(b"".join(texts), off, np.asarray(codes, dtype=np.int64))


@dataclass
class Layout:
    """Where each face sits: its segment (shell, or the surfaces of a surface geometry),
    the segment's solid and the solid's object (see :func:`layout`).

    Examples
    --------
    >>> lay = layout([("Solid", [[2]]), None, ("MultiSurface", [[1]])])
    >>> lay.obj_kind.tolist(), lay.face_obj.tolist(), lay.obj_start.tolist()
    ([1, -1, 0], [0, 0, 2], [0, 2, 2, 3])
    """

    obj_kind: NDArray[np.int64]  # (objects,) nesting depth, -1 without geometry
    face_seg: NDArray[np.int64]  # (faces,)
    seg_solid: NDArray[np.int64]  # (segments,)
    solid_obj: NDArray[np.int64]  # (solids,)
    face_obj: NDArray[np.int64]  # (faces,)
    obj_start: NDArray[np.int64]  # (objects + 1,) face offsets per object


def layout(geo: list[tuple[str, list[list[int]]] | None]) -> Layout:
    """The :class:`Layout` of the per-object ``(kind, faces per shell per solid)`` list
    (None: an object without geometry).

    Examples
    --------
    >>> layout([("MultiSolid", [[1], [1, 1]])]).seg_solid.tolist()
    [0, 1, 1]
    """
    kinds = np.full(len(geo), -1, dtype=np.int64)
    seg_nf: list[int] = []
    seg_solid: list[int] = []
    solid_obj: list[int] = []
    for oi, g in enumerate(geo):
        if g is None:
            continue
        kinds[oi] = _KINDS[g[0]]
        for solid in g[1]:
            seg_solid.extend([len(solid_obj)] * len(solid))
            solid_obj.append(oi)
            seg_nf.extend(solid)
    nf = np.asarray(seg_nf, dtype=np.int64)
    ss = np.asarray(seg_solid, dtype=np.int64)
    so = np.asarray(solid_obj, dtype=np.int64)
    face_seg = np.repeat(np.arange(len(nf)), nf)
    face_obj = so[ss[face_seg]] if len(face_seg) else np.zeros(0, np.int64)
    counts = np.bincount(face_obj, minlength=len(geo))
    return Layout(kinds, face_seg, ss, so, face_obj, np.concatenate([[0], np.cumsum(counts)]))


def solid_layout(counts: NDArray[np.int64]) -> Layout:
    """The :class:`Layout` of objects that are each a ``Solid`` of one shell of
    ``counts`` faces ``(objects,)`` (:func:`layout` of ``[("Solid", [[c]]), ...]``).

    Examples
    --------
    >>> lay = solid_layout(np.array([2, 1]))
    >>> lay.obj_kind.tolist(), lay.face_obj.tolist(), lay.obj_start.tolist()
    ([1, 1], [0, 0, 1], [0, 2, 3])
    """
    n = len(counts)
    ids = np.arange(n, dtype=np.int64)
    face_obj = np.repeat(ids, counts)
    start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(counts, out=start[1:])
    return Layout(np.ones(n, dtype=np.int64), face_obj, ids, ids.copy(), face_obj, start)


def _offsets(counts: NDArray[np.int64]) -> NDArray[np.int64]:
    return np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)


def encode(
    lay: Layout,
    ring_face: NDArray[np.int64],
    ring_len: NDArray[np.int64],
    vids: NDArray[np.int64],
    face_values: NDArray[np.int64] | None = None,
) -> tuple[list[bytes | None], NDArray[np.bool_]]:
    """JSON ``boundaries`` of every object (None: no geometry or nothing left), and
    whether each face is written: :func:`encode_texts` as a list.

    Examples
    --------
    >>> lay = layout([("Solid", [[2]]), ("MultiSurface", [[1]])])
    >>> ring_face, ring_len = np.array([0, 1, 2]), np.array([3, 3, 3])
    >>> texts, present = encode(lay, ring_face, ring_len, np.arange(9) % 4)
    >>> texts
    [b'[[[[0,1,2]],[[3,0,1]]]]', b'[[[2,3,0]]]']
    """
    texts, present = encode_texts(lay, ring_face, ring_len, vids, face_values)
    return texts.tolist(), present


def encode_texts(
    lay: Layout,
    ring_face: NDArray[np.int64],
    ring_len: NDArray[np.int64],
    vids: NDArray[np.int64],
    face_values: NDArray[np.int64] | None = None,
) -> tuple[Texts, NDArray[np.bool_]]:
    """JSON ``boundaries`` of every object in one buffer (code -1: no geometry or
    nothing left), and whether each face is written.

    Parameters
    ----------
    lay : Layout
    ring_face, ring_len : (r,) int
        The face and corner count of every kept ring, rings in face order.
    vids : (sum(ring_len),) int
        The vertex id of every kept corner.
    face_values : (faces,) int, optional
        Instead of boundaries, nest one value per face (semantic surface index, -1 for
        ``null``) the same way (the geometry's ``semantics.values``).

    Returns
    -------
    texts : Texts
        One code per object.
    present : (faces,) bool

    Examples
    --------
    >>> lay = layout([("Solid", [[2]]), ("MultiSurface", [[1]])])
    >>> ring_face, ring_len = np.array([0, 1, 2]), np.array([3, 3, 3])
    >>> texts, present = encode_texts(lay, ring_face, ring_len, np.arange(9), np.array([0, -1, 0]))
    >>> bytes(texts.blob), texts.codes.tolist()
    (b'[0][[0,null]]', [1, 0])
    """
    n_obj, n_face = len(lay.obj_kind), len(lay.face_seg)
    n_seg, n_solid = len(lay.seg_solid), len(lay.solid_obj)
    face_rings = np.bincount(ring_face, minlength=n_face)
    present = face_rings > 0
    seg_n = np.bincount(lay.face_seg[present], minlength=n_seg)
    seg_kept = seg_n > 0
    solid_n = np.bincount(lay.seg_solid[seg_kept], minlength=n_solid)
    solid_kept = solid_n > 0
    seg_obj = lay.solid_obj[lay.seg_solid] if n_seg else np.zeros(0, np.int64)
    codes = np.full(n_obj, -1, dtype=np.int64)
    blobs: list[Any] = []  # uint8 arrays
    starts: list[NDArray[np.int64]] = []
    n_text, n_byte = 0, 0
    face_kind = lay.obj_kind[lay.face_obj] if n_face else np.zeros(0, np.int64)
    # one kind for all objects (e.g. all Solids): no selection of faces, rings, corners
    uniform = bool(n_obj) and bool((lay.obj_kind == lay.obj_kind[0]).all())
    ring_kind = face_kind[ring_face] if not uniform else face_kind[:0]
    corner_kind = np.repeat(ring_kind, ring_len) if not uniform else ring_kind
    for depth in (0, 1, 2):
        objs = np.flatnonzero(lay.obj_kind == depth)
        if not len(objs):
            continue
        in_obj = lay.obj_kind == depth
        pf = present & (face_kind == depth) if not uniform else present
        levels: list[NDArray[np.int64]] = []
        if face_values is None:
            if uniform:
                values, rl = vids, ring_len
            else:
                values, rl = vids[corner_kind == depth], ring_len[ring_kind == depth]
            levels += [_offsets(rl), _offsets(face_rings[pf])]
        else:
            values = face_values[pf]
        if depth == 0:
            levels.append(_offsets(np.bincount(lay.face_obj[pf], minlength=n_obj)[in_obj]))
        else:
            sk = seg_kept & in_obj[seg_obj]
            levels.append(_offsets(seg_n[sk]))
            if depth == 1:
                levels.append(_offsets(np.bincount(seg_obj[sk], minlength=n_obj)[in_obj]))
            else:
                ok = solid_kept & in_obj[lay.solid_obj]
                levels.append(_offsets(solid_n[ok]))
                levels.append(_offsets(np.bincount(lay.solid_obj[ok], minlength=n_obj)[in_obj]))
        blob, off = _core.json_int_lists_csr(values.astype(np.int64), levels)
        empty = (off[1:] - off[:-1]) == 2  # b"[]": nothing left
        codes[objs] = np.where(empty, -1, n_text + np.arange(len(objs)))
        blobs.append(blob)
        starts.append(off[:-1] + n_byte)
        n_text, n_byte = n_text + len(objs), n_byte + len(blob)
    offsets = np.concatenate([*starts, [n_byte]]).astype(np.int64)
    whole = blobs[0] if len(blobs) == 1 else np.frombuffer(b"".join(blobs), dtype=np.uint8)
    return Texts(whole, offsets, codes), present


def semantic_indices(
    lay: Layout, codes: NDArray[np.int64], names: list[str]
) -> tuple[NDArray[np.int64], Texts]:
    """Per face, the index of its semantic type in its object's ``surfaces`` (types in
    order of first appearance among the object's faces; -1: none), and per object the
    JSON of its ``surfaces`` list (code -1 when it has none; objects with the same
    types in the same order share one text).

    ``codes`` (faces,) index ``names`` (-1: no semantic type).

    Examples
    --------
    >>> lay = layout([("Solid", [[3]]), ("Solid", [[1]])])
    >>> idx, surfaces = semantic_indices(lay, np.array([1, 0, 1, -1]), ["Roof", "Wall"])
    >>> idx.tolist(), surfaces.tolist()
    ([0, 1, 0, -1], [b'[{"type":"Wall"},{"type":"Roof"}]', None])
    """
    n_obj = len(lay.obj_kind)
    out = np.full(len(codes), -1, dtype=np.int64)
    obj_code = np.full(n_obj, -1, dtype=np.int64)
    has = codes >= 0
    if not has.any():
        return out, Texts(b"", np.zeros(1, np.int64), obj_code)
    t = len(names)
    key = lay.face_obj[has] * t + codes[has]
    firsts = key[unique_first(key, n_obj * t)]  # (object, type) pairs, objects ascending
    fo = firsts // t
    rank = np.arange(len(firsts)) - np.searchsorted(fo, fo, side="left")
    srt = np.argsort(firsts)
    out[has] = rank[srt][np.searchsorted(firsts[srt], key)]
    # each object's sequence of types, one row each, and the distinct sequences (one
    # int key per sequence in base t + 1 when it fits 62 bits)
    new_obj = np.r_[True, fo[1:] != fo[:-1]]
    starts = np.flatnonzero(new_obj)
    group = np.cumsum(new_obj) - 1
    width = int(rank.max()) + 1
    seqs = np.full((len(starts), width), -1, dtype=np.int64)
    seqs[group, rank] = firsts % t
    if width * np.log2(t + 1) < 62:
        keys = (seqs + 1) @ ((t + 1) ** np.arange(width, dtype=np.int64))
        _u, first, inv = np.unique(keys, return_index=True, return_inverse=True)
        combos = seqs[first]
    else:
        combos, inv = np.unique(seqs, axis=0, return_inverse=True)
    texts = [dumps([{"type": names[c]} for c in row if c >= 0], None) for row in combos.tolist()]
    obj_code[fo[starts]] = inv.reshape(-1)
    return out, Texts.table(texts, obj_code)


def local_ids(
    feature: NDArray[np.int64], vids: NDArray[np.int64], n_vertices: int
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Vertex ids renumbered per feature (CityJSONSeq: every feature has its own
    vertices): ``(local, feature_vertex_offsets, feature_vertices)``.

    ``feature`` and ``vids`` are per corner; each feature's vertices are numbered in
    the order of their global ids; ``feature_vertices`` are the global ids of the
    features' vertices, feature after feature (``feature_vertex_offsets`` CSR, one entry
    more than features).

    Examples
    --------
    >>> local, off, glob = local_ids(np.array([0, 0, 1, 1]), np.array([5, 2, 5, 7]), 8)
    >>> local.tolist(), off.tolist(), glob.tolist()
    ([1, 0, 0, 1], [0, 2, 4], [2, 5, 5, 7])
    """
    n_feat = int(feature.max()) + 1 if len(feature) else 0
    feature = np.asarray(feature, dtype=np.int64)
    vids = np.asarray(vids, dtype=np.int64)
    # corners feature after feature (they usually come so), then one pass per feature
    # in Rust (a global sort of (feature, vertex) keys costs more)
    order = None if np.all(feature[1:] >= feature[:-1]) else np.argsort(feature, kind="stable")
    if order is not None:
        feature, vids = feature[order], vids[order]
    offsets = np.zeros(n_feat + 1, dtype=np.int64)
    np.cumsum(np.bincount(feature, minlength=n_feat), out=offsets[1:])
    local, off, glob = _core.local_ids(offsets, vids, n_vertices)
    if order is not None:
        back = np.empty_like(local)
        back[order] = local
        local = back
    return local, off, glob


def vertex_texts(q: NDArray[np.int64], offsets: NDArray[np.int64], n_features: int) -> list[Any]:
    """JSON ``vertices`` of each feature: rows of ``q`` (n, 3) grouped by ``offsets``
    (features without vertices get ``[]``).

    Examples
    --------
    >>> vertex_texts(np.array([[1, 2, 3], [4, 5, 6]]), np.array([0, 2, 2]), 2)
    [b'[[1,2,3],[4,5,6]]', b'[]']
    """
    return vertex_column(q, offsets, n_features).tolist()


def vertex_column(q: NDArray[np.int64], offsets: NDArray[np.int64], n_features: int) -> Texts:
    """:func:`vertex_texts` in one buffer (feature ``k``: piece ``k``).

    Examples
    --------
    >>> t = vertex_column(np.array([[1, 2, 3]]), np.array([0, 0, 1]), 2)
    >>> bytes(t.blob), t.codes.tolist()
    (b'[][[1,2,3]]', [0, 1])
    """
    off = np.asarray(offsets, dtype=np.int64)
    if len(off) < n_features + 1:
        off = np.concatenate([off, np.full(n_features + 1 - len(off), off[-1] if len(off) else 0)])
    blob, toff = _core.json_int_lists_csr(
        np.ascontiguousarray(q, dtype=np.int64).reshape(-1),
        [np.arange(0, 3 * len(q) + 1, 3, dtype=np.int64), off],
    )
    return Texts(blob, toff, np.arange(len(toff) - 1, dtype=np.int64))
