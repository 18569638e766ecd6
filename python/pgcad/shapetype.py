"""The kinds of shape of the topology, ordered by dimension."""

from __future__ import annotations

from enum import IntEnum

__all__ = ["ShapeType"]


class ShapeType(IntEnum):
    """The seven kinds of shape, as in Open CASCADE and OGC Simple Features.

    Examples
    --------
    >>> ShapeType.FACE > ShapeType.EDGE
    True
    >>> ShapeType["SHELL"].name
    'SHELL'
    """

    VERTEX = 0
    EDGE = 1
    WIRE = 2
    FACE = 3
    SHELL = 4
    SOLID = 5
    COMPOUND = 6
