"""Wall pieces pushed back into their building: the LoD3 recipe's coincident walls.

Where two buildings drawn inside one another have walls on one plane facing the same
way, :class:`~pgcad.SharedWalls` cuts the lower ranked building's wall into
``Wall="Coincident"`` pieces. Left on that plane, such a piece would be drawn over the
holes of the other wall's windows and z-fight with it; :func:`push_back` recesses it
behind them, inside a frame, and :func:`recess_fits` tells where that recess stays
inside its building.
"""

from __future__ import annotations

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad._arrays import none_mask, offsets_from_lengths
from pgcad.build import faces_from_rings
from pgcad.geometry import face_corners
from pgcad.ops.pieces import label_pieces
from pgcad.ops.rebuild import rebuild_shells
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["push_back", "recess_fits"]


def _wall_axes(
    model: object, faces: ShapeList
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """Outward normals ``(n, 3)``, horizontal axes along the walls ``(n, 3)`` (x with
    z up makes the normal), and the corners and ring lengths of the faces."""
    m = faces.model
    n = m.f_normal.view()[faces.indices]
    x = np.cross(np.broadcast_to([0.0, 0.0, 1.0], n.shape), n)
    x /= np.linalg.norm(x, axis=1)[:, None]
    verts, ring_len, _ring_face, _rn = face_corners(m, faces.indices)
    return n, x, verts, ring_len


def push_back(faces: ShapeList, depth: float, frame: float, side: float, tag: str) -> ShapeList:
    """Recess rectangular vertical faces (one ring each) of closed shells by ``depth``
    inside a frame ``frame`` wide at the top and bottom and ``side`` wide at the ends:
    each face is replaced by the frame (the face with the opening as a hole,
    ``Location="Frame"``), four reveals facing into the recess (``Location="Reveal"``)
    and the back (``Location="Back"``), all with ``SemanticType="WallSurface"`` and the
    face's labels; each shell is rebuilt once and stays closed, losing the recess'
    volume. Returns the rebuilt shells (``Operation=tag``).

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad import ShapeType
    >>> from pgcad.build import faces_from_polygons
    >>> box = pgcad.FaceExtrusion("E", faces_from_polygons([shapely.box(0, 0, 6, 4)]))
    >>> box = box.set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> wall = box.unfold(ShapeType.FACE).labeled(Location="Side")[:1]  # 4 m wide
    >>> out = push_back(wall, 0.5, 0.1, 1.0, "Back")
    >>> out.first.is_closed, round(out.first.volume, 9)  # 72 - (4 - 2) x (3 - 0.2) x 0.5
    (True, 69.2)
    """
    m = faces.model
    k = len(faces)
    if not k:
        return ShapeList.of_type_range(m, int(ShapeType.SHELL), 0, 0)
    n, x, verts, ring_len = _wall_axes(m, faces)
    P = m.pos.view()[verts]
    own = np.repeat(np.arange(k), ring_len)
    c = m.f_centroid.view()[faces.indices]
    u = np.einsum("ij,ij->i", P - c[own], x[own])
    v = P[:, 2] - c[own, 2]
    lo = np.stack([np.full(k, np.inf), np.full(k, np.inf)], 1)
    hi = -lo
    for j, w in enumerate((u, v)):
        np.minimum.at(lo[:, j], own, w)
        np.maximum.at(hi[:, j], own, w)
    # the opening, counter-clockwise seen from outside (x then up makes the normal)
    u0, u1 = lo[:, 0] + side, hi[:, 0] - side
    v0, v1 = lo[:, 1] + frame, hi[:, 1] - frame
    uv = np.stack([np.stack([u0, u1, u1, u0], 1), np.stack([v0, v0, v1, v1], 1)], 2)
    z = np.array([0.0, 0.0, 1.0])
    hole = c[:, None] + uv[..., :1] * x[:, None] + uv[..., 1:] * z  # (k, 4, 3)
    inner = hole - depth * n[:, None]
    # per face, in one build: the frame (the face's own ring, then the opening
    # reversed: a hole), four reveals, the back
    nxt = np.array([1, 2, 3, 0])
    quads = np.stack([hole, hole[:, nxt], inner[:, nxt], inner], axis=2)  # (k, 4, 4, 3)
    starts = offsets_from_lengths(ring_len)
    pos = np.concatenate(
        [np.concatenate([P[a:b], hole[i, ::-1], quads[i].reshape(-1, 3), inner[i]])
         for i, (a, b) in enumerate(zip(starts[:-1].tolist(), starts[1:].tolist(),
                                        strict=True))]
    )  # fmt: skip
    lens = np.concatenate([ring_len[:, None], np.full((k, 6), 4)], axis=1).ravel()
    per_face = np.tile([2, 1, 1, 1, 1, 1], k)
    pieces = faces_from_rings(pos, lens, per_face, model=m)
    kinds = np.array(["Frame", "Reveal", "Reveal", "Reveal", "Reveal", "Back"], dtype=object)
    label_pieces(
        m, pieces, np.repeat(faces.indices, 6),
        {"Operation": tag, "SemanticType": "WallSurface", "Location": np.tile(kinds, k)},
    )  # fmt: skip
    return rebuild_shells(
        m, faces.indices, np.arange(0, 6 * k + 1, 6), pieces.indices, {"Operation": tag}
    )


def recess_fits(
    faces: ShapeList, footprints: ShapeList, depth: float, side: float
) -> NDArray[np.bool_]:
    """``(n,) bool``: the plan of each vertical face's recess (its extent along the wall
    less ``side`` at each end, ``depth`` deep) lies within its building's footprint
    (``BuildingId``), and meets no other recess of the building at the same height.

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad import ShapeType
    >>> from pgcad.build import faces_from_polygons
    >>> fp = faces_from_polygons([shapely.box(0, 0, 6, 1)], labels=[{"BuildingId": "a"}])
    >>> box = pgcad.FaceExtrusion("E", fp).set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> walls = box.unfold(ShapeType.FACE).labeled(Location="Side")
    >>> recess_fits(walls, fp, 0.5, 1.0).tolist()  # the two long walls' recesses meet
    [False, False, False, False]
    >>> recess_fits(walls, fp, 0.4, 1.0).tolist()  # the 1 m walls are too short
    [False, True, False, True]
    """
    m = faces.model
    k = len(faces)
    if not k:
        return np.zeros(0, dtype=bool)
    n, x, verts, ring_len = _wall_axes(m, faces)
    own = np.repeat(np.arange(k), ring_len)
    P = m.pos.view()[verts]
    t = np.einsum("ij,ij->i", P[:, :2], x[own, :2])
    ext = np.full((k, 4), np.inf) * np.array([1, -1, 1, -1])  # t0, t1, z0, z1
    for j, (w, red) in enumerate(
        ((t, np.minimum), (t, np.maximum), (P[:, 2], np.minimum), (P[:, 2], np.maximum))
    ):
        red.at(ext[:, j], own, w)
    c = m.f_centroid.view()[faces.indices, :2]
    base = c - np.einsum("ij,ij->i", c, x[:, :2])[:, None] * x[:, :2]  # at t = 0
    a = base + (ext[:, 0] + side)[:, None] * x[:, :2]
    b = base + (ext[:, 1] - side)[:, None] * x[:, :2]
    d = depth * n[:, :2]
    boxes = shapely.polygons(np.stack([a, b, b - d, a - d], axis=1))
    fid = np.asarray(footprints.label_values("BuildingId"), dtype=object).astype(str)
    polys = dict(zip(fid.tolist(), footprints.to_shapely(world=False).tolist(), strict=True))
    bid = np.asarray(faces.label_values("BuildingId"), dtype=object).astype(str)
    fp = np.array([polys.get(i) for i in bid.tolist()], dtype=object)
    out = (ext[:, 1] - ext[:, 0] > 2 * side) & ~none_mask(fp)
    out[out] = shapely.contains(shapely.buffer(fp[out], 1e-6), boxes[out])
    # two recesses of a building that meet in plan and in height are both left out
    i, j = shapely.STRtree(boxes).query(boxes, predicate="intersects")
    meet = (i != j) & (bid[i] == bid[j])
    meet &= np.minimum(ext[i, 3], ext[j, 3]) > np.maximum(ext[i, 2], ext[j, 2])
    out[i[meet]] = False
    return out
