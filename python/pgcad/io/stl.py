"""Binary STL writer: every triangle of the selected shapes' faces.

STL has no units, materials or labels; coordinates are the model's local ones (Z up),
optionally centred.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from pgcad.io import FormatError
from pgcad.io._meshing import collect, write_files
from pgcad.io.placement import place
from pgcad.shapelist import ShapeList

__all__ = ["write"]

_RECORD = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")], align=False)


def write(
    path: str | Path,
    shapes: ShapeList | Sequence[Any],
    *,
    center: bool | ArrayLike = False,
    y_up: bool = False,
) -> Path:
    """Write the triangles of shapes as binary STL.

    Parameters
    ----------
    path : str or Path
        Output ``.stl`` file.
    shapes : ShapeList
        The selection (its faces are triangulated in one batch).
    center : bool or (3,) float
        Subtract the bounding-box centre (True), nothing (False) or a given point.
    y_up : bool
        Write ``(x, z, -y)`` instead of pgcad's Z-up ``(x, y, z)``.

    Returns
    -------
    Path

    Raises
    ------
    FormatError
        Empty selection, no faces, or an unwritable path (nothing is left behind).

    Examples
    --------
    >>> import pgcad, tempfile, os
    >>> with pgcad.Model():
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0),
    ...                               pgcad.Vertex(0, 1)], closed=True))
    >>> p = write(os.path.join(tempfile.mkdtemp(), "t.stl"), pgcad.ShapeList([f]))
    >>> os.path.getsize(p)  # 80 + 4 + 50 per triangle
    134
    """
    p = Path(path)
    sl = shapes if isinstance(shapes, ShapeList) else ShapeList(shapes)
    if len(sl) == 0:
        raise FormatError(f"cannot write {str(p)!r}: the selection of shapes is empty")
    em = collect(sl, what=repr(str(p)))
    mesh = em.mesh
    pos, nrm = place(mesh.vertices, mesh.normals, center, y_up)
    tri = mesh.triangles.astype(np.int64)
    rec = np.zeros(len(tri), dtype=_RECORD)
    rec["normal"] = nrm[tri[:, 0]]
    rec["v"] = pos[tri]
    header = b"pgcad binary STL".ljust(80, b" ")
    with write_files([p]) as (f,):
        f.write(header)
        f.write(struct.pack("<I", len(tri)))
        f.write(rec.data.cast("B"))
    return p
