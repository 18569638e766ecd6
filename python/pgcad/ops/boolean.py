"""Boolean: union, difference and intersection of closed shells with manifold3d, labelled.

Each input face is given an id carried by manifold through the boolean on every triangle
it becomes part of (``MeshGL.faceID``); the output triangles are regrouped into one
polygon per original face (coplanar by construction), built back as faces in that face's
scope frame, and labelled with the labels of the face they came from.
"""

from __future__ import annotations

from typing import Any, ClassVar

import manifold3d
import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad.errors import GeometryError
from pgcad.geometry import quantized_ids, shells_closed
from pgcad.mesh import triangulate_faces
from pgcad.model import Model
from pgcad.ops.base import Operation
from pgcad.ops.pieces import build_pieces, face_planes, label_pieces
from pgcad.ops.rebuild import conform_faces
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType
from pgcad.topology.shape import Shape

__all__ = ["Boolean", "boolean_shells", "split_shells_z"]

_OPS = {
    "union": manifold3d.OpType.Add,
    "difference": manifold3d.OpType.Subtract,
    "intersection": manifold3d.OpType.Intersect,
}


class Boolean(Operation):
    """Combine each closed shell with ``other`` (closed shells) by a boolean operation.

    ``op`` is ``"union"``, ``"difference"`` (each shell minus ``other``) or
    ``"intersection"``. The result of each shell is one new closed, outward-oriented
    shell (possibly of several components) whose faces carry the labels of the input
    faces they come from, then ``Operation=tag``; the shell carries the labels of its input
    shell. A result that vanishes (an empty intersection) gives no shell. The volumes are
    exact: two overlapping unit boxes unite to their true volume.

    Parameters
    ----------
    tag : str
        The ``Operation`` label.
    shapes : iterable of Shell
        The shells to operate on (closed).
    op : str
        ``"union"``, ``"difference"`` or ``"intersection"``.
    other : Shell or iterable of Shell
        The other operand (their union), the same for every shell.

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad import ShapeType
    >>> from pgcad.build import faces_from_polygons
    >>> fp = faces_from_polygons([shapely.box(0, 0, 2, 2), shapely.box(1, 1, 3, 3)],
    ...                          labels=[{"Part": "a"}, {"Part": "b"}])
    >>> a, b = pgcad.FaceExtrusion("E", fp).set_value(2.0).apply().of_type(ShapeType.SHELL)
    >>> u = Boolean("U", [a], op="union", other=b).apply().of_type(ShapeType.SHELL).last
    >>> u.is_closed, round(u.volume, 9), sorted(set(u.faces.label_values("Part").tolist()))
    (True, 14.0, ['a', 'b'])
    """

    acts_on: ClassVar[tuple[ShapeType, ...] | None] = (ShapeType.SHELL,)
    returns_originals = True
    default_value = True

    def __init__(self, tag: str, shapes: Any, op: str = "union", other: Shape | Any = None) -> None:
        super().__init__(tag, shapes)
        if op not in _OPS:
            raise ValueError(f"Boolean {tag!r}: op is one of {sorted(_OPS)}, not {op!r}")
        if other is None:
            raise ValueError(f"Boolean {tag!r}: give the other operand with other=...")
        self.op = op
        self.other = (
            other
            if isinstance(other, ShapeList)
            else ShapeList([other] if isinstance(other, Shape) else other)
        )

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        if self.other.model is not selected.model:
            raise GeometryError(f"Boolean {self.tag!r}: other belongs to another model")
        return boolean_shells(selected, self.other, self.op, self.label(), self.inherit_labels)


def _manifold(model: Model, shells: NDArray[np.int64], id_base: int) -> tuple[Any, NDArray]:
    """One manifold of closed ``shells`` (their union); returns it and the face ids used
    (``id_base + position`` in the returned face array)."""
    closed = shells_closed(model, shells)
    if not closed.all():
        raise GeometryError(f"Boolean: Shell#{int(shells[~closed][0])} is not closed")
    faces = np.concatenate(
        [model.s_f.view()[model.s_foff.view()[s] : model.s_foff.view()[s + 1]] for s in shells]
    )
    tm = triangulate_faces(model, faces)
    ids = quantized_ids(tm.vertices)
    nv = int(ids.max()) + 1 if len(ids) else 0
    verts = np.zeros((nv, 3))
    verts[ids] = tm.vertices
    tri = ids[tm.triangles.astype(np.int64)]
    good = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    mesh = manifold3d.Mesh64(
        vert_properties=np.ascontiguousarray(verts),
        tri_verts=np.ascontiguousarray(tri[good], dtype=np.uint64),
        face_id=np.ascontiguousarray(id_base + tm.triangle_face[good], dtype=np.uint64),
    )
    man = manifold3d.Manifold(mesh)
    if man.status() != manifold3d.Error.NoError:
        raise GeometryError(
            f"Boolean: shells {shells.tolist()} are not a manifold ({man.status()})"
        )
    return man, faces


