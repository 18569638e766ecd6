"""OSM PBF files read in bulk by the Rust core (``_core.read_osm_pbf``).

:func:`scan_pbf` gives the same features, tags and reports as the pyosmium scanner
(:func:`pgcad.io.osm.scan.scan_osmium`), several times faster; multipolygon rings are
joined at shared end nodes and filled even-odd. :func:`check_pbf_framing` checks the
blob framing first, so a cut file is refused instead of read as a smaller one.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad._arrays import csr_gather
from pgcad.errors import FormatError
from pgcad.io.osm.extract import decode_coords, decode_tags
from pgcad.io.osm.scan import SCAN_KEYS, OsmScan, PointRows, kinds_of, report_unassembled
from pgcad.io.osm.tags import TagRows
from pgcad.io.report import ImportReport
from pgcad.io.vector import is_valid_polygons

__all__ = ["check_pbf_framing", "read_extract", "read_extract_tiles", "scan_extract", "scan_pbf"]


def scan_pbf(path: Path, want: frozenset[str], report: ImportReport, bbox: Any = None) -> OsmScan:
    """The features of a PBF file, read in bulk by the Rust core (``_core.read_osm_pbf``).

    The same features, tags and reports as :func:`~pgcad.io.osm.scan.scan_osmium`,
    several times faster. Multipolygon rings are joined at shared end nodes and filled
    even-odd (relations whose rings are not one shell with disjoint holes inside it are
    reported as repaired, ``irregular multipolygon``).

    Parameters
    ----------
    path : Path
    want : frozenset of str
        The kinds to read.
    report : ImportReport
    bbox : (4,) float, optional
        ``(min_lon, min_lat, max_lon, max_lat)``: features far from it are not read.

    Returns
    -------
    OsmScan
        With ``poly_geoms`` and ``line_geoms`` set.

    Raises
    ------
    FormatError
        A file whose blob framing is broken (:func:`check_pbf_framing`).
    RuntimeError
        Another unreadable file (the Rust reader's message).

    Examples
    --------
    >>> import pgcad.data
    >>> sc = scan_pbf(pgcad.data.demo_path(), frozenset({"building"}), ImportReport())
    >>> len(sc.poly_geoms) == len(sc.poly_ids) > 400
    True
    """
    return scan_extract(read_extract(path, bbox), want, report)


def read_extract(
    path: str | os.PathLike[str], bbox: Any = None, *, coded: bool = False
) -> dict[str, Any]:
    """The raw features of a PBF file (the Rust core's flat arrays: an *extract*, see
    :mod:`pgcad.io.osm.extract`): every way and area relation with a key of
    :data:`~pgcad.io.osm.scan.SCAN_KEYS`, in file order.

    Parameters
    ----------
    path : str or PathLike
    bbox : (4,) float, optional
        ``(min_lon, min_lat, max_lon, max_lat)``: rows whose located nodes' box misses it
        are left out (rows with no location are kept).
    coded : bool, default False
        Give the tags as the reader interns them: ``key_codes``/``value_codes`` ``(t,)``
        uint32 indices into ``strings`` (the distinct texts, a list of str) instead of
        the lists ``keys``/``values``, and the points in OSM's fixed point,
        ``coords_e7``/``ring_coords_e7`` int32 (1e-7 degrees), instead of degrees. A large
        file's tags then cost 8 bytes each, not two list entries, and its points 8 bytes,
        not 16 (:mod:`pgcad.scale.cache` reads whole countries this way;
        :func:`~pgcad.io.osm.extract.take_features` gives rows in degrees).

    Returns
    -------
    dict
        ``kind``, ``id``, ``tag_offsets``/``keys``/``values`` (or
        ``key_codes``/``value_codes``/``strings``), ``point_offsets``/``coords`` (or
        ``coords_e7``),
        ``closed``, ``n_nodes``, ``missing``, ``cut``, ``assembled``,
        ``ring_feature``/``ring_offsets``/``ring_coords`` (or ``ring_coords_e7``).

    Raises
    ------
    FormatError
        A file whose blob framing is broken (:func:`check_pbf_framing`).
    RuntimeError
        Another unreadable file (the Rust reader's message).

    Examples
    --------
    >>> import pgcad.data
    >>> x = read_extract(pgcad.data.demo_path())
    >>> len(x["id"]) + 1 == len(x["tag_offsets"]) == len(x["point_offsets"])
    True
    >>> c = read_extract(pgcad.data.demo_path(), coded=True)
    >>> [c["strings"][k] for k in c["key_codes"][:3]] == x["keys"][:3]
    True
    """
    from pgcad import _core

    check_pbf_framing(path)
    try:
        box = None
        if bbox is not None:
            b0, b1, b2, b3 = (float(v) for v in bbox)
            box = (b0, b1, b2, b3)
        x: dict[str, Any] = _core.read_osm_pbf(str(path), list(SCAN_KEYS), box)
    except OSError as e:
        raise RuntimeError(str(e)) from e
    return x if coded else decode_coords(decode_tags(x))


def read_extract_tiles(path: str | os.PathLike[str], boxes: Any) -> dict[str, Any]:
    """The coded extract of a PBF file (:func:`read_extract` with ``coded=True``) cut into
    tiles, on every core (``_core.read_osm_pbf_tiles``): every row given to each tile
    whose box meets the box of its located points (touching counts; rows with no
    location in none), and the rows reordered tile by tile (each with the first tile it
    is in, rows in no tile last, file order within).

    Parameters
    ----------
    path : str or PathLike
    boxes : (t, 4) float
        The tiles' ``(min_lon, min_lat, max_lon, max_lat)``.

    Returns
    -------
    dict
        The reordered extract, and ``tile_rows`` ``(k,)`` int32 (int64 past 2^31 rows:
        the positions of every tile's rows in it, tile after tile, each tile's in the
        file's order), ``tile_starts`` ``(t + 1,)`` int64 (tile ``i``'s rows are
        ``tile_rows[tile_starts[i]:tile_starts[i + 1]]``) and ``unlocated`` (int: rows
        with no location).

    Raises
    ------
    FormatError
        A file whose blob framing is broken (:func:`check_pbf_framing`).
    RuntimeError
        Another unreadable file (the Rust reader's message).
    ValueError
        A box that is not finite, or has its minimum above its maximum.

    Examples
    --------
    >>> import pgcad.data
    >>> x = read_extract(pgcad.data.demo_path(), coded=True)
    >>> world, nowhere = [-180.0, -90.0, 180.0, 90.0], [0.0, 0.0, 1.0, 1.0]
    >>> t = read_extract_tiles(pgcad.data.demo_path(), [world, nowhere])
    >>> located = len(x["id"]) - t["unlocated"]  # all of them in the first tile
    >>> t["tile_starts"].tolist() == [0, located, located]
    True
    >>> sorted(t["id"].tolist()) == sorted(x["id"].tolist())
    True
    """
    from pgcad import _core

    check_pbf_framing(path)
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4).tolist()  # (a few per tile)
    try:
        x: dict[str, Any] = _core.read_osm_pbf_tiles(str(path), list(SCAN_KEYS), b)
    except OSError as e:
        raise RuntimeError(str(e)) from e
    return x


def scan_extract(x: dict[str, Any], want: frozenset[str], report: ImportReport) -> OsmScan:
    """The features of an extract (:func:`read_extract`, coded or not, or one stored by
    :func:`pgcad.io.osm.extract.save_extract`): what :func:`scan_pbf` gives for its file.

    Examples
    --------
    >>> import pgcad.data
    >>> x = read_extract(pgcad.data.demo_path())
    >>> sc = scan_extract(x, frozenset({"building"}), ImportReport())
    >>> len(sc.poly_ids) > 400
    True
    """
    x = decode_coords(x)
    toff = np.asarray(x["tag_offsets"], dtype=np.int64)
    if "key_codes" in x and "strings" in x:
        table = TagRows.from_codes(toff, x["key_codes"], x["value_codes"], x["strings"])
    else:
        table = TagRows.from_lists(toff, x["keys"], x["values"])
    ids = x["id"].tolist()
    kind = np.asarray(x["kind"])
    closed, assembled = np.asarray(x["closed"], dtype=bool), np.asarray(x["assembled"], bool)
    missing, n_nodes = np.asarray(x["missing"]), x["n_nodes"]
    poff = np.asarray(x["point_offsets"], dtype=np.int64)
    coords = x["coords"].reshape(-1, 2)
    sc = OsmScan()
    cut_runs = _CutRuns(coords, poff, np.flatnonzero((kind == 0) & (missing > 0)))
    # every row's kind (kind_of) and area=yes, for all rows at once from the codes
    row_kind = kinds_of(table, want)
    area_yes = table.codes_of("area") == table.code("yes")
    use = row_kind.astype(bool)  # (kinds are non-empty texts, None not imported)
    is_rel, is_way = use & (kind == 1), use & (kind != 1)
    # relations: highways only as areas (area=yes), the others when assembled
    rel_area = is_rel & ((row_kind != "highway") | area_yes)
    unassembled = rel_area & ~assembled
    rel_ok = rel_area & assembled
    # ways: an area unless a highway that is not a closed area=yes way
    is_area = is_way & ((row_kind != "highway") | (closed & area_yes))
    unclosed = is_area & ~closed
    rest = is_way & ~unclosed
    has_runs = np.zeros(len(kind), dtype=bool)
    has_runs[list(cut_runs.n_runs)] = True
    cut = rest & (missing > 0)
    incomplete = cut & (is_area | ~has_runs)
    clip = cut & ~incomplete
    degenerate = rest & (missing == 0) & (np.diff(poff) < 2)  # points located
    kept = rest & ~incomplete & ~degenerate
    # the reports, in row order as the rows are met
    for i in np.flatnonzero(unassembled | unclosed | incomplete | clip | degenerate).tolist():
        nn, nm = int(n_nodes[i]), int(missing[i])
        if unassembled[i]:
            report_unassembled(report, ids[i], nm, int(x["cut"][i]))
        elif unclosed[i]:
            report.skip(f"way/{ids[i]}", "unclosed outline", f"{nn} nodes")
        elif incomplete[i]:
            report.skip(f"way/{ids[i]}", "incomplete (nodes outside the extract)",
                        f"{nm} of {nn} nodes missing")  # fmt: skip
        elif clip[i]:
            report.repair(f"way/{ids[i]}", "clipped at the extract boundary",
                          f"{nn - nm} of {nn} nodes kept")  # fmt: skip
        else:
            report.skip(f"way/{ids[i]}", "degenerate way", "fewer than 2 distinct locations")
    ring = kept & is_area
    line = kept & ~is_area
    poly = ring | rel_ok
    poly_rows = np.flatnonzero(poly)
    ring_rows = np.flatnonzero(ring).tolist()  # closed ways kept as areas
    rel_rows = np.flatnonzero(rel_ok).tolist()  # assembled relations kept as areas
    feat_line = np.flatnonzero(line)  # rows of the line features
    clipped = np.flatnonzero(clip).tolist()  # lines cut by the extract (their feature rows)
    line_rows = np.flatnonzero(line & ~clip).tolist()  # open ways kept as lines (complete)
    poly_kind = row_kind[poly_rows].tolist()
    in_rel = kind[poly_rows] == 1
    sc.poly_ids = [f"relation/{ids[i]}" if r else f"way/{ids[i]}"
                   for i, r in zip(poly_rows.tolist(), in_rel.tolist(), strict=True)]  # fmt: skip
    sc.poly_kind = poly_kind
    sc.poly_is_ring = (~in_rel).tolist()
    # as libosmium's areas: the relation type is not a feature tag
    keep = ~((kind == 1)[table.entry_rows()] & (table.key_codes == table.code("type")))
    sc.poly_tags = table.take(poly_rows, keep)
    sc.line_ids = [f"way/{ids[i]}" for i in feat_line.tolist()]
    sc.line_tags = table.take(feat_line)
    rel_ids = [f"relation/{ids[i]}" for i in rel_rows]
    sc.poly_geoms, sc.poly_points = _pbf_polygons(
        x, coords, poff, ring_rows, rel_rows, rel_ids, report
    )
    # the complete lines are left as points (built by the reader), the clipped ones built
    lines = np.empty(len(sc.line_ids), dtype=object)
    is_clipped = np.zeros(len(sc.line_ids), dtype=bool)
    is_clipped[np.flatnonzero(clip[feat_line])] = True
    lines[is_clipped] = cut_runs.geometries(clipped)
    sc.line_geoms = lines
    sc.line_points = _point_rows(coords, poff, line_rows, np.flatnonzero(~is_clipped))
    return sc


#: The OSM PBF format's limits: BlobHeader at most 64 KiB, Blob at most 32 MiB.
_MAX_BLOB_HEADER, _MAX_BLOB = 64 * 1024, 32 * 1024 * 1024


def check_pbf_framing(path: str | os.PathLike[str]) -> int:
    """Check the blob framing of an OSM PBF file: every blob complete, nothing after.

    Reads only the blob headers (a few bytes per 8,000 objects). A file cut inside a
    blob, or a few bytes into the length prefix of the next one, would otherwise read
    as a smaller valid file.

    Parameters
    ----------
    path : str or PathLike

    Returns
    -------
    int
        The number of blobs (the OSMHeader one included).

    Raises
    ------
    FormatError
        Naming the byte offset of the blob that is cut or malformed.

    Examples
    --------
    >>> import pgcad.data
    >>> check_pbf_framing(pgcad.data.demo_path()) > 1
    True
    """
    p = Path(path)
    size = p.stat().st_size
    n = 0
    with open(p, "rb") as f:
        off = 0
        while off < size:
            if off + 4 > size:
                raise FormatError(f"truncated: {size - off} bytes of a 4-byte blob length",
                                  path=p, where=f"byte {off}")  # fmt: skip
            f.seek(off)
            hl = int.from_bytes(f.read(4), "big")
            if not 0 < hl <= _MAX_BLOB_HEADER:
                raise FormatError(f"blob header length {hl} is not in 1..{_MAX_BLOB_HEADER}",
                                  path=p, where=f"byte {off}")  # fmt: skip
            head = f.read(hl)
            if len(head) < hl:
                raise FormatError(f"truncated blob header ({len(head)} of {hl} bytes)",
                                  path=p, where=f"byte {off}")  # fmt: skip
            ds = _blob_datasize(head)
            if ds is None or not 0 <= ds <= _MAX_BLOB:
                raise FormatError("malformed blob header (no valid datasize)",
                                  path=p, where=f"byte {off}")  # fmt: skip
            end = off + 4 + hl + ds
            if end > size:
                raise FormatError(f"truncated blob ({size - off - 4 - hl} of {ds} bytes)",
                                  path=p, where=f"byte {off}")  # fmt: skip
            off, n = end, n + 1
    if n == 0:
        raise FormatError("empty file", path=p, where="byte 0")
    return n


def _varint(b: bytes, i: int) -> tuple[int, int]:
    v = shift = 0
    while True:
        if i >= len(b) or shift > 63:
            raise IndexError("varint")
        c = b[i]
        i += 1
        v |= (c & 0x7F) << shift
        shift += 7
        if c < 0x80:
            return v, i


def _blob_datasize(head: bytes) -> int | None:
    """Field 3 (``datasize``) of a protobuf ``BlobHeader``, None if malformed."""
    i = 0
    try:
        while i < len(head):
            key, i = _varint(head, i)
            field_no, wire = key >> 3, key & 7
            if wire == 0:
                v, i = _varint(head, i)
                if field_no == 3:
                    return v
            elif wire == 2:
                ln, i = _varint(head, i)
                i += ln
            else:
                return None
    except IndexError:
        return None
    return None


def _point_rows(
    coords: NDArray[np.float64], poff: NDArray[np.int64], rows: Any, slots: NDArray[np.int64]
) -> PointRows:
    """The points of feature rows ``rows`` (CSR), features ``slots`` of the scan."""
    r = np.asarray(rows, dtype=np.int64).reshape(-1)
    off = np.asarray(poff, dtype=np.int64)
    pts, _owner = csr_gather(off, coords, r)
    new_off = np.zeros(len(r) + 1, dtype=np.int64)
    np.cumsum(off[r + 1] - off[r], out=new_off[1:])
    return PointRows(np.asarray(slots, dtype=np.int64), new_off, pts)


def _pbf_polygons(
    x: dict[str, Any], coords: NDArray[np.float64], poff: Any, ring_rows: list[int],
    rel_rows: list[int], rel_ids: list[str], report: ImportReport,
) -> tuple[NDArray[np.object_], PointRows]:  # fmt: skip
    """Polygons of the kept relations (their rings filled even-odd, as nested outer and
    inner rings), after the kept closed ways (None: fewer than 4 points, or given as
    points, unbuilt, by the :class:`~pgcad.io.osm.scan.PointRows`)."""
    out = np.full(len(ring_rows) + len(rel_rows), None, dtype=object)
    r = np.asarray(ring_rows, dtype=np.int64)
    off = np.asarray(poff, dtype=np.int64)
    ok = (off[r + 1] - off[r]) >= 4
    points = _point_rows(coords, off, r[ok], np.flatnonzero(ok))
    if rel_rows:
        out[len(ring_rows) :] = _relation_polygons(
            x, np.asarray(rel_rows, dtype=np.int64), rel_ids, report
        )
    return out, points


def _relation_polygons(
    x: dict[str, Any],
    rows: NDArray[np.int64],
    ids: Sequence[str] | None = None,
    report: ImportReport | None = None,
) -> NDArray[np.object_]:
    """The areas of assembled relations from their rings, filled even-odd. The usual case
    (one outer ring holding disjoint inner ones: courtyards) is built for all relations
    at once; the others ring by ring (:func:`_even_odd`), reported as repaired (``ids``:
    the feature id of each row)."""
    rf = x["ring_feature"]
    roff = x["ring_offsets"]
    rc = x["ring_coords"].reshape(-1, 2)
    out = np.full(len(rows), None, dtype=object)
    if len(rf) == 0:
        return out
    rings = shapely.linearrings(rc, indices=np.repeat(np.arange(len(rf)), np.diff(roff)))
    polys = shapely.polygons(rings)
    area = shapely.area(polys)
    slot = np.full(int(rf.max()) + 1, -1, dtype=np.int64)
    slot[rows] = np.arange(len(rows))
    rs = slot[rf]  # the output slot of each ring (-1: a relation not kept)
    keep = np.flatnonzero(rs >= 0)
    # rings by relation, the largest first: the candidate shell
    keep = keep[np.lexsort((-area[keep], rs[keep]))]
    ks = rs[keep]
    first = np.r_[True, ks[1:] != ks[:-1]]
    shell_of = keep[first][np.cumsum(first) - 1]  # per kept ring, its relation's shell
    inner = ~first
    ok = np.ones(len(rows), dtype=bool)
    ok[ks[first]] = is_valid_polygons(polys[keep[first]])  # (GEOS only where unsure)
    if inner.any():
        inside = shapely.contains_properly(polys[shell_of[inner]], polys[keep[inner]])
        ok[ks[inner][~inside]] = False
    simple = ok[ks]
    # shapely.polygons with indices wants every slot 0..max used: build compacted slots
    has, dense = np.unique(ks[simple], return_inverse=True)
    if len(has):
        out[has] = shapely.polygons(rings[keep[simple]], indices=dense.reshape(-1))
    # holes touching or overlapping each other: not a valid polygon; fall back
    redo = np.flatnonzero(~ok)
    if len(has):
        bad = has[~is_valid_polygons(out[has])]
        redo = np.union1d(redo, bad)
    if len(redo) == 0:
        return out
    # each relation's rings lie together in ``keep`` (sorted by relation), largest first
    lo, hi = np.searchsorted(ks, redo), np.searchsorted(ks, redo, side="right")
    try:  # all at once, as _even_odd makes them one by one
        out[redo], n_bad = _even_odd_many(polys[keep], lo, hi)
    except Exception:  # (a GEOS error: raised where the relation by relation loop does)
        n_bad = None
    for i, j in enumerate(redo.tolist()):
        if n_bad is None:
            out[j] = _even_odd(polys[keep[lo[i] : hi[i]]])
        if report is not None and ids is not None:
            n = int(hi[i] - lo[i])
            n_inv = (
                int(n_bad[i]) if n_bad is not None
                else int((~shapely.is_valid(polys[keep[lo[i] : hi[i]]])).sum())
            )  # fmt: skip
            why = f"{n} rings filled even-odd" + (f", {n_inv} self-intersecting" if n_inv else "")
            report.repair(ids[j], "irregular multipolygon", why)
    return out


def _even_odd_many(
    rings: NDArray[np.object_], lo: NDArray[np.int64], hi: NDArray[np.int64]
) -> tuple[NDArray[np.object_], NDArray[np.int64]]:
    """:func:`_even_odd` of the ring polygons ``rings[lo[i]:hi[i]]`` of each area ``i``
    (non-empty runs, the largest ring first), GEOS called once per step for all areas,
    and the number of invalid rings of each. The same geometries: a valid ring is its
    own ``make_valid`` (GEOS gives a copy of a valid geometry)."""
    size = hi - lo
    n = len(size)
    member = np.repeat(np.arange(n), size)
    first = np.cumsum(size) - size  # each area's first (largest) ring in ``ring``
    ring = rings[np.repeat(lo - first, size) + np.arange(len(member))]
    if not np.isfinite(shapely.area(ring)).all():  # (argmax would not be the first)
        raise ValueError("a ring without a finite area")
    valid = is_valid_polygons(ring)
    n_bad = np.bincount(member[~valid], minlength=n)
    # one valid shell holding the others properly: the polygon of them, if valid
    other = np.ones(len(ring), dtype=bool)
    other[first] = False
    held = shapely.contains_properly(ring[first][member[other]], ring[other])
    inside = np.bincount(member[other][~held], minlength=n) == 0
    out = np.empty(n, dtype=object)
    done = np.zeros(n, dtype=bool)
    for i in np.flatnonzero(valid[first] & inside).tolist():
        holes = [shapely.get_exterior_ring(o) for o in ring[first[i] + 1 : first[i] + size[i]]]
        g = shapely.Polygon(shapely.get_exterior_ring(ring[first[i]]), holes)
        if shapely.is_valid(g):
            out[i], done[i] = g, True
    # the others: the symmetric difference of their (valid) rings in order, step by step
    fixed = ring.copy()
    fixed[~valid] = shapely.make_valid(ring[~valid])
    rest = np.flatnonzero(~done)
    acc = fixed[first[rest]]
    for t in range(1, int(size[rest].max()) if len(rest) else 0):
        more = size[rest] > t
        acc[more] = shapely.symmetric_difference(acc[more], fixed[first[rest[more]] + t])
    out[rest] = acc
    return out, n_bad


def _even_odd(rings: NDArray[np.object_]) -> Any:
    """The area of some ring polygons filled even-odd (a ring inside an odd number of
    rings is a hole). The usual case, one outer ring holding disjoint inner ones (a
    courtyard building), is built directly; anything else by symmetric differences."""
    area = shapely.area(rings)
    k = int(np.argmax(area))
    shell, others = rings[k], np.delete(rings, k)
    if shapely.is_valid(shell) and shapely.contains_properly(shell, others).all():
        g = shapely.Polygon(
            shapely.get_exterior_ring(shell), [shapely.get_exterior_ring(o) for o in others]
        )
        if shapely.is_valid(g):
            return g
    return functools.reduce(shapely.symmetric_difference, shapely.make_valid(rings))


class _CutRuns:
    """The runs of points inside the extract of lines cut by it (NaN marks a missing
    node), found for all such lines at once. Repeated locations are already collapsed,
    so a run of two points has two distinct points; shorter runs are dropped."""

    def __init__(self, coords: NDArray[np.float64], poff: Any, rows: NDArray[np.int64]):
        pts, owner = csr_gather(np.asarray(poff, dtype=np.int64), coords, rows)
        bad = np.isnan(pts[:, 0])
        # a new run after every missing node and at every line's first point
        start = bad | np.r_[True, owner[1:] != owner[:-1]]
        run = np.cumsum(start) - 1
        ok = ~bad
        pts, owner, run = pts[ok], owner[ok], run[ok]
        size = np.bincount(run, minlength=int(run.max()) + 1 if len(run) else 0)
        keep = size[run] >= 2
        self.pts, self.run, self.line = pts[keep], run[keep], rows[owner[keep]]
        first = np.r_[True, self.run[1:] != self.run[:-1]] if len(self.run) else self.run
        run_line = self.line[first.astype(bool)] if len(self.run) else self.line
        lines, counts = np.unique(run_line, return_counts=True)
        #: number of kept runs per feature row
        self.n_runs = dict(zip(lines.tolist(), counts.tolist(), strict=True))

    def geometries(self, rows: list[int]) -> NDArray[np.object_]:
        """A LineString (one run) or MultiLineString per feature row of ``rows``."""
        out = np.empty(len(rows), dtype=object)
        if not rows:
            return out
        want = np.isin(self.line, rows)
        _ids, run_idx = np.unique(self.run[want], return_inverse=True)
        parts = shapely.linestrings(self.pts[want], indices=run_idx.reshape(-1))
        first = np.r_[True, np.diff(run_idx.reshape(-1)) != 0]
        part_line = self.line[want][first]
        slot = {r: j for j, r in enumerate(rows)}
        part_slot = np.array([slot[r] for r in part_line.tolist()], dtype=np.int64)
        n_parts = np.bincount(part_slot, minlength=len(rows))
        single = n_parts[part_slot] == 1
        out[part_slot[single]] = parts[single]
        multi = np.flatnonzero(n_parts > 1)
        if len(multi):
            sel = ~single
            m_idx = np.searchsorted(multi, part_slot[sel])
            out[multi] = shapely.multilinestrings(parts[sel], indices=m_idx)
        return out
