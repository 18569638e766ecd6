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

from pgcad import _core
from pgcad._arrays import offsets_from_lengths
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
    base = name = _base_name(key)
    k = 1
    while name in taken:
        name = f"{base}_{k}"
        k += 1
    taken.add(name)
    return name


@functools.lru_cache(maxsize=8192)
def _base_name(key: str) -> str:
    """A property name for label ``key`` (letters, digits and ``_``; no leading digit)
    before it is made unique: the same keys come back in every tile of a run."""
    name = _NAME_RE.sub("_", key) or "_"
    return "_" + name if name[0].isdigit() else name


@functools.lru_cache(maxsize=8192)
def _label_description(key: str) -> str:
    return f"pgcad label {key!r}"


def structural_metadata(em: ExportMesh, buf: Buffer) -> dict[str, Any]:
    """EXT_structural_metadata: a schema and one property table, one row per node.

    Label columns arrive sparse (the nodes that have the key and their values), so a
    key held by a few nodes costs what those few values cost.
    """
    n = em.n_nodes
    every = np.arange(n, dtype=np.int64)
    pool, sparse = em.sparse_label_refs(em.label_keys)
    # every value of the table named in one pool: the ids, the type names, then the
    # labels' values (each stored value once, however many nodes share it)
    items = np.empty(2 * n + len(pool), dtype=object)
    items[:n] = em.node_ids
    items[n : 2 * n] = em.node_types
    items[2 * n :] = pool
    keys = ["id", "type", *em.label_keys]
    rows = [every, every, *(at for at, _r in sparse)]
    refs = [every, every + n, *(r + 2 * n for _at, r in sparse)]
    # the value types of every column, and whether it has a value other than "": the
    # kernel's mask of every item, or-ed over each column's items (a column of other
    # types as Python sees it)
    item_mask = _core.value_kinds(items.tolist(), np.arange(len(items) + 1, dtype=np.int64))
    counts = np.array([len(r) for r in refs], dtype=np.int64)
    starts = offsets_from_lengths(counts)[:-1]
    masks = np.zeros(len(refs), dtype=np.uint8)
    full = np.flatnonzero(counts)
    if len(full):
        masks[full] = np.bitwise_or.reduceat(item_mask[np.concatenate(refs)], starts[full])
    columns: list[tuple[str, NDArray[np.int64], NDArray[np.int64]]] = []
    kinds, plain = [], []
    for j, (key, pos, r, mask) in enumerate(zip(keys, rows, refs, masks.tolist(), strict=True)):
        complete = len(pos) == n
        if mask & _OTHER:
            vals = items[r].tolist()
            keep = vals.count("") < len(vals)  # (C-level: some value is not "")
            kind, types = _kind(vals, complete)
            is_plain = types <= {str}
        else:
            keep = bool(mask & _NOT_EMPTY)
            kind = _mask_kind(mask & ~_NOT_EMPTY, complete)
            is_plain = mask & ~_NOT_EMPTY in (0, _STR)
        # a label column without a value (a key of other shapes of the model, or only
        # empty strings) would need an empty buffer view, which glTF forbids: left out
        if j >= 2 and not keep:
            continue
        columns.append((key, pos, r))
        kinds.append(kind)
        if kind == "STRING":
            plain.append(is_plain)
    if em.merged:  # the label lists, already UTF-8 (see the last column below)
        columns.append((LABELS_PROP, every, every[:0]))
    taken: set[str] = set()
    props: dict[str, Any] = {}
    table: dict[str, Any] = {}
    if em.merged:
        taken.add(LABELS_PROP)  # reserved for the label lists (the last column)
    # the texts of every STRING column encoded in one batch (one buffer, one offsets
    # matrix), then the buffer views in column order
    strings = [c for c, k in zip(columns, kinds, strict=False) if k == "STRING"]
    text = _StringColumns(strings, plain, n, items, item_mask)
    s = 0
    n_label_cols = len(columns) - 1 if em.merged else len(columns)
    for j, (key, pos, vals) in enumerate(columns[:n_label_cols]):
        name = _prop_name(key, taken)
        if j >= 2:
            description = _label_description(key)
        else:
            description = "node id" if key == "id" else "ShapeType name, COMPOUND for a group"
        if kinds[j] == "STRING":
            prop_type, table[name] = text.property(s, buf)
            s += 1
        else:
            prop_type, table[name] = _property(key, pos, items[vals].tolist(), n, buf)
        props[name] = {"name": key, "description": description, **prop_type}
    if em.merged:  # the label lists, the last column
        key = columns[-1][0]
        prop_type, table[LABELS_PROP] = _text_property(key, *em.node_labels_text, buf)
        description = "JSON array of the shape's pgcad labels, oldest first"
        props[LABELS_PROP] = {"name": key, "description": description, **prop_type}
    return {
        "schema": {
            "id": "pgcad",
            "classes": {"shape": {"name": "pgcad shape", "properties": props}},
        },
        "propertyTables": [{"name": "shapes", "class": "shape", "count": n, "properties": table}],
    }


#: Bits of :func:`pgcad._core.value_kinds`' masks.
_STR, _BOOL, _INT, _FLOAT, _OTHER, _NOT_EMPTY = 1, 2, 4, 8, 16, 32


def _mask_kind(types: int, complete: bool) -> str:
    """:func:`_kind` of a column whose value types are the bits ``types`` (no
    ``_OTHER``)."""
    if types == _BOOL and complete:
        return "BOOLEAN"
    if types and not types & ~(_INT | _FLOAT):
        return "SCALAR"
    return "STRING"


