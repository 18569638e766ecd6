"""LabelStore.copy_labels on many copies of few shapes (runs located once, rows shared
between batches with the same owners) reads back as copies made a few at a time."""

from __future__ import annotations

import numpy as np
import pytest

from pgcad.labels import LabelStore
from pgcad.labels.columns import CodedColumn

T = 3


def _store() -> LabelStore:
    s = LabelStore()
    s.add_batch(T, range(0, 10), {"Kind": "wall", "H": np.arange(10.0)})
    s.add_batch(T, range(0, 10), {"Part": np.array(list("abcdefghij"), dtype=object)})
    s.add_batch(T, np.array([2, 4, 6]), {"Shop": True})  # a few of the shapes only
    s.add_label(T, 5, {"Kind": "door"})  # a newer value of one shape
    s.copy_labels(T, np.array([1, 3, 5]), np.array([20, 21, 22]))  # copies of copies next
    return s


@pytest.mark.parametrize("old", [
    np.repeat([3, 5, 2, 9], 40),  # runs of one shape each
    np.repeat([21, 22, 20, 4], [70, 3, 50, 20]),  # runs of copies and of originals
    np.tile([2, 5], 80),  # no runs: every shape alone
])  # fmt: skip
def test_copies_in_runs_read_back_like_small_copies(old: np.ndarray) -> None:
    new = 100 + np.arange(len(old))
    bulk, small = _store(), _store()
    bulk.copy_labels(T, old, new)
    for lo in range(0, len(old), 7):  # fewer than 64 at a time: located one by one
        small.copy_labels(T, old[lo : lo + 7], new[lo : lo + 7])
    types = np.full(len(new), T, dtype=np.int8)
    for key in ("Kind", "H", "Part", "Shop"):
        a, b = bulk.values(types, new, key), small.values(types, new, key)
        assert [str(x) for x in a.tolist()] == [str(x) for x in b.tolist()], key
    for i in (0, 1, len(new) // 2, len(new) - 1):
        got = [dict(x) for x in bulk.labels_of(T, int(new[i]))]
        assert got == [dict(x) for x in small.labels_of(T, int(new[i]))]
        assert got == [dict(x) for x in bulk.labels_of(T, int(old[i]))]


def test_string_codes_make_the_column_of_the_strings() -> None:
    rng = np.random.default_rng(4)
    for _ in range(50):
        k = int(rng.integers(1, 6))
        names = [f"b{j}" for j in range(k)]
        codes = rng.integers(-1, k, int(rng.integers(0, 200)))
        a = CodedColumn.from_string_codes(codes, names)
        b = CodedColumn.from_strings([names[c] if c >= 0 else None for c in codes.tolist()])
        assert a.codes.dtype == b.codes.dtype and np.array_equal(a.codes, b.codes)
        assert a.cats == b.cats and a.kinds == b.kinds
