"""Inset: a face shrunk (or grown) by a distance per edge, with its border ring as faces."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import csr_gather, offsets_from_lengths
from pgcad.build import faces_from_rings
from pgcad.errors import GeometryError
from pgcad.geometry import face_corners, ring_next
from pgcad.ops.base import Operation
from pgcad.ops.pieces import face_planes, label_pieces
from pgcad.ops.rebuild import rebuild_shells
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["Inset", "Setback", "inset_rings"]


class Inset(Operation):
    """Offset each face's outer ring inwards by a distance: an inner face and its border.

    The value is a distance in metres, or a list of one distance per outer-ring edge
    (``SideIndex`` order). Corners move along mitred bisectors, so every border piece is
    a quadrilateral between an edge and its offset (edges with distance 0 give none).
    Positive distances shrink the face: the inner face (``Location="Inner"``) and the
    border faces (``Location="Border"``, ``SideIndex``) tile it, and a face of a closed
    shell rebuilds that shell with them. Negative distances grow the face (CGA's
    offset): the grown face and the ring around the original are returned, and no shell
    is rebuilt (they do not tile the original). Faces with holes are refused.

    Raises
    ------
    GeometryError
        Holes, mixed signs on one face, a wrong number of per-edge distances, or a
        distance that collapses or folds the inner ring (named by face).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import ShapeType
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(4, 0), pgcad.Vertex(4, 3),
    ...                pgcad.Vertex(0, 3)], closed=True))
    >>> out = Inset("I", [f]).set_value(0.5).apply()
    >>> inner = out.labeled(Location="Inner")
    >>> inner.areas.tolist(), round(float(out.labeled(Location="Border").areas.sum()), 9)
    ([6.0], 6.0)
    """

    acts_on: ClassVar[tuple[ShapeType, ...] | None] = (ShapeType.FACE,)

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        m = selected.model
        faces = selected.indices
        ring_len = _ring_lengths_without_holes(m, faces, f"Inset {self.tag!r}")
        dist = _edge_distances(self.tag, faces, ring_len, values)
        return self._offset(selected, ring_len, dist, "Inner", "Border")

    def _offset(
        self,
        selected: ShapeList,
        ring_len: NDArray[np.int64],
        dist: NDArray[np.float64],
        inner_loc: str,
        border_loc: str,
    ) -> ShapeList:
        """Build the offset faces of ``selected`` (distances per outer-ring edge)."""
        m = selected.model
        faces = selected.indices
        verts, _rl, _rf, _rn = face_corners(m, faces)
        P0 = m.pos.view()[verts]
        j0 = np.arange(len(P0)) - np.repeat(offsets_from_lengths(ring_len)[:-1], ring_len)
        # corners between collinear edges of equal distance (T-junction corners) are not
        # corners of the offset: drop them (the rebuild puts them back where needed)
        keep = ~_straight_corners(P0, ring_len, dist)
        ring_len = np.bincount(
            np.repeat(np.arange(len(faces)), ring_len)[keep], minlength=len(faces)
        )
        if (ring_len < 3).any():
            i = int(np.flatnonzero(ring_len < 3)[0])
            raise GeometryError(f"Inset {self.tag!r}: Face#{faces[i]} is degenerate")
        fp = face_planes(m, faces)
        P, Q, sign = inset_rings(P0[keep], ring_len, fp.frames, dist[keep], faces, fp.sizes)
        dist, j0 = dist[keep], j0[keep]
        cface = np.repeat(np.arange(len(faces)), ring_len)
        nxt = ring_next(ring_len)
        inner = faces_from_rings(Q, ring_len, np.ones(len(faces), np.int64), model=m)
        has = np.abs(dist) > 1e-12
        grow = sign[cface] < 0
        quads = np.where(
            grow[:, None, None],
            np.stack([P[nxt], P, Q, Q[nxt]], axis=1),
            np.stack([P, P[nxt], Q[nxt], Q], axis=1),
        )[has]
        nb = int(has.sum())
        border = faces_from_rings(
            quads.reshape(-1, 3), np.full(nb, 4), np.ones(nb, np.int64), model=m
        )
        j = j0
        lab = self.label()
        label_pieces(m, inner, faces, {**lab, "Location": inner_loc}, self.inherit_labels)
        label_pieces(
            m,
            border,
            faces[cface[has]],
            {**lab, "Location": border_loc, "SideIndex": j[has]},
            self.inherit_labels,
        )
        # replacements: inner then borders, for shrinking faces only
        bf = cface[has]
        counts = 1 + np.bincount(bf, minlength=len(faces))
        counts[sign < 0] = 0
        offsets = offsets_from_lengths(counts)
        flat = np.empty(int(offsets[-1]), dtype=np.int64)
        shrink = sign > 0
        flat[offsets[:-1][shrink]] = inner.indices[shrink]
        bsel = shrink[bf]
        within = (
            np.arange(len(bf)) - offsets_from_lengths(np.bincount(bf, minlength=len(faces)))[bf]
        )
        flat[offsets[bf[bsel]] + 1 + within[bsel]] = border.indices[bsel]
        shells = rebuild_shells(m, faces, offsets, flat, lab)
        return ShapeList.concat([inner, border, shells], model=m)


class Setback(Inset):
    """Set a face back by a distance from the outer-ring edges that meet a condition.

    The value is a distance in metres (or one per outer-ring edge); only the edges that
    meet ``.on(edge_condition)`` (an ``F`` expression or callable on the ring's edges,
    e.g. ``F.label("Street") == "Front"``; all edges by default) move. The strips along
    them are ``Location="Setback"`` faces (``SideIndex`` their edge), the rest is the
    ``Location="Remainder"`` face; together they tile the face, and a face of a closed
    shell rebuilds that shell with them. Corners between two set-back edges are mitred.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import F
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(10, 0), pgcad.Vertex(10, 8),
    ...                pgcad.Vertex(0, 8)], closed=True))
    >>> out = Setback("SB", [f]).on(F.centroid.y < 0.5).set_value(3.0).apply()
    >>> out.labeled(Location="Setback").areas.tolist()
    [30.0]
    >>> out.labeled(Location="Remainder").areas.tolist()
    [50.0]
    """

    def __init__(self, tag: str, shapes: Any) -> None:
        super().__init__(tag, shapes)
        self._edge_condition: Any = None

    def on(self, edge_condition: Any) -> Setback:
        """Only the outer-ring edges meeting ``edge_condition`` move (None: all).

        Examples
        --------
        >>> import pgcad
        >>> from pgcad import F
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(10, 0), pgcad.Vertex(10, 8),
        ...                           pgcad.Vertex(0, 8)], closed=True))
        >>> front = Setback("SB", [f]).on(F.centroid.y < 0.5).set_value(2.0).apply()  # the y=0 edge
        >>> every = Setback("SB", [f]).on(None).set_value(2.0).apply()  # all four edges
        >>> [out.labeled(Location="Remainder").areas.tolist() for out in (front, every)]
        [[60.0], [24.0]]
        """
        self._edge_condition = edge_condition
        return self

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        m = selected.model
        faces = selected.indices
        ring_len = _ring_lengths_without_holes(m, faces, f"Setback {self.tag!r}")
        dist = _edge_distances(self.tag, faces, ring_len, values)
        if (dist < 0).any():
            raise GeometryError(f"Setback {self.tag!r}: distances must be >= 0")
        if self._edge_condition is not None:
            wires = m.f_w.view()[m.f_woff.view()[faces]]
            edges, _o = csr_gather(m.w_eoff.view(), m.w_e.view(), wires)
            ring_edges = ShapeList.all(m, ShapeType.EDGE)[edges]
            dist = np.where(ring_edges.mask(self._edge_condition), dist, 0.0)
        # a face none of whose edges moves is left as it is (no zero-width strips)
        moves = np.add.reduceat(dist > 0, offsets_from_lengths(ring_len)[:-1]) > 0
        if not moves.all():
            if not moves.any():
                return ShapeList.of_type_range(m, int(ShapeType.FACE), 0, 0)
            corner = np.repeat(moves, ring_len)
            selected, ring_len, dist = (
                selected[np.flatnonzero(moves)],
                ring_len[moves],
                dist[corner],
            )
        return self._offset(selected, ring_len, dist, "Remainder", "Setback")


def _ring_lengths_without_holes(m: Any, faces: NDArray[np.int64], what: str) -> NDArray[np.int64]:
    """``(k,)`` corners of each face's outer ring; a face with holes is refused."""
    _v, ring_len, ring_face, _rn = face_corners(m, faces)
    if len(ring_len) != len(faces):
        i = int(np.flatnonzero(np.bincount(ring_face, minlength=len(faces)) > 1)[0])
        raise GeometryError(f"{what}: Face#{faces[i]} has holes")
    return ring_len


