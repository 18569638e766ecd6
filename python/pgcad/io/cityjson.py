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

import contextlib
import dataclasses
import importlib
import json
import math
import os
import re
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from itertools import chain
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import csr_gather, offsets_from_lengths, unique_first
from pgcad.build import ring_checks
from pgcad.geometry import cross, face_corners, ring_next, shells_closed
from pgcad.io import FormatError, atomic_open, resolve_beside
from pgcad.io.cityjson_city import city_labels, uses_city_labels
from pgcad.io.report import ImportReport
from pgcad.io.salvage import face_masks, faces_from_rings_salvaged
from pgcad.material import Material
from pgcad.measure import expand
from pgcad.model import Model
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

_orjson: Any
try:  # optional, faster JSON
    _orjson = importlib.import_module("orjson")
except ImportError:  # pragma: no cover - orjson is not a dependency
    _orjson = None

__all__ = ["READ_COUNTS", "crs_from_reference_system", "read", "reference_system", "write"]

_V, _E, _W, _F, _SH, _SO, _C = range(7)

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
_BUILDING_TYPES = frozenset({"Building", "BuildingPart", "BuildingInstallation",
                             "BuildingConstructiveElement", "BuildingStorey", "BuildingRoom",
                             "BuildingUnit"})  # fmt: skip
# Geometry types the CityJSON 2.0 schema does not allow for some CityObject types.
_NO_SOLID = frozenset({"Road", "Railway", "TransportSquare", "Waterway", "LandUse", "TINRelief"})
_NO_MULTISOLID = _NO_SOLID | {"Building", "BuildingPart", "BuildingRoom", "BuildingUnit",
                              "BuildingStorey", "Tunnel", "TunnelPart", "TunnelHollowSpace",
                              "Bridge", "BridgePart", "BridgeRoom", "WaterBody"}  # fmt: skip
_PART_OF = {"BuildingPart": "Building", "BridgePart": "Bridge", "TunnelPart": "Tunnel"}


# ============================================================================ CRS
def reference_system(crs: str | int | None) -> str | None:
    """The CityJSON ``referenceSystem`` URL of a CRS (``"EPSG:32635"``, ``32635``, a URL).

    Examples
    --------
    >>> reference_system("EPSG:32635")
    'https://www.opengis.net/def/crs/EPSG/0/32635'
    >>> reference_system(None) is None
    True
    """
    if crs is None:
        return None
    if isinstance(crs, int | np.integer):
        return f"https://www.opengis.net/def/crs/EPSG/0/{int(crs)}"
    s = str(crs).strip()
    if s.startswith(("http://", "https://")):
        return s
    code = crs_from_reference_system(s)
    if code is None:
        m = re.fullmatch(r"(?i)epsg:(\d+)", s)
        if not m:
            raise FormatError(
                f"cannot express CRS {crs!r} as a CityJSON referenceSystem (it needs an EPSG "
                "code): import with crs='EPSG:XXXX' (pgcad city --crs EPSG:XXXX)"
            )
        code = f"EPSG:{m.group(1)}"
    return f"https://www.opengis.net/def/crs/EPSG/0/{code.split(':')[1]}"


def crs_from_reference_system(ref: str | None) -> str | None:
    """``"EPSG:XXXX"`` from a CityJSON ``referenceSystem`` (any version), else None.

    Examples
    --------
    >>> crs_from_reference_system("https://www.opengis.net/def/crs/EPSG/0/7415")
    'EPSG:7415'
    >>> crs_from_reference_system("urn:ogc:def:crs:EPSG::28992")
    'EPSG:28992'
    """
    if not ref:
        return None
    m = re.search(r"(?i)epsg(?:/\d+(?:\.\d+)*/|:[^:]*:|:)(\d+)\s*$", str(ref))
    return f"EPSG:{m.group(1)}" if m else None


# ============================================================================ writer
@dataclass
class _Obj:
    id: str
    type: str
    members: list[tuple[int, int]] = field(default_factory=list)
    attributes: dict[str, Any] = field(default_factory=dict)
    parents: list[str] = field(default_factory=list)
    children: list[str] = field(default_factory=list)
    lod: str | None = None


def _json_safe(v: Any) -> Any:
    """A JSON scalar, or None when the value cannot be written."""
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bool | str | int):
        return v
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    return None


def _shape_labels(shapes: ShapeList) -> list[dict[str, Any]]:
    """All label keys of each shape flattened (most recent value wins), JSON-safe only.

    One pass over the label entries of the selection (not one per key)."""
    out: list[dict[str, Any]] = [{} for _ in range(len(shapes))]
    if not len(shapes):
        return out
    latest = shapes.model.labels.entries_of(shapes.types, shapes.indices).latest()
    for k, (pos, vals) in latest.items():
        for i, x in zip(pos.tolist(), vals.tolist(), strict=True):
            sv = _json_safe(x)
            if sv is not None:
                out[i][k] = sv
    return out


def _flatten_members(m: Model, t: int, i: int) -> list[tuple[int, int]]:
    """Compounds are replaced by their members (recursively)."""
    if t != _C:
        return [(t, i)]
    off = m.c_off.view()
    out: list[tuple[int, int]] = []
    for ct, ci in zip(m.c_t.view()[off[i] : off[i + 1]].tolist(),
                      m.c_i.view()[off[i] : off[i + 1]].tolist(), strict=True):  # fmt: skip
        out.extend(_flatten_members(m, int(ct), int(ci)))
    return out


def _unique_id(base: str, used: set[str]) -> str:
    k, cand = 1, base
    while cand in used:
        k += 1
        cand = f"{base}-{k}"
    used.add(cand)
    return cand


def _plan(
    shapes: ShapeList,
    group_by: str | None,
    object_type: str,
    parts: bool,
    id_key: str,
    labs: list[dict[str, Any]] | None = None,
    parent_info: Mapping[str, Mapping[str, Any]] | None = None,
) -> list[_Obj]:
    m = shapes.model
    labs = _shape_labels(shapes) if labs is None else labs
    known = dict(m.meta.get("cityjson", {}).get("objects_without_geometry", {}))
    known.update(parent_info or {})
    used: set[str] = set()
    objs: dict[str, _Obj] = {}
    order: list[str] = []

    def attrs(lab: Mapping[str, Any]) -> dict[str, Any]:
        return {k: v for k, v in lab.items() if k not in RESERVED_KEYS}

    def new(oid: str, otype: str) -> _Obj:
        o = _Obj(_unique_id(oid, used), otype)
        objs[o.id] = o
        order.append(o.id)
        return o

    def add_part(parent: _Obj, members: list[tuple[int, int]], lab: dict[str, Any], k: int) -> None:
        ptype = str(lab.get("CityObjectType") or "")
        if ptype not in _PART_OF:
            ptype = next((p for p, root in _PART_OF.items() if root == parent.type), "BuildingPart")
        pid = str(lab.get(id_key) or f"{parent.id}-part{k}")
        part = new(pid, ptype)
        part.members = members
        part.attributes = attrs(lab)
        part.lod = None if lab.get("lod") is None else str(lab["lod"])
        part.parents = [parent.id]
        parent.children.append(part.id)

    items = list(zip(shapes.types.tolist(), shapes.indices.tolist(), labs, strict=True))
    stubs: set[str] = set()

    def parent_of(parent_id: str, part_type: str) -> _Obj:
        """The parent object of a part: already planned, or a stub without geometry
        (filled in when the parent itself comes later)."""
        parent = objs.get(parent_id)
        if parent is None:
            parent = new(parent_id, _PART_OF[part_type])
            info = known.get(parent_id, {})
            parent.type = info.get("type", parent.type)
            parent.attributes = dict(info.get("attributes", {}))
            stubs.add(parent.id)
        return parent

    def planned(oid: str, otype: str) -> _Obj:
        if oid in stubs:  # a parent met through its parts first
            stubs.discard(oid)
            o = objs[oid]
            o.type = otype
            return o
        return new(oid, otype)

    if group_by is None:
        for k, (t, i, lab) in enumerate(items):
            members = _flatten_members(m, t, i)
            otype = str(lab.get("CityObjectType") or object_type)
            parent_id = lab.get("CityObjectParent")
            if otype in _PART_OF and parent_id is not None:
                parent = parent_of(str(parent_id), otype)
                add_part(parent, members, lab, len(parent.children) + 1)
                continue
            o = planned(str(lab.get(id_key) or f"pgcad_{k}"), otype)
            o.members = members
            o.attributes = attrs(lab)
            o.lod = None if lab.get("lod") is None else str(lab["lod"])
        return [objs[k] for k in order]
    groups: dict[Any, list[int]] = {}
    for k, (_t, _i, lab) in enumerate(items):
        # Shapes without the key keep an object of their own.
        g = lab.get(group_by)
        groups.setdefault(("own", k) if g is None else ("group", g), []).append(k)
    for (how, g), ks in groups.items():
        if how == "own":
            t, i, lab = items[ks[0]]
            o = new(
                str(lab.get(id_key) or f"pgcad_{ks[0]}"),
                str(lab.get("CityObjectType") or object_type),
            )
            o.members = _flatten_members(m, t, i)
            o.attributes = attrs(lab)
            o.lod = None if lab.get("lod") is None else str(lab["lod"])
            continue
        gl = [items[k][2] for k in ks]
        common = dict(gl[0])
        for lab in gl[1:]:
            common = {k: v for k, v in common.items() if k in lab and lab[k] == v}
        types = {str(lab.get("CityObjectType") or "") for lab in gl}
        parent_id = common.get("CityObjectParent")
        if len(types) == 1 and (pt := next(iter(types))) in _PART_OF and parent_id is not None:
            # a part of several shapes (walls, roof) under its parent
            parent = parent_of(str(parent_id), pt)
            members = [x for k in ks for x in _flatten_members(m, items[k][0], items[k][1])]
            add_part(parent, members, {id_key: str(g), **common}, len(parent.children) + 1)
            continue
        gid = str(g)
        root_type = object_type if types <= {"", object_type, *_PART_OF} else types.pop()
        o = planned(gid, root_type)
        o.attributes = attrs(common)
        lods = {str(lab["lod"]) for lab in gl if lab.get("lod") is not None}
        o.lod = lods.pop() if len(lods) == 1 else None
        for k in ks:
            t, i, lab = items[k]
            is_part = (parts and len(ks) > 1) or lab.get("CityObjectType") in _PART_OF
            if is_part:
                add_part(o, _flatten_members(m, t, i), lab, len(o.children) + 1)
            else:
                o.members.extend(_flatten_members(m, t, i))
    return [objs[k] for k in order]


