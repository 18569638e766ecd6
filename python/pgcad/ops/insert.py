"""Insert: an asset (shapes, possibly of another model) copied into each face's scope."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad.build import faces_from_rings, store_soup
from pgcad.copying import copy_shapes
from pgcad.errors import GeometryError
from pgcad.geometry import face_corners
from pgcad.instancing import record_instances
from pgcad.measure import expand
from pgcad.model import Model
from pgcad.ops.base import Operation
from pgcad.scope import scopes
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["Insert", "import_shapes", "placed_copies", "read_asset", "register_asset_reader"]

#: Asset file readers by suffix (``pgcad.io`` registers ``.glb``, ``.gltf``, ``.obj``).
ASSET_READERS: dict[str, Callable[[Path], ShapeList]] = {}


def register_asset_reader(suffixes: Iterable[str], reader: Callable[[Path], ShapeList]) -> None:
    """Let :class:`Insert` take asset files with these suffixes, read by ``reader``
    (``path -> ShapeList``). :mod:`pgcad.io` registers its reader for ``.glb``,
    ``.gltf`` and ``.obj`` when imported (the construction layer does not import the
    interchange layer itself).

    Examples
    --------
    >>> import pgcad.io
    >>> sorted(s for s in ASSET_READERS if s in (".glb", ".gltf", ".obj"))
    ['.glb', '.gltf', '.obj']
    """
    for s in suffixes:
        ASSET_READERS[s.lower()] = reader


def read_asset(path: str | os.PathLike[str], tag: str = "Insert") -> ShapeList:
    """The faces and shells of an asset file (solids give their shells), read with the
    reader registered for its suffix.

    Raises
    ------
    GeometryError
        No reader is registered for the suffix (``import pgcad.io`` registers
        ``.glb``, ``.gltf``, ``.obj``), or the file holds no face or shell.

    Examples
    --------
    >>> import os, tempfile, pgcad, pgcad.io
    >>> from pgcad.assets import door
    >>> p = pgcad.io.write(os.path.join(tempfile.mkdtemp(), "door.obj"), door())
    >>> a = read_asset(p)
    >>> len(a) == len(door()), bool(abs(a.volumes.sum() - door().volumes.sum()) < 1e-6)
    (True, True)
    """
    p = Path(path)
    reader = ASSET_READERS.get(p.suffix.lower())
    if reader is None:
        known = ", ".join(sorted(ASSET_READERS)) or "none: import pgcad.io first"
        raise GeometryError(f"Insert {tag!r}: no asset reader for {p.name!r} (known: {known})")
    shapes = reader(p)
    t = shapes.types
    SOLID = int(ShapeType.SOLID)
    if (t == SOLID).any():
        shells, _o = expand(shapes.model, t, shapes.indices, int(ShapeType.SHELL))
        rest = shapes[np.flatnonzero(t != SOLID)]
        shapes = rest + ShapeList.from_arrays(
            shapes.model, np.full(len(shells), int(ShapeType.SHELL), np.int8), shells
        )
    keep = np.isin(shapes.types, [int(ShapeType.FACE), int(ShapeType.SHELL)])
    if not keep.any():
        raise GeometryError(f"Insert {tag!r}: {p.name!r} holds no face or shell")
    return shapes[np.flatnonzero(keep)]


class Insert(Operation):
    """Place a copy of an asset in the scope of each face (CGA's ``i(...)``).

    The asset is a ShapeList of faces or shells, possibly of another model (it is
    imported once, with its labels and materials). Its bounding box is mapped onto each
    face's scope: asset x along the scope's x, y along y (up a wall), z along the face's
    normal (outwards). ``fit="stretch"`` scales x and y to the scope's size and keeps the
    asset's depth; ``fit="keep"`` keeps the asset's size and centres it in the scope.
    The copies carry the asset's labels and materials plus ``Operation=<tag>`` and
    ``InsertFace`` (the index of the face they were placed on). The asset may also be a
    path to a ``.glb``, ``.gltf`` or ``.obj`` file, read once with :func:`pgcad.io.read`
    (importing :mod:`pgcad.io` registers those readers, see
    :func:`register_asset_reader`). The value is unused. After :meth:`apply`,
    ``placed_on`` ``(k,) int64`` holds the faces the copies were placed on, in the
    order of the copies (copy ``i``: the asset's shapes on face ``placed_on[i]``), so
    that a caller can carry the faces' labels over without reading ``InsertFace`` back.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import ShapeType
    >>> from pgcad.assets import window_frame
    >>> wall = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0, 0), pgcad.Vertex(2, 0, 0),
    ...                   pgcad.Vertex(2, 0, 1.5), pgcad.Vertex(0, 0, 1.5)], closed=True))
    >>> out = Insert("Win", [wall], window_frame()).apply()
    >>> frame = out.of_type(ShapeType.SHELL).first
    >>> lo, hi = frame.faces.bbox  # the wall faces -y: the frame stands out along -y
    >>> lo.round(6).tolist(), hi.round(6).tolist(), frame.labels[-1]["Operation"]
    ([0.0, -0.1, 0.0], [2.0, 0.0, 1.5], 'Win')
    >>> op = Insert("Win", [wall], window_frame()); _ = op.apply()
    >>> op.placed_on.tolist() == [wall.index]
    True
    """

    acts_on: ClassVar[tuple[ShapeType, ...] | None] = (ShapeType.FACE,)
    default_value = True

    def __init__(
        self, tag: str, shapes: Any, asset: ShapeList | str | os.PathLike[str],
        fit: str = "stretch",
    ) -> None:  # fmt: skip
        super().__init__(tag, shapes)
        if fit not in ("stretch", "keep"):
            raise ValueError(f"Insert {tag!r}: fit is 'stretch' or 'keep', not {fit!r}")
        if isinstance(asset, str | os.PathLike):
            asset = read_asset(asset, tag)
        if not isinstance(asset, ShapeList) or not len(asset):
            raise GeometryError(f"Insert {tag!r}: the asset must be a non-empty ShapeList")
        self.asset = asset
        self.fit = fit
        #: The faces the copies were placed on, copy after copy (set by :meth:`apply`).
        self.placed_on = np.zeros(0, dtype=np.int64)

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        m = selected.model
        asset = self.asset
        if asset.model is not m:
            asset = import_shapes(asset, m)
        lo, hi = asset.bbox
        size = hi - lo
        if (size[:2] <= 1e-12).any():
            raise GeometryError(f"Insert {self.tag!r}: the asset is flat in x or y")
        origin, axes, ssize = scopes(selected)
        k, a = len(selected), len(asset)
        scale = np.ones((k, 3))
        shift = np.zeros((k, 3))
        if self.fit == "stretch":
            scale[:, :2] = ssize[:, :2] / size[:2]
        else:
            shift[:, :2] = (ssize[:, :2] - size[:2]) / 2
        # local = (p - lo) * scale + shift ; world = origin + local @ axes
        mats = np.zeros((k, 4, 4))
        lin = axes.transpose(0, 2, 1) * scale[:, None, :]
        mats[:, :3, :3] = lin
        mats[:, :3, 3] = origin + np.einsum("nij,nj->ni", axes.transpose(0, 2, 1), shift)
        mats[:, :3, 3] -= np.einsum("nij,j->ni", lin, lo)
        mats[:, 3, 3] = 1.0
        copies = placed_copies(asset, mats)
        if copies is None:  # assets with texture coordinates: the generic copy
            reps = asset[np.tile(np.arange(a), k)]
            copies = copy_shapes(reps, np.ascontiguousarray(np.repeat(mats, a, axis=0)))
        else:  # the copies are instances of the asset's shapes (glTF GPU instancing)
            record_instances(m, asset.types, asset.indices, copies.indices.reshape(k, a), mats)
        _label_by_owner(copies, np.repeat(selected.indices, a), self.label())
        self.placed_on = selected.indices.copy()
        return copies


def _label_by_owner(copies: ShapeList, face: NDArray[np.int64], label: dict[str, Any]) -> None:
    m = copies.model
    for t in np.unique(copies.types):
        sel = copies.types == t
        m.labels.add_batch(int(t), copies.indices[sel], {**label, "InsertFace": face[sel]})


def import_shapes(shapes: ShapeList, model: Model) -> ShapeList:
    """Rebuild faces and shells of another model in ``model`` with their labels and
    materials (top-level faces and shells; other types are refused).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.assets import door
    >>> d = door()
    >>> with pgcad.Model() as m:
    ...     c = import_shapes(d, m)
    >>> c.model is m, len(c) == len(d), bool(abs(c.volumes.sum() - d.volumes.sum()) < 1e-9)
    (True, True, True)
    """
    src = shapes.model
    t = shapes.types
    FACE, SHELL = int(ShapeType.FACE), int(ShapeType.SHELL)
    if not np.isin(t, [FACE, SHELL]).all():
        raise GeometryError("an asset is made of faces and shells")
    faces, owner = expand(src, t, shapes.indices, FACE)
    verts, ring_len, ring_face, _rn = face_corners(src, faces)
    rpf = np.bincount(ring_face, minlength=len(faces))
    new = faces_from_rings(src.pos.view()[verts], ring_len, rpf, model=model)
    rows = []
    for f in faces.tolist():
        row: dict[str, Any] = {}
        for lab in src.labels.labels_of(FACE, f):
            row.update(lab.to_dict())
        rows.append(row)
    if any(rows):
        model.labels.add_rows(FACE, new.indices, rows)
    mids = src.material_ids(FACE)[faces]
    if (mids >= 0).any():
        table = np.array([model.material_index(mat) for mat in src.materials] or [-1])
        dst = model.material_ids(FACE)
        dst[new.indices] = np.where(mids >= 0, table[np.maximum(mids, 0)], -1)
    out_t, out_i = [], []
    for pos, (ty, ix) in enumerate(zip(t.tolist(), shapes.indices.tolist(), strict=True)):
        mine = new.indices[owner == pos]
        if ty == FACE:
            out_t.append(FACE)
            out_i.append(int(mine[0]))
        else:
            closed = src.s_closed.view()[ix] == 1
            s = model.add_shells(np.array([len(mine)]), mine, closed=bool(closed) or None)
            labs: dict[str, Any] = {}
            for lab in src.labels.labels_of(SHELL, ix):
                labs.update(lab.to_dict())
            if labs:
                model.labels.add_rows(SHELL, np.array([s]), [labs])
            out_t.append(SHELL)
            out_i.append(s)
    parts = [
        ShapeList.of_type_range(model, ty, ix, ix + 1) for ty, ix in zip(out_t, out_i, strict=True)
    ]
    return ShapeList.concat(parts, model=model)


def placed_copies(asset: ShapeList, matrices: NDArray[np.float64]) -> ShapeList | None:
    """``k`` copies of an asset of faces and shells, copy ``i`` moved by
    ``matrices[i]`` ``(k, 4, 4)``, built in bulk: the distinct points of each asset shape
    transformed at once and shared by its faces in every copy (with their edges), the
    faces built without re-validation (an affine map keeps a valid planar face valid)
    and their normals, areas and centroids mapped from the asset's, labels and materials
    copied, closed shells known closed. Copy-major order (copy 0's
    shapes in asset order, then copy 1's, ...). ``None`` when an asset face has texture
    coordinates (use :func:`pgcad.copying.copy_shapes`).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.assets import door
    >>> d = door()
    >>> mats = np.stack([np.eye(4)] * 2); mats[1, :3, 3] = [5, 0, 0]
    >>> c = placed_copies(d, mats)
    >>> len(c) == 2 * len(d), bool(abs(c.volumes.sum() - 2 * d.volumes.sum()) < 1e-9)
    (True, True)
    """
    m = asset.model
    t = asset.types
    FACE, SHELL = int(ShapeType.FACE), int(ShapeType.SHELL)
    if not np.isin(t, [FACE, SHELL]).all():
        return None
    faces, owner = expand(m, t, asset.indices, FACE)
    if (m.uv_start.view()[faces] >= 0).any():
        return None
    k, nf = len(matrices), len(faces)
    if not k or not nf:
        return ShapeList.from_arrays(m, np.zeros(0, np.int8), np.zeros(0, np.int64))
    verts, ring_len, ring_face, _rn = face_corners(m, faces)
    # the distinct points and edges of each asset shape, shared by its faces: each copy
    # transforms its nv points once and reuses the asset's corner and edge numbering
    # (points told apart by position, so an asset imported corner by corner shares them)
    corner_owner = owner[np.repeat(ring_face, ring_len)].astype(np.float64)
    keyed = np.column_stack([corner_owner, m.pos.view()[verts]])
    pts_k, local = np.unique(keyed, axis=0, return_inverse=True)
    pts, local = pts_k[:, 1:], local.ravel()
    nv = len(pts)
    ring_off = np.zeros(len(ring_len) + 1, dtype=np.int64)
    np.cumsum(ring_len, out=ring_off[1:])
    ep, cedge, _ec = _core.ring_edges(local.astype(np.int64), ring_off, nv)
    lin, shift = matrices[:, :3, :3], matrices[:, :3, 3]
    # copy i's frame: its origin, then the images of the x, y, z axes (lin's columns)
    frames = np.concatenate([shift[:, None, :], lin.transpose(0, 2, 1)], axis=1)
    col = lin.transpose(0, 2, 1)  # col[:, j] = L e_j; cof e_i = L e_j x L e_k (no inverse)
    cof = np.stack(
        [np.cross(col[:, 1], col[:, 2]), np.cross(col[:, 2], col[:, 0]),
         np.cross(col[:, 0], col[:, 1])], axis=2,
    )  # fmt: skip
    det = np.einsum("ki,ki->k", col[:, 0], cof[:, :, 0])  # L e0 . (L e1 x L e2)
    flip = det < 0
    mirrored = bool(flip.any())
    if mirrored:  # mirrored copies: reverse every ring so faces keep facing outwards
        corners = (local[None, :] + nv * np.arange(k)[:, None]).reshape(k, -1)
        start = np.repeat(ring_off[:-1], ring_len)
        L = np.repeat(ring_len, ring_len)
        j = np.arange(len(verts)) - start
        corners[flip] = corners[flip][:, start + (L - j) % L]
    # each copy's face geometry from the asset's: normals by the cofactor matrix
    # det(L) L^-T (reversed for mirrored copies), areas scaled by its length, centroids
    # mapped (an affine map keeps area centroids)
    a_nrm = m.f_normal.view()[faces]
    a_area = m.f_area.view()[faces]
    a_cen = m.f_centroid.view()[faces]
    cof[flip] *= -1.0
    zero = np.zeros((k, 1, 3))
    n_img = _core.copies_in_frames(  # cof @ n per copy and face (the frame map, no shift)
        np.ascontiguousarray(a_nrm, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(np.concatenate([zero, cof.transpose(0, 2, 1)], axis=1)).reshape(-1),
    ).reshape(-1, 3)
    scale = np.sqrt(np.einsum("ij,ij->i", n_img, n_img))
    nrm = np.divide(n_img, np.maximum(scale, 1e-300)[:, None], out=n_img)
    area = (scale.reshape(k, nf) * a_area[None, :]).ravel()
    cen = _core.copies_in_frames(
        np.ascontiguousarray(a_cen, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(frames, dtype=np.float64).reshape(-1),
    ).reshape(-1, 3)
    rpf = np.bincount(ring_face, minlength=nf)
    with m.transaction():
        # every copy's points written straight into the model's vertices
        v0, Pk = m.pos.append_room(k * nv)
        _core.copies_in_frames_into(
            np.ascontiguousarray(pts, dtype=np.float64).reshape(-1),
            np.ascontiguousarray(frames, dtype=np.float64).reshape(-1),
            Pk.reshape(-1),
        )
        if mirrored:  # the reversed rings' edges: found again
            f0 = store_soup(m, Pk, np.tile(ring_len, k), np.tile(rpf, k),
                            corners=corners.ravel(), geometry=(nrm, area, cen),
                            first_vertex=v0)[3]  # fmt: skip
        else:  # every copy the asset's rings and edges, numbered from its own points
            f0 = store_soup(m, Pk, ring_len, rpf, corners=local.astype(np.int64),
                            geometry=(nrm, area, cen), edges=(ep, cedge), copies=k,
                            first_vertex=v0)[3]  # fmt: skip
    new = ShapeList.of_type_range(m, FACE, f0, f0 + k * nf)
    src = np.tile(faces, k)
    m.labels.copy_labels(FACE, src, new.indices)
    mids = m.material_ids(FACE)
    mids[f0 : f0 + k * nf].reshape(k, nf)[:] = mids[faces]  # the asset's, copy after copy
    a = len(t)
    out_idx = np.empty((k, a), dtype=np.int64)
    copy_base = (np.arange(k) * nf)[:, None]
    is_face = t == FACE
    if is_face.any():
        first = np.searchsorted(owner, np.flatnonzero(is_face))  # owner is sorted
        out_idx[:, is_face] = f0 + copy_base + first[None, :]
    is_shell = t == SHELL
    if is_shell.any():
        items = np.flatnonzero(is_shell)
        mine = np.isin(owner, items)
        members = np.flatnonzero(mine)
        lengths = np.bincount(owner[members], minlength=a)[items]
        flat = (f0 + copy_base + members[None, :]).ravel()
        old_shells = asset.indices[items]
        closed = np.tile(m.s_closed.view()[old_shells] == 1, k)
        s0 = m.add_shells(np.tile(lengths, k), flat, closed=closed)
        new_shells = np.arange(s0, s0 + k * len(items))
        m.labels.copy_labels(SHELL, np.tile(old_shells, k), new_shells)
        out_idx[:, is_shell] = new_shells.reshape(k, len(items))
    return ShapeList.from_arrays(m, np.tile(t, k), out_idx.ravel())
