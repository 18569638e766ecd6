"""The glTF 2.0 / GLB writer (:func:`write`)."""

from __future__ import annotations

import base64
import json
import struct
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pgcad import _core
from pgcad.instancing import find_instances
from pgcad.io import FormatError
from pgcad.io._meshing import (
    ExportMesh,
    GroupBy,
    collect,
    fill_template,
    json_strings,
    write_files,
)
from pgcad.io.gltf.buffers import (
    ARRAY_BUFFER,
    BIN_CHUNK,
    ELEMENT_ARRAY_BUFFER,
    FLOAT,
    GLB_MAGIC,
    JSON_CHUNK,
    UINT16,
    UINT32,
    Buffer,
    document_bytes,
    write_parts,
)
from pgcad.io.gltf.instances import EXTENSIONS, dumps, instance_parts
from pgcad.io.gltf.materials import material_json
from pgcad.io.gltf.metadata import LABELS_PROP, epsg_code, structural_metadata
from pgcad.io.images import texture_image
from pgcad.io.naming import output_stem
from pgcad.shapelist import ShapeList

#: Above this many nodes :func:`write` merges them into one mesh by default (viewers
#: slow down with one draw call and one scene node per shape; the JSON grows with them).
MERGE_ABOVE = 5000


# ----------------------------------------------------------------------------- writer
def _node_count(shapes: ShapeList, group_by: GroupBy) -> int:
    """Upper bound of the nodes of a selection (its shapes; fewer when grouped)."""
    if group_by is None or callable(group_by):
        return len(shapes)
    vals = shapes.label_values(group_by)
    known = [v for v in np.asarray(vals, dtype=object).tolist() if v is not None]
    try:
        distinct = len(set(known))
    except TypeError:  # unhashable values (lists): count them all
        distinct = len(known)
    return distinct + (len(vals) - len(known))


def _features_per_primitive(em: ExportMesh) -> NDArray[np.int64]:
    """``(p,)`` number of distinct nodes (features) in each primitive."""
    if not em.merged:
        return np.ones(len(em.prim_node), dtype=np.int64)
    fn = em.face_node
    pf = em.prim_faces
    new = np.r_[True, fn[1:] != fn[:-1]]
    new[pf[:-1][pf[:-1] < len(fn)]] = True  # faces are sorted by (material, node)
    c = np.r_[0, np.cumsum(new)]
    return c[pf[1:]] - c[pf[:-1]]


