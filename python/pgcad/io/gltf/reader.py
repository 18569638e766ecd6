"""The glTF 2.0 / GLB reader (:func:`read`): scenes and nodes into faces with labels,
materials and UVs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad.io import FormatError
from pgcad.io.gltf.buffers import GltfDocument, position_rounding
from pgcad.io.gltf.instances import expand_instances, instancing_of
from pgcad.io.gltf.materials import pgcad_material
from pgcad.io.gltf.metadata import clean_label, features_of
from pgcad.io.gltf.polygons import flatten_rings, polygons_of, split_refused
from pgcad.io.report import ImportReport
from pgcad.material import Material
from pgcad.shapelist import ShapeList


def _node_matrix(node: dict[str, Any]) -> NDArray[np.float64]:
    if "matrix" in node:
        return np.asarray(node["matrix"], dtype=np.float64).reshape(4, 4).T
    m = np.eye(4)
    if "scale" in node:
        m = np.diag([*node["scale"], 1.0]) @ m
    if "rotation" in node:
        x, y, z, w = node["rotation"]
        r = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        rm = np.eye(4)
        rm[:3, :3] = r
        m = rm @ m
    if "translation" in node:
        t = np.eye(4)
        t[:3, 3] = node["translation"]
        m = t @ m
    return m


def _zup(p: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.empty_like(p)
    out[:, 0] = p[:, 0]
    out[:, 1] = -p[:, 2]
    out[:, 2] = p[:, 1]
    return out


def read(path: str | Path, *, merge: bool = True, report: ImportReport | None = None) -> ShapeList:
    """Read a glTF 2.0 / GLB file into pgcad shapes in a new :class:`~pgcad.Model`.

    Parameters
    ----------
    path : str or Path
        A ``.glb`` or ``.gltf`` file (any glTF 2.0 asset; pgcad's own round-trip exactly).
    merge : bool
        Merge adjacent coplanar triangles of a node (same material) back into polygon
        faces (with holes); False gives one face per triangle.
    report : ImportReport, optional
        Receives what was skipped (broken nodes, primitives and materials, triangles
        with non-finite corners, faces the builders refuse); attached as
        ``model.meta["import_report"]``.

    Returns
    -------
    ShapeList
        One shape per mesh node of the scene, in node order: a Face (node type ``FACE``
        with one polygon), a Solid (type ``SOLID`` whose faces close), else a Shell. The
        labels of the node extras are added to it; materials (textures as bytes) are set
        on the faces, UVs stored in ``model.uv_start``/``uv_data``; ``model.origin`` and
        ``model.crs`` come from the scene extras (coordinates are Z-up again). The node
        ids are in ``model.meta["gltf_ids"]``.

    Raises
    ------
    FormatError
        If the file is not glTF 2.0, its buffers cannot be read, or a URI points
        outside the file's folder (see :func:`pgcad.io.resolve_beside`).

    Examples
    --------
    >>> import pgcad, tempfile, os
    >>> from pgcad.io.gltf import write
    >>> with pgcad.Model():
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0),
    ...                               pgcad.Vertex(2, 1), pgcad.Vertex(0, 1)], closed=True))
    ...     sh = pgcad.FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(pgcad.ShapeType.SHELL)
    >>> p = write(os.path.join(tempfile.mkdtemp(), "s.glb"), sh)
    >>> back = read(p)
    >>> back[0], len(back[0].faces), round(back[0].volume, 6), back[0].labels.to_list()
    (Shell#0, 6, 6.0, [{'Operation': 'E'}])
    """
    from pgcad.io.salvage import faces_from_rings_salvaged
    from pgcad.model import Model
    from pgcad.shapetype import ShapeType

    p = Path(path)
    rep = report if report is not None else ImportReport(p.name)
    try:
        g = GltfDocument(p)
    except OSError as e:
        raise FormatError(f"cannot read {str(p)!r}: {e.strerror}") from e
    doc = g.doc
    try:
        nodes = list(doc.get("nodes", []))
        scenes = list(doc.get("scenes", []))
        si = doc.get("scene", 0)
        if scenes:
            roots = list(scenes[si].get("nodes", []))
            scene_extras = (scenes[si].get("extras") or {}).get("pgcad") or {}
        else:
            children = {c for n in nodes for c in n.get("children", [])}
            roots = [i for i in range(len(nodes)) if i not in children]
            scene_extras = {}
        if not isinstance(scene_extras, dict):
            scene_extras = {}
    except (AttributeError, TypeError, IndexError, KeyError) as e:
        raise FormatError(f"broken scene or node list ({e!r})", path=p, where="/scenes") from e
    model = Model()
    origin = scene_extras.get("origin")
    if isinstance(origin, list) and len(origin) == 3:
        try:
            o = np.asarray(origin, dtype=np.float64)
        except (TypeError, ValueError):
            o = np.full(3, np.nan)
        if np.isfinite(o).all():
            model.origin = o
        else:
            rep.invalid(None, "scene origin", origin, "not 3 finite numbers; 0 used")
    if isinstance(scene_extras.get("crs"), str):
        model.crs = scene_extras["crs"]

    # -- gather the triangles of every mesh node ----------------------------------------
    # Transforms are None for identity (the common case: no matrix/TRS anywhere).
    mesh_nodes: list[tuple[int, NDArray[np.float64] | None]] = []
    stack: list[tuple[int, NDArray[np.float64] | None]] = [(i, None) for i in reversed(roots)]
    seen: set[int] = set()
    trs = ("matrix", "translation", "rotation", "scale")
    while stack:
        i, parent = stack.pop()
        if not isinstance(i, int) or i in seen:
            continue
        seen.add(i)
        try:
            node = nodes[i]
            m4 = parent
            if any(t in node for t in trs):
                local = _node_matrix(node)
                if not np.isfinite(local).all():
                    raise ValueError("non-finite transform")
                m4 = local if parent is None else parent @ local
            kids = list(reversed(node.get("children", [])))
        except (AttributeError, TypeError, IndexError, KeyError, ValueError) as e:
            rep.skip(f"node {i}", "broken node", f"/nodes/{i}: {e!r}; its subtree left out")
            continue
        if "mesh" in node:
            mesh_nodes.append((i, m4))
        stack.extend((c, m4) for c in kids)
    # one entry (shape) per mesh node, or per feature of a merged mesh node
    ids: list[str] = []
    types: list[str] = []
    labels: list[list[dict[str, Any]]] = []
    P_parts, N_parts, UV_parts, T_parts = [], [], [], []
    PR_parts: list[NDArray[np.float64]] = []  # how far each position may be off
    tri_counts: list[int] = []
    tri_slot: list[int] = []
    tri_entry: list[NDArray[np.int64]] = []
    has_uv = False
    base = 0
    mat_cache: dict[int, Material | None] = {}
    materials: list[Material | None] = []
    mat_slot: dict[int, int] = {}
    table_entry0: dict[int, int] = {}  # property table -> its first entry
    for ni, m4 in mesh_nodes:
        ex = (nodes[ni].get("extras") or {}).get("pgcad") or {}
        ex = ex if isinstance(ex, dict) else {}
        try:
            inst = instancing_of(nodes[ni], g)
        except (AttributeError, TypeError, IndexError, KeyError, ValueError) as e:
            rep.skip(f"node {ni}", "broken instancing", f"/nodes/{ni}: {e!r}")
            continue
        ptable: int | None = None  # the property table of this node's features
        try:
            if inst is not None and inst[1] is not None:  # instances of merged features
                ptable = int(inst[1][1])
                spec: dict[str, Any] = {"features": {"propertyTable": ptable}}
                feats = None if ptable in table_entry0 else features_of(g, spec)
            elif inst is None:
                feats = features_of(g, ex)
                if feats is not None:
                    ptable = int(ex["features"].get("propertyTable", 0))
            else:
                feats = None
        except FormatError as e:  # one broken merged node costs only itself
            rep.skip(f"node {ni}", "broken feature table", e.what)
            continue
        entry0 = len(ids)
        if feats is not None and ptable is not None:
            table_entry0.setdefault(ptable, entry0)
        inst_entries = None
        if inst is not None:
            if inst[1] is not None:
                fid = inst[1][0]
                e0 = table_entry0[inst[1][1]]
                n_feat = len(feats[0]) if feats is not None else _table_count(g, inst[1][1])
                if len(fid) and not (0 <= fid.min() and fid.max() < n_feat):
                    rep.skip(f"node {ni}", "broken instancing", "feature id out of the table")
                    continue
                inst_entries = e0 + fid
            else:
                inst_entries = np.full(len(inst[0]), entry0, dtype=np.int64)
        try:
            prims = list(doc["meshes"][nodes[ni]["mesh"]].get("primitives", []))
        except (AttributeError, TypeError, IndexError, KeyError) as e:
            rep.skip(f"node {ni}", "broken mesh", f"/nodes/{ni}/mesh: {e!r}")
            continue
        if inst is not None and inst[1] is not None:
            if feats is not None:
                ids.extend(feats[0])
                types.extend(feats[1])
                labels.extend(feats[2])
        elif feats is None:
            ids.append(str(ex.get("id", nodes[ni].get("name", f"node{ni}"))))
            types.append(str(ex.get("type", "SHELL")).upper())
            labs: list[Any] = ex["labels"] if isinstance(ex.get("labels"), list) else []
            labels.append([c for c in (clean_label(d) for d in labs) if c])
        else:
            ids.extend(feats[0])
            types.extend(feats[1])
            labels.extend(feats[2])
        for pj, prim in enumerate(prims):
            try:
                if inst is None:
                    got = _primitive(g, prim, m4, feats, entry0, mat_slot, materials,
                                     mat_cache, rep)  # fmt: skip
                else:
                    got = _primitive(g, prim, None, None, 0, mat_slot, materials, mat_cache, rep)
                    if got is not None:
                        got = _instanced(got, inst[0] if m4 is None else m4 @ inst[0],
                                         inst_entries)  # fmt: skip
            except FormatError:
                raise
            except (AttributeError, TypeError, IndexError, KeyError, ValueError,
                    OverflowError, np.linalg.LinAlgError) as e:  # fmt: skip
                mesh = nodes[ni]["mesh"]
                rep.skip(f"node {ni}", "broken primitive",
                         f"/meshes/{mesh}/primitives/{pj}: {type(e).__name__}: {e}")  # fmt: skip
                continue
            if got is None:
                continue
            pos, nrm, uv, tri, ent, slot, prec = got
            if isinstance(uv, np.ndarray):
                has_uv = True
            bad = ~np.isfinite(pos).all(axis=1)
            if bad.any():
                drop = bad[tri].any(axis=1)
                why = f"{int(bad.sum())} vertices, {int(drop.sum())} triangles left out"
                rep.skip(f"node {ni}", "non-finite vertices", why)
                tri, ent = tri[~drop], ent[~drop]
                pos = np.where(bad[:, None], 0.0, pos)
                prec = np.where(bad, 0.0, prec)
            P_parts.append(pos)
            PR_parts.append(prec)
            N_parts.append(nrm)
            UV_parts.append(uv)
            T_parts.append(tri + base)
            tri_counts.append(len(tri))
            tri_slot.append(slot)
            tri_entry.append(ent)
            base += len(pos)
    if not T_parts:
        raise FormatError("no readable triangle mesh in the scene", path=p, where="/meshes")
    P = _zup(np.concatenate(P_parts).astype(np.float64))
    # the float64 arithmetic of the transforms adds its own (tiny) rounding
    PREC = np.concatenate(PR_parts) + 2.0**-52 * np.abs(P).max(axis=1)
    NRM = _zup(np.concatenate(N_parts).astype(np.float64))
    UV = (
        np.concatenate(
            [np.full((u, 2), np.nan) if isinstance(u, int) else u for u in UV_parts]
        ).astype(np.float64)
        if has_uv
        else None
    )
    T = np.concatenate(T_parts)
    TM = np.repeat(np.asarray(tri_slot, dtype=np.int64), tri_counts)
    TN = np.concatenate(tri_entry)

    # -- planar polygons -------------------------------------------------------------------
    pg = polygons_of(P, NRM, UV, T, TM, TN, merge, precision=PREC)
    if merge:  # a merged polygon refused: its pieces apart, else its triangles
        pg = split_refused(pg, P, NRM, UV, T, TM, TN, PREC, rep, ids)
    ring_len, rings_per_face, face_node, face_mat, face_uv = pg[1:6]
    rings = flatten_rings(pg.positions, ring_len, rings_per_face, pg.precision)
    n_nodes = len(ids)
    with model.transaction():
        faces, kept = faces_from_rings_salvaged(
            rings, ring_len, rings_per_face, model=model, report=rep,
            face_id=lambda f: f"{ids[face_node[f]]} face {f}", precision=pg.precision,
        )  # fmt: skip
        if len(kept) < len(rings_per_face):
            ring_face = np.repeat(np.arange(len(rings_per_face)), rings_per_face)
            keep_f = np.zeros(len(rings_per_face), dtype=bool)
            keep_f[kept] = True
            keep_c = np.repeat(keep_f[ring_face], ring_len)
            if has_uv and len(face_uv):
                face_uv = face_uv[keep_c]
            ring_len, rings_per_face = ring_len[keep_f[ring_face]], rings_per_face[kept]
            face_node, face_mat = face_node[kept], face_mat[kept]
        fidx = faces.indices
        f0 = int(fidx[0]) if len(fidx) else 0
        # UVs (glTF v runs down, pgcad's up)
        if has_uv and len(face_uv):
            uvc = face_uv.copy()
            uvc[:, 1] = 1.0 - uvc[:, 1]
            ok_c = ~np.isnan(uvc).any(axis=1)
            corners_per_face = np.bincount(
                np.repeat(np.repeat(np.arange(len(rings_per_face)), rings_per_face), ring_len),
                minlength=len(rings_per_face),
            )
            cstart = np.r_[0, np.cumsum(corners_per_face)[:-1]]
            face_ok = (
                np.bincount(
                    np.repeat(np.arange(len(rings_per_face)), corners_per_face),
                    weights=ok_c,
                    minlength=len(rings_per_face),
                )
                == corners_per_face
            )
            u0 = model.uv_data.extend(np.nan_to_num(uvc))
            us = model.uv_start.writable()
            us[f0 : f0 + len(rings_per_face)] = np.where(face_ok, u0 + cstart, -1)
        # materials
        mids = model.material_ids(int(ShapeType.FACE))
        table = np.array(
            [-1 if m is None else model.material_index(m) for m in materials] + [-1], dtype=np.int32
        )
        mids[fidx] = table[face_mat]
        # one shape per node
        order = np.argsort(face_node, kind="stable")
        counts = np.bincount(face_node, minlength=n_nodes)
        foff = np.r_[0, np.cumsum(counts)]
        sorted_faces = fidx[order]
        out_t = np.empty(n_nodes, dtype=np.int8)
        out_i = np.empty(n_nodes, dtype=np.int64)
        shell_nodes = [k for k in range(n_nodes) if not (types[k] == "FACE" and counts[k] == 1)]
        for k in range(n_nodes):
            if types[k] == "FACE" and counts[k] == 1:
                out_t[k], out_i[k] = int(ShapeType.FACE), sorted_faces[foff[k]]
        if shell_nodes:
            sn = np.asarray(shell_nodes, dtype=np.int64)
            lens = counts[sn]
            members = np.concatenate([sorted_faces[foff[k] : foff[k + 1]] for k in shell_nodes])
            s0 = model.add_shells(lens, members)
            out_t[sn], out_i[sn] = int(ShapeType.SHELL), s0 + np.arange(len(sn))
            want_solid = np.array([types[k] == "SOLID" for k in shell_nodes])
            if want_solid.any():
                from pgcad.geometry import shells_closed

                shells = s0 + np.flatnonzero(want_solid)
                closed = shells_closed(model, shells)
                solid_nodes = sn[want_solid][closed]
                if len(solid_nodes):
                    so0 = model.add_solids(
                        np.ones(len(solid_nodes), dtype=np.int64), shells[closed]
                    )
                    out_t[solid_nodes] = int(ShapeType.SOLID)
                    out_i[solid_nodes] = so0 + np.arange(len(solid_nodes))
        # labels
        for t in np.unique(out_t).tolist():
            owners, rows = [], []
            for k in np.flatnonzero(out_t == t).tolist():
                for lab in labels[k]:
                    owners.append(out_i[k])
                    rows.append(lab)
            if rows:
                model.labels.add_rows(int(t), np.asarray(owners, dtype=np.int64), rows)
    empty = counts[: len(ids)] == 0
    for k in np.flatnonzero(empty).tolist():
        rep.note("empty node", f"{ids[k]}: no face left")
    for t, c in zip(*np.unique(out_t[~empty], return_counts=True), strict=True):
        rep.count_read(ShapeType(int(t)).name.title(), int(c))
    model.meta["gltf_ids"] = ids
    model.meta["import_report"] = rep
    return ShapeList.from_arrays(model, out_t, out_i)


def _primitive(
    g: GltfDocument,
    prim: Any,
    m4: NDArray[np.float64] | None,
    feats: Any,
    entry0: int,
    mat_slot: dict[int, int],
    materials: list[Material | None],
    mat_cache: dict[int, Material | None],
    rep: ImportReport,
) -> tuple[Any, ...] | None:
    """Positions, normals, UVs (or their count), triangles, entries and material slot of
    one triangle primitive (None for other primitives); raises on broken data."""
    if prim.get("mode", 4) != 4 or "POSITION" not in prim.get("attributes", {}):
        return None
    at = prim["attributes"]
    pos = g.accessor(at["POSITION"]).astype(np.float64)
    if pos.shape[1] != 3:
        raise ValueError(f"POSITION has {pos.shape[1]} components")
    prec = position_rounding(g.doc["accessors"][at["POSITION"]], pos)
    if m4 is not None:
        pos = pos @ m4[:3, :3].T + m4[:3, 3]
        prec = prec * float(np.linalg.norm(m4[:3, :3], 2))
    npos = len(pos)
    if "indices" in prim:
        tri = g.accessor(prim["indices"]).reshape(-1, 3).astype(np.int64)
        if len(tri) and (tri.min() < 0 or tri.max() >= npos):
            raise IndexError(f"a vertex index is out of range (0..{npos - 1})")
    else:
        tri = np.arange(npos - npos % 3, dtype=np.int64).reshape(-1, 3)
    if m4 is not None and np.linalg.det(m4[:3, :3]) < 0:
        tri = tri[:, ::-1]  # a mirroring transform reverses the winding (glTF 2.0, 3.7.2.1)
    if "NORMAL" in at:
        nrm = g.accessor(at["NORMAL"]).astype(np.float64)
        if nrm.shape != (npos, 3):
            raise ValueError("NORMAL does not match POSITION")
        if m4 is not None:
            nrm = nrm @ np.linalg.inv(m4[:3, :3])
    else:
        nrm = np.full((npos, 3), np.nan)
    uv: NDArray[Any] | int = npos  # a count: no UVs (NaN rows made only if needed)
    if "TEXCOORD_0" in at:
        uv = g.accessor(at["TEXCOORD_0"]).astype(np.float64)
        if uv.shape != (npos, 2):
            raise ValueError("TEXCOORD_0 does not match POSITION")
    mi = prim.get("material")
    if mi is None:
        slot = -1
    else:
        if mi not in mat_slot:
            try:
                mat = pgcad_material(g, mi, mat_cache)
            except FormatError:  # an image URI outside the model's folder
                raise
            except (AttributeError, TypeError, IndexError, KeyError, ValueError) as e:
                rep.invalid(None, "material", mi, f"/materials/{mi}: {e!r}; default used")
                mat = None
            mat_slot[mi] = len(materials)
            materials.append(mat)
        slot = mat_slot[mi]
    if feats is None:
        ent = np.full(len(tri), entry0, dtype=np.int64)
    else:
        if "_FEATURE_ID_0" not in at:
            raise ValueError("a merged mesh primitive has no feature ids")
        fid = g.accessor(at["_FEATURE_ID_0"]).reshape(-1)
        if len(fid) != npos:
            raise ValueError("_FEATURE_ID_0 does not match POSITION")
        fid = fid[tri[:, 0]]
        if len(fid) and not (0 <= fid.min() and fid.max() < len(feats[0])):
            raise ValueError("feature id out of the property table")
        ent = entry0 + fid.astype(np.int64)
    return pos, nrm, uv, tri, ent, slot, prec


def _instanced(got: tuple[Any, ...], mats: NDArray[np.float64], entries: Any) -> tuple[Any, ...]:
    """One primitive's data repeated per instance (matrices ``(k, 4, 4)``, the entry of
    each instance ``(k,)``)."""
    pos, nrm, uv, tri, _ent, slot, prec = got
    P, N, T = expand_instances(pos, nrm, tri, mats)
    k = len(mats)
    uv2 = uv * k if isinstance(uv, int) else np.tile(uv, (k, 1))
    gain = np.linalg.norm(mats[:, :3, :3], 2, axis=(1, 2)) if k else np.zeros(0)
    prec2 = (gain[:, None] * prec[None, :]).reshape(-1)
    ent2 = np.repeat(np.asarray(entries, dtype=np.int64), len(tri))
    return P, N, uv2, T, ent2, slot, prec2


def _table_count(g: GltfDocument, table: int) -> int:
    ext = g.doc["extensions"]["EXT_structural_metadata"]
    return int(ext["propertyTables"][table]["count"])
