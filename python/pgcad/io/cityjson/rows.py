"""The CityJSON writer's flat objects by column: the ``CityObjects`` member (or the
CityJSONSeq feature lines) of objects without parents, children or appearance, each a
``Solid``, written in one :func:`pgcad._core.concat_rows` call from the columns of
their texts (ids, types, attributes, LoDs, boundaries, semantics), the bytes orjson
writes for the objects' dicts.
"""

from __future__ import annotations

import importlib
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad.io.cityjson.encode import Texts
from pgcad.io.cityjson.objects import ObjectTable

__all__ = ["city_objects_text", "feature_lines", "id_texts", "lod_texts", "object_columns"]

_orjson_dumps: Any = importlib.import_module("orjson").dumps

Column = tuple[bytes | NDArray[np.uint8], NDArray[np.int64] | None, NDArray[np.int64] | None]


def _col(t: Texts) -> Column:
    return (t.blob, t.offsets, t.codes)


def id_texts(ids: list[str]) -> Texts:
    """The JSON string of every id (escaped by orjson, in one call).

    Examples
    --------
    >>> id_texts(["a", 'b"c']).tolist()
    [b'"a"', b'"b\\\\"c"']
    """
    blob, off = _core.json_array_items(_orjson_dumps(ids))
    return Texts(blob, off, np.arange(len(ids), dtype=np.int64))


def lod_texts(table: ObjectTable, lod: str | float | None, roof: NDArray[np.bool_]) -> Texts:
    """The JSON LoD of every object: ``lod``, else the object's ``lod`` label, else
    ``"2"`` where ``roof`` (a roof hint, ``(n,)``), else ``"1"``.

    Examples
    --------
    >>> t = ObjectTable(["a", "b", "c"], ["Building"], np.zeros(3, np.int64), [None, "3"],
    ...                 np.array([0, 1, 0]), np.full(3, 4), np.arange(3), b"",
    ...                 np.zeros(4, np.int64))
    >>> lod_texts(t, None, np.array([True, True, False])).tolist()
    [b'"2"', b'"3"', b'"1"']
    >>> lod_texts(t, 2.2, np.zeros(3, bool)).tolist()
    [b'"2.2"', b'"2.2"', b'"2.2"']
    """
    n = len(table)
    if lod is not None:
        return Texts.table([_orjson_dumps(str(lod))], np.zeros(n, dtype=np.int64))
    names = table.lod_names
    absent = np.array([x is None for x in names], dtype=bool)[table.lod_code]
    codes = np.where(absent, len(names) + roof.astype(np.int64), table.lod_code)
    texts = [b"" if x is None else _orjson_dumps(x) for x in names]
    return Texts.table([*texts, b'"1"', b'"2"'], codes)


def object_columns(
    table: ObjectTable,
    lods: Texts,
    boundaries: Texts,
    surfaces: Texts,
    values: Texts | None,
) -> list[Column]:
    """The columns of every object's JSON text ``{"type":...,"attributes":...,
    "geometry":[{"type":"Solid","lod":...,"boundaries":...,"semantics":{...}}]}``
    (attributes and semantics only where present; ``values`` None: no semantics).

    Examples
    --------
    >>> t = ObjectTable(["a"], ["Building"], np.zeros(1, np.int64), [None], np.zeros(1, np.int64),
    ...                 np.full(1, 2), np.arange(1), b"", np.zeros(2, np.int64))
    >>> one = Texts.table([b"[[[[0,1,2]]]]"], np.zeros(1, np.int64))
    >>> cols = object_columns(t, lod_texts(t, None, np.zeros(1, bool)), one, one, None)
    >>> _core.concat_rows(1, cols)[0]
    b'{"type":"Building","geometry":[{"type":"Solid","lod":"1","boundaries":[[[[0,1,2]]]]}]}'
    """
    types = Texts.table([_orjson_dumps(x) for x in table.type_names], table.type_code)
    has_attr = np.where(table.attr_off[1:] > table.attr_off[:-1], 0, -1)
    cols: list[Column] = [
        (b'{"type":', None, None),
        _col(types),
        (b',"attributes":', None, has_attr),
        (table.attr_blob, table.attr_off, None),
        (b',"geometry":[{"type":"Solid","lod":', None, None),
        _col(lods),
        (b',"boundaries":', None, None),
        _col(boundaries),
    ]
    if values is not None:
        sem = np.where(surfaces.codes >= 0, 0, -1)
        cols += [
            (b',"semantics":{"surfaces":', None, sem),
            _col(surfaces),
            (b',"values":', None, sem),
            (values.blob, values.offsets, np.where(sem == 0, values.codes, -1)),
            (b"}", None, sem),
        ]
    cols.append((b"}]}", None, None))
    return cols


def city_objects_text(ids: Texts, body: list[Column], rows: NDArray[np.int64]) -> bytes:
    """The ``CityObjects`` JSON object of the objects ``rows`` (in that order):
    ``{id:object,...}``, ``body`` the columns of :func:`object_columns`.

    Examples
    --------
    >>> city_objects_text(id_texts(["a", "b"]), [(b"{}", None, None)], np.array([1]))
    b'{"b":{}}'
    """
    n = len(ids.codes)
    if not len(rows):
        return b"{}"
    sep = np.ones(n, dtype=np.int64)  # "{" before the first row, "," before the others
    sep[rows[0]] = 0
    close = np.full(n, -1, dtype=np.int64)  # "}" after the last
    close[rows[-1]] = 0
    cols = [(b"{,", np.array([0, 1, 2]), sep), _col(ids), (b":", None, None), *body,
            (b"}", None, close)]  # fmt: skip
    blob, _off = _core.concat_rows(n, cols, np.asarray(rows, dtype=np.int64))
    return blob  # type: ignore[no-any-return]


def feature_lines(
    ids: Texts, body: list[Column], vertices: Texts, rows: NDArray[np.int64], tail: bytes
) -> bytes:
    """CityJSONSeq lines of the objects ``rows``, one ``CityJSONFeature`` each (its id,
    its object, its ``vertices`` text, then ``tail`` closing the line).

    Examples
    --------
    >>> v = Texts.table([b"[]"], np.zeros(1, np.int64))
    >>> feature_lines(id_texts(["a"]), [(b"{}", None, None)], v, np.array([0]), b"}\\n")
    b'{"type":"CityJSONFeature","id":"a","CityObjects":{"a":{}},"vertices":[]}\\n'
    """
    n = len(ids.codes)
    cols = [
        (b'{"type":"CityJSONFeature","id":', None, None),
        _col(ids),
        (b',"CityObjects":{', None, None),
        _col(ids),
        (b":", None, None),
        *body,
        (b'},"vertices":', None, None),
        _col(vertices),
        (tail, None, None),
    ]
    blob, _off = _core.concat_rows(n, cols, np.asarray(rows, dtype=np.int64))
    return blob  # type: ignore[no-any-return]
