"""SharedWalls: walls lying on another building's wall split into shared and exposed pieces."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad._arrays import factorize_strings, none_mask, offsets_from_lengths
from pgcad.errors import GeometryError
from pgcad.geometry import face_corners
from pgcad.model import Model
from pgcad.ops.base import Operation
from pgcad.ops.pieces import build_pieces, label_pieces, trusted_faces
from pgcad.ops.rebuild import face_roots, rebuild_shells
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["WALL_KINDS", "SharedWalls", "building_ids"]

#: The ``Wall`` labels of :class:`SharedWalls`' pieces, by kind.
WALL_KINDS = ("Shared", "Coincident", "Exposed")


class SharedWalls(Operation):
    """Split walls that lie on another building's wall into shared, coincident and
    exposed pieces.

    The value is a tolerance in metres (constant): two vertical faces of different
    buildings share wall where they face each other (opposite normals) on planes less
    than the tolerance apart, and coincide where they face the same way on such planes
    (a building drawn inside another and touching its outline, a tower standing on the
    edge of a podium). Each wall is split into the pieces covered by a neighbour's wall
    facing it (``Wall="Shared"``, ``Neighbor=<id of the other building>``), the pieces
    covered by a higher ranked neighbour's wall facing the same way (``Wall="Coincident"``,
    ``Neighbor``: that building's wall shows there, e.g. leave this piece blank) and the
    rest (``Wall="Exposed"``); shared wall is taken first, so a piece is never both. A
    wall of a closed shell rebuilds that shell with its pieces (see
    :mod:`pgcad.ops.rebuild`). Walls that share nothing are labelled ``Wall="Exposed"``
    in place, and walls lying whole on one neighbour's wall ``Wall="Shared"`` or
    ``"Coincident"`` (with ``Neighbor``) in place: no new geometry, their shells are not
    rebuilt, and they are returned among the originals.
    Non-vertical faces are ignored.

    The building of a wall is the value of the label ``by`` (e.g. ``"osm_id"``) when
    given, else the index of the newest closed shell holding the wall.

    Of two or more buildings whose walls coincide, exactly one shows its wall on each
    piece: the highest ranked; its wall is left whole there (exposed), the others' are
    cut. ``rank`` is a mapping from building id to a number or a tuple of numbers
    (e.g. the height of the walls' tops, then the footprint area; buildings missing
    rank lowest), or label keys of numbers on the walls (their largest value over a
    building's walls); compared in turn, higher first, then the building ids as text
    (the smallest first): a pure function of the buildings, not of the walls' order or
    of how they were cut. The ``Neighbor`` of a coincident piece is the highest ranked
    building coinciding there.

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad import ShapeType
    >>> from pgcad.build import faces_from_polygons
    >>> fp = faces_from_polygons([shapely.box(0, 0, 6, 8), shapely.box(6, 2, 12, 6)])
    >>> boxes = pgcad.FaceExtrusion("E", fp).set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> walls = boxes.unfold(ShapeType.FACE).labeled(Location="Side")
    >>> out = SharedWalls("Party", walls).set_value(0.05).apply()
    >>> shared = out.labeled(Wall="Shared")
    >>> len(shared), sorted(shared.areas.tolist())
    (2, [12.0, 12.0])
    >>> # the small box's wall lies whole on the big one's: labelled in place, only the
    >>> # big box is rebuilt with its wall split
    >>> [s.is_closed for s in out.of_type(ShapeType.SHELL).labeled(Operation="Party")]
    [True]
    >>> # a 4 m box drawn inside a 3 m one, touching its outline at x = 0
    >>> fp = faces_from_polygons([shapely.box(0, 0, 6, 8), shapely.box(0, 2, 3, 6)],
    ...                          labels=[{"Id": "outer", "Top": 3.0}, {"Id": "inner", "Top": 4.0}])
    >>> boxes = pgcad.FaceExtrusion("E", fp).set_value(pgcad.F.label("Top")).apply()
    >>> walls = boxes.of_type(ShapeType.SHELL).unfold(ShapeType.FACE).labeled(Location="Side")
    >>> out = SharedWalls("Nested", walls, by="Id", rank="Top").set_value(0.05).apply()
    >>> hidden = out.labeled(Operation="Nested", Wall="Coincident")  # cut from the outer
    >>> hidden.areas.tolist(), hidden.label_values("Neighbor").tolist()
    ([12.0], ['inner'])
    >>> [s.volume for s in out.of_type(ShapeType.SHELL).labeled(Operation="Nested")]
    [144.0]
    """

    acts_on: ClassVar[tuple[ShapeType, ...] | None] = (ShapeType.FACE,)
    default_value = 0.05

    def __init__(
        self,
        tag: str,
        shapes: Any,
        by: str | None = None,
        rank: str | Sequence[str] | Mapping[Any, Any] = (),
    ) -> None:
        super().__init__(tag, shapes)
        self.by = by
        self.rank: tuple[str, ...] | Mapping[Any, Any] = (
            (rank,) if isinstance(rank, str) else rank if isinstance(rank, Mapping) else tuple(rank)
        )

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        m = selected.model
        vals = {float(v) for v in values}
        if len(vals) != 1:
            raise GeometryError(f"SharedWalls {self.tag!r}: the tolerance is one constant")
        tol = vals.pop()
        if not tol >= 0:
            raise GeometryError(f"SharedWalls {self.tag!r}: the tolerance must be >= 0")
        faces = selected.indices
        nrm = m.f_normal.view()[faces]
        vertical = np.abs(nrm[:, 2]) < 1e-6
        walls = faces[vertical]
        bid = building_ids(m, walls, self.by)
        polys, frames = _wall_planes(m, walls)
        # candidate pairs: plan footprints of the walls within the tolerance
        # (their bounding boxes grown by the tolerance overlap: a superset of the pairs
        # within the tolerance; the plane and overlap tests below keep the true ones)
        lo, hi, zs = _plan_extents(m, walls)
        tree = shapely.STRtree(shapely.box(*lo.T, *hi.T))
        grown = tol + 1e-9
        ia, ib = tree.query(shapely.box(*(lo - grown).T, *(hi + grown).T))
        n = nrm[vertical]
        cen = m.f_centroid.view()[walls]
        ok = (ia != ib) & (bid[ia] != bid[ib])
        ok &= np.abs(np.einsum("ij,ij->i", n[ia], cen[ib] - cen[ia])) <= tol + 1e-9
        dot = np.einsum("ij,ij->i", n[ia], n[ib])
        # coincident: the partner's building outranks the wall's (it shows there)
        strength = _building_order(m, walls, bid, self.rank)
        coincide = (dot > 0.999) & (strength[ib] < strength[ia])
        # coplanar walls only touching (the fronts of a terrace, a part stacked on
        # another) share no area: not looked at
        along = (np.minimum(hi[ia], hi[ib]) - np.maximum(lo[ia], lo[ib]) > 1e-9).any(axis=1)
        up = np.minimum(zs[ia, 1], zs[ib, 1]) - np.maximum(zs[ia, 0], zs[ib, 0]) > 1e-9
        coincide &= along & up
        ok &= (dot < -0.999) | coincide
        ia, ib, same = ia[ok], ib[ok], dot[ok] > 0
        lab = self.label()
        # every wall's partners: the walls facing it first, then the coincident ones; each
        # kind by building rank, then wall order (not the query's order, which depends on
        # what else the model holds: a tile and the whole city must pick alike where two
        # partners overlap)
        order = np.lexsort((ib, strength[ib], same, ia))
        ia, ib, same = ia[order], ib[order], same[order]
        projected = _project_many(m, walls[ib], frames[ia])  # wall b in the frame of wall a
        # the k-th partner of every wall in one vectorised round (k = 0, 1, ...): the
        # shared piece is what is left of the wall inside the partner's projection
        rank = np.arange(len(ia)) - np.searchsorted(ia, ia)
        rest = polys.copy()
        got_p: list[NDArray[np.object_]] = []
        got_src: list[NDArray[np.int64]] = []
        got_nb: list[NDArray[np.int64]] = []
        got_same: list[NDArray[np.bool_]] = []
        proj_box, proj_rect = _rectangles(projected)
        for r in range(int(rank.max()) + 1 if len(rank) else 0):
            sel = np.flatnonzero(rank == r)
            a_, proj = ia[sel], projected[sel]
            # two rectangles (the usual walls) meet in a rectangle: no GEOS call, and a
            # rest covered whole needs no difference
            rest_box, rest_rect = _rectangles(rest[a_])
            both = rest_rect & proj_rect[sel]
            lo = np.maximum(rest_box[:, :2], proj_box[sel, :2])
            hi = np.minimum(rest_box[:, 2:], proj_box[sel, 2:])
            piece = np.empty(len(sel), dtype=object)
            box = both & (hi > lo).all(axis=1)
            piece[box] = shapely.box(lo[box, 0], lo[box, 1], hi[box, 0], hi[box, 1])
            piece[both & ~box] = shapely.Polygon()
            piece[~both] = shapely.intersection(rest[a_[~both]], proj[~both])
            hit = shapely.area(piece) > 1e-9
            got_p.append(piece[hit])
            got_src.append(a_[hit])
            got_nb.append(ib[sel][hit])
            got_same.append(same[sel][hit])
            covered = (
                box & (lo == rest_box[:, :2]).all(axis=1) & (hi == rest_box[:, 2:]).all(axis=1)
            )
            rest[a_[hit & covered]] = shapely.Polygon()
            cut = hit & ~covered
            rest[a_[cut]] = shapely.difference(rest[a_[cut]], proj[cut])
        shared_p = np.concatenate(got_p) if got_p else np.zeros(0, object)
        shared_src = np.concatenate(got_src) if got_src else np.zeros(0, np.int64)
        shared_nb = np.concatenate(got_nb) if got_nb else np.zeros(0, np.int64)
        shared_same = np.concatenate(got_same) if got_same else np.zeros(0, bool)
        nb_all = np.asarray(bid, dtype=object)
        # a wall lying whole on one neighbour's wall is labelled in place: no pieces, and
        # its shell is not rebuilt (the common party wall of two equal row houses)
        n_got = np.bincount(shared_src, minlength=len(walls))
        whole = (n_got == 1) & (shapely.area(rest) <= 1e-9)
        in_place = whole[shared_src]
        if in_place.any():
            for kind in (False, True):
                pick = in_place & (shared_same == kind)
                if not pick.any():
                    continue
                w_idx, nb_w = shared_src[pick], shared_nb[pick]
                order_w = np.argsort(walls[w_idx], kind="stable")
                m.labels.add_batch(
                    int(ShapeType.FACE),
                    walls[w_idx][order_w],
                    {**lab, "Wall": WALL_KINDS[int(kind)], "Neighbor": nb_all[nb_w][order_w]},
                )
            shared_p = shared_p[~in_place]
            shared_src = shared_src[~in_place]
            shared_nb = shared_nb[~in_place]
            shared_same = shared_same[~in_place]
        split = np.zeros(len(walls), dtype=bool)
        split[shared_src] = True
        left = np.flatnonzero(split)
        left = left[shapely.area(rest[left]) > 1e-9]
        out_polys = np.concatenate([shared_p, rest[left]])
        out_src = np.concatenate([shared_src, left])
        # 0 shared, 1 coincident, 2 exposed
        out_kind = np.r_[shared_same.astype(np.int64), np.full(len(left), 2)]
        nb_idx = np.concatenate([shared_nb, np.full(len(left), -1)]).astype(np.int64)
        # pieces in wall order, partners' ones first (as the partners come), then the rest
        o = np.lexsort((out_kind == 2, out_src)) if len(out_src) else np.zeros(0, np.int64)
        out_polys, out_src, out_kind, nb_idx = out_polys[o], out_src[o], out_kind[o], nb_idx[o]
        out_nb = nb_all[nb_idx]
        out_nb[out_kind == 2] = None
        FACE = int(ShapeType.FACE)
        plain = walls[~split & ~whole]
        if len(plain):
            m.labels.add_batch(FACE, np.sort(plain), {**lab, "Wall": "Exposed"})
        if not len(out_src):
            return ShapeList.of_type_range(m, FACE, 0, 0)
        src = np.asarray(out_src, dtype=np.int64)
        pieces, psrc = _pieces(m, np.asarray(out_polys, dtype=object), frames[src])
        kind = out_kind[psrc]
        nb = np.asarray(out_nb, dtype=object)[psrc]
        label_pieces(
            m,
            pieces,
            walls[src[psrc]],
            {**lab, "Wall": np.array(WALL_KINDS, dtype=object)[kind], "Neighbor": nb},
            self.inherit_labels,
            present={"Neighbor": kind != 2},
        )
        owner = src[psrc]
        counts = np.bincount(owner, minlength=len(walls))
        shells = rebuild_shells(
            m,
            walls,
            offsets_from_lengths(counts),
            pieces.indices[np.argsort(owner, kind="stable")],
            lab,
        )
        # the pieces in wall order, as the partners come
        return ShapeList.concat([pieces[np.argsort(psrc, kind="stable")], shells], model=m)


def building_ids(model: Model, faces: NDArray[np.int64], by: str | None) -> NDArray[Any]:
    """``(n,)`` the building of each face: its label ``by``, else the newest closed shell
    holding it (-1 when none).

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [3], [1],
    ...                                  labels={"osm_id": "w1"})
    >>> building_ids(f.model, f.indices, "osm_id").tolist()
    ['w1']
    >>> building_ids(f.model, f.indices, None).tolist()
    [-1]
    """
    if by is not None:
        types = np.full(len(faces), int(ShapeType.FACE), dtype=np.int8)
        vals = model.labels.values(types, faces, by)
        return np.asarray(vals, dtype=object)
    from pgcad.geometry import shells_closed

    out = np.full(len(faces), -1, dtype=np.int64)
    if model.count(ShapeType.SHELL) == 0:
        return out
    roots = face_roots(model, faces)
    s_f, s_off = model.s_f.view(), model.s_foff.view()
    sf_roots = face_roots(model, s_f)
    want = np.zeros(model.count(ShapeType.FACE), dtype=bool)
    want[roots] = True
    hit = np.flatnonzero(want[sf_roots])
    shell = np.searchsorted(s_off, hit, side="right") - 1
    closed = np.zeros(model.count(ShapeType.SHELL), dtype=bool)
    cand = np.unique(shell)
    closed[cand] = shells_closed(model, cand)
    keep = closed[shell]
    newest = np.full(model.count(ShapeType.FACE), -1, dtype=np.int64)
    np.maximum.at(newest, sf_roots[hit[keep]], shell[keep])
    return newest[roots]


def _building_order(
    model: Model,
    walls: NDArray[np.int64],
    bid: NDArray[Any],
    rank: tuple[str, ...] | Mapping[Any, Any],
) -> NDArray[np.int64]:
    """``(n,)`` the place of each wall's building among the walls' buildings, the
    highest ranked first: ``rank`` (a mapping from building id to a number or tuple, or
    label keys: their largest value over the building's walls; missing ones lowest)
    compared in turn, higher first, then the id (as text)."""
    if not len(walls):
        return np.zeros(0, dtype=np.int64)
    code, ids = factorize_strings(np.asarray(bid, dtype=object).tolist())  # no string sort
    code = np.where(code < 0, len(ids), code)  # walls of no building: one more
    names = [str(i) for i in ids] + ["None"]
    by_name = np.empty(len(names), dtype=np.float64)
    by_name[sorted(range(len(names)), key=names.__getitem__)] = np.arange(len(names))
    keys: list[NDArray[np.float64]] = [by_name]
    if isinstance(rank, Mapping):
        given = [rank.get(i) for i in ids] + [None]
        rows = [
            r if type(r) is tuple else () if r is None else (r,) if np.ndim(r) == 0 else tuple(r)
            for r in given
        ]
        lengths = np.array([len(r) for r in rows], dtype=np.int64)
        width = int(lengths.max(initial=0))
        table = np.full((len(names), width), -np.inf)
        flat = [x for r in rows for x in r]
        if flat:  # the rows' values in row-major order, into their cells at once
            table[np.arange(width) < lengths[:, None]] = np.nan_to_num(
                np.asarray(flat, dtype=np.float64), nan=-np.inf
            )
        keys += [-table[:, j] for j in reversed(range(width))]
    else:
        types = np.full(len(walls), int(ShapeType.FACE), dtype=np.int8)
        for key in reversed(rank):
            v = np.asarray(model.labels.values(types, walls, key), dtype=object)
            v[none_mask(v)] = np.nan
            best = np.full(len(names), -np.inf)
            np.fmax.at(best, code, np.nan_to_num(v.astype(np.float64), nan=-np.inf))
            keys.append(-best)
    place = np.empty(len(names), dtype=np.int64)
    place[np.lexsort(keys)] = np.arange(len(names))
    return place[code]


def _wall_planes(model: Model, walls: NDArray[np.int64]) -> tuple[NDArray[np.object_], NDArray]:
    """Polygons of vertical faces in a frame with x horizontal along the wall and y up."""
    n = model.f_normal.view()[walls]
    z = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
    x = np.cross(z, n)
    x /= np.linalg.norm(x, axis=1)[:, None]
    origin = model.f_centroid.view()[walls]
    frames = np.stack([origin, x, np.ascontiguousarray(z), n], axis=1)
    return _project_many(model, walls, frames), frames


def _project_many(
    model: Model, faces: NDArray[np.int64], frames: NDArray[np.float64]
) -> NDArray[np.object_]:
    """``(n,)`` the polygon of each face (outer ring and holes) in its frame ``(n, 4, 3)``
    (origin, x, y, normal) coordinates, all faces at once."""
    out = np.empty(len(faces), dtype=object)
    if not len(faces):
        return out
    verts, ring_len, ring_face, ring_no = face_corners(model, np.asarray(faces, np.int64))
    owner = np.repeat(ring_face, ring_len)
    P = model.pos.view()[verts] - frames[owner, 0]
    uv = np.stack(
        [np.einsum("ij,ij->i", P, frames[owner, 1]), np.einsum("ij,ij->i", P, frames[owner, 2])],
        1,
    )
    # faces that are rectangles along the frame's axes (most walls): boxes, no GEOS
    # ring building or validation; every corner exactly on the box
    n = len(faces)
    starts = offsets_from_lengths(np.bincount(owner, minlength=n))[:-1]
    lo = np.stack([np.minimum.reduceat(uv[:, j], starts) for j in range(2)], 1)
    hi = np.stack([np.maximum.reduceat(uv[:, j], starts) for j in range(2)], 1)
    on = ((uv == lo[owner]) | (uv == hi[owner])).all(axis=1)
    corners = np.bincount(owner, minlength=n)
    rect = (np.bincount(ring_face, minlength=n) == 1) & (corners == 4)
    rect &= np.bincount(owner, weights=on, minlength=n) == 4
    rect &= (hi > lo).all(axis=1)
    if rect.any():
        out[rect] = shapely.box(lo[rect, 0], lo[rect, 1], hi[rect, 0], hi[rect, 1])
    if rect.all():
        return out
    ring_of = np.repeat(np.arange(len(ring_len)), ring_len)
    rings = shapely.linearrings(uv, indices=ring_of)
    outer = np.flatnonzero(ring_no == 0)
    holes = np.bincount(ring_face, minlength=len(faces)) > 1
    plain = ~holes[ring_face[outer]] & ~rect[ring_face[outer]]
    out[ring_face[outer[plain]]] = shapely.polygons(rings[outer[plain]])
    bounds = np.searchsorted(ring_face, np.arange(len(faces) + 1))
    for f in np.flatnonzero(holes):  # faces with holes (rare): one polygon each
        r = rings[bounds[f] : bounds[f + 1]]
        out[f] = shapely.Polygon(r[0], list(r[1:]))
    other = np.flatnonzero(~rect)
    out[other] = shapely.make_valid(out[other])
    return out


def _pieces(
    model: Model, polys: NDArray[np.object_], frames: NDArray[np.float64]
) -> tuple[ShapeList, NDArray[np.int64]]:
    """:func:`~pgcad.ops.pieces.build_pieces` with the pieces that fill their bounding
    box (most: a rectangle wall meets a rectangle neighbour in a rectangle) built as
    rectangles in their frame without GEOS or validation; the pieces (new faces in
    index order) and the position in ``polys`` of each."""
    box, rect = _rectangles(polys)
    fast = np.flatnonzero(rect)
    slow = np.flatnonzero(~rect)
    parts: list[ShapeList] = []
    srcs: list[NDArray[np.int64]] = []
    if len(fast):
        b, fr = box[fast], frames[fast]
        uv = np.stack([b[:, [0, 2, 2, 0]], b[:, [1, 1, 3, 3]]], axis=2)  # (k, 4, 2) ccw
        pos = fr[:, None, 0] + uv[..., :1] * fr[:, None, 1] + uv[..., 1:] * fr[:, None, 2]
        c = (b[:, :2] + b[:, 2:]) / 2
        parts.append(
            trusted_faces(
                model, pos.reshape(-1, 3), np.full(len(fast), 4), np.ones(len(fast), np.int64),
                geometry=(np.ascontiguousarray(fr[:, 3]), (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1]),
                          fr[:, 0] + c[:, :1] * fr[:, 1] + c[:, 1:] * fr[:, 2]),
            )
        )  # fmt: skip
        srcs.append(fast)
    if len(slow):
        faces, src = build_pieces(model, polys[slow], frames[slow])
        parts.append(faces)
        srcs.append(slow[src])
    src = np.concatenate(srcs) if srcs else np.zeros(0, np.int64)
    return ShapeList.concat(parts, model=model), src


def _rectangles(polys: NDArray[np.object_]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """``(n, 4)`` bounds of polygons and whether each fills its bounding box (is that
    axis-aligned rectangle)."""
    if not len(polys):
        return np.zeros((0, 4)), np.zeros(0, dtype=bool)
    b = shapely.bounds(polys)
    box_area = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    area = shapely.area(polys)
    return b, (area > 0) & (np.abs(area - box_area) <= 1e-12 * np.maximum(box_area, 1.0))


def _plan_extents(
    model: Model, walls: NDArray[np.int64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(n, 2)`` lower and upper corners of the plan-view bounding box of each vertical
    face (the box of its plan line: the extent of its corners along the wall), and
    ``(n, 2)`` its lowest and highest z."""
    verts, ring_len, ring_face, _rn = face_corners(model, walls)
    owner = np.repeat(ring_face, ring_len)
    P = model.pos.view()[verts]
    n = model.f_normal.view()[walls]
    x = np.stack([-n[:, 1], n[:, 0]], 1)
    x /= np.maximum(np.linalg.norm(x, axis=1), 1e-300)[:, None]
    t = np.einsum("ij,ij->i", P[:, :2], x[owner])
    if not len(walls):
        return np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2))
    starts = np.searchsorted(owner, np.arange(len(walls)))  # corners run face by face
    lo, hi = np.minimum.reduceat(t, starts), np.maximum.reduceat(t, starts)
    z = np.stack([np.minimum.reduceat(P[:, 2], starts), np.maximum.reduceat(P[:, 2], starts)], 1)
    base = model.f_centroid.view()[walls][:, :2]
    tc = np.einsum("ij,ij->i", base, x)
    a = base + (lo - tc)[:, None] * x
    b = base + (hi - tc)[:, None] * x
    return np.minimum(a, b), np.maximum(a, b), z
