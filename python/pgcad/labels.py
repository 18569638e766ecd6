"""Semantic labels: key-value sets attached to shapes, stored column-wise.

A label is a read-only mapping of ``str`` to ``str``, ``int``, ``float`` or ``bool``.
Every shape carries a sequence of labels (oldest first). Operations label the
shapes they create in bulk: one :class:`LabelBatch` per operation and shape
type holds the owners (often just an index range) and one column per key, so
a million labelled edges cost a few arrays, not a million dicts.
"""

from __future__ import annotations

import itertools
import json
import math
import operator
import re
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from typing import Any, TypeAlias

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import csr_gather, factorize_strings

__all__ = [
    "LabelColumn",
    "Label",
    "LabelBatch",
    "LabelEntries",
    "LabelStore",
    "LabelValue",
    "Labels",
    "ShapeLabelEntries",
    "array_column",
    "const_column",
    "json_strings",
    "json_tokens",
    "normalize_value",
    "sparse_columns",
    "take_columns",
]

LabelValue: TypeAlias = str | int | float | bool


def normalize_value(value: Any, key: str = "?") -> LabelValue:
    """Turn numpy scalars into Python ones and reject unsupported types.

    Examples
    --------
    >>> normalize_value(np.int32(3))
    3
    >>> normalize_value([1], "Key")
    Traceback (most recent call last):
    ...
    TypeError: label value of 'Key' must be str, int, float or bool, not list
    """
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bool | int | float | str):
        return value
    raise TypeError(
        f"label value of {key!r} must be str, int, float or bool, not {type(value).__name__}"
    )


def _kind(value: LabelValue) -> str:
    if isinstance(value, bool):
        return "b"
    if isinstance(value, str):
        return "s"
    return "n"


# ----------------------------------------------------------------------------- JSON text
_NEEDS_ESCAPE = re.compile(r'["\\\x00-\x1f\x7f\u2028\u2029]')


def json_strings(values: list[str]) -> list[str]:
    """JSON string literals of many strings (fast path when nothing needs escaping).

    Examples
    --------
    >>> json_strings(["a", 'say "hi"'])
    ['"a"', '"say \\\\"hi\\\\""']
    """
    if not _NEEDS_ESCAPE.search("".join(values)):
        return ['"' + v + '"' for v in values]
    return [json.dumps(v, ensure_ascii=False) for v in values]


def json_tokens(values: list[Any]) -> list[str | None]:
    """JSON tokens of label values (None stays None; non-finite floats become null).

    Examples
    --------
    >>> json_tokens(["a", 2, 0.5, True, float("nan"), None])
    ['"a"', '2', '0.5', 'true', 'null', None]
    """
    kinds = set(map(type, values))
    if kinds == {str}:
        return json_strings(values)  # type: ignore[return-value]
    out: list[str | None] = [None] * len(values)
    strs = [i for i, v in enumerate(values) if isinstance(v, str)]
    if strs:
        for i, t in zip(strs, json_strings([values[i] for i in strs]), strict=True):
            out[i] = t
    for i, v in enumerate(values):
        if out[i] is not None or v is None:
            continue
        if isinstance(v, bool):
            out[i] = "true" if v else "false"
        elif isinstance(v, float):
            out[i] = repr(v) if math.isfinite(v) else "null"
        else:
            out[i] = str(v)
    return out


def _float_tokens(data: NDArray[np.floating]) -> list[str]:
    """JSON tokens of floats (shortest repr, non-finite as null), one C-level dump."""
    if not len(data):
        return []
    txt = json.dumps(data.tolist(), allow_nan=True)[1:-1]
    return ["null" if t in ("NaN", "Infinity", "-Infinity") else t for t in txt.split(", ")]


# ----------------------------------------------------------------------------- columns
class _Const:
    """One value for every row."""

    __slots__ = ("value",)

    def __init__(self, value: LabelValue) -> None:
        self.value = value

    def present(self, rows: NDArray | slice) -> NDArray[np.bool_] | bool:
        return True

    def eq(self, value: LabelValue) -> bool:
        return _kind(value) == _kind(self.value) and value == self.value

    def take(self, rows: NDArray) -> _Const:
        return self

    def values(self, rows: NDArray) -> NDArray:
        out = np.empty(len(rows), dtype=object)
        out[:] = [self.value] * len(rows)
        return out

    def get(self, row: int) -> LabelValue | None:
        return self.value


class _Array:
    """Numeric or boolean values, one per row, with an optional presence mask."""

    __slots__ = ("data", "mask")

    def __init__(self, data: NDArray, mask: NDArray[np.bool_] | None = None) -> None:
        self.data = data
        self.mask = mask

    def present(self, rows: NDArray | slice) -> NDArray[np.bool_] | bool:
        return True if self.mask is None else self.mask[rows]

    def eq(self, value: LabelValue) -> NDArray[np.bool_] | bool:
        is_bool = self.data.dtype == np.bool_
        if _kind(value) != ("b" if is_bool else "n"):
            return False
        hit = self.data == value
        return hit if self.mask is None else hit & self.mask

    def take(self, rows: NDArray) -> _Array:
        return _Array(self.data[rows], None if self.mask is None else self.mask[rows])

    def values(self, rows: NDArray) -> NDArray:
        out = self.data[rows].astype(object)
        if self.mask is not None:
            out[~self.mask[rows]] = None
        return out

    def get(self, row: int) -> LabelValue | None:
        if self.mask is not None and not self.mask[row]:
            return None
        return self.data[row].item()


