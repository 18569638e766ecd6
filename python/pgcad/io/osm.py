"""OpenStreetMap (PBF, XML, ``.osm.bz2``) through pyosmium: buildings, parts, roads, blocks.

One pass over the file (pyosmium ``FileProcessor`` with node locations and
multipolygon assembly) collects the features; everything after that is
vectorized (shapely, pyproj): reprojection into a local metric frame
(:mod:`pgcad.crs`), repair, road buffering, and one bulk face build.

What becomes what (``kinds``):

``"building"``
    ``building=*`` closed ways and multipolygons -> faces, Kind=Building.
``"building:part"``
    ``building:part=*`` (and no ``building``) -> faces, Kind=BuildingPart.
``"highway"``
    ``highway=*`` ways (but :data:`NOT_BUILT`) buffered to road surfaces (``area=yes``: the
    polygon itself) -> faces, Kind=Road, with ``RoadWidth`` (m, see :func:`road_widths`).
``"road_centerline"``
    ``highway=*`` ways -> open wires, Kind=RoadCenterline, with ``RoadWidth``.
``"block"``
    ``place=city_block`` polygons -> faces, Kind=Block, BlockSource="osm".
``"road_block"``
    Polygons enclosed by the street network (:data:`BLOCK_HIGHWAYS`) minus the road
    surfaces -> faces, Kind=Block, BlockSource="roads".

Every shape has one label: ``Source="osm"``, ``Id`` (``"way/123"``,
``"relation/45"``), ``Kind``, every OSM tag under its own key (as given: strings),
plus ``HasParts`` (bool) and ``PartCoverage`` (fraction of the outline covered by
parts) on buildings, ``RoadWidth`` (float, m) on roads and centre lines, and
``BlockSource`` on blocks. ``HasParts`` is true when ``building:part`` polygons cover at
least :data:`HAS_PARTS_COVERAGE` of the outline: a generator then builds the parts instead.

Nothing in a file is fatal. Outlines cut by the extract boundary are skipped and lines
clipped to their nodes inside; unclosed outlines, multipolygons that cannot be assembled
(members missing or rings broken) and degenerate ways are skipped; self-intersecting
polygons are repaired with ``shapely.make_valid`` (polygonal parts kept); unparseable
Simple-3D-Buildings values (:mod:`pgcad.city.semantics`) and road widths are reported.
All of it is counted in the :class:`~pgcad.io.report.ImportReport` attached as
``model.meta["import_report"]``.
"""

from __future__ import annotations

import concurrent.futures
import functools
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad._arrays import csr_gather
from pgcad.build import faces_from_polygons
from pgcad.crs import WGS84, Frame, crs_string, local_frame
from pgcad.io import FormatError
from pgcad.io.report import ImportReport
from pgcad.io.vector import clean_polygons, wires_from_lines
from pgcad.labels import array_column, const_column, sparse_columns, take_columns
from pgcad.model import Model
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = [
    "BLOCK_HIGHWAYS",
    "DEFAULT_KINDS",
    "DEFAULT_ROAD_WIDTH",
    "HAS_PARTS_COVERAGE",
    "KINDS",
    "LANE_WIDTH",
    "NOT_BUILT",
    "ROAD_WIDTHS",
    "read",
    "road_widths",
]

KINDS = ("building", "building:part", "highway", "road_centerline", "block", "road_block")
DEFAULT_KINDS = ("building", "building:part", "highway", "block")

#: Width of one lane (m): ``width = lanes * LANE_WIDTH`` when ``width`` is not tagged.
LANE_WIDTH = 3.25
#: Default carriageway width (m) per ``highway`` value.
ROAD_WIDTHS: dict[str, float] = {
    "motorway": 12.0, "trunk": 11.0, "primary": 10.0, "secondary": 8.0, "tertiary": 7.0,
    "motorway_link": 6.0, "trunk_link": 6.0, "primary_link": 6.0, "secondary_link": 5.0,
    "tertiary_link": 5.0, "unclassified": 6.0, "residential": 6.0, "living_street": 5.0,
    "pedestrian": 5.0, "busway": 6.0, "bus_guideway": 4.0, "road": 6.0, "service": 4.0,
    "track": 3.0, "raceway": 8.0, "footway": 2.0, "path": 2.0, "cycleway": 2.0,
    "bridleway": 2.0, "steps": 2.0, "corridor": 2.0, "sidewalk": 2.0, "crossing": 2.0,
    "construction": 4.0, "proposed": 4.0, "platform": 3.0,
}  # fmt: skip
#: Width (m) of every other ``highway`` value.
DEFAULT_ROAD_WIDTH = 4.0
#: Highways whose centre lines bound blocks (``"road_block"``).
BLOCK_HIGHWAYS = frozenset({
    "motorway", "trunk", "primary", "secondary", "tertiary", "motorway_link", "trunk_link",
    "primary_link", "secondary_link", "tertiary_link", "unclassified", "residential",
    "living_street", "pedestrian", "road", "busway",
})  # fmt: skip
#: An outline is replaced by its parts (``HasParts=True``) when they cover this fraction.
HAS_PARTS_COVERAGE = 0.5
#: Road blocks smaller than this (m²) are dropped as traffic islands.
MIN_BLOCK_AREA = 100.0
_KIND_NAME = {
    "building": "Building",
    "building:part": "BuildingPart",
    "block": "Block",
    "road_block": "Block",
    "highway": "Road",
}


