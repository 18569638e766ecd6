"""Scopes (paper section 3.2): an oriented, sized box attached to every shape."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad._arrays import csr_gather
from pgcad.geometry import cross, normalize
from pgcad.measure import expand
from pgcad.vector import Vector

if TYPE_CHECKING:
    from pgcad.shapelist import ShapeList
    from pgcad.topology.shape import Shape

__all__ = ["Scope", "scope_of", "scopes"]


@dataclass(frozen=True)
class Scope:
    """An origin and three unit axes with sizes: the box ``origin + [0,sx]x + [0,sy]y + [0,sz]z``.

    For a face, ``x`` runs along its first edge, ``z`` is its normal and the sizes are its
    bounding rectangle in that frame (``sz = 0``); shells and solids use the frame of their
    first face; edges run along themselves; compounds and vertices use the world axes.

    Examples
    --------
    >>> import pgcad
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(4, 0), pgcad.Vertex(4, 2),
    ...                pgcad.Vertex(0, 2)], closed=True))
    >>> f.scope.size, f.scope.x, f.scope.z
    ((4.0, 2.0, 0.0), Vector(1.0, 0.0, 0.0), Vector(0.0, 0.0, 1.0))
    """

    origin: Vector
    x: Vector
    y: Vector
    z: Vector
    size: tuple[float, float, float]

    def to_local(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """World points in scope coordinates (metres along x, y, z from the origin).

        Parameters
        ----------
        points : ndarray, shape (n, 3)
            World points.

        Returns
        -------
        ndarray, shape (n, 3)

        Examples
        --------
        >>> import pgcad
        >>> with pgcad.Model():  # a model of its own
        ...     ring = [pgcad.Vertex(x, y) for x, y in [(1, 0), (5, 0), (5, 2), (1, 2)]]
        ...     f = pgcad.Face(pgcad.Wire(ring, closed=True))
        >>> f.scope.to_local(np.array([[5.0, 2.0, 0.0]]))
        array([[4., 2., 0.]])
        """
        axes = np.array([self.x, self.y, self.z])
        return (np.asarray(points, dtype=float) - np.asarray(self.origin)) @ axes.T


def scope_of(shape: Shape) -> Scope:
    """The scope of one shape.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model():  # a model of its own
    ...     ring = [pgcad.Vertex(x, y) for x, y in [(1, 0), (5, 0), (5, 2), (1, 2)]]
    ...     f = pgcad.Face(pgcad.Wire(ring, closed=True))
    >>> s = scope_of(f)
    >>> s.origin, s.size
    (Vector(1.0, 0.0, 0.0), (4.0, 2.0, 0.0))
    """
    o, axes, size = scopes(shape.as_list())
    return Scope(
        Vector(o[0]),
        Vector(axes[0, 0]),
        Vector(axes[0, 1]),
        Vector(axes[0, 2]),
        (float(size[0, 0]), float(size[0, 1]), float(size[0, 2])),
    )


def scopes(
    shapes: ShapeList,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Vectorized scopes of many shapes.

    Parameters
    ----------
    shapes : ShapeList
        Shapes of one model, any types.

    Returns
    -------
    origins : ndarray, shape (n, 3)
    axes : ndarray, shape (n, 3, 3)
        Unit axes, rows x, y, z.
    sizes : ndarray, shape (n, 3)

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model():  # a model of its own
    ...     ring = [pgcad.Vertex(x, y) for x, y in [(1, 0), (5, 0), (5, 2), (1, 2)]]
    ...     f = pgcad.Face(pgcad.Wire(ring, closed=True))
    >>> origins, axes, sizes = scopes(pgcad.ShapeList([f]))
    >>> origins, sizes
    (array([[1., 0., 0.]]), array([[4., 2., 0.]]))
    """
    m = shapes.model
    t, idx = shapes.types, shapes.indices
    n = len(idx)
    pos = m.pos.view()
    anchor = np.zeros((n, 3))
    axes = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    # Frame of the first face for faces, shells, solids.
    ff = np.full(n, -1, dtype=np.int64)
    sel = np.flatnonzero(t == 3)
    ff[sel] = idx[sel]
    for st, target in ((4, 3), (5, 3)):
        sel = np.flatnonzero(t == st)
        if len(sel):
            faces, owner = expand(m, t[sel], idx[sel], target)
            first = np.searchsorted(owner, np.arange(len(sel)))
            ok = first < len(owner)
            ff[sel[ok]] = faces[first[ok]]
    has_face = np.flatnonzero(ff >= 0)
    if len(has_face):
        w = m.f_w.view()[m.f_woff.view()[ff[has_face]]]
        v, o = csr_gather(m.w_voff.view(), m.w_v.view(), w)
        first = np.searchsorted(o, np.arange(len(w)))
        p0, p1 = pos[v[first]], pos[v[first + 1]]
        z = m.f_normal.view()[ff[has_face]]
        x = normalize(p1 - p0)
        anchor[has_face] = p0
        axes[has_face] = np.stack([x, cross(z, x), z], axis=1)
    # Edges and wires: x along the first edge, z up (or any perpendicular).
    for st in (1, 2):
        sel = np.flatnonzero(t == st)
        if not len(sel):
            continue
        if st == 1:
            e = m.ev.view()[idx[sel]]
        else:
            ed, o = csr_gather(m.w_eoff.view(), m.w_e.view(), idx[sel])
            e = m.ev.view()[ed[np.searchsorted(o, np.arange(len(sel)))]]
        p0, p1 = pos[e[:, 0]], pos[e[:, 1]]
        x = normalize(p1 - p0)
        up = np.where(np.abs(x[:, 2:3]) > 0.9, [[1.0, 0, 0]], [[0, 0, 1.0]])
        y = normalize(cross(up, x))
        anchor[sel] = p0
        axes[sel] = np.stack([x, y, cross(x, y)], axis=1)
    # Box of all vertices in each frame (one Rust pass: no per-vertex frame gathered)
    verts, owner = expand(m, t, idx, 0)
    lo_f, hi_f = _core.scope_bounds(
        axes.reshape(-1), anchor.reshape(-1), np.ascontiguousarray(pos).reshape(-1),
        np.asarray(verts, dtype=np.int64), np.asarray(owner, dtype=np.int64),
    )  # fmt: skip
    lo, hi = lo_f.reshape(n, 3), hi_f.reshape(n, 3)
    lo[~np.isfinite(lo)] = 0
    hi[~np.isfinite(hi)] = 0
    size = hi - lo
    size[np.abs(size) < 1e-12] = 0.0
    origin = anchor + np.einsum("ni,nij->nj", lo, axes)
    return origin, axes, size
