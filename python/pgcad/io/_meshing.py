"""Shared machinery of the mesh exporters (glTF, OBJ, STL, PLY).

:func:`collect` turns a selection of shapes into an :class:`ExportMesh`: the faces of
every node (a top-level shape, or a group of shapes), sorted by node and material,
triangulated in ONE batch call, with per-corner UVs, the node ids, types and labels.
Writers only lay these arrays out in their format.
"""

from __future__ import annotations

import contextlib
import functools
import itertools
import json
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad._arrays import factorize_strings, none_mask
from pgcad.io import FormatError, atomic_open
from pgcad.labels import ShapeLabelEntries, json_strings, json_tokens, normalize_value
from pgcad.material import Material
from pgcad.measure import expand
from pgcad.mesh import TriangleMesh, triangulate_faces
from pgcad.model import Model
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = [
    "DEFAULT_MATERIAL",
    "ExportMesh",
    "GroupBy",
    "collect",
    "fill_template",
    "json_strings",
    "labels_json_blob",
    "labels_json_of_entries",
    "labels_json_of_many",
    "labels_of_many",
    "shape_id",
    "split_utf8",
    "write_files",
]

GroupBy = str | Callable[[Any], Any] | None

#: The material of shapes that have none.
DEFAULT_MATERIAL = Material("pgcad-default")

_FACE = int(ShapeType.FACE)


def shape_id(shape_type: int, index: int) -> str:
    """The string id of a stored shape, as written by every exporter.

    Examples
    --------
    >>> shape_id(4, 12)
    'Shell#12'
    """
    return f"{ShapeType(shape_type).name.capitalize()}#{index}"


