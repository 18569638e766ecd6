"""The tags of many OSM features as flat codes: :class:`TagRows`.

A PBF extract holds its tags as CSR codes into distinct texts
(:mod:`pgcad.io.osm.extract`); :class:`TagRows` keeps them so: a feature's tags become a
dict only when asked for, the few tags the import tests (``building``, ``highway``,
``area``, ...) are read for all features at once (:meth:`TagRows.codes_of`), and the
label columns of all features are built from the codes (:meth:`TagRows.columns`, the
columns :func:`pgcad.labels.sparse_columns` makes of the dicts).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any, overload

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import factorize_strings
from pgcad.labels import LabelColumn, sparse_columns, take_columns
from pgcad.labels.columns import CodedColumn, pair_columns

__all__ = ["TagRows"]


class TagRows(Sequence[dict[str, str]]):
    """The tags of ``n`` features: entries ``offsets[i]:offsets[i + 1]`` of row ``i``,
    each a key and a value code into ``strings`` (distinct texts).

    Parameters
    ----------
    offsets : (n + 1,) int64
    key_codes, value_codes : (t,) int
        Indices into ``strings``.
    strings : list of str
        Distinct texts (the constructor :meth:`from_codes` makes them so).

    Examples
    --------
    >>> t = TagRows.from_codes(np.array([0, 2, 3]), np.array([0, 2, 0]), np.array([1, 3, 1]),
    ...                        ["building", "yes", "name", "A"])
    >>> len(t), t[0], t[1]
    (2, {'building': 'yes', 'name': 'A'}, {'building': 'yes'})
    >>> t.values_of("name")
    ['A', None]
    """

    def __init__(
        self,
        offsets: NDArray[np.int64],
        key_codes: NDArray[np.int64],
        value_codes: NDArray[np.int64],
        strings: list[str],
    ) -> None:
        self.offsets = offsets
        self.key_codes = key_codes
        self.value_codes = value_codes
        self.strings = strings
        self._code: dict[str, int] | None = None

    @classmethod
    def from_codes(
        cls, offsets: Any, key_codes: Any, value_codes: Any, strings: Sequence[str]
    ) -> TagRows:
        """Rows from CSR codes into ``strings`` (which may repeat texts and hold many
        unused: only the texts used are kept, each once).

        Examples
        --------
        >>> t = TagRows.from_codes([0, 1], [2], [0], ["x", "unused", "k", "x"])
        >>> t.strings, t[0]
        (['x', 'k'], {'k': 'x'})
        """
        kc = np.asarray(key_codes, dtype=np.int64).reshape(-1)
        vc = np.asarray(value_codes, dtype=np.int64).reshape(-1)
        off = np.asarray(offsets, dtype=np.int64).reshape(-1)
        both = np.concatenate([kc, vc])
        if len(strings) <= 8 * len(both) + 1024:
            mask = np.zeros(len(strings), dtype=bool)
            mask[both] = True
            used = np.flatnonzero(mask)
        else:  # a large shared table (a tile of a region's cache): sort the few codes
            used = np.unique(both)
        canon, distinct = factorize_strings([strings[u] for u in used.tolist()])
        remap = np.zeros(int(used[-1]) + 1 if len(used) else 0, dtype=np.int64)
        remap[used] = canon
        return cls(off, remap[kc], remap[vc], list(distinct))

    @classmethod
    def from_lists(cls, offsets: Any, keys: Sequence[str], values: Sequence[str]) -> TagRows:
        """Rows from CSR lists of key and value texts.

        Examples
        --------
        >>> TagRows.from_lists([0, 1, 1], ["a"], ["b"])[:]
        [{'a': 'b'}, {}]
        """
        codes, distinct = factorize_strings([*keys, *values])
        nk = len(keys)
        off = np.asarray(offsets, dtype=np.int64).reshape(-1)
        return cls(off, codes[:nk].astype(np.int64), codes[nk:].astype(np.int64), list(distinct))

    def __len__(self) -> int:
        return len(self.offsets) - 1

    @overload
    def __getitem__(self, i: int) -> dict[str, str]: ...
    @overload
    def __getitem__(self, i: slice) -> list[dict[str, str]]: ...
    def __getitem__(self, i: int | slice) -> dict[str, str] | list[dict[str, str]]:
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        a, b = int(self.offsets[i]), int(self.offsets[i + 1])
        s = self.strings
        return dict(
            zip(
                [s[k] for k in self.key_codes[a:b].tolist()],
                [s[v] for v in self.value_codes[a:b].tolist()],
                strict=True,
            )
        )

    def __iter__(self) -> Iterator[dict[str, str]]:
        return (self[i] for i in range(len(self)))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Sequence):
            return NotImplemented
        return list(self) == list(other)

    __hash__ = None  # type: ignore[assignment]

    def code(self, text: str) -> int:
        """The code of ``text`` (-1 when no tag uses it).

        Examples
        --------
        >>> t = TagRows.from_lists([0, 1], ["a"], ["b"])
        >>> t.code("b"), t.code("zz")
        (1, -1)
        """
        if self._code is None:
            self._code = {s: i for i, s in enumerate(self.strings)}
        return self._code.get(text, -1)

    def entry_rows(self) -> NDArray[np.int64]:
        """``(t,)`` the row of each entry.

        Examples
        --------
        >>> TagRows.from_lists([0, 2, 2, 3], ["a", "b", "c"], ["1", "2", "3"]).entry_rows()
        array([0, 0, 2])
        """
        return np.repeat(np.arange(len(self), dtype=np.int64), np.diff(self.offsets))

    def codes_of(self, key: str) -> NDArray[np.int64]:
        """``(n,)`` per row the value code of tag ``key`` (-1: no such tag; the last one
        where a row repeats the key, as in its dict).

        Examples
        --------
        >>> t = TagRows.from_lists([0, 2, 3], ["a", "a", "b"], ["x", "y", "x"])
        >>> [t.strings[c] if c >= 0 else None for c in t.codes_of("a")]
        ['y', None]
        """
        out = np.full(len(self), -1, dtype=np.int64)
        k = self.code(key)
        if k < 0:
            return out
        hit = np.flatnonzero(self.key_codes == k)
        if len(hit):
            # sequential assignment: a repeated key's last entry wins
            rows = np.searchsorted(self.offsets, hit, side="right") - 1
            out[rows] = self.value_codes[hit]
        return out

    def values_of(self, key: str) -> list[str | None]:
        """Per row the value of tag ``key`` (None: no such tag).

        Examples
        --------
        >>> TagRows.from_lists([0, 1, 2], ["a", "b"], ["1", "2"]).values_of("b")
        [None, '2']
        """
        table = np.empty(len(self.strings) + 1, dtype=object)
        table[:-1] = self.strings
        table[-1] = None
        return table[self.codes_of(key)].tolist()  # type: ignore[no-any-return]

    def drop_empty_keys(self) -> list[tuple[int, str]]:
        """Drop the tags with an empty key (in place); returns ``(row, value)`` per row
        that had one (the value its dict held: the last).

        Examples
        --------
        >>> t = TagRows.from_lists([0, 2, 3], ["", "a", "b"], ["x", "1", "2"])
        >>> t.drop_empty_keys(), t[:]
        ([(0, 'x')], [{'a': '1'}, {'b': '2'}])
        """
        e = self.code("")
        if e < 0:
            return []
        empty = self.key_codes == e
        if not empty.any():
            return []
        c = self.codes_of("")
        rows = np.flatnonzero(c >= 0)
        out = [(int(r), self.strings[int(c[r])]) for r in rows.tolist()]
        dropped = self.take(np.arange(len(self)), ~empty)
        self.offsets, self.key_codes, self.value_codes = (
            dropped.offsets,
            dropped.key_codes,
            dropped.value_codes,
        )
        return out

    def take(self, rows: Any, keep: NDArray[np.bool_] | None = None) -> TagRows:
        """Rows ``rows`` (in that order), of their entries only those with ``keep`` (per
        entry of this table) when given.

        Examples
        --------
        >>> t = TagRows.from_lists([0, 1, 3], ["a", "b", "c"], ["1", "2", "3"])
        >>> t.take([1, 0, 1])[:]
        [{'b': '2', 'c': '3'}, {'a': '1'}, {'b': '2', 'c': '3'}]
        """
        r = np.asarray(rows, dtype=np.int64).reshape(-1)
        off, kc, vc = self.offsets, self.key_codes, self.value_codes
        if keep is not None and not keep.all():
            n_keep = np.concatenate([[0], np.cumsum(keep)])
            off = n_keep[off]
            kc, vc = kc[keep], vc[keep]
        size = off[r + 1] - off[r]
        new_off = np.zeros(len(r) + 1, dtype=np.int64)
        np.cumsum(size, out=new_off[1:])
        idx = np.repeat(off[r] - new_off[:-1], size) + np.arange(int(new_off[-1]))
        out = TagRows(new_off, kc[idx], vc[idx], self.strings)
        out._code = self._code
        return out

    def concat(self, other: TagRows, empty: int = 0) -> TagRows:
        """These rows, then ``other``'s (sharing this table's texts or not), then
        ``empty`` rows with no tags.

        Examples
        --------
        >>> a = TagRows.from_lists([0, 1], ["a"], ["1"])
        >>> b = TagRows.from_lists([0, 1], ["b"], ["a"])
        >>> a.concat(b, empty=1)[:]
        [{'a': '1'}, {'b': 'a'}, {}]
        """
        okc, ovc, strings = other.key_codes, other.value_codes, self.strings
        if other.strings is not self.strings:
            code = [self.code(s) for s in other.strings]
            extra = [s for s, c in zip(other.strings, code, strict=True) if c < 0]
            strings = [*self.strings, *extra]
            nxt = iter(range(len(self.strings), len(strings)))
            m = np.array([c if c >= 0 else next(nxt) for c in code], dtype=np.int64)
            okc, ovc = m[okc], m[ovc]
        off = np.concatenate(
            [self.offsets, self.offsets[-1] + other.offsets[1:],
             np.full(empty, self.offsets[-1] + other.offsets[-1])]
        )  # fmt: skip
        kc = np.concatenate([self.key_codes, okc])
        vc = np.concatenate([self.value_codes, ovc])
        return TagRows(off.astype(np.int64), kc, vc, strings)

    def columns(self, rows: NDArray[np.int64] | None = None) -> dict[str, LabelColumn]:
        """The label columns of the rows' tags: those :func:`pgcad.labels.sparse_columns`
        makes of the rows as dicts (categories per key in order of first appearance,
        keys in order of first appearance), from the codes.

        Parameters
        ----------
        rows : (m,) int, optional
            Only these rows, in this order (repeats allowed): the columns
            :func:`pgcad.labels.take_columns` takes of all rows' (keys and categories
            those of all rows), without making them first.

        Examples
        --------
        >>> t = TagRows.from_lists([0, 2, 3], ["a", "b", "a"], ["x", "y", "z"])
        >>> cols = t.columns()
        >>> list(cols), cols["a"].codes.tolist(), cols["a"].cats, cols["b"].codes.tolist()
        (['a', 'b'], [0, 1], ['x', 'z'], [0, -1])
        >>> at = t.columns(np.array([1, 1]))
        >>> list(at), at["a"].codes.tolist(), at["a"].cats, at["b"].codes.tolist()
        (['a', 'b'], [1, 1], ['x', 'z'], [-1, -1])
        """
        n, kc, vc = len(self), self.key_codes, self.value_codes
        if len(kc) == 0:
            return {}
        ns = max(len(self.strings), 1)
        lens = np.diff(self.offsets)
        if n > 64 and (lens == lens[0]).all() and _same_rows(kc, n):
            return self._dict_columns(rows)  # every row with the same keys: its own path
        if rows is not None and len(rows):  # in one pass of the Rust core (the same columns)
            return self._taken_columns(np.asarray(rows, dtype=np.int64).reshape(-1))
        row = self.entry_rows()
        # keys numbered by first appearance
        ukey, kfirst, _inv = _distinct(kc, ns)
        korder = np.argsort(kfirst, kind="stable")
        krank = np.empty(int(ukey[-1]) + 1, dtype=np.int64)
        krank[ukey[korder]] = np.arange(len(ukey))
        k = krank[kc]
        flat = np.sort(row * len(ukey) + k)
        if (flat[1:] == flat[:-1]).any():  # a key twice in a row: a dict keeps one
            return self._dict_columns(rows)
        # each distinct (key, value) pair, its first entry
        _pair, first, inv = _distinct(k * ns + vc, len(ukey) * ns)
        s = self.strings
        names = [s[c] for c in ukey[korder].tolist()]
        if rows is None:
            return {**pair_columns(k, vc, row, n, first, inv, names, s)}
        # the categories as pair_columns numbers them, the codes of the rows taken only
        pkey = k[first]
        by_first = np.lexsort((first, pkey))
        kstart = np.searchsorted(pkey[by_first], np.arange(len(names) + 1))
        rank = np.empty(len(first), dtype=np.int32)
        rank[by_first] = np.arange(len(first)) - np.repeat(kstart[:-1], np.diff(kstart))
        cats: list[Any] = [s[c] for c in vc[first[by_first]].tolist()]
        r = np.asarray(rows, dtype=np.int64).reshape(-1)
        size = lens[r]
        new_off = np.zeros(len(r) + 1, dtype=np.int64)
        np.cumsum(size, out=new_off[1:])
        idx = np.repeat(self.offsets[r] - new_off[:-1], size) + np.arange(int(new_off[-1]))
        codes = np.full((len(names), len(r)), -1, dtype=np.int32)
        codes[k[idx], np.repeat(np.arange(len(r)), size)] = rank[inv[idx]]
        return {
            name: CodedColumn(codes[g], cats[kstart[g] : kstart[g + 1]])
            for g, name in enumerate(names)
        }

    def _taken_columns(self, rows: NDArray[np.int64]) -> dict[str, LabelColumn]:
        """:meth:`columns` at ``rows`` by :func:`pgcad._core.tag_columns` (keys and each
        key's categories numbered by first appearance among all rows' tags)."""
        from pgcad import _core

        keys, cats, cat_off, codes = _core.tag_columns(
            self.offsets, np.ascontiguousarray(self.key_codes, dtype=np.int64),
            np.ascontiguousarray(self.value_codes, dtype=np.int64), len(self.strings), rows,
        )  # fmt: skip
        if len(cat_off) == 0:  # a key twice in a row: a dict keeps one
            return self._dict_columns(rows)
        s = self.strings
        names = [s[c] for c in keys.tolist()]
        values: list[Any] = [s[c] for c in cats.tolist()]
        bounds = cat_off.tolist()
        m = codes.reshape(len(names), len(rows))
        return {
            name: CodedColumn(m[g], values[bounds[g] : bounds[g + 1]])
            for g, name in enumerate(names)
        }

    def _dict_columns(self, rows: NDArray[np.int64] | None) -> dict[str, LabelColumn]:
        """:meth:`columns` made of the rows as dicts."""
        cols = sparse_columns(list(self))
        return cols if rows is None else take_columns(cols, np.asarray(rows, dtype=np.int64))


def _distinct(
    v: NDArray[np.int64], bound: int
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """``np.unique(v, return_index=True, return_inverse=True)`` of codes ``0 <= v <
    bound``: by a table of ``bound`` slots when that is small (no sort)."""
    if bound > 4 * len(v) + (1 << 20):
        u, first, inv = np.unique(v, return_index=True, return_inverse=True)
        return u, first, inv.reshape(-1)
    # (tables of int32 when the entries fit: half the memory written and read)
    t = np.dtype(np.int32 if len(v) < np.iinfo(np.int32).max else np.int64)
    pos = np.arange(len(v), dtype=t)
    first_of = np.full(bound, len(v), dtype=t)
    first_of[v[::-1]] = pos[::-1]  # the last assignment wins: the first entry
    u = np.flatnonzero(first_of < len(v))
    slot = np.empty(bound, dtype=t)
    slot[u] = np.arange(len(u), dtype=t)
    return u, first_of[u].astype(np.int64), slot[v].astype(np.int64)


def _same_rows(kc: NDArray[np.int64], n: int) -> bool:
    """Whether ``n`` rows of equally many entries have the same keys in the same order."""
    m = kc.reshape(n, -1)
    return bool((m == m[0]).all())
