"""Vector GIS files (GeoJSON, GeoPackage, Shapefile, FlatGeobuf, ...) through pyogrio.

Polygons and multipolygons become horizontal faces (z = 0) with holes, lines
become open wires (closed rings: closed wires), points become vertices; each
kind is built in one bulk call. Coordinates are reprojected into a local metric
frame (see :mod:`pgcad.crs`) which the model remembers (``model.crs``,
``model.origin``).

Every shape gets one label: ``Source`` (the file name), ``Layer``, ``Id`` (the
feature id), ``Kind`` when known, and every attribute under its own key.

The helpers here (bulk wire and vertex builders, polygon cleaning, sparse label
columns) are shared with :mod:`pgcad.io.osm`.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad.build import faces_from_polygons
from pgcad.crs import WGS84, Frame, crs_string, local_frame, transformer
from pgcad.io import FormatError
from pgcad.io.report import ImportReport
from pgcad.io.salvage import build_salvaged
from pgcad.labels import LabelColumn, array_column, const_column, take_columns
from pgcad.model import Model
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = [
    "geometry_parts", "is_valid_polygons", "read", "wires_from_lines", "vertices_from_points"
]  # fmt: skip

#: Smallest polygon area kept (m²); smaller polygons are skipped as degenerate.
MIN_AREA = 0.1
#: Consecutive polygon points closer than this (m) are merged by :func:`clean_polygons`.
REPEAT_TOLERANCE = 1e-6

# Layer-name words -> Kind (for polygon layers; line layers of roads -> RoadCenterline).
_KIND_WORDS = (
    (("building_part", "buildingpart", "building:part", "parts"), "BuildingPart"),
    (("building",), "Building"),
    (("road", "street", "highway"), "Road"),
    (("block",), "Block"),
)


# ----------------------------------------------------------------------------- builders
def wires_from_lines(
    lines: Sequence[shapely.LineString] | NDArray[np.object_],
    z: float = 0.0,
    *,
    model: Model,
    tolerance: float = 1e-6,
) -> ShapeList:
    """Build wires from shapely line strings in one bulk call.

    Parameters
    ----------
    lines : (k,) shapely.LineString
        Lines with >= 2 distinct points (repeated consecutive points are dropped).
        A line that returns to its start (>= 3 distinct points) becomes a closed wire.
    z : float
        Elevation of 2D lines (3D lines keep their z).
    model : Model
        Target model.
    tolerance : float
        Consecutive points closer than this are merged.

    Returns
    -------
    ShapeList
        ``k`` wires, in input order.

    Examples
    --------
    >>> m = Model()
    >>> ws = wires_from_lines([shapely.LineString([(0, 0), (3, 0), (3, 4)]),
    ...                        shapely.LineString([(0, 0), (1, 0), (1, 1), (0, 0)])], model=m)
    >>> ws.lengths.tolist(), [w.is_closed for w in ws]
    ([7.0, 3.414213562373095], [False, True])
    """
    geoms = np.asarray(lines, dtype=object)
    k = len(geoms)
    if k == 0:
        return ShapeList.from_arrays(model, np.zeros(0, np.int8), np.zeros(0, np.int64))
    geoms = shapely.remove_repeated_points(geoms, tolerance)
    coords, ci = shapely.get_coordinates(geoms, include_z=True, return_index=True)
    coords[np.isnan(coords[:, 2]), 2] = z
    L = np.bincount(ci, minlength=k)
    bad = (L < 2) | (shapely.length(geoms) <= tolerance)
    if bad.any():
        raise ValueError(f"line {int(np.flatnonzero(bad)[0])} has fewer than 2 distinct points")
    start = np.concatenate([[0], np.cumsum(L)[:-1]])
    last = start + L - 1
    closed = (L >= 4) & (np.abs(coords[start] - coords[last]).max(axis=1) <= tolerance)
    keep = np.ones(len(coords), dtype=bool)
    keep[last[closed]] = False
    pos = coords[keep]
    nv = L - closed
    ne = np.where(closed, nv, nv - 1)
    # Edge k of a wire joins its vertex k and k+1 (the last of a closed wire back to 0).
    vstart = np.concatenate([[0], np.cumsum(nv)[:-1]])
    wire_of_e = np.repeat(np.arange(k), ne)
    estart = np.concatenate([[0], np.cumsum(ne)[:-1]])
    j = np.arange(ne.sum()) - estart[wire_of_e]
    a = vstart[wire_of_e] + j
    b = vstart[wire_of_e] + (j + 1) % nv[wire_of_e]
    with model.transaction():
        v0 = model.add_vertices(pos)
        e0 = model.add_edges(np.stack([v0 + a, v0 + b], 1))
        w0 = model.add_wires(nv, v0 + np.arange(len(pos)), ne, e0 + np.arange(len(a)), closed)
    return ShapeList.of_type_range(model, int(ShapeType.WIRE), w0, w0 + k)


def vertices_from_points(
    points: Sequence[shapely.Point] | NDArray[np.object_], z: float = 0.0, *, model: Model
) -> ShapeList:
    """Build vertices from shapely points in one bulk call (2D points get ``z``).

    Examples
    --------
    >>> m = Model()
    >>> vertices_from_points([shapely.Point(1, 2), shapely.Point(3, 4, 5)], model=m).positions
    array([[1., 2., 0.],
           [3., 4., 5.]])
    """
    geoms = np.asarray(points, dtype=object)
    coords = shapely.get_coordinates(geoms, include_z=True).reshape(-1, 3)
    coords[np.isnan(coords[:, 2]), 2] = z
    with model.transaction():
        v0 = model.add_vertices(coords)
    return ShapeList.of_type_range(model, int(ShapeType.VERTEX), v0, v0 + len(coords))


def clean_polygons(
    geoms: NDArray[np.object_],
    ids: Sequence[Any],
    report: ImportReport,
    *,
    min_area: float = MIN_AREA,
    assume_valid: bool = False,
    tested: list[NDArray[np.bool_]] | None = None,
    known: NDArray[np.bool_] | None = None,
) -> tuple[NDArray[np.object_], NDArray[np.int64]]:
    """Valid, simple 2D polygons from polygonal geometries, with the feature each came from.

    Invalid geometries are repaired with ``shapely.make_valid`` keeping the polygonal
    parts (parts under 1 % of the largest part's area are dropped as slivers) and
    reported as ``repaired``; what cannot be repaired, or is degenerate, is skipped and
    reported. Multipolygons give one polygon per part.

    Parameters
    ----------
    geoms : (n,) shapely geometries
        Polygons/MultiPolygons (``None`` entries are skipped).
    ids : (n,) feature ids for the report.
    report : ImportReport
    min_area : float
        Polygons smaller than this are skipped as degenerate.
    assume_valid : bool
        Skip the validity test (e.g. for buffers, which GEOS makes valid).
    tested : list, optional
        Receives one ``(k,) bool`` array: whether each polygon returned is exactly a
        polygon of ``geoms`` that ``shapely.is_valid`` passed (not a repair, not changed;
        never with ``assume_valid``), for builders that then need not test it again
        (:func:`pgcad.build.faces_from_polygons` ``valid``).
    known : (n,) bool, optional
        With ``assume_valid``: the geometries the caller knows to be valid polygons (e.g.
        drawn as certainly simple rings), flagged in ``tested`` as if GEOS had passed them.

    Returns
    -------
    polygons : (k,) shapely.Polygon
    source : (k,) int64
        Index into ``geoms`` of each polygon.

    Examples
    --------
    >>> bowtie = shapely.Polygon([(0, 0), (2, 2), (2, 0), (0, 2)])
    >>> r = ImportReport()
    >>> p, src = clean_polygons(np.array([shapely.box(0, 0, 1, 1), bowtie]), ["a", "b"], r)
    >>> len(p), src.tolist(), r.reasons("repaired")
    (3, [0, 1, 1], Counter({'self-intersection': 1}))
    >>> t: list = []
    >>> _ = clean_polygons(np.array([shapely.box(0, 0, 1, 1), bowtie]), ["a", "b"], r, tested=t)
    >>> t[0].tolist()
    [True, False, False]
    """
    g = np.asarray(geoms, dtype=object)
    if shapely.has_z(g).any():  # (a copy of every geometry: only when some have z)
        g = shapely.force_2d(g)
    n = len(g)
    if n == 0:
        if tested is not None:
            tested.append(np.zeros(0, dtype=bool))
        return g, np.zeros(0, np.int64)
    missing = shapely.is_missing(g) | shapely.is_empty(g)
    for i in np.flatnonzero(missing).tolist():
        report.skip(_sid(ids[i]), "empty geometry")
    g = g.copy()
    g[missing] = None
    valid = np.ones(n, dtype=bool) if assume_valid else is_valid_polygons(g)
    bad = np.flatnonzero(~valid & ~missing)
    # polygons as read that passed the test (the parts of a multipolygon are not flagged)
    sure = (np.asarray(known, dtype=bool) if known is not None else False) if assume_valid else True
    as_read = valid & ~missing & (shapely.get_type_id(g) == 3) & sure
    if len(bad):
        reasons = shapely.is_valid_reason(g[bad])
        fixed = shapely.make_valid(g[bad])
        for j, i in enumerate(bad.tolist()):
            polys = _polygonal_parts(fixed[j])
            why = _reason_class(str(reasons[j]))
            if not polys:
                report.skip(_sid(ids[i]), why, f"{reasons[j]}; no polygonal part left")
                g[i] = None
                continue
            areas = np.array([p.area for p in polys])
            polys = [p for p, a in zip(polys, areas, strict=True) if a >= 0.01 * areas.max()]
            g[i] = polys[0] if len(polys) == 1 else shapely.MultiPolygon(polys)
            report.repair(_sid(ids[i]), why, f"{reasons[j]}; {len(polys)} part(s) kept")
    src = np.flatnonzero(~shapely.is_missing(g))
    if (shapely.get_type_id(g[src]) == 3).all():  # Polygons only: each is its one part
        parts = g[src]
    else:
        parts, src = shapely.get_parts(g, return_index=True)
    if len(parts) and (shapely.get_type_id(parts) != 3).any():
        keep = shapely.get_type_id(parts) == 3
        for i in np.unique(src[~keep]):
            report.skip(_sid(ids[i]), "not polygonal", str(shapely.get_type_id(g[i])))
        parts, src = parts[keep], src[keep]
    ok = as_read[src] & (shapely.get_type_id(parts) == 3) if tested is not None else None
    changed = np.zeros(0, np.int64)
    near = _near_repeats(parts, REPEAT_TOLERANCE)
    if len(near):  # only these can lose points (the others stay as they are)
        before = shapely.get_num_coordinates(parts[near])
        parts = parts.copy()
        parts[near] = shapely.remove_repeated_points(parts[near], REPEAT_TOLERANCE)
        changed = near[shapely.get_num_coordinates(parts[near]) != before]
    area = shapely.area(parts)
    tiny = area < min_area
    if len(changed):
        tiny[changed] |= ~shapely.is_valid(parts[changed])
        if ok is not None:
            ok[changed] = False
    if tiny.any():
        for i in np.unique(src[tiny]):
            if not (~tiny & (src == i)).any():
                report.skip(_sid(ids[i]), "degenerate polygon", f"area {shapely.area(g[i]):.3g}")
        parts, src = parts[~tiny], src[~tiny]
        ok = ok[~tiny] if ok is not None else None
    if tested is not None and ok is not None:
        tested.append(ok)
    return parts, src.astype(np.int64)


def is_valid_polygons(g: NDArray[np.object_]) -> NDArray[np.bool_]:
    """``shapely.is_valid(g)``, without GEOS for the polygons without holes whose ring is
    certainly simple (:func:`pgcad._core.certainly_simple_rings`: no crossing, touch or
    straight turn, each orientation sign beyond its rounding error), which GEOS's exact
    predicates find valid; every other geometry is tested by GEOS.

    Parameters
    ----------
    g : (n,) shapely geometries or None

    Returns
    -------
    (n,) bool

    Examples
    --------
    >>> bowtie = shapely.Polygon([(0, 0), (2, 2), (2, 0), (0, 2)])
    >>> is_valid_polygons(np.array([shapely.box(0, 0, 1, 1), bowtie, None])).tolist()
    [True, False, False]
    """
    from pgcad import _core

    g = np.asarray(g, dtype=object)
    out = np.zeros(len(g), dtype=bool)
    one = np.flatnonzero((shapely.get_type_id(g) == 3) & (shapely.get_num_interior_rings(g) == 0))
    if len(one):
        xy, at = shapely.get_coordinates(g[one], return_index=True)
        off = np.zeros(len(one) + 1, dtype=np.int64)
        np.cumsum(np.bincount(at, minlength=len(one)), out=off[1:])
        sure = _core.certainly_simple_rings(np.ascontiguousarray(xy).reshape(-1), off, 256)
        out[one[sure]] = True
    rest = np.flatnonzero(~out)
    out[rest] = shapely.is_valid(g[rest])
    return out


def _near_repeats(parts: NDArray[np.object_], tolerance: float) -> NDArray[np.int64]:
    """Indices of the geometries with two consecutive coordinates within about
    ``tolerance`` of each other (a margin above it): the only ones
    ``shapely.remove_repeated_points(tolerance)`` can change (it drops a point within
    ``tolerance`` of the point kept before it, so with no such consecutive pair it keeps
    every point)."""
    if len(parts) == 0:
        return np.zeros(0, np.int64)
    xy = shapely.get_coordinates(parts)
    d = np.diff(xy, axis=0)
    close = np.flatnonzero(np.einsum("ij,ij->i", d, d) <= (2.0 * tolerance) ** 2)
    if len(close) == 0:
        return np.zeros(0, np.int64)
    ends = np.cumsum(shapely.get_num_coordinates(parts))
    # a pair (k, k + 1) lies in the geometry holding k; a pair across two geometries
    # only flags the first of them, which is then merely tested by GEOS
    return np.unique(np.searchsorted(ends, close, side="right")).astype(np.int64)


def geometry_parts(g: NDArray[np.object_]) -> tuple[NDArray[np.object_], NDArray[np.int64]]:
    """The single-part geometries of ``g`` and the row each comes from, in row order.

    Multi-geometries and collections are taken apart (collections of multi-geometries
    too, three levels deep); missing geometries give no part.

    Parameters
    ----------
    g : (n,) object array of shapely geometries or None

    Returns
    -------
    parts : (k,) object array
        Points, line strings, polygons.
    row : (k,) int64 array
        The index into ``g`` of each part (non-decreasing).

    Examples
    --------
    >>> g = np.array([shapely.MultiPoint([(0, 0), (1, 1)]), None, shapely.Point(2, 2)])
    >>> parts, row = geometry_parts(g)
    >>> [p.wkt for p in parts], row.tolist()
    (['POINT (0 0)', 'POINT (1 1)', 'POINT (2 2)'], [0, 0, 2])
    """
    parts, row = shapely.get_parts(g, return_index=True)
    for _ in range(3):  # collections of multi-geometries
        multi = shapely.get_type_id(parts) >= 4
        if not multi.any():
            break
        sub, j = shapely.get_parts(parts[multi], return_index=True)
        parts = np.concatenate([parts[~multi], sub])
        row = np.concatenate([row[~multi], row[multi][j]])
        order = np.argsort(row, kind="stable")
        parts, row = parts[order], row[order]
    return parts, row.astype(np.int64, copy=False)


def _polygonal_parts(geom: Any) -> list[Any]:
    out = []
    for p in shapely.get_parts(shapely.get_parts(geom)):
        if shapely.get_type_id(p) == 3 and not p.is_empty:
            out.append(p)
        elif shapely.get_type_id(p) == 6:
            out.extend(shapely.get_parts(p))
    return out


def _reason_class(reason: str) -> str:
    r = reason.lower()
    if "self-intersection" in r or "self intersection" in r:
        return "self-intersection"
    if "too few points" in r:
        return "too few points"
    if "hole" in r or "nested" in r:
        return "bad hole"
    return "invalid geometry"


def _sid(i: Any) -> str:
    return str(i)


# ----------------------------------------------------------------------------- reader
def _guess_kind(layer: str, geom_kind: str) -> str | None:
    name = layer.lower()
    for words, kind in _KIND_WORDS:
        if any(w in name for w in words):
            if kind == "Road" and geom_kind == "line":
                return "RoadCenterline"
            return kind if geom_kind == "polygon" else None
    return None


def _layer_frames(
    layers: list[tuple[str, str | None, NDArray[np.float64]]],
    crs: Any,
    origin: Any,
    model: Model,
    report: ImportReport,
) -> tuple[Frame | None, dict[str, Frame | None], NDArray[np.float64]]:
    """One frame for all layers, and the per-layer frame (source CRS -> that frame)."""
    georef = [(n, s, b) for n, s, b in layers if s is not None]
    if model.crs is not None:
        if crs is not None and crs_string(crs) != model.crs:
            raise ValueError(f"the model's CRS is {model.crs!r}; cannot import into {crs!r}")
        base = Frame(model.crs, np.asarray(model.origin, dtype=np.float64), WGS84)
    elif georef:
        boxes = []
        for _n, s, b in georef:
            if s == WGS84:
                boxes.append(b)
            else:
                lo, la = transformer(s, WGS84).transform(b[[0, 2, 0, 2]], b[[1, 1, 3, 3]])
                boxes.append(np.array([np.min(lo), np.min(la), np.max(lo), np.max(la)]))
        bb = np.array(boxes)
        lonlat = np.array([bb[:, 0].min(), bb[:, 1].min(), bb[:, 2].max(), bb[:, 3].max()])
        base = local_frame(lonlat, crs, origin=origin)
        own = {s for _n, s, _b in georef}
        if crs is None and len(own) == 1:  # one source CRS: kept when projected, true to scale
            ob = np.array([b for _n, _s, b in georef])
            box = [ob[:, 0].min(), ob[:, 1].min(), ob[:, 2].max(), ob[:, 3].max()]
            base = local_frame(box, origin=origin, source_crs=own.pop())
    else:
        base = None
    frames: dict[str, Frame | None] = {}
    for n, s_, _b in layers:
        if s_ is None:
            report.note("no CRS", f"layer {n!r} has no CRS; coordinates used as they are")
            frames[n] = None
        else:
            assert base is not None
            frames[n] = Frame(base.crs, base.origin, s_)
    # Layers without a CRS: origin = the caller's or their bbox centre, rounded.
    plain = [b for _n, s_, b in layers if s_ is None]
    if origin is not None:
        o = np.concatenate([np.asarray(origin, float).ravel(), [0, 0, 0]])[:3]
    elif base is not None:
        o = base.origin
    elif plain:
        bb = np.array(plain)
        o = np.array(
            [
                np.round((bb[:, 0].min() + bb[:, 2].max()) / 2),
                np.round((bb[:, 1].min() + bb[:, 3].max()) / 2),
                0.0,
            ]
        )
    else:
        o = np.zeros(3)
    return base, frames, o


def read(
    path: str | os.PathLike[str],
    layer: str | int | None = None,
    *,
    crs: Any = None,
    origin: Any = None,
    bbox: Sequence[float] | None = None,
    model: Model | None = None,
    report: ImportReport | None = None,
    kind: str | Mapping[str, str] | None = None,
) -> ShapeList:
    """Read a vector GIS file into faces, wires and vertices in a local metric frame.

    Parameters
    ----------
    path : str or PathLike
        Any file GDAL/OGR reads (``.geojson``, ``.gpkg``, ``.shp``, ``.fgb``, ...).
    layer : str or int, optional
        The layer to read; by default every layer.
    crs : str or pyproj.CRS, optional
        World CRS (projected, metres). Default: a transverse Mercator centred on the data
        (see :func:`pgcad.crs.local_frame`), or the model's CRS if it has one.
    origin : (2,) or (3,) float, optional
        World coordinates of the local origin (default: see :func:`pgcad.crs.local_frame`).
    bbox : (4,) float, optional
        Only features intersecting ``(min_lon, min_lat, max_lon, max_lat)`` (WGS84; for
        layers without a CRS, in file coordinates).
    model : Model, optional
        Target model (default: a new one). If it has a CRS the data is put in its frame.
    report : ImportReport, optional
        Collects skipped/repaired features (default: a new report); it is attached as
        ``model.meta["import_report"]``.
    kind : str or mapping of layer name to str, optional
        The ``Kind`` label of the layer's shapes. By default guessed from layer names
        (``building`` -> Building, ``street``/``road`` lines -> RoadCenterline, polygons ->
        Road, ``block`` -> Block); no ``Kind`` when there is no guess.

    Returns
    -------
    ShapeList
        Faces (z = 0, normal +z; layer by layer), then wires, then vertices. Labels:
        ``Source`` (file name), ``Layer``, ``Id`` (feature id), ``Kind`` (if known) and
        every attribute under its own name (attributes named like these are shadowed).

    Raises
    ------
    pgcad.io.FormatError
        If the file or layer cannot be opened (bad features are reported instead).
    ValueError
        If ``crs`` is not a projected metric CRS or differs from the model's.

    Examples
    --------
    >>> import json, tempfile, os
    >>> fc = {"type": "FeatureCollection", "features": [
    ...     {"type": "Feature", "properties": {"name": "a", "levels": 3},
    ...      "geometry": {"type": "Polygon", "coordinates": [[[24.94, 60.17], [24.9402, 60.17],
    ...                  [24.9402, 60.1701], [24.94, 60.1701], [24.94, 60.17]]]}},
    ...     {"type": "Feature", "properties": {"name": "b", "levels": None},
    ...      "geometry": {"type": "LineString", "coordinates": [[24.94, 60.17], [24.941, 60.17]]}}]}
    >>> p = os.path.join(tempfile.mkdtemp(), "demo.geojson")
    >>> with open(p, "w") as f:
    ...     json.dump(fc, f)
    >>> shapes = read(p)
    >>> [s.type.name for s in shapes], shapes.model.crs
    (['FACE', 'WIRE'], 'EPSG:32635')
    >>> round(shapes[0].area), shapes[0].labels[0]["levels"], shapes[1].labels[0]["name"]
    (124, 3.0, 'b')
    """
    import pyogrio.errors

    p = Path(path)
    try:
        return _read(p, layer, crs, origin, bbox, model, report, kind)
    except (pyogrio.errors.DataSourceError, pyogrio.errors.DataLayerError) as e:
        raise FormatError(f"cannot read {str(p)!r}: {e}") from e


def _faces_between(polys: NDArray[np.object_], m: Model, a: int, b: int) -> ShapeList:
    """Faces of the (cleaned) polygons ``a..b-1``."""
    return faces_from_polygons(polys[a:b], model=m, validate=False)


def _layer_crs(crs: Any, p: Path, layer: str) -> str | None:
    """The layer's CRS as a string (None: no CRS); an unknown CRS is a FormatError."""
    if not crs:
        return None
    from pyproj.exceptions import CRSError

    try:
        return crs_string(crs)
    except CRSError as e:
        raise FormatError(f"layer {layer!r} has an unknown CRS ({e})", path=p) from e


@functools.lru_cache(maxsize=64)
def _is_geographic(crs: str) -> bool:
    from pyproj import CRS

    return bool(CRS.from_user_input(crs).is_geographic)


def _geometries(wkb: Any, n: int, ids: list[str], report: ImportReport) -> NDArray[np.object_]:
    """The geometries of a layer's WKB; unreadable ones (an unclosed ring, a bad byte)
    are closed when GEOS can (repaired), else skipped (reported, None)."""
    if wkb is None:
        return np.full(n, None, dtype=object)
    wkb = np.asarray(wkb, dtype=object)
    try:
        return np.asarray(shapely.from_wkb(wkb), dtype=object)
    except shapely.errors.GEOSException:
        pass
    g = np.asarray(shapely.from_wkb(wkb, on_invalid="ignore"), dtype=object)
    given = np.array([w is not None for w in wkb.tolist()], dtype=bool)
    for i in np.flatnonzero(shapely.is_missing(g) & given).tolist():
        try:
            g[i] = shapely.from_wkb(wkb[i], on_invalid="fix")
        except shapely.errors.GEOSException as e:
            report.skip(ids[i], "unreadable geometry", str(e))
            continue
        if g[i] is None:
            report.skip(ids[i], "unreadable geometry", "GEOS could not parse its WKB")
        else:
            report.repair(ids[i], "unreadable geometry", "unclosed ring closed")
    return g


def _lonlat_in_range(
    g: NDArray[np.object_], ids: list[str], report: ImportReport
) -> NDArray[np.object_]:
    """Geometries with longitudes beyond +-180 or latitudes beyond +-90 (in a geographic
    CRS) are reported and skipped (None)."""
    if len(g) == 0:
        return g
    with np.errstate(invalid="ignore"):
        b = shapely.bounds(g)
        bad = ~((b[:, 0] >= -180) & (b[:, 2] <= 180) & (b[:, 1] >= -90) & (b[:, 3] <= 90))
    bad &= ~shapely.is_missing(g)
    if bad.any():
        g = g.copy()
        for i in np.flatnonzero(bad).tolist():
            report.skip(ids[i], "coordinates out of range",
                        f"lon {b[i, 0]:g}..{b[i, 2]:g}, lat {b[i, 1]:g}..{b[i, 3]:g}")  # fmt: skip
        g[bad] = None
    return g


def _read(
    p: Path,
    layer: str | int | None,
    crs: Any,
    origin: Any,
    bbox: Sequence[float] | None,
    model: Model | None,
    report: ImportReport | None,
    kind: str | Mapping[str, str] | None,
) -> ShapeList:
    import pyogrio

    m = model if model is not None else Model()
    rep = report if report is not None else ImportReport(p.name)
    if layer is None:
        names = [str(x) for x in pyogrio.list_layers(p)[:, 0]]
    elif isinstance(layer, int):
        all_names = pyogrio.list_layers(p)[:, 0]
        if not -len(all_names) <= layer < len(all_names):
            raise FormatError(f"cannot read {str(p)!r}: no layer {layer} "
                              f"(it has {len(all_names)})")  # fmt: skip
        names = [str(all_names[layer])]
    else:
        names = [layer]
    # Read every layer first: the frame depends on the extent of all of them.
    raw = []
    for name in names:
        lbbox = None
        if bbox is not None:
            info = pyogrio.read_info(p, layer=name)
            src = crs_string(info["crs"]) if info.get("crs") else None
            b = np.asarray(bbox, dtype=float)
            if src is not None and src != WGS84:
                t = transformer(WGS84, src)
                lbbox = tuple(t.transform_bounds(b[0], b[1], b[2], b[3], densify_pts=11))
            else:
                lbbox = tuple(b)
        meta, fids, wkb, fields = pyogrio.raw.read(p, layer=name, bbox=lbbox, return_fids=True)
        src = _layer_crs(meta.get("crs"), p, name)
        geoms = _geometries(wkb, len(fids), [f"{name}/{int(f)}" for f in fids], rep)
        if src is not None and _is_geographic(src):
            geoms = _lonlat_in_range(geoms, [f"{name}/{int(f)}" for f in fids], rep)
        tb = shapely.total_bounds(geoms) if len(geoms) else np.full(4, np.nan)
        raw.append((name, src, tb, meta, fids, np.asarray(geoms, dtype=object), fields))
    ext = [(r[0], r[1], r[2]) for r in raw if np.isfinite(r[2]).all()]
    base, frames, plain_origin = _layer_frames(ext, crs, origin, m, rep)
    if base is not None:
        base.apply_to(m)
        rep.note("frame", f"crs {base.crs}, origin {base.origin.tolist()}")
    elif m.crs is None:
        m.origin = plain_origin
    face_parts: list[Any] = []
    wire_parts: list[Any] = []
    vert_parts: list[Any] = []
    for name, _src, _tb, meta, fids, geoms, fields in raw:
        n = len(geoms)
        if n == 0:
            continue
        fr = frames.get(name)
        if fr is not None:
            g = fr.transform_geometries(geoms)
        else:
            g = shapely.transform(geoms, lambda c: c - plain_origin[:2])
        ids = [f"{name}/{int(f)}" for f in fids]
        none = shapely.is_missing(g)
        for i in np.flatnonzero(none & ~shapely.is_missing(geoms)):
            rep.skip(ids[i], "no geometry", "not representable in the model's CRS")
        missing = np.flatnonzero(shapely.is_missing(geoms))
        if len(missing):
            told = set(rep.ids("skipped"))
            for j in missing.tolist():
                if ids[j] not in told:
                    rep.skip(ids[j], "no geometry")
        cols: dict[str, LabelColumn] = {}
        for fname, arr in zip(meta["fields"], fields, strict=True):
            if str(fname) in ("Source", "Layer", "Id", "Kind"):
                rep.note("attribute shadowed", f"layer {name!r}: attribute {fname!r}")
                continue
            cols[str(fname)] = array_column(arr)
        cols["Source"] = const_column(p.name)
        cols["Layer"] = const_column(name)
        cols["Id"] = array_column(np.asarray(fids, dtype=np.int64))
        # Flatten collections and multi-geometries, keeping the source row.
        g = g.copy()
        g[none] = None
        parts, row = geometry_parts(g)
        tid = shapely.get_type_id(parts)
        for gk, mask in (
            ("polygon", tid == 3),
            ("line", (tid == 1) | (tid == 2)),
            ("point", tid == 0),
        ):
            if not mask.any():
                continue
            k = kind.get(name) if isinstance(kind, Mapping) else kind
            k = k if k is not None else _guess_kind(name, gk)
            kcols = dict(cols)
            if k is not None:
                kcols["Kind"] = const_column(k)
            pg, pr = parts[mask], row[mask]
            if gk == "polygon":
                # Polygons from multi-geometries keep their source row through cleaning.
                polys, src_i = clean_polygons(pg, [ids[r] for r in pr], rep)
                face_parts.append((polys, take_columns(kcols, pr[src_i]), k,
                                   [ids[r] for r in pr[src_i]]))  # fmt: skip
            elif gk == "line":
                pg = shapely.force_2d(shapely.remove_repeated_points(pg, 1e-6))
                ok = (shapely.get_num_coordinates(pg) >= 2) & (shapely.length(pg) > 1e-6)
                for r in np.unique(pr[~ok]):
                    rep.skip(ids[r], "degenerate line")
                wire_parts.append((pg[ok], take_columns(kcols, pr[ok]), k, None))
            else:
                vert_parts.append((shapely.force_2d(pg), take_columns(kcols, pr), k, None))
    # One bulk build per geometry kind; then one label batch per layer and kind.
    out = []
    builders: tuple[tuple[Any, ShapeType, list[Any], str], ...] = (
        (faces_from_polygons, ShapeType.FACE, face_parts, "Face"),
        (wires_from_lines, ShapeType.WIRE, wire_parts, "Wire"),
        (vertices_from_points, ShapeType.VERTEX, vert_parts, "Vertex"),
    )
    with m.transaction():
        for build, st, groups, default in builders:
            groups = [grp for grp in groups if len(grp[0])]
            if not groups:
                continue
            allg = np.concatenate([grp[0] for grp in groups])
            if st == ShapeType.FACE:  # one face the builder refuses costs only itself
                fids_ = [x for grp in groups for x in grp[3]]
                built, kept = build_salvaged(
                    functools.partial(_faces_between, allg, m),
                    len(allg), model=m, report=rep, item_id=fids_,
                )  # fmt: skip
            else:
                built, kept = build(allg, model=m), np.arange(len(allg))
            idx = built.indices
            g0 = 0
            for geoms_, cols_, k, _ids in groups:
                sel = (kept >= g0) & (kept < g0 + len(geoms_))
                rows = kept[sel] - g0
                if len(rows):
                    cols_k = cols_ if len(rows) == len(geoms_) else take_columns(cols_, rows)
                    m.labels.add_columns(int(st), idx[sel], cols_k)
                    rep.count_read(k or default, len(rows))
                g0 += len(geoms_)
            out.append(built)
    m.meta["import_report"] = rep
    return ShapeList.concat(out, model=m)
