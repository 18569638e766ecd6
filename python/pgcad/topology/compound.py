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
        from pgcad.shapelist import ShapeList

        lst = ShapeList(shapes)
        if len(lst) == 0:
            raise GeometryError("a Compound needs at least one shape")
        m = lst.model
        self._model = m
        self._index = m.add_compounds(np.array([len(lst)]), lst.types, lst.indices)

    @property
    def members(self) -> ShapeList:
        """The member shapes, in order."""
        m = self._model
        off = m.c_off.view()
        s = slice(off[self._index], off[self._index + 1])
        return shape_list(m, m.c_t.view()[s].copy(), m.c_i.view()[s].copy())
