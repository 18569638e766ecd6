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
    ``highway=*`` ways (but :data:`~pgcad.io.osm.scan.NOT_BUILT`) buffered to road
    surfaces (``area=yes``: the polygon itself) -> faces, Kind=Road, with ``RoadWidth``
    (m, see :func:`road_widths`).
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
Simple-3D-Buildings values (:mod:`pgcad.io.osm.semantics`) and road widths are reported.
All of it is counted in the :class:`~pgcad.io.report.ImportReport` attached as
``model.meta["import_report"]``.
"""

from __future__ import annotations

import concurrent.futures
import functools
import os
import warnings
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad._arrays import csr_gather
from pgcad.build import faces_from_polygons
from pgcad.crs import WGS84, Frame, crs_string, local_frame
from pgcad.io import FormatError
from pgcad.io.osm.pbf import scan_extract, scan_pbf
from pgcad.io.osm.roadrings import (
    drawn_buffers,
    face_rings,
    faces_of_rings,
    untouched_rings,
)
from pgcad.io.osm.scan import PointRows, drop_empty_keys, polygons_from_scan, scan_osmium
from pgcad.io.osm.tags import TagRows
from pgcad.io.report import ImportReport
from pgcad.io.salvage import build_salvaged
from pgcad.io.vector import clean_polygons, wires_from_lines
from pgcad.labels import (
    CodedColumn,
    LabelColumn,
    array_column,
    const_column,
    sparse_columns,
    take_columns,
)
from pgcad.model import Model
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

KINDS = ("building", "building:part", "highway", "road_centerline", "block", "road_block")
DEFAULT_KINDS = ("building", "building:part", "highway", "block")

#: Width of one lane (m): ``width = lanes * LANE_WIDTH`` when ``width`` is not tagged.
LANE_WIDTH = 3.25
#: ``width`` above this (m) is implausible for one road: reported, the next rule used.
MAX_ROAD_WIDTH = 100.0
#: ``lanes`` above this is implausible: reported, the next rule used.
MAX_LANES = 30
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
#: The kinds of the faces (their codes in the reader), their ``Kind`` names and, per
#: face kind, the code of its name and of its ``BlockSource`` (-1: none).
_FACE_KINDS = tuple(_KIND_NAME)
_NAMES = sorted(set(_KIND_NAME.values()))
_KIND_NAMES = np.array([_NAMES.index(_KIND_NAME[k]) for k in _FACE_KINDS], dtype=np.int64)
_BLOCK_SOURCE = np.array([{"block": 0, "road_block": 1}.get(k, -1) for k in _FACE_KINDS])


def road_widths(
    tags: Sequence[Mapping[str, Any]],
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
    from pgcad.io.osm.semantics import parse_length, parse_levels

    rep = report if report is not None else ImportReport()
    # each distinct (width, lanes, highway) once (from the codes for coded rows)
    if isinstance(tags, TagRows):
        ns = len(tags.strings) + 1  # codes -1 .. ns - 2, shifted to 0 .. ns - 1
        cw, cl, ch = (tags.codes_of(k) + 1 for k in ("width", "lanes", "highway"))
        uniq, inv = np.unique((cw * ns + cl) * ns + ch, return_inverse=True)
        table = [None, *tags.strings]
        keys = [(table[u // (ns * ns)], table[u // ns % ns], table[u % ns]) for u in uniq.tolist()]
        inv = inv.reshape(-1)
    else:
        keys, inv = _distinct_keys([(t.get("width"), t.get("lanes"), t.get("highway"))
                                    for t in tags])  # fmt: skip
    width = np.empty(len(keys))
    issues_of: list[list[tuple[str, Any, str]]] = []
    for u, key in enumerate(keys):
        issues: list[tuple[str, Any, str]] = []
        w: float | None = None
        if key[0] is not None:
            w, why = parse_length(key[0])
            if w is not None and w > MAX_ROAD_WIDTH:
                w, why = None, f"implausible (above {MAX_ROAD_WIDTH:g} m)"
            if w is None or w <= 0:
                issues.append(("width", key[0], why or "not positive"))
                w = None
        if w is None and key[1] is not None:
            lanes, why = parse_levels(key[1])
            if lanes is not None and lanes > MAX_LANES:
                lanes, why = None, f"implausible (above {MAX_LANES})"
            if lanes is None or lanes <= 0:
                issues.append(("lanes", key[1], why or "not positive"))
            else:
                w = lanes * LANE_WIDTH
        if w is None:
            w = ROAD_WIDTHS.get(str(key[2]), DEFAULT_ROAD_WIDTH)
        width[u] = float(w)
        issues_of.append(issues)
    out = width[inv] if len(inv) else np.empty(0)
    bad = np.array([bool(x) for x in issues_of], dtype=bool)
    for i in np.flatnonzero(bad[inv]).tolist() if len(inv) else ():  # in row order
        for k, v, why in issues_of[inv[i]]:
            rep.invalid(ids[i] if ids is not None else str(i), k, v, f"{why}; default used")
    return out


def _distinct_keys(
    keys: list[tuple[Any, Any, Any]],
) -> tuple[list[tuple[Any, Any, Any]], NDArray[np.int64]]:
    """The distinct ``keys`` (in order of first appearance) and each key's index in them."""
    first: dict[tuple[Any, Any, Any], int] = {}
    inv = np.array([first.setdefault(k, len(first)) for k in keys], dtype=np.int64)
    return list(first), inv


