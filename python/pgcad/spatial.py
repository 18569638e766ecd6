"""Spatial awareness (paper section 3.2): a lazily built, append-aware index per model.

Distances are "2.5D": exact in plan (shapely/GEOS geometry of each shape projected on
the xy plane: points, lines, polygons with holes, and the convex hull of the vertices
of shells, solids and compounds), combined with the gap between the shapes' z ranges:
``d = sqrt(d_xy**2 + d_z**2)``. That is exact for vertices and for shapes on a common
plane, and what city models (footprints, roads, walls) need.

The index of a shape type is a list of shapely ``STRtree`` chunks over index ranges;
shapes added later get a new chunk when a query needs them, and chunks are merged
when there are many, so the index stays valid as the model grows.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from pgcad._arrays import csr_gather
from pgcad.measure import expand
from pgcad.shapetype import ShapeType

if TYPE_CHECKING:
    from pgcad.model import Model
    from pgcad.shapelist import ShapeList

__all__ = [
    "SpatialIndex",
    "box_pairs",
    "geometries",
    "index_of",
    "nearest_face_in_plan",
    "nearest_in_plan",
    "neighbor_counts",
    "neighbors_of",
    "pairs_within",
    "z_ranges",
]

_MAX_CHUNKS = 6
#: box_pairs grids the query boxes instead when the tree has this many times as many.
_SWAP_RATIO = 8


def geometries(model: Model, shape_type: int, idx: NDArray[np.int64]) -> NDArray[np.object_]:
    """Plan-view shapely geometries of shapes of one type.

    Parameters
    ----------
    model : Model
    shape_type : int
        A ``ShapeType`` value.
    idx : ndarray of int64, shape (n,)
        Shape indices.

    Returns
    -------
    ndarray of object, shape (n,)
        Points, lines or polygons in x, y.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     vs = pgcad.ShapeList([pgcad.Vertex(x, 0) for x in range(5)])
    >>> [g.wkt for g in geometries(m, int(pgcad.ShapeType.VERTEX), np.array([0, 3]))]
    ['POINT (0 0)', 'POINT (3 0)']
    """
    pos = model.pos.view()
    idx = np.asarray(idx, dtype=np.int64)
    n = len(idx)
    if n == 0:
        return np.empty(0, dtype=object)
    if shape_type == 0:
        return shapely.points(pos[idx, :2])
    if shape_type == 1:
        ev = model.ev.view()[idx]
        coords = pos[ev.reshape(-1), :2]
        return shapely.linestrings(coords, indices=np.repeat(np.arange(n), 2))
    if shape_type == 2:
        v, o = csr_gather(model.w_voff.view(), model.w_v.view(), idx)
        closed = model.w_closed.view()[idx]
        # Repeat the first vertex of closed wires so that they draw as rings.
        first = np.searchsorted(o, np.arange(n))
        extra_v, extra_o = v[first[closed]], np.flatnonzero(closed)
        vv = np.concatenate([v, extra_v])
        oo = np.concatenate([o, extra_o])
        order = np.argsort(oo, kind="stable")
        return shapely.linestrings(pos[vv[order], :2], indices=oo[order])
    if shape_type == 3:
        from pgcad.geometry import face_corners

        verts, L, ring_face, _ring_no = face_corners(model, idx)
        p = pos[verts, :2]
        ring_id = np.repeat(np.arange(len(L)), L)
        starts = np.cumsum(L) - L
        # Close each ring.
        p = np.concatenate([p, p[starts]])
        rid = np.concatenate([ring_id, np.arange(len(L))])
        order = np.argsort(rid, kind="stable")
        rings = shapely.linearrings(p[order], indices=rid[order])
        polys = shapely.polygons(rings, indices=ring_face)
        # Vertical faces have no area in plan: use their outline instead.
        flat = np.abs(model.f_normal.view()[idx, 2]) < 1e-9
        if flat.any():
            polys[flat] = shapely.convex_hull(polys[flat].copy())
        return polys
    verts, owner = expand(model, np.full(n, shape_type, np.int8), idx, 0)
    pts = shapely.multipoints(pos[verts, :2], indices=owner)
    return shapely.convex_hull(pts)


def z_ranges(model: Model, shape_type: int, idx: NDArray[np.int64]) -> NDArray[np.float64]:
    """Minimum and maximum z of each shape: ``(n, 2) float64``.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     e = pgcad.Edge(pgcad.Vertex(0, 0, 1), pgcad.Vertex(1, 0, 4))
    >>> z_ranges(m, int(pgcad.ShapeType.EDGE), np.array([e.index]))
    array([[1., 4.]])
    """
    idx = np.asarray(idx, dtype=np.int64)
    pos = model.pos.view()
    if shape_type == 0:
        z = pos[idx, 2]
        return np.stack([z, z], axis=1)
    verts, owner = expand(model, np.full(len(idx), shape_type, np.int8), idx, 0)
    z = pos[verts, 2]
    lo = np.full(len(idx), np.inf)
    hi = np.full(len(idx), -np.inf)
    np.minimum.at(lo, owner, z)
    np.maximum.at(hi, owner, z)
    return np.stack([lo, hi], axis=1)


class SpatialIndex:
    """The index of one shape type of one model (chunks of shapely STRtrees).

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     vs = pgcad.ShapeList([pgcad.Vertex(x, 0) for x in range(10)])
    >>> index_of(m, pgcad.ShapeType.VERTEX).query_within(np.array([[2.0, 0, 0]]), 1.5)[1].tolist()
    [1, 2, 3]
    """

    def __init__(self, model: Model, shape_type: int) -> None:
        self.model = model
        self.shape_type = int(shape_type)
        self.chunks: list[tuple[int, int, shapely.STRtree, NDArray[np.object_], NDArray]] = []

    @property
    def size(self) -> int:
        """Number of shapes indexed so far (those added later are indexed at the next query)."""
        return self.chunks[-1][1] if self.chunks else 0

    def refresh(self) -> None:
        """Index the shapes added since the last query.

        Examples
        --------
        >>> import pgcad
        >>> with pgcad.Model() as m:
        ...     vs = pgcad.ShapeList([pgcad.Vertex(x, 0) for x in range(5)])
        >>> ix = index_of(m, pgcad.ShapeType.VERTEX)
        >>> ix.refresh(); ix.size
        5
        >>> with m:
        ...     v = pgcad.Vertex(9, 0)
        >>> ix.refresh(); ix.size
        6
        """
        n = self.model.count(self.shape_type)
        if n == self.size:
            return
        if len(self.chunks) >= _MAX_CHUNKS:
            self.chunks = []
        start = self.size
        idx = np.arange(start, n, dtype=np.int64)
        geoms = geometries(self.model, self.shape_type, idx)
        z = z_ranges(self.model, self.shape_type, idx)
        self.chunks.append((start, n, shapely.STRtree(geoms), geoms, z))

    def geometry(self, idx: NDArray[np.int64]) -> tuple[NDArray[np.object_], NDArray]:
        """Plan geometries and z ranges of indexed shapes.

        Parameters
        ----------
        idx : ndarray of int64, shape (n,)
            Shape indices.

        Returns
        -------
        geometries : ndarray of object, shape (n,)
        z : ndarray of float64, shape (n, 2)
            Minimum and maximum z.

        Examples
        --------
        >>> import pgcad
        >>> with pgcad.Model() as m:
        ...     vs = pgcad.ShapeList([pgcad.Vertex(x, 0) for x in range(5)])
        >>> g, z = index_of(m, pgcad.ShapeType.VERTEX).geometry(np.array([4]))
        >>> g[0].wkt, z.tolist()
        ('POINT (4 0)', [[0.0, 0.0]])
        """
        self.refresh()
        g = np.empty(len(idx), dtype=object)
        z = np.empty((len(idx), 2))
        for s, e, _t, geoms, zr in self.chunks:
            sel = (idx >= s) & (idx < e)
            g[sel] = geoms[idx[sel] - s]
            z[sel] = zr[idx[sel] - s]
        return g, z

    def query_within(
        self,
        targets: NDArray[np.object_] | NDArray[np.float64],
        distance: float,
        target_z: NDArray[np.float64] | None = None,
    ) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Pairs ``(target position, shape index)`` within ``distance`` of each target (in 3D).

        Parameters
        ----------
        targets : ndarray of object, shape (k,), or ndarray of float64, shape (k, 3)
            Shapely geometries (with ``target_z``), or points.
        distance : float
        target_z : ndarray of float64, shape (k, 2), optional
            Minimum and maximum z of each target geometry (default 0).

        Returns
        -------
        target : ndarray of int64, shape (p,)
            Position in ``targets``.
        index : ndarray of int64, shape (p,)
            Index of a shape within ``distance`` of it.

        Examples
        --------
        >>> import pgcad
        >>> with pgcad.Model() as m:
        ...     vs = pgcad.ShapeList([pgcad.Vertex(x, 0) for x in range(5)])
        >>> ix = index_of(m, pgcad.ShapeType.VERTEX)
        >>> t, i = ix.query_within(np.array([[0.0, 0, 0], [4, 0, 0]]), 1)
        >>> t.tolist(), i.tolist()
        ([0, 0, 1, 1], [0, 1, 3, 4])
        """
        self.refresh()
        if isinstance(targets, np.ndarray) and targets.dtype != object:
            pts = np.asarray(targets, dtype=float).reshape(-1, 3)
            target_z = np.stack([pts[:, 2], pts[:, 2]], axis=1)
            targets = shapely.points(pts[:, :2])
        if target_z is None:
            target_z = np.zeros((len(targets), 2))
        out_t, out_i = [], []
        for s, _e, tree, geoms, zr in self.chunks:
            ti, gi = tree.query(targets, predicate="dwithin", distance=distance)
            if len(ti):
                dxy = shapely.distance(targets[ti], geoms[gi])
                gap = np.maximum(
                    0, np.maximum(zr[gi, 0] - target_z[ti, 1], target_z[ti, 0] - zr[gi, 1])
                )
                ok = dxy**2 + gap**2 <= distance**2 * (1 + 1e-12)
                out_t.append(ti[ok])
                out_i.append(gi[ok] + s)
        if not out_t:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        t = np.concatenate(out_t)
        i = np.concatenate(out_i)
        order = np.lexsort((i, t))
        return t[order], i[order]


