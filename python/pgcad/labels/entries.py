"""Labels in long form: one entry per present value, what exporters write in bulk.

:class:`LabelEntries` is the long form of one batch's columns (built once per original batch,
shared by its copies); :class:`ShapeLabelEntries` gathers those of many shapes, ordered by
shape, then label age.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad.labels.columns import ArrayColumn, CodedColumn, ConstColumn, LabelColumn
from pgcad.labels.jsontext import float_tokens, json_tokens

__all__ = ["KeyNumbers", "LabelEntries", "ShapeLabelEntries"]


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
    ref : (e,) int64
        Its value's number in the pool (entries of one category or constant share one).
    pool_v, pool_t : (p,) object
        The values (str, int, float or bool) and their JSON tokens.
    val, tok : (e,) object
        Each entry's value and token (``pool_v[ref]``, ``pool_t[ref]``).

    Examples
    --------
    >>> cols = {"K": ConstColumn("x"), "N": ArrayColumn(np.array([1, 2]), np.array([False, True]))}
    >>> e = LabelEntries.of(cols, 2)
    >>> e.off.tolist(), e.col.tolist(), e.val.tolist(), e.tok.tolist()
    ([0, 1, 3], [0, 0, 1], ['x', 'x', 2], ['"x"', '"x"', '2'])
    >>> e.ref.tolist(), e.pool_v.tolist()
    ([0, 0, 1], ['x', 2])
    """

    __slots__ = ("col", "keys", "off", "pool_t", "pool_v", "ref")

    def __init__(
        self,
        keys: list[str],
        off: NDArray[np.int64],
        col: NDArray[np.int32],
        ref: NDArray[np.int64],
        pool_v: NDArray[np.object_],
        pool_t: NDArray[np.object_],
    ) -> None:
        self.keys, self.off, self.col, self.ref = keys, off, col, ref
        self.pool_v, self.pool_t = pool_v, pool_t

    @property
    def val(self) -> NDArray[np.object_]:
        """``(e,) object`` the value of each entry."""
        return self.pool_v[self.ref]  # type: ignore[no-any-return]

    @property
    def tok(self) -> NDArray[np.object_]:
        """``(e,) object`` the JSON token of each entry."""
        return self.pool_t[self.ref]  # type: ignore[no-any-return]

    @classmethod
    def of(
        cls, columns: Mapping[str, LabelColumn], n: int, at: NDArray[np.int64] | None = None
    ) -> LabelEntries:
        """The entries of ``n`` rows of columns (one pass per column, then one stable sort by row).

        With ``at`` ``(k,)`` (distinct rows, increasing) the entries of those rows only
        (row ``i`` of the result is row ``at[i]`` of the columns): what :meth:`of` gives
        gathered at ``at``, for a share of the rows of long columns.

        Examples
        --------
        >>> e = LabelEntries.of({"A": ConstColumn(True), "B": ConstColumn(1.5)}, 2)
        >>> e.off.tolist(), e.col.tolist(), e.tok.tolist()
        ([0, 2, 4], [0, 1, 0, 1], ['true', '1.5', 'true', '1.5'])
        >>> cols = {"K": CodedColumn.from_values(["a", None, "b"])}
        >>> e = LabelEntries.of(cols, 3, np.array([2, 1]))
        >>> e.off.tolist(), e.val.tolist()
        ([0, 1, 1], ['b'])
        """
        n_all = n
        if at is not None:
            n = len(at)
        rows: list[NDArray[np.int64]] = []
        cols: list[NDArray[np.int32]] = []
        # each entry's value and token by its number in a pool: the coded columns'
        # categories first, then one value per constant column and the values of the
        # others; the entries' values are gathered from the pool once, in their order
        refs: list[NDArray[np.int64]] = []
        # coded columns: all at once; a run of consecutive ones is one piece
        crow, ccode, cat_v, cat_t, ccount = _coded_entries(
            [c for c in columns.values() if isinstance(c, CodedColumn)], n_all, at
        )
        pool_v: list[NDArray[np.object_]] = [cat_v]
        pool_t: list[NDArray[np.object_]] = [cat_t]
        pooled = len(cat_v)
        cb = np.r_[0, np.cumsum(ccount)].tolist()
        run: tuple[int, int] | None = None  # (first coded column, its column number)
        ci = 0  # coded columns met

        def flush(first: int, j0: int) -> None:
            a, z = cb[first], cb[ci]
            rows.append(crow[a:z])
            refs.append(ccode[a:z])
            numbers = np.arange(j0, j0 + ci - first, dtype=np.int32)
            cols.append(np.repeat(numbers, ccount[first:ci]))

        for j, c in enumerate(columns.values()):
            if isinstance(c, CodedColumn):
                if run is None:
                    run = (ci, j)
                ci += 1
                continue
            if run is not None:
                flush(*run)
                run = None
            if isinstance(c, ConstColumn):
                r = np.arange(n, dtype=np.int64)
                v = np.empty(1, dtype=object)
                v[0] = c.value
                t = np.empty(1, dtype=object)
                t[0] = json_tokens([c.value])[0]
                refs.append(np.full(n, pooled, dtype=np.int64))
            else:
                if isinstance(c, ArrayColumn):
                    if c.mask is None:
                        r = np.arange(n, dtype=np.int64)
                    else:
                        r = np.flatnonzero(c.mask if at is None else c.mask[at])
                    data = c.data[r if at is None else at[r]]
                    v = np.empty(len(r), dtype=object)
                    v[:] = data.tolist()
                    t = np.empty(len(r), dtype=object)
                    if data.dtype == np.bool_:
                        t[:] = np.where(data, "true", "false").tolist()
                    elif data.dtype.kind in "iu":
                        t[:] = list(map(str, data.tolist()))
                    else:
                        t[:] = float_tokens(data)
                else:  # any other column kind: its generic reader
                    allv = c.values(np.arange(n, dtype=np.int64) if at is None else at)
                    r = np.flatnonzero([x is not None for x in allv.tolist()])
                    v = allv[r]
                    t = np.empty(len(r), dtype=object)
                    t[:] = json_tokens(v.tolist())
                refs.append(pooled + np.arange(len(r), dtype=np.int64))
            pool_v.append(v)
            pool_t.append(t)
            pooled += len(v)
            rows.append(r)
            cols.append(np.full(len(r), j, dtype=np.int32))
        if run is not None:
            flush(*run)
        if not rows:
            e = np.zeros(0, dtype=object)
            z = np.zeros(0, np.int64)
            return cls([], np.zeros(n + 1, np.int64), np.zeros(0, np.int32), z, e, e)
        row = np.concatenate(rows)
        col = np.concatenate(cols)
        # by row, columns in order (a stable sort; one 16-bit radix pass for < 2^16 rows)
        order = np.argsort(row.astype(np.uint16) if n <= 2**16 else row, kind="stable")
        off = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.bincount(row, minlength=n), out=off[1:])
        ref = np.concatenate(refs)[order]
        # the values stay in their pool: entries name them (no object array per entry)
        return cls(
            list(columns), off, col[order], ref, np.concatenate(pool_v), np.concatenate(pool_t)
        )


