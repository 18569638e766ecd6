"""TextureMapping: texture coordinates (UVs) per face corner, by projection.

UVs are stored column-wise beside the topology: ``model.uv_start[f]`` is the first row
of ``model.uv_data`` (an ``(m, 2) float64`` column) holding the UVs of face ``f``'s
corners, in the canonical corner order of :func:`pgcad.geometry.face_corners` (ring by
ring, outer ring first, in wire order); ``-1`` means no UVs. Re-mapping a face appends
new rows and re-points ``uv_start``; old rows are simply no longer referenced.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad.geometry import face_corners, face_plane_coords
from pgcad.measure import centroids as _centroids
from pgcad.measure import expand
from pgcad.model import Model
from pgcad.ops.base import ConstantValue, Operation
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType
from pgcad.uvs import copy_uvs, set_face_uvs

__all__ = ["KINDS", "Projection", "TextureMapping", "copy_uvs", "project_uvs", "set_face_uvs"]

#: The projection kinds :class:`Projection` knows.
KINDS: tuple[str, ...] = ("planar", "box", "cylindrical")

_FACE = int(ShapeType.FACE)


@dataclass(frozen=True)
class Projection:
    """How texture coordinates are computed from positions.

    Parameters
    ----------
    kind : {"planar", "box", "cylindrical"}
        ``planar``: from each face's scope (``u`` along scope x, ``v`` along scope y,
        measured from the scope origin). ``box``: per face, the dominant axis of its normal
        is dropped and the two other world axes are used (oriented so the texture is not
        mirrored seen from outside: normal +x uses (y, z), -x (-y, z), +y (-x, z), -y (x, z),
        +z (x, y), -z (-x, y)). ``cylindrical``: around a vertical axis through the centroid
        of the shape the face was selected through: ``u = angle * radius``, ``v = z``, the
        radius being the mean horizontal distance of the shape's corners from the axis.
    tile_size : float or (2,) float, optional
        Metres per texture repeat, one value or ``(tu, tv)``: ``uv = metres / tile_size``.
        ``None`` fits the texture once: to the face scope (``planar``), to the face's
        projected bounding box (``box``), or to the shape (``cylindrical``: ``u`` = angle
        over a full turn, ``v`` over the shape's height), all in 0..1.

    Examples
    --------
    >>> Projection("planar", 2.0)
    Projection(kind='planar', tile_size=(2.0, 2.0))
    >>> Projection.of("box") == Projection("box")
    True
    """

    kind: str
    tile_size: float | tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown projection {self.kind!r} (known: {', '.join(KINDS)})")
        ts = self.tile_size
        if ts is None:
            return
        if isinstance(ts, int | float | np.integer | np.floating):
            t: tuple[float, float] = (float(ts), float(ts))
        else:
            vals = tuple(float(x) for x in ts)
            if len(vals) != 2:
                raise ValueError(f"tile_size is one number or (tu, tv), got {ts!r}")
            t = (vals[0], vals[1])
        if not all(math.isfinite(x) and x > 0 for x in t):
            raise ValueError(f"tile_size must be positive and finite, got {ts!r}")
        object.__setattr__(self, "tile_size", t)

    @classmethod
    def of(cls, value: Any) -> Projection:
        """Coerce a value: a Projection, a kind name, ``(kind, tile_size)``, or a number
        or ``(tu, tv)`` (planar with that tile size).

        Examples
        --------
        >>> Projection.of(("box", 3)).tile_size, Projection.of(1.5).kind
        ((3.0, 3.0), 'planar')
        """
        if isinstance(value, Projection):
            return value
        if isinstance(value, str):
            return cls(value)
        if isinstance(value, int | float | np.integer | np.floating):
            return cls("planar", float(value))  # type: ignore[arg-type]
        if isinstance(value, Sequence | np.ndarray) and len(value) == 2:
            a, b = value[0], value[1]
            if isinstance(a, str):
                return cls(a, b)
            return cls("planar", (float(a), float(b)))
        raise TypeError(f"cannot make a Projection from {value!r}")


class TextureMapping(Operation):
    """Write texture coordinates for every corner of the selected faces.

    Acts on faces, and on shells and solids through their faces. The value is a
    :class:`Projection` (or its kind's name, e.g. ``"planar"``; a number is a planar
    projection with that tile size), constant, per shape (callable) or an ``F``
    expression (numbers: planar tile sizes; objects: anything :meth:`Projection.of`
    accepts). Geometry is unchanged: ``apply()`` returns the ignored shapes and the
    operated shapes, and creates nothing. The mapped faces get a label
    ``{"Operation": tag, "Projection": kind}``.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, Vertex, Wire
    >>> f = Face(Wire([Vertex(0, 0), Vertex(4, 0), Vertex(4, 2), Vertex(0, 2)], closed=True))
    >>> out = TextureMapping("UV", [f]).set_value(Projection("planar", tile_size=2.0)).apply()
    >>> f.uvs.tolist()
    [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
    >>> _ = TextureMapping("UV", [f]).set_value("planar").apply()   # fit 0..1
    >>> f.uvs.tolist(), f.labels[-1]["Projection"]
    ([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], 'planar')
    """

    acts_on = (ShapeType.FACE, ShapeType.SHELL, ShapeType.SOLID)
    returns_originals = True
    default_value: ClassVar[Any] = "planar"

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        m = selected.model
        n = len(selected)
        if isinstance(values, ConstantValue):
            projs = [Projection.of(values.value)]
            kind_of = np.zeros(n, dtype=np.int64)
        else:
            projs, kind_of = _projections(values, n)
        # Per shape: its kind and tile size (NaN: fit), so that shapes are grouped by kind
        # only and every group is one vectorized projection.
        tiles = np.array([p.tile_size or (np.nan, np.nan) for p in projs], dtype=np.float64)
        kinds = np.array([KINDS.index(p.kind) for p in projs], dtype=np.int64)[kind_of]
        for kcode in np.unique(kinds).tolist():
            pos = np.flatnonzero(kinds == kcode)
            sub = selected[pos]
            faces, owner = expand(m, sub.types, sub.indices, _FACE)
            if not len(faces):
                continue
            # One mapping per face: the last shape that reaches a face wins.
            if len(faces) > 1 and not (np.diff(faces) > 0).all():  # else no face twice
                keep = np.sort(len(faces) - 1 - np.unique(faces[::-1], return_index=True)[1])
                faces, owner = faces[keep], owner[keep]
            if len(tiles) == 1:  # one projection for all: no per-face gather
                tile = np.broadcast_to(tiles[0], (len(faces), 2))
            else:
                tile = tiles[kind_of[pos]][owner]
            uv = _project(m, faces, KINDS[kcode], tile, owner, sub)
            set_face_uvs(m, faces, uv)
            m.labels.add_batch(_FACE, faces, self.label(Projection=KINDS[kcode]))
        return ShapeList.from_arrays(m, selected.types[:0], selected.indices[:0])


def _projections(values: Any, n: int) -> tuple[list[Projection], NDArray[np.int64]]:
    """Distinct projections of per-shape values and, per shape, which one it uses."""
    if isinstance(values, np.ndarray) and values.dtype != object:
        v = values.astype(np.float64)
        if v.shape == (n,):
            v = np.stack([v, v], axis=1)
        if v.shape != (n, 2):
            raise ValueError(
                f"TextureMapping values must have shape ({n},) or ({n}, 2), not {values.shape}"
            )
        uniq, inv = np.unique(v, axis=0, return_inverse=True)
        return [Projection("planar", (a, b)) for a, b in uniq.tolist()], inv.reshape(-1)
    found: dict[Projection, int] = {}
    idx = np.array([found.setdefault(Projection.of(x), len(found)) for x in values], np.int64)
    return list(found), idx


def project_uvs(
    model: Model,
    faces: NDArray[np.int64],
    projection: Projection | str,
    *,
    owner: NDArray[np.int64] | None = None,
    owner_shapes: ShapeList | None = None,
) -> NDArray[np.float64]:
    """UVs of every corner of ``faces`` under a projection (vectorized, nothing stored).

    Parameters
    ----------
    model : Model
        The model of the faces.
    faces : (k,) int64
        Face indices.
    projection : Projection or str
        The projection.
    owner : (k,) int64, optional
        For ``cylindrical``: position in ``owner_shapes`` of the shape each face belongs
        to (the axis passes through that shape's centroid). Default: each face alone.
    owner_shapes : ShapeList, optional
        The shapes ``owner`` points into.

    Returns
    -------
    (c, 2) float64
        One row per corner, in :func:`pgcad.geometry.face_corners` order.

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [3, 0, 0], [3, 0, 3]], [3], [1])
    >>> project_uvs(f.model, f.indices, Projection("box", 3.0)).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
    """
    proj = Projection.of(projection)
    faces = np.asarray(faces, dtype=np.int64)
    tile = np.full((len(faces), 2), np.nan if proj.tile_size is None else 0.0)
    if proj.tile_size is not None:
        tile[:] = proj.tile_size
    return _project(model, faces, proj.kind, tile, owner, owner_shapes)


def _project(
    model: Model,
    faces: NDArray[np.int64],
    kind: str,
    tile: NDArray[np.float64],
    owner: NDArray[np.int64] | None,
    owner_shapes: ShapeList | None,
) -> NDArray[np.float64]:
    """:func:`project_uvs` with a tile size per face: ``tile (k, 2)``, NaN rows fit 0..1."""
    k = len(faces)
    if kind == "planar":
        uniform = k and (tile.strides[0] == 0 or (tile == tile[0]).all())
        if uniform and not np.isnan(tile[0]).any():
            # one tile size for all: the plane coordinates divided in one Rust pass
            # (bitwise face_plane_coords' uv / tile, without its frames)
            return _core.planar_uvs(
                model.f_woff.view(), model.f_w.view(), model.w_voff.view(),
                model.w_v.view(), np.ascontiguousarray(model.pos.view()).reshape(-1),
                np.ascontiguousarray(model.f_normal.view()).reshape(-1),
                np.asarray(faces, dtype=np.int64), float(tile[0, 0]), float(tile[0, 1]),
            ).reshape(-1, 2)  # fmt: skip
        cface, starts, uvp, _frame = face_plane_coords(model, faces)
        u, v = uvp[:, 0], uvp[:, 1]
        t = tile[cface]
        fit = np.isnan(t[:, 0])
        if not fit.any():  # every face has a tile size: no fitting to 0..1
            return np.ascontiguousarray(uvp / t)
        size_u = np.maximum.reduceat(u, starts) if len(u) else np.zeros(k)
        size_v = np.maximum.reduceat(v, starts) if len(v) else np.zeros(k)
        fu, fv = u / _nonzero(size_u[cface]), v / _nonzero(size_v[cface])
        with np.errstate(invalid="ignore", divide="ignore"):
            uv = np.stack([np.where(fit, fu, u / t[:, 0]), np.where(fit, fv, v / t[:, 1])], 1)
        return np.ascontiguousarray(uv, dtype=np.float64)
    verts, ring_len, ring_face, _ = face_corners(model, faces)
    cface = np.repeat(ring_face, ring_len)
    p = model.pos.view()[verts]
    if kind == "box":
        n = model.f_normal.view()[faces]
        axis = np.argmax(np.abs(n), axis=1)
        sign = np.where(n[np.arange(k), axis] < 0, -1.0, 1.0)
        ca, cs = axis[cface], sign[cface]
        x, y, z = p[:, 0], p[:, 1], p[:, 2]
        u = np.select([ca == 0, ca == 1], [cs * y, -cs * x], cs * x)
        v = np.where(ca == 2, y, z)
        fu, fv = _fit(u, cface, k), _fit(v, cface, k)
    else:
        if owner is None or owner_shapes is None:
            owner = np.arange(k, dtype=np.int64)
            cen = model.f_centroid.view()[faces]
            n_owner = k
        else:
            owner = np.asarray(owner, dtype=np.int64)
            cen = _centroids(model, owner_shapes.types, owner_shapes.indices)
            n_owner = len(owner_shapes)
        cown = owner[cface]
        d = p[:, :2] - cen[cown, :2]
        ang = np.arctan2(d[:, 1], d[:, 0])
        # Unwrap around each face's centroid so that no face straddles the seam.
        fc = model.f_centroid.view()[faces]
        fang = np.arctan2(fc[:, 1] - cen[owner, 1], fc[:, 0] - cen[owner, 0])[cface]
        ang = fang + (ang - fang + np.pi) % (2 * np.pi) - np.pi
        z = p[:, 2]
        zmin = np.full(n_owner, np.inf)
        zmax = np.full(n_owner, -np.inf)
        np.minimum.at(zmin, cown, z)
        np.maximum.at(zmax, cown, z)
        fu = ang / (2 * np.pi) + 0.5
        fv = (z - zmin[cown]) / _nonzero((zmax - zmin)[cown])
        r = np.hypot(d[:, 0], d[:, 1])
        cnt = np.bincount(cown, minlength=n_owner)
        radius = np.bincount(cown, weights=r, minlength=n_owner) / np.maximum(cnt, 1)
        u, v = ang * radius[cown], z
    t = tile[cface]
    fit = np.isnan(t[:, 0])
    with np.errstate(invalid="ignore", divide="ignore"):
        uv = np.stack([np.where(fit, fu, u / t[:, 0]), np.where(fit, fv, v / t[:, 1])], axis=1)
    return np.ascontiguousarray(uv, dtype=np.float64)


def _nonzero(x: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.where(np.abs(x) > 1e-12, x, 1.0)


def _fit(x: NDArray[np.float64], owner: NDArray[np.int64], k: int) -> NDArray[np.float64]:
    lo = np.full(k, np.inf)
    hi = np.full(k, -np.inf)
    np.minimum.at(lo, owner, x)
    np.maximum.at(hi, owner, x)
    return (x - lo[owner]) / _nonzero((hi - lo)[owner])