def index_of(model: Model, shape_type: ShapeType | int) -> SpatialIndex:
    """The model's (lazily built) spatial index of one shape type.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     vs = pgcad.ShapeList([pgcad.Vertex(x, 0) for x in range(5)])
    >>> ix = index_of(m, pgcad.ShapeType.VERTEX)
    >>> ix is index_of(m, pgcad.ShapeType.VERTEX), ix.shape_type
    (True, 0)
    """
    indexes: dict[int, SpatialIndex] = model.meta.setdefault("_spatial", {})
    t = int(shape_type)
    if t not in indexes:
        indexes[t] = SpatialIndex(model, t)
    return indexes[t]


def _target(model: Model, of: Any) -> tuple[NDArray[np.object_], NDArray[np.float64]]:
    """The plan geometry and z range of a shape handle (anything with ``shape_type`` and
    ``index``) or of a point ``(x, y[, z])``."""
    if hasattr(of, "shape_type") and hasattr(of, "index"):
        g, z = index_of(model, int(of.shape_type)).geometry(np.array([of.index]))
        return g, z
    p = np.asarray(of, dtype=float).reshape(-1)
    if p.shape[0] == 2:
        p = np.append(p, 0.0)
    return shapely.points(p[None, :2]), np.array([[p[2], p[2]]])


