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
from pgcad.labels.columns import CodedColumn, ConstColumn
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


PART_OF = {"BuildingPart": "Building", "BridgePart": "Bridge", "TunnelPart": "Tunnel"}


def _categories(values: NDArray[Any]) -> tuple[list[Any], NDArray[np.int64]]:
    """Distinct values of a label column (None for absent, also NaN) and each row's code."""
    v = np.asarray(values)
    if v.dtype.kind == "f":
        ok = ~np.isnan(v)
        u, inv = np.unique(v[ok], return_inverse=True)
        codes = np.full(len(v), len(u), dtype=np.int64)
        codes[ok] = inv.reshape(-1)
        return [*u.tolist(), None], codes
    if v.dtype.kind == "b":
        return [False, True], v.astype(np.int64)
    # Object columns: hashable values factorized with a dict (one pass); else grouped
    # by their string form, one original value kept per group.
    seen: dict[Any, int] = {}
    try:
        codes = np.fromiter(
            (seen.setdefault(x, len(seen)) for x in v.tolist()), dtype=np.int64, count=len(v)
        )
    except TypeError:
        pass
    else:
        cats = [None if (x is None or (isinstance(x, float) and x != x)) else x for x in seen]
        return cats, codes
    u, first, inv = np.unique(v.astype(str), return_index=True, return_inverse=True)
    cats = [v[i] for i in first.tolist()]
    return [None if (x is None or (isinstance(x, float) and x != x)) else x for x in cats], (
        inv.reshape(-1).astype(np.int64)
    )


def label_codes(shapes: ShapeList, key: str) -> tuple[list[Any], NDArray[np.int64]]:
    """:func:`_categories` of ``shapes.label_values(key)``, read from the label columns:
    the distinct values (the last one ``None``, for absent) and each shape's index into
    them ``(n,)``. Constant and categorical columns cost a few array operations per
    label batch, not a Python step per shape.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     vs = [pgcad.Vertex(i, 0) for i in range(3)]
    >>> vs[0].add_label(Kind="post"); vs[2].add_label(Kind="rail")
    >>> cats, codes = label_codes(pgcad.ShapeList(vs), "Kind")
    >>> [cats[c] for c in codes.tolist()]
    ['post', None, 'rail']
    """
    n = len(shapes)
    index: dict[Any, int] = {}
    cats: list[Any] = []

    def code(x: Any) -> int:
        if isinstance(x, np.generic):
            x = x.item()
        if x is None or (isinstance(x, float) and x != x):
            return -1
        c = index.get(x)
        if c is None:
            c = index[x] = len(cats)
            cats.append(x)
        return c

    def row_codes(col: Any, rows: NDArray[np.int64]) -> NDArray[np.int64] | int:
        """Codes of ``col`` at ``rows`` (-1: absent; one int for a constant)."""
        if isinstance(col, ConstColumn):
            return code(col.value)
        if isinstance(col, CodedColumn):
            table = np.array([*(code(x) for x in col.cats), -1], dtype=np.int64)
            return table[col.codes[rows]]  # type: ignore[no-any-return]
        sub_cats, sub = _categories(col.values(rows))
        return np.array([*(code(x) for x in sub_cats), -1], dtype=np.int64)[sub]  # type: ignore[no-any-return]

    out = np.full(n, -1, dtype=np.int64)
    if not n:
        return [None], out
    store = shapes.model.labels
    types, idx = shapes.types, shapes.indices
    rest = np.ones(n, dtype=bool)
    for t in np.unique(types).tolist():
        sel = np.flatnonzero(types == t)
        sub = idx[sel]
        batches = [b for b in store.of_type(int(t)) if key in b.cols]
        bound = int(sub.max()) + 1
        if not all(b.unique and isinstance(b.seq, int) for b in batches) or len(sub) * 16 < bound:
            continue
        # Dense: later batches overwrite earlier ones over all shapes of the type (as
        # LabelStore.equals does), then one gather; a shape owns one row of a batch.
        arena = np.full(bound, -1, dtype=np.int64)
        for b in sorted(batches, key=lambda b: b.seq):
            c = row_codes(b.cols[key], np.arange(b.n))
            o = b.owners
            if isinstance(c, int) and isinstance(o, range):
                arena[o.start : min(o.stop, bound)] = c
                continue
            owners = np.arange(o.start, o.stop) if isinstance(o, range) else np.asarray(o)
            c = np.broadcast_to(np.asarray(c, dtype=np.int64), owners.shape)
            ok = (owners < bound) & (c >= 0)
            arena[owners[ok]] = c[ok]
        out[sel] = arena[sub]
        rest[sel] = False
    left = np.flatnonzero(rest)
    if len(left):
        parts, _has = store.latest(types[left], idx[left], key)
        for b, pos, r in parts:
            out[left[pos]] = row_codes(b.cols[key], r)
    out[out < 0] = len(cats)
    return [*cats, None], out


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
