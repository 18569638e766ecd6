"""Label values as codes: the most recent value of a key per shape, factorized.

A recipe that decides something per distinct value (a material per building type) reads
each shape's value as a code into a short list of distinct values, straight from the
label columns (the codes of a :class:`~pgcad.labels.columns.CodedColumn`, one code for a
constant column), and decides once per distinct value instead of once per shape.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad.labels.columns import ArrayColumn, CodedColumn, ConstColumn
from pgcad.labels.store import LabelStore
from pgcad.labels.values import LabelValue, value_kind

__all__ = ["latest_codes", "values_codes"]

#: A coded column with more categories than this is looked at through the codes its
#: rows use (a tag like ``Id`` has one category a row of the whole import).
_FEW_CATEGORIES = 64


def latest_codes(
    parts: Sequence[tuple[Any, NDArray[np.int64], NDArray[np.int64]]], n: int, key: str
) -> tuple[NDArray[np.int64], list[LabelValue]]:
    """The values of ``key`` per shape from where they live (``parts``: what
    :meth:`pgcad.labels.LabelStore.latest` returns for ``key``; ``n`` shapes), as codes.

    Returns
    -------
    codes : (n,) int64
        Index into ``values`` per shape, -1 where the shape has no value.
    values : list of str, int, float or bool
        The distinct values (values of different kinds stay distinct: ``1`` and ``True``
        are two), in no particular order.

    Examples
    --------
    >>> store = LabelStore()
    >>> _ = store.add_batch(0, range(3), {"Kind": np.array(["a", "b", "a"], dtype=object)})
    >>> store.add_label(0, 1, {"Kind": "a"})
    >>> parts, has = store.latest(np.zeros(4, np.int8), np.arange(4), "Kind")
    >>> codes, values = latest_codes(parts, 4, "Kind")
    >>> codes.tolist(), values
    ([0, 0, 0, -1], ['a', 'b'])
    """
    out = np.full(n, -1, dtype=np.int64)
    index: dict[tuple[str, LabelValue], int] = {}
    values: list[LabelValue] = []
    for b, pos, r in parts:
        col = b.cols[key]
        if isinstance(col, ConstColumn):
            local: NDArray[np.int64] = np.zeros(len(r), dtype=np.int64)
            cats: list[LabelValue] = [col.value]
        elif isinstance(col, ArrayColumn):
            u, inv = np.unique(col.data[r], return_inverse=True)
            local, cats = inv.reshape(-1), u.tolist()
        else:
            assert isinstance(col, CodedColumn)
            local = col.codes[r].astype(np.int64)
            cats = col.cats
            if len(cats) > _FEW_CATEGORIES:
                used, inv = np.unique(local, return_inverse=True)
                local, cats = inv.reshape(-1), [cats[c] for c in used.tolist()]
        remap = np.empty(len(cats), dtype=np.int64)
        for i, v in enumerate(cats):
            k = (value_kind(v), v)
            c = index.get(k)
            if c is None:
                c = index[k] = len(values)
                values.append(v)
            remap[i] = c
        out[pos] = remap[local]
    return out, values


def values_codes(
    store: LabelStore, types: NDArray[np.int8], idx: NDArray[np.int64], keys: Iterable[str]
) -> dict[str, tuple[NDArray[np.int64], list[LabelValue]]]:
    """:func:`latest_codes` of several keys of the shapes ``(types, idx)`` (each ``(n,)``),
    their label batches located once (as :meth:`~pgcad.labels.LabelStore.values_many`).

    The values are those :meth:`~pgcad.labels.LabelStore.values_many` gives, as Python
    values (``values[codes]`` where ``codes >= 0``), without an object array of ``n``.

    Examples
    --------
    >>> store = LabelStore()
    >>> _ = store.add_batch(0, range(3), {"Level": np.array([2, 5, 2]), "Kind": "post"})
    >>> out = values_codes(store, np.zeros(3, np.int8), np.arange(3), ["Level", "Kind"])
    >>> out["Level"][0].tolist(), out["Level"][1], out["Kind"]
    ([0, 1, 0], [2, 5], (array([0, 0, 0]), ['post']))
    """
    found = store.latest_many(types, idx, keys)
    return {k: latest_codes(parts, len(idx), k) for k, (parts, _has) in found.items()}
