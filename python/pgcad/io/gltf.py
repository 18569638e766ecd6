"""glTF 2.0 (``.gltf``) and GLB (``.glb``) writer and reader.

Writer layout
-------------
* One node (with one mesh) per top-level shape of the selection, or per group
  (``group_by``). Every node's ``extras`` is exactly
  ``{"pgcad": {"id": "Shell#12", "type": "SHELL", "labels": [{...}, ...]}}``.
* One primitive per material of a node; flat shading: per-corner ``POSITION``,
  ``NORMAL``, ``TEXCOORD_0`` (when the model has UVs or a material is textured) and
  ``_FEATURE_ID_0`` (the node's feature id), ``uint16``/``uint32`` indices.
* Merged layout (``merge=True``; by default above :data:`MERGE_ABOVE` nodes): one node,
  one mesh, one primitive per material; each shape is a feature (its ``_FEATURE_ID_0``
  row of the property table, whose ``pgcad_labels`` column holds its label list as
  JSON); the node's extras hold ``{"pgcad": {"features": {...}}}``. :func:`read` and
  the viewer split it back into shapes.
* Axes: pgcad is Z-up, glTF Y-up: ``(x, y, z) -> (x, z, -y)``. Coordinates are
  written relative to a local origin (by default the plan centre of the bounding box
  at height 0, so the ground stays at y = 0) so float32 keeps precision; the scene's
  ``extras`` holds ``{"pgcad": {"origin": [X, Y, Z], "crs": "EPSG:..." | null}}`` with
  the real-world (Z-up, CRS units) position of the glTF origin:
  ``world = (gx, -gz, gy) + origin``; ``asset.extras.pgcad`` repeats it with the
  ``epsg`` code (null for a custom frame).
* Per-feature metadata: ``EXT_mesh_features`` (one feature per node, ``featureId`` =
  node number) and ``EXT_structural_metadata`` (a property table ``shapes`` of class
  ``shape`` with one row per node: ``id``, ``type`` and one column per label key
  holding the node's most recent value of that key).
* Materials: PBR metallic-roughness from :class:`pgcad.Material`; textures embedded
  (GLB: in the binary chunk; .gltf: data URIs, or a ``.bin`` sidecar with
  ``embed=False``).
"""

from __future__ import annotations

import base64
import functools
import json
import re
import struct
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pgcad.io import FormatError, read_beside
from pgcad.io._meshing import (
    DEFAULT_MATERIAL,
    ExportMesh,
    GroupBy,
    collect,
    fill_template,
    json_strings,
    write_files,
)
from pgcad.io.report import ImportReport
from pgcad.material import Material
from pgcad.shapelist import ShapeList

__all__ = ["epsg_code", "read", "write"]

_FLOAT, _UINT8, _UINT16, _UINT32 = 5126, 5121, 5123, 5125
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_GLB_MAGIC, _JSON_CHUNK, _BIN_CHUNK = 0x46546C67, 0x4E4F534A, 0x004E4942
_NAME_RE = re.compile(r"[^A-Za-z0-9_]")
#: Above this many nodes :func:`write` merges them into one mesh by default (viewers
#: slow down with one draw call and one scene node per shape; the JSON grows with them).
MERGE_ABOVE = 5000
#: Property of a merged file's property table holding each shape's labels as JSON.
_LABELS_PROP = "pgcad_labels"


# ----------------------------------------------------------------------------- buffer
class _Buffer:
    """The binary buffer being assembled: aligned parts, written without concatenation."""

    def __init__(self) -> None:
        self.parts: list[memoryview] = []
        self.size = 0
        self.views: list[dict[str, Any]] = []

    def view(self, data: bytes | NDArray[Any], **extra: Any) -> int:
        """Append ``data`` (8-byte aligned) as a new buffer view; return its index."""
        pad = (-self.size) % 8
        if pad:
            self.parts.append(memoryview(b"\0" * pad))
            self.size += pad
        if isinstance(data, np.ndarray):
            mv = np.ascontiguousarray(data).data.cast("B")
        else:
            mv = memoryview(data).cast("B")
        self.views.append({"buffer": 0, "byteOffset": self.size, "byteLength": mv.nbytes, **extra})
        self.parts.append(mv)
        self.size += mv.nbytes
        return len(self.views) - 1

    def padded_size(self) -> int:
        return self.size + (-self.size) % 4

    def tail(self) -> bytes:
        return b"\0" * ((-self.size) % 4)

    def tobytes(self) -> bytes:
        return b"".join(self.parts) + self.tail()


# ----------------------------------------------------------------------------- images
def _image_bytes(tex: str | bytes) -> tuple[bytes, str]:
    if isinstance(tex, bytes | bytearray):
        data = bytes(tex)
        where = "texture bytes"
    else:
        p = Path(tex)
        try:
            data = p.read_bytes()
        except OSError as e:
            raise FormatError(f"cannot read texture {str(p)!r}: {e.strerror}") from e
        where = str(p)
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return data, "image/png"
    if data[:3] == b"\xff\xd8\xff":
        return data, "image/jpeg"
    raise FormatError(f"{where}: glTF textures must be PNG or JPEG images")


def _material_json(m: Material, texture: int | None, double_sided: bool) -> dict[str, Any]:
    pbr: dict[str, Any] = {
        "baseColorFactor": [float(c) for c in m.base_color],
        "metallicFactor": float(m.metallic),
        "roughnessFactor": float(m.roughness),
    }
    if texture is not None:
        pbr["baseColorTexture"] = {"index": texture}
    out: dict[str, Any] = {"name": m.name, "pbrMetallicRoughness": pbr}
    if m.base_color[3] < 1.0:
        out["alphaMode"] = "BLEND"
    if double_sided:
        out["doubleSided"] = True
    extras: dict[str, Any] = {
        "ambient": m.ambient,
        "diffuse": m.diffuse,
        "specular": m.specular,
        "shininess": m.shininess,
    }
    if m is DEFAULT_MATERIAL:
        extras["default"] = True
    out["extras"] = {"pgcad": extras}
    return out


# ----------------------------------------------------------------------------- metadata
def _prop_name(key: str, taken: set[str]) -> str:
    name = _NAME_RE.sub("_", key) or "_"
    if name[0].isdigit():
        name = "_" + name
    base, k = name, 1
    while name in taken:
        name = f"{base}_{k}"
        k += 1
    taken.add(name)
    return name


def _metadata(em: ExportMesh, buf: _Buffer) -> dict[str, Any]:
    """EXT_structural_metadata: a schema and one property table, one row per node.

    Label columns arrive sparse (the nodes that have the key and their values), so a
    key held by a few nodes costs what those few values cost.
    """
    n = em.n_nodes
    every = np.arange(n, dtype=np.int64)
    columns: list[tuple[str, NDArray[np.int64], list[Any]]] = [
        ("id", every, em.node_ids),
        ("type", every, em.node_types),
    ]
    sparse = em.sparse_label_columns(em.label_keys)
    for key, (at, got) in zip(em.label_keys, sparse, strict=True):
        vals = got.tolist()
        # a column without a value (a key of other shapes of the model, or only empty
        # strings) would need an empty buffer view, which glTF forbids: leave it out
        if any(v != "" for v in vals):
            columns.append((key, at, vals))
    if em.merged:
        columns.append((_LABELS_PROP, every, em.node_labels_json))
    taken: set[str] = set()
    props: dict[str, Any] = {}
    table: dict[str, Any] = {}
    if em.merged:
        taken.add(_LABELS_PROP)  # reserved for the label lists (the last column)
    for j, (key, pos, vals) in enumerate(columns):
        last = em.merged and j == len(columns) - 1
        name = _LABELS_PROP if last else _prop_name(key, taken)
        prop: dict[str, Any] = {"name": key}
        if last:
            prop["description"] = "JSON array of the shape's pgcad labels, oldest first"
        elif j >= 2:
            prop["description"] = f"pgcad label {key!r}"
        else:
            prop["description"] = (
                "node id" if key == "id" else "ShapeType name, COMPOUND for a group"
            )
        prop_type, table[name] = _property(key, pos, vals, n, buf)
        prop.update(prop_type)
        props[name] = prop
    return {
        "schema": {
            "id": "pgcad",
            "classes": {"shape": {"name": "pgcad shape", "properties": props}},
        },
        "propertyTables": [{"name": "shapes", "class": "shape", "count": n, "properties": table}],
    }


