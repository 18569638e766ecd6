"""Growable columnar arrays and CSR helpers: the storage primitives of a Model.

Nothing here knows about shapes; everything works on flat numpy arrays.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

__all__ = [
    "Column",
    "csr_gather",
    "csr_lengths",
    "factorize_strings",
    "hash_columns",
    "missing_mask",
    "none_mask",
    "offsets_from_lengths",
    "unique_first",
]


#: Buffers of at least this many bytes grow four-fold instead of two-fold.
_BIG = 1 << 26


class Column:
    """An append-only numpy column with amortised O(1) growth.

    Bulk appends (:meth:`extend`) copy into a numpy buffer that doubles when full, and
    quadruples once it holds 64 MiB: the capacity beyond the rows is never written, so
    the operating system backs it with no memory, while every move of a big buffer
    writes all of it into fresh pages (the costly part of growing a model's corner
    columns);
    single rows (:meth:`append`, :meth:`append_many`) go to a Python list first and are
    moved into the buffer in one copy at the next read, so building shapes one at a time
    costs a list append per row, not a numpy call.

    Parameters
    ----------
    dtype : numpy dtype
        Element type.
    width : int, optional
        Number of components per row (``(n, width)`` storage), 0 for a flat column.

    Examples
    --------
    >>> c = Column(np.float64, 3)
    >>> c.extend([[0, 0, 0], [1, 2, 3]])
    0
    >>> c.append((4.0, 5.0, 6.0))
    2
    >>> c.item(2), c.view().shape, c.item(2)
    ((4.0, 5.0, 6.0), (3, 3), [4.0, 5.0, 6.0])
    """

    __slots__ = ("_buf", "_guards", "_n", "_pending", "_view")

    def __init__(self, dtype: DTypeLike, width: int = 0) -> None:
        shape = (16, width) if width else (16,)
        self._buf = np.empty(shape, dtype=dtype)
        self._n = 0
        self._pending: list[Any] = []
        self._view: NDArray | None = None
        self._guards: list[list[Any]] = []

    def __len__(self) -> int:
        return self._n + len(self._pending)

    @property
    def dtype(self) -> np.dtype:
        """The element type."""
        return self._buf.dtype

    def _flush(self) -> None:
        rows = self._pending
        self._pending = []
        self._extend(np.asarray(rows, dtype=self._buf.dtype))

    def _room(self, k: int) -> tuple[int, int]:
        """Grow the buffer (if needed) to hold ``k`` more rows: ``(start, end)`` of them."""
        start = self._n
        need = start + k
        if need > self._buf.shape[0]:
            grow = 4 if self._buf.nbytes >= _BIG else 2
            cap = max(need, grow * self._buf.shape[0])
            new = np.empty((cap, *self._buf.shape[1:]), dtype=self._buf.dtype)
            new[:start] = self._buf[:start]
            self._buf = new
        return start, need

    def _extend(self, values: NDArray, offset: Any = None) -> int:
        k = values.shape[0] if values.ndim else 1
        start, need = self._room(k)
        if offset is None:
            self._buf[start:need] = values
        else:  # the sum written straight into the buffer (no temporary)
            np.add(values, offset, out=self._buf[start:need], casting="unsafe")
        self._n = need
        self._view = None
        return start

    def extend(self, values: ArrayLike, offset: Any = None) -> int:
        """Append rows (plus ``offset``, when given) and return the index of the first one.

        Parameters
        ----------
        values : array_like, shape (k,) or (k, width)
            The rows.
        offset : scalar or array_like, optional
            Added to the rows as they are stored (``values + offset`` without the
            temporary array: index columns store local indices shifted to the model's).

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.extend([5, 6, 7]), c.extend([8]), c.extend([1, 2], offset=10), c.view()
        (0, 3, 4, array([ 5,  6,  7,  8, 11, 12]))
        """
        if self._pending:
            self._flush()
        if offset is not None:
            values = np.asarray(values)
            if values.dtype != self._buf.dtype:
                values = values.astype(self._buf.dtype)
            return self._extend(values, np.asarray(offset, dtype=self._buf.dtype))
        return self._extend(np.asarray(values, dtype=self._buf.dtype))

    def extend_copies(self, pattern: ArrayLike, copies: int, step: Any = 0, offset: Any = 0) -> int:
        """Append ``copies`` copies of the rows ``pattern``, copy ``i`` plus
        ``offset + i * step``, written straight into the buffer (no tiled temporary);
        return the index of the first row.

        Parameters
        ----------
        pattern : array_like, shape (p,) or (p, width)
            The rows of one copy.
        copies : int
            How many copies (``copies * p`` rows in all, copy after copy).
        step, offset : scalar, optional
            What each copy adds to the previous one's rows, and what the first adds to
            the pattern (index columns: copies of a pattern numbered from its own rows).

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.extend_copies([0, 1], 3, step=2, offset=10), c.view().tolist()
        (0, [10, 11, 12, 13, 14, 15])
        >>> p = Column(np.float64, 2)
        >>> p.extend_copies([[1.0, 2.0]], 2), p.view().tolist()
        (0, [[1.0, 2.0], [1.0, 2.0]])
        >>> c.extend_copies(np.zeros(0, np.int64), 4), len(c)  # an empty pattern: no rows
        (6, 6)
        """
        if self._pending:
            self._flush()
        values = np.asarray(pattern, dtype=self._buf.dtype)
        p = values.shape[0]
        start, need = self._room(p * copies)
        if need == start:  # no copies, or an empty pattern
            return start
        out = self._buf[start:need].reshape(copies, -1)  # a copy per row, flat
        flat = values.reshape(1, -1)
        if not step and not offset:
            out[...] = flat
        else:
            shift = np.asarray(offset, dtype=self._buf.dtype) + np.asarray(
                step, dtype=self._buf.dtype
            ) * np.arange(copies, dtype=self._buf.dtype)
            np.add(flat, shift[:, None], out=out)
        self._n = need
        self._view = None
        return start

    def append_room(self, k: int) -> tuple[int, NDArray]:
        """Append ``k`` rows to be written in place: their first index and a writable
        view of them (``(k,)`` or ``(k, width)``, contiguous, contents undefined until
        written), so that a kernel fills the column without a temporary.

        Examples
        --------
        >>> c = Column(np.float64, 3)
        >>> start, rows = c.append_room(2)
        >>> rows[:] = [[1, 2, 3], [4, 5, 6]]
        >>> start, c.view().tolist()
        (0, [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
        """
        if self._pending:
            self._flush()
        start, need = self._room(int(k))
        self._n = need
        self._view = None
        return start, self._buf[start:need]

    def append(self, row: Any) -> int:
        """Append one row (a scalar, or a tuple of ``width`` values); return its index.

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.append(4), c.append(9), c.view()
        (0, 1, array([4, 9]))
        """
        p = self._pending
        p.append(row)
        return self._n + len(p) - 1

    def append_many(self, rows: list[Any]) -> int:
        """Append a few rows given as a Python list; return the index of the first one.

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.append(1), c.append_many([2, 3]), len(c)
        (0, 1, 3)
        """
        p = self._pending
        start = self._n + len(p)
        p.extend(rows)
        return start

    def item(self, i: int) -> Any:
        """Row ``i`` as a Python value (a tuple or list for rows of width > 0), without a flush.

        Examples
        --------
        >>> c = Column(np.float64, 2)
        >>> c.extend([[0, 1], [2, 3]]), c.item(1), c.item(-1)
        (0, [2.0, 3.0], [2.0, 3.0])
        """
        n = self._n
        if i >= n:
            return self._pending[i - n]
        if i < 0:
            return self.item(len(self) + i)
        return self._buf[i].tolist()

    def items(self, a: int, b: int) -> list[Any]:
        """Rows ``a:b`` as a Python list, without a flush.

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.extend([1, 2, 3]), c.append(4), c.items(1, 4)
        (0, 3, [2, 3, 4])
        """
        n = self._n
        if a >= n:
            return self._pending[a - n : b - n]
        if b <= n:
            return self._buf[a:b].tolist()  # type: ignore[no-any-return]
        return self._buf[a:n].tolist() + self._pending[: b - n]  # type: ignore[no-any-return]

    def last(self) -> Any:
        """The last row as a Python value (for offset columns).

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.extend([0, 3]), c.last()
        (0, 3)
        """
        return self._pending[-1] if self._pending else self._buf[self._n - 1].tolist()

    def reserve(self, n: int) -> None:
        """Make room for ``n`` more rows without further reallocation (the room is not
        written until rows arrive, so an over-estimate costs address space, not memory).

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.reserve(1000)
        >>> c.extend(np.arange(1000)), len(c)
        (0, 1000)
        """
        if self._pending:
            self._flush()
        need = self._n + max(int(n), 0)
        if need > self._buf.shape[0]:
            new = np.empty((need, *self._buf.shape[1:]), dtype=self._buf.dtype)
            new[: self._n] = self._buf[: self._n]
            self._buf = new
            self._view = None

    def truncate(self, n: int) -> None:
        """Drop every row from ``n`` on (used to roll back a failed bulk append).

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.extend([1, 2, 3, 4]), c.truncate(2), c.view()
        (0, None, array([1, 2]))
        """
        if self._pending:
            self._flush()
        self._n = min(n, self._n)
        self._view = None

    def view(self) -> NDArray:
        """Read-only view of the stored rows (valid until the next append).

        Returns
        -------
        ndarray, shape (n,) or (n, width)
            The rows, not writeable.

        Examples
        --------
        >>> c = Column(np.float64, 3)
        >>> v = c.extend([[1, 2, 3]]) or c.view()
        >>> v.shape, v.flags.writeable
        ((1, 3), False)
        """
        if self._pending:
            self._flush()
        if self._view is None:
            v = self._buf[: self._n]
            v.flags.writeable = False
            self._view = v
        return self._view

    def writable(self) -> NDArray:
        """Writable view of the stored rows (for columns that are set later, e.g. materials).

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.extend([0, 0, 0])
        0
        >>> c.writable()[1] = 7
        >>> c.view()
        array([0, 7, 0])
        """
        if self._pending:
            self._flush()
        if self._guards:
            self._save_guarded()
        self._view = None
        return self._buf[: self._n]

    def guard(self) -> list[Any]:
        """A mark to :meth:`rewind` to, made without copying: the rows are copied only
        when :meth:`writable` is first called while the mark is held (a transaction
        that never rewrites the column copies nothing). :meth:`release` the mark
        when done.

        Returns
        -------
        list
            The mark: ``[rows now, saved copy or None]``.

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.extend([1, 2, 3])
        0
        >>> mark = c.guard()
        >>> c.writable()[0] = 9
        >>> c.extend([4]), c.rewind(mark), c.release(mark), c.view().tolist()
        (3, None, None, [1, 2, 3])
        """
        mark: list[Any] = [len(self), None]
        self._guards.append(mark)
        return mark

    def release(self, mark: list[Any]) -> None:
        """Stop holding a mark of :meth:`guard` (no copy is made for it any more).

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.extend([1, 2])
        0
        >>> mark = c.guard()
        >>> c.release(mark)
        >>> c.writable()[0] = 5  # no mark held: nothing copied
        >>> mark[1] is None, c.view().tolist()
        (True, [5, 2])
        """
        self._guards = [g for g in self._guards if g is not mark]

    def rewind(self, mark: list[Any]) -> None:
        """Back to the rows of a mark of :meth:`guard`: those appended since dropped,
        those rewritten in place restored.

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.extend([1, 2])
        0
        >>> mark = c.guard()
        >>> c.extend([3]), c.rewind(mark), c.view().tolist()  # nothing rewritten: no copy
        (2, None, [1, 2])
        >>> c.release(mark)
        """
        if mark[1] is None:
            self.truncate(mark[0])
        else:
            self.restore(mark[1])

    def _save_guarded(self) -> None:
        todo = [g for g in self._guards if g[1] is None]
        if todo:
            rows = self._buf[: max(g[0] for g in todo)].copy()
            for g in todo:
                g[1] = rows[: g[0]]

    def copy(self) -> NDArray:
        """A copy of the stored rows (for snapshots).

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.extend([1, 2])
        0
        >>> saved = c.copy()
        >>> c.append(3), saved
        (2, array([1, 2]))
        """
        return self.view().copy()

    def restore(self, rows: NDArray) -> None:
        """Replace the stored rows by ``rows`` (the inverse of :meth:`copy`).

        Examples
        --------
        >>> c = Column(np.int64)
        >>> c.extend([1, 2])
        0
        >>> saved = c.copy()
        >>> c.extend([3, 4]), c.restore(saved), c.view()
        (2, None, array([1, 2]))
        """
        self.truncate(0)
        self._extend(np.asarray(rows, dtype=self._buf.dtype))


_NONE = np.array(None, dtype=object)


def none_mask(a: NDArray[Any]) -> NDArray[np.bool_]:
    """Elementwise ``x is None`` of an object array (one C loop).

    Examples
    --------
    >>> none_mask(np.array(["a", None, 1.5], dtype=object)).tolist()
    [False, True, False]
    """
    return np.asarray(np.equal(a, _NONE), dtype=bool)


def missing_mask(a: ArrayLike) -> NDArray[np.bool_]:
    """Elementwise "no value": None or NaN, as :meth:`pgcad.ShapeList.label_values` gives
    where a label is absent (an object array with None, or all NaN when no shape has it).

    Examples
    --------
    >>> missing_mask(np.array(["a", None, float("nan")], dtype=object)).tolist()
    [False, True, True]
    >>> missing_mask(np.full(2, np.nan)).tolist()
    [True, True]
    """
    v = np.asarray(a)
    if v.dtype.kind == "f":
        return np.isnan(v)
    if v.dtype.kind == "O":
        return none_mask(v) | np.asarray(np.not_equal(v, v), dtype=bool)
    return np.zeros(v.shape, dtype=bool)


def factorize_strings(values: Sequence[str | None]) -> tuple[NDArray[np.int64], list[str]]:
    """Codes of strings numbered by first appearance (``None``: -1) and the distinct
    strings: a dict lookup per value (``dict.fromkeys`` runs at C speed), much faster than
    sorting the strings.

    Examples
    --------
    >>> factorize_strings(["b", None, "a", "b"])
    (array([ 0, -1,  1,  0]), ['b', 'a'])
    """
    firsts = dict.fromkeys(values)  # in order of first appearance
    firsts.pop(None, None)
    distinct: list[str] = list(firsts)  # type: ignore[arg-type]
    code_of: dict[Any, int] = dict(zip(distinct, range(len(distinct)), strict=True))
    code_of[None] = -1
    return np.fromiter(map(code_of.__getitem__, values), np.int64, len(values)), distinct


_HASH_MULTIPLIERS = (0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F, 0x165667B19E3779F9)


def hash_columns(columns: Sequence[ArrayLike]) -> NDArray[np.uint64]:
    """One 64-bit hash per row of integer columns (multiply and xor-shift per column), to
    group rows with a single sort. Equal rows hash alike; callers that need exact classes
    check for collisions.

    Examples
    --------
    >>> h = hash_columns([np.array([1, 2, 1]), np.array([5, 5, 5])])
    >>> bool(h[0] == h[2]), bool(h[0] == h[1])
    (True, False)
    """
    h: NDArray[np.uint64] | None = None
    with np.errstate(over="ignore"):
        for j, col in enumerate(columns):
            c = np.ascontiguousarray(col, dtype=np.int64).view(np.uint64)
            h = np.zeros(len(c), dtype=np.uint64) if h is None else h
            h = (h ^ c) * np.uint64(_HASH_MULTIPLIERS[j % len(_HASH_MULTIPLIERS)])
            h ^= h >> np.uint64(29)
    return np.zeros(0, dtype=np.uint64) if h is None else h


def offsets_from_lengths(lengths: ArrayLike) -> NDArray[np.int64]:
    """CSR offsets (length ``n + 1``) from ``n`` row lengths.

    Examples
    --------
    >>> offsets_from_lengths([3, 0, 2]).tolist()
    [0, 3, 3, 5]
    """
    lengths = np.asarray(lengths, dtype=np.int64)
    out = np.empty(len(lengths) + 1, dtype=np.int64)
    out[0] = 0
    np.cumsum(lengths, out=out[1:])
    return out


def csr_lengths(offsets: NDArray[np.int64], rows: NDArray[np.int64]) -> NDArray[np.int64]:
    """Lengths of the given CSR rows.

    Parameters
    ----------
    offsets : ndarray of int64, shape (n + 1,)
        CSR offsets.
    rows : ndarray of int64, shape (k,)
        Row numbers.

    Returns
    -------
    ndarray of int64, shape (k,)
        ``offsets[rows + 1] - offsets[rows]``.

    Examples
    --------
    >>> csr_lengths(np.array([0, 3, 4, 8]), np.array([2, 0]))
    array([4, 3])
    """
    return offsets[rows + 1] - offsets[rows]


def csr_gather(
    offsets: NDArray[np.int64], values: NDArray, rows: ArrayLike
) -> tuple[NDArray, NDArray[np.int64]]:
    """Concatenate the CSR rows ``rows``; also return, per element, its position in ``rows``.

    Parameters
    ----------
    offsets : (n + 1,) int64
        CSR offsets.
    values : (m, ...) array
        CSR values (int64 values, and points ``(m, 2)`` float64 or int32, C-ordered, are
        gathered in one pass of the Rust core).
    rows : (k,) int
        Rows to gather, in order (repeats allowed).

    Returns
    -------
    gathered : (total, ...) array
    owner : (total,) int64
        Index into ``rows`` of the row each element came from.

    Examples
    --------
    >>> off = np.array([0, 2, 5]); val = np.array([10, 11, 20, 21, 22])
    >>> g, o = csr_gather(off, val, np.array([1, 0]))
    >>> g.tolist(), o.tolist()
    ([20, 21, 22, 10, 11], [0, 0, 0, 1, 1])
    """
    rows = np.asarray(rows, dtype=np.int64)
    if offsets.dtype == np.int64 and values.flags.c_contiguous:
        from pgcad import _core  # one pass; reads only the offsets of ``rows``

        if values.dtype == np.int64 and values.ndim == 1:
            return _core.csr_gather(offsets, values, rows)
        if values.ndim == 2 and values.shape[1] == 2 and values.dtype in (np.float64, np.int32):
            # points: an int32 pair as one 8-byte value, a float64 one as two
            flat = values.view(np.int64).reshape(-1)
            if values.dtype == np.int32:
                g, owner = _core.csr_gather(offsets, flat, rows)
                return g.view(np.int32).reshape(-1, 2), owner
            g, owner = _core.gather_pairs(offsets, flat, rows)
            return g.view(np.float64).reshape(-1, 2), owner
    starts = offsets[rows]
    lengths = offsets[rows + 1] - starts
    total = int(lengths.sum())
    owner = np.repeat(np.arange(len(rows), dtype=np.int64), lengths)
    if total == 0:
        return values[:0], owner
    run_starts = np.cumsum(lengths) - lengths
    idx = np.arange(total, dtype=np.int64) - np.repeat(run_starts - starts, lengths)
    return values[idx], owner


def unique_first(ids: ArrayLike, bound: int | None = None) -> NDArray[np.int64]:
    """Positions of the first occurrence of each distinct id, in order of first appearance.

    Runs in O(n) in the Rust core (a mark array of size ``bound``).

    Parameters
    ----------
    ids : (n,) int64
        Non-negative ids.
    bound : int, optional
        An upper bound (exclusive) of the ids; computed when omitted.

    Examples
    --------
    >>> unique_first([5, 3, 5, 1, 3]).tolist()
    [0, 1, 3]
    """
    from pgcad import _core

    ids = np.ascontiguousarray(ids, dtype=np.int64)
    if len(ids) == 0:
        return np.zeros(0, dtype=np.int64)
    if bound is None:
        bound = int(ids.max()) + 1
    return _core.unique_first(ids, int(bound))
