"""Transformation: transformed copies of shapes."""

from __future__ import annotations

from typing import Any

import numpy as np

from pgcad.copying import copy_shapes
from pgcad.ops.base import ConstantValue, Operation
from pgcad.shapelist import ShapeList
from pgcad.transform import Transform

__all__ = ["Transformation"]


class Transformation(Operation):
    """Make transformed copies of the selected shapes.

    The value is a :class:`~pgcad.Transform`, constant or per shape (e.g. a rotation
    about each shape's own centroid), or a :class:`~pgcad.PerShape` of an ``(n, 4, 4)``
    array of matrices (no Transform object per shape). The copies keep every label of
    the originals (and of their sub-shapes) and get an ``Operation=<tag>`` label; the
    originals are unchanged and are not returned.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Transform, Vertex, Wire, Face
    >>> f = Face(Wire([Vertex(0, 0), Vertex(1, 0), Vertex(1, 1), Vertex(0, 1)], closed=True))
    >>> op = Transformation("Move", [f]).set_value(
    ...     lambda s: Transform.rotation((0, 0, 1), 45, center=s.centroid))
    >>> g = op.apply().first
    >>> g.centroid.is_close(f.centroid), round(g.area, 12), g.labels[-1]["Operation"]
    (True, 1.0, 'Move')
    >>> lift = np.tile(np.eye(4), (1, 1, 1))  # (n, 4, 4): 2 m up
    >>> lift[:, 2, 3] = 2.0
    >>> Transformation("Lift", [f]).set_value(pgcad.PerShape(lift)).apply().first.centroid.z
    2.0
    """

    returns_originals = False

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        if isinstance(values, ConstantValue):
            mats = np.broadcast_to(_check(values.value).matrix, (len(selected), 4, 4))
        elif isinstance(values, np.ndarray) and values.dtype != object:
            mats = _check_matrices(values, len(selected))
        else:
            mats = np.stack([_check(v).matrix for v in values])
        copies = copy_shapes(selected, np.ascontiguousarray(mats))
        copies.add_label(self.label())
        return copies


def _check_matrices(v: np.ndarray, n: int) -> np.ndarray:
    """``(n, 4, 4)`` finite float64 matrices, as a Transform would check each."""
    mats = np.asarray(v, dtype=np.float64)
    if mats.shape != (n, 4, 4) or not np.isfinite(mats).all():
        raise ValueError(
            f"Transformation needs finite (n, 4, 4) matrices, got shape {mats.shape} for {n} shapes"
        )
    return mats


def _check(v: Any) -> Transform:
    if not isinstance(v, Transform):
        raise TypeError(f"Transformation needs Transform values, got {type(v).__name__}")
    return v
