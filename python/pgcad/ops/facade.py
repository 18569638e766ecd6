"""Facade: walls split into floors and window tiles with recessed windows, in one pass.

The bulk form of the classic facade rule (CGA's floors, tiles, windows), which the
generic chain spells ``Split(y)`` into floors, ``Split(x)`` into tiles, ``Split(y)`` of
the window column and ``Opening`` of the pane, each step rebuilding every building. Here
one pass over flat arrays computes every wall's floors, every floor's tiles and every
window rectangle, builds the pieces (axis-aligned rectangles in each wall's scope frame,
valid by construction), resolves the T-junctions between them by sorting their corners
along each line, and rebuilds each closed shell once. Geometry and sizes follow the
generic chain (see :class:`Facade`); the labels are one label per piece.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad._arrays import offsets_from_lengths
from pgcad.build import store_soup
from pgcad.errors import GeometryError
from pgcad.geometry import face_corners, face_plane_coords
from pgcad.labels import CodedColumn
from pgcad.ops.base import Operation
from pgcad.ops.facade_shells import (
    Rects,
    line_points,
    match_twins,
    piece_rings,
    rebuild_walls,
    to_world,
)
from pgcad.ops.pieces import label_pieces, trusted_faces
from pgcad.ops.rebuild import target_shells
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["Facade", "FacadeLayout"]

#: ``Part`` label values of the wall pieces, by code.
PARTS = ["Wall", "Margin", "Sill", "Lintel"]
#: ``Opening`` label values by floor kind (blank floors carry none).
KINDS = ["Window", "Door", "Shop"]
_MIN_MARGIN = 0.05


@dataclass(frozen=True)
class FacadeLayout:
    """The sizes of a :class:`Facade` in metres.

    ``ground``, ``storey``, ``door``, ``shop``, ``base`` and ``span`` may be arrays with
    one entry per input shape of the operation; the others are scalars.

    Attributes
    ----------
    ground : float or (n,) float
        Ground-floor height.
    storey : float or (n,) float
        Nominal upper-storey height (stretched so the storeys fill the wall).
    window_width, window_height, sill : float
        Window pane size and sill height (at most half / 0.3 of the floor height).
    margin : float
        Nominal wall margin on each side of a window (stretched to fill the floor).
    depth : float
        Window recess depth.
    door : bool or (n,) bool
        The wall's ground floor holds one centred door (width ``door_width``, height
        ``door_height``, at most 0.85 of the floor, recessed by ``door_depth``).
    shop : bool or (n,) bool
        The wall's ground floor holds shop windows (``shop_width`` wide, sill
        ``shop_sill``) where it is at least ``shop_width + 1`` wide.
    min_floor : float
        Floors lower than this stay blank.
    base : float or (n,) float
        How far the wall's bottom lies above the bottom of its floors (0: it starts with
        the ground floor). A wall standing on a lower neighbour gets its building's
        floors where they cross it, numbered as in the building; a floor it cuts stays
        blank, and it gets no shop windows.
    span : float or (n,) float
        The height the floors fill, from ``base`` below the wall (NaN: the wall's own
        height).

    Examples
    --------
    >>> FacadeLayout(storey=2.8).tile_width
    3.2
    """

    ground: Any = 3.5
    storey: Any = 3.0
    window_width: float = 1.2
    window_height: float = 1.4
    sill: float = 0.9
    margin: float = 1.0
    depth: float = 0.2
    door: Any = False
    door_width: float = 1.2
    door_height: float = 2.2
    door_depth: float = 0.3
    shop: Any = False
    shop_width: float = 3.0
    shop_sill: float = 0.4
    min_floor: float = 2.0
    base: Any = 0.0
    span: Any = float("nan")

    @property
    def tile_width(self) -> float:
        """Nominal width of a window tile: the window and its two margins."""
        return round(self.window_width + 2 * self.margin, 12)

    def per_shape(self, n: int, positions: NDArray[np.int64]) -> dict[str, NDArray[Any]]:
        """Every field as an array over the selected shapes (``positions`` in the input of
        ``n`` shapes).

        Examples
        --------
        >>> v = FacadeLayout(ground=np.array([3.0, 4.0, 5.0])).per_shape(3, np.array([2, 0]))
        >>> v["ground"].tolist(), v["storey"].tolist()
        ([5.0, 3.0], [3.0, 3.0])
        """
        out: dict[str, NDArray[Any]] = {}
        for f in fields(self):
            v = np.asarray(getattr(self, f.name))
            if v.ndim == 0:
                out[f.name] = np.full(len(positions), v[()])
            elif len(v) != n:
                raise ValueError(f"FacadeLayout.{f.name} has {len(v)} values for {n} shapes")
            else:
                out[f.name] = v[positions]
        return out


class Facade(Operation):
    """Split walls into floors and window tiles and recess the windows, in one pass.

    The value is a :class:`FacadeLayout`. Acts on rectangular vertical faces (four
    corners, no holes, scope y up) at least ``margin + window_width`` wide and 0.5 m tall;
    other faces are ignored. Per wall:

    * floors: a ``ground`` floor, then ``round((H - ground) / storey)`` equal storeys
      filling the wall (one floor when none fits): the generic
      ``Split(y)`` by ``[ground, Repeat([Floating(storey)])]``;
    * tiles: ``max(1, round(W / tile_width))`` equal tiles per floor, each a margin, the
      window column and a margin (``Repeat([Floating(margin), window_width,
      Floating(margin)])``), fewer where a margin would be under 5 cm; the ground floor
      may hold a door or shop windows instead; floors under ``min_floor`` stay blank;
    * window columns: sill ``min(sill, 0.3 fl)``, pane ``min(window_height, 0.5 fl)``,
      lintel (shops: ``min(shop_sill, 0.15 fl)``, ``min(fl - 0.8, 0.75 fl)``; doors:
      ``min(door_height, 0.85 fl)`` from the floor);
    * every pane recessed like :class:`~pgcad.Opening`: four reveals facing into the
      recess and a back face; a door's bottom reveal is left out and the face below the
      wall (the ground) gets the door's notch instead.

    A wall of a closed shell rebuilds that shell once with the wall replaced by its
    pieces, reveals and backs (faces beside the walls get the new corners on their
    edges), so the shell stays closed and oriented and loses ``pane area x depth`` per
    window. The rebuilt shells are closed by construction; ``verify=True`` re-checks
    every edge (:func:`pgcad.geometry.shells_closed`, a third of the operation's time)
    and raises :class:`~pgcad.GeometryError` on a leak. ``apply()`` returns the ignored
    shapes, the walls, the wall pieces, the reveals, the backs and the rebuilt shells;
    after ``apply()`` the operation also holds them as ``pieces``, ``reveals``,
    ``backs`` and ``rebuilt`` (ShapeLists), so a recipe needs no label query to find
    them, and ``back_walls`` (``(len(backs),) int64``: the wall face each back was cut
    from, whose labels the back inherits).

    ``holes=True`` keeps each wall one face: the wall with its windows as holes (the door
    as a notch in its bottom edge) instead of the margin, sill and lintel pieces, with
    the same reveals, backs, volume and visible surface but about half the faces and a
    third of the corners (no T-junction corners either); the wall face is labelled
    ``Part="Wall"`` and ``FloorCount`` (no ``Floor``, ``Tile`` or ``Opening``: those
    stay on the reveals and backs). Walls whose windows would touch their boundary
    (a zero sill), or whose edges get corners from another wall of the operation, make
    the whole operation fall back to the pieces.

    Labels (on top of the wall's): wall pieces ``Part`` = ``Wall`` (blank floors),
    ``Margin``, ``Sill``, ``Lintel``; reveals ``Location="Reveal"`` with ``SideIndex``;
    backs ``Location="Back"``; all with ``Floor`` (0 the ground floor), ``FloorCount``,
    ``FloorHeight``, and on tiled floors ``Tile``, ``TileCount``, ``Opening`` =
    ``Window`` / ``Door`` / ``Shop``.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import ShapeType
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(10, 0), pgcad.Vertex(10, 6),
    ...                pgcad.Vertex(0, 6)], closed=True))
    >>> box = pgcad.FaceExtrusion("E", [f]).set_value(9.5).apply().of_type(ShapeType.SHELL)
    >>> walls = box.unfold(ShapeType.FACE).labeled(Location="Side")
    >>> out = Facade("Facade", walls).set_value(FacadeLayout(ground=3.5, storey=3.0)).apply()
    >>> backs = out.labeled(Location="Back")
    >>> house = out.of_type(ShapeType.SHELL).last
    >>> lost = 0.2 * backs.areas.sum()  # 0.2 m deep windows
    >>> len(backs), house.is_closed, bool(abs(house.volume - (570 - lost)) < 1e-6)
    (30, True, True)
    >>> op = Facade("F", walls, holes=True).set_value(FacadeLayout(ground=3.5, storey=3.0))
    >>> out = op.apply()
    >>> len(op.pieces), len(op.backs), op.rebuilt.first.is_closed, len(op.pieces.first.wires)
    (4, 30, True, 10)
    """

    acts_on: ClassVar[tuple[ShapeType, ...] | None] = (ShapeType.FACE,)

    def __init__(self, tag: str, shapes: Any, verify: bool = False, holes: bool = False) -> None:
        super().__init__(tag, shapes)
        self.verify = verify
        self.holes = holes
        empty = ShapeList.of_type_range(self.shapes.model, int(ShapeType.FACE), 0, 0)
        self.pieces = self.reveals = self.backs = empty
        self.rebuilt = ShapeList.of_type_range(self.shapes.model, int(ShapeType.SHELL), 0, 0)
        #: ``(len(backs),) int64``: the wall face each back was cut from (set by apply).
        self.back_walls = np.zeros(0, dtype=np.int64)

    def selection(self) -> NDArray[np.bool_]:
        """``(n,) bool``: the faces the facade applies to: rectangular vertical faces at
        least ``margin + window_width`` wide and 0.5 m tall (see the class docstring).

        Examples
        --------
        >>> import pgcad
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(9, 0),
        ...                pgcad.Vertex(9, 1.5)], closed=True))
        >>> box = pgcad.FaceExtrusion("E", [f]).set_value(5.0).apply()
        >>> faces = box.of_type(ShapeType.SHELL).unfold(ShapeType.FACE)
        >>> Facade("F", faces).set_value(FacadeLayout()).selection().tolist()
        [False, False, True, False, True]
        """
        mask = super().selection()
        idx = np.flatnonzero(mask)
        if not len(idx) or not isinstance(self._value, FacadeLayout):
            return mask
        m = self.shapes.model
        faces = self.shapes.indices[idx]
        mask[idx] = _walls_ok(m, faces, self._value.margin + self._value.window_width)
        return mask

    def values_for(self, shapes: ShapeList, positions: NDArray[np.int64] | None = None) -> Any:
        """The layout's fields as arrays over the selected ``shapes`` (see
        :meth:`FacadeLayout.per_shape`).

        Examples
        --------
        >>> import pgcad
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(9, 0),
        ...                pgcad.Vertex(9, 4)], closed=True))
        >>> op = Facade("F", [f]).set_value(FacadeLayout(storey=2.8))
        >>> op.values_for(op.shapes)["storey"].tolist()
        [2.8]
        """
        if not isinstance(self._value, FacadeLayout):
            raise ValueError(f"Facade {self.tag!r}: the value is a FacadeLayout")
        pos = np.arange(len(shapes)) if positions is None else positions
        return self._value.per_shape(len(self.shapes), pos)

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        *parts, back_walls = _facade(
            selected, values, self.label(), self.inherit_labels, self.verify, self.holes
        )
        self.pieces, self.reveals, self.backs, self.rebuilt = parts
        self.back_walls = back_walls
        return ShapeList.concat(list(parts), model=selected.model)


def _walls_ok(model: Any, faces: NDArray[np.int64], min_width: float) -> NDArray[np.bool_]:
    """``(k,) bool``: rectangular vertical faces, y up, at least ``min_width`` x 0.5 m."""
    _cf, starts, uv, frame = face_plane_coords(model, faces)
    _v, ring_len, ring_face, _rn = face_corners(model, faces)
    rings = np.bincount(ring_face, minlength=len(faces))
    corners = np.bincount(ring_face, weights=ring_len, minlength=len(faces))
    ok = (rings == 1) & (corners == 4)
    W = np.zeros(len(faces))
    H = np.zeros(len(faces))
    if len(uv):
        W = np.maximum.reduceat(uv[:, 0], starts)
        H = np.maximum.reduceat(uv[:, 1], starts)
    area = model.f_area.view()[faces]
    ok &= np.abs(area - W * H) <= 1e-6 * np.maximum(W * H, 1.0)
    ok &= frame[:, 2, 2] > 1 - 1e-9  # scope y is world up: a vertical wall
    return ok & (W >= min_width - 1e-9) & (H > 0.5)


def _floors(
    H: NDArray[np.float64], g: NDArray[np.float64], s: NDArray[np.float64],
    base: NDArray[np.float64], span: NDArray[np.float64],
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.float64],
           NDArray[np.float64], NDArray[np.bool_]]:  # fmt: skip
    """The floors of walls of heights ``H``: per floor its wall, its number and the
    number of floors of its layout, its bottom and top (in the wall's coordinates), and
    whether it is whole (not cut by the wall's bottom or top).

    A layout is a ground floor of ``g`` then ``round((span - g) / s)`` equal storeys
    filling ``span`` (its height: the wall's own where ``span`` is NaN, at least
    ``base + H``), starting ``base`` below the wall's bottom: a wall standing on a lower
    neighbour gets its building's floors that it meets, cut at its bottom and top and
    numbered as in the building.

    Examples
    --------
    >>> one = np.array([1.0])
    >>> fw, fi, nf, bot, top, whole = _floors(one * 10, one * 4, one * 3, one * 0, one * np.nan)
    >>> fi.tolist(), nf.tolist(), bot.tolist(), top.tolist()
    ([0, 1, 2], [3, 3, 3], [0.0, 4.0, 7.0], [4.0, 7.0, 10.0])
    >>> fw, fi, nf, bot, top, whole = _floors(one * 5, one * 4, one * 3, one * 5, one * 10)
    >>> fi.tolist(), bot.tolist(), top.tolist(), whole.tolist()  # the building's 5..10 m
    ([1, 2], [0.0, 2.0], [2.0, 5.0], [False, True])
    """
    lifted = (base > 0) | np.isfinite(span)
    Hs = np.where(lifted, np.maximum(np.nan_to_num(span), base + H), H)
    avail = Hs - g
    up = np.where(avail > 1e-6, np.round(avail / s), 0).astype(np.int64)
    nf = 1 + up
    fw = np.repeat(np.arange(len(H)), nf)
    fi = np.arange(len(fw)) - np.repeat(offsets_from_lengths(nf)[:-1], nf)
    hu = avail / np.maximum(up, 1)
    top = np.where(up[fw] > 0, g[fw] + fi * hu[fw], Hs[fw])
    last = fi == nf[fw] - 1
    top[last] = Hs[fw[last]]
    bot = np.r_[0.0, top[:-1]]
    bot[fi == 0] = 0.0
    if not lifted.any():
        return fw, fi, nf[fw], bot, top, np.ones(len(fw), dtype=bool)
    # a lifted wall: the layout's floors it meets, cut at its bottom and top
    lf = lifted[fw]
    b, t = bot - base[fw], top - base[fw]
    keep = ~lf | (np.minimum(t, H[fw]) - np.maximum(b, 0.0) > 1e-6)
    fw, fi, n, b, t, lf = fw[keep], fi[keep], nf[fw[keep]], b[keep], t[keep], lf[keep]
    whole = ~lf | ((b >= -1e-6) & (t <= H[fw] + 1e-6))
    first = np.r_[True, fw[1:] != fw[:-1]]
    end = np.r_[fw[1:] != fw[:-1], True]
    b[lf & first] = 0.0  # exactly the wall's bottom and top
    t[lf & end] = H[fw[lf & end]]
    b[lf], t[lf] = np.maximum(b[lf], 0.0), np.minimum(t[lf], H[fw[lf]])
    return fw, fi, n, b, t, whole


def _layout(
    W: NDArray[np.float64], H: NDArray[np.float64], v: dict[str, NDArray[Any]],
    pieces: bool = True,
) -> Any:  # fmt: skip
    """Floors, tiles, wall pieces (None unless ``pieces``: holed walls take none) and
    panes of every wall (all in scope coordinates)."""
    g, s = v["ground"].astype(float), v["storey"].astype(float)
    if (g <= 0).any() or (s <= 0).any() or not (np.isfinite(g).all() and np.isfinite(s).all()):
        raise GeometryError("Facade: ground and storey heights must be finite and > 0")
    base, span = v["base"].astype(float), v["span"].astype(float)
    if (base < 0).any() or not np.isfinite(base).all():
        raise GeometryError("Facade: base heights must be finite and >= 0")
    fw, fi, nf, bot, top, whole = _floors(H, g, s, base, span)
    fl = top - bot
    Wf = W[fw]
    # floor kind: 0 blank, 1 window, 2 door, 3 shop
    kind = np.ones(len(fw), dtype=np.int64)
    ground = fi == 0
    dw, sw = float(v["door_width"][0]), float(v["shop_width"][0])
    ww, mg = float(v["window_width"][0]), float(v["margin"][0])
    shop = v["shop"][fw].astype(bool) & (base[fw] == 0)
    kind[ground & shop & (Wf >= sw + 1.0)] = 3
    kind[ground & v["door"][fw].astype(bool) & (Wf >= dw + 2 * _MIN_MARGIN)] = 2
    kind[(fl < float(v["min_floor"][0])) | ~whole] = 0  # (a floor cut by the wall: blank)
    ow = np.choose(kind, [ww, ww, dw, sw])
    tw = np.choose(kind, [1.0, ww + 2 * mg, dw, sw + 1.0])
    count = np.maximum(np.round(Wf / tw), 1)
    count = np.minimum(count, np.floor((Wf - 2 * _MIN_MARGIN) / (ow + 2 * _MIN_MARGIN)))
    count[kind == 2] = 1
    kind[count < 1] = 0
    count = np.where(kind == 0, 0, count).astype(np.int64)
    # tiles
    tf = np.repeat(np.arange(len(fw)), count)
    ti = np.arange(len(tf)) - np.repeat(offsets_from_lengths(count)[:-1], count)
    step = Wf[tf] / count[tf]
    tx0 = ti * step
    tx1 = np.where(ti + 1 == count[tf], Wf[tf], (ti + 1) * step)
    margin = (Wf[tf] - count[tf] * ow[tf]) / (2 * count[tf])
    cx0 = tx0 + margin
    cx1 = cx0 + ow[tf]
    flt, tk = fl[tf], kind[tf]
    sill = np.choose(
        tk,
        [
            0.0,
            np.minimum(float(v["sill"][0]), 0.3 * flt),
            0.0,
            np.minimum(float(v["shop_sill"][0]), 0.15 * flt),
        ],
    )
    ph = np.choose(
        tk,
        [
            0.0,
            np.minimum(float(v["window_height"][0]), 0.5 * flt),
            np.minimum(float(v["door_height"][0]), 0.85 * flt),
            np.minimum(flt - 0.8, 0.75 * flt),
        ],
    )
    py0 = bot[tf] + sill
    py1 = py0 + ph
    depth = np.where(tk == 2, v["door_depth"][fw[tf]], v["depth"][fw[tf]]).astype(float)
    nt = len(tf)
    panes = Rects(fw[tf], cx0, py0, cx1, py1, tf, np.arange(nt), np.zeros(nt, np.int64))
    floors = {"wall": fw, "index": fi, "count": nf, "height": fl, "kind": kind}
    tiles = {"index": ti, "count": count[tf], "depth": depth, "door": tk == 2}
    if not pieces:
        return None, panes, floors, tiles
    # wall pieces: blank floors, then per tile margin, margin, sill, lintel
    blank = np.flatnonzero(kind == 0)
    has_sill = sill > 1e-9
    pw = np.concatenate([fw[blank], np.repeat(fw[tf], 4)])
    x0 = np.concatenate([np.zeros(len(blank)), np.stack([tx0, cx1, cx0, cx0], 1).ravel()])
    x1 = np.concatenate([Wf[blank], np.stack([cx0, tx1, cx1, cx1], 1).ravel()])
    y0 = np.concatenate([bot[blank], np.stack([bot[tf], bot[tf], bot[tf], py1], 1).ravel()])
    y1 = np.concatenate([top[blank], np.stack([top[tf], top[tf], py0, top[tf]], 1).ravel()])
    pfl = np.concatenate([blank, np.repeat(tf, 4)])
    ptl = np.concatenate([np.full(len(blank), -1), np.repeat(np.arange(nt), 4)])
    part = np.concatenate([np.zeros(len(blank), np.int64), np.tile([1, 1, 2, 3], nt)])
    keep = np.ones(len(pw), dtype=bool)
    keep[len(blank) + 4 * np.arange(nt) + 2] = has_sill
    r = Rects(pw[keep], x0[keep], y0[keep], x1[keep], y1[keep], pfl[keep], ptl[keep], part[keep])
    return r, panes, floors, tiles


def _facade(
    selected: ShapeList,
    v: dict[str, NDArray[Any]],
    label: dict[str, Any],
    inherit: bool,
    verify: bool,
    holes: bool = False,
) -> tuple[ShapeList, ShapeList, ShapeList, ShapeList, NDArray[np.int64]]:
    m = selected.model
    walls = selected.indices
    k = len(walls)
    _cf, starts, uv, frame = face_plane_coords(m, walls)
    W = np.maximum.reduceat(uv[:, 0], starts)
    H = np.maximum.reduceat(uv[:, 1], starts)
    r, panes, floors, tiles = _layout(W, H, v, pieces=not holes)
    door_bottom = tiles["door"] & (panes.y0 <= 1e-9)
    if holes and not np.any(~door_bottom & (panes.y0 <= 1e-9)):
        # one piece per wall: the whole wall (its windows become holes below)
        first_floor = offsets_from_lengths(np.bincount(floors["wall"], minlength=k))[:-1]
        z = np.zeros(k)
        r = Rects(np.arange(k), z, z, W, H, first_floor, np.full(k, -1), np.zeros(k, np.int64))
    elif holes:  # a pane on a wall's bottom edge: the pieces after all
        holes = False
        r = _layout(W, H, v)[0]
    # the shells to rebuild, and each wall's four boundary edges in its ring
    target = target_shells(m, walls)
    wall_uv = uv.reshape(k, 4, 2)
    d = np.roll(wall_uv, -1, axis=1) - wall_uv
    # side of ring edge j: 0 bottom (+u), 1 right (+v), 2 top (-u), 3 left (-v)
    side = np.where(
        np.abs(d[..., 0]) >= np.abs(d[..., 1]),
        np.where(d[..., 0] > 0, 0, 2),
        np.where(d[..., 1] > 0, 1, 3),
    )
    # own points: every piece and pane corner
    pts_w = np.concatenate([np.repeat(r.wall, 4), np.repeat(panes.wall, 4)])
    pu = np.concatenate(
        [
            np.stack([r.x0, r.x1, r.x1, r.x0], 1).ravel(),
            np.stack([panes.x0, panes.x1, panes.x1, panes.x0], 1).ravel(),
        ]
    )
    pv = np.concatenate(
        [
            np.stack([r.y0, r.y0, r.y1, r.y1], 1).ravel(),
            np.stack([panes.y0, panes.y0, panes.y1, panes.y1], 1).ravel(),
        ]
    )
    twin = None
    # the wall's own points on its boundary (exactly 0, W or H by construction)
    on = (pu == 0.0) | (pu == W[pts_w]) | (pv == 0.0) | (pv == H[pts_w])
    bw, bu, bv = pts_w[on], pu[on], pv[on]
    boundary = None
    if target is not None:
        boundary = (line_points(bw, bv, bu), line_points(bw, bu, bv))
        twin = match_twins(m, walls, target, side, W, H, *boundary, frame)
        if twin["inject"] is not None and holes:  # corners on a holed wall's edges
            return _facade(selected, v, label, inherit, verify, holes=False)
        if twin["inject"] is not None:
            iw, iu, iv = twin["inject"]
            pts_w = np.concatenate([pts_w, iw])
            pu, pv = np.concatenate([pu, iu]), np.concatenate([pv, iv])
    if holes:  # a whole wall's ring only takes the points on its boundary
        hp, vp = boundary or (line_points(bw, bv, bu), line_points(bw, bu, bv))
    else:
        hp = line_points(pts_w, pv, pu)
        vp = line_points(pts_w, pu, pv)
    ring_uv, ring_len = piece_rings(r, hp, vp)
    # every piece is a rectangle in its wall's plane (the corners inserted on its edges
    # change nothing): the wall's normal, its own area and centre
    wall_normal = np.ascontiguousarray(frame[:, 3])
    if holes:
        pieces = _holed_walls(m, frame, W, H, ring_uv, ring_len, panes, door_bottom)
    else:
        pieces = trusted_faces(
            m,
            to_world(frame, np.repeat(r.wall, ring_len), ring_uv),
            ring_len,
            np.ones(len(ring_len), np.int64),
            geometry=(
                wall_normal[r.wall],
                (r.x1 - r.x0) * (r.y1 - r.y0),
                to_world(frame, r.wall, np.stack([(r.x0 + r.x1) / 2, (r.y0 + r.y1) / 2], 1)),
            ),
        )
    # reveals and backs in one soup: a pane's 8 points (P, then Q) shared by its
    # reveals and its back, as their edges are (one Rust pass: the points, each face's
    # normal, area, centroid and corners)
    npn = len(panes.wall)
    with m.transaction():
        v0, pq_pts = m.pos.append_room(8 * npn)  # P then Q of each pane, in place
        x0, x1, y0, y1, dp = (np.ascontiguousarray(a, dtype=np.float64) for a in
                              (panes.x0, panes.x1, panes.y0, panes.y1, tiles["depth"]))  # fmt: skip
        nrm, area, cen, corners, rv_pane, rv_side, ep, cedge = _core.recess_soup(
            np.ascontiguousarray(frame, dtype=np.float64).reshape(-1),
            np.ascontiguousarray(panes.wall, dtype=np.int64), x0, x1, y0, y1, dp,
            door_bottom.astype(np.int64), pq_pts.reshape(-1),
        )  # fmt: skip
        nr = len(rv_pane)
        f0 = store_soup(
            m, pq_pts, np.full(nr + npn, 4), np.ones(nr + npn, np.int64), corners=corners,
            geometry=(nrm.reshape(-1, 3), area, cen.reshape(-1, 3)),
            edges=(ep.reshape(-1, 2), cedge), first_vertex=v0,
        )[3]  # fmt: skip
    P = pq_pts.reshape(npn, 8, 3)[:, :4]
    Q = pq_pts.reshape(npn, 8, 3)[:, 4:]
    FACE = int(ShapeType.FACE)
    reveals = ShapeList.of_type_range(m, FACE, f0, f0 + nr)
    backs = ShapeList.of_type_range(m, FACE, f0 + nr, f0 + nr + npn)
    # labels
    fl_cols = {
        "Floor": floors["index"],
        "FloorCount": floors["count"],
        "FloorHeight": floors["height"],
    }
    t_cols = {"Tile": np.r_[tiles["index"], 0], "TileCount": np.r_[tiles["count"], 0]}

    def cols(fl: NDArray[np.int64], tl: NDArray[np.int64]) -> tuple[dict[str, Any], Any]:
        c: dict[str, Any] = {key: a[fl] for key, a in fl_cols.items()}
        has = tl >= 0
        tt = np.maximum(tl, 0)
        c.update({key: a[tt] for key, a in t_cols.items()})
        kind = floors["kind"][fl]
        c["Opening"] = CodedColumn((kind - 1).astype(np.int32), list(KINDS))
        return c, {"Tile": has, "TileCount": has}

    if holes:
        wall_cols = {"FloorCount": floors["count"][r.floor]}
        pres: dict[str, NDArray[np.bool_]] | None = None
    else:
        wall_cols, pres = cols(r.floor, r.tile)
    label_pieces(
        m,
        pieces,
        walls[r.wall],
        {**label, **wall_cols, "Part": CodedColumn(r.part.astype(np.int32), list(PARTS))},
        inherit,
        pres,
    )
    c, pres = cols(panes.floor[rv_pane], rv_pane)
    label_pieces(
        m,
        reveals,
        walls[panes.wall[rv_pane]],
        {**label, **c, "Location": "Reveal", "SideIndex": rv_side},
        inherit,
        pres,
    )
    c, pres = cols(panes.floor, np.arange(npn))
    label_pieces(m, backs, walls[panes.wall], {**label, **c, "Location": "Back"}, inherit, pres)
    shells = ShapeList.of_type_range(m, int(ShapeType.SHELL), 0, 0)
    if target is not None and twin is not None:
        shells = rebuild_walls(
            m,
            walls,
            target,
            twin,
            r,
            pieces,
            rv_pane,
            reveals,
            backs,
            panes,
            door_bottom,
            P,
            Q,
            label,
            verify,
        )
    return pieces, reveals, backs, shells, walls[panes.wall]


def _holed_walls(
    m: Any,
    frame: NDArray[np.float64],
    W: NDArray[np.float64],
    H: NDArray[np.float64],
    ring_uv: NDArray[np.float64],
    ring_len: NDArray[np.int64],
    panes: Rects,
    door_bottom: NDArray[np.bool_],
) -> ShapeList:
    """One face per wall (``Facade(holes=True)``): the wall's outer ring (``ring_uv``,
    ``ring_len``: its corners with the points of the faces beside it inserted) with the
    door notched into its bottom edge, and each other pane as a hole running against it."""
    k = len(W)
    # the outer rings, door notches inserted after the door's left bottom corner
    rc = np.repeat(np.arange(k), ring_len)
    at = np.arange(len(rc)) - offsets_from_lengths(ring_len)[:-1][rc]
    door = np.full(k, -1, dtype=np.int64)
    db = np.flatnonzero(door_bottom)
    door[panes.wall[db]] = db
    d = door[rc]
    u, vv = ring_uv[:, 0], ring_uv[:, 1]
    has = d >= 0
    dd = np.maximum(d, 0)
    x0, x1, y1 = panes.x0[dd], panes.x1[dd], panes.y1[dd]
    bottom = has & (np.abs(vv) <= 1e-9)
    drop = bottom & (u > x0 + 1e-6) & (u < x1 - 1e-6)
    left = np.flatnonzero(bottom & (np.abs(u - x0) <= 1e-6))
    if len(left) != len(db):
        raise GeometryError("Facade: a door's corner is missing from its wall's bottom edge")
    keep = np.flatnonzero(~drop)
    w_of = np.concatenate([rc[keep], np.repeat(rc[left], 2)])
    key = np.concatenate(
        [at[keep].astype(float), np.stack([at[left] + 0.25, at[left] + 0.5], 1).ravel()]
    )
    pu = np.concatenate([u[keep], np.stack([x0[left], x1[left]], 1).ravel()])
    pv = np.concatenate([vv[keep], np.repeat(y1[left], 2)])
    outer_len = np.bincount(w_of, minlength=k)
    # holes: every pane but the doors, clockwise in the wall's frame
    hole = np.flatnonzero(~door_bottom)
    hw = panes.wall[hole]
    hu = np.stack([panes.x0, panes.x0, panes.x1, panes.x1], 1)[hole].ravel()
    hv = np.stack([panes.y0, panes.y1, panes.y1, panes.y0], 1)[hole].ravel()
    holes_per = np.bincount(hw, minlength=k)
    # corners face by face: the outer ring (by its key), then the holes
    at_corner = _holed_order(k, rc[keep], at[keep], rc[left], at[left], outer_len, hw, holes_per)
    if at_corner is None:  # panes not by wall, or two notches on a wall: sorted
        cw = np.concatenate([w_of, np.repeat(hw, 4)])
        ring_rank = np.concatenate([np.zeros(len(w_of)), np.repeat(1.0 + np.arange(len(hole)), 4)])
        ckey = np.concatenate([key, np.tile(np.arange(4.0), len(hole))])
        order = np.lexsort((ckey, ring_rank, cw))
        uv = np.stack([np.concatenate([pu, hu]), np.concatenate([pv, hv])], 1)[order]
        cw = cw[order]
        ring_rank_r = np.r_[np.zeros(k), 1.0 + np.arange(len(hole))]
        ring_lengths = np.r_[outer_len, np.full(len(hole), 4)][
            np.lexsort((ring_rank_r, np.r_[np.arange(k), hw]))
        ]
    else:  # every corner's place computed (no sort)
        uv = np.empty((len(at_corner), 2))
        uv[at_corner, 0] = np.concatenate([pu, hu])
        uv[at_corner, 1] = np.concatenate([pv, hv])
        cw = np.repeat(np.arange(k), outer_len + 4 * holes_per)
        ring_lengths = np.full(k + len(hole), 4, dtype=np.int64)
        ring_lengths[offsets_from_lengths(1 + holes_per)[:-1]] = outer_len
    # area and centroid: the wall's rectangle minus every pane (the door's notch too)
    pa = (panes.x1 - panes.x0) * (panes.y1 - panes.y0)
    pc = np.stack([(panes.x0 + panes.x1) / 2, (panes.y0 + panes.y1) / 2], 1)
    area = W * H - np.bincount(panes.wall, weights=pa, minlength=k)
    mom = np.stack([W * H * W / 2, W * H * H / 2], 1) - np.stack(
        [np.bincount(panes.wall, weights=pa * pc[:, j], minlength=k) for j in range(2)], 1
    )
    centre = mom / area[:, None]
    return trusted_faces(
        m,
        to_world(frame, cw, uv),
        ring_lengths.astype(np.int64),
        (1 + holes_per).astype(np.int64),
        geometry=(
            np.ascontiguousarray(frame[:, 3]),
            area,
            to_world(frame, np.arange(k), centre),
        ),
    )


def _holed_order(
    k: int,
    kept_wall: NDArray[np.int64],
    kept_at: NDArray[np.int64],
    notch_wall: NDArray[np.int64],
    notch_at: NDArray[np.int64],
    outer_len: NDArray[np.int64],
    hole_wall: NDArray[np.int64],
    holes_per: NDArray[np.int64],
) -> NDArray[np.int64] | None:
    """Where each corner of the holed walls goes among the faces' corners (what sorting
    them by wall, ring and key gives): the kept outer corners (by wall, then ring
    position ``kept_at``), the two notch corners of each door wall (after its left
    corner, at ``notch_at``), then the 4 corners of each hole; each wall's outer ring
    first, then its holes in order. None when the holes are not grouped by wall or a
    wall has two notches (the caller sorts)."""
    if len(hole_wall) > 1 and (hole_wall[1:] < hole_wall[:-1]).any():
        return None
    if len(notch_wall) > 1 and not (notch_wall[1:] > notch_wall[:-1]).all():
        return None
    base = offsets_from_lengths(outer_len + 4 * holes_per)[:-1]
    # a kept corner's rank among its wall's kept corners, 2 more past the notch
    kept_start = offsets_from_lengths(np.bincount(kept_wall, minlength=k))[:-1]
    rank = np.arange(len(kept_wall)) - kept_start[kept_wall]
    after = np.full(k, np.iinfo(np.int64).max)
    after[notch_wall] = notch_at
    left = np.flatnonzero(kept_at == after[kept_wall])  # by wall, as the notches
    rank += 2 * (kept_at > after[kept_wall])
    notch = (base[notch_wall] + rank[left])[:, None] + np.array([1, 2])
    hole_rank = np.arange(len(hole_wall)) - offsets_from_lengths(holes_per)[:-1][hole_wall]
    corner = (base[hole_wall] + outer_len[hole_wall] + 4 * hole_rank)[:, None] + np.arange(4)
    return np.concatenate([base[kept_wall] + rank, notch.ravel(), corner.ravel()])
