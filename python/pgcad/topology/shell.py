"""Shells: sets of faces joined along edges (dimension 2)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from pgcad.errors import GeometryError
from pgcad.geometry import (
    face_components,
    orientation_flips,
    shell_defect,
    shell_volumes,
    shells_closed,
)
from pgcad.shapetype import ShapeType
from pgcad.topology.face import Face, reversed_face
from pgcad.topology.shape import Shape, shape_list

if TYPE_CHECKING:
    from pgcad.shapelist import ShapeList

__all__ = ["Shell"]


class Shell(Shape):
    """An edge-connected set of faces.

    Parameters
    ----------
    faces : iterable of Face
        The faces; every face must share an edge (matched by end positions) with another,
        so that the shell is one connected surface.
    orient : bool
        Reverse faces (new reversed faces replace them, labels copied) so that every
        shared edge runs once in each direction; a closed shell is then turned outward.
        Without it the faces are kept as given, and a shell of mixed orientation is not
        closed (:attr:`is_closed` is False, :class:`Solid` refuses it).

    Raises
    ------
    GeometryError
        No faces, faces of several models, faces not edge-connected, or (``orient``)
        faces that cannot be oriented consistently.

    Examples
    --------
    >>> import pgcad
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
    ...                closed=True))
    >>> closed = pgcad.FaceExtrusion("E", [f]).set_value(1.0).apply().of_type(pgcad.ShapeType.SHELL)
    >>> s = Shell(closed.first.faces)
    >>> len(s.faces), s.is_closed, Shell([f]).is_closed, round(s.volume, 9)
    (5, True, False, 0.5)
    >>> faces = list(closed.first.faces)
    >>> mixed = [pgcad.topology.face.reversed_face(faces[0]), *faces[1:]]
    >>> Shell(mixed).is_closed, Shell(mixed, orient=True).is_closed
    (False, True)
    """

    __slots__ = ()
    shape_type = ShapeType.SHELL

    def __init__(self, faces: Iterable[Face], orient: bool = False) -> None:
        faces = list(faces)
        if not faces:
            raise GeometryError("a Shell needs at least one face")
        if not all(isinstance(f, Face) for f in faces):
            raise GeometryError("a Shell is built from Face objects")
        m = faces[0]._model
        if any(f._model is not m for f in faces):
            raise GeometryError("all faces of a Shell must belong to one model")
        idx = np.array([f._index for f in faces], dtype=np.int64)
        if len(idx) > 1:
            comp = face_components(m, idx)
            if comp.max() > 0:
                lone = faces[int(np.flatnonzero(comp > 0)[0])]
                raise GeometryError(
                    f"the faces of a Shell must be edge-connected: {lone!r} shares no edge "
                    f"with {faces[0]!r} or the faces joined to it"
                )
        if orient:
            flips = orientation_flips(m, idx)
            faces = [reversed_face(f) if fl else f for f, fl in zip(faces, flips, strict=True)]
            idx = np.array([f._index for f in faces], dtype=np.int64)
        self._model = m
        self._index = m.add_shells(np.array([len(idx)]), idx)
        if orient and self.is_closed and self.volume < 0:
            # turn the new shell outward: its face rows are rewritten before anyone saw it
            flipped = [reversed_face(f)._index for f in faces]
            a = m.s_foff.item(self._index)
            m.s_f.writable()[a : a + len(flipped)] = flipped

    @property
    def faces(self) -> ShapeList:
        """The faces, in order."""
        m = self._model
        off = m.s_foff.view()
        idx = m.s_f.view()[off[self._index] : off[self._index + 1]]
        return shape_list(m, np.full(len(idx), 3, np.int8), idx.copy())

    @property
    def is_closed(self) -> bool:
        """Whether the shell is watertight and consistently oriented: every edge is used by
        exactly two faces, once in each direction.

        Edges are matched by their end positions, so faces built from separate but
        coincident vertices count as joined.
        """
        return bool(shells_closed(self._model, np.array([self._index]))[0])

    @property
    def area(self) -> float:
        """Total area of the faces."""
        return float(self._model.f_area.view()[self.faces.indices].sum())

    @property
    def volume(self) -> float:
        """Enclosed volume, positive for an outward-oriented shell, negative for an
        inward one.

        Raises
        ------
        GeometryError
            If the shell is not closed and consistently oriented (no volume is defined).
        """
        if not self.is_closed:
            why = shell_defect(self._model, self._index)
            raise GeometryError(f"{self!r} has no volume: {why}")
        return float(shell_volumes(self._model, np.array([self._index]))[0])
