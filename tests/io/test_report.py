"""The import report: counting, de-duplication, merging."""

from __future__ import annotations

from pgcad.io.report import ImportReport


def test_the_same_event_counts_once() -> None:
    """An unparseable tag met at import and again by the recipe is one event."""
    r = ImportReport("x.osm")
    r.invalid("way/1", "height", "9 m?", "default used")
    r.invalid("way/1", "height", "9 m?", "default used")
    r.invalid("way/2", "height", "9 m?", "default used")
    r.note("frame", "crs A")
    r.note("frame", "crs A")  # notes without a feature are kept as they come
    assert r.n_invalid == 2 and r.ids("invalid") == ["way/1", "way/2"]
    assert len(r.of("note")) == 2
    other = ImportReport()
    other.invalid("way/2", "height", "9 m?", "default used")
    other.skip("way/3", "degenerate polygon")
    other.count_read("Building", 4)
    r.merge(other)
    assert r.n_invalid == 2 and r.n_skipped == 1 and r.n_read == 4
