"""glTF GPU instancing: placed copies written once per prototype with
``EXT_mesh_gpu_instancing`` (and read back as their copies).

The writer asks :func:`pgcad.instancing.find_instances` which selected shapes are
verified copies of a recorded prototype (:class:`~pgcad.Insert` records its copies;
edited copies, mirrored or sheared matrices, textured faces are not instances and stay
plain triangles). Each prototype becomes one mesh (its faces in its own coordinates, a
primitive per material) and one node holding every instance's TRANSLATION, ROTATION and
SCALE (the model's Z-up frame turned Y-up and centred like the other corners), and
``_FEATURE_ID_0``: the feature (property table row) of the node the copy belongs to,
with ``EXT_instance_features``. Its extras say ``{"pgcad": {"instances": {...}}}``.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad.instancing import Instances, trs
from pgcad.io._meshing import ExportMesh
from pgcad.io.gltf.buffers import (
    ARRAY_BUFFER,
    ELEMENT_ARRAY_BUFFER,
    FLOAT,
    UINT16,
    UINT32,
    Buffer,
)
from pgcad.mesh import triangulate_faces

__all__ = [
    "EXTENSIONS",
    "dumps",
    "expand_instances",
    "instance_matrices",
    "instance_parts",
    "instancing_of",
]

#: The extensions an instanced file uses.
EXTENSIONS = ["EXT_mesh_gpu_instancing", "EXT_instance_features"]

#: Z-up (pgcad) to Y-up (glTF): ``(x, y, z) -> (x, z, -y)``.
_YUP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def instance_parts(
    em: ExportMesh,
    inst: Instances,
    entries: NDArray[np.int64],
    center: NDArray[np.float64],
    buf: Buffer,
    first_accessor: int,
    first_mesh: int,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]], list[dict[str, Any]]]:
    """The accessors, meshes and nodes of the instances (their data appended to ``buf``).

    Parameters
    ----------
    em : ExportMesh
        The rest of the selection (its ``entry_node`` and ``material_slot``).
    inst : Instances
        The verified instances among the selected shapes.
    entries : (k,) int64
        The selected shapes written as instances (positions in the selection).
    center : (3,) float64
        The local origin of the written coordinates (Z-up).
    buf : Buffer
    first_accessor, first_mesh : int
        The index of the first accessor and mesh to add.

    Returns
    -------
    accessors, meshes, nodes : list of dict

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.assets import window_frame
    >>> from pgcad.instancing import find_instances
    >>> from pgcad.io._meshing import collect
    >>> from pgcad.io.gltf.buffers import Buffer
    >>> wall = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0, 0), pgcad.Vertex(2, 0, 0),
    ...                   pgcad.Vertex(2, 0, 1.5), pgcad.Vertex(0, 0, 1.5)], closed=True))
    >>> out = pgcad.Insert("Win", [wall], window_frame(seated=True)).apply()
    >>> sl = pgcad.ShapeList([wall]) + out.of_type(pgcad.ShapeType.SHELL)
    >>> inst = find_instances(sl.model, sl.types, sl.indices)
    >>> em = collect(sl, merge=True, skip=inst.prototype >= 0)
    >>> acc, meshes, nodes = instance_parts(em, inst, np.array([1]), np.zeros(3), Buffer(), 0, 1)
    >>> len(meshes), sorted(nodes[0]["extensions"]), nodes[0]["mesh"]
    (1, ['EXT_instance_features', 'EXT_mesh_gpu_instancing'], 1)
    """
    model = em.model
    assert em.entry_node is not None and em.material_slot is not None
    accessors: list[dict[str, Any]] = []
    meshes: list[dict[str, Any]] = []
    nodes: list[dict[str, Any]] = []
    ms = em.material_slot
    protos = inst.prototype[entries]
    for p in np.unique(protos).tolist():
        mine = entries[protos == p]
        pf = inst.proto_faces[p]
        fm = inst.face_materials[p] + 1
        slot = np.where(fm < len(ms), ms[np.minimum(fm, len(ms) - 1)], -1)
        if (slot < 0).any():  # not listed by collect (cannot happen): no instances
            raise AssertionError("an instance material is not listed")
        order = np.argsort(slot, kind="stable")
        pf, slot = pf[order], slot[order]
        tm = triangulate_faces(model, pf)
        pos = tm.vertices.astype(np.float32)
        nrm = model.f_normal.view()[pf][tm.corner_face].astype(np.float32)
        a0 = first_accessor + len(accessors)
        vmin = pos.min(axis=0).astype(np.float64).tolist()
        vmax = pos.max(axis=0).astype(np.float64).tolist()
        nc = len(pos)
        accessors.append({"bufferView": buf.view(pos, byteStride=12, target=ARRAY_BUFFER),
                          "componentType": FLOAT, "count": nc, "type": "VEC3",
                          "min": vmin, "max": vmax})  # fmt: skip
        accessors.append({"bufferView": buf.view(nrm, byteStride=12, target=ARRAY_BUFFER),
                          "componentType": FLOAT, "count": nc, "type": "VEC3"})  # fmt: skip
        small = nc <= 65535
        tri = tm.triangles.astype(np.uint16 if small else np.uint32)
        bv_idx = buf.view(tri, target=ELEMENT_ARRAY_BUFFER)
        tri_slot = slot[tm.triangle_face]
        starts = np.flatnonzero(np.r_[True, tri_slot[1:] != tri_slot[:-1]])
        ends = np.r_[starts[1:], len(tri_slot)]
        prims = []
        for s0, s1 in zip(starts.tolist(), ends.tolist(), strict=True):
            prims.append({"attributes": {"POSITION": a0, "NORMAL": a0 + 1},
                          "indices": first_accessor + len(accessors),
                          "material": int(tri_slot[s0])})  # fmt: skip
            accessors.append({"bufferView": bv_idx, "byteOffset": 3 * (2 if small else 4) * s0,
                              "componentType": UINT16 if small else UINT32,
                              "count": 3 * (s1 - s0), "type": "SCALAR"})  # fmt: skip
        meshes.append({"primitives": prims})
        t, q, s = instance_matrices(inst.matrices[mine], center)
        fid = em.entry_node[mine].astype(np.float32)
        attrs = {}
        cols = [("TRANSLATION", t, "VEC3"), ("ROTATION", q, "VEC4"), ("SCALE", s, "VEC3"),
                ("_FEATURE_ID_0", fid, "SCALAR")]  # fmt: skip
        for name, data, kind in cols:
            attrs[name] = first_accessor + len(accessors)
            accessors.append({"bufferView": buf.view(data), "componentType": FLOAT,
                              "count": len(mine), "type": kind})  # fmt: skip
        ptype = int(inst.proto_types[p])
        pname = ("Face#" if ptype == 3 else "Shell#") + str(int(inst.proto_indices[p]))
        nodes.append({
            "name": f"pgcad instances of {pname}",
            "mesh": first_mesh + len(meshes) - 1,
            "extensions": {
                "EXT_mesh_gpu_instancing": {"attributes": attrs},
                "EXT_instance_features": {"featureIds": [{
                    "featureCount": len(np.unique(fid)), "attribute": 0, "propertyTable": 0,
                }]},
            },
            "extras": {"pgcad": {"instances": {"count": len(mine), "propertyTable": 0,
                                               "prototype": pname}}},
        })  # fmt: skip
    return accessors, meshes, nodes


def instance_matrices(
    matrices: NDArray[np.float64], center: NDArray[np.float64]
) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]]:
    """glTF TRS (Y-up, relative to ``center``) of Z-up placement matrices ``(k, 4, 4)``
    (rotations with positive per-axis scales, see :func:`pgcad.instancing.trs`).

    Returns
    -------
    translation : (k, 3) float32
    rotation : (k, 4) float32
        Unit quaternions ``(x, y, z, w)``.
    scale : (k, 3) float32

    Examples
    --------
    >>> m = np.eye(4); m[:3, 3] = [1, 2, 3]; m[0, 0] = 2
    >>> t, q, s = instance_matrices(m[None], np.zeros(3))
    >>> t.tolist(), q.round(6).tolist(), s.tolist()
    ([[1.0, 3.0, -2.0]], [[-0.707107, 0.0, 0.0, 0.707107]], [[2.0, 1.0, 1.0]])
    """
    # _YUP @ M row by row: rows (x, z, -y) of M (translation minus the centre); the
    # + 0.0 and 0.0 - turn -0.0 into 0.0 as the products' sums of ``_YUP @ M`` do (the
    # same numbers, no einsum)
    y = np.take(matrices, [0, 2, 1, 3], axis=1)
    y[:, :3, 3] -= center[[0, 2, 1]]
    y[:, :2] += 0.0
    np.subtract(0.0, y[:, 2], out=y[:, 2])
    y[:, 3] = [0.0, 0.0, 0.0, 1.0]
    t, q, s, _ok = trs(y)
    return t.astype(np.float32), q.astype(np.float32), s.astype(np.float32)


def expand_instances(
    pos: NDArray[np.float64],
    nrm: NDArray[np.float64],
    tri: NDArray[np.int64],
    matrices: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    """The corners, normals and triangles of ``k`` instances of one primitive (copy
    after copy; mirrored instances get their triangles reversed).

    Parameters
    ----------
    pos, nrm : (c, 3) float64
    tri : (t, 3) int64
    matrices : (k, 4, 4) float64

    Returns
    -------
    pos, nrm : (k * c, 3) float64
    tri : (k * t, 3) int64

    Examples
    --------
    >>> m = np.stack([np.eye(4)] * 2); m[1, :3, 3] = [5, 0, 0]
    >>> p, n, t = expand_instances(np.eye(3), np.eye(3), np.array([[0, 1, 2]]), m)
    >>> p[:, 0].tolist(), t.tolist()
    ([1.0, 0.0, 0.0, 6.0, 5.0, 5.0], [[0, 1, 2], [3, 4, 5]])
    """
    k, c = len(matrices), len(pos)
    lin = matrices[:, :3, :3]
    P = np.einsum("kij,cj->kci", lin, pos) + matrices[:, None, :3, 3]
    inv_t = np.linalg.inv(lin).transpose(0, 2, 1)
    N = np.einsum("kij,cj->kci", inv_t, nrm)
    N /= np.maximum(np.linalg.norm(N, axis=2, keepdims=True), 1e-300)
    T = tri[None, :, :] + (c * np.arange(k))[:, None, None]
    flip = np.linalg.det(lin) < 0
    if flip.any():
        T[flip] = T[flip][:, :, ::-1]
    return P.reshape(-1, 3), N.reshape(-1, 3), T.reshape(-1, 3)


def instancing_of(node: dict[str, Any], g: Any) -> tuple[NDArray[np.float64], Any] | None:
    """The instance matrices ``(k, 4, 4)`` (glTF frame) of a node with
    ``EXT_mesh_gpu_instancing`` and its per-instance feature ids with their property
    table (or None); None for another node. Raises on broken data.

    Examples
    --------
    >>> instancing_of({"mesh": 0}, None) is None
    True
    """
    ext = (node.get("extensions") or {}).get("EXT_mesh_gpu_instancing")
    if not isinstance(ext, dict):
        return None
    at = ext.get("attributes") or {}
    arrays = {k: g.accessor(v).astype(np.float64) for k, v in at.items()}
    counts = {len(a) for a in arrays.values()}
    if len(counts) != 1:
        raise ValueError("instance attributes of different counts")
    k = counts.pop()
    t = arrays.get("TRANSLATION", np.zeros((k, 3)))
    q = arrays.get("ROTATION", np.tile([0.0, 0.0, 0.0, 1.0], (k, 1)))
    s = arrays.get("SCALE", np.ones((k, 3)))
    x, y, z, w = q.T
    r = np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], axis=1)  # fmt: skip
    m = np.zeros((k, 4, 4))
    m[:, :3, :3] = r * s[:, None, :]
    m[:, :3, 3] = t
    m[:, 3, 3] = 1.0
    if not np.isfinite(m).all():
        raise ValueError("non-finite instance transform")
    fids = None
    feats = (node.get("extensions") or {}).get("EXT_instance_features")
    if isinstance(feats, dict) and feats.get("featureIds"):
        f0 = feats["featureIds"][0]
        name = f"_FEATURE_ID_{int(f0.get('attribute', 0))}"
        if name in arrays:
            fids = (arrays[name].reshape(-1).astype(np.int64), int(f0.get("propertyTable", 0)))
    return m, fids


def dumps(items: list[dict[str, Any]]) -> str:
    """The JSON text of a list's items, comma-separated (no brackets).

    Examples
    --------
    >>> dumps([{"a": 1}, {"b": [2, 3]}])
    '{"a":1},{"b":[2,3]}'
    """
    return json.dumps(items, separators=(",", ":"))[1:-1]
