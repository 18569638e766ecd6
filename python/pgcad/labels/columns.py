"""Label columns: one value per row of a label batch, stored as tightly as the values allow.

Three kinds: :class:`ConstColumn` (one value for every row), :class:`ArrayColumn` (numbers or
booleans with an optional presence mask) and :class:`CodedColumn` (categorical codes into a
list: strings or mixed values). The constructors here choose the tightest kind for user
values, numpy arrays or per-shape mappings.
"""

from __future__ import annotations

import itertools
import operator
from collections.abc import Mapping, Sequence
from typing import Any, TypeAlias

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import factorize_strings
from pgcad.labels.values import LabelValue, normalize_value, value_kind

__all__ = [
    "ArrayColumn",
    "CodedColumn",
    "ConstColumn",
    "LabelColumn",
    "array_column",
    "column_from_array",
    "column_from_values",
    "const_column",
    "latest_values",
    "narrow_int",
    "pair_columns",
    "raw_values",
    "sparse_columns",
    "take_columns",
]


class ConstColumn:
    """One value for every row.

    Examples
    --------
    >>> c = ConstColumn("Side")
    >>> c.get(7), c.values(np.arange(2)).tolist()
    ('Side', ['Side', 'Side'])
    """

    __slots__ = ("value",)

    def __init__(self, value: LabelValue) -> None:
        self.value = value

    def present(self, rows: NDArray | slice) -> NDArray[np.bool_] | bool:
        """Whether each of ``rows`` has a value: always ``True`` for a constant.

        Examples
        --------
        >>> ConstColumn("Side").present(np.arange(3))
        True
        """
        return True

    def eq(self, value: LabelValue) -> bool:
        """Whether the rows equal ``value`` (one answer for all rows; ``1`` is not ``True``).

        Examples
        --------
        >>> ConstColumn(1).eq(1), ConstColumn(1).eq(True)
        (True, False)
        """
        return value_kind(value) == value_kind(self.value) and value == self.value

    def take(self, rows: NDArray) -> ConstColumn:
        """The column at ``rows``: itself (a constant needs no copy).

        Examples
        --------
        >>> c = ConstColumn("Top")
        >>> c.take(np.array([0, 0, 0])) is c
        True
        """
        return self

    def values(self, rows: NDArray) -> NDArray:
        """The value at each of ``rows``: ``(len(rows),) object``.

        Examples
        --------
        >>> ConstColumn(2.5).values(np.arange(2))
        array([2.5, 2.5], dtype=object)
        """
        out = np.empty(len(rows), dtype=object)
        out[:] = [self.value] * len(rows)
        return out

    def get(self, row: int) -> LabelValue | None:
        """The value of row ``row``.

        Examples
        --------
        >>> ConstColumn("Top").get(41)
        'Top'
        """
        return self.value


class ArrayColumn:
    """Numeric or boolean values, one per row, with an optional presence mask.

    Attributes
    ----------
    data : (n,) int, float or bool
        The values (anything where ``mask`` is false).
    mask : (n,) bool or None
        Where a value is present (None: everywhere).

    Examples
    --------
    >>> c = ArrayColumn(np.array([1.5, 0.0]), np.array([True, False]))
    >>> c.get(0), c.get(1), c.eq(1.5).tolist()
    (1.5, None, [True, False])
    """

    __slots__ = ("data", "mask")

    def __init__(self, data: NDArray, mask: NDArray[np.bool_] | None = None) -> None:
        self.data = data
        self.mask = mask

    def present(self, rows: NDArray | slice) -> NDArray[np.bool_] | bool:
        """Whether each of ``rows`` has a value: ``(len(rows),) bool``, or ``True`` without a mask.

        Examples
        --------
        >>> ArrayColumn(np.array([1, 2]), np.array([True, False])).present(np.array([1, 0]))
        array([False,  True])
        >>> ArrayColumn(np.array([1, 2])).present(np.arange(2))
        True
        """
        return True if self.mask is None else self.mask[rows]

    def eq(self, value: LabelValue) -> NDArray[np.bool_] | bool:
        """Per row, whether it holds ``value`` (absent rows never do): ``(n,) bool`` or ``False``.

        A number never equals a boolean label and the reverse.

        Examples
        --------
        >>> c = ArrayColumn(np.array([3, 4, 3]))
        >>> c.eq(3), c.eq("3")
        (array([ True, False,  True]), False)
        """
        is_bool = self.data.dtype == np.bool_
        if value_kind(value) != ("b" if is_bool else "n"):
            return False
        hit = self.data == value
        return hit if self.mask is None else hit & self.mask

    def take(self, rows: NDArray) -> ArrayColumn:
        """A new column of the values at ``rows``.

        Examples
        --------
        >>> ArrayColumn(np.array([5, 6, 7])).take(np.array([2, 2])).data
        array([7, 7])
        """
        return ArrayColumn(self.data[rows], None if self.mask is None else self.mask[rows])

    def values(self, rows: NDArray) -> NDArray:
        """The values at ``rows`` as Python objects, ``None`` where absent: ``(len(rows),) object``.

        Examples
        --------
        >>> ArrayColumn(np.array([1.5, 2.0]), np.array([True, False])).values(np.arange(2))
        array([1.5, None], dtype=object)
        """
        out = self.data[rows].astype(object)
        if self.mask is not None:
            out[~self.mask[rows]] = None
        return out

    def get(self, row: int) -> LabelValue | None:
        """The value of row ``row`` as a Python number or bool, ``None`` where absent.

        Examples
        --------
        >>> ArrayColumn(np.array([True, False])).get(0)
        True
        """
        if self.mask is not None and not self.mask[row]:
            return None
        return self.data[row].item()


