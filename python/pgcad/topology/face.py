"""Faces: planar polygons with holes (dimension 2)."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from pgcad.errors import GeometryError
from pgcad.shapetype import ShapeType
from pgcad.topology.shape import Shape, shape_list, wrap
from pgcad.topology.wire import Wire, wire_from_vertices
from pgcad.validation import GeometryWarning, check_face, check_flat_ring, check_ring
from pgcad.vector import Vector

if TYPE_CHECKING:
    from pgcad.shapelist import ShapeList

__all__ = ["Face", "reversed_face"]


class Face(Shape):
    """A planar polygon: a closed, non-self-intersecting outer wire and holes inside it.

    The normal follows the right-hand rule of the outer wire's order. Holes may
    be given in either orientation; they are stored running opposite to the
    outer wire (a reversed wire sharing the same edges is made when needed).

    An open wire whose ends are distinct vertices is closed by an edge from its last
    vertex back to its first, as in the paper: ``F1 = Face(Wire(L1))``; the face's
    outer wire is then a new closed wire over the same vertices.

    Rings are checked by :mod:`pgcad.validation` (the same checks as the bulk builders):
    consecutive duplicate corners and spikes are removed (a :class:`GeometryWarning`
    says how many; the face then has a new wire without them), everything else that is
    not a valid planar polygon is refused.

    Parameters
    ----------
    outer : Wire
        Outer boundary (closed, or open with distinct ends).
    holes : sequence of Wire
        Inner boundaries, inside ``outer``, coplanar with it.

    Raises
    ------
    GeometryError
        Fewer than 3 distinct vertices, zero area, non-planar, self-intersecting, hole
        outside the outer wire or overlapping another hole; the message says where.

    Examples
    --------
    >>> from pgcad import Vertex, Wire
    >>> sq = lambda a, b: Wire([Vertex(a, a, 0), Vertex(b, a, 0), Vertex(b, b, 0), Vertex(a, b, 0)],
    ...                        closed=True)
    >>> f = Face(sq(0, 10), holes=[sq(4, 6)])
    >>> f.area, f.normal, f.centroid
    (96.0, Vector(0.0, 0.0, 1.0), Vector(5.0, 5.0, 0.0))
    >>> len(f.holes), len(f.edges)
    (1, 8)

    The paper's equations 1-3, literally:

    >>> L1 = [Vertex(0, 0, 0), Vertex(0, 5, 0), Vertex(5, 5, 0), Vertex(5, 0, 0)]
    >>> W1 = Wire(L1)
    >>> F1 = Face(W1)
    >>> W1.is_closed, F1.outer.is_closed, F1.area, len(F1.edges)
    (False, True, 25.0, 4)
    """

    __slots__ = ()
    shape_type = ShapeType.FACE

    def __init__(self, outer: Wire, holes: Sequence[Wire] = ()) -> None:
        if not isinstance(outer, Wire):
            raise GeometryError(f"Face needs a Wire as outer boundary, got {type(outer).__name__}")
        m = outer._model
        wi = outer._index
        if holes:
            self._model = m
            self._index = _face_with_holes(outer, list(holes))
            return
        verts = m.wire_vertices(wi)
        closed = m.w_closed.item(wi)
        if not closed and len(verts) < 3:
            raise GeometryError(
                f"the outer wire (Wire#{wi}) is open with {len(verts)} vertices; a Face needs >= 3"
            )
        points = m.positions(verts)
        if closed:
            flat = check_flat_ring(points)  # a horizontal ring with nothing to repair
            if flat is not None:
                nz, area, cx, cy, cz = flat
                self._model = m
                self._index = m.add_face([wi], (0.0, 0.0, nz), area, (cx, cy, cz))
                return
        try:
            fix = check_ring(points)
        except GeometryError as e:
            raise GeometryError(f"the outer wire (Wire#{wi}) {e}") from None
        if fix.removed:
            _warn_repair(fix.removed, wi)
            wi = wire_from_vertices(m, [verts[k] for k in fix.kept], True)
        elif not closed:
            wi = wire_from_vertices(m, verts, True)
        self._model = m
        self._index = m.add_face([wi], fix.normal, fix.area, fix.centroid)

    @property
    def outer(self) -> Wire:
        """The outer wire."""
        m = self._model
        return wrap(m, 2, int(m.f_w.view()[m.f_woff.view()[self._index]]))  # type: ignore[return-value]

    @property
    def holes(self) -> ShapeList:
        """The hole wires (running opposite to the outer wire)."""
        m = self._model
        off = m.f_woff.view()
        idx = m.f_w.view()[off[self._index] + 1 : off[self._index + 1]]
        return shape_list(m, np.full(len(idx), 2, np.int8), idx.copy())

    @property
    def area(self) -> float:
        """Area, holes subtracted."""
        return float(self._model.f_area.view()[self._index])

    @property
    def normal(self) -> Vector:
        """Unit normal (right-hand rule of the outer wire)."""
        return Vector(self._model.f_normal.view()[self._index])

    @property
    def centroid(self) -> Vector:
        """Area centroid (holes accounted for)."""
        return Vector(self._model.f_centroid.view()[self._index])

    @property
    def uvs(self) -> NDArray[np.float64] | None:
        """``(c, 2) float64`` texture coordinates per corner (ring by ring), or ``None``."""
        m = self._model
        start = int(m.uv_start.view()[self._index])
        if start < 0:
            return None
        n = len(self.outer.vertices) + sum(len(h.vertices) for h in self.holes)
        return m.uv_data.view()[start : start + n].copy()

    def triangulate(self) -> tuple[NDArray[np.float64], NDArray[np.uint32]]:
        """Triangulate the face: vertices ``(n, 3) float64`` and triangles ``(m, 3) uint32``.

        Examples
        --------
        >>> import pgcad
        >>> sq = [pgcad.Vertex(0, 0), pgcad.Vertex(2, 0), pgcad.Vertex(2, 2), pgcad.Vertex(0, 2)]
        >>> verts, tris = pgcad.Face(pgcad.Wire(sq, closed=True)).triangulate()
        >>> verts.shape, verts.dtype, tris.shape, tris.dtype
        ((4, 3), dtype('float64'), (2, 3), dtype('uint32'))
        """
        return self.as_list().triangulate()

    @property
    def __geo_interface__(self) -> dict[str, object]:
        """The face as a GeoJSON-like ``Polygon`` (the ``__geo_interface__`` protocol).

        Coordinates are ``(x, y, z)`` in the model's CRS (``local + model.origin``),
        each ring closed, outer ring first, so ``shapely.geometry.shape(face)`` works.

        Examples
        --------
        >>> from pgcad import Vertex, Wire
        >>> f = Face(Wire([Vertex(0, 0), Vertex(2, 0), Vertex(0, 2)], closed=True))
        >>> f.__geo_interface__["coordinates"][0]
        ((0.0, 0.0, 0.0), (2.0, 0.0, 0.0), (0.0, 2.0, 0.0), (0.0, 0.0, 0.0))
        """
        from pgcad.geometry import face_corners

        m = self._model
        verts, lengths, _rf, _rn = face_corners(m, np.array([self._index]))
        p = (m.pos.view()[verts] + np.asarray(m.origin, dtype=np.float64)).tolist()
        rings, at = [], 0
        for n in lengths.tolist():
            ring = [tuple(c) for c in p[at : at + n]]
            rings.append((*ring, ring[0]))
            at += n
        return {"type": "Polygon", "coordinates": tuple(rings)}


def _warn_repair(removed: int, wire: int) -> None:
    warnings.warn(
        f"Face: {removed} duplicate or spike corner(s) of Wire#{wire} removed",
        GeometryWarning,
        stacklevel=3,
    )


def _face_with_holes(outer: Wire, holes: list[Wire]) -> int:
    """Validate (:func:`pgcad.validation.check_face`) and store a face with holes."""
    m = outer._model
    for k, h in enumerate(holes):
        if not isinstance(h, Wire) or h._model is not m:
            raise GeometryError(f"hole {k} must be a Wire of the same model as the outer wire")
    wires = [outer, *holes]
    rings = [m.wire_vertices(w._index) for w in wires]
    for k, (w, r) in enumerate(zip(wires, rings, strict=True)):
        if len(r) < 3:
            what = "the outer wire" if k == 0 else f"hole {k - 1}"
            raise GeometryError(f"{what} (Wire#{w.index}) has {len(r)} vertices; a Face needs >= 3")
    try:
        fix = check_face([m.positions(r) for r in rings])
    except GeometryError as e:
        names = ", ".join(f"Wire#{w.index}" for w in wires)
        raise GeometryError(f"Face ({names}): {e}") from None
    out = []
    for k, (w, r, kept) in enumerate(zip(wires, rings, fix.kept, strict=True)):
        flip = k > 0 and fix.hole_flip[k - 1]
        if len(kept) == len(r) and m.w_closed.item(w.index):
            out.append(_reversed_wire(w) if flip else w.index)
        else:
            vs = [r[i] for i in kept]
            out.append(wire_from_vertices(m, [vs[0], *vs[:0:-1]] if flip else vs, True))
    if fix.removed:
        _warn_repair(fix.removed, outer.index)
    return m.add_face(out, fix.normal, fix.area, fix.centroid)


def _reversed_wire(w: Wire) -> int:
    """A new wire over the same vertices and edges, in the opposite direction."""
    m = w._model
    v = m.wire_vertices(w.index)
    a, b = m.w_eoff.item(w.index), m.w_eoff.item(w.index + 1)
    e = m.w_e.items(a, b)
    return m.add_wire([v[0], *v[:0:-1]], e[::-1], True)


def reversed_face(f: Face) -> Face:
    """A new face over the same vertices and edges with every ring reversed (normal
    negated); labels are copied.

    Examples
    --------
    >>> import pgcad
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
    ...                           closed=True))
    >>> f.add_label(Kind="roof")
    >>> r = reversed_face(f)
    >>> f.normal.z, r.normal.z, r.labels.get("Kind")
    (1.0, -1.0, 'roof')
    """
    m = f._model
    a, b = m.f_woff.item(f._index), m.f_woff.item(f._index + 1)
    wires = [_reversed_wire(wrap(m, 2, w)) for w in m.f_w.items(a, b)]  # type: ignore[arg-type]
    nx, ny, nz = m.f_normal.item(f._index)
    i = m.add_face(
        wires, (-nx, -ny, -nz), m.f_area.item(f._index), tuple(m.f_centroid.item(f._index))
    )
    m.labels.copy_labels(int(ShapeType.FACE), np.array([f._index]), np.array([i]))
    return wrap(m, 3, i)  # type: ignore[return-value]