class _Coded:
    """Categorical values (strings or mixed): int32 codes into a list; -1 is absent."""

    __slots__ = ("_index", "_kinds", "cats", "codes")

    def __init__(
        self,
        codes: NDArray[np.int32],
        cats: list[LabelValue],
        index: dict[tuple[str, LabelValue], int] | None = None,
    ) -> None:
        self.codes = codes
        self.cats = cats
        self._index = index
        self._kinds: frozenset[str] | None = None

    @property
    def kinds(self) -> frozenset[str]:
        """The kinds of value among the categories (``"s"``, ``"n"``, ``"b"``), cached."""
        if self._kinds is None:
            types = set(map(type, self.cats))  # C-level: fast over many categories
            self._kinds = frozenset(
                "b" if t is bool else "s" if issubclass(t, str) else "n" for t in types
            )
        return self._kinds

    @property
    def index(self) -> dict[tuple[str, LabelValue], int]:
        """Category -> code (built on first use, shared by columns taken from this one)."""
        if self._index is None:
            self._index = {(_kind(c), c): i for i, c in enumerate(self.cats)}
        return self._index

    @classmethod
    def from_values(cls, values: Sequence[LabelValue | None]) -> _Coded:
        if len(values) > 64 and set(map(type, values)) <= {str, type(None)}:
            return cls._from_strings(values)  # type: ignore[arg-type]
        index: dict[tuple[str, LabelValue], int] = {}
        cats: list[LabelValue] = []
        codes = np.empty(len(values), dtype=np.int32)
        for i, v in enumerate(values):
            if v is None:
                codes[i] = -1
                continue
            k = (_kind(v), v)
            c = index.get(k)
            if c is None:
                c = index[k] = len(cats)
                cats.append(v)
            codes[i] = c
        return cls(codes, cats, index)

    @classmethod
    def _from_strings(cls, values: Sequence[str | None]) -> _Coded:
        """Strings (and None): codes numbered by first appearance (a dict lookup per
        value is much faster than sorting the strings)."""
        codes, distinct = factorize_strings(values)
        cats: list[LabelValue] = list(distinct)
        out = cls(codes.astype(np.int32), cats)
        out._kinds = frozenset("s") if cats else frozenset()
        return out

    def present(self, rows: NDArray | slice) -> NDArray[np.bool_] | bool:
        return self.codes[rows] >= 0

    def eq(self, value: LabelValue) -> NDArray[np.bool_] | bool:
        c = self.index.get((_kind(value), value))
        return False if c is None else self.codes == c

    def take(self, rows: NDArray) -> _Coded:
        out = _Coded(self.codes[rows], self.cats, self.index)
        out._kinds = self.kinds  # computed once, shared by every column taken from this one
        return out

    def values(self, rows: NDArray) -> NDArray:
        cats = np.empty(len(self.cats) + 1, dtype=object)
        cats[:-1] = self.cats
        cats[-1] = None
        return cats[self.codes[rows]]

    def get(self, row: int) -> LabelValue | None:
        c = int(self.codes[row])
        return None if c < 0 else self.cats[c]


_Col: TypeAlias = _Const | _Array | _Coded


def _column_from_values(values: Sequence[LabelValue | None]) -> _Col:
    """Choose the tightest column for a list of values (``None`` = absent)."""
    present = [v for v in values if v is not None]
    if not present:
        return _Coded(np.full(len(values), -1, dtype=np.int32), [])
    kinds = {_kind(v) for v in present}
    mask = None if len(present) == len(values) else np.array([v is not None for v in values])
    if kinds == {"b"}:
        data = np.array([bool(v) if v is not None else False for v in values])
        return _Array(data, mask)
    if kinds == {"n"}:
        all_int = all(isinstance(v, int) for v in present)
        fill = 0 if all_int else np.nan
        data = np.array(
            [v if v is not None else fill for v in values],
            dtype=np.int64 if all_int else np.float64,
        )
        return _Array(data, mask)
    return _Coded.from_values(values)


def _narrow_int(values: NDArray[np.integer]) -> NDArray[np.integer]:
    """The smallest signed integer dtype that holds the values (labels are read as Python ints)."""
    lo, hi = int(values.min()), int(values.max())
    for dt in (np.int8, np.int16, np.int32):
        info = np.iinfo(dt)
        if info.min <= lo and hi <= info.max:
            return values.astype(dt)
    return values.astype(np.int64)


def _column_from_array(values: Any, n: int) -> _Col:
    """A column from a user value: a scalar (constant) or an array of ``n`` values."""
    if isinstance(values, np.ndarray):
        if values.shape != (n,):
            raise ValueError(f"label column has shape {values.shape}, expected ({n},)")
        if values.dtype.kind in "biuf":
            if n and (values == values[0]).all():
                return _Const(normalize_value(values[0]))  # one value: no column needed
            if values.dtype.kind in "iu":
                return _Array(_narrow_int(values))
            return _Array(values)
        vals = values.tolist()
        if set(map(type, vals)) <= {str, type(None)}:
            return _Coded.from_values(vals)  # already label values: no per-value check
        return _Coded.from_values([normalize_value(v) for v in vals])
    return _Const(normalize_value(values))


LabelColumn: TypeAlias = _Col
"""A label column: one value per row (constant, numeric array or categorical codes)."""


def const_column(value: Any) -> LabelColumn:
    """A column with one value for every row."""
    return _Const(normalize_value(value))


def array_column(values: NDArray[Any], present: NDArray[np.bool_] | None = None) -> LabelColumn:
    """A label column from one value per shape; ``None``/NaN/NaT (and rows where
    ``present`` is false) are absent.

    Examples
    --------
    >>> c = array_column(np.array([1.5, np.nan]))
    >>> c.get(0), c.get(1)
    (1.5, None)
    """
    v = np.asarray(values)
    if present is not None:
        present = np.asarray(present, dtype=bool)
        if v.dtype.kind in "biuf":
            col = array_column(v)
            if isinstance(col, _Array):
                mask = present if col.mask is None else (col.mask & present)
                return _Array(col.data, None if mask.all() else mask)
        v = v.astype(object)
        v[~present] = None
    if v.dtype == np.bool_:
        return _Array(v.copy())
    if v.dtype.kind in "iu":
        return _Array(v.astype(np.int64))
    if v.dtype.kind == "f":
        ok = np.isfinite(v)
        return _Array(v.astype(np.float64), None if ok.all() else ok)
    if v.dtype.kind == "M":
        ok = ~np.isnat(v)
        s = np.datetime_as_string(v).astype(object)
        s[~ok] = None
        return _Coded.from_values(list(s))
    out: list[Any] = []
    for x in v.tolist():
        if x is None or (isinstance(x, float) and not np.isfinite(x)):
            out.append(None)
        elif isinstance(x, bool | int | float | str):
            out.append(x)
        elif isinstance(x, bytes):
            out.append(x.decode("utf-8", "replace"))
        else:
            out.append(str(x))
    return _Coded.from_values(out)


