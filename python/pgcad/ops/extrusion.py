"""FaceExtrusion: faces swept along a vector into closed shells, fully labelled."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import offsets_from_lengths
from pgcad.errors import GeometryError
from pgcad.geometry import cross, face_corners, ring_next
from pgcad.ops.base import ConstantValue, Operation
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType
from pgcad.vector import Vector

__all__ = ["FaceExtrusion", "extrude_faces"]


class FaceExtrusion(Operation):
    """Extrude faces into closed, outward-oriented shells.

    The value is a distance along each face's normal or a :class:`~pgcad.Vector`,
    constant, per-face callable or ``F`` expression. ``apply()`` returns the ignored
    shapes, the operated faces (unchanged) and one new :class:`~pgcad.Shell` per face,
    made of new vertices, edges, wires and faces: a bottom face (reversed copy of the
    original), a top face and one side face per ring edge.

    Labels of created shapes (besides ``Operation``): ``Location`` = ``Bottom`` / ``Top``
    / ``Side`` (vertical edges are ``Side``); ``RingNumber`` (0 outer ring, k the k-th hole)
    on ring vertices, ring edges, ring wires, vertical edges and side faces; ``SideIndex``
    (the ring edge a side face or vertical edge comes from; for vertices and ring edges
    their position in the ring). The shell carries ``Operation`` only. Labels of the
    original face are copied onto the shell and its faces (labels survive operations).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import F, Vertex, Wire, Face, ShapeType
    >>> f = Face(Wire([Vertex(0, 0), Vertex(4, 0), Vertex(4, 3), Vertex(0, 3)], closed=True))
    >>> out = FaceExtrusion("Extr1", [f]).set_value(F.area / 4).apply()
    >>> shell = out.of_type(ShapeType.SHELL).first
    >>> shell.is_closed, round(shell.volume, 9), len(shell.faces)
    (True, 36.0, 6)
    >>> len(shell.edges.labeled(Location="Side", RingNumber=0))
    4
    """

    acts_on = (ShapeType.FACE,)

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        m = selected.model
        normals = m.f_normal.view()[selected.indices]
        disp = _displacements(values, normals)
        _reserve(selected)
        # Chunks bound the temporaries; the arena was sized once for all of them.
        parts = [
            extrude_faces(
                selected[i : i + CHUNK],
                disp[i : i + CHUNK],
                self.label(),
                inherit=self.inherit_labels,
            )
            for i in range(0, len(selected), CHUNK)
        ]
        return ShapeList.concat(parts, model=selected.model)


#: Faces extruded per vectorized pass (bounds the temporary arrays, not the result).
CHUNK = 25_000


def _reserve(selected: ShapeList) -> None:
    """Size the model's columns once for the whole extrusion."""
    m = selected.model
    woff = m.f_woff.view()
    idx = selected.indices
    rings = int((woff[idx + 1] - woff[idx]).sum())
    if rings == len(idx):  # the usual case: no holes
        wires = m.f_w.view()[woff[idx]]
    else:
        from pgcad._arrays import csr_gather

        wires, _ = csr_gather(woff, m.f_w.view(), idx)
    vo = m.w_voff.view()
    corners = int((vo[wires + 1] - vo[wires]).sum())
    k = len(idx)
    m.pos.reserve(2 * corners)
    m.ev.reserve(3 * corners)
    for col in (m.w_voff, m.w_eoff, m.w_closed):
        col.reserve(2 * rings + corners)
    for col in (m.w_v, m.w_e):
        col.reserve(2 * corners + 4 * corners)
    for col in (m.f_woff, m.f_normal, m.f_area, m.f_centroid, m.uv_start):
        col.reserve(2 * k + corners)
    m.f_w.reserve(2 * rings + corners)
    m.s_foff.reserve(k)
    m.s_f.reserve(2 * k + corners)


def _displacements(values: Any, normals: NDArray[np.float64]) -> NDArray[np.float64]:
    """Per-face displacement ``(k, 3)`` from distances or vectors."""
    k = len(normals)
    if isinstance(values, ConstantValue):
        v = values.value
        if isinstance(v, Vector) or np.ndim(v) == 1:
            return np.broadcast_to(np.asarray(v, dtype=float)[:3], (k, 3)).copy()
        return normals * float(v)
    if isinstance(values, np.ndarray) and values.dtype != object:
        if values.shape == (k,):
            return normals * values[:, None]
        if values.shape == (k, 3):
            return values.astype(float)
        raise GeometryError(
            f"extrusion values must have shape ({k},) or ({k}, 3), not {values.shape}"
        )
    out = np.empty((k, 3))
    for i, v in enumerate(values):
        if isinstance(v, Vector) or np.ndim(v) == 1:
            out[i] = np.asarray(v, dtype=float)[:3]
        else:
            out[i] = normals[i] * float(v)
    return out


