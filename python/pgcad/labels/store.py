"""The label store of a model: every label of every shape, by shape type.

Bulk writes (operations, importers) add one :class:`~pgcad.labels.LabelBatch` each;
per-shape writes go to :class:`~pgcad.labels.shape_index.ShapeRows`. Reads come two ways:
vectorized over many shapes (``labeled``, ``F.label``, exporters), batch by batch; or one
shape at a time (``shape.labels``) through an :class:`~pgcad.labels.shape_index.OwnerIndex`,
in time independent of the number of shapes and batches in the model.
"""

from __future__ import annotations

import itertools
import operator
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import csr_gather
from pgcad.labels.batch import (
    LabelBatch,
    assign_owners,
    entries_at,
    mark_owners,
    may_own,
    owner_span,
    type_groups,
)
from pgcad.labels.columns import (
    LabelColumn,
    column_from_array,
    latest_values,
    sparse_columns,
)
from pgcad.labels.entries import KeyNumbers, LabelEntries, ShapeLabelEntries
from pgcad.labels.shape_index import OwnerIndex, ShapeRows
from pgcad.labels.values import Label, LabelValue, check_key, normalize_value

__all__ = ["LabelSnapshot", "LabelStore"]

_seq_of = operator.itemgetter(0)
_Ints = NDArray[np.int64]
#: Where values live: ``(batch, positions, rows)`` parts (see :meth:`LabelStore.latest`).
_Parts = list[tuple[LabelBatch, _Ints, _Ints]]


@dataclass(frozen=True)
class LabelSnapshot:
    """What :meth:`LabelStore.restore` goes back to.

    The number of batches and of per-shape labels of each shape type, and of keys, when
    :meth:`LabelStore.snapshot` was taken.

    Examples
    --------
    >>> store = LabelStore()
    >>> _ = store.add_batch(0, range(2), {"K": 1})
    >>> store.snapshot()
    LabelSnapshot(batches={0: 1}, rows={}, keys=1)
    """

    batches: dict[int, int]
    rows: dict[int, int]
    keys: int