_Ints = NDArray[np.int64]


def _coded_entries(
    columns: list[CodedColumn], n: int = 0, at: NDArray[np.int64] | None = None
) -> tuple[_Ints, _Ints, NDArray[np.object_], NDArray[np.object_], _Ints]:
    """Rows and category numbers of the present values of coded columns, column after
    column, the values and tokens of those categories, and the entries per column
    (with ``at``, distinct rows increasing of columns of ``n`` rows: of those rows only,
    numbered along ``at``).

    The rows and codes of every column come from one kernel call, the tokens of every
    category from one :func:`~pgcad.labels.jsontext.json_tokens` call; a column with
    many more categories than values (shared with the batch it was taken from) lists
    only those it uses.
    """
    if not columns:
        z, o = np.zeros(0, np.int64), np.zeros(0, dtype=object)
        return z, z, o, o, z
    row, code, counts = _core.coded_present([c.codes.astype(np.int32, copy=False) for c in columns])
    if at is not None:  # the entries of the rows at: (the columns are sparse) no column taken
        number = np.full(n, -1, dtype=np.int64)
        number[at] = np.arange(len(at), dtype=np.int64)
        row = number[row]
        keep = np.flatnonzero(row >= 0)
        of_col = np.repeat(np.arange(len(columns), dtype=np.int64), counts)[keep]
        row, code = row[keep], code[keep]
        counts = np.bincount(of_col, minlength=len(columns))
    bounds = np.zeros(len(columns) + 1, dtype=np.int64)
    np.cumsum(counts, out=bounds[1:])
    b = bounds.tolist()
    cats: list[Any] = []
    base = np.zeros(len(columns), dtype=np.int64)  # first category of each column
    for j, c in enumerate(columns):
        base[j] = len(cats)
        if len(c.cats) > 2 * (b[j + 1] - b[j]) + 16:
            got = code[b[j] : b[j + 1]]
            used, inv = np.unique(got, return_inverse=True)
            got[:] = inv.reshape(-1)
            cats += [c.cats[u] for u in used.tolist()]
        else:
            cats += c.cats
    code += np.repeat(base, counts)
    cat_v = np.empty(len(cats), dtype=object)
    cat_v[:] = cats
    cat_t = np.empty(len(cats), dtype=object)
    cat_t[:] = json_tokens(cats)
    return row, code, cat_v, cat_t, counts