def extrude_faces(
    selected: ShapeList,
    disp: NDArray[np.float64],
    label: dict[str, Any],
    inherit: bool = True,
) -> ShapeList:
    """Vectorized extrusion of faces ``selected`` by displacements ``disp (k, 3)``.

    Returns the new shells. See :class:`FaceExtrusion` for the topology and labels.

    Examples
    --------
    >>> import pgcad
    >>> sq = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0), pgcad.Vertex(2, 2),
    ...                            pgcad.Vertex(0, 2)], closed=True))
    >>> up = np.array([[0.0, 0.0, 2.0]])  # (k, 3) float64
    >>> shells = extrude_faces(pgcad.ShapeList([sq]), up, {"Operation": "X"})
    >>> shells, shells.volumes.tolist(), shells.first.is_closed
    (ShapeList(1 shapes; SHELL: 1; labels: Operation), [8.0], True)
    """
    m = selected.model
    faces = selected.indices
    k = len(faces)
    if not np.all(np.isfinite(disp)):
        bad = int(np.flatnonzero(~np.isfinite(disp).all(axis=1))[0])
        raise GeometryError(f"extrusion of Face#{faces[bad]}: the value is not finite")
    n = np.take(m.f_normal.view(), faces, axis=0)  # (row gathers: np.take, the fast way)
    s = np.sign(np.einsum("ij,ij->i", disp, n))
    if np.any(s == 0):
        bad = int(np.flatnonzero(s == 0)[0])
        raise GeometryError(
            f"extrusion of Face#{faces[bad]}: the vector {tuple(disp[bad])} is zero or lies in "
            "the face's plane"
        )
    verts, L, ring_face, ring_no = face_corners(m, faces)
    C, R = len(verts), len(L)
    ring_start = offsets_from_lengths(L)[:-1]
    cring = np.repeat(np.arange(R), L)
    cface = ring_face[cring]
    j = np.arange(C) - ring_start[cring]
    nxt = ring_next(L)
    P = np.take(m.pos.view(), verts, axis=0)
    D = np.take(disp, cface, axis=0)
    up = s[cface] > 0

    vb = m.add_vertices(P)
    vt = m.add_vertices(P + D)
    ar = np.arange(C)
    e0 = m.add_edges(
        np.concatenate(
            [
                np.stack([vb + ar, vb + nxt], 1),
                np.stack([vt + ar, vt + nxt], 1),
                np.stack([vb + ar, vt + ar], 1),
            ]
        )
    )
    eb, et, ev = e0, e0 + C, e0 + 2 * C
    # Ring order forward and reversed (c0, c_{L-1}, ..., c1), with the matching edges.
    Lc = L[cring]
    rev_v = ring_start[cring] + (Lc - j) % Lc
    rev_e = ring_start[cring] + (Lc - 1 - j)
    fwd_v = np.stack([vb + ar, vb + nxt, vt + nxt, vt + ar], 1)
    fwd_e = np.stack([eb + ar, ev + nxt, et + ar, ev + ar], 1)
    if up.all():  # the usual case: no per-corner choice needed
        top_v, top_e, bot_v, bot_e = vt + ar, et + ar, vb + rev_v, eb + rev_e
        side_v, side_e = fwd_v, fwd_e
    else:
        top_v = vt + np.where(up, ar, rev_v)
        top_e = et + np.where(up, ar, rev_e)
        bot_v = vb + np.where(up, rev_v, ar)
        bot_e = eb + np.where(up, rev_e, ar)
        u = up[:, None]
        side_v = np.where(u, fwd_v, np.stack([vb + ar, vt + ar, vt + nxt, vb + nxt], 1))
        side_e = np.where(u, fwd_e, np.stack([ev + ar, et + ar, ev + nxt, eb + ar], 1))
    four = np.full(C, 4, dtype=np.int64)
    w0 = m.add_wires(
        np.concatenate([L, L, four]),
        np.concatenate([bot_v, top_v, side_v.reshape(-1)]),
        np.concatenate([L, L, four]),
        np.concatenate([bot_e, top_e, side_e.reshape(-1)]),
        True,
    )
    rings_per_face = np.bincount(ring_face, minlength=k)
    area = m.f_area.view()[faces]
    cen = np.take(m.f_centroid.view(), faces, axis=0)
    Pn = np.take(P, nxt, axis=0)
    side_va = 0.5 * cross(Pn + D - P, P + D - Pn) * s[cface][:, None]
    side_area = np.linalg.norm(side_va, axis=1)
    if not (side_area > 0).all():
        # faces pass pgcad.validation (no zero-length edge); this guards faces stored
        # by other means, so that no NaN normal is ever stored
        c = int(np.flatnonzero(~(side_area > 0))[0])
        raise GeometryError(
            f"extrusion of Face#{faces[cface[c]]}: its ring edge {int(j[c])} has zero length"
        )
    side_n = side_va / side_area[:, None]
    f0 = m.add_faces(
        np.concatenate([rings_per_face, rings_per_face, np.ones(C, np.int64)]),
        np.concatenate([w0 + np.arange(R), w0 + R + np.arange(R), w0 + 2 * R + ar]),
        normals=np.concatenate([-s[:, None] * n, s[:, None] * n, side_n]),
        areas=np.concatenate([area, area, side_area]),
        centroids=np.concatenate([cen, cen + disp, (P + Pn) / 2 + D / 2]),
    )
    corners_per_face = np.bincount(cface, minlength=k)
    shell_off = offsets_from_lengths(corners_per_face + 2)
    shell_faces = np.empty(2 * k + C, dtype=np.int64)
    shell_faces[shell_off[:-1]] = f0 + np.arange(k)
    shell_faces[shell_off[:-1] + 1] = f0 + k + np.arange(k)
    face_corner_start = offsets_from_lengths(corners_per_face)[:-1]
    shell_faces[shell_off[cface] + 2 + (ar - face_corner_start[cface])] = f0 + 2 * k + ar
    # a prism of a valid face is watertight, unless its height vanishes beside its coordinates
    height = np.abs(np.einsum("ij,ij->i", disp, n))
    scale = max(float(np.abs(P).max()) if len(P) else 0.0, 1.0)
    s0 = m.add_shells(corners_per_face + 2, shell_faces, closed=height > 1e-6 * scale)

    # Labels: one batch per kind of created shape, owners are index ranges.
    if inherit:
        store, FACE = m.labels, int(ShapeType.FACE)
        store.copy_labels(FACE, faces, np.arange(s0, s0 + k), int(ShapeType.SHELL))
        store.copy_labels(FACE, faces, f0 + np.arange(k))
        store.copy_labels(FACE, faces, f0 + k + np.arange(k))
        store.copy_labels(FACE, faces[cface], f0 + 2 * k + ar)
    ring_c = ring_no[cring]
    lab = m.labels.add_batch
    V, E, W, Fc = (
        int(t) for t in (ShapeType.VERTEX, ShapeType.EDGE, ShapeType.WIRE, ShapeType.FACE)
    )
    for loc, start in (("Bottom", vb), ("Top", vt)):
        lab(
            V,
            range(start, start + C),
            {**label, "Location": loc, "RingNumber": ring_c, "SideIndex": j},
        )
    for loc, start in (("Bottom", eb), ("Top", et), ("Side", ev)):
        lab(
            E,
            range(start, start + C),
            {**label, "Location": loc, "RingNumber": ring_c, "SideIndex": j},
        )
    lab(W, range(w0, w0 + R), {**label, "Location": "Bottom", "RingNumber": ring_no})
    lab(W, range(w0 + R, w0 + 2 * R), {**label, "Location": "Top", "RingNumber": ring_no})
    lab(
        W,
        range(w0 + 2 * R, w0 + 2 * R + C),
        {**label, "Location": "Side", "RingNumber": ring_c, "SideIndex": j},
    )
    lab(Fc, range(f0, f0 + k), {**label, "Location": "Bottom"})
    lab(Fc, range(f0 + k, f0 + 2 * k), {**label, "Location": "Top"})
    lab(
        Fc,
        range(f0 + 2 * k, f0 + 2 * k + C),
        {**label, "Location": "Side", "RingNumber": ring_c, "SideIndex": j},
    )
    lab(int(ShapeType.SHELL), range(s0, s0 + k), dict(label))
    return ShapeList.of_type_range(m, int(ShapeType.SHELL), s0, s0 + k)