class LabelStore:
    """All labels of one model: lists of :class:`LabelBatch` per shape type, and the
    labels added one shape at a time.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
    >>> a.add_label(Kind="post")
    >>> _ = m.labels.add_batch(0, range(0, 2), {"Level": np.array([1, 2])})
    >>> [lab.to_dict() for lab in m.labels.labels_of(0, 0)]
    [{'Kind': 'post'}, {'Level': 1}]
    >>> m.labels.values(np.zeros(2, np.int8), np.arange(2), "Level").tolist()
    [1.0, 2.0]
    """

    def __init__(self) -> None:
        self.batches: dict[int, list[LabelBatch]] = {}
        #: per shape type, the labels added one shape at a time
        self.rows: dict[int, ShapeRows] = {}
        self._index: dict[int, OwnerIndex] = {}
        self._seq = itertools.count()
        self.keys: dict[str, None] = {}

    def next_seq(self) -> int:
        """A new label age (sequence number): later labels win.

        Examples
        --------
        >>> store = LabelStore()
        >>> store.next_seq(), store.next_seq()
        (0, 1)
        """
        return next(self._seq)

    def add_batch(
        self,
        shape_type: int,
        owners: range | NDArray[np.int64],
        columns: Mapping[str, Any],
    ) -> LabelBatch | None:
        """Label ``owners`` (one label each) with ``columns``.

        Parameters
        ----------
        shape_type : int
        owners : range or ndarray of int64, shape (n,)
            The shapes (repeats: the first one's values are kept).
        columns : mapping of str to a scalar or an ndarray of shape (n,)
            One value for all, or one per owner.

        Returns
        -------
        LabelBatch or None
            None when there is nothing to add.

        Examples
        --------
        >>> store = LabelStore()
        >>> b = store.add_batch(3, np.array([5, 2]), {"Side": np.array(["b", "a"]), "Op": "E"})
        >>> b.owner_array().tolist(), store.labels_of(3, 5)
        ([2, 5], [Label({'Side': 'b', 'Op': 'E'})])
        """
        n = len(owners)
        if n == 0 or not columns:
            return None
        cols: dict[str, LabelColumn] = {}
        if not isinstance(owners, range):
            owners = np.asarray(owners, dtype=np.int64)
            # owners already sorted and unique (the usual case) keep their order
            if not bool(np.all(owners[1:] > owners[:-1])):
                order = np.argsort(owners, kind="stable")
                owners = owners[order]
                keep = np.ones(n, dtype=bool)
                keep[1:] = owners[1:] != owners[:-1]
                for k, v in columns.items():
                    check_key(k)
                    if isinstance(v, np.ndarray):
                        v = v[order][keep]
                    cols[k] = column_from_array(v, int(keep.sum()))
                owners = owners[keep]
        if not cols:
            for k, v in columns.items():
                check_key(k)
                cols[k] = column_from_array(v, n)
        batch = LabelBatch(shape_type, owners, cols, self.next_seq())
        self._append(batch)
        return batch

    def add_columns(
        self,
        shape_type: int,
        owners: range | NDArray[np.int64],
        columns: Mapping[str, LabelColumn],
    ) -> LabelBatch | None:
        """Label ``owners`` (one label each) with ready-made columns of ``len(owners)`` rows.

        The columns come from :func:`~pgcad.labels.columns.array_column`,
        :func:`~pgcad.labels.columns.sparse_columns` or
        :func:`~pgcad.labels.columns.const_column`: the fastest path for importers. Array
        owners must be sorted and unique.

        Examples
        --------
        >>> from pgcad.labels.columns import array_column, const_column
        >>> store = LabelStore()
        >>> height = array_column(np.array([3.0, np.nan]))
        >>> cols = {"Height": height, "Kind": const_column("Building")}
        >>> _ = store.add_columns(3, range(2), cols)
        >>> store.labels_of(3, 1)
        [Label({'Kind': 'Building'})]
        """
        if len(owners) == 0 or not columns:
            return None
        for k in columns:
            check_key(k)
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
        """Label each owner with its own mapping (keys may differ between rows).

        Examples
        --------
        >>> store = LabelStore()
        >>> _ = store.add_rows(3, np.array([0, 1]), [{"building": "yes"}, {"highway": "primary"}])
        >>> store.labels_of(3, 1)
        [Label({'highway': 'primary'})]
        """
        if len(rows) == 0:
            return None
        if len(rows) == 1 and len(owners) == 1:  # one shape's label: no batch, no arrays
            self.add_label(shape_type, int(owners[0]), rows[0])
            return None
        keys: set[Any] = set()
        for r in rows:
            if type(r) is not dict and not isinstance(r, Mapping):
                raise TypeError(f"a label must be a mapping, not {type(r).__name__}")
            keys.update(r)
        for k in keys:  # each distinct key once
            check_key(k)
        cols = sparse_columns(rows)
        owners = np.asarray(owners, dtype=np.int64)
        unique = bool(len(owners) < 2 or np.all(np.diff(owners) > 0))
        batch = LabelBatch(shape_type, owners, cols, self.next_seq(), unique)
        self._append(batch)
        return batch

    def _append(self, batch: LabelBatch) -> None:
        self.batches.setdefault(batch.shape_type, []).append(batch)
        self.keys.update(dict.fromkeys(batch.cols))  # (in C: copies repeat hundreds of keys)

    def of_type(self, shape_type: int) -> list[LabelBatch]:
        """Every batch of a shape type, the per-shape labels included (as merged batches).

        Examples
        --------
        >>> store = LabelStore()
        >>> _ = store.add_batch(0, range(4), {"Kind": "post", "Level": np.array([1, 2, 3, 4])})
        >>> store.add_label(0, 9, {"Kind": "rail"})
        >>> [b.owner_array().tolist() for b in store.of_type(0)]
        [[0, 1, 2, 3], [9]]
        """
        t = int(shape_type)
        lst = self.batches.get(t, [])
        rows = self.rows.get(t)
        if rows is None or not len(rows):
            return lst
        return lst + rows.batches()

    # -- rollback ---------------------------------------------------------------
    def snapshot(self) -> LabelSnapshot:
        """A mark to :meth:`restore` to: what the store holds now.

        Examples
        --------
        >>> store = LabelStore()
        >>> store.add_label(0, 1, {"K": 1})
        >>> mark = store.snapshot()
        >>> _ = store.add_batch(0, range(3), {"J": "x"}); store.add_label(0, 1, {"K": 2})
        >>> store.restore(mark)
        >>> store.labels_of(0, 1), list(store.keys)
        ([Label({'K': 1})], ['K'])
        """
        return LabelSnapshot(
            {t: len(lst) for t, lst in self.batches.items()},
            {t: len(r) for t, r in self.rows.items()},
            len(self.keys),
        )

    def restore(self, snapshot: LabelSnapshot) -> None:
        """Forget every label added after ``snapshot`` (the rollback of a failed operation).

        Batches, per-shape labels and the keys first met since are all forgotten.

        Examples
        --------
        >>> store = LabelStore()
        >>> _ = store.add_batch(0, range(4), {"Kind": "post", "Level": np.array([1, 2, 3, 4])})
        >>> mark = store.snapshot()
        >>> _ = store.add_batch(0, range(2), {"New": True})
        >>> store.restore(mark)
        >>> list(store.keys), len(store.of_type(0))
        (['Kind', 'Level'], 1)
        """
        for t, lst in self.batches.items():
            n = snapshot.batches.get(t, 0)
            if n < len(lst):
                idx = self._index.get(t)
                if idx is not None:
                    idx.truncate(lst, n)
                del lst[n:]
        for t, rows in self.rows.items():
            rows.truncate(snapshot.rows.get(t, 0))
        for k in list(self.keys)[snapshot.keys :]:
            del self.keys[k]

    def truncate(self, snapshot: LabelSnapshot) -> None:
        """The same as :meth:`restore` (the name ``Model.transaction`` calls).

        Examples
        --------
        >>> store = LabelStore()
        >>> _ = store.add_batch(0, range(4), {"Kind": "post", "Level": np.array([1, 2, 3, 4])})
        >>> mark = store.snapshot()
        >>> store.add_label(0, 1, {"Kind": "rail"})
        >>> store.truncate(mark)
        >>> store.labels_of(0, 1)
        [Label({'Kind': 'post', 'Level': 2})]
        """
        self.restore(snapshot)

    # -- per shape --------------------------------------------------------------
    def add_label(self, shape_type: int, index: int, label: Mapping[str, Any]) -> None:
        """Give shape ``index`` of ``shape_type`` one more label (amortised O(1): no batch,
        no array; the vectorized paths see it as part of a few merged batches).

        Examples
        --------
        >>> store = LabelStore()
        >>> store.add_label(0, 5, {"Kind": "post", "Gone": None})
        >>> store.labels_of(0, 5)
        [Label({'Kind': 'post'})]
        """
        if type(label) is not dict and not isinstance(label, Mapping):
            raise TypeError(f"a label must be a mapping, not {type(label).__name__}")
        data: dict[str, LabelValue] = {}
        keys = self.keys
        for k, v in label.items():
            if k not in keys:
                check_key(k)
                keys[k] = None
            if v is not None:
                data[k] = normalize_value(v, k)
        shape_type = int(shape_type)
        rows = self.rows.get(shape_type)
        if rows is None:
            rows = self.rows[shape_type] = ShapeRows(shape_type)
        rows.add(int(index), next(self._seq), data)

    def labels_of(self, shape_type: int, index: int) -> list[Label]:
        """The labels of one shape, oldest first (independent of the model's size).

        Examples
        --------
        >>> store = LabelStore()
        >>> _ = store.add_batch(3, range(10), {"Location": "Side"})
        >>> store.add_label(3, 4, {"Height": 3.5})
        >>> store.labels_of(3, 4), store.labels_of(3, 12)
        ([Label({'Location': 'Side'}), Label({'Height': 3.5})], [])
        """
        rows = self.rows.get(shape_type)
        found = rows.of(index) if rows is not None else []
        batches = self.batches.get(shape_type)
        if batches:
            idx = self._index.get(shape_type)
            if idx is None:
                idx = self._index[shape_type] = OwnerIndex()
            for b in idx.candidates(batches, index):
                for r in b.rows_of(index):
                    found.append((b.row_seq(r), b.row_dict(r)))
            if len(found) > 1:
                found.sort(key=_seq_of)
        return [Label.wrap(d) for _, d in found]

    # -- vectorized -------------------------------------------------------------
    def match(
        self, types: NDArray[np.int8], idx: NDArray[np.int64], pairs: Mapping[str, LabelValue]
    ) -> NDArray[np.bool_]:
        """For each shape, whether one of its labels holds every pair.

        Parameters
        ----------
        types : ndarray of int8, shape (n,)
        idx : ndarray of int64, shape (n,)
        pairs : mapping of str to label value

        Returns
        -------
        ndarray of bool, shape (n,)

        Examples
        --------
        >>> store = LabelStore()
        >>> _ = store.add_batch(0, range(4), {"Kind": "post", "Level": np.array([1, 2, 3, 4])})
        >>> store.match(np.zeros(5, np.int8), np.arange(5), {"Kind": "post", "Level": 2})
        array([False,  True, False, False, False])
        """
        pairs = {k: normalize_value(v, k) for k, v in pairs.items()}
        out = np.zeros(len(idx), dtype=bool)
        for t, sel in type_groups(types):
            sub = idx[sel]
            lo, hi = (int(sub.min()), int(sub.max())) if len(sub) else (0, -1)
            owning = [b for b in self.of_type(int(t)) if may_own(b, lo, hi)]
            batches = [(b, b.match_mask(pairs) if pairs else True) for b in owning]
            batches = [(b, rm) for b, rm in batches if rm is not False]
            if not batches:
                continue
            bound = int(sub.max()) + 1
            if len(sub) * 16 >= bound:
                # Dense query: mark matching owners once, then gather (O(arena + n)).
                marks = np.zeros(bound, dtype=bool)
                for b, rm in batches:
                    mark_owners(marks, b, rm)
                out[sel] = marks[sub]
            else:
                hit = np.zeros(len(sel), dtype=bool)
                for b, rm in batches:
                    hit |= b.locate(sub, rm) >= 0
                out[sel] = hit
        return out

    def latest(
        self, types: NDArray[np.int8], idx: NDArray[np.int64], key: str
    ) -> tuple[_Parts, NDArray[np.bool_]]:
        """Where each shape's most recent value of ``key`` lives.

        Returns
        -------
        parts : list of (LabelBatch, ndarray of int64, ndarray of int64)
            ``(batch, positions, rows)``: the shapes at ``positions`` take their value from
            ``rows`` of ``batch`` (later batches win).
        has : ndarray of bool, shape (n,)
            The shapes that have the key at all.

        Examples
        --------
        >>> store = LabelStore()
        >>> _ = store.add_batch(0, range(4), {"Kind": "post", "Level": np.array([1, 2, 3, 4])})
        >>> store.add_label(0, 2, {"Level": 30})
        >>> parts, has = store.latest(np.zeros(5, np.int8), np.arange(5), "Level")
        >>> [(pos.tolist(), rows.tolist()) for _, pos, rows in parts], has.tolist()
        ([([0, 1, 3], [0, 1, 3]), ([2], [0])], [True, True, True, True, False])
        """
        return self.latest_many(types, idx, [key])[key]

    def latest_many(
        self, types: NDArray[np.int8], idx: NDArray[np.int64], keys: Iterable[str]
    ) -> dict[str, tuple[_Parts, NDArray[np.bool_]]]:
        """:meth:`latest` of several keys at once: each batch locates its rows once.

        Returns
        -------
        dict of str to (parts, has)
            For each key, what :meth:`latest` returns.

        Examples
        --------
        >>> store = LabelStore()
        >>> _ = store.add_batch(0, range(4), {"Kind": "post", "Level": np.array([1, 2, 3, 4])})
        >>> out = store.latest_many(np.zeros(2, np.int8), np.arange(2), ["Kind", "Gone"])
        >>> out["Kind"][1].tolist(), out["Gone"]
        ([True, True], ([], array([False, False])))
        """
        keys = list(dict.fromkeys(keys))
        want = set(keys)
        winner = {k: np.full(len(idx), -1, dtype=np.int64) for k in keys}
        found: dict[str, _Parts] = {k: [] for k in keys}
        for b, sel in self._owning(types, idx, lambda b: any(k in b.cols for k in keys)):
            sub = idx[sel]
            cols = b.cols  # often hundreds of keys (imported tags): look the few up
            if len(cols) < len(keys):
                ks = [k for k in cols if k in want]
            else:
                ks = [k for k in keys if k in cols]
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
        keymap, ar = KeyNumbers(), np.zeros(0, np.int64)
        # per batch: the entries' shapes, label ages, labels, keys, value numbers
        parts: list[list[NDArray[np.int64]]] = [[] for _ in range(5)]
        pos_p, seq_p, lab_p, key_p, ref_p = parts
        # values and tokens stay in their batches' pools (each once): numbers gathered
        pools: list[LabelEntries] = []
        base_of: dict[int, int] = {}
        pooled = n_labels = 0
        for sel, hit, rows, b, e, rr in self._hit_entries(types, idx):
            gkey = keymap.of(e.keys)
            if len(ar) < len(e.col):  # entry numbers, a prefix per batch (no arange each)
                ar = np.arange(2 * len(e.col), dtype=np.int64)
            ent, owner = csr_gather(e.off, ar[: len(e.col)], rr)
            base = base_of.get(id(e))
            if base is None:
                base = base_of[id(e)] = pooled
                pools.append(e)
                pooled += len(e.pool_v)
            # a label without any present value keeps a placeholder entry
            empty = np.flatnonzero(e.off[rr + 1] == e.off[rr])
            seq = np.full(len(rows), b.seq) if isinstance(b.seq, int) else b.seq[rows]
            lab = n_labels + np.arange(len(rows), dtype=np.int64)
            n_labels += len(rows)
            keys = gkey[e.col[ent]]
            refs = e.ref[ent] + base
            if len(empty):
                owner = np.concatenate([owner, empty])
                keys = np.concatenate([keys, np.full(len(empty), -1)])
                refs = np.concatenate([refs, np.full(len(empty), -1)])
            pos_p.append(sel[hit][owner])
            seq_p.append(np.asarray(seq, dtype=np.int64)[owner])
            lab_p.append(lab[owner])
            key_p.append(keys)
            ref_p.append(refs)
        last = np.full(1, None, dtype=object)  # what the placeholders' -1 reads
        if not pos_p:
            z = np.zeros(0, np.int64)
            return ShapeLabelEntries(len(idx), [], z, z, z, z, last, last)
        pos, seq, lab = np.concatenate(pos_p), np.concatenate(seq_p), np.concatenate(lab_p)
        # by shape, then label age (seq, then batch order), entries of a label in order
        order = np.lexsort((lab, seq, pos))
        # renumber the labels along that order (they stay contiguous)
        lab_o = lab[order]
        lab_o = np.cumsum(np.r_[True, lab_o[1:] != lab_o[:-1]]) - 1
        pool_v = np.concatenate([e.pool_v for e in pools] + [last])
        pool_t = np.concatenate([e.pool_t for e in pools] + [last])
        key, ref = np.concatenate(key_p)[order], np.concatenate(ref_p)[order]
        return ShapeLabelEntries(
            len(idx), keymap.keys(), pos[order], lab_o, key, ref, pool_v, pool_t
        )

    def keys_of(self, types: NDArray[np.int8], idx: NDArray[np.int64]) -> list[str]:
        """The label keys that any of many shapes has a value for, sorted.

        Examples
        --------
        >>> import pgcad
        >>> with pgcad.Model() as m:
        ...     a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
        >>> a.add_label(Kind="post"); b.add_label(Level=2)
        >>> m.labels.keys_of(np.array([0], np.int8), np.array([0]))
        ['Kind']
        """
        found: set[str] = set()
        for _sel, _hit, _rows, _b, e, rr in self._hit_entries(types, idx):
            ent, _owner = csr_gather(e.off, np.arange(len(e.col), dtype=np.int64), rr)
            found.update(e.keys[c] for c in np.unique(e.col[ent]).tolist())
        return sorted(found)

    def _hit_entries(
        self, types: NDArray[np.int8], idx: NDArray[np.int64]
    ) -> Iterator[tuple[_Ints, _Ints, _Ints, LabelBatch, LabelEntries, _Ints]]:
        """Per label batch holding any of the shapes ``(types, idx)``: the positions
        ``sel`` of the shapes of the batch's type, the hits ``hit`` among them and their
        rows, the batch, its long-form entries and the rows of those entries (of all
        batches at once: see :func:`~pgcad.labels.batch.entries_at`)."""
        idx = np.asarray(idx, dtype=np.int64)
        owning = self._owning(np.asarray(types), idx, lambda b: b.n > 0 and bool(b.cols))
        hits = [h for h in [(sel, *b.hits(idx[sel]), b) for b, sel in owning] if len(h[2])]
        got = entries_at([(h[3], h[2]) for h in hits])
        yield from ((*h, e, rr) for h, (e, rr) in zip(hits, got, strict=True))

    def _owning(
        self, types: NDArray[np.int8], idx: NDArray[np.int64], keep: Callable[[LabelBatch], bool]
    ) -> Iterator[tuple[LabelBatch, NDArray[np.int64]]]:
        """Per batch of the shapes' types that ``keep`` keeps and whose owner span holds
        any of them (any batch of unsorted owners): it, and the positions of those shapes
        (increasing)."""
        for t, sel_t in type_groups(types):
            of_t = idx[sel_t]
            # shapes of a list are mostly in index order already: then no sort
            order = None if bool((of_t[1:] >= of_t[:-1]).all()) else np.argsort(of_t, kind="stable")
            ordered = of_t if order is None else of_t[order]
            for b in self.of_type(int(t)):
                if not keep(b):
                    continue
                span, a, z = owner_span(b), 0, len(ordered)
                if span is not None:
                    a = int(ordered.searchsorted(span[0]))
                    z = int(ordered.searchsorted(span[1], "right"))
                if a < z:
                    if z - a == len(ordered):
                        yield b, sel_t
                    else:
                        yield b, (sel_t[a:z] if order is None else sel_t[np.sort(order[a:z])])

    def values(self, types: NDArray[np.int8], idx: NDArray[np.int64], key: str) -> NDArray:
        """The most recent value of ``key`` per shape.

        Returns
        -------
        ndarray, shape (n,)
            float64 (NaN absent) if all values are numbers, bool if all are booleans and
            present, else object (``None`` absent).

        Examples
        --------
        >>> store = LabelStore()
        >>> _ = store.add_batch(0, range(4), {"Kind": "post", "Level": np.array([1, 2, 3, 4])})
        >>> store.values(np.zeros(5, np.int8), np.arange(5), "Level")
        array([ 1.,  2.,  3.,  4., nan])
        >>> store.values(np.zeros(5, np.int8), np.arange(5), "Kind")
        array(['post', 'post', 'post', 'post', None], dtype=object)
        """
        parts, has = self.latest(types, idx, key)
        return latest_values(parts, has, key)

    def values_many(
        self, types: NDArray[np.int8], idx: NDArray[np.int64], keys: Iterable[str]
    ) -> dict[str, NDArray]:
        """:meth:`values` of several keys at once (the shapes' batches located once).

        Examples
        --------
        >>> store = LabelStore()
        >>> _ = store.add_batch(0, range(2), {"Kind": "post", "Level": np.array([1, 2])})
        >>> v = store.values_many(np.zeros(2, np.int8), np.arange(2), ["Level", "Kind"])
        >>> v["Level"].tolist(), v["Kind"].tolist()
        ([1.0, 2.0], ['post', 'post'])
        """
        found = self.latest_many(types, idx, keys)
        return {k: latest_values(parts, has, k) for k, (parts, has) in found.items()}

    def equals(
        self, types: NDArray[np.int8], idx: NDArray[np.int64], key: str, value: LabelValue
    ) -> NDArray[np.bool_]:
        """Whether each shape's most recent value of ``key`` equals ``value`` (fast path).

        Examples
        --------
        >>> store = LabelStore()
        >>> _ = store.add_batch(0, range(4), {"Kind": "post", "Level": np.array([1, 2, 3, 4])})
        >>> store.add_label(0, 0, {"Kind": "rail"})
        >>> store.equals(np.zeros(3, np.int8), np.arange(3), "Kind", "post")
        array([False,  True,  True])
        """
        value = normalize_value(value, key)
        out = np.zeros(len(idx), dtype=bool)
        for t, sel in type_groups(types):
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
                    assign_owners(eq, b, m, present)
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
        """Give ``new[i]`` (of ``new_type``, default the same type) every label of ``old[i]``.

        Examples
        --------
        >>> store = LabelStore()
        >>> _ = store.add_batch(0, range(4), {"Kind": "post", "Level": np.array([1, 2, 3, 4])})
        >>> store.copy_labels(0, np.array([1, 1]), np.array([10, 11]))
        >>> store.labels_of(0, 11)
        [Label({'Kind': 'post', 'Level': 2})]
        """
        if len(old) == 0:
            return
        old = np.asarray(old, dtype=np.int64)
        new = np.asarray(new, dtype=np.int64)
        lo, hi = int(old.min()), int(old.max())
        batches = [b for b in self.of_type(shape_type) if may_own(b, lo, hi)]
        if not batches:
            return
        # many copies of few shapes (a wall's pieces) come in runs: each batch locates
        # the runs' shapes, not every copy
        runs = _runs(old) if any(b.unique for b in batches) else None
        increasing = len(new) < 2 or bool((new[1:] > new[:-1]).all())
        # batches with the same owners (made together) find the same rows: found once,
        # and the arrays shared (batches never change them)
        found: dict[tuple[Any, ...], tuple[NDArray[np.int64], NDArray[np.int64]] | None] = {}
        memo: dict[tuple[int, int], NDArray[np.int64]] = {}
        for b in batches:
            if b.unique:
                o = b.owners
                key = ("r", o.start, o.stop) if isinstance(o, range) else ("a", id(o))
                if key not in found:
                    found[key] = _copied_rows(b, old, new, runs)
                hit_rows = found[key]
                if hit_rows is None:
                    continue
                r_hit, n_hit = hit_rows
                nb = b.take(r_hit, n_hit, b.row_seq(int(r_hit[0])), new_type, increasing, memo)
                if not isinstance(b.seq, int):
                    nb.seq = b.seq[r_hit][slice(None) if increasing else _stable_order(n_hit)]
                self._append(nb)
            else:
                # every row goes to every new shape copied from its owner (``old`` may
                # repeat a shape: one face's labels onto each of its side faces)
                owners = b.owner_array()
                order = _stable_order(old)
                so = old[order]
                left = np.searchsorted(so, owners, "left")
                cnt = np.searchsorted(so, owners, "right") - left
                rows = np.repeat(np.arange(b.n, dtype=np.int64), cnt)
                if len(rows):
                    within = np.arange(len(rows)) - np.repeat(np.cumsum(cnt) - cnt, cnt)
                    targets = new[order][np.repeat(left, cnt) + within]
                    nb = b.take(rows, targets, 0, new_type)
                    seqs = b.seq if not isinstance(b.seq, int) else np.full(b.n, b.seq)
                    nb.seq = seqs[rows][_stable_order(targets)]
                    nb.unique = False
                    self._append(nb)


