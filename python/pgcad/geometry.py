"""Vectorized geometry over the model's CSR arrays: areas, normals, centroids, frames.

Every function takes a model and an array of shape indices and returns one row per index.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import csr_gather, hash_columns, unique_first
from pgcad.errors import GeometryError
from pgcad.shell_edges import SMALL_FACES, components_small, shell_closed_small

if TYPE_CHECKING:
    from pgcad.model import Model

__all__ = [
    "cross",
    "face_components",
    "face_corners",
    "face_geometry",
    "face_plane_coords",
    "face_scope",
    "normalize",
    "orientation_flips",
    "packed_rows",
    "polygon_geometry",
    "quantized_ids",
    "shell_defect",
    "shell_volumes",
    "shells_closed",
    "unique_rows",
    "ring_next",
]


def cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise cross product of two ``(n, 3)`` arrays (faster than ``np.cross``).

    Examples
    --------
    >>> cross(np.array([[1.0, 0, 0], [0, 1, 0]]), np.array([[0.0, 1, 0], [0, 1, 0]]))  # (n, 3)
    array([[0., 0., 1.],
           [0., 0., 0.]])
    """
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def normalize(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit vectors of ``(n, 3)`` rows; zero rows stay zero.

    Examples
    --------
    >>> normalize(np.array([[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]]))  # (n, 3) float64
    array([[0.6, 0.8, 0. ],
           [0. , 0. , 0. ]])
    """
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, v / np.where(n > 0, n, 1), 0.0)


def ring_next(lengths: NDArray[np.int64]) -> NDArray[np.int64]:
    """For flat ring corners, the position of the next corner of the same ring.

    Examples
    --------
    >>> ring_next(np.array([3, 2])).tolist()
    [1, 2, 0, 4, 3]
    """
    total = int(lengths.sum())
    nxt = np.arange(1, total + 1, dtype=np.int64)
    ends = np.cumsum(lengths)
    nonempty = lengths > 0
    nxt[ends[nonempty] - 1] = (ends - lengths)[nonempty]
    return nxt


def face_corners(
    model: Model, faces: NDArray[np.int64]
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """The ring corners of faces, flattened.

    Returns
    -------
    verts : (c,) int64
        Vertex index of each corner, ring by ring (outer ring first).
    ring_lengths : (r,) int64
        Corners per ring.
    ring_face : (r,) int64
        Position in ``faces`` of each ring's face.
    ring_number : (r,) int64
        0 for an outer ring, k for the k-th hole.

    Examples
    --------
    >>> import pgcad
    >>> sq = [pgcad.Vertex(0, 0), pgcad.Vertex(2, 0), pgcad.Vertex(2, 2), pgcad.Vertex(0, 2)]
    >>> f = pgcad.Face(pgcad.Wire(sq, closed=True))
    >>> verts, ring_lengths, ring_face, ring_number = face_corners(f.model, np.array([f.index]))
    >>> verts.tolist() == [v.index for v in sq], ring_lengths.tolist(), ring_number.tolist()
    (True, [4], [0])
    """
    from pgcad import _core  # faces -> wires -> vertices in one pass

    return _core.face_rings(
        model.f_woff.view(),
        model.f_w.view(),
        model.w_voff.view(),
        model.w_v.view(),
        np.asarray(faces, dtype=np.int64),
    )


def face_geometry(
    model: Model, faces: NDArray[np.int64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Unit normals ``(n, 3)``, areas ``(n,)`` (holes subtracted) and centroids ``(n, 3)``.

    The normal follows the right-hand rule of the outer ring's order; hole rings
    are expected to run the other way (``Face`` normalises them).

    Examples
    --------
    >>> import pgcad
    >>> sq = [pgcad.Vertex(0, 0), pgcad.Vertex(2, 0), pgcad.Vertex(2, 2), pgcad.Vertex(0, 2)]
    >>> f = pgcad.Face(pgcad.Wire(sq, closed=True))
    >>> normals, areas, centroids = face_geometry(f.model, np.array([f.index]))
    >>> normals.tolist(), areas.tolist(), centroids.tolist()  # (n, 3), (n,), (n, 3)
    ([[0.0, 0.0, 1.0]], [4.0], [[1.0, 1.0, 0.0]])
    """
    n = len(faces)
    if n == 0:
        return np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3))
    verts, ring_len, ring_face, _ring_no = face_corners(model, faces)
    return polygon_geometry(model.pos.view(), verts, ring_len, ring_face, n)


