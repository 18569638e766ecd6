"""Labels: read-only mappings, columnar storage, vectorized selection."""

from __future__ import annotations

import numpy as np
import pytest

import pgcad
from pgcad import F, Label, ShapeList, ShapeType


def test_label_mapping_semantics():
    lab = Label({"A": 1, "B": "x"})
    assert lab["Missing"] is None
    assert "A" in lab and "Missing" not in lab
    assert dict(lab) == {"A": 1, "B": "x"}
    with pytest.raises(TypeError):
        lab["A"] = 2  # type: ignore[index]


def test_exists_needs_all_pairs_in_one_label(model):
    v = pgcad.Vertex(0, 0)
    v.add_label({"Location": "Side"})
    v.add_label(RingNumber=0)
    assert v.labels.exists(Location="Side")
    assert not v.labels.exists(Location="Side", RingNumber=0)
    assert not ShapeList([v]).labeled(Location="Side", RingNumber=0)
    assert v.labels.get("RingNumber") == 0
    assert v.labels.exists(lambda lab: lab["Location"] == "Side")


def test_bool_int_and_str_values_do_not_mix(model):
    a, b, c = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(2, 0)
    a.add_label(K=1)
    b.add_label(K=True)
    c.add_label(K="1")
    s = ShapeList([a, b, c])
    assert s.labeled(K=1) == ShapeList([a])
    assert s.labeled(K=True) == ShapeList([b])
    assert s.labeled(K="1") == ShapeList([c])
    assert s.labeled(K=1.0) == ShapeList([a])


def test_bulk_labels_and_latest_value(model):
    vs = ShapeList([pgcad.Vertex(x, 0) for x in range(6)])
    vs.add_label({"Kind": "post"})
    vs[::2].add_label(lambda v: {"Height": v.position.x * 2})
    vs[4:].add_label(Height=100)
    h = vs.label_values("Height")
    assert np.isnan(h[1]) and h[2] == 4.0 and h[4] == 100 and h[5] == 100
    assert (F.label("Height") > 3).evaluate(vs).tolist() == [False, False, True, False, True, True]
    assert len(vs.where(F.label("Kind") == "post")) == 6
    assert len(vs.where(F.label("Kind") != "post")) == 0
    assert F.label("Height").exists().evaluate(vs).tolist() == [1, 0, 1, 0, 1, 1]
    assert vs[4].labels.to_list() == [{"Kind": "post"}, {"Height": 8.0}, {"Height": 100}]


def test_bad_label_values_are_rejected(model):
    v = pgcad.Vertex(0, 0)
    with pytest.raises(TypeError, match="label value of 'K'"):
        v.add_label(K=[1, 2])
    with pytest.raises(TypeError, match="keys"):
        v.add_label({3: "x"})


def test_labels_are_columnar(model):
    from pgcad.build import faces_from_rings

    n = 1000
    pos = np.tile(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0]], float), (n, 1))
    faces = faces_from_rings(pos, np.full(n, 3), np.ones(n, np.int64))
    pgcad.FaceExtrusion("E", faces).set_value(1.0).apply()
    batches = sum(len(b) for b in model.labels.batches.values())
    assert batches < 20  # one batch per kind of created shape, not one per shape
    edges = ShapeList.all(model, ShapeType.EDGE)
    assert len(edges.labeled(Location="Side", RingNumber=0)) == 3 * n


def test_numeric_values_in_categorical_columns(model):
    from pgcad.labels import sparse_columns

    vs = ShapeList([pgcad.Vertex(x, 0) for x in range(3)])
    cols = sparse_columns([{"Level": 2}, {"Level": 5, "Name": "x"}, {}])
    model.labels.add_columns(int(ShapeType.VERTEX), vs.indices, cols)
    levels = vs.label_values("Level")
    assert levels[:2].tolist() == [2.0, 5.0] and np.isnan(levels[2])
    assert len(vs.where(F.label("Level") > 3)) == 1
    assert vs.label_values("Name").tolist() == [None, "x", None]


# ---- fast paths agree with the general ones --------------------------------------------
from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from pgcad.labels import CodedColumn, LabelBatch, sparse_columns  # noqa: E402

_values = st.one_of(st.none(), st.sampled_from(["a", "b", "c", ""]), st.text(max_size=3))


def _decode(col, n):  # type: ignore[no-untyped-def]
    return [col.get(i) for i in range(n)]


@given(st.lists(_values, min_size=65, max_size=200))
def test_string_categories_fast_path(values) -> None:  # type: ignore[no-untyped-def]
    fast = CodedColumn.from_strings(values)
    assert _decode(fast, len(values)) == values
    # codes follow first appearance, like the general constructor
    assert fast.cats == list(dict.fromkeys(v for v in values if v is not None))


