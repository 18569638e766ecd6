"""The writer's city objects: which shapes become which object (``group_by``, parts),
their attributes, and the faces and boundaries of their geometries.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import csr_gather, unique_first
from pgcad.io.cityjson.common import (
    COMPOUND,
    FACE,
    SHELL,
    SOLID,
    closed_shells,
    json_safe,
    shell_corners,
)
from pgcad.io.cityjson.labelcodes import attribute_blob, label_codes, label_keys
from pgcad.io.cityjson.semantics import NO_MULTISOLID, NO_SOLID, PART_OF, RESERVED_KEYS
from pgcad.io.naming import unique_name
from pgcad.measure import expand
from pgcad.model import Model
from pgcad.shapelist import ShapeList


# ============================================================================ writer
@dataclass
class CityObject:
    id: str
    type: str
    members: list[tuple[int, int]] = field(default_factory=list)
    attributes: dict[str, Any] = field(default_factory=dict)
    parents: list[str] = field(default_factory=list)
    children: list[str] = field(default_factory=list)
    lod: str | None = None
    attributes_json: bytes = b""  # the attributes as JSON text (instead of the dict)


@dataclass
class ObjectTable:
    """The objects of :func:`plan_objects` without ``group_by``, parts or compounds, by
    column: one object per shape (its one member), no parents or children.

    Examples
    --------
    >>> t = ObjectTable(["a"], ["Building"], np.array([0]), ["2"], np.array([0]),
    ...                 np.array([SHELL]), np.array([7]), b"", np.array([0, 0]))
    >>> o = t.objects()[0]
    >>> o.id, o.type, o.members == [(SHELL, 7)], o.lod, o.attributes_json
    ('a', 'Building', True, '2', b'')
    """

    ids: list[str]  # (n,)
    type_names: list[str]  # the distinct types
    type_code: NDArray[np.int64]  # (n,) index into type_names
    lod_names: list[str | None]  # the distinct lod labels (None: none)
    lod_code: NDArray[np.int64]  # (n,) index into lod_names
    member_t: NDArray[np.int64]  # (n,) shape type of each object's member
    member_i: NDArray[np.int64]  # (n,) its index
    attr_blob: bytes  # the attributes' JSON texts (empty: none), object after object
    attr_off: NDArray[np.int64]  # (n + 1,) CSR offsets into attr_blob

    def __len__(self) -> int:
        return len(self.ids)

    def objects(self) -> list[CityObject]:
        """The table as :class:`CityObject` s (for the general writer path)."""
        b, off = self.attr_blob, self.attr_off.tolist()
        types = [self.type_names[c] for c in self.type_code.tolist()]
        lods = [self.lod_names[c] for c in self.lod_code.tolist()]
        mem = zip(self.member_t.tolist(), self.member_i.tolist(), strict=True)
        rows = zip(self.ids, types, mem, lods, off[:-1], off[1:], strict=True)
        return [CityObject(oid, ot, [m], lod=lod, attributes_json=b[a:z])
                for oid, ot, m, lod, a, z in rows]  # fmt: skip


def shape_labels(shapes: ShapeList) -> list[dict[str, Any]]:
    """All label keys of each shape flattened (most recent value wins), JSON-safe only.

    One pass over the label entries of the selection (not one per key)."""
    out: list[dict[str, Any]] = [{} for _ in range(len(shapes))]
    if not len(shapes):
        return out
    latest = shapes.model.labels.entries_of(shapes.types, shapes.indices).latest()
    for k, (pos, vals) in latest.items():
        for i, x in zip(pos.tolist(), vals.tolist(), strict=True):
            t = type(x)
            if t is str or t is int or t is bool:  # the common cases, without a call
                out[i][k] = x
            elif (sv := json_safe(x)) is not None:
                out[i][k] = sv
    return out


def _flatten_members(m: Model, t: int, i: int) -> list[tuple[int, int]]:
    """Compounds are replaced by their members (recursively)."""
    if t != COMPOUND:
        return [(t, i)]
    off = m.c_off.view()
    out: list[tuple[int, int]] = []
    for ct, ci in zip(m.c_t.view()[off[i] : off[i + 1]].tolist(),
                      m.c_i.view()[off[i] : off[i + 1]].tolist(), strict=True):  # fmt: skip
        out.extend(_flatten_members(m, int(ct), int(ci)))
    return out


def plan_objects(
    shapes: ShapeList,
    group_by: str | None,
    object_type: str,
    parts: bool,
    id_key: str,
    labs: list[dict[str, Any]] | None = None,
    parent_info: Mapping[str, Mapping[str, Any]] | None = None,
) -> list[CityObject] | ObjectTable:
    """The city objects of ``shapes`` (see :func:`pgcad.io.cityjson.writer.write`): an
    :class:`ObjectTable` when every shape is an object of its own without parts or
    compounds, else a list of :class:`CityObject`."""
    m = shapes.model
    if group_by is None and labs is None:
        flat = _plan_flat(shapes, object_type, id_key)
        if flat is not None:
            return flat
    labs = shape_labels(shapes) if labs is None else labs
    known = dict(m.meta.get("cityjson", {}).get("objects_without_geometry", {}))
    known.update(parent_info or {})
    used: set[str] = set()
    objs: dict[str, CityObject] = {}
    order: list[str] = []

    def attrs(lab: Mapping[str, Any]) -> dict[str, Any]:
        return {k: v for k, v in lab.items() if k not in RESERVED_KEYS}

    def new(oid: str, otype: str) -> CityObject:
        o = CityObject(unique_name(oid, used, sep="-", start=2), otype)
        objs[o.id] = o
        order.append(o.id)
        return o

    def add_part(
        parent: CityObject, members: list[tuple[int, int]], lab: dict[str, Any], k: int
    ) -> None:
        ptype = str(lab.get("CityObjectType") or "")
        if ptype not in PART_OF:
            ptype = next((p for p, root in PART_OF.items() if root == parent.type), "BuildingPart")
        pid = str(lab.get(id_key) or f"{parent.id}-part{k}")
        part = new(pid, ptype)
        part.members = members
        part.attributes = attrs(lab)
        part.lod = None if lab.get("lod") is None else str(lab["lod"])
        part.parents = [parent.id]
        parent.children.append(part.id)

    items = list(zip(shapes.types.tolist(), shapes.indices.tolist(), labs, strict=True))
    stubs: set[str] = set()

    def parent_of(parent_id: str, part_type: str) -> CityObject:
        """The parent object of a part: already planned, or a stub without geometry
        (filled in when the parent itself comes later)."""
        parent = objs.get(parent_id)
        if parent is None:
            parent = new(parent_id, PART_OF[part_type])
            info = known.get(parent_id, {})
            parent.type = info.get("type", parent.type)
            parent.attributes = dict(info.get("attributes", {}))
            stubs.add(parent.id)
        return parent

    def planned(oid: str, otype: str) -> CityObject:
        if oid in stubs:  # a parent met through its parts first
            stubs.discard(oid)
            o = objs[oid]
            o.type = otype
            return o
        return new(oid, otype)

    def under_parent(members: list[tuple[int, int]], lab: dict[str, Any], otype: str) -> bool:
        """Add a shape of part type ``otype`` with a ``CityObjectParent`` to its parent;
        False (nothing done) for any other shape."""
        parent_id = lab.get("CityObjectParent")
        if otype not in PART_OF or parent_id is None:
            return False
        parent = parent_of(str(parent_id), otype)
        add_part(parent, members, lab, len(parent.children) + 1)
        return True

    if group_by is None:
        for k, (t, i, lab) in enumerate(items):
            members = [(t, i)] if t != COMPOUND else _flatten_members(m, t, i)
            otype = str(lab.get("CityObjectType") or object_type)
            if under_parent(members, lab, otype):
                continue
            oid = str(lab.get(id_key) or f"pgcad_{k}")
            if oid in stubs or oid in used:
                o = planned(oid, otype)
            else:  # a fresh id (the common case), without the helpers' calls
                used.add(oid)
                o = objs[oid] = CityObject(oid, otype)
                order.append(oid)
            o.members = members
            o.attributes = {a: v for a, v in lab.items() if a not in RESERVED_KEYS}
            lod_v = lab.get("lod")
            o.lod = None if lod_v is None else str(lod_v)
        return [objs[k] for k in order]
    groups: dict[Any, list[int]] = {}
    for k, (_t, _i, lab) in enumerate(items):
        # Shapes without the key keep an object of their own.
        g = lab.get(group_by)
        groups.setdefault(("own", k) if g is None else ("group", g), []).append(k)
    for (how, g), ks in groups.items():
        if how == "own":
            t, i, lab = items[ks[0]]
            members = _flatten_members(m, t, i)
            if under_parent(members, lab, str(lab.get("CityObjectType") or "")):
                continue  # e.g. an installation
            o = new(
                str(lab.get(id_key) or f"pgcad_{ks[0]}"),
                str(lab.get("CityObjectType") or object_type),
            )
            o.members = members
            o.attributes = attrs(lab)
            o.lod = None if lab.get("lod") is None else str(lab["lod"])
            continue
        gl = [items[k][2] for k in ks]
        common = dict(gl[0])
        for lab in gl[1:]:
            common = {k: v for k, v in common.items() if k in lab and lab[k] == v}
        types = {str(lab.get("CityObjectType") or "") for lab in gl}
        parent_id = common.get("CityObjectParent")
        if len(types) == 1 and (pt := next(iter(types))) in PART_OF and parent_id is not None:
            # a part of several shapes (walls, roof) under its parent
            parent = parent_of(str(parent_id), pt)
            members = [x for k in ks for x in _flatten_members(m, items[k][0], items[k][1])]
            add_part(parent, members, {id_key: str(g), **common}, len(parent.children) + 1)
            continue
        gid = str(g)
        root_type = object_type if types <= {"", object_type, *PART_OF} else types.pop()
        o = planned(gid, root_type)
        o.attributes = attrs(common)
        lods = {str(lab["lod"]) for lab in gl if lab.get("lod") is not None}
        o.lod = lods.pop() if len(lods) == 1 else None
        for k in ks:
            t, i, lab = items[k]
            is_part = (parts and len(ks) > 1) or lab.get("CityObjectType") in PART_OF
            if is_part:
                add_part(o, _flatten_members(m, t, i), lab, len(o.children) + 1)
            else:
                o.members.extend(_flatten_members(m, t, i))
    return [objs[k] for k in order]


def _plan_flat(
    shapes: ShapeList, object_type: str, id_key: str
) -> list[CityObject] | ObjectTable | None:
    """:func:`plan_objects` without ``group_by`` or city labels, read by label column
    (the attributes as JSON texts); None when some shape is a part with a parent (left
    to the general planner)."""
    m = shapes.model
    n = len(shapes)
    keys = label_keys(shapes)

    def column(key: str, how: Any) -> tuple[list[Any], NDArray[np.int64]]:
        """``how`` of the JSON-safe values of ``key`` (None when absent) and each
        shape's index into them."""
        if key not in keys:
            return [how(None)], np.zeros(n, dtype=np.int64)
        cats, codes = label_codes(shapes, key)
        return [how(None if x is None else json_safe(x)) for x in cats], codes

    tnames, tcode = column("CityObjectType", lambda v: str(v or object_type))
    pnames, pcode = column("CityObjectParent", lambda v: v is not None)
    is_part = np.array([x in PART_OF for x in tnames], dtype=bool)[tcode]
    if (is_part & np.array(pnames, dtype=bool)[pcode]).any():
        return None
    lnames, lcode = column("lod", lambda v: None if v is None else str(v))
    attr_blob, attr_off = attribute_blob(shapes, [k for k in keys if k not in RESERVED_KEYS])
    if id_key not in keys:  # generated ids (distinct)
        ids = [f"pgcad_{k}" for k in range(n)]
    else:
        inames, icode = column(id_key, lambda v: str(v) if v else None)
        ids = np.array(inames, dtype=object)[icode].tolist()
        ids = [f"pgcad_{k}" if x is None else x for k, x in enumerate(ids)]
        used: set[str] = set(ids)
        if len(used) < n:  # repeated ids: the later ones renamed, as plan_objects does
            used = set()
            ids = [unique_name(x, used, sep="-", start=2) for x in ids]
    types = shapes.types.astype(np.int64)
    table = ObjectTable(ids, tnames, tcode, lnames, lcode, types,
                        shapes.indices.astype(np.int64), attr_blob, attr_off)  # fmt: skip
    if not (types == COMPOUND).any():
        return table
    objs = table.objects()
    for o in objs:
        o.members = _flatten_members(m, *o.members[0])
    return objs


