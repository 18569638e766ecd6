"""CityJSON semantics of pgcad's city labels (for :func:`pgcad.io.cityjson.write`).

Shapes imported from OpenStreetMap or vector files and grown by a city recipe carry
``Kind`` (``Building``, ``BuildingPart``, ``Road``, ``Block``), ``Source`` and ``Id``
(``osm``, ``way/123``), ``BuildingId`` and the source's tags. :func:`city_labels` turns
them into the labels the CityJSON writer plans objects with:

* ``CityObjectType``: ``Building``, ``BuildingPart``; ``Road``, or ``TransportSquare``
  for squares (``place=square``, ``area=yes`` pedestrian/footway areas, parking);
  ``LandUse`` for blocks. ``CityObjectId``: ``Source:Id`` (``osm:way/123``).
* ``CityObjectParent`` of a part: the building (in the selection, else the outline face
  the recipe replaced by its parts, else none: the part is written as a ``Building``)
  whose footprint holds the part's footprint. Inserted assets (``Asset``: the LoD3
  recipe's window frames) are ``BuildingInstallation`` children of their ``BuildingId``.
* Attributes: the source's tags plus the CityJSON attributes ``measuredHeight``,
  ``roofType`` and ``storeysAboveGround``; pgcad's working labels are left out.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely

from pgcad.io.cityjson.labelcodes import label_codes
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["INTERNAL_KEYS", "city_labels", "uses_city_labels"]

#: pgcad working labels (operations, derived parameters) that are not attributes.
INTERNAL_KEYS = frozenset(
    {"Operation", "Location", "Projection", "RoofKind", "RoofFallback", "RoofStatus",
     "RoofPart", "HasParts", "PartCoverage", "BlockSource", "Kind", "Source", "Id",
     "BuildingId", "WallHeight", "RoofHeight", "RoofShape", "MinHeight", "RoadWidth",
     "RoadLevel", "SemanticType", "Triangulated", "Layer", "InsertFace"}
)  # fmt: skip

_ROAD_KINDS = {"Road", "RoadCenterline", "Street"}
_SQUARE_HIGHWAYS = {"pedestrian", "footway", "platform"}


def uses_city_labels(shapes: ShapeList) -> bool:
    """Whether shapes carry pgcad's city labels (a ``Kind`` label on some shape).

    Examples
    --------
    >>> import pgcad
    >>> v = pgcad.Vertex(0, 0)
    >>> uses_city_labels(pgcad.ShapeList([v]))
    False
    """
    cats, codes = label_codes(shapes, "Kind")  # the distinct values, not every shape's
    is_str = np.array([isinstance(c, str) for c in cats], dtype=bool)
    return bool(is_str[codes].any())


def _object_type(lab: dict[str, Any]) -> str | None:
    kind = lab.get("Kind")
    if kind in ("Building", "BuildingPart"):
        return str(kind)
    if kind in _ROAD_KINDS:
        if (
            lab.get("place") == "square"
            or lab.get("amenity") == "parking"
            or (lab.get("area") == "yes" and lab.get("highway") in _SQUARE_HIGHWAYS)
        ):
            return "TransportSquare"
        return "Road"
    if kind == "Block":
        return "LandUse"
    return None


def _source_id(lab: dict[str, Any]) -> str | None:
    sid = lab.get("Id")
    if sid is None:
        return None
    src = lab.get("Source")
    return f"{src}:{sid}" if src else str(sid)


def _standard_attributes(lab: dict[str, Any]) -> dict[str, Any]:
    """CityJSON's own Building attributes from pgcad's parameters and the tags."""
    out: dict[str, Any] = {}
    wall, roof = lab.get("WallHeight"), lab.get("RoofHeight")
    if isinstance(wall, int | float):
        out["measuredHeight"] = round(float(wall) + float(roof or 0.0), 3)
    if isinstance(lab.get("RoofShape"), str):
        out["roofType"] = lab["RoofShape"]
    levels = lab.get("building:levels")
    try:
        n = float(str(levels).replace(",", "."))
        if n == n and 0 <= n < 1000:
            out["storeysAboveGround"] = round(n)
    except ValueError:
        pass
    return out


def city_labels(
    shapes: ShapeList, labs: list[dict[str, Any]]
) -> tuple[list[dict[str, Any]], dict[str, dict[str, Any]]]:
    """The CityJSON planning labels of shapes with pgcad city labels.

    Parameters
    ----------
    shapes : ShapeList
        n shapes being written.
    labs : list of dict, (n,)
        Their labels flattened (latest value of every key).

    Returns
    -------
    labels : list of dict, (n,)
        New dicts: the attributes (tags and standard attributes), ``CityObjectType``,
        ``CityObjectId`` and, for parts, ``CityObjectParent``.
    parents : dict
        ``id -> {"type": "Building", "attributes": {...}}`` of parent buildings that are
        not among the shapes (outlines replaced by their parts).

    Examples
    --------
    >>> import pgcad
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(4, 0),
    ...                           pgcad.Vertex(4, 3)], closed=True))
    >>> f.add_label(Kind="Road", Source="osm", Id="way/7", highway="primary", Operation="X")
    >>> labs, parents = city_labels(pgcad.ShapeList([f]), [dict(f.labels[0])])
    >>> labs[0]
    {'highway': 'primary', 'CityObjectType': 'Road', 'CityObjectId': 'osm:way/7'}
    """
    out: list[dict[str, Any]] = []
    for lab in labs:
        new = {k: v for k, v in lab.items() if k not in INTERNAL_KEYS}
        otype = _object_type(lab)
        if otype is not None:
            new["CityObjectType"] = otype
            if otype in ("Building", "BuildingPart"):
                new.update(_standard_attributes(lab))
                if isinstance(lab.get("RoofShape"), str) and lab.get("lod") is None:
                    new["lod"] = "2"  # the recipe modelled its roof (flat ones too)
        oid = _source_id(lab)
        if oid is not None:
            new["CityObjectId"] = oid
        out.append(new)
    parents: dict[str, dict[str, Any]] = {}
    part_rows = [i for i, lab in enumerate(out) if lab.get("CityObjectType") == "BuildingPart"]
    if part_rows:
        _link_parts(shapes, out, part_rows, parents)
    _link_installations(labs, out)
    return out, parents


def _link_installations(labs: list[dict[str, Any]], out: list[dict[str, Any]]) -> None:
    """Inserted assets (an ``Asset`` label: window frames, doors, balconies) of a building
    in the selection (``BuildingId``) become its ``BuildingInstallation`` children at
    LoD 3, not objects of their own."""
    rows = [i for i, lab in enumerate(labs) if lab.get("Asset") is not None
            and lab.get("BuildingId") is not None and "CityObjectType" not in out[i]]  # fmt: skip
    if not rows:
        return
    building: dict[str, str] = {}  # BuildingId -> the id of its building object
    for lab, new in zip(labs, out, strict=True):
        bid, oid = lab.get("BuildingId", lab.get("Id")), new.get("CityObjectId")
        if bid is None:
            continue
        if new.get("CityObjectType") == "Building" and oid is not None:
            building[str(bid)] = str(oid)
        elif new.get("CityObjectType") == "BuildingPart" and "CityObjectParent" in new:
            building.setdefault(str(bid), str(new["CityObjectParent"]))
    for i in rows:
        parent = building.get(str(labs[i]["BuildingId"]))
        if parent is not None:
            out[i].update(CityObjectType="BuildingInstallation", CityObjectParent=parent, lod="3")


def _footprints(shapes: ShapeList) -> Any:
    from pgcad.io.geopandas import to_shapely  # same layer: shapely footprints of shells

    return to_shapely(shapes, world=False)


def _link_parts(
    shapes: ShapeList,
    labs: list[dict[str, Any]],
    part_rows: list[int],
    parents: dict[str, dict[str, Any]],
) -> None:
    """Set ``CityObjectParent`` of parts: the building footprint holding most of it."""
    rows = np.asarray(part_rows, dtype=np.int64)
    bld_rows = np.asarray(
        [i for i, lab in enumerate(labs) if lab.get("CityObjectType") == "Building"],
        dtype=np.int64,
    )
    part_feet = _footprints(shapes[rows])
    probe = shapely.point_on_surface(part_feet)
    assigned = np.zeros(len(rows), dtype=bool)
    if len(bld_rows):
        bfeet = _footprints(shapes[bld_rows])
        pi, bi = shapely.STRtree(bfeet).query(probe, predicate="within")
        for p, b in zip(pi.tolist(), bi.tolist(), strict=True):
            pid = labs[int(bld_rows[b])].get("CityObjectId")
            if not assigned[p] and pid is not None:
                labs[int(rows[p])]["CityObjectParent"] = pid
                assigned[p] = True
    if assigned.all():
        return
    # Outlines the recipe replaced by their parts stay in the model as faces.
    model = shapes.model
    faces = ShapeList.all(model, ShapeType.FACE)
    kinds = np.asarray(faces.label_values("Kind"), dtype=object)
    has_parts = np.asarray(faces.label_values("HasParts"), dtype=object)
    sel = np.flatnonzero((kinds == "Building") & (has_parts == True))  # noqa: E712
    if len(sel):
        outlines = faces[sel]
        ofeet = _footprints(outlines)
        olabs = outlines.labels
        todo = np.flatnonzero(~assigned)
        pi, oi = shapely.STRtree(ofeet).query(probe[todo], predicate="within")
        for p, o in zip(pi.tolist(), oi.tolist(), strict=True):
            k = int(todo[p])
            if assigned[k]:
                continue
            lab = {k2: v for d in olabs[o].to_list() for k2, v in d.items()}
            pid = _source_id(lab) or f"pgcad:outline/{int(outlines.indices[o])}"
            labs[int(rows[k])]["CityObjectParent"] = pid
            if pid not in parents:
                attrs = {
                    k2: v
                    for k2, v in lab.items()
                    if k2 not in INTERNAL_KEYS and isinstance(v, str | int | float | bool)
                }
                parents[pid] = {"type": "Building", "attributes": attrs}
            assigned[k] = True
    for k in np.flatnonzero(~assigned).tolist():
        labs[int(rows[k])]["CityObjectType"] = "Building"  # a part on its own
