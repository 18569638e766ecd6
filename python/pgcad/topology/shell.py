"""Shells: sets of faces joined along edges (dimension 2)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from pgcad.errors import GeometryError
from pgcad.shapetype import ShapeType
from pgcad.topology.face import Face
from pgcad.topology.shape import Shape, shape_list

if TYPE_CHECKING:
    from pgcad.shapelist import ShapeList

__all__ = ["Shell"]


class Shell(Shape):
    """A set of faces.

    Examples
    --------
    >>> import pgcad
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
    ...                closed=True))
    >>> closed = pgcad.FaceExtrusion("E", [f]).set_value(1.0).apply().of_type(pgcad.ShapeType.SHELL)
    >>> s = Shell(closed.first.faces)
    >>> len(s.faces), s.is_closed, Shell([f]).is_closed
    (5, True, False)
    """

    __slots__ = ()
    shape_type = ShapeType.SHELL

    def __init__(self, faces: Iterable[Face]) -> None:
        faces = list(faces)
        if not faces:
            raise GeometryError("a Shell needs at least one face")
        if not all(isinstance(f, Face) for f in faces):
            raise GeometryError("a Shell is built from Face objects")
        m = faces[0]._model
        if any(f._model is not m for f in faces):
            raise GeometryError("all faces of a Shell must belong to one model")
        self._model = m
        self._index = m.add_shells(np.array([len(faces)]), np.array([f._index for f in faces]))

    @property
    def faces(self) -> ShapeList:
        """The faces, in order."""
        m = self._model
        off = m.s_foff.view()
        idx = m.s_f.view()[off[self._index] : off[self._index + 1]]
        return shape_list(m, np.full(len(idx), 3, np.int8), idx.copy())

    @property
    def is_closed(self) -> bool:
        """Whether every edge is shared by exactly two faces (a watertight surface).

        Edges are matched by their end positions, so faces built from separate but
        coincident vertices count as joined.
        """
        from pgcad.geometry import shells_closed

        return bool(shells_closed(self._model, np.array([self._index]))[0])

    @property
    def area(self) -> float:
        """Total area of the faces."""
        return float(self._model.f_area.view()[self.faces.indices].sum())

    @property
    def volume(self) -> float:
        """Enclosed volume (meaningful for closed, outward-oriented shells)."""
        from pgcad.geometry import shell_volumes

        return float(shell_volumes(self._model, np.array([self._index]))[0])