@dataclass
class ExportMesh:
    """A selection of shapes ready to be written as a mesh.

    Faces are sorted by node, then material, so every ``(node, material)`` primitive is
    one contiguous run of faces, corners and triangles. A merged mesh (``merged``) is
    sorted by material, then node: one primitive per material holds every node's faces
    of that material (the nodes are then features, told apart by ``corner_node``).

    Attributes
    ----------
    model : Model
        The model of the shapes.
    node_ids, node_types : list of str, (n_nodes,)
        Id (``"Shell#12"``, or the group value) and ShapeType name (``"COMPOUND"`` for a
        group) of each node.
    node_labels_text : (bytes, (n_nodes + 1,) int64)
        The JSON arrays of the labels of the nodes, oldest first (a group: its first
        shape's labels plus ``{group_key: value}``), UTF-8, one after the other, and
        their byte offsets; :attr:`node_labels_json` has them as strings.
    label_keys : list of str
        Every label key of the nodes.
    node_shape_types, node_shape_indices : (n_nodes,) int8, int64
        The (first) shape of each node.
    group_key : str or None
        The label key added to group nodes.
    group_values : dict of int to value
        The group value of each group node.
    materials : list of Material, (n_mat,)
        The materials used (``DEFAULT_MATERIAL`` for faces without one).
    faces : (k,) int64
        Model face indices, sorted by node and material.
    face_node, face_material : (k,) int64
        Node and material (index into ``materials``) of each face.
    mesh : TriangleMesh
        The triangles of ``faces`` (corners in canonical order, face after face).
    uv : (c, 2) float64 or None
        Per-corner texture coordinates (pgcad convention: v up), or None when no face has
        UVs and no material is textured.
    prim_node, prim_material : (p,) int64
        Node (-1 in a merged mesh) and material of each primitive.
    prim_corners, prim_triangles, prim_faces : (p + 1,) int64
        CSR offsets of each primitive's corners, triangles and faces.
    node_prims : (n_nodes + 1,) int64
        CSR offsets of each node's primitives (all zero in a merged mesh).
    merged : bool
        Whether the faces are sorted by material first (see above).
    label_entries : ShapeLabelEntries or None
        The nodes' labels in long form.
    entry_node : (n,) int64 or None
        The node of each selected shape (-1: no faces).
    material_slot : (n_model_materials + 1,) int64 or None
        Index into ``materials`` of model material ``i - 1`` (``i = 0``: none), -1 when
        unused.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     fs = [pgcad.Face(pgcad.Wire([pgcad.Vertex(x, 0), pgcad.Vertex(x + 2, 0),
    ...                                  pgcad.Vertex(x, 2)], closed=True)) for x in (0, 5, 10)]
    ...     fs[0].add_label(Kind="roof"); fs[2].add_label(Kind="roof")
    >>> em = collect(pgcad.ShapeList(fs), group_by="Kind")  # one node per Kind, or per shape
    >>> em.node_ids, em.face_node.tolist(), em.mesh.triangles.shape
    (['roof', 'Face#1'], [0, 0, 1], (3, 3))
    """

    model: Model
    node_ids: list[str]
    node_types: list[str]
    node_labels_text: tuple[bytes, NDArray[np.int64]]
    label_keys: list[str]
    node_shape_types: NDArray[np.int8]
    node_shape_indices: NDArray[np.int64]
    group_key: str | None
    group_values: dict[int, Any]
    materials: list[Material]
    faces: NDArray[np.int64]
    face_node: NDArray[np.int64]
    face_material: NDArray[np.int64]
    mesh: TriangleMesh
    uv: NDArray[np.float64] | None
    prim_node: NDArray[np.int64]
    prim_material: NDArray[np.int64]
    prim_corners: NDArray[np.int64]
    prim_triangles: NDArray[np.int64]
    prim_faces: NDArray[np.int64]
    node_prims: NDArray[np.int64]
    merged: bool = False
    label_entries: ShapeLabelEntries | None = None
    entry_node: NDArray[np.int64] | None = None
    material_slot: NDArray[np.int64] | None = None

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return len(self.node_ids)

    @functools.cached_property
    def node_labels_json(self) -> list[str]:
        """``(n_nodes,)`` the JSON array text of each node's labels (see
        :attr:`node_labels_text`)."""
        return split_utf8(*self.node_labels_text)

    def sparse_label_columns(
        self, keys: list[str]
    ) -> list[tuple[NDArray[np.int64], NDArray[np.object_]]]:
        """For each key, the nodes that have it (sorted) and their most recent values
        (a group node's group value for ``group_key``).

        Examples
        --------
        >>> import pgcad
        >>> with pgcad.Model() as m:
        ...     fs = [pgcad.Face(pgcad.Wire([pgcad.Vertex(x, 0), pgcad.Vertex(x + 2, 0),
        ...                                  pgcad.Vertex(x, 2)], closed=True)) for x in (0, 5, 10)]
        ...     fs[0].add_label(Kind="roof"); fs[2].add_label(Kind="wall")
        >>> em = collect(pgcad.ShapeList(fs))
        >>> (nodes, values), (none, _) = em.sparse_label_columns(["Kind", "Height"])
        >>> nodes.tolist(), values.tolist(), none.tolist()
        ([0, 2], ['roof', 'wall'], [])
        """
        pool, cols = self.sparse_label_refs(keys)
        return [(at, pool[r]) for at, r in cols]

    def sparse_label_refs(
        self, keys: list[str]
    ) -> tuple[NDArray[np.object_], list[tuple[NDArray[np.int64], NDArray[np.int64]]]]:
        """:meth:`sparse_label_columns` with each value named by its number in one pool
        of values (a tile's hundred thousand values are a few ten thousand distinct
        stored ones): the pool ``(p,) object``, and for each key the nodes that have it
        and the numbers of their values.

        Examples
        --------
        >>> import pgcad
        >>> with pgcad.Model() as m:
        ...     fs = [pgcad.Face(pgcad.Wire([pgcad.Vertex(x, 0), pgcad.Vertex(x + 2, 0),
        ...                                  pgcad.Vertex(x, 2)], closed=True)) for x in (0, 5, 10)]
        ...     fs[0].add_label(Kind="roof"); fs[2].add_label(Kind="wall")
        >>> pool, [(nodes, refs)] = collect(pgcad.ShapeList(fs)).sparse_label_refs(["Kind"])
        >>> nodes.tolist(), pool[refs].tolist()
        ([0, 2], ['roof', 'wall'])
        """
        e = self.label_entries
        if e is None:
            e = self.label_entries = self.model.labels.entries_of(
                self.node_shape_types, self.node_shape_indices
            )
        latest = e.latest_refs()
        empty = (np.zeros(0, np.int64), np.zeros(0, np.int64))
        out = [latest.get(k, empty) for k in keys]
        pool = e.pool_v
        if self.group_key in keys and self.group_values:
            # the group values after the stored ones; a group node's value is its group's
            j = keys.index(self.group_key)
            gv = np.empty(len(self.group_values), dtype=object)
            gv[:] = list(self.group_values.values())
            refs = np.full(self.n_nodes, -1, dtype=np.int64)
            refs[out[j][0]] = out[j][1]
            refs[list(self.group_values)] = len(pool) + np.arange(len(gv), dtype=np.int64)
            pool = np.concatenate([pool, gv])
            pos = np.flatnonzero(refs >= 0)
            pos = pos[~none_mask(pool[refs[pos]])]
            out[j] = (pos, refs[pos])
        return pool, out

    @property
    def corner_node(self) -> NDArray[np.int64]:
        """``(c,) int64`` node of each corner."""
        return self.face_node[self.mesh.corner_face]

    @property
    def triangle_node(self) -> NDArray[np.int64]:
        """``(m,) int64`` node of each triangle."""
        return self.face_node[self.mesh.triangle_face]