def _property(
    key: str, pos: NDArray[np.int64], vals: list[Any], n: int, buf: _Buffer
) -> tuple[dict[str, Any], dict[str, Any]]:
    """The class property type and the table property of one column: ``vals`` at rows
    ``pos`` (sorted) of ``n``, absent elsewhere. All bools (every row) make a BOOLEAN,
    numbers a SCALAR (INT64 when they are all ints), anything else a STRING."""
    kinds = set(map(type, vals))
    complete = len(pos) == n
    if kinds == {bool} and complete:
        bits = np.packbits(np.array(vals, dtype=bool), bitorder="little")
        return {"type": "BOOLEAN"}, {"values": buf.view(bits)}
    if kinds and kinds <= {int, float}:
        prop: dict[str, Any] = {"type": "SCALAR"}
        num = np.array(vals, dtype=np.float64)
        ok = np.isfinite(num)
        ints = kinds == {int} and bool(np.all(np.abs(num) < 2**53))
        nodata: int | float = -(2**63) if ints else -1.7976931348623157e308
        data = np.full(n, nodata, dtype="<i8" if ints else "<f8")
        if ints:
            data[pos] = np.array(vals, dtype=np.int64)
        else:
            data[pos[ok]] = num[ok]
        prop["componentType"] = "INT64" if ints else "FLOAT64"
        if not complete or not ok.all():
            prop["noData"] = nodata
        return prop, {"values": buf.view(data)}
    strs = vals if kinds <= {str} else [v if isinstance(v, str) else _to_str(v) for v in vals]
    joined = "".join(strs)
    if joined.isascii():
        lengths = np.fromiter(map(len, strs), dtype=np.int64, count=len(strs))
        blob = joined.encode("ascii")
    else:
        enc = [x.encode("utf-8") for x in strs]
        lengths = np.fromiter(map(len, enc), dtype=np.int64, count=len(enc))
        blob = b"".join(enc)
    per_row = np.zeros(n, dtype=np.int64)
    per_row[pos] = lengths
    offs = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(per_row, out=offs[1:])
    if offs[-1] >= 2**32:
        raise FormatError(f"label {key!r}: too much text for a property table")
    prop = {"type": "STRING"}
    if not complete:
        prop["noData"] = ""
    return prop, {
        "values": buf.view(blob or b"\0"),
        "stringOffsets": buf.view(offs.astype("<u4")),
        "stringOffsetType": "UINT32",
    }


def _to_str(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


# ----------------------------------------------------------------------------- writer
def _yup(p: NDArray[np.float64], c: NDArray[np.float64] | None = None) -> NDArray[np.float32]:
    """``(n, 3)`` float32 ``(x, z, -y)`` of ``p - c`` (no float64 temporary)."""
    c = np.zeros(3) if c is None else c
    out = np.empty(p.shape, dtype=np.float32)
    np.subtract(p[:, 0], c[0], out=out[:, 0], casting="unsafe")
    np.subtract(p[:, 2], c[2], out=out[:, 1], casting="unsafe")
    np.subtract(c[1], p[:, 1], out=out[:, 2], casting="unsafe")
    return out


def _node_count(shapes: ShapeList, group_by: GroupBy) -> int:
    """Upper bound of the nodes of a selection (its shapes; fewer when grouped)."""
    if group_by is None or callable(group_by):
        return len(shapes)
    vals = shapes.label_values(group_by)
    known = [v for v in np.asarray(vals, dtype=object).tolist() if v is not None]
    try:
        distinct = len(set(known))
    except TypeError:  # unhashable values (lists): count them all
        distinct = len(known)
    return distinct + (len(vals) - len(known))


def _features_per_primitive(em: ExportMesh) -> NDArray[np.int64]:
    """``(p,)`` number of distinct nodes (features) in each primitive."""
    if not em.merged:
        return np.ones(len(em.prim_node), dtype=np.int64)
    fn = em.face_node
    pf = em.prim_faces
    new = np.r_[True, fn[1:] != fn[:-1]]
    new[pf[:-1][pf[:-1] < len(fn)]] = True  # faces are sorted by (material, node)
    c = np.r_[0, np.cumsum(new)]
    return c[pf[1:]] - c[pf[:-1]]


def _build(
    shapes: ShapeList,
    *,
    merge: bool | None = None,
    group_by: GroupBy = None,
    center: bool | ArrayLike = True,
    features: bool = True,
    double_sided: bool = True,
    image_uris: bool = False,
    what: str = "glTF",
) -> tuple[dict[str, Any], dict[str, str], _Buffer]:
    """The glTF JSON document (without its big arrays), the JSON text of the arrays
    ``accessors``, ``meshes`` and ``nodes``, and the binary buffer (see :func:`write`)."""
    if merge is None:
        merge = _node_count(shapes, group_by) > MERGE_ABOVE
    em = collect(shapes, group_by, what=what, merge=merge)
    if merge and em.n_nodes > 2**24:
        raise FormatError(f"cannot write {what}: more than 2^24 shapes in one merged mesh")
    model = em.model
    mesh = em.mesh
    n_nodes = em.n_nodes
    pos = mesh.vertices
    pc, pt = em.prim_corners, em.prim_triangles
    # Per-primitive bounds of the float64 corners; rounding to float32 is monotonic, so the
    # bounds of the written float32 data follow exactly from them.
    lo = np.minimum.reduceat(pos, pc[:-1], axis=0)
    hi = np.maximum.reduceat(pos, pc[:-1], axis=0)
    if center is True:  # plan centre; heights stay as they are (ground at y = 0)
        c = (lo.min(axis=0) + hi.max(axis=0)) / 2.0
        c[2] = 0.0
    elif center is False or center is None:
        c = np.zeros(3)
    else:
        c = np.asarray(center, dtype=np.float64).reshape(3)
    G = _yup(pos, c)
    # flat normals: convert the faces' normals, then one gather per corner
    N = _yup(model.f_normal.view()[em.faces])[mesh.corner_face]
    buf = _Buffer()
    nc = len(G)
    bv_pos = buf.view(G, byteStride=12, target=_ARRAY_BUFFER)
    bv_nor = buf.view(N, byteStride=12, target=_ARRAY_BUFFER)
    bv_uv = None
    if em.uv is not None:
        uv = np.empty((nc, 2), dtype=np.float32)
        uv[:, 0] = em.uv[:, 0]
        uv[:, 1] = 1.0 - em.uv[:, 1]
        bv_uv = buf.view(uv, byteStride=8, target=_ARRAY_BUFFER)
    features = merge or (features and n_nodes <= 2**24)
    bv_fid = None
    if features:
        bv_fid = buf.view(em.corner_node.astype(np.float32), byteStride=4, target=_ARRAY_BUFFER)
    n_prim = len(em.prim_node)
    prim_of_tri = np.repeat(np.arange(n_prim), np.diff(pt))
    local = mesh.triangles.astype(np.int64) - pc[:-1][prim_of_tri][:, None]
    small = int(np.diff(pc).max()) <= 65535
    idx_type, isz = (_UINT16, 2) if small else (_UINT32, 4)
    bv_idx = buf.view(local.astype(np.uint16 if small else np.uint32), target=_ELEMENT_ARRAY_BUFFER)
    lo32 = (lo - c).astype(np.float32).astype(np.float64)
    hi32 = (hi - c).astype(np.float32).astype(np.float64)
    pmin_t = [lo32[:, 0].tolist(), lo32[:, 2].tolist(), (-hi32[:, 1]).tolist()]
    pmax_t = [hi32[:, 0].tolist(), hi32[:, 2].tolist(), (-lo32[:, 1]).tolist()]

    # -- materials, images -----------------------------------------------------------
    images: list[dict[str, Any]] = []
    textures: list[dict[str, Any]] = []
    tex_of: dict[int | str | bytes, int] = {}
    materials = []
    for m in em.materials:
        t = None
        if m.texture is not None:
            k = m.texture
            t = tex_of.get(k)
            if t is None:
                data, mime = _image_bytes(m.texture)
                if image_uris:
                    images.append(
                        {"uri": f"data:{mime};base64," + base64.b64encode(data).decode("ascii")}
                    )
                else:
                    images.append({"bufferView": buf.view(data), "mimeType": mime})
                textures.append({"sampler": 0, "source": len(images) - 1})
                t = tex_of[k] = len(textures) - 1
        materials.append(_material_json(m, t, double_sided))

    # -- accessors and meshes: one primitive per (node, material), JSON text by template --
    n_prim = len(em.prim_node)
    c0 = pc[:-1]
    cnt = np.diff(pc)
    per = 3 + (bv_uv is not None) + (bv_fid is not None)
    acc_base = np.arange(n_prim, dtype=np.int64) * per
    # numbers used by several accessors are converted to text once
    off12 = list(map(str, (12 * c0).tolist()))
    cnts = list(map(str, cnt.tolist()))
    acc_cols: list[list[Any]] = [off12, cnts, *pmin_t, *pmax_t, off12, cnts]
    acc_tmpl = [
        f'{{"bufferView":{bv_pos},"byteOffset":%s,"componentType":{_FLOAT},"count":%s,'
        '"type":"VEC3","min":[%.9g,%.9g,%.9g],"max":[%.9g,%.9g,%.9g]}',
        f'{{"bufferView":{bv_nor},"byteOffset":%s,"componentType":{_FLOAT},"count":%s,'
        '"type":"VEC3"}',
    ]
    attrs = '"POSITION":%d,"NORMAL":%d'
    attr_cols: list[list[Any]] = [acc_base.tolist(), (acc_base + 1).tolist()]
    nxt = 2
    if bv_uv is not None:
        acc_tmpl.append(
            f'{{"bufferView":{bv_uv},"byteOffset":%d,"componentType":{_FLOAT},'
            '"count":%s,"type":"VEC2"}'
        )
        acc_cols += [(8 * c0).tolist(), cnts]
        attrs += ',"TEXCOORD_0":%d'
        attr_cols.append((acc_base + nxt).tolist())
        nxt += 1
    ext = ""
    if bv_fid is not None:
        acc_tmpl.append(
            f'{{"bufferView":{bv_fid},"byteOffset":%d,"componentType":{_FLOAT},'
            '"count":%s,"type":"SCALAR"}'
        )
        acc_cols += [(4 * c0).tolist(), cnts]
        attrs += ',"_FEATURE_ID_0":%d'
        attr_cols.append((acc_base + nxt).tolist())
        nxt += 1
        ext = (
            ',"extensions":{"EXT_mesh_features":{"featureIds":[{"featureCount":%d,'
            '"attribute":0,"propertyTable":0}]}}'
        )
    acc_tmpl.append(
        f'{{"bufferView":{bv_idx},"byteOffset":%d,"componentType":{idx_type},'
        '"count":%d,"type":"SCALAR"}'
    )
    acc_cols += [(3 * isz * pt[:-1]).tolist(), (3 * np.diff(pt)).tolist()]
    acc_txt = fill_template(",".join(acc_tmpl), acc_cols, ",")
    prim_tmpl = '{"attributes":{' + attrs + '},"indices":%d,"material":%d' + ext + "}"
    prim_cols = [*attr_cols, (acc_base + nxt).tolist(), em.prim_material.tolist()]
    if ext:
        prim_cols.append(_features_per_primitive(em).tolist())
    if merge:
        n_scene = 1
        mesh_txt = '{"primitives":[' + fill_template(prim_tmpl, prim_cols, ",") + "]}"
        node_txt = json.dumps(
            {
                "name": "pgcad",
                "mesh": 0,
                "extras": {
                    "pgcad": {
                        "id": "pgcad",
                        "type": "COMPOUND",
                        "labels": [],
                        "features": {
                            "count": n_nodes,
                            "propertyTable": 0,
                            "id": "id",
                            "type": "type",
                            "labels": _LABELS_PROP,
                        },
                    }
                },
            },
            separators=(",", ":"),
        )
    else:
        n_scene = n_nodes
        names = json_strings(em.node_ids)
        if n_prim == n_nodes:
            mesh_txt = fill_template('{"primitives":[' + prim_tmpl + "]}", prim_cols, ",")
        else:
            prims = fill_template(prim_tmpl, prim_cols, None)
            b = em.node_prims.tolist()
            mesh_txt = ",".join(
                '{"primitives":[' + ",".join(prims[b[k] : b[k + 1]]) + "]}" for k in range(n_nodes)
            )
        node_txt = fill_template(
            '{"name":%s,"mesh":%d,"extras":{"pgcad":{"id":%s,"type":"%s","labels":%s}}}',
            [names, list(range(n_nodes)), names, em.node_types, em.node_labels_json],
            ",",
        )
    origin = (np.asarray(model.origin, dtype=np.float64) + c).tolist()
    place = {"origin": origin, "crs": model.crs, "epsg": epsg_code(model.crs)}
    doc: dict[str, Any] = {
        "asset": {
            "version": "2.0",
            "generator": f"pgcad {_version()}",
            "extras": {"pgcad": place},
        },
        "scene": 0,
        "scenes": [
            {
                "name": "pgcad",
                "nodes": list(range(n_scene)),
                "extras": {"pgcad": {"origin": origin, "crs": model.crs}},
            }
        ],
        "materials": materials,
    }
    if textures:
        doc["samplers"] = [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}]
        doc["textures"] = textures
        doc["images"] = images
    if features:
        doc["extensionsUsed"] = ["EXT_mesh_features", "EXT_structural_metadata"]
        doc["extensions"] = {"EXT_structural_metadata": _metadata(em, buf)}
    doc["bufferViews"] = buf.views
    doc["buffers"] = [{"byteLength": buf.padded_size()}]
    big = {"accessors": acc_txt, "meshes": mesh_txt, "nodes": node_txt}
    return doc, big, buf


