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
from pgcad.io.placement import place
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

    # -- vertices, normals, uvs (one Rust call per block: C's %.Nf, digit for digit) -------
    prec = int(precision)
    if not 0 <= prec <= 17:
        raise FormatError(f"cannot write {str(p)!r}: precision must be 0..17, got {precision!r}")
    used, inverse = _vertex_numbers(mesh.corner_vertex, len(model.pos))
    pos, _ = place(model.pos.view()[used], np.zeros((0, 3)), center, y_up)
    k = len(em.faces)
    cf = mesh.corner_face
    _, fn = place(np.zeros((0, 3)), mesh.face_normals, False, y_up)  # one per face
    head = [
        "# pgcad OBJ export",
        f"# crs {model.crs or 'none'}",
        "# origin " + " ".join(repr(float(v)) for v in model.origin),
        f"mtllib {mtl_path.name}",
    ]
    has_uv = em.uv is not None
    try:
        blocks = [
            ("\n".join(head) + "\n").encode("utf-8"),
            _core.fixed_lines(_flat(pos), 3, prec, "v "),
            _core.fixed_lines(_flat(fn), 3, 6, "vn "),
        ]
        if em.uv is not None:
            blocks.append(_core.fixed_lines(_flat(em.uv), 2, 6, "vt "))
    except ValueError as e:
        raise FormatError(f"cannot write {str(p)!r}: a coordinate is not finite ({e})") from e

    # -- face records: polygons (no holes) or triangles (faces with holes), face by face ---
    woff = model.f_woff.view()
    poly = (woff[em.faces + 1] - woff[em.faces]) == 1
    vi = inverse.reshape(-1).astype(np.int64) + 1
    cpf = np.bincount(cf, minlength=k)
    tsel = np.flatnonzero(~poly[mesh.triangle_face])
    poly_f = np.flatnonzero(poly)
    src = np.concatenate(  # corners of every record, polygons first, then triangles
        [np.flatnonzero(poly[cf]), mesh.triangles[tsel].reshape(-1).astype(np.int64)]
    )
    rec_face = np.concatenate([poly_f, mesh.triangle_face[tsel].astype(np.int64)])
    rec_len = np.concatenate([cpf[poly_f], np.full(len(tsel), 3, dtype=np.int64)])
    rec_start = np.cumsum(rec_len) - rec_len
    order = np.argsort(rec_face, kind="stable")
    rec_face, rec_len, rec_start = rec_face[order], rec_len[order], rec_start[order]
    offsets = np.concatenate([[0], np.cumsum(rec_len)]).astype(np.int64)
    corners = src[np.repeat(rec_start - offsets[:-1], rec_len) + np.arange(offsets[-1])]
    fields = [vi[corners], corners + 1 if has_uv else np.zeros(0, np.int64)]
    fields.append(np.repeat(rec_face, rec_len) + 1)

    # -- groups and materials --------------------------------------------------------------
    gnames = output_names(em.node_ids)
    mtaken: set[str] = set()
    mnames = [output_name(m.name, mtaken) for m in em.materials]
    prim_face_start = np.searchsorted(
        em.face_node * (len(em.materials) + 1) + em.face_material,
        em.prim_node * (len(em.materials) + 1) + em.prim_material,
    )
    heads = []
    prev = -1
    for node, mat in zip(em.prim_node.tolist(), em.prim_material.tolist(), strict=True):
        h = f"usemtl {mnames[mat]}"
        if node != prev:
            h = f"g {gnames[node]}\n" + h
            prev = node
        heads.append(h)
    at = np.searchsorted(rec_face, prim_face_start).astype(np.int64)
    blocks.append(_core.index_records("f ", offsets, fields, heads, at))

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
        for block in blocks:  # (not joined first: a copy of the whole file)
            files[n + 2].write(block)
    return p


def _vertex_numbers(
    corner_vertex: NDArray[np.int64], bound: int
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The distinct model vertices of the corners, ascending, and each corner's position
    among them: ``np.unique(corner_vertex, return_inverse=True)``, in O(n + bound) with a
    mark array when the model's ``bound`` vertices are not many more than the corners
    (no sort).

    Examples
    --------
    >>> used, inverse = _vertex_numbers(np.array([4, 1, 4, 2]), 6)
    >>> used.tolist(), inverse.tolist()
    ([1, 2, 4], [2, 0, 2, 1])
    """
    cv = np.asarray(corner_vertex, dtype=np.intp)
    if bound > 4 * len(cv):
        used, inverse = np.unique(cv, return_inverse=True)
        return used.astype(np.int64), inverse.reshape(-1).astype(np.int64)
    mark = np.zeros(bound, dtype=bool)
    mark[cv] = True
    rank = np.cumsum(mark, dtype=np.int64) - 1
    return np.flatnonzero(mark).astype(np.int64), rank[cv]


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