def _factorize(values: list[Any]) -> tuple[NDArray[np.int64], list[Any]]:
    """Codes (first-appearance order, -1 for None/NaN) and the distinct values.

    Examples
    --------
    >>> _factorize(["b", None, "a", "b"])
    (array([ 0, -1,  1,  0]), ['b', 'a'])
    """
    if set(map(type, values)) <= {str, type(None)}:
        codes, distinct = factorize_strings(values)  # strings: the usual group keys
        return codes, list(distinct)
    index: dict[Any, int] = {}
    uniq: list[Any] = []
    codes = np.empty(len(values), dtype=np.int64)
    for i, v in enumerate(values):
        if v is None or (isinstance(v, float) and v != v):
            codes[i] = -1
            continue
        k = (type(v).__name__, tuple(v) if isinstance(v, list | np.ndarray) else v)
        c = index.get(k)
        if c is None:
            c = index[k] = len(uniq)
            uniq.append(v)
        codes[i] = c
    return codes, uniq


def _label_value(v: Any) -> Any:
    try:
        return normalize_value(v)
    except TypeError:
        return str(v)


def collect(
    shapes: ShapeList,
    group_by: GroupBy = None,
    *,
    what: str = "export",
    merge: bool = False,
    skip: NDArray[np.bool_] | None = None,
    holes_only: bool = False,
) -> ExportMesh:
    """Gather, group, sort and triangulate the faces of a selection.

    Parameters
    ----------
    shapes : ShapeList
        The selection; every shape with faces becomes (part of) a node, shapes without
        faces (vertices, edges, wires) are left out.
    group_by : str or callable, optional
        None: one node per shape. A label key: shapes with the same most recent value of
        that key share one node (shapes without the key get their own). A callable:
        ``group_by(shape)`` gives the group value (None: own node).
    what : str
        Name of the output, for error messages.
    merge : bool
        Sort the faces by material first (one primitive per material for all nodes
        together, ``prim_node`` -1) instead of by node.
    skip : (n,) bool, optional
        Shapes whose faces are left out of the mesh (written otherwise, e.g. as GPU
        instances) but that still make or join their node and whose materials are
        still listed (``entry_node``, ``material_slot`` say where they go).
    holes_only : bool
        Triangulate only the faces with holes (``mesh.triangles`` and ``prim_triangles``
        then cover those alone), for writers that write the others as polygons (OBJ).

    Returns
    -------
    ExportMesh

    Raises
    ------
    FormatError
        If the selection holds no face.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0),
    ...                               pgcad.Vertex(0, 1)], closed=True))
    ...     shells = pgcad.FaceExtrusion("E", [f]).set_value(1.0).apply()
    >>> em = collect(shells.of_type(pgcad.ShapeType.SHELL))
    >>> em.node_ids, len(em.faces), em.mesh.triangles.shape
    (['Shell#0'], 5, (8, 3))
    """
    model = shapes.model
    types, idx = shapes.types, shapes.indices
    n = len(idx)
    skipping = skip is not None and bool(skip.any())
    if skipping:
        assert skip is not None
        # the kept shapes' faces, in the order of all faces with the skipped ones left
        # out; the skipped shapes' faces only count (nodes) and list their materials
        kept_e, skip_e = np.flatnonzero(~skip), np.flatnonzero(skip)
        faces, o = expand(model, types[kept_e], idx[kept_e], _FACE)
        owner = kept_e[o]
        s_faces, o = expand(model, types[skip_e], idx[skip_e], _FACE)
        s_owner = skip_e[o]
        n_faces = len(faces) + len(s_faces)
        per_entry = np.bincount(owner, minlength=n) + np.bincount(s_owner, minlength=n)
    else:
        faces, owner = expand(model, types, idx, _FACE)
        n_faces, per_entry = len(faces), np.bincount(owner, minlength=n)
    if n_faces == 0:
        raise FormatError(f"cannot write {what}: the selected shapes have no faces")
    if len(faces) == 0:
        raise FormatError(f"cannot write {what}: every face is skipped")
    has_faces = per_entry > 0

    # -- nodes ---------------------------------------------------------------------
    key = group_by if isinstance(group_by, str) else "Group"
    if group_by is None:
        codes = np.full(n, -1, dtype=np.int64)
        groups: list[Any] = []
    else:
        if isinstance(group_by, str):
            vals = np.asarray(shapes.label_values(group_by), dtype=object).tolist()
        elif callable(group_by):
            vals = [group_by(s) for s in shapes]
        else:
            raise TypeError(f"group_by must be a label key or a callable, not {group_by!r}")
        codes, groups = _factorize(vals)
        codes[~has_faces] = -1
    # A node per ungrouped entry with faces and per group, at its first member's place.
    ent = np.flatnonzero(has_faces)
    c = codes[ent]
    lead = c < 0
    if (~lead).any():
        _u, first = np.unique(c[~lead], return_index=True)
        lead[np.flatnonzero(~lead)[first]] = True
    node_entry = ent[lead]
    entry_node = np.full(n, -1, dtype=np.int64)
    entry_node[node_entry] = np.arange(len(node_entry))
    node_group = codes[node_entry]
    grouped = np.flatnonzero(codes >= 0)
    if len(grouped):
        group_node = np.full(len(groups), -1, dtype=np.int64)
        gl = node_group >= 0
        group_node[node_group[gl]] = np.flatnonzero(gl)
        entry_node[grouped] = group_node[codes[grouped]]
    ntypes, nidx = types[node_entry], idx[node_entry]
    entries = model.labels.entries_of(ntypes, nidx)
    label_keys = list(entries.keys)
    group_values: dict[int, Any] = {}
    gnodes: list[int] = []
    suffixes: list[str] = []
    gvals: list[Any] = []
    if len(grouped):
        kj = "{" + json_strings([key])[0] + ":"
        if key not in label_keys:
            label_keys.append(key)
        gnodes = np.flatnonzero(node_group >= 0).tolist()
        garr = np.empty(len(groups), dtype=object)
        garr[:] = groups
        gvals = garr[node_group[gnodes]].tolist()
        if set(map(type, gvals)) != {str}:
            gvals = [_label_value(v) for v in gvals]
        toks = json_tokens(gvals)
        group_values = dict(zip(gnodes, gvals, strict=True))
        # the group's label, the node's last: {"key": value}
        suffixes = [kj + (tok or "null") + "}" for tok in toks]
    node_ids, node_types = _node_names(ntypes, nidx, gnodes, gvals)
    labels_text = labels_json_blob(entries, np.asarray(gnodes, dtype=np.int64), suffixes)

    # -- materials -----------------------------------------------------------------
    face_mat = model.material_ids(_FACE)
    emat = np.full(n, -1, dtype=np.int64)
    for t in np.unique(types).tolist():
        sel = types == t
        emat[sel] = model.material_ids(int(t))[idx[sel]]
    fmat = face_mat[faces]
    eff = np.where(fmat >= 0, fmat, emat[owner])  # the face's own, else its shape's
    if skipping:
        smat = face_mat[s_faces]
        s_eff = np.where(smat >= 0, smat, emat[s_owner])
        size = max(int(eff.max(initial=-1)), int(s_eff.max(initial=-1))) + 2
        present = np.bincount(eff + 1, minlength=size) + np.bincount(s_eff + 1, minlength=size)
    else:
        present = np.bincount(eff + 1)
    used = np.flatnonzero(present) - 1
    slot = np.zeros(len(present), dtype=np.int64)
    slot[used + 1] = np.arange(len(used))
    mat_code = slot[eff + 1]
    materials = [DEFAULT_MATERIAL if u < 0 else model.materials[u] for u in used.tolist()]

    material_slot = np.full(len(present), -1, dtype=np.int64)
    material_slot[used + 1] = np.arange(len(used))

    # -- sort faces by (node, material), triangulate once -----------------------------
    fnode = entry_node[owner]
    mat_code = mat_code.reshape(-1)
    n_nodes = len(node_entry)
    sort_key = mat_code * n_nodes + fnode if merge else fnode * (len(used) + 1) + mat_code
    order = _stable_order(sort_key)
    faces, fnode, fmat_c = faces[order], fnode[order], mat_code[order]
    mesh = triangulate_faces(model, faces, holes_only=holes_only)
    k = len(faces)
    fkey = fmat_c if merge else fnode * (len(used) + 1) + fmat_c
    starts = np.flatnonzero(np.r_[True, fkey[1:] != fkey[:-1]])
    corners_per_face = np.bincount(mesh.corner_face, minlength=k)
    tris_per_face = np.bincount(mesh.triangle_face, minlength=k)
    cface_off = np.r_[0, np.cumsum(corners_per_face)]
    tface_off = np.r_[0, np.cumsum(tris_per_face)]
    bounds = np.r_[starts, k]
    if merge:
        prim_node = np.full(len(starts), -1, dtype=np.int64)
        node_prims = np.zeros(n_nodes + 1, dtype=np.int64)
    else:
        prim_node = fnode[starts]
        node_prims = np.searchsorted(prim_node, np.arange(n_nodes + 1))

    # -- texture coordinates --------------------------------------------------------
    uv = None
    ustart_col = model.uv_start.view()
    ustart = ustart_col[faces] if len(ustart_col) >= model.count(_FACE) else np.full(k, -1)
    textured = any(m.texture is not None for m in materials)
    if (ustart >= 0).any() or textured:
        has_tex = np.array([m.texture is not None for m in materials], dtype=bool)
        uv = _corner_uvs(model, faces, mesh, ustart, cface_off, has_tex[fmat_c])
    return ExportMesh(
        model=model,
        node_ids=node_ids,
        node_types=node_types,
        node_labels_text=labels_text,
        label_keys=label_keys,
        node_shape_types=ntypes,
        node_shape_indices=nidx,
        group_key=key if len(grouped) else None,
        group_values=group_values,
        materials=materials,
        faces=faces,
        face_node=fnode,
        face_material=fmat_c,
        mesh=mesh,
        uv=uv,
        prim_node=prim_node,
        prim_material=fmat_c[starts],
        prim_corners=cface_off[bounds],
        prim_triangles=tface_off[bounds],
        prim_faces=bounds,
        node_prims=node_prims,
        merged=merge,
        label_entries=entries,
        entry_node=entry_node,
        material_slot=material_slot,
    )