class CodedColumn:
    """Categorical values (strings or mixed): int32 codes into a list; -1 is absent.

    Attributes
    ----------
    codes : (n,) int32
        Index into ``cats`` per row (-1: absent).
    cats : list of str, int, float or bool
        The distinct values.

    Examples
    --------
    >>> c = CodedColumn.from_values(["roof", None, "wall", "roof"])
    >>> c.codes.tolist(), c.cats, c.get(2)
    ([0, -1, 1, 0], ['roof', 'wall'], 'wall')
    """

    __slots__ = ("_index", "_kinds", "_source", "cats", "codes")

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
        #: The column this one was taken from while its index was not built: the index
        #: is then built (once) there, on first use by either.
        self._source: CodedColumn | None = None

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
            if self._source is not None:
                self._index = self._source.index
            else:
                self._index = {(value_kind(c), c): i for i, c in enumerate(self.cats)}
        return self._index

    @classmethod
    def from_values(cls, values: Sequence[LabelValue | None]) -> CodedColumn:
        """Codes and categories of a list of label values (``None`` = absent, code -1).

        Values of different kinds stay distinct (``1`` and ``True`` are two categories).

        Examples
        --------
        >>> c = CodedColumn.from_values([1, True, None, 1])
        >>> c.codes.tolist(), c.cats
        ([0, 1, -1, 0], [1, True])
        """
        if len(values) > 64 and set(map(type, values)) <= {str, type(None)}:
            return cls.from_strings(values)  # type: ignore[arg-type]
        index: dict[tuple[str, LabelValue], int] = {}
        cats: list[LabelValue] = []
        codes = np.empty(len(values), dtype=np.int32)
        for i, v in enumerate(values):
            if v is None:
                codes[i] = -1
                continue
            k = (value_kind(v), v)
            c = index.get(k)
            if c is None:
                c = index[k] = len(cats)
                cats.append(v)
            codes[i] = c
        return cls(codes, cats, index)

    @classmethod
    def from_strings(cls, values: Sequence[str | None]) -> CodedColumn:
        """Strings (and None): codes numbered by first appearance (a dict lookup per
        value is much faster than sorting the strings).

        Examples
        --------
        >>> CodedColumn.from_strings(["b", "a", None, "b"]).codes.tolist()
        [0, 1, -1, 0]
        """
        codes, distinct = factorize_strings(values)
        cats: list[LabelValue] = list(distinct)
        out = cls(codes.astype(np.int32), cats)
        out._kinds = frozenset("s") if cats else frozenset()
        return out

    @classmethod
    def from_string_codes(cls, codes: NDArray[np.integer], strings: Sequence[str]) -> CodedColumn:
        """The column :meth:`from_strings` makes of ``strings[codes[i]]`` (-1: None)
        without the strings: ``codes (n,)`` into distinct ``strings``, renumbered by
        first appearance (unused strings dropped).

        Examples
        --------
        >>> c = CodedColumn.from_string_codes(np.array([2, -1, 0, 2]), ["a", "b", "c"])
        >>> c.codes.tolist(), c.cats
        ([0, -1, 1, 0], ['c', 'a'])
        """
        codes = np.asarray(codes, dtype=np.int64)
        present = codes >= 0
        used, first = np.unique(codes[present], return_index=True)
        used = used[np.argsort(first, kind="stable")]  # by first appearance
        renumber = np.full(len(strings) + 1, -1, dtype=np.int32)  # the last: absent
        renumber[used] = np.arange(len(used), dtype=np.int32)
        out = cls(renumber[np.where(present, codes, len(strings))], [strings[i] for i in used])
        out._kinds = frozenset("s") if len(used) else frozenset()
        return out

    def present(self, rows: NDArray | slice) -> NDArray[np.bool_] | bool:
        """Whether each of ``rows`` has a value (code >= 0): ``(len(rows),) bool``.

        Examples
        --------
        >>> CodedColumn.from_values(["a", None]).present(np.arange(2))
        array([ True, False])
        """
        return self.codes[rows] >= 0

    def eq(self, value: LabelValue) -> NDArray[np.bool_] | bool:
        """Per row, whether it holds ``value``: ``(n,) bool``, or ``False`` if no row can.

        Examples
        --------
        >>> c = CodedColumn.from_values(["a", "b", "a"])
        >>> c.eq("a"), c.eq("z")
        (array([ True, False,  True]), False)
        """
        c = self.index.get((value_kind(value), value))
        return False if c is None else self.codes == c

    def take(self, rows: NDArray) -> CodedColumn:
        """A new column of the codes at ``rows`` (sharing the categories).

        Examples
        --------
        >>> c = CodedColumn.from_values(["a", "b"])
        >>> t = c.take(np.array([1, 1, 0]))
        >>> t.codes.tolist(), t.cats is c.cats
        ([1, 1, 0], True)
        """
        out = CodedColumn(self.codes[rows], self.cats, self._index)
        if self._index is None:  # not needed yet: built on first use, for both
            out._source = self if self._source is None else self._source
        out._kinds = self.kinds  # computed once, shared by every column taken from this one
        return out

    def values(self, rows: NDArray) -> NDArray:
        """The values at ``rows``, ``None`` where absent: ``(len(rows),) object``.

        Examples
        --------
        >>> CodedColumn.from_values(["a", None, "b"]).values(np.array([2, 1, 0]))
        array(['b', None, 'a'], dtype=object)
        """
        cats = np.empty(len(self.cats) + 1, dtype=object)
        cats[:-1] = self.cats
        cats[-1] = None
        return cats[self.codes[rows]]

    def get(self, row: int) -> LabelValue | None:
        """The value of row ``row``, ``None`` where absent.

        Examples
        --------
        >>> c = CodedColumn.from_values(["a", None])
        >>> c.get(0), c.get(1)
        ('a', None)
        """
        c = int(self.codes[row])
        return None if c < 0 else self.cats[c]


