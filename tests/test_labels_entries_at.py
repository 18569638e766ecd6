"""Long-form entries of some rows of a batch (:func:`pgcad.labels.batch.entries_at`): built
for those rows alone when they are a small share, the same entries as the batch's."""

from __future__ import annotations

from typing import Any

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pgcad.labels import LabelBatch, LabelStore
from pgcad.labels.batch import entries_at
from pgcad.labels.columns import ArrayColumn, CodedColumn, ConstColumn, LabelColumn
from pgcad.labels.entries import LabelEntries

T = 2


def _rows(e: LabelEntries, rr: np.ndarray) -> list[list[tuple[str, Any, str]]]:
    """Each row's entries as ``(key, (type, value), token)``."""
    return [
        [(e.keys[int(e.col[j])], (type(e.val[j]), repr(e.val[j])), e.tok[j]) for j in range(a, z)]
        for a, z in zip(e.off[rr].tolist(), e.off[rr + 1].tolist(), strict=True)
    ]


def _columns(draw: Any, n: int) -> dict[str, LabelColumn]:
    """A few columns of every kind, ``n`` rows, sparse ones among them."""
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    cols: dict[str, LabelColumn] = {}
    for j in range(draw(st.integers(1, 7))):
        kind = draw(st.sampled_from(["coded", "many", "int", "float", "bool", "const"]))
        present = rng.random(n) < draw(st.sampled_from([0.05, 0.5, 1.0]))
        if kind in ("coded", "many"):
            cats = [f"v{c}" for c in range(3 if kind == "coded" else 4 * n + 40)]
            drawn = rng.integers(0, len(cats), n).tolist()
            vals = [cats[c] if p else None for c, p in zip(drawn, present, strict=True)]
            cols[f"C{j}"] = CodedColumn.from_values(vals)
        elif kind == "int":
            cols[f"I{j}"] = ArrayColumn(rng.integers(-5, 5, n), present)
        elif kind == "float":
            data = rng.choice(np.array([0.5, -0.0, 0.0, np.nan, 1e300, 2.0]), n)
            cols[f"F{j}"] = ArrayColumn(data, None if present.all() else present)
        elif kind == "bool":
            cols[f"B{j}"] = ArrayColumn(rng.random(n) < 0.5, None)
        else:
            cols[f"K{j}"] = ConstColumn(draw(st.sampled_from(["x", 3, 1.5, True])))
    return cols


@st.composite
def _batches(draw: Any) -> tuple[LabelBatch, list[np.ndarray]]:
    n = draw(st.integers(1, 120))
    b = LabelBatch(T, range(n), _columns(draw, n), seq=0)
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    share = draw(st.sampled_from([0.02, 0.2, 0.6, 1.0]))
    k = max(1, int(share * n))
    parts = [rng.choice(n, k, replace=bool(j % 2)) for j in range(draw(st.integers(1, 3)))]
    return b, parts


@settings(max_examples=150, deadline=None)
@given(_batches(), st.booleans())
def test_entries_at_are_the_batch_entries_at_those_rows(case, copies) -> None:  # type: ignore[no-untyped-def]
    """Whatever the share of rows read (and through copies of the batch), each part's
    entries are the batch's own entries of those rows, values, types and tokens."""
    b, parts = case
    if copies:  # copies of the batch (rows reversed): their rows map to the original's
        rev = np.arange(b.n - 1, -1, -1, dtype=np.int64)
        c = b.take(rev, np.arange(b.n, dtype=np.int64), seq=1)
        got = entries_at([(c, rows) for rows in parts])
        parts = [rev[rows] for rows in parts]
    else:
        got = entries_at([(b, rows) for rows in parts])
    full = LabelEntries.of(b.cols, b.n)
    for (e, rr), rows in zip(got, parts, strict=True):
        assert _rows(e, rr) == _rows(full, rows)


def test_small_reads_build_the_batch_entries_once_they_add_up() -> None:
    """A few rows are built apart and not kept; once the rows built apart reach the
    batch's size its entries are built and kept (then shared by every read)."""
    b = LabelBatch(T, range(100), {"K": CodedColumn.from_values([f"v{i}" for i in range(100)])}, 0)
    e1, _ = entries_at([(b, np.arange(40))])[0]
    e2, _ = entries_at([(b, np.arange(40, 80))])[0]
    assert len(e1.col) == 40 and len(e2.col) == 40 and b.entries()[0] is not e2
    e3, rr = entries_at([(b, np.arange(80, 100))])[0]  # 40 + 40 + 20 > 100: the whole batch
    assert e3 is b.entries()[0] and rr.tolist() == list(range(80, 100))
    e4, _ = entries_at([(b, np.array([5]))])[0]
    assert e4 is e3


def test_store_reads_agree_before_and_after_the_batch_entries_are_built() -> None:
    """``entries_of`` of a few shapes (entries built for them alone) equals the same read
    once the batch's entries are built."""
    store = LabelStore()
    n = 500
    rng = np.random.default_rng(3)
    hs = rng.choice(np.array([3.0, 4.5, np.nan]), n)
    kinds = rng.choice(np.array(["a", "b", "c"]), n)
    store.add_batch(T, range(n), {"Kind": kinds, "H": hs, "Op": "E"})
    store.add_batch(T, np.arange(0, n, 3), {"Kind": "late"})
    idx = rng.choice(n, 40, replace=False)
    types = np.full(len(idx), T, np.int8)

    def read() -> list[Any]:
        e = store.entries_of(types, idx)
        vals = [repr(v) for v in e.val]
        return [e.pos.tolist(), e.label.tolist(), e.key.tolist(), e.keys, e.tok.tolist(), vals]

    before = read()
    for b in store.of_type(T):
        b.entries()  # the whole batches' entries, kept
    assert read() == before
