"""Wavefront OBJ + MTL writer, with a ``<name>.labels.json`` sidecar of the labels.

* One group ``g <name>`` per node (a shape, or a group of shapes with ``group_by``);
  ``<name>`` is the node id (``Shell#12``) with whitespace and ``#`` replaced by ``_``.
* ``usemtl`` per material (``Kd Ka Ks Ns d illum`` and ``map_Kd`` for textures, whose
  images are written beside the OBJ as ``<stem>_<material>.png|jpg``).
* Shared ``v`` (one per model vertex), one ``vn`` per face, one ``vt`` per face corner
  when the model has UVs or a material is textured. Faces without holes are written as
  polygons, faces with holes as their triangles.
* ``<stem>.labels.json``: ``{group name: [label, ...]}`` (the labels of each node).

All files are written atomically together.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pgcad import _core
from pgcad.io import FormatError
from pgcad.io._meshing import GroupBy, collect, json_strings, write_files
from pgcad.io.images import texture_image
from pgcad.io.naming import output_name, output_names, output_stem
from pgcad.material import Material
from pgcad.shapelist import ShapeList

__all__ = ["write"]


def _flat(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rows of coordinates as one contiguous float64 array (what the Rust encoders take)."""
    return np.ascontiguousarray(a, dtype=np.float64).reshape(-1)


def write(
    path: str | Path,
    shapes: ShapeList | Sequence[Any],
    *,
    group_by: GroupBy = None,
    center: bool | ArrayLike = False,
    y_up: bool = True,
    precision: int = 6,
) -> Path:
    """Write shapes as Wavefront OBJ with an MTL library and a labels sidecar.

    Parameters
    ----------
    path : str or Path
        Output ``.obj`` file; ``<stem>.mtl``, ``<stem>.labels.json`` and texture images
        are written beside it.
    shapes : ShapeList
        The selection: one group per shape (shapes without faces are left out).
    group_by : str or callable, optional
        Group shapes into one ``g`` (see :func:`pgcad.io.gltf.write`).
    center : bool or (3,) float
        Subtract the bounding-box centre (True), nothing (False) or a given local point.
    y_up : bool
        Write ``(x, z, -y)`` (the usual OBJ convention, Y up) instead of pgcad's Z-up.
    precision : int
        Decimals of coordinates.

    Returns
    -------
    Path

    Raises
    ------
    FormatError
        Empty selection, no faces, unreadable texture, or an unwritable path (no file is
        left behind).

    Examples
    --------
    >>> import pgcad, tempfile, os
    >>> with pgcad.Model():
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0),
    ...                               pgcad.Vertex(0, 1)], closed=True))
    >>> f.add_label(Kind="roof")
    >>> p = write(os.path.join(tempfile.mkdtemp(), "t.obj"), pgcad.ShapeList([f]))
    >>> [ln for ln in p.read_text().splitlines() if ln[:2] in ("g ", "f ")]
    ['g Face_0', 'f 1//1 2//1 3//1']
    >>> (p.parent / "t.labels.json").read_text()
    '{"Face_0":[{"Kind":"roof"}]}'
    """
    p = Path(path)
    sl = shapes if isinstance(shapes, ShapeList) else ShapeList(shapes)
    if len(sl) == 0:
        raise FormatError(f"cannot write {str(p)!r}: the selection of shapes is empty")
    em = collect(sl, group_by, what=repr(str(p)), holes_only=True)  # others: polygons
    model, mesh = em.model, em.mesh
    stem = output_stem(p)
    mtl_path = p.with_name(stem + ".mtl")
    labels_path = p.with_name(stem + ".labels.json")

    # -- the body: v, vn, vt and f lines streamed by one Rust call (C's %.Nf, digit for
    # digit), written below through the file in chunks of a few hundred kilobytes --------
    prec = int(precision)
    if not 0 <= prec <= 17:
        raise FormatError(f"cannot write {str(p)!r}: precision must be 0..17, got {precision!r}")
    head = [
        "# pgcad OBJ export",
        f"# crs {model.crs or 'none'}",
        "# origin " + " ".join(repr(float(v)) for v in model.origin),
        f"mtllib {mtl_path.name}",
    ]
    woff = model.f_woff.view()
    i64 = np.int64
    body: dict[str, Any] = dict(  # the arguments of _core.obj_text after `write`
        pos=_flat(model.pos.view()),
        corner_vertex=np.ascontiguousarray(mesh.corner_vertex, dtype=i64),
        shift=_shift(model.pos.view(), mesh.corner_vertex, center),
        y_up=bool(y_up),
        decimals=prec,
        normals=_flat(mesh.face_normals),
        uv=None if em.uv is None else _flat(em.uv),
        corner_face=np.ascontiguousarray(mesh.corner_face, dtype=i64),
        rings=(woff[em.faces + 1] - woff[em.faces]).astype(i64),  # 1: a polygon record
        triangles=mesh.triangles.reshape(-1).astype(i64),
        triangle_face=np.ascontiguousarray(mesh.triangle_face, dtype=i64),
    )

    # -- groups and materials: `g` (on a new group) and `usemtl` before each primitive --
    gnames = output_names(em.node_ids)
    mtaken: set[str] = set()
    mnames = [output_name(m.name, mtaken) for m in em.materials]
    heads: dict[str, Any] = dict(
        groups=gnames,
        materials=mnames,
        prim_node=np.ascontiguousarray(em.prim_node, dtype=i64),
        prim_material=np.ascontiguousarray(em.prim_material, dtype=i64),
        prim_face=np.ascontiguousarray(em.prim_faces[:-1], dtype=i64),
    )

    # -- MTL and textures -----------------------------------------------------------------------
    tex_files: list[tuple[Path, bytes]] = []
    mtl = ["# pgcad MTL"]
    for m, name in zip(em.materials, mnames, strict=True):
        mtl += _mtl_entry(m, name)
        if m.texture is not None:
            data, mime = texture_image(m.texture)
            tp = p.with_name(f"{stem}_{name}." + ("png" if mime == "image/png" else "jpg"))
            tex_files.append((tp, data))
            mtl.append(f"map_Kd {tp.name}")
        mtl.append("")
    keys = json_strings(gnames)
    labels_text = (
        "{" + ",".join(f"{k}:{v}" for k, v in zip(keys, em.node_labels_json, strict=True)) + "}"
    )
    paths = [*(t[0] for t in tex_files), mtl_path, labels_path, p]
    with write_files(paths) as files:
        for f, (_tp, data) in zip(files, tex_files, strict=False):
            f.write(data)
        n = len(tex_files)
        files[n].write("\n".join(mtl).encode("utf-8"))
        files[n + 1].write(labels_text.encode("utf-8"))
        out = files[n + 2]
        out.write(("\n".join(head) + "\n").encode("utf-8"))
        try:
            _core.obj_text(out.write, **body, **heads)
        except ValueError as e:  # the arrays are consistent: a coordinate is not finite
            raise FormatError(f"cannot write {str(p)!r}: {e}") from e
    return p


