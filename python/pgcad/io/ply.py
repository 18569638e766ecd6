"""Binary little-endian PLY writer: shared vertices and triangles with a per-face
``shape_id`` (the node number of the shape in the selection, as in the glTF writer).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from pgcad.io import FormatError
from pgcad.io._meshing import GroupBy, collect, write_files
from pgcad.io.placement import place
from pgcad.shapelist import ShapeList

__all__ = ["write"]


def write(
    path: str | Path,
    shapes: ShapeList | Sequence[Any],
    *,
    group_by: GroupBy = None,
    center: bool | ArrayLike = False,
    y_up: bool = False,
    double: bool = False,
) -> Path:
    """Write the triangles of shapes as binary little-endian PLY.

    Elements: ``vertex`` (``x y z``, float or double; vertices shared by the faces that
    use the same model vertex) and ``face`` (``vertex_indices`` list, ``shape_id`` int:
    the node number, i.e. the position of the shape, or group, in the selection). The
    header's comments give each node's id (``comment shape <n> <id>``), the model CRS
    and origin.

    Parameters
    ----------
    path : str or Path
        Output ``.ply`` file.
    shapes : ShapeList
        The selection.
    group_by : str or callable, optional
        Group shapes into one ``shape_id`` (see :func:`pgcad.io.gltf.write`).
    center : bool or (3,) float
        Subtract the bounding-box centre (True), nothing (False) or a given point.
    y_up : bool
        Write ``(x, z, -y)`` instead of Z-up coordinates.
    double : bool
        Write vertex coordinates as double instead of float.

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
    >>> p = write(os.path.join(tempfile.mkdtemp(), "t.ply"), pgcad.ShapeList([f]))
    >>> p.read_bytes().split(b"end_header")[0].count(b"element")
    2
    """
    p = Path(path)
    sl = shapes if isinstance(shapes, ShapeList) else ShapeList(shapes)
    if len(sl) == 0:
        raise FormatError(f"cannot write {str(p)!r}: the selection of shapes is empty")
    em = collect(sl, group_by, what=repr(str(p)))
    mesh = em.mesh
    _uniq, first, inverse = np.unique(mesh.corner_vertex, return_index=True, return_inverse=True)
    pos, _n = place(mesh.vertices[first], mesh.normals[first], center, y_up)
    tri = inverse.reshape(-1)[mesh.triangles.astype(np.int64)]
    ft = "<f8" if double else "<f4"
    vert = pos.astype(ft)
    rec = np.zeros(len(tri), dtype=np.dtype([("n", "u1"), ("v", "<i4", 3), ("shape_id", "<i4")]))
    rec["n"] = 3
    rec["v"] = tri
    rec["shape_id"] = em.triangle_node
    model = em.model
    lines = [
        "ply",
        "format binary_little_endian 1.0",
        "comment pgcad export: shape_id = node number (shape or group in the selection)",
        f"comment crs {model.crs or 'none'}",
        "comment origin " + " ".join(repr(float(v)) for v in model.origin),
    ]
    lines += [f"comment shape {k} {i}" for k, i in enumerate(em.node_ids) if "\n" not in i]
    t = "double" if double else "float"
    lines += [
        f"element vertex {len(vert)}",
        f"property {t} x",
        f"property {t} y",
        f"property {t} z",
        f"element face {len(rec)}",
        "property list uchar int vertex_indices",
        "property int shape_id",
        "end_header",
    ]
    header = ("\n".join(lines) + "\n").encode("utf-8")
    with write_files([p]) as (f,):
        f.write(header)
        f.write(np.ascontiguousarray(vert).data.cast("B"))
        f.write(rec.data.cast("B"))
    return p