def _row_ids(q: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Unique rows of an ``(n, w)`` int array: the first row of each (sorted) and the
    inverse, through one packed int64 key when the ranges allow (much faster than
    ``np.unique(axis=0)``)."""
    if not len(q):
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    lo = q.min(axis=0)
    span = q.max(axis=0) - lo + 1
    if float(np.prod(span.astype(np.float64))) < 2.0**62:
        d = q - lo
        key = d[:, 0].copy()
        for j in range(1, q.shape[1]):
            key = key * span[j] + d[:, j]
        _, first, inv = np.unique(key, return_index=True, return_inverse=True)
        return first.astype(np.int64), inv.reshape(-1).astype(np.int64)
    _, first, inv = np.unique(q, axis=0, return_index=True, return_inverse=True)
    return first.astype(np.int64), inv.reshape(-1).astype(np.int64)


def _shells_closed(m: Model, shells: NDArray[np.int64]) -> NDArray[np.bool_]:
    """:func:`pgcad.geometry.shells_closed` with packed integer keys (same tolerance)."""
    faces, owner = csr_gather(m.s_foff.view(), m.s_f.view(), shells)
    if not len(faces):
        return np.zeros(len(shells), dtype=bool)
    verts, ring_len, ring_face, _ = face_corners(m, faces)
    p = m.pos.view()[verts]
    scale = max(float(np.abs(p).max()), 1.0)
    _, ids = _row_ids(np.round(p / (scale * 1e-9)).astype(np.int64))
    a, b = ids, ids[ring_next(ring_len)]
    cs = owner[np.repeat(ring_face, ring_len)]
    n = int(ids.max()) + 1
    if float(len(shells)) * n * n >= 2.0**62:
        return shells_closed(m, shells)
    ok = a != b
    key = (cs[ok] * n + np.minimum(a, b)[ok]) * n + np.maximum(a, b)[ok]
    uk, counts = np.unique(key, return_counts=True)
    bad = np.zeros(len(shells), dtype=bool)
    bad[uk[counts != 2] // (n * n)] = True
    return ~bad


def _collect_faces(
    m: Model, objs: list[_Obj]
) -> tuple[list[tuple[str, list[list[int]]] | None], NDArray[np.int64]]:
    """The geometry kind of every object and all faces to write, object after object.

    Returns, per object, ``(kind, face counts per shell per solid)`` (``None`` without
    members), and the flat face array in that order. Closedness is tested for all shells
    at once; faces of surface geometries are gathered with one :func:`expand`.
    """
    sh_members = np.array([i for o in objs for t, i in o.members if t == _SH], dtype=np.int64)
    closed_sh = np.zeros(0, dtype=bool)
    uniq_sh = np.unique(sh_members)
    if len(uniq_sh):
        closed_sh = _shells_closed(m, uniq_sh)
    closed_of = dict(zip(uniq_sh.tolist(), closed_sh.tolist(), strict=True))
    so_off, so_val = m.so_soff.view(), m.so_s.view()
    # Segments: (object, solid, shell) -> source; shells by id, surfaces by members.
    seg_shell: list[int] = []  # shell id, or -1 for a surface segment
    seg_members: list[tuple[int, int, int]] = []  # (segment, type, index) of surface segments
    kinds: list[tuple[str, list[int]] | None] = []  # per object: kind, shells per solid
    for o in objs:
        if not o.members:
            kinds.append(None)
            continue
        solids: list[list[int]] = []
        ok = True
        for t, i in o.members:
            if t == _SH and closed_of[i]:
                solids.append([i])
            elif t == _SO:
                solids.append(so_val[so_off[i] : so_off[i + 1]].tolist())
            else:
                ok = False
                break
        if o.type in _NO_SOLID or (len(solids) > 1 and o.type in _NO_MULTISOLID):
            ok = False
        if ok:
            kinds.append(("Solid" if len(solids) == 1 else "MultiSolid", [len(x) for x in solids]))
            seg_shell.extend(x for solid in solids for x in solid)
        else:
            seg = len(seg_shell)
            seg_shell.append(-1)
            seg_members.extend((seg, t, i) for t, i in o.members)
            kinds.append(("CompositeSurface" if o.type == "TINRelief" else "MultiSurface", [1]))
    segs = np.asarray(seg_shell, dtype=np.int64)
    parts_f, parts_s = [], []
    shell_segs = np.flatnonzero(segs >= 0)
    if len(shell_segs):
        f, own = csr_gather(m.s_foff.view(), m.s_f.view(), segs[shell_segs])
        parts_f.append(f)
        parts_s.append(shell_segs[own])
    if seg_members:
        mem = np.asarray(seg_members, dtype=np.int64)
        f, own = expand(m, mem[:, 1].astype(np.int8), mem[:, 2], _F)
        fseg = mem[own, 0]
        # A face reached twice within one object is written once.
        keep = unique_first(fseg * (m.count(_F) + 1) + f)
        parts_f.append(f[keep])
        parts_s.append(fseg[keep])
    if not parts_f:
        return [None for _ in objs], np.zeros(0, np.int64)
    faces = np.concatenate(parts_f)
    fseg = np.concatenate(parts_s)
    order = np.argsort(fseg, kind="stable")
    faces, fseg = faces[order], fseg[order]
    seg_len = np.bincount(fseg, minlength=len(segs)).tolist()
    geo: list[tuple[str, list[list[int]]] | None] = []
    k = 0
    for kd in kinds:
        if kd is None:
            geo.append(None)
            continue
        kind, per_solid = kd
        counts = []
        for n_sh in per_solid:
            counts.append(seg_len[k : k + n_sh])
            k += n_sh
        geo.append((kind, counts))
    return geo, faces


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
    # Object columns: group by the string form, keep one original value per group.
    u, first, inv = np.unique(v.astype(str), return_index=True, return_inverse=True)
    cats = [v[i] for i in first.tolist()]
    return [None if (x is None or (isinstance(x, float) and x != x)) else x for x in cats], (
        inv.reshape(-1).astype(np.int64)
    )


def _semantics(faces: ShapeList) -> tuple[list[str | None], NDArray[np.bool_]]:
    """The CityJSON semantic type of each face from its labels (``SemanticType``, else
    ``Kind=Window/Door``, ``RoofPart``, ``Location``), and whether the face hints at a
    LoD 2 roof (``Location=Roof`` or a ``RoofPart`` label). Decided per distinct
    label value, so the cost per face is a few array lookups."""
    n = len(faces)
    if not n:
        return [], np.zeros(0, dtype=bool)
    (sc, si), (lc, li), (rc, ri) = (
        _categories(faces.label_values(k)) for k in ("SemanticType", "Location", "RoofPart")
    )
    ok_type = [isinstance(x, str) and (x in SEMANTIC_TYPES or bool(re.fullmatch(r"\+\w+", x)))
               for x in sc]  # fmt: skip
    valid = np.array([*ok_type, False], dtype=bool)[si]
    gable = np.array([x == "Gable" for x in rc], dtype=bool)[ri]
    has_rp = np.array([x is not None for x in rc], dtype=bool)[ri]
    loc_sem = np.array([_LOCATION_SEMANTIC.get(x) if isinstance(x, str) else None for x in lc]
                       + [None], dtype=object)[li]  # fmt: skip
    out = np.array([*sc, None], dtype=object)[si]
    rest = ~valid
    out[rest] = None
    out[rest & gable] = "WallSurface"
    out[rest & has_rp & ~gable] = "RoofSurface"
    pick = rest & ~has_rp
    out[pick] = loc_sem[pick]
    # openings: a face labelled Kind=Window/Door (e.g. by a facade recipe) is one
    kc, ki = _categories(faces.label_values("Kind"))
    opening = np.array([x if x in ("Window", "Door") else None for x in kc] + [None],
                       dtype=object)[ki]  # fmt: skip
    hit = rest & (opening != None)  # noqa: E711
    out[hit] = opening[hit]
    roof = np.array([x == "Roof" for x in lc], dtype=bool)[li] | has_rp
    return out.tolist(), roof


def write(
    path: str | os.PathLike[str],
    shapes: Iterable[Any],
    *,
    lod: str | float | None = None,
    crs: str | int | None = None,
    scale: float | Sequence[float] = 0.001,
    group_by: str | None = None,
    parts: bool = False,
    object_type: str = "Building",
    id_key: str = "CityObjectId",
    semantics: bool = True,
    metadata: Mapping[str, Any] | None = None,
    indent: int | None = None,
    appearance: bool = True,
    seq: bool | None = None,
    city: bool | None = None,
) -> Path:
    """Write shapes as a CityJSON 2.0 file (``.city.json``), atomically.

    Parameters
    ----------
    path : str or PathLike
        Output file.
    shapes : ShapeList or iterable of Shape
        Top-level shapes (solids, shells, faces, compounds); one CityObject each, or per
        ``group_by`` value.
    lod : str or float, optional
        LoD of every geometry. Default per object: its ``lod`` label, else ``"2"`` when a
        face has a ``RoofPart`` label or ``Location=Roof``, else ``"1"``.
    crs : str or int, optional
        ``"EPSG:XXXX"`` (default ``model.crs``); written as ``metadata.referenceSystem``.
    scale : float or (3,) float
        Quantization step of the vertices in CRS units (``transform.scale``).
    group_by : str, optional
        A label key (e.g. ``"BuildingId"``): shapes with the same value form one object.
    parts : bool
        In groups of several shapes, make each shape a ``BuildingPart`` child of the
        group's Building (shapes labelled ``CityObjectType=BuildingPart`` always are).
    object_type : str
        CityObject type of objects without a ``CityObjectType`` label.
    id_key : str
        Label key holding object ids (default ``CityObjectId``); else generated ids.
    semantics : bool
        Write semantic surfaces from face labels.
    metadata : mapping, optional
        Extra ``metadata`` members (e.g. ``{"title": ...}``).
    indent : int, optional
        Pretty-print with this indent (default compact).
    appearance : bool
        Write materials (``appearance.materials``, theme ``pgcad``) of faces or of their
        object's shapes, and textures of textured materials on faces with UVs
        (``appearance.textures``, ``vertices-texture``); images are written beside the
        file as ``<stem>_<material>.png|jpg``.
    seq : bool, optional
        Write CityJSONSeq (a header line, then one ``CityJSONFeature`` per top-level
        object with its parts, each with its own vertices). Default: when the name ends
        with ``.jsonl``.
    city : bool, optional
        Read pgcad's city labels (:mod:`pgcad.io.cityjson_city`): object types from
        ``Kind`` (``Building``, ``BuildingPart`` children of their building, ``Road``,
        ``TransportSquare``, ``LandUse``), ids from ``Source:Id`` (``osm:way/123``), one
        object per id (walls and roof together; ``group_by`` defaults to
        ``CityObjectId``), the tags and ``measuredHeight``/``roofType``/
        ``storeysAboveGround`` as attributes, LoD 2 for buildings with a modelled roof,
        ``TrafficArea`` surfaces on roads. Default: when some shape has a ``Kind``.

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    FormatError
        Empty selection, bad folder, or a CRS that cannot be expressed (with a hint to
        choose an EPSG frame).

    Examples
    --------
    >>> import pgcad, tempfile, os, json
    >>> from pgcad import Face, FaceExtrusion, Vertex, Wire
    >>> with pgcad.Model() as m:
    ...     f = Face(Wire([Vertex(0, 0), Vertex(8, 0), Vertex(8, 6), Vertex(0, 6)], closed=True))
    ...     shell = FaceExtrusion("Extr", [f]).set_value(9.0).apply().of_type(pgcad.ShapeType.SHELL)
    >>> m.crs, m.origin = "EPSG:32635", np.array([500000.0, 4600000.0, 0.0])
    >>> p = write(os.path.join(tempfile.mkdtemp(), "b.city.json"), shell)
    >>> d = json.load(open(p))
    >>> o = d["CityObjects"]["pgcad_0"]
    >>> o["type"], o["geometry"][0]["type"], o["geometry"][0]["lod"], len(d["vertices"])
    ('Building', 'Solid', '1', 8)
    >>> d["metadata"]["referenceSystem"], d["metadata"]["geographicalExtent"][:2]
    ('https://www.opengis.net/def/crs/EPSG/0/32635', [500000.0, 4600000.0])
    """
    p = Path(path)
    shapes = shapes if isinstance(shapes, ShapeList) else ShapeList(shapes)
    if not len(shapes):
        raise FormatError(f"cannot write {str(p)!r}: the selection of shapes is empty")
    m = shapes.model
    try:
        ref = reference_system(crs if crs is not None else m.crs)
    except FormatError as e:
        raise FormatError(
            f"cannot write {str(p)!r}: {e}; import with an EPSG frame (pgcad.io.read(..., "
            "crs='EPSG:32635'), `pgcad city --crs EPSG:XXXX`) or pass crs='EPSG:XXXX'"
        ) from e
    sc = np.broadcast_to(np.asarray(scale, dtype=np.float64), (3,)).copy()
    if not np.all(np.isfinite(sc) & (sc > 0)):
        raise FormatError(f"cannot write {str(p)!r}: scale must be positive, got {scale!r}")
    use_city = uses_city_labels(shapes) if city is None else city
    labs, parent_info = None, None
    if use_city:
        labs, parent_info = city_labels(shapes, _shape_labels(shapes))
        if group_by is None:
            group_by = "CityObjectId"
    objs = _plan(shapes, group_by, object_type, parts, id_key, labs, parent_info)

    geo, faces = _collect_faces(m, objs)
    if not len(faces):
        raise FormatError(f"cannot write {str(p)!r}: the shapes have no faces")

    # Rings of every face, quantized and deduplicated at once.
    verts, ring_len, ring_face, ring_no = face_corners(m, faces)
    world = m.pos.view()[verts] + np.asarray(m.origin, dtype=np.float64)
    translate = world.min(axis=0)
    q = np.rint((world - translate) / sc).astype(np.int64)
    first, vid = _row_ids(q)
    uq = q[first]
    # Drop repeated consecutive corners (edges shorter than the scale), then short rings.
    keep = vid != vid[ring_next(ring_len)]
    cring = np.repeat(np.arange(len(ring_len)), ring_len)
    new_len = np.bincount(cring[keep], minlength=len(ring_len))
    ring_ok = new_len >= 3
    face_ok = np.ones(len(faces), dtype=bool)
    face_ok[ring_face[(ring_no == 0) & ~ring_ok]] = False
    keep &= ring_ok[cring] & face_ok[ring_face[cring]]
    used = np.unique(vid[keep])
    remap = np.full(len(uq), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    kept_vid = remap[vid[keep]]
    kept_rings = ring_ok & face_ok[ring_face]
    flat_ids = kept_vid.tolist()
    ends = np.cumsum(new_len[kept_rings]).tolist()
    face_rings: list[list[list[int]]] = [[] for _ in range(len(faces))]
    a = 0
    for f, b in zip(ring_face[kept_rings].tolist(), ends, strict=True):
        face_rings[f].append(flat_ids[a:b])
        a = b
    sem_all, roof_hint = _semantics(
        ShapeList._from_arrays(m, np.full(len(faces), _F, np.int8), faces)
    )
    roof_cum = np.concatenate([[0], np.cumsum(roof_hint)]).tolist()
    present: list[bool] | None = [bool(r) for r in face_rings]
    if all(present):  # type: ignore[arg-type]
        present = None  # the common case: _nest slices
    face_sem: list[int | None] = [None] * len(faces)
    app = (
        _Appearance(m, p, objs, geo, faces, keep, ring_face, ring_len, kept_rings, new_len)
        if appearance
        else None
    )
    if app is not None and not app.active:
        app = None
    city_objects: dict[str, Any] = {}
    dropped: set[str] = set()
    pos = 0
    skipped = 0
    for o, g in zip(objs, geo, strict=True):
        entry: dict[str, Any] = {"type": o.type}
        if o.attributes:
            entry["attributes"] = o.attributes
        if o.parents:
            entry["parents"] = o.parents
        if o.children:
            entry["children"] = o.children
        geometry: list[dict[str, Any]] = []
        if g is not None:
            kind, solids = g
            n_faces = sum(sum(solid) for solid in solids)
            span = slice(pos, pos + n_faces)
            pos += n_faces
            if use_city and o.type in ("Road", "TransportSquare"):
                for f in range(span.start, span.stop):
                    if sem_all[f] is None:
                        sem_all[f] = "TrafficArea"
            want_sem = semantics and (
                o.type in _BUILDING_TYPES or any(x is not None for x in sem_all[span])
            )
            boundaries = _nest(kind, solids, span, face_rings, present)
            sidx: dict[str, int] = {}
            for f in range(span.start, span.stop):
                st = sem_all[f]
                face_sem[f] = None if st is None else sidx.setdefault(st, len(sidx))
            surfaces = [{"type": st} for st in sidx]
            values = _nest(kind, solids, span, face_sem, present)
            skipped += n_faces - _count_surfaces(boundaries, kind)
            if boundaries:
                if lod is not None:
                    glod = str(lod)
                elif o.lod is not None:
                    glod = o.lod
                else:
                    glod = "2" if roof_cum[span.stop] > roof_cum[span.start] else "1"
                gd: dict[str, Any] = {"type": kind, "lod": glod, "boundaries": boundaries}
                if want_sem and surfaces:
                    gd["semantics"] = {"surfaces": surfaces, "values": values}
                if app is not None:
                    app.add_to(gd, kind, solids, span, present)
                geometry.append(gd)
        if geometry:
            entry["geometry"] = geometry
        elif g is not None and not o.children:
            dropped.add(o.id)  # every face collapsed
        city_objects[o.id] = entry
    for oid in dropped:
        for parent in city_objects.pop(oid).get("parents", []):
            kids = city_objects[parent]["children"]
            kids.remove(oid)
            if not kids:
                del city_objects[parent]["children"]
    if skipped:
        warnings.warn(f"{skipped} degenerate faces (shorter than the scale) were not written",
                      stacklevel=2)  # fmt: skip

    qv = uq[used]
    lo = qv.min(axis=0) * sc + translate if len(qv) else translate
    hi = qv.max(axis=0) * sc + translate if len(qv) else translate
    meta: dict[str, Any] = {"geographicalExtent": [_r(x) for x in (*lo, *hi)]}
    if ref is not None:
        meta["referenceSystem"] = ref
    if metadata:
        meta.update(metadata)
    doc: dict[str, Any] = {
        "type": "CityJSON",
        "version": "2.0",
        "transform": {"scale": sc.tolist(), "translate": translate.tolist()},
        "metadata": meta,
        "CityObjects": city_objects,
        "vertices": qv.tolist(),
    }
    images: list[tuple[Path, bytes]] = []
    if app is not None:
        doc["appearance"] = app.appearance()
        images = app.files()
    if seq is None:
        seq = p.name.lower().endswith(".jsonl")
    if seq:
        data = b"".join(_dumps(d, None) + b"\n" for d in _sequence(doc))
    else:
        data = _dumps(doc, indent)
    # Images and the document are renamed into place together, only on success.
    with contextlib.ExitStack() as stack:
        outs = [stack.enter_context(atomic_open(q, "wb")) for q, _ in images]
        fh = stack.enter_context(atomic_open(p, "wb"))
        for out, (_q, img) in zip(outs, images, strict=True):
            out.write(img)
        fh.write(data)
    return p


def _dumps(doc: Any, indent: int | None) -> bytes:
    """JSON bytes (orjson when installed and no indent is asked for)."""
    if _orjson is not None and not indent:
        return bytes(_orjson.dumps(doc))
    text = json.dumps(doc, indent=indent, separators=None if indent else (",", ":"))
    return text.encode("utf-8")


def _remap(nested: Any, table: dict[int, int], skip_first: bool = False) -> Any:
    """``nested`` lists of ints with every int replaced through ``table`` (None kept).
    ``skip_first``: the first int of the innermost lists (a texture index) is kept."""
    if isinstance(nested, list):
        if nested and not isinstance(nested[0], list) and skip_first:
            head = nested[0]
            return [head, *(None if x is None else table[x] for x in nested[1:])]
        return [_remap(x, table, skip_first) for x in nested]
    return nested if nested is None else table[nested]


def _collect(nested: Any, out: dict[int, int], skip_first: bool = False) -> None:
    if isinstance(nested, list):
        if nested and not isinstance(nested[0], list) and skip_first:
            nested = nested[1:]
        for x in nested:
            _collect(x, out, skip_first)
    elif isinstance(nested, int):
        out.setdefault(nested, len(out))


def _sequence(doc: dict[str, Any]) -> list[dict[str, Any]]:
    """A CityJSON document as CityJSONSeq: the header, then one feature per root object
    (with all its descendants), vertices (and texture vertices) renumbered per feature."""
    objs = doc["CityObjects"]
    header = {k: v for k, v in doc.items() if k not in ("CityObjects", "vertices", "appearance")}
    header["CityObjects"], header["vertices"] = {}, []
    app = doc.get("appearance") or {}
    out: list[dict[str, Any]] = [header]
    for root, o in objs.items():
        if o.get("parents"):
            continue
        ids, k = [root], 0
        while k < len(ids):
            ids.extend(c for c in objs[ids[k]].get("children", []) if c in objs)
            k += 1
        vt: dict[int, int] = {}
        uvt: dict[int, int] = {}
        for i in ids:
            for g in objs[i].get("geometry", []):
                _collect(g["boundaries"], vt)
                for th in g.get("texture", {}).values():
                    _collect(th["values"], uvt, skip_first=True)
        feat_objs: dict[str, Any] = {}
        for i in ids:
            oo = dict(objs[i])
            if "geometry" in oo:
                geoms = []
                for g in oo["geometry"]:
                    g = dict(g, boundaries=_remap(g["boundaries"], vt))
                    if "texture" in g:
                        g["texture"] = {t: {"values": _remap(th["values"], uvt, True)}
                                        for t, th in g["texture"].items()}  # fmt: skip
                    geoms.append(g)
                oo["geometry"] = geoms
            feat_objs[i] = oo
        all_v = doc["vertices"]
        feat: dict[str, Any] = {
            "type": "CityJSONFeature",
            "id": root,
            "CityObjects": feat_objs,
            "vertices": [all_v[v] for v in vt],
        }
        if app:
            fa = {k: v for k, v in app.items() if k != "vertices-texture"}
            if uvt:
                fa["vertices-texture"] = [app["vertices-texture"][u] for u in uvt]
            feat["appearance"] = fa
        out.append(feat)
    return out


class _Appearance:
    """Materials and textures of the faces being written (theme ``pgcad``)."""

    THEME = "pgcad"

    def __init__(
        self,
        m: Model,
        path: Path,
        objs: list[_Obj],
        geo: list[tuple[str, list[list[int]]] | None],
        faces: NDArray[np.int64],
        keep: NDArray[np.bool_],
        ring_face: NDArray[np.int64],
        ring_len: NDArray[np.int64],
        kept_rings: NDArray[np.bool_],
        new_len: NDArray[np.int64],
    ) -> None:
        n = len(faces)
        fmat = m.material_ids(_F)[faces].astype(np.int64)
        counts = [sum(sum(x) for x in g[1]) if g else 0 for g in geo]
        obj_mat = np.array([_object_material(m, o.members) for o in objs], dtype=np.int64)
        fmat = np.where(fmat >= 0, fmat, np.repeat(obj_mat, counts))
        used = np.unique(fmat[fmat >= 0])
        self.active = bool(len(used))
        self.materials = [m.materials[int(i)] for i in used]
        pos_of = np.full(max(len(m.materials), 1), -1, dtype=np.int64)
        pos_of[used] = np.arange(len(used))
        fpos = np.where(fmat >= 0, pos_of[np.maximum(fmat, 0)], -1)
        self.face_mat: list[int | None] = [None if x < 0 else x for x in fpos.tolist()]
        # Textures: one image per textured material (bytes or a readable file).
        stem = path.name
        for suf in (".city.jsonl", ".city.json", ".cityjson", ".jsonl", ".json"):
            if stem.lower().endswith(suf):
                stem = stem[: -len(suf)]
                break
        self.folder = path.parent
        self.images: list[tuple[str, bytes]] = []
        tex_of = np.full(len(used), -1, dtype=np.int64)
        names: set[str] = set()
        for k, mat in enumerate(self.materials):
            data = _image_bytes(mat.texture)
            if data is None:
                continue
            ext = "png" if data[:8] == b"\x89PNG\r\n\x1a\n" else "jpg"
            base = re.sub(r"[^A-Za-z0-9_.-]+", "_", mat.name) or "texture"
            fname = _unique_id(f"{stem}_{base}", names) + f".{ext}"
            tex_of[k] = len(self.images)
            self.images.append((fname, data))
        uv_start = m.uv_start.view()
        fuv = np.full(n, -1, dtype=np.int64)
        has = faces < len(uv_start)
        fuv[has] = uv_start[faces[has]]
        ftex = np.where(fpos >= 0, tex_of[np.maximum(fpos, 0)] if len(tex_of) else -1, -1)
        textured = (ftex >= 0) & (fuv >= 0)
        self.face_tex: list[Any] = [[[None]]] * n
        self.vt: list[list[float]] = []
        if textured.any():
            cface = np.repeat(ring_face, ring_len)
            per_face = np.bincount(ring_face, weights=ring_len, minlength=n).astype(np.int64)
            rank = np.arange(len(cface)) - offsets_from_lengths(per_face)[:-1][cface]
            sel = keep & textured[cface]
            uv = m.uv_data.view()[fuv[cface[sel]] + rank[sel]]
            first, inv = _row_ids(np.rint(uv * 1e7).astype(np.int64))
            self.vt = [[_r(a), _r(b)] for a, b in uv[first].tolist()]
            corner_uv = np.full(len(cface), -1, dtype=np.int64)
            corner_uv[sel] = inv
            kept_uv = corner_uv[keep]
            rings = np.split(kept_uv, np.cumsum(new_len[kept_rings])[:-1])
            tex_rings: dict[int, list[list[Any]]] = {}
            for r, lst in zip(np.flatnonzero(kept_rings).tolist(), rings, strict=True):
                f = int(ring_face[r])
                if textured[f]:
                    tex_rings.setdefault(f, []).append([int(ftex[f]), *lst.tolist()])
            for f, rl in tex_rings.items():
                self.face_tex[f] = rl
        self.textured = textured

    def add_to(
        self, gd: dict[str, Any], kind: str, solids: list[list[int]], span: slice,
        present: list[bool] | None,
    ) -> None:  # fmt: skip
        """Add ``material`` / ``texture`` members to a geometry (faces ``span``)."""
        if any(self.face_mat[f] is not None for f in range(span.start, span.stop)):
            vals = _nest(kind, solids, span, self.face_mat, present)
            gd["material"] = {self.THEME: {"values": vals}}
        if self.textured[span].any():
            vals = _nest(kind, solids, span, self.face_tex, present)
            gd["texture"] = {self.THEME: {"values": vals}}

    def appearance(self) -> dict[str, Any]:
        out: dict[str, Any] = {"materials": [_material_json(x) for x in self.materials]}
        if self.images and self.vt:
            out["textures"] = [
                {"type": "PNG" if f.endswith(".png") else "JPG", "image": f} for f, _ in self.images
            ]
            out["vertices-texture"] = self.vt
        return out

    def files(self) -> list[tuple[Path, bytes]]:
        """The texture images to write beside the document."""
        if not self.vt:
            return []
        return [(self.folder / fname, data) for fname, data in self.images]


def _object_material(m: Model, members: list[tuple[int, int]]) -> int:
    """The first material set on an object's member shapes (a solid's outer shell too)."""
    for t, i in members:
        mid = int(m.material_ids(t)[i])
        if mid >= 0:
            return mid
        if t == _SO:
            sh = int(m.so_s.view()[m.so_soff.view()[i]])
            mid = int(m.material_ids(_SH)[sh])
            if mid >= 0:
                return mid
    return -1


def _image_bytes(texture: str | bytes | None) -> bytes | None:
    if texture is None:
        return None
    if isinstance(texture, bytes):
        data = texture
    else:
        try:
            data = Path(texture).read_bytes()
        except OSError:
            return None
    if data[:8] == b"\x89PNG\r\n\x1a\n" or data[:3] == b"\xff\xd8\xff":
        return data
    return None


def _material_json(mat: Any) -> dict[str, Any]:
    r, g, b, a = mat.base_color
    return {
        "name": mat.name,
        "ambientIntensity": _r(mat.ambient),
        "diffuseColor": [_r(r), _r(g), _r(b)],
        "specularColor": [_r(mat.specular)] * 3,
        "shininess": _r(min(max(mat.shininess / 128.0, 0.0), 1.0)),
        "transparency": _r(1.0 - a),
        "isSmooth": False,
    }


def _nest(
    kind: str,
    solids: list[list[int]],
    span: slice,
    items: list[Any],
    present: list[bool] | None,
) -> list[Any]:
    """Nest the per-face ``items`` of one geometry (faces ``span`` of the flat arrays) like
    CityJSON ``boundaries`` of ``kind``; faces not ``present`` (None: all are) and empty
    shells are left out."""
    k = span.start

    def shell_of(n: int) -> list[Any]:
        nonlocal k
        if present is None:
            out = items[k : k + n]
        else:
            out = [items[f] for f in range(k, k + n) if present[f]]
        k += n
        return out

    if kind in ("MultiSurface", "CompositeSurface"):
        return shell_of(solids[0][0])
    nested: list[Any] = []
    for solid in solids:
        shells = [x for x in (shell_of(n) for n in solid) if x]
        if shells:
            nested.append(shells)
    if kind == "Solid":
        return nested[0] if nested else []
    return nested


def _r(x: float) -> float:
    return float(round(float(x), 6))


def _count_surfaces(boundaries: Any, kind: str) -> int:
    if kind in ("MultiSurface", "CompositeSurface"):
        return len(boundaries)
    if kind == "Solid":
        return sum(len(s) for s in boundaries)
    return sum(len(s) for solid in boundaries for s in solid)


# ============================================================================ reader
#: The counts of :func:`read` in ``report.counts`` (and ``meta["cityjson"]["report"]``).
READ_COUNTS = ("objects", "objects_with_geometry", "shapes", "solids", "faces", "surfaces",
               "triangulated_surfaces", "skipped_surfaces", "dropped_holes",
               "skipped_geometries")  # fmt: skip
#: Vertices farther than this from 0 (CRS units) are refused (reported).
MAX_COORDINATE = 1e9
#: Attributes nested deeper than this are not read (reported).
MAX_ATTRIBUTE_DEPTH = 32


def __getattr__(name: str) -> Any:
    if name == "ReadReport":  # merged into ImportReport (counts in ``report.counts``)
        msg = "pgcad.io.cityjson.ReadReport is deprecated: read() fills an ImportReport"
        warnings.warn(msg, DeprecationWarning, stacklevel=2)
        return ImportReport
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _report_dict(rep: ImportReport, version: str) -> dict[str, Any]:
    """The plain-data summary kept in ``model.meta["cityjson"]["report"]``."""
    out: dict[str, Any] = {"version": version}
    out.update({k: int(rep.counts[k]) for k in READ_COUNTS})
    out["messages"] = [str(e) for e in rep.entries[:100]]
    return out


_SURFACE_TYPES = {"MultiSurface": 1, "CompositeSurface": 1, "Solid": 2, "MultiSolid": 3,
                  "CompositeSolid": 3}  # fmt: skip


@dataclass
class _Src:
    mat_base: int = 0
    n_mat: int = 0
    tex_base: int = 0
    n_tex: int = 0
    uv_base: int = 0
    n_uv: int = 0

    def mat(self, i: Any) -> int:
        return self.mat_base + i if isinstance(i, int) and 0 <= i < self.n_mat else -1

    def tex(self, i: int) -> int:
        return self.tex_base + i if 0 <= i < self.n_tex else -1


class _Looks:
    """Appearance of the sources read: materials, texture images and texture vertices."""

    def __init__(self, source: Path, theme: str | None, report: ImportReport) -> None:
        self.source = source
        self.report = report
        self.theme = theme
        self.materials: list[Mapping[str, Any]] = []
        self.images: list[str | None] = []
        self.names: list[str] = []
        self.uv: list[NDArray[np.float64]] = []
        self.n_uv = 0
        self.missing: list[str] = []
        self._seen: dict[int, _Src] = {}
        self._made: dict[tuple[int, int], Material] = {}

    def add_source(self, app: Any) -> _Src:
        if not isinstance(app, Mapping):
            return _Src(len(self.materials), 0, len(self.images), 0, self.n_uv, 0)
        if id(app) in self._seen:
            return self._seen[id(app)]
        mats = [x for x in (app.get("materials") or []) if isinstance(x, Mapping)]
        texs = [x for x in (app.get("textures") or []) if isinstance(x, Mapping)]
        try:
            vt = np.asarray(app.get("vertices-texture") or [], dtype=np.float64).reshape(-1, 2)
        except (TypeError, ValueError):
            vt = np.zeros((0, 2))
        src = _Src(len(self.materials), len(mats), len(self.images), len(texs), self.n_uv, len(vt))
        self.materials.extend(mats)
        for k, t in enumerate(texs):
            img = str(t.get("image", ""))
            path = None
            if img:
                try:
                    path = resolve_beside(self.source, img, f"/appearance/textures/{k}/image")
                except FormatError as e:
                    self.report.skip(None, "texture outside the dataset's folder", e.what)
            ok = path is not None and path.is_file()
            self.images.append(str(path) if ok else None)
            self.names.append(Path(img).stem or "texture")
            if not ok and img and path is not None:
                self.missing.append(img)
        self.uv.append(vt)
        self.n_uv += len(vt)
        self._seen[id(app)] = src
        return src

    def values(self, member: Any, depth: int) -> tuple[Any, int | None]:
        """The theme's values of a geometry's ``material``/``texture`` member, wrapped to
        ``[solid][shell][surface]``, or a constant material ``value``."""
        if not isinstance(member, Mapping) or not member:
            return None, None
        key = self.theme if self.theme in member else next(iter(member))
        th = member.get(key)
        if not isinstance(th, Mapping):
            return None, None
        if isinstance(th.get("value"), int):
            return None, int(th["value"])
        v = th.get("values")
        return ([[v]] if depth == 1 else ([v] if depth == 2 else v)), None

    def material(self, mi: int, ti: int) -> Material:
        key = (mi, ti)
        made = self._made.get(key)
        if made is not None:
            return made
        tex = self.images[ti] if ti >= 0 else None
        if mi >= 0:
            made = _material_from_json(self.materials[mi], mi)
            if tex is not None:
                made = dataclasses.replace(made, texture=tex)
        else:
            made = Material(self.names[ti], base_color=(1.0, 1.0, 1.0, 1.0), texture=tex)
        self._made[key] = made
        return made


def _material_from_json(d: Mapping[str, Any], k: int) -> Material:
    def num(key: str, default: float) -> float:
        v = d.get(key, default)
        try:
            return min(max(float(v), 0.0), 1.0)
        except (TypeError, ValueError):
            return default

    def rgb(key: str, default: tuple[float, float, float]) -> tuple[float, float, float]:
        v = d.get(key)
        try:
            r, g, b = (min(max(float(c), 0.0), 1.0) for c in v)  # type: ignore[union-attr]
        except (TypeError, ValueError):
            return default
        return (r, g, b)

    r, g, b = rgb("diffuseColor", (0.8, 0.8, 0.8))
    spec = rgb("specularColor", (0.1, 0.1, 0.1))
    return Material(
        str(d.get("name") or f"material{k}"),
        base_color=(r, g, b, 1.0 - num("transparency", 0.0)),
        ambient=num("ambientIntensity", 0.2),
        specular=sum(spec) / 3.0,
        shininess=128.0 * num("shininess", 0.125),
    )


def _surface_uvs(surface: list[list[int]], tv: Any, n_uv: int) -> tuple[int, list[int]]:
    """The texture index of a surface and the texture vertex of each of its corners
    (``(-1, [])`` when the surface has no valid texture)."""
    try:
        ok = (
            isinstance(tv, list)
            and len(tv) == len(surface)
            and all(
                isinstance(t, list) and len(t) == len(r) + 1 and isinstance(t[0], int)
                and t[0] == tv[0][0] and min(t[1:]) >= 0 and max(t[1:]) < n_uv
                for t, r in zip(tv, surface, strict=True)
            )
        )  # fmt: skip
    except TypeError:
        ok = False
    if not ok:
        return -1, []
    return int(tv[0][0]), [x for t in tv for x in t[1:]]


def _same_lod(a: Any, b: Any) -> bool:
    """``"2"``, ``2`` and ``2.0`` are the same LoD; ``"2.2"`` is not ``"2"``."""
    return str(a) == str(b) or (_lod_key(a) == _lod_key(b) and _lod_key(a) >= 0)


def _lod_key(lod: Any) -> float:
    try:
        return float(str(lod))
    except ValueError:
        return -1.0


def _flat_attrs(
    attrs: Mapping[str, Any], prefix: str = "", *, deep: list[str], depth: int = 0
) -> dict[str, Any]:
    """Nested attributes as ``a.b.c`` keys (deeper than :data:`MAX_ATTRIBUTE_DEPTH`:
    left out, their keys appended to ``deep``)."""
    out: dict[str, Any] = {}
    for k, v in attrs.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            if depth >= MAX_ATTRIBUTE_DEPTH:
                deep.append(key)
                continue
            out.update(_flat_attrs(v, key + ".", deep=deep, depth=depth + 1))
            continue
        sv = _json_safe(v)
        if sv is not None and key:
            out[key] = sv
    return out


def _loads(data: bytes | str) -> Any:
    """JSON decoding (orjson when installed: a few times faster on large files)."""
    if _orjson is not None:
        return _orjson.loads(data)
    return json.loads(data)


def _load(path: Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The CityJSON document, and the CityJSONFeatures of a CityJSONSeq file."""
    data = path.read_bytes()
    err: Exception
    try:
        return _loads(data), []
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError) as e:
        err = e
    lines = [ln for ln in data.splitlines() if ln.strip()]
    try:
        docs = [_loads(ln) for ln in lines]
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError):
        docs = []
    if len(docs) < 2 or not isinstance(docs[0], dict):
        where = f"byte {err.pos}" if isinstance(err, json.JSONDecodeError) else None
        if isinstance(err, RecursionError):
            why = "JSON nested too deeply"
        elif isinstance(err, UnicodeDecodeError):
            why, where = f"not UTF-8 ({err.reason})", f"byte {err.start}"
        else:
            why = f"not JSON ({err})"
        raise FormatError(why, path=path, where=where) from err
    bad = [k for k, d in enumerate(docs[1:]) if not isinstance(d, dict)]
    if bad:
        raise FormatError("a line is not a JSON object", path=path, where=f"line {bad[0] + 2}")
    return docs[0], docs[1:]


