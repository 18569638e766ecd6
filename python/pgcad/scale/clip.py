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

from pgcad import _core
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
    owner = np.repeat(ring_face, ring_len)
    if len(verts) < len(idx):  # (faces without corners: the kernel wants k <= corners)
        xy = m.pos.view()[verts][:, :2]
        for j in range(2):
            np.minimum.at(out[:, j], owner, xy[:, j])
            np.maximum.at(out[:, 2 + j], owner, xy[:, j])
        return out
    # every face's box in one pass over its corners (numpy's minimum / maximum in the
    # corners' order, as ``np.minimum.at`` gives them)
    pos = np.ascontiguousarray(m.pos.view(), dtype=np.float64).reshape(-1)
    lo, hi = _core.group_bounds(pos, verts, owner, len(idx))
    out[:, :2] = lo.reshape(-1, 3)[:, :2]
    out[:, 2:] = hi.reshape(-1, 3)[:, :2]
    return out


def _continue_uvs(
    pieces: ShapeList, parents: NDArray[np.int64], frames: NDArray[np.float64]
) -> None:
    """Give the pieces their parents' texture coordinates: each parent's UVs as an affine
    function of its plane coordinates, fitted on its corners by least squares (all
    parents at once: the normal equations of coordinates centred on the parent's mean
    corner, a 2 x 2 system each; the rare parent whose corners do not span its plane
    through :func:`numpy.linalg.lstsq`), evaluated at the pieces' corners."""
    m = pieces.model
    start = m.uv_start.view()
    has = start[parents] >= 0
    if not has.any():
        return
    uv_data = m.uv_data.view()
    pos = m.pos.view()
    k = len(parents)
    pv, pl, pf, _n = face_corners(m, parents)
    owner = np.repeat(pf, pl)  # parent position of each corner, ring by ring
    keep = has[owner]
    pv, owner = pv[keep], owner[keep]
    # corner j of a parent has UV uv_data[start + j]; face_corners gives the corners
    # face after face, so a parent's corners are one run from its first
    first = np.searchsorted(owner, np.arange(k))
    uv = uv_data[start[parents][owner] + np.arange(len(owner)) - first[owner]]
    o, ex, ey = frames[:, 0], frames[:, 1], frames[:, 2]
    d = pos[pv] - o[owner]
    u = np.einsum("ij,ij->i", d, ex[owner])
    v = np.einsum("ij,ij->i", d, ey[owner])
    n = np.bincount(owner, minlength=k).astype(float)
    w = np.where(n > 0, n, 1.0)
    mu, mv = np.bincount(owner, u, k) / w, np.bincount(owner, v, k) / w
    muv = np.stack([np.bincount(owner, uv[:, j], k) / w for j in range(2)], 1)
    du, dv, duv = u - mu[owner], v - mv[owner], uv - muv[owner]
    suu, svv, suv = (np.bincount(owner, x, k) for x in (du * du, dv * dv, du * dv))
    t = np.stack(
        [np.stack([np.bincount(owner, x * duv[:, j], k) for j in range(2)], 1) for x in (du, dv)],
        1,
    )  # (k, 2, 2): rows u, v; columns the two UVs
    det = suu * svv - suv * suv
    scale = np.maximum(suu + svv, np.finfo(float).tiny)
    solid = has & (n >= 3) & (det > 1e-12 * scale * scale)
    lin = np.zeros((k, 2, 2))
    inv = np.stack([np.stack([svv, -suv], 1), np.stack([-suv, suu], 1)], 1)
    lin[solid] = inv[solid] @ t[solid] / det[solid, None, None]
    for i in np.flatnonzero(has & ~solid).tolist():  # corners on a line: least squares
        sel = owner == i
        a = np.stack([du[sel], dv[sel]], axis=1)
        lin[i] = np.linalg.lstsq(a, duv[sel], rcond=None)[0]
    cv, cl, cf, _m = face_corners(m, pieces.indices)
    c_owner = np.repeat(cf, cl)
    dc = pos[cv] - o[c_owner]
    cu = np.einsum("ij,ij->i", dc, ex[c_owner]) - mu[c_owner]
    cv_ = np.einsum("ij,ij->i", dc, ey[c_owner]) - mv[c_owner]
    uv_out = muv[c_owner] + cu[:, None] * lin[c_owner, 0] + cv_[:, None] * lin[c_owner, 1]
    if has.all():
        set_face_uvs(m, pieces.indices, uv_out)
    else:
        set_face_uvs(m, pieces.indices[has], uv_out[has[c_owner]])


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
