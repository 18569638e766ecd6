"""One shape's labels in O(1), whatever the history of the model.

Two structures serve the per-shape API (``shape.add_label``, ``shape.labels``):

- :class:`ShapeRows` keeps the labels added one shape at a time as dicts indexed by owner, and
  shows them to the vectorized paths as a few :class:`~pgcad.labels.LabelBatch` segments;
- :class:`OwnerIndex` files every batch of one shape type under the buckets of
  ``2**BUCKET_BITS`` consecutive indices its owners fall in, so that one shape's labels are
  looked up among the few batches touching its bucket, not among every batch of the model.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from pgcad.labels.batch import LabelBatch
from pgcad.labels.columns import sparse_columns
from pgcad.labels.values import LabelValue

__all__ = ["BUCKET_BITS", "OwnerIndex", "ShapeRows", "owner_buckets"]

#: Shapes ``i`` and ``j`` share an index bucket when ``i >> BUCKET_BITS == j >> BUCKET_BITS``.
BUCKET_BITS = 6


class ShapeRows:
    """The labels added one shape at a time to shapes of one type.

    Adding and reading one shape's labels are dict and list operations (O(1)). The
    vectorized paths see the labels as :class:`~pgcad.labels.LabelBatch` segments, frozen
    on demand and merged like a binary counter (a segment is merged into the one before it
    while that one is not larger), so ``n`` labels make O(log n) batches and each label is
    rebuilt O(log n) times, however writes and vectorized reads interleave.

    Examples
    --------
    >>> rows = ShapeRows(0)
    >>> rows.add(7, 0, {"Kind": "post"}); rows.add(3, 1, {"Kind": "rail"}); rows.add(7, 2, {})
    >>> rows.of(7)
    [(0, {'Kind': 'post'}), (2, {})]
    >>> [b.owners.tolist() for b in rows.batches()]
    [[3, 7, 7]]
    >>> rows.add(8, 3, {"Kind": "post"}); rows.add(4, 4, {})
    >>> [len(b.owners) for b in rows.batches()]
    [3, 2]
    """

    __slots__ = ("by_owner", "data", "owners", "segments", "seqs", "shape_type")

    def __init__(self, shape_type: int) -> None:
        self.shape_type = shape_type
        self.owners: list[int] = []
        self.seqs: list[int] = []
        self.data: list[dict[str, LabelValue]] = []
        #: owner -> its rows (positions in the lists above), oldest first
        self.by_owner: dict[int, list[int]] = {}
        #: ``(start, stop, batch)``: rows ``start:stop`` frozen into one batch
        self.segments: list[tuple[int, int, LabelBatch]] = []

    def __len__(self) -> int:
        return len(self.data)

    def add(self, index: int, seq: int, data: dict[str, LabelValue]) -> None:
        """Append one label (checked values, handed over) of shape ``index``.

        Parameters
        ----------
        index : int
            The shape.
        seq : int
            The label's age.
        data : dict of str to label value
            The values (kept as given: the caller does not change them afterwards).

        Examples
        --------
        >>> rows = ShapeRows(0)
        >>> rows.add(4, 0, {"A": 1}); rows.add(4, 1, {"B": 2})
        >>> len(rows), rows.of(4)
        (2, [(0, {'A': 1}), (1, {'B': 2})])
        """
        r = len(self.data)
        self.owners.append(index)
        self.seqs.append(seq)
        self.data.append(data)
        rows = self.by_owner.get(index)
        if rows is None:
            self.by_owner[index] = [r]
        else:
            rows.append(r)

    def of(self, index: int) -> list[tuple[int, dict[str, LabelValue]]]:
        """``(seq, values)`` of every label of shape ``index``, oldest first.

        Examples
        --------
        >>> rows = ShapeRows(0)
        >>> rows.add(2, 5, {"A": "x"})
        >>> rows.of(2), rows.of(3)
        ([(5, {'A': 'x'})], [])
        """
        rows = self.by_owner.get(index)
        if rows is None:
            return []
        seqs, data = self.seqs, self.data
        return [(seqs[r], data[r]) for r in rows]

    def batches(self) -> list[LabelBatch]:
        """The labels as batches (freezes the labels added since the last call).

        Examples
        --------
        >>> rows = ShapeRows(1)
        >>> rows.add(9, 0, {"A": "x"}); rows.add(2, 1, {"A": "y"})
        >>> (b,) = rows.batches()
        >>> b.shape_type, b.owners.tolist(), b.row_dict(0)
        (1, [2, 9], {'A': 'y'})
        """
        segs = self.segments
        n = len(self.data)
        frozen = segs[-1][1] if segs else 0
        if frozen < n:
            start = frozen
            while segs and segs[-1][1] - segs[-1][0] <= n - start:
                start = segs.pop()[0]
            segs.append((start, n, self._segment(start, n)))
        return [b for _, _, b in segs]

    def _segment(self, a: int, b: int) -> LabelBatch:
        owners = np.array(self.owners[a:b], dtype=np.int64)
        seqs = np.array(self.seqs[a:b], dtype=np.int64)
        order = np.argsort(owners, kind="stable")  # a shape's rows stay oldest first
        owners, seqs = owners[order], seqs[order]
        data = self.data
        rows = [data[a + i] for i in order.tolist()]
        unique = bool(len(owners) < 2 or np.all(owners[1:] > owners[:-1]))
        out = LabelBatch(self.shape_type, owners, sparse_columns(rows), seqs, unique)
        out.row_data = rows
        return out

    def truncate(self, n: int) -> None:
        """Forget every label from the ``n``-th on (a rollback).

        Examples
        --------
        >>> rows = ShapeRows(0)
        >>> rows.add(1, 0, {"A": 1}); rows.add(1, 1, {"A": 2}); rows.add(5, 2, {})
        >>> rows.truncate(1)
        >>> len(rows), rows.of(1), rows.of(5)
        (1, [(0, {'A': 1})], [])
        """
        for r in range(len(self.data) - 1, n - 1, -1):
            o = self.owners[r]
            rows = self.by_owner[o]
            rows.pop()
            if not rows:
                del self.by_owner[o]
        del self.owners[n:], self.seqs[n:], self.data[n:]
        while self.segments and self.segments[-1][1] > n:
            self.segments.pop()


def owner_buckets(b: LabelBatch) -> list[int] | range:
    """The index buckets (``index >> BUCKET_BITS``) that the owners of a batch fall in.

    Examples
    --------
    >>> owner_buckets(LabelBatch(0, range(60, 200), {}, 0))
    range(0, 4)
    >>> owner_buckets(LabelBatch(0, np.array([5, 6, 700]), {}, 0))
    [0, 10]
    """
    o = b.owners
    if isinstance(o, range):
        if not len(o):
            return []
        return range(o.start >> BUCKET_BITS, ((o.stop - 1) >> BUCKET_BITS) + 1)
    if not len(o):
        return []
    bk = o >> BUCKET_BITS
    if b.unique:
        return bk[np.r_[True, bk[1:] != bk[:-1]]].tolist()  # type: ignore[no-any-return]
    return np.unique(bk).tolist()  # type: ignore[no-any-return]


class OwnerIndex:
    """Which batches of one shape type may own a shape: positions of batches (in their
    type's list) filed by index bucket, with each batch's owner span. Batches are filed
    lazily, as reads come; filing costs O(buckets touched) per batch, at most its rows.

    Examples
    --------
    >>> batches = [LabelBatch(0, range(0, 100), {}, 0), LabelBatch(0, np.array([70]), {}, 1)]
    >>> idx = OwnerIndex()
    >>> [b.seq for b in idx.candidates(batches, 70)], [b.seq for b in idx.candidates(batches, 5)]
    ([0, 1], [0])
    """

    __slots__ = ("buckets", "filed", "hi", "lo")

    def __init__(self) -> None:
        self.buckets: dict[int, list[int]] = {}
        self.filed = 0
        self.lo: list[int] = []
        self.hi: list[int] = []

    def _file(self, batches: list[LabelBatch]) -> None:
        buckets = self.buckets
        for k in range(self.filed, len(batches)):
            b = batches[k]
            o = b.owners
            if isinstance(o, range):
                lo, hi = o.start, o.stop - 1
            elif not len(o):
                lo, hi = 0, -1
            elif b.unique:
                lo, hi = int(o[0]), int(o[-1])
            else:
                lo, hi = int(o.min()), int(o.max())
            self.lo.append(lo)
            self.hi.append(hi)
            for bk in owner_buckets(b):
                lst = buckets.get(bk)
                if lst is None:
                    buckets[bk] = [k]
                else:
                    lst.append(k)
        self.filed = len(batches)

    def candidates(self, batches: list[LabelBatch], index: int) -> Iterator[LabelBatch]:
        """The batches of ``batches`` (this index's list) whose owner span holds ``index``.

        Examples
        --------
        >>> batches = [LabelBatch(0, range(0, 10), {}, 0), LabelBatch(0, range(500, 600), {}, 1)]
        >>> [b.seq for b in OwnerIndex().candidates(batches, 550)]
        [1]
        """
        if self.filed < len(batches):
            self._file(batches)
        lo, hi = self.lo, self.hi
        for k in self.buckets.get(index >> BUCKET_BITS, ()):
            if lo[k] <= index <= hi[k]:
                yield batches[k]

    def truncate(self, batches: list[LabelBatch], n: int) -> None:
        """Unfile the batches from position ``n`` on (call before removing them).

        Examples
        --------
        >>> batches = [LabelBatch(0, range(0, 10), {}, 0), LabelBatch(0, range(5, 8), {}, 1)]
        >>> idx = OwnerIndex()
        >>> len(list(idx.candidates(batches, 6)))
        2
        >>> idx.truncate(batches, 1)
        >>> del batches[1:]
        >>> [b.seq for b in idx.candidates(batches, 6)]
        [0]
        """
        for k in range(min(self.filed, len(batches)) - 1, n - 1, -1):
            for bk in owner_buckets(batches[k]):
                lst = self.buckets[bk]
                lst.pop()
                if not lst:
                    del self.buckets[bk]
        self.filed = min(self.filed, n)
        del self.lo[self.filed :], self.hi[self.filed :]
