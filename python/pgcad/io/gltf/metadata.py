"""glTF metadata: shape labels as ``EXT_structural_metadata`` property tables (and
back), and the EPSG placement kept in ``asset.extras``.
"""

from __future__ import annotations

import functools
import json
import re
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad.io import FormatError
from pgcad.io._meshing import (
    ExportMesh,
)
from pgcad.io.gltf.buffers import Buffer, GltfDocument

_NAME_RE = re.compile(r"[^A-Za-z0-9_]")


#: Property of a merged file's property table holding each shape's labels as JSON.
LABELS_PROP = "pgcad_labels"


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


def structural_metadata(em: ExportMesh, buf: Buffer) -> dict[str, Any]:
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
        columns.append((LABELS_PROP, every, em.node_labels_json))
    taken: set[str] = set()
    props: dict[str, Any] = {}
    table: dict[str, Any] = {}
    if em.merged:
        taken.add(LABELS_PROP)  # reserved for the label lists (the last column)
    for j, (key, pos, vals) in enumerate(columns):
        last = em.merged and j == len(columns) - 1
        name = LABELS_PROP if last else _prop_name(key, taken)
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
    key: str, pos: NDArray[np.int64], vals: list[Any], n: int, buf: Buffer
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


def clean_label(d: Any) -> dict[str, Any] | None:
    if not isinstance(d, dict):
        return None
    out = {}
    for k, v in d.items():
        if not isinstance(k, str) or not k or v is None:
            continue
        out[k] = v if isinstance(v, bool | int | float | str) else json.dumps(v)
    return out


def features_of(
    g: GltfDocument, ex: dict[str, Any]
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
        ltxt = strings(spec.get("labels", LABELS_PROP))
    except (KeyError, IndexError, TypeError, ValueError, UnicodeDecodeError) as e:
        raise FormatError(f"broken feature table of a merged mesh ({e!r})", path=g.path) from e
    labs: list[list[dict[str, Any]]] = []
    for t in ltxt:
        try:
            got = json.loads(t) if t else []
        except json.JSONDecodeError:
            got = []
        got = got if isinstance(got, list) else []
        labs.append([c for c in (clean_label(d) for d in got) if c])
    return fids, ftypes, labs