@dataclass
class _Scan:
    """What one pass over the file collected (lon/lat WKB, tags)."""

    poly_ids: list[str] = field(default_factory=list)
    poly_kind: list[str] = field(default_factory=list)
    poly_tags: list[dict[str, str]] = field(default_factory=list)
    poly_wkb: list[Any] = field(default_factory=list)  # hex WKB (way ring / multipolygon)
    poly_is_ring: list[bool] = field(default_factory=list)
    line_ids: list[str] = field(default_factory=list)
    line_tags: list[dict[str, str]] = field(default_factory=list)
    line_wkb: list[Any] = field(default_factory=list)  # hex WKB or a shapely geometry
    candidates: dict[int, tuple[str, list[int]]] = field(default_factory=dict)
    assembled: set[int] = field(default_factory=set)
    #: lon/lat geometries already built (the PBF reader), instead of the WKB lists
    poly_geoms: NDArray[np.object_] | None = None
    line_geoms: NDArray[np.object_] | None = None

    def add_area(
        self, fid: str, kind: str, tags: dict[str, str], ring: bool, wkb: Any = None
    ) -> None:
        """Record an area feature (a closed way's ring, or a multipolygon)."""
        self.poly_ids.append(fid)
        self.poly_kind.append(kind)
        self.poly_tags.append(tags)
        self.poly_is_ring.append(ring)
        if wkb is not None:
            self.poly_wkb.append(wkb)

    def add_line(self, fid: str, tags: dict[str, str], wkb: Any = None) -> None:
        """Record a line feature (a road centre line)."""
        self.line_ids.append(fid)
        self.line_tags.append(tags)
        if wkb is not None:
            self.line_wkb.append(wkb)


def _report_unassembled(report: ImportReport, rid: int, n_missing: int, n_cut: int) -> None:
    """Say why a multipolygon relation was not assembled."""
    if n_missing or n_cut:
        why = f"{n_missing} member ways missing, {n_cut} cut by the extract"
        report.skip(f"relation/{rid}", "incomplete multipolygon", why)
    else:
        why = "its rings do not close or they cross"
        report.skip(f"relation/{rid}", "broken multipolygon", why)


_ROADISH = frozenset({"highway", "road_centerline", "road_block"})


#: ``highway`` values of roads that do not (yet, or any more) exist: not imported.
NOT_BUILT = frozenset({"proposed", "planned", "abandoned", "razed", "disused", "no"})


def _kind_of(tags: Any, want: frozenset[str]) -> str | None:
    """The import kind of an object from its tags (``building=no`` is no building)."""
    b = tags.get("building")
    if b is not None and b != "no":
        return "building" if "building" in want else None
    bp = tags.get("building:part")
    if bp is not None and bp != "no":
        return "building:part" if "building:part" in want else None
    h = tags.get("highway")
    if h is not None and h not in NOT_BUILT:
        return "highway" if want & _ROADISH else None
    if tags.get("place") == "city_block":
        return "block" if "block" in want else None
    return None


def _tag_dict(o: Any) -> dict[str, str]:
    """The tags of an osmium object as a dict (straight through the C++ tag iterator,
    without building a ``Tag`` wrapper per tag in Python)."""
    data = getattr(o, "_pyosmium_data", None)
    if data is None:  # pyosmium < 4: tags are a C++ list of Tag
        return {t.k: t.v for t in o.tags}
    it, nxt = data.tags_begin(), data.tags_next
    out: dict[str, str] = {}
    try:
        while True:
            k, v = nxt(it)
            out[k] = v
    except StopIteration:
        return out


#: The tag keys that make an object worth reading (see :func:`_kind_of`).
_SCAN_KEYS = ("building", "building:part", "highway", "place")