def _triples(v: Any, path: Path, where: str) -> NDArray[np.float64]:
    """A JSON list of ``[x, y, z]`` as a ``(n, 3)`` float64 array (FormatError if not)."""
    try:
        a = np.asarray(v if v is not None else [], dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as e:
        raise FormatError(f"not a list of numbers ({e})", path=path, where=where) from e
    if a.size == 0:
        return np.zeros((0, 3))
    if a.ndim != 2 or a.shape[1] != 3:
        raise FormatError(f"not a list of [x, y, z] (shape {a.shape})", path=path, where=where)
    return a


def _transform(doc: Mapping[str, Any], path: Path) -> tuple[NDArray[np.float64], ...]:
    """The ``scale`` and ``translate`` of a document (finite; scale not zero)."""
    tr = doc.get("transform") or {}
    if not isinstance(tr, Mapping):
        raise FormatError("not an object", path=path, where="/transform")
    out = []
    for key, default in (("scale", 1.0), ("translate", 0.0)):
        v = _triples([tr.get(key, [default] * 3)], path, f"/transform/{key}")[0]
        if not np.isfinite(v).all() or (key == "scale" and (v == 0).any()):
            raise FormatError(f"{key} {v.tolist()} is not usable", path=path,
                              where=f"/transform/{key}")  # fmt: skip
        out.append(v)
    return out[0], out[1]


@dataclass
class _Flat:
    """Every chosen geometry of a dataset flattened into rings (see :func:`_flatten`)."""

    ring_len: list[int] = field(default_factory=list)
    corner_ids: list[int] = field(default_factory=list)  # into the concatenated vertices
    uv_chunks: list[tuple[int, list[int]]] = field(default_factory=list)  # (corner, uv ids)
    surf_rings: list[int] = field(default_factory=list)
    surf_geo: list[int] = field(default_factory=list)  # geometry number of each surface
    surf_solid: list[int] = field(default_factory=list)
    surf_shell: list[int] = field(default_factory=list)
    surf_label: list[dict[str, Any] | None] = field(default_factory=list)
    surf_app: list[tuple[int, int]] = field(default_factory=list)  # (material, texture)
    geos: list[dict[str, Any]] = field(default_factory=list)  # object info per geometry
    no_geo: dict[str, Any] = field(default_factory=dict)
    local: list[NDArray[np.float64]] = field(default_factory=list)  # vertices per source


def _flatten(
    sources: list[tuple[dict[str, Any], NDArray[np.float64], dict[str, Any]]],
    origin: NDArray[np.float64],
    doc: Mapping[str, Any],
    lod: str | float | None,
    looks: _Looks,
    rep: ImportReport,
) -> _Flat:
    """Choose one geometry per CityObject and flatten its surfaces (the only per-surface
    Python loop of the reader); bad surfaces are counted and left out."""
    fl = _Flat()
    geos, no_geo, locals_ = fl.geos, fl.no_geo, fl.local
    gt = doc.get("geometry-templates")
    templates = (gt.get("templates") if isinstance(gt, Mapping) else None) or []
    try:
        tverts = np.asarray(gt.get("vertices-templates") or [], np.float64).reshape(-1, 3)  # type: ignore[union-attr]
    except (AttributeError, TypeError, ValueError):
        tverts = np.zeros((0, 3))

    def resolve(g: dict[str, Any]) -> dict[str, Any] | None:
        """The geometry to read: itself, or the template of a GeometryInstance."""
        if g.get("type") in _SURFACE_TYPES:
            return g
        t = g.get("template")
        if g.get("type") == "GeometryInstance" and isinstance(t, int) and 0 <= t < len(templates):
            tg = templates[t]
            if isinstance(tg, dict) and tg.get("type") in _SURFACE_TYPES:
                return tg
        return None

    base = 0
    for objects, world, src_doc in sources:
        base = sum(len(x) for x in locals_)
        locals_.append(world - origin)
        n_src = len(world)
        src_app = looks.add_source(src_doc.get("appearance") or doc.get("appearance"))
        for oid, o in objects.items():
            rep.counts["objects"] += 1
            if not isinstance(o, Mapping):
                rep.skip(str(oid), "not a CityObject", f"/CityObjects/{oid}")
                continue
            otype = str(o.get("type", "GenericCityObject"))
            attrs_in = o.get("attributes") or {}
            deep: list[str] = []
            attrs = _flat_attrs(attrs_in, deep=deep) if isinstance(attrs_in, Mapping) else {}
            if deep:
                why = f"nested deeper than {MAX_ATTRIBUTE_DEPTH} levels; left out"
                rep.invalid(str(oid), "attribute", deep[0], why)
            gs = [g for g in (o.get("geometry") or []) if isinstance(g, dict)]
            usable = [(g, r) for g in gs if (r := resolve(g)) is not None]
            rep.counts["skipped_geometries"] += len(gs) - len(usable)
            if lod is not None:
                chosen = [gr for gr in usable if _same_lod(gr[1].get("lod"), lod)]
            else:
                chosen = sorted(usable, key=lambda gr: _lod_key(gr[1].get("lod")))[-1:]
            info = {"type": otype, "attributes": attrs,
                    "children": list(o.get("children") or []),
                    "parents": list(o.get("parents") or [])}  # fmt: skip
            if not chosen:
                no_geo[str(oid)] = info
                continue
            inst, g = chosen[0]
            gno = len(geos)
            geos.append({"id": str(oid), "info": info, "type": g["type"], "lod": g.get("lod")})
            sizes = [len(x) for x in _flat_lists(fl)]
            n_blocks = len(locals_)
            try:
                if inst is g:
                    _add_geometry(fl, g, gno, str(oid), n_src, base, src_app, looks, rep)
                else:
                    # A template placed by its 4x4 matrix at the reference point.
                    mat = np.asarray(inst["transformationMatrix"], np.float64).reshape(4, 4)
                    ref = world[int(inst["boundaries"][0])]
                    placed = tverts @ mat[:3, :3].T + mat[:3, 3] + ref - origin
                    tbase = sum(len(x) for x in locals_)
                    locals_.append(placed)
                    _add_geometry(fl, g, gno, str(oid), len(placed), tbase, src_app, looks, rep)
            except (TypeError, ValueError, KeyError, AttributeError, IndexError,
                    OverflowError, RecursionError) as e:  # fmt: skip
                for lst, n in zip(_flat_lists(fl), sizes, strict=True):
                    del lst[n:]
                del locals_[n_blocks:]
                geos.pop()
                no_geo[str(oid)] = info
                rep.counts["skipped_geometries"] += 1
                rep.skip(str(oid), "malformed geometry", f"{type(e).__name__}: {e}")
    return fl


def _flat_lists(fl: _Flat) -> list[list[Any]]:
    return [fl.ring_len, fl.corner_ids, fl.uv_chunks, fl.surf_rings, fl.surf_geo,
            fl.surf_solid, fl.surf_shell, fl.surf_label, fl.surf_app]  # fmt: skip


class _BadIndex(Exception):
    """A vertex index out of range (the geometry is re-read surface by surface)."""


def _add_geometry(
    fl: _Flat,
    g: Mapping[str, Any],
    gno: int,
    oid: str,
    n_src: int,
    base: int,
    src_app: _Src,
    looks: _Looks,
    rep: ImportReport,
) -> None:
    """Append the surfaces of one geometry (vertex ids offset by ``base``) to ``fl``.

    Vertex indices are checked once per geometry; only a geometry with a bad index is
    re-read with per-surface checks (bad surfaces skipped)."""
    sizes = [len(x) for x in _flat_lists(fl)]
    c0 = len(fl.corner_ids)
    mark = rep.checkpoint()
    try:
        _add_surfaces(fl, g, gno, oid, base, src_app, looks, rep, None)
        ids = fl.corner_ids[c0:]
        if ids and (min(ids) < base or max(ids) >= base + n_src):
            raise _BadIndex
    except (_BadIndex, TypeError):
        for lst, n in zip(_flat_lists(fl), sizes, strict=True):
            del lst[n:]
        rep.rollback(mark)
        _add_surfaces(fl, g, gno, oid, base, src_app, looks, rep, n_src)


def _add_surfaces(
    fl: _Flat,
    g: Mapping[str, Any],
    gno: int,
    oid: str,
    base: int,
    src_app: _Src,
    looks: _Looks,
    rep: ImportReport,
    check: int | None,
) -> None:
    """The surface loop of :func:`_add_geometry`; ``check``: vertex count to validate
    every ring against (None: no per-ring check)."""
    depth = _SURFACE_TYPES[g["type"]]
    bnd = g.get("boundaries") or []
    sem = g.get("semantics") or {}
    surfaces = sem.get("surfaces") or []
    values = sem.get("values")
    sem_labels = [_surface_label(x) if isinstance(x, Mapping) else None for x in surfaces]
    solids = [[bnd]] if depth == 1 else ([bnd] if depth == 2 else bnd)
    svals = [[values]] if depth == 1 else ([values] if depth == 2 else values)
    mwrap, mconst = looks.values(g.get("material"), depth)
    twrap, _ = looks.values(g.get("texture"), depth)
    ids, rl = fl.corner_ids, fl.ring_len
    for si, solid in enumerate(solids):
        for hi, shell in enumerate(solid):
            vals = _nested(svals, si, hi)
            mvals = _nested(mwrap, si, hi)
            tvals = _nested(twrap, si, hi)
            for k, surface in enumerate(shell):
                if check is not None:
                    try:
                        ok = all(len(r) > 0 and min(r) >= 0 and max(r) < check for r in surface)
                    except TypeError:
                        ok = False
                else:
                    ok = True
                if not ok or not isinstance(surface, list) or not surface:
                    rep.skip(oid, "bad surface", f"surface {k} has no ring or a bad vertex index")
                    rep.counts["skipped_surfaces"] += 1
                    continue
                c = len(ids)
                if base == 0:
                    ids.extend(chain.from_iterable(surface))
                else:
                    ids.extend(x + base for x in chain.from_iterable(surface))
                rl.extend(map(len, surface))
                sv = vals[k] if isinstance(vals, list) and k < len(vals) else None
                lab = sem_labels[sv] if isinstance(sv, int) and 0 <= sv < len(sem_labels) else None
                ti = -1
                if tvals is not None:
                    tv = tvals[k] if isinstance(tvals, list) and k < len(tvals) else None
                    ti, uvs = _surface_uvs(surface, tv, src_app.n_uv)
                    if ti >= 0:
                        fl.uv_chunks.append((c, [x + src_app.uv_base for x in uvs]))
                mi = mvals[k] if isinstance(mvals, list) and k < len(mvals) else mconst
                fl.surf_app.append((src_app.mat(mi), src_app.tex(ti)))
                fl.surf_rings.append(len(surface))
                fl.surf_geo.append(gno)
                fl.surf_solid.append(si)
                fl.surf_shell.append(hi)
                fl.surf_label.append(lab)


def _assemble(
    m: Model, fl: _Flat, fidx: NDArray[np.int64], face_surf: NDArray[np.int64], rep: ImportReport
) -> tuple[NDArray[np.int8], NDArray[np.int64]]:
    """Shells, solids and compounds of the built faces, one top-level shape per geometry,
    labelled with the object's attributes; returns the top-level types and indices."""
    geos, no_geo = fl.geos, fl.no_geo
    surf_geo, surf_solid, surf_shell = fl.surf_geo, fl.surf_solid, fl.surf_shell
    # Shells: one per (geometry, solid, shell) in order.
    sg = np.asarray(surf_geo, dtype=np.int64)[face_surf]
    ss = np.asarray(surf_solid, dtype=np.int64)[face_surf]
    sh = np.asarray(surf_shell, dtype=np.int64)[face_surf]
    out_t: list[int] = []
    out_i: list[int] = []
    out_rows: list[dict[str, Any]] = []
    if len(fidx):
        key = np.stack([sg, ss, sh], axis=1)
        brk = np.r_[True, np.any(key[1:] != key[:-1], axis=1)]
        starts = np.flatnonzero(brk)
        lengths = np.diff(np.r_[starts, len(fidx)])
        s0 = m.add_shells(lengths, fidx)
        shell_ids = s0 + np.arange(len(starts))
        closed = _shells_closed(m, shell_ids)
        sk = key[starts]
        geo_of_shell = sk[:, 0]
        bounds = np.searchsorted(geo_of_shell, np.arange(len(geos) + 1))
    else:
        bounds = np.zeros(len(geos) + 1, dtype=np.int64)
    solid_rows: list[tuple[int, list[int]]] = []
    if len(fidx):
        solid_no, shell_list, closed_list = sk[:, 1].tolist(), shell_ids.tolist(), closed.tolist()
    pending: list[tuple[int, str, list[tuple[str, Any]]]] = []
    for gno, gi in enumerate(geos):
        a, b = int(bounds[gno]), int(bounds[gno + 1])
        if a == b:
            rep.skip(gi["id"], "no valid surface")
            no_geo[gi["id"]] = gi["info"]
            continue
        members: list[tuple[str, Any]] = []
        # Shells of one solid are consecutive (sorted by geometry, solid, shell).
        k = a
        while k < b:
            e = k + 1
            while e < b and solid_no[e] == solid_no[k]:
                e += 1
            ids = shell_list[k:e]
            if all(closed_list[k:e]):
                members.append(("solid", ids))
            elif len(ids) == 1:
                members.append(("shell", ids[0]))
            else:
                fs = csr_gather(m.s_foff.view(), m.s_f.view(), ids)[0]
                members.append(("shell", m.add_shells(np.array([len(fs)]), fs)))
            k = e
        pending.append((gno, gi["id"], members))
    for _gno, _oid, members in pending:
        for kind, val in members:
            if kind == "solid":
                solid_rows.append((len(solid_rows), val))
    if solid_rows:
        so0 = m.add_solids(np.array([len(v) for _, v in solid_rows]),
                           np.concatenate([np.asarray(v) for _, v in solid_rows]))  # fmt: skip
    solid_it = iter(range(len(solid_rows)))
    comp_lengths: list[int] = []
    comp_t: list[int] = []
    comp_i: list[int] = []
    comp_slots: list[int] = []
    shell_labels: list[tuple[int, dict[str, Any]]] = []
    for gno, oid, members in pending:
        gi = geos[gno]
        info = gi["info"]
        olab: dict[str, Any] = dict(info["attributes"])
        olab.update({"CityObjectId": oid, "CityObjectType": info["type"],
                    "lod": str(gi["lod"]), "GeometryType": gi["type"]})  # fmt: skip
        if info["parents"]:
            olab["CityObjectParent"] = str(info["parents"][0])
        if info["children"]:
            olab["CityObjectChildren"] = ",".join(str(c) for c in info["children"])
        items: list[tuple[int, int]] = []
        for kind, val in members:
            if kind == "solid":
                items.append((_SO, so0 + next(solid_it)))
                shell_labels.extend((int(x), olab) for x in val)
                rep.counts["solids"] += 1
            else:
                items.append((_SH, int(val)))
        if len(items) == 1:
            out_t.append(items[0][0])
            out_i.append(items[0][1])
        else:
            comp_slots.append(len(out_t))
            comp_lengths.append(len(items))
            comp_t.extend(t for t, _ in items)
            comp_i.extend(i for _, i in items)
            out_t.append(_C)
            out_i.append(-1)
        out_rows.append(olab)
    if comp_lengths:
        c0 = m.add_compounds(np.asarray(comp_lengths), np.asarray(comp_t, dtype=np.int8),
                             np.asarray(comp_i, dtype=np.int64))  # fmt: skip
        for k, slot in enumerate(comp_slots):
            out_i[slot] = c0 + k
    tt = np.asarray(out_t, dtype=np.int8)
    ii = np.asarray(out_i, dtype=np.int64)
    for t in np.unique(tt).tolist():
        sel = np.flatnonzero(tt == t)
        order = sel[np.argsort(ii[sel], kind="stable")]
        m.labels.add_rows(int(t), ii[order], [out_rows[k] for k in order])
    if shell_labels:
        shell_labels.sort(key=lambda x: x[0])
        m.labels.add_rows(_SH, np.asarray([s for s, _ in shell_labels], dtype=np.int64),
                          [lab for _, lab in shell_labels])  # fmt: skip
    rep.counts["shapes"] = len(out_t)
    for row in out_rows:
        rep.count_read(str(row["CityObjectType"]))
    return tt, ii


def read(
    path: str | os.PathLike[str],
    *,
    lod: str | float | None = None,
    model: Model | None = None,
    appearance: bool = True,
    theme: str | None = None,
    report: ImportReport | None = None,
) -> ShapeList:
    """Read a CityJSON (1.0/1.1/2.0) or CityJSONSeq (``.jsonl``) file into a new model.

    Parameters
    ----------
    path : str or PathLike
        ``.city.json``, ``.json`` or ``.city.jsonl``.
    lod : str or float, optional
        The LoD to read (objects without it are skipped); default the highest per object.
    model : Model, optional
        Target model (default a new one). Its ``crs``/``origin`` are set from the file
        when it has no shapes yet.
    appearance : bool
        Read materials (face materials) and textures (face UVs, and the image path as the
        material's ``texture`` when the file exists beside the dataset).
    theme : str, optional
        The appearance theme to read (default the first of each geometry).
    report : ImportReport, optional
        Receives every skipped surface, geometry and object, dropped hole and refused
        texture, with the counts of :data:`READ_COUNTS` in ``report.counts``; attached
        as ``model.meta["import_report"]``.

    Returns
    -------
    ShapeList
        One shape per CityObject with geometry, in file order: a Solid (closed), a Shell,
        or a Compound (multi-solids); geometry instances are read through their template.
        ``model.meta["cityjson"]`` holds the ``report`` (the counts and first 100
        entries of the import report as plain data),
        the ``version``, the ``metadata`` and the ``objects_without_geometry``
        (id -> type, attributes, children).

    Raises
    ------
    FormatError
        Not a CityJSON file, or an unreadable one (not JSON, nested too deeply, a
        ``transform`` or ``vertices`` list that is not numbers); bad objects and
        surfaces are reported instead. Texture images outside the dataset's folder
        (absolute paths, ``..``, URLs) are not read (reported).

    Examples
    --------
    >>> import pgcad, tempfile, os
    >>> from pgcad import Face, FaceExtrusion, Vertex, Wire, ShapeType
    >>> with pgcad.Model():
    ...     f = Face(Wire([Vertex(0, 0), Vertex(8, 0), Vertex(8, 6), Vertex(0, 6)], closed=True))
    ...     shell = FaceExtrusion("Extr", [f]).set_value(9.0).apply().of_type(ShapeType.SHELL)
    >>> p = write(os.path.join(tempfile.mkdtemp(), "b.city.json"), shell)
    >>> shapes = read(p)
    >>> s = shapes.first
    >>> s.type.name, round(s.volume, 6), s.labels.get("CityObjectType"), s.labels.get("lod")
    ('SOLID', 432.0, 'Building', '1')
    >>> sorted(set(shapes.unfold(ShapeType.FACE).label_values("Location")))
    ['Bottom', 'Roof', 'Side']
    """
    p = Path(path)
    if not p.exists():
        raise FormatError(f"cannot read {str(p)!r}: no such file")
    doc, features = _load(p)
    if not isinstance(doc, dict) or doc.get("type") not in ("CityJSON", "CityJSONFeature"):
        raise FormatError(f"cannot read {str(p)!r}: not a CityJSON document")
    version = str(doc.get("version", ""))
    rep = report if report is not None else ImportReport(p.name)
    m = model if model is not None else Model()
    tr = doc.get("transform") or {}
    scale, translate = _transform(doc, p)
    # Each source: (CityObjects, world vertices).
    sources: list[tuple[dict[str, Any], NDArray[np.float64], dict[str, Any]]] = []
    for k, d in enumerate([doc, *features]):
        where = "/vertices" if k == 0 else f"line {k + 1}: /vertices"
        with np.errstate(over="ignore", invalid="ignore"):
            w = _triples(d.get("vertices"), p, where) * scale + translate
        bad = ~np.isfinite(w).all(axis=1) | (np.abs(w) > MAX_COORDINATE).any(axis=1)
        if bad.any():
            w[bad] = np.nan  # their surfaces are skipped (non-finite corners)
            rep.invalid(None, "vertices", f"{int(bad.sum())} of {len(w)}",
                        f"{where}: not finite or beyond {MAX_COORDINATE:g}; "
                        "their surfaces are left out")  # fmt: skip
        objs = d.get("CityObjects", {}) or {}
        if not isinstance(objs, Mapping):
            raise FormatError(
                "not an object", path=p, where=where.replace("vertices", "CityObjects")
            )
        sources.append((dict(objs), w, d))
    all_world = [w for _, w, _ in sources if np.isfinite(w).any()]
    fresh = m.count(ShapeType.VERTEX) == 0
    if fresh:
        if tr:
            m.origin = translate.copy()
        elif all_world:
            m.origin = np.min([np.nanmin(w, axis=0) for w in all_world], axis=0)
        ref = (doc.get("metadata") or {}).get("referenceSystem")
        m.crs = crs_from_reference_system(ref) if ref else m.crs
    origin = np.asarray(m.origin, dtype=np.float64)

    looks = _Looks(p, theme, rep)
    fl = _flatten(sources, origin, doc, lod, looks, rep)
    geos, surf_label, surf_app = fl.geos, fl.surf_label, fl.surf_app
    rep.counts["objects_with_geometry"] = len(geos)
    rep.counts["surfaces"] = len(fl.surf_rings)
    L = np.asarray(fl.ring_len, dtype=np.int64)
    all_local = np.concatenate(fl.local) if fl.local else np.zeros((0, 3))
    pos = all_local[np.asarray(fl.corner_ids, dtype=np.int64)]
    face_pos, face_len, face_rpf, face_src, face_surf, face_tri, rep_upd = _clean_surfaces(
        pos, L, np.asarray(fl.surf_rings, dtype=np.int64)
    )
    rep.counts["triangulated_surfaces"] += rep_upd["triangulated"]
    rep.counts["skipped_surfaces"] += rep_upd["skipped"]
    rep.counts["dropped_holes"] += rep_upd["dropped_holes"]
    surf_oid = [geos[g]["id"] for g in fl.surf_geo]
    for k in rep_upd["outside_holes"]:
        rep.repair(surf_oid[k], "hole outside its outer ring", "the hole was dropped")

    with m.transaction():
        faces, kept = faces_from_rings_salvaged(
            face_pos, face_len, face_rpf, model=m, report=rep,
            face_id=lambda f: surf_oid[face_surf[f]],
        )  # fmt: skip
        if len(kept) < len(face_rpf):
            rep.counts["skipped_surfaces"] += len(face_rpf) - len(kept)
            keep_c, keep_r = face_masks(kept, face_len, face_rpf)
            face_pos, face_src, face_len = face_pos[keep_c], face_src[keep_c], face_len[keep_r]
            face_rpf, face_surf, face_tri = face_rpf[kept], face_surf[kept], face_tri[kept]
        rep.counts["faces"] = len(faces)
        fidx = faces.indices
        # Face labels: semantics (+ Triangulated), one constant batch per distinct label
        # when there are few (the common case), else one row per face.
        _label_faces(m, fidx, [surf_label[k] for k in face_surf.tolist()], face_tri)
        if appearance and len(fidx) and (looks.materials or looks.images):
            _apply_looks(m, looks, fidx, face_pos, face_src, face_surf, surf_app,
                         _corner_uvs(fl, len(pos)), rep)  # fmt: skip
        tt, ii = _assemble(m, fl, fidx, face_surf, rep)
    m.meta["cityjson"] = {
        "version": version,
        "metadata": doc.get("metadata") or {},
        "objects_without_geometry": fl.no_geo,
        "report": _report_dict(rep, version),
    }
    m.meta["import_report"] = rep
    return ShapeList._from_arrays(m, tt, ii)


def _corner_uvs(fl: _Flat, n: int) -> NDArray[np.int64]:
    """Texture vertex of every flattened corner (-1: none)."""
    out = np.full(n, -1, dtype=np.int64)
    for c, uvs in fl.uv_chunks:
        out[c : c + len(uvs)] = uvs
    return out


def _apply_looks(
    m: Model,
    looks: _Looks,
    fidx: NDArray[np.int64],
    face_pos: NDArray[np.float64],
    face_src: NDArray[np.int64],
    face_surf: NDArray[np.int64],
    surf_app: list[tuple[int, int]],
    corner_uv: NDArray[np.int64],
    rep: ImportReport,
) -> None:
    """Set face materials and UVs from the surfaces' appearance."""
    from pgcad.ops.texture import set_face_uvs

    sa = np.asarray(surf_app, dtype=np.int64).reshape(-1, 2)[face_surf]
    ids = np.full(len(fidx), -1, dtype=np.int32)
    combos, inv = np.unique(sa, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    for k, (mi, ti) in enumerate(combos.tolist()):
        if mi >= 0 or ti >= 0:
            ids[inv == k] = m.material_index(looks.material(int(mi), int(ti)))
    if (ids >= 0).any():
        m.material_ids(_F)[fidx] = ids
    for img in dict.fromkeys(looks.missing):
        rep.note("texture image not found", img)
    textured = sa[:, 1] >= 0
    if not textured.any() or not looks.n_uv:
        return
    # UV of every face corner; faces_from_rings may have reversed hole rings.
    cu = corner_uv[face_src]
    verts, ring_len, _, _ = face_corners(m, fidx)
    cring = np.repeat(np.arange(len(ring_len)), ring_len)
    same = np.all(m.pos.view()[verts] == face_pos, axis=1)
    flipped = np.bincount(cring, weights=~same, minlength=len(ring_len)) > 0
    if flipped.any():
        start = offsets_from_lengths(ring_len)[:-1]
        j = np.arange(len(cu)) - start[cring]
        L = ring_len[cring]
        cu = cu[np.where(flipped[cring], start[cring] + (L - j) % L, np.arange(len(cu)))]
    corner_face = np.repeat(np.arange(len(fidx)), _corners_per_face(m, fidx))
    ok = textured.copy()
    np.logical_and.at(ok, corner_face, cu >= 0)
    sel = ok[corner_face]
    if ok.any():
        uv = np.concatenate(looks.uv)[cu[sel]]
        set_face_uvs(m, fidx[ok], uv)


def _corners_per_face(m: Model, faces: NDArray[np.int64]) -> NDArray[np.int64]:
    _, ring_len, ring_face, _ = face_corners(m, faces)
    return np.bincount(ring_face, weights=ring_len, minlength=len(faces)).astype(np.int64)


def _label_faces(
    m: Model,
    faces: NDArray[np.int64],
    labels: list[dict[str, Any] | None],
    triangulated: NDArray[np.bool_],
) -> None:
    """Attach each face's semantic label (plus ``Triangulated=True`` for triangles)."""
    # Surfaces share label dicts: group by identity first, by content second.
    by_id: dict[tuple[int, bool], list[int]] = {}
    first: dict[tuple[int, bool], dict[str, Any] | None] = {}
    for k, (lab, tri) in enumerate(zip(labels, triangulated.tolist(), strict=True)):
        if lab is None and not tri:
            continue
        key = (id(lab), tri)
        lst = by_id.get(key)
        if lst is None:
            by_id[key] = lst = []
            first[key] = lab
        lst.append(k)
    groups: dict[tuple[Any, ...], list[int]] = {}
    rows: dict[tuple[Any, ...], dict[str, Any]] = {}
    for key, ks in by_id.items():
        lab = first[key]
        row = dict(lab) if lab else {}
        if key[1]:
            row["Triangulated"] = True
        sig = tuple((k, type(v).__name__, v) for k, v in row.items())
        groups.setdefault(sig, []).extend(ks)
        rows.setdefault(sig, row)
    if not groups:
        return
    if len(groups) <= 64:
        for sig, ks in groups.items():
            m.labels.add_batch(_F, faces[np.asarray(ks, dtype=np.int64)], rows[sig])
        return
    ks_all = sorted(k for ks in groups.values() for k in ks)
    by_k = {k: rows[sig] for sig, ks in groups.items() for k in ks}
    m.labels.add_rows(_F, faces[np.asarray(ks_all, dtype=np.int64)], [by_k[k] for k in ks_all])


def _nested(vals: Any, si: int, hi: int) -> Any:
    try:
        return vals[si][hi]
    except (IndexError, TypeError, KeyError):
        return None


def _surface_label(s: Mapping[str, Any]) -> dict[str, Any] | None:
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
        sv = _json_safe(v)
        if sv is not None and k not in lab:
            lab[k] = sv
    return lab


def _clean_surfaces(
    pos: NDArray[np.float64], L: NDArray[np.int64], rps: NDArray[np.int64]
) -> tuple[
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.bool_],
    dict[str, Any],
]:
    """Make surfaces valid faces for :func:`faces_from_rings`.

    Closing corners and repeated consecutive corners are dropped, holes with < 3 corners
    dropped, surfaces with a degenerate outer ring skipped, non-planar surfaces
    triangulated (each triangle a face). Returns the face arrays (positions, ring lengths,
    rings per face), the input corner of every output corner, each face's surface number,
    whether it is a triangle of a triangulated surface, and counts.
    """
    counts: dict[str, Any] = {"triangulated": 0, "skipped": 0, "dropped_holes": 0,
                              "outside_holes": []}  # fmt: skip
    S = len(rps)
    empty = (np.zeros((0, 3)), np.zeros(0, np.int64), np.zeros(0, np.int64),
             np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, bool), counts)  # fmt: skip
    if S == 0:
        return empty
    R = len(L)
    cring = np.repeat(np.arange(R), L)
    ring_surf = np.repeat(np.arange(S), rps)
    # Repeated consecutive corners (and the closing corner) by position.
    nxt = ring_next(L)
    keep = np.any(pos != pos[nxt], axis=1)
    L2 = np.bincount(cring[keep], minlength=R)
    ring_no = np.arange(R) - np.repeat(offsets_from_lengths(rps)[:-1], rps)
    bad_ring = L2 < 3
    bad_surf = np.zeros(S, dtype=bool)
    bad_surf[ring_surf[bad_ring & (ring_no == 0)]] = True
    counts["dropped_holes"] += int((bad_ring & (ring_no > 0) & ~bad_surf[ring_surf]).sum())
    ring_keep = ~bad_ring & ~bad_surf[ring_surf]
    keep &= ring_keep[cring]
    src = np.flatnonzero(keep)
    pos, cring = pos[keep], cring[keep]
    L = L2[ring_keep]
    ring_surf = ring_surf[ring_keep]
    surf_ids = np.flatnonzero(~bad_surf)
    rps = np.bincount(ring_surf, minlength=S)[surf_ids]
    ring_surf = np.searchsorted(surf_ids, ring_surf)
    counts["skipped"] += int(bad_surf.sum())
    # Holes must lie in their outer ring (in the plane of the outer ring).
    out_h = _holes_outside(pos, L, rps)
    if out_h.any():
        counts["dropped_holes"] += int(out_h.sum())
        counts["outside_holes"] = surf_ids[ring_surf[out_h]].tolist()
        ck = ~out_h[np.repeat(np.arange(len(L)), L)]
        pos, src, L, ring_surf = pos[ck], src[ck], L[~out_h], ring_surf[~out_h]
        rps = np.bincount(ring_surf, minlength=len(rps))
    # Planarity and area, exactly as faces_from_rings checks them (same batch scale).
    ok, planar = _face_checks(pos, L, rps)
    degenerate = ~ok
    counts["skipped"] += int(degenerate.sum())
    nonplanar = ok & ~planar
    good = ok & planar
    ring_good = good[ring_surf]
    c_good = np.repeat(ring_good, L)
    out_pos = [pos[c_good]]
    out_src = [src[c_good]]
    out_L = [L[ring_good]]
    out_rpf = [rps[good]]
    out_surf = [surf_ids[good]]
    out_tri = [np.zeros(int(good.sum()), dtype=bool)]
    if nonplanar.any():
        tp, ts, tc = _triangulate(pos, L, rps, nonplanar)
        tri_ok = _face_checks(tp, np.full(len(ts), 3), np.ones(len(ts), np.int64))[0] \
            if len(ts) else np.zeros(0, bool)  # fmt: skip
        tp = tp.reshape(-1, 3, 3)[tri_ok].reshape(-1, 3)
        out_src.append(src[tc.reshape(-1, 3)[tri_ok].reshape(-1)])
        ts = ts[tri_ok]
        done = np.unique(ts)
        counts["triangulated"] += len(done)
        counts["skipped"] += int(nonplanar.sum()) - len(done)
        out_pos.append(tp)
        out_L.append(np.full(len(ts), 3, np.int64))
        out_rpf.append(np.ones(len(ts), np.int64))
        out_surf.append(surf_ids[np.flatnonzero(nonplanar)][ts] if len(ts) else ts)
        out_tri.append(np.ones(len(ts), dtype=bool))
    fpos = np.concatenate(out_pos)
    fsrc = np.concatenate(out_src)
    fL = np.concatenate(out_L)
    frpf = np.concatenate(out_rpf)
    fsurf = np.concatenate(out_surf)
    ftri = np.concatenate(out_tri)
    # Keep surfaces in their original order (triangles where their surface was).
    order = np.argsort(fsurf, kind="stable")
    if not np.array_equal(order, np.arange(len(order))):
        ring_off = offsets_from_lengths(frpf)
        rings, _ = csr_gather(ring_off, np.arange(len(fL)), order)
        c_off = offsets_from_lengths(fL)
        corners, _ = csr_gather(c_off, np.arange(len(fpos)), rings)
        fsrc = fsrc[corners]
        fpos, fL, frpf, fsurf, ftri = (
            fpos[corners],
            fL[rings],
            frpf[order],
            fsurf[order],
            ftri[order],
        )
    # Re-check the combined batch (its scale may differ) and drop anything still failing.
    ok2, planar2 = _face_checks(fpos, fL, frpf)
    good2 = ok2 & planar2
    if not good2.all():
        counts["skipped"] += int((~good2).sum())
        rk = np.repeat(good2, frpf)
        ck = np.repeat(rk, fL)
        fpos, fsrc = fpos[ck], fsrc[ck]
        fL, frpf, fsurf, ftri = fL[rk], frpf[good2], fsurf[good2], ftri[good2]
    return fpos, fL, frpf, fsrc, fsurf, ftri, counts


