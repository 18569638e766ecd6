"""Faces clipped to a tile: roads cut at the tile border instead of owned whole.

A road runs through many tiles; owned by the tile of its centroid it would stick out of
that tile by up to its whole length. :func:`clip_faces` cuts faces at the tile's edges
instead (shapely in each face's plane, :func:`pgcad.ops.pieces.build_pieces`): faces
inside are kept as they are, faces across the border give their pieces inside, with
their parents' labels (``Id``: the source feature), materials and texture coordinates
(the parent's planar mapping continued), plus ``ClippedTo`` (the tile's name). The
pieces of all tiles tile each face exactly, so neighbouring tiles meet without gap or
overlap.
"""

from __future__ import annotations

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad.geometry import face_corners
from pgcad.ops.pieces import build_pieces, face_planes, label_pieces
from pgcad.shapelist import ShapeList
from pgcad.uvs import set_face_uvs

__all__ = ["clip_faces", "face_boxes"]

Rect = tuple[float, float, float, float]


def face_boxes(faces: ShapeList) -> NDArray[np.float64]:
    """``(n, 4)`` ``(xmin, ymin, xmax, ymax)`` of each face's corners.

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [4, 0, 0], [4, 2, 0]], [3], [1])
    >>> face_boxes(f).tolist()
    [[0.0, 0.0, 4.0, 2.0]]
    """
    m, idx = faces.model, faces.indices
    out = np.empty((len(idx), 4))
    out[:, :2], out[:, 2:] = np.inf, -np.inf
    if not len(idx):
        return out
    verts, ring_len, ring_face, _n = face_corners(m, idx)
    xy = m.pos.view()[verts][:, :2]
    owner = np.repeat(ring_face, ring_len)
    for j in range(2):
        np.minimum.at(out[:, j], owner, xy[:, j])
        np.maximum.at(out[:, 2 + j], owner, xy[:, j])
    return out


def _continue_uvs(
    pieces: ShapeList, parents: NDArray[np.int64], frames: NDArray[np.float64]
) -> None:
    """Give the pieces their parents' texture coordinates: each parent's UVs as an affine
    function of its plane coordinates (fitted on its corners), evaluated at the pieces'."""
    m = pieces.model
    start = m.uv_start.view()
    has = start[parents] >= 0
    if not has.any():
        return
    uv_data = m.uv_data.view()
    pos = m.pos.view()
    pv, pl, pf, _n = face_corners(m, parents)
    p_owner = np.repeat(pf, pl)
    cv, cl, cf, _m = face_corners(m, pieces.indices)
    c_owner = np.repeat(cf, cl)
    uv_out = np.zeros((len(cv), 2))
    ok = np.zeros(len(parents), dtype=bool)
    # the corners of each parent and of each piece, in order (one stable sort, not one
    # scan of all corners per parent)
    p_sorted, c_sorted = np.argsort(p_owner, kind="stable"), np.argsort(c_owner, kind="stable")
    p_off = np.searchsorted(p_owner[p_sorted], np.arange(len(parents) + 1))
    c_off = np.searchsorted(c_owner[c_sorted], np.arange(len(parents) + 1))
    for i in np.flatnonzero(has).tolist():
        rows = p_sorted[p_off[i] : p_off[i + 1]]
        o, ex, ey = frames[i, 0], frames[i, 1], frames[i, 2]
        d = pos[pv[rows]] - o
        a = np.stack([d @ ex, d @ ey, np.ones(len(rows))], axis=1)
        uv = uv_data[start[parents[i]] : start[parents[i]] + len(rows)]
        coef, *_ = np.linalg.lstsq(a, uv, rcond=None)
        mine = c_sorted[c_off[i] : c_off[i + 1]]
        dc = pos[cv[mine]] - o
        uv_out[mine] = np.stack([dc @ ex, dc @ ey, np.ones(len(mine))], axis=1) @ coef
        ok[i] = True
    if ok.all():
        set_face_uvs(m, pieces.indices, uv_out)
    elif ok.any():
        sel = ok[np.arange(len(parents))]
        set_face_uvs(m, pieces.indices[sel], uv_out[sel[c_owner]])


def clip_faces(faces: ShapeList, rect: Rect, name: str) -> ShapeList:
    """The parts of ``faces`` inside the rectangle ``rect`` (local x/y).

    Faces inside are returned as they are, faces across the border as new faces of
    their part inside (labelled ``ClippedTo=name`` on top of their parent's labels, with
    its material and texture coordinates), faces outside (or only touching it) not at
    all. Vertical faces are kept whole when their centroid lies in ``rect``.

    Parameters
    ----------
    faces : ShapeList
        Faces (of one model; the pieces are built in it).
    rect : (xmin, ymin, xmax, ymax)
    name : str
        The tile's name, for the ``ClippedTo`` label.

    Returns
    -------
    ShapeList
        The faces inside, then the pieces.

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [10, 0, 0], [10, 2, 0], [0, 2, 0]],
    ...                                  [4], [1])
    >>> left, right = clip_faces(f, (-5, -5, 4, 5), "a"), clip_faces(f, (4, -5, 20, 5), "b")
    >>> left.areas.tolist(), right.areas.tolist(), right.label_values("ClippedTo").tolist()
    ([8.0], [12.0], ['b'])
    >>> clip_faces(f, (-1, -1, 11, 3), "c").indices.tolist() == f.indices.tolist()  # inside
    True
    """
    m, idx = faces.model, faces.indices
    if not len(idx):
        return faces
    x0, y0, x1, y1 = (float(v) for v in rect)
    b = face_boxes(faces)
    inside = (b[:, 0] >= x0) & (b[:, 2] <= x1) & (b[:, 1] >= y0) & (b[:, 3] <= y1)
    outside = (b[:, 2] <= x0) | (b[:, 0] >= x1) | (b[:, 3] <= y0) | (b[:, 1] >= y1)
    cross = np.flatnonzero(~inside & ~outside)
    keep = inside.copy()
    if not len(cross):
        return faces[keep]
    fp = face_planes(m, idx[cross])
    o, ex, ey = fp.frames[:, 0, :2], fp.frames[:, 1, :2], fp.frames[:, 2, :2]
    det = ex[:, 0] * ey[:, 1] - ex[:, 1] * ey[:, 0]
    flat = np.abs(det) > 1e-9
    if (~flat).any():  # a vertical face: whole, by its centroid
        c = m.f_centroid.view()[idx[cross[~flat]]]
        keep[cross[~flat]] = (c[:, 0] >= x0) & (c[:, 0] < x1) & (c[:, 1] >= y0) & (c[:, 1] < y1)
    cross, o, ex, ey, det = cross[flat], o[flat], ex[flat], ey[flat], det[flat]
    frames, polys = fp.frames[flat], fp.polygons[flat]
    # the rectangle's corners in each face's plane coordinates (the inverse of o + u ex + v ey)
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    d = corners[None, :, :] - o[:, None, :]
    u = (d[..., 0] * ey[:, None, 1] - d[..., 1] * ey[:, None, 0]) / det[:, None]
    v = (ex[:, None, 0] * d[..., 1] - ex[:, None, 1] * d[..., 0]) / det[:, None]
    rects = shapely.polygons(np.stack([u, v], axis=-1))
    cut = shapely.intersection(polys, rects)
    pieces, src = build_pieces(m, cut, frames)
    parents = idx[cross][src]
    label_pieces(m, pieces, parents, {"ClippedTo": name})
    _continue_uvs(pieces, parents, frames[src])
    return ShapeList.concat([faces[keep], pieces], model=m)
