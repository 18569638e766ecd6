""":meth:`ShapeLabelEntries.latest` (the exporters' label reads: one radix pass over the
keys) against a reference made entry by entry (the same shapes, values and their types)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import pgcad

_VALUES = st.one_of(
    st.none(), st.integers(-5, 5), st.floats(-2, 2), st.sampled_from(["a", "b", ""]), st.booleans()
)


def _reference(e) -> dict:
    """Per key, the shapes that have it (increasing) and the value of their last entry."""
    last: dict[str, dict[int, object]] = {k: {} for k in e.keys}
    for p, k, v in zip(e.pos.tolist(), e.key.tolist(), e.val.tolist(), strict=True):
        if k >= 0:
            last[e.keys[k]][p] = v
    out = {}
    for k, by in last.items():
        ps = sorted(by)
        vals = np.empty(len(ps), dtype=object)
        vals[:] = [by[p] for p in ps]
        out[k] = (np.array(ps, dtype=np.int64), vals)
    return out


def _same(a: dict, b: dict) -> bool:
    if list(a) != list(b):
        return False
    for k in a:
        (pa, va), (pb, vb) = a[k], b[k]
        if pa.dtype != pb.dtype or pa.tolist() != pb.tolist():
            return False
        if [(type(x), x) for x in va.tolist()] != [(type(x), x) for x in vb.tolist()]:
            return False
    return True


def test_latest_with_overwrites_and_empty_labels():
    with pgcad.Model() as m:
        vs = [pgcad.Vertex(i, 0) for i in range(5)]
    vs[0].add_label(K=1)
    vs[0].add_label(K=2, J="x")
    vs[1].add_label(J="y")
    vs[2].add_label()  # an empty label: a placeholder entry
    vs[3].add_label(L=1.5, K="s")
    vs[3].add_label(K=None)
    e = m.labels.entries_of(np.zeros(5, np.int8), np.arange(5))
    assert (e.key < 0).any()
    got = e.latest()
    assert _same(got, _reference(e))
    assert got["K"][0].tolist() == [0, 3] and got["K"][1].tolist() == [2, "s"]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.lists(st.dictionaries(st.sampled_from("KJLM"), _VALUES, max_size=3),
                         max_size=3), min_size=1, max_size=8),
       st.lists(st.integers(0, 7), min_size=1, max_size=10))  # fmt: skip
def test_latest_matches_the_reference(labels, query):
    with pgcad.Model() as m:
        vs = [pgcad.Vertex(i, 0) for i in range(len(labels))]
    for v, ls in zip(vs, labels, strict=True):
        for d in ls:
            v.add_label(**d)
    idx = np.array([q % len(labels) for q in query], dtype=np.int64)
    e = m.labels.entries_of(np.zeros(len(idx), np.int8), idx)
    assert _same(e.latest(), _reference(e))


def test_latest_of_no_entries():
    with pgcad.Model() as m:
        pgcad.Vertex(0, 0)
    e = m.labels.entries_of(np.zeros(1, np.int8), np.zeros(1, np.int64))
    assert e.latest() == _reference(e) == {}
