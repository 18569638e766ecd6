"""Long-form entries name their values in a pool (:class:`pgcad.labels.ShapeLabelEntries`):
the numbers read the same values and tokens as the per-entry arrays, placeholders read
None, and the JSON texts written from the pool equal those of the per-entry kernel."""

from __future__ import annotations

import numpy as np

import pgcad
from pgcad import _core
from pgcad.io._meshing import labels_json_blob
from pgcad.labels import LabelStore, json_strings, json_tokens

T = 0  # vertices


def _store() -> LabelStore:
    with pgcad.Model() as m:
        vs = [pgcad.Vertex(i, 0) for i in range(60)]
    store = m.labels
    n = len(vs)
    rng = np.random.default_rng(7)
    kinds = rng.choice(np.array(["a", 'q"uote', "é"]), n)
    hs = rng.choice(np.array([1.5, np.nan, -0.0]), n)
    store.add_batch(T, range(n), {"Kind": kinds, "H": hs, "Op": "E"})
    store.add_batch(T, np.arange(0, n, 4), {"Kind": "late", "Flag": True})
    vs[5].add_label()  # an empty label: a placeholder entry
    vs[5].add_label(Kind="last")
    return store


def test_pool_numbers_read_the_entries_values_and_tokens() -> None:
    store = _store()
    idx = np.array([5, 0, 12, 59, 3])
    e = store.entries_of(np.full(len(idx), T, np.int8), idx)
    assert e.pool_v[-1] is None and e.pool_t[-1] is None
    assert len(e.pool_v) < len(e.ref)  # shared values kept once
    placeholder = e.key < 0
    assert placeholder.sum() == 1 and (e.ref[placeholder] == -1).all()
    assert all(v is None for v in e.val[placeholder].tolist())
    real = ~placeholder
    assert e.tok[real].tolist() == json_tokens(e.val[real].tolist())
    # latest_refs names what latest gives
    latest, refs = e.latest(), e.latest_refs()
    assert latest.keys() == refs.keys()
    for k, (pos, vals) in latest.items():
        rpos, r = refs[k]
        assert rpos.tolist() == pos.tolist()
        assert [repr(v) for v in e.pool_v[r].tolist()] == [repr(v) for v in vals.tolist()]


def test_pooled_label_texts_equal_the_per_entry_kernel() -> None:
    store = _store()
    idx = np.arange(0, 60, 7)
    e = store.entries_of(np.full(len(idx), T, np.int8), idx)
    suffix_node, suffixes = np.array([1, 4]), ['{"G":"x"}', '{"G":1}']
    want = _core.labels_json(
        e.n, e.pos, e.label, e.key, e.tok.tolist(), json_strings(e.keys), suffix_node, suffixes
    )
    got = labels_json_blob(e, suffix_node, suffixes)
    assert got[0] == want[0] and got[1].tolist() == want[1].tolist()
    assert '"Kind":"q\\"uote"' in got[0].decode()