@given(
    st.lists(
        st.fixed_dictionaries({"k": _values, "n": st.integers(0, 5), "s": st.sampled_from("xy")}),
        min_size=65,
        max_size=150,
    )
)
def test_uniform_rows_fast_path(rows) -> None:  # type: ignore[no-untyped-def]
    """Rows with the same keys take the column-wise path; the values read back are the
    same as from rows whose keys differ (the general path)."""
    cols = sparse_columns(rows)
    for key in ("k", "n", "s"):
        assert _decode(cols[key], len(rows)) == [r[key] for r in rows]
    mixed = [*rows, {"other": 1}]
    cols2 = sparse_columns(mixed)
    for key in ("k", "n", "s"):
        assert _decode(cols2[key], len(rows)) == [r[key] for r in rows]


_tag_rows = st.lists(
    st.dictionaries(st.sampled_from(["a", "b", "c", "d"]), st.sampled_from(["x", "y", "", "z"])),
    max_size=150,
)


@given(_tag_rows)
def test_string_rows_with_differing_keys(rows) -> None:  # type: ignore[no-untyped-def]
    """Rows of string values whose keys differ (OSM tags) take the flattened path: each
    column reads back its rows' values, categories in order of first appearance, keys
    in order of first appearance; the same as the general path of a non-string row."""
    n = len(rows)
    cols = sparse_columns(rows)
    keys = list(dict.fromkeys(k for r in rows for k in r))
    assert list(cols) == keys
    for key in keys:
        want = [r.get(key) for r in rows]
        assert _decode(cols[key], n) == want
        assert cols[key].cats == list(dict.fromkeys(v for v in want if v is not None))
        assert cols[key].codes.dtype == np.int32
    general = sparse_columns([*rows, {"zz": 1}])  # one non-string value: the general path
    for key in keys:
        assert general[key].cats == cols[key].cats
        assert general[key].codes[:n].tolist() == cols[key].codes.tolist()


@given(st.lists(st.integers(0, 3000), min_size=1, max_size=3000, unique=True), st.data())
def test_dense_locate_matches_binary_search(owners, data) -> None:  # type: ignore[no-untyped-def]
    owners = np.sort(np.asarray(owners, dtype=np.int64))
    b = LabelBatch(0, owners, {}, 0, True)
    idx = np.asarray(
        data.draw(st.lists(st.integers(-5, 3100), min_size=1025, max_size=1500)), dtype=np.int64
    )
    got = b.locate(idx)
    pos = {int(o): i for i, o in enumerate(owners)}
    assert got.tolist() == [pos.get(int(i), -1) for i in idx]


_sparse_rows = st.lists(
    st.dictionaries(
        st.sampled_from([f"k{i}" for i in range(24)]),
        st.one_of(st.text(max_size=3), st.integers(-5, 5), st.booleans(), st.floats(-2, 2)),
        max_size=6,
    ),
    min_size=1,
    max_size=40,
)


@given(_sparse_rows, st.data())
def test_sparse_batches_copies_and_long_form_agree(rows, data) -> None:  # type: ignore[no-untyped-def]
    """Many sparse keys (the OSM case): labels read back row by row, through copies of
    copies (columns taken lazily) and in long form (``entries_of``) are the same."""
    with pgcad.Model() as m:
        vs = [pgcad.Vertex(float(i), 0.0) for i in range(len(rows))]
    m.labels.add_rows(0, np.arange(len(rows)), rows)
    expect = [[r] if r else [{}] for r in rows]
    assert [v.labels.to_list() for v in vs] == expect
    # copy some vertices twice over (their labels follow them)
    pick = np.array(data.draw(st.lists(st.integers(0, len(rows) - 1), min_size=1)))
    with m:
        first = [pgcad.Vertex(9.0, float(i)) for i in range(len(pick))]
        second = [pgcad.Vertex(8.0, float(i)) for i in range(len(pick))]
    n0 = len(rows)
    m.labels.copy_labels(0, pick, np.arange(n0, n0 + len(pick)))
    m.labels.copy_labels(
        0, np.arange(n0, n0 + len(pick)), np.arange(n0 + len(pick), n0 + 2 * len(pick))
    )
    for v, p in zip(second, pick.tolist(), strict=True):
        assert v.labels.to_list() == expect[p]
    idx = np.arange(m.count(ShapeType.VERTEX))
    e = m.labels.entries_of(np.zeros(len(idx), np.int8), idx)
    for i in idx.tolist():
        got = {
            e.keys[k]: v for k, v, p in zip(e.key, e.val, e.pos, strict=True) if p == i and k >= 0
        }
        want = {k: v for lab in m.labels.labels_of(0, i) for k, v in lab.items()}
        assert got == want
    assert len(first) == len(second)


def test_taken_coded_columns_share_one_category_index_built_on_first_use():
    src = CodedColumn.from_strings(["a", "b", None, "a"])  # (made without an index)
    t1 = src.take(np.array([3, 1]))
    t2 = t1.take(np.array([1, 0]))  # taken from a taken column
    assert src._index is None and t1._index is None  # take builds no index
    assert t2.eq("a").tolist() == [False, True] and t2.eq("z") is False
    assert t2.index is src.index is t1.index  # built once, on the source
    assert t1.eq("b").tolist() == [False, True]
    # a column taken after the index exists shares it at once
    assert src.take(np.array([0])).index is src.index