def _kind(vals: list[Any], complete: bool) -> tuple[str, set[type]]:
    """The property type of a column: BOOLEAN (all bools, every row), SCALAR (numbers)
    or STRING (anything else); and the value types met."""
    kinds = set(map(type, vals))
    if kinds == {bool} and complete:
        return "BOOLEAN", kinds
    if kinds and kinds <= {int, float}:
        return "SCALAR", kinds
    return "STRING", kinds


def _property(
    key: str, pos: NDArray[np.int64], vals: list[Any], n: int, buf: Buffer
) -> tuple[dict[str, Any], dict[str, Any]]:
    """The class property type and the table property of one BOOLEAN or SCALAR column
    (see :func:`_kind`): ``vals`` at rows ``pos`` (sorted) of ``n``, absent elsewhere."""
    kinds = set(map(type, vals))
    complete = len(pos) == n
    if kinds == {bool} and complete:
        bits = np.packbits(np.array(vals, dtype=bool), bitorder="little")
        return {"type": "BOOLEAN"}, {"values": buf.view(bits)}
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


def _text_property(
    key: str, blob: bytes, offsets: NDArray[np.int64], buf: Buffer
) -> tuple[dict[str, Any], dict[str, Any]]:
    """The STRING property of a column of every row already encoded: the UTF-8 texts
    ``blob`` and their byte offsets ``(n + 1,)``."""
    if int(offsets[-1]) >= 2**32:
        raise FormatError(f"label {key!r}: too much text for a property table")
    return {"type": "STRING"}, {
        "values": buf.view(blob or b"\0"),
        "stringOffsets": buf.view(offsets.astype("<u4")),
        "stringOffsetType": "UINT32",
    }


#: ``stringOffsetType`` of offsets of 1, 2 and 4 bytes.
_OFFSET_TYPES = {1: "UINT8", 2: "UINT16", 4: "UINT32"}


class _StringColumns:
    """The STRING columns of a property table, encoded together.

    Column ``j`` holds the values ``items[refs]`` at rows ``pos`` (sorted) of ``n``; its
    values are the UTF-8 texts one after the other and its offsets ``(n + 1,)`` the
    cumulative byte lengths (absent rows are empty), in the narrowest of UINT8, UINT16
    and UINT32 that holds the column's total (a tile's hundreds of sparse tag columns
    are mostly a few bytes of text each: their offsets were most of the file as
    UINT32). The text of every item read is encoded once (:func:`pgcad._core.utf8_concat`),
    the columns' texts gathered from them into one buffer in one call
    (:func:`pgcad._core.text_gather`), and the offsets of every column into another
    (:func:`pgcad._core.narrow_string_offsets`).
    """

    def __init__(
        self,
        columns: list[tuple[str, NDArray[np.int64], NDArray[np.int64]]],
        plain: list[bool],
        n: int,
        items: NDArray[np.object_],
        item_mask: NDArray[np.uint8],
    ) -> None:
        m = len(columns)
        self.n = n
        self.keys = [key for key, _pos, _refs in columns]
        self.complete = [len(pos) == n for _key, pos, _refs in columns]
        # the text of every item a column reads, each encoded once: the str items
        # themselves, the others of columns of mixed types as text (_to_str)
        texts = items.copy()
        texts[(item_mask & _STR) == 0] = None
        for (_key, _pos, refs), ok in zip(columns, plain, strict=True):
            if not ok:
                vals = items[refs].tolist()
                texts[refs] = [v if isinstance(v, str) else _to_str(v) for v in vals]
        pool, pool_bounds = _core.utf8_concat(texts.tolist())
        counts = np.array([len(refs) for _key, _pos, refs in columns], dtype=np.int64)
        every = np.concatenate([refs for _key, _pos, refs in columns]) if m else counts[:0]
        blob, bounds = _core.text_gather(pool, pool_bounds, every)  # byte offsets of every text
        self.blob = memoryview(blob)
        cs = np.zeros(m + 1, dtype=np.int64)
        np.cumsum(counts, out=cs[1:])
        self.start = bounds[cs].tolist()
        pos = np.concatenate([p for _key, p, _refs in columns]) if m else cs[:0]
        data, start, width = _core.narrow_string_offsets(pos, bounds, counts, n)
        self.offsets = data.data
        self.off_start = start.tolist()
        self.off_width = width.tolist()

    def property(self, j: int, buf: Buffer) -> tuple[dict[str, Any], dict[str, Any]]:
        """The class property type and the table property of column ``j`` (its views
        appended to ``buf``: values, then offsets)."""
        a, b = self.start[j], self.start[j + 1]
        if b - a >= 2**32:
            raise FormatError(f"label {self.keys[j]!r}: too much text for a property table")
        o = self.off_start[j]
        w = self.off_width[j]
        v = buf.view_pair(self.blob[a:b] if b > a else _NUL, self.offsets[o : o + w * (self.n + 1)])
        return _STRING_TYPES[self.complete[j]], {
            "values": v,
            "stringOffsets": v + 1,
            "stringOffsetType": _OFFSET_TYPES[w],
        }


#: The property type of a STRING column with a value in every row (True) or not.
_STRING_TYPES: dict[bool, dict[str, Any]] = {
    True: {"type": "STRING"},
    False: {"type": "STRING", "noData": ""},
}
#: The values of a column of empty texts (a buffer view is not empty).
_NUL = memoryview(b"\0")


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
