"""The CityJSON 2.0 writer (:func:`write`), CityJSONSeq included."""

from __future__ import annotations

import contextlib
import importlib
import os
import warnings
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad.geometry import face_corners, ring_next
from pgcad.io import FormatError, atomic_open
from pgcad.io.cityjson.appearance import Appearance
from pgcad.io.cityjson.city import city_labels, uses_city_labels
from pgcad.io.cityjson.common import (
    FACE,
    VERTEX,
    column_max,
    column_min,
    dumps,
    gc_paused,
    loads,
    rounded,
    row_ids,
)
from pgcad.io.cityjson.encode import (
    encode_texts,
    layout,
    local_ids,
    semantic_indices,
    solid_layout,
    vertex_column,
    vertex_texts,
)
from pgcad.io.cityjson.metadata import reference_system
from pgcad.io.cityjson.objects import (
    CityObject,
    ObjectTable,
    collect_faces,
    plan_objects,
    shape_labels,
    solid_faces,
)
from pgcad.io.cityjson.rows import (
    city_objects_text,
    feature_lines,
    id_texts,
    lod_texts,
    object_columns,
)
from pgcad.io.cityjson.semantics import surface_semantic_codes
from pgcad.shapelist import ShapeList

_orjson_fragment: Any = importlib.import_module("orjson").Fragment  # JSON text kept as is
_orjson_dumps: Any = importlib.import_module("orjson").dumps


