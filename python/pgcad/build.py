"""Bulk builders: many faces from flat arrays or shapely polygons in one call.

These are the fast path for importers and generators; they build exactly the same
topology as the one-by-one constructors (``Vertex``, ``Wire``, ``Face``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from pgcad._arrays import offsets_from_lengths
from pgcad.errors import GeometryError
from pgcad.geometry import cross, ring_next
from pgcad.model import Model, current_model
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["RingChecks", "faces_from_polygons", "faces_from_rings", "ring_checks"]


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
    k, R, C = len(rpf), len(L), len(pos)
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
    scale = float(np.ptp(pos, axis=0).max()) if C else 1.0
    area_ok = norm > 1e-14 * area_margin * max(scale, 1.0) ** 2
    nrm = n_outer / np.where(norm > 0, norm, 1.0)[:, None]
    face_c = ring_face[cring]
    dev = np.abs(np.einsum("ij,ij->i", pos - pos[ring_start[first]][face_c], nrm[face_c]))
    tol = 1e-7 / planar_margin * np.maximum(1.0, np.abs(pos).max(axis=1))
    return RingChecks(va, nrm, area_ok, cring, face_c, dev, tol)


def faces_from_rings(
    positions: ArrayLike,
    ring_lengths: ArrayLike,
    rings_per_face: ArrayLike,
    *,
    model: Model | None = None,
    labels: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
) -> ShapeList:
    """Build faces from flat ring corners.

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
        One label for all faces, or one per face.

    Returns
    -------
    ShapeList
        The ``k`` new faces. Holes are re-oriented against the outer ring.

    Raises
    ------
    GeometryError
        Non-finite coordinates, rings with fewer than 3 corners, zero-area or
        non-planar faces (naming the first offending face).

    Examples
    --------
    >>> sq = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]], float)
    >>> hole = np.array([[0.5, 0.5, 0], [1.5, 0.5, 0], [1.5, 1.5, 0], [0.5, 1.5, 0]], float)
    >>> fs = faces_from_rings(np.vstack([sq, hole, sq + 5]), [4, 4, 4], [2, 1])
    >>> fs.areas.tolist()
    [3.0, 4.0]
    """
    m = model or current_model()
    pos = np.ascontiguousarray(positions, dtype=np.float64).reshape(-1, 3)
    L = np.asarray(ring_lengths, dtype=np.int64)
    rpf = np.asarray(rings_per_face, dtype=np.int64)
    k, R, C = len(rpf), len(L), len(pos)
    if L.sum() != C or rpf.sum() != R:
        raise GeometryError(
            f"inconsistent ring arrays: {C} corners for ring lengths summing to {L.sum()}, "
            f"{R} rings for faces needing {rpf.sum()}"
        )
    ring_face = np.repeat(np.arange(k), rpf)
    if (L < 3).any():
        r = int(np.flatnonzero(L < 3)[0])
        raise GeometryError(f"face {ring_face[r]}: ring with {L[r]} corners; a ring needs >= 3")
    if (rpf < 1).any():
        raise GeometryError(f"face {int(np.flatnonzero(rpf < 1)[0])} has no ring")
    if not np.isfinite(pos).all():
        c = int(np.flatnonzero(~np.isfinite(pos).all(axis=1))[0])
        raise GeometryError(
            f"corner {c} (face {ring_face[np.searchsorted(np.cumsum(L), c, 'right')]}) "
            "has non-finite coordinates"
        )
    checks = ring_checks(pos, L, rpf)
    if not checks.area_ok.all():
        f = int(np.flatnonzero(~checks.area_ok)[0])
        raise GeometryError(f"face {f}: the outer ring has zero area")
    off = checks.deviation > checks.tolerance
    if off.any():
        c = int(np.flatnonzero(off)[0])
        raise GeometryError(
            f"face {checks.corner_face[c]}: not planar (corner {c} is "
            f"{checks.deviation[c]:.3g} off the outer ring's plane)"
        )
    ring_start = offsets_from_lengths(L)[:-1]
    cring = checks.corner_ring
    nxt = ring_next(L)
    va, nrm = checks.vector_areas, checks.normals
    face_first_ring = offsets_from_lengths(rpf)[:-1]
    # Holes run against the outer ring.
    is_hole = np.ones(R, dtype=bool)
    is_hole[face_first_ring] = False
    flip = is_hole & (np.einsum("ij,ij->i", va, nrm[ring_face]) > 0)
    order = np.arange(C)
    if flip.any():
        fc = flip[cring]
        j = order - ring_start[cring]
        order = np.where(fc, ring_start[cring] + (L[cring] - j) % L[cring], order)
        pos = pos[order]
        nxt = ring_next(L)
    with m.transaction():
        v0 = m.add_vertices(pos)
        e0 = m.add_edges(np.stack([v0 + np.arange(C), v0 + nxt], 1))
        w0 = m.add_wires(L, v0 + np.arange(C), L, e0 + np.arange(C), True)
        f0 = m.add_faces(rpf, w0 + np.arange(R))
        faces = ShapeList.of_type_range(m, int(ShapeType.FACE), f0, f0 + k)
        if labels is not None:
            if isinstance(labels, Mapping):
                faces.add_label(labels)
            else:
                if len(labels) != k:
                    raise ValueError(f"{len(labels)} labels for {k} faces")
                m.labels.add_rows(int(ShapeType.FACE), faces.indices, list(labels))
    return faces


def faces_from_polygons(
    polygons: Sequence[shapely.Polygon] | NDArray[np.object_],
    z: float | ArrayLike = 0.0,
    *,
    model: Model | None = None,
    labels: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
    validate: bool = True,
) -> ShapeList:
    """Build horizontal faces (normal +z) from shapely polygons.

    Parameters
    ----------
    polygons : sequence of shapely.Polygon
        Valid polygons (holes become face holes). Closing points are dropped.
    z : float or (k,) float
        Elevation of each face.
    model : Model, optional
        Target model.
    labels : mapping or sequence of mappings, optional
        One label for all faces, or one per polygon.
    validate : bool
        Check that every polygon is a valid, non-empty Polygon (GEOS). Pass False only
        for polygons known to be valid, e.g. from :func:`pgcad.io.vector.clean_polygons`.

    Raises
    ------
    GeometryError
        If a polygon is empty or invalid (naming it and GEOS's reason).

    Examples
    --------
    >>> fs = faces_from_polygons([shapely.box(0, 0, 4, 2), shapely.box(0, 0, 1, 1).buffer(0)])
    >>> fs.areas.tolist(), fs.normals[:, 2].tolist()
    ([8.0, 1.0], [1.0, 1.0])
    """
    polys = np.asarray(polygons, dtype=object)
    k = len(polys)
    if k == 0:
        return ShapeList._from_arrays(
            model or current_model(), np.zeros(0, np.int8), np.zeros(0, np.int64)
        )
    bad = shapely.is_empty(polys) | (shapely.get_type_id(polys) != 3)
    if validate:
        bad |= ~shapely.is_valid(polys)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise GeometryError(
            f"polygon {i} is not a valid Polygon: {shapely.is_valid_reason(polys[i])}"
        )
    polys = (
        shapely.orient_polygons(polys)
        if hasattr(shapely, "orient_polygons")
        else np.array([shapely.geometry.polygon.orient(p, 1.0) for p in polys], dtype=object)
    )
    rings, ring_idx = shapely.get_rings(polys, return_index=True)
    coords, coord_ring = shapely.get_coordinates(rings, return_index=True)
    counts = np.bincount(coord_ring, minlength=len(rings))
    # Drop each ring's closing point.
    keep = np.ones(len(coords), dtype=bool)
    keep[np.cumsum(counts) - 1] = False
    coords = coords[keep]
    L = counts - 1
    rpf = np.bincount(ring_idx, minlength=k)
    zc = np.broadcast_to(np.asarray(z, dtype=float), (k,))[np.repeat(ring_idx, L)]
    pos = np.column_stack([coords, zc])
    return faces_from_rings(pos, L, rpf, model=model, labels=labels)