def _edge_distances(
    tag: str, faces: NDArray[np.int64], ring_len: NDArray[np.int64], values: Any
) -> NDArray[np.float64]:
    """``(c,)`` distance per outer-ring edge from scalar or per-edge values."""
    if isinstance(values, np.ndarray) and values.dtype != object and values.ndim == 1:
        d = np.repeat(values.astype(float), ring_len)
    else:
        parts = []
        for i, v in enumerate(values):
            a = np.asarray(v, dtype=float).ravel()
            if a.size == 1:
                a = np.full(int(ring_len[i]), float(a[0]))
            elif a.size != ring_len[i]:
                raise GeometryError(
                    f"Inset {tag!r}: Face#{faces[i]} has {ring_len[i]} edges but {a.size} distances"
                )
            parts.append(a)
        d = np.concatenate(parts) if parts else np.zeros(0)
    if not np.isfinite(d).all():
        raise GeometryError(f"Inset {tag!r}: distances must be finite")
    return d


def _straight_corners(
    P: NDArray[np.float64], ring_len: NDArray[np.int64], dist: NDArray[np.float64]
) -> NDArray[np.bool_]:
    """``(c,) bool``: corners whose two edges run on in the same direction with equal
    distances."""
    nxt = ring_next(ring_len)
    start = offsets_from_lengths(ring_len)[:-1]
    cr = np.repeat(np.arange(len(ring_len)), ring_len)
    j = np.arange(len(P)) - start[cr]
    prv = start[cr] + (j - 1) % ring_len[cr]
    a = P - P[prv]
    b = P[nxt] - P
    la, lb = np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)
    cr3 = np.linalg.norm(np.cross(a, b), axis=1)
    straight = (cr3 <= 1e-9 * np.maximum(la * lb, 1e-300)) & (np.einsum("ij,ij->i", a, b) > 0)
    return straight & (np.abs(dist[prv] - dist) <= 1e-12)