LabelColumn: TypeAlias = ConstColumn | ArrayColumn | CodedColumn
"""A label column: one value per row (constant, numeric array or categorical codes)."""


def column_from_values(values: Sequence[LabelValue | None]) -> LabelColumn:
    """Choose the tightest column for a list of values (``None`` = absent).

    Examples
    --------
    >>> type(column_from_values([1, None, 3])).__name__, type(column_from_values(["a"])).__name__
    ('ArrayColumn', 'CodedColumn')
    """
    present = [v for v in values if v is not None]
    if not present:
        return CodedColumn(np.full(len(values), -1, dtype=np.int32), [])
    kinds = {value_kind(v) for v in present}
    mask = None if len(present) == len(values) else np.array([v is not None for v in values])
    if kinds == {"b"}:
        data = np.array([bool(v) if v is not None else False for v in values])
        return ArrayColumn(data, mask)
    if kinds == {"n"}:
        all_int = all(isinstance(v, int) for v in present)
        fill = 0 if all_int else np.nan
        data = np.array(
            [v if v is not None else fill for v in values],
            dtype=np.int64 if all_int else np.float64,
        )
        return ArrayColumn(data, mask)
    return CodedColumn.from_values(values)


def narrow_int(values: NDArray[np.integer]) -> NDArray[np.integer]:
    """The smallest signed integer dtype that holds the values (labels are read as Python ints).

    Examples
    --------
    >>> narrow_int(np.array([0, 300])).dtype
    dtype('int16')
    """
    lo, hi = int(values.min()), int(values.max())
    for dt in (np.int8, np.int16, np.int32):
        info = np.iinfo(dt)
        if info.min <= lo and hi <= info.max:
            return values.astype(dt)
    return values.astype(np.int64)


