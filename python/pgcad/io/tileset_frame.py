"""The frame of a 3D Tiles tileset: its one affine map to ECEF (EPSG:4978), fitted through
pyproj at the local origin, and the vertex positions that make that map exact everywhere.

A projected frame is not an affine image of ECEF (the Earth's curvature alone is
``d**2 / 12700 km`` off at ``d`` from the fitting point: 2 m at 5 km), so tile contents
hold ``A^-1(ecef(world))`` (:func:`frame_positions`) rather than the local coordinates;
:func:`frame_transform` depends on ``model.crs`` and ``model.origin`` only, so tiles
written apart (on other machines) agree on it. :mod:`pgcad.io.tiles3d` writes with them.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pgcad.errors import FormatError
from pgcad.model import Model

__all__ = ["ecef_transform", "frame_positions", "frame_transform"]

_ECEF = "EPSG:4978"
#: Half size (metres) of the box about the local origin :func:`frame_transform` fits on.
_FRAME_HALF = np.array([50.0, 50.0, 5.0])


def ecef_transform(
    crs: str, origin: ArrayLike, lo: ArrayLike, hi: ArrayLike
) -> NDArray[np.float64]:
    """The affine map from a local frame to ECEF (EPSG:4978), fitted on a box.

    ``world = local + origin`` in ``crs``; heights are taken as ellipsoidal. The map is
    the least-squares affine fit of pyproj's transformation at the corners, edge
    midpoints and centre of the box (at least 100 m wide, 10 m high), so it holds the
    projection's scale and grid convergence; what it cannot hold is the Earth's
    curvature, about ``d**2 / 12700 km`` at ``d`` from the centre (8 cm at 1 km).

    Parameters
    ----------
    crs : str
        The frame's CRS (``model.crs``), projected, metres.
    origin : (3,) float
        The frame's origin in ``crs``.
    lo, hi : (3,) float
        Box (local frame) the map is fitted on.

    Returns
    -------
    (4, 4) float64
        Row-major matrix ``M`` with ``ecef = M @ [x, y, z, 1]``.

    Examples
    --------
    >>> M = ecef_transform("EPSG:32635", [385000, 6672000, 0], [-50] * 3, [50] * 3)
    >>> bool(abs(np.linalg.norm(M[:3, 3]) - 6.362e6) < 1e4)  # on the ellipsoid at 60 N
    True
    """
    from pgcad.crs import transformer

    lo_a = np.asarray(lo, dtype=np.float64)
    hi_a = np.asarray(hi, dtype=np.float64)
    c = (lo_a + hi_a) / 2.0
    half = np.maximum((hi_a - lo_a) / 2.0, [50.0, 50.0, 5.0])
    g = np.array([-1.0, 0.0, 1.0])
    grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    local = c + grid * half
    world = local + np.asarray(origin, dtype=np.float64)
    try:
        t = transformer(crs, _ECEF)
        ex, ey, ez = t.transform(world[:, 0], world[:, 1], world[:, 2])
    except Exception as e:  # pyproj raises CRSError / ProjError
        raise FormatError(f"cannot place CRS {crs!r} on the globe: {e}") from e
    ecef = np.stack([ex, ey, ez], axis=1)
    if not np.isfinite(ecef).all():
        raise FormatError(f"cannot place CRS {crs!r} on the globe: the frame is out of range")
    # fit about the box centre (well conditioned), then move the translation to 0
    a = np.c_[local - c, np.ones(len(local))]
    sol, *_ = np.linalg.lstsq(a, ecef, rcond=None)
    m = np.eye(4)
    m[:3, :3] = sol[:3].T
    m[:3, 3] = sol[3] - m[:3, :3] @ c
    return m


def frame_transform(crs: str, origin: ArrayLike) -> NDArray[np.float64]:
    """The tileset frame's map to ECEF: :func:`ecef_transform` fitted at the local
    frame's origin (a box of 100 x 100 x 10 m about it).

    It depends on the frame only (``crs``, ``origin``), so tiles written on different
    machines and the tileset agree on it; :func:`frame_positions` makes it exact.

    Parameters
    ----------
    crs : str
        The local frame's CRS, projected, metres.
    origin : (3,) float
        The local frame's origin in ``crs``.

    Returns
    -------
    (4, 4) float64
        Row-major ``M`` with ``ecef = M @ [x, y, z, 1]`` for tileset-frame points.

    Examples
    --------
    >>> M = frame_transform("EPSG:32635", [385000, 6672000, 0])
    >>> bool(np.allclose(M, ecef_transform("EPSG:32635", [385000, 6672000, 0],
    ...                                    [-50, -50, -5], [50, 50, 5])))
    True
    """
    return ecef_transform(crs, origin, -_FRAME_HALF, _FRAME_HALF)


def frame_positions(model: Model, vertices: ArrayLike | None = None) -> NDArray[np.float64]:
    """Positions of a model's vertices in the tileset frame: ``A^-1(ecef(world))`` with
    ``A`` = :func:`frame_transform` and ``ecef`` pyproj's transformation of
    ``world = local + origin`` (``model.crs`` -> EPSG:4978, heights ellipsoidal).

    Placed by ``A`` (the tileset's root transform), every vertex lands exactly where
    pyproj puts it, however far from the origin; the frame differs from the local one
    by the Earth's curvature (``d**2 / 12700 km`` at ``d`` from the origin) and the
    projection's scale change, smoothly.

    Parameters
    ----------
    model : Model
        With ``crs`` and ``origin``; without a CRS the local positions are returned.
    vertices : (k,) int, optional
        The vertices to convert (default: all); the other rows keep their local
        positions.

    Returns
    -------
    (m, 3) float64
        One row per vertex of the model.

    Raises
    ------
    FormatError
        If the CRS cannot be placed on the globe.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     v = pgcad.Vertex(5000.0, 0.0)
    ...     m.crs, m.origin = "EPSG:32635", [385000.0, 6672000.0, 0.0]
    >>> p = frame_positions(m)
    >>> M = frame_transform(m.crs, m.origin)
    >>> from pgcad.crs import transformer
    >>> exact = transformer(m.crs, "EPSG:4978").transform(390000.0, 6672000.0, 0.0)
    >>> bool(np.linalg.norm(M[:3, :3] @ p[0] + M[:3, 3] - exact) < 1e-6)
    True
    >>> bool(abs(p[0, 2]) > 1.0)  # the frame drops with the Earth's curvature
    True
    """
    pos = np.array(model.pos.view(), dtype=np.float64).reshape(-1, 3)
    if not model.crs or not len(pos):
        return pos
    if vertices is None:
        ids = np.arange(len(pos))
    else:  # the distinct vertices, sorted (a mask: no sort of the repeated references)
        seen = np.zeros(len(pos), dtype=bool)
        seen[np.asarray(vertices, np.int64)] = True
        ids = np.flatnonzero(seen)
    if not len(ids):
        return pos
    crs = str(model.crs)
    origin = np.asarray(model.origin, dtype=np.float64).reshape(3)
    m = frame_transform(crs, origin)
    world = pos[ids] + origin
    from pgcad.crs import transformer

    try:
        ex, ey, ez = transformer(crs, _ECEF).transform(world[:, 0], world[:, 1], world[:, 2])
    except Exception as e:  # pyproj raises CRSError / ProjError
        raise FormatError(f"cannot place CRS {crs!r} on the globe: {e}") from e
    ecef = np.stack([np.asarray(ex), np.asarray(ey), np.asarray(ez)], axis=1)
    if not np.isfinite(ecef).all():
        raise FormatError(f"cannot place CRS {crs!r} on the globe: a vertex is out of range")
    pos[ids] = np.linalg.solve(m[:3, :3], (ecef - m[:3, 3]).T).T
    return pos