def _scan_pbf(path: Path, want: frozenset[str], report: ImportReport, bbox: Any = None) -> _Scan:
    """The objects of a PBF file, read in bulk by the Rust core (``_core.read_osm_pbf``):
    the same features, tags and reports as :func:`_scan` (pyosmium), several times faster.
    Multipolygon rings are joined at shared end nodes and filled even-odd."""
    from pgcad import _core

    try:
        box = None
        if bbox is not None:
            b0, b1, b2, b3 = (float(v) for v in bbox)
            box = (b0, b1, b2, b3)
        x = _core.read_osm_pbf(str(path), list(_SCAN_KEYS), box)
    except OSError as e:
        raise RuntimeError(str(e)) from e
    keys, values = x["keys"], x["values"]
    toff = x["tag_offsets"].tolist()
    kind, ids = x["kind"].tolist(), x["id"].tolist()
    closed, n_nodes = x["closed"].tolist(), x["n_nodes"].tolist()
    missing, cut, assembled = x["missing"].tolist(), x["cut"].tolist(), x["assembled"].tolist()
    poff = x["point_offsets"].tolist()
    coords = x["coords"].reshape(-1, 2)
    sc = _Scan()
    ring_rows: list[int] = []  # closed ways kept as areas
    line_rows: list[int] = []  # open ways kept as lines (complete)
    clipped: list[int] = []  # lines cut by the extract (their feature rows)
    clipped_at: list[int] = []
    rel_rows: list[int] = []  # assembled relations kept as areas
    cut_runs = _CutRuns(coords, poff, np.flatnonzero((x["kind"] == 0) & (x["missing"] > 0)))
    for i in range(len(kind)):
        tags = dict(zip(keys[toff[i] : toff[i + 1]], values[toff[i] : toff[i + 1]], strict=True))
        k = _kind_of(tags, want)
        if k is None:
            continue
        if kind[i] == 1:
            rid = ids[i]
            if k == "highway" and tags.get("area") != "yes":
                continue
            if not assembled[i]:
                _report_unassembled(report, rid, missing[i], cut[i])
                continue
            del tags["type"]  # as libosmium's areas: the relation type is not a feature tag
            sc.add_area(f"relation/{rid}", k, tags, ring=False)
            rel_rows.append(i)
            continue
        wid = f"way/{ids[i]}"
        is_area = k != "highway" or (closed[i] and tags.get("area") == "yes")
        if is_area and not closed[i]:
            report.skip(wid, "unclosed outline", f"{n_nodes[i]} nodes")
            continue
        pts = coords[poff[i] : poff[i + 1]]
        if missing[i]:
            if is_area:
                report.skip(wid, "incomplete (nodes outside the extract)",
                            f"{missing[i]} of {n_nodes[i]} nodes missing")  # fmt: skip
                continue
            if not cut_runs.n_runs.get(i):
                report.skip(wid, "incomplete (nodes outside the extract)",
                            f"{missing[i]} of {n_nodes[i]} nodes missing")  # fmt: skip
                continue
            report.repair(wid, "clipped at the extract boundary",
                          f"{n_nodes[i] - missing[i]} of {n_nodes[i]} nodes kept")  # fmt: skip
            clipped.append(i)
            clipped_at.append(len(sc.line_ids))
        elif len(pts) < 2:
            report.skip(wid, "degenerate way", "fewer than 2 distinct locations")
            continue
        if is_area:
            sc.add_area(wid, k, tags, ring=True)
            ring_rows.append(i)
        else:
            sc.add_line(wid, tags)
            if not missing[i]:
                line_rows.append(i)
    sc.poly_geoms = _pbf_polygons(x, coords, poff, ring_rows, rel_rows)
    lines = np.empty(len(sc.line_ids), dtype=object)
    is_clipped = np.zeros(len(sc.line_ids), dtype=bool)
    is_clipped[clipped_at] = True
    lines[is_clipped] = cut_runs.geometries(clipped)
    lines[~is_clipped] = _csr_geoms(coords, poff, line_rows, shapely.linestrings)
    sc.line_geoms = lines
    return sc


def _csr_geoms(coords: NDArray[np.float64], poff: list[int], rows: list[int], make: Any) -> Any:
    """One geometry per feature row from its CSR points (``make``: linestrings/-rings)."""
    if not rows:
        return np.zeros(0, dtype=object)
    r = np.asarray(rows, dtype=np.int64)
    off = np.asarray(poff, dtype=np.int64)
    pts, owner = csr_gather(off, coords, r)
    return make(pts, indices=owner) if len(pts) else np.zeros(0, dtype=object)


def _pbf_polygons(
    x: dict[str, Any], coords: NDArray[np.float64], poff: list[int], ring_rows: list[int],
    rel_rows: list[int],
) -> NDArray[np.object_]:  # fmt: skip
    """Polygons of the kept closed ways (None when fewer than 4 points) then of the kept
    relations (their rings filled even-odd, as nested outer and inner rings)."""
    out = np.full(len(ring_rows) + len(rel_rows), None, dtype=object)
    if ring_rows:
        r = np.asarray(ring_rows, dtype=np.int64)
        off = np.asarray(poff, dtype=np.int64)
        ok = (off[r + 1] - off[r]) >= 4
        rings = _csr_geoms(coords, poff, r[ok].tolist(), shapely.linearrings)
        slot = np.flatnonzero(ok)
        out[slot] = shapely.polygons(rings) if len(rings) else rings
    if rel_rows:
        out[len(ring_rows) :] = _relation_polygons(x, np.asarray(rel_rows, dtype=np.int64))
    return out


def _relation_polygons(x: dict[str, Any], rows: NDArray[np.int64]) -> NDArray[np.object_]:
    """The areas of assembled relations from their rings, filled even-odd. The usual case
    (one outer ring holding disjoint inner ones: courtyards) is built for all relations
    at once; the others ring by ring (:func:`_even_odd`)."""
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
    ok[ks[first]] = shapely.is_valid(polys[keep[first]])
    if inner.any():
        inside = shapely.contains_properly(polys[shell_of[inner]], polys[keep[inner]])
        ok[ks[inner][~inside]] = False
    simple = ok[ks]
    built = shapely.polygons(rings[keep[simple]], indices=ks[simple])
    # shapely.polygons with indices fills slots 0..max: take the kept relations' slots
    has = np.unique(ks[simple])
    out[has] = built[has]
    # holes touching or overlapping each other: not a valid polygon; fall back
    redo = np.flatnonzero(~ok)
    if len(has):
        bad = has[~shapely.is_valid(out[has])]
        redo = np.union1d(redo, bad)
    for j in redo.tolist():
        out[j] = _even_odd(polys[keep[ks == j]])
    return out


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

    def __init__(self, coords: NDArray[np.float64], poff: list[int], rows: NDArray[np.int64]):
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


