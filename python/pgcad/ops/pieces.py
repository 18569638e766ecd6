"""Faces as 2D polygons in their scope frames, and pieces built back from such polygons.

The face-level grammar operations (split, inset, setback) cut faces in 2D with shapely and
build the pieces with :func:`pgcad.build.faces_from_rings`. A piece keeps its parent's
normal and frame: its outer ring runs counter-clockwise around the normal and starts at
the corner whose outgoing edge runs closest to the parent's x axis, so the piece's scope
has the same x and y axes as its parent's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad._arrays import offsets_from_lengths
from pgcad.build import faces_from_rings, store_soup
from pgcad.geometry import face_corners, face_plane_coords
from pgcad.labels import ArrayColumn, CodedColumn, ConstColumn, array_column, const_column
from pgcad.model import Model
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["FacePlanes", "build_pieces", "face_planes", "label_pieces", "trusted_faces"]


@dataclass
class FacePlanes:
    """Faces as shapely polygons in their scope frames.

    Attributes
    ----------
    faces : (k,) int64
        Model face indices.
    polygons : (k,) object
        ``shapely.Polygon`` per face in scope coordinates (metres along x and y from the
        scope origin, so each spans ``[0, size]``).
    frames : (k, 4, 3) float64
        Scope origin, then unit x, y, z (normal) axes.
    sizes : (k, 2) float64
        Scope sizes along x and y.

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [4, 0, 0], [4, 2, 0], [0, 2, 0]], [4], [1])
    >>> fp = face_planes(f.model, f.indices)
    >>> fp.faces.tolist() == f.indices.tolist(), fp.frames.shape, fp.sizes.tolist()
    (True, (1, 4, 3), [[4.0, 2.0]])
    >>> fp.polygons[0].bounds  # in scope coordinates: [0, size] along x and y
    (0.0, 0.0, 4.0, 2.0)
    """

    faces: NDArray[np.int64]
    polygons: NDArray[np.object_]
    frames: NDArray[np.float64]
    sizes: NDArray[np.float64]


def face_planes(model: Model, faces: NDArray[np.int64]) -> FacePlanes:
    """The polygons and frames of ``faces`` ``(k,) int64`` (holes included).

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[1, 0, 0], [4, 0, 0], [4, 0, 2], [1, 0, 2]], [4], [1])
    >>> fp = face_planes(f.model, f.indices)
    >>> fp.polygons[0].area, fp.sizes[0].tolist(), fp.frames[0, 2].tolist()
    (6.0, [3.0, 2.0], [0.0, 0.0, 1.0])
    """
    faces = np.asarray(faces, dtype=np.int64)
    _cf, _starts, uv, frames = face_plane_coords(model, faces)
    _v, ring_len, ring_face, _rn = face_corners(model, faces)
    ring_off = offsets_from_lengths(ring_len)
    # close every ring: repeat its first corner after its last
    closed_len = ring_len + 1
    coff = offsets_from_lengths(closed_len)
    coords = np.empty((int(coff[-1]), 2))
    body = np.ones(int(coff[-1]), dtype=bool)
    body[coff[1:] - 1] = False
    coords[body] = uv
    coords[coff[1:] - 1] = uv[ring_off[:-1]]
    rpf = np.bincount(ring_face, minlength=len(faces))
    polys = shapely.from_ragged_array(
        shapely.GeometryType.POLYGON, coords, (coff, offsets_from_lengths(rpf))
    )
    sizes = np.stack(
        [uv_extent(uv[:, 0], ring_face, ring_len), uv_extent(uv[:, 1], ring_face, ring_len)], 1
    )
    return FacePlanes(faces, np.asarray(polys, dtype=object), frames, sizes)


def uv_extent(
    values: NDArray[np.float64], ring_face: NDArray[np.int64], ring_len: NDArray[np.int64]
) -> NDArray[np.float64]:
    """``(k,)`` maximum of corner ``values`` per face (scope coordinates start at 0)."""
    owner = np.repeat(ring_face, ring_len)
    k = int(ring_face.max()) + 1 if len(ring_face) else 0
    out = np.zeros(k)
    np.maximum.at(out, owner, values)
    return out


def build_pieces(
    model: Model,
    polygons: NDArray[np.object_],
    frames: NDArray[np.float64],
    min_area: float = 1e-9,
) -> tuple[ShapeList, NDArray[np.int64]]:
    """Build faces from 2D polygons given in the frames of their parents.

    Parameters
    ----------
    model : Model
        Where the pieces are built.
    polygons : (p,) object
        shapely geometries (Polygon, MultiPolygon, collections or empty) in scope
        coordinates; multi-part geometries give one face per polygon part.
    frames : (p, 4, 3) float64
        The frame (origin, x, y, z) of each polygon's parent face.
    min_area : float
        Parts of smaller area (square metres) are dropped.

    Returns
    -------
    faces : ShapeList
        The new faces, normal along each frame's z.
    source : (n,) int64
        Position in ``polygons`` of each new face.

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [4, 0, 0], [4, 2, 0], [0, 2, 0]], [4], [1])
    >>> fp = face_planes(f.model, f.indices)
    >>> boxes = [shapely.box(0, 0, 1, 2), shapely.box(1, 0, 4, 2)]
    >>> cut = shapely.intersection(fp.polygons[[0, 0]], boxes)
    >>> fs, src = build_pieces(f.model, cut, fp.frames[[0, 0]])
    >>> fs.areas.tolist(), src.tolist()
    ([2.0, 6.0], [0, 1])
    """
    parts, src = shapely.get_parts(np.asarray(polygons, dtype=object), return_index=True)
    # collections may hold lines or points: keep polygons, then split multi-polygons again
    parts, s2 = shapely.get_parts(parts, return_index=True)
    src = src[s2]
    keep = (shapely.get_type_id(parts) == 3) & (shapely.area(parts) > min_area)
    parts, src = parts[keep], src[keep].astype(np.int64)
    if not len(parts):
        return ShapeList.of_type_range(model, int(ShapeType.FACE), 0, 0), src
    parts = shapely.orient_polygons(shapely.remove_repeated_points(parts, 1e-9))
    _t, coords, (ring_off, poly_off) = shapely.to_ragged_array(parts)
    ring_len_closed = np.diff(ring_off)
    keep_c = np.ones(len(coords), dtype=bool)
    keep_c[ring_off[1:] - 1] = False
    coords = coords[keep_c]
    ring_len = ring_len_closed - 1
    rpf = np.diff(poly_off)
    coords = _rotate_outer_rings(coords, ring_len, rpf)
    ring_poly = np.repeat(np.arange(len(parts)), rpf)
    corner_poly = np.repeat(ring_poly, ring_len)
    fr = frames[src][corner_poly]
    pos = fr[:, 0] + coords[:, :1] * fr[:, 1] + coords[:, 1:2] * fr[:, 2]
    faces = faces_from_rings(pos, ring_len, rpf, model=model)
    return faces, src


def _rotate_outer_rings(
    coords: NDArray[np.float64], ring_len: NDArray[np.int64], rpf: NDArray[np.int64]
) -> NDArray[np.float64]:
    """Start each outer ring at the corner whose outgoing edge runs closest to +x
    (ties: lowest y, then lowest x), so pieces inherit the parent's scope axes."""
    R = len(ring_len)
    ring_start = offsets_from_lengths(ring_len)[:-1]
    cring = np.repeat(np.arange(R), ring_len)
    j = np.arange(len(coords)) - ring_start[cring]
    nxt = ring_start[cring] + (j + 1) % ring_len[cring]
    d = coords[nxt] - coords
    cosx = d[:, 0] / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-300)
    order = np.lexsort((coords[:, 0], coords[:, 1], -np.round(cosx, 9), cring))
    first = order[np.searchsorted(cring[order], np.arange(R))]
    shift = first - ring_start
    outer = np.zeros(R, dtype=bool)
    outer[offsets_from_lengths(rpf)[:-1]] = True
    shift[~outer] = 0
    src = ring_start[cring] + (j + shift[cring]) % ring_len[cring]
    return coords[src]