def _node_names(
    ntypes: NDArray[np.int8], nidx: NDArray[np.int64], gnodes: list[int], gvals: list[Any]
) -> tuple[list[str], list[str]]:
    """Id and type name of each node: ``"Shell#12"`` and ``"SHELL"`` for a shape, the group
    value as text and ``"COMPOUND"`` for group node ``gnodes[j]`` (value ``gvals[j]``).

    Examples
    --------
    >>> _node_names(np.array([3, 4], np.int8), np.array([7, 2]), [1], ["b1"])
    (['Face#7', 'b1'], ['FACE', 'COMPOUND'])
    """
    n = len(ntypes)
    ids = np.empty(n, dtype=object)
    types = np.empty(n, dtype=object)
    tnames = np.array([t.name for t in ShapeType], dtype=object)
    types[:] = tnames[ntypes.astype(np.int64)]
    g = np.asarray(gnodes, dtype=np.int64)
    own = np.ones(n, dtype=bool)
    own[g] = False
    sel = np.flatnonzero(own)  # the nodes that are one shape (no text made for the others)
    if len(sel):
        names = [f"{t.name.capitalize()}#" for t in ShapeType]
        t_sel = ntypes[sel]
        if (t_sel == t_sel[0]).all():
            # one C-level format of every id, then one split (2.5x the map of str)
            tmpl = (names[int(t_sel[0])] + "%d\n") * len(sel)
            ids[sel] = (tmpl % tuple(nidx[sel].tolist())).split("\n")[:-1]
        else:
            ids[sel] = [
                names[t] + str(i) for t, i in zip(t_sel.tolist(), nidx[sel].tolist(), strict=True)
            ]
    if len(g):
        gids = np.empty(len(g), dtype=object)
        gids[:] = list(map(str, gvals))
        ids[g] = gids
        types[g] = "COMPOUND"
    return ids.tolist(), types.tolist()