def _scan(path: Path, want: frozenset[str], report: ImportReport) -> _Scan:
    import osmium

    keys = _SCAN_KEYS
    fp = (
        osmium.FileProcessor(str(path))
        .with_areas(osmium.filter.KeyFilter(*keys))
        .with_filter(
            osmium.filter.EntityFilter(osmium.osm.WAY | osmium.osm.RELATION | osmium.osm.AREA)
        )
        .with_filter(osmium.filter.KeyFilter(*keys))
    )
    wkb = osmium.geom.WKBFactory()
    make_line, make_multi = wkb.create_linestring, wkb.create_multipolygon
    Area, Way, Relation = osmium.osm.Area, osmium.osm.Way, osmium.osm.Relation
    sc = _Scan()
    o: Any
    for o in fp:
        cls = type(o)
        if cls is Area and o.from_way():
            continue  # closed ways come as ways (one object each, no area assembly needed)
        tags = _tag_dict(o)
        k = _kind_of(tags, want)
        if k is None:
            continue
        if cls is Area:
            if k == "highway" and tags.get("area") != "yes":
                continue
            rid = o.orig_id()
            sc.assembled.add(rid)
            try:
                g = make_multi(o)
            except RuntimeError as e:
                report.skip(f"relation/{rid}", "broken multipolygon", str(e))
                continue
            sc.add_area(f"relation/{rid}", k, tags, ring=False, wkb=g)
        elif cls is Way:
            wid = f"way/{o.id}"
            closed = o.is_closed()
            is_area = k != "highway" or (closed and tags.get("area") == "yes")
            if is_area and not closed:
                report.skip(wid, "unclosed outline", f"{len(o.nodes)} nodes")
                continue
            try:
                g = make_line(o)
            except (osmium.InvalidLocationError, RuntimeError) as e:
                g = _clipped_line(o, wid, report, is_area, str(e))
                if g is None:
                    continue
            if is_area:
                sc.add_area(wid, k, tags, ring=True, wkb=g)
            else:
                sc.add_line(wid, tags, wkb=g)
        elif cls is Relation:
            if tags.get("type") not in ("multipolygon", "boundary"):
                continue
            if k == "highway" and tags.get("area") != "yes":
                continue
            sc.candidates[o.id] = (k, [m.ref for m in o.members if m.type == "w"])
    failed = {r: ms for r, (_k, ms) in sc.candidates.items() if r not in sc.assembled}
    if failed:
        _diagnose(path, failed, report)
    return sc


def _diagnose(path: Path, failed: dict[int, list[int]], report: ImportReport) -> None:
    """Report why multipolygons were not assembled: members missing or cut, or bad rings."""
    import osmium

    members = {w for ms in failed.values() for w in ms}
    seen: set[int] = set()
    cut: set[int] = set()
    fp = (
        osmium.FileProcessor(str(path), osmium.osm.NODE | osmium.osm.WAY)
        .with_locations()
        .with_filter(osmium.filter.EntityFilter(osmium.osm.WAY))
        .with_filter(osmium.filter.IdFilter(members))
    )
    w: Any
    for w in fp:
        seen.add(w.id)
        if not all(n.location.valid() for n in w.nodes):
            cut.add(w.id)
    for rid, ms in sorted(failed.items()):
        n_missing = sum(w not in seen for w in ms)
        n_cut = sum(w in cut for w in ms)
        _report_unassembled(report, rid, n_missing, n_cut)


def _clipped_line(way: Any, wid: str, report: ImportReport, is_area: bool, err: str) -> Any:
    """For a way with nodes outside the extract: skip an outline; keep the runs of nodes
    with locations of a line (reported as repaired)."""
    nodes = way.nodes
    if is_area:
        n_bad = sum(not n.location.valid() for n in nodes)
        if n_bad:
            report.skip(wid, "incomplete (nodes outside the extract)",
                        f"{n_bad} of {len(nodes)} nodes missing")  # fmt: skip
        else:
            report.skip(wid, "degenerate way", err)
        return None
    runs: list[list[tuple[float, float]]] = [[]]
    n_bad = 0
    for n in nodes:
        if n.location.valid():
            runs[-1].append((n.lon, n.lat))
        else:
            n_bad += 1
            if runs[-1]:
                runs.append([])
    if n_bad == 0:
        report.skip(wid, "degenerate way", err)
        return None
    runs = [r for r in runs if len(set(r)) >= 2]
    if not runs:
        report.skip(
            wid,
            "incomplete (nodes outside the extract)",
            f"{n_bad} of {len(way.nodes)} nodes missing",
        )
        return None
    report.repair(
        wid,
        "clipped at the extract boundary",
        f"{len(way.nodes) - n_bad} of {len(way.nodes)} nodes kept",
    )
    return shapely.MultiLineString(runs) if len(runs) > 1 else shapely.LineString(runs[0])


