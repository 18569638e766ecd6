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

from pgcad._arrays import csr_gather, offsets_from_lengths
from pgcad.errors import GeometryError
from pgcad.geometry import face_corners, face_plane_coords, quantized_ids, ring_next, shells_closed
from pgcad.labels import CodedColumn
from pgcad.ops.base import Operation
from pgcad.ops.pieces import label_pieces, trusted_faces
from pgcad.ops.rebuild import rebuild_shells, set_face_roots, target_shells
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["Facade", "FacadeLayout"]

#: ``Part`` label values of the wall pieces, by code.
PARTS = ["Wall", "Margin", "Sill", "Lintel"]
#: ``Opening`` label values by floor kind (blank floors carry none).
KINDS = ["Window", "Door", "Shop"]
_MIN_MARGIN = 0.05
_Q = 1e5  # quantization of scope coordinates (0.01 mm) when matching corners on lines


@dataclass(frozen=True)
class FacadeLayout:
    """The sizes of a :class:`Facade` in metres.

    ``ground``, ``storey``, ``door`` and ``shop`` may be arrays with one entry per input
    shape of the operation; the others are scalars.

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
    them.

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
    """

    acts_on: ClassVar[tuple[ShapeType, ...] | None] = (ShapeType.FACE,)

    def __init__(self, tag: str, shapes: Any, verify: bool = False) -> None:
        super().__init__(tag, shapes)
        self.verify = verify
        empty = ShapeList.of_type_range(self.shapes.model, int(ShapeType.FACE), 0, 0)
        self.pieces = self.reveals = self.backs = empty
        self.rebuilt = ShapeList.of_type_range(self.shapes.model, int(ShapeType.SHELL), 0, 0)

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
        parts = _facade(selected, values, self.label(), self.inherit_labels, self.verify)
        self.pieces, self.reveals, self.backs, self.rebuilt = parts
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


@dataclass
class _Rects:
    """Axis-aligned rectangles in their walls' frames, with what each is."""

    wall: NDArray[np.int64]
    x0: NDArray[np.float64]
    y0: NDArray[np.float64]
    x1: NDArray[np.float64]
    y1: NDArray[np.float64]
    floor: NDArray[np.int64]  # floor row
    tile: NDArray[np.int64]  # tile row (-1 on blank floors)
    part: NDArray[np.int64]  # code in PARTS


def _layout(W: NDArray[np.float64], H: NDArray[np.float64], v: dict[str, NDArray[Any]]) -> Any:
    """Floors, tiles, wall pieces and panes of every wall (all in scope coordinates)."""
    k = len(W)
    g, s = v["ground"].astype(float), v["storey"].astype(float)
    if (g <= 0).any() or (s <= 0).any() or not (np.isfinite(g).all() and np.isfinite(s).all()):
        raise GeometryError("Facade: ground and storey heights must be finite and > 0")
    avail = H - g
    up = np.where(avail > 1e-6, np.round(avail / s), 0).astype(np.int64)
    nf = 1 + up
    fw = np.repeat(np.arange(k), nf)
    fi = np.arange(len(fw)) - np.repeat(offsets_from_lengths(nf)[:-1], nf)
    hu = avail / np.maximum(up, 1)
    top = np.where(up[fw] > 0, g[fw] + fi * hu[fw], H[fw])
    last = fi == nf[fw] - 1
    top[last] = H[fw[last]]
    bot = np.r_[0.0, top[:-1]]
    bot[fi == 0] = 0.0
    fl = top - bot
    Wf = W[fw]
    # floor kind: 0 blank, 1 window, 2 door, 3 shop
    kind = np.ones(len(fw), dtype=np.int64)
    ground = fi == 0
    dw, sw = float(v["door_width"][0]), float(v["shop_width"][0])
    ww, mg = float(v["window_width"][0]), float(v["margin"][0])
    kind[ground & v["shop"][fw].astype(bool) & (Wf >= sw + 1.0)] = 3
    kind[ground & v["door"][fw].astype(bool) & (Wf >= dw + 2 * _MIN_MARGIN)] = 2
    kind[fl < float(v["min_floor"][0])] = 0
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
    # wall pieces: blank floors, then per tile margin, margin, sill, lintel
    blank = np.flatnonzero(kind == 0)
    nt = len(tf)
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
    r = _Rects(pw[keep], x0[keep], y0[keep], x1[keep], y1[keep], pfl[keep], ptl[keep], part[keep])
    panes = _Rects(fw[tf], cx0, py0, cx1, py1, tf, np.arange(nt), np.zeros(nt, np.int64))
    floors = {"wall": fw, "index": fi, "count": nf[fw], "height": fl, "kind": kind}
    tiles = {"index": ti, "count": count[tf], "depth": depth, "door": tk == 2}
    return r, panes, floors, tiles