def _holes_outside(
    pos: NDArray[np.float64], L: NDArray[np.int64], rps: NDArray[np.int64]
) -> NDArray[np.bool_]:
    """Per ring: a hole not covered by its outer ring (both projected on the plane
    most perpendicular to the outer ring's Newell normal)."""
    import shapely

    R = len(L)
    out = np.zeros(R, dtype=bool)
    ring_face = np.repeat(np.arange(len(rps)), rps)
    multi = rps[ring_face] > 1
    if not multi.any():
        return out
    first = offsets_from_lengths(rps)[:-1]
    cring = np.repeat(np.arange(R), L)
    sel_c = multi[cring]
    p, cr = pos[sel_c], cring[sel_c]
    nxt = ring_next(L)[sel_c]
    c = cross(pos[sel_c], pos[nxt])
    va = np.stack([np.bincount(cr, c[:, i], R) for i in range(3)], 1)
    axis = np.argmax(np.abs(va[first[ring_face]]), axis=1)  # per ring: its outer's axis
    planes = np.array([[1, 2], [2, 0], [0, 1]])
    uv = np.take_along_axis(p, planes[axis[cr]], axis=1)
    rings_r = np.flatnonzero(multi)
    _, idx = np.unique(cr, return_inverse=True)
    with np.errstate(invalid="ignore"):
        polys = shapely.polygons(shapely.linearrings(uv, indices=idx.reshape(-1)))
    slot = np.full(R, -1, dtype=np.int64)
    slot[rings_r] = np.arange(len(rings_r))
    is_hole = np.ones(R, dtype=bool)
    is_hole[first] = False
    holes = rings_r[is_hole[rings_r]]
    outer = slot[first[ring_face[holes]]]
    with np.errstate(invalid="ignore"):
        ok = shapely.covers(shapely.make_valid(polys[outer]), polys[slot[holes]])
    out[holes[~ok]] = True
    return out