def road_widths(
    tags: Sequence[dict[str, Any]],
    ids: Sequence[str] | None = None,
    report: ImportReport | None = None,
) -> NDArray[np.float64]:
    """Carriageway widths (m): ``width``, else ``lanes * LANE_WIDTH``, else by ``highway``.

    Parameters
    ----------
    tags : (n,) mappings of OSM tags
    ids, report : optional
        Unparseable ``width``/``lanes`` values are reported (and the next rule used).

    Returns
    -------
    (n,) float64

    Examples
    --------
    >>> road_widths([{"highway": "primary"}, {"highway": "residential", "lanes": "3"},
    ...              {"highway": "footway", "width": "1.5 m"}, {"highway": "x", "width": "?"}])
    array([10.  ,  9.75,  1.5 ,  4.  ])
    """
    from pgcad.city.semantics import parse_length, parse_levels

    rep = report if report is not None else ImportReport()
    out = np.empty(len(tags))
    cache: dict[tuple[Any, Any, Any], tuple[float, list[tuple[str, Any, str]]]] = {}
    for i, t in enumerate(tags):
        key = (t.get("width"), t.get("lanes"), t.get("highway"))
        r = cache.get(key)
        if r is None:
            issues: list[tuple[str, Any, str]] = []
            w: float | None = None
            if key[0] is not None:
                w, why = parse_length(key[0])
                if w is None or w <= 0:
                    issues.append(("width", key[0], why or "not positive"))
                    w = None
            if w is None and key[1] is not None:
                lanes, why = parse_levels(key[1])
                if lanes is None or lanes <= 0:
                    issues.append(("lanes", key[1], why or "not positive"))
                else:
                    w = lanes * LANE_WIDTH
            if w is None:
                w = ROAD_WIDTHS.get(str(key[2]), DEFAULT_ROAD_WIDTH)
            r = cache[key] = (float(w), issues)
        out[i] = r[0]
        for k, v, why in r[1]:
            rep.invalid(ids[i] if ids is not None else str(i), k, v, f"{why}; default used")
    return out


def _polygons_from_scan(sc: _Scan) -> NDArray[np.object_]:
    if sc.poly_geoms is not None:
        return sc.poly_geoms
    n = len(sc.poly_wkb)
    out = np.full(n, None, dtype=object)
    if n == 0:
        return out
    g = shapely.from_wkb(np.array(sc.poly_wkb, dtype=object))
    ring = np.array(sc.poly_is_ring, dtype=bool)
    if ring.any():
        lines = g[ring]
        ok = shapely.get_num_coordinates(lines) >= 4
        coords, idx = shapely.get_coordinates(lines[ok], return_index=True)
        polys = np.full(int(ring.sum()), None, dtype=object)
        polys[ok] = shapely.polygons(shapely.linearrings(coords, indices=idx))
        out[ring] = polys
    out[~ring] = g[~ring]
    return out


def _has_parts(
    buildings: NDArray[np.object_], parts: NDArray[np.object_]
) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    """Per building: whether its parts cover at least :data:`HAS_PARTS_COVERAGE` of it,
    and the fraction of its area covered by parts (a part belongs to a building when at
    least half of the part lies in it)."""
    none = (np.zeros(len(buildings), dtype=bool), np.zeros(len(buildings)))
    if len(buildings) == 0 or len(parts) == 0:
        return none
    tree = shapely.STRtree(parts)
    bi, pi = tree.query(buildings, predicate="intersects")
    # a part whose envelope overlap with the outline is under half its area cannot count
    p_area = shapely.area(parts)
    maybe = _envelope_overlap(buildings[bi], parts[pi]) >= 0.5 * p_area[pi]
    bi, pi = bi[maybe], pi[maybe]
    if len(bi) == 0:
        return none
    inter = _overlap_areas(buildings[bi], parts[pi])
    deep = inter > 0
    bi, pi, inter = bi[deep], pi[deep], inter[deep]
    if len(bi) == 0:
        return none
    inside = inter >= 0.5 * p_area[pi]
    # Parts rarely overlap: the sum of their overlaps with the outline is the coverage.
    covered = np.bincount(bi[inside], inter[inside], minlength=len(buildings))
    cover = np.minimum(1.0, covered / np.maximum(shapely.area(buildings), 1e-12))
    return cover >= HAS_PARTS_COVERAGE, cover


def _envelope_overlap(a: NDArray[np.object_], b: NDArray[np.object_]) -> NDArray[np.float64]:
    """Area of the overlap of the envelopes of ``a[i]`` and ``b[i]`` (an upper bound of
    the area of ``a[i] & b[i]``)."""
    ba, bb = shapely.bounds(a), shapely.bounds(b)
    w = np.minimum(ba[:, 2], bb[:, 2]) - np.maximum(ba[:, 0], bb[:, 0])
    h = np.minimum(ba[:, 3], bb[:, 3]) - np.maximum(ba[:, 1], bb[:, 1])
    return np.maximum(w, 0.0) * np.maximum(h, 0.0)


