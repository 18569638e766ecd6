"""Vertices: points in space (dimension 0)."""

from __future__ import annotations

from math import isfinite
from typing import TYPE_CHECKING

from pgcad.errors import GeometryError
from pgcad.model import current_model
from pgcad.shapetype import ShapeType
from pgcad.topology.shape import Shape
from pgcad.vector import Vector

if TYPE_CHECKING:
    from pgcad.model import Model

__all__ = ["Vertex"]


class Vertex(Shape):
    """A point.

    Parameters
    ----------
    x, y, z : float
        Coordinates (finite).
    model : Model, optional
        Where to store it; the current model by default.

    Examples
    --------
    >>> Vertex(1, 2, 3).position
    Vector(1.0, 2.0, 3.0)
    """

    __slots__ = ()
    shape_type = ShapeType.VERTEX

    def __init__(self, x: float, y: float, z: float = 0.0, *, model: Model | None = None) -> None:
        x, y, z = float(x), float(y), float(z)
        # one test for the usual case: a sum of finite values times zero is zero, an
        # infinity or NaN anywhere makes it NaN (an overflowing sum is re-checked)
        if (x + y + z) * 0.0 != 0.0 and not (isfinite(x) and isfinite(y) and isfinite(z)):
            raise GeometryError(f"Vertex coordinates must be finite, got {(x, y, z)}")
        m = model or current_model()
        self._model = m
        self._index = m.pos.append((x, y, z))

    @property
    def position(self) -> Vector:
        """The coordinates."""
        return Vector(self._model.pos.view()[self._index])
