"""Faces: planar polygons with holes (dimension 2)."""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad.errors import GeometryError
from pgcad.shapetype import ShapeType
from pgcad.topology.shape import Shape, shape_list, wrap
from pgcad.topology.wire import Wire
from pgcad.vector import Vector

if TYPE_CHECKING:
    from pgcad.shapelist import ShapeList

__all__ = ["Face"]


class Face(Shape):
    """A planar polygon: a closed, non-self-intersecting outer wire and holes inside it.

    The normal follows the right-hand rule of the outer wire's order. Holes may
    be given in either orientation; they are stored running opposite to the
    outer wire (a reversed wire sharing the same edges is made when needed).

    Parameters
    ----------
    outer : Wire
        Closed outer boundary.
    holes : sequence of Wire
        Closed inner boundaries, inside ``outer``, coplanar with it.

    Raises
    ------
    GeometryError
        Open or degenerate wire, fewer than 3 vertices, non-planar, self-intersecting,
        hole outside the outer wire; the message says where.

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
    """

    __slots__ = ()
    shape_type = ShapeType.FACE

    def __init__(self, outer: Wire, holes: Sequence[Wire] = ()) -> None:
        if not isinstance(outer, Wire):
            raise GeometryError(f"Face needs a Wire as outer boundary, got {type(outer).__name__}")
        holes = list(holes)
        m = outer._model
        for k, h in enumerate(holes):
            if not isinstance(h, Wire) or h._model is not m:
                raise GeometryError(f"hole {k} must be a Wire of the same model as the outer wire")
        frame = _check_rings(outer, holes)
        with m.transaction():
            wires = [outer._index]
            for h, ccw in zip(holes, frame.hole_ccw, strict=True):
                wires.append(_reversed_wire(h) if ccw else h._index)
            self._model = m
            self._index = m.add_faces(np.array([len(wires)]), np.array(wires))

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
        """Triangulate the face: vertices ``(n, 3) float64`` and triangles ``(m, 3) uint32``."""
        return self._as_list().triangulate()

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


class _Frame:
    __slots__ = ("hole_ccw", "origin", "x", "y")

    def __init__(self, origin: NDArray, x: NDArray, y: NDArray) -> None:
        self.origin, self.x, self.y = origin, x, y
        self.hole_ccw: list[bool] = []

    def to2d(self, p: NDArray) -> NDArray:
        d = p - self.origin
        return np.stack([d @ self.x, d @ self.y], axis=1)

    def to3d(self, u: float, v: float) -> tuple[float, ...]:
        return tuple(float(c) for c in (self.origin + u * self.x + v * self.y).round(9))


def _ring_positions(w: Wire, what: str) -> NDArray:
    if not w.is_closed:
        raise GeometryError(f"the {what} of a Face must be a closed Wire (Wire#{w.index} is open)")
    p = w.positions
    if len(p) < 3:
        raise GeometryError(f"the {what} (Wire#{w.index}) has {len(p)} vertices; a Face needs >= 3")
    return p


def _check_rings(outer: Wire, holes: list[Wire]) -> _Frame:
    p = _ring_positions(outer, "outer wire")
    c = p - p[0]
    nv = np.cross(c, np.roll(c, -1, axis=0)).sum(axis=0)
    size = float(np.ptp(p, axis=0).max())
    if np.linalg.norm(nv) <= 1e-12 * max(size, 1e-300) ** 2:
        raise GeometryError(f"the outer wire (Wire#{outer.index}) is degenerate: its area is zero")
    n = nv / np.linalg.norm(nv)
    k = int(np.argmax(np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1) > 0))
    x = p[(k + 1) % len(p)] - p[k]
    x = x - (x @ n) * n
    x /= np.linalg.norm(x)
    frame = _Frame(p[0], x, np.cross(n, x))
    tol = 1e-7 * max(size, 1.0)

    def planar(q: NDArray, what: str) -> None:
        dev = np.abs((q - p[0]) @ n)
        j = int(np.argmax(dev))
        if dev[j] > tol:
            raise GeometryError(
                f"the {what} is not planar: vertex {j} at {tuple(q[j].round(9))} is "
                f"{dev[j]:.3g} off the plane of the outer wire"
            )

    planar(p, f"outer wire (Wire#{outer.index})")
    outer2d = frame.to2d(p)
    ring = shapely.LinearRing(outer2d)
    if not ring.is_simple:
        where = _where(shapely.Polygon(outer2d), frame)
        raise GeometryError(f"the outer wire (Wire#{outer.index}) self-intersects{where}")
    holes2d = []
    for i, h in enumerate(holes):
        q = _ring_positions(h, f"hole {i}")
        planar(q, f"hole {i} (Wire#{h.index})")
        q2 = frame.to2d(q)
        if not shapely.LinearRing(q2).is_simple:
            where = _where(shapely.Polygon(q2), frame)
            raise GeometryError(f"hole {i} (Wire#{h.index}) self-intersects{where}")
        frame.hole_ccw.append(bool(shapely.LinearRing(q2).is_ccw))
        holes2d.append(q2)
    if holes2d:
        poly = shapely.Polygon(outer2d, holes2d)
        if not poly.is_valid:
            reason = shapely.is_valid_reason(poly)
            outside = [
                i
                for i, q in enumerate(holes2d)
                if not shapely.Polygon(outer2d).contains(shapely.Polygon(q))
            ]
            what = f"hole {outside[0]} is not inside the outer wire" if outside else "invalid holes"
            raise GeometryError(f"{what}: {_reason(reason, frame)}")
    return frame


def _where(poly: shapely.Polygon, frame: _Frame) -> str:
    return f" ({_reason(shapely.is_valid_reason(poly), frame)})"


def _reason(reason: str, frame: _Frame) -> str:
    m = re.search(r"\[([-\d.eE+]+) ([-\d.eE+]+)\]", reason)
    if not m:
        return reason
    return f"{reason[: m.start()]} at {frame.to3d(float(m.group(1)), float(m.group(2)))}"


def _reversed_wire(w: Wire) -> int:
    """A new wire over the same vertices and edges, in the opposite direction."""
    m = w._model
    vo, eo = m.w_voff.view(), m.w_eoff.view()
    v = m.w_v.view()[vo[w.index] : vo[w.index + 1]]
    e = m.w_e.view()[eo[w.index] : eo[w.index + 1]]
    rv = np.concatenate([v[:1], v[:0:-1]])
    re_ = e[::-1].copy()
    return m.add_wires(np.array([len(rv)]), rv, np.array([len(re_)]), re_, True)
