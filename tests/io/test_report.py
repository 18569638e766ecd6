"""The import report (counting, de-duplication, merging) and atomic output files."""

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


def test_written_files_get_the_usual_mode(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Atomic writes go through a private temporary file; the output itself gets the
    mode any new file gets (0666 minus the umask), not the temporary's 0600."""
    import os
    import stat

    from pgcad.io import _UMASK, atomic_open

    target = tmp_path / "out.txt"
    with atomic_open(target, "w") as f:
        f.write("x")
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o666 & ~_UMASK
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]
