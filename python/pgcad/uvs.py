"""Texture coordinates stored per face corner: writing them and carrying them to copies.

UVs live in the model (``uv_data`` rows, ``uv_start`` per face, ``-1`` for none), one row per
corner of a face in :func:`pgcad.geometry.face_corners` order. These functions take and
return arrays (face indices, UV rows); the operations that compute UVs
(:class:`pgcad.TextureMapping`) and the readers that load them both write through here.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import csr_gather
from pgcad.errors import GeometryError
from pgcad.geometry import face_corners
from pgcad.model import Model
from pgcad.shapetype import ShapeType

__all__ = ["copy_uvs", "reversed_copies", "set_face_uvs"]


def _corner_counts(model: Model, faces: NDArray[np.int64]) -> NDArray[np.int64]:
    _, ring_len, ring_face, _ = face_corners(model, faces)
    return np.bincount(ring_face, weights=ring_len, minlength=len(faces)).astype(np.int64)


def _uv_start(model: Model) -> NDArray[np.int64]:
    n = model.count(ShapeType.FACE)
    if len(model.uv_start) < n:
        model.uv_start.extend(np.full(n - len(model.uv_start), -1, dtype=np.int64))
    return model.uv_start.writable()


def set_face_uvs(model: Model, faces: NDArray[np.int64], uv: NDArray[np.float64]) -> None:
    """Store UVs for faces: ``uv (c, 2)`` holds every corner of ``faces`` in
    :func:`pgcad.geometry.face_corners` order (rows are appended, ``uv_start`` re-pointed).

    Examples
    --------
    >>> import numpy as np, pgcad.build
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [3], [1])
    >>> set_face_uvs(f.model, f.indices, np.array([[0, 0], [1, 0], [0, 1.0]]))
    >>> f.first.uvs.tolist()
    [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]
    """
    faces = np.asarray(faces, dtype=np.int64)
    counts = _corner_counts(model, faces)
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    if len(uv) != int(counts.sum()):
        raise GeometryError(f"{len(uv)} UV rows for faces with {int(counts.sum())} corners")
    if not np.isfinite(uv).all():
        raise GeometryError("texture coordinates are not finite")
    start = model.uv_data.extend(uv)
    _uv_start(model)[faces] = start + np.cumsum(counts) - counts


def _rank_in_rings(values: NDArray[np.int64], ring: NDArray[np.int64]) -> NDArray[np.int64]:
    """The rank of every value among the values of its ring (rings are contiguous)."""
    order = np.lexsort((values, ring))
    start = np.searchsorted(ring, ring)
    rank = np.empty(len(values), dtype=np.int64)
    rank[order] = np.arange(len(values)) - start[order]
    return rank


def reversed_copies(
    model: Model, old: NDArray[np.int64], new: NDArray[np.int64]
) -> NDArray[np.bool_]:
    """``(k,) bool``: whether each face ``new[i]`` (a copy of ``old[i]``) runs backwards.

    A copy runs backwards when its outer ring's edges come in the reverse order of the
    original's (compared by rank, as copies number their edges in the originals' order).

    Examples
    --------
    >>> import numpy as np, pgcad.build, pgcad.copying
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [3], [1])
    >>> g = pgcad.copying.copy_shapes(f)
    >>> reversed_copies(f.model, f.indices, g.indices).tolist()
    [False]
    """
    fw, fo = model.f_w.view(), model.f_woff.view()
    eo, ro = csr_gather(model.w_eoff.view(), model.w_e.view(), fw[fo[old]])
    en, rn = csr_gather(model.w_eoff.view(), model.w_e.view(), fw[fo[new]])
    k = len(old)
    if len(eo) != len(en) or not np.array_equal(ro, rn):
        return np.zeros(k, dtype=bool)
    rank_o, rank_n = _rank_in_rings(eo, ro), _rank_in_rings(en, rn)
    start = np.searchsorted(ro, ro)
    length = np.bincount(ro, minlength=k)[ro]
    mirrored = start + length - 1 - (np.arange(len(ro)) - start)
    same = np.bincount(ro, weights=rank_n != rank_o, minlength=k) == 0
    rev = np.bincount(ro, weights=rank_n != rank_o[mirrored], minlength=k) == 0
    return rev & ~same


def copy_uvs(
    model: Model,
    old_faces: NDArray[np.int64],
    new_faces: NDArray[np.int64],
    reversed_rings: NDArray[np.bool_] | None = None,
) -> None:
    """Give ``new_faces[i]`` the UVs of ``old_faces[i]`` (faces without UVs are skipped).

    Parameters
    ----------
    model : Model
        The model of both face sets.
    old_faces, new_faces : (k,) int64
        Source and target faces; a target must have the source's ring sizes.
    reversed_rings : (k,) bool, optional
        Where the copy's rings run backwards (``c0, c_{L-1}, ..., c1``: mirrored copies),
        so that each UV stays with its corner. Default: inferred from the edge order of the
        outer rings (:func:`pgcad.copying.copy_shapes` numbers copied edges in the order of
        the originals, and reverses every ring of a mirrored copy).

    Examples
    --------
    >>> import numpy as np, pgcad.build
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [3], [1])
    >>> _ = pgcad.TextureMapping("UV", f).set_value("box").apply()
    >>> import pgcad.copying
    >>> g = pgcad.copying.copy_shapes(f)
    >>> g.first.uvs.tolist() == f.first.uvs.tolist()
    True
    """
    old = np.asarray(old_faces, dtype=np.int64)
    new = np.asarray(new_faces, dtype=np.int64)
    if len(old) != len(new):
        raise ValueError(f"{len(old)} source faces for {len(new)} targets")
    starts = _uv_start(model)[old]
    has = starts >= 0
    if not has.any():
        return
    old, new, starts = old[has], new[has], starts[has]
    _, ring_len, ring_face, _ = face_corners(model, old)
    counts = np.bincount(ring_face, weights=ring_len, minlength=len(old)).astype(np.int64)
    total = int(counts.sum())
    face_off = np.cumsum(counts) - counts
    cface = np.repeat(ring_face, ring_len)
    src = starts[cface] + np.arange(total) - face_off[cface]
    if reversed_rings is None:
        flip = reversed_copies(model, old, new)
    else:
        flip = np.asarray(reversed_rings, dtype=bool)[has]
    if flip.any():
        ring_start = np.cumsum(ring_len) - ring_len
        cring = np.repeat(np.arange(len(ring_len)), ring_len)
        j = np.arange(total) - ring_start[cring]
        L = ring_len[cring]
        perm = np.where(flip[cface], ring_start[cring] + (L - j) % L, np.arange(total))
        src = src[perm]
    rows = model.uv_data.view()[src].copy()
    new_counts = _corner_counts(model, new)
    if not np.array_equal(new_counts, counts):
        raise GeometryError("copy_uvs: target faces have other corner counts than the sources")
    start = model.uv_data.extend(rows)
    _uv_start(model)[new] = start + face_off