def sparse_columns(rows: Sequence[Mapping[str, Any]]) -> dict[str, LabelColumn]:
    """Label columns from one mapping per shape (keys may differ; O(total entries)).

    All-string keys (OSM tags) become categorical codes directly; other keys get the
    tightest column (integer, float, bool or categorical).

    Examples
    --------
    >>> cols = sparse_columns([{"a": "x", "n": 1}, {"a": "y"}])
    >>> cols["a"].get(1), cols["n"].get(0), cols["n"].get(1)
    ('y', 1, None)
    """
    n = len(rows)
    if n > 64:
        shapes = set(map(tuple, rows))
        if len(shapes) == 1:
            # every row has the same keys (in the same order): columns at C speed
            keys = next(iter(shapes))
            if not keys:
                return {}
            got = map(operator.itemgetter(*keys), rows) if len(keys) > 1 else None
            columns = (
                list(zip(*got, strict=True)) if got is not None else [[r[keys[0]] for r in rows]]
            )
            out: dict[str, LabelColumn] = {}
            for k, col in zip(keys, columns, strict=True):
                if set(map(type, col)) == {str}:
                    out[k] = _Coded._from_strings(col)
                else:
                    out[k] = _column_from_values(
                        [None if x is None else normalize_value(x, k) for x in col]
                    )
            return out
    where: dict[str, tuple[list[int], list[Any]]] = {}
    for i, r in enumerate(rows):
        for k, v in r.items():
            e = where.get(k)
            if e is None:
                e = where[k] = ([], [])
            e[0].append(i)
            e[1].append(v)
    cols: dict[str, LabelColumn] = {}
    for k, (idx, vals) in where.items():
        if all(type(x) is str for x in vals):
            index: dict[str, int] = {}
            sub = np.array([index.setdefault(x, len(index)) for x in vals], dtype=np.int32)
            cats: list[Any] = list(index)
        else:
            full: list[LabelValue | None] = [None] * n
            for i, x in zip(idx, vals, strict=True):
                full[i] = None if x is None else normalize_value(x, k)
            cols[k] = _column_from_values(full)
            continue
        if len(idx) == n:
            codes = sub
        else:
            codes = np.full(n, -1, dtype=np.int32)
            codes[np.asarray(idx, dtype=np.int64)] = sub
        cols[k] = _Coded(codes, cats)
    return cols


def take_columns(
    columns: Mapping[str, LabelColumn], rows: NDArray[np.int64]
) -> dict[str, LabelColumn]:
    """The columns' values at ``rows`` (one row per new shape)."""
    return {k: c.take(rows) for k, c in columns.items()}


# ----------------------------------------------------------------------------- batches
class _TakenColumns(Mapping[str, "_Col"]):
    """The columns of a copied batch: rows of the original's columns, each column taken
    on first access (then kept)."""

    __slots__ = ("_done", "_rows", "_src")

    def __init__(self, src: Mapping[str, _Col], rows: NDArray[np.int64]) -> None:
        self._src = src
        self._rows = rows
        self._done: dict[str, _Col] = {}

    def __getitem__(self, key: str) -> _Col:
        c = self._done.get(key)
        if c is None:
            c = self._done[key] = self._src[key].take(self._rows)
        return c

    def __contains__(self, key: object) -> bool:
        return key in self._src

    def __iter__(self) -> Iterator[str]:
        return iter(self._src)

    def __len__(self) -> int:
        return len(self._src)


