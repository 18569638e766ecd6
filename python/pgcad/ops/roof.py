"""RoofConstruction: closed, fully labelled roof shells on footprint faces.

The operation; the machinery (kinds, footprint analysis, skeleton bands, assembly,
fallbacks) is the package :mod:`pgcad.roofs`, whose documentation describes how each
kind is built, the fallbacks (``RoofStatus``) and the labels. The public names of
:mod:`pgcad.roofs` are re-exported here.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pgcad.ops.base import Operation
from pgcad.roofs import KINDS, STATUSES, Roof, as_roof, build_roofs, gable_edges
from pgcad.roofs import skeleton_available as skeleton_available
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = [
    "KINDS",
    "STATUSES",
    "Roof",
    "RoofConstruction",
    "build_roofs",
    "gable_edges",
    "skeleton_available",
]


class RoofConstruction(Operation):
    """Build one closed roof shell on each operated face.

    The value is a :class:`Roof`, a kind string (``"hipped"``), a per-face callable
    returning either, or an ``F`` expression giving kind strings per face (e.g.
    ``F.label("roof:shape")``; missing values mean ``flat``, as in OSM). ``apply()``
    returns the ignored shapes, the operated faces (unchanged) and one new
    :class:`~pgcad.Shell` per face. See :mod:`pgcad.roofs` for how each kind is built,
    the fallbacks and the labels. A footprint whose roof cannot be built as asked gets a
    simpler, labelled one (``RoofFallback``, ``RoofStatus``): it never fails the batch.
    ``Roof(kind, orientation="auto")`` chooses each ridge (a skillion's downhill
    direction) from the other footprints of the operation, the model's building
    footprints and its roads (:mod:`pgcad.roofs.context`, ``RoofOrientationReason``).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, Vertex, Wire, ShapeType
    >>> f = Face(Wire([Vertex(0, 0), Vertex(8, 0), Vertex(8, 4), Vertex(0, 4)], closed=True))
    >>> out = RoofConstruction("Roof1", [f]).set_value(Roof("gabled", pitch=45)).apply()
    >>> roof = out.of_type(ShapeType.SHELL).first
    >>> roof.is_closed, round(roof.volume, 6), roof.labels[-1]["RoofKind"]
    (True, 32.0, 'gabled')
    >>> parts = roof.faces.label_values("RoofPart")
    >>> sorted(str(p) for p in parts)
    ['Gable', 'Gable', 'None', 'Slope', 'Slope']
    >>> sorted(set(roof.edges.label_values("RoofEdge")) - {None})
    ['Eave', 'Rake', 'Ridge']
    """

    acts_on = (ShapeType.FACE,)
    default_value = Roof("gabled")

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        if isinstance(values, np.ndarray) and values.dtype != object:
            raise TypeError("RoofConstruction values are Roof objects or kind strings, not numbers")
        values = list(values)
        if len(set(map(id, values))) <= 1:  # one value for every face: convert it once
            roofs = [as_roof(values[0])] * len(values) if values else []
        else:
            # one conversion per distinct value object (the dict keeps each value alive,
            # so its id is not reused)
            made: dict[int, tuple[Any, Roof]] = {}
            roofs = []
            for v in values:
                hit = made.get(id(v))
                if hit is None:
                    hit = made[id(v)] = (v, as_roof(v))
                roofs.append(hit[1])
        return build_roofs(selected, roofs, self.label(), inherit=self.inherit_labels)
