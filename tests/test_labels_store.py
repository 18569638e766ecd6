"""The label store against a plain reference: per-shape labels, bulk batches, copies and
rollbacks in any order read back the same one shape at a time and vectorized."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pgcad
from pgcad import ShapeList, ShapeType
from pgcad.labels import LabelBatch, LabelStore
from pgcad.labels.shape_index import BUCKET_BITS
from pgcad.labels.values import same_value

T = 3  # shape type used throughout (faces)
N_OLD = 40  # shapes labelled directly: 0..N_OLD-1 (and a few far away)
FAR = [5000, 5001, 1 << 20]

_index = st.one_of(st.integers(0, N_OLD - 1), st.sampled_from(FAR))
_value = st.one_of(st.integers(-3, 3), st.sampled_from(["a", "b"]), st.floats(-2, 2), st.booleans())
_label = st.dictionaries(st.sampled_from(["K", "J", "L"]), _value, max_size=3)

_op = st.one_of(
    st.tuples(st.just("one"), _index, _label),
    st.tuples(st.just("range"), st.integers(0, N_OLD - 1), st.integers(1, 80), _value),
    st.tuples(st.just("rows"), st.lists(st.tuples(_index, _label), min_size=2, max_size=6)),
    st.tuples(st.just("copy"), st.lists(_index, min_size=1, max_size=8)),
    st.tuples(st.just("read")),
    st.tuples(st.just("mark")),
    st.tuples(st.just("rollback")),
)


class _Reference:
    """Labels as lists of (age, dict) per shape."""

    def __init__(self) -> None:
        self.labels: dict[int, list[tuple[int, dict]]] = {}
        self.age = 0

    def add(self, i: int, d: dict, age: int | None = None) -> None:
        if age is None:
            age, self.age = self.age, self.age + 1
        self.labels.setdefault(i, []).append((age, {k: v for k, v in d.items()}))

    def of(self, i: int) -> list[dict]:
        return [d for _, d in sorted(self.labels.get(i, []), key=lambda t: t[0])]

    def latest(self, i: int, key: str) -> object:
        for d in reversed(self.of(i)):
            if key in d:
                return d[key]
        return None

    def copy(self) -> _Reference:
        out = _Reference()
        out.labels = {i: list(v) for i, v in self.labels.items()}
        out.age = self.age
        return out


def _same(a: object, b: object) -> bool:
    """Equal as label values (a bulk column may read an int back as a float)."""
    return same_value(a, b)


@settings(max_examples=150)
@given(st.lists(_op, min_size=1, max_size=25))
def test_store_matches_reference(ops) -> None:  # type: ignore[no-untyped-def]
    store, ref = LabelStore(), _Reference()
    next_new = 10_000  # copies go to fresh shapes, as operations create them
    marks: list[tuple[object, _Reference, int]] = []
    for op in ops:
        kind = op[0]
        if kind == "one":
            _, i, d = op
            store.add_label(T, i, d)
            ref.add(i, d)
        elif kind == "range":
            _, a, n, v = op
            store.add_batch(T, range(a, a + n), {"R": v})
            age = ref.age
            ref.age += 1
            for i in range(a, a + n):
                ref.add(i, {"R": v}, age)
        elif kind == "rows":
            owners = [i for i, _ in op[1]]
            order = np.argsort(owners, kind="stable")
            store.add_rows(T, np.asarray(owners)[order], [op[1][k][1] for k in order])
            for k in order.tolist():
                ref.add(owners[k], op[1][k][1])
        elif kind == "copy":
            old = np.asarray(op[1], dtype=np.int64)
            new = np.arange(next_new, next_new + len(old), dtype=np.int64)
            next_new += len(old) + 100
            store.copy_labels(T, old, new)
            for o, t in zip(old.tolist(), new.tolist(), strict=True):
                for age, d in ref.labels.get(o, []):
                    ref.add(t, d, age)
        elif kind == "read":  # a vectorized read freezes the per-shape labels into batches
            idx = np.asarray(sorted(ref.labels) or [0], dtype=np.int64)
            got = store.values(np.full(len(idx), T, np.int8), idx, "K")
            want = [ref.latest(int(i), "K") for i in idx]
            for g, w in zip(got.tolist(), want, strict=True):
                assert (w is None and (g is None or g != g)) or g == w
        elif kind == "mark":
            marks.append((store.snapshot(), ref.copy(), next_new))
        elif kind == "rollback" and marks:
            snap, old_ref, _n = marks.pop()
            store.restore(snap)
            ref = old_ref
    for i in [*sorted(ref.labels), N_OLD + 7, 3 << 20]:
        got = [lab.to_dict() for lab in store.labels_of(T, i)]
        want = ref.of(i)
        assert len(got) == len(want), i
        for g, w in zip(got, want, strict=True):
            assert g.keys() == w.keys() and all(_same(g[k], w[k]) for k in g), (i, got, want)
    # vectorized reads agree with one-shape reads
    idx = np.asarray(sorted(ref.labels) or [0], dtype=np.int64)
    types = np.full(len(idx), T, np.int8)
    for key in ("K", "R"):
        vals = store.values(types, idx, key).tolist()
        for i, v in zip(idx.tolist(), vals, strict=True):
            w = ref.latest(i, key)
            assert (w is None and (v is None or v != v)) or v == w, (i, key, v, w)
    e = store.entries_of(types, idx)
    assert int((e.key >= 0).sum()) == sum(len(d) for i in idx.tolist() for d in ref.of(i))


def test_per_shape_labels_make_few_batches(model) -> None:
    """10^4 labels added one shape at a time, with vectorized reads in between, end as
    O(log n) batches (each label rebuilt O(log n) times), not one batch per label."""
    vs = ShapeList([pgcad.Vertex(i, 0) for i in range(2000)])
    for k, v in enumerate(vs):
        v.add_label(Level=k % 7)
        if k % 97 == 0:
            assert vs[: k + 1].label_values("Level")[-1] == k % 7
    batches = model.labels.of_type(int(ShapeType.VERTEX))
    assert len(batches) <= 2 * 11
    assert vs.label_values("Level").tolist() == [float(k % 7) for k in range(2000)]
    assert len(vs.labeled(Level=3)) == len(range(3, 2000, 7))


def test_reads_visit_only_nearby_batches(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """A shape's labels are looked up among the batches of its index bucket only: one
    read asks one batch, however many operations labelled other shapes."""
    store = LabelStore()
    width = 1 << BUCKET_BITS
    for k in range(300):  # 300 operations, each labelling its own new shapes
        store.add_batch(T, range(k * width, (k + 1) * width), {"Op": k})
        store.add_batch(T, np.array([k * width + 1, k * width + 9]), {"Two": k})
    asked: list[int] = []
    rows_of = LabelBatch.rows_of

    def counting(self: LabelBatch, index: int) -> list[int]:
        asked.append(index)
        return rows_of(self, index)

    monkeypatch.setattr(LabelBatch, "rows_of", counting)
    assert [dict(lab) for lab in store.labels_of(T, 5 * width + 20)] == [{"Op": 5}]
    assert len(asked) == 1
    assert [dict(lab) for lab in store.labels_of(T, 7 * width + 9)] == [{"Op": 7}, {"Two": 7}]
    assert len(asked) == 3


def test_entries_of_skips_batches_owning_none_of_the_shapes(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """Long-form entries look rows up only in batches whose owner span holds a queried
    shape, and keep every entry of those."""
    store = LabelStore()
    for k in range(50):  # contiguous batches, then one sorted array of owners
        store.add_batch(T, range(10 * k, 10 * k + 10), {"Op": k, f"K{k % 3}": "x"})
    store.add_batch(T, np.array([3, 207, 499]), {"Sparse": 1.5})
    hits = LabelBatch.hits
    asked: list[LabelBatch] = []

    def counting(self: LabelBatch, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        asked.append(self)
        return hits(self, idx)

    monkeypatch.setattr(LabelBatch, "hits", counting)
    idx = np.array([205, 3, 499])
    e = store.entries_of(np.full(3, T, np.int8), idx)
    assert len(asked) == 4  # batches 0, 20 and 49 and the sparse one
    got = [(int(p), e.keys[k], v) for p, k, v in zip(e.pos, e.key, e.val.tolist(), strict=True)]
    assert got == [
        (0, "Op", 20), (0, "K2", "x"),
        (1, "Op", 0), (1, "K0", "x"), (1, "Sparse", 1.5),
        (2, "Op", 49), (2, "K1", "x"), (2, "Sparse", 1.5),
    ]  # fmt: skip
    assert e.keys == ["Op", "K0", "K2", "K1", "Sparse"]  # in order of first batch


def test_rollback_forgets_labels_of_a_failed_operation(model) -> None:
    v = pgcad.Vertex(0, 0)
    v.add_label(K=1)
    with pytest.raises(RuntimeError):
        with model.transaction():
            v.add_label(K=2, New="x")
            model.labels.add_batch(0, range(0, 1), {"B": 1.0})
            raise RuntimeError("boom")
    assert [lab.to_dict() for lab in v.labels] == [{"K": 1}]
    assert "New" not in model.labels.keys and "B" not in model.labels.keys
    v.add_label(K=3)
    assert v.labels.get("K") == 3 and len(v.labels) == 2