def _face_checks(
    pos: NDArray[np.float64], L: NDArray[np.int64], rpf: NDArray[np.int64]
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Per face: a non-degenerate outer ring, and planarity within faces_from_rings'
    tolerance, with margins over the builder's thresholds (area 100x, planarity 2x)."""
    if len(rpf) == 0:
        return np.zeros(0, bool), np.zeros(0, bool)
    checks = ring_checks(pos, L, rpf, area_margin=100.0, planar_margin=2.0)
    return checks.area_ok, checks.planar_ok


def _triangulate(
    pos: NDArray[np.float64], L: NDArray[np.int64], rps: NDArray[np.int64], which: NDArray[np.bool_]
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """Triangles ``(3t, 3)`` of the surfaces ``which`` (projected on their best plane),
    for each triangle the rank of its surface among ``which``, and the corner of ``pos``
    behind every triangle corner."""
    from pgcad import _core

    ring_face = np.repeat(np.arange(len(rps)), rps)
    sel_r = which[ring_face]
    c_sel = np.repeat(sel_r, L)
    p = pos[c_sel]
    Ls = L[sel_r]
    rf = np.searchsorted(np.flatnonzero(which), ring_face[sel_r])
    n = int(which.sum())
    # Newell normal of each outer ring.
    cring = np.repeat(np.arange(len(Ls)), Ls)
    nxt = ring_next(Ls)
    cr = cross(p, p[nxt])
    va = np.stack([np.bincount(cring, cr[:, i], len(Ls)) for i in range(3)], 1)
    first = offsets_from_lengths(np.bincount(rf, minlength=n))[:-1]
    nrm = va[first]
    axis = np.argmax(np.abs(nrm), axis=1)
    planes = np.array([[1, 2], [2, 0], [0, 1]])
    cols = planes[axis][rf[cring]]
    uv = np.take_along_axis(p, cols, axis=1)
    ring_off = offsets_from_lengths(Ls)
    poly_off = offsets_from_lengths(np.bincount(rf, minlength=n))
    tris, tri_off = _core.triangulate_batch(np.ascontiguousarray(uv).reshape(-1), ring_off,
                                            poly_off)  # fmt: skip
    tri = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    toff = np.asarray(tri_off, dtype=np.int64)
    tri_count = toff[1:] - toff[:-1]
    tri_surf = np.repeat(np.arange(n), tri_count)
    if not len(tri):
        return np.zeros((0, 3)), np.zeros(0, np.int64), np.zeros(0, np.int64)
    # Orient every triangle like its surface's normal.
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    flip = np.einsum("ij,ij->i", cross(b - a, c - a), nrm[tri_surf]) < 0
    tri[flip] = tri[flip][:, ::-1]
    return p[tri.reshape(-1)], tri_surf, np.flatnonzero(c_sel)[tri.reshape(-1)]