def wire_geometry(
    model: Model, wire_lengths: NDArray[np.int64], wires: NDArray[np.int64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """:func:`face_geometry` of faces not stored yet, given as their stored wires.

    ``wire_lengths (n,)`` wires per face and ``wires (w,)`` the wire indices, face by face
    (outer wire first), exactly what :meth:`pgcad.Model.add_faces` takes.

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [2, 0, 0], [2, 1, 0]], [3], [1])
    >>> m, i = f.model, f.first.index
    >>> nrm, area, cen = wire_geometry(m, np.array([1]), m.f_w.view()[m.f_woff.view()[i]][None])
    >>> nrm.tolist(), area.tolist()
    ([[0.0, 0.0, 1.0]], [1.0])
    """
    wire_lengths = np.asarray(wire_lengths, dtype=np.int64)
    wires = np.asarray(wires, dtype=np.int64)
    n = len(wire_lengths)
    if n == 0:
        return np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3))
    woff = model.w_voff.view()
    verts, _ = csr_gather(woff, model.w_v.view(), wires)
    ring_face = np.repeat(np.arange(n), wire_lengths)
    return polygon_geometry(model.pos.view(), verts, woff[wires + 1] - woff[wires], ring_face, n)


def polygon_geometry(
    pos: NDArray[np.float64],
    corners: NDArray[np.int64],
    ring_len: NDArray[np.int64],
    ring_face: NDArray[np.int64],
    n: int,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """:func:`face_geometry` of polygons given as rings of points (one Rust pass).

    ``pos (p, 3)`` points, ``corners (c,)`` point of each ring corner, ``ring_len (r,)``,
    ``ring_face (r,)`` the polygon (``0..n``) of each ring, rings of a polygon contiguous
    and outer ring first.

    Examples
    --------
    >>> pos = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]], float)
    >>> nrm, area, cen = polygon_geometry(pos, np.arange(4), np.array([4]), np.array([0]), 1)
    >>> nrm.tolist(), area.tolist(), cen.tolist()
    ([[0.0, 0.0, 1.0]], [2.0], [[1.0, 0.5, 0.0]])
    """
    from pgcad import _core

    ring_off = np.zeros(len(ring_len) + 1, dtype=np.int64)
    np.cumsum(ring_len, out=ring_off[1:])
    face_rings = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(ring_face, minlength=n), out=face_rings[1:])
    nrm, area, cen = _core.polygon_geometry(
        np.ascontiguousarray(pos, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(corners, dtype=np.int64),
        ring_off,
        face_rings,
    )
    return nrm.reshape(n, 3), area, cen.reshape(n, 3)


def face_plane_coords(
    model: Model, faces: NDArray[np.int64]
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """Every corner of ``faces`` in its face's scope frame (see :func:`face_scope`).

    Returns
    -------
    corner_face : (c,) int64
        Position in ``faces`` of each corner (corners in :func:`face_corners` order).
    starts : (n,) int64
        First corner of each face.
    uv : (c, 2) float64
        Corner coordinates along the scope's x and y axes, from its origin (so the face
        spans ``[0, size]`` on each axis).
    frame : (n, 4, 3) float64
        Per face: the scope origin, then the unit x, y, z axes.

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[1, 1, 0], [4, 1, 0], [4, 3, 0]], [3], [1])
    >>> cf, st, uv, fr = face_plane_coords(f.model, f.indices)
    >>> uv.tolist(), fr[0, 0].tolist()
    ([[0.0, 0.0], [3.0, 0.0], [3.0, 2.0]], [1.0, 1.0, 0.0])
    """
    from pgcad import _core  # faces -> rings -> corners -> frames, one Rust pass

    uv, frames, starts, corner_face = _core.face_planes(
        model.f_woff.view(),
        model.f_w.view(),
        model.w_voff.view(),
        model.w_v.view(),
        np.ascontiguousarray(model.pos.view()).reshape(-1),
        np.ascontiguousarray(model.f_normal.view()).reshape(-1),
        np.asarray(faces, dtype=np.int64),
    )
    return corner_face, starts, uv.reshape(-1, 2), frames.reshape(-1, 4, 3)


def face_scope(
    model: Model, faces: NDArray[np.int64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Scope of faces: ``origin (n, 3)``, unit ``axes (n, 3, 3)`` (rows x, y, z), ``size (n, 3)``.

    Vectorized over all faces: x runs along the first edge of the outer ring, z is the
    face normal, and the origin is the lower-left corner of the bounding rectangle.

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[1, 1, 0], [4, 1, 0], [4, 3, 0]], [3], [1])
    >>> o, ax, size = face_scope(f.model, f.indices)
    >>> o.tolist(), size.tolist()
    ([[1.0, 1.0, 0.0]], [[3.0, 2.0, 0.0]])
    """
    n = len(faces)
    _cf, starts, uv, frame = face_plane_coords(model, faces)
    size = np.zeros((n, 3))
    if len(uv):
        size[:, 0] = np.maximum.reduceat(uv[:, 0], starts)
        size[:, 1] = np.maximum.reduceat(uv[:, 1], starts)
    return frame[:, 0], frame[:, 1:], size


def shell_volumes(model: Model, shells: NDArray[np.int64]) -> NDArray[np.float64]:
    """Signed enclosed volume per shell ``(n,)``: positive for outward-oriented closed shells.

    Uses the divergence theorem on planar faces: ``V = sum(A_f * (n_f . c_f)) / 3``.

    Examples
    --------
    >>> import pgcad
    >>> sq = [pgcad.Vertex(0, 0), pgcad.Vertex(2, 0), pgcad.Vertex(2, 2), pgcad.Vertex(0, 2)]
    >>> out = pgcad.FaceExtrusion("E", [pgcad.Face(pgcad.Wire(sq, closed=True))]).set_value(3.0)
    >>> shell = out.apply().of_type(pgcad.ShapeType.SHELL).first
    >>> shell_volumes(shell.model, np.array([shell.index]))  # (n,) float64
    array([12.])
    """
    faces, owner = csr_gather(model.s_foff.view(), model.s_f.view(), shells)
    n = model.f_normal.view()[faces]
    c = model.f_centroid.view()[faces]
    a = model.f_area.view()[faces]
    w = a * np.einsum("ij,ij->i", n, c) / 3.0
    return np.asarray(np.bincount(owner, weights=w, minlength=len(shells)), dtype=np.float64)


def unique_rows(
    a: NDArray[np.int64],
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Distinct rows of an ``(n, k)`` integer array, without ``np.unique(axis=0)``'s slow
    row comparison: a lexicographic sort of the columns.

    Returns
    -------
    first : (u,) int64
        Position of one occurrence of each distinct row (rows in sorted order).
    inverse : (n,) int64
        Distinct-row id of every row.
    counts : (u,) int64
        Occurrences of every distinct row.

    Examples
    --------
    >>> f, inv, c = unique_rows(np.array([[1, 2], [0, 5], [1, 2]]))
    >>> inv.tolist(), c.tolist()
    ([1, 0, 1], [1, 2])
    """
    n = len(a)
    if n == 0:
        e = np.zeros(0, dtype=np.int64)
        return e, e, e
    new = np.ones(n, dtype=bool)
    key = packed_rows(a)
    if key is not None:
        # one int64 per row, ordered like the rows: one sort instead of one per column
        order = np.argsort(key, kind="stable")
        sk = key[order]
        new[1:] = sk[1:] != sk[:-1]
    else:
        order = np.lexsort(a.T[::-1])
        s = a[order]
        new[1:] = (s[1:] != s[:-1]).any(axis=1)
    group = np.cumsum(new) - 1
    inverse = np.empty(n, dtype=np.int64)
    inverse[order] = group
    starts = np.flatnonzero(new)
    counts = np.diff(np.append(starts, n))
    return order[starts], inverse, counts


def packed_rows(a: NDArray[np.int64]) -> NDArray[np.int64] | None:
    """The rows of ``a`` as one int64 each (mixed radix, first column most significant),
    or None when the columns' ranges do not fit in 62 bits. Sorting the keys sorts the
    rows lexicographically.

    Examples
    --------
    >>> packed_rows(np.array([[2, 7], [0, 5], [2, 5]])).tolist()
    [8, 0, 6]
    """
    a = np.asarray(a)
    if a.ndim != 2 or a.dtype.kind not in "iu":
        return None
    lo = a.min(axis=0)
    spans = [int(h) - int(m) + 1 for m, h in zip(lo.tolist(), a.max(axis=0).tolist(), strict=True)]
    total = 1
    for s_ in spans:
        total *= s_
    if total >= 2**62:
        return None
    key = np.zeros(len(a), dtype=np.int64)
    mult = 1
    for j in range(a.shape[1] - 1, -1, -1):
        key += (a[:, j].astype(np.int64) - int(lo[j])) * mult
        mult *= spans[j]
    return key


def quantized_ids(points: NDArray[np.float64], rel_tol: float = 1e-9) -> NDArray[np.int64]:
    """Ids that are equal for points coinciding within ``rel_tol`` of the extent.

    Examples
    --------
    >>> quantized_ids(np.array([[0.0, 0, 0], [1e-12, 0, 0], [1.0, 0, 0]])).tolist()  # (n,) int64
    [0, 0, 1]
    """
    if len(points) == 0:
        return np.zeros(0, dtype=np.int64)
    scale = max(float(np.abs(points).max()), 1.0)
    q = np.round(points / (scale * rel_tol)).astype(np.int64)
    if packed_rows(q) is not None or q.ndim != 2:
        return unique_rows(q)[1]
    # Too wide to pack: hash each row to one int64 (one sort), then check that every
    # hash class holds one distinct row; a collision (never seen) takes the exact path.
    h = hash_columns(list(q.T))
    _u, first, inv = np.unique(h, return_index=True, return_inverse=True)
    inv = inv.reshape(-1)
    if not (q == q[first[inv]]).all():
        return unique_rows(q)[1]
    return inv.astype(np.int64)


def shells_closed(model: Model, shells: NDArray[np.int64]) -> NDArray[np.bool_]:
    """Whether each shell is watertight and consistently oriented: every edge (matched by
    end positions) used exactly twice, once in each direction.

    Known answers come from ``model.s_closed`` (shells never change); the others are
    computed and remembered there.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, FaceExtrusion, ShapeType, Vertex, Wire
    >>> f = Face(Wire([Vertex(0, 0), Vertex(1, 0), Vertex(0, 1)], closed=True))
    >>> box = FaceExtrusion("E", [f]).set_value(1.0).apply().of_type(ShapeType.SHELL)
    >>> open_shell = pgcad.Shell(list(box.first.faces)[:-1])
    >>> shells_closed(f.model, np.array([box.first.index, open_shell.index])).tolist()
    [True, False]
    """
    shells = np.asarray(shells, dtype=np.int64)
    flags = model.s_closed.view()[shells]
    todo = np.flatnonzero(flags == 0)
    out = flags == 1
    if len(todo):
        got = _shells_closed(model, shells[todo])
        out[todo] = got
        model.s_closed.writable()[shells[todo]] = np.where(got, 1, 2)
    return out


def _shells_closed(model: Model, shells: NDArray[np.int64]) -> NDArray[np.bool_]:
    if len(shells) == 1:
        a, b = model.s_foff.item(int(shells[0])), model.s_foff.item(int(shells[0]) + 1)
        if b - a <= SMALL_FACES:  # one small shell: no numpy on tiny arrays
            return np.array([shell_closed_small(model, model.s_f.items(a, b))])
    faces, owner = csr_gather(model.s_foff.view(), model.s_f.view(), shells)
    if len(faces) == 0:
        return np.zeros(len(shells), dtype=bool)
    keys, sign, _face = _directed_edges(model, faces, owner)
    first, inv, counts = unique_rows(keys)
    # every edge used exactly twice, once in each direction
    turns = np.bincount(inv, weights=sign, minlength=len(first))
    bad_edge = (counts != 2) | (turns != 0)
    bad = np.zeros(len(shells), dtype=bool)
    bad[keys[first[bad_edge], 0]] = True
    return ~bad


def _directed_edges(
    model: Model, faces: NDArray[np.int64], group: NDArray[np.int64]
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Ring edges of ``faces`` matched by end positions: ``(group, lo, hi)`` keys
    ``(e, 3)``, direction ``+1`` (lo -> hi) or ``-1``, and the position in ``faces`` of
    each edge's face. Zero-length edges are left out."""
    verts, ring_len, ring_face, _ = face_corners(model, faces)
    ids = quantized_ids(model.pos.view()[verts])
    a, b = ids, ids[ring_next(ring_len)]
    corner_face = np.repeat(ring_face, ring_len)
    keep = a != b
    a, b, corner_face = a[keep], b[keep], corner_face[keep]
    keys = np.stack([group[corner_face], np.minimum(a, b), np.maximum(a, b)], axis=1)
    return keys, np.where(a < b, 1, -1), corner_face


def face_components(model: Model, faces: NDArray[np.int64]) -> NDArray[np.int64]:
    """Edge-connected components of a set of faces ``(k,)``: a component id per face,
    numbered from 0 in order of first appearance. Faces sharing an edge (matched by end
    positions) are connected.

    Examples
    --------
    >>> import pgcad.build
    >>> tri = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    >>> fs = pgcad.build.faces_from_rings(
    ...     np.array(tri + [[1, 0, 0], [1, 1, 0], [0, 1, 0]] + [[5, 5, 0], [6, 5, 0], [5, 6, 0]]),
    ...     [3, 3, 3], [1, 1, 1])
    >>> face_components(fs.model, fs.indices).tolist()
    [0, 0, 1]
    """
    k = len(faces)
    if k == 0:
        return np.zeros(0, dtype=np.int64)
    if k <= SMALL_FACES:  # a few faces (a Shell built by hand): no numpy on tiny arrays
        return np.array(components_small(model, np.asarray(faces).tolist()), dtype=np.int64)
    keys, _sign, face = _directed_edges(model, faces, np.zeros(len(faces), np.int64))
    _first, inv, _counts = unique_rows(keys)
    # faces of the same edge: link each to the smallest face of that edge
    low = np.full(int(inv.max()) + 1 if len(inv) else 0, k, dtype=np.int64)
    np.minimum.at(low, inv, face)
    a, b = face, low[inv]
    label = np.arange(k, dtype=np.int64)
    while True:
        old = label.copy()
        np.minimum.at(label, a, label[b])
        np.minimum.at(label, b, label[a])
        label = label[label]  # pointer jumping
        if (label == old).all():
            break
    _u, comp = np.unique(label, return_inverse=True)
    comp = comp.reshape(-1)
    firsts = unique_first(comp)
    rank = np.empty(len(firsts), dtype=np.int64)
    rank[comp[firsts]] = np.arange(len(firsts))
    return rank[comp]


def orientation_flips(model: Model, faces: NDArray[np.int64]) -> NDArray[np.bool_]:
    """Which faces ``(k,)`` to reverse so that every shared edge runs once each way
    (the first face keeps its orientation; faces must be edge-connected).

    Raises
    ------
    GeometryError
        The faces cannot be oriented consistently (an edge shared by more than two faces,
        or a one-sided surface), naming a face at fault.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.topology.face import reversed_face
    >>> sq = [pgcad.Vertex(0, 0), pgcad.Vertex(2, 0), pgcad.Vertex(2, 2), pgcad.Vertex(0, 2)]
    >>> out = pgcad.FaceExtrusion("E", [pgcad.Face(pgcad.Wire(sq, closed=True))]).set_value(3.0)
    >>> faces = out.apply().of_type(pgcad.ShapeType.SHELL).first.faces
    >>> idx = np.array([f.index for f in faces])
    >>> bool(orientation_flips(faces.model, idx).any())  # a closed box, oriented
    False
    >>> idx[1] = reversed_face(faces[1]).index  # one face turned inside out
    >>> orientation_flips(faces.model, idx).tolist()  # (k,) bool
    [False, True, False, False, False, False]
    """
    k = len(faces)
    keys, sign, face = _directed_edges(model, faces, np.zeros(k, np.int64))
    _first, inv, counts = unique_rows(keys)
    many = np.flatnonzero(counts > 2)
    if len(many):
        f = int(faces[face[np.flatnonzero(inv == many[0])[0]]])
        raise GeometryError(f"Face#{f} has an edge shared by {counts[many[0]]} faces")
    order = np.argsort(inv, kind="stable")
    pairs = inv[order]
    two = np.flatnonzero((counts == 2)[pairs])
    starts = two[::2]
    fa, fb = face[order[starts]], face[order[starts + 1]]
    same = sign[order[starts]] == sign[order[starts + 1]]  # needs a relative flip
    adj: list[list[tuple[int, bool]]] = [[] for _ in range(k)]
    for x, y, s_ in zip(fa.tolist(), fb.tolist(), same.tolist(), strict=True):
        adj[x].append((y, s_))
        adj[y].append((x, s_))
    flip: list[bool | None] = [None] * k
    for root in range(k):
        if flip[root] is not None:
            continue
        flip[root] = False
        stack = [root]
        while stack:
            x = stack.pop()
            for y, s_ in adj[x]:
                want = flip[x] ^ s_  # type: ignore[operator]
                if flip[y] is None:
                    flip[y] = want
                    stack.append(y)
                elif flip[y] != want:
                    raise GeometryError(
                        f"Face#{int(faces[y])} cannot be oriented consistently with its "
                        "neighbours (a one-sided surface)"
                    )
    return np.array(flip, dtype=bool)


def shell_defect(model: Model, shell: int) -> str | None:
    """Why a shell is not closed and consistently oriented (``None`` if it is): the first
    edge used by one face, by more than two, or twice in the same direction, with the
    faces that use it.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, FaceExtrusion, ShapeType, Vertex, Wire
    >>> f = Face(Wire([Vertex(0, 0), Vertex(1, 0), Vertex(0, 1)], closed=True))
    >>> box = FaceExtrusion("E", [f]).set_value(1.0).apply().of_type(ShapeType.SHELL).first
    >>> shell_defect(f.model, box.index) is None
    True
    """
    faces, _ = csr_gather(model.s_foff.view(), model.s_f.view(), np.array([shell]))
    if len(faces) == 0:
        return "it has no faces"
    keys, sign, face = _directed_edges(model, faces, np.zeros(len(faces), np.int64))
    first, inv, counts = unique_rows(keys)
    turns = np.bincount(inv, weights=sign, minlength=len(first))
    bad = np.flatnonzero((counts != 2) | (turns != 0))
    if not len(bad):
        return None
    e = int(bad[0])
    users = ", ".join(f"Face#{int(faces[i])}" for i in face[inv == e])
    if counts[e] == 1:
        return f"an edge is used by one face only ({users}): the shell is open"
    if counts[e] > 2:
        return f"an edge is shared by {counts[e]} faces ({users})"
    return (
        f"{users} run the same way along their shared edge: the shell is not consistently oriented"
    )