class LabelBatch:
    """Labels of one shape type added together: owners plus one column per key.

    ``owners`` is either a ``range`` (the common case for shapes an operation
    just created) or an int64 array. Rows are in creation order. When
    ``unique`` is true no owner appears twice and an array of owners is sorted.
    """

    __slots__ = (
        "_entries",
        "cols",
        "n",
        "owners",
        "root",
        "root_rows",
        "seq",
        "shape_type",
        "unique",
    )

    def __init__(
        self,
        shape_type: int,
        owners: range | NDArray[np.int64],
        cols: Mapping[str, _Col],
        seq: int | NDArray[np.int64],
        unique: bool = True,
    ) -> None:
        self.shape_type = shape_type
        self.owners = owners
        self.cols = cols
        self.n = len(owners)
        self.seq = seq
        self.unique = unique
        #: The batch whose rows this one copies (None: its own data), and which rows.
        self.root: LabelBatch | None = None
        self.root_rows: NDArray[np.int64] | None = None
        self._entries: LabelEntries | None = None

    # -- lookups ---------------------------------------------------------------
    def owner_array(self) -> NDArray[np.int64]:
        if isinstance(self.owners, range):
            return np.arange(self.owners.start, self.owners.stop, dtype=np.int64)
        return self.owners

    def rows_of(self, index: int) -> NDArray[np.int64]:
        """Rows owned by one shape, in creation order."""
        o = self.owners
        if isinstance(o, range):
            return np.array([index - o.start]) if o.start <= index < o.stop else _EMPTY
        if self.unique:
            p = int(np.searchsorted(o, index))
            return np.array([p]) if p < len(o) and o[p] == index else _EMPTY
        return np.flatnonzero(o == index)

    def locate(
        self, idx: NDArray[np.int64], rowmask: NDArray[np.bool_] | bool = True
    ) -> NDArray[np.int64]:
        """For each shape index, the last row among ``rowmask`` that it owns, or -1."""
        o = self.owners
        out = np.full(len(idx), -1, dtype=np.int64)
        if isinstance(o, range) and (rowmask is True or self.n == 0):
            hit = (idx >= o.start) & (idx < o.stop)
            out[hit] = idx[hit] - o.start
            return out
        if rowmask is False:
            return out
        if isinstance(rowmask, np.ndarray):
            cand = np.flatnonzero(rowmask)
        else:
            cand = np.arange(self.n, dtype=np.int64)
        if len(cand) == 0:
            return out
        owners = self.owner_array()[cand]
        if not self.unique:
            rev_owners = owners[::-1]
            owners, first = np.unique(rev_owners, return_index=True)
            cand = cand[::-1][first]
        if len(idx) > 1024 and len(owners):
            lo, hi = int(owners[0]), int(owners[-1])
            if hi - lo < 4 * (len(idx) + len(owners)):
                # dense: a lookup table over the owners' span beats a binary search per query
                table = np.full(hi - lo + 1, -1, dtype=np.int64)
                table[owners - lo] = cand
                inside = (idx >= lo) & (idx <= hi)
                out[inside] = table[idx[inside] - lo]
                return out
        pos = np.searchsorted(owners, idx)
        pos[pos >= len(owners)] = 0
        hit = owners[pos] == idx
        out[hit] = cand[pos[hit]]
        return out

    def match_mask(self, pairs: Mapping[str, LabelValue]) -> NDArray[np.bool_] | bool:
        """Rows whose label holds every pair (scalar when the answer is the same for all)."""
        mask: NDArray[np.bool_] | bool = True
        for key, value in pairs.items():
            col = self.cols.get(key)
            if col is None:
                return False
            m = col.eq(value)
            if m is False:
                return False
            mask = m if mask is True else (mask & m)
        return mask

    def row_dict(self, row: int) -> dict[str, LabelValue]:
        if self.root is not None:
            return self.root.row_dict(int(self.root_rows[row]))  # type: ignore[index]
        if len(self.cols) > 16:
            # many sparse keys (imported tags): the present ones, from the long form
            e = self.entries()[0]
            a, b = int(e.off[row]), int(e.off[row + 1])
            keys = e.keys
            return {
                keys[j]: v for j, v in zip(e.col[a:b].tolist(), e.val[a:b].tolist(), strict=True)
            }
        out = {}
        for k, c in self.cols.items():
            v = c.get(row)
            if v is not None:
                out[k] = v
        return out

    def row_seq(self, row: int) -> int:
        return int(self.seq if isinstance(self.seq, int) else self.seq[row])

    def take(
        self,
        rows: NDArray[np.int64],
        new_owners: NDArray[np.int64],
        seq: int,
        shape_type: int | None = None,
    ) -> LabelBatch:
        """Copy the given rows onto other owners (labels follow copied shapes)."""
        order = np.argsort(new_owners, kind="stable")
        rows, new_owners = rows[order], new_owners[order]
        unique = bool(len(new_owners) < 2 or np.all(np.diff(new_owners) > 0))
        # Copies refer to the original batch's rows: a column is taken when first read
        # (OSM features carry hundreds of keys; a copy rarely reads more than a few),
        # and what is derived from the rows (entries) is shared.
        if self.root is None:
            root, root_rows = self, rows
        else:
            root, root_rows = self.root, self.root_rows[rows]  # type: ignore[index]
        t = self.shape_type if shape_type is None else shape_type
        out = LabelBatch(t, new_owners, _TakenColumns(root.cols, root_rows), seq, unique)
        out.root, out.root_rows = root, root_rows
        return out

    def hits(self, idx: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Every row owned by the shapes ``idx``: positions in ``idx`` and their rows
        (a shape owning several rows appears once per row, in row order)."""
        if self.unique or isinstance(self.owners, range):
            rows = self.locate(idx)
            hit = np.flatnonzero(rows >= 0)
            return hit, rows[hit]
        owners = self.owner_array()
        o = np.argsort(owners, kind="stable")
        so = owners[o]
        left = np.searchsorted(so, idx, "left")
        cnt = np.searchsorted(so, idx, "right") - left
        pos = np.repeat(np.arange(len(idx), dtype=np.int64), cnt)
        run = np.cumsum(cnt) - cnt
        rows = o[np.arange(int(cnt.sum()), dtype=np.int64) - np.repeat(run - left, cnt)]
        return pos, rows

    def entries(self) -> tuple[LabelEntries, NDArray[np.int64] | None]:
        """The present values of this batch in long form, and the rows of it that this
        batch holds (None: all, in order). Built once per original batch and shared by
        every copy taken from it."""
        if self.root is not None:
            return self.root.entries()[0], self.root_rows
        if self._entries is None:
            self._entries = LabelEntries.of(self)
        return self._entries, None


class LabelEntries:
    """The present values of one label batch in long form, row by row (CSR).

    Attributes
    ----------
    keys : list of str, (k,)
        The batch's keys, in column order.
    off : (n + 1,) int64
        Entries of row ``r`` are ``off[r]:off[r + 1]``, in column order.
    col : (e,) int32
        Column (index into ``keys``) of each entry.
    val : (e,) object
        Its value (str, int, float or bool).
    tok : (e,) object
        Its JSON token.

    Examples
    --------
    >>> b = LabelBatch(0, range(2), {"K": _Const("x"), "N": _Array(np.array([1, 2]),
    ...                np.array([False, True]))}, 0)
    >>> e = LabelEntries.of(b)
    >>> e.off.tolist(), e.col.tolist(), e.val.tolist(), e.tok.tolist()
    ([0, 1, 3], [0, 0, 1], ['x', 'x', 2], ['"x"', '"x"', '2'])
    """

    __slots__ = ("col", "keys", "off", "tok", "val")

    def __init__(
        self,
        keys: list[str],
        off: NDArray[np.int64],
        col: NDArray[np.int32],
        val: NDArray[np.object_],
        tok: NDArray[np.object_],
    ) -> None:
        self.keys, self.off, self.col, self.val, self.tok = keys, off, col, val, tok

    @classmethod
    def of(cls, b: LabelBatch) -> LabelEntries:
        """The entries of a batch (one pass per column, then one stable sort by row)."""
        n = b.n
        rows: list[NDArray[np.int64]] = []
        vals: list[NDArray[np.object_]] = []
        toks: list[NDArray[np.object_]] = []
        for c in b.cols.values():
            if isinstance(c, _Const):
                r = np.arange(n, dtype=np.int64)
                v = np.empty(n, dtype=object)
                v.fill(c.value)
                t = np.empty(n, dtype=object)
                t.fill(json_tokens([c.value])[0])
            elif isinstance(c, _Array):
                r = np.arange(n, dtype=np.int64) if c.mask is None else np.flatnonzero(c.mask)
                data = c.data[r]
                v = np.empty(len(r), dtype=object)
                v[:] = data.tolist()
                t = np.empty(len(r), dtype=object)
                if data.dtype == np.bool_:
                    t[:] = np.where(data, "true", "false").tolist()
                elif data.dtype.kind in "iu":
                    t[:] = list(map(str, data.tolist()))
                else:
                    t[:] = _float_tokens(data)
            elif isinstance(c, _Coded):
                r = np.flatnonzero(c.codes >= 0)
                codes = c.codes[r].astype(np.int64)
                if len(c.cats) > 2 * len(codes) + 16:
                    # many categories (shared with the batch this column was taken from)
                    used, codes = np.unique(codes, return_inverse=True)
                    cats = [c.cats[u] for u in used.tolist()]
                else:
                    cats = c.cats
                cat_v = np.empty(len(cats), dtype=object)
                cat_v[:] = cats
                cat_t = np.empty(len(cats), dtype=object)
                cat_t[:] = json_tokens(list(cats))
                v, t = cat_v[codes.reshape(-1)], cat_t[codes.reshape(-1)]
            else:  # any other column kind: its generic reader
                allv = c.values(np.arange(n, dtype=np.int64))
                r = np.flatnonzero([x is not None for x in allv.tolist()])
                v = allv[r]
                t = np.empty(len(r), dtype=object)
                t[:] = json_tokens(v.tolist())
            rows.append(r)
            vals.append(v)
            toks.append(t)
        if not rows:
            e = np.zeros(0, dtype=object)
            return cls([], np.zeros(n + 1, np.int64), np.zeros(0, np.int32), e, e)
        row = np.concatenate(rows)
        col = np.repeat(np.arange(len(rows), dtype=np.int32), [len(r) for r in rows])
        order = np.argsort(row, kind="stable")
        off = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.bincount(row, minlength=n), out=off[1:])
        return cls(
            list(b.cols),
            off,
            col[order],
            np.concatenate(vals)[order],
            np.concatenate(toks)[order],
        )


class ShapeLabelEntries:
    """Every label value of many shapes in long form, ordered by shape, then label
    (oldest first), then column: what exporters need to write labels in bulk.

    Attributes
    ----------
    n : int
        Number of shapes.
    keys : list of str
        Every key met, in order of first appearance.
    pos : (e,) int64
        Shape (position in the query) of each entry.
    label : (e,) int64
        Label number of each entry (increasing along the order; a label without any
        value has one entry with ``key`` -1).
    key : (e,) int64
        Index into ``keys`` (-1: the placeholder of an empty label).
    val, tok : (e,) object
        Value and JSON token (None for a placeholder).
    """

    __slots__ = ("key", "keys", "label", "n", "pos", "tok", "val")

    def __init__(
        self,
        n: int,
        keys: list[str],
        pos: NDArray[np.int64],
        label: NDArray[np.int64],
        key: NDArray[np.int64],
        val: NDArray[np.object_],
        tok: NDArray[np.object_],
    ) -> None:
        self.n, self.keys, self.pos, self.label = n, keys, pos, label
        self.key, self.val, self.tok = key, val, tok

    def latest(self) -> dict[str, tuple[NDArray[np.int64], NDArray[np.object_]]]:
        """For each key, the shapes that have it and their most recent value.

        Examples
        --------
        >>> import pgcad
        >>> with pgcad.Model() as m:
        ...     a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
        >>> a.add_label(K=1); a.add_label(K=2, J="x"); b.add_label(J="y")
        >>> e = m.labels.entries_of(np.array([0, 0], np.int8), np.array([0, 1]))
        >>> {k: (p.tolist(), v.tolist()) for k, (p, v) in e.latest().items()}
        {'K': ([0], [2]), 'J': ([0, 1], ['x', 'y'])}
        """
        real = np.flatnonzero(self.key >= 0)
        # by (key, shape), latest label last (the entries are ordered by label already)
        order = real[np.lexsort((self.label[real], self.pos[real], self.key[real]))]
        k, p = self.key[order], self.pos[order]
        last = np.r_[(k[1:] != k[:-1]) | (p[1:] != p[:-1]), True] if len(order) else order
        sel = order[last.astype(bool)] if len(order) else order
        ks = self.key[sel]
        bounds = np.searchsorted(ks, np.arange(len(self.keys) + 1))
        out = {}
        for j, key in enumerate(self.keys):
            s = sel[bounds[j] : bounds[j + 1]]
            out[key] = (self.pos[s], self.val[s])
        return out


_EMPTY = np.zeros(0, dtype=np.int64)


class LabelStore:
    """All labels of one model: lists of :class:`LabelBatch` per shape type."""

    def __init__(self) -> None:
        self.batches: dict[int, list[LabelBatch]] = {}
        self._spans: dict[
            int, tuple[int, LabelBatch | None, NDArray[np.int64], NDArray[np.int64]]
        ] = {}
        self._seq = itertools.count()
        self.keys: dict[str, None] = {}

    def next_seq(self) -> int:
        return next(self._seq)

    def add_batch(
        self,
        shape_type: int,
        owners: range | NDArray[np.int64],
        columns: Mapping[str, Any],
    ) -> LabelBatch | None:
        """Label ``owners`` (one label each) with ``columns``: key -> scalar or (n,) array."""
        n = len(owners)
        if n == 0 or not columns:
            return None
        cols: dict[str, _Col] = {}
        if not isinstance(owners, range):
            owners = np.asarray(owners, dtype=np.int64)
            # owners already sorted and unique (the usual case) keep their order
            if not bool(np.all(owners[1:] > owners[:-1])):
                order = np.argsort(owners, kind="stable")
                owners = owners[order]
                keep = np.ones(n, dtype=bool)
                keep[1:] = owners[1:] != owners[:-1]
                for k, v in columns.items():
                    _check_key(k)
                    if isinstance(v, np.ndarray):
                        v = v[order][keep]
                    cols[k] = _column_from_array(v, int(keep.sum()))
                owners = owners[keep]
        if not cols:
            for k, v in columns.items():
                _check_key(k)
                cols[k] = _column_from_array(v, n)
        batch = LabelBatch(shape_type, owners, cols, self.next_seq())
        self._append(batch)
        return batch

    def add_columns(
        self,
        shape_type: int,
        owners: range | NDArray[np.int64],
        columns: Mapping[str, LabelColumn],
    ) -> LabelBatch | None:
        """Label ``owners`` (one label each) with ready-made columns of ``len(owners)`` rows
        (from :func:`array_column`, :func:`sparse_columns`, :func:`const_column`): the
        fastest path for importers. Array owners must be sorted and unique."""
        if len(owners) == 0 or not columns:
            return None
        for k in columns:
            _check_key(k)
        if not isinstance(owners, range):
            owners = np.asarray(owners, dtype=np.int64)
            if len(owners) > 1 and not np.all(np.diff(owners) > 0):
                raise ValueError("add_columns needs sorted, unique owners")
        batch = LabelBatch(int(shape_type), owners, dict(columns), self.next_seq())
        self._append(batch)
        return batch

    def add_rows(
        self,
        shape_type: int,
        owners: NDArray[np.int64],
        rows: Sequence[Mapping[str, Any]],
    ) -> LabelBatch | None:
        """Label each owner with its own mapping (keys may differ between rows)."""
        if len(rows) == 0:
            return None
        keys: set[Any] = set()
        for r in rows:
            if type(r) is not dict and not isinstance(r, Mapping):
                raise TypeError(f"a label must be a mapping, not {type(r).__name__}")
            keys.update(r)
        for k in keys:  # each distinct key once
            _check_key(k)
        cols = sparse_columns(rows)
        owners = np.asarray(owners, dtype=np.int64)
        unique = bool(len(owners) < 2 or np.all(np.diff(owners) > 0))
        batch = LabelBatch(shape_type, owners, cols, self.next_seq(), unique)
        self._append(batch)
        return batch

    def _append(self, batch: LabelBatch) -> None:
        self.batches.setdefault(batch.shape_type, []).append(batch)
        for k in batch.cols:
            self.keys[k] = None

    def of_type(self, shape_type: int) -> list[LabelBatch]:
        return self.batches.get(int(shape_type), [])

    def truncate(self, counts: dict[int, int]) -> None:
        """Forget batches added after a snapshot (rollback of a failed bulk operation)."""
        for t, lst in self.batches.items():
            del lst[counts.get(t, 0) :]
        self._spans.clear()

    def snapshot(self) -> dict[int, int]:
        return {t: len(lst) for t, lst in self.batches.items()}

    # -- per shape --------------------------------------------------------------
    def _span_index(self, shape_type: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Per type, the ``[lo, hi]`` owner span of every batch (cached until batches change),
        so that one shape's labels are found without visiting every batch."""
        batches = self.of_type(shape_type)
        cached = self._spans.get(shape_type)
        if (
            cached is not None
            and cached[0] == len(batches)
            and (not batches or cached[1] is batches[-1])
        ):
            return cached[2], cached[3]
        lo = np.empty(len(batches), dtype=np.int64)
        hi = np.empty(len(batches), dtype=np.int64)
        for k, b in enumerate(batches):
            o = b.owners
            if isinstance(o, range):
                lo[k], hi[k] = o.start, o.stop - 1
            elif len(o) and b.unique:
                lo[k], hi[k] = o[0], o[-1]
            elif len(o):
                lo[k], hi[k] = o.min(), o.max()
            else:
                lo[k], hi[k] = 0, -1
        self._spans[shape_type] = (len(batches), batches[-1] if batches else None, lo, hi)
        return lo, hi

    def labels_of(self, shape_type: int, index: int) -> list[Label]:
        found: list[tuple[int, LabelBatch, int]] = []
        batches = self.of_type(shape_type)
        lo, hi = self._span_index(shape_type)
        for k in np.flatnonzero((lo <= index) & (hi >= index)).tolist():
            b = batches[k]
            for r in b.rows_of(index):
                found.append((b.row_seq(int(r)), b, int(r)))
        found.sort(key=lambda t: t[0])
        return [Label(b.row_dict(r)) for _, b, r in found]

    # -- vectorized -------------------------------------------------------------
    def match(
        self, types: NDArray[np.int8], idx: NDArray[np.int64], pairs: Mapping[str, LabelValue]
    ) -> NDArray[np.bool_]:
        """For each shape, whether one of its labels holds every pair."""
        pairs = {k: normalize_value(v, k) for k, v in pairs.items()}
        out = np.zeros(len(idx), dtype=bool)
        for t in np.unique(types):
            sel = np.flatnonzero(types == t)
            sub = idx[sel]
            batches = [(b, b.match_mask(pairs) if pairs else True) for b in self.of_type(int(t))]
            batches = [(b, rm) for b, rm in batches if rm is not False]
            if not batches:
                continue
            bound = int(sub.max()) + 1
            if len(sub) * 16 >= bound:
                # Dense query: mark matching owners once, then gather (O(arena + n)).
                marks = np.zeros(bound, dtype=bool)
                for b, rm in batches:
                    _mark(marks, b, rm)
                out[sel] = marks[sub]
            else:
                hit = np.zeros(len(sel), dtype=bool)
                for b, rm in batches:
                    hit |= b.locate(sub, rm) >= 0
                out[sel] = hit
        return out

    def latest(
        self, types: NDArray[np.int8], idx: NDArray[np.int64], key: str
    ) -> tuple[list[tuple[LabelBatch, NDArray[np.int64], NDArray[np.int64]]], NDArray[np.bool_]]:
        """Where each shape's most recent value of ``key`` lives.

        Returns a list of ``(batch, positions, rows)``: the shapes at ``positions``
        take their value from ``rows`` of ``batch`` (later batches win); and a mask of
        the shapes that have the key at all.
        """
        return self.latest_many(types, idx, [key])[key]

    def latest_many(
        self, types: NDArray[np.int8], idx: NDArray[np.int64], keys: Iterable[str]
    ) -> dict[
        str,
        tuple[list[tuple[LabelBatch, NDArray[np.int64], NDArray[np.int64]]], NDArray[np.bool_]],
    ]:
        """:meth:`latest` of several keys at once: each batch locates its rows once."""
        keys = list(dict.fromkeys(keys))
        want = set(keys)
        winner = {k: np.full(len(idx), -1, dtype=np.int64) for k in keys}
        found: dict[str, list[tuple[LabelBatch, NDArray[np.int64], NDArray[np.int64]]]] = {
            k: [] for k in keys
        }
        for t in np.unique(types):
            sel = np.flatnonzero(types == t)
            sub = idx[sel]
            for b in self.of_type(int(t)):
                ks = [k for k in b.cols if k in want]
                if not ks:
                    continue
                # a shape owns at most one row of a unique batch: locate it once
                once = b.unique or isinstance(b.owners, range)
                base = b.locate(sub) if once else None
                for k in ks:
                    pm = b.cols[k].present(slice(None))
                    if base is not None:
                        rows = base
                        hit = rows >= 0
                        if isinstance(pm, np.ndarray):
                            hit &= pm[np.where(hit, rows, 0)]
                    else:
                        rows = b.locate(sub, pm if isinstance(pm, np.ndarray) else True)
                        hit = rows >= 0
                    if not hit.any():
                        continue
                    pos = sel[hit]
                    r = rows[hit]
                    s = np.full(len(r), b.seq) if isinstance(b.seq, int) else b.seq[r]
                    w = winner[k]
                    newer = s > w[pos]
                    w[pos[newer]] = s[newer]
                    found[k].append((b, pos[newer], r[newer]))
        out = {}
        for k in keys:
            # Keep only the final winner of every position.
            final = []
            w = winner[k]
            for b, pos, r in found[k]:
                s = np.full(len(r), b.seq) if isinstance(b.seq, int) else b.seq[r]
                keep = w[pos] == s
                if keep.any():
                    final.append((b, pos[keep], r[keep]))
            out[k] = (final, w >= 0)
        return out

    def entries_of(self, types: NDArray[np.int8], idx: NDArray[np.int64]) -> ShapeLabelEntries:
        """Every label value of many shapes in long form (see :class:`ShapeLabelEntries`):
        one gather per batch from its cached :class:`LabelEntries`, then one sort.

        Examples
        --------
        >>> import pgcad
        >>> with pgcad.Model() as m:
        ...     a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
        >>> a.add_label(Kind="post"); b.add_label(Kind="rail"); a.add_label(Level=2)
        >>> e = m.labels.entries_of(np.array([0, 0], np.int8), np.array([0, 1]))
        >>> e.keys, e.pos.tolist(), e.key.tolist(), e.val.tolist()
        (['Kind', 'Level'], [0, 0, 1], [0, 1, 0], ['post', 2, 'rail'])
        """
        types = np.asarray(types)
        idx = np.asarray(idx, dtype=np.int64)
        keymap: dict[str, int] = {}
        pos_p: list[NDArray[np.int64]] = []
        seq_p: list[NDArray[np.int64]] = []
        lab_p: list[NDArray[np.int64]] = []
        key_p: list[NDArray[np.int64]] = []
        val_p: list[NDArray[np.object_]] = []
        tok_p: list[NDArray[np.object_]] = []
        n_labels = 0
        for t in np.unique(types).tolist():
            sel = np.flatnonzero(types == t)
            sub = idx[sel]
            for b in self.of_type(int(t)):
                if b.n == 0 or not b.cols:
                    continue
                hit, rows = b.hits(sub)
                if not len(rows):
                    continue
                e, rr = b.entries()
                rr = rows if rr is None else rr[rows]
                gkey = np.array([keymap.setdefault(k, len(keymap)) for k in e.keys], np.int64)
                ent, owner = csr_gather(e.off, np.arange(len(e.col), dtype=np.int64), rr)
                # a label without any present value keeps a placeholder entry
                empty = np.flatnonzero(e.off[rr + 1] == e.off[rr])
                seq = np.full(len(rows), b.seq) if isinstance(b.seq, int) else b.seq[rows]
                lab = n_labels + np.arange(len(rows), dtype=np.int64)
                n_labels += len(rows)
                owner = np.concatenate([owner, empty])
                pos_p.append(sel[hit][owner])
                seq_p.append(np.asarray(seq, dtype=np.int64)[owner])
                lab_p.append(lab[owner])
                key_p.append(np.concatenate([gkey[e.col[ent]], np.full(len(empty), -1)]))
                pad = np.full(len(empty), None, dtype=object)
                val_p.append(np.concatenate([e.val[ent], pad]))
                tok_p.append(np.concatenate([e.tok[ent], pad]))
        if not pos_p:
            z, o = np.zeros(0, np.int64), np.zeros(0, object)
            return ShapeLabelEntries(len(idx), [], z, z, z, o, o)
        pos, seq, lab = np.concatenate(pos_p), np.concatenate(seq_p), np.concatenate(lab_p)
        # by shape, then label age (seq, then batch order), entries of a label in order
        order = np.lexsort((lab, seq, pos))
        # renumber the labels along that order (they stay contiguous)
        lab_o = lab[order]
        lab_o = np.cumsum(np.r_[True, lab_o[1:] != lab_o[:-1]]) - 1
        return ShapeLabelEntries(
            len(idx),
            list(keymap),
            pos[order],
            lab_o,
            np.concatenate(key_p)[order],
            np.concatenate(val_p)[order],
            np.concatenate(tok_p)[order],
        )

    def values(self, types: NDArray[np.int8], idx: NDArray[np.int64], key: str) -> NDArray:
        """The most recent value of ``key`` per shape: float64 (NaN absent) if all numeric,
        bool if all boolean and present, else object (``None`` absent)."""
        parts, has = self.latest(types, idx, key)
        kinds = set()
        for b, _pos, _r in parts:
            c = b.cols[key]
            if isinstance(c, _Array):
                kinds.add("b" if c.data.dtype == np.bool_ else "n")
            elif isinstance(c, _Const):
                kinds.add(_kind(c.value))
            else:
                kinds.update(c.kinds)
        if kinds == {"n"} or (not kinds):
            out = np.full(len(idx), np.nan)
            for b, pos, r in parts:
                out[pos] = _raw(b.cols[key], r, np.float64)
            return out
        if kinds == {"b"} and has.all():
            outb = np.zeros(len(idx), dtype=bool)
            for b, pos, r in parts:
                outb[pos] = _raw(b.cols[key], r, np.bool_)
            return outb
        outo = np.full(len(idx), None, dtype=object)
        for b, pos, r in parts:
            outo[pos] = b.cols[key].values(r)
        return outo

    def equals(
        self, types: NDArray[np.int8], idx: NDArray[np.int64], key: str, value: LabelValue
    ) -> NDArray[np.bool_]:
        """Whether each shape's most recent value of ``key`` equals ``value`` (fast path)."""
        value = normalize_value(value, key)
        out = np.zeros(len(idx), dtype=bool)
        for t in np.unique(types):
            sel = np.flatnonzero(types == t)
            sub = idx[sel]
            batches = [b for b in self.of_type(int(t)) if key in b.cols]
            simple = all(b.unique and isinstance(b.seq, int) for b in batches)
            bound = int(sub.max()) + 1 if len(sub) else 0
            if batches and simple and len(sub) * 16 >= bound:
                # Dense query: later batches overwrite earlier ones, arena-wide.
                eq = np.zeros(bound, dtype=bool)
                for b in sorted(batches, key=lambda b: b.seq):
                    m = b.cols[key].eq(value)
                    present = b.cols[key].present(slice(None))
                    _assign(eq, b, m, present)
                out[sel] = eq[sub]
                continue
            parts, _has = self.latest(types[sel], sub, key)
            for b, pos, r in parts:
                m = b.cols[key].eq(value)
                out[sel[pos]] = m if isinstance(m, bool) else m[r]
        return out

    def copy_labels(
        self,
        shape_type: int,
        old: NDArray[np.int64],
        new: NDArray[np.int64],
        new_type: int | None = None,
    ) -> None:
        """Give ``new[i]`` (of ``new_type``, default the same type) every label of ``old[i]``."""
        if len(old) == 0:
            return
        old = np.asarray(old, dtype=np.int64)
        new = np.asarray(new, dtype=np.int64)
        lo, hi = int(old.min()), int(old.max())
        for b in list(self.of_type(shape_type)):
            if not _may_own(b, lo, hi):
                continue
            if b.unique:
                rows = b.locate(old)
                hit = rows >= 0
                if hit.any():
                    nb = b.take(rows[hit], new[hit], b.row_seq(int(rows[hit][0])), new_type)
                    if not isinstance(b.seq, int):
                        nb.seq = b.seq[rows[hit]][np.argsort(new[hit], kind="stable")]
                    self._append(nb)
            else:
                owners = b.owner_array()
                order = np.argsort(old, kind="stable")
                so = old[order]
                pos = np.searchsorted(so, owners)
                pos[pos >= len(so)] = 0
                hit = so[pos] == owners
                rows = np.flatnonzero(hit)
                if len(rows):
                    targets = new[order][pos[hit]]
                    nb = b.take(rows, targets, 0, new_type)
                    seqs = b.seq if not isinstance(b.seq, int) else np.full(b.n, b.seq)
                    nb.seq = seqs[rows][np.argsort(targets, kind="stable")]
                    nb.unique = False
                    self._append(nb)


def _may_own(b: LabelBatch, lo: int, hi: int) -> bool:
    """Whether a batch can own any index in ``lo..hi`` (cheap range test)."""
    o = b.owners
    if isinstance(o, range):
        return o.start <= hi and o.stop > lo
    if b.unique and len(o):
        return int(o[0]) <= hi and int(o[-1]) >= lo
    return True


def _mark(marks: NDArray[np.bool_], b: LabelBatch, rowmask: NDArray[np.bool_] | bool) -> None:
    """Set ``marks[owner]`` for every row of ``b`` selected by ``rowmask`` (owners < len)."""
    n = len(marks)
    o = b.owners
    if isinstance(o, range):
        lo, hi = min(o.start, n), min(o.stop, n)
        if lo >= hi:
            return
        if rowmask is True:
            marks[lo:hi] = True
        else:
            marks[lo:hi] |= np.asarray(rowmask)[: hi - lo]
        return
    owners = o if rowmask is True else o[np.asarray(rowmask)]
    marks[owners[owners < n]] = True


def _assign(
    out: NDArray[np.bool_],
    b: LabelBatch,
    values: NDArray[np.bool_] | bool,
    present: NDArray[np.bool_] | bool,
) -> None:
    """``out[owner] = value`` for the rows of a unique batch where the key is present."""
    n = len(out)
    o = b.owners
    owners = np.arange(o.start, o.stop) if isinstance(o, range) else o
    keep = owners < n
    if present is not True:
        keep &= np.asarray(present)
    if isinstance(o, range) and keep.all():
        out[o.start : o.stop] = values
        return
    rows = np.flatnonzero(keep)
    out[owners[rows]] = values if isinstance(values, bool) else np.asarray(values)[rows]


def _raw(col: _Col, rows: NDArray[np.int64], dtype: Any) -> Any:
    """Values of present rows of a column as a numeric array (or a scalar for constants)."""
    if isinstance(col, _Const):
        return col.value
    if isinstance(col, _Array):
        return col.data[rows]
    return np.asarray(col.cats, dtype=dtype)[col.codes[rows]]


def _check_key(key: Any) -> str:
    if not isinstance(key, str) or not key:
        raise TypeError(f"label keys must be non-empty strings, not {key!r}")
    return key


# ----------------------------------------------------------------------------- user views
class Label(Mapping[str, LabelValue]):
    """A read-only key-value set; a missing key reads as ``None``.

    Examples
    --------
    >>> lab = Label({"Operation": "Extr1", "RingNumber": 0})
    >>> lab["RingNumber"], lab["Missing"]
    (0, None)
    >>> dict(lab)
    {'Operation': 'Extr1', 'RingNumber': 0}
    """

    __slots__ = ("_d",)

    def __init__(self, data: Mapping[str, LabelValue]) -> None:
        self._d = dict(data)

    def __getitem__(self, key: str) -> LabelValue | None:  # type: ignore[override]
        return self._d.get(key)

    def __contains__(self, key: object) -> bool:
        return key in self._d

    def __iter__(self) -> Iterator[str]:
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Label):
            return self._d == other._d
        if isinstance(other, Mapping):
            return self._d == dict(other)
        return NotImplemented

    def __hash__(self) -> int:
        return hash(tuple(sorted(self._d.items(), key=lambda kv: kv[0])))

    def to_dict(self) -> dict[str, LabelValue]:
        """A plain dict copy."""
        return dict(self._d)

    def __repr__(self) -> str:
        return f"Label({self._d!r})"