def _shift(
    pos: NDArray[np.float64], corner_vertex: NDArray[np.int64], center: bool | ArrayLike
) -> NDArray[np.float64]:
    """What :func:`pgcad.io.placement.place` subtracts from the corners' positions: the
    centre of their bounding box (``center`` True), nothing (False or None) or the point
    ``center``; ``(3,) float64``.

    Examples
    --------
    >>> pos = np.array([[0.0, 0, 0], [2, 4, 6], [9, 9, 9]])
    >>> _shift(pos, np.array([0, 1, 0]), True).tolist(), _shift(pos, np.array([0]), False)
    ([1.0, 2.0, 3.0], array([0., 0., 0.]))
    """
    if center is True:
        # place(pos[used]) with used the distinct corner vertices: the same box
        p = pos[np.asarray(corner_vertex, dtype=np.intp)]
        return (p.min(axis=0) + p.max(axis=0)) / 2.0 if len(p) else np.zeros(3)
    if center is False or center is None:
        return np.zeros(3)
    return np.asarray(center, dtype=np.float64).reshape(3).copy()


def _mtl_entry(m: Material, name: str) -> list[str]:
    r, g, b, a = m.base_color
    return [
        f"newmtl {name}",
        f"Ka {m.ambient * r:.6f} {m.ambient * g:.6f} {m.ambient * b:.6f}",
        f"Kd {r:.6f} {g:.6f} {b:.6f}",
        f"Ks {m.specular:.6f} {m.specular:.6f} {m.specular:.6f}",
        f"Ns {m.shininess:.6f}",
        f"d {a:.6f}",
        "illum 2",
    ]