def _document(doc: dict[str, Any], big: dict[str, str]) -> list[bytes]:
    """The JSON text in pieces: ``doc`` plus the pre-rendered arrays of ``big``."""
    s = json.dumps(doc, separators=(",", ":"), allow_nan=False, ensure_ascii=False)
    out = [s[:-1].encode("utf-8")]
    for k, v in big.items():
        out.append(f',"{k}":['.encode())
        out.append(v.encode("utf-8"))
        out.append(b"]")
    out.append(b"}")
    return out


@functools.lru_cache(maxsize=64)
def epsg_code(crs: str | None) -> int | None:
    """The EPSG code of a CRS string, or None (no CRS, or a custom PROJ frame).

    Parameters
    ----------
    crs : str or None
        ``"EPSG:32635"``, a PROJ string or WKT (as in ``model.crs``).

    Returns
    -------
    int or None

    Examples
    --------
    >>> epsg_code("EPSG:32635"), epsg_code(None)
    (32635, None)
    >>> epsg_code("+proj=tmerc +lat_0=60 +lon_0=25 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m")
    """
    if crs is None:
        return None
    head, _, code = crs.partition(":")
    if head.upper() == "EPSG" and code.isdigit():
        return int(code)
    import pyproj

    try:
        found = pyproj.CRS.from_user_input(crs).to_epsg()
    except pyproj.exceptions.CRSError:
        return None
    return None if found is None else int(found)


def _version() -> str:
    import pgcad

    return str(pgcad.__version__)


def write(
    path: str | Path,
    shapes: ShapeList | Sequence[Any],
    *,
    group_by: GroupBy = None,
    center: bool | ArrayLike = True,
    features: bool = True,
    double_sided: bool = True,
    embed: bool = True,
    merge: bool | None = None,
) -> Path:
    """Write shapes as GLB (``.glb``) or glTF 2.0 JSON (``.gltf``).

    Parameters
    ----------
    path : str or Path
        Output; the suffix chooses GLB (binary, one file) or glTF (JSON).
    shapes : ShapeList
        The selection: one node per shape (shapes without faces are left out).
    group_by : str or callable, optional
        A label key (e.g. ``"BuildingId"``) or ``callable(shape) -> value``: shapes with
        the same value share one node; its labels are the first shape's labels plus
        ``{key: value}`` (``{"Group": value}`` for a callable), its id ``str(value)``,
        its type ``"COMPOUND"``.
    center : bool or (3,) float
        Local origin of the written coordinates: the plan centre of the bounding box at
        height 0, so the ground stays at y = 0 (True), the model's local origin (False)
        or a given local point. Its world position goes into the scene extras and,
        with the CRS and its EPSG code, into ``asset.extras.pgcad`` (no ``CESIUM_RTC``).
    features : bool
        Write EXT_mesh_features / EXT_structural_metadata (per-node feature ids and a
        property table of the labels).
    double_sided : bool
        Mark materials double sided (open surfaces stay visible from behind).
    embed : bool
        ``.gltf`` only: buffer and images as data URIs (True) or in a ``<stem>.bin``
        sidecar written beside it (False).
    merge : bool or None
        Write every shape into one mesh (one node, one primitive per material) instead of
        a node per shape. Each shape stays a feature: its corners carry its feature id
        (``_FEATURE_ID_0``) and the property table row of that id holds its ``id``,
        ``type``, latest label values and, in ``pgcad_labels``, its whole label list as
        JSON; the node's extras say so (``{"pgcad": {"features": {...}}}``). :func:`read`
        and the viewer split such a mesh back into its shapes. A city of 10^5 buildings
        loads and draws much faster this way. None (default): merge when there are more
        than :data:`MERGE_ABOVE` nodes.

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    FormatError
        If the selection has no face, a texture is missing or not PNG/JPEG, or the path
        cannot be written (nothing is left behind).

    Examples
    --------
    >>> import pgcad, tempfile, os, json
    >>> with pgcad.Model() as m:
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0),
    ...                               pgcad.Vertex(2, 1), pgcad.Vertex(0, 1)], closed=True))
    >>> f.add_label(BuildingId="B1")
    >>> p = write(os.path.join(tempfile.mkdtemp(), "f.gltf"), pgcad.ShapeList([f]))
    >>> doc = json.loads(p.read_text())
    >>> doc["nodes"][0]["extras"]
    {'pgcad': {'id': 'Face#0', 'type': 'FACE', 'labels': [{'BuildingId': 'B1'}]}}
    """
    p = Path(path)
    sl = shapes if isinstance(shapes, ShapeList) else ShapeList(shapes)
    if len(sl) == 0:
        raise FormatError(f"cannot write {str(p)!r}: the selection of shapes is empty")
    glb = p.name.lower().endswith(".glb")
    sidecar = not glb and not embed
    doc, big, buf = _build(
        sl,
        merge=merge,
        group_by=group_by,
        center=center,
        features=features,
        double_sided=double_sided,
        image_uris=not glb and embed,
        what=repr(str(p)),
    )
    if glb:
        js = _document(doc, big)
        jlen = sum(len(x) for x in js)
        js.append(b" " * ((-jlen) % 4))
        jlen += len(js[-1])
        total = 12 + 8 + jlen + 8 + buf.padded_size()
        with write_files([p]) as (f,):
            f.write(struct.pack("<III", _GLB_MAGIC, 2, total))
            f.write(struct.pack("<II", jlen, _JSON_CHUNK))
            for piece in js:
                f.write(piece)
            f.write(struct.pack("<II", buf.padded_size(), _BIN_CHUNK))
            for part in buf.parts:
                f.write(part)
            f.write(buf.tail())
        return p
    if sidecar:
        bin_path = p.with_name(
            p.name[: -len(".gltf")] + ".bin"
            if p.name.lower().endswith(".gltf")
            else p.name + ".bin"
        )
        doc["buffers"][0]["uri"] = bin_path.name
        with write_files([bin_path, p]) as (fb, fj):
            for part in buf.parts:
                fb.write(part)
            fb.write(buf.tail())
            for piece in _document(doc, big):
                fj.write(piece)
        return p
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(
        buf.tobytes()
    ).decode("ascii")
    with write_files([p]) as (f,):
        for piece in _document(doc, big):
            f.write(piece)
    return p