def _build(
    shapes: ShapeList,
    *,
    merge: bool | None = None,
    group_by: GroupBy = None,
    center: bool | ArrayLike = True,
    features: bool = True,
    double_sided: bool = True,
    image_uris: bool = False,
    what: str = "glTF",
    positions: NDArray[np.float64] | None = None,
    instancing: bool = True,
) -> tuple[dict[str, Any], dict[str, str], Buffer]:
    """The glTF JSON document (without its big arrays), the JSON text of the arrays
    ``accessors``, ``meshes`` and ``nodes``, and the binary buffer (see :func:`write`)."""
    if merge is None:
        merge = _node_count(shapes, group_by) > MERGE_ABOVE
    inst, skip = None, None
    if instancing and merge:
        inst = find_instances(shapes.model, shapes.types, shapes.indices, positions=positions)
        skip = inst.prototype >= 0
        if not skip.any():
            inst, skip = None, None
        elif skip.all():  # the merged mesh needs a face of its own: keep one shape
            skip[0] = False
    em = collect(shapes, group_by, what=what, merge=merge, skip=skip)
    if merge and em.n_nodes > 2**24:
        raise FormatError(f"cannot write {what}: more than 2^24 shapes in one merged mesh")
    model = em.model
    mesh = em.mesh
    n_nodes = em.n_nodes
    pc, pt = em.prim_corners, em.prim_triangles
    # positions, normals and feature ids per corner in one pass (UVs in another), with
    # the per-primitive bounds of the float64 positions; rounding to float32 is
    # monotonic, so the bounds of the written float32 data follow exactly from them
    # (float64 arithmetic rounded once to float32; node numbers < 2^24 are exact)
    features = merge or (features and n_nodes <= 2**24)
    if center is True:  # plan centre; heights stay as they are (ground at y = 0)
        pos = (
            mesh.vertices if positions is None else _positions(positions, mesh.corner_vertex, what)
        )
        lo = np.minimum.reduceat(pos, pc[:-1], axis=0)
        hi = np.maximum.reduceat(pos, pc[:-1], axis=0)
        lo_all, hi_all = lo.min(axis=0), hi.max(axis=0)
        if inst is not None and skip is not None:
            lo_all, hi_all = np.fmin(lo_all, inst.lo), np.fmax(hi_all, inst.hi)
        c = (lo_all + hi_all) / 2.0
        c[2] = 0.0
        G, N, fid = _core.gltf_corners(
            np.ascontiguousarray(pos).reshape(-1), c, mesh.face_normals.reshape(-1),
            mesh.corner_face, em.face_node,
        )  # fmt: skip
    else:  # the centre is known: positions gathered, bounded and placed in one pass
        if center is False or center is None:
            c = np.zeros(3)
        else:
            c = np.asarray(center, dtype=np.float64).reshape(3)
        if positions is None:  # the model's own positions (finite: triangulated)
            G, N, fid, lo, hi = _placed_corners(em, em.model.pos.view(), c, what, check=False)
        else:
            G, N, fid, lo, hi = _placed_corners(em, positions, c, what, check=True)
    buf = Buffer()
    bv_pos = buf.view(G, byteStride=12, target=ARRAY_BUFFER)
    bv_nor = buf.view(N, byteStride=12, target=ARRAY_BUFFER)
    bv_uv = None
    if em.uv is not None:
        uv = _core.gltf_uvs(np.ascontiguousarray(em.uv, dtype=np.float64).reshape(-1))
        bv_uv = buf.view(uv, byteStride=8, target=ARRAY_BUFFER)
    bv_fid = None
    if features:
        bv_fid = buf.view(fid, byteStride=4, target=ARRAY_BUFFER)
    n_prim = len(em.prim_node)
    small = int(np.diff(pc).max()) <= 65535
    idx_type, isz = (UINT16, 2) if small else (UINT32, 4)
    # each primitive's corner indices from its first corner: a triangle's corners are in
    # its primitive (>= its first corner, < 2^32), so uint32 arithmetic is exact and the
    # result fits the index type (no int64 temporaries)
    local = np.empty(mesh.triangles.shape, dtype=np.uint16 if small else np.uint32)
    if n_prim <= 64:  # a merged mesh: a primitive per material, one subtraction each
        tri = mesh.triangles
        for p, (a, b) in enumerate(zip(pt[:-1].tolist(), pt[1:].tolist(), strict=True)):
            np.subtract(tri[a:b], np.uint32(pc[p]), out=local[a:b], casting="unsafe")
    else:
        first = np.repeat(pc[:-1].astype(np.uint32), np.diff(pt))
        np.subtract(mesh.triangles, first[:, None], out=local, casting="unsafe")
    bv_idx = buf.view(local, target=ELEMENT_ARRAY_BUFFER)
    lo32 = (lo - c).astype(np.float32).astype(np.float64)
    hi32 = (hi - c).astype(np.float32).astype(np.float64)
    pmin_t = [lo32[:, 0].tolist(), lo32[:, 2].tolist(), (-hi32[:, 1]).tolist()]
    pmax_t = [hi32[:, 0].tolist(), hi32[:, 2].tolist(), (-lo32[:, 1]).tolist()]

    # -- materials, images -----------------------------------------------------------
    images: list[dict[str, Any]] = []
    textures: list[dict[str, Any]] = []
    tex_of: dict[int | str | bytes, int] = {}
    materials = []
    for m in em.materials:
        t = None
        if m.texture is not None:
            k = m.texture
            t = tex_of.get(k)
            if t is None:
                data, mime = texture_image(m.texture)
                if image_uris:
                    images.append(
                        {"uri": f"data:{mime};base64," + base64.b64encode(data).decode("ascii")}
                    )
                else:
                    images.append({"bufferView": buf.view(data), "mimeType": mime})
                textures.append({"sampler": 0, "source": len(images) - 1})
                t = tex_of[k] = len(textures) - 1
        materials.append(material_json(m, t, double_sided))

    # -- accessors and meshes: one primitive per (node, material), JSON text by template --
    n_prim = len(em.prim_node)
    c0 = pc[:-1]
    cnt = np.diff(pc)
    per = 3 + (bv_uv is not None) + (bv_fid is not None)
    acc_base = np.arange(n_prim, dtype=np.int64) * per
    # numbers used by several accessors are converted to text once
    off12 = list(map(str, (12 * c0).tolist()))
    cnts = list(map(str, cnt.tolist()))
    acc_cols: list[list[Any]] = [off12, cnts, *pmin_t, *pmax_t, off12, cnts]
    acc_tmpl = [
        f'{{"bufferView":{bv_pos},"byteOffset":%s,"componentType":{FLOAT},"count":%s,'
        '"type":"VEC3","min":[%.9g,%.9g,%.9g],"max":[%.9g,%.9g,%.9g]}',
        f'{{"bufferView":{bv_nor},"byteOffset":%s,"componentType":{FLOAT},"count":%s,'
        '"type":"VEC3"}',
    ]
    attrs = '"POSITION":%d,"NORMAL":%d'
    attr_cols: list[list[Any]] = [acc_base.tolist(), (acc_base + 1).tolist()]
    nxt = 2
    if bv_uv is not None:
        acc_tmpl.append(
            f'{{"bufferView":{bv_uv},"byteOffset":%d,"componentType":{FLOAT},'
            '"count":%s,"type":"VEC2"}'
        )
        acc_cols += [(8 * c0).tolist(), cnts]
        attrs += ',"TEXCOORD_0":%d'
        attr_cols.append((acc_base + nxt).tolist())
        nxt += 1
    ext = ""
    if bv_fid is not None:
        acc_tmpl.append(
            f'{{"bufferView":{bv_fid},"byteOffset":%d,"componentType":{FLOAT},'
            '"count":%s,"type":"SCALAR"}'
        )
        acc_cols += [(4 * c0).tolist(), cnts]
        attrs += ',"_FEATURE_ID_0":%d'
        attr_cols.append((acc_base + nxt).tolist())
        nxt += 1
        ext = (
            ',"extensions":{"EXT_mesh_features":{"featureIds":[{"featureCount":%d,'
            '"attribute":0,"propertyTable":0}]}}'
        )
    acc_tmpl.append(
        f'{{"bufferView":{bv_idx},"byteOffset":%d,"componentType":{idx_type},'
        '"count":%d,"type":"SCALAR"}'
    )
    acc_cols += [(3 * isz * pt[:-1]).tolist(), (3 * np.diff(pt)).tolist()]
    acc_txt = fill_template(",".join(acc_tmpl), acc_cols, ",")
    prim_tmpl = '{"attributes":{' + attrs + '},"indices":%d,"material":%d' + ext + "}"
    prim_cols = [*attr_cols, (acc_base + nxt).tolist(), em.prim_material.tolist()]
    if ext:
        prim_cols.append(_features_per_primitive(em).tolist())
    if merge:
        n_scene = 1
        mesh_txt = '{"primitives":[' + fill_template(prim_tmpl, prim_cols, ",") + "]}"
        node_txt = json.dumps(
            {
                "name": "pgcad",
                "mesh": 0,
                "extras": {
                    "pgcad": {
                        "id": "pgcad",
                        "type": "COMPOUND",
                        "labels": [],
                        "features": {
                            "count": n_nodes,
                            "propertyTable": 0,
                            "id": "id",
                            "type": "type",
                            "labels": LABELS_PROP,
                        },
                    }
                },
            },
            separators=(",", ":"),
        )
    else:
        n_scene = n_nodes
        names = json_strings(em.node_ids)
        if n_prim == n_nodes:
            mesh_txt = fill_template('{"primitives":[' + prim_tmpl + "]}", prim_cols, ",")
        else:
            prims = fill_template(prim_tmpl, prim_cols, None)
            b = em.node_prims.tolist()
            mesh_txt = ",".join(
                '{"primitives":[' + ",".join(prims[b[k] : b[k + 1]]) + "]}" for k in range(n_nodes)
            )
        node_txt = fill_template(
            '{"name":%s,"mesh":%d,"extras":{"pgcad":{"id":%s,"type":"%s","labels":%s}}}',
            [names, list(range(n_nodes)), names, em.node_types, em.node_labels_json],
            ",",
        )
    if inst is not None and skip is not None:
        n_acc = n_prim * per
        accs, meshes, inodes = instance_parts(
            em, inst, np.flatnonzero(skip), c, buf, n_acc, 1 if merge else n_nodes
        )
        acc_txt += "," + dumps(accs)
        mesh_txt += "," + dumps(meshes)
        node_txt += "," + dumps(inodes)
        n_scene += len(inodes)
    origin = (np.asarray(model.origin, dtype=np.float64) + c).tolist()
    place = {"origin": origin, "crs": model.crs, "epsg": epsg_code(model.crs)}
    doc: dict[str, Any] = {
        "asset": {
            "version": "2.0",
            "generator": f"pgcad {_version()}",
            "extras": {"pgcad": place},
        },
        "scene": 0,
        "scenes": [
            {
                "name": "pgcad",
                "nodes": list(range(n_scene)),
                "extras": {"pgcad": {"origin": origin, "crs": model.crs}},
            }
        ],
        "materials": materials,
    }
    if textures:
        doc["samplers"] = [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}]
        doc["textures"] = textures
        doc["images"] = images
    if features:
        doc["extensionsUsed"] = ["EXT_mesh_features", "EXT_structural_metadata"]
        if inst is not None:
            doc["extensionsUsed"] += EXTENSIONS
        doc["extensions"] = {"EXT_structural_metadata": structural_metadata(em, buf)}
    doc["bufferViews"] = buf.views
    doc["buffers"] = [{"byteLength": buf.padded_size()}]
    big = {"accessors": acc_txt, "meshes": mesh_txt, "nodes": node_txt}
    return doc, big, buf


