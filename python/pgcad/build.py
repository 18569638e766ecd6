"""Bulk builders: many faces from flat arrays or shapely polygons in one call.

These are the fast path for importers and generators; they build exactly the same
topology as the one-by-one constructors (``Vertex``, ``Wire``, ``Face``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from pgcad._arrays import csr_gather, offsets_from_lengths
from pgcad.errors import GeometryError
from pgcad.geometry import cross, polygon_geometry, ring_next, wire_geometry
from pgcad.model import Model, current_model
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType
from pgcad.validation import AREA_REL, PLANAR_REL
from pgcad.validation_batch import validate_rings

__all__ = [
    "BuildReport",
    "RingChecks",
    "faces_from_polygons",
    "faces_from_rings",
    "faces_from_xy_rings",
    "polygon_rings",
    "ring_checks",
    "store_soup",
]


@dataclass
class RingChecks:
    """Geometry and validity of flat ring corners (see :func:`ring_checks`).

    Attributes
    ----------
    vector_areas : (r, 3) float64
        Vector area of every ring (its normal times its area).
    normals : (k, 3) float64
        Unit normal of every face's outer ring (zero where degenerate).
    area_ok : (k,) bool
        Whether the outer ring has a non-zero area.
    corner_ring, corner_face : (c,) int64
        Ring and face of every corner.
    deviation, tolerance : (c,) float64
        Distance of every corner from its face's outer-ring plane, and the allowed one.

    Examples
    --------
    >>> pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.5],  # face 0: a bent quad
    ...                 [0, 0, 0], [1, 0, 0], [2, 0, 0]], float)     # face 1: collinear
    >>> rc = ring_checks(pts, [4, 3], [1, 1])
    >>> rc.area_ok.tolist(), bool((rc.deviation > rc.tolerance)[:4].any())
    ([True, False], True)
    >>> rc.vector_areas.shape, rc.corner_face.tolist()  # (r, 3), (c,)
    ((2, 3), [0, 0, 0, 0, 1, 1, 1])
    """

    vector_areas: NDArray[np.float64]
    normals: NDArray[np.float64]
    area_ok: NDArray[np.bool_]
    corner_ring: NDArray[np.int64]
    corner_face: NDArray[np.int64]
    deviation: NDArray[np.float64]
    tolerance: NDArray[np.float64]

    @property
    def planar_ok(self) -> NDArray[np.bool_]:
        """``(k,) bool`` whether every corner of a face lies on its plane."""
        off = self.corner_face[self.deviation > self.tolerance]
        return np.bincount(off, minlength=len(self.normals)) == 0


def ring_checks(
    positions: ArrayLike,
    ring_lengths: ArrayLike,
    rings_per_face: ArrayLike,
    *,
    area_margin: float = 1.0,
    planar_margin: float = 1.0,
) -> RingChecks:
    """The checks :func:`faces_from_rings` applies, as arrays (for callers that skip bad
    faces instead of failing): zero-area outer rings and non-planar corners.

    ``area_margin`` and ``planar_margin`` > 1 make the tests stricter by that factor (a
    margin over the builder's own thresholds).

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.5]], float)
    >>> c = ring_checks(sq, [4], [1])
    >>> c.area_ok.tolist(), c.planar_ok.tolist()
    ([True], [False])
    """
    pos = np.ascontiguousarray(positions, dtype=np.float64).reshape(-1, 3)
    L = np.asarray(ring_lengths, dtype=np.int64)
    rpf = np.asarray(rings_per_face, dtype=np.int64)
    k, R = len(rpf), len(L)
    ring_face = np.repeat(np.arange(k), rpf)
    ring_start = offsets_from_lengths(L)[:-1]
    cring = np.repeat(np.arange(R), L)
    nxt = ring_next(L)
    anchor = pos[ring_start][cring]
    cr = cross(pos - anchor, pos[nxt] - anchor)
    va = np.stack([np.bincount(cring, cr[:, i], R) for i in range(3)], 1) / 2
    first = offsets_from_lengths(rpf)[:-1]
    n_outer = va[first]
    norm = np.linalg.norm(n_outer, axis=1)
    # thresholds relative to each face's own outer ring (pgcad.validation), never the batch
    outer_c = np.isin(cring, first)
    size = np.zeros(k)
    if outer_c.any():
        po, fo = pos[outer_c], ring_face[cring[outer_c]]
        lo = np.full((k, 3), np.inf)
        hi = np.full((k, 3), -np.inf)
        np.minimum.at(lo, fo, po)
        np.maximum.at(hi, fo, po)
        size = np.where(np.isfinite(hi - lo), hi - lo, 0.0).max(axis=1)
    area_ok = norm > AREA_REL * area_margin * size * size
    nrm = n_outer / np.where(norm > 0, norm, 1.0)[:, None]
    face_c = ring_face[cring]
    dev = np.abs(np.einsum("ij,ij->i", pos - pos[ring_start[first]][face_c], nrm[face_c]))
    tol = PLANAR_REL / planar_margin * np.maximum(size, 1.0)[face_c]
    return RingChecks(va, nrm, area_ok, cring, face_c, dev, tol)


@dataclass
class BuildReport:
    """What a bulk builder repaired and skipped (pass one as ``report=`` to fill it).

    Attributes
    ----------
    built : (k',) int64
        Input index of each face built, in order.
    skipped : dict of int to str
        Input faces not built (``on_invalid="skip"``), with the reason.
    repaired : dict of int to int
        Input faces whose rings lost corners (duplicates and spikes), with the count.
    corner_source : (c',) int64
        Input corner of each stored corner (ring by ring, before holes are reversed).

    Examples
    --------
    >>> rep = BuildReport()
    >>> sq = [[0, 0, 0], [1, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> bad = [[0, 0, 0], [1, 1, 0], [2, 2, 0]]
    >>> fs = faces_from_rings(sq + bad, [5, 3], [1, 1], on_invalid="skip", report=rep)
    >>> len(fs), rep.built.tolist(), rep.repaired, list(rep.skipped)
    (1, [0], {0: 1}, [1])
    """

    built: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    skipped: dict[int, str] = field(default_factory=dict)
    repaired: dict[int, int] = field(default_factory=dict)
    corner_source: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))


def faces_from_rings(
    positions: ArrayLike,
    ring_lengths: ArrayLike,
    rings_per_face: ArrayLike,
    *,
    model: Model | None = None,
    labels: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
    on_invalid: Literal["raise", "skip"] = "raise",
    report: BuildReport | None = None,
    precision: ArrayLike | None = None,
    valid: ArrayLike | None = None,
) -> ShapeList:
    """Build faces from flat ring corners.

    Every face goes through :func:`pgcad.validation.validate_rings` (the validation
    ``Face`` applies too): duplicate corners and spikes are removed (counted in
    ``report.repaired``); a face that is still not a valid planar polygon is refused.

    Parameters
    ----------
    positions : (c, 3) float64
        Corners of every ring, ring after ring (no repeated closing point).
    ring_lengths : (r,) int
        Corners per ring (>= 3).
    rings_per_face : (k,) int
        Rings per face; the first ring of a face is its outer ring, the others holes.
    model : Model, optional
        Target model (the current one by default).
    labels : mapping or sequence of mappings, optional
        One label for all faces, or one per input face.
    on_invalid : {"raise", "skip"}
        ``"raise"`` (strict, the default): the first invalid face raises, naming its
        index, and nothing is built. ``"skip"``: invalid faces cost only themselves; they
        are left out and listed in ``report.skipped``.
    report : BuildReport, optional
        Filled with what was built, repaired and skipped.
    precision : (k,) float64, optional
        How far each face's corners may be off their true position (readers of rounded
        data: float32 glTF, OBJ text); the planarity and duplicate tolerances then cover
        it (see :func:`pgcad.validation_batch.validate_rings`). Default: exact input.
    valid : (k,) bool, optional
        Faces whose rings, as given, the caller found to be a valid shapely polygon in
        x, y: the GEOS tests they pass are not run again (same verdicts; see
        :func:`pgcad.validation_batch.validate_rings`).

    Returns
    -------
    ShapeList
        The new faces, in input order (the skipped ones left out). Holes are re-oriented
        against the outer ring.

    Raises
    ------
    GeometryError
        Inconsistent array lengths; with ``on_invalid="raise"``, the first invalid face
        (non-finite corners, rings of fewer than 3 corners, zero area, not planar,
        self-intersecting, hole outside its outer ring).

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]], float)
    >>> hole = np.array([[0.5, 0.5, 0], [1.5, 0.5, 0], [1.5, 1.5, 0], [0.5, 1.5, 0]], float)
    >>> fs = faces_from_rings(np.vstack([sq, hole, sq + 5]), [4, 4, 4], [2, 1])
    >>> fs.areas.tolist()
    [3.0, 4.0]
    """
    if on_invalid not in ("raise", "skip"):
        raise ValueError(f"on_invalid must be 'raise' or 'skip', not {on_invalid!r}")
    m = model or current_model()
    k_in = len(np.asarray(rings_per_face).reshape(-1))
    v = validate_rings(positions, ring_lengths, rings_per_face, precision=precision, valid=valid)
    if v.reasons and on_invalid == "raise":
        f, why = next(iter(v.reasons.items()))
        raise GeometryError(f"face {f}: {why}")
    if report is not None:
        report.built = v.face_source
        report.skipped = dict(v.reasons)
        fixed = v.face_source[v.removed[v.face_source] > 0]
        report.repaired = {int(i): int(v.removed[i]) for i in fixed}
        report.corner_source = v.corner_source
    if labels is not None and not isinstance(labels, Mapping):
        if len(labels) != k_in:
            raise ValueError(f"{len(labels)} labels for {k_in} faces")
        labels = [labels[i] for i in v.face_source.tolist()]
    pos, L, rpf = v.positions, v.ring_lengths, v.rings_per_face
    k, R, C = len(rpf), len(L), len(pos)
    ring_start = offsets_from_lengths(L)[:-1]
    cring = np.repeat(np.arange(R), L)
    flip = v.hole_flip  # holes run against the outer ring
    if flip.any():
        fc = flip[cring]
        j = np.arange(C) - ring_start[cring]
        order = np.where(fc, ring_start[cring] + (L[cring] - j) % L[cring], np.arange(C))
        pos = pos[order]
    with m.transaction():
        f0 = store_soup(m, pos, L, rpf)[3]
        faces = ShapeList.of_type_range(m, int(ShapeType.FACE), f0, f0 + k)
        if labels is not None and k:
            if isinstance(labels, Mapping):
                faces.add_label(labels)
            else:
                m.labels.add_rows(int(ShapeType.FACE), faces.indices, list(labels))
    return faces


def store_soup(
    model: Model,
    points: NDArray[np.float64],
    ring_lengths: NDArray[np.int64],
    rings_per_face: NDArray[np.int64],
    corners: NDArray[np.int64] | None = None,
    geometry: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]] | None = None,
    edges: tuple[NDArray[np.int64], NDArray[np.int64]] | None = None,
    copies: int = 1,
    first_vertex: int | None = None,
) -> tuple[int, int, int, int]:
    """Store a polygon soup as vertices, edges, wires and faces, in bulk: the one
    soup-to-topology step of the builders (:func:`faces_from_rings`, the mesh readers
    through it), the roofs and the grammar's pieces. Nothing is validated here: callers
    pass soups they validated or built valid (holes running against their outer ring).

    Parameters
    ----------
    model : Model
        Where the shapes are stored.
    points : (p, 3) float64
        Without ``corners``: the corners themselves, ring after ring (each corner its own
        vertex, each ring its own edges). With ``corners``: shared points.
    ring_lengths : (r,) int64
        Corners per ring (>= 3).
    rings_per_face : (k,) int64
        Rings per face, the outer ring first.
    corners : (c,) int64, optional
        The point of each corner: faces then share vertices and, where two rings run
        along the same pair of points, edges (distinct edges from the Rust core).
    geometry : tuple of (k, 3), (k,), (k, 3) float64, optional
        The faces' unit normals, areas and centroids, when the caller has them;
        otherwise computed from the stored wires.
    edges : tuple of (e, 2) and (c,) int64, optional
        With ``corners``: the distinct edges as point pairs and the edge of each corner
        (from corner ``i`` to the next of its ring), when the caller has them
        (``pgcad._core.ring_edges`` computes them otherwise).
    copies : int
        With ``corners``: the soup is ``copies`` copies of one pattern, copy after copy:
        ``points`` holds every copy's points (``copies * p``, the same number each),
        ``ring_lengths``, ``rings_per_face``, ``corners`` and ``edges`` describe one
        copy (numbered in its own points) and ``geometry`` every face of every copy. The
        topology is written without tiling the pattern.
    first_vertex : int, optional
        The points are stored already, as the model's vertices from this one on (e.g.
        written in place into ``model.pos.append_room``); ``points`` are those rows.

    Returns
    -------
    v0, e0, w0, f0 : int
        The first new vertex, edge, wire and face (each kind stored contiguously, faces
        in input order).

    Examples
    --------
    >>> import pgcad
    >>> pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]], float)
    >>> with pgcad.Model() as m:  # two squares sharing the edge 1-2
    ...     v0, e0, w0, f0 = store_soup(m, pts, np.array([4, 4]), np.array([1, 1]),
    ...                                 corners=np.array([0, 1, 2, 3, 1, 4, 5, 2]))
    >>> len(m.pos), len(m.ev), m.f_area.view().tolist()
    (6, 7, [1.0, 1.0])
    >>> with pgcad.Model() as m:  # two copies of a triangle, the second moved up
    ...     tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    ...     _ = store_soup(m, np.vstack([tri, tri + [0, 0, 1]]), np.array([3]), np.array([1]),
    ...                    corners=np.array([0, 1, 2]), copies=2)
    >>> len(m.ev), m.wire_vertices(1), m.f_area.view().tolist()
    (6, [3, 4, 5], [0.5, 0.5])
    """
    from pgcad import _core

    L = np.asarray(ring_lengths, dtype=np.int64)
    rpf = np.asarray(rings_per_face, dtype=np.int64)
    R = len(L)
    if first_vertex is None:
        v0 = model.add_vertices(np.ascontiguousarray(points, dtype=np.float64))
    else:
        v0 = first_vertex
    if copies != 1:
        if corners is None:
            raise ValueError("store_soup: copies of a pattern need its corners")
        corners = np.ascontiguousarray(corners, dtype=np.int64)
        nv = len(points) // copies
        if edges is None:
            edges = _core.ring_edges(corners, offsets_from_lengths(L).astype(np.int64), nv)[:2]
        ep = np.asarray(edges[0]).reshape(-1, 2)
        e0 = model.add_edges(ep, vertex_offset=v0, copies=copies, vertex_step=nv)
        w0 = model.add_wires(L, corners, L, edges[1], True, vertex_offset=v0, edge_offset=e0,
                             copies=copies, vertex_step=nv, edge_step=len(ep))  # fmt: skip
        if geometry is None:
            geometry = wire_geometry(model, np.tile(rpf, copies), w0 + np.arange(R * copies))
        nrm, area, cen = geometry
        f0 = model.add_faces(rpf, w0 + np.arange(R), normals=nrm, areas=area, centroids=cen,
                             copies=copies, wire_step=R)  # fmt: skip
        return v0, e0, w0, f0
    if corners is None:
        C = int(L.sum())
        own = np.arange(C)
        e0 = model.add_edges(np.stack([own, ring_next(L)], 1), vertex_offset=v0)
        w0 = model.add_wires(L, own, L, own, True, vertex_offset=v0, edge_offset=e0)
    else:
        corners = np.ascontiguousarray(corners, dtype=np.int64)
        if edges is None:
            ring_off = offsets_from_lengths(L).astype(np.int64)
            ep, cedge, _ec = _core.ring_edges(corners, ring_off, len(points))
        else:
            ep, cedge = edges
        e0 = model.add_edges(np.asarray(ep).reshape(-1, 2), vertex_offset=v0)
        w0 = model.add_wires(L, corners, L, cedge, True, vertex_offset=v0, edge_offset=e0)
    wires = w0 + np.arange(R)
    if geometry is None and corners is None:  # the soup's own corners: no gather
        geometry = polygon_geometry(
            points, np.arange(len(points)), L, np.repeat(np.arange(len(rpf)), rpf), len(rpf)
        )
    elif geometry is None:
        geometry = wire_geometry(model, rpf, wires)
    nrm, area, cen = geometry
    f0 = model.add_faces(rpf, wires, normals=nrm, areas=area, centroids=cen)
    return v0, e0, w0, f0


def faces_from_polygons(
    polygons: Sequence[shapely.Polygon] | NDArray[np.object_],
    z: float | ArrayLike = 0.0,
    *,
    model: Model | None = None,
    labels: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
    validate: bool = True,
    on_invalid: Literal["raise", "skip"] = "raise",
    report: BuildReport | None = None,
    valid: ArrayLike | None = None,
) -> ShapeList:
    """Build horizontal faces (normal +z) from shapely polygons.

    The polygons' rings go through the same validation as :func:`faces_from_rings`
    (which this calls): duplicates and spikes are removed, anything else invalid refused.

    Parameters
    ----------
    polygons : sequence of shapely.Polygon
        Polygons (holes become face holes). Closing points are dropped.
    z : float or (k,) float
        Elevation of each face.
    model : Model, optional
        Target model.
    labels : mapping or sequence of mappings, optional
        One label for all faces, or one per polygon.
    validate : bool
        Kept for compatibility: the shared validation always runs.
    on_invalid : {"raise", "skip"}
        As in :func:`faces_from_rings`; empty geometries and non-polygons are invalid too.
    report : BuildReport, optional
        Filled with what was built, repaired and skipped (indices into ``polygons``).
    valid : (k,) bool, optional
        Polygons the caller found valid (``shapely.is_valid`` true for exactly these
        polygons, e.g. while repairing its input): the GEOS tests of their rings, which
        they pass, are not run again. The verdicts are the same.

    Raises
    ------
    GeometryError
        With ``on_invalid="raise"``: the first polygon that is empty, not a Polygon or
        not a valid face (naming it and why).

    Examples
    --------
    >>> fs = faces_from_polygons([shapely.box(0, 0, 4, 2), shapely.box(0, 0, 1, 1).buffer(0)])
    >>> fs.areas.tolist(), fs.normals[:, 2].tolist()
    ([8.0, 1.0], [1.0, 1.0])
    """
    del validate
    polys = np.asarray(polygons, dtype=object).reshape(-1)
    k = len(polys)
    m = model or current_model()
    if k == 0:
        return ShapeList.from_arrays(m, np.zeros(0, np.int8), np.zeros(0, np.int64))
    not_geom = ~shapely.is_geometry(polys)
    polys = polys.copy()
    polys[not_geom] = None
    bad = not_geom | shapely.is_empty(polys) | (shapely.get_type_id(polys) != 3)
    pre = {int(i): "it is empty or not a Polygon" for i in np.flatnonzero(bad)}
    good = np.flatnonzero(~bad)
    gp = polys[good]
    coords, counts, ring_idx = polygon_rings(gp)
    flip = _ring_flips(coords, counts, ring_idx, gp)
    coords = _open_rings(coords, counts, flip)
    L = counts - 1
    rpf = np.bincount(ring_idx, minlength=len(good))
    zc = np.broadcast_to(np.asarray(z, dtype=float), (k,))[good][np.repeat(ring_idx, L)]
    pos = np.column_stack([coords, zc])
    if labels is not None and not isinstance(labels, Mapping):
        if len(labels) != k:
            raise ValueError(f"{len(labels)} labels for {k} polygons")
        labels = [labels[i] for i in good.tolist()]
    if pre and on_invalid == "raise":  # name the first invalid polygon, of either kind
        found = {int(good[f]): r for f, r in validate_rings(pos, L, rpf).reasons.items()}
        i = min([*pre, *found])
        why = pre.get(i) or found[i]
        raise GeometryError(f"polygon {i} is not a valid Polygon: {why}")
    ok_in = None
    if valid is not None:
        ok_in = np.asarray(valid, dtype=bool).reshape(-1)
        if len(ok_in) != k:
            raise ValueError(f"{len(ok_in)} validity flags for {k} polygons")
        ok_in = ok_in[good]
    inner = BuildReport()
    try:
        faces = faces_from_rings(
            pos, L, rpf, model=m, labels=labels, on_invalid=on_invalid, report=inner,
            valid=ok_in,
        )  # fmt: skip
    except GeometryError as e:
        raise _polygon_error(e, good) from None
    if report is not None:
        report.built = good[inner.built]
        report.skipped = dict(
            sorted({**pre, **{int(good[i]): r for i, r in inner.skipped.items()}}.items())
        )
        report.repaired = {int(good[i]): n for i, n in inner.repaired.items()}
        report.corner_source = inner.corner_source
    return faces


def faces_from_xy_rings(
    coords: ArrayLike,
    counts: ArrayLike,
    ring_face: ArrayLike,
    n: int,
    *,
    model: Model | None = None,
    valid: ArrayLike | None = None,
) -> ShapeList:
    """Build horizontal faces (z = 0, normal +z) from closed x, y rings, as
    :func:`faces_from_polygons` builds them from the polygons with these rings (the same
    faces, coordinate for coordinate, and the same refusals), without shapely polygons.

    Parameters
    ----------
    coords : (c, 2) float64
        The points of every ring, ring after ring, each ring closed (its first point
        repeated last), as ``shapely.get_coordinates`` gives a polygon's rings.
    counts : (r,) int64
        Points per ring (closing point included).
    ring_face : (r,) int64
        The face of each ring, ascending (its first ring is the outer ring); every face
        ``0..n-1`` has one at least.
    n : int
        Number of faces.
    model : Model, optional
        Target model.
    valid : (n,) bool, optional
        As in :func:`faces_from_polygons`.

    Returns
    -------
    ShapeList
        The faces, in order.

    Raises
    ------
    GeometryError
        The first invalid face, as :func:`faces_from_polygons` names it.

    Examples
    --------
    >>> sq = [[0, 0], [0, 2], [2, 2], [2, 0], [0, 0]]  # clockwise: turned
    >>> fs = faces_from_xy_rings(np.array(sq, float), [5], [0], 1, model=Model())
    >>> fs.areas.tolist(), fs.normals[:, 2].tolist()
    ([4.0], [1.0])
    """
    m = model or current_model()
    xy = np.ascontiguousarray(coords, dtype=np.float64).reshape(-1, 2)
    cnt = np.asarray(counts, dtype=np.int64).reshape(-1)
    rf = np.asarray(ring_face, dtype=np.int64).reshape(-1)
    if n == 0:
        return ShapeList.from_arrays(m, np.zeros(0, np.int8), np.zeros(0, np.int64))
    flip = _ring_flips(xy, cnt, rf)
    L = cnt - 1
    if (cnt >= 1).all():  # (the rings opened and lifted to z = 0 in one pass)
        from pgcad import _core

        off = offsets_from_lengths(cnt).astype(np.int64)
        pos = _core.open_rings_xyz(xy.reshape(-1), off, flip.astype(np.int64)).reshape(-1, 3)
    else:
        xy = _open_rings(xy, cnt, flip)
        pos = np.column_stack([xy, np.zeros(len(xy))])
    rpf = np.bincount(rf, minlength=n)
    ok_in = None if valid is None else np.asarray(valid, dtype=bool).reshape(-1)
    try:
        return faces_from_rings(pos, L, rpf, model=m, valid=ok_in)
    except GeometryError as e:
        raise _polygon_error(e) from None


def _polygon_error(e: GeometryError, good: NDArray[np.int64] | None = None) -> GeometryError:
    """:func:`faces_from_rings`' error ``face F: WHY`` as the polygon builders name it,
    ``polygon P is not a valid Polygon: WHY`` (``P`` = ``good[F]``, or ``F``)."""
    head, why = str(e).split(": ", 1)
    f = int(head.split()[-1])
    p = f if good is None else int(good[f])
    return GeometryError(f"polygon {p} is not a valid Polygon: {why}")


def polygon_rings(
    gp: NDArray[np.object_],
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """The x, y coordinates ``(c, 2)`` of polygons ``gp`` ring after ring (closing points
    included, as ``shapely.get_coordinates(shapely.get_rings(gp))``), the points per ring
    ``(r,)`` and the polygon of each ring ``(r,)``, without a shapely object per ring
    (only the rings of polygons with holes are taken out).

    Parameters
    ----------
    gp : (k,) shapely.Polygon
        Non-empty polygons.

    Returns
    -------
    coords : (c, 2) float64
    counts : (r,) int64
    ring_idx : (r,) int64

    Examples
    --------
    >>> xy, n, idx = polygon_rings(np.array([shapely.box(0, 0, 1, 1)]))
    >>> xy.shape, n.tolist(), idx.tolist()
    ((5, 2), [5], [0])
    """
    coords = shapely.get_coordinates(gp)
    n_rings = shapely.get_num_interior_rings(gp) + 1
    ring_idx = np.repeat(np.arange(len(gp)), n_rings)
    counts = np.repeat(shapely.get_num_coordinates(gp), n_rings)  # right for 1 ring
    holed = np.flatnonzero(n_rings > 1)
    if len(holed):
        of_holed = np.repeat(n_rings > 1, n_rings)
        counts[of_holed] = shapely.get_num_coordinates(shapely.get_rings(gp[holed]))
    return coords, counts.astype(np.int64), ring_idx


def _rings_ccw(
    gp: NDArray[np.object_] | None, coords: NDArray[np.float64], counts: NDArray[np.int64],
    ring_idx: NDArray[np.int64],
) -> NDArray[np.bool_]:  # fmt: skip
    """``shapely.is_ccw`` of every ring of polygons ``gp`` (see :func:`_polygon_rings`):
    from the Rust core (:func:`pgcad._core.ring_ccw`, GEOS's test where its sign is
    certain), the rings it leaves asked of GEOS."""
    from pgcad import _core

    off = offsets_from_lengths(counts).astype(np.int64)
    ccw = _core.ring_ccw(np.ascontiguousarray(coords, dtype=np.float64).reshape(-1), off)
    unsure = ccw < 0
    if unsure.any() and gp is None:  # the rings themselves, as GEOS's rings
        at = np.flatnonzero(unsure)
        pts, which = csr_gather(off, coords, at)
        ccw[at] = shapely.is_ccw(shapely.linearrings(pts, indices=which))
    elif unsure.any():
        assert gp is not None
        polys = np.unique(ring_idx[unsure])
        ccw[np.isin(ring_idx, polys)] = shapely.is_ccw(shapely.get_rings(gp[polys]))
    return ccw.astype(bool)


def _ring_flips(
    coords: NDArray[np.float64], counts: NDArray[np.int64], ring_idx: NDArray[np.int64],
    gp: NDArray[np.object_] | None = None,
) -> NDArray[np.bool_]:  # fmt: skip
    """Whether each closed ring is to be read backwards to be oriented as
    shapely.orient_polygons orients it (the outer ring counter-clockwise, holes
    clockwise, by GEOS's Orientation::isCCW), without copying every polygon."""
    outer = np.r_[True, ring_idx[1:] != ring_idx[:-1]] if len(ring_idx) else np.zeros(0, bool)
    return _rings_ccw(gp, coords, counts, ring_idx) != outer


def _open_rings(
    coords: NDArray[np.float64], counts: NDArray[np.int64], flip: NDArray[np.bool_]
) -> NDArray[np.float64]:
    """In one gather: each closed ring's corners without its closing point, backwards
    when flipped."""
    L = counts - 1
    start = np.cumsum(counts) - counts
    if (L >= 0).all():
        cr = np.repeat(np.arange(len(L)), L)
        j = np.arange(len(cr)) - (np.cumsum(L) - L)[cr]  # the corner's place in its ring
        return coords[start[cr] + np.where(flip[cr], L[cr] - j, j)]
    # an empty ring (refused later): flipped, then every last point dropped
    cflip = np.repeat(flip, counts)
    first = np.repeat(start, counts)
    j = np.arange(len(coords)) - first
    coords = coords[np.where(cflip, first + np.repeat(counts, counts) - 1 - j, j + first)]
    keep = np.ones(len(coords), dtype=bool)
    keep[start + counts - 1] = False
    return coords[keep]