@gc_paused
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
        Read pgcad's city labels (:mod:`pgcad.io.cityjson.city`): object types from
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
        labs, parent_info = city_labels(shapes, shape_labels(shapes))
        if group_by is None:
            group_by = "CityObjectId"
    planned = plan_objects(shapes, group_by, object_type, parts, id_key, labs, parent_info)
    # Flat objects, each a Solid, without appearance: written by column (rows.py).
    table = planned if isinstance(planned, ObjectTable) else None
    solid = None
    if table is not None and not (appearance and m.materials):
        solid = solid_faces(m, table)
    objs: list[CityObject] = []
    if solid is not None:
        faces, counts, corners = solid
        geo: list[tuple[str, list[list[int]]] | None] = []
        lay = solid_layout(counts)
    else:
        objs = planned.objects() if isinstance(planned, ObjectTable) else planned
        geo, faces, corners = collect_faces(m, objs)
        lay = layout(geo)
    n_obj = len(lay.obj_kind)
    if not len(faces):
        raise FormatError(f"cannot write {str(p)!r}: the shapes have no faces")

    # Rings of every face, quantized and deduplicated at once.
    # Each model vertex is quantized once (not once per corner): a mark array over ids.
    verts, ring_len, ring_face, ring_no = face_corners(m, faces) if corners is None else corners
    mark = np.zeros(m.count(VERTEX), dtype=bool)
    mark[verts] = True
    slot = np.cumsum(mark) - 1
    world = m.pos.view()[np.flatnonzero(mark)] + np.asarray(m.origin, dtype=np.float64)
    translate = column_min(world)
    q = np.rint((world - translate) / sc).astype(np.int64)
    first, qid = row_ids(q)
    vid = qid[slot[verts]]
    uq = q[first]
    # Drop repeated consecutive corners (edges shorter than the scale), then short rings.
    keep = vid != vid[ring_next(ring_len)]
    cring = np.repeat(np.arange(len(ring_len)), ring_len)
    new_len = np.bincount(cring[keep], minlength=len(ring_len))
    ring_ok = new_len >= 3
    face_ok = np.ones(len(faces), dtype=bool)
    face_ok[ring_face[(ring_no == 0) & ~ring_ok]] = False
    keep &= ring_ok[cring] & face_ok[ring_face[cring]]
    in_use = np.zeros(len(uq), dtype=bool)
    in_use[vid[keep]] = True
    used = np.flatnonzero(in_use)
    remap = np.cumsum(in_use) - 1
    kept_vid = remap[vid[keep]]
    kept_rings = ring_ok & face_ok[ring_face]
    kept_ring_face = ring_face[kept_rings]
    kept_ring_len = new_len[kept_rings]
    if seq is None:
        seq = p.name.lower().endswith(".jsonl")
    names, codes, roof_hint = surface_semantic_codes(
        ShapeList.from_arrays(m, np.full(len(faces), FACE, np.int8), faces)
    )
    if use_city:  # road surfaces without a semantic are traffic areas
        road = np.array([o.type in ("Road", "TransportSquare") for o in objs], dtype=bool)
        free = (codes < 0) & road[lay.face_obj]
        if free.any():
            names = [*names, "TrafficArea"] if "TrafficArea" not in names else names
            codes[free] = names.index("TrafficArea")
    app = (
        Appearance(m, p, objs, geo, faces, keep, ring_face, ring_len, kept_rings, new_len)
        if appearance and solid is None
        else None
    )
    if app is not None and not app.active:
        app = None
    # CityJSONSeq: each feature (a root object and its descendants) numbers its own
    # vertices; texture vertices are renumbered on the nested lists (_sequence).
    feature = None
    if seq and (app is None or not app.vt):
        feature = np.arange(n_obj, dtype=np.int64) if solid is not None else _features(objs)
    if feature is not None:
        corner_obj = np.repeat(lay.face_obj[kept_ring_face], kept_ring_len)
        local, feat_voff, feat_v = local_ids(feature[corner_obj], kept_vid, len(used))
        bnd_t, present = encode_texts(lay, kept_ring_face, kept_ring_len, local)
    else:
        bnd_t, present = encode_texts(lay, kept_ring_face, kept_ring_len, kept_vid)
    sem_idx, surf_t = semantic_indices(lay, codes, names)
    val_t = (
        encode_texts(lay, kept_ring_face, kept_ring_len, kept_vid, sem_idx)[0]
        if semantics
        else None
    )
    roof_obj = np.bincount(lay.face_obj, weights=roof_hint, minlength=n_obj) > 0
    skipped = int(len(present) - present.sum())
    flat_rows = None
    if table is not None and solid is not None:
        ids = id_texts(table.ids)
        body = object_columns(table, lod_texts(table, lod, roof_obj), bnd_t, surf_t, val_t)
        flat_rows = np.flatnonzero(bnd_t.codes >= 0)
        del bnd_t, val_t
        boundaries: list[bytes | None] = []
        surfaces: list[bytes | None] = []
        values: list[bytes | None] | None = None
    else:
        boundaries, surfaces = bnd_t.tolist(), surf_t.tolist()
        values = val_t.tolist() if val_t is not None else None
        del bnd_t, val_t
    present_l: list[bool] | None = present.tolist() if app is not None else None
    obj_start = lay.obj_start.tolist()
    glods = _lods(objs, lod, roof_obj) if flat_rows is None else []
    texts: list[tuple[int, str, bytes]] | None
    city_objects: Any
    if flat_rows is not None:
        texts, city_objects = [], None
    elif app is None and not any(o.parents or o.children for o in objs):
        # flat objects: each written as one text, without a dict per object
        texts = _object_texts(objs, geo, glods, boundaries, surfaces, values)
        for done in (boundaries, values or []):
            done.clear()  # held in the texts now (peak memory)
        city_objects = None
    else:
        texts, city_objects = None, {}
    dropped: set[str] = set()
    frag = _orjson_fragment
    # the objects as dicts (unless written as texts above)
    for k, (o, g) in enumerate(zip(objs, geo, strict=True)) if texts is None else ():
        entry: dict[str, Any] = {"type": o.type}
        if o.attributes_json:
            entry["attributes"] = frag(o.attributes_json)
        elif o.attributes:
            entry["attributes"] = o.attributes
        if o.parents:
            entry["parents"] = o.parents
        if o.children:
            entry["children"] = o.children
        bnd = boundaries[k]
        if g is not None and bnd is not None:
            gd: dict[str, Any] = {"type": g[0], "lod": glods[k], "boundaries": frag(bnd)}
            srf = surfaces[k]
            if values is not None and srf is not None:
                gd["semantics"] = {"surfaces": frag(srf), "values": frag(values[k])}
            if app is not None:
                span = slice(obj_start[k], obj_start[k + 1])
                app.add_to(gd, g[0], g[1], span, present_l)
            entry["geometry"] = [gd]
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
    lo = column_min(qv) * sc + translate if len(qv) else translate
    hi = column_max(qv) * sc + translate if len(qv) else translate
    meta: dict[str, Any] = {"geographicalExtent": [rounded(x) for x in (*lo, *hi)]}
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
        "vertices": [],
    }
    # flat objects in a compact document: the texts spliced in, never copied into one
    splice = flat_rows is not None and feature is None and not indent
    if feature is None and not splice:
        doc["vertices"] = frag(_vertices_json(qv))
    if flat_rows is not None and feature is None and not splice:
        doc["CityObjects"] = frag(city_objects_text(ids, body, flat_rows))
    elif texts is not None and feature is None and not splice:
        doc["CityObjects"] = frag(_join_objects(texts))
        texts.clear()
    images: list[tuple[Path, bytes]] = []
    if app is not None:
        doc["appearance"] = app.appearance()
        images = app.files()
    chunks: list[Any]
    if splice:  # the bytes orjson writes for the document (its members in this order)
        head = dumps({k: v for k, v in doc.items() if k not in ("CityObjects", "vertices")}, None)
        vtext = vertex_column(qv, np.array([0, len(qv)], dtype=np.int64), 1).blob
        objects_text = city_objects_text(ids, body, flat_rows)  # type: ignore[arg-type]
        chunks = [head[:-1], b',"CityObjects":', objects_text, b',"vertices":', vtext, b"}"]
    elif flat_rows is not None and feature is not None:
        vcol = vertex_column(qv[feat_v], feat_voff, n_obj)
        chunks = [_seq_header(doc), feature_lines(ids, body, vcol, flat_rows, b"}\n")]
    elif feature is not None:
        vtexts = vertex_texts(qv[feat_v], feat_voff, int(feature.max()) + 1 if len(feature) else 0)
        chunks = _sequence_local(doc, objs, feature, vtexts, texts)
    elif seq:
        chunks = [dumps(d, None) + b"\n" for d in _sequence(loads(dumps(doc, None)))]
    else:
        chunks = [dumps(doc, indent)]
    # Images and the document are renamed into place together, only on success.
    with contextlib.ExitStack() as stack:
        outs = [stack.enter_context(atomic_open(q, "wb")) for q, _ in images]
        fh = stack.enter_context(atomic_open(p, "wb"))
        for out, (_q, img) in zip(outs, images, strict=True):
            out.write(img)
        fh.writelines(chunks)  # CityJSONSeq: line by line, never joined
    return p


