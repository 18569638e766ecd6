"""Wires: connected, ordered chains of edges, open or closed (dimension 1)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from pgcad.errors import GeometryError
from pgcad.shapetype import ShapeType
from pgcad.topology.edge import Edge
from pgcad.topology.shape import Shape, shape_list
from pgcad.topology.vertex import Vertex

if TYPE_CHECKING:
    from pgcad.model import Model
    from pgcad.shapelist import ShapeList

__all__ = ["Wire", "wire_from_vertices"]


class Wire(Shape):
    """An ordered chain of edges.

    Parameters
    ----------
    items : sequence of Vertex or of Edge
        Vertices in order (edges are made between neighbours), or connected edges in order.
    closed : bool
        Close the chain (an edge from the last vertex back to the first). A chain of edges
        that returns to its start is closed anyway.

    Examples
    --------
    >>> W1 = Wire([Vertex(0, 0, 0), Vertex(0, 5, 0), Vertex(5, 0, 0)], closed=True)
    >>> len(W1.edges), len(W1.vertices), W1.is_closed
    (3, 3, True)
    """

    __slots__ = ()
    shape_type = ShapeType.WIRE

    def __init__(self, items: Sequence[Vertex] | Sequence[Edge], closed: bool = False) -> None:
        items = list(items)  # type: ignore[assignment]
        if not items:
            raise GeometryError("a Wire needs at least one edge or two vertices")
        model = items[0]._model
        if isinstance(items[0], Vertex):
            verts = [v._index for v in items if isinstance(v, Vertex) and v._model is model]
            if len(verts) != len(items):
                _refuse_mixed(items, model)
            if len(verts) > 2 and verts[0] == verts[-1]:
                verts.pop()
                closed = True
            if len(verts) < 2:
                raise GeometryError("a Wire needs at least two vertices")
            if closed and len(verts) < 3:
                raise GeometryError(f"a closed Wire needs at least 3 vertices, got {len(verts)}")
            self._model = model
            self._index = wire_from_vertices(model, verts, closed)
            return
        if not all(isinstance(i, Edge) for i in items):
            raise GeometryError(
                "a Wire is built from Vertex objects or from Edge objects, not both"
            )
        if any(i._model is not model for i in items):
            raise GeometryError("all shapes of a Wire must belong to one model")
        verts, edges, closed = _chain(model, [e._index for e in items], closed)
        if closed and len(verts) < 3:
            raise GeometryError(f"a closed Wire needs at least 3 vertices, got {len(verts)}")
        self._model = model
        self._index = model.add_wire(verts, edges, closed)

    @property
    def is_closed(self) -> bool:
        """Whether the last vertex connects back to the first."""
        return bool(self._model.w_closed.view()[self._index])

    @property
    def vertices(self) -> ShapeList:
        """The vertices in wire order."""
        m, i = self._model, self._index
        off = m.w_voff.view()
        idx = m.w_v.view()[off[i] : off[i + 1]]
        return shape_list(m, np.zeros(len(idx), np.int8), idx.copy())

    @property
    def edges(self) -> ShapeList:
        """The edges in wire order."""
        m, i = self._model, self._index
        off = m.w_eoff.view()
        idx = m.w_e.view()[off[i] : off[i + 1]]
        return shape_list(m, np.ones(len(idx), np.int8), idx.copy())

    @property
    def positions(self) -> np.ndarray:
        """``(n, 3) float64`` vertex coordinates in wire order."""
        return self._model.pos.view()[self.vertices.indices]


def wire_from_vertices(model: Model, verts: list[int], closed: bool) -> int:
    """Store a wire through vertex indices ``verts`` (edges shared with the wires built
    one at a time before); return its index.

    Raises
    ------
    GeometryError
        Two consecutive vertices are the same vertex.

    Examples
    --------
    >>> import pgcad
    >>> vs = [pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)]
    >>> m = vs[0].model
    >>> w = wire_from_vertices(m, [v.index for v in vs], closed=True)
    >>> m.wire_vertices(w) == [v.index for v in vs]
    True
    """
    ends = verts[1:] + verts[:1] if closed else verts[1:]
    edges = []
    lookup = model.edge_lookup
    fresh = len(model.ev)
    new: list[tuple[int, int]] = []
    for a, b in zip(verts, ends, strict=False):
        if a == b:
            for _ in new:  # forget the edges this call made
                lookup.popitem()
            raise GeometryError(
                f"an edge needs two distinct vertices, got Vertex#{a} twice in a row"
            )
        e = lookup.setdefault((a, b) if a < b else (b, a), fresh)
        if e == fresh:
            new.append((a, b))
            fresh += 1
        edges.append(e)
    if new:
        model.ev.append_many(new)
    return model.add_wire(verts, edges, closed)


def _refuse_mixed(items: Sequence[Shape], model: Model) -> None:
    """Say why a list starting with a vertex cannot make a Wire."""
    for v in items:
        if not isinstance(v, Vertex):
            raise GeometryError(
                "a Wire is built from Vertex objects or from Edge objects, not both"
            )
        if v._model is not model:
            raise GeometryError("all shapes of a Wire must belong to one model")


def _chain(model, edges: list[int], closed: bool) -> tuple[list[int], list[int], bool]:  # type: ignore[no-untyped-def]
    """Order the vertices of a connected chain of edges."""
    ev = model.ev.view()
    if len(edges) == 1:
        a, b = (int(x) for x in ev[edges[0]])
        if closed:
            raise GeometryError("a closed Wire needs at least 3 edges")
        return [a, b], edges, False
    a0, b0 = (int(x) for x in ev[edges[0]])
    a1, b1 = (int(x) for x in ev[edges[1]])
    start = a0 if b0 in (a1, b1) else b0
    verts = [start]
    cur = start
    for k, e in enumerate(edges):
        a, b = (int(x) for x in ev[e])
        if cur == a:
            cur = b
        elif cur == b:
            cur = a
        else:
            raise GeometryError(f"edges {k - 1} and {k} of the Wire are not connected")
        verts.append(cur)
    if verts[-1] == verts[0]:
        return verts[:-1], edges, True
    if closed:
        raise GeometryError("closed=True but the edges do not return to their start")
    return verts, edges, False
