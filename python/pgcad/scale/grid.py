"""The tile grid of a tiled run: square cells in the output CRS, each with a halo.

A run over a large input is cut into tiles of ``size`` metres on a grid anchored at the
frame's origin (so tile keys do not depend on which features a file happens to hold).
Each feature belongs to exactly one tile: the one holding its footprint's centroid. A
tile is generated from its own features plus every feature within ``halo`` metres of it
(the context: neighbours for shared walls, roads for street fronts, roof orientation), and
writes only its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["TileGrid", "TileKey"]

#: A tile's grid position ``(ix, iy)``: it covers ``[ix*size, (ix+1)*size)`` in local x.
TileKey = tuple[int, int]


@dataclass(frozen=True)
class TileGrid:
    """Square tiles of ``size`` metres in the local frame, read with a ``halo``.

    Parameters
    ----------
    size : float
        Tile edge in metres (local frame of the output CRS).
    halo : float
        Context distance in metres read around each tile.

    Examples
    --------
    >>> g = TileGrid(500.0, halo=150.0)
    >>> g.keys_of([[10.0, -10.0], [499.9, 0.0], [500.0, 0.0]]).tolist()
    [[0, -1], [0, 0], [1, 0]]
    >>> g.bounds((1, 0)), g.read_bounds((1, 0))
    ((500.0, 0.0, 1000.0, 500.0), (350.0, -150.0, 1150.0, 650.0))
    >>> g.name((-2, 3))
    'm2_3'
    """

    size: float
    halo: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.size) and self.size > 0):
            raise ValueError(f"tile size must be a positive number of metres, got {self.size!r}")
        if not (math.isfinite(self.halo) and self.halo >= 0):
            raise ValueError(f"tile halo must be a non-negative distance, got {self.halo!r}")

    def keys_of(self, xy: ArrayLike) -> NDArray[np.int64]:
        """``(n, 2) int64``: the key of the tile holding each point ``(n, 2)``.

        Examples
        --------
        >>> TileGrid(10.0).keys_of([[5.0, -5.0]]).tolist()
        [[0, -1]]
        """
        p = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        return np.floor(p / self.size).astype(np.int64)

    def bounds(self, key: TileKey) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of a tile (half-open on the max sides).

        Examples
        --------
        >>> TileGrid(10.0).bounds((2, -1))
        (20.0, -10.0, 30.0, 0.0)
        """
        ix, iy = key
        s = self.size
        return (ix * s, iy * s, (ix + 1) * s, (iy + 1) * s)

    def read_bounds(self, key: TileKey) -> tuple[float, float, float, float]:
        """The tile's bounds grown by the halo: what a tile reads.

        Examples
        --------
        >>> TileGrid(10.0, halo=1.0).read_bounds((0, 0))
        (-1.0, -1.0, 11.0, 11.0)
        """
        x0, y0, x1, y1 = self.bounds(key)
        h = self.halo
        return (x0 - h, y0 - h, x1 + h, y1 + h)

    def covering(self, bounds: ArrayLike) -> list[TileKey]:
        """Every tile key meeting ``(xmin, ymin, xmax, ymax)``, row by row.

        Examples
        --------
        >>> TileGrid(10.0).covering((5, 5, 15, 8))
        [(0, 0), (1, 0)]
        """
        x0, y0, x1, y1 = (float(v) for v in np.asarray(bounds, dtype=float).reshape(4))
        lo = self.keys_of([[x0, y0]])[0]
        hi = self.keys_of([[x1, y1]])[0]
        return [
            (int(ix), int(iy))
            for iy in range(int(lo[1]), int(hi[1]) + 1)
            for ix in range(int(lo[0]), int(hi[0]) + 1)
        ]

    @staticmethod
    def name(key: TileKey) -> str:
        """A file-name-safe name of a tile key (``m`` for minus).

        Examples
        --------
        >>> TileGrid.name((3, -12))
        '3_m12'
        """
        return "_".join(str(v).replace("-", "m") for v in key)