class ShapeLabelEntries:
    """Every label value of many shapes in long form, ordered by shape, then label, then column.

    Labels come oldest first: what exporters need to write labels in bulk. Made by
    :meth:`~pgcad.labels.store.LabelStore.entries_of`.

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
    ref : (e,) int64
        Number of the entry's value in the pools (-1: a placeholder).
    pool_v, pool_t : (p,) object
        Values and their JSON tokens, the last None (what ``ref`` -1 reads).
    val, tok : (e,) object
        Each entry's value and token (None for a placeholder).

    Examples
    --------
    >>> e = ShapeLabelEntries(2, ["K"], np.array([0, 1]), np.array([0, 1]), np.array([0, 0]),
    ...                       np.array([0, 1]), np.array(["a", "b", None], object),
    ...                       np.array(['"a"', '"b"', None], object))
    >>> e.latest()["K"][1].tolist(), e.tok.tolist()
    (['a', 'b'], ['"a"', '"b"'])
    """

    __slots__ = ("key", "keys", "label", "n", "pool_t", "pool_v", "pos", "ref")

    def __init__(
        self,
        n: int,
        keys: list[str],
        pos: NDArray[np.int64],
        label: NDArray[np.int64],
        key: NDArray[np.int64],
        ref: NDArray[np.int64],
        pool_v: NDArray[np.object_],
        pool_t: NDArray[np.object_],
    ) -> None:
        self.n, self.keys, self.pos, self.label = n, keys, pos, label
        self.key, self.ref, self.pool_v, self.pool_t = key, ref, pool_v, pool_t

    @property
    def val(self) -> NDArray[np.object_]:
        """``(e,) object`` the value of each entry (None: a placeholder)."""
        return self.pool_v[self.ref]  # type: ignore[no-any-return]

    @property
    def tok(self) -> NDArray[np.object_]:
        """``(e,) object`` the JSON token of each entry (None: a placeholder)."""
        return self.pool_t[self.ref]  # type: ignore[no-any-return]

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
        pv = self.pool_v
        return {k: (p, pv[r]) for k, (p, r) in self.latest_refs().items()}

    def latest_refs(self) -> dict[str, tuple[NDArray[np.int64], NDArray[np.int64]]]:
        """:meth:`latest` with the values' numbers in ``pool_v`` in place of the values.

        Examples
        --------
        >>> import pgcad
        >>> with pgcad.Model() as m:
        ...     a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
        >>> a.add_label(K=1); a.add_label(K=2, J="x"); b.add_label(J="y")
        >>> e = m.labels.entries_of(np.array([0, 0], np.int8), np.array([0, 1]))
        >>> p, r = e.latest_refs()["J"]
        >>> p.tolist(), e.pool_v[r].tolist()
        ([0, 1], ['x', 'y'])
        """
        # the entries are ordered by shape, then label (oldest first): one pass keeps the
        # last value of every (key, shape), the shapes of each key in order
        off, ps, rs = _core.latest_by_key(
            np.asarray(self.pos, dtype=np.int64),
            np.asarray(self.key, dtype=np.int64),
            np.asarray(self.ref, dtype=np.int64),
            len(self.keys),
        )
        bounds = off.tolist()
        # each key's shapes and values: slices of the arrays of every key
        return {
            key: (ps[bounds[j] : bounds[j + 1]], rs[bounds[j] : bounds[j + 1]])
            for j, key in enumerate(self.keys)
        }


class KeyNumbers:
    """Numbers of label keys in order of first appearance, as an array per batch key list
    (batches often share one list object: it is numbered once).

    Examples
    --------
    >>> kn = KeyNumbers()
    >>> a, b = ["K", "N"], ["N", "L"]
    >>> kn.of(a).tolist(), kn.of(b).tolist(), kn.of(a).tolist(), kn.keys()
    ([0, 1], [1, 2], [0, 1], ['K', 'N', 'L'])
    """

    __slots__ = ("_memo", "number")

    def __init__(self) -> None:
        self.number: dict[str, int] = {}
        self._memo: dict[int, tuple[list[str], NDArray[np.int64]]] = {}

    def of(self, keys: list[str]) -> NDArray[np.int64]:
        """The numbers of ``keys`` (new keys numbered on), shape ``(len(keys),)`` int64.

        Examples
        --------
        >>> KeyNumbers().of(["A", "B"]).tolist()
        [0, 1]
        """
        got = self._memo.get(id(keys))
        if got is None or got[0] is not keys:  # (the list is kept: its id is not reused)
            num = self.number
            nums = np.array([num.setdefault(k, len(num)) for k in keys], np.int64)
            got = self._memo[id(keys)] = (keys, nums)
        return got[1]

    def keys(self) -> list[str]:
        """Every key numbered so far, in number order.

        Examples
        --------
        >>> kn = KeyNumbers()
        >>> _ = kn.of(["B", "A"])
        >>> kn.keys()
        ['B', 'A']
        """
        return list(self.number)
