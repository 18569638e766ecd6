"""Label batches: the labels of one shape type added together.

A :class:`LabelBatch` holds the owners (often an index range) and one column per key, so a
million labelled edges cost a few arrays, not a million dicts. Copies of a batch (labels
following copied shapes) refer to the original's rows and take a column on first read.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

import numpy as np
from numpy.typing import NDArray

from pgcad.labels.columns import LabelColumn
from pgcad.labels.entries import LabelEntries
from pgcad.labels.values import LabelValue

__all__ = [
    "LabelBatch",
    "TakenColumns",
    "assign_owners",
    "entries_at",
    "mark_owners",
    "may_own",
    "owner_span",
    "type_groups",
]


class TakenColumns(Mapping[str, LabelColumn]):
    """The columns of a copied batch: rows of the original's columns, each column taken
    on first access (then kept).

    Examples
    --------
    >>> from pgcad.labels.columns import CodedColumn
    >>> cols = TakenColumns({"K": CodedColumn.from_values(["a", "b"])}, np.array([1, 0]))
    >>> cols["K"].get(0), list(cols)
    ('b', ['K'])
    """

    __slots__ = ("_done", "_rows", "_src")

    def __init__(self, src: Mapping[str, LabelColumn], rows: NDArray[np.int64]) -> None:
        self._src = src
        self._rows = rows
        self._done: dict[str, LabelColumn] = {}

    def __getitem__(self, key: str) -> LabelColumn:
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
    ``seq`` orders labels by age: one number for the whole batch, or one per row.

    Examples
    --------
    >>> from pgcad.labels.columns import ConstColumn
    >>> b = LabelBatch(3, np.array([2, 5, 9]), {"Kind": ConstColumn("roof")}, seq=0)
    >>> b.rows_of(5), b.rows_of(4), b.row_dict(1)
    ([1], [], {'Kind': 'roof'})
    >>> b.locate(np.array([9, 0, 2])).tolist()
    [2, -1, 0]
    """

    __slots__ = (
        "_entries",
        "_partial",
        "_sorted",
        "cols",
        "n",
        "owners",
        "root",
        "root_rows",
        "row_data",
        "seq",
        "shape_type",
        "unique",
    )

    def __init__(
        self,
        shape_type: int,
        owners: range | NDArray[np.int64],
        cols: Mapping[str, LabelColumn],
        seq: int | NDArray[np.int64],
        unique: bool = True,
    ) -> None:
        n = len(owners)
        if (
            unique
            and not isinstance(owners, range)
            and n
            and int(owners[-1]) - int(owners[0]) == n - 1
        ):
            owners = range(int(owners[0]), int(owners[-1]) + 1)  # sorted, unique, no gap
        self.shape_type = shape_type
        self.owners = owners
        self.cols = cols
        self.n = n
        self.seq = seq
        self.unique = unique
        #: The batch whose rows this one copies (None: its own data), and which rows.
        self.root: LabelBatch | None = None
        self.root_rows: NDArray[np.int64] | None = None
        self._entries: LabelEntries | None = None
        #: Rows of this (original) batch whose entries :func:`entries_at` built apart.
        self._partial = 0
        #: The values of every row as dicts, when the batch was made from them (per-shape
        #: labels): one shape's read then needs no column lookup.
        self.row_data: list[dict[str, LabelValue]] | None = None
        #: Non-unique owners: owners sorted (stable) and the rows in that order.
        self._sorted: tuple[NDArray[np.int64], NDArray[np.int64]] | None = None

    # -- lookups ---------------------------------------------------------------
    def owner_array(self) -> NDArray[np.int64]:
        """The owners as an int64 array (a range is expanded).

        Examples
        --------
        >>> LabelBatch(0, range(3, 6), {}, 0).owner_array()
        array([3, 4, 5])
        """
        if isinstance(self.owners, range):
            return np.arange(self.owners.start, self.owners.stop, dtype=np.int64)
        return self.owners

    def rows_of(self, index: int) -> list[int]:
        """Rows owned by one shape, in creation order.

        O(log n): one shape's read does not scan the batch.

        Examples
        --------
        >>> b = LabelBatch(0, np.array([7, 3, 7]), {}, 0, unique=False)
        >>> b.rows_of(7), b.rows_of(3), b.rows_of(1)
        ([0, 2], [1], [])
        """
        o = self.owners
        if isinstance(o, range):
            return [index - o.start] if o.start <= index < o.stop else []
        if self.unique:
            p = int(o.searchsorted(index))
            return [p] if p < len(o) and o[p] == index else []
        if self._sorted is None:
            order = np.argsort(o, kind="stable")
            self._sorted = (o[order], order)
        so, order = self._sorted
        a, b = int(so.searchsorted(index, "left")), int(so.searchsorted(index, "right"))
        return order[a:b].tolist()

    def locate(
        self, idx: NDArray[np.int64], rowmask: NDArray[np.bool_] | bool = True
    ) -> NDArray[np.int64]:
        """For each shape index, the last row among ``rowmask`` that it owns, or -1.

        Parameters
        ----------
        idx : ndarray of int64, shape (n,)
            Shape indices.
        rowmask : ndarray of bool, shape (rows,), or bool
            The rows to consider (``True``: all).

        Returns
        -------
        ndarray of int64, shape (n,)

        Examples
        --------
        >>> from pgcad.labels.columns import CodedColumn
        >>> cols = {"K": CodedColumn.from_values(["a", "b", "a"])}
        >>> b = LabelBatch(3, np.array([2, 5, 9]), cols, seq=4)
        >>> b.locate(np.array([9, 5, 0])).tolist()
        [2, 1, -1]
        >>> b.locate(np.array([9, 5]), rowmask=b.cols["K"].eq("a")).tolist()
        [2, -1]
        """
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
        """Rows whose label holds every pair (scalar when the answer is the same for all).

        Examples
        --------
        >>> from pgcad.labels.columns import CodedColumn
        >>> cols = {"K": CodedColumn.from_values(["a", "b", "a"])}
        >>> b = LabelBatch(3, np.array([2, 5, 9]), cols, seq=4)
        >>> b.match_mask({"K": "a"}), b.match_mask({"Other": 1})
        (array([ True, False,  True]), False)
        """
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
        """The present values of one row (shared with the store: do not change it).

        Examples
        --------
        >>> from pgcad.labels.columns import CodedColumn
        >>> cols = {"K": CodedColumn.from_values(["a", "b", "a"])}
        >>> b = LabelBatch(3, np.array([2, 5, 9]), cols, seq=4)
        >>> b.row_dict(1)
        {'K': 'b'}
        """
        if self.root is not None:
            return self.root.row_dict(int(self.root_rows[row]))  # type: ignore[index]
        if self.row_data is not None:
            return self.row_data[row]
        if len(self.cols) > 16:
            # many sparse keys (imported tags): the present ones, from the long form
            e = self.entries()[0]
            a, b = int(e.off[row]), int(e.off[row + 1])
            keys = e.keys
            return {
                keys[j]: v
                for j, v in zip(e.col[a:b].tolist(), e.pool_v[e.ref[a:b]].tolist(), strict=True)
            }
        out = {}
        for k, c in self.cols.items():
            v = c.get(row)
            if v is not None:
                out[k] = v
        return out

    def row_seq(self, row: int) -> int:
        """The age (sequence number) of one row's label.

        Examples
        --------
        >>> from pgcad.labels.columns import CodedColumn
        >>> cols = {"K": CodedColumn.from_values(["a", "b", "a"])}
        >>> b = LabelBatch(3, np.array([2, 5, 9]), cols, seq=4)
        >>> b.row_seq(2)
        4
        """
        return int(self.seq if isinstance(self.seq, int) else self.seq[row])

    def take(
        self,
        rows: NDArray[np.int64],
        new_owners: NDArray[np.int64],
        seq: int,
        shape_type: int | None = None,
        increasing: bool = False,
        memo: dict[tuple[int, int], NDArray[np.int64]] | None = None,
    ) -> LabelBatch:
        """Copy the given rows onto other owners (labels follow copied shapes).

        Parameters
        ----------
        rows : ndarray of int64, shape (k,)
            Rows of this batch.
        new_owners : ndarray of int64, shape (k,)
            The shape each copied row goes to.
        seq : int
            The age of the copies.
        shape_type : int, optional
            The owners' type (default: this batch's).
        increasing : bool
            The caller knows ``new_owners`` strictly increasing (not checked again).
        memo : dict, optional
            With ``increasing``: shared by the takes of one copy (``rows`` and every
            batch alive meanwhile): the original's rows of a copy's ``rows``, found once
            for the copies of one original sharing their rows.

        Returns
        -------
        LabelBatch
            Refers to this batch's rows: a column is taken when first read.

        Examples
        --------
        >>> from pgcad.labels.columns import CodedColumn
        >>> cols = {"K": CodedColumn.from_values(["a", "b", "a"])}
        >>> b = LabelBatch(3, np.array([2, 5, 9]), cols, seq=4)
        >>> c = b.take(np.array([1, 0]), np.array([20, 10]), seq=5)
        >>> c.owner_array().tolist(), c.row_dict(0), c.row_dict(1)
        ([10, 20], {'K': 'a'}, {'K': 'b'})
        """
        if increasing:
            unique = True
        else:
            step = np.diff(new_owners)
            if len(step) and not (step >= 0).all():  # else already in order: kept as given
                order = np.argsort(new_owners, kind="stable")
                rows, new_owners = rows[order], new_owners[order]
                step = np.diff(new_owners)
            unique = bool(len(new_owners) < 2 or np.all(step > 0))
        # Copies refer to the original batch's rows: a column is taken when first read
        # (OSM features carry hundreds of keys; a copy rarely reads more than a few),
        # and what is derived from the rows (entries) is shared.
        if self.root is None:
            root, root_rows = self, rows
        else:
            # (rows as the caller gave them, alive through its takes: only then is the
            # pair of ids a key)
            memo = memo if increasing else None
            key = (id(self.root_rows), id(rows))
            got = memo.get(key) if memo is not None else None
            if got is None:
                got = self.root_rows[rows]  # type: ignore[index]
                if memo is not None:
                    memo[key] = got
            root, root_rows = self.root, got
        t = self.shape_type if shape_type is None else shape_type
        out = LabelBatch(t, new_owners, TakenColumns(root.cols, root_rows), seq, unique)
        out.root, out.root_rows = root, root_rows
        return out

    def hits(self, idx: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Every row owned by the shapes ``idx``: positions in ``idx`` and their rows.

        A shape owning several rows appears once per row, in row order.

        Returns
        -------
        positions, rows : ndarray of int64, shape (k,)

        Examples
        --------
        >>> b = LabelBatch(0, np.array([7, 3, 7]), {}, 0, unique=False)
        >>> pos, rows = b.hits(np.array([3, 7]))
        >>> pos.tolist(), rows.tolist()
        ([0, 1, 1], [1, 0, 2])
        """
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
        """The present values of this batch in long form, and the rows of it that this batch holds.

        The rows are None when the batch holds its own data (all rows, in order). Built once per
        original batch and shared by every copy taken from it.

        Examples
        --------
        >>> from pgcad.labels.columns import CodedColumn
        >>> cols = {"K": CodedColumn.from_values(["a", "b", "a"])}
        >>> b = LabelBatch(3, np.array([2, 5, 9]), cols, seq=4)
        >>> e, rows = b.entries()
        >>> e.off.tolist(), rows
        ([0, 1, 2, 3], None)
        """
        if self.root is not None:
            return self.root.entries()[0], self.root_rows
        if self._entries is None:
            self._entries = LabelEntries.of(self.cols, self.n)
        return self._entries, None


def entries_at(
    parts: list[tuple[LabelBatch, NDArray[np.int64]]],
) -> list[tuple[LabelEntries, NDArray[np.int64]]]:
    """Long-form entries holding rows of batches: per ``(batch, rows)`` part, entries and
    the rows of them that those rows ``(k,)`` are.

    The parts taken from one original batch share one :class:`LabelEntries`: that
    batch's cached :meth:`LabelBatch.entries` when built already or when the rows they
    use are a large share of it; else (a few rows of a large batch: a tile's shapes
    among those of its halo) the entries of those rows alone, not kept. The rows built
    apart are counted: once they add up to the batch, its entries are built and kept
    (repeated small reads cost at most that build twice).

    Examples
    --------
    >>> from pgcad.labels.columns import CodedColumn
    >>> b = LabelBatch(3, range(10), {"K": CodedColumn.from_values(list("abcdefghij"))}, 0)
    >>> [(e.val[e.off[rr]].tolist(), len(e.col)) for e, rr in entries_at([(b, np.array([7, 2]))])]
    [(['h', 'c'], 2)]
    >>> [(e.val[e.off[rr]].tolist(), len(e.col)) for e, rr in entries_at([(b, np.arange(8))])]
    [(['a', 'b', 'c', 'd', 'e', 'f', 'g', 'h'], 10)]
    """
    by_root: dict[int, tuple[LabelBatch, list[int], list[NDArray[np.int64]]]] = {}
    for i, (b, rows) in enumerate(parts):
        root = b if b.root is None else b.root
        rr = rows if b.root is None else b.root_rows[rows]  # type: ignore[index]
        got = by_root.setdefault(id(root), (root, [], []))
        got[1].append(i)
        got[2].append(rr)
    out: list[tuple[LabelEntries, NDArray[np.int64]]] = [None] * len(parts)  # type: ignore[list-item]
    for root, which, rrs in by_root.values():
        if root._entries is None:
            used, inv = np.unique(np.concatenate(rrs), return_inverse=True)
            k = len(used)
            if k < _PART_SHARE * root.n and root._partial + k <= root.n:
                root._partial += k
                e, a = LabelEntries.of(root.cols, root.n, used), 0
                for i, rr in zip(which, rrs, strict=True):
                    out[i] = (e, inv[a : a + len(rr)].reshape(-1))
                    a += len(rr)
                continue
        full = root.entries()[0]
        for i, rr in zip(which, rrs, strict=True):
            out[i] = (full, rr)
    return out


#: :func:`entries_at` builds the entries of the rows used alone below this share of a batch.
_PART_SHARE = 0.8


def type_groups(types: NDArray[np.integer]) -> list[tuple[int, NDArray[np.int64]]]:
    """``(type, positions)`` of each distinct value of ``types`` ``(n,)``, increasing: what
    ``[(t, np.flatnonzero(types == t)) for t in np.unique(types)]`` gives, for a list of
    one type (the usual case) by one comparison (``np.unique`` sorts: ten times longer).

    Examples
    --------
    >>> [(t, p.tolist()) for t, p in type_groups(np.array([3, 1, 3], np.int8))]
    [(1, [1]), (3, [0, 2])]
    >>> [(t, p.tolist()) for t, p in type_groups(np.array([4, 4], np.int8))]
    [(4, [0, 1])]
    """
    if not len(types):
        return []
    t0 = types[0]
    if bool((types == t0).all()):
        return [(int(t0), np.arange(len(types), dtype=np.int64))]
    return [(t, np.flatnonzero(types == t)) for t in np.unique(types).tolist()]


def may_own(b: LabelBatch, lo: int, hi: int) -> bool:
    """Whether a batch can own any index in ``lo..hi`` (cheap range test).

    Examples
    --------
    >>> may_own(LabelBatch(0, range(10, 20), {}, 0), 0, 9)
    False
    """
    o = b.owners
    if isinstance(o, range):
        return o.start <= hi and o.stop > lo
    if b.unique and len(o):
        return int(o[0]) <= hi and int(o[-1]) >= lo
    return True


def owner_span(b: LabelBatch) -> tuple[int, int] | None:
    """The first and last owner of a batch of sorted owners (a range or a unique array),
    or None (no owners, or unsorted ones: no cheap span).

    Examples
    --------
    >>> owner_span(LabelBatch(0, range(10, 20), {}, 0))
    (10, 19)
    >>> owner_span(LabelBatch(0, np.array([3, 8]), {}, 0))
    (3, 8)
    """
    o = b.owners
    if isinstance(o, range):
        return (o.start, o.stop - 1) if len(o) else None
    if b.unique and len(o):
        return int(o[0]), int(o[-1])
    return None


def mark_owners(marks: NDArray[np.bool_], b: LabelBatch, rowmask: NDArray[np.bool_] | bool) -> None:
    """Set ``marks[owner]`` for every row of ``b`` selected by ``rowmask`` (owners < len).

    Examples
    --------
    >>> marks = np.zeros(4, bool)
    >>> mark_owners(marks, LabelBatch(0, range(1, 3), {}, 0), True)
    >>> marks.tolist()
    [False, True, True, False]
    """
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


def assign_owners(
    out: NDArray[np.bool_],
    b: LabelBatch,
    values: NDArray[np.bool_] | bool,
    present: NDArray[np.bool_] | bool,
) -> None:
    """``out[owner] = value`` for the rows of a unique batch where the key is present.

    Examples
    --------
    >>> out = np.zeros(3, bool)
    >>> assign_owners(out, LabelBatch(0, np.array([0, 2]), {}, 0), np.array([True, True]), True)
    >>> out.tolist()
    [True, False, True]
    """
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