def column_from_array(values: Any, n: int) -> LabelColumn:
    """A column from a user value: a scalar (constant) or an array of ``n`` values.

    Examples
    --------
    >>> column_from_array(np.array([4, 4]), 2).get(1), column_from_array("x", 5).get(4)
    (4, 'x')
    >>> [column_from_array(np.array([5, None, "x"], dtype=object), 3).get(i) for i in range(3)]
    [5, None, 'x']
    """
    if isinstance(values, np.ndarray):
        if values.shape != (n,):
            raise ValueError(f"label column has shape {values.shape}, expected ({n},)")
        if values.dtype.kind in "biuf":
            if n and (values == values[0]).all():
                return ConstColumn(normalize_value(values[0]))  # one value: no column needed
            if values.dtype.kind in "iu":
                return ArrayColumn(narrow_int(values))
            return ArrayColumn(values)
        vals = values.tolist()
        if set(map(type, vals)) <= {str, type(None)}:
            return CodedColumn.from_values(vals)  # already label values: no per-value check
        # None is an absent value here too (a number column with gaps, e.g. a name read
        # as a number from one feature and missing from another)
        return CodedColumn.from_values([None if v is None else normalize_value(v) for v in vals])
    return ConstColumn(normalize_value(values))


def const_column(value: Any) -> LabelColumn:
    """A column with one value for every row.

    Examples
    --------
    >>> const_column(np.float32(2.5)).get(0)
    2.5
    """
    return ConstColumn(normalize_value(value))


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
            if isinstance(col, ArrayColumn):
                mask = present if col.mask is None else (col.mask & present)
                return ArrayColumn(col.data, None if mask.all() else mask)
        v = v.astype(object)
        v[~present] = None
    if v.dtype == np.bool_:
        return ArrayColumn(v.copy())
    if v.dtype.kind in "iu":
        return ArrayColumn(v.astype(np.int64))
    if v.dtype.kind == "f":
        ok = np.isfinite(v)
        return ArrayColumn(v.astype(np.float64), None if ok.all() else ok)
    if v.dtype.kind == "M":
        ok = ~np.isnat(v)
        s = np.datetime_as_string(v).astype(object)
        s[~ok] = None
        return CodedColumn.from_values(list(s))
    vals = v.tolist()
    if set(map(type, vals)) <= {str, type(None)}:
        return CodedColumn.from_values(vals)  # what the loop below would make of them
    out: list[Any] = []
    for x in vals:
        if x is None or (isinstance(x, float) and not np.isfinite(x)):
            out.append(None)
        elif isinstance(x, bool | int | float | str):
            out.append(x)
        elif isinstance(x, bytes):
            out.append(x.decode("utf-8", "replace"))
        else:
            out.append(str(x))
    return CodedColumn.from_values(out)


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
    # (rows with different keys, e.g. OSM tags, usually differ among the first ones)
    if n > 64 and len(set(map(tuple, rows[:64]))) == 1:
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
                    out[k] = CodedColumn.from_strings(col)
                else:
                    out[k] = column_from_values(
                        [None if x is None else normalize_value(x, k) for x in col]
                    )
            return out
    all_keys: list[str] = list(itertools.chain.from_iterable(rows))
    vals = list(itertools.chain.from_iterable(map(operator.methodcaller("values"), rows)))
    if vals and set(map(type, vals)) == {str}:
        return _string_columns(rows, all_keys, vals)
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
            cols[k] = column_from_values(full)
            continue
        if len(idx) == n:
            codes = sub
        else:
            codes = np.full(n, -1, dtype=np.int32)
            codes[np.asarray(idx, dtype=np.int64)] = sub
        cols[k] = CodedColumn(codes, cats)
    return cols


def _string_columns(
    rows: Sequence[Mapping[str, Any]], keys: list[str], vals: list[str]
) -> dict[str, LabelColumn]:
    """:func:`sparse_columns` of rows whose values are all strings, from the rows' keys
    and values flattened row after row: one C-speed coding of all keys and of all
    values, then numpy over every entry at once (categories per key in order of first
    appearance, as the general path numbers them). The columns' codes are the rows of
    one ``(keys, n)`` array."""
    n = len(rows)
    kc, key_names = factorize_strings(keys)
    vc, distinct = factorize_strings(vals)
    row = np.repeat(np.arange(n), np.fromiter(map(len, rows), np.int64, n))
    # each distinct (key, value) pair, its first entry
    _pair, first, inv = np.unique(
        kc * max(len(distinct), 1) + vc, return_index=True, return_inverse=True
    )
    return {**pair_columns(kc, vc, row, n, first, inv, key_names, distinct)}