def solid_faces(
    m: Model, table: ObjectTable
) -> (
    tuple[
        NDArray[np.int64],
        NDArray[np.int64],
        tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]] | None,
    ]
    | None
):
    """:func:`collect_faces` of a table whose objects are each a Solid of one closed
    shell: all faces to write (object after object), the face count of every object
    ``(n,)`` and the corners as :func:`collect_faces` gives them; None when some object
    is anything else (left to :func:`collect_faces`)."""
    if not (table.member_t == SHELL).all():
        return None
    may_solid = np.array([x not in NO_SOLID for x in table.type_names], dtype=bool)
    if not may_solid[table.type_code].all():
        return None
    shells = table.member_i
    srt = np.sort(shells)
    uniq_sh = srt[np.r_[True, srt[1:] != srt[:-1]]] if len(srt) else srt
    sc = shell_corners(m, uniq_sh)
    if not closed_shells(m, uniq_sh, sc)[np.searchsorted(uniq_sh, shells)].all():
        return None
    faces, own = csr_gather(m.s_foff.view(), m.s_f.view(), shells)
    counts = np.bincount(own, minlength=len(shells)).astype(np.int64)
    same = len(faces) == len(sc[0]) and bool(np.array_equal(faces, sc[0]))
    return faces.astype(np.int64), counts, sc[2] if same else None


