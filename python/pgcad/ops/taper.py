"""Taper: a closed shell rising from a face to an apex, or to a ridge for elongated rectangles."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import offsets_from_lengths
from pgcad.build import faces_from_rings
from pgcad.errors import GeometryError
from pgcad.geometry import face_corners, ring_next
from pgcad.ops.base import Operation
from pgcad.ops.pieces import face_planes, label_pieces
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["Taper"]


class Taper(Operation):
    """Close each face with a shell rising to a point (CGA's ``taper``).

    The value is the height in metres along the face's normal (> 0). A face becomes a
    closed, outward-oriented shell: its reversed copy (``Location="Bottom"``) and one
    side face per outer-ring edge (``Location="Side"``, ``SideIndex``) rising to the apex
    above the face's centroid; an elongated rectangle rises to a ridge along its long
    axis instead (a hip, the ridge ``L - W`` long), its long sides becoming trapezoids.
    Faces with holes, or not star-shaped around their centroid, are refused.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import ShapeType
    >>> sq = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(4, 0), pgcad.Vertex(4, 4),
    ...                 pgcad.Vertex(0, 4)], closed=True))
    >>> s = Taper("T", [sq]).set_value(3.0).apply().of_type(ShapeType.SHELL).first
    >>> s.is_closed, round(s.volume, 9), len(s.faces)
    (True, 16.0, 5)
    """

    acts_on: ClassVar[tuple[ShapeType, ...] | None] = (ShapeType.FACE,)

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        m = selected.model
        faces = selected.indices
        k = len(faces)
        h = np.asarray([float(v) for v in values], dtype=float)
        if not (np.isfinite(h) & (h > 0)).all():
            i = int(np.flatnonzero(~(np.isfinite(h) & (h > 0)))[0])
            raise GeometryError(f"Taper {self.tag!r}: the height of Face#{faces[i]} must be > 0")
        verts, ring_len, ring_face, _rn = face_corners(m, faces)
        if len(ring_len) != k:
            i = int(np.flatnonzero(np.bincount(ring_face, minlength=k) > 1)[0])
            raise GeometryError(f"Taper {self.tag!r}: Face#{faces[i]} has holes")
        P = m.pos.view()[verts]
        n = m.f_normal.view()[faces]
        cen = m.f_centroid.view()[faces]
        cface = np.repeat(np.arange(k), ring_len)
        nxt = ring_next(ring_len)
        start = offsets_from_lengths(ring_len)[:-1]
        j = np.arange(len(P)) - start[cface]
        a, b = P - cen[cface], P[nxt] - cen[cface]
        turn = np.einsum("ij,ij->i", np.cross(a, b), n[cface])
        star = np.bincount(cface, weights=turn <= 1e-12, minlength=k) == 0
        if not star.all():
            i = int(np.flatnonzero(~star)[0])
            raise GeometryError(
                f"Taper {self.tag!r}: Face#{faces[i]} is not star-shaped around its centroid"
            )
        # the top point of each corner: the apex, or a ridge end for elongated rectangles
        top = (cen + h[:, None] * n)[cface]
        ridge = _ridge_ends(faces, ring_len, m, h)
        rk, r0, r1, side_of = ridge
        if len(rk):
            sel = np.isin(cface, rk)
            pos_in = np.searchsorted(rk, cface[sel])
            top[sel] = np.where(side_of[:, None], r1[pos_in], r0[pos_in])
        # side faces: edge (p_i, p_i+1) to the tops of its ends (one point when equal)
        same = np.linalg.norm(top - top[nxt], axis=1) <= 1e-9
        tri = np.stack([P, P[nxt], top], 1)
        quad = np.stack([P, P[nxt], top[nxt], top], 1)
        rings = [tri[same].reshape(-1, 3), quad[~same].reshape(-1, 3)]
        lens = [np.full(int(same.sum()), 3), np.full(int((~same).sum()), 4)]
        order = np.concatenate([np.flatnonzero(same), np.flatnonzero(~same)])
        sides = faces_from_rings(
            np.concatenate(rings), np.concatenate(lens), np.ones(len(P), np.int64), model=m
        )
        # bottoms: each ring reversed
        Lc = ring_len[cface]
        rev = start[cface] + (Lc - j) % Lc
        bottom = faces_from_rings(P[rev], ring_len, np.ones(k, np.int64), model=m)
        lab = self.label()
        label_pieces(m, bottom, faces, {**lab, "Location": "Bottom"}, self.inherit_labels)
        label_pieces(
            m,
            sides,
            faces[cface[order]],
            {**lab, "Location": "Side", "SideIndex": j[order]},
            self.inherit_labels,
        )
        side_of_face = np.empty(len(P), dtype=np.int64)
        side_of_face[order] = sides.indices
        shell_faces = np.empty(k + len(P), dtype=np.int64)
        off = offsets_from_lengths(ring_len + 1)
        shell_faces[off[:-1]] = bottom.indices
        shell_faces[off[cface] + 1 + j] = side_of_face
        s0 = m.add_shells(ring_len + 1, shell_faces, closed=True)
        SHELL = int(ShapeType.SHELL)
        if self.inherit_labels:
            m.labels.copy_labels(int(ShapeType.FACE), faces, np.arange(s0, s0 + k), SHELL)
        m.labels.add_batch(SHELL, range(s0, s0 + k), lab)
        shells = ShapeList.of_type_range(m, SHELL, s0, s0 + k)
        return ShapeList.concat([shells, bottom, sides], model=m)


def _ridge_ends(
    faces: NDArray[np.int64], ring_len: NDArray[np.int64], m: Any, h: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """For rectangles longer than wide: their positions, ridge ends ``(r, 3)`` and, per
    corner of theirs, which end (False: the one at the scope's x = 0 side) it rises to."""
    fp = face_planes(m, faces)
    sx, sy = fp.sizes[:, 0], fp.sizes[:, 1]
    area = m.f_area.view()[faces]
    rect = (ring_len == 4) & (np.abs(area - sx * sy) <= 1e-9 * np.maximum(area, 1.0))
    rect &= np.abs(sx - sy) > 1e-9 * np.maximum(sx, 1.0)
    rk = np.flatnonzero(rect)
    if not len(rk):
        z = np.zeros((0, 3))
        return rk, z, z, np.zeros(0, dtype=bool)
    fr = fp.frames[rk]
    o, x, y, n = fr[:, 0], fr[:, 1], fr[:, 2], fr[:, 3]
    L, W = sx[rk], sy[rk]
    long_x = L > W
    ax = np.where(long_x[:, None], x, y)
    lng = np.maximum(L, W)
    sht = np.minimum(L, W)
    c = o + (L / 2)[:, None] * x + (W / 2)[:, None] * y + h[rk, None] * n
    half = ((lng - sht) / 2)[:, None] * ax
    r0, r1 = c - half, c + half
    # corners: which side of the centre along the long axis
    verts, rl, _rf, _rn = face_corners(m, faces[rk])
    P = m.pos.view()[verts]
    owner = np.repeat(np.arange(len(rk)), rl)
    t = np.einsum("ij,ij->i", P - c[owner], ax[owner])
    return rk, r0, r1, t > 0