def _in_range(
    b: NDArray[np.float64], missing: NDArray[np.bool_], ids: list[str], report: ImportReport
) -> Any:
    """Per lon/lat feature of bounds ``b`` ``(n, 4)``: whether all its coordinates are
    finite longitudes in [-180, 180] and latitudes in [-90, 90] (the others are reported
    and skipped; ``missing`` features are kept, for their own test)."""
    if len(b) == 0:
        return np.zeros(0, dtype=bool)
    with np.errstate(invalid="ignore"):
        ok = (b[:, 0] >= -180) & (b[:, 2] <= 180) & (b[:, 1] >= -90) & (b[:, 3] <= 90)
    ok |= missing
    for i in np.flatnonzero(~ok).tolist():
        report.skip(ids[i], "coordinates out of range",
                    f"lon {b[i, 0]:g}..{b[i, 2]:g}, lat {b[i, 1]:g}..{b[i, 3]:g}")  # fmt: skip
    return ok


def _unbuilt(n: int, pts: PointRows | None) -> NDArray[np.bool_]:
    """Per feature of a scan's ``n``: whether it is given by its points (not built)."""
    out = np.zeros(n, dtype=bool)
    if pts is not None:
        out[pts.slots] = True
    return out


def _feature_bounds(geoms: NDArray[np.object_], pts: PointRows | None) -> NDArray[np.float64]:
    """``(n, 4)`` the bounds of each feature (NaN: none), built or given by points."""
    b = shapely.bounds(geoms) if len(geoms) else np.zeros((0, 4))
    if pts is not None and len(pts.slots):
        b[pts.slots] = pts.bounds()
    return b