def pair_columns(
    key: NDArray[np.int64],
    value: NDArray[np.int64],
    row: NDArray[np.int64],
    n: int,
    first: NDArray[np.int64],
    inv: NDArray[np.int64],
    names: Sequence[str],
    texts: Sequence[Any],
) -> dict[str, CodedColumn]:
    """Coded columns of ``n`` rows from their entries, each a key, a value and a row.

    Parameters
    ----------
    key, value, row : (e,) int64
        Per entry: the key's position in ``names``, the value's in ``texts``, its row
        (a key at most once per row, else a later entry overwrites an earlier one).
    n : int
        The rows.
    first, inv : (p,) and (e,) int64
        The distinct (key, value) pairs: the first entry of each, and the pair of each
        entry (``np.unique``'s ``return_index`` and ``return_inverse``, pairs ordered by
        key).
    names, texts : sequence
        The key names and the value texts.

    Returns
    -------
    dict
        A :class:`CodedColumn` per key, its categories in order of their first entry.

    Examples
    --------
    >>> key, value, row = np.array([0, 1, 0]), np.array([1, 0, 0]), np.array([0, 0, 1])
    >>> _p, first, inv = np.unique(key * 2 + value, return_index=True, return_inverse=True)
    >>> cols = pair_columns(key, value, row, 2, first, inv, ["a", "b"], ["x", "y"])
    >>> cols["a"].values(np.arange(2)).tolist(), cols["b"].values(np.arange(2)).tolist()
    (['y', 'x'], ['x', None])
    """
    pkey = key[first]
    by_first = np.lexsort((first, pkey))
    kstart = np.searchsorted(pkey[by_first], np.arange(len(names) + 1))
    rank = np.empty(len(first), dtype=np.int32)
    rank[by_first] = np.arange(len(first)) - np.repeat(kstart[:-1], np.diff(kstart))
    codes = np.full((len(names), n), -1, dtype=np.int32)
    codes[key, row] = rank[inv.reshape(-1)]
    cats: list[Any] = [texts[c] for c in value[first[by_first]].tolist()]
    return {
        name: CodedColumn(codes[g], cats[kstart[g] : kstart[g + 1]]) for g, name in enumerate(names)
    }


def take_columns(
    columns: Mapping[str, LabelColumn], rows: NDArray[np.int64]
) -> dict[str, LabelColumn]:
    """The columns' values at ``rows`` (one row per new shape).

    Examples
    --------
    >>> cols = take_columns({"K": CodedColumn.from_values(["a", "b"])}, np.array([1, 1, 0]))
    >>> [cols["K"].get(i) for i in range(3)]
    ['b', 'b', 'a']
    """
    return {k: c.take(rows) for k, c in columns.items()}


def raw_values(col: LabelColumn, rows: NDArray[np.int64], dtype: Any) -> Any:
    """Values of present rows of a column as a numeric array (or a scalar for constants).

    Examples
    --------
    >>> raw_values(ArrayColumn(np.array([1, 2, 3])), np.array([2, 0]), np.float64).tolist()
    [3, 1]
    """
    if isinstance(col, ConstColumn):
        return col.value
    if isinstance(col, ArrayColumn):
        return col.data[rows]
    return np.asarray(col.cats, dtype=dtype)[col.codes[rows]]


def latest_values(parts: Sequence[tuple[Any, NDArray[np.int64], NDArray[np.int64]]],
                  has: NDArray[np.bool_], key: str) -> NDArray:  # fmt: skip
    """The value of ``key`` per shape from where it lives (``parts``, ``has``: what
    :meth:`pgcad.labels.LabelStore.latest` returns for ``key``): float64 (NaN absent) if
    all values are numbers, bool if all are booleans and present, else object (``None``
    absent).

    Examples
    --------
    >>> from pgcad.labels import LabelStore
    >>> store = LabelStore()
    >>> _ = store.add_batch(0, range(2), {"Level": np.array([1, 2])})
    >>> parts, has = store.latest(np.zeros(3, np.int8), np.arange(3), "Level")
    >>> latest_values(parts, has, "Level")  # (3,)
    array([ 1.,  2., nan])
    """
    kinds = set()
    for b, _pos, _r in parts:
        c = b.cols[key]
        if isinstance(c, ArrayColumn):
            kinds.add("b" if c.data.dtype == np.bool_ else "n")
        elif isinstance(c, ConstColumn):
            kinds.add(value_kind(c.value))
        else:
            kinds.update(c.kinds)
    n = len(has)
    if kinds == {"n"} or (not kinds):
        out = np.full(n, np.nan)
        for b, pos, r in parts:
            out[pos] = raw_values(b.cols[key], r, np.float64)
        return out
    if kinds == {"b"} and has.all():
        outb = np.zeros(n, dtype=bool)
        for b, pos, r in parts:
            outb[pos] = raw_values(b.cols[key], r, np.bool_)
        return outb
    outo = np.full(n, None, dtype=object)
    for b, pos, r in parts:
        outo[pos] = b.cols[key].values(r)
    return outo
