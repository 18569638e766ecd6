"""CityJSON: writer (2.0) and reader (1.0, 1.1, 2.0 and CityJSONSeq) of city objects.

Writing (:func:`write`): one ``Building`` per top-level shape, or per value of a label key
(``group_by=``), with ``BuildingPart`` children when labels say so. Geometry is a
``Solid`` for closed shells and solids, a ``MultiSolid`` for several (where the schema
allows it), a ``MultiSurface`` otherwise; faces with holes become surfaces with inner
rings. Face labels become semantic surfaces (``RoofSurface``, ``WallSurface``,
``GroundSurface``), shape labels become attributes, ``model.crs`` the reference system,
materials and textured UVs the appearance; vertices are real-world coordinates
(``local + model.origin``), deduplicated and quantized (``scale``).

Reading (:func:`read`): every CityObject geometry becomes a :class:`~pgcad.Shell`
(a :class:`~pgcad.Solid` when closed, a :class:`~pgcad.Compound` for multi-solids) in a
new model whose ``origin`` is the dataset's ``translate``, labelled with the object's
attributes plus ``CityObjectId``, ``CityObjectType`` and ``lod``; faces carry
``SemanticType`` and ``Location`` labels, materials and UVs. Non-planar surfaces are
triangulated, degenerate ones skipped, and everything is counted in
``model.meta["cityjson"]["report"]``.

Labels used (both directions)
-----------------------------
shape  ``CityObjectId``, ``CityObjectType``, ``lod``, ``CityObjectParent`` (id of the
       parent object), ``CityObjectChildren`` (comma-separated ids), ``GeometryType``
face   ``SemanticType`` (the CityJSON type), ``Location`` (``Roof``/``Side``/``Bottom``),
       ``RoofPart`` (present: roof, ``Gable``: wall), ``Triangulated``
"""

from __future__ import annotations

import warnings
from typing import Any

from pgcad.io.cityjson.city import INTERNAL_KEYS, city_labels, uses_city_labels
from pgcad.io.cityjson.flatten import MAX_ATTRIBUTE_DEPTH
from pgcad.io.cityjson.metadata import crs_from_reference_system, reference_system
from pgcad.io.cityjson.reader import MAX_COORDINATE, READ_COUNTS, read
from pgcad.io.cityjson.semantics import RESERVED_KEYS, SEMANTIC_LOCATION, SEMANTIC_TYPES
from pgcad.io.cityjson.writer import write
from pgcad.io.report import ImportReport

__all__ = [
    "INTERNAL_KEYS",
    "MAX_ATTRIBUTE_DEPTH",
    "MAX_COORDINATE",
    "READ_COUNTS",
    "RESERVED_KEYS",
    "SEMANTIC_LOCATION",
    "SEMANTIC_TYPES",
    "city_labels",
    "crs_from_reference_system",
    "read",
    "reference_system",
    "uses_city_labels",
    "write",
]


def __getattr__(name: str) -> Any:
    if name == "ReadReport":  # merged into ImportReport (counts in ``report.counts``)
        msg = "pgcad.io.cityjson.ReadReport is deprecated: read() fills an ImportReport"
        warnings.warn(msg, DeprecationWarning, stacklevel=2)
        return ImportReport
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