def neighbors_of(
    model: Model, shape_type: ShapeType | int, index: int, distance: float, of_type: int
) -> NDArray[np.int64]:
    """``(k,) int64`` indices of the shapes of type ``of_type`` within ``distance`` of shape
    ``(shape_type, index)``, the shape itself excluded.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     a, b, c = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(9, 0)
    >>> neighbors_of(m, 0, a.index, 2.0, 0).tolist() == [b.index]
    True
    """
    t, o = int(shape_type), int(of_type)
    g, z = index_of(model, t).geometry(np.array([index]))
    _, hits = index_of(model, o).query_within(g, float(distance), z)
    if o == t:
        hits = hits[hits != index]
    return np.asarray(hits, dtype=np.int64)


def _per_type(shapes: ShapeList):  # type: ignore[no-untyped-def]
    for t in np.unique(shapes.types):
        sel = np.flatnonzero(shapes.types == t)
        yield int(t), sel, shapes.indices[sel]


def within(shapes: ShapeList, distance: float, of: Any) -> NDArray[np.bool_]:
    """``(n,) bool``: which shapes lie within ``distance`` of a shape or point."""
    m = shapes.model
    g, z = _target(m, of)
    out = np.zeros(len(shapes), dtype=bool)
    for t, sel, idx in _per_type(shapes):
        _, hits = index_of(m, t).query_within(g, float(distance), z)
        out[sel] = np.isin(idx, hits)
    return out