def _stable_order(key: NDArray[np.int64]) -> NDArray[np.int64]:
    """``np.argsort(key, kind="stable")`` ``(n,)``; keys in ``[0, 2^32)`` by two stable
    16-bit radix passes (low half, then high half: the same permutation, in linear time).

    Examples
    --------
    >>> _stable_order(np.array([70000, 3, 70000, 1, 3])).tolist()
    [3, 1, 4, 0, 2]
    """
    if len(key) == 0 or int(key.min()) < 0 or int(key.max()) >= 2**32:
        return np.argsort(key, kind="stable")
    order = np.argsort((key & 0xFFFF).astype(np.uint16), kind="stable")
    if int(key.max()) < 2**16:
        return order
    high = (key[order] >> 16).astype(np.uint16)
    return order[np.argsort(high, kind="stable")]


def _corner_uvs(
    model: Model,
    faces: NDArray[np.int64],
    mesh: TriangleMesh,
    ustart: NDArray[np.int64],
    cface_off: NDArray[np.int64],
    textured: NDArray[np.bool_],
) -> NDArray[np.float64]:
    """Stored UVs per corner; faces without UVs get planar ones (metres in the face
    plane) when their material has a texture (``textured``, per face), else (0, 0): no
    texture reads them, so the face scopes of, say, thousands of plain window frames are
    not computed."""
    cf = mesh.corner_face
    # corner c of face f reads uv_data[ustart[f] + c - cface_off[f]]: one pass of
    # contiguous row copies, (0, 0) for faces without stored UVs
    data = np.ascontiguousarray(model.uv_data.view(), dtype=np.float64).reshape(-1)
    ustart = np.asarray(ustart, dtype=np.int64)
    uv = _core.corner_uvs(ustart, cface_off, data, len(cf)).reshape(-1, 2)
    face_has = ustart >= 0
    if face_has.all():
        return uv
    missing = np.flatnonzero(~face_has & textured)
    if len(missing):
        from pgcad.geometry import face_scope

        origin, axes, _size = face_scope(model, faces[missing])
        slot = np.full(len(faces), -1, dtype=np.int64)
        slot[missing] = np.arange(len(missing))
        # d . x, d . y of d = corner - origin, for the corners of those faces, in one pass
        _core.planar_corner_uvs_into(
            uv.reshape(-1), np.ascontiguousarray(mesh.vertices).reshape(-1), cf, slot,
            np.ascontiguousarray(origin).reshape(-1),
            np.ascontiguousarray(axes[:, 0]).reshape(-1),
            np.ascontiguousarray(axes[:, 1]).reshape(-1),
        )  # fmt: skip
    return uv