# ----------------------------------------------------------------------------- reader
_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_DTYPES = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
_NORM = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}


class _Gltf:
    """A parsed glTF document with its buffers and an accessor reader."""

    def __init__(self, path: Path) -> None:
        raw = path.read_bytes()
        self.path = path
        self.folder = path.parent.resolve()
        binary: bytes | None = None
        if raw[:4] == b"glTF":
            if len(raw) < 20:
                raise FormatError(f"{str(path)!r}: truncated GLB header")
            _magic, version, length = struct.unpack_from("<III", raw, 0)
            if version != 2:
                raise FormatError(f"{str(path)!r}: GLB version {version} (only 2 is supported)")
            off, js = 12, None
            while off + 8 <= min(length, len(raw)):
                clen, ctype = struct.unpack_from("<II", raw, off)
                chunk = raw[off + 8 : off + 8 + clen]
                if ctype == _JSON_CHUNK:
                    js = chunk
                elif ctype == _BIN_CHUNK and binary is None:
                    binary = chunk
                off += 8 + clen
            if js is None:
                raise FormatError(f"{str(path)!r}: GLB without a JSON chunk")
            where = "byte 20 (the JSON chunk)"
        else:
            js, where = raw, "byte 0"
        try:
            text = js.decode("utf-8")
        except UnicodeDecodeError as e:
            raise FormatError(f"the glTF JSON is not UTF-8 ({e.reason} at its byte {e.start})",
                              path=path, where=where) from e  # fmt: skip
        try:
            self.doc: dict[str, Any] = json.loads(text)
        except (json.JSONDecodeError, RecursionError) as e:
            raise FormatError(f"invalid glTF JSON ({e})", path=path, where=where) from e
        asset = self.doc.get("asset") if isinstance(self.doc, dict) else None
        if not isinstance(asset, dict) or not str(asset.get("version", "")).startswith("2"):
            raise FormatError("not a glTF 2.0 asset", path=path, where="/asset/version")
        self.buffers: list[bytes] = []
        bufs = self.doc.get("buffers", [])
        for i, b in enumerate(bufs if isinstance(bufs, list) else []):
            uri = b.get("uri") if isinstance(b, dict) else None
            if uri is None:
                if binary is None:
                    raise FormatError("buffer has no data", path=path, where=f"/buffers/{i}")
                self.buffers.append(binary)
            else:
                self.buffers.append(self.uri(uri, f"/buffers/{i}/uri"))

    def uri(self, uri: Any, where: str) -> bytes:
        """The bytes of a ``data:`` URI, or of a file in the model's own folder.

        Absolute paths, ``..`` escapes, ``file:`` and network URLs are refused (a
        model from elsewhere must not read local files)."""
        if not isinstance(uri, str):
            raise FormatError("the URI is not a string", path=self.path, where=where)
        if uri.startswith("data:"):
            head, _, data = uri.partition(",")
            try:
                return base64.b64decode(data) if head.endswith(";base64") else data.encode()
            except ValueError as e:
                raise FormatError(f"bad base64 data URI ({e})", path=self.path, where=where) from e
        from urllib.parse import unquote

        return read_beside(self.path, unquote(uri), where, raw=uri)

    def view_bytes(self, i: int) -> tuple[bytes, int, int | None]:
        bv = self.doc["bufferViews"][i]
        buf = self.buffers[bv["buffer"]]
        off = bv.get("byteOffset", 0)
        return buf, off, bv.get("byteStride")

    def accessor(self, i: int) -> NDArray[Any]:
        """``(count, components)`` array of an accessor (normalized ints scaled to floats)."""
        a = self.doc["accessors"][i]
        k = _COMPONENTS[a["type"]]
        ct = a["componentType"]
        dt = np.dtype(_DTYPES[ct])
        count = a["count"]
        if "bufferView" in a:
            buf, off, stride = self.view_bytes(a["bufferView"])
            off += a.get("byteOffset", 0)
            item = dt.itemsize * k
            stride = stride or item
            if stride == item:
                out = np.frombuffer(buf, dtype=dt, count=count * k, offset=off).reshape(count, k)
            else:
                rows = np.frombuffer(
                    buf, dtype=np.uint8, count=stride * (count - 1) + item, offset=off
                )
                idx = (np.arange(count) * stride)[:, None] + np.arange(item)[None, :]
                out = rows[idx].copy().view(dt).reshape(count, k)
        else:
            out = np.zeros((count, k), dtype=dt)
        sparse = a.get("sparse")
        if sparse:
            out = out.copy()
            si = sparse["indices"]
            buf, off, _ = self.view_bytes(si["bufferView"])
            ind = np.frombuffer(
                buf,
                dtype=_DTYPES[si["componentType"]],
                count=sparse["count"],
                offset=off + si.get("byteOffset", 0),
            )
            sv = sparse["values"]
            buf, off, _ = self.view_bytes(sv["bufferView"])
            vals = np.frombuffer(
                buf, dtype=dt, count=sparse["count"] * k, offset=off + sv.get("byteOffset", 0)
            ).reshape(-1, k)
            out[ind.astype(np.int64)] = vals
        if a.get("normalized") and ct in _NORM:
            return np.maximum(out.astype(np.float64) / _NORM[ct], -1.0)
        return out

    def image(self, i: int) -> bytes:
        im = self.doc["images"][i]
        if "bufferView" in im:
            buf, off, _ = self.view_bytes(im["bufferView"])
            return buf[off : off + self.doc["bufferViews"][im["bufferView"]]["byteLength"]]
        return self.uri(im.get("uri"), f"/images/{i}/uri")


def _node_matrix(node: dict[str, Any]) -> NDArray[np.float64]:
    if "matrix" in node:
        return np.asarray(node["matrix"], dtype=np.float64).reshape(4, 4).T
    m = np.eye(4)
    if "scale" in node:
        m = np.diag([*node["scale"], 1.0]) @ m
    if "rotation" in node:
        x, y, z, w = node["rotation"]
        r = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        rm = np.eye(4)
        rm[:3, :3] = r
        m = rm @ m
    if "translation" in node:
        t = np.eye(4)
        t[:3, 3] = node["translation"]
        m = t @ m
    return m


