"""Exceptions raised by pgcad."""

from __future__ import annotations

__all__ = ["GeometryError", "PgcadError"]


class PgcadError(Exception):
    """Base class of every error pgcad raises on purpose."""


class GeometryError(PgcadError, ValueError):
    """Invalid geometry: the message says what is wrong and where.

    Examples
    --------
    >>> import pgcad
    >>> try:
    ...     pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0, 0), pgcad.Vertex(1, 0, 0)]))
    ... except pgcad.GeometryError as e:
    ...     print(type(e).__name__)
    GeometryError
    """
