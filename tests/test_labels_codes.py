"""Label values as codes (pgcad.labels.codes): the same values as values_many."""

import numpy as np

from pgcad.labels import LabelStore, values_codes
from pgcad.labels.values import value_kind


def _decoded(codes, values):
    return [None if c < 0 else values[c] for c in codes.tolist()]


def _same(a, b):
    """Equal values of the same kind, or both absent (None / NaN)."""
    absent = lambda v: v is None or (isinstance(v, float) and v != v)  # noqa: E731
    if absent(a) or absent(b):
        return absent(a) and absent(b)
    return value_kind(a) == value_kind(b) and a == b


def test_codes_decode_to_the_latest_values():
    store = LabelStore()
    rng = np.random.default_rng(1)
    n = 300
    many = np.array([f"id{k}" for k in range(n)], dtype=object)  # many categories
    mixed = np.empty(n, dtype=object)
    mixed[:] = [[1, True, "1", 2.5, None][i] for i in rng.integers(0, 5, n)]
    store.add_batch(0, range(n), {"Id": many, "Mixed": mixed, "Level": rng.integers(0, 4, n)})
    store.add_batch(0, np.arange(0, n, 7), {"Kind": "post", "Level": 2.5})  # constant, newer
    store.add_batch(0, range(n // 2), {"Flag": rng.integers(0, 2, n // 2).astype(bool)})
    store.add_label(0, 3, {"Mixed": "late"})
    keys = ["Id", "Mixed", "Level", "Kind", "Flag", "Gone"]
    types = np.zeros(n + 5, np.int8)
    idx = np.r_[np.arange(n), [5, 6, n + 1, n + 2, 3]][::-1].copy()  # unsorted, repeats
    want = store.values_many(types, idx, keys)
    got = values_codes(store, types, idx, keys)
    for k in keys:
        codes, values = got[k]
        assert codes.shape == (len(idx),) and codes.dtype == np.int64
        assert len({(value_kind(v), v) for v in values}) == len(values)  # distinct
        dec = _decoded(codes, values)
        assert all(_same(a, b) for a, b in zip(dec, want[k].tolist(), strict=True)), k
    assert got["Gone"][0].tolist() == [-1] * len(idx) and got["Gone"][1] == []
    assert len(got["Id"][1]) == n  # only the categories the shapes use
    assert {value_kind(v) for v in got["Mixed"][1]} == {"n", "b", "s"}
