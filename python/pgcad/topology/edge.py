"""Edges: unoriented straight segments between two vertices (dimension 1)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from pgcad.errors import GeometryError
from pgcad.shapetype import ShapeType
from pgcad.topology.shape import Shape, shape_list
from pgcad.topology.vertex import Vertex

if TYPE_CHECKING:
    from pgcad.model import Model
    from pgcad.shapelist import ShapeList

__all__ = ["Edge", "edge_between", "edge_index"]


def edge_between(a: Vertex, b: Vertex) -> int:
    """Index of the edge joining two vertices, reusing one built interactively before.

    Examples
    --------
    >>> import pgcad
    >>> a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
    >>> e = pgcad.Edge(a, b)
    >>> edge_between(a, b) == e.index, edge_between(b, a) == e.index
    (True, True)
    """
    m = a._model
    if b._model is not m:
        raise GeometryError(f"{a!r} and {b!r} belong to different models")
    if a._index == b._index:
        raise GeometryError(f"an edge needs two distinct vertices, got {a!r} twice")
    return edge_index(m, a._index, b._index)


def edge_index(m: Model, a: int, b: int) -> int:
    """Index of the edge joining vertex indices ``a`` and ``b`` (distinct), reusing one
    built interactively before (``m.edge_lookup``).

    Examples
    --------
    >>> import pgcad
    >>> a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
    >>> i = edge_index(a.model, a.index, b.index)
    >>> i == edge_index(a.model, b.index, a.index) == pgcad.Edge(a, b).index
    True
    """
    key = (a, b) if a < b else (b, a)
    e = m.edge_lookup.get(key)
    if e is None:
        e = m.edge_lookup[key] = m.ev.append((a, b))
    return e


class Edge(Shape):
    """A straight segment between two vertices (unoriented).

    Building an edge between two vertices that an interactively built edge
    already joins returns that edge: sub-shapes are shared, not copied.

    Examples
    --------
    >>> a, b = Vertex(0, 0, 0), Vertex(3, 4, 0)
    >>> e = Edge(a, b)
    >>> e.length, e == Edge(b, a)
    (5.0, True)
    """

    __slots__ = ()
    shape_type = ShapeType.EDGE

    def __init__(self, v1: Vertex, v2: Vertex) -> None:
        if not isinstance(v1, Vertex) or not isinstance(v2, Vertex):
            raise GeometryError("Edge(v1, v2) needs two Vertex objects")
        self._model = v1._model
        self._index = edge_between(v1, v2)

    @property
    def vertices(self) -> ShapeList:
        """The two end vertices."""
        ev = self._model.ev.view()[self._index]
        return shape_list(self._model, np.zeros(2, np.int8), ev.astype(np.int64))

    @property
    def length(self) -> float:
        """Length of the segment."""
        a, b = self._model.ev.view()[self._index]
        p = self._model.pos.view()
        return float(np.linalg.norm(p[b] - p[a]))
