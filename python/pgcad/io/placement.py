"""Placement of exported meshes: optional centring and the Z-up -> Y-up axis swap."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["place"]


def place(
    pos: ArrayLike, nrm: ArrayLike, center: bool | ArrayLike, y_up: bool
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Centred (optionally) and axis-converted positions and normals.

    Parameters
    ----------
    pos, nrm : (n, 3) float
        Positions and normals (Z up).
    center : bool or (3,) float
        True: subtract the bounding-box centre; False/None: nothing; a point: subtract it.
    y_up : bool
        Convert to Y up: ``(x, y, z) -> (x, z, -y)``.

    Returns
    -------
    pos, nrm : (n, 3) float64

    Examples
    --------
    >>> p, n = place([[0, 0, 0], [2, 4, 6]], [[0, 0, 1], [0, 0, 1]], True, True)
    >>> p.tolist(), n[0].tolist()
    ([[-1.0, -3.0, 2.0], [1.0, 3.0, -2.0]], [0.0, 1.0, -0.0])
    """
    p = np.asarray(pos, dtype=np.float64).reshape(-1, 3)
    n = np.asarray(nrm, dtype=np.float64).reshape(-1, 3)
    if center is True:
        c = (p.min(axis=0) + p.max(axis=0)) / 2.0 if len(p) else np.zeros(3)
    elif center is False or center is None:
        c = np.zeros(3)
    else:
        c = np.asarray(center, dtype=np.float64).reshape(3)
    q = p - c
    if y_up:
        q = np.stack([q[:, 0], q[:, 2], -q[:, 1]], axis=1)
        n = np.stack([n[:, 0], n[:, 2], -n[:, 1]], axis=1)
    return q, n
