"""MaterialApplication: set the material of shapes (properties, not geometry)."""

from __future__ import annotations

from typing import Any

import numpy as np

from pgcad.material import Material
from pgcad.ops.base import ConstantValue, Operation
from pgcad.shapelist import ShapeList

__all__ = ["MaterialApplication"]


class MaterialApplication(Operation):
    """Set ``material`` on the selected shapes; the value is a :class:`~pgcad.Material`
    (constant or per shape). Returns the input shapes (their materials set).

    Examples
    --------
    >>> import pgcad
    >>> v = pgcad.Vertex(0, 0)
    >>> _ = MaterialApplication("Paint", [v]).set_value(pgcad.Material("red", (1, 0, 0))).apply()
    >>> v.material.name
    'red'
    """

    returns_originals = True

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        m = selected.model
        if isinstance(values, ConstantValue):
            selected.set_material(_check(values.value))
            return ShapeList.from_arrays(m, selected.types[:0], selected.indices[:0])
        ids = np.array([m.material_index(_check(v)) if v is not None else -1 for v in values])
        for t in np.unique(selected.types):
            sel = selected.types == t
            m.material_ids(int(t))[selected.indices[sel]] = ids[sel]
        return ShapeList.from_arrays(m, selected.types[:0], selected.indices[:0])


def _check(v: Any) -> Material:
    if not isinstance(v, Material):
        raise TypeError(f"MaterialApplication needs Material values, got {type(v).__name__}")
    return v
