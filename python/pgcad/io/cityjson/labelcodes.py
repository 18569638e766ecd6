"""The CityJSON writer's label reads by column: the distinct values of a label key and
each shape's code (:func:`label_codes`), the keys in the order the shapes' label dicts
list them (:func:`label_keys`) and the ``attributes`` JSON text of every shape
(:func:`attribute_texts`), without a Python step per shape for constant and
categorical columns.
"""

from __future__ import annotations

import importlib
import itertools
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad.io.cityjson.common import json_safe
from pgcad.labels.columns import ArrayColumn, CodedColumn, ConstColumn
from pgcad.shapelist import ShapeList

_orjson_dumps: Any = importlib.import_module("orjson").dumps


def _categories(values: NDArray[Any]) -> tuple[list[Any], NDArray[np.int64]]:
    """Distinct values of a label column (None for absent, also NaN) and each row's code.

    Values of different types stay distinct (``1``, ``1.0`` and ``True`` are three).

    Examples
    --------
    >>> cats, codes = _categories(np.array(["a", None, 1, True, "a"], dtype=object))
    >>> cats, codes.tolist()
    (['a', None, 1, True], [0, 1, 2, 3, 0])
    """
    v = np.asarray(values)
    if v.dtype.kind == "f":
        ok = ~np.isnan(v)
        u, inv = np.unique(v[ok], return_inverse=True)
        codes = np.full(len(v), len(u), dtype=np.int64)
        codes[ok] = inv.reshape(-1)
        return [*u.tolist(), None], codes
    if v.dtype.kind == "b":
        return [False, True], v.astype(np.int64)
    if v.dtype.kind in "iu":
        u, inv = np.unique(v, return_inverse=True)
        return u.tolist(), inv.reshape(-1).astype(np.int64)
    # Object columns: hashable values factorized with a dict keyed by (type, value).
    seen: dict[Any, int] = {}
    cats: list[Any] = []
    codes = np.empty(len(v), dtype=np.int64)
    for i, x in enumerate(v.tolist()):
        if x is None or (isinstance(x, float) and x != x):
            x = None
        try:
            k = (type(x), x)
            c = seen.get(k)
        except TypeError:  # unhashable: by its text
            k = (type(x), repr(x))
            c = seen.get(k)
        if c is None:
            c = seen[k] = len(cats)
            cats.append(x)
        codes[i] = c
    return cats, codes