def _overlap_areas(a: NDArray[np.object_], b: NDArray[np.object_]) -> NDArray[np.float64]:
    """Area of ``a[i] & b[i]`` for pairs of polygons, computing few intersections: one
    DE-9IM matrix per pair tells pairs that merely touch (0) and pairs where one lies in
    the other (the smaller area) from the partial overlaps (intersected)."""
    out = np.zeros(len(a))
    if len(a) == 0:
        return out
    m = shapely.relate(a, b).tolist()
    deep = np.array([x[0] == "2" for x in m], dtype=bool)  # interiors overlap in 2D
    b_in_a = np.array([x[6] == "F" and x[7] == "F" for x in m], dtype=bool)
    a_in_b = np.array([x[2] == "F" and x[5] == "F" for x in m], dtype=bool)
    out[deep & b_in_a] = shapely.area(b[deep & b_in_a])
    only_a = deep & a_in_b & ~b_in_a
    out[only_a] = shapely.area(a[only_a])
    cut = deep & ~a_in_b & ~b_in_a
    if cut.any():
        out[cut] = shapely.area(shapely.intersection(a[cut], b[cut]))
    return out


def _nested(polys: NDArray[np.object_]) -> list[tuple[int, int]]:
    """Pairs ``(inner, outer)`` of polygons with at least half of ``inner`` inside ``outer``
    (the smaller of two overlapping polygons is the inner one)."""
    if len(polys) < 2:
        return []
    a, b = shapely.STRtree(polys).query(polys, predicate="intersects")
    keep = a < b
    a, b = a[keep], b[keep]
    area = shapely.area(polys)
    # neighbours that touch overlap in a sliver of their envelopes: not nested
    maybe = _envelope_overlap(polys[a], polys[b]) >= 0.5 * np.minimum(area[a], area[b])
    a, b = a[maybe], b[maybe]
    inter = _overlap_areas(polys[a], polys[b])
    small = np.where(area[a] <= area[b], a, b)
    big = np.where(area[a] <= area[b], b, a)
    hit = (inter > 0) & (inter >= 0.5 * area[small])
    return list(zip(small[hit].tolist(), big[hit].tolist(), strict=True))


def _road_surfaces(
    lines: NDArray[np.object_], widths: NDArray[np.float64], ids: list[str]
) -> tuple[NDArray[np.object_], NDArray[np.int64]]:
    """Road surfaces: the centre lines buffered by half their widths (flat ends, mitred
    joins), as clean polygons with the index of their line."""
    buf = shapely.buffer(lines, widths / 2, cap_style="flat", join_style="mitre", mitre_limit=2.0)
    return clean_polygons(buf, ids, ImportReport(), assume_valid=True)


def _road_blocks(lines: NDArray[np.object_], surfaces: NDArray[np.object_]) -> list[Any]:
    """Polygons enclosed by centre lines, minus the road surfaces, largest parts."""
    if len(lines) == 0:
        return []
    noded = shapely.union_all(lines)
    cells = shapely.get_parts(shapely.polygonize(shapely.get_parts(noded)))
    if len(cells) == 0:
        return []
    roads = shapely.union_all(surfaces) if len(surfaces) else None
    if roads is not None:
        cells = shapely.difference(cells, roads)
    parts = shapely.get_parts(cells)
    parts = parts[(shapely.get_type_id(parts) == 3) & (shapely.area(parts) >= MIN_BLOCK_AREA)]
    return list(parts)


