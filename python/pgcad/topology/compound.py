"""Compounds: arbitrary groups of shapes."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from pgcad.errors import GeometryError
from pgcad.shapetype import ShapeType
from pgcad.topology.shape import Shape, shape_list

if TYPE_CHECKING:
    from pgcad.shapelist import ShapeList

__all__ = ["Compound"]


class Compound(Shape):
    """A group of any shapes (compounds included).

    Examples
    --------
    >>> import pgcad
    >>> c = Compound([pgcad.Vertex(0, 0), pgcad.Vertex(1, 1)])
    >>> len(c.members), len(c.vertices)
    (2, 2)
    """

    __slots__ = ()
    shape_type = ShapeType.COMPOUND

    def __init__(self, shapes: Iterable[Shape]) -> None:
        items = list(shapes)
        if not items:
            raise GeometryError("a Compound needs at least one shape")
        for k, s in enumerate(items):
            if not isinstance(s, Shape):
                raise TypeError(f"member {k} of a Compound is {type(s).__name__}, not a Shape")
            if s._model is not items[0]._model:
                raise GeometryError(f"member {k} of a Compound belongs to another model")
        m = items[0]._model
        types = np.array([int(s.shape_type) for s in items], dtype=np.int8)
        idx = np.array([s._index for s in items], dtype=np.int64)
        self._model = m
        self._index = m.add_compounds(np.array([len(items)]), types, idx)

    @property
    def members(self) -> ShapeList:
        """The member shapes, in order."""
        m = self._model
        off = m.c_off.view()
        s = slice(off[self._index], off[self._index + 1])
        return shape_list(m, m.c_t.view()[s].copy(), m.c_i.view()[s].copy())
