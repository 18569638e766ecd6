"""Solids: volumes bounded by closed shells (dimension 3)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from pgcad.errors import GeometryError
from pgcad.geometry import shell_defect
from pgcad.shapetype import ShapeType
from pgcad.topology.shape import Shape, shape_list
from pgcad.topology.shell import Shell

if TYPE_CHECKING:
    from pgcad.shapelist import ShapeList

__all__ = ["Solid"]


class Solid(Shape):
    """A volume bounded by a closed outer shell (and optional closed void shells).

    Raises
    ------
    GeometryError
        If a shell is not closed and consistently oriented (naming the faces at fault).

    Examples
    --------
    >>> import pgcad
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0), pgcad.Vertex(2, 2),
    ...                pgcad.Vertex(0, 2)], closed=True))
    >>> shell = pgcad.FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(pgcad.ShapeType.SHELL)
    >>> Solid(shell.first).volume
    12.0
    """

    __slots__ = ()
    shape_type = ShapeType.SOLID

    def __init__(self, shell: Shell, voids: Sequence[Shell] = ()) -> None:
        shells = [shell, *voids]
        for k, s in enumerate(shells):
            if not isinstance(s, Shell):
                raise GeometryError(f"Solid needs Shell objects, got {type(s).__name__}")
            if not s.is_closed:
                what = "outer shell" if k == 0 else f"void shell {k - 1}"
                why = shell_defect(s._model, s._index)
                raise GeometryError(f"the {what} of a Solid (Shell#{s.index}) is not closed: {why}")
        m = shell._model
        self._model = m
        self._index = m.add_solids(np.array([len(shells)]), np.array([s._index for s in shells]))

    @property
    def shells(self) -> ShapeList:
        """The shells (outer first)."""
        m = self._model
        off = m.so_soff.view()
        idx = m.so_s.view()[off[self._index] : off[self._index + 1]]
        return shape_list(m, np.full(len(idx), 4, np.int8), idx.copy())

    @property
    def volume(self) -> float:
        """Enclosed volume: the outer shell's minus the voids'."""
        from pgcad.geometry import shell_volumes

        v = shell_volumes(self._model, self.shells.indices)
        return float(abs(v[0]) - np.abs(v[1:]).sum())