def _line_points(
    wall: NDArray[np.int64], c: NDArray[np.float64], t: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64], Any]:
    """Distinct points on lines ``(wall, c)`` sorted by ``t``; returns their sort keys,
    ``c`` and ``t``, and a function mapping query lines to line ids (-1 unknown)."""
    qc = np.round(c * _Q).astype(np.int64)
    qt = np.round(t * _Q).astype(np.int64)
    lk = (wall.astype(np.int64) << 32) + qc
    ulines, line = np.unique(lk, return_inverse=True)
    key = (line.astype(np.int64) << 32) + qt
    key, first = np.unique(key, return_index=True)

    def line_of(w: NDArray[np.int64], cc: NDArray[np.float64]) -> NDArray[np.int64]:
        q = (w.astype(np.int64) << 32) + np.round(cc * _Q).astype(np.int64)
        i = np.minimum(np.searchsorted(ulines, q), len(ulines) - 1)
        return np.where(ulines[i] == q, i, -1)

    return key, c[first], t[first], line_of


def _between(
    key: NDArray[np.int64],
    line: NDArray[np.int64],
    ta: NDArray[np.float64],
    tb: NDArray[np.float64],
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Index range ``[lo, hi)`` of sorted point ``key`` strictly inside ``(ta, tb)`` on
    ``line`` (``ta < tb``)."""
    base = line.astype(np.int64) << 32
    lo = np.searchsorted(key, base + np.round(ta * _Q).astype(np.int64), side="right")
    hi = np.searchsorted(key, base + np.round(tb * _Q).astype(np.int64), side="left")
    bad = line < 0
    lo[bad] = 0
    hi[bad] = 0
    return lo, np.maximum(hi, lo)


def _rings(r: _Rects, hp: Any, vp: Any) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Every rectangle's ring in scope coordinates with the points of its wall lying
    inside its edges inserted; ``(c, 2)`` corners and ``(p,)`` ring lengths."""
    hkey, _hc, ht, hline = hp
    vkey, _vc, vt, vline = vp
    n = len(r.wall)
    # edges: bottom (+x), right (+y), top (-x), left (-y)
    lo_b, hi_b = _between(hkey, hline(r.wall, r.y0), r.x0, r.x1)
    lo_r, hi_r = _between(vkey, vline(r.wall, r.x1), r.y0, r.y1)
    lo_t, hi_t = _between(hkey, hline(r.wall, r.y1), r.x0, r.x1)
    lo_l, hi_l = _between(vkey, vline(r.wall, r.x0), r.y0, r.y1)
    lo = np.stack([lo_b, lo_r, lo_t, lo_l], 1).ravel()
    hi = np.stack([hi_b, hi_r, hi_t, hi_l], 1).ravel()
    cnt = hi - lo
    seg = 1 + cnt
    off = offsets_from_lengths(seg)
    e = np.repeat(np.arange(4 * n), seg)
    j = np.arange(int(off[-1])) - off[:-1][e]
    side = e % 4
    p = e // 4
    cu = np.stack([r.x0, r.x1, r.x1, r.x0], 1).ravel()[e]
    cv = np.stack([r.y0, r.y0, r.y1, r.y1], 1).ravel()[e]
    ins = j > 0
    k = np.where(side < 2, lo[e] + j - 1, hi[e] - j)[ins]
    horiz = (side[ins] % 2) == 0
    u = cu.copy()
    v = cv.copy()
    ui, vi = u[ins], v[ins]
    ui[horiz] = ht[k[horiz]]
    vi[~horiz] = vt[k[~horiz]]
    u[ins], v[ins] = ui, vi
    ring_len = np.bincount(p, minlength=n).astype(np.int64)
    return np.stack([u, v], 1), ring_len


def _to_world(frame: NDArray[np.float64], wall: NDArray[np.int64], uv: NDArray[np.float64]) -> Any:
    """World points of scope coordinates ``uv (n, 2)`` of walls ``wall (n,)``."""
    f = np.ascontiguousarray(frame[:, :3]).reshape(len(frame), 9)[wall]
    return f[:, 0:3] + uv[:, :1] * f[:, 3:6] + uv[:, 1:2] * f[:, 6:9]


def _facade(
    selected: ShapeList,
    v: dict[str, NDArray[Any]],
    label: dict[str, Any],
    inherit: bool,
    verify: bool,
) -> tuple[ShapeList, ShapeList, ShapeList, ShapeList]:
    m = selected.model
    walls = selected.indices
    k = len(walls)
    _cf, starts, uv, frame = face_plane_coords(m, walls)
    W = np.maximum.reduceat(uv[:, 0], starts)
    H = np.maximum.reduceat(uv[:, 1], starts)
    r, panes, floors, tiles = _layout(W, H, v)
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
    if target is not None:
        # the wall's own points on its boundary (exactly 0, W or H by construction)
        on = (pu == 0.0) | (pu == W[pts_w]) | (pv == 0.0) | (pv == H[pts_w])
        bw, bu, bv = pts_w[on], pu[on], pv[on]
        twin = _twins(m, walls, target, side, W, H, _line_points(bw, bv, bu),
                      _line_points(bw, bu, bv), frame)  # fmt: skip
        if twin["inject"] is not None:
            iw, iu, iv = twin["inject"]
            pts_w = np.concatenate([pts_w, iw])
            pu, pv = np.concatenate([pu, iu]), np.concatenate([pv, iv])
    hp = _line_points(pts_w, pv, pu)
    vp = _line_points(pts_w, pu, pv)
    ring_uv, ring_len = _rings(r, hp, vp)
    pieces = trusted_faces(
        m,
        _to_world(frame, np.repeat(r.wall, ring_len), ring_uv),
        ring_len,
        np.ones(len(ring_len), np.int64),
    )
    # reveals and backs
    npn = len(panes.wall)
    P = _to_world(
        frame,
        np.repeat(panes.wall, 4),
        np.stack(
            [
                np.stack([panes.x0, panes.x1, panes.x1, panes.x0], 1).ravel(),
                np.stack([panes.y0, panes.y0, panes.y1, panes.y1], 1).ravel(),
            ],
            1,
        ),
    ).reshape(npn, 4, 3)
    Q = P - (tiles["depth"][:, None] * frame[panes.wall, 3])[:, None, :]
    nxt = [1, 2, 3, 0]
    quads = np.stack([P, P[:, nxt], Q[:, nxt], Q], axis=2)  # (npn, 4 sides, 4, 3)
    door_bottom = tiles["door"] & (panes.y0 <= 1e-9)
    rv_keep = np.ones((npn, 4), dtype=bool)
    rv_keep[:, 0] = ~door_bottom
    rv_pane, rv_side = np.nonzero(rv_keep)
    reveals = trusted_faces(
        m,
        quads[rv_pane, rv_side].reshape(-1, 3),
        np.full(len(rv_pane), 4),
        np.ones(len(rv_pane), np.int64),
    )
    backs = trusted_faces(m, Q.reshape(-1, 3), np.full(npn, 4), np.ones(npn, np.int64))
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

    c, pres = cols(r.floor, r.tile)
    label_pieces(
        m,
        pieces,
        walls[r.wall],
        {**label, **c, "Part": CodedColumn(r.part.astype(np.int32), list(PARTS))},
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
        shells = _rebuild(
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
    return pieces, reveals, backs, shells


def _twins(
    m: Any,
    walls: NDArray[np.int64],
    target: Any,
    side: NDArray[np.int64],
    W: NDArray[np.float64],
    H: NDArray[np.float64],
    hp: Any,
    vp: Any,
    frame: NDArray[np.float64],
) -> dict[str, Any]:
    """Match every wall ring edge with the opposite edge of its shell; returns the
    points to inject into operated twin walls and the insertion list of kept faces."""
    _chosen, faces, owner, at = target
    k = len(walls)
    # the wall's instance in its shell must be the wall itself (not a conformed copy)
    inst = np.full(k, -1, dtype=np.int64)
    rep = np.flatnonzero(at >= 0)
    inst[at[rep]] = faces[rep]
    wall_shell = np.full(k, -1, dtype=np.int64)
    wall_shell[at[rep]] = owner[rep]
    fast_wall = inst == walls
    verts, ring_len, ring_face, _rn = face_corners(m, faces)
    ids = quantized_ids(m.pos.view()[verts])
    nxt = ring_next(ring_len)
    cown = owner[np.repeat(ring_face, ring_len)]
    ekey = np.stack([cown, ids, ids[nxt]], 1)
    order = np.lexsort((ekey[:, 2], ekey[:, 1], ekey[:, 0]))
    sk = ekey[order]
    # wall edges a -> b (the wall's own corners among the shell's corners)
    fpos = np.full(m.count(ShapeType.FACE), -1, dtype=np.int64)
    fpos[faces] = np.arange(len(faces))
    corner_start = offsets_from_lengths(
        np.bincount(ring_face, weights=ring_len, minlength=len(faces)).astype(np.int64)
    )
    wf = np.flatnonzero(fast_wall & (wall_shell >= 0))
    wc = corner_start[fpos[walls[wf]]][:, None] + np.arange(4)  # (n, 4) corner rows
    a_ids, b_ids = ids[wc], ids[nxt[wc]]
    q = np.stack([np.repeat(wall_shell[wf], 4), b_ids.ravel(), a_ids.ravel()], 1)
    # search q among sk (lexicographic): pack with np.searchsorted on a structured view
    sk_v = np.ascontiguousarray(sk).view([("s", "i8"), ("a", "i8"), ("b", "i8")]).ravel()
    q_v = np.ascontiguousarray(q).view([("s", "i8"), ("a", "i8"), ("b", "i8")]).ravel()
    i = np.minimum(np.searchsorted(sk_v, q_v), len(sk_v) - 1)
    found = sk_v[i] == q_v
    twin_corner = np.where(found, order[i], -1).reshape(-1, 4)
    twin_face = np.where(
        twin_corner >= 0, np.repeat(ring_face, ring_len)[np.maximum(twin_corner, 0)], -1
    )
    ok_wall = np.asarray((twin_corner >= 0).all(axis=1), dtype=bool)
    # boundary points of each wall edge (own points strictly inside), by side
    ew = np.repeat(wf, 4)
    es = side[wf].ravel()
    hkey, _hc, ht, hline = hp
    vkey, _vc, vt, vline = vp
    c = np.choose(es, [0.0, W[ew], H[ew], 0.0])
    horiz = es % 2 == 0
    span = np.where(horiz, W[ew], H[ew])
    lo = np.zeros(len(ew), np.int64)
    hi = np.zeros(len(ew), np.int64)
    lh, hh = _between(hkey, hline(ew[horiz], c[horiz]), np.zeros(horiz.sum()), span[horiz])
    lv, hv = _between(vkey, vline(ew[~horiz], c[~horiz]), np.zeros((~horiz).sum()), span[~horiz])
    lo[horiz], hi[horiz], lo[~horiz], hi[~horiz] = lh, hh, lv, hv
    cnt = hi - lo
    e = np.repeat(np.arange(len(ew)), cnt)
    j = np.arange(int(cnt.sum())) - np.repeat(offsets_from_lengths(cnt)[:-1], cnt)
    idx = lo[e] + j
    pu = c[e].copy()
    pv = c[e].copy()
    he = horiz[e]
    pu[he] = ht[idx[he]]
    pv[~he] = vt[idx[~he]]
    # parameter along the edge's direction (a -> b)
    tpar = np.choose(es[e], [pu, pv, W[ew[e]] - pu, H[ew[e]] - pv])
    world = _to_world(frame, ew[e], np.stack([pu, pv], 1))
    tf = twin_face.ravel()[e]
    tcorner = twin_corner.ravel()[e]
    ok = ok_wall[np.searchsorted(wf, ew[e])]
    # operated twins get the points in their own frame, snapped onto their edge
    tw_wall = np.full(len(faces), -1, dtype=np.int64)
    tw_wall[fpos[walls[wf]]] = wf
    tw = np.where(tf >= 0, tw_wall[np.maximum(tf, 0)], -1)
    op_twin = ok & (tw >= 0)
    inject = None
    if op_twin.any():
        t_w = tw[op_twin]
        rel = world[op_twin] - frame[t_w, 0]
        iu = np.einsum("ij,ij->i", rel, frame[t_w, 1])
        iv = np.einsum("ij,ij->i", rel, frame[t_w, 2])
        t_corner_in_wall = tcorner[op_twin] - corner_start[fpos[walls[t_w]]]
        ts = side[t_w, t_corner_in_wall]
        iu = np.where(ts == 3, 0.0, np.where(ts == 1, W[t_w], iu))
        iv = np.where(ts == 0, 0.0, np.where(ts == 2, H[t_w], iv))
        inject = (t_w, iu, iv)
    kept_twin = ok & (tw < 0)
    return {
        "ok_wall": ok_wall,
        "wf": wf,
        "fast_wall": fast_wall,
        "wall_shell": wall_shell,
        "inject": inject,
        "ins_face": tf[kept_twin],
        "ins_corner": tcorner[kept_twin],
        "ins_t": tpar[kept_twin],
        "ins_pos": world[kept_twin],
        "twin_corner": twin_corner,
        "twin_face": twin_face,
        "side": side,
        "corner_start": corner_start,
        "fpos": fpos,
        "verts": verts,
        "ring_len": ring_len,
        "ring_face": ring_face,
    }


def _rebuild(
    m: Any,
    walls: NDArray[np.int64],
    target: Any,
    tw: dict[str, Any],
    r: _Rects,
    pieces: ShapeList,
    rv_pane: NDArray[np.int64],
    reveals: ShapeList,
    backs: ShapeList,
    panes: _Rects,
    door_bottom: NDArray[np.bool_],
    P: NDArray[np.float64],
    Q: NDArray[np.float64],
    label: dict[str, Any],
    verify: bool,
) -> ShapeList:
    """Rebuild every target shell once: walls replaced by their pieces, reveals and
    backs; faces beside them rebuilt with the new corners (and door notches)."""
    chosen, faces, owner, at = target
    k = len(walls)
    wf, ok_wall = tw["wf"], tw["ok_wall"]
    fast = np.zeros(k, dtype=bool)
    fast[wf[ok_wall]] = True
    shell_fast = np.ones(len(chosen), dtype=bool)
    rep = at >= 0
    bad_shell = np.unique(owner[rep][~fast[at[rep]]])
    shell_fast[bad_shell] = False
    # replacement faces of each wall: pieces, reveals, back
    fw = np.concatenate([r.wall, panes.wall[rv_pane], panes.wall])
    ff = np.concatenate([pieces.indices, reveals.indices, backs.indices])
    o = np.argsort(fw, kind="stable")
    rep_off = offsets_from_lengths(np.bincount(fw, minlength=k))
    rep_flat = ff[o]
    out: list[ShapeList] = []
    if not shell_fast.all():
        # shells holding a wall the fast path cannot take: the generic rebuild (the door's
        # bottom reveal is added so that its overlap with the ground cancels)
        slow_walls = np.zeros(k, dtype=bool)
        slow_walls[at[rep & ~shell_fast[owner]]] = True
        extra = np.flatnonzero(door_bottom & slow_walls[panes.wall])
        ef = np.zeros(0, np.int64)
        if len(extra):
            bottom = trusted_faces(
                m,
                np.stack([P[extra, 0], P[extra, 1], Q[extra, 1], Q[extra, 0]], 1).reshape(-1, 3),
                np.full(len(extra), 4),
                np.ones(len(extra), np.int64),
            )
            m.labels.copy_labels(int(ShapeType.FACE), walls[panes.wall[extra]], bottom.indices)
            ef = bottom.indices
        fw2 = np.concatenate([fw, panes.wall[extra]])
        ff2 = np.concatenate([ff, ef])
        sel = slow_walls[fw2]
        o2 = np.argsort(fw2[sel], kind="stable")
        off2 = offsets_from_lengths(np.bincount(fw2[sel], minlength=k))
        out.append(rebuild_shells(m, walls, off2, ff2[sel][o2], label))
    if not shell_fast.any():
        return ShapeList.concat(out, model=m)
    keep_face = shell_fast[owner]
    kept = keep_face & ~rep
    # kept faces with insertions: rebuilt with the points after their twin corners
    ins_face = tw["ins_face"]
    ok_ins = shell_fast[owner[ins_face]] if len(ins_face) else np.zeros(0, bool)
    ins_face = ins_face[ok_ins]
    ins_corner, ins_t, ins_pos = (
        tw["ins_corner"][ok_ins],
        tw["ins_t"][ok_ins],
        tw["ins_pos"][ok_ins],
    )
    sub = np.zeros(len(ins_face))
    # door notches: after the corner of the wall's bottom edge, in the twin's direction
    # (decreasing t): P1, Q1 at t = x1, then Q0, P0 at t = x0
    db = np.flatnonzero(
        door_bottom & fast[panes.wall] & shell_fast[np.maximum(tw["wall_shell"][panes.wall], 0)]
    )
    if len(db):
        wall_of = panes.wall[db]
        row = np.searchsorted(wf, wall_of)
        j = np.argmax(tw["side"][wall_of] == 0, axis=1)
        tc = tw["twin_corner"][row, j]
        tfc = tw["twin_face"][row, j]
        add_face = np.repeat(tfc, 2)
        add_corner = np.repeat(tc, 2)
        add_t = np.stack([panes.x1[db], panes.x0[db]], 1).ravel()
        add_pos = np.stack([Q[db, 1], Q[db, 0]], 1).reshape(-1, 3)
        add_sub = np.tile([1.0, -1.0], len(db))
        ins_face = np.concatenate([ins_face, add_face])
        ins_corner = np.concatenate([ins_corner, add_corner])
        ins_t = np.concatenate([ins_t, add_t])
        ins_pos = np.concatenate([ins_pos, add_pos])
        sub = np.concatenate([sub, add_sub])
    new_of = faces.copy()
    if len(ins_face):
        touched = np.unique(ins_face)
        verts, ring_len, ring_face = tw["verts"], tw["ring_len"], tw["ring_face"]
        cface = np.repeat(ring_face, ring_len)
        is_t = np.zeros(len(faces), dtype=bool)
        is_t[touched] = True
        cidx = np.flatnonzero(is_t[cface])
        pos = m.pos.view()
        # order: corner, then its insertions by decreasing t (door notch order by sub)
        keys_c = np.stack([cidx, np.zeros(len(cidx)), np.zeros(len(cidx))], 1)
        keys_i = np.stack([ins_corner, np.ones(len(ins_corner)), -ins_t * 1e6 + sub * 1e-3], 1)
        keys = np.concatenate([keys_c, keys_i])
        pts = np.concatenate([pos[verts[cidx]], ins_pos])
        oo = np.lexsort((keys[:, 2], keys[:, 1], keys[:, 0]))
        pts = pts[oo]
        cring = np.repeat(np.arange(len(ring_len)), ring_len)
        rings_sel = np.flatnonzero(is_t[ring_face])
        add = np.bincount(cring[ins_corner], minlength=len(ring_len))
        new_len = ring_len[rings_sel] + add[rings_sel]
        rpf = np.bincount(ring_face[rings_sel], minlength=len(faces))[touched]
        rebuilt = trusted_faces(m, pts, new_len, rpf)
        old = faces[touched]
        FACE = int(ShapeType.FACE)
        m.labels.copy_labels(FACE, old, rebuilt.indices)
        mids = m.material_ids(FACE)
        mids[rebuilt.indices] = mids[old]
        set_face_roots(m, rebuilt.indices, old)
        new_of[touched] = rebuilt.indices
    # assemble: kept faces (rebuilt where touched), then each wall's replacements
    sh = np.flatnonzero(shell_fast)
    remap = np.full(len(chosen), -1, dtype=np.int64)
    remap[sh] = np.arange(len(sh))
    kf, ko = new_of[kept], remap[owner[kept]]
    rw = np.flatnonzero(rep & keep_face)
    wall_pos = at[rw]
    rc, ro = csr_gather(rep_off, rep_flat, wall_pos)
    all_f = np.concatenate([kf, rc])
    all_o = np.concatenate([ko, remap[owner[rw]][ro]])
    order = np.argsort(all_o, kind="stable")
    all_f, all_o = all_f[order], all_o[order]
    # closed by construction (each wall's pieces tile it, every new corner is inserted
    # into the faces beside it); ``verify`` re-checks every edge
    s0 = m.add_shells(np.bincount(all_o, minlength=len(sh)), all_f, closed=None if verify else True)
    new = np.arange(s0, s0 + len(sh))
    SHELL = int(ShapeType.SHELL)
    m.labels.copy_labels(SHELL, chosen[sh], new)
    m.labels.add_batch(SHELL, range(s0, s0 + len(sh)), label)
    closed = shells_closed(m, new)
    if not closed.all():
        bad = int(chosen[sh][np.flatnonzero(~closed)[0]])
        raise GeometryError(
            f"{label.get('Operation', '?')}: Shell#{bad} rebuilt by the facade is not closed"
        )
    out.append(ShapeList.of_type_range(m, SHELL, s0, s0 + len(sh)))
    return ShapeList.concat(out, model=m)
