"""Typed stub of the Rust extension module ``pgcad._core`` (crate ``pgcad-py``)."""

import numpy as np
from numpy.typing import NDArray

__version__: str

def triangulate_batch(
    coords: NDArray[np.float64],
    ring_offsets: NDArray[np.int64],
    poly_offsets: NDArray[np.int64],
) -> tuple[NDArray[np.uint32], NDArray[np.int64]]:
    """Ear-clip many 2D polygons with holes.

    ``coords`` is ``(2 * n_vertices,)`` interleaved x, y; ``ring_offsets`` ``(n_rings + 1,)``
    CSR into vertices; ``poly_offsets`` ``(n_polys + 1,)`` CSR into rings (outer ring first).
    Returns the flat triangle vertex indices ``(3 * n_triangles,)`` and per polygon the CSR
    offsets into triangles ``(n_polys + 1,)``.
    """

def unique_first(ids: NDArray[np.int64], bound: int) -> NDArray[np.int64]:
    """Positions of the first occurrence of each distinct id in ``0..bound``, in order."""

# --- skeleton section (pgcad_core::skeleton) ---