def label_codes(shapes: ShapeList, key: str) -> tuple[list[Any], NDArray[np.int64]]:
    """The most recent value of ``key`` of every shape as codes: the distinct values
    (the last one ``None``, for absent; values of different types stay distinct) and
    each shape's index into them ``(n,)``. The values are those of
    ``shapes.label_values(key)`` (NaN absent); constant and categorical columns cost a
    few array operations per label batch.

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
    index: dict[tuple[type, Any], int] = {}
    cats: list[Any] = []
    tables: dict[int, tuple[list[Any], NDArray[np.int64]]] = {}

    def code(x: Any) -> int:
        if isinstance(x, np.generic):
            x = x.item()
        if x is None or (isinstance(x, float) and x != x):
            return -1
        try:
            k = (type(x), x)
            c = index.get(k)
        except TypeError:
            k = (type(x), repr(x))
            c = index.get(k)
        if c is None:
            c = index[k] = len(cats)
            cats.append(x)
        return c

    def codes_for(values: list[Any]) -> list[int]:
        """:func:`code` of many values (the common types without a call)."""
        out = []
        for x in values:
            t = type(x)
            if t is str or t is int or t is bool:
                c = index.get((t, x))
                if c is None:
                    c = index[t, x] = len(cats)
                    cats.append(x)
                out.append(c)
            else:
                out.append(code(x))
        return out

    def row_codes(col: Any, rows: NDArray[np.int64]) -> NDArray[np.int64] | int:
        """Codes of ``col`` at ``rows`` (-1: absent; one int for a constant)."""
        if isinstance(col, ConstColumn):
            return code(col.value)
        if isinstance(col, CodedColumn):
            # columns taken from one batch (copied shapes) share their category list
            hit = tables.get(id(col.cats))
            if hit is None or hit[0] is not col.cats:
                table = np.array([*codes_for(col.cats), -1], dtype=np.int64)
                hit = tables[id(col.cats)] = (col.cats, table)
            return hit[1][col.codes[rows]]  # type: ignore[no-any-return]
        if isinstance(col, ArrayColumn):
            sub_cats, sub = _categories(col.data[rows])
            if col.mask is not None:
                sub = np.where(col.mask[rows], sub, len(sub_cats))
        else:
            sub_cats, sub = _categories(col.values(rows))
        table = np.array([*codes_for(sub_cats), -1], dtype=np.int64)
        return table[sub]  # type: ignore[no-any-return]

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


def label_keys(shapes: ShapeList) -> list[str]:
    """The label keys of the batches holding any of ``shapes``, in the order
    :meth:`pgcad.labels.store.LabelStore.entries_of` lists them (the order of the keys
    in every shape's label dict, see :func:`pgcad.io.cityjson.objects.shape_labels`).

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
    >>> b.add_label(Level=2); a.add_label(Kind="post", Level=1)
    >>> label_keys(pgcad.ShapeList([a]))
    ['Kind', 'Level']
    """
    store = shapes.model.labels
    types, idx = shapes.types, shapes.indices
    keys: dict[str, None] = {}
    for t in np.unique(types).tolist():
        sub = idx[types == t]
        bound = int(sub.max()) + 1 if len(sub) else 0
        mark = np.zeros(bound, dtype=bool)
        mark[sub] = True
        for b in store.of_type(int(t)):
            if b.n == 0 or not b.cols:
                continue
            o = b.owners
            if isinstance(o, range):
                hit = bool(mark[o.start : min(o.stop, bound)].any())
            else:
                own = np.asarray(o)
                hit = bool(mark[own[own < bound]].any())
            if hit:
                keys.update(dict.fromkeys(b.cols))
    return list(keys)


def attribute_texts(shapes: ShapeList, keys: list[str]) -> list[bytes]:
    """Per shape, the JSON object of its most recent values of ``keys`` (in that order;
    values that JSON cannot hold are left out) as orjson writes the dict, or ``b""``
    when it has none: :func:`attribute_blob` as a list.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
    >>> a.add_label(Kind="post", Height=2.0); b.add_label(Height=float("inf"))
    >>> attribute_texts(pgcad.ShapeList([a, b]), ["Kind", "Height"])
    [b'{"Kind":"post","Height":2.0}', b'']
    """
    blob, off = attribute_blob(shapes, keys)
    o = off.tolist()
    return [blob[a:b] for a, b in itertools.pairwise(o)]


def attribute_blob(shapes: ShapeList, keys: list[str]) -> tuple[bytes, NDArray[np.int64]]:
    """:func:`attribute_texts` in one buffer: the shapes' texts one after the other
    and their CSR offsets ``(n + 1,)``.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
    >>> b.add_label(Level=2)
    >>> blob, off = attribute_blob(pgcad.ShapeList([a, b]), ["Level"])
    >>> blob, off.tolist()
    (b'{"Level":2}', [0, 0, 11])
    """
    n = len(shapes)
    if not keys:
        return b"", np.zeros(n + 1, dtype=np.int64)
    codes = np.full((len(keys), n), -1, dtype=np.int64)
    blobs: list[bytes] = []
    starts: list[NDArray[np.int64]] = []
    n_pieces, n_bytes = 0, 0
    for j, k in enumerate(keys):
        cats, c = label_codes(shapes, k)
        safe = [x if type(x) in (str, int, bool) else json_safe(x) for x in cats]
        ok = np.array([v is not None for v in safe], dtype=bool)
        vals = [v for v in safe if v is not None]
        # the members '"key":value' of the distinct values, each value's text as
        # orjson writes it (one call for all of them)
        items, ioff = _core.json_array_items(_orjson_dumps(vals))
        head = _orjson_dumps(k) + b":"
        blob, off = _core.concat_rows(len(vals), [(head, None, None), (items, ioff, None)])
        table = np.full(len(cats), -1, dtype=np.int64)
        table[ok] = n_pieces + np.arange(len(vals))
        codes[j] = table[c]
        blobs.append(blob)
        starts.append(off[:-1] + n_bytes)
        n_pieces, n_bytes = n_pieces + len(vals), n_bytes + len(blob)
    offsets = np.concatenate([*starts, [n_bytes]]).astype(np.int64)
    return _core.json_objects_csr(  # type: ignore[no-any-return]
        codes.reshape(-1), len(keys), b"".join(blobs), offsets
    )
