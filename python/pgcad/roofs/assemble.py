"""Soup -> topology: roof soups become vertices, edges, wires, faces and shells.

One call per operation: world positions through the faces' frames, distinct edges and
the faces' geometry from the Rust core, every new shape added in bulk, then the labels
(``Location``, ``RoofPart``, ``RoofEdge``, ``SideIndex``/``RingNumber``, ``RoofKind``,
``RoofFallback``, ``RoofStatus``), one label batch per categorical value.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad._arrays import offsets_from_lengths
from pgcad.build import store_soup
from pgcad.geometry import polygon_geometry
from pgcad.roofs.footprint import Frames
from pgcad.roofs.params import I64, P_BOTTOM, P_WALL, PART_NAMES, B
from pgcad.roofs.soup import Soup
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["Outcome", "assemble"]

#: ``RoofEdge`` names by the codes of ``_core.roof_edge_kinds``.
EDGE_KINDS = ["", "Ridge", "Hip", "Valley", "Seam", "Break", "Eave", "Rake"]


class Outcome(NamedTuple):
    """What became of each of ``k`` roofs (the shell labels).

    Attributes
    ----------
    kinds : (k,) object
        The requested kind (``RoofKind``).
    status : (k,) object
        ``RoofStatus`` ("" none).
    fallback : (k,) object
        ``RoofFallback``, the kind used instead ("" none).
    exact : (k,) bool
        Whether the roof stands on the face's own corner points (no overhang): its
        bottom corners then take the face's positions bit for bit.

    Examples
    --------
    >>> out = Outcome(np.array(["gabled"], object), np.array([""], object),
    ...               np.array([""], object), np.ones(1, bool))
    >>> out.kinds.tolist(), out.exact.tolist()
    (['gabled'], [True])
    """

    kinds: NDArray[np.object_]
    status: NDArray[np.object_]
    fallback: NDArray[np.object_]
    exact: B


def assemble(
    m: Any,
    faces: I64,
    s: Soup,
    fr: Frames,
    out: Outcome,
    label: dict[str, Any],
    inherit: bool,
) -> ShapeList:
    """Add the roofs of soup ``s`` (one per face of ``faces (k,)``, points in the local
    frames ``fr``) to model ``m`` as closed shells, labelled; returns the ``k`` shells.
    Every roof of the soup was validated (closed and consistently oriented), so the
    shells are stored as known closed.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.build import faces_from_rings
    >>> from pgcad.roofs.footprint import Footprints, local_frames
    >>> from pgcad.roofs.kinds import skeleton_soup
    >>> with pgcad.Model() as m:
    ...     fs = faces_from_rings([[0, 0, 0], [4, 0, 0], [4, 2, 0], [0, 2, 0]], [4], [1])
    >>> fr = local_frames(m, fs.indices)
    >>> fp = Footprints(fr.uv, fr.L, fr.ring_face, fr.ring_no, np.arange(4), 1,
    ...                 np.array([45.0]), np.array([np.nan]), np.full((1, 2), np.nan),
    ...                 np.zeros(1, np.int8), "gabled")
    >>> soup = skeleton_soup(fp)[0]
    >>> out = Outcome(np.array(["gabled"], object), np.array([""], object),
    ...               np.array([""], object), np.ones(1, bool))
    >>> shells = assemble(m, fs.indices, soup, fr, out, {"Operation": "Roof"}, True)
    >>> shells.volumes.round(9).tolist(), shells.first.is_closed, len(shells.first.faces)
    ([4.0], True, 5)
    """
    k = len(faces)
    # the soup's order is kept (vertices, edges, wires and faces of a roof need not be
    # contiguous); each shell lists its faces in soup order
    corners, ring_len, face_rings, face_roof = s.corners, s.ring_len, s.face_rings, s.face_roof
    part, fcorner, fsrc = s.face_part, s.face_corner, s.face_src
    pts, pt_roof, pt_corner = s.pts, s.pt_roof, s.pt_corner
    P, Z = fr.P, fr.Z
    c_ring_no, c_j = fr.c_ring_no, fr.c_j
    kinds, status, fallback = out.kinds, out.status, out.fallback
    # world positions
    frames = np.ascontiguousarray(np.concatenate([fr.origin, fr.X, fr.Y, Z], axis=1))
    W = _core.frame_points(
        np.ascontiguousarray(pts, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(pt_roof, dtype=np.int64),
        frames.reshape(-1),
    ).reshape(-1, 3)
    ex = (pt_corner >= 0) & out.exact[pt_roof] & (np.abs(pts[:, 2]) == 0)
    W[ex] = P[pt_corner[ex]]
    NP, R, NF = len(W), len(ring_len), len(face_rings)
    # distinct edges (sorted by their point pair) and each edge's first two corners: one
    # pass of the Rust core
    ring_off = offsets_from_lengths(ring_len).astype(np.int64)
    ep, cedge, ec = _core.ring_edges(np.ascontiguousarray(corners, dtype=np.int64), ring_off, NP)
    ep, ec = ep.reshape(-1, 2), ec.reshape(-1, 2)
    NE = len(ep)
    # face geometry (normals, areas, centroids) in one pass of the Rust core
    rface = np.repeat(np.arange(NF), face_rings)
    nrm, area, cen = polygon_geometry(W, corners, ring_len, rface, NF)
    v0, e0, w0, f0 = store_soup(
        m, W, ring_len, face_rings, corners=corners, geometry=(nrm, area, cen), edges=(ep, cedge)
    )
    fcount = np.bincount(face_roof, minlength=k)
    forder = np.argsort(face_roof, kind="stable")
    s0 = m.add_shells(fcount, f0 + forder, closed=True)  # every roof was validated
    # ---- labels
    store = m.labels
    FACE, EDGE, VERT, WIRE, SHELL = (
        int(t)
        for t in (ShapeType.FACE, ShapeType.EDGE, ShapeType.VERTEX, ShapeType.WIRE, ShapeType.SHELL)
    )
    if inherit:
        store.copy_labels(FACE, faces, s0 + np.arange(k), SHELL)
        store.copy_labels(FACE, faces[face_roof], f0 + np.arange(NF))

    def lab(
        t: int,
        owners: I64,
        cols: dict[str, Any],
        by: str | None = None,
        cat: NDArray[Any] | None = None,
        names: Sequence[str] | None = None,
    ) -> None:
        """One batch per value of the categorical column ``by`` (constant strings are
        stored much faster than per-row strings). ``cat`` holds the values, or with
        ``names`` small int codes into them ("" adds no ``by`` key)."""
        if len(owners) == 0:
            return
        if by is None or cat is None:
            store.add_batch(t, owners, cols)
            return
        if names is None:
            u, inv = np.unique(cat.astype(str), return_inverse=True)
            vals = u.tolist()
        else:
            inv = np.asarray(cat)
            vals = list(names)
        counts = np.bincount(inv.reshape(-1), minlength=len(vals))
        for i in np.flatnonzero(counts).tolist():
            msk = inv == i
            sub = {kk: (v[msk] if isinstance(v, np.ndarray) else v) for kk, v in cols.items()}
            if vals[i]:
                sub[by] = vals[i]
            store.add_batch(t, owners[msk], sub)

    fids = f0 + np.arange(NF)
    is_bot = part == P_BOTTOM
    is_wall = part == P_WALL
    is_roof = ~is_bot & ~is_wall
    has_side = fcorner >= 0
    pnames = PART_NAMES.tolist()
    lab(FACE, fids[is_bot], {**label, "Location": "Bottom"})
    m_rs = is_roof & has_side
    lab(
        FACE,
        fids[m_rs],
        {
            **label,
            "Location": "Roof",
            "RingNumber": c_ring_no[fcorner[m_rs]],
            "SideIndex": c_j[fcorner[m_rs]],
        },
        "RoofPart",
        part[m_rs],
        pnames,
    )
    m_rn = is_roof & ~has_side
    lab(FACE, fids[m_rn], {**label, "Location": "Roof"}, "RoofPart", part[m_rn], pnames)
    lab(
        FACE,
        fids[is_wall],
        {
            **label,
            "Location": "Side",
            "RoofPart": "Wall",
            "RingNumber": c_ring_no[fcorner[is_wall]],
            "SideIndex": c_j[fcorner[is_wall]],
        },
    )
    # wires
    wloc = np.where(is_bot, 0, np.where(is_wall, 1, 2))[rface]
    lab(WIRE, w0 + np.arange(R), dict(label), "Location", wloc, ["Bottom", "Side", "Roof"])
    # vertices
    onb = pt_corner >= 0
    vids = v0 + np.arange(NP)
    lab(
        VERT,
        vids[onb],
        {
            **label,
            "Location": "Bottom",
            "RingNumber": c_ring_no[pt_corner[onb]],
            "SideIndex": c_j[pt_corner[onb]],
        },
    )
    lab(VERT, vids[~onb], {**label, "Location": "Roof"})
    # edges: the two faces of each edge (closed shells: exactly two corner uses) and its
    # RoofEdge kind, from its rise, convexity and dihedral angle (one pass of the Rust core)
    c1, c2 = ec[:, 0], ec[:, 1]
    f1, f2, kindv = _core.roof_edge_kinds(
        np.ascontiguousarray(W).reshape(-1),
        np.ascontiguousarray(corners, dtype=np.int64),
        ring_off,
        offsets_from_lengths(face_rings).astype(np.int64),
        np.ascontiguousarray(nrm).reshape(-1),
        np.ascontiguousarray(face_roof, dtype=np.int64),
        np.ascontiguousarray(Z, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(part, dtype=np.int64),
        np.ascontiguousarray(fsrc, dtype=np.int64),
        np.ascontiguousarray(ec).reshape(-1),
    )
    p1, p2 = part[f1], part[f2]
    bottom = (p1 == P_BOTTOM) | (p2 == P_BOTTOM)
    ek = EDGE_KINDS
    eids = e0 + np.arange(NE)
    # footprint edges: the bottom ring runs reversed, its edge a->b is the footprint edge from b
    cb = np.where(p1[bottom] == P_BOTTOM, c1[bottom], c2[bottom])
    rb = np.searchsorted(ring_off, cb, side="right") - 1  # the ring of each (few)
    nb = np.where(cb + 1 < ring_off[rb + 1], cb + 1, ring_off[rb])
    fc = np.maximum(pt_corner[corners[nb]], 0)
    lab(
        EDGE,
        eids[bottom],
        {
            **label,
            "Location": "Bottom",
            "RingNumber": c_ring_no[fc],
            "SideIndex": c_j[fc],
        },
        "RoofEdge",
        kindv[bottom],
        ek,
    )
    rest = ~bottom
    side = rest & (p1 == P_WALL) & (p2 == P_WALL)
    lab(EDGE, eids[side], {**label, "Location": "Side"})
    rr = rest & ~side
    lab(EDGE, eids[rr], {**label, "Location": "Roof"}, "RoofEdge", kindv[rr], ek)
    # shells
    lab(SHELL, s0 + np.arange(k), dict(label), "RoofKind", kinds)
    fb = np.flatnonzero(fallback != "")
    lab(SHELL, s0 + fb, {}, "RoofFallback", fallback[fb])
    st = np.flatnonzero(status != "")
    lab(SHELL, s0 + st, {}, "RoofStatus", status[st])
    return ShapeList.of_type_range(m, SHELL, s0, s0 + k)