def boolean_shells(
    shells: ShapeList,
    other: ShapeList,
    op: str,
    label: dict[str, Any],
    inherit: bool = True,
) -> ShapeList:
    """``shells[i] op union(other)`` for every shell, as new labelled shells (see
    :class:`Boolean`).

    Examples
    --------
    >>> import pgcad
    >>> def box(x0):
    ...     sq = [pgcad.Vertex(x0, 0), pgcad.Vertex(x0 + 2, 0), pgcad.Vertex(x0 + 2, 2),
    ...           pgcad.Vertex(x0, 2)]
    ...     out = pgcad.FaceExtrusion("E", [pgcad.Face(pgcad.Wire(sq, closed=True))]).set_value(2.0)
    ...     return out.apply().of_type(ShapeType.SHELL)
    >>> a, b = box(0), box(1)  # two 8 m³ boxes overlapping by half
    >>> cut = boolean_shells(a, b, "difference", {"Operation": "Cut"})
    >>> cut.volumes.tolist(), cut.first.labels[-1]["Operation"]
    ([4.0], 'Cut')
    """
    m = shells.model
    b_man, b_faces = _manifold(m, other.indices, 0)
    out: list[ShapeList] = []
    for s in shells.indices:
        a_man, a_faces = _manifold(m, np.array([s]), len(b_faces))
        res = manifold3d.Manifold.batch_boolean([a_man, b_man], _OPS[op])
        src_faces = np.concatenate([b_faces, a_faces])
        shell = _from_manifold(m, res, src_faces, int(s), label, inherit)
        if shell is not None:
            out.append(shell)
    return ShapeList.concat(out, model=m)


def _from_manifold(
    model: Model,
    man: Any,
    src_faces: NDArray[np.int64],
    src_shell: int,
    label: dict[str, Any],
    inherit: bool,
    id_offset: int = 0,
    cap_label: dict[str, Any] | None = None,
) -> ShapeList | None:
    """One closed shell from a manifold whose triangles carry ``face_id - id_offset`` as
    positions in ``src_faces`` (ids below ``id_offset``: caps of a plane cut, horizontal,
    labelled ``cap_label``)."""
    mesh = man.to_mesh64()
    tri = np.asarray(mesh.tri_verts, dtype=np.int64)
    if not len(tri):
        return None
    V = np.asarray(mesh.vert_properties)[:, :3]
    fid = np.asarray(mesh.face_id, dtype=np.int64) - id_offset
    cap = fid < 0
    origin = np.where(cap, -1, src_faces[np.maximum(fid, 0)])
    P = V[tri]  # (t, 3, 3)
    tn = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    ref = np.where(cap[:, None], [[0.0, 0.0, 1.0]], model.f_normal.view()[np.maximum(origin, 0)])
    # a face of a subtracted shell comes out reversed: group by face and side
    flipped = np.einsum("ij,ij->i", tn, ref) < 0
    key = (origin + 1) * 2 + flipped
    keys, inv = np.unique(key, return_inverse=True)
    groups, gflip = keys // 2 - 1, (keys % 2).astype(bool)
    frames = np.broadcast_to(
        np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]), (len(groups), 4, 3)
    ).copy()
    real = groups >= 0
    # caps are horizontal: their frame sits at their height
    zc = np.bincount(inv, weights=P[:, :, 2].mean(axis=1), minlength=len(groups))
    frames[~real, 0, 2] = (zc / np.bincount(inv, minlength=len(groups)))[~real]
    if real.any():
        frames[real] = face_planes(model, groups[real]).frames
    frames[gflip, 2] *= -1  # mirrored frame: (x, -y, -z)
    frames[gflip, 3] *= -1
    # triangles in their group's frame, unioned per group
    fr = frames[inv]
    rel = P - fr[:, None, 0]
    u = np.einsum("tkj,tj->tk", rel, fr[:, 1])
    v = np.einsum("tkj,tj->tk", rel, fr[:, 2])
    rings = np.stack([u, v], axis=2)
    tris = shapely.polygons(np.concatenate([rings, rings[:, :1]], axis=1))
    order = np.argsort(inv, kind="stable")
    bounds = np.searchsorted(inv[order], np.arange(len(groups) + 1))
    merged = np.empty(len(groups), dtype=object)
    for g in range(len(groups)):
        part = tris[order[bounds[g] : bounds[g + 1]]]
        merged[g] = shapely.union_all(shapely.make_valid(part[shapely.area(part) > 0]))
    pieces, src = build_pieces(model, merged, frames, min_area=1e-12)
    is_cap = groups[src] < 0
    if is_cap.any():
        # build_pieces numbers pieces in group order; caps (group -1) come first
        n_cap = int(is_cap.sum())
        caps, rest = pieces[:n_cap], pieces[n_cap:]
        FACE = int(ShapeType.FACE)
        model.labels.add_batch(FACE, caps.indices, {**label, **(cap_label or {})})
        label_pieces(model, rest, groups[src[n_cap:]], dict(label), inherit)
    else:
        label_pieces(model, pieces, groups[src], dict(label), inherit)
    faces = conform_faces(model, pieces.indices, np.zeros(len(pieces), dtype=np.int64))
    s0 = model.add_shells(np.array([len(faces)]), faces)
    SHELL = int(ShapeType.SHELL)
    if inherit:
        model.labels.copy_labels(SHELL, np.array([src_shell]), np.array([s0]))
    model.labels.add_batch(SHELL, range(s0, s0 + 1), dict(label))
    if not shells_closed(model, np.array([s0]))[0]:
        raise GeometryError(
            f"{label.get('Operation', 'Boolean')}: the result for Shell#{src_shell} is not closed"
        )
    return ShapeList.of_type_range(model, SHELL, s0, s0 + 1)


