"""RoofConstruction: closed, fully labelled roof shells on footprint faces.

Every operated face gets **one closed roof Shell** made of new vertices, edges, wires
and faces: the roof surfaces, any vertical gable or wall faces, and a bottom copy of
the face (``Location=Bottom``). With ``overhang == 0`` the roof stands on exactly the
corner points of the face, so :func:`pgcad.ops.fuse.fuse_shells` of an extrusion and
its roof is one closed shell with additive volume.

How each kind is built (``s = tan(pitch)``; the straight skeleton is
``pgcad._core.skeleton_batch``, one call per kind for all footprints):

==============  ==========================================================================
``flat``        a slab of ``height`` (default 0.3): a flat top (``RoofPart=Flat``) and walls.
``skillion``    one plane descending towards ``direction`` (default: the outward normal of
                the longest outer edge, i.e. across the longest side; ``orientation=
                "along"``: along it) through the lowest corner, plus walls up to the plane.
``hipped``      skeleton with all weights 1, height ``s * t``.
``pyramidal``   triangles from every edge to an apex above the centroid, or else above the
                centroid of the footprint's kernel (L and T shapes), when the footprint is
                star-shaped about it and has no hole (height ``s * min`` apex-edge
                distance); otherwise the hipped roof (``RoofFallback=hipped``,
                ``RoofStatus=NotStarShaped``).
``gabled``      skeleton with weight 0 on gable ends (see :func:`gable_edges`).
``half-hipped`` the gabled roof up to half its height, then the hipped roof of the
                wavefront polygon at that height (a second skeleton call): the gable walls
                end at half height under a small hip.
``saltbox``     gabled, with weight 2 (a slope half as steep, so a longer slope) on edges
                facing ``direction`` (default: the outward normal of the longest side).
``mansard``     hipped skeleton, heights remapped piecewise linearly in ``t`` (``pitch``
                below ``0.3 t_max``, ``pitch / 2`` above), faces split along the break.
``gambrel``     the same two-pitch profile (break at ``0.5 t_max``) on the gabled skeleton.
``dome``        hipped skeleton with a quarter-circle profile in 8 bands (height ``t_max``
                by default: a hemisphere over a circle; the bands are the mitred inward
                offsets of the footprint).
``round``       the same quarter-circle profile on the gabled skeleton: a barrel vault
                along the ridge (for a rectangle, a half cylinder across the short side).
``onion``       single-ring footprints star-shaped about their centroid: copies of the ring
                scaled about it (a bulb up to 1.16 times wider, then a spire; 8 bands of
                trapezoids and a tip), height 1.9 radii of the circle of equal area;
                other footprints: an onion profile on the hipped skeleton.
==============  ==========================================================================

Profiles are piecewise linear in the skeleton time ``t``; every skeleton face is split
along the iso-lines of the breaks (faces whose ``t`` along the ring rises and falls more
than once are triangulated first), so every face stays planar. Banding, welding, the
validation and the edge classification are batch kernels of the Rust core
(``pgcad._core.band_split``, ``weld_clusters``, ``check_polyhedra``, ``ring_edges``,
``roof_edge_kinds``), one call per kind for all footprints.

Fallbacks (``RoofFallback=<kind used>``, ``RoofStatus=<reason>`` on the shell): a roof
whose skeleton fails (``RoofStatus=SkeletonFailed``) or whose result does not validate
(closed, positive volume; ``RoofStatus=Invalid``) is rebuilt as the next simpler kind:
half-hipped, gambrel, round, saltbox -> gabled -> hipped -> flat; mansard, dome, onion,
pyramidal -> hipped; skillion -> flat. A ``gabled``-family roof with
no gable end found is the hipped roof of its family (``RoofStatus=NoGableEnd``). A
footprint whose mitred overhang self-intersects gets no overhang
(``RoofStatus=OverhangDropped``). A skeleton computed after a tiny perturbation has
``RoofStatus=Perturbed`` (it is still the requested kind).

Labels of created shapes (besides ``Operation``):

* faces: ``Location`` = ``Roof`` (``RoofPart`` = ``Slope`` / ``Gable`` / ``Flat``),
  ``Side`` (``RoofPart=Wall``: vertical walls of skillion and flat roofs) or ``Bottom``;
  ``RingNumber`` / ``SideIndex`` of the footprint edge a face comes from (slopes, gables,
  walls).
* edges: ``Location`` = ``Bottom`` (on the footprint; with ``RingNumber``/``SideIndex``),
  ``Roof`` or ``Side``; ``RoofEdge`` = ``Eave`` (horizontal boundary edge of a slope),
  ``Rake`` (edges of gables, sloped slope-wall edges), ``Ridge`` (horizontal convex),
  ``Hip`` (sloped convex), ``Valley`` (concave), ``Break`` (a pitch change inside one
  skeleton face), ``Seam`` (coplanar splits, triangulation diagonals).
* vertices: ``Location`` = ``Bottom`` (footprint corners, with ``RingNumber``/
  ``SideIndex``) or ``Roof``; wires: ``Location`` like their face.
* shell: ``RoofKind`` (the requested kind), ``RoofFallback``/``RoofStatus`` when used.

Labels of the operated face are copied onto the roof shell and all its faces first.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import offsets_from_lengths
from pgcad.geometry import (
    cross,
    face_corners,
    normalize,
    polygon_geometry,
    ring_next,
)
from pgcad.ops.base import Operation, _Repeat
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["KINDS", "Roof", "RoofConstruction", "build_roofs", "gable_edges", "skeleton_available"]

#: The supported roof kinds (OSM ``roof:shape`` values).
KINDS: tuple[str, ...] = (
    "flat",
    "skillion",
    "gabled",
    "half-hipped",
    "hipped",
    "pyramidal",
    "gambrel",
    "mansard",
    "dome",
    "onion",
    "round",
    "saltbox",
)
_ALIASES = {
    "half_hipped": "half-hipped",
    "halfhipped": "half-hipped",
    "gable": "gabled",
    "hip": "hipped",
    "pyramid": "pyramidal",
    "shed": "skillion",
    "lean_to": "skillion",
}
_DEFAULT_PITCH = {"skillion": 15.0, "mansard": 70.0, "gambrel": 60.0}
_FLAT_HEIGHT = 0.3
#: The kind tried next when a roof fails (skeleton failure or invalid result).
_NEXT: dict[str, str | None] = {
    "half-hipped": "gabled",
    "gambrel": "gabled",
    "round": "gabled",
    "saltbox": "gabled",
    "gabled": "hipped",
    "mansard": "hipped",
    "dome": "hipped",
    "onion": "hipped",
    "onion~": "hipped",
    "pyramidal": "hipped",
    "hipped": "flat",
    "skillion": "flat",
    "flat": None,
}
_GABLE_FAMILY = {"gabled", "half-hipped", "saltbox", "gambrel", "round"}
#: The hipped member of each gabled kind (used when a footprint has no gable end).
_NO_GABLE = {
    "gabled": "hipped",
    "saltbox": "hipped",
    "half-hipped": "hipped",
    "gambrel": "mansard",
    "round": "dome",
}

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
B = NDArray[np.bool_]

# Face part codes.
P_BOTTOM, P_SLOPE, P_GABLE, P_FLAT, P_WALL = 0, 1, 2, 3, 4
_PART_NAMES = np.array(["Bottom", "Slope", "Gable", "Flat", "Wall"], dtype=object)


@dataclass(frozen=True)
class Roof:
    """Parameters of one roof (the value of a :class:`RoofConstruction`).

    Parameters
    ----------
    kind : str
        One of :data:`KINDS` (OSM ``roof:shape``).
    pitch : float, optional
        Slope in degrees (0 < pitch < 90; default 30, skillion 15, mansard 70 and gambrel
        60 for the lower part). Ignored by ``flat``, ``dome``, ``round``, ``onion``.
    height : float, optional
        Height of the highest roof point above the face (overrides ``pitch``); the slab
        thickness of a ``flat`` roof (default 0.3).
    overhang : float
        Horizontal offset of the eaves beyond the face's boundary (mitred).
    direction : float, optional
        OSM ``roof:direction``: compass degrees (0 north = +y, 90 east = +x) that the
        slope faces. Skillion: the downhill direction; saltbox: the long slope's;
        gabled-family quadrilaterals: slopes face it (the ridge runs across it).
    orientation : {"along", "across"}, optional
        OSM ``roof:orientation``: the ridge along (default) or across the longest side of
        a quadrilateral; skillion: the slope across (default) or along the longest side.

    Examples
    --------
    >>> Roof("gabled", pitch=40).pitch_or_default()
    40.0
    >>> Roof("half_hipped").kind
    'half-hipped'
    """

    kind: str = "gabled"
    pitch: float | None = None
    height: float | None = None
    overhang: float = 0.0
    direction: float | None = None
    orientation: str | None = None

    def __post_init__(self) -> None:
        k = str(self.kind).strip().lower()
        k = _ALIASES.get(k, k)
        if k not in KINDS:
            raise ValueError(f"unknown roof kind {self.kind!r}; expected one of {KINDS}")
        object.__setattr__(self, "kind", k)
        if self.pitch is not None and not (0.0 < float(self.pitch) < 90.0):
            raise ValueError(f"roof pitch must be in (0, 90) degrees, not {self.pitch}")
        if self.height is not None and not (
            float(self.height) > 0.0 and math.isfinite(self.height)
        ):
            raise ValueError(f"roof height must be positive, not {self.height}")
        if not (float(self.overhang) >= 0.0 and math.isfinite(self.overhang)):
            raise ValueError(f"roof overhang must be >= 0, not {self.overhang}")
        if self.orientation not in (None, "along", "across"):
            raise ValueError(f"roof orientation is 'along' or 'across', not {self.orientation!r}")

    def pitch_or_default(self) -> float:
        """The pitch in degrees (the kind's default when not given)."""
        return float(self.pitch) if self.pitch is not None else _DEFAULT_PITCH.get(self.kind, 30.0)


def _as_roof(v: Any) -> Roof:
    if isinstance(v, Roof):
        return v
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return Roof("flat")  # OSM: no roof:shape means flat
    if isinstance(v, str):
        return Roof(v)
    if isinstance(v, dict):
        return Roof(**v)
    raise TypeError(f"a roof value is a Roof, a kind string or a dict, not {type(v).__name__}")


class RoofConstruction(Operation):
    """Build one closed roof shell on each operated face.

    The value is a :class:`Roof`, a kind string (``"hipped"``), a per-face callable
    returning either, or an ``F`` expression giving kind strings per face (e.g.
    ``F.label("roof:shape")``; missing values mean ``flat``, as in OSM). ``apply()``
    returns the ignored shapes, the operated faces (unchanged) and one new
    :class:`~pgcad.Shell` per face. See the module
    documentation (:mod:`pgcad.ops.roof`) for how each kind is built, the fallbacks and
    the labels.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, Vertex, Wire, ShapeType
    >>> f = Face(Wire([Vertex(0, 0), Vertex(8, 0), Vertex(8, 4), Vertex(0, 4)], closed=True))
    >>> out = RoofConstruction("Roof1", [f]).set_value(Roof("gabled", pitch=45)).apply()
    >>> roof = out.of_type(ShapeType.SHELL).first
    >>> roof.is_closed, round(roof.volume, 6), roof.labels[-1]["RoofKind"]
    (True, 32.0, 'gabled')
    >>> parts = roof.faces.label_values("RoofPart")
    >>> sorted(str(p) for p in parts)
    ['Gable', 'Gable', 'None', 'Slope', 'Slope']
    >>> sorted(set(roof.edges.label_values("RoofEdge")) - {None})
    ['Eave', 'Rake', 'Ridge']
    """

    acts_on = (ShapeType.FACE,)
    default_value = Roof("gabled")

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        if isinstance(values, _Repeat):
            roofs = [_as_roof(values.value)] * len(selected)
        elif isinstance(values, np.ndarray) and values.dtype != object:
            raise TypeError("RoofConstruction values are Roof objects or kind strings, not numbers")
        else:
            roofs = [_as_roof(v) for v in values]
        return build_roofs(selected, roofs, self.label(), inherit=self.inherit_labels)


# --------------------------------------------------------------------------------------
# Footprints in local 2D frames
# --------------------------------------------------------------------------------------


@dataclass
class _Footprints:
    """Footprints of k faces in local frames (u, v along the face, h along its normal)."""

    uv: F64  # (c, 2) corner coordinates
    L: I64  # (r,) ring lengths
    ring_face: I64  # (r,) face (0..k) of each ring
    ring_no: I64  # (r,) 0 outer, j-th hole
    src: I64  # (c,) global corner index (into the operation's corner arrays)
    k: int
    pitch: F64  # (k,) degrees
    height: F64  # (k,) nan when not given
    dirv: F64  # (k, 2) unit direction vector in the frame, nan when not given
    orient: NDArray[np.int8]  # (k,) 0 default, 1 along, 2 across
    kind: str
    cring: I64 = field(init=False)
    cface: I64 = field(init=False)
    nxt: I64 = field(init=False)
    prv: I64 = field(init=False)
    ring_start: I64 = field(init=False)
    j: I64 = field(init=False)

    def __post_init__(self) -> None:
        R = len(self.L)
        self.ring_start = offsets_from_lengths(self.L)[:-1]
        self.cring = np.repeat(np.arange(R), self.L)
        self.cface = self.ring_face[self.cring]
        self.nxt = ring_next(self.L)
        self.prv = np.empty_like(self.nxt)
        self.prv[self.nxt] = np.arange(len(self.nxt))
        self.j = np.arange(len(self.uv)) - self.ring_start[self.cring]

    def subset(self, faces: I64, kind: str | None = None) -> _Footprints:
        """The footprints of faces ``faces`` (positions 0..k), renumbered."""
        fmask = np.zeros(self.k, dtype=bool)
        fmask[faces] = True
        rmask = fmask[self.ring_face]
        cmask = rmask[self.cring]
        newf = np.full(self.k, -1, dtype=np.int64)
        newf[faces] = np.arange(len(faces))
        # keep the order of ``faces``: faces are sorted positions
        return _Footprints(
            self.uv[cmask],
            self.L[rmask],
            newf[self.ring_face[rmask]],
            self.ring_no[rmask],
            self.src[cmask],
            len(faces),
            self.pitch[faces],
            self.height[faces],
            self.dirv[faces],
            self.orient[faces],
            kind or self.kind,
        )

    @property
    def rings_per_face(self) -> I64:
        return np.bincount(self.ring_face, minlength=self.k).astype(np.int64)


# --------------------------------------------------------------------------------------
# Soup: a per-kind polyhedral description of the roofs, before building topology
# --------------------------------------------------------------------------------------


@dataclass
class _Soup:
    """Roof polyhedra of one batch: points, faces (rings of point ids), per-face data."""

    pts: F64  # (p, 3) local u, v, h
    pt_roof: I64  # (p,) roof (footprint position in the batch)
    pt_corner: I64  # (p,) footprint corner (batch-local) of boundary points, -1 otherwise
    corners: I64  # flat ring corners (point ids)
    ring_len: I64  # (r,)
    face_rings: I64  # (f,) rings per face
    face_roof: I64  # (f,)
    face_part: I64  # (f,) part codes
    face_corner: I64  # (f,) footprint corner of the edge a face comes from, -1 none
    face_src: I64  # (f,) id of the source face (pieces of one skeleton face share it)


def _bottom_faces(fp: _Footprints, base_pt: int) -> tuple[I64, I64, I64]:
    """Reversed footprint rings: ``(corners, ring_len, face_rings)`` with point ids
    ``base_pt + corner``."""
    c = np.arange(len(fp.uv))
    rev = fp.ring_start[fp.cring] + (fp.L[fp.cring] - fp.j) % fp.L[fp.cring]
    # rings ordered by face, as the footprint's rings already are
    return base_pt + rev[c], fp.L.copy(), fp.rings_per_face


def _concat_soups(soups: list[_Soup]) -> _Soup:
    if len(soups) == 1:
        return soups[0]
    offp = 0
    parts: dict[str, list[Any]] = {k: [] for k in _Soup.__dataclass_fields__}
    for s in soups:
        parts["pts"].append(s.pts)
        parts["pt_roof"].append(s.pt_roof)
        parts["pt_corner"].append(s.pt_corner)
        parts["corners"].append(s.corners + offp)
        for k in ("ring_len", "face_rings", "face_roof", "face_part", "face_corner"):
            parts[k].append(getattr(s, k))
        parts["face_src"].append(s.face_src)  # only compared within one roof
        offp += len(s.pts)
    return _Soup(**{k: np.concatenate(v) for k, v in parts.items()})


def _newell(pts: F64, corners: I64, ring_len: I64) -> tuple[F64, I64]:
    """Vector area of each ring ``(r, 3)`` (fan from its first corner) and the ring of
    each corner ``(c,)``."""
    R = len(ring_len)
    cring = np.repeat(np.arange(R), ring_len)
    p = pts[corners]
    anchor = p[offsets_from_lengths(ring_len)[:-1]][cring]
    a = p - anchor
    b = a[ring_next(ring_len)]
    cr = cross(a, b)
    va = np.stack([np.bincount(cring, cr[:, i], R) for i in range(3)], 1) / 2.0
    return va, cring


def _check(s: _Soup, k: int) -> tuple[F64, B, F64]:
    """One pass of the Rust core over the roofs of a soup (``_core.check_polyhedra``):
    per ring the largest distance of a corner from its plane ``(r,)``, per roof whether
    it is closed (every directed edge once, its reverse once) ``(k,)`` and its volume
    ``(k,)``."""
    from pgcad import _core

    if len(s.corners) == 0:
        return np.zeros(0), np.ones(k, dtype=bool), np.zeros(k)
    dev, closed, vol = _core.check_polyhedra(
        np.ascontiguousarray(s.pts, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(s.corners, dtype=np.int64),
        offsets_from_lengths(s.ring_len).astype(np.int64),
        offsets_from_lengths(s.face_rings).astype(np.int64),
        np.ascontiguousarray(s.face_roof, dtype=np.int64),
        k,
    )
    return dev, closed, vol


def _validate(s: _Soup, k: int, scale: F64, check: tuple[F64, B, F64] | None = None) -> B:
    """Per roof ``(k,)``: closed (every directed edge once, its reverse once) and positive
    volume. (Planarity is ensured by :func:`_planar`, which runs before; ``check`` is its
    :func:`_check` of this soup, if it made one.)"""
    if len(s.corners) == 0:
        return np.ones(k, dtype=bool)
    _dev, closed, vol = _check(s, k) if check is None else check
    return closed & (vol > 1e-9 * np.maximum(scale, 1e-9) ** 3)


# --------------------------------------------------------------------------------------
# Plane roofs: flat and skillion
# --------------------------------------------------------------------------------------


def _prism_soup(fp: _Footprints, h: F64, top_part: int) -> _Soup:
    """A footprint under a plane: top (lifted rings), walls where the height is > 0,
    bottom. ``h`` is the height per corner ``(c,)``."""
    C = len(fp.uv)
    scale = _scales(fp)
    zero = h <= 1e-9 * np.maximum(scale[fp.cface], 1.0)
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
    bc, bl, bfr = _bottom_faces(fp, 0)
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
    return _Soup(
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


def _scales(fp: _Footprints) -> F64:
    """A size per footprint ``(k,)`` (max |coordinate| in the local frame)."""
    m = np.abs(fp.uv).max(axis=1) if len(fp.uv) else np.zeros(0)
    out = np.zeros(fp.k)
    np.maximum.at(out, fp.cface, m)
    return out


def _longest_outer_edge(fp: _Footprints) -> tuple[I64, F64]:
    """Per footprint: the corner starting the longest outer-ring edge and its unit vector."""
    e = fp.uv[fp.nxt] - fp.uv
    ln = np.hypot(e[:, 0], e[:, 1])
    ln = np.where(fp.ring_no[fp.cring] == 0, ln, -1.0)
    order = np.lexsort((-ln, fp.cface))
    first = np.searchsorted(fp.cface[order], np.arange(fp.k))
    c = order[first]
    return c, e[c] / np.maximum(ln[c], 1e-300)[:, None]


def _skillion_soup(fp: _Footprints) -> _Soup:
    _, ev = _longest_outer_edge(fp)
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
    return _prism_soup(fp, run * hh[fp.cface], P_SLOPE)


def _flat_soup(fp: _Footprints) -> _Soup:
    h = np.where(np.isfinite(fp.height), fp.height, _FLAT_HEIGHT)
    return _prism_soup(fp, h[fp.cface].astype(float), P_FLAT)


# --------------------------------------------------------------------------------------
# Pyramids
# --------------------------------------------------------------------------------------


def _star_center(fp: _Footprints, kernel: bool = True) -> tuple[F64, F64, B]:
    """Per footprint: a center ``(k, 2)`` (the centroid, else the center of the largest
    inscribed circle), its smallest distance to the edge lines ``(k,)`` and whether the
    footprint is one ring, star-shaped about that center."""
    a = fp.uv
    b = fp.uv[fp.nxt]
    cr = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    area = np.bincount(fp.cface, cr, fp.k) / 2.0
    den = 6.0 * np.where(area != 0, area, 1)
    c = np.column_stack(
        [
            np.bincount(fp.cface, (a[:, 0] + b[:, 0]) * cr, fp.k) / den,
            np.bincount(fp.cface, (a[:, 1] + b[:, 1]) * cr, fp.k) / den,
        ]
    )
    e = b - a
    ln = np.hypot(e[:, 0], e[:, 1])
    scale = _scales(fp)
    one = fp.rings_per_face == 1

    def test(center: F64) -> tuple[F64, B]:
        rel = center[fp.cface] - a
        dist = (e[:, 0] * rel[:, 1] - e[:, 1] * rel[:, 0]) / np.maximum(ln, 1e-300)
        good_c = (dist > 1e-6 * np.maximum(scale[fp.cface], 1.0)) | (ln <= 1e-12)
        ok = one & (np.bincount(fp.cface, ~good_c, fp.k) == 0)
        dmin = np.full(fp.k, np.inf)
        np.minimum.at(dmin, fp.cface, np.where(ln > 1e-12, np.nan_to_num(dist, nan=-1.0), np.inf))
        return dmin, ok

    dmin, ok = test(c)
    retry = np.flatnonzero(one & ~ok) if kernel else np.zeros(0, np.int64)
    if len(retry):  # the centroid of the kernel (the points that see the whole footprint)
        c2 = c.copy()
        c2[retry] = _kernel_centers(fp, retry)
        d2, ok2 = test(c2)
        use = ok2 & ~ok
        c[use], dmin[use], ok = c2[use], d2[use], ok | ok2
    return c, dmin, ok


def _kernel_centers(fp: _Footprints, faces: I64) -> F64:
    """Centroids ``(len(faces), 2)`` of the kernels of single-ring footprints (the
    polygon clipped by the inner half-plane of every edge at a reflex corner; nan where
    the kernel is empty). A Python loop over the footprints (shapely per polygon)."""
    import shapely

    out = np.full((len(faces), 2), np.nan)
    starts = fp.ring_start
    ring_of = np.full(fp.k, -1, dtype=np.int64)
    ring_of[fp.ring_face[::-1]] = np.arange(len(fp.L))[::-1]
    for n, f in enumerate(faces.tolist()):
        r = ring_of[f]
        ring = fp.uv[starts[r] : starts[r] + fp.L[r]]
        poly = shapely.Polygon(ring)
        e = np.roll(ring, -1, axis=0) - ring
        turn = np.roll(e, 1, axis=0)[:, 0] * e[:, 1] - np.roll(e, 1, axis=0)[:, 1] * e[:, 0]
        reflex = np.flatnonzero(turn < 0)
        size = float(np.ptp(ring, axis=0).max()) * 4.0 + 1.0
        ker = poly
        for j in np.unique(np.concatenate([reflex, (reflex - 1) % len(ring)])).tolist():
            p0, d = ring[j], e[j] / max(float(np.hypot(*e[j])), 1e-300)
            nrm = np.array([-d[1], d[0]])  # inward (left) normal
            half = shapely.Polygon(
                [
                    p0 - d * size,
                    p0 + d * size,
                    p0 + d * size + nrm * size,
                    p0 - d * size + nrm * size,
                ]
            )
            ker = shapely.intersection(ker, half)
            if ker.is_empty:
                break
        if not ker.is_empty and ker.area > 0:
            out[n] = np.asarray(ker.centroid.coords[0])
    return out


#: Onion profile (radius factor, height / radius) from the footprint to the tip.
_ONION_R = np.array([1.0, 1.1, 1.16, 1.12, 0.98, 0.72, 0.42, 0.2, 0.08, 0.0])
_ONION_Z = np.array([0.0, 0.14, 0.32, 0.52, 0.72, 0.92, 1.1, 1.28, 1.5, 1.9])


def _onion_soup(fp: _Footprints) -> tuple[_Soup | None, B]:
    """Onion domes over star-shaped single-ring footprints: copies of the ring scaled
    about the centroid (bulging beyond the footprint) stacked to a tip; every band face is
    a trapezoid (two parallel sides), so planar. Returns ``(soup, ok)`` like pyramids."""
    cen, _dmin, ok = _star_center(fp, kernel=False)  # a bulb about the centroid only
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
    bc, bl, bfr = _bottom_faces(sub, 0)
    nq = C * (nr - 1)
    side = np.concatenate([np.tile(a, nr - 1), a])
    soup = _Soup(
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


def _pyramid_soup(fp: _Footprints) -> tuple[_Soup | None, B]:
    """Pyramids over star-shaped single-ring footprints; returns ``(soup, ok)`` where
    ``ok (k,)`` marks the footprints built (the soup holds only those, renumbered)."""
    apex, dmin, ok = _star_center(fp)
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
    bc, bl, bfr = _bottom_faces(sub, 0)
    tri = np.stack([np.arange(C), sub.nxt, C + sub.cface], 1)
    keep = ln > 1e-12
    tri = tri[keep]
    nt = len(tri)
    soup = _Soup(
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


# --------------------------------------------------------------------------------------
# Gable ends
# --------------------------------------------------------------------------------------


def gable_edges(
    uv: F64,
    ring_lengths: I64,
    rings_per_face: I64,
    orientation: NDArray[np.int8] | None = None,
    direction: F64 | None = None,
) -> B:
    """Which footprint edges are gable ends (weight 0 in the gabled skeleton).

    The rule works on *runs* (maximal chains of edges within 1.1 degrees of collinear):
    a run is a gable end when both its ends are convex corners, its neighbour runs are
    within 20 degrees of perpendicular to it and at least as long as it (the end of a
    wing that is longer than wide). Where two candidate runs are adjacent, only a run
    strictly shorter than its candidate neighbours stays. Convex single-ring
    quadrilaterals use ``orientation`` instead: the ridge along (default) or across the
    longer pair of opposite sides, or, with ``direction``, the gables on the pair most
    parallel to it. Rectangles get their short sides; L, T, U and ``+`` shapes a gable
    at every wing tip; rings without wing ends (courtyard rings, near-circles) none.

    Parameters
    ----------
    uv : (c, 2) float64
        Ring corners (outer rings counter-clockwise, holes clockwise).
    ring_lengths : (r,) int64
    rings_per_face : (k,) int64
    orientation : (k,) int8, optional
        0 default, 1 along, 2 across.
    direction : (k, 2) float64, optional
        Unit vectors (nan rows: not given).

    Returns
    -------
    (c,) bool
        ``True`` for edges (corner ``i`` to the next corner) that are gable ends.

    Examples
    --------
    >>> from pgcad.testing import lshape
    >>> gable_edges(lshape(), np.array([6]), np.array([1])).nonzero()[0].tolist()
    [1, 4]
    >>> sq = np.array([[0, 0], [4, 0], [4, 10], [0, 10]], float)
    >>> gable_edges(sq, np.array([4]), np.array([1])).nonzero()[0].tolist()
    [0, 2]
    """
    L = np.asarray(ring_lengths, dtype=np.int64)
    rpf = np.asarray(rings_per_face, dtype=np.int64)
    C, R, k = len(uv), len(L), len(rpf)
    ring_face = np.repeat(np.arange(k), rpf)
    ring_start = offsets_from_lengths(L)[:-1]
    cring = np.repeat(np.arange(R), L)
    nxt = ring_next(L)
    prv = np.empty_like(nxt)
    prv[nxt] = np.arange(C)
    e = uv[nxt] - uv
    ln = np.hypot(e[:, 0], e[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        du = e / ln[:, None]
    du = np.nan_to_num(du)
    ep = du[prv]
    sin_c = ep[:, 0] * du[:, 1] - ep[:, 1] * du[:, 0]  # turn at corner c (into edge c)
    cos_c = np.einsum("ij,ij->i", ep, du)
    brk = (np.abs(sin_c) > 0.02) | (cos_c < 0)
    brk &= ln > 0
    # runs: ids from cumsum, edges before a ring's first break join the ring's last run
    rid = np.cumsum(brk) - 1
    pos_in_ring = np.arange(C) - ring_start[cring]
    first_brk = np.full(R, -1, dtype=np.int64)
    bi = np.flatnonzero(brk)[::-1]
    first_brk[cring[bi]] = pos_in_ring[bi]
    if (first_brk < 0).any():  # a ring without a corner: no gable at all in it
        first_brk = np.where(first_brk < 0, 0, first_brk)
    ring_end = ring_start + L - 1
    pre = pos_in_ring < first_brk[cring]
    rid = np.where(pre, rid[ring_end[cring]], rid)
    rid = np.maximum(rid, 0)
    nrun = int(rid.max()) + 1 if C else 0
    # per run: first edge (the break edge), last edge (whose next is a break)
    fe = np.flatnonzero(brk)
    run_first = np.full(nrun, -1, dtype=np.int64)
    run_first[rid[fe]] = fe
    le = np.flatnonzero(brk[nxt])
    run_last = np.full(nrun, -1, dtype=np.int64)
    run_last[rid[le]] = le
    valid = (run_first >= 0) & (run_last >= 0)
    run_first = np.where(valid, run_first, 0)
    run_last = np.where(valid, run_last, 0)
    start = uv[run_first]
    end = uv[nxt[run_last]]
    chord = end - start
    clen = np.hypot(chord[:, 0], chord[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        cu = np.nan_to_num(chord / clen[:, None])
    prev_run = rid[prv[run_first]]
    next_run = rid[nxt[run_last]]
    turn_s = cu[prev_run, 0] * cu[:, 1] - cu[prev_run, 1] * cu[:, 0]
    turn_e = cu[:, 0] * cu[next_run, 1] - cu[:, 1] * cu[next_run, 0]
    cos_p = np.abs(np.einsum("ij,ij->i", cu, cu[prev_run]))
    cos_n = np.abs(np.einsum("ij,ij->i", cu, cu[next_run]))
    nb_min = np.minimum(clen[prev_run], clen[next_run])
    cand = valid & (turn_s > 0.5) & (turn_e > 0.5) & (cos_p < 0.34) & (cos_n < 0.34)
    cand &= clen <= nb_min * (1 + 1e-9)
    cand &= prev_run != next_run
    # adjacent candidates: keep only strictly shorter ones
    tol = 1 - 1e-9
    cp, cn = cand[prev_run], cand[next_run]
    keep_p = ~cp | (clen < clen[prev_run] * tol)
    keep_n = ~cn | (clen < clen[next_run] * tol)
    cand &= keep_p & keep_n
    # convex quadrilaterals (one ring, four runs): orientation rule
    run_ring = cring[run_first]
    ring_face[run_ring]
    runs_per_ring = np.bincount(run_ring[valid], minlength=R)
    convex_run = turn_s > 0.5
    quad_ring = (runs_per_ring == 4) & (rpf[ring_face] == 1)
    quad_ring &= np.bincount(run_ring[valid & convex_run], minlength=R) == 4
    if quad_ring.any():
        qr = np.flatnonzero(quad_ring)
        # the 4 runs of each quad ring in ring order: sort runs by (ring, first edge)
        qsel = np.flatnonzero(valid & quad_ring[run_ring])
        qruns = qsel[np.lexsort((pos_in_ring[run_first[qsel]], run_ring[qsel]))].reshape(-1, 4)
        lens = clen[qruns]
        pair0 = lens[:, 0] + lens[:, 2]
        pair1 = lens[:, 1] + lens[:, 3]
        f = ring_face[qr]
        ori = np.zeros(len(qr), np.int8) if orientation is None else np.asarray(orientation)[f]
        gable0 = np.where(ori == 2, pair0 >= pair1, pair0 <= pair1)  # gables on runs 0, 2
        if direction is not None:
            dv = np.asarray(direction, dtype=float)[f]
            has = np.isfinite(dv[:, 0])
            c0 = np.abs(np.einsum("ij,ij->i", cu[qruns[:, 0]], np.nan_to_num(dv)))
            c1 = np.abs(np.einsum("ij,ij->i", cu[qruns[:, 1]], np.nan_to_num(dv)))
            gable0 = np.where(has, c0 >= c1, gable0)
        cand[qruns.reshape(-1)] = False
        sel = np.where(gable0[:, None], qruns[:, [0, 2]], qruns[:, [1, 3]])
        cand[sel.reshape(-1)] = True
    return cand[rid] & (ln > 0)


# --------------------------------------------------------------------------------------
# Skeleton roofs
# --------------------------------------------------------------------------------------


def _skeleton_fn() -> Callable[..., Any]:
    from pgcad import _core

    fn = getattr(_core, "skeleton_batch", None)
    if fn is None:
        raise RuntimeError("pgcad._core.skeleton_batch is not available (rebuild the extension)")
    return fn  # type: ignore[no-any-return]


def skeleton_available() -> bool:
    """Whether the Rust straight skeleton is in this build of ``pgcad._core``."""
    from pgcad import _core

    return hasattr(_core, "skeleton_batch")


@dataclass
class _Skel:
    nodes: F64  # (n, 3) x, y, t
    node_off: I64  # (k+1,)
    face_off: I64  # (c+1,)
    face_nodes: I64  # global node ids
    status: NDArray[np.uint8]  # (k,)


def _run_skeleton(uv: F64, L: I64, rpf: I64, w: F64) -> _Skel:
    fn = _skeleton_fn()
    out = fn(
        np.ascontiguousarray(uv, dtype=np.float64).reshape(-1),
        offsets_from_lengths(L).astype(np.int64),
        offsets_from_lengths(rpf).astype(np.int64),
        np.ascontiguousarray(w, dtype=np.float64),
    )
    nodes, node_off, face_off, face_nodes, status = out
    nodes = np.asarray(nodes, dtype=np.float64).reshape(-1, 3)
    node_off = np.asarray(node_off, dtype=np.int64)
    face_off = np.asarray(face_off, dtype=np.int64)
    fl = np.diff(face_off)
    npoly = len(node_off) - 1
    # corner -> polygon
    corner_poly = np.repeat(np.repeat(np.arange(npoly), rpf), L)
    face_nodes = np.asarray(face_nodes, dtype=np.int64) + np.repeat(node_off[:-1][corner_poly], fl)
    return _Skel(nodes, node_off, face_off, face_nodes, np.asarray(status, dtype=np.uint8))


def _profile(fp: _Footprints, tmax: F64) -> tuple[F64, F64]:
    """Breakpoints ``T (k, K)`` in skeleton time and heights ``H (k, K)`` of the kind."""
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


def _weights(fp: _Footprints) -> tuple[F64, B]:
    """Edge weights of the kind and, per footprint, whether a gable end was found."""
    C = len(fp.uv)
    w = np.ones(C)
    if fp.kind not in _GABLE_FAMILY:
        return w, np.ones(fp.k, dtype=bool)
    g = gable_edges(fp.uv, fp.L, fp.rings_per_face, fp.orient, fp.dirv)
    w[g] = 0.0
    found = np.bincount(fp.cface, g, fp.k) > 0
    if fp.kind == "saltbox":
        e = fp.uv[fp.nxt] - fp.uv
        ln = np.hypot(e[:, 0], e[:, 1])
        outward = np.column_stack([e[:, 1], -e[:, 0]]) / np.maximum(ln, 1e-300)[:, None]
        _, ev = _longest_outer_edge(fp)
        d = np.column_stack([ev[:, 1], -ev[:, 0]])
        d = np.where(np.isfinite(fp.dirv[:, :1]), fp.dirv, d)
        facing = np.einsum("ij,ij->i", outward, d[fp.cface]) > 0.5
        w[facing & ~g] = 2.0
    return w, found


def _skeleton_soup(
    fp: _Footprints, weights: tuple[F64, B] | None = None
) -> tuple[_Soup, NDArray[np.uint8], B, B]:
    """Roofs of a skeleton kind; returns ``(soup, skeleton status (k,), gable found (k,),
    broken (k,))`` (broken: the half-hip's upper part could not be built)."""
    w, found = _weights(fp) if weights is None else weights
    sk = _run_skeleton(fp.uv, fp.L, fp.rings_per_face, w)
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
    pt_corner = np.where(is_corner, corner_start[node_roof] + local, -1)
    fl = np.diff(sk.face_off)
    fmask = fl >= 3
    face_corner = np.flatnonzero(fmask)
    corners = sk.face_nodes[np.repeat(fmask, fl)]
    ring_len = fl[fmask]
    part = np.where(w[face_corner] == 0.0, P_GABLE, P_SLOPE)
    T, H = _profile(fp, tmax)
    pts = nodes.copy()  # x, y, t
    face_roof = fp.cface[face_corner]
    face_src = np.arange(len(face_corner))
    broken = np.zeros(k, dtype=bool)
    if fp.kind == "half-hipped":
        (
            pts,
            pt_roof,
            pt_corner,
            corners,
            ring_len,
            face_roof,
            part,
            face_corner,
            face_src,
            hfail,
        ) = _half_hip(
            fp,
            pts,
            node_roof,
            pt_corner,
            corners,
            ring_len,
            face_roof,
            part,
            face_corner,
            face_src,
            tmax,
        )
        broken = hfail
        node_roof = pt_roof
    elif T.shape[1] > 2:
        T = _avoid_nodes(T, pts[:, 2], node_roof)
        pts, node_roof, pt_corner, corners, ring_len, face_roof, part, face_corner, face_src = (
            _split_bands(
                pts,
                node_roof,
                pt_corner,
                corners,
                ring_len,
                face_roof,
                part,
                face_corner,
                face_src,
                T,
            )
        )
    if fp.kind != "half-hipped":
        pts[:, 2] = _interp_rows(pts[:, 2], node_roof, T, H)
    bc, bl, bfr = _bottom_faces(fp, 0)
    # bottom corners are the corner nodes: node id of corner c
    corner_node = np.empty(C, dtype=np.int64)
    cn = np.flatnonzero(pt_corner >= 0)
    corner_node[pt_corner[cn]] = cn
    bc = corner_node[bc]
    nf = len(ring_len)
    soup = _Soup(
        pts,
        node_roof,
        pt_corner,
        np.concatenate([bc, corners]),
        np.concatenate([bl, ring_len]),
        np.concatenate([bfr, np.ones(nf, np.int64)]),
        np.concatenate([np.arange(k), face_roof]),
        np.concatenate([np.full(k, P_BOTTOM), part]),
        np.concatenate([np.full(k, -1), face_corner]),
        np.concatenate([-1 - np.arange(k), face_src]),
    )
    return soup, sk.status, found, broken


def _interp_rows(t: F64, row: I64, T: F64, H: F64) -> F64:
    """Piecewise linear ``H(t)`` with per-row breakpoints ``T (k, K)`` (one pass of the
    Rust core, ``_core.piecewise_linear``)."""
    from pgcad import _core

    K = T.shape[1]
    return np.asarray(
        _core.piecewise_linear(
            np.ascontiguousarray(t, dtype=np.float64),
            np.ascontiguousarray(row, dtype=np.int64),
            np.ascontiguousarray(T, dtype=np.float64).reshape(-1),
            np.ascontiguousarray(H, dtype=np.float64).reshape(-1),
            K,
        )
    )


def _unimodal_faces(t: F64, corners: I64, ring_len: I64) -> B:
    """Whether ``t`` along each ring rises then falls once (cyclically, plateaus ignored):
    then every level line cuts the (simple, planar) face in one segment, so a
    Sutherland-Hodgman split at any level gives one piece per side."""
    R = len(ring_len)
    nx = ring_next(ring_len)
    tc = t[corners]
    scale = np.maximum(np.abs(tc), 1.0)
    dt = tc[nx] - tc
    sg = np.where(dt > 1e-12 * scale, 1, np.where(dt < -1e-12 * scale, -1, 0))
    cring = np.repeat(np.arange(R), ring_len)
    nz = sg != 0
    s2, r2 = sg[nz], cring[nz]
    l2 = np.bincount(r2, minlength=R).astype(np.int64)
    if len(s2) == 0:
        return np.ones(R, dtype=bool)
    changes = np.bincount(r2, s2 != s2[ring_next(l2)], R)
    return changes <= 2


def _triangulate(pts: F64, corners: I64, ring_len: I64) -> tuple[I64, I64]:
    """Triangles of planar faces: ``(tri (t, 3) point ids, tri_face (t,))``."""
    from pgcad import _core

    va, cring = _newell(pts, corners, ring_len)
    ax = np.argmax(np.abs(va), axis=1)
    keep = [np.array([1, 2]), np.array([2, 0]), np.array([0, 1])]
    p = pts[corners]
    uv = np.empty((len(corners), 2))
    for a in range(3):
        m = ax[cring] == a
        uv[m] = p[m][:, keep[a]]
    flip = va[np.arange(len(ring_len)), ax] < 0
    uv[flip[cring], 0] *= -1.0
    off = offsets_from_lengths(ring_len)
    tris, toff = _core.triangulate_batch(
        np.ascontiguousarray(uv.reshape(-1)),
        off.astype(np.int64),
        np.arange(len(ring_len) + 1, dtype=np.int64),
    )
    tri3 = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    toff64: I64 = np.asarray(toff, dtype=np.int64)
    tface = np.repeat(np.arange(len(ring_len)), toff64[1:] - toff64[:-1])
    # keep the faces' orientation
    q = uv[tri3]
    ar = (q[:, 1, 0] - q[:, 0, 0]) * (q[:, 2, 1] - q[:, 0, 1]) - (q[:, 1, 1] - q[:, 0, 1]) * (
        q[:, 2, 0] - q[:, 0, 0]
    )
    tri3 = np.where((ar < 0)[:, None], tri3[:, [0, 2, 1]], tri3)
    return corners[tri3], tface


def _avoid_nodes(T: F64, t: F64, row: I64) -> F64:
    """Move the interior levels ``T[:, 1:-1]`` that pass within ``1e-4`` of the span from a
    node's time by twice that (levels through, or just beside, skeleton nodes would make
    slivers thinner than the weld radius)."""
    k, K = T.shape
    if K <= 2 or len(t) == 0:
        return T
    span = np.maximum(T[:, -1] - T[:, 0], 1e-12)
    big = float(np.abs(T).max() + np.abs(t).max() + 1.0) * 4.0
    key = row * big + t
    order = np.argsort(key)
    ks = key[order]
    T = T.copy()
    delta = 1e-4 * span
    for _ in range(3):
        lv = T[:, 1:-1]
        q = (np.arange(k)[:, None] * big + lv).reshape(-1)
        pos = np.searchsorted(ks, q)
        lo = ks[np.clip(pos - 1, 0, len(ks) - 1)]
        hi = ks[np.clip(pos, 0, len(ks) - 1)]
        d = np.minimum(np.abs(q - lo), np.abs(q - hi)).reshape(k, K - 2)
        near = d < delta[:, None]
        if not near.any():
            break
        lv = np.where(near, lv + 2 * delta[:, None], lv)
        T[:, 1:-1] = np.minimum(lv, T[:, -1:] - delta[:, None])
    return T


def _split_bands(
    pts: F64,
    pt_roof: I64,
    pt_corner: I64,
    corners: I64,
    ring_len: I64,
    face_roof: I64,
    part: I64,
    face_corner: I64,
    face_src: I64,
    T: F64,
) -> tuple[F64, I64, I64, I64, I64, I64, I64, I64, I64]:
    """Split faces (planar in x, y, t) along ``t = T[:, 1:-1]``: one piece per band and face
    (faces whose ``t`` is not unimodal along their ring are triangulated first), in one
    pass of the Rust core (``_core.band_split``; crossing points shared by neighbours)."""
    conv = _unimodal_faces(pts[:, 2], corners, ring_len)
    if not conv.all():
        cf = np.flatnonzero(~conv)
        cring_all = np.repeat(np.arange(len(ring_len)), ring_len)
        sel = np.isin(cring_all, cf)
        tri, tface = _triangulate(pts, corners[sel], ring_len[cf])
        tface = cf[tface]
        ck = conv[cring_all]
        keepf = np.flatnonzero(conv)
        corners = np.concatenate([corners[ck], tri.reshape(-1)])
        ring_len = np.concatenate([ring_len[keepf], np.full(len(tri), 3)])
        idx = np.concatenate([keepf, tface])
        face_roof, part, face_corner, face_src = (
            face_roof[idx],
            part[idx],
            face_corner[idx],
            face_src[idx],
        )
    from pgcad import _core

    K = T.shape[1]
    newp, pring, pc, poff, src = _core.band_split(
        np.ascontiguousarray(pts, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(corners, dtype=np.int64),
        offsets_from_lengths(ring_len).astype(np.int64),
        np.ascontiguousarray(face_roof, dtype=np.int64),
        np.ascontiguousarray(T[:, 1:-1], dtype=np.float64).reshape(-1),
        K - 2,
    )
    newroof = face_roof[pring]
    return (
        np.concatenate([pts, newp.reshape(-1, 3)]),
        np.concatenate([pt_roof, newroof]),
        np.concatenate([pt_corner, np.full(len(newroof), -1, dtype=np.int64)]),
        pc,
        np.diff(poff),
        face_roof[src],
        part[src],
        face_corner[src],
        face_src[src],
    )


# --------------------------------------------------------------------------------------
# Half-hipped roofs
# --------------------------------------------------------------------------------------


def _quiet_level(t: F64, row: I64, tmax: F64, lo: float, hi: float) -> F64:
    """Per row ``(k,)``: the middle of the widest gap between node times inside
    ``[lo, hi] * tmax`` (a level far from skeleton events: no tiny wavefront edges)."""
    k = len(tmax)
    a, b = lo * tmax, hi * tmax
    inside = (t > a[row]) & (t < b[row])
    tt = np.concatenate([t[inside], a, b])
    rr = np.concatenate([row[inside], np.arange(k), np.arange(k)])
    order = np.lexsort((tt, rr))
    tt, rr = tt[order], rr[order]
    gap = np.where(rr[1:] == rr[:-1], tt[1:] - tt[:-1], -1.0)
    best = np.full(k, -1.0)
    np.maximum.at(best, rr[:-1], gap)
    is_best = (gap == best[rr[:-1]]) & (gap >= 0)
    first = np.full(k, -1, dtype=np.int64)
    pos = np.flatnonzero(is_best)[::-1]
    first[rr[pos]] = pos
    mid = 0.5 * (tt[first] + tt[first + 1])
    return np.where(first >= 0, mid, 0.5 * (a + b))


def _half_hip(
    fp: _Footprints,
    pts: F64,
    pt_roof: I64,
    pt_corner: I64,
    corners: I64,
    ring_len: I64,
    face_roof: I64,
    part: I64,
    face_corner: I64,
    face_src: I64,
    tmax: F64,
) -> tuple[F64, I64, I64, I64, I64, I64, I64, I64, I64, B]:
    """The gabled skeleton below ``t0 = tmax / 2``, the hipped skeleton of the wavefront
    at ``t0`` above it. Returns the pieces (heights set) and per roof a failure flag."""
    k = fp.k
    s = np.tan(np.radians(fp.pitch))
    t0 = 0.5 * tmax
    # avoid a level through a skeleton node
    t0 = _quiet_level(pts[:, 2], pt_roof, tmax, 0.4, 0.6)
    T = np.stack([np.zeros(k), t0, tmax], 1)
    (pts, pt_roof, pt_corner, corners, ring_len, face_roof, part, face_corner, face_src) = (
        _split_bands(
            pts, pt_roof, pt_corner, corners, ring_len, face_roof, part, face_corner, face_src, T
        )
    )
    fail = np.zeros(k, dtype=bool)
    tt = pts[:, 2]
    lev = t0[pt_roof]
    on = np.abs(tt - lev) <= 1e-9 * np.maximum(lev, 1.0)
    cring = np.repeat(np.arange(len(ring_len)), ring_len)
    above_face = (
        np.bincount(
            cring, tt[corners] > lev[corners] + 1e-9 * np.maximum(lev[corners], 1.0), len(ring_len)
        )
        > 0
    )
    keepf = ~above_face
    # the wavefront: directed edges of kept pieces along the level, not cancelled
    nx = ring_next(ring_len)
    a, b = corners, corners[nx]
    fa = keepf[cring]
    m = fa & on[a] & on[b] & (a != b)
    ea, eb = a[m], b[m]
    NP = len(pts)
    d = ea * NP + eb
    r = eb * NP + ea
    cancel = np.isin(d, r)
    ea, eb = ea[~cancel], eb[~cancel]
    # wavefront rings: walk eb -> ea (reverse: the kept region is on the edges' left)
    succ = np.full(NP, -1, dtype=np.int64)
    cnt = np.bincount(eb, minlength=NP)
    multi = cnt > 1
    succ[eb] = ea
    bad_pt = multi | (np.bincount(ea, minlength=NP) > 1)
    froof = np.zeros(k, dtype=bool)
    np.logical_or.at(froof, pt_roof[np.flatnonzero(bad_pt)], True)
    # chain cycles (Python loop over wavefront points: a few per footprint)
    seen = np.zeros(NP, dtype=bool)
    rings: list[list[int]] = []
    ring_roof: list[int] = []
    for p0 in np.flatnonzero(succ >= 0).tolist():
        if seen[p0] or froof[pt_roof[p0]]:
            continue
        ring = [p0]
        seen[p0] = True
        q = int(succ[p0])
        ok = True
        while q != p0:
            if q < 0 or seen[q]:
                ok = False
                break
            ring.append(q)
            seen[q] = True
            q = int(succ[q])
        if not ok or len(ring) < 3:
            froof[pt_roof[p0]] = True
            continue
        rings.append(ring)
        ring_roof.append(int(pt_roof[p0]))
    fail |= froof
    # wavefront polygons: every outer ring (positive area) with the holes inside it
    rr = np.asarray(ring_roof, dtype=np.int64)
    lens = np.asarray([len(x) for x in rings], dtype=np.int64)
    flat = np.asarray([i for x in rings for i in x], dtype=np.int64)
    ring_poly = np.full(len(rings), -1, dtype=np.int64)
    if len(rings):
        va, _ = _newell(np.column_stack([pts[:, :2], np.zeros(NP)]), flat, lens)
        outer = va[:, 2] > 0
        nout = np.bincount(rr[outer], minlength=k)
        fail |= (nout == 0) & (tmax > 0)
        oi = np.flatnonzero(outer)
        ring_poly[oi] = np.arange(len(oi))
        holes = np.flatnonzero(~outer)
        one = nout[rr[holes]] == 1
        if one.any():  # the roof's only outer ring
            first_outer = np.full(k, -1, dtype=np.int64)
            first_outer[rr[oi]] = ring_poly[oi]
            ring_poly[holes[one]] = first_outer[rr[holes[one]]]
        if (~one).any():  # several outer rings: the one containing the hole
            import shapely

            starts = offsets_from_lengths(lens)
            for h in holes[~one].tolist():
                q = shapely.Point(pts[flat[starts[h]], :2])
                for o in oi[rr[oi] == rr[h]].tolist():
                    poly = shapely.Polygon(pts[flat[starts[o] : starts[o + 1]], :2])
                    if poly.contains(q):
                        ring_poly[h] = ring_poly[o]
                        break
            fail[rr[ring_poly < 0]] = True
    has_ring = np.bincount(rr, minlength=k) > 0 if len(rings) else np.zeros(k, bool)
    fail |= ~has_ring & (tmax > 0)
    good_ring = (~fail[rr] & (ring_poly >= 0)) if len(rings) else np.zeros(0, bool)
    out_pts, out_roof, out_corner = [pts], [pt_roof], [pt_corner]
    up_c, up_l, up_roof, up_corner, up_src = [], [], [], [], []
    H0 = s * t0
    if good_ring.any():
        gr = np.flatnonzero(good_ring)
        # rings by polygon, outer ring first
        gr = gr[np.lexsort((~outer[gr], ring_poly[gr]))]
        gl = lens[gr]
        gflat = np.concatenate([np.asarray(rings[i]) for i in gr])
        polys_u, rpf = np.unique(ring_poly[gr], return_counts=True)
        proof = rr[gr][offsets_from_lengths(rpf)[:-1]]  # roof of each polygon
        npoly = len(polys_u)
        sk = _run_skeleton(pts[gflat, :2], gl, rpf, np.ones(len(gflat)))
        sk_ok = sk.status < 2
        fail[proof[~sk_ok]] = True
        node_poly = np.repeat(np.arange(npoly), np.diff(sk.node_off))
        local = np.arange(len(sk.nodes)) - sk.node_off[:-1][node_poly]
        ncorner = np.bincount(np.repeat(np.arange(npoly), rpf), weights=gl, minlength=npoly).astype(
            np.int64
        )
        cstart = offsets_from_lengths(ncorner)[:-1]
        is_in = local < ncorner[node_poly]
        # map nodes: input ones to existing points, new ones appended
        gid = np.empty(len(sk.nodes), dtype=np.int64)
        gid[is_in] = gflat[cstart[node_poly[is_in]] + local[is_in]]
        newn = np.flatnonzero(~is_in)
        gid[newn] = NP + np.arange(len(newn))
        nroof = proof[node_poly[newn]]
        newp = sk.nodes[newn].copy()
        newp[:, 2] = H0[nroof] + s[nroof] * newp[:, 2]
        out_pts.append(newp)
        out_roof.append(nroof)
        out_corner.append(np.full(len(newn), -1))
        fl = np.diff(sk.face_off)
        fpoly = np.repeat(np.repeat(np.arange(npoly), rpf), gl)
        fm = (fl >= 3) & sk_ok[fpoly]
        up_c.append(gid[sk.face_nodes[np.repeat(fm, fl)]])
        up_l.append(fl[fm])
        up_roof.append(proof[fpoly[fm]])
        up_corner.append(np.full(int(fm.sum()), -1))
        up_src.append(-(10**9) - np.arange(int(fm.sum())))
    # heights of the lower part
    hp = np.concatenate(out_pts)
    proof = np.concatenate(out_roof)
    lower = np.arange(NP)
    hp[lower, 2] = s[pt_roof] * pts[:, 2]
    # assemble: kept lower pieces (roofs not failed) + upper faces
    fok = keepf & ~fail[face_roof]
    sel = fok[cring]
    corners2 = np.concatenate([corners[sel], *up_c])
    ring_len2 = np.concatenate([ring_len[fok], *up_l])
    face_roof2 = np.concatenate([face_roof[fok], *up_roof])
    part2 = np.concatenate([part[fok]] + [np.full(len(x), P_SLOPE) for x in up_l])
    face_corner2 = np.concatenate([face_corner[fok], *up_corner])
    face_src2 = np.concatenate([face_src[fok], *up_src])
    return (
        hp,
        proof,
        np.concatenate(out_corner),
        corners2,
        ring_len2,
        face_roof2,
        part2,
        face_corner2,
        face_src2,
        fail,
    )


# --------------------------------------------------------------------------------------
# The operation
# --------------------------------------------------------------------------------------


def _offset(fp: _Footprints, dist: F64) -> tuple[F64, B]:
    """Mitred outward offset of every corner by ``dist (k,)``; and per footprint whether
    the result is a valid polygon with the same corners."""
    import shapely

    e = fp.uv[fp.nxt] - fp.uv
    ln = np.maximum(np.hypot(e[:, 0], e[:, 1]), 1e-300)
    n = np.column_stack([e[:, 1], -e[:, 0]]) / ln[:, None]  # right normal = outward
    n_in, n_out = n[fp.prv], n
    den = 1.0 + np.einsum("ij,ij->i", n_in, n_out)
    ok_c = den > 0.2
    off = (n_in + n_out) / np.where(ok_c, den, 1.0)[:, None]
    uv = fp.uv + off * dist[fp.cface][:, None]
    ok = np.bincount(fp.cface, ~ok_c, fp.k) == 0
    # rings closed by their first corner (appended after all corners, sorted back per ring)
    pts = np.vstack([uv, uv[fp.ring_start]])
    idx = np.concatenate([fp.cring, np.arange(len(fp.L))])
    order = np.argsort(idx, kind="stable")
    rings = shapely.linearrings(pts[order], indices=idx[order])
    simple = shapely.is_simple(rings)
    ok &= np.bincount(fp.ring_face, ~simple, fp.k) == 0
    # holes must stay inside the outer ring, rings must not touch
    multi = np.flatnonzero((fp.rings_per_face > 1) & ok)
    if len(multi):
        rs = offsets_from_lengths(fp.rings_per_face)
        for f in multi.tolist():
            rr = rings[rs[f] : rs[f + 1]]
            poly = shapely.Polygon(rr[0], list(rr[1:]))
            ok[f] = bool(poly.is_valid)
    return uv, ok


def build_roofs(
    selected: ShapeList,
    roofs: list[Roof],
    label: dict[str, Any],
    inherit: bool = True,
) -> ShapeList:
    """Vectorized construction of roof shells (what :class:`RoofConstruction` runs).

    Parameters
    ----------
    selected : ShapeList
        ``k`` planar faces of one model (any orientation: roofs rise along the normal).
    roofs : list of Roof
        One :class:`Roof` per face.
    label : dict
        Columns of every created shape's label (``Operation`` at least).
    inherit : bool
        Copy the faces' labels onto the shells and their faces (first).

    Returns
    -------
    ShapeList
        ``k`` new closed shells, in the order of ``selected``.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.build import faces_from_rings
    >>> sq = np.array([[0, 0, 0], [4, 0, 0], [4, 4, 0], [0, 4, 0]], float)
    >>> fs = faces_from_rings(np.vstack([sq, sq + [6, 0, 0]]), [4, 4], [1, 1],
    ...                       model=pgcad.Model())
    >>> out = build_roofs(fs, [Roof("pyramidal", height=3), Roof("flat", height=1)],
    ...                   {"Operation": "R"})
    >>> out.volumes.round(9).tolist(), out.label_values("RoofKind").tolist()
    ([16.0, 16.0], ['pyramidal', 'flat'])
    """
    m = selected.model
    faces = selected.indices
    k = len(faces)
    if k == 0:
        return ShapeList._from_arrays(m, np.zeros(0, np.int8), np.zeros(0, np.int64))
    verts, L, ring_face, ring_no = face_corners(m, faces)
    P = m.pos.view()[verts]
    Z = m.f_normal.view()[faces]
    origin = m.f_centroid.view()[faces]
    ex = np.array([1.0, 0.0, 0.0])
    X = ex - Z * Z[:, :1]
    weak = np.linalg.norm(X, axis=1) < 0.3
    X[weak] = np.array([0.0, 1.0, 0.0]) - Z[weak] * Z[weak][:, 1:2]
    X = normalize(X)
    Y = cross(Z, X)
    C = len(verts)
    cring = np.repeat(np.arange(len(L)), L)
    cface = ring_face[cring]
    rel = P - origin[cface]
    uv = np.column_stack(
        [np.einsum("ij,ij->i", rel, X[cface]), np.einsum("ij,ij->i", rel, Y[cface])]
    )
    # per-face parameters
    kinds = np.array([r.kind for r in roofs], dtype=object)
    pitch = np.array([r.pitch_or_default() for r in roofs], dtype=float)
    height = np.array([np.nan if r.height is None else float(r.height) for r in roofs])
    overhang = np.array([float(r.overhang) for r in roofs])
    dirv = np.full((k, 2), np.nan)
    for i, r in enumerate(roofs):
        if r.direction is not None:
            a = math.radians(float(r.direction))
            dw = np.array([math.sin(a), math.cos(a), 0.0])
            dl = np.array([dw @ X[i], dw @ Y[i]])
            nrm = np.hypot(*dl)
            if nrm > 1e-9:
                dirv[i] = dl / nrm
    orient = np.array(
        [{None: 0, "along": 1, "across": 2}[r.orientation] for r in roofs], dtype=np.int8
    )
    fp_all = _Footprints(
        uv, L, ring_face, ring_no, np.arange(C), k, pitch, height, dirv, orient, ""
    )
    status = np.full(k, "", dtype=object)
    fallback = np.full(k, "", dtype=object)
    # overhangs
    has_oh = overhang > 0
    if has_oh.any():
        new_uv, ok = _offset(fp_all, overhang)
        use = has_oh & ok
        cm = use[cface]
        fp_all.uv = np.where(cm[:, None], new_uv, uv)
        status[has_oh & ~ok] = "OverhangDropped"
        has_oh = use
    exact = ~has_oh  # corners at the face's own points
    soups: list[_Soup] = []
    soup_faces: list[I64] = []
    pending = {kd: np.flatnonzero(kinds == kd) for kd in KINDS if (kinds == kd).any()}
    scale_all = _scales(fp_all)
    # points the kernel's closedness test (quantized_ids, 1e-9 of the extent) could merge
    # (closedness is often checked over many shells at once: use the whole batch's extent)
    extent = float((np.abs(origin).max(axis=1) + 3.0 * scale_all + np.nan_to_num(height)).max())
    reach_all = np.full(k, 2e-9 * extent)
    while pending:
        kd, idx = next(iter(pending.items()))
        del pending[kd]
        idx = np.unique(idx)  # subsets need footprints in ascending order
        fp = fp_all.subset(idx, kd)
        retry = np.zeros(len(idx), dtype=bool)
        failed_sk = np.zeros(len(idx), dtype=bool)
        soup: _Soup | None
        if kd == "flat":
            soup = _flat_soup(fp)
        elif kd == "skillion":
            soup = _skillion_soup(fp)
        elif kd in ("pyramidal", "onion"):
            soup, ok = (_pyramid_soup if kd == "pyramidal" else _onion_soup)(fp)
            if (~ok).any() and kd == "onion":  # the banded onion on the skeleton
                pending.setdefault("onion~", np.zeros(0, np.int64))
                pending["onion~"] = np.concatenate([pending["onion~"], idx[~ok]])
            elif (~ok).any():
                st = np.where(fp.rings_per_face[~ok] > 1, "HasHole", "NotStarShaped")
                status[idx[~ok]] = st
                fallback[idx[~ok]] = "hipped"
                pending.setdefault("hipped", np.zeros(0, np.int64))
                pending["hipped"] = np.concatenate([pending["hipped"], idx[~ok]])
            if soup is None:
                continue
            idx = idx[ok]
            retry = np.zeros(len(idx), dtype=bool)
            failed_sk = retry.copy()
        else:
            if not skeleton_available():
                raise RuntimeError(
                    "RoofConstruction: pgcad._core.skeleton_batch is needed for "
                    f"{kd!r} roofs (rebuild the extension)"
                )
            weights = None
            if kd in _GABLE_FAMILY:
                # footprints without a gable end go to the hipped member of the family
                # straight away (with all weights 1, their skeleton is the hipped one)
                w, found = _weights(fp)
                if not found.all():
                    alt = _NO_GABLE[kd]
                    to_alt = idx[~found]
                    status[to_alt] = "NoGableEnd"
                    fallback[to_alt] = alt
                    pending[alt] = np.concatenate([pending.get(alt, np.zeros(0, np.int64)), to_alt])
                    if not found.any():
                        continue
                    w = w[found[fp.cface]]
                    fp = fp.subset(np.flatnonzero(found), kd)
                    idx = idx[found]
                    retry = np.zeros(len(idx), dtype=bool)
                weights = (w, np.ones(len(idx), dtype=bool))
            soup, sk_status, found, broken = _skeleton_soup(fp, weights)
            failed = sk_status >= 2
            failed_sk = failed
            retry |= failed
            bad_hh = broken & ~failed
            status[idx[bad_hh]] = "Invalid"
            retry |= bad_hh
            status[idx[(sk_status == 1) & (status[idx] == "")]] = "Perturbed"
            nog = ~found & ~failed
            if nog.any() and kd in _GABLE_FAMILY:
                # no gable end: the hipped member of the family
                status[idx[nog]] = "NoGableEnd"
                fallback[idx[nog]] = _NO_GABLE[kd]
                retry |= nog
        assert soup is not None
        check = None
        if kd not in ("flat", "skillion", "pyramidal"):  # planes and fans: exact already
            soup, check = _planar(_weld(soup, scale_all[idx], reach_all[idx]), scale_all[idx])
        valid = _validate(soup, len(idx), scale_all[idx], check) & ~retry
        bad = ~valid & ~retry
        if bad.any():
            status[idx[bad]] = np.where(status[idx[bad]] == "", "Invalid", status[idx[bad]])
        if retry.any() or bad.any():
            for ii in np.flatnonzero(~valid).tolist():
                g = int(idx[ii])
                if status[g] == "NoGableEnd" and kd in _GABLE_FAMILY and fallback[g] != kd:
                    want = fallback[g]
                else:
                    want = _NEXT[kd]
                    if status[g] in ("", "Perturbed"):
                        status[g] = "SkeletonFailed" if failed_sk[ii] else "Invalid"
                if want is None:
                    raise RuntimeError(f"roof of Face#{faces[g]}: even the flat roof failed")
                fallback[g] = want
                pending.setdefault(want, np.zeros(0, np.int64))
                pending[want] = np.concatenate([pending[want], [g]])
            soup = _keep_roofs(soup, valid)
            idx = idx[valid]
        if len(idx):
            soup.pt_roof = idx[soup.pt_roof]
            soup.face_roof = idx[soup.face_roof]
            # footprint corners: batch-local -> global corner index
            sub_src = fp.src
            soup.pt_corner = np.where(
                soup.pt_corner >= 0, sub_src[np.maximum(soup.pt_corner, 0)], -1
            )
            soup.face_corner = np.where(
                soup.face_corner >= 0, sub_src[np.maximum(soup.face_corner, 0)], -1
            )
            soups.append(soup)
            soup_faces.append(idx)
    soup = _concat_soups(soups)
    return _assemble(
        m,
        faces,
        soup,
        P,
        origin,
        X,
        Y,
        Z,
        exact,
        cface,
        ring_no[cring],
        np.arange(C) - offsets_from_lengths(L)[:-1][cring],
        kinds,
        status,
        fallback,
        label,
        inherit,
    )


def _cluster(pts: F64, group: I64, r: F64) -> I64:
    """Cluster labels ``(n,)``: points of one group (``>= 0``; negative: alone) closer than
    ``r`` (per point, in every coordinate) share a label (the smallest member index),
    transitively; one sweep of the Rust core over each group sorted by x
    (``_core.weld_clusters``)."""
    from pgcad import _core

    return np.asarray(
        _core.weld_clusters(
            np.ascontiguousarray(pts, dtype=np.float64).reshape(-1),
            np.ascontiguousarray(group, dtype=np.int64),
            np.ascontiguousarray(r, dtype=np.float64),
        ),
        dtype=np.int64,
    )


def _weld(s: _Soup, scale: F64, reach: F64) -> _Soup:
    """Merge the points of one roof closer than ``max(1e-7 size, reach)`` (``(k,)`` each),
    drop repeated ring corners and rings (faces) left with fewer than three."""
    if len(s.pts) == 0:
        return s
    r = 2.0 * np.maximum(1e-7 * np.maximum(scale, 1e-3), reach)[s.pt_roof]
    # footprint corners stay as they are (the bottom face must match the operated face
    # corner for corner, for fuse_shells); a footprint with near-duplicate corners whose
    # skeleton dropped the tiny edge fails validation and gets a simpler roof
    group = np.where(s.pt_corner < 0, s.pt_roof, -1)  # -1: never welded
    lab = _cluster(s.pts, group, r)
    if (lab == np.arange(len(s.pts))).all():
        return s
    first, inv = np.unique(lab, return_inverse=True)
    inv = inv.reshape(-1)
    if len(first) == len(s.pts):
        return s
    corner = np.full(len(first), -1, dtype=np.int64)
    np.maximum.at(corner, inv, s.pt_corner)
    c = inv[s.corners]
    nx = ring_next(s.ring_len)
    keepc = c != c[nx]
    R = len(s.ring_len)
    cring = np.repeat(np.arange(R), s.ring_len)
    ln = np.bincount(cring, keepc, R).astype(np.int64)
    ring_face = np.repeat(np.arange(len(s.face_rings)), s.face_rings)
    fr0 = offsets_from_lengths(s.face_rings)[:-1]
    face_ok = ln[fr0] >= 3
    ring_ok = (ln >= 3) & face_ok[ring_face]
    keepc &= ring_ok[cring]
    face_rings = np.bincount(ring_face[ring_ok], minlength=len(s.face_rings)).astype(np.int64)
    return _Soup(
        s.pts[first],
        s.pt_roof[first],
        corner,
        c[keepc],
        ln[ring_ok],
        face_rings[face_ok],
        s.face_roof[face_ok],
        s.face_part[face_ok],
        s.face_corner[face_ok],
        s.face_src[face_ok],
    )


def _planar(s: _Soup, scale: F64) -> tuple[_Soup, tuple[F64, B, F64] | None]:
    """Triangulate the single-ring faces whose corners are more than ``1e-10`` of the
    roof size off their plane (skeleton nodes carry ~1e-12 relative noise; the kernel
    assumes planar faces). Triangles keep their face's part, side and source. Also returns
    the :func:`_check` of the result when nothing was triangulated (else ``None``)."""
    if len(s.corners) == 0:
        return s, None
    k = len(scale)
    check = _check(s, k)
    worst = check[0]
    ring_face = np.repeat(np.arange(len(s.face_rings)), s.face_rings)
    single = (s.face_rings == 1)[ring_face]
    tol = 1e-10 * np.maximum(scale, 1.0)[s.face_roof[ring_face]]
    bad_r = single & (worst > tol) & (s.ring_len > 3)
    if not bad_r.any():
        return s, check
    R = len(s.ring_len)
    cring = np.repeat(np.arange(R), s.ring_len)
    br = np.flatnonzero(bad_r)
    tri, tface = _triangulate(s.pts, s.corners[bad_r[cring]], s.ring_len[br])
    src_face = ring_face[br][tface]
    keep_f = np.ones(len(s.face_rings), dtype=bool)
    keep_f[ring_face[br]] = False
    kr = keep_f[ring_face]
    idx = np.concatenate([np.flatnonzero(keep_f), src_face])
    out = _Soup(
        s.pts,
        s.pt_roof,
        s.pt_corner,
        np.concatenate([s.corners[kr[cring]], tri.reshape(-1)]),
        np.concatenate([s.ring_len[kr], np.full(len(tri), 3)]),
        np.concatenate([s.face_rings[keep_f], np.ones(len(tri), np.int64)]),
        s.face_roof[idx],
        s.face_part[idx],
        s.face_corner[idx],
        s.face_src[idx],
    )
    return out, None


def _keep_roofs(s: _Soup, keep: B) -> _Soup:
    """The soup restricted to roofs ``keep (k,)``, renumbered 0..keep.sum()."""
    newid = np.cumsum(keep) - 1
    fk = keep[s.face_roof]
    ring_face = np.repeat(np.arange(len(s.face_rings)), s.face_rings)
    rk = fk[ring_face]
    ck = np.repeat(rk, s.ring_len)
    pk = keep[s.pt_roof]
    pid = np.cumsum(pk) - 1
    return _Soup(
        s.pts[pk],
        newid[s.pt_roof[pk]],
        s.pt_corner[pk],
        pid[s.corners[ck]],
        s.ring_len[rk],
        s.face_rings[fk],
        newid[s.face_roof[fk]],
        s.face_part[fk],
        s.face_corner[fk],
        s.face_src[fk],
    )


def _assemble(
    m: Any,
    faces: I64,
    s: _Soup,
    P: F64,
    origin: F64,
    X: F64,
    Y: F64,
    Z: F64,
    exact: B,
    cface: I64,
    c_ring_no: I64,
    c_j: I64,
    kinds: NDArray[np.object_],
    status: NDArray[np.object_],
    fallback: NDArray[np.object_],
    label: dict[str, Any],
    inherit: bool,
) -> ShapeList:
    k = len(faces)
    # the soup's order is kept (vertices, edges, wires and faces of a roof need not be
    # contiguous); each shell lists its faces in soup order
    corners, ring_len, face_rings, face_roof = s.corners, s.ring_len, s.face_rings, s.face_roof
    part, fcorner, fsrc = s.face_part, s.face_corner, s.face_src
    pts, pt_roof, pt_corner = s.pts, s.pt_roof, s.pt_corner
    # world positions
    from pgcad import _core

    frames = np.ascontiguousarray(np.concatenate([origin, X, Y, Z], axis=1), dtype=np.float64)
    W = _core.frame_points(
        np.ascontiguousarray(pts, dtype=np.float64).reshape(-1),
        np.ascontiguousarray(pt_roof, dtype=np.int64),
        frames.reshape(-1),
    ).reshape(-1, 3)
    ex = (pt_corner >= 0) & exact[pt_roof] & (np.abs(pts[:, 2]) == 0)
    W[ex] = P[pt_corner[ex]]
    NP, R, NF = len(W), len(ring_len), len(face_rings)
    # distinct edges (sorted by their point pair) and each edge's first two corners: one
    # pass of the Rust core
    ring_off = offsets_from_lengths(ring_len).astype(np.int64)
    ep, cedge, ec = _core.ring_edges(np.ascontiguousarray(corners, dtype=np.int64), ring_off, NP)
    ep, ec = ep.reshape(-1, 2), ec.reshape(-1, 2)
    NE = len(ep)
    v0 = m.add_vertices(W)
    e0 = m.add_edges(v0 + ep)
    w0 = m.add_wires(ring_len, v0 + corners, ring_len, e0 + cedge, True)
    # face geometry (normals, areas, centroids) in one pass of the Rust core
    rface = np.repeat(np.arange(NF), face_rings)
    nrm, area, cen = polygon_geometry(W, corners, ring_len, rface, NF)
    f0 = m.add_faces(face_rings, w0 + np.arange(R), normals=nrm, areas=area, centroids=cen)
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
    pnames = _PART_NAMES.tolist()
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
    ek = ["", "Ridge", "Hip", "Valley", "Seam", "Break", "Eave", "Rake"]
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