# ----------------------------------------------------------------------------- labels
def labels_json_of_entries(e: ShapeLabelEntries) -> list[str]:
    """The JSON array text of each shape's labels (oldest first) from their long form.

    See :func:`labels_json_blob` (these are its texts as strings).

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     a, b, c = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(2, 0)
    >>> a.add_label(Kind="post"); b.add_label(Kind="rail"); a.add_label(Level=2)
    >>> labels_json_of_entries(m.labels.entries_of(np.zeros(3, np.int8), np.arange(3)))
    ['[{"Kind":"post"},{"Level":2}]', '[{"Kind":"rail"}]', '[]']
    """
    return split_utf8(*labels_json_blob(e))


def labels_json_blob(
    e: ShapeLabelEntries,
    suffix_node: NDArray[np.int64] | None = None,
    suffixes: list[str] | None = None,
) -> tuple[bytes, NDArray[np.int64]]:
    """The JSON array texts of the shapes' labels, UTF-8, one after the other.

    Every entry is written as ``"key":token`` inside its label's object, the labels of a
    shape in its array, oldest first, in one pass of the kernel over the long form (the
    tokens are the ones :class:`~pgcad.labels.LabelEntries` keeps per value).

    Parameters
    ----------
    e : ShapeLabelEntries
        The labels of ``e.n`` shapes.
    suffix_node : (g,) int64, optional
        Shapes (increasing) that get one more label, their last.
    suffixes : list of str, (g,), optional
        The JSON object text of each of those labels (``'{"BuildingId":"b1"}'``).

    Returns
    -------
    blob : bytes
        The texts, one after the other.
    offsets : (n + 1,) int64
        Byte offsets of each shape's text in ``blob``.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
    >>> a.add_label(Kind="post")
    >>> e = m.labels.entries_of(np.zeros(2, np.int8), np.arange(2))
    >>> labels_json_blob(e, np.array([1]), ['{"G":1}'])
    (b'[{"Kind":"post"}][{"G":1}]', array([ 0, 17, 26]))
    """
    # every text once in one pool: the entries' tokens (their values' pool, whose last
    # item is the placeholders'), then the keys, then the suffixes
    p, nk = len(e.pool_t), len(e.keys)
    blob, bounds = _core.utf8_concat([*e.pool_t.tolist(), *json_strings(e.keys), *(suffixes or [])])
    key = np.asarray(e.key, dtype=np.int64)
    ref = np.asarray(e.ref, dtype=np.int64)
    return _core.labels_json_pooled(
        e.n,
        np.asarray(e.pos, dtype=np.int64),
        np.asarray(e.label, dtype=np.int64),
        np.where(key >= 0, key + p, -1),
        np.where(ref >= 0, ref, p - 1),
        blob,
        bounds,
        np.zeros(0, np.int64) if suffix_node is None else suffix_node,
        np.arange(p + nk, p + nk + len(suffixes or []), dtype=np.int64),
    )