def split_shells_z(
    shells: ShapeList, patterns: list[Any], label: dict[str, Any], inherit: bool = True
) -> ShapeList:
    """Cut closed shells into closed horizontal slabs (floors) by split patterns over
    their height (see :class:`~pgcad.ops.split.Split`): each slab's faces carry the labels
    of the faces they come from, the cut faces ``Location="Cap"``; every slab has
    ``SplitIndex``, ``SplitCount``, ``PatternIndex``, ``Axis="z"`` (and ``RepeatIndex``
    inside a Repeat).

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad import ShapeType
    >>> from pgcad.build import faces_from_polygons
    >>> fp = faces_from_polygons([shapely.box(0, 0, 4, 3)])
    >>> box = pgcad.FaceExtrusion("E", fp).set_value(9.0).apply().of_type(ShapeType.SHELL)
    >>> fl = split_shells_z(box, [[pgcad.Repeat([3.0])]], {"Operation": "F"})
    >>> [round(s.volume, 9) for s in fl], [s.is_closed for s in fl]
    ([36.0, 36.0, 36.0], [True, True, True])
    >>> len(fl[0].faces.labeled(Location="Cap")), len(fl[1].faces.labeled(Location="Cap"))
    (1, 2)
    """
    from pgcad.ops.sizes import resolve_pattern

    m = shells.model
    out: list[ShapeList] = []
    for s, pat in zip(shells.indices.tolist(), patterns, strict=True):
        man, faces = _manifold(m, np.array([s]), 1)
        z0, z1 = man.bounding_box()[2], man.bounding_box()[5]
        pieces = resolve_pattern(pat, float(z1 - z0))
        rest = man
        for i, pc in enumerate(pieces):
            if i < len(pieces) - 1:
                above, slab = rest.split_by_plane((0.0, 0.0, 1.0), float(z0 + pc.stop))
                rest = above
            else:
                slab = rest
            lab = {**label, "SplitIndex": i, "SplitCount": len(pieces), "Axis": "z"}
            lab["PatternIndex"] = pc.pattern_index
            if pc.repeat_index >= 0:
                lab["RepeatIndex"] = pc.repeat_index
            sh = _from_manifold(m, slab, faces, s, lab, inherit, 1, {"Location": "Cap"})
            if sh is not None:
                out.append(sh)
    return ShapeList.concat(out, model=m)
