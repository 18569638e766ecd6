"""Per-kind roof builders: footprints in, roof soups out.

Plane roofs (``flat``, ``skillion``: a prism under a plane), fans (``pyramidal``),
stacked scaled rings (``onion`` over star-shaped footprints) and the skeleton kinds (the
weighted straight skeleton with the kind's edge weights and height profile; see
:mod:`pgcad.roofs.bands`). Every builder takes :class:`~pgcad.roofs.footprint.Footprints`
in local frames and returns a :class:`~pgcad.roofs.soup.Soup` whose point ``h`` is the
height above the face.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import offsets_from_lengths
from pgcad.roofs.bands import avoid_nodes, half_hip, interp_rows, run_skeleton, split_bands
from pgcad.roofs.footprint import (
    Footprints,
    gable_edges,
    longest_outer_edge,
    star_center,
)
from pgcad.roofs.params import (
    F64,
    FLAT_HEIGHT,
    GABLE_FAMILY,
    P_BOTTOM,
    P_FLAT,
    P_GABLE,
    P_SLOPE,
    P_WALL,
    B,
)
from pgcad.roofs.soup import Pieces, Soup, bottom_faces

__all__ = [
    "edge_weights",
    "fit_height",
    "flat0_soup",
    "flat_soup",
    "onion_soup",
    "prism_soup",
    "profile",
    "pyramid_soup",
    "skeleton_soup",
    "skillion_soup",
]


def prism_soup(fp: Footprints, h: F64, top_part: int) -> Soup:
    """A footprint under a plane: top (lifted rings), walls where the height is > 0,
    bottom. ``h`` is the height per corner ``(c,)``; heights within the weld radius
    (``fp.radius``) are 0. With every height 0 the top face shares the bottom face's
    points: a closed roof of zero thickness (``flat0``).

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "skillion")
    >>> from pgcad.roofs.soup import check_soup
    >>> s = prism_soup(fp, np.array([0.0, 1.0, 1.0, 0.0]), 1)  # (c,): 1 m high on the right
    >>> _dev, closed, volume = check_soup(s, 1)
    >>> closed.tolist(), volume.round(9).tolist()
    ([True], [4.0])
    """
    C = len(fp.uv)
    zero = h <= fp.weld_radius()[fp.cface]
    h = np.where(zero, 0.0, h)
    # points: footprint corners 0..C-1, then lifted corners for non-zero heights
    lifted = np.flatnonzero(~zero)
    top_id = np.arange(C)
    top_id[lifted] = C + np.arange(len(lifted))
    pts = np.concatenate(
        [np.column_stack([fp.uv, np.zeros(C)]), np.column_stack([fp.uv[lifted], h[lifted]])]
    )
    pt_roof = np.concatenate([fp.cface, fp.cface[lifted]])
    pt_corner = np.concatenate([np.arange(C), np.full(len(lifted), -1)])
    # bottom
    bc, bl, bfr = bottom_faces(fp, 0)
    # top: rings in face order
    tc, tl, tfr = top_id, fp.L.copy(), fp.rings_per_face
    # walls: edges with a non-zero height at one end at least
    a, b = np.arange(C), fp.nxt
    wall = ~(zero[a] & zero[b])
    wa, wb = a[wall], b[wall]
    quad = np.stack([wa, wb, top_id[wb], top_id[wa]], 1)
    keep = np.ones_like(quad, dtype=bool)
    keep[:, 2] = ~zero[wb]
    keep[:, 3] = ~zero[wa]
    wl = keep.sum(1)
    wc = quad[keep]
    k = fp.k
    nw = len(wa)
    corners = np.concatenate([bc, tc, wc])
    ring_len = np.concatenate([bl, tl, wl])
    face_rings = np.concatenate([bfr, tfr, np.ones(nw, np.int64)])
    face_roof = np.concatenate([np.arange(k), np.arange(k), fp.cface[wa]])
    face_part = np.concatenate([np.full(k, P_BOTTOM), np.full(k, top_part), np.full(nw, P_WALL)])
    face_corner = np.concatenate([np.full(2 * k, -1), wa])
    face_src = np.arange(len(face_rings))
    return Soup(
        pts,
        pt_roof,
        pt_corner,
        corners,
        ring_len,
        face_rings,
        face_roof,
        face_part,
        face_corner,
        face_src,
    )


def skillion_soup(fp: Footprints) -> Soup:
    """Skillion (shed) roofs: one plane at ``pitch`` sloping along ``direction`` (by
    default across the longest outer edge), with walls below it.

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "skillion")
    >>> from pgcad.roofs.soup import check_soup
    >>> s = skillion_soup(fp)  # 45 degrees over the 2 m depth: up to 2 m
    >>> _dev, closed, volume = check_soup(s, 1)
    >>> closed.tolist(), volume.round(9).tolist(), round(float(s.pts[:, 2].max()), 9)
    ([True], [8.0], 2.0)
    """
    _, ev = longest_outer_edge(fp)
    outward = np.column_stack([ev[:, 1], -ev[:, 0]])  # right normal = outward for CCW
    d = np.where((fp.orient == 1)[:, None], ev, outward)
    given = np.isfinite(fp.dirv[:, 0])
    d = np.where(given[:, None], fp.dirv, d)
    proj = np.einsum("ij,ij->i", fp.uv, d[fp.cface])
    pmax = np.full(fp.k, -np.inf)
    pmin = np.full(fp.k, np.inf)
    np.maximum.at(pmax, fp.cface, proj)
    np.minimum.at(pmin, fp.cface, proj)
    run = pmax[fp.cface] - proj  # horizontal distance from the lowest corner's line
    span = np.maximum(pmax - pmin, 1e-300)
    s = np.tan(np.radians(fp.pitch))
    hh = np.where(np.isfinite(fp.height), fp.height / span, s)
    return prism_soup(fp, run * hh[fp.cface], P_SLOPE)


def flat0_soup(fp: Footprints) -> Soup:
    """Flat roofs of zero thickness: the top face on the bottom face's points (every edge
    used once in each direction: closed, volume 0). The last fallback, always valid.

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([0.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "flat")
    >>> from pgcad.roofs.soup import check_soup
    >>> _dev, closed, volume = check_soup(flat0_soup(fp), 1)
    >>> closed.tolist(), volume.tolist()
    ([True], [0.0])
    """
    return prism_soup(fp, np.zeros(len(fp.uv)), P_FLAT)


def fit_height(s: Soup, height: F64) -> None:
    """Scale the heights of each roof of ``s`` (in place) so that its highest point is
    ``height (k,)`` where given (finite): a uniform scaling along the normal keeps every
    face planar and the roof closed; ``pitch`` then only shapes the roof.

    Examples
    --------
    >>> from pgcad.roofs.soup import Soup
    >>> s = Soup(np.array([[0, 0, 0.0], [1, 0, 3.0], [5, 0, 2.0]]), np.array([0, 0, 1]),
    ...          np.full(3, -1), np.array([0, 1, 2]), *[np.zeros(0, np.int64)] * 6)
    >>> fit_height(s, np.array([1.5, np.nan]))
    >>> s.pts[:, 2].tolist()
    [0.0, 1.5, 2.0]
    """
    k = len(height)
    if not len(s.corners) or not np.isfinite(height).any():
        return
    top = np.zeros(k)  # over the points the faces use (a half-hip leaves some unused)
    np.maximum.at(top, s.pt_roof[s.corners], s.pts[s.corners, 2])
    f = np.where(np.isfinite(height) & (top > 0), height / np.where(top > 0, top, 1.0), 1.0)
    if (f != 1.0).any():
        s.pts[:, 2] *= f[s.pt_roof]


def flat_soup(fp: Footprints) -> Soup:
    """Flat roofs: a slab of ``height`` (by default 0.3 m) over the footprint, a flat
    top and walls (:func:`prism_soup` with one height).

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([0.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "flat")
    >>> s = flat_soup(fp)
    >>> from pgcad.roofs.soup import check_soup
    >>> _dev, closed, volume = check_soup(s, 1)
    >>> closed.tolist(), volume.round(9).tolist(), float(s.pts[:, 2].max())  # 8 m² x 0.3 m
    ([True], [2.4], 0.3)
    """
    h = np.where(np.isfinite(fp.height), fp.height, FLAT_HEIGHT)
    return prism_soup(fp, h[fp.cface].astype(float), P_FLAT)


#: Onion profile (radius factor, height / radius) from the footprint to the tip.
_ONION_R = np.array([1.0, 1.1, 1.16, 1.12, 0.98, 0.72, 0.42, 0.2, 0.08, 0.0])
_ONION_Z = np.array([0.0, 0.14, 0.32, 0.52, 0.72, 0.92, 1.1, 1.28, 1.5, 1.9])


def onion_soup(fp: Footprints) -> tuple[Soup | None, B]:
    """Onion domes over star-shaped single-ring footprints: copies of the ring scaled
    about the centroid (bulging beyond the footprint) stacked to a tip; every band face is
    a trapezoid (two parallel sides), so planar. Returns ``(soup, ok)`` like pyramids.

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "onion")
    >>> from pgcad.roofs.soup import check_soup
    >>> s, ok = onion_soup(fp)
    >>> _dev, closed, volume = check_soup(s, 1)
    >>> ok.tolist(), closed.tolist(), bool(volume[0] > 8.0)  # bulges beyond the footprint
    ([True], [True], True)
    """
    cen, _dmin, ok = star_center(fp, kernel=False)  # a bulb about the centroid only
    if not ok.any():
        return None, ok
    sub = fp.subset(np.flatnonzero(ok))
    cmap = np.flatnonzero(ok[fp.cface])
    C, k = len(sub.uv), sub.k
    cen = cen[ok]
    q = sub.uv[sub.nxt]
    area = np.bincount(sub.cface, sub.uv[:, 0] * q[:, 1] - sub.uv[:, 1] * q[:, 0], k) / 2.0
    rad = np.sqrt(np.abs(area) / np.pi)  # radius of the circle of the same area
    top = _ONION_Z[-1]
    H = np.where(np.isfinite(sub.height), sub.height, rad * top)
    K = len(_ONION_R)  # rings 0..K-2 are scaled copies, ring K-1 is the tip
    rel = sub.uv - cen[sub.cface]
    rings = [np.column_stack([sub.uv, np.zeros(C)])]
    for i in range(1, K - 1):
        xy = cen[sub.cface] + _ONION_R[i] * rel
        rings.append(np.column_stack([xy, (H * _ONION_Z[i] / top)[sub.cface]]))
    tip = np.column_stack([cen, H])
    pts = np.concatenate([*rings, tip])
    nr = K - 1
    pt_roof = np.concatenate([np.tile(sub.cface, nr), np.arange(k)])
    pt_corner = np.concatenate([cmap, np.full(C * (nr - 1) + k, -1)])
    a = np.arange(C)
    b = sub.nxt
    quads = [
        np.stack([a + i * C, b + i * C, b + (i + 1) * C, a + (i + 1) * C], 1) for i in range(nr - 1)
    ]
    tri = np.stack([a + (nr - 1) * C, b + (nr - 1) * C, nr * C + sub.cface], 1)
    bc, bl, bfr = bottom_faces(sub, 0)
    nq = C * (nr - 1)
    side = np.concatenate([np.tile(a, nr - 1), a])
    soup = Soup(
        pts,
        pt_roof,
        pt_corner,
        np.concatenate([bc, *(q.reshape(-1) for q in quads), tri.reshape(-1)]),
        np.concatenate([bl, np.full(nq, 4), np.full(C, 3)]),
        np.concatenate([bfr, np.ones(nq + C, np.int64)]),
        np.concatenate([np.arange(k), sub.cface[side]]),
        np.concatenate([np.full(k, P_BOTTOM), np.full(nq + C, P_SLOPE)]),
        np.concatenate([np.full(k, -1), cmap[side]]),
        np.concatenate([-1 - np.arange(k), side]),
    )
    return soup, ok


def pyramid_soup(fp: Footprints) -> tuple[Soup | None, B]:
    """Pyramids over star-shaped single-ring footprints; returns ``(soup, ok)`` where
    ``ok (k,)`` marks the footprints built (the soup holds only those, renumbered).

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "pyramidal")
    >>> from pgcad.roofs.soup import check_soup
    >>> s, ok = pyramid_soup(fp)  # 45 degrees: the apex 1 m up
    >>> _dev, closed, volume = check_soup(s, 1)
    >>> ok.tolist(), closed.tolist(), volume.round(6).tolist()  # 8 m² x 1 m / 3
    ([True], [True], [2.666667])
    """
    apex, dmin, ok = star_center(fp)
    if not ok.any():
        return None, ok
    sub = fp.subset(np.flatnonzero(ok))
    C = len(sub.uv)
    k = sub.k
    a = sub.uv
    apex, dmin = apex[ok], dmin[ok]
    e = sub.uv[sub.nxt] - a
    ln = np.hypot(e[:, 0], e[:, 1])
    H = np.where(np.isfinite(sub.height), sub.height, np.tan(np.radians(sub.pitch)) * dmin)
    pts = np.concatenate([np.column_stack([a, np.zeros(C)]), np.column_stack([apex, H])])
    pt_roof = np.concatenate([sub.cface, np.arange(k)])
    cmap = np.flatnonzero(ok[fp.cface])  # sub corner -> corner of ``fp``
    pt_corner = np.concatenate([cmap, np.full(k, -1)])
    bc, bl, bfr = bottom_faces(sub, 0)
    tri = np.stack([np.arange(C), sub.nxt, C + sub.cface], 1)
    keep = ln > 1e-12
    tri = tri[keep]
    nt = len(tri)
    soup = Soup(
        pts,
        pt_roof,
        pt_corner,
        np.concatenate([bc, tri.reshape(-1)]),
        np.concatenate([bl, np.full(nt, 3)]),
        np.concatenate([bfr, np.ones(nt, np.int64)]),
        np.concatenate([np.arange(k), sub.cface[keep]]),
        np.concatenate([np.full(k, P_BOTTOM), np.full(nt, P_SLOPE)]),
        np.concatenate([np.full(k, -1), cmap[np.flatnonzero(keep)]]),
        np.arange(k + nt),
    )
    return soup, ok


def profile(fp: Footprints, tmax: F64) -> tuple[F64, F64]:
    """Breakpoints ``T (k, K)`` in skeleton time and heights ``H (k, K)`` of the kind.

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "gambrel")
    >>> T, H = profile(fp, np.array([1.0]))  # (k, K): a steep lower and a flat upper slope
    >>> T.tolist(), H.round(6).tolist()
    ([[0.0, 0.5, 1.0]], [[0.0, 0.5, 0.707107]])
    """
    kind = fp.kind
    s = np.tan(np.radians(fp.pitch))
    given = np.isfinite(fp.height)
    if kind in ("mansard", "gambrel"):
        f = 0.3 if kind == "mansard" else 0.5
        s2 = np.tan(np.radians(fp.pitch / 2.0))
        T = np.stack([np.zeros_like(tmax), f * tmax, tmax], 1)
        H = np.stack([np.zeros_like(tmax), s * f * tmax, s * f * tmax + s2 * (1 - f) * tmax], 1)
    elif kind in ("dome", "round", "onion~"):
        if kind == "onion~":
            u = np.array([0.0, 0.02, 0.08, 0.2, 0.38, 0.58, 0.75, 0.88, 1.0])
            z = np.array([0.0, 0.3, 0.6, 0.85, 1.0, 1.08, 1.16, 1.3, 1.75])
        else:
            th = np.linspace(0.0, np.pi / 2, 9)
            u, z = 1.0 - np.cos(th), np.sin(th)
        T = tmax[:, None] * u[None, :]
        H = tmax[:, None] * z[None, :]
    else:
        T = np.stack([np.zeros_like(tmax), tmax], 1)
        H = np.stack([np.zeros_like(tmax), s * tmax], 1)
    top = H[:, -1]
    scale = np.where(given & (top > 0), fp.height / np.where(top > 0, top, 1.0), 1.0)
    return T, H * scale[:, None]


def edge_weights(fp: Footprints) -> tuple[F64, B]:
    """Edge weights of the kind and, per footprint, whether a gable end was found.

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "gabled")
    >>> w, found = edge_weights(fp)  # gable ends (weight 0) on the short sides
    >>> w.tolist(), found.tolist()
    ([1.0, 0.0, 1.0, 0.0], [True])
    """
    C = len(fp.uv)
    w = np.ones(C)
    if fp.kind not in GABLE_FAMILY:
        return w, np.ones(fp.k, dtype=bool)
    g = gable_edges(fp.uv, fp.L, fp.rings_per_face, fp.orient, fp.dirv)
    w[g] = 0.0
    found = np.bincount(fp.cface, g, fp.k) > 0
    if fp.kind == "saltbox":
        e = fp.uv[fp.nxt] - fp.uv
        ln = np.hypot(e[:, 0], e[:, 1])
        outward = np.column_stack([e[:, 1], -e[:, 0]]) / np.maximum(ln, 1e-300)[:, None]
        _, ev = longest_outer_edge(fp)
        d = np.column_stack([ev[:, 1], -ev[:, 0]])
        d = np.where(np.isfinite(fp.dirv[:, :1]), fp.dirv, d)
        facing = np.einsum("ij,ij->i", outward, d[fp.cface]) > 0.5
        w[facing & ~g] = 2.0
    return w, found


def skeleton_soup(
    fp: Footprints, weights: tuple[F64, B] | None = None
) -> tuple[Soup, NDArray[np.uint8], B, B]:
    """Roofs of a skeleton kind (``fp.kind``) with the edge ``weights`` of
    :func:`edge_weights` (computed when not given); returns ``(soup, skeleton status (k,),
    gable found (k,), broken (k,))`` (broken: the half-hip's upper part could not be
    built).

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> rect = np.array([[-2, -1], [2, -1], [2, 1], [-2, 1]], float)  # (c, 2): 4 m x 2 m
    >>> fp = Footprints(rect, np.array([len(rect)]), np.array([0]), np.array([0]),
    ...                 np.arange(len(rect)), 1, np.array([45.0]), np.array([np.nan]),
    ...                 np.full((1, 2), np.nan), np.zeros(1, np.int8), "gabled")
    >>> from pgcad.roofs.soup import check_soup
    >>> s, status, gable, broken = skeleton_soup(fp)  # 45 degrees: the ridge 1 m up
    >>> status.tolist(), gable.tolist(), broken.tolist(), check_soup(s, 1)[2].round(9).tolist()
    ([0], [True], [False], [4.0])
    """
    w, found = edge_weights(fp) if weights is None else weights
    sk = run_skeleton(fp.uv, fp.L, fp.rings_per_face, w)
    C = len(fp.uv)
    k = fp.k
    nodes = sk.nodes
    node_roof = np.repeat(np.arange(k), np.diff(sk.node_off))
    tmax = np.zeros(k)
    np.maximum.at(tmax, node_roof, nodes[:, 2])
    # nodes: the first of each polygon are its corners, in corner order
    local = np.arange(len(nodes)) - sk.node_off[:-1][node_roof]
    ncorner = np.bincount(fp.cface, minlength=k)
    is_corner = local < ncorner[node_roof]
    corner_start = offsets_from_lengths(ncorner)[:-1]
    fl = np.diff(sk.face_off)
    fmask = fl >= 3
    face_corner = np.flatnonzero(fmask)
    pc = Pieces(
        nodes.copy(),  # x, y, t
        node_roof,
        np.where(is_corner, corner_start[node_roof] + local, -1),
        sk.face_nodes[np.repeat(fmask, fl)],
        fl[fmask],
        fp.cface[face_corner],
        np.where(w[face_corner] == 0.0, P_GABLE, P_SLOPE),
        face_corner,
        np.arange(len(face_corner)),
    )
    broken = np.zeros(k, dtype=bool)
    if fp.kind == "half-hipped":
        pc, broken = half_hip(fp, pc, tmax)
    else:
        T, H = profile(fp, tmax)
        if T.shape[1] > 2:
            T = avoid_nodes(T, pc.pts[:, 2], pc.pt_roof)
            pc = split_bands(pc, T)
        pc.pts[:, 2] = interp_rows(pc.pts[:, 2], pc.pt_roof, T, H)
    bc, bl, bfr = bottom_faces(fp, 0)
    # bottom corners are the corner nodes: node id of corner c
    corner_node = np.empty(C, dtype=np.int64)
    cn = np.flatnonzero(pc.pt_corner >= 0)
    corner_node[pc.pt_corner[cn]] = cn
    nf = len(pc.ring_len)
    soup = Soup(
        pc.pts,
        pc.pt_roof,
        pc.pt_corner,
        np.concatenate([corner_node[bc], pc.corners]),
        np.concatenate([bl, pc.ring_len]),
        np.concatenate([bfr, np.ones(nf, np.int64)]),
        np.concatenate([np.arange(k), pc.face_roof]),
        np.concatenate([np.full(k, P_BOTTOM), pc.part]),
        np.concatenate([np.full(k, -1), pc.face_corner]),
        np.concatenate([-1 - np.arange(k), pc.face_src]),
    )
    return soup, sk.status, found, broken
