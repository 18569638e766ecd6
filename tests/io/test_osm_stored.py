"""Stored extracts: a tile's rows taken from the whole extract read as a cut tile file."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pgcad.data
from pgcad.errors import FormatError
from pgcad.io.arrayfile import map_arrays
from pgcad.io.osm.extract import decode_coords, decode_tags, take_features
from pgcad.io.osm.pbf import read_extract, scan_extract
from pgcad.io.osm.stored import store_extract, take_stored
from pgcad.io.report import ImportReport

DEMO = pgcad.data.demo_path()
CODED = read_extract(DEMO, coded=True)
WANT = frozenset({"building", "building:part", "highway", "block"})


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    p = tmp_path_factory.mktemp("stored") / "x.arrays"
    store_extract(p, CODED, tile_rows=np.arange(5, dtype=np.int32))
    with map_arrays(p) as m:
        yield m


def _same(a: dict, b: dict) -> None:
    a, b = decode_coords(decode_tags(a)), decode_coords(decode_tags(b))
    assert a["keys"] == b["keys"] and a["values"] == b["values"]
    for k in sorted(set(a) - {"keys", "values", "strings", "key_codes", "value_codes"}):
        assert np.array_equal(np.asarray(a[k]), np.asarray(b[k]), equal_nan=True), k


@settings(max_examples=40, deadline=None)
@given(st.sets(st.integers(0, len(CODED["id"]) - 1), max_size=300))
def test_taken_rows_equal_the_rows_cut_in_memory(stored, rows):
    rows = sorted(rows)
    got = take_stored(stored, rows)
    _same(got, take_features(CODED, rows))
    # only the texts the rows use, each once, in the stored order
    used = sorted({*got["key_codes"].tolist(), *got["value_codes"].tolist()})
    assert used == list(range(len(got["strings"])))
    order = [CODED["strings"].index(s) for s in got["strings"]]
    assert order == sorted(order)


def test_a_tile_reads_the_same_features_from_the_store(stored):
    rows = np.flatnonzero(CODED["kind"] == 1)[:20].tolist() + list(range(0, 3000, 2))
    rows = sorted(set(rows))
    a = scan_extract(take_stored(stored, rows), WANT, ImportReport())
    b = scan_extract(take_features(CODED, rows), WANT, ImportReport())
    assert a.poly_ids == b.poly_ids and len(a.poly_ids) > 100 and a.line_ids == b.line_ids
    for g, h in zip(a.poly_geoms, b.poly_geoms, strict=True):  # (None: given by points)
        assert (g is None and h is None) or g.equals(h)
    for k in ("slots", "offsets", "points"):
        assert np.array_equal(getattr(a.poly_points, k), getattr(b.poly_points, k)), k


def test_no_rows_and_extra_arrays(stored):
    empty = take_stored(stored, [])
    assert len(empty["id"]) == 0 and empty["strings"] == [] and empty["tag_offsets"].tolist() == [0]
    assert stored["tile_rows"].tolist() == [0, 1, 2, 3, 4]
    with pytest.raises(ValueError, match="names of the extract's own arrays"):
        store_extract("/unused.arrays", CODED, id=np.zeros(1))


def test_rows_outside_the_store_and_foreign_files_are_refused(stored, tmp_path):
    with pytest.raises(FormatError, match="rows outside its"):
        take_stored(stored, [len(CODED["id"])])
    from pgcad.io.arrayfile import write_arrays

    write_arrays(tmp_path / "other.arrays", {"id": np.arange(3)})
    with map_arrays(tmp_path / "other.arrays") as m, pytest.raises(FormatError, match="no \\["):
        take_stored(m, [0])


def test_texts_and_degrees_store_as_codes_and_fixed_point(tmp_path):
    """An extract of texts and degrees stores as the reader's own codes and fixed point:
    taken back, it equals the coded extract, texts outside the BMP included."""
    plain = read_extract(DEMO)
    plain = dict(plain, values=[*plain["values"][:-1], "\U0001f3e0 \ud800"])  # (a lone surrogate)
    p = tmp_path / "p.arrays"
    store_extract(p, plain)
    with map_arrays(p) as m:
        rows = [0, len(plain["id"]) - 1]
        got = decode_tags(take_stored(m, list(range(len(plain["id"])))))
        assert got["values"] == plain["values"] and got["keys"] == plain["keys"]
        assert np.array_equal(decode_coords(got)["coords"], plain["coords"], equal_nan=True)
        _same(take_stored(m, rows), take_features(plain, rows))


def _row(x: dict, i: int) -> tuple:
    """Row ``i`` of an extract as plain values: id, tags, points, rings."""
    x = decode_coords(decode_tags(x))
    x = dict(x, coords=np.nan_to_num(x["coords"], nan=-999.0))  # (missing nodes: NaN)
    t, p = x["tag_offsets"], x["point_offsets"]
    rings = np.flatnonzero(np.asarray(x["ring_feature"]) == i)
    ro = x["ring_offsets"]
    return (int(x["id"][i]), x["keys"][t[i] : t[i + 1]], x["values"][t[i] : t[i + 1]],
            np.asarray(x["coords"]).reshape(-1, 2)[p[i] : p[i + 1]].tolist(),
            [np.asarray(x["ring_coords"]).reshape(-1, 2)[ro[r] : ro[r + 1]].tolist()
             for r in rings])  # fmt: skip


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_rows_taken_in_any_order_and_stored_in_any_order(tmp_path_factory, seed):
    """Rows come out in the order asked for, and an extract stored in another order
    (a tiled run stores it tile by tile) gives the same rows from their positions."""
    n = len(CODED["id"])
    rels = np.flatnonzero(CODED["kind"] == 1)[:6].tolist()
    rng = np.random.default_rng(seed)
    rows = rng.choice(n, 40, replace=False).tolist() + [r for r in rels if rng.random() < 0.7]
    rows = list(dict.fromkeys(rows))
    got = take_features(CODED, rows)
    for k, r in enumerate(rows[:12]):
        assert _row(got, k) == _row(CODED, r)
    order = rng.permutation(n)
    p = tmp_path_factory.mktemp("order") / "o.arrays"
    store_extract(p, CODED, order=order)
    at = np.empty(n, dtype=np.int64)
    at[order] = np.arange(n)
    with map_arrays(p) as m:
        assert np.array_equal(
            np.diff(m["ring_feature"]) >= 0, np.ones(len(m["ring_feature"]) - 1, bool)
        )
        _same(take_stored(m, at[np.sort(rows)]), take_features(CODED, np.sort(rows)))
    with pytest.raises(ValueError, match="not a permutation"):
        store_extract(p, CODED, order=order[:-1])
    with pytest.raises(ValueError, match="not a permutation"):
        store_extract(p, CODED, order=np.zeros(n, dtype=np.int64))
    with pytest.raises(ValueError, match="must be distinct"):
        take_features(CODED, [3, 1, 3])


def test_an_extract_stored_as_it_is_is_the_file_its_own_order_stores(tmp_path):
    import filecmp

    n = len(CODED["id"])
    rows = np.arange(5, dtype=np.int32)
    store_extract(tmp_path / "as_is.arrays", CODED, tile_rows=rows)
    store_extract(tmp_path / "gathered.arrays", CODED, order=np.arange(n), tile_rows=rows)
    assert filecmp.cmp(tmp_path / "as_is.arrays", tmp_path / "gathered.arrays", shallow=False)
    # rings not by feature: stored by feature all the same (gathered, not written as is)
    rf = np.asarray(CODED["ring_feature"])
    assert len(rf) > 2
    swapped = dict(CODED)
    perm = np.arange(len(rf))
    perm[[0, -1]] = perm[[-1, 0]]
    ro = np.asarray(CODED["ring_offsets"])
    lengths = np.diff(ro)[perm]
    swapped["ring_feature"] = rf[perm]
    swapped["ring_offsets"] = np.concatenate([[0], np.cumsum(lengths)])
    pts = np.asarray(CODED["ring_coords_e7"]).reshape(-1, 2)
    swapped["ring_coords_e7"] = np.concatenate([pts[ro[i] : ro[i + 1]] for i in perm])
    store_extract(tmp_path / "swapped.arrays", swapped, tile_rows=rows)
    store_extract(tmp_path / "ref.arrays", swapped, order=np.arange(n), tile_rows=rows)
    assert filecmp.cmp(tmp_path / "ref.arrays", tmp_path / "swapped.arrays", shallow=False)
    with map_arrays(tmp_path / "swapped.arrays") as m:
        assert (np.diff(m["ring_feature"]) >= 0).all()