def _total_bounds(b: NDArray[np.float64]) -> NDArray[np.float64]:
    """The box of boxes ``b`` ``(n, 4)`` (NaN rows ignored), as ``shapely.total_bounds``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # (all NaN)
        return np.array([np.nanmin(b[:, 0]), np.nanmin(b[:, 1]),
                         np.nanmax(b[:, 2]), np.nanmax(b[:, 3])])  # fmt: skip


def _intersects(
    geoms: NDArray[np.object_], pts: PointRows | None, b: NDArray[np.float64], box: Any,
    *, ring: bool,
) -> NDArray[np.bool_]:  # fmt: skip
    """``shapely.intersects(feature, box)`` per feature (bounds ``b``): a feature given by
    points whose box lies in ``box`` meets it, one whose box is apart from it does not;
    only the others are built and tested (``ring``: as polygons)."""
    lazy = _unbuilt(len(geoms), pts)
    out = np.zeros(len(geoms), dtype=bool)
    out[~lazy] = shapely.intersects(geoms[~lazy], box)
    if pts is None or not len(pts.slots):
        return out
    x0, y0, x1, y1 = shapely.bounds(box).tolist()
    bb = b[pts.slots]
    inside = (bb[:, 0] >= x0) & (bb[:, 2] <= x1) & (bb[:, 1] >= y0) & (bb[:, 3] <= y1)
    apart = (bb[:, 2] < x0) | (bb[:, 0] > x1) | (bb[:, 3] < y0) | (bb[:, 1] > y1)
    out[pts.slots[inside]] = True
    unsure = np.flatnonzero(~inside & ~apart)
    if len(unsure):
        out[pts.slots[unsure]] = shapely.intersects(pts.build(unsure, ring=ring), box)
    return out


def _local(
    geoms: NDArray[np.object_], pts: PointRows | None, idx: NDArray[np.int64],
    frame: Frame | None, *, ring: bool,
) -> NDArray[np.object_]:  # fmt: skip
    """Features ``idx`` in the local frame: the built ones transformed, those given by
    points built from their points transformed (the same coordinates)."""
    out, lazy = _local_parts(geoms, pts, idx, frame)
    if lazy is not None and len(lazy.slots):
        out[lazy.slots] = lazy.build(np.arange(len(lazy.slots)), ring=ring)
    return out


def _local_parts(
    geoms: NDArray[np.object_], pts: PointRows | None, idx: NDArray[np.int64],
    frame: Frame | None,
) -> tuple[NDArray[np.object_], PointRows | None]:  # fmt: skip
    """Features ``idx`` in the local frame, the built ones transformed (None for the
    others) and those given by points as points, transformed and not built: their
    :class:`~pgcad.io.osm.scan.PointRows` ``slots`` are positions in ``idx``."""
    out = np.empty(len(idx), dtype=object)
    if frame is None or len(idx) == 0:
        return (geoms[idx] if frame is None else out), None
    lazy = _unbuilt(len(geoms), pts)[idx]
    out[~lazy] = frame.transform_geometries(geoms[idx[~lazy]])
    if pts is None or not lazy.any():
        return out, None
    where = np.full(len(geoms), -1, dtype=np.int64)
    where[pts.slots] = np.arange(len(pts.slots))
    pos = np.flatnonzero(lazy)
    xy, _owner = csr_gather(pts.offsets, pts.points, where[idx[pos]])
    n = np.diff(pts.offsets)[where[idx[pos]]]
    off = np.zeros(len(pos) + 1, dtype=np.int64)
    np.cumsum(n, out=off[1:])
    return out, PointRows(pos, off, frame.to_local(xy[:, 0], xy[:, 1]))


def _has_parts(
    buildings: NDArray[np.object_], parts: NDArray[np.object_]
) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    """Per building: whether its parts cover at least :data:`HAS_PARTS_COVERAGE` of it,
    and the fraction of its area covered by parts (a part belongs to a building when at
    least half of the part lies in it)."""
    none = (np.zeros(len(buildings), dtype=bool), np.zeros(len(buildings)))
    if len(buildings) == 0 or len(parts) == 0:
        return none
    # pairs of overlapping boxes: the overlap areas below tell the pairs that do not
    # intersect (0, like those that merely touch), so no exact predicate runs on all
    bi, pi = shapely.STRtree(parts).query(buildings)
    # a part whose envelope overlap with the outline is under half its area cannot count
    p_area = shapely.area(parts)
    maybe = _envelope_overlap(buildings[bi], parts[pi]) >= 0.5 * p_area[pi]
    bi, pi = bi[maybe], pi[maybe]
    if len(bi) == 0:
        return none
    # a part certainly in its building overlaps it by its own area (what the DE-9IM
    # matrix below tells too); only the others need the matrix
    inter = np.zeros(len(bi))
    sure = _certainly_within(parts, buildings, pi, bi)
    inter[sure] = p_area[pi[sure]]
    inter[~sure] = _overlap_areas(buildings[bi[~sure]], parts[pi[~sure]])
    deep = inter > 0
    bi, pi, inter = bi[deep], pi[deep], inter[deep]
    if len(bi) == 0:
        return none
    inside = inter >= 0.5 * p_area[pi]
    # Parts rarely overlap: the sum of their overlaps with the outline is the coverage.
    covered = np.bincount(bi[inside], inter[inside], minlength=len(buildings))
    cover = np.minimum(1.0, covered / np.maximum(shapely.area(buildings), 1e-12))
    return cover >= HAS_PARTS_COVERAGE, cover


def _certainly_within(
    inner: NDArray[np.object_], outer: NDArray[np.object_], ii: NDArray[np.int64],
    oi: NDArray[np.int64],
) -> NDArray[np.bool_]:  # fmt: skip
    """Per pair ``(inner[ii[k]], outer[oi[k]])`` of valid polygons: whether the inner
    one certainly lies in the outer one (boundaries may touch), by exact orientation
    signs (:func:`pgcad._core.rings_in_rings`); polygons with holes are left undecided."""
    from pgcad import _core

    def rings(g: NDArray[np.object_]) -> tuple[NDArray[np.float64], NDArray[np.int64], Any]:
        xy = shapely.get_coordinates(g)
        off = np.zeros(len(g) + 1, dtype=np.int64)
        np.cumsum(shapely.get_num_coordinates(g), out=off[1:])
        plain = (shapely.get_type_id(g) == 3) & (shapely.get_num_interior_rings(g) == 0)
        return np.ascontiguousarray(xy).reshape(-1), off, plain

    out = np.zeros(len(ii), dtype=bool)
    o_xy, o_off, o_ok = rings(outer)
    i_xy, i_off, i_ok = rings(inner)
    ask = np.flatnonzero(o_ok[oi] & i_ok[ii])
    if len(ask):
        out[ask] = _core.rings_in_rings(o_xy, o_off, i_xy, i_off, oi[ask], ii[ask])
    return out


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
    # pairs of overlapping boxes (disjoint polygons overlap by 0 below, as touching ones)
    a, b = shapely.STRtree(polys).query(polys)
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
    lines: NDArray[np.object_], widths: NDArray[np.float64], ids: list[str],
    lazy: PointRows | None = None, rings: bool = False,
) -> tuple[Any, ...]:  # fmt: skip
    """Road surfaces: the centre lines buffered by half their widths (flat ends, mitred
    joins), as clean polygons with the index of their line, and whether each is known
    valid as it is (drawn here as a certainly simple ring, unchanged by the cleaning; see
    :func:`~pgcad.io.vector.clean_polygons` ``tested``). ``lazy``: the lines given by
    their points (None in ``lines``; built only if GEOS buffers them). ``rings``: the
    drawn rings the cleaning keeps as they are stay rings (None among the polygons;
    their places, points and point counts follow, see :mod:`pgcad.io.osm.roadrings`)."""
    half = widths / 2
    buf = np.empty(len(lines), dtype=object)
    done, rxy, rn = drawn_buffers(lines, half, lazy, raw=True)
    plain = untouched_rings(rxy, rn) if rings else np.zeros(len(done), dtype=bool)
    ro = np.zeros(len(rn) + 1, dtype=np.int64)
    np.cumsum(rn, out=ro[1:])
    keep_xy = rxy if plain.all() else csr_gather(ro, rxy, np.flatnonzero(plain))[0]
    if (~plain).any():  # the others as polygons, cleaned below
        gxy, gi = csr_gather(ro, rxy, np.flatnonzero(~plain))
        buf[done[~plain]] = shapely.polygons(shapely.linearrings(gxy, indices=gi))
    rest = np.ones(len(lines), dtype=bool)
    rest[done] = False
    if lazy is not None and len(lazy.slots):
        build = np.flatnonzero(rest[lazy.slots])
        lines = lines.copy()
        lines[lazy.slots[build]] = lazy.build(build, ring=False)
    buf[rest] = shapely.buffer(
        lines[rest], half[rest], cap_style="flat", join_style="mitre", mitre_limit=2.0
    )
    tested: list[NDArray[np.bool_]] = []
    sub = np.flatnonzero(rest) if rings else np.arange(len(buf))
    if rings:  # the polygons only (those kept as rings are not to be cleaned)
        sub = np.sort(np.concatenate([sub, done[~plain]]))
    polys, src = clean_polygons(buf[sub], [ids[i] for i in sub.tolist()], ImportReport(),
                                assume_valid=True, tested=tested, known=~rest[sub])  # fmt: skip
    src = sub[src]
    if not rings:
        return polys, src, tested[0]
    # the rings kept as drawn at their places (by line) among the cleaned polygons
    src_all = np.concatenate([src, done[plain]])
    order = np.argsort(src_all, kind="stable")
    polys = np.concatenate([polys, np.full(int(plain.sum()), None, dtype=object)])[order]
    ok = np.concatenate([tested[0], np.ones(int(plain.sum()), dtype=bool)])[order]
    at = np.flatnonzero(order >= len(src))
    return polys, src_all[order], ok, at, keep_xy, rn[plain]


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


def _item_id(ids: list[str], rows: NDArray[np.int64], i: int) -> str:
    """The id of face ``i``: of its feature ``rows[i]`` (asked only of refused faces)."""
    return ids[int(rows[i])]


def _id_column(ids: list[str]) -> LabelColumn:
    """The ``Id`` column of features ``ids``: ``array_column`` of them (distinct ids, the
    usual case: their codes are their places, without factorizing them)."""
    if len(set(ids)) < len(ids):
        return array_column(np.array(ids, dtype=object))
    return CodedColumn(np.arange(len(ids), dtype=np.int32), list(ids))


def _faces_between(
    polys: NDArray[np.object_], valid: NDArray[np.bool_], m: Model, a: int, b: int
) -> ShapeList:
    """Faces of the (cleaned) polygons ``a..b-1`` (``valid``: those GEOS found valid as
    they are, see :func:`~pgcad.io.vector.clean_polygons` ``tested``)."""
    return faces_from_polygons(polys[a:b], model=m, validate=False, valid=valid[a:b])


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
    extract: dict[str, Any] | None = None,
    checks: bool = True,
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
    extract : dict, optional
        The file's features already read by the pgcad engine (an extract of ``path``,
        :mod:`pgcad.io.osm.extract`, e.g. one tile of a tiled run's cache): used instead
        of reading ``path`` again, with the same result.
    checks : bool, default True
        Also look for what only the report tells: buildings lying inside other buildings
        (notes) and unparseable Simple-3D-Buildings tags of buildings and parts (a recipe
        parses them again as it uses them). False leaves these out of the report (the
        shapes are the same): for callers that drop it, e.g. a tile of a tiled run.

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
        if extract is not None:
            sc = scan_extract(extract, want, rep)
        elif engine == "pgcad" or (engine == "auto" and is_pbf):
            # features far from the bbox are not even looked at (the exact test follows)
            sc = scan_pbf(p, want, rep, bbox)
        else:
            sc = scan_osmium(p, want, rep)
    except RuntimeError as e:  # unreadable or corrupt file
        raise FormatError(f"cannot read {str(p)!r} as OpenStreetMap data: {e}") from e
    except Exception as e:
        import osmium

        if isinstance(e, osmium.InvalidLocationError):  # libosmium's XML parser stops
            raise FormatError(f"a node location cannot be parsed ({e})", path=p) from e
        raise
    drop_empty_keys(sc, rep)

    # lon/lat geometries, but for those the scan gives as points (built below, in the frame)
    polys_ll, p_pts = polygons_from_scan(sc), sc.poly_points
    missing_p = shapely.is_missing(polys_ll) & ~_unbuilt(len(polys_ll), p_pts)
    for i in np.flatnonzero(missing_p):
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
    l_pts = sc.line_points
    missing_l = shapely.is_missing(lines_ll) & ~_unbuilt(len(lines_ll), l_pts)
    b_p, b_l = _feature_bounds(polys_ll, p_pts), _feature_bounds(lines_ll, l_pts)
    keep_p = ~missing_p & _in_range(b_p, missing_p, sc.poly_ids, rep)
    keep_l = _in_range(b_l, missing_l, sc.line_ids, rep)
    if bbox is not None:
        box = shapely.box(*np.asarray(bbox, dtype=float))
        keep_p &= _intersects(polys_ll, p_pts, b_p, box, ring=True)
        keep_l &= _intersects(lines_ll, l_pts, b_l, box, ring=False)
    pidx, lidx = np.flatnonzero(keep_p), np.flatnonzero(keep_l)

    # The frame.
    if m.crs is not None:
        if crs is not None and crs_string(crs) != m.crs:
            raise ValueError(f"the model's CRS is {m.crs!r}; cannot import into {crs!r}")
        frame = Frame(m.crs, np.asarray(m.origin, dtype=np.float64), WGS84)
    elif len(pidx) + len(lidx):
        frame = local_frame(_total_bounds(np.concatenate([b_p[pidx], b_l[lidx]])), crs,
                            origin=origin)  # fmt: skip
    else:
        frame = None
    if frame is not None:
        frame.apply_to(m)
        rep.note("frame", f"crs {frame.crs}, origin {frame.origin.tolist()}")
    polys_loc = _local(polys_ll, p_pts, pidx, frame, ring=True)
    # the lines given by points are built only where needed: their road surfaces are
    # drawn from the points, but for centre lines and road blocks
    if want & {"road_centerline", "road_block"}:
        lines_loc, l_lazy = _local(lines_ll, l_pts, lidx, frame, ring=False), None
    else:
        lines_loc, l_lazy = _local_parts(lines_ll, l_pts, lidx, frame)

    # Roads: centre lines buffered by their widths, in a second thread (GEOS releases the
    # GIL) while this one cleans the polygons and looks at building parts.
    coded = isinstance(sc.poly_tags, TagRows) and isinstance(sc.line_tags, TagRows)
    ltab = sc.line_tags.take(lidx) if isinstance(sc.line_tags, TagRows) else None
    ltags = [sc.line_tags[i] for i in lidx.tolist()] if ltab is None else ltab
    lids = [sc.line_ids[i] for i in lidx.tolist()]
    widths = road_widths(ltags, lids, rep)
    buffering = None
    if len(lines_loc) and want & {"highway", "road_block"}:
        pool = concurrent.futures.ThreadPoolExecutor(max_workers=1)
        buffering = pool.submit(_road_surfaces, lines_loc, widths, lids, l_lazy,
                                "road_block" not in want)  # fmt: skip
        pool.shutdown(wait=False)

    # Polygon features: buildings, parts, blocks, road areas.
    pkind = np.array(sc.poly_kind, dtype=object)[pidx] if len(pidx) else np.zeros(0, object)
    pids = [sc.poly_ids[i] for i in pidx.tolist()]
    tested: list[NDArray[np.bool_]] = []
    polys, psrc = clean_polygons(polys_loc, pids, rep, tested=tested)
    face_kind = pkind[psrc] if len(psrc) else np.zeros(0, object)
    wanted = [k for k in ("building", "building:part", "block", "highway") if k in want]
    sel = np.isin(face_kind, wanted) if len(face_kind) else np.zeros(0, bool)

    # Building parts replace the outlines they lie in.
    is_b_poly = sel & (face_kind == "building")
    is_p_poly = sel & (face_kind == "building:part")
    has, cover = _has_parts(polys[is_b_poly], polys[is_p_poly])
    b_ids = [pids[r] for r in psrc[is_b_poly]]
    for inner, outer in _nested(polys[is_b_poly]) if checks else ():
        if b_ids[inner] != b_ids[outer]:
            rep.add("note", "building inside another building", b_ids[inner],
                    f"lies in {b_ids[outer]}; tag it building:part?")  # fmt: skip

    # Tag semantics: report unparseable values of buildings and parts at import.
    bp_rows = np.unique(psrc[is_b_poly | is_p_poly])
    if len(bp_rows) and checks:
        from pgcad.io.osm.semantics import building_parameters

        bp_tags = [dict(sc.poly_tags[pidx[r]], Id=pids[r]) for r in bp_rows.tolist()]
        building_parameters(bp_tags, report=rep)

    surfaces, s_src, s_valid = np.zeros(0, object), np.zeros(0, np.int64), np.zeros(0, bool)
    drawn: list[Any] = []  # surfaces kept as drawn rings (None among them)
    if buffering is not None:
        surfaces, s_src, s_valid, *drawn = buffering.result()

    # Blocks enclosed by the street network.
    rb_geoms = np.zeros(0, object)
    if "road_block" in want and len(lines_loc):
        hw = ltab.values_of("highway") if ltab is not None else [t.get("highway") for t in ltags]
        blk = np.array([h in BLOCK_HIGHWAYS for h in hw], dtype=bool)
        rb_geoms = np.array(
            _road_blocks(lines_loc[blk], surfaces[blk[s_src]] if len(s_src) else surfaces),
            dtype=object,
        )

    # The feature table (polygon features, line features, road blocks) and the faces.
    n_pf, n_lf = len(pidx), len(lidx)
    feat_ids = pids + lids + [f"roadblock/{i}" for i in range(len(rb_geoms))]
    parts_g = [polys[sel], surfaces if "highway" in want else surfaces[:0], rb_geoms]
    fg = np.concatenate(parts_g)
    # the polygons known valid as they are (GEOS passed them, or drawn certainly simple
    # road surfaces; the others, and blocks, tested in full)
    f_valid = np.concatenate([tested[0][sel], s_valid[: len(parts_g[1])],
                              np.zeros(len(rb_geoms), dtype=bool)])  # fmt: skip
    frow = np.concatenate([psrc[sel], n_pf + s_src[: len(parts_g[1])],
                           n_pf + n_lf + np.arange(len(rb_geoms))])  # fmt: skip
    # the face kinds as codes into _FACE_KINDS (the few polygons' kinds looked up)
    fkind = np.concatenate([
        np.array([_FACE_KINDS.index(k) for k in face_kind[sel].tolist()], dtype=np.int64),
        np.full(len(parts_g[1]), _FACE_KINDS.index("highway"), np.int64),
        np.full(len(rb_geoms), _FACE_KINDS.index("road_block"), np.int64),
    ])  # fmt: skip
    fwidth = np.concatenate([np.full(int(sel.sum()), np.nan), widths[s_src[: len(parts_g[1])]],
                             np.full(len(rb_geoms), np.nan)])  # fmt: skip
    is_b = fkind == _FACE_KINDS.index("building")
    has_col = np.zeros(len(fg), dtype=bool)
    has_col[is_b] = has
    cov_col = np.zeros(len(fg))
    cov_col[is_b] = cover

    # Labels and the one bulk build per geometry kind.
    # (the columns of the features' tags, taken at the rows of the shapes made of them)
    if coded:  # from the tags' codes (no dict per feature), only at those rows
        assert isinstance(sc.poly_tags, TagRows) and ltab is not None
        feat_tab = sc.poly_tags.take(pidx).concat(ltab, empty=len(rb_geoms))
        cols_at = feat_tab.columns
    else:
        feat_tags: list[dict[str, str]] = [sc.poly_tags[i] for i in pidx.tolist()] + list(ltags)
        feat_tags += [{}] * len(rb_geoms)
        feat_cols = sparse_columns(feat_tags)
        cols_at = functools.partial(take_columns, feat_cols)
    id_col = _id_column(feat_ids)
    out: list[ShapeList] = []
    with m.transaction():
        if len(fg):
            # cleaned above; a face the builder still refuses costs only itself
            between: Any = functools.partial(_faces_between, fg, f_valid, m)
            if drawn and len(drawn[0]) and "highway" in want:
                rings = face_rings(fg, len(parts_g[0]) + drawn[0], drawn[1], drawn[2])
                between = functools.partial(faces_of_rings, rings, f_valid, m)
            named = functools.partial(_item_id, feat_ids, frow)  # (asked of refused faces only)
            fs, kept = build_salvaged(between, len(fg), model=m, report=rep, item_id=named)
            if len(kept) < len(fg):
                fg, frow, fkind, fwidth = fg[kept], frow[kept], fkind[kept], fwidth[kept]
                is_b, has_col, cov_col = is_b[kept], has_col[kept], cov_col[kept]
            kind_names = _KIND_NAMES[fkind]  # (codes into _NAMES)
            cols = cols_at(frow)
            cols["Id"] = id_col.take(frow)
            cols["Source"] = const_column("osm")
            cols["Kind"] = CodedColumn.from_string_codes(kind_names, _NAMES)
            cols["HasParts"] = array_column(has_col, present=is_b)
            cols["PartCoverage"] = array_column(cov_col, present=is_b)
            cols["RoadWidth"] = array_column(fwidth)
            bsrc = _BLOCK_SOURCE[fkind]  # (codes into "osm", "roads"; -1: none)
            if (bsrc >= 0).any():
                cols["BlockSource"] = CodedColumn.from_string_codes(bsrc, ["osm", "roads"])
            m.labels.add_columns(int(ShapeType.FACE), fs.indices, cols)
            # (the few kinds counted without sorting every name, reported in name order)
            n_of = np.bincount(kind_names, minlength=len(_NAMES)).tolist()
            for name, n in zip(_NAMES, n_of, strict=True):  # (_NAMES: in name order)
                if n:
                    rep.count_read(name, n)
            out.append(fs)
        if "road_centerline" in want and len(lines_loc):
            parts, li = shapely.get_parts(lines_loc, return_index=True)
            ok = shapely.length(parts) > 1e-6
            parts, li = parts[ok], li[ok]
            ws = wires_from_lines(parts, model=m)
            cols = cols_at(n_pf + li)
            cols["Id"] = id_col.take(n_pf + li)
            cols["Source"] = const_column("osm")
            cols["Kind"] = const_column("RoadCenterline")
            cols["RoadWidth"] = array_column(widths[li])
            m.labels.add_columns(int(ShapeType.WIRE), ws.indices, cols)
            rep.count_read("RoadCenterline", len(ws))
            out.append(ws)
    m.meta["import_report"] = rep
    return ShapeList.concat(out, model=m)