def intersecting(shapes: ShapeList, other: Any) -> NDArray[np.bool_]:
    """``(n,) bool``: which shapes touch or overlap a shape (distance 0)."""
    return within(shapes, 0.0, other)


def containing(shapes: ShapeList, point: ArrayLike) -> NDArray[np.bool_]:
    """``(n,) bool``: which shapes contain a point in plan, within their z range."""
    m = shapes.model
    p = np.asarray(point, dtype=float).reshape(-1)
    z = p[2] if len(p) > 2 else 0.0
    pt = shapely.points(p[:2])
    out = np.zeros(len(shapes), dtype=bool)
    for t, sel, idx in _per_type(shapes):
        g, zr = index_of(m, t).geometry(idx)
        out[sel] = shapely.covers(g, pt) & (zr[:, 0] - 1e-9 <= z) & (z <= zr[:, 1] + 1e-9)
    return out


def nearest(shapes: ShapeList, point: ArrayLike, k: int = 1) -> NDArray[np.int64]:
    """Positions (into ``shapes``) of the ``k`` shapes nearest to a point, nearest first."""
    m = shapes.model
    p = np.asarray(point, dtype=float).reshape(-1)
    z = p[2] if len(p) > 2 else 0.0
    pt = shapely.points(p[:2])
    d = np.empty(len(shapes))
    for t, sel, idx in _per_type(shapes):
        g, zr = index_of(m, t).geometry(idx)
        gap = np.maximum(0, np.maximum(zr[:, 0] - z, z - zr[:, 1]))
        d[sel] = np.hypot(shapely.distance(g, pt), gap)
    return np.argsort(d, kind="stable")[:k]


def pairs_within(shapes: ShapeList, distance: float) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """All pairs ``(i, j)``, ``i < j``, of positions in ``shapes`` within ``distance``.

    Returns
    -------
    i, j : ndarray of int64, shape (p,)

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     vs = pgcad.ShapeList([pgcad.Vertex(x, 0) for x in range(5)])
    >>> i, j = pairs_within(vs, 1.0)
    >>> list(zip(i.tolist(), j.tolist()))
    [(0, 1), (1, 2), (2, 3), (3, 4)]
    """
    m = shapes.model
    if len(shapes) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    out_i, out_j = [], []
    for t, sel, idx in _per_type(shapes):
        g, z = index_of(m, t).geometry(idx)
        for t2, sel2, idx2 in _per_type(shapes):
            ti, hits = index_of(m, t2).query_within(g, float(distance), z)
            order = np.argsort(idx2)
            pos = np.searchsorted(idx2[order], hits)
            pos[pos >= len(idx2)] = 0
            ok = idx2[order][pos] == hits
            i, j = sel[ti[ok]], sel2[order][pos[ok]]
            keep = i < j
            out_i.append(i[keep])
            out_j.append(j[keep])
    i, j = np.concatenate(out_i), np.concatenate(out_j)
    key = np.unique(np.stack([i, j], 1), axis=0)
    return key[:, 0], key[:, 1]


