"""CityJSON semantic surfaces and object types: face labels <-> ``RoofSurface``,
``WallSurface``, ``GroundSurface`` and the geometry kinds each object type allows.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad.io.cityjson.common import json_safe
from pgcad.io.cityjson.labelcodes import label_codes
from pgcad.shapelist import ShapeList

#: Shape label keys with a meaning for CityJSON (not written as attributes).
RESERVED_KEYS = frozenset(
    {"CityObjectId", "CityObjectType", "CityObjectParent", "CityObjectChildren", "lod",
     "GeometryType"}
)  # fmt: skip


#: CityJSON semantic surface type -> pgcad ``Location`` label.
SEMANTIC_LOCATION = {
    "RoofSurface": "Roof",
    "WallSurface": "Side",
    "GroundSurface": "Bottom",
    "OuterCeilingSurface": "Side",
    "OuterFloorSurface": "Bottom",
}


#: The semantic surface types of CityJSON 2.0 (extensions: ``+Name``).
SEMANTIC_TYPES = frozenset(
    {"RoofSurface", "GroundSurface", "WallSurface", "ClosureSurface", "OuterCeilingSurface",
     "OuterFloorSurface", "Window", "Door", "InteriorWallSurface", "CeilingSurface",
     "FloorSurface", "WaterSurface", "WaterGroundSurface", "WaterClosureSurface", "TrafficArea",
     "AuxiliaryTrafficArea", "TransportationHole", "TransportationMarking"}
)  # fmt: skip


_LOCATION_SEMANTIC = {"Roof": "RoofSurface", "Top": "RoofSurface", "Side": "WallSurface",
                      "Bottom": "GroundSurface"}  # fmt: skip


BUILDING_TYPES = frozenset({"Building", "BuildingPart", "BuildingInstallation",
                             "BuildingConstructiveElement", "BuildingStorey", "BuildingRoom",
                             "BuildingUnit"})  # fmt: skip


# Geometry types the CityJSON 2.0 schema does not allow for some CityObject types.
NO_SOLID = frozenset({"Road", "Railway", "TransportSquare", "Waterway", "LandUse", "TINRelief"})


NO_MULTISOLID = NO_SOLID | {"Building", "BuildingPart", "BuildingRoom", "BuildingUnit",
                              "BuildingStorey", "Tunnel", "TunnelPart", "TunnelHollowSpace",
                              "Bridge", "BridgePart", "BridgeRoom", "WaterBody"}  # fmt: skip


PART_OF = {"BuildingPart": "Building", "BuildingInstallation": "Building",
           "BridgePart": "Bridge", "TunnelPart": "Tunnel"}  # fmt: skip


def surface_semantics(faces: ShapeList) -> tuple[list[str | None], NDArray[np.bool_]]:
    """The CityJSON semantic type of each face from its labels (``SemanticType``, else
    ``Kind=Window/Door``, ``RoofPart``, ``Location``), and whether the face hints at a
    LoD 2 roof (``Location=Roof`` or a ``RoofPart`` label). See
    :func:`surface_semantic_codes` (the same as codes)."""
    names, codes, roof = surface_semantic_codes(faces)
    table = np.array([*names, None], dtype=object)
    return table[codes].tolist(), roof


def surface_semantic_codes(
    faces: ShapeList,
) -> tuple[list[str], NDArray[np.int64], NDArray[np.bool_]]:
    """:func:`surface_semantics` as codes: the distinct types, each face's index into
    them (-1: none) ``(n,)`` and the roof hint ``(n,)``. Decided per distinct label
    value, so the cost per face is a few array lookups.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, Vertex, Wire
    >>> f = Face(Wire([Vertex(0, 0), Vertex(1, 0), Vertex(0, 1)], closed=True))
    >>> f.add_label(Location="Bottom")
    >>> names, codes, roof = surface_semantic_codes(pgcad.ShapeList([f]))
    >>> [names[c] for c in codes], roof.tolist()
    (['GroundSurface'], [False])
    """
    n = len(faces)
    if not n:
        return [], np.zeros(0, dtype=np.int64), np.zeros(0, dtype=bool)
    index: dict[str, int] = {}

    def codes_of(values: list[Any]) -> NDArray[np.int64]:
        """Codes of a category list, one more entry (-1) for the absent value."""
        return np.array(
            [-1 if x is None else index.setdefault(x, len(index)) for x in values] + [-1],
            dtype=np.int64,
        )

    (sc, si), (lc, li), (rc, ri) = (
        label_codes(faces, k) for k in ("SemanticType", "Location", "RoofPart")
    )
    ok_type = [isinstance(x, str) and (x in SEMANTIC_TYPES or bool(re.fullmatch(r"\+\w+", x)))
               for x in sc]  # fmt: skip
    valid = np.array([*ok_type, False], dtype=bool)[si]
    gable = np.array([x == "Gable" for x in rc], dtype=bool)[ri]
    has_rp = np.array([x is not None for x in rc], dtype=bool)[ri]
    loc_sem = codes_of([_LOCATION_SEMANTIC.get(x) if isinstance(x, str) else None for x in lc])[li]
    out = codes_of([x if ok else None for x, ok in zip(sc, ok_type, strict=True)])[si]
    wall, roof_s = codes_of(["WallSurface", "RoofSurface"])[:2]
    rest = ~valid
    out[rest] = -1
    out[rest & gable] = wall
    out[rest & has_rp & ~gable] = roof_s
    pick = rest & ~has_rp
    out[pick] = loc_sem[pick]
    # openings: a face labelled Kind=Window/Door (e.g. by a facade recipe) is one
    kc, ki = label_codes(faces, "Kind")
    opening = codes_of([x if x in ("Window", "Door") else None for x in kc])[ki]
    hit = rest & (opening >= 0)
    out[hit] = opening[hit]
    roof = np.array([x == "Roof" for x in lc], dtype=bool)[li] | has_rp
    names = list(index)
    return names, out, roof


def surface_label(s: Mapping[str, Any]) -> dict[str, Any] | None:
    t = s.get("type")
    if not isinstance(t, str):
        return None
    lab: dict[str, Any] = {"SemanticType": t}
    loc = SEMANTIC_LOCATION.get(t)
    if loc:
        lab["Location"] = loc
    for k, v in s.items():
        if k in ("type", "parent", "children"):
            continue
        sv = json_safe(v)
        if sv is not None and k not in lab:
            lab[k] = sv
    return lab
