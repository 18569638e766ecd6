"""The frame of a 3D Tiles tileset: its one affine map to ECEF (EPSG:4978), fitted through
pyproj at the local origin, and the vertex positions that make that map exact everywhere.

A projected frame is not an affine image of ECEF (the Earth's curvature alone is
``d**2 / 12700 km`` off at ``d`` from the fitting point: 2 m at 5 km), so tile contents
hold ``A^-1(ecef(world))`` (:func:`frame_positions`) rather than the local coordinates;
:func:`frame_transform` depends on ``model.crs`` and ``model.origin`` only, so tiles
written apart (on other machines) agree on it. :mod:`pgcad.io.tiles3d` writes with them.

``frame_positions(..., exact=False)`` takes pyproj through a few dozen control points
only: over the vertices' plan box the map is ``F0(x, y) + (z - z0) F1(x, y)`` (exactly,
for ellipsoidal heights), each part a cubic in the plan coordinates fitted on a
Chebyshev grid; the fit is checked against pyproj at a fixed sample of the vertices
themselves and the exact path is taken when it is off by more than
:data:`FIT_TOLERANCE` (a few nanometres on a 2 km tile; about ten times cheaper).
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pgcad import _core
from pgcad.errors import FormatError
from pgcad.model import Model

__all__ = ["FIT_TOLERANCE", "ecef_transform", "frame_positions", "frame_transform"]

_ECEF = "EPSG:4978"
#: Largest distance (metres) of a fitted position (``exact=False``) from the exact one
#: at the check points before :func:`frame_positions` takes the exact path.
FIT_TOLERANCE = 1e-4
#: Below this many vertices the exact path is as cheap as the fit.
_FIT_ABOVE = 4096
#: Chebyshev nodes per plan axis of the fit's control grid; vertices checked at most.
_FIT_NODES, _FIT_CHECKS = 7, 512
#: The monomials ``u**i * v**j`` of the cubic fit (total degree 3).
_TERMS = [(i, j) for i in range(4) for j in range(4 - i)]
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
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    return _frame_transform(crs, float(o[0]), float(o[1]), float(o[2])).copy()


@functools.lru_cache(maxsize=16)
def _frame_transform(crs: str, x: float, y: float, z: float) -> NDArray[np.float64]:
    """:func:`frame_transform` of one frame, computed once (callers get copies)."""
    return ecef_transform(crs, [x, y, z], -_FRAME_HALF, _FRAME_HALF)


def frame_positions(
    model: Model, vertices: ArrayLike | None = None, *, exact: bool = True
) -> NDArray[np.float64]:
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
    exact : bool
        Every vertex through pyproj (True), or the checked cubic fit of the module
        documentation (False: the same positions to a few nanometres, so float32
        coordinates may differ in their last bit; the exact path when the check fails).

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
    >>> bool(np.abs(frame_positions(m, exact=False) - p).max() < 1e-6)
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
    local = np.take(pos, ids, axis=0)  # (row gathers: faster than pos[ids])
    fitted = None if exact or len(ids) <= _FIT_ABOVE else _fitted(crs, origin, m, local)
    out = _exact(crs, origin, m, local) if fitted is None else fitted
    # rows written as 24-byte items (one copy per row, not a strided 3-column scatter)
    row = np.dtype((np.void, 24))
    pos.view(row).reshape(-1)[ids] = np.ascontiguousarray(out, np.float64).view(row).reshape(-1)
    return pos


def _exact(
    crs: str, origin: NDArray[np.float64], m: NDArray[np.float64], local: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``(k, 3)`` tileset-frame positions of local points ``(k, 3)``, each through pyproj."""
    from pgcad.crs import transformer

    world = local + origin
    try:
        ex, ey, ez = transformer(crs, _ECEF).transform(world[:, 0], world[:, 1], world[:, 2])
    except Exception as e:  # pyproj raises CRSError / ProjError
        raise FormatError(f"cannot place CRS {crs!r} on the globe: {e}") from e
    ecef = np.stack([np.asarray(ex), np.asarray(ey), np.asarray(ez)], axis=1)
    if not np.isfinite(ecef).all():
        raise FormatError(f"cannot place CRS {crs!r} on the globe: a vertex is out of range")
    out = np.linalg.solve(m[:3, :3], (ecef - m[:3, 3]).T).T
    return np.asarray(out, dtype=np.float64)


def _fitted(
    crs: str, origin: NDArray[np.float64], m: NDArray[np.float64], local: NDArray[np.float64]
) -> NDArray[np.float64] | None:
    """``(k, 3)`` tileset-frame positions of local points ``(k, 3)`` from the checked fit
    of the module documentation, or None when the check fails (or the points are not
    finite)."""
    cols = np.ascontiguousarray(local.T)  # (contiguous columns: numpy's axis-0 is slow)
    lo = np.array([x.min() for x in cols])
    hi = np.array([x.max() for x in cols])
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        return None
    c = (lo[:2] + hi[:2]) / 2.0
    h = np.maximum((hi[:2] - lo[:2]) / 2.0, 1.0)
    z0, z1 = float(lo[2]), max(float(hi[2]), float(lo[2]) + 1.0)
    k = _FIT_NODES
    g = np.cos(np.pi * (np.arange(k) + 0.5) / k)
    gu, gv = (a.reshape(-1) for a in np.meshgrid(g, g, indexing="ij"))
    plan = np.c_[c[0] + h[0] * gu, c[1] + h[1] * gv]
    grid = np.r_[np.c_[plan, np.full(k * k, z0)], np.c_[plan, np.full(k * k, z1)]]
    f = _exact(crs, origin, m, grid)
    f0, f1 = f[: k * k], (f[k * k :] - f[: k * k]) / (z1 - z0)
    f0[:, :2] -= plan  # the small part: the frame's departure from the local plan
    vand = np.stack([gu**i * gv**j for i, j in _TERMS], axis=1)  # the kernel's row order
    coef, *_ = np.linalg.lstsq(vand, np.c_[f0, f1], rcond=None)
    flat = np.ascontiguousarray(local).reshape(-1)
    out = _core.frame_fit(flat, c, h, z0, np.ascontiguousarray(coef).reshape(-1)).reshape(-1, 3)
    # the check: a fixed sample of the points themselves (and the extreme ones)
    step = max(1, len(local) // _FIT_CHECKS)
    extremes = [f(x) for x in cols for f in (np.argmin, np.argmax)]
    at = np.unique(np.r_[np.arange(0, len(local), step), extremes])
    err = np.linalg.norm(out[at] - _exact(crs, origin, m, local[at]), axis=1)
    return out if float(err.max()) <= FIT_TOLERANCE else None