def split_utf8(blob: bytes, offsets: NDArray[np.int64]) -> list[str]:
    """The UTF-8 texts ``blob[offsets[i]:offsets[i + 1]]`` as strings, ``(len(offsets) - 1,)``.

    Examples
    --------
    >>> split_utf8("aéb".encode(), np.array([0, 1, 3, 4]))
    ['a', 'é', 'b']
    """
    b = offsets.tolist()
    if blob.isascii():
        text = blob.decode("ascii")
        return [text[x:y] for x, y in itertools.pairwise(b)]
    mv = memoryview(blob)
    return [str(mv[x:y], "utf-8") for x, y in itertools.pairwise(b)]


def labels_json_of_many(
    model: Model, types: NDArray[np.int8], idx: NDArray[np.int64]
) -> tuple[list[str], list[str]]:
    """The labels of many shapes as JSON text (see :func:`labels_json_of_entries`).

    Parameters
    ----------
    model : Model
    types : (n,) int8
    idx : (n,) int64

    Returns
    -------
    labels : list of str, (n,)
        For each shape the JSON array of its labels, oldest first (the JSON text of
        ``shape.labels.to_list()``; non-finite floats are written as null).
    keys : list of str
        Every label key met, in order of first appearance.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
    >>> a.add_label(Kind="post"); b.add_label(Kind="rail"); a.add_label(Level=2)
    >>> labels_json_of_many(m, np.array([0, 0], np.int8), np.array([0, 1]))
    (['[{"Kind":"post"},{"Level":2}]', '[{"Kind":"rail"}]'], ['Kind', 'Level'])
    """
    e = model.labels.entries_of(types, idx)
    return labels_json_of_entries(e), list(e.keys)


