"""TagRows: the tags of many OSM features as codes, read as the dicts would be."""

from __future__ import annotations

import itertools

import numpy as np

from pgcad.io.osm.pbf import read_extract, scan_extract
from pgcad.io.osm.scan import kind_of, kinds_of
from pgcad.io.osm.tags import TagRows
from pgcad.io.report import ImportReport
from pgcad.labels import sparse_columns, take_columns


def _same_columns(a: dict, b: dict) -> None:
    assert list(a) == list(b)
    for k in a:
        assert type(a[k]) is type(b[k])
        assert a[k].codes.tolist() == b[k].codes.tolist(), k
        assert a[k].cats == b[k].cats, k


def _random_rows(rng: np.random.Generator, n: int, dup: bool) -> tuple[list, list, list]:
    keys = ["building", "highway", "name", "area", "", "type", "x"]
    vals = ["yes", "no", "primary", "proposed", "A", "B", "city_block", "building"]
    off, ks, vs = [0], [], []
    for _ in range(n):
        m = int(rng.integers(0, 5))
        row = list(rng.choice(keys, size=m, replace=dup))
        ks += row
        vs += list(rng.choice(vals, size=m))
        off.append(len(ks))
    return off, ks, vs


def test_rows_columns_and_kinds_match_the_dicts() -> None:
    rng = np.random.default_rng(7)
    for dup in (False, True):
        for n in (0, 1, 5, 200):
            off, ks, vs = _random_rows(rng, n, dup)
            t = TagRows.from_lists(off, ks, vs)
            dicts = [dict(zip(ks[a:b], vs[a:b], strict=True)) for a, b in itertools.pairwise(off)]
            assert list(t) == dicts
            _same_columns(t.columns(), sparse_columns(dicts))
            for want in (frozenset({"building", "highway", "block"}), frozenset({"block"})):
                assert kinds_of(t, want).tolist() == [kind_of(d, want) for d in dicts]
            assert t.values_of("name") == [d.get("name") for d in dicts]
            rows = rng.integers(0, max(n, 1), size=min(n, 30)) if n else np.zeros(0, int)
            assert t.take(rows)[:] == [dicts[r] for r in rows.tolist()]
            both = t.take(rows).concat(TagRows.from_lists(off, ks, vs), empty=2)
            assert both[:] == [dicts[r] for r in rows.tolist()] + dicts + [{}, {}]


def test_columns_at_rows_are_the_taken_columns() -> None:
    """columns(rows): the columns of all rows taken at ``rows`` (repeats, any order), keys
    and categories those of all rows; rows with a key twice or all with the same keys too."""
    rng = np.random.default_rng(11)
    for dup in (False, True):
        for n in (0, 1, 5, 200):
            off, ks, vs = _random_rows(rng, n, dup)
            t = TagRows.from_lists(off, ks, vs)
            for m in (0, 3, 2 * n):
                rows = rng.integers(0, max(n, 1), size=m if n else 0)
                _same_columns(t.columns(rows), take_columns(t.columns(), rows))
    n = 100
    same = TagRows.from_lists(np.arange(0, 2 * n + 1, 2), ["a", "b"] * n, ["x", "y"] * n)
    rows = np.array([5, 5, 0])
    _same_columns(same.columns(rows), take_columns(same.columns(), rows))


def test_every_row_with_the_same_keys() -> None:
    """sparse_columns' own path for rows that all have the same keys gives the same."""
    n = 100
    ks = ["building", "name"] * n
    vs = [v for i in range(n) for v in ("yes", f"n{i % 7}")]
    t = TagRows.from_lists(np.arange(0, 2 * n + 1, 2), ks, vs)
    _same_columns(t.columns(), sparse_columns(list(t)))


def test_codes_of_a_shared_table() -> None:
    """Codes into a table with repeated and unused texts read as the texts."""
    strings = ["k", "v", "k", "unused", "v"]
    t = TagRows.from_codes([0, 2, 3], [0, 2, 2], [1, 4, 1], strings)
    assert t[:] == [{"k": "v"}, {"k": "v"}]
    assert t.strings == ["k", "v"]
    _same_columns(t.columns(), sparse_columns(t[:]))


def test_empty_keys_dropped_and_reported_as_before() -> None:
    t = TagRows.from_lists([0, 3, 4], ["", "a", "", "a"], ["1", "2", "3", "4"])
    assert t[0] == {"": "3", "a": "2"}
    assert t.drop_empty_keys() == [(0, "3")]  # the value the dict held
    assert t[:] == [{"a": "2"}, {"a": "4"}]
    assert t.drop_empty_keys() == []


def test_scan_extract_from_codes_or_texts() -> None:
    """A coded extract and its decoded twin scan to the same features and tags."""
    import pgcad.data

    want = frozenset({"building", "building:part", "highway", "block"})
    x = read_extract(pgcad.data.demo_path())
    c = read_extract(pgcad.data.demo_path(), coded=True)
    a, b = scan_extract(x, want, ImportReport()), scan_extract(c, want, ImportReport())
    assert a.poly_ids == b.poly_ids and a.line_ids == b.line_ids
    assert a.poly_tags == b.poly_tags and a.line_tags == b.line_tags
    assert all("type" not in d for d in a.poly_tags)
    assert len(a.poly_ids) > 400 and len(a.line_ids) > 1000
