"""The exporters' label reads: :func:`pgcad.io._meshing.latest_of_entries` against
:meth:`ShapeLabelEntries.latest` (the same shapes, values and their types)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import pgcad
from pgcad.io._meshing import latest_of_entries

_VALUES = st.one_of(
    st.none(), st.integers(-5, 5), st.floats(-2, 2), st.sampled_from(["a", "b", ""]), st.booleans()
)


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


def test_latest_of_entries_is_latest_with_overwrites_and_empty_labels():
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
    got = latest_of_entries(e)
    assert _same(got, e.latest())
    assert got["K"][0].tolist() == [0, 3] and got["K"][1].tolist() == [2, "s"]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.lists(st.dictionaries(st.sampled_from("KJLM"), _VALUES, max_size=3),
                         max_size=3), min_size=1, max_size=8),
       st.lists(st.integers(0, 7), min_size=1, max_size=10))  # fmt: skip
def test_latest_of_entries_matches_latest(labels, query):
    with pgcad.Model() as m:
        vs = [pgcad.Vertex(i, 0) for i in range(len(labels))]
    for v, ls in zip(vs, labels, strict=True):
        for d in ls:
            v.add_label(**d)
    idx = np.array([q % len(labels) for q in query], dtype=np.int64)
    e = m.labels.entries_of(np.zeros(len(idx), np.int8), idx)
    assert _same(latest_of_entries(e), e.latest())


def test_latest_of_entries_of_no_entries():
    with pgcad.Model() as m:
        pgcad.Vertex(0, 0)
    e = m.labels.entries_of(np.zeros(1, np.int8), np.zeros(1, np.int64))
    assert latest_of_entries(e) == e.latest() == {}