def _version() -> str:
    import pgcad

    return str(pgcad.__version__)


def _placed_corners(
    em: ExportMesh, positions: NDArray[np.float64], c: NDArray[np.float64], what: str, check: bool
) -> tuple[
    NDArray[np.float32],
    NDArray[np.float32],
    NDArray[np.float32],
    NDArray[np.float64],
    NDArray[np.float64],
]:
    """glTF positions, normals and feature ids of the corners of ``em`` at rows
    ``positions`` ``(m, 3)`` of their vertices, moved by ``-c`` and turned Y-up, and each
    primitive's float64 bounds ``(p, 3)`` (numpy's ``reduceat`` values: recomputed by it
    for a primitive whose bound is a zero, where the sign of a zero depends on the order)."""
    mesh = em.mesh
    cv = mesh.corner_vertex
    if check:
        if positions.ndim != 2 or positions.shape[1] != 3:
            raise FormatError(
                f"cannot write {what}: positions must be (n, 3), not {positions.shape}"
            )
        if len(cv) and int(cv.max()) >= len(positions):
            raise FormatError(
                f"cannot write {what}: positions has {len(positions)} rows, the model's "
                f"vertex {int(cv.max())} is used"
            )
    pc = em.prim_corners
    G, N, fid, lo, hi, finite = _core.gltf_placed_corners(
        np.ascontiguousarray(positions, dtype=np.float64).reshape(-1), cv, c,
        mesh.face_normals.reshape(-1), mesh.corner_face, em.face_node, pc,
    )  # fmt: skip
    if not finite:
        raise FormatError(f"cannot write {what}: positions of used vertices are not finite")
    lo, hi = lo.reshape(-1, 3), hi.reshape(-1, 3)
    zero = np.flatnonzero(((lo == 0.0) | (hi == 0.0)).any(axis=1))
    for p in zero.tolist():
        pos = np.take(positions, cv[pc[p] : pc[p + 1]], axis=0)
        lo[p] = np.minimum.reduceat(pos, [0], axis=0)[0]
        hi[p] = np.maximum.reduceat(pos, [0], axis=0)[0]
    return G, N, fid, lo, hi