class Labels(Sequence[Label]):
    """The labels of one shape, oldest first.

    Examples
    --------
    >>> import pgcad
    >>> v = pgcad.Vertex(0, 0, 0)
    >>> v.add_label({"Kind": "corner", "Level": 2})
    >>> v.labels.exists(Kind="corner"), v.labels.exists(Kind="corner", Level=3)
    (True, False)
    >>> v.labels.exists(lambda lab: lab["Level"] == 2), v.labels.get("Level")
    (True, 2)
    """

    __slots__ = ("_items",)

    def __init__(self, items: list[Label]) -> None:
        self._items = items

    def __getitem__(self, i):  # type: ignore[no-untyped-def]
        return self._items[i]

    def __len__(self) -> int:
        return len(self._items)

    def exists(self, predicate: Callable[[Label], bool] | None = None, **pairs: Any) -> bool:
        """Whether one label satisfies ``predicate`` and holds all ``pairs``."""
        for lab in self._items:
            if predicate is not None and not predicate(lab):
                continue
            if all(k in lab and _same(lab[k], v) for k, v in pairs.items()):
                return True
        return False

    def get(self, key: str, default: Any = None) -> Any:
        """The value of ``key`` in the most recent label that has it."""
        for lab in reversed(self._items):
            if key in lab:
                return lab[key]
        return default

    def to_list(self) -> list[dict[str, LabelValue]]:
        """The labels as plain dicts (for JSON)."""
        return [lab.to_dict() for lab in self._items]

    def __repr__(self) -> str:
        return f"Labels({self.to_list()!r})"


def _same(a: Any, b: Any) -> bool:
    b = normalize_value(b)
    return _kind(a) == _kind(b) and a == b
