"""One pass over an OpenStreetMap file: the features worth reading, with their tags.

:class:`OsmScan` holds what a scanner collected (ids, kinds, tags and lon/lat
geometries of area and line features); :func:`scan_osmium` fills it through pyosmium
(every format: PBF, XML, ``.osm.bz2``; libosmium's multipolygon assembler), and
:func:`pgcad.io.osm.pbf.scan_pbf` through the Rust core's bulk PBF reader.
:func:`pgcad.io.osm.read` turns a scan into shapes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad._arrays import csr_gather
from pgcad.io.osm.tags import TagRows
from pgcad.io.report import ImportReport

__all__ = [
    "NOT_BUILT",
    "SCAN_KEYS",
    "OsmScan",
    "PointRows",
    "drop_empty_keys",
    "kind_of",
    "kinds_of",
    "polygons_from_scan",
    "report_unassembled",
    "scan_osmium",
    "tag_dict",
]


@dataclass
class PointRows:
    """Features given by their lon/lat points and not built yet (the PBF reader's closed
    ways and complete lines): feature ``slots[i]`` has the points
    ``points[offsets[i]:offsets[i + 1]]``, a polygon's one ring or a line. A reader
    builds them once, where it wants them (e.g. already in its local frame).

    Examples
    --------
    >>> pr = PointRows(np.array([3]), np.array([0, 4]),
    ...                np.array([[0, 0], [2, 0], [2, 1], [0, 0]], float))
    >>> pr.bounds().tolist(), pr.build([0], ring=True)[0].area
    ([[0.0, 0.0, 2.0, 1.0]], 1.0)
    """

    slots: NDArray[np.int64]
    offsets: NDArray[np.int64]
    points: NDArray[np.float64]

    def bounds(self) -> NDArray[np.float64]:
        """``(k, 4)`` per feature the box of its points (as ``shapely.bounds``).

        Examples
        --------
        >>> PointRows(np.array([0, 1]), np.array([0, 2, 4]),
        ...           np.array([[0, 0], [1, 2], [5, 5], [4, 6]], float)).bounds().tolist()
        [[0.0, 0.0, 1.0, 2.0], [4.0, 5.0, 5.0, 6.0]]
        """
        if len(self.slots) == 0:
            return np.zeros((0, 4))
        starts = self.offsets[:-1]
        lo = np.minimum.reduceat(self.points, starts, axis=0)
        hi = np.maximum.reduceat(self.points, starts, axis=0)
        return np.concatenate([lo, hi], axis=1)

    def build(self, which: Any, *, ring: bool, transform: Any = None) -> NDArray[np.object_]:
        """The geometries of features ``which`` (indices into ``slots``): polygons of one
        ring (``ring``) or line strings, their points through ``transform`` (a function of
        ``(p, 2)`` points) when given.

        Examples
        --------
        >>> pr = PointRows(np.array([0]), np.array([0, 2]), np.array([[0, 0], [1, 1]], float))
        >>> pr.build([0], ring=False, transform=lambda p: p * 2)[0].wkt
        'LINESTRING (0 0, 2 2)'
        """
        w = np.asarray(which, dtype=np.int64).reshape(-1)
        if len(w) == 0:
            return np.zeros(0, dtype=object)
        pts, owner = csr_gather(self.offsets, self.points, w)
        if transform is not None:
            pts = transform(pts)
        if ring:
            n = np.diff(self.offsets)[w]
            end = np.cumsum(n)
            if (n >= 4).all() and (pts[end - n] == pts[end - 1]).all():
                # closed rings: the polygons straight from their points (no ring objects)
                off = np.zeros(len(w) + 1, dtype=np.int64)
                off[1:] = end
                return shapely.from_ragged_array(  # type: ignore[no-any-return]
                    shapely.GeometryType.POLYGON, pts, (off, np.arange(len(w) + 1))
                )
            return shapely.polygons(shapely.linearrings(pts, indices=owner))  # type: ignore[no-any-return]
        return shapely.linestrings(pts, indices=owner)  # type: ignore[no-any-return]


@dataclass
class OsmScan:
    """What one pass over an OSM file collected: ids, kinds, tags, lon/lat geometries.

    Area features (closed ways, multipolygons) come first as ``poly_*`` lists, line
    features as ``line_*``; a scanner fills either the WKB lists (pyosmium) or the
    geometry arrays ``poly_geoms``/``line_geoms`` (the PBF reader).

    Examples
    --------
    >>> sc = OsmScan()
    >>> sc.add_area("way/1", "building", {"building": "yes"}, ring=True)
    >>> sc.add_line("way/2", {"highway": "residential"})
    >>> sc.poly_ids, sc.line_ids
    (['way/1'], ['way/2'])
    """

    poly_ids: list[str] = field(default_factory=list)
    poly_kind: list[str] = field(default_factory=list)
    poly_tags: list[dict[str, str]] | TagRows = field(default_factory=list)
    poly_wkb: list[Any] = field(default_factory=list)  # hex WKB (way ring / multipolygon)
    poly_is_ring: list[bool] = field(default_factory=list)
    line_ids: list[str] = field(default_factory=list)
    line_tags: list[dict[str, str]] | TagRows = field(default_factory=list)
    line_wkb: list[Any] = field(default_factory=list)  # hex WKB or a shapely geometry
    candidates: dict[int, tuple[str, list[int]]] = field(default_factory=dict)
    assembled: set[int] = field(default_factory=set)
    #: lon/lat geometries already built (the PBF reader), instead of the WKB lists
    poly_geoms: NDArray[np.object_] | None = None
    line_geoms: NDArray[np.object_] | None = None
    #: features of the geometry arrays left unbuilt (None there), given by their points
    poly_points: PointRows | None = None
    line_points: PointRows | None = None

    def add_area(
        self, fid: str, kind: str, tags: dict[str, str], ring: bool, wkb: Any = None
    ) -> None:
        """Record an area feature (a closed way's ring, or a multipolygon).

        Parameters
        ----------
        fid : str
            The feature id (``"way/1"``, ``"relation/2"``).
        kind : str
            What it becomes (``"building"``, ``"building:part"``, ...).
        tags : dict of str to str
        ring : bool
            Whether it is one closed way (not a multipolygon relation).
        wkb : optional
            Its hex WKB in lon/lat (pyosmium scans); the PBF reader sets ``poly_geoms`` instead.

        Examples
        --------
        >>> sc = OsmScan()
        >>> sc.add_area("relation/9", "building", {"type": "multipolygon"}, ring=False)
        >>> sc.poly_ids, sc.poly_kind, sc.poly_is_ring
        (['relation/9'], ['building'], [False])
        """
        self.poly_ids.append(fid)
        self.poly_kind.append(kind)
        assert isinstance(self.poly_tags, list)  # (scanners that add rows keep dicts)
        self.poly_tags.append(tags)
        self.poly_is_ring.append(ring)
        if wkb is not None:
            self.poly_wkb.append(wkb)

    def add_line(self, fid: str, tags: dict[str, str], wkb: Any = None) -> None:
        """Record a line feature (a road centre line).

        Examples
        --------
        >>> sc = OsmScan()
        >>> sc.add_line("way/2", {"highway": "primary"}, wkb="0102")
        >>> sc.line_ids, sc.line_wkb
        (['way/2'], ['0102'])
        """
        self.line_ids.append(fid)
        assert isinstance(self.line_tags, list)
        self.line_tags.append(tags)
        if wkb is not None:
            self.line_wkb.append(wkb)


def report_unassembled(report: ImportReport, rid: int, n_missing: int, n_cut: int) -> None:
    """Report why a multipolygon relation was not assembled (skipped).

    Parameters
    ----------
    report : ImportReport
    rid : int
        The relation id.
    n_missing, n_cut : int
        Member ways missing from the file, and cut by the extract.

    Examples
    --------
    >>> r = ImportReport()
    >>> report_unassembled(r, 45, 0, 0)
    >>> print(r.of("skipped")[0])
    skipped relation/45: broken multipolygon (its rings do not close or they cross)
    """
    if n_missing or n_cut:
        why = f"{n_missing} member ways missing, {n_cut} cut by the extract"
        report.skip(f"relation/{rid}", "incomplete multipolygon", why)
    else:
        why = "its rings do not close or they cross"
        report.skip(f"relation/{rid}", "broken multipolygon", why)


_ROADISH = frozenset({"highway", "road_centerline", "road_block"})


#: ``highway`` values of roads that do not (yet, or any more) exist: not imported.
NOT_BUILT = frozenset({"proposed", "planned", "abandoned", "razed", "disused", "no"})


def kind_of(tags: Any, want: frozenset[str]) -> str | None:
    """The import kind of an object from its tags (``building=no`` is no building).

    Parameters
    ----------
    tags : mapping
        The object's OSM tags.
    want : frozenset of str
        The kinds asked for (:data:`pgcad.io.osm.KINDS`).

    Returns
    -------
    str or None
        ``"building"``, ``"building:part"``, ``"highway"``, ``"block"``, or None.

    Examples
    --------
    >>> want = frozenset({"building", "highway"})
    >>> kind_of({"building": "yes"}, want), kind_of({"building": "no"}, want)
    ('building', None)
    >>> kind_of({"highway": "proposed"}, want), kind_of({"highway": "primary"}, want)
    (None, 'highway')
    """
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


def kinds_of(tags: TagRows, want: frozenset[str]) -> NDArray[np.object_]:
    """:func:`kind_of` of every row of ``tags`` at once: ``(n,) object`` (None: not
    imported).

    Examples
    --------
    >>> t = TagRows.from_lists([0, 1, 2, 3, 4], ["building", "building", "highway", "x"],
    ...                        ["yes", "no", "proposed", "y"])
    >>> kinds_of(t, frozenset({"building", "highway"})).tolist()
    ['building', None, None, None]
    """
    n = len(tags)
    out = np.full(n, None, dtype=object)
    decided = np.zeros(n, dtype=bool)

    def has(key: str, unless: frozenset[str]) -> NDArray[np.bool_]:
        c = tags.codes_of(key)
        ok = c >= 0
        for v in unless:
            if tags.code(v) >= 0:
                ok &= c != tags.code(v)
        return ok & ~decided

    rules = (
        ("building", frozenset({"no"}), "building" in want),
        ("building:part", frozenset({"no"}), "building:part" in want),
        ("highway", NOT_BUILT, bool(want & _ROADISH)),
    )
    for key, unless, wanted in rules:
        hit = has(key, unless)
        if wanted:
            out[hit] = "highway" if key == "highway" else key
        decided |= hit
    place = tags.code("city_block")
    if place >= 0 and "block" in want:
        out[(tags.codes_of("place") == place) & ~decided] = "block"
    return out


def tag_dict(o: Any) -> dict[str, str]:
    """The tags of an osmium object as a dict (straight through the C++ tag iterator,
    without building a ``Tag`` wrapper per tag in Python).

    Examples
    --------
    >>> import osmium, pgcad.data
    >>> ways = osmium.FileProcessor(str(pgcad.data.demo_path()), osmium.osm.WAY)
    >>> tags = next(tag_dict(w) for w in ways if "building" in w.tags)
    >>> isinstance(tags, dict) and "building" in tags
    True
    """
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


#: The tag keys that make an object worth reading (see :func:`kind_of`).
SCAN_KEYS = ("building", "building:part", "highway", "place")


def scan_osmium(path: Path, want: frozenset[str], report: ImportReport) -> OsmScan:
    """The features of an OSM file of any format, read by pyosmium (libosmium).

    Parameters
    ----------
    path : Path
        ``.osm.pbf``, ``.osm`` or ``.osm.bz2``.
    want : frozenset of str
        The kinds to read (see :func:`kind_of`).
    report : ImportReport
        Receives the features left out (unclosed, incomplete, broken multipolygons).

    Returns
    -------
    OsmScan

    Raises
    ------
    RuntimeError, osmium.InvalidLocationError
        From libosmium, for a file it cannot parse (:func:`pgcad.io.osm.read` turns
        them into a :class:`~pgcad.errors.FormatError`).

    Examples
    --------
    >>> import pgcad.data
    >>> sc = scan_osmium(pgcad.data.demo_path(), frozenset({"building"}), ImportReport())
    >>> len(sc.poly_ids) > 400, sc.poly_kind[0]
    (True, 'building')
    """
    import osmium

    keys = SCAN_KEYS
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
    sc = OsmScan()
    o: Any
    for o in fp:
        cls = type(o)
        if cls is Area and o.from_way():
            continue  # closed ways come as ways (one object each, no area assembly needed)
        tags = tag_dict(o)
        k = kind_of(tags, want)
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
        report_unassembled(report, rid, n_missing, n_cut)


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


def drop_empty_keys(sc: OsmScan, report: ImportReport) -> None:
    """Drop tags with an empty key (``k=""``; reported as repaired): no label holds them.

    Examples
    --------
    >>> sc, r = OsmScan(), ImportReport()
    >>> sc.add_area("way/1", "building", {"building": "yes", "": "x"}, ring=True)
    >>> drop_empty_keys(sc, r)
    >>> sc.poly_tags, r.ids("repaired")
    ([{'building': 'yes'}], ['way/1'])
    """
    for ids, tags in ((sc.poly_ids, sc.poly_tags), (sc.line_ids, sc.line_tags)):
        if isinstance(tags, TagRows):
            for i, v in tags.drop_empty_keys():
                report.repair(ids[i], "empty tag key", f"tag ''={v!r} dropped")
            continue
        for fid, t in zip(ids, tags, strict=True):
            if "" in t:
                report.repair(fid, "empty tag key", f"tag ''={t.pop('')!r} dropped")


def polygons_from_scan(sc: OsmScan) -> NDArray[np.object_]:
    """The lon/lat polygons of a scan's area features (None: fewer than 4 points).

    Examples
    --------
    >>> import shapely
    >>> sc = OsmScan()
    >>> ring = shapely.to_wkb(shapely.LineString([(0, 0), (1, 0), (1, 1), (0, 0)]), hex=True)
    >>> sc.add_area("way/1", "building", {}, ring=True, wkb=ring)
    >>> polygons_from_scan(sc)[0].area
    0.5
    """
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