def _vertices_json(qv: NDArray[np.int64]) -> bytes:
    """The ``vertices`` array of ``qv`` (n, 3) as JSON."""
    return vertex_texts(qv, np.array([0, len(qv)], dtype=np.int64), 1)[0]  # type: ignore[no-any-return]


def _lods(
    objs: list[CityObject], lod: str | float | None, roof_obj: NDArray[np.bool_]
) -> list[str]:
    """The LoD of every object's geometry: ``lod``, else the object's, else ``"2"`` with
    a roof hint, else ``"1"``."""
    if lod is not None:
        return [str(lod)] * len(objs)
    hint = np.where(roof_obj, "2", "1").tolist()
    return [h if o.lod is None else o.lod for o, h in zip(objs, hint, strict=True)]


class _JsonTexts(dict[str, bytes]):
    """The JSON text of each string asked for, made once.

    Examples
    --------
    >>> t = _JsonTexts()
    >>> t["Building"], len(t)
    (b'"Building"', 1)
    """

    def __missing__(self, key: str) -> bytes:
        text: bytes = _orjson_dumps(key)
        self[key] = text
        return text


def _object_texts(
    objs: list[CityObject],
    geo: list[tuple[str, list[list[int]]] | None],
    glods: list[str],
    boundaries: list[bytes | None],
    surfaces: list[bytes | None],
    values: list[bytes | None] | None,
) -> list[tuple[int, str, bytes]]:
    """``(index, id, object JSON)`` of every object written, for objects without
    parents, children or appearance: the bytes orjson writes for the object's dict
    (see the loop of :func:`write`), without building it. Objects whose faces all
    collapsed are left out."""
    od = _orjson_dumps
    js = _JsonTexts()  # js[x]: a subscript, not a call, per piece
    out: list[tuple[int, str, bytes]] = []
    for k, (o, g, bnd) in enumerate(zip(objs, geo, boundaries, strict=True)):
        srf = surfaces[k]
        if o.attributes_json and g is not None and bnd is not None and srf and values:
            # the common case in one join
            t = (b'{"type":', js[o.type], b',"attributes":', o.attributes_json,
                 b',"geometry":[{"type":', js[g[0]], b',"lod":', js[glods[k]],
                 b',"boundaries":', bnd, b',"semantics":{"surfaces":', srf, b',"values":',
                 values[k], b"}}]}")  # fmt: skip
            out.append((k, o.id, b"".join(t)))  # type: ignore[arg-type]
            continue
        parts = [b'{"type":', js[o.type]]
        if o.attributes_json:
            parts += [b',"attributes":', o.attributes_json]
        elif o.attributes:
            parts += [b',"attributes":', od(o.attributes)]
        if g is not None:
            if bnd is None:
                continue  # every face collapsed
            parts += [b',"geometry":[{"type":', js[g[0]], b',"lod":', js[glods[k]],
                      b',"boundaries":', bnd]  # fmt: skip
            if values is not None and srf is not None:
                parts += [b',"semantics":{"surfaces":', srf, b',"values":', values[k], b"}"]  # type: ignore[list-item]
            parts.append(b"}]")
        parts.append(b"}")
        out.append((k, o.id, b"".join(parts)))
    return out