def label_pieces(
    model: Model,
    pieces: ShapeList,
    parents: NDArray[np.int64],
    columns: dict[str, Any],
    inherit: bool = True,
    present: dict[str, NDArray[np.bool_]] | None = None,
) -> None:
    """Give ``pieces`` (a contiguous run of new faces) their parents' labels (when
    ``inherit``) and materials, then one label of ``columns`` (key -> scalar, ``(n,)``
    array or a ready label column such as a :class:`~pgcad.labels.CodedColumn`;
    ``present[key]`` masks the rows of arrays that carry the key).

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     parent = faces_from_rings([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]], [4], [1])
    ...     _ = parent.add_label({"Kind": "roof"})
    ...     halves = faces_from_rings([[0, 0, 0], [1, 0, 0], [1, 2, 0], [0, 2, 0],
    ...                                [1, 0, 0], [2, 0, 0], [2, 2, 0], [1, 2, 0]], [4, 4], [1, 1])
    >>> label_pieces(m, halves, np.repeat(parent.indices, 2), {"Part": np.array([0, 1])})
    >>> halves.label_values("Kind").tolist(), halves.label_values("Part").tolist()
    (['roof', 'roof'], [0.0, 1.0])
    """
    FACE = int(ShapeType.FACE)
    idx = pieces.indices
    if not len(idx):
        return
    if inherit:
        model.labels.copy_labels(FACE, parents, idx)
    mids = model.material_ids(FACE)
    mids[idx] = mids[parents]
    present = present or {}
    cols = {
        k: v
        if isinstance(v, ArrayColumn | CodedColumn | ConstColumn)
        else array_column(np.asarray(v), present.get(k))
        if isinstance(v, np.ndarray)
        else const_column(v)
        for k, v in columns.items()
    }
    model.labels.add_columns(FACE, idx, cols)