def inset_rings(
    P: NDArray[np.float64],
    ring_len: NDArray[np.int64],
    frames: NDArray[np.float64],
    dist: NDArray[np.float64],
    faces: NDArray[np.int64],
    sizes: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    """Offset outer rings: corners ``P (c, 3)`` (``ring_len`` per face, in the faces'
    ``frames (k, 4, 3)``), their offsets ``Q (c, 3)`` (edge ``i`` moved inwards by
    ``dist[i]``, corners on the intersections of consecutive offset edges) and the sign
    ``(k,)`` of each face's distances (+1 shrink, -1 grow, 0 none).

    Raises
    ------
    GeometryError
        Mixed signs, parallel consecutive edges with different distances, or an inner
        ring that collapses or folds (naming ``faces[i]`` and its scope ``sizes[i]``).

    Examples
    --------
    >>> P = np.array([[0, 0, 0], [4, 0, 0], [4, 2, 0], [0, 2, 0]], float)
    >>> fr = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]], float)
    >>> _P, Q, sign = inset_rings(P, np.array([4]), fr, np.full(4, 0.5), np.array([0]),
    ...                          np.array([[4.0, 2.0]]))
    >>> Q[:, :2].tolist(), sign.tolist()
    ([[0.5, 0.5], [3.5, 0.5], [3.5, 1.5], [0.5, 1.5]], [1])
    """
    cface = np.repeat(np.arange(len(ring_len)), ring_len)
    fr = frames[cface]
    uv = np.stack(
        [
            np.einsum("ij,ij->i", P - fr[:, 0], fr[:, 1]),
            np.einsum("ij,ij->i", P - fr[:, 0], fr[:, 2]),
        ],
        1,
    )
    nxt = ring_next(ring_len)
    start = offsets_from_lengths(ring_len)[:-1]
    j = np.arange(len(P)) - start[cface]
    prv = start[cface] + (j - 1) % ring_len[cface]
    t = uv[nxt] - uv
    ln = np.hypot(t[:, 0], t[:, 1])
    t = t / np.where(ln > 0, ln, 1)[:, None]
    nrm = np.stack([-t[:, 1], t[:, 0]], 1)  # inward (left of a counter-clockwise ring)
    pos_d = np.bincount(cface, weights=(dist > 1e-12), minlength=len(faces)) > 0
    neg_d = np.bincount(cface, weights=(dist < -1e-12), minlength=len(faces)) > 0
    if (pos_d & neg_d).any():
        i = int(np.flatnonzero(pos_d & neg_d)[0])
        raise GeometryError(f"Inset: Face#{faces[i]} mixes positive and negative distances")
    sign = np.where(pos_d, 1, np.where(neg_d, -1, 0)).astype(np.int64)
    # corner i: offset line of edge prv (point a + s t_p) meets offset line of edge i
    tp, dp, np_ = t[prv], dist[prv], nrm[prv]
    tn, dn, nn = t, dist, nrm
    a = uv + dp[:, None] * np_
    b = uv + dn[:, None] * nn
    den = tp[:, 0] * tn[:, 1] - tp[:, 1] * tn[:, 0]
    par = np.abs(den) < 1e-9
    if (par & (np.abs(dp - dn) > 1e-12)).any():
        c = int(np.flatnonzero(par & (np.abs(dp - dn) > 1e-12))[0])
        raise GeometryError(
            f"Inset: Face#{faces[cface[c]]} has collinear edges with different distances"
        )
    diff = b - a
    s = (diff[:, 0] * tn[:, 1] - diff[:, 1] * tn[:, 0]) / np.where(par, 1, den)
    q = np.where(par[:, None], a, a + s[:, None] * tp)
    # the inner ring must keep every edge's direction and a positive area
    qt = q[nxt] - q
    dots = np.einsum("ij,ij->i", qt, t)
    area2 = np.bincount(
        cface, weights=q[:, 0] * q[nxt, 1] - q[nxt, 0] * q[:, 1], minlength=len(faces)
    )
    bad = np.bincount(cface, weights=(dots <= 1e-9 * (1 + ln)), minlength=len(faces)) > 0
    bad |= area2 <= 1e-12
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise GeometryError(
            f"Inset: the distance collapses Face#{faces[i]} (scope {sizes[i, 0]:.3g} x "
            f"{sizes[i, 1]:.3g} m)"
        )
    Q = fr[:, 0] + q[:, :1] * fr[:, 1] + q[:, 1:] * fr[:, 2]
    return P, Q, sign
