"""Bridges to GeoPandas, shapely and trimesh (imported only when used).

* :func:`from_geodataframe`: a GeoDataFrame -> faces (polygons, z = 0, with holes),
  wires (lines) and vertices (points) in a local metric frame, one label per shape
  holding every column; ``pgcad.io.read(gdf)`` calls it.
* :func:`to_geodataframe`, :func:`to_shapely`: shapes -> shapely geometries in the
  model's CRS (``world = local + model.origin``) with the latest label values as columns.
  Faces are polygons with z, wires/edges lines, vertices points; shells, solids and
  compounds their *footprint* (the plan union of their non-vertical faces).
* :func:`to_trimesh`: shapes -> one ``trimesh.Trimesh`` (local coordinates, metres).

The ``ShapeList`` methods of the same names call these (registered in
:data:`pgcad.shapelist.CONVERSIONS` when :mod:`pgcad.io` is imported).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad.build import faces_from_polygons
from pgcad.geometry import face_corners
from pgcad.io import FormatError
from pgcad.labels import LabelColumn, array_column, const_column, take_columns
from pgcad.measure import expand
from pgcad.model import Model
from pgcad.shapelist import CONVERSIONS, ShapeList
from pgcad.shapetype import ShapeType

if TYPE_CHECKING:
    from pgcad.crs import Frame
    from pgcad.io.report import ImportReport

__all__ = [
    "from_geodataframe",
    "is_geodataframe",
    "to_geodataframe",
    "to_shapely",
    "to_trimesh",
]

#: Columns written by :func:`to_geodataframe` that :func:`from_geodataframe` does not
#: turn into labels (the shape's id and type in the exporting model).
ID_COLUMN, TYPE_COLUMN = "pgcad_id", "pgcad_type"
_RESERVED = ("Source", "Id", "Kind")


# ----------------------------------------------------------------------------- import
def _geopandas() -> Any:
    try:
        import geopandas
    except ImportError as e:
        raise FormatError("GeoDataFrame support needs geopandas: pip install 'pgcad[geo]'") from e
    return geopandas


def _column(gdf: Any, name: str) -> NDArray[Any]:
    s = gdf[name]
    if s.dtype.kind in "biuf" and not s.isna().any():
        return np.asarray(s.to_numpy())
    return np.asarray(s.to_numpy(dtype=object, na_value=None), dtype=object)


def _frame(gdf: Any, crs: Any, origin: Any, model: Model) -> Frame | None:
    """The local frame: the model's, the caller's, the data's projected CRS, or the
    default frame for geographic data; None for data without a CRS."""
    from pgcad.crs import Frame, crs_string, local_frame  # pyproj: only when used

    src = crs_string(gdf.crs) if gdf.crs is not None else None
    if model.crs is not None:
        if crs is not None and crs_string(crs) != model.crs:
            raise ValueError(f"the model's CRS is {model.crs!r}; cannot import into {crs!r}")
        if src is None:
            raise FormatError(
                "cannot import a GeoDataFrame without a CRS into a georeferenced model"
            )
        return Frame(model.crs, np.asarray(model.origin, dtype=np.float64), src)
    if src is None:
        return None
    bounds = np.asarray(gdf.total_bounds, dtype=np.float64)
    if not np.isfinite(bounds).all():
        raise FormatError("cannot import the GeoDataFrame: it has no geometry")
    if crs is None and not gdf.crs.is_geographic:
        crs = src  # a projected CRS stays the frame (local = projected - origin)
    return local_frame(bounds, crs, origin=origin, source_crs=src)


def from_geodataframe(
    gdf: Any,
    *,
    kind: str | None = None,
    height: float | str | None = None,
    crs: Any = None,
    origin: Any = None,
    model: Model | None = None,
    report: ImportReport | None = None,
) -> ShapeList:
    """Shapes from a GeoDataFrame: polygons -> faces, lines -> wires, points -> vertices.

    Parameters
    ----------
    gdf : geopandas.GeoDataFrame
        n rows; multi-geometries give one shape per part (all with the row's labels).
    kind : str, optional
        The ``Kind`` label (``"Building"``, ``"Road"``, ...): a column name (its value per
        row) or a constant. Default: a ``Kind`` column if there is one, else guessed and
        reported: polygons with a ``building`` column value -> ``Building``, lines ->
        ``RoadCenterline``.
    height : float or str, optional
        The ``height`` label (metres, what the city recipes read): a column name or a
        constant.
    crs : str or pyproj.CRS, optional
        The model's CRS (projected, metres). Default: the data's CRS when projected, else
        the default local frame (:func:`pgcad.crs.local_frame`); data without a CRS is
        used as it is (the model gets no CRS).
    origin : (2,) or (3,) float, optional
        World coordinates of the local origin (default: the rounded bbox centre).
    model : Model, optional
        Target model (default: a new one); if it has a CRS the data goes into its frame.
    report : ImportReport, optional
        Collects skipped/repaired rows (attached as ``model.meta["import_report"]``).

    Returns
    -------
    ShapeList
        Faces, then wires, then vertices. Labels: every column (``pgcad_id`` /
        ``pgcad_type`` of :func:`to_geodataframe` excepted), ``Source`` ("GeoDataFrame"),
        ``Id`` (an ``Id`` column, else the row index), ``Kind``, ``height``.

    Raises
    ------
    FormatError
        If ``gdf`` is not a GeoDataFrame, a named column is missing, heights are not
        numbers, or geopandas is not installed.

    Examples
    --------
    >>> import geopandas, shapely
    >>> gdf = geopandas.GeoDataFrame(
    ...     {"name": ["a", "b"], "h": [9.0, 12.0]},
    ...     geometry=[shapely.box(0, 0, 10, 8), shapely.box(20, 0, 30, 8)], crs="EPSG:32635")
    >>> s = from_geodataframe(gdf, kind="Building", height="h")
    >>> s.model.crs, [round(f.area) for f in s], s.label_values("height").tolist()
    ('EPSG:32635', [80, 80], [9.0, 12.0])
    >>> s[0].labels[0]["Kind"], s.model.origin.tolist()
    ('Building', [15.0, 4.0, 0.0])
    """
    gpd = _geopandas()
    if not isinstance(gdf, gpd.GeoDataFrame):
        raise FormatError(f"from_geodataframe needs a GeoDataFrame, not {type(gdf).__name__}")
    from pgcad.io.report import ImportReport
    from pgcad.io.vector import (
        clean_polygons,
        geometry_parts,
        vertices_from_points,
        wires_from_lines,
    )

    m = model if model is not None else Model()
    rep = report if report is not None else ImportReport("GeoDataFrame")
    geom_name = gdf.geometry.name
    columns = [str(c) for c in gdf.columns if c != geom_name]

    def named(value: Any, what: str) -> str | None:
        if isinstance(value, str) and value in columns:
            return value
        if isinstance(value, str) and what == "height":
            raise FormatError(
                f"height {value!r} is not a column of the GeoDataFrame (columns: {columns})"
            )
        return None

    frame = _frame(gdf, crs, origin, m)
    geoms = np.asarray(gdf.geometry.to_numpy(), dtype=object)
    if frame is not None:
        frame.apply_to(m)
        rep.note("frame", f"crs {frame.crs}, origin {frame.origin.tolist()}")
        g = frame.transform_geometries(geoms)
    else:
        bounds = shapely.total_bounds(geoms)
        o = np.zeros(3) if origin is None else np.resize(np.asarray(origin, float), 3)
        if origin is None and np.isfinite(bounds).all():
            o[:2] = np.round([(bounds[0] + bounds[2]) / 2, (bounds[1] + bounds[3]) / 2])
        m.origin = o
        rep.note("no CRS", "the GeoDataFrame has no CRS; coordinates used as they are")
        g = shapely.transform(shapely.force_2d(geoms), lambda c: c - o[:2])

    cols: dict[str, LabelColumn] = {}
    for c in columns:
        if c in (ID_COLUMN, TYPE_COLUMN) or c in _RESERVED:
            continue
        cols[c] = array_column(_column(gdf, c))
    ids = (
        [str(v) for v in _column(gdf, "Id").tolist()]
        if "Id" in columns
        else [str(v) for v in gdf.index.tolist()]
    )
    cols["Source"] = const_column("GeoDataFrame")
    cols["Id"] = array_column(np.asarray(ids, dtype=object))
    kcol = named(kind, "kind") or (None if kind is not None else named("Kind", "kind"))
    if kcol is not None:
        cols["Kind"] = array_column(_column(gdf, kcol))
    elif kind is not None:
        cols["Kind"] = const_column(kind)
    hcol = named(height, "height")
    if hcol is not None:
        try:
            hv = np.asarray(gdf[hcol].to_numpy(dtype=np.float64, na_value=np.nan))
        except (TypeError, ValueError) as e:
            raise FormatError(f"height column {hcol!r} holds values that are not numbers") from e
        cols["height"] = array_column(hv)
    elif height is not None:
        cols["height"] = const_column(float(height))
    guess = kind is None and "Kind" not in cols

    missing = shapely.is_missing(g) | shapely.is_empty(g)
    for i in np.flatnonzero(missing).tolist():
        rep.skip(ids[i], "no geometry")
    g = g.copy()
    g[missing] = None
    parts, row = geometry_parts(g)
    tid = shapely.get_type_id(parts)
    building = _column(gdf, "building") if "building" in columns else None
    built: list[ShapeList] = []
    with m.transaction():
        for gk, mask in (
            ("polygon", tid == 3),
            ("line", (tid == 1) | (tid == 2)),
            ("point", tid == 0),
        ):
            if not mask.any():
                continue
            pg, pr = parts[mask], row[mask]
            if gk == "polygon":
                pg, src = clean_polygons(pg, [ids[r] for r in pr], rep)
                pr = pr[src]
                shapes = faces_from_polygons(pg, model=m) if len(pg) else None
                st = ShapeType.FACE
            elif gk == "line":
                pg = shapely.remove_repeated_points(pg, 1e-6)
                ok = (shapely.get_num_coordinates(pg) >= 2) & (shapely.length(pg) > 1e-6)
                for r in np.unique(pr[~ok]).tolist():
                    rep.skip(ids[r], "degenerate line")
                pg, pr = pg[ok], pr[ok]
                shapes = wires_from_lines(pg, model=m) if len(pg) else None
                st = ShapeType.WIRE
            else:
                shapes = vertices_from_points(pg, model=m)
                st = ShapeType.VERTEX
            if shapes is None:
                continue
            kc = take_columns(cols, pr)
            if guess:
                kc["Kind"], what = _guessed_kind(gk, building, pr)
                if what:
                    rep.note("kind guessed", f"{gk}s: {what}")
            start = int(shapes.indices[0])
            m.labels.add_columns(int(st), range(start, start + len(shapes)), kc)
            rep.count_read(gk, len(shapes))
            built.append(shapes)
    m.meta["import_report"] = rep
    return ShapeList.concat(built, model=m)


def _guessed_kind(
    geom_kind: str, building: NDArray[Any] | None, rows: NDArray[np.int64]
) -> tuple[LabelColumn, str]:
    """``Kind`` of shapes without one: from the geometry type and a ``building`` column."""
    if geom_kind == "line":
        return const_column("RoadCenterline"), "RoadCenterline (line geometries)"
    if geom_kind == "polygon" and building is not None:
        b = building[rows]
        yes = np.array([v is not None and v is not False and v != "no" for v in b.tolist()])
        kinds = np.full(len(rows), None, dtype=object)
        kinds[yes] = "Building"
        return array_column(kinds), f"Building for {int(yes.sum())} with a 'building' value"
    return array_column(np.full(len(rows), None, dtype=object)), ""


# ----------------------------------------------------------------------------- export
def _face_polygons(model: Model, faces: NDArray[np.int64], shift: NDArray[np.float64]) -> Any:
    """``(n,)`` shapely polygons with z (holes kept) of faces, coordinates + ``shift``."""
    verts, lengths, ring_face, _ = face_corners(model, faces)
    p = model.pos.view()[verts] + shift
    starts = np.cumsum(lengths) - lengths
    ring_id = np.repeat(np.arange(len(lengths)), lengths)
    p = np.concatenate([p, p[starts]])  # close every ring
    rid = np.concatenate([ring_id, np.arange(len(lengths))])
    order = np.argsort(rid, kind="stable")
    rings = shapely.linearrings(p[order], indices=rid[order])
    return shapely.polygons(rings, indices=ring_face)


def to_shapely(shapes: ShapeList, *, world: bool = True) -> NDArray[np.object_]:
    """One shapely geometry per shape.

    Faces: polygons with z and holes; wires and edges: line strings (closed wires end
    where they start); vertices: points; shells, solids and compounds: their footprint
    (the plan union of their faces that are not vertical, a 2D (multi)polygon).

    Parameters
    ----------
    shapes : ShapeList
        n shapes.
    world : bool
        Coordinates in the model's CRS (``local + model.origin``; True) or local.

    Returns
    -------
    (n,) object ndarray of shapely geometries

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(4, 0),
    ...                               pgcad.Vertex(4, 2), pgcad.Vertex(0, 2)], closed=True))
    ...     sh = pgcad.FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(pgcad.ShapeType.SHELL)
    >>> g = to_shapely(pgcad.ShapeList([f]) + sh)
    >>> [x.geom_type for x in g], [x.area for x in g], g[0].has_z
    (['Polygon', 'Polygon'], [8.0, 8.0], True)
    """
    model = shapes.model
    shift = np.asarray(model.origin, dtype=np.float64) if world else np.zeros(3)
    pos = model.pos.view()
    types, idx = shapes.types, shapes.indices
    out = np.full(len(idx), None, dtype=object)
    for t in np.unique(types).tolist():
        at = np.flatnonzero(types == t)
        ii = idx[at]
        if t == ShapeType.VERTEX:
            out[at] = shapely.points(pos[ii] + shift)
        elif t in (ShapeType.EDGE, ShapeType.WIRE):
            v, owner = expand(model, np.full(len(ii), t, np.int8), ii, int(ShapeType.VERTEX))
            if t == ShapeType.WIRE:
                closed = model.w_closed.view()[ii]
                first = np.searchsorted(owner, np.flatnonzero(closed))
                v = np.concatenate([v, v[first]])
                owner = np.concatenate([owner, np.flatnonzero(closed)])
                order = np.argsort(owner, kind="stable")
                v, owner = v[order], owner[order]
            out[at] = shapely.linestrings(pos[v] + shift, indices=owner)
        elif t == ShapeType.FACE:
            out[at] = _face_polygons(model, ii, shift)
        else:
            faces, owner = expand(model, np.full(len(ii), t, np.int8), ii, int(ShapeType.FACE))
            keep = np.abs(model.f_normal.view()[faces, 2]) > 1e-9
            plan = shapely.force_2d(_face_polygons(model, faces[keep], shift))
            owner = owner[keep]
            feet = np.full(len(ii), None, dtype=object)
            bounds = np.searchsorted(owner, np.arange(len(ii) + 1))
            for k in range(len(ii)):
                part = plan[bounds[k] : bounds[k + 1]]
                feet[k] = (
                    shapely.union_all(shapely.make_valid(part), grid_size=None)
                    if len(part)
                    else shapely.Polygon()
                )
            out[at] = feet
    return out


def _label_table(model: Model, types: NDArray[np.int8], idx: NDArray[np.int64]) -> dict[str, Any]:
    """The latest value of every label key, one column (list, None if absent) per key."""
    latest = model.labels.entries_of(types, idx).latest()
    n = len(idx)
    table: dict[str, Any] = {}
    for key, (pos, vals) in latest.items():
        col = np.full(n, None, dtype=object)
        col[pos] = vals
        kinds = {type(v) for v in vals.tolist()}
        if kinds and kinds <= {int, float} and len(pos) < n:
            table[key] = np.where(col == None, np.nan, col).astype(np.float64)  # noqa: E711
        elif kinds and kinds <= {int, float, bool} and len(pos) == n:
            table[key] = np.array(vals.tolist())
        else:
            table[key] = col
    return table


def to_geodataframe(shapes: ShapeList, *, faces: bool = False) -> Any:
    """A GeoDataFrame of shapes (or of their faces) with their latest label values.

    Parameters
    ----------
    shapes : ShapeList
        n shapes.
    faces : bool
        One row per shape (False; shells, solids and compounds as footprints, see
        :func:`to_shapely`) or per face of the shapes (True; 3D polygons; a face's own
        labels win over its shape's, ``pgcad_owner`` names the shape).

    Returns
    -------
    geopandas.GeoDataFrame
        Columns ``pgcad_id`` (``"Shell#12"``), ``pgcad_type``, one per label key, and the
        geometry, in the model's CRS (``model.crs``; none if the model has none).

    Examples
    --------
    >>> import geopandas, shapely
    >>> gdf = geopandas.GeoDataFrame({"name": ["a"]}, geometry=[shapely.box(0, 0, 10, 8)],
    ...                              crs="EPSG:32635")
    >>> back = to_geodataframe(from_geodataframe(gdf, kind="Building", height=9.0))
    >>> back.crs.to_epsg(), back.area.tolist(), back["name"].tolist(), back["height"].tolist()
    (32635, [80.0], ['a'], [9.0])
    """
    gpd = _geopandas()
    model = shapes.model
    types, idx = shapes.types, shapes.indices
    names = [t.name for t in ShapeType]
    if faces:
        fi, owner = expand(model, types, idx, int(ShapeType.FACE))
        ftypes = np.full(len(fi), int(ShapeType.FACE), np.int8)
        table = _label_table(model, types[owner], idx[owner])
        for key, col in _label_table(model, ftypes, fi).items():
            if key in table and isinstance(col, np.ndarray) and col.dtype == object:
                base = np.asarray(table[key], dtype=object)
                table[key] = np.where(col == None, base, col)  # noqa: E711
            else:
                table[key] = col
        data = {
            ID_COLUMN: [f"Face#{i}" for i in fi.tolist()],
            TYPE_COLUMN: ["FACE"] * len(fi),
            "pgcad_owner": [
                f"{names[t].capitalize()}#{i}"
                for t, i in zip(types[owner].tolist(), idx[owner].tolist(), strict=True)
            ],
        }
        geometry = _face_polygons(model, fi, np.asarray(model.origin, dtype=np.float64))
    else:
        table = _label_table(model, types, idx)
        data = {
            ID_COLUMN: [
                f"{names[t].capitalize()}#{i}"
                for t, i in zip(types.tolist(), idx.tolist(), strict=True)
            ],
            TYPE_COLUMN: [names[t] for t in types.tolist()],
        }
        geometry = to_shapely(shapes)
    for key, col in table.items():
        data[key if key not in data and key != "geometry" else f"label_{key}"] = col
    return gpd.GeoDataFrame(data, geometry=list(geometry), crs=model.crs)


def to_trimesh(shapes: ShapeList) -> Any:
    """One ``trimesh.Trimesh`` of the shapes' faces (local coordinates, metres).

    ``mesh.metadata`` holds ``crs`` and ``origin`` (``world = local + origin``).

    Parameters
    ----------
    shapes : ShapeList
        The selection (shapes without faces add nothing).

    Returns
    -------
    trimesh.Trimesh
        Vertices ``(v, 3) float64`` (face corners at the same position merged, so a
        closed shell is watertight), triangles ``(m, 3) int64``; nothing else repaired.

    Raises
    ------
    FormatError
        If trimesh is not installed or the shapes have no faces.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0),
    ...                               pgcad.Vertex(0, 1)], closed=True))
    ...     sh = pgcad.FaceExtrusion("E", [f]).set_value(1.0).apply().of_type(pgcad.ShapeType.SHELL)
    >>> tm = to_trimesh(sh)
    >>> tm.is_watertight, round(float(tm.volume), 6)
    (True, 0.5)
    """
    try:
        import trimesh
    except ImportError as e:
        raise FormatError("to_trimesh needs trimesh: pip install trimesh") from e
    v, t = shapes.triangulate()
    if len(t) == 0:
        raise FormatError("to_trimesh: the shapes have no faces")
    model = shapes.model
    mesh = trimesh.Trimesh(
        vertices=np.asarray(v, dtype=np.float64),
        faces=np.asarray(t, dtype=np.int64),
        process=False,
        metadata={"crs": model.crs, "origin": np.asarray(model.origin, dtype=float).tolist()},
    )
    mesh.merge_vertices()  # corners at one position become one vertex (exact match)
    return mesh


def is_geodataframe(obj: Any) -> bool:
    """Whether ``obj`` is a GeoDataFrame (without importing geopandas).

    Examples
    --------
    >>> is_geodataframe("roads.gpkg")
    False
    """
    import sys

    gpd = sys.modules.get("geopandas")
    return gpd is not None and isinstance(obj, gpd.GeoDataFrame)


CONVERSIONS.update(to_geodataframe=to_geodataframe, to_shapely=to_shapely, to_trimesh=to_trimesh)