def _positions(
    positions: NDArray[np.float64], corner_vertex: NDArray[np.int64], what: str
) -> NDArray[np.float64]:
    """The corners' positions taken from ``positions`` (one row per model vertex)."""
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise FormatError(f"cannot write {what}: positions must be (n, 3), not {positions.shape}")
    if len(corner_vertex) and int(corner_vertex.max()) >= len(positions):
        raise FormatError(
            f"cannot write {what}: positions has {len(positions)} rows, the model's "
            f"vertex {int(corner_vertex.max())} is used"
        )
    out = np.take(positions, corner_vertex, axis=0)  # (row gathers: faster than [])
    if not np.isfinite(out).all():
        raise FormatError(f"cannot write {what}: positions of used vertices are not finite")
    return out


def write(
    path: str | Path,
    shapes: ShapeList | Sequence[Any],
    *,
    group_by: GroupBy = None,
    center: bool | ArrayLike = True,
    features: bool = True,
    double_sided: bool = True,
    embed: bool = True,
    merge: bool | None = None,
    positions: ArrayLike | None = None,
    instancing: bool = True,
) -> Path:
    """Write shapes as GLB (``.glb``) or glTF 2.0 JSON (``.gltf``).

    Parameters
    ----------
    path : str or Path
        Output; the suffix chooses GLB (binary, one file) or glTF (JSON).
    shapes : ShapeList
        The selection: one node per shape (shapes without faces are left out).
    group_by : str or callable, optional
        A label key (e.g. ``"BuildingId"``) or ``callable(shape) -> value``: shapes with
        the same value share one node; its labels are the first shape's labels plus
        ``{key: value}`` (``{"Group": value}`` for a callable), its id ``str(value)``,
        its type ``"COMPOUND"``.
    center : bool or (3,) float
        Local origin of the written coordinates: the plan centre of the bounding box at
        height 0, so the ground stays at y = 0 (True), the model's local origin (False)
        or a given local point. Its world position goes into the scene extras and,
        with the CRS and its EPSG code, into ``asset.extras.pgcad`` (no ``CESIUM_RTC``).
    features : bool
        Write EXT_mesh_features / EXT_structural_metadata (per-node feature ids and a
        property table of the labels).
    double_sided : bool
        Mark materials double sided (open surfaces stay visible from behind).
    embed : bool
        ``.gltf`` only: buffer and images as data URIs (True) or in a ``<stem>.bin``
        sidecar written beside it (False).
    merge : bool or None
        Write every shape into one mesh (one node, one primitive per material) instead of
        a node per shape. Each shape stays a feature: its corners carry its feature id
        (``_FEATURE_ID_0``) and the property table row of that id holds its ``id``,
        ``type``, latest label values and, in ``pgcad_labels``, its whole label list as
        JSON; the node's extras say so (``{"pgcad": {"features": {...}}}``). :func:`read`
        and the viewer split such a mesh back into its shapes. A city of 10^5 buildings
        loads and draws much faster this way. None (default): merge when there are more
        than :data:`MERGE_ABOVE` nodes.
    positions : (m, 3) float, optional
        Positions (local frame, Z up) of the model's m vertices to write instead of
        the model's own, e.g. the 3D Tiles writer's exactly projected ones
        (:func:`pgcad.io.tiles3d.frame_positions`); normals stay the model's.
        Instances are then checked against these positions (their matrices fitted).
    instancing : bool
        In a merged mesh, write shapes that are verified placed copies of one prototype
        (:class:`~pgcad.Insert`'s copies, see :mod:`pgcad.instancing`) once as a mesh
        drawn per copy with ``EXT_mesh_gpu_instancing``: each instance's
        ``_FEATURE_ID_0`` (``EXT_instance_features``) is the feature of the node it
        belongs to, so labels and picking work as for the other faces; :func:`read`
        expands the instances again. Copies edited after the Insert, mirrored, sheared
        or textured ones are written as plain triangles. A viewer without the
        extension shows one copy of each prototype (three.js, Babylon.js, Cesium and
        Blender have it; the extension is used, not required). False: plain
        triangles only.

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    FormatError
        If the selection has no face, a texture is missing or not PNG/JPEG, or the path
        cannot be written (nothing is left behind).

    Examples
    --------
    >>> import pgcad, tempfile, os, json
    >>> with pgcad.Model() as m:
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0),
    ...                               pgcad.Vertex(2, 1), pgcad.Vertex(0, 1)], closed=True))
    >>> f.add_label(BuildingId="B1")
    >>> p = write(os.path.join(tempfile.mkdtemp(), "f.gltf"), pgcad.ShapeList([f]))
    >>> doc = json.loads(p.read_text())
    >>> doc["nodes"][0]["extras"]
    {'pgcad': {'id': 'Face#0', 'type': 'FACE', 'labels': [{'BuildingId': 'B1'}]}}
    """
    p = Path(path)
    sl = shapes if isinstance(shapes, ShapeList) else ShapeList(shapes)
    if len(sl) == 0:
        raise FormatError(f"cannot write {str(p)!r}: the selection of shapes is empty")
    glb = p.name.lower().endswith(".glb")
    sidecar = not glb and not embed
    doc, big, buf = _build(
        sl,
        merge=merge,
        group_by=group_by,
        center=center,
        features=features,
        double_sided=double_sided,
        image_uris=not glb and embed,
        what=repr(str(p)),
        positions=None if positions is None else np.asarray(positions, dtype=np.float64),
        instancing=instancing,
    )
    if glb:
        js = document_bytes(doc, big)
        jlen = sum(len(x) for x in js)
        js.append(b" " * ((-jlen) % 4))
        jlen += len(js[-1])
        total = 12 + 8 + jlen + 8 + buf.padded_size()
        with write_files([p]) as (f,):
            f.write(struct.pack("<III", GLB_MAGIC, 2, total))
            f.write(struct.pack("<II", jlen, JSON_CHUNK))
            for piece in js:
                f.write(piece)
            f.write(struct.pack("<II", buf.padded_size(), BIN_CHUNK))
            write_parts(f, [*buf.parts, buf.tail()])
        return p
    if sidecar:
        bin_path = p.with_name(output_stem(p, (".gltf",)) + ".bin")
        doc["buffers"][0]["uri"] = bin_path.name
        with write_files([bin_path, p]) as (fb, fj):
            for part in buf.parts:
                fb.write(part)
            fb.write(buf.tail())
            for piece in document_bytes(doc, big):
                fj.write(piece)
        return p
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(
        buf.tobytes()
    ).decode("ascii")
    with write_files([p]) as (f,):
        for piece in document_bytes(doc, big):
            f.write(piece)
    return p
