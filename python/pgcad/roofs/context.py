"""Roof orientation from context (``Roof(..., orientation="auto")``).

For every footprint asking for ``"auto"`` the ridge (gabled family, saltbox) or the
downhill direction (skillion) is chosen from its surroundings, in plan, with vectorized
shapely queries over every footprint of the operation and every building footprint of
the model (faces labelled ``Kind=Building`` / ``Kind=BuildingPart``):

1. **SharedWalls**: footprint edges lying on another footprint's edge (running the
   other way, within :data:`SHARED_TOLERANCE` of its line, over at least half the edge
   or 2 m; :func:`shared_edges`). Gable ends go on the longest shared wall, so the ridge
   runs perpendicular to it and continues across a row of terraced houses. A skillion's
   high side goes against the shared wall of the tallest neighbour (the building it
   leans on). A neighbour smaller than :data:`ANNEX_RATIO` of the footprint's area is
   an annex (a porch, a bay, a rear extension): its wall is a facade, not a party wall,
   so the ridge runs parallel to it (**Annex**).
2. **Street**: otherwise the ridge is parallel to the street front, the edge facing the
   nearest road (faces labelled ``Kind=Road`` or wires/edges ``Kind=RoadCenterline``
   within :data:`STREET_DISTANCE`).
3. **Footprint**: otherwise today's rule (the ridge along the longest side).

Footprints that are not horizontal keep the ``Footprint`` rule; the gabled family uses
the choice on convex quadrilaterals only (as it does ``direction``), other outlines keep
their wing-tip gables (``Footprint``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely

from pgcad.geometry import face_corners, ring_next
from pgcad.roofs.footprint import Footprints, Frames, longest_outer_edge
from pgcad.roofs.params import F64, I64, B
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType
from pgcad.spatial import box_pairs, geometries

__all__ = [
    "ANNEX_RATIO",
    "SHARED_TOLERANCE",
    "STREET_DISTANCE",
    "UNSURE_AREA",
    "Context",
    "context_directions",
    "default_directions",
    "label_choice",
    "outer_edges",
    "shared_edges",
]

#: Width (m) of the strip outside a footprint edge that a neighbour must cover.
SHARED_TOLERANCE = 0.5
#: Roads farther than this (m) from a footprint are not its street.
STREET_DISTANCE = 150.0
#: Neighbours smaller than this fraction of a footprint's area are annexes: their walls
#: are the footprint's facades, not party walls.
ANNEX_RATIO = 0.25
#: A ring whose shoelace sum is below this fraction of the sum of its terms' magnitudes
#: has no orientation the sum can tell (:func:`outer_edges` asks GEOS).
UNSURE_AREA = 1e-9
#: Kinds that take a ridge orientation from context (gables on the chosen pair).
RIDGE_KINDS = frozenset({"gabled", "half-hipped", "gambrel", "round", "saltbox"})


class Context:
    """The choice made for each of ``k`` footprints (from :func:`context_directions`).

    Attributes
    ----------
    dirv : (k, 2) float64
        The ``direction`` vector to use, in each face's frame (nan rows: no choice, the
        footprint's own rule).
    reason : (k,) object
        ``"SharedWalls"``, ``"Annex"``, ``"Street"``, ``"Footprint"`` ("" for footprints
        not asking).
    quad : (k,) bool
        Single-ring convex quadrilaterals (where the gabled family uses ``dirv``).

    Examples
    --------
    >>> c = Context(np.full((1, 2), np.nan), np.array(["Footprint"], object), np.ones(1, bool))
    >>> c.reason.tolist(), bool(np.isnan(c.dirv).all())
    (['Footprint'], True)
    """

    def __init__(self, dirv: F64, reason: np.ndarray, quad: B) -> None:
        self.dirv = dirv
        self.reason = reason
        self.quad = quad


def _plan_edges(fr: Frames) -> tuple[F64, F64, F64, F64, I64, B]:
    """Outer-ring edges in plan: start ``a``, end ``b`` (c, 2), outward unit normals
    ``n`` (c, 2), lengths (c,), the face of each corner and whether it is an outer-ring
    corner."""
    L = fr.L
    nxt = ring_next(L)
    xy = fr.P[:, :2]
    a, b = xy, xy[nxt]
    e = b - a
    ln = np.hypot(e[:, 0], e[:, 1])
    cring = np.repeat(np.arange(len(L)), L)
    cr = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    sgn = np.sign(np.bincount(cring, cr, len(L)))[cring]
    with np.errstate(invalid="ignore", divide="ignore"):
        n = np.column_stack([e[:, 1], -e[:, 0]]) * (sgn / ln)[:, None]
    n = np.nan_to_num(n)
    outer = fr.ring_no[cring] == 0
    return a, b, n, ln, fr.ring_face[cring], outer


def _quads(fr: Frames, a: F64, b: F64, sgn_ok: B) -> B:
    """``(k,)`` single-ring convex quadrilaterals (four corners turning by more than about
    1.1 degrees, all convex), the footprints whose gables follow ``direction``."""
    k = len(fr.origin)
    L = fr.L
    nxt = ring_next(L)
    prv = np.empty_like(nxt)
    prv[nxt] = np.arange(len(nxt))
    e = b - a
    ln = np.hypot(e[:, 0], e[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        du = np.nan_to_num(e / ln[:, None])
    ep = du[prv]
    sin_c = ep[:, 0] * du[:, 1] - ep[:, 1] * du[:, 0]
    cos_c = np.einsum("ij,ij->i", ep, du)
    cring = np.repeat(np.arange(len(L)), L)
    area = np.bincount(cring, a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], len(L))
    sin_c = sin_c * np.sign(area)[cring]
    brk = ((np.abs(sin_c) > 0.02) | (cos_c < 0)) & (ln > 0)
    cface = fr.ring_face[cring]
    rings = np.bincount(fr.ring_face, minlength=k)
    nbrk = np.bincount(cface, brk, k)
    nconvex = np.bincount(cface, brk & (sin_c > 0.02), k)
    return (rings == 1) & (nbrk == 4) & (nconvex == 4) & sgn_ok


def outer_edges(m: Any, faces: I64) -> tuple[F64, F64, I64, B, F64]:
    """The outer-ring edges of plan faces, read from the model's rings: what shapely gives
    for their polygons (``geometries(m, FACE, faces)``: the exterior ring's segments,
    ``is_ccw`` of it, ``area``), bitwise, without making a geometry.

    The area is GEOS's shoelace (``Area::ofRing``: each corner's ``x`` less the ring's
    first, times the rise of its neighbours, summed in ring order) of the outer ring less
    those of the holes; the orientation is the sign of that sum, or GEOS's own
    ``is_ccw`` where the sum is too small against its terms to tell.

    Parameters
    ----------
    m : Model
    faces : (k,) int64
        Faces that are not vertical.

    Returns
    -------
    a, b : (e, 2) float64
        Start and end of every outer-ring edge, face by face, in ring order (the last
        corner back to the first).
    face : (e,) int64
        The position in ``faces`` of each edge's face.
    ccw : (k,) bool
        Whether each outer ring runs counter-clockwise.
    area : (k,) float64
        Each face's area in plan (holes less).

    Examples
    --------
    >>> from pgcad.build import faces_from_polygons
    >>> fs = faces_from_polygons([shapely.box(0, 0, 4, 2).difference(shapely.box(1, 0.5, 2, 1.5))])
    >>> a, b, face, ccw, area = outer_edges(fs.model, fs.indices)
    >>> a.shape, face.tolist(), ccw.tolist(), area.tolist()
    ((4, 2), [0, 0, 0, 0], [True], [7.0])
    """
    verts, L, ring_face, ring_no = face_corners(m, faces)
    xy = np.take(m.pos.view(), verts, axis=0)[:, :2]
    k = len(faces)
    nxt = ring_next(L)
    prv = np.empty_like(nxt)
    prv[nxt] = np.arange(len(nxt))
    cring = np.repeat(np.arange(len(L)), L)
    start = np.cumsum(L) - L
    term = (xy[:, 0] - xy[start, 0][cring]) * (xy[prv, 1] - xy[nxt, 1])
    term[start] = 0.0  # (GEOS starts at the second corner; 0 + t is t)
    signed = np.bincount(cring, term, len(L)) / 2.0
    ring_area = np.abs(signed)
    outer = ring_no == 0
    area = np.zeros(k)
    area[ring_face[outer]] = ring_area[outer]
    holes = np.flatnonzero(~outer)
    if len(holes):
        np.subtract.at(area, ring_face[holes], ring_area[holes])  # in ring order
    ro = np.flatnonzero(outer)
    ccw = np.zeros(k, dtype=bool)
    ccw[ring_face[ro]] = signed[ro] < 0
    # near zero against its terms the sign is rounding: ask GEOS (its rule at the top)
    scale = np.bincount(cring, np.abs(term), len(L))[ro]
    unsure = np.flatnonzero(np.abs(signed[ro]) <= UNSURE_AREA * scale)
    if len(unsure):
        r = ro[unsure]
        rings = [shapely.LinearRing(xy[start[j] : start[j] + L[j]]) for j in r.tolist()]
        ccw[ring_face[r]] = shapely.is_ccw(rings)
    edge = np.flatnonzero(outer[cring])
    return xy[edge], xy[nxt[edge]], ring_face[cring[edge]], ccw, area


def _faces_meeting(m: Any, faces: I64, boxes: F64) -> B:
    """``(k,)`` whether the plan box of each face (of its corners) meets one of the
    ``boxes`` ``(q, 4)`` (``xmin, ymin, xmax, ymax``)."""
    hit = np.zeros(len(faces), dtype=bool)
    if not len(faces) or not len(boxes):
        return hit
    verts, L, ring_face, _ = face_corners(m, faces)
    per_face = np.bincount(ring_face, L, len(faces)).astype(np.int64)
    if (per_face == 0).any():  # (a face without corners: no box to tell, keep all)
        hit[:] = True
        return hit
    # face by face: each face's corners are one run (np.take: the fast row gather)
    xy = np.take(m.pos.view(), verts, axis=0)[:, :2]
    start = np.cumsum(per_face) - per_face
    fbox = np.hstack([np.minimum.reduceat(xy, start), np.maximum.reduceat(xy, start)])
    hit[box_pairs(boxes, fbox)[1]] = True
    return hit


def shared_edges(
    m: Any, faces: I64, fr: Frames, tol: float = SHARED_TOLERANCE
) -> tuple[F64, F64, F64]:
    """Per footprint corner (its outer-ring edge to the next corner): the length shared
    with other footprints, the highest ``z`` and the largest relative area of the
    footprints sharing it.

    The other footprints are every face of ``faces`` and every horizontal face of the
    model labelled ``Kind=Building`` or ``Kind=BuildingPart``. An edge shares the part
    of its length that an outer edge of another footprint covers running the other way
    (outward normals within 8 degrees of opposite, so the other footprint lies outside:
    its own body, footprint face and building outline never count), less than ``tol``
    from this edge's line along the whole overlap. Candidates come from one query of
    the edges' boxes (:func:`pgcad.spatial.box_pairs`); the tests are numpy on the
    candidate pairs.

    Parameters
    ----------
    m : Model
    faces : (k,) int64
        The operated faces.
    fr : Frames
        Their frames (:func:`~pgcad.roofs.footprint.local_frames`).
    tol : float
        Distance (m) between two walls that are one.

    Returns
    -------
    shared : (c,) float64
        Shared length of every corner's edge (0 for hole edges and non-horizontal
        faces), at most the edge's length.
    top : (c,) float64
        The highest centroid ``z`` of the footprints sharing it (nan: none).
    size : (c,) float64
        The largest area of the footprints sharing it, relative to the footprint's own
        (0: none).

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> from pgcad.roofs.footprint import local_frames
    >>> fs = faces_from_polygons([shapely.box(0, 0, 5, 8), shapely.box(5, 2, 10, 6)])
    >>> sh, _, size = shared_edges(fs.model, fs.indices, local_frames(fs.model, fs.indices))
    >>> sh.round(6).tolist(), size.round(3).tolist()
    ([4.0, 0.0, 0.0, 0.0, 0.0, 0.0, 4.0, 0.0], [0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0])
    """
    a, b, n, ln, cface, outer = _plan_edges(fr)
    C = len(a)
    shared = np.zeros(C)
    top = np.full(C, np.nan)
    size = np.zeros(C)
    FACE = int(ShapeType.FACE)
    horiz = np.abs(fr.Z[:, 2]) > 0.99
    # the other footprints' outer edges: the operation's and the model's buildings'
    every = ShapeList.all(m, FACE)
    # both kinds less the operated faces, sorted: a mask over the model's faces
    is_bld = np.zeros(len(m.f_normal.view()), dtype=bool)
    is_bld[every.labeled(Kind="Building").indices] = True
    is_bld[every.labeled(Kind="BuildingPart").indices] = True
    is_bld[faces] = False
    bld = np.flatnonzero(is_bld)
    bld = bld[np.abs(m.f_normal.view()[bld, 2]) > 0.99]
    mine = outer & horiz[cface] & (ln > 1e-9)
    ce = np.flatnonzero(mine)
    if not len(ce):
        return shared, top, size
    # candidates: bounding boxes (grown by tol) of my edges meeting any edge's, mine
    # first (face = position in faces), then the model's (face -1): pairs (i, j) by i, j
    my_a, my_b = a[ce], b[ce]
    lo = np.minimum(my_a, my_b) - tol
    hi = np.maximum(my_a, my_b) + tol
    q = np.hstack([lo, hi])
    # the model's footprints whose boxes meet one of those: only their edges can
    bld = bld[_faces_meeting(m, bld, q)]
    oa, ob, opoly, ccw, o_area = outer_edges(m, bld)
    # my own area per face (outer ring, shoelace in plan)
    cr = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    my_area = np.abs(np.bincount(cface, np.where(outer, cr, 0.0), len(faces))) / 2.0
    z_bld = m.f_centroid.view()[bld, 2]
    mi, mj = box_pairs(q, np.hstack([np.minimum(my_a, my_b), np.maximum(my_a, my_b)]))
    oi, oj = box_pairs(q, np.hstack([np.minimum(oa, ob), np.maximum(oa, ob)]))
    nm = len(ce)
    pi = np.concatenate([mi, oi])
    order = np.argsort(pi, kind="stable")
    pi, pj = pi[order], np.concatenate([mj, oj + nm])[order]
    own = pj < nm
    keep = ~own
    keep[own] = cface[ce[pj[own]]] != cface[ce[pi[own]]]
    pi, pj = pi[keep], pj[keep]

    def other(mine_v: np.ndarray, model_v: Any) -> np.ndarray:
        """The values of the pairs' other edges (``pj``): ``mine_v`` rows of mine, rows
        ``model_v(k)`` of the model's edges ``k``."""
        own = pj < nm
        k = pj[~own] - nm
        out = np.empty((len(pj), *mine_v.shape[1:]), dtype=mine_v.dtype)
        out[own] = mine_v[pj[own]]
        out[~own] = model_v(k)
        return out

    def model_normals(k: I64) -> F64:
        """Outward unit normals of the model's edges ``k`` (from their rings' turn)."""
        oe = ob[k] - oa[k]
        oln = np.hypot(oe[:, 0], oe[:, 1])
        flip = np.where(ccw[opoly[k]], 1.0, -1.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.nan_to_num(np.column_stack([oe[:, 1], -oe[:, 0]]) * (flip / oln)[:, None])

    # opposite outward normals, the other edge on my edge's line
    keep = np.einsum("ij,ij->i", n[ce][pi], other(n[ce], model_normals)) < -0.99
    pi, pj = pi[keep], pj[keep]
    ea = other(my_a, lambda k: oa[k])
    eb = other(my_b, lambda k: ob[k])
    ci = ce[pi]
    du = (b[ci] - a[ci]) / ln[ci, None]
    r0, r1 = ea - a[ci], eb - a[ci]
    d0 = np.einsum("ij,ij->i", r0, n[ci])
    d1 = np.einsum("ij,ij->i", r1, n[ci])
    t0 = np.einsum("ij,ij->i", r0, du)
    t1 = np.einsum("ij,ij->i", r1, du)
    ts = np.maximum(np.minimum(t0, t1), 0.0)
    te = np.minimum(np.maximum(t0, t1), ln[ci])
    ov = te - ts
    # the other edge's distance from my line at both ends of the overlap (linear in t)
    with np.errstate(invalid="ignore", divide="ignore"):
        slope = (d1 - d0) / (t1 - t0)
    slope = np.nan_to_num(slope, nan=0.0, posinf=0.0, neginf=0.0)
    ds, de = d0 + slope * (ts - t0), d0 + slope * (te - t0)
    keep = (np.abs(ds) < tol) & (np.abs(de) < tol) & (ov > 1e-9)
    pi, pj, ov = pi[keep], pj[keep], ov[keep]
    if not len(pi):
        return shared, top, size
    e_z = other(fr.origin[cface[ce], 2], lambda k: z_bld[opoly[k]])
    my_size = my_area[cface[ce]]
    e_area = other(my_size, lambda k: o_area[opoly[k]])
    shared[ce] = np.minimum(np.bincount(pi, ov, len(ce)), ln[ce])
    t = np.full(len(ce), -np.inf)
    np.maximum.at(t, pi, e_z)
    top[ce] = np.where(np.isfinite(t), t, np.nan)
    sz = np.zeros(len(ce))
    np.maximum.at(sz, pi, e_area / np.maximum(my_size[pi], 1e-300))
    size[ce] = sz
    return shared, top, size


def _street_normals(m: Any, fr: Frames, faces_sel: I64) -> F64:
    """Outward plan normals ``(len(faces_sel), 2)`` of the street front of footprints
    ``faces_sel`` (positions in the frames): the outer edge whose outward normal is
    closest to the direction from the centroid to the nearest road (within 60 degrees);
    nan rows where no road lies within :data:`STREET_DISTANCE` or no edge faces it."""
    out = np.full((len(faces_sel), 2), np.nan)
    if not len(faces_sel):
        return out
    FACE, WIRE, EDGE = int(ShapeType.FACE), int(ShapeType.WIRE), int(ShapeType.EDGE)
    roads = []
    every = ShapeList.all(m, FACE)
    rf = every.labeled(Kind="Road").indices
    if len(rf):
        roads.append(geometries(m, FACE, rf))
    for t in (WIRE, EDGE):
        rc = ShapeList.all(m, t).labeled(Kind="RoadCenterline").indices
        if len(rc):
            roads.append(geometries(m, t, rc))
    if not roads:
        return out
    road = np.concatenate(roads)
    _, _, n, ln, cface, outer = _plan_edges(fr)
    centre = shapely.points(fr.origin[faces_sel, :2])
    tree = shapely.STRtree(road)
    qi, qj = tree.query_nearest(centre, max_distance=STREET_DISTANCE, all_matches=False)
    if not len(qi):
        return out
    # the direction from the footprint's centroid to the nearest point of its road
    xy = shapely.get_coordinates(shapely.shortest_line(centre[qi], road[qj])).reshape(-1, 2, 2)
    d = xy[:, 1] - xy[:, 0]
    dist = np.hypot(d[:, 0], d[:, 1])
    towards = np.full((len(faces_sel), 2), np.nan)
    towards[qi] = d / np.where(dist > 0, dist, np.nan)[:, None]  # inside a road: none
    pos = np.full(len(fr.origin), -1)
    pos[faces_sel] = np.arange(len(faces_sel))
    ce = np.flatnonzero(outer & (pos[cface] >= 0) & (ln > 1e-9))
    fsel = pos[cface[ce]]
    facing = np.einsum("ij,ij->i", n[ce], towards[fsel])
    ok = facing > 0.5  # nan (no road) is never
    ce, fsel, facing = ce[ok], fsel[ok], facing[ok]
    order = np.lexsort((-ln[ce], -facing, fsel))
    first = order[np.unique(fsel[order], return_index=True)[1]]
    out[fsel[first]] = n[ce[first]]
    return out


def context_directions(
    m: Any, faces: I64, fr: Frames, auto: B, kinds: np.ndarray, default_dir: F64
) -> Context:
    """The ``direction`` vectors chosen from context for the footprints with ``auto``.

    Parameters
    ----------
    m : Model
    faces : (k,) int64
        The operated faces; ``fr`` their frames.
    fr : Frames
    auto : (k,) bool
        The footprints asking for ``"auto"``.
    kinds : (k,) object
        Their roof kinds.
    default_dir : (k, 2) float64
        The direction each footprint would use by its own rule, in its frame (the
        skillion's downhill and saltbox's long-slope vector; its sign orients the chosen
        saltbox axis).

    Returns
    -------
    Context

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> from pgcad.roofs.footprint import local_frames
    >>> fs = faces_from_polygons([shapely.box(0, 0, 8, 5), shapely.box(8, 0, 16, 5)])
    >>> fr = local_frames(fs.model, fs.indices)
    >>> ctx = context_directions(fs.model, fs.indices, fr, np.ones(2, bool),
    ...                          np.array(["gabled"] * 2, object), np.full((2, 2), np.nan))
    >>> ctx.reason.tolist(), np.abs(ctx.dirv).round(6).tolist()
    (['SharedWalls', 'SharedWalls'], [[0.0, 1.0], [0.0, 1.0]])
    """
    k = len(faces)
    dirv = np.full((k, 2), np.nan)
    reason = np.full(k, "", dtype=object)
    reason[auto] = "Footprint"
    horiz = np.abs(fr.Z[:, 2]) > 0.99
    a, b, n, ln, cface, outer = _plan_edges(fr)
    quad = _quads(fr, a, b, horiz)
    want = auto & horiz
    if not want.any():
        return Context(dirv, reason, quad)
    ridge = want & np.isin(kinds, list(RIDGE_KINDS)) & quad
    skill = want & (kinds == "skillion")
    use = ridge | skill
    if not use.any():
        return Context(dirv, reason, quad)
    shared, top, size = shared_edges(m, faces, fr)
    thr = np.minimum(2.0, 0.5 * ln)
    is_sh = outer & use[cface] & (shared >= thr) & (ln > 0)
    party = is_sh & (size >= ANNEX_RATIO)
    world = np.full((k, 2), np.nan)

    def best(cs: I64, *keys: F64) -> tuple[I64, I64]:
        """Per footprint among corners ``cs``: the corner sorting first by ``keys``."""
        fs = cface[cs]
        order = np.lexsort((*(key[cs] for key in keys[::-1]), fs))
        first = order[np.unique(fs[order], return_index=True)[1]]
        return fs[first], cs[first]

    # gables on the longest party wall
    f_, c_ = best(np.flatnonzero(party & ridge[cface]), -shared)
    world[f_] = (b[c_] - a[c_]) / ln[c_, None]
    reason[f_] = "SharedWalls"
    # walls shared only with an annex (a porch, a bay, an extension) are facades: the
    # ridge runs parallel to the longest of them
    annex = is_sh & ~party & ridge[cface] & ~np.isfinite(world[cface, 0])
    f_, c_ = best(np.flatnonzero(annex), -shared)
    world[f_] = n[c_]
    reason[f_] = "Annex"
    # skillions: the high side against the tallest neighbour, then the longest wall, among
    # the party walls and the walls of taller neighbours
    tz = np.nan_to_num(top, nan=-np.inf)
    lean = is_sh & skill[cface] & (party | (tz > fr.origin[cface, 2]))
    f_, c_ = best(np.flatnonzero(lean), -tz, -shared)
    world[f_] = -n[c_]
    reason[f_] = "SharedWalls"
    street = ridge & ~np.isfinite(world[:, 0])
    if street.any():
        sel = np.flatnonzero(street)
        nv = _street_normals(m, fr, sel)
        found = np.isfinite(nv[:, 0])
        world[sel[found]] = nv[found]
        reason[sel[found]] = "Street"
    got = np.flatnonzero(np.isfinite(world[:, 0]))
    w3 = np.column_stack([world[got], np.zeros(len(got))])
    dl = np.column_stack(
        [np.einsum("ij,ij->i", w3, fr.X[got]), np.einsum("ij,ij->i", w3, fr.Y[got])]
    )
    dl /= np.maximum(np.hypot(dl[:, 0], dl[:, 1]), 1e-300)[:, None]
    # a saltbox's long slope keeps the side of its own rule
    salt = kinds[got] == "saltbox"
    dd = np.nan_to_num(default_dir[got])
    flip = salt & (np.einsum("ij,ij->i", dl, dd) < 0)
    dl[flip] *= -1.0
    dirv[got] = dl
    return Context(dirv, reason, quad)


def default_directions(fp: Footprints) -> F64:
    """``(k, 2)`` the direction each footprint uses by its own rule, in its frame: the
    given ``direction``, else the outward normal of the longest outer edge (along that
    edge for ``orientation="along"``), as :func:`~pgcad.roofs.kinds.skillion_soup`.

    Examples
    --------
    >>> from pgcad.roofs.footprint import Footprints
    >>> sq = np.array([[0, 0], [4, 0], [4, 2], [0, 2]], float)
    >>> fp = Footprints(sq, np.array([4]), np.array([0]), np.array([0]), np.arange(4), 1,
    ...                 np.array([15.0]), np.array([np.nan]), np.full((1, 2), np.nan),
    ...                 np.zeros(1, np.int8), "skillion")
    >>> default_directions(fp).round(6).tolist()
    [[0.0, -1.0]]
    """
    _, ev = longest_outer_edge(fp)
    d = np.where((fp.orient == 1)[:, None], ev, np.column_stack([ev[:, 1], -ev[:, 0]]))
    return np.where(np.isfinite(fp.dirv[:, :1]), fp.dirv, d)


def _azimuth(fr: Frames, d: F64, rows: I64) -> F64:
    """Compass degrees (0 = +y, 90 = +x) of frame vectors ``d`` of faces ``rows``."""
    w = d[:, :1] * fr.X[rows] + d[:, 1:2] * fr.Y[rows]
    return np.degrees(np.arctan2(w[:, 0], w[:, 1])) % 360.0


def label_choice(
    shells: ShapeList, auto: B, kinds: np.ndarray, ctx: Context, fp: Footprints, fr: Frames
) -> None:
    """Label the shells of the ``auto`` roofs with the choice: ``RoofOrientationReason``;
    gabled-family quadrilaterals ``RoofOrientation`` (``along`` / ``across`` the longest
    side) and ``RoofRidgeAzimuth`` (compass degrees in [0, 180)); skillions
    ``RoofDirection`` (compass degrees of the downhill direction).

    Parameters
    ----------
    shells : ShapeList
        The ``k`` roof shells, in the order of the faces.
    auto : (k,) bool
    kinds : (k,) object
    ctx : Context
    fp : Footprints
        The footprints with the directions used (``fp.dirv``).
    fr : Frames

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> fs = faces_from_polygons([shapely.box(0, 0, 8, 5), shapely.box(8, 0, 16, 5)])
    >>> out = pgcad.RoofConstruction("R", fs).set_value(
    ...     pgcad.Roof("gabled", orientation="auto")).apply().of_type(pgcad.ShapeType.SHELL)
    >>> out.label_values("RoofOrientationReason").tolist()
    ['SharedWalls', 'SharedWalls']
    >>> out.label_values("RoofOrientation").tolist(), out.label_values("RoofRidgeAzimuth").tolist()
    (['along', 'along'], [90.0, 90.0])
    """
    m = shells.model
    store = m.labels
    SHELL = int(ShapeType.SHELL)
    owners = shells.indices
    for r in ("SharedWalls", "Annex", "Street", "Footprint"):
        sel = np.flatnonzero(auto & (ctx.reason == r))
        if len(sel):
            store.add_batch(SHELL, owners[sel], {"RoofOrientationReason": r})
    _, ev = longest_outer_edge(fp)
    ridge = np.flatnonzero(auto & np.isin(kinds, list(RIDGE_KINDS)) & ctx.quad)
    if len(ridge):
        d = fp.dirv[ridge]
        has = np.isfinite(d[:, 0])
        e = ev[ridge]
        # the ridge runs across ``direction``; without one, along the longest side
        # (``across`` asked explicitly cannot reach here: "auto" replaced it)
        rv = np.where(has[:, None], np.column_stack([-d[:, 1], d[:, 0]]), e)
        along = np.abs(np.einsum("ij,ij->i", rv, e)) >= np.sqrt(0.5)
        az = np.round(_azimuth(fr, rv, ridge) % 180.0, 9) % 180.0
        store.add_batch(
            SHELL,
            owners[ridge],
            {
                "RoofOrientation": np.where(along, "along", "across").astype(object),
                "RoofRidgeAzimuth": az,
            },
        )
    sk = np.flatnonzero(auto & (kinds == "skillion"))
    if len(sk):
        d = default_directions(fp)[sk]
        az = np.round(_azimuth(fr, d, sk), 9) % 360.0
        store.add_batch(SHELL, owners[sk], {"RoofDirection": az})