def _join_objects(texts: list[tuple[int, str, bytes]]) -> bytes:
    """The ``CityObjects`` member of :func:`_object_texts` as one JSON object."""
    # (orjson's small outputs keep a 1 KiB buffer: they are joined, never kept)
    od = _orjson_dumps
    return b"{" + b",".join(b"".join((od(i), b":", t)) for _k, i, t in texts) + b"}"


def _features(objs: list[CityObject]) -> NDArray[np.int64] | None:
    """The CityJSONSeq feature of every object: the root it descends from (roots
    numbered in order), or None when the hierarchy is not a forest (an object with
    several parents, or not reached from a root), left to :func:`_sequence`."""
    if not any(o.parents or o.children for o in objs):  # flat: one object per feature
        return np.arange(len(objs), dtype=np.int64)
    index = {o.id: k for k, o in enumerate(objs)}
    feature = np.full(len(objs), -1, dtype=np.int64)
    n = 0
    for k, o in enumerate(objs):
        if o.parents:
            continue
        stack = [k]
        while stack:
            j = stack.pop()
            if feature[j] >= 0:
                return None
            feature[j] = n
            stack.extend(index[c] for c in objs[j].children if c in index)
        n += 1
    if (feature < 0).any() or any(len(o.parents) > 1 for o in objs):
        return None
    return feature


def _sequence_local(
    doc: dict[str, Any],
    objs: list[CityObject],
    feature: NDArray[np.int64],
    vtexts: list[Any],
    texts: list[tuple[int, str, bytes]] | None = None,
) -> list[bytes]:
    """CityJSONSeq lines (each ending in a newline) of a document whose boundaries are
    numbered per feature: the header line, then one ``CityJSONFeature`` per root object
    (its descendants after it, breadth first) with the feature's ``vertices``
    (``vtexts``). ``texts``: the objects of a flat document as :func:`_object_texts`
    (then one feature each)."""
    objects = doc["CityObjects"]
    app = doc.get("appearance") or {}
    fa = {k: v for k, v in app.items() if k != "vertices-texture"}
    tail = (b',"appearance":' + dumps(fa, None) if app else b"") + b"}\n"
    lines = [_seq_header(doc)]
    if texts is not None:
        fl = feature.tolist()
        head = b'{"type":"CityJSONFeature","id":'
        mid, vkey = b',"CityObjects":{', b'},"vertices":'
        od = _orjson_dumps
        for k, i, t in texts:
            rj = od(i)
            lines.append(b"".join((head, rj, mid, rj, b":", t, vkey, vtexts[fl[k]], tail)))
        return lines
    index = {o.id: k for k, o in enumerate(objs)}
    feat_of = feature.tolist()
    od = _orjson_dumps
    for root, o in objects.items():
        if "parents" in o:
            continue
        rj = od(root)
        if "children" in o:
            ids, k = [root], 0
            while k < len(ids):
                ids.extend(c for c in objects[ids[k]].get("children", ()) if c in objects)
                k += 1
            members = od({i: objects[i] for i in ids})
        else:
            members = b"".join((b"{", rj, b":", od(o), b"}"))
        # the bytes orjson writes for the feature's dict, without building it
        lines.append(
            b"".join(
                (
                    b'{"type":"CityJSONFeature","id":',
                    rj,
                    b',"CityObjects":',
                    members,
                    b',"vertices":',
                    vtexts[feat_of[index[root]]],
                    tail,
                )
            )
        )
    return lines


def _seq_header(doc: dict[str, Any]) -> bytes:
    """The CityJSONSeq header line of a document: its members without objects,
    vertices and appearance (``CityObjects`` and ``vertices`` empty)."""
    header = {k: v for k, v in doc.items() if k not in ("CityObjects", "vertices", "appearance")}
    header["CityObjects"], header["vertices"] = {}, []
    return dumps(header, None) + b"\n"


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