def trusted_faces(
    model: Model,
    positions: NDArray[np.float64],
    ring_lengths: NDArray[np.int64],
    rings_per_face: NDArray[np.int64],
    geometry: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]] | None = None,
) -> ShapeList:
    """Faces from flat ring corners that are valid by construction (no validation pass).

    The bulk grammar operations build pieces whose validity follows from their
    construction (axis-aligned rectangles in a valid face's plane, quads between two
    such rings); they skip :func:`pgcad.build.faces_from_rings`'s checks, which cost
    about ten times the building itself. Holes must already run against their outer
    ring. Anything else goes through :func:`pgcad.build.faces_from_rings`.

    Parameters
    ----------
    model : Model
        Where the faces are built.
    positions : (c, 3) float64
        Ring corners, ring after ring (no repeated closing point).
    ring_lengths : (r,) int64
        Corners per ring (>= 3).
    rings_per_face : (k,) int64
        Rings per face (the outer ring first).
    geometry : tuple of (k, 3), (k,), (k, 3) float64, optional
        The faces' unit normals, areas and centroids when the caller knows them exactly
        (a piece in its wall's plane has the wall's normal); computed from the corners
        otherwise.

    Returns
    -------
    ShapeList
        The new faces, in order.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     sq = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]], float)
    ...     fs = trusted_faces(m, sq, np.array([4]), np.array([1]))
    >>> fs.areas.tolist(), m.f_normal.view()[fs.indices].tolist()
    ([2.0], [[0.0, 0.0, 1.0]])
    """
    L = np.asarray(ring_lengths, dtype=np.int64)
    rpf = np.asarray(rings_per_face, dtype=np.int64)
    k = len(rpf)
    if not k:
        return ShapeList.of_type_range(model, int(ShapeType.FACE), 0, 0)
    with model.transaction():
        f0 = store_soup(model, positions, L, rpf, geometry=geometry)[3]
    return ShapeList.of_type_range(model, int(ShapeType.FACE), f0, f0 + k)