def labels_of_many(
    model: Model, types: NDArray[np.int8], idx: NDArray[np.int64]
) -> list[list[dict[str, Any]]]:
    """The labels of many shapes as lists of dicts (see :func:`labels_json_of_many`).

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     v = pgcad.Vertex(0, 0)
    >>> v.add_label(Kind="post")
    >>> labels_of_many(m, np.array([0], np.int8), np.array([0]))
    [[{'Kind': 'post'}]]
    """
    texts, _keys = labels_json_of_many(model, types, idx)
    return [json.loads(t) for t in texts]


# ----------------------------------------------------------------------------- files
@contextlib.contextmanager
def write_files(paths: list[Path], modes: list[str] | None = None) -> Iterator[list[IO[Any]]]:
    """Open several outputs atomically together: all are renamed into place only when the
    block succeeds, none is left (not even a temporary file) when it raises.

    OS errors become :class:`~pgcad.io.FormatError`.

    Examples
    --------
    >>> import tempfile, os
    >>> d = Path(tempfile.mkdtemp())
    >>> with write_files([d / "a.txt", d / "b.txt"], ["w", "w"]) as (fa, fb):
    ...     _ = fa.write("a"); _ = fb.write("b")
    >>> sorted(os.listdir(d))
    ['a.txt', 'b.txt']
    """
    modes = modes or ["wb"] * len(paths)
    try:
        with contextlib.ExitStack() as stack:
            files = [
                stack.enter_context(atomic_open(p, m)) for p, m in zip(paths, modes, strict=True)
            ]
            yield files
            # The renames happen as the stack unwinds; a failure before removes every
            # temporary file.
    except FormatError:
        raise
    except OSError as e:
        raise FormatError(f"cannot write {str(paths[0])!r}: {e}") from e


def fill_template(template: str, columns: list[Any], sep: str | None) -> Any:
    """``template`` (``%`` placeholders) filled with one row of ``columns`` per item (one
    C-level ``%`` per item, no Python loop body).

    Parameters
    ----------
    template : str
        A ``%``-format string for one item.
    columns : list of sequences, (k,) of (n,)
        One sequence per placeholder.
    sep : str or None
        Join the items with ``sep``; None returns the list of items.

    Examples
    --------
    >>> fill_template("%d:%s", [[1, 2], ["a", "b"]], ",")
    '1:a,2:b'
    """
    rows = map(template.__mod__, zip(*columns, strict=True))
    return sep.join(rows) if sep is not None else list(rows)