def read(
    path: str | os.PathLike[str],
    *,
    crs: Any = None,
    origin: Any = None,
    bbox: Sequence[float] | None = None,
    model: Model | None = None,
    report: ImportReport | None = None,
    kinds: Iterable[str] = DEFAULT_KINDS,
    engine: str = "auto",
) -> ShapeList:
    """Read buildings, building parts, roads and blocks from an OpenStreetMap file.

    Parameters
    ----------
    path : str or PathLike
        ``.osm.pbf``/``.pbf``, ``.osm`` (XML) or ``.osm.bz2``.
    crs : str or pyproj.CRS, optional
        World CRS (projected, metres); default a transverse Mercator centred on the data
        (or the model's CRS if it has one). See :func:`pgcad.crs.local_frame`.
    origin : (2,) or (3,) float, optional
        World coordinates of the local origin (default: 0 for the default transverse
        Mercator, else the data's bounding box centre rounded to metres).
    bbox : (4,) float, optional
        Keep only features intersecting ``(min_lon, min_lat, max_lon, max_lat)``.
    model : Model, optional
        Target model (default: a new one).
    report : ImportReport, optional
        Receives every skipped/repaired feature and unparseable tag (default: a new one);
        attached as ``model.meta["import_report"]``.
    kinds : iterable of str
        What to import, from :data:`KINDS` (default :data:`DEFAULT_KINDS`).
    engine : {"auto", "pgcad", "pyosmium"}
        Who reads the file. ``"pgcad"``: the Rust core's bulk PBF reader (``.osm.pbf``
        only; multipolygon rings joined at shared end nodes, filled even-odd); it gives
        the same features, tags and reports as pyosmium, several times faster.
        ``"pyosmium"``: libosmium through pyosmium (every format: PBF, XML, ``.bz2``;
        libosmium's multipolygon assembler). ``"auto"`` (default): pgcad for PBF files,
        pyosmium for the rest.

    Returns
    -------
    ShapeList
        Faces (z = 0, normal +z; buildings, parts, roads, blocks in file order), then the
        road centre line wires. See the module docstring for the labels.

    Raises
    ------
    pgcad.io.FormatError
        If the file is missing or is not OSM data (bad features are reported instead).
    ValueError
        For an unknown kind, or a ``crs`` that is not a projected metric CRS (or differs
        from the model's).

    Examples
    --------
    >>> import pgcad.data
    >>> shapes = read(pgcad.data.demo_path())
    >>> len(shapes.labeled(Kind="Building")), len(shapes.labeled(Kind="BuildingPart"))
    (446, 126)
    >>> b = shapes.labeled(Kind="Building", building="church")
    >>> len(b) > 0, b.model.crs
    (True, 'EPSG:32635')
    """
    want = frozenset(kinds)
    unknown = want - set(KINDS)
    if unknown:
        raise ValueError(f"unknown OSM kinds {sorted(unknown)} (known: {', '.join(KINDS)})")
    p = Path(path)
    m = model if model is not None else Model()
    rep = report if report is not None else ImportReport(p.name)
    if not p.is_file():
        raise FormatError(f"cannot read {str(p)!r}: no such file")
    if engine not in ("auto", "pgcad", "pyosmium"):
        raise ValueError(f"unknown engine {engine!r} (known: auto, pgcad, pyosmium)")
    is_pbf = p.name.lower().endswith(".pbf")
    if engine == "pgcad" and not is_pbf:
        raise ValueError(f"engine 'pgcad' reads .osm.pbf files only, not {p.name!r}")
    try:
        if engine == "pgcad" or (engine == "auto" and is_pbf):
            # features far from the bbox are not even looked at (the exact test follows)
            sc = _scan_pbf(p, want, rep, bbox)
        else:
            sc = _scan(p, want, rep)
    except RuntimeError as e:  # unreadable or corrupt file
        raise FormatError(f"cannot read {str(p)!r} as OpenStreetMap data: {e}") from e

    polys_ll = _polygons_from_scan(sc)
    for i in np.flatnonzero(shapely.is_missing(polys_ll)):
        rep.skip(sc.poly_ids[i], "degenerate polygon", "fewer than 3 distinct nodes")
    lines_ll = (
        sc.line_geoms
        if sc.line_geoms is not None
        else shapely.from_wkb(
            np.array(
                [g if isinstance(g, str) else shapely.to_wkb(g) for g in sc.line_wkb], dtype=object
            )
        )
        if sc.line_wkb
        else np.zeros(0, dtype=object)
    )
    keep_p = ~shapely.is_missing(polys_ll)
    keep_l = np.ones(len(lines_ll), dtype=bool)
    if bbox is not None:
        box = shapely.box(*np.asarray(bbox, dtype=float))
        keep_p &= shapely.intersects(polys_ll, box)
        keep_l &= shapely.intersects(lines_ll, box)
    pidx, lidx = np.flatnonzero(keep_p), np.flatnonzero(keep_l)
    all_ll = np.concatenate([polys_ll[pidx], lines_ll[lidx]])

    # The frame.
    if m.crs is not None:
        if crs is not None and crs_string(crs) != m.crs:
            raise ValueError(f"the model's CRS is {m.crs!r}; cannot import into {crs!r}")
        frame = Frame(m.crs, np.asarray(m.origin, dtype=np.float64), WGS84)
    elif len(all_ll):
        frame = local_frame(shapely.total_bounds(all_ll), crs, origin=origin)
    else:
        frame = None
    if frame is not None:
        frame.apply_to(m)
        rep.note("frame", f"crs {frame.crs}, origin {frame.origin.tolist()}")
    local = frame.transform_geometries(all_ll) if frame is not None else all_ll
    polys_loc, lines_loc = local[: len(pidx)], local[len(pidx) :]

    # Roads: centre lines buffered by their widths, in a second thread (GEOS releases the
    # GIL) while this one cleans the polygons and looks at building parts.
    ltags = [sc.line_tags[i] for i in lidx]
    lids = [sc.line_ids[i] for i in lidx]
    widths = road_widths(ltags, lids, rep)
    buffering = None
    if len(lines_loc) and want & {"highway", "road_block"}:
        pool = concurrent.futures.ThreadPoolExecutor(max_workers=1)
        buffering = pool.submit(_road_surfaces, lines_loc, widths, lids)
        pool.shutdown(wait=False)

    # Polygon features: buildings, parts, blocks, road areas.
    pkind = np.array(sc.poly_kind, dtype=object)[pidx] if len(pidx) else np.zeros(0, object)
    pids = [sc.poly_ids[i] for i in pidx]
    polys, psrc = clean_polygons(polys_loc, pids, rep)
    face_kind = pkind[psrc] if len(psrc) else np.zeros(0, object)
    wanted = [k for k in ("building", "building:part", "block", "highway") if k in want]
    sel = np.isin(face_kind, wanted) if len(face_kind) else np.zeros(0, bool)

    # Building parts replace the outlines they lie in.
    is_b_poly = sel & (face_kind == "building")
    is_p_poly = sel & (face_kind == "building:part")
    has, cover = _has_parts(polys[is_b_poly], polys[is_p_poly])
    b_ids = [pids[r] for r in psrc[is_b_poly]]
    for inner, outer in _nested(polys[is_b_poly]):
        if b_ids[inner] != b_ids[outer]:
            rep.add("note", "building inside another building", b_ids[inner],
                    f"lies in {b_ids[outer]}; tag it building:part?")  # fmt: skip

    # Tag semantics: report unparseable values of buildings and parts at import.
    bp_rows = np.unique(psrc[is_b_poly | is_p_poly])
    if len(bp_rows):
        from pgcad.city.semantics import building_parameters

        bp_tags = [dict(sc.poly_tags[pidx[r]], Id=pids[r]) for r in bp_rows.tolist()]
        building_parameters(bp_tags, report=rep)

    surfaces, s_src = np.zeros(0, object), np.zeros(0, np.int64)
    if buffering is not None:
        surfaces, s_src = buffering.result()

    # Blocks enclosed by the street network.
    rb_geoms = np.zeros(0, object)
    if "road_block" in want and len(lines_loc):
        blk = np.array([t.get("highway") in BLOCK_HIGHWAYS for t in ltags], dtype=bool)
        rb_geoms = np.array(
            _road_blocks(lines_loc[blk], surfaces[blk[s_src]] if len(s_src) else surfaces),
            dtype=object,
        )

    # The feature table (polygon features, line features, road blocks) and the faces.
    n_pf, n_lf = len(pidx), len(lidx)
    feat_tags: list[dict[str, str]] = [sc.poly_tags[i] for i in pidx] + ltags
    feat_tags += [{}] * len(rb_geoms)
    feat_ids = pids + lids + [f"roadblock/{i}" for i in range(len(rb_geoms))]
    parts_g = [polys[sel], surfaces if "highway" in want else surfaces[:0], rb_geoms]
    fg = np.concatenate(parts_g)
    frow = np.concatenate([psrc[sel], n_pf + s_src[: len(parts_g[1])],
                           n_pf + n_lf + np.arange(len(rb_geoms))])  # fmt: skip
    fkind = np.concatenate([face_kind[sel], np.full(len(parts_g[1]), "highway", object),
                            np.full(len(rb_geoms), "road_block", object)])  # fmt: skip
    fwidth = np.concatenate([np.full(int(sel.sum()), np.nan), widths[s_src[: len(parts_g[1])]],
                             np.full(len(rb_geoms), np.nan)])  # fmt: skip
    is_b = fkind == "building"
    has_col = np.zeros(len(fg), dtype=bool)
    has_col[is_b] = has
    cov_col = np.zeros(len(fg))
    cov_col[is_b] = cover

    # Labels and the one bulk build per geometry kind.
    feat_cols = sparse_columns(feat_tags)
    feat_cols["Id"] = array_column(np.array(feat_ids, dtype=object))
    out: list[ShapeList] = []
    with m.transaction():
        if len(fg):
            fs = faces_from_polygons(fg, model=m, validate=False)  # cleaned above
            kind_names = np.array([_KIND_NAME[k] for k in fkind.tolist()], dtype=object)
            cols = take_columns(feat_cols, frow)
            cols["Source"] = const_column("osm")
            cols["Kind"] = array_column(kind_names)
            cols["HasParts"] = array_column(has_col, present=is_b)
            cols["PartCoverage"] = array_column(cov_col, present=is_b)
            cols["RoadWidth"] = array_column(fwidth)
            bsrc = np.full(len(fg), None, dtype=object)
            bsrc[fkind == "block"] = "osm"
            bsrc[fkind == "road_block"] = "roads"
            if np.isin(fkind, ["block", "road_block"]).any():
                cols["BlockSource"] = array_column(bsrc)
            m.labels.add_columns(int(ShapeType.FACE), fs.indices, cols)
            for k, c in zip(*np.unique(kind_names, return_counts=True), strict=True):
                rep.count_read(str(k), int(c))
            out.append(fs)
        if "road_centerline" in want and len(lines_loc):
            parts, li = shapely.get_parts(lines_loc, return_index=True)
            ok = shapely.length(parts) > 1e-6
            parts, li = parts[ok], li[ok]
            ws = wires_from_lines(parts, model=m)
            cols = take_columns(feat_cols, n_pf + li)
            cols["Source"] = const_column("osm")
            cols["Kind"] = const_column("RoadCenterline")
            cols["RoadWidth"] = array_column(widths[li])
            m.labels.add_columns(int(ShapeType.WIRE), ws.indices, cols)
            rep.count_read("RoadCenterline", len(ws))
            out.append(ws)
    m.meta["import_report"] = rep
    return ShapeList.concat(out, model=m)