def _zup(p: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.empty_like(p)
    out[:, 0] = p[:, 0]
    out[:, 1] = -p[:, 2]
    out[:, 2] = p[:, 1]
    return out


def _frame(n: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Two unit vectors spanning the plane of normal ``n`` (x, y, n right-handed)."""
    nx, ny, nz = (float(c) for c in n)
    ln = (nx * nx + ny * ny + nz * nz) ** 0.5
    nx, ny, nz = nx / ln, ny / ln, nz / ln
    ax, ay, az = abs(nx), abs(ny), abs(nz)
    # x = n x e for the axis e along n's smallest component
    if ax <= ay and ax <= az:
        x = (0.0, nz, -ny)
    elif ay <= az:
        x = (-nz, 0.0, nx)
    else:
        x = (ny, -nx, 0.0)
    lx = (x[0] ** 2 + x[1] ** 2 + x[2] ** 2) ** 0.5
    x0, x1, x2 = x[0] / lx, x[1] / lx, x[2] / lx
    y = (ny * x2 - nz * x1, nz * x0 - nx * x2, nx * x1 - ny * x0)
    return np.array([x0, x1, x2]), np.array(y)


def _pgcad_material(g: _Gltf, i: int, cache: dict[int, Material | None]) -> Material | None:
    if i in cache:
        return cache[i]
    mj = g.doc["materials"][i]
    ex = (mj.get("extras") or {}).get("pgcad") or {}
    if ex.get("default"):
        cache[i] = None
        return None
    pbr = mj.get("pbrMetallicRoughness", {})
    tex = None
    if "baseColorTexture" in pbr:
        t = g.doc["textures"][pbr["baseColorTexture"]["index"]]
        if "source" in t:
            tex = g.image(t["source"])
    kw: dict[str, Any] = {}
    for k in ("ambient", "diffuse", "specular", "shininess"):
        if isinstance(ex.get(k), int | float):
            kw[k] = float(ex[k])
    mat = Material(
        mj.get("name") or f"material{i}",
        base_color=_rgba(pbr.get("baseColorFactor", [1, 1, 1, 1])),
        metallic=float(np.clip(pbr.get("metallicFactor", 1.0), 0, 1)),
        roughness=float(np.clip(pbr.get("roughnessFactor", 1.0), 0, 1)),
        texture=tex,
        **kw,
    )
    cache[i] = mat
    return mat


def _rgba(v: Any) -> tuple[float, float, float, float]:
    c = [float(np.clip(x, 0, 1)) for x in list(v)[:4]] + [1.0] * 4
    return (c[0], c[1], c[2], c[3])


def _clean_label(d: Any) -> dict[str, Any] | None:
    if not isinstance(d, dict):
        return None
    out = {}
    for k, v in d.items():
        if not isinstance(k, str) or not k or v is None:
            continue
        out[k] = v if isinstance(v, bool | int | float | str) else json.dumps(v)
    return out


def read(path: str | Path, *, merge: bool = True, report: ImportReport | None = None) -> ShapeList:
    """Read a glTF 2.0 / GLB file into pgcad shapes in a new :class:`~pgcad.Model`.

    Parameters
    ----------
    path : str or Path
        A ``.glb`` or ``.gltf`` file (any glTF 2.0 asset; pgcad's own round-trip exactly).
    merge : bool
        Merge adjacent coplanar triangles of a node (same material) back into polygon
        faces (with holes); False gives one face per triangle.
    report : ImportReport, optional
        Receives what was skipped (broken nodes, primitives and materials, triangles
        with non-finite corners, faces the builders refuse); attached as
        ``model.meta["import_report"]``.

    Returns
    -------
    ShapeList
        One shape per mesh node of the scene, in node order: a Face (node type ``FACE``
        with one polygon), a Solid (type ``SOLID`` whose faces close), else a Shell. The
        labels of the node extras are added to it; materials (textures as bytes) are set
        on the faces, UVs stored in ``model.uv_start``/``uv_data``; ``model.origin`` and
        ``model.crs`` come from the scene extras (coordinates are Z-up again). The node
        ids are in ``model.meta["gltf_ids"]``.

    Raises
    ------
    FormatError
        If the file is not glTF 2.0, its buffers cannot be read, or a URI points
        outside the file's folder (see :func:`pgcad.io.resolve_beside`).

    Examples
    --------
    >>> import pgcad, tempfile, os
    >>> with pgcad.Model():
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0),
    ...                               pgcad.Vertex(2, 1), pgcad.Vertex(0, 1)], closed=True))
    ...     sh = pgcad.FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(pgcad.ShapeType.SHELL)
    >>> p = write(os.path.join(tempfile.mkdtemp(), "s.glb"), sh)
    >>> back = read(p)
    >>> back[0], len(back[0].faces), round(back[0].volume, 6), back[0].labels.to_list()
    (Shell#0, 6, 6.0, [{'Operation': 'E'}])
    """
    from pgcad.io.salvage import faces_from_rings_salvaged
    from pgcad.model import Model
    from pgcad.shapetype import ShapeType

    p = Path(path)
    rep = report if report is not None else ImportReport(p.name)
    try:
        g = _Gltf(p)
    except OSError as e:
        raise FormatError(f"cannot read {str(p)!r}: {e.strerror}") from e
    doc = g.doc
    try:
        nodes = list(doc.get("nodes", []))
        scenes = list(doc.get("scenes", []))
        si = doc.get("scene", 0)
        if scenes:
            roots = list(scenes[si].get("nodes", []))
            scene_extras = (scenes[si].get("extras") or {}).get("pgcad") or {}
        else:
            children = {c for n in nodes for c in n.get("children", [])}
            roots = [i for i in range(len(nodes)) if i not in children]
            scene_extras = {}
        if not isinstance(scene_extras, dict):
            scene_extras = {}
    except (AttributeError, TypeError, IndexError, KeyError) as e:
        raise FormatError(f"broken scene or node list ({e!r})", path=p, where="/scenes") from e
    model = Model()
    origin = scene_extras.get("origin")
    if isinstance(origin, list) and len(origin) == 3:
        try:
            o = np.asarray(origin, dtype=np.float64)
        except (TypeError, ValueError):
            o = np.full(3, np.nan)
        if np.isfinite(o).all():
            model.origin = o
        else:
            rep.invalid(None, "scene origin", origin, "not 3 finite numbers; 0 used")
    if isinstance(scene_extras.get("crs"), str):
        model.crs = scene_extras["crs"]

    # -- gather the triangles of every mesh node ----------------------------------------
    # Transforms are None for identity (the common case: no matrix/TRS anywhere).
    mesh_nodes: list[tuple[int, NDArray[np.float64] | None]] = []
    stack: list[tuple[int, NDArray[np.float64] | None]] = [(i, None) for i in reversed(roots)]
    seen: set[int] = set()
    trs = ("matrix", "translation", "rotation", "scale")
    while stack:
        i, parent = stack.pop()
        if not isinstance(i, int) or i in seen:
            continue
        seen.add(i)
        try:
            node = nodes[i]
            m4 = parent
            if any(t in node for t in trs):
                local = _node_matrix(node)
                if not np.isfinite(local).all():
                    raise ValueError("non-finite transform")
                m4 = local if parent is None else parent @ local
            kids = list(reversed(node.get("children", [])))
        except (AttributeError, TypeError, IndexError, KeyError, ValueError) as e:
            rep.skip(f"node {i}", "broken node", f"/nodes/{i}: {e!r}; its subtree left out")
            continue
        if "mesh" in node:
            mesh_nodes.append((i, m4))
        stack.extend((c, m4) for c in kids)
    # one entry (shape) per mesh node, or per feature of a merged mesh node
    ids: list[str] = []
    types: list[str] = []
    labels: list[list[dict[str, Any]]] = []
    P_parts, N_parts, UV_parts, T_parts = [], [], [], []
    tri_counts: list[int] = []
    tri_slot: list[int] = []
    tri_entry: list[NDArray[np.int64]] = []
    has_uv = False
    base = 0
    mat_cache: dict[int, Material | None] = {}
    materials: list[Material | None] = []
    mat_slot: dict[int, int] = {}
    for ni, m4 in mesh_nodes:
        ex = (nodes[ni].get("extras") or {}).get("pgcad") or {}
        ex = ex if isinstance(ex, dict) else {}
        try:
            feats = _features_of(g, ex)
        except FormatError as e:  # one broken merged node costs only itself
            rep.skip(f"node {ni}", "broken feature table", e.what)
            continue
        entry0 = len(ids)
        try:
            prims = list(doc["meshes"][nodes[ni]["mesh"]].get("primitives", []))
        except (AttributeError, TypeError, IndexError, KeyError) as e:
            rep.skip(f"node {ni}", "broken mesh", f"/nodes/{ni}/mesh: {e!r}")
            continue
        if feats is None:
            ids.append(str(ex.get("id", nodes[ni].get("name", f"node{ni}"))))
            types.append(str(ex.get("type", "SHELL")).upper())
            labs: list[Any] = ex["labels"] if isinstance(ex.get("labels"), list) else []
            labels.append([c for c in (_clean_label(d) for d in labs) if c])
        else:
            ids.extend(feats[0])
            types.extend(feats[1])
            labels.extend(feats[2])
        for pj, prim in enumerate(prims):
            try:
                got = _primitive(g, prim, m4, feats, entry0, mat_slot, materials, mat_cache, rep)
            except FormatError:
                raise
            except (AttributeError, TypeError, IndexError, KeyError, ValueError,
                    OverflowError, np.linalg.LinAlgError) as e:  # fmt: skip
                mesh = nodes[ni]["mesh"]
                rep.skip(f"node {ni}", "broken primitive",
                         f"/meshes/{mesh}/primitives/{pj}: {type(e).__name__}: {e}")  # fmt: skip
                continue
            if got is None:
                continue
            pos, nrm, uv, tri, ent, slot = got
            if isinstance(uv, np.ndarray):
                has_uv = True
            bad = ~np.isfinite(pos).all(axis=1)
            if bad.any():
                drop = bad[tri].any(axis=1)
                why = f"{int(bad.sum())} vertices, {int(drop.sum())} triangles left out"
                rep.skip(f"node {ni}", "non-finite vertices", why)
                tri, ent = tri[~drop], ent[~drop]
                pos = np.where(bad[:, None], 0.0, pos)
            P_parts.append(pos)
            N_parts.append(nrm)
            UV_parts.append(uv)
            T_parts.append(tri + base)
            tri_counts.append(len(tri))
            tri_slot.append(slot)
            tri_entry.append(ent)
            base += len(pos)
    if not T_parts:
        raise FormatError("no readable triangle mesh in the scene", path=p, where="/meshes")
    P = _zup(np.concatenate(P_parts).astype(np.float64))
    NRM = _zup(np.concatenate(N_parts).astype(np.float64))
    UV = (
        np.concatenate(
            [np.full((u, 2), np.nan) if isinstance(u, int) else u for u in UV_parts]
        ).astype(np.float64)
        if has_uv
        else None
    )
    T = np.concatenate(T_parts)
    TM = np.repeat(np.asarray(tri_slot, dtype=np.int64), tri_counts)
    TN = np.concatenate(tri_entry)

    # -- planar polygons -------------------------------------------------------------------
    rings, ring_len, rings_per_face, face_node, face_mat, face_uv = _polygons(
        P, NRM, UV, T, TM, TN, merge
    )
    rings = _flatten(rings, ring_len, rings_per_face)
    n_nodes = len(ids)
    with model.transaction():
        faces, kept = faces_from_rings_salvaged(
            rings, ring_len, rings_per_face, model=model, report=rep,
            face_id=lambda f: f"{ids[face_node[f]]} face {f}",
        )  # fmt: skip
        if len(kept) < len(rings_per_face):
            ring_face = np.repeat(np.arange(len(rings_per_face)), rings_per_face)
            keep_f = np.zeros(len(rings_per_face), dtype=bool)
            keep_f[kept] = True
            keep_c = np.repeat(keep_f[ring_face], ring_len)
            if has_uv and len(face_uv):
                face_uv = face_uv[keep_c]
            ring_len, rings_per_face = ring_len[keep_f[ring_face]], rings_per_face[kept]
            face_node, face_mat = face_node[kept], face_mat[kept]
        fidx = faces.indices
        f0 = int(fidx[0]) if len(fidx) else 0
        # UVs (glTF v runs down, pgcad's up)
        if has_uv and len(face_uv):
            uvc = face_uv.copy()
            uvc[:, 1] = 1.0 - uvc[:, 1]
            ok_c = ~np.isnan(uvc).any(axis=1)
            corners_per_face = np.bincount(
                np.repeat(np.repeat(np.arange(len(rings_per_face)), rings_per_face), ring_len),
                minlength=len(rings_per_face),
            )
            cstart = np.r_[0, np.cumsum(corners_per_face)[:-1]]
            face_ok = (
                np.bincount(
                    np.repeat(np.arange(len(rings_per_face)), corners_per_face),
                    weights=ok_c,
                    minlength=len(rings_per_face),
                )
                == corners_per_face
            )
            u0 = model.uv_data.extend(np.nan_to_num(uvc))
            us = model.uv_start.writable()
            us[f0 : f0 + len(rings_per_face)] = np.where(face_ok, u0 + cstart, -1)
        # materials
        mids = model.material_ids(int(ShapeType.FACE))
        table = np.array(
            [-1 if m is None else model.material_index(m) for m in materials] + [-1], dtype=np.int32
        )
        mids[fidx] = table[face_mat]
        # one shape per node
        order = np.argsort(face_node, kind="stable")
        counts = np.bincount(face_node, minlength=n_nodes)
        foff = np.r_[0, np.cumsum(counts)]
        sorted_faces = fidx[order]
        out_t = np.empty(n_nodes, dtype=np.int8)
        out_i = np.empty(n_nodes, dtype=np.int64)
        shell_nodes = [k for k in range(n_nodes) if not (types[k] == "FACE" and counts[k] == 1)]
        for k in range(n_nodes):
            if types[k] == "FACE" and counts[k] == 1:
                out_t[k], out_i[k] = int(ShapeType.FACE), sorted_faces[foff[k]]
        if shell_nodes:
            sn = np.asarray(shell_nodes, dtype=np.int64)
            lens = counts[sn]
            members = np.concatenate([sorted_faces[foff[k] : foff[k + 1]] for k in shell_nodes])
            s0 = model.add_shells(lens, members)
            out_t[sn], out_i[sn] = int(ShapeType.SHELL), s0 + np.arange(len(sn))
            want_solid = np.array([types[k] == "SOLID" for k in shell_nodes])
            if want_solid.any():
                from pgcad.geometry import shells_closed

                shells = s0 + np.flatnonzero(want_solid)
                closed = shells_closed(model, shells)
                solid_nodes = sn[want_solid][closed]
                if len(solid_nodes):
                    so0 = model.add_solids(
                        np.ones(len(solid_nodes), dtype=np.int64), shells[closed]
                    )
                    out_t[solid_nodes] = int(ShapeType.SOLID)
                    out_i[solid_nodes] = so0 + np.arange(len(solid_nodes))
        # labels
        for t in np.unique(out_t).tolist():
            owners, rows = [], []
            for k in np.flatnonzero(out_t == t).tolist():
                for lab in labels[k]:
                    owners.append(out_i[k])
                    rows.append(lab)
            if rows:
                model.labels.add_rows(int(t), np.asarray(owners, dtype=np.int64), rows)
    empty = counts[: len(ids)] == 0
    for k in np.flatnonzero(empty).tolist():
        rep.note("empty node", f"{ids[k]}: no face left")
    for t, c in zip(*np.unique(out_t[~empty], return_counts=True), strict=True):
        rep.count_read(ShapeType(int(t)).name.title(), int(c))
    model.meta["gltf_ids"] = ids
    model.meta["import_report"] = rep
    return ShapeList._from_arrays(model, out_t, out_i)


def _primitive(
    g: _Gltf,
    prim: Any,
    m4: NDArray[np.float64] | None,
    feats: Any,
    entry0: int,
    mat_slot: dict[int, int],
    materials: list[Material | None],
    mat_cache: dict[int, Material | None],
    rep: ImportReport,
) -> tuple[Any, ...] | None:
    """Positions, normals, UVs (or their count), triangles, entries and material slot of
    one triangle primitive (None for other primitives); raises on broken data."""
    if prim.get("mode", 4) != 4 or "POSITION" not in prim.get("attributes", {}):
        return None
    at = prim["attributes"]
    pos = g.accessor(at["POSITION"]).astype(np.float64)
    if pos.shape[1] != 3:
        raise ValueError(f"POSITION has {pos.shape[1]} components")
    if m4 is not None:
        pos = pos @ m4[:3, :3].T + m4[:3, 3]
    npos = len(pos)
    if "indices" in prim:
        tri = g.accessor(prim["indices"]).reshape(-1, 3).astype(np.int64)
        if len(tri) and (tri.min() < 0 or tri.max() >= npos):
            raise IndexError(f"a vertex index is out of range (0..{npos - 1})")
    else:
        tri = np.arange(npos - npos % 3, dtype=np.int64).reshape(-1, 3)
    if m4 is not None and np.linalg.det(m4[:3, :3]) < 0:
        tri = tri[:, ::-1]  # a mirroring transform reverses the winding (glTF 2.0, 3.7.2.1)
    if "NORMAL" in at:
        nrm = g.accessor(at["NORMAL"]).astype(np.float64)
        if nrm.shape != (npos, 3):
            raise ValueError("NORMAL does not match POSITION")
        if m4 is not None:
            nrm = nrm @ np.linalg.inv(m4[:3, :3])
    else:
        nrm = np.full((npos, 3), np.nan)
    uv: NDArray[Any] | int = npos  # a count: no UVs (NaN rows made only if needed)
    if "TEXCOORD_0" in at:
        uv = g.accessor(at["TEXCOORD_0"]).astype(np.float64)
        if uv.shape != (npos, 2):
            raise ValueError("TEXCOORD_0 does not match POSITION")
    mi = prim.get("material")
    if mi is None:
        slot = -1
    else:
        if mi not in mat_slot:
            try:
                mat = _pgcad_material(g, mi, mat_cache)
            except FormatError:  # an image URI outside the model's folder
                raise
            except (AttributeError, TypeError, IndexError, KeyError, ValueError) as e:
                rep.invalid(None, "material", mi, f"/materials/{mi}: {e!r}; default used")
                mat = None
            mat_slot[mi] = len(materials)
            materials.append(mat)
        slot = mat_slot[mi]
    if feats is None:
        ent = np.full(len(tri), entry0, dtype=np.int64)
    else:
        if "_FEATURE_ID_0" not in at:
            raise ValueError("a merged mesh primitive has no feature ids")
        fid = g.accessor(at["_FEATURE_ID_0"]).reshape(-1)
        if len(fid) != npos:
            raise ValueError("_FEATURE_ID_0 does not match POSITION")
        fid = fid[tri[:, 0]]
        if len(fid) and not (0 <= fid.min() and fid.max() < len(feats[0])):
            raise ValueError("feature id out of the property table")
        ent = entry0 + fid.astype(np.int64)
    return pos, nrm, uv, tri, ent, slot


def _features_of(
    g: _Gltf, ex: dict[str, Any]
) -> tuple[list[str], list[str], list[list[dict[str, Any]]]] | None:
    """Ids, types and labels of the features of a merged mesh node (see :func:`write`),
    or None for a node that is one shape."""
    spec = ex.get("features")
    if not isinstance(spec, dict):
        return None
    try:
        ext = g.doc["extensions"]["EXT_structural_metadata"]
        table = ext["propertyTables"][int(spec.get("propertyTable", 0))]
        count = int(table["count"])
        props = table["properties"]

        def strings(name: str) -> list[str]:
            pr = props[name]
            buf, off, _ = g.view_bytes(pr["values"])
            bv = g.doc["bufferViews"][pr["values"]]
            blob = buf[off : off + bv["byteLength"]]
            ot = {"UINT8": "<u1", "UINT16": "<u2", "UINT32": "<u4", "UINT64": "<u8"}[
                pr.get("stringOffsetType", "UINT32")
            ]
            obuf, ooff, _ = g.view_bytes(pr["stringOffsets"])
            offs = np.frombuffer(obuf, dtype=ot, count=count + 1, offset=ooff).tolist()
            text = blob.decode("utf-8")
            if text.isascii():
                return [text[offs[i] : offs[i + 1]] for i in range(count)]
            return [blob[offs[i] : offs[i + 1]].decode("utf-8") for i in range(count)]

        fids = strings(spec.get("id", "id"))
        ftypes = [t.upper() for t in strings(spec.get("type", "type"))]
        ltxt = strings(spec.get("labels", _LABELS_PROP))
    except (KeyError, IndexError, TypeError, ValueError, UnicodeDecodeError) as e:
        raise FormatError(f"broken feature table of a merged mesh ({e!r})", path=g.path) from e
    labs: list[list[dict[str, Any]]] = []
    for t in ltxt:
        try:
            got = json.loads(t) if t else []
        except json.JSONDecodeError:
            got = []
        got = got if isinstance(got, list) else []
        labs.append([c for c in (_clean_label(d) for d in got) if c])
    return fids, ftypes, labs


def _flatten(
    pos: NDArray[np.float64], ring_len: NDArray[np.int64], rpf: NDArray[np.int64]
) -> NDArray[np.float64]:
    """Project the corners of faces that float32 noise made non-planar onto their plane.

    Faces within half the builders' planarity tolerance are left untouched (their corners
    stay bit-identical to the neighbours' so closed shells stay closed).
    """
    from pgcad.geometry import cross, normalize, ring_next

    if len(pos) == 0:
        return pos
    k, R = len(rpf), len(ring_len)
    ring_face = np.repeat(np.arange(k), rpf)
    cring = np.repeat(np.arange(R), ring_len)
    cface = ring_face[cring]
    rstart = np.cumsum(ring_len) - ring_len
    outer = np.zeros(R, dtype=bool)
    outer[np.cumsum(rpf) - rpf] = True
    oc = outer[cring]
    anchor = pos[rstart][cring]
    cr = cross(pos - anchor, pos[ring_next(ring_len)] - anchor)
    nrm = normalize(np.stack([np.bincount(cface[oc], cr[oc, j], k) for j in range(3)], 1))
    cnt = np.bincount(cface[oc], minlength=k)
    mid = np.stack([np.bincount(cface[oc], pos[oc, j], k) for j in range(3)], 1) / cnt[:, None]
    dev = np.einsum("ij,ij->i", pos - mid[cface], nrm[cface])
    tol = 0.5e-7 * np.maximum(1.0, np.abs(pos).max(axis=1))
    bad = np.zeros(k, dtype=bool)
    bad[cface[np.abs(dev) > tol]] = True
    if not bad.any():
        return pos
    fix = bad[cface]
    out = pos.copy()
    out[fix] -= dev[fix, None] * nrm[cface[fix]]
    return out


def _trace_boundaries(
    P: NDArray[np.float64],
    T: NDArray[np.int64],
    vid: NDArray[np.int64],
    cluster: NDArray[np.int64],
    want: NDArray[np.bool_],
    nrm: NDArray[np.float64],
) -> (
    tuple[
        NDArray[np.int64],
        NDArray[np.int64],
        NDArray[np.int64],
        NDArray[np.int64],
        NDArray[np.int64],
    ]
    | None
):
    """Polygons of triangle clusters by tracing their boundary edges (vectorized).

    Handles the clusters ``want`` whose boundary is a set of simple rings: one outer ring
    (counter-clockwise about the cluster normal) with any holes, or several outer rings
    without holes. Others (non-manifold edges, rings touching at a vertex, several outer
    rings with holes) are left to the shapely union.

    Returns ring corners (corner indices), ring lengths, rings per face, the cluster of
    each face and the clusters done; None if there is nothing to do.
    """
    from pgcad.geometry import cross

    tri = np.flatnonzero(want[cluster])
    if not len(tri):
        return None
    n_cl = len(want)
    tc = cluster[tri]
    a = T[tri]
    # directed edges (corner from, corner to) and their cluster
    ea = np.concatenate([a[:, 0], a[:, 1], a[:, 2]])
    eb = np.concatenate([a[:, 1], a[:, 2], a[:, 0]])
    ec = np.concatenate([tc, tc, tc])
    va, vb = vid[ea], vid[eb]
    lo, hi = np.minimum(va, vb), np.maximum(va, vb)
    order = np.lexsort((hi, lo, ec))
    k = np.stack([ec, lo, hi], axis=1)[order]
    start = np.ones(len(order), dtype=bool)
    start[1:] = (k[1:] != k[:-1]).any(axis=1)
    gid = np.cumsum(start) - 1
    gsize = np.bincount(gid)
    bad = np.zeros(n_cl, dtype=bool)
    # an undirected edge used twice must be used in both directions, never more than twice
    two = gsize[gid] == 2
    fwd = (va < vb)[order]
    same_dir = np.zeros(len(gsize), dtype=bool)
    g2 = np.flatnonzero(start & two)
    same_dir[gid[g2]] = fwd[g2] == fwd[g2 + 1]
    bad[k[(gsize[gid] > 2) | (two & same_dir[gid]), 0]] = True
    boundary = order[gsize[gid] == 1]
    bc, bva, bvb, bca = ec[boundary], va[boundary], vb[boundary], ea[boundary]
    # successor: the boundary edge of the same cluster leaving the end vertex
    V = int(vid.max()) + 1 if len(vid) else 1
    key_from = bc * V + bva
    key_to = bc * V + bvb
    so = np.argsort(key_from, kind="stable")
    sk = key_from[so]
    dup = np.zeros(len(sk), dtype=bool)
    dup[1:] = sk[1:] == sk[:-1]
    bad[bc[so[dup]]] = True
    pos = np.searchsorted(sk, key_to)
    pos[pos >= len(sk)] = 0
    missing = sk[pos] != key_to
    bad[bc[missing]] = True
    succ = so[pos]
    succ[missing] = np.flatnonzero(missing)
    ok_e = ~bad[bc]
    E = len(bc)
    if not ok_e.any():
        return None
    # cycles: label = smallest edge index of the cycle (pointer jumping)
    label = np.arange(E, dtype=np.int64)
    jump = succ.copy()
    for _ in range(max(1, int(np.ceil(np.log2(max(E, 2))))) + 1):
        label = np.minimum(label, label[jump])
        jump = jump[jump]
    # rank of each edge in its cycle, counted from the cycle's smallest edge
    pred = np.empty(E, dtype=np.int64)
    pred[succ] = np.arange(E)
    head = label == np.arange(E)
    idx = np.arange(E)
    ptr = np.where(head, idx, pred)
    d = np.where(head, 0, 1).astype(np.int64)
    for _ in range(max(1, int(np.ceil(np.log2(max(E, 2))))) + 1):
        d = d + np.where(ptr == idx, 0, d[ptr])
        ptr = ptr[ptr]
    ring_order = np.lexsort((d, label))
    ring_order = ring_order[ok_e[ring_order]]
    lab_o = label[ring_order]
    rstart = np.flatnonzero(np.r_[True, lab_o[1:] != lab_o[:-1]])
    rlen = np.diff(np.r_[rstart, len(ring_order)])
    rcl = bc[ring_order[rstart]]
    corners = bca[ring_order]
    # signed ring area about the cluster normal: > 0 outer, < 0 hole
    pts = P[corners]
    cring = np.repeat(np.arange(len(rlen)), rlen)
    anchor = pts[rstart][cring]
    nxt = np.arange(len(corners)) + 1
    nxt[rstart + rlen - 1] = rstart
    cr = cross(pts - anchor, pts[nxt] - anchor)
    first_tri = np.full(n_cl, -1, dtype=np.int64)
    first_tri[tc[::-1]] = tri[::-1]
    rn = nrm[first_tri[rcl]]
    area = np.bincount(cring, np.einsum("ij,ij->i", cr, rn[cring]), len(rlen)) / 2
    outer = area > 0
    n_out = np.bincount(rcl, outer, n_cl).astype(np.int64)
    n_hole = np.bincount(rcl, ~outer, n_cl).astype(np.int64)
    good_cl = want & ~bad & (n_out >= 1) & ((n_out == 1) | (n_hole == 0))
    keep_r = good_cl[rcl]
    if not keep_r.any():
        return None
    # faces: per good cluster with one outer ring, outer first then holes; clusters with
    # several outer rings (no holes): one face per ring
    rr = np.flatnonzero(keep_r)
    single = n_out[rcl[rr]] == 1
    face_key = np.where(single, rcl[rr], -1 - rr)  # several outers: each ring its own face
    o2 = np.lexsort((~outer[rr], face_key))
    rr = rr[o2]
    fk = face_key[o2]
    fstart = np.flatnonzero(np.r_[True, fk[1:] != fk[:-1]])
    rpf = np.diff(np.r_[fstart, len(rr)])
    fcl = rcl[rr[fstart]]
    cstart = np.r_[0, np.cumsum(rlen)][:-1]
    sel = _ranges(cstart[rr], rlen[rr])
    return corners[sel], rlen[rr], rpf, fcl, np.flatnonzero(good_cl)


def _ranges(starts: NDArray[np.int64], lengths: NDArray[np.int64]) -> NDArray[np.int64]:
    """Concatenated ``arange(s, s + n)`` for each start and length."""
    total = int(lengths.sum())
    off = np.cumsum(lengths) - lengths
    return np.arange(total, dtype=np.int64) - np.repeat(off - starts, lengths)


def _polygons(
    P: NDArray[np.float64],
    NRM: NDArray[np.float64],
    UV: NDArray[np.float64] | None,
    T: NDArray[np.int64],
    TM: NDArray[np.int64],
    TN: NDArray[np.int64],
    merge: bool,
) -> tuple[
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.float64],
]:
    """Planar polygons from triangles: ring corners, ring lengths, rings per face, and per
    face its node and material slot (-1 none), plus per-corner UVs (NaN where none)."""
    import shapely

    from pgcad.geometry import cross, normalize

    a, b, c = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    cr = cross(b - a, c - a)
    area2 = np.linalg.norm(cr, axis=1)
    scale = max(float(np.abs(P).max()) if len(P) else 1.0, 1.0)
    keep = area2 > 1e-12 * scale * scale
    T, TM, TN, cr, area2 = T[keep], TM[keep], TN[keep], cr[keep], area2[keep]
    n_geo = cr / area2[:, None]
    n_att = normalize(NRM[T[:, 0]])
    use_att = (np.einsum("ij,ij->i", np.nan_to_num(n_att), n_geo) > 0.999) & (
        (NRM[T] == NRM[T[:, :1]]).all(axis=(1, 2))
    )
    nkey_f = np.where(use_att[:, None], n_att, n_geo)
    nq = np.round(nkey_f * 1e6).astype(np.int64)
    mat_slot = np.where(TM < 0, len(np.unique(TM)) + 10**9, TM)
    if not merge or len(T) == 0:
        cluster = np.arange(len(T))
    else:
        d = np.einsum("ij,ij->i", nkey_f, P[T[:, 0]])
        order = np.lexsort((d, nq[:, 2], nq[:, 1], nq[:, 0], mat_slot, TN))
        keys = np.stack([TN, mat_slot, nq[:, 0], nq[:, 1], nq[:, 2]], axis=1)[order]
        ds = d[order]
        new = np.ones(len(T), dtype=bool)
        new[1:] = (keys[1:] != keys[:-1]).any(axis=1) | (np.diff(ds) > 1e-6 * scale)
        cid = np.cumsum(new) - 1
        cluster = np.empty(len(T), dtype=np.int64)
        cluster[order] = cid
    n_cl = int(cluster.max()) + 1 if len(T) else 0
    corder = np.argsort(cluster, kind="stable")
    cbounds = np.searchsorted(cluster[corder], np.arange(n_cl + 1))
    ring_pts: list[NDArray[np.float64]] = []
    ring_uvs: list[NDArray[np.float64]] = []
    ring_len: list[int] = []
    rpf: list[int] = []
    fnode: list[int] = []
    fmat: list[int] = []
    # Fast paths (vectorized): single triangles, and two triangles sharing an edge (quads).
    size = np.diff(cbounds)
    first = corder[cbounds[:-1]]
    slow = size > 2
    c1 = np.flatnonzero(size == 1)
    fast_rings = [T[first[c1]]]
    fast_cl = [c1]
    c2 = np.flatnonzero(size == 2)
    vid = np.zeros(0, dtype=np.int64)
    if len(c2) or slow.any():
        rows = np.ascontiguousarray(P).view(np.dtype((np.void, 24))).reshape(-1)
        _u, vid = np.unique(rows, return_inverse=True)
        vid = vid.reshape(-1).astype(np.int64)
    if len(c2):
        A, B = T[first[c2]], T[corder[cbounds[c2] + 1]]
        VA, VB = vid[A], vid[B]
        quad = np.full((len(c2), 4), -1, dtype=np.int64)
        found = np.zeros(len(c2), dtype=bool)
        for r in range(3):
            for k in range(3):
                hit = (
                    ~found
                    & (VB[:, k] == VA[:, (r + 2) % 3])
                    & (VB[:, (k + 1) % 3] == VA[:, (r + 1) % 3])
                    & (VB[:, (k + 2) % 3] != VA[:, r])
                )
                quad[hit] = np.stack(
                    [A[hit, r], A[hit, (r + 1) % 3], B[hit, (k + 2) % 3], A[hit, (r + 2) % 3]], 1
                )
                found |= hit
        slow[c2[~found]] = True
        fast_rings.append(quad[found])
        fast_cl.append(c2[found])
    if slow.any():
        traced = _trace_boundaries(P, T, vid, cluster, slow, nkey_f)
        if traced is not None:
            corners_t, rlen_t, rpf_t, fcl_t, done = traced
            ring_pts.append(P[corners_t])
            ring_uvs.append(
                UV[corners_t] if UV is not None else np.full((len(corners_t), 2), np.nan)
            )
            ring_len.extend(rlen_t.tolist())
            rpf.extend(rpf_t.tolist())
            fnode.extend(TN[first[fcl_t]].tolist())
            fmat.extend(TM[first[fcl_t]].tolist())
            slow[done] = False
    for rings_k, cl in zip(fast_rings, fast_cl, strict=True):
        if not len(cl):
            continue
        corners = rings_k.reshape(-1)
        ring_pts.append(P[corners])
        ring_uvs.append(UV[corners] if UV is not None else np.full((len(corners), 2), np.nan))
        k = rings_k.shape[1]
        ring_len.extend([k] * len(cl))
        rpf.extend([1] * len(cl))
        fnode.extend(TN[first[cl]].tolist())
        fmat.extend(TM[first[cl]].tolist())
    for ci in np.flatnonzero(slow).tolist():
        tris = corder[cbounds[ci] : cbounds[ci + 1]]
        t0 = int(tris[0])
        node, mslot = int(TN[t0]), int(TM[t0])
        x, y = _frame(nkey_f[t0])
        cidx, loc = np.unique(T[tris].reshape(-1), return_inverse=True)
        pts3 = P[cidx]
        o = pts3[0]
        uv2 = np.stack([(pts3 - o) @ x, (pts3 - o) @ y], axis=1)
        lookup = dict(zip(map(tuple, uv2.tolist()), cidx.tolist(), strict=True))
        tri2 = uv2[loc.reshape(-1, 3)]
        polys = shapely.polygons(np.concatenate([tri2, tri2[:, :1]], axis=1))
        merged = shapely.union_all(polys)
        parts = [q for q in shapely.get_parts(merged) if q.geom_type == "Polygon" and q.area > 0]
        for poly in parts:
            poly = shapely.orient_polygons(poly)
            rings_here = [poly.exterior, *poly.interiors]
            nr = 0
            for ring in rings_here:
                co = np.asarray(ring.coords)[:-1]
                if len(co) < 3:
                    continue
                idxs = []
                for u, v in co.tolist():
                    q = lookup.get((u, v))
                    idxs.append(-1 if q is None else q)
                ia = np.asarray(idxs)
                p3 = np.where(
                    (ia >= 0)[:, None], P[np.maximum(ia, 0)], o + co[:, :1] * x + co[:, 1:2] * y
                )
                ring_pts.append(p3)
                if UV is not None:
                    ring_uvs.append(np.where((ia >= 0)[:, None], UV[np.maximum(ia, 0)], np.nan))
                else:
                    ring_uvs.append(np.full((len(co), 2), np.nan))
                ring_len.append(len(co))
                nr += 1
            if nr:
                rpf.append(nr)
                fnode.append(node)
                fmat.append(mslot)
    return (
        np.concatenate(ring_pts) if ring_pts else np.zeros((0, 3)),
        np.asarray(ring_len, dtype=np.int64),
        np.asarray(rpf, dtype=np.int64),
        np.asarray(fnode, dtype=np.int64),
        np.asarray(fmat, dtype=np.int64),
        np.concatenate(ring_uvs) if ring_uvs else np.zeros((0, 2)),
    )