def _copied_rows(
    b: LabelBatch,
    old: NDArray[np.int64],
    new: NDArray[np.int64],
    runs: tuple[NDArray[np.int64], NDArray[np.int64]] | None,
) -> tuple[NDArray[np.int64], NDArray[np.int64]] | None:
    """The rows of a unique batch that the shapes ``old`` own and the shapes of ``new``
    they go to (None: no row); ``runs`` (:func:`_runs` of ``old``) locates each run once."""
    if runs is None:
        rows = b.locate(old)
        hit = rows >= 0
        if hit.all():  # every shape copied has a row here: no masking
            return rows, new.copy()  # the batch keeps its own owners
        return (rows[hit], new[hit]) if hit.any() else None
    values, lengths = runs
    rows_u = b.locate(values)
    hit_u = rows_u >= 0
    if hit_u.all():
        return np.repeat(rows_u, lengths), new.copy()
    if not hit_u.any():
        return None
    return np.repeat(rows_u[hit_u], lengths[hit_u]), new[np.repeat(hit_u, lengths)]


def _runs(a: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]] | None:
    """``(values, lengths)`` of the runs of equal neighbours in ``a``
    (``np.repeat(values, lengths) == a``) when they are a quarter of its length or
    fewer, else None."""
    if len(a) < 64:
        return None
    start = np.flatnonzero(a[1:] != a[:-1]) + 1
    if 4 * (len(start) + 1) > len(a):
        return None
    return a[np.r_[0, start]], np.diff(start, prepend=0, append=len(a))


def _stable_order(a: NDArray[np.int64]) -> NDArray[np.int64] | slice:
    """The stable sorting order of ``a``: ``slice(None)`` (no gather) when it is sorted."""
    if len(a) < 2 or (np.diff(a) >= 0).all():
        return slice(None)
    return np.argsort(a, kind="stable")