def collect_faces(
    m: Model, objs: list[CityObject]
) -> tuple[
    list[tuple[str, list[list[int]]] | None],
    NDArray[np.int64],
    tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]] | None,
]:
    """The geometry kind of every object and all faces to write, object after object.

    Returns, per object, ``(kind, face counts per shell per solid)`` (``None`` without
    members), the flat face array in that order, and the
    :func:`pgcad.geometry.face_corners` of those faces when the closedness test read
    them already (the objects' shells in ascending order), else None. Closedness is
    tested for all shells at once; faces of surface geometries are gathered with one
    :func:`expand`.
    """
    sh_members = np.array([i for o in objs for t, i in o.members if t == SHELL], dtype=np.int64)
    srt = np.sort(sh_members)
    uniq_sh = srt[np.r_[True, srt[1:] != srt[:-1]]] if len(srt) else srt
    sc = shell_corners(m, uniq_sh)
    closed_sh = closed_shells(m, uniq_sh, sc)
    so_off, so_val = m.so_soff.view(), m.so_s.view()
    # The common case, vectorized: one closed shell, a Solid (one segment: the shell).
    one = [o.members[0] if len(o.members) == 1 else (-1, -1) for o in objs]
    one_t = np.array([t for t, _ in one], dtype=np.int64)
    one_i = np.array([i for _, i in one], dtype=np.int64)
    may_solid = np.array([o.type not in NO_SOLID for o in objs], dtype=bool)
    simple = (one_t == SHELL) & may_solid
    if simple.any():
        at = np.searchsorted(uniq_sh, one_i[simple])
        simple[simple] = closed_sh[at]
    closed_of = {}
    if not simple.all():
        closed_of = dict(zip(uniq_sh.tolist(), closed_sh.tolist(), strict=True))
    # Segments: (object, solid, shell) -> source; shells by id, surfaces by members.
    # Per object: its segments (shell ids, -1 for a surface segment) and kind.
    obj_segs: dict[int, list[int]] = {}
    obj_members: dict[int, list[tuple[int, int]]] = {}  # of a surface segment
    kinds: list[tuple[str, list[int]] | None] = [None] * len(objs)
    one_solid = ("Solid", [1])  # shared by every object of one closed shell (read only)
    for k in np.flatnonzero(simple).tolist():
        kinds[k] = one_solid
    for k in np.flatnonzero(~simple).tolist():
        o = objs[k]
        if not o.members:
            obj_segs[k] = []
            continue
        solids: list[list[int]] = []
        ok = True
        for t, i in o.members:
            if t == SHELL and closed_of[i]:
                solids.append([i])
            elif t == SOLID:
                solids.append(so_val[so_off[i] : so_off[i + 1]].tolist())
            else:
                ok = False
                break
        if o.type in NO_SOLID or (len(solids) > 1 and o.type in NO_MULTISOLID):
            ok = False
        if ok:
            kinds[k] = ("Solid" if len(solids) == 1 else "MultiSolid", [len(x) for x in solids])
            obj_segs[k] = [x for solid in solids for x in solid]
        else:
            obj_segs[k] = [-1]
            obj_members[k] = o.members
            kinds[k] = ("CompositeSurface" if o.type == "TINRelief" else "MultiSurface", [1])
    n_seg = np.ones(len(objs), dtype=np.int64)
    for k, sg in obj_segs.items():
        n_seg[k] = len(sg)
    seg_start = np.concatenate([[0], np.cumsum(n_seg)])
    seg_shell_a = np.empty(int(seg_start[-1]), dtype=np.int64)
    seg_shell_a[seg_start[:-1][simple]] = one_i[simple]
    seg_members: list[tuple[int, int, int]] = []  # (segment, type, index) of surface segments
    for k, sg in obj_segs.items():
        seg_shell_a[seg_start[k] : seg_start[k + 1]] = sg
        if k in obj_members:
            seg = int(seg_start[k])
            seg_members.extend((seg, t, i) for t, i in obj_members[k])
    segs = seg_shell_a
    parts_f, parts_s = [], []
    shell_segs = np.flatnonzero(segs >= 0)
    if len(shell_segs):
        f, own = csr_gather(m.s_foff.view(), m.s_f.view(), segs[shell_segs])
        parts_f.append(f)
        parts_s.append(shell_segs[own])
    if seg_members:
        mem = np.asarray(seg_members, dtype=np.int64)
        f, own = expand(m, mem[:, 1].astype(np.int8), mem[:, 2], FACE)
        fseg = mem[own, 0]
        # A face reached twice within one object is written once.
        keep = unique_first(fseg * (m.count(FACE) + 1) + f)
        parts_f.append(f[keep])
        parts_s.append(fseg[keep])
    if not parts_f:
        return [None for _ in objs], np.zeros(0, np.int64), None
    faces = np.concatenate(parts_f)
    fseg = np.concatenate(parts_s)
    order = np.argsort(fseg, kind="stable")
    faces, fseg = faces[order], fseg[order]
    seg_len_a = np.bincount(fseg, minlength=len(segs) + 1)
    seg_len = seg_len_a.tolist()
    geo: list[tuple[str, list[list[int]]] | None] = [None] * len(objs)
    first_len = seg_len_a[seg_start[:-1]].tolist()
    for k in np.flatnonzero(simple).tolist():
        geo[k] = ("Solid", [[first_len[k]]])
    starts = seg_start.tolist()
    for k in obj_segs:
        kd = kinds[k]
        if kd is None:
            continue
        kind, per_solid = kd
        counts = []
        j = starts[k]
        for n_sh in per_solid:
            counts.append(seg_len[j : j + n_sh])
            j += n_sh
        geo[k] = (kind, counts)
    same = len(faces) == len(sc[0]) and bool(np.array_equal(faces, sc[0]))
    return geo, faces, sc[2] if same else None


def nest_values(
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