def neighbor_counts(
    shapes: ShapeList, distance: float, shape_type: ShapeType | int | None = None
) -> NDArray[np.int64]:
    """Number of shapes of ``shape_type`` within ``distance`` of each shape: ``(n,) int64``.

    The shape itself is not counted; vectorized, one index query for all shapes.
    ``shape_type`` defaults to each shape's own type.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     vs = pgcad.ShapeList([pgcad.Vertex(x, 0) for x in range(5)])
    >>> neighbor_counts(vs, 1.0)
    array([1, 2, 2, 2, 1])
    """
    m = shapes.model
    out = np.zeros(len(shapes), dtype=np.int64)
    for t, sel, idx in _per_type(shapes):
        target_t = t if shape_type is None else int(shape_type)
        g, z = index_of(m, t).geometry(idx)
        ti, hits = index_of(m, target_t).query_within(g, float(distance), z)
        if target_t == t:
            keep = hits != idx[ti]
            ti = ti[keep]
        out[sel] = np.bincount(ti, minlength=len(sel))
    return out


def nearest_in_plan(
    geoms: NDArray[np.object_], points: ArrayLike, max_distance: float = np.inf
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """For each point, the nearest of some line or polygon geometries, in plan.

    Every boundary segment goes into one uniform grid of the Rust core
    (:func:`pgcad._core.nearest_segments`), so a query costs under a microsecond,
    where a GEOS nearest-neighbour query over whole polygons costs tens. A point inside a polygon
    is at distance 0 from it (its closest point is itself). Ties go to the geometry of
    the lowest segment.

    Parameters
    ----------
    geoms : (m,) object
        shapely geometries: (multi) line strings, (multi) polygons, points.
    points : (n, 2) float64
    max_distance : float, optional
        Geometries farther than this are not looked for.

    Returns
    -------
    index : (n,) int64
        Position in ``geoms`` of the nearest geometry, -1 when none lies within
        ``max_distance``.
    distance : (n,) float64
        Its distance (inf when none).
    closest : (n, 2) float64
        The closest point on it (NaN when none).

    Examples
    --------
    >>> road = shapely.LineString([(-50, -5), (50, -5)])
    >>> block = shapely.box(0, 0, 10, 10)
    >>> i, d, c = nearest_in_plan(np.array([road, block]), [[5, -2], [5, 5], [5, 200]], 100)
    >>> i.tolist(), d.tolist(), c[:2].tolist()
    ([1, 1, -1], [2.0, 0.0, inf], [[5.0, 0.0], [5.0, 5.0]])
    """
    from pgcad import _core

    pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    geoms = np.asarray(geoms, dtype=object)
    n = len(pts)
    # Segments of every boundary (lines as they are, polygon rings); points as
    # zero-length segments.
    area = shapely.get_dimensions(geoms) == 2
    lines = geoms.copy()
    if area.any():
        lines[area] = shapely.boundary(geoms[area])
    parts, part_geom = shapely.get_parts(lines, return_index=True)
    coords, cpart = shapely.get_coordinates(parts, return_index=True)
    single = np.bincount(cpart, minlength=len(parts)) == 1
    if single.any():  # points: a segment from the point to itself
        first = np.flatnonzero(np.r_[True, cpart[1:] != cpart[:-1]])
        dup = first[single[cpart[first]]]
        coords = np.insert(coords, dup, coords[dup], axis=0)
        cpart = np.insert(cpart, dup, cpart[dup])
    same = cpart[1:] == cpart[:-1]
    seg_geom = part_geom[cpart[:-1][same]]
    a = np.ascontiguousarray(coords[:-1][same]).reshape(-1)
    b = np.ascontiguousarray(coords[1:][same]).reshape(-1)
    seg, dist, closest = _core.nearest_segments(a, b, pts.reshape(-1), float(max_distance))
    index = np.where(seg >= 0, seg_geom[np.maximum(seg, 0)] if len(seg_geom) else -1, -1)
    closest = closest.reshape(n, 2)
    # Points inside a polygon: distance 0 to it (the nearest boundary may belong to
    # another polygon, so every polygon whose envelope holds the point is tested).
    if area.any() and n:
        poly_pos = np.flatnonzero(area & ~shapely.is_empty(geoms))
        polys = geoms[poly_pos]
        fin = np.flatnonzero(np.isfinite(pts).all(axis=1))
        qi, gi = box_pairs(np.hstack([pts[fin], pts[fin]]), shapely.bounds(polys))  # envelopes
        qi = fin[qi]
        shapely.prepare(polys)  # then a prepared point-in-polygon test per candidate
        inside = shapely.intersects_xy(polys[gi], pts[qi, 0], pts[qi, 1])
        _inside_is_nearest(qi[inside], poly_pos[gi[inside]], pts, index, dist, closest)
    return index.astype(np.int64), dist, closest


def _inside_is_nearest(
    qi: NDArray[np.int64],
    gi: NDArray[np.int64],
    pts: NDArray[np.float64],
    index: NDArray[np.int64],
    dist: NDArray[np.float64],
    closest: NDArray[np.float64],
) -> None:
    """Points ``qi`` lying inside polygons ``gi`` (pairs): each such point's nearest is
    the lowest of its polygons, at distance 0 and at the point itself (in place)."""
    if not len(qi):
        return
    order = np.lexsort((gi, qi))
    qi, gi = qi[order], gi[order]
    first = np.r_[True, qi[1:] != qi[:-1]]
    qi, gi = qi[first], gi[first]
    index[qi] = gi
    dist[qi] = 0.0
    closest[qi] = pts[qi]


def _corner_boxes(
    xy: NDArray[np.float64], owner: NDArray[np.int64], k: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(k, 2)`` lower and upper corners of the boxes of the points ``xy`` of each owner
    (``inf`` / ``-inf`` for an owner without points): one ``reduceat`` over the runs when
    every owner holds a run of consecutive points, in order (the corners of
    :func:`~pgcad.geometry.face_corners`), else ``ufunc.at``."""
    counts = np.bincount(owner, minlength=k)
    if len(owner) and (counts > 0).all() and (owner[1:] >= owner[:-1]).all():
        start = np.cumsum(counts) - counts
        return np.minimum.reduceat(xy, start, axis=0), np.maximum.reduceat(xy, start, axis=0)
    lo = np.full((k, 2), np.inf)
    hi = np.full((k, 2), -np.inf)
    np.minimum.at(lo, owner, xy)
    np.maximum.at(hi, owner, xy)
    return lo, hi


def nearest_face_in_plan(
    model: Model, faces: NDArray[np.int64], points: ArrayLike, max_distance: float = np.inf
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """:func:`nearest_in_plan` of the plan polygons of faces (``geometries(model, FACE,
    faces)``), with the same answers, from the model's rings directly: the segments of
    every ring in order (outer ring first, each closed), no polygon made but those that
    may hold a point.

    Parameters
    ----------
    model : Model
    faces : (m,) int64
        Faces that are not vertical (a vertical face's plan outline is its hull: use
        :func:`nearest_in_plan`).
    points : (n, 2) float64
    max_distance : float, optional

    Returns
    -------
    index, distance, closest
        As :func:`nearest_in_plan` (``index`` into ``faces``).

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> fs = faces_from_polygons([shapely.box(0, 0, 10, 10), shapely.box(20, 0, 30, 10)])
    >>> i, d, c = nearest_face_in_plan(fs.model, fs.indices, [[5, 5], [16, 5], [25, 200]], 100)
    >>> i.tolist(), d.tolist(), c[1].tolist()
    ([0, 1, -1], [0.0, 4.0, inf], [20.0, 5.0])
    """
    from pgcad import _core
    from pgcad.geometry import face_corners

    pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    faces = np.asarray(faces, dtype=np.int64)
    n = len(pts)
    verts, L, ring_face, _ring_no = face_corners(model, faces)
    # (np.take: a row gather several times faster than fancy indexing)
    xy = np.ascontiguousarray(np.take(model.pos.view(), verts, axis=0)[:, :2])
    # ring r: corners start[r] .. start[r] + L[r] - 1, then back to the first
    start = np.cumsum(L) - L
    nxt = np.arange(1, len(xy) + 1)
    nxt[start + L - 1] = start
    seg_face = np.repeat(ring_face, L)
    a = xy.reshape(-1)
    b = np.take(xy, nxt, axis=0).reshape(-1)
    seg, dist, closest = _core.nearest_segments(a, b, pts.reshape(-1), float(max_distance))
    index = np.where(seg >= 0, seg_face[np.maximum(seg, 0)] if len(seg_face) else -1, -1)
    closest = closest.reshape(n, 2)
    if n and len(faces):
        # points inside a face: distance 0 to it (see nearest_in_plan); the envelopes are
        # the corners' boxes, the polygons made only for the faces a point's box meets
        lo, hi = _corner_boxes(xy, seg_face, len(faces))  # (seg_face: each corner's face)
        fin = np.flatnonzero(np.isfinite(pts).all(axis=1))
        qi, gi = box_pairs(np.hstack([pts[fin], pts[fin]]), np.hstack([lo, hi]))
        qi = fin[qi]
        if len(qi):
            # GEOS's ray-crossing test on the rings themselves; GEOS asked only where
            # double precision cannot tell (its double-double cases)
            ring_off = np.concatenate([[0], np.cumsum(L)])
            face_off = np.searchsorted(ring_face, np.arange(len(faces) + 1))
            flag = _core.points_in_faces(
                pts.reshape(-1), qi, gi, np.ascontiguousarray(xy).reshape(-1), ring_off, face_off
            )
            inside = flag > 0
            unsure = np.flatnonzero(flag < 0)
            if len(unsure):
                ug, gpos = np.unique(gi[unsure], return_inverse=True)
                polys = geometries(model, int(ShapeType.FACE), faces[ug])
                shapely.prepare(polys)
                q = qi[unsure]
                inside[unsure] = shapely.intersects_xy(
                    polys[gpos.reshape(-1)], pts[q, 0], pts[q, 1]
                )
            qi, gi = qi[inside], gi[inside]
        _inside_is_nearest(qi, gi, pts, index, dist, closest)
    return index.astype(np.int64), dist, closest


def box_pairs(query: ArrayLike, tree: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Every pair of intersecting axis-aligned boxes between two sets, in plan.

    The pairs a shapely ``STRtree`` of geometries with these envelopes would give for a
    query by geometries with the ``query`` envelopes (boundaries included: touching and
    zero-width boxes count), without making any geometry: a uniform grid of the Rust
    core (:func:`pgcad._core.box_pairs`).

    Parameters
    ----------
    query : (m, 4) float64
        ``xmin, ymin, xmax, ymax`` per box.
    tree : (n, 4) float64
        The same for the other set.

    Returns
    -------
    i, j : (p,) int64
        The query box and the tree box of each pair, sorted by ``i``, then ``j``.

    Raises
    ------
    ValueError
        If a value is not finite, or a box has its minimum above its maximum.

    Examples
    --------
    >>> i, j = box_pairs([[0, 0, 1, 1], [5, 5, 6, 6]], [[1, 1, 2, 2], [0.5, 0, 0.5, 3]])
    >>> i.tolist(), j.tolist()
    ([0, 0], [0, 1])
    """
    from pgcad import _core

    q = np.ascontiguousarray(np.asarray(query, dtype=np.float64).reshape(-1, 4))
    t = np.ascontiguousarray(np.asarray(tree, dtype=np.float64).reshape(-1, 4))
    if len(t) > _SWAP_RATIO * len(q):
        # a few boxes against very many: the grid of the few, the many queried, then the
        # pairs back in the order (i, j) (the same pairs either way)
        j, i = _core.box_pairs(t.reshape(-1), q.reshape(-1))
        order = np.lexsort((j, i))
        return i[order], j[order]
    return _core.box_pairs(q.reshape(-1), t.reshape(-1))
