"""The numpy twin of :mod:`pgcad.validation`: validation and repair of many faces' rings
at once, with the same verdicts as the pure-Python single-face path (the simplicity
of small rings, edge pair by edge pair, in the Rust core:
:func:`pgcad._core.small_ring_crossings`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from pgcad import _core
from pgcad._arrays import offsets_from_lengths
from pgcad.errors import GeometryError
from pgcad.validation import (
    AREA_REL,
    DUPLICATE_REL,
    PLANAR_REL,
    RING_PAIRS,
    SMALL_RING,
    SPIKE2,
    hole_reason,
    meet_message,
)

__all__ = ["PRECISION_PLANAR", "RingValidation", "validate_rings"]

#: A face of corners each off by up to ``precision`` (see :func:`validate_rings`) can
#: have corners off its fitted plane by this many times it: the corner itself, the
#: plane's anchor corner, and the tilt of the normal fitted to rounded corners.
PRECISION_PLANAR = 4.0


@dataclass
class RingValidation:
    """The verdict of :func:`validate_rings` on a batch of faces, and the repaired rings of
    the valid ones.

    Examples
    --------
    >>> import numpy as np
    >>> v = validate_rings(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 0]], float),
    ...                    np.array([4]), np.array([1]))
    >>> v.ring_lengths.tolist(), v.face_source.tolist()
    ([3], [0])

    Attributes
    ----------
    positions : (c', 3) float64
        Corners of the valid faces' rings after repair, ring after ring.
    corner_source : (c',) int64
        Input corner of each kept corner.
    ring_lengths : (r',) int64
        Corners per kept ring.
    rings_per_face : (k',) int64
        Rings per valid face (outer first).
    face_source : (k',) int64
        Input face of each valid face.
    normals : (k', 3) float64
        Unit normal of each valid face's outer ring.
    hole_flip : (r',) bool
        Hole rings wound like their outer ring (to be reversed before storing).
    removed : (k,) int64
        Corners removed per input face (duplicates and spikes).
    reasons : dict of int to str
        Why each refused input face was refused.
    """

    positions: NDArray[np.float64]
    corner_source: NDArray[np.int64]
    ring_lengths: NDArray[np.int64]
    rings_per_face: NDArray[np.int64]
    face_source: NDArray[np.int64]
    normals: NDArray[np.float64]
    hole_flip: NDArray[np.bool_]
    removed: NDArray[np.int64]
    reasons: dict[int, str] = field(default_factory=dict)

    @property
    def ok(self) -> NDArray[np.bool_]:
        """``(k,) bool`` whether each input face is valid."""
        out = np.ones(len(self.removed), dtype=bool)
        out[list(self.reasons)] = False
        return out


def _ring_size(p: NDArray[np.float64], lengths: NDArray[np.int64]) -> NDArray[np.float64]:
    """The largest extent along x, y or z of each ring (empty: 0; the Rust core)."""
    return _core.ring_extents(np.ascontiguousarray(p, dtype=np.float64).reshape(-1),
                              np.ascontiguousarray(lengths, dtype=np.int64))  # fmt: skip


def validate_rings(
    positions: ArrayLike,
    ring_lengths: ArrayLike,
    rings_per_face: ArrayLike,
    *,
    precision: ArrayLike | None = None,
    valid: ArrayLike | None = None,
) -> RingValidation:
    """Validate and repair the rings of many faces at once (numpy; the batch twin of
    :func:`pgcad.validation.check_ring`, with identical verdicts).

    Parameters
    ----------
    positions : (c, 3) float64
        Corners of every ring, ring after ring (no repeated closing point).
    ring_lengths : (r,) int
        Corners per ring.
    rings_per_face : (k,) int
        Rings per face, outer ring first.
    precision : (k,) float64, optional
        How far each face's corners may be off their true position: the rounding of the
        input they were read from (e.g. float32 glTF positions, about ``6e-8`` of the
        coordinate magnitude). A face is planar when its corners are off its plane by no
        more than the larger of the usual relative tolerance and ``PRECISION_PLANAR``
        times this, and corners closer than twice it are duplicates. Readers pass it;
        the default 0 (exact float64 input) leaves every threshold as it is.
    valid : (k,) bool, optional
        Faces whose rings, exactly as given, the caller found to be a valid polygon in
        x, y (``shapely.is_valid``, e.g. while repairing its input). Such a face passes
        the GEOS tests of simple outer rings and of holes (its rings have no
        self-intersection and its holes lie properly inside): they are not run again
        for it when no corner of it was removed and its normal is along z. Every other
        test runs, and every face not flagged is tested in full.

    Returns
    -------
    RingValidation
        The repaired rings of the valid faces, and why the others were refused.

    Raises
    ------
    GeometryError
        Only if the arrays do not describe faces at all (inconsistent lengths).

    Examples
    --------
    >>> sq = [[0, 0, 0], [4, 0, 0], [4, 4, 0], [0, 4, 0]]
    >>> out = [[5, 5, 0], [6, 5, 0], [6, 6, 0]]  # a "hole" outside its outer ring
    >>> dup = [[0, 0, 0], [1, 0, 0], [1, 0, 0], [0, 1, 0]]
    >>> v = validate_rings(np.array(sq + out + dup, float), [4, 3, 4], [2, 1])
    >>> v.face_source.tolist(), v.removed.tolist(), v.ring_lengths.tolist()
    ([1], [0, 1], [3])
    >>> v.reasons[0]
    'hole 0 is not inside the outer ring'

    A face read from float32 data, ``2e-6`` off its plane: refused as exact input,
    accepted at the precision it was read with.

    >>> bent = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 2e-6]])
    >>> validate_rings(bent, [4], [1]).reasons[0][:10]
    'not planar'
    >>> validate_rings(bent, [4], [1], precision=[1e-6]).reasons
    {}

    A face the caller already found valid gets the same verdict, without its GEOS test.

    >>> ring = np.array([[np.cos(a), np.sin(a), 0] for a in np.linspace(0, 6, 20)])
    >>> validate_rings(ring, [20], [1], valid=[True]).face_source.tolist()
    [0]
    """
    pos = np.ascontiguousarray(positions, dtype=np.float64).reshape(-1, 3)
    L = np.asarray(ring_lengths, dtype=np.int64).reshape(-1)
    rpf = np.asarray(rings_per_face, dtype=np.int64).reshape(-1)
    k, R, C = len(rpf), len(L), len(pos)
    if (L < 0).any() or (rpf < 0).any() or int(L.sum()) != C or int(rpf.sum()) != R:
        raise GeometryError(
            f"inconsistent ring arrays: {C} corners for ring lengths summing to {L.sum()}, "
            f"{R} rings for faces needing {rpf.sum()}"
        )
    reasons: dict[int, str] = {}
    if k == 0 or C == 0:
        e = np.zeros(0, np.int64)
        for f in range(k):
            reasons[f] = "has no ring" if rpf[f] == 0 else "the outer ring has no corners"
        return RingValidation(
            np.zeros((0, 3)),
            e,
            e,
            e,
            e,
            np.zeros((0, 3)),
            np.zeros(0, bool),
            np.zeros(k, np.int64),
            reasons,
        )
    ring_face = np.repeat(np.arange(k), rpf)
    face_first = offsets_from_lengths(rpf)[:-1]
    is_outer = np.zeros(R, dtype=bool)
    is_outer[face_first[rpf > 0]] = True
    bad: NDArray[np.bool_] = np.asarray(rpf < 1)
    for f in np.flatnonzero(bad).tolist():
        reasons[f] = "has no ring"
    for r in np.flatnonzero(L < 3).tolist():
        f = int(ring_face[r])
        reasons.setdefault(f, f"a ring with {L[r]} corners (a ring needs >= 3)")
        bad[f] = True
    if np.isfinite(pos).all():  # (the usual case, without a reduction per corner)
        finite: NDArray[np.bool_] = np.ones(C, dtype=bool)
    else:
        finite = np.asarray(np.isfinite(pos).all(axis=1))
    if not finite.all():
        c = np.flatnonzero(~finite)
        cring = np.repeat(np.arange(R), L)
        for f, cc in zip(ring_face[cring[c]].tolist(), c.tolist(), strict=True):
            reasons.setdefault(f, f"corner {cc} has non-finite coordinates")
        bad[ring_face[cring[c]]] = True
        pos = np.where(finite[:, None], pos, 0.0)
    prec = np.zeros(k) if precision is None else np.asarray(precision, np.float64).reshape(-1)
    if len(prec) != k:
        raise GeometryError(f"{len(prec)} precisions for {k} faces")
    prec = np.where(np.isfinite(prec), np.maximum(prec, 0.0), 0.0)
    # duplicates are judged against the outer ring's size before repair
    size0 = _ring_size(pos, L)[face_first.clip(0, max(R - 1, 0))] if R else np.zeros(k)
    size0 = np.where(rpf > 0, size0, 0.0) if k else size0
    tol = np.maximum(DUPLICATE_REL * size0, 2.0 * prec)
    # duplicates and spikes removed, ring by ring to a fixed point (the Rust core)
    keep, L2 = _core.clean_rings(pos.reshape(-1), L, np.ascontiguousarray((tol * tol)[ring_face]),
                                 SPIKE2)  # fmt: skip
    removed = np.bincount(ring_face, weights=L - L2, minlength=k).astype(np.int64)
    untouched = len(keep) == C  # the usual case: nothing removed
    p = pos if untouched else pos[keep]
    cring2 = np.repeat(np.arange(R), L2)
    has_corners = L2 > 0  # (the rings of the corners of p: per ring, not per corner)
    short = L2 < 3
    if short.any():
        for r in np.flatnonzero(short).tolist():
            f = int(ring_face[r])
            what = "the outer ring" if is_outer[r] else f"hole {r - face_first[f] - 1}"
            reasons.setdefault(
                f,
                f"{what} is degenerate (zero area): {L2[r]} corners left after removing "
                "duplicates and spikes",
            )
        bad[ring_face[short]] = True
    # vector areas (fan from the first corner of every ring; the Rust core)
    start2 = offsets_from_lengths(L2)[:-1]
    va = _core.ring_fan_areas(np.ascontiguousarray(p).reshape(-1), L2).reshape(R, 3)
    va /= 2
    # every corner at one height (flat input, e.g. footprints): every corner lies in its
    # face's plane (its normal is along z or the face is degenerate), so the planarity
    # test is not run
    level = bool(len(p) == 0 or (p[:, 2] == p[0, 2]).all())
    fo = face_first.clip(0, max(R - 1, 0))
    vo = va[fo]
    area = np.sqrt(vo[:, 0] * vo[:, 0] + vo[:, 1] * vo[:, 1] + vo[:, 2] * vo[:, 2])
    size = size0 if untouched else _ring_size(p, L2)[fo]
    flat = ~(area > AREA_REL * size * size) & ~bad
    for f in np.flatnonzero(flat).tolist():
        reasons.setdefault(f, "the outer ring is degenerate: its area is zero")
    bad |= flat
    nrm = vo / np.where(area > 0, area, 1.0)[:, None]
    # planarity of every corner against its face's outer plane
    if len(p) and not level:
        cface = ring_face[cring2]
        x, y, z = (np.ascontiguousarray(p[:, i]) for i in range(3))
        o = np.minimum(start2[fo], len(p) - 1)[cface]
        nx, ny, nz = nrm[cface, 0], nrm[cface, 1], nrm[cface, 2]
        dev = np.abs((x - x[o]) * nx + (y - y[o]) * ny + (z - z[o]) * nz)
        ptol = np.maximum(PLANAR_REL * np.maximum(size, 1.0), PRECISION_PLANAR * prec)
        off = (dev > ptol[cface]) & ~bad[cface]
        if off.any():
            for ci in np.flatnonzero(off).tolist():
                f = int(cface[ci])
                if f not in reasons:
                    reasons[f] = (
                        f"not planar: corner {int(keep[ci])} at {tuple(p[ci].tolist())} "
                        f"is {dev[ci]:.3g} off its plane"
                    )
            bad[cface[off]] = True
    # simplicity in the plane of the dominant normal component
    dc_face = np.argmax(np.abs(nrm), axis=1)
    if (dc_face[ring_face[has_corners]] == 2).all():  # every face horizontal-ish: its x, y
        q2 = np.ascontiguousarray(p[:, :2])
    else:
        dc = dc_face[ring_face[cring2]]
        x, y, z = (np.ascontiguousarray(p[:, i]) for i in range(3))
        qu = np.where(dc == 0, y, np.where(dc == 1, z, x))
        qv = np.where(dc == 0, z, np.where(dc == 1, x, y))
        q2 = np.stack([qu, qv], axis=1)
    # faces known valid as given (untouched, in x, y): their GEOS tests would pass
    known = np.zeros(k, dtype=bool)
    if valid is not None:
        known = np.asarray(valid, dtype=bool).reshape(-1)
        if len(known) != k:
            raise GeometryError(f"{len(known)} validity flags for {k} faces")
        known = known & (removed == 0) & (dc_face == 2)
    single = (rpf == 1) & ~bad
    rs = face_first[single]
    if len(rs):
        Lr = L2[rs]
        small = Lr <= SMALL_RING
        sel = rs[small]
        first = _core.small_ring_crossings(
            np.ascontiguousarray(q2).reshape(-1), start2[sel], L2[sel]
        )
        met = first >= 0
        for r, kk in zip(sel[met].tolist(), first[met].tolist(), strict=True):
            m = int(L2[r])
            i, j = RING_PAIRS[m][kk]
            s0 = int(start2[r])
            pr = [tuple(x) for x in p[s0 : s0 + m].tolist()]
            qr = [tuple(x) for x in q2[s0 : s0 + m].tolist()]
            reasons[int(ring_face[r])] = "the outer ring " + meet_message(pr, qr, m, i, j)
            bad[ring_face[r]] = True
        big = rs[(Lr > SMALL_RING) & ~known[ring_face[rs]]]
        if len(big):
            sel_c = _member(cring2, big, R)
            rings = shapely.linearrings(q2[sel_c], indices=_dense(cring2[sel_c]))
            simple = shapely.is_simple(rings)
            for r, ring in zip(big[~simple].tolist(), rings[~simple], strict=True):
                why = shapely.is_valid_reason(shapely.Polygon(ring))
                reasons[int(ring_face[r])] = f"the outer ring self-intersects ({why})"
                bad[ring_face[r]] = True
    holed = np.flatnonzero((rpf > 1) & ~bad & ~known)
    if len(holed):
        sel_r = _member(ring_face, holed, k)
        sel_c = sel_r[cring2]
        rings = shapely.linearrings(q2[sel_c], indices=_dense(cring2[sel_c]))
        rf = ring_face[sel_r]
        _, poly_idx = np.unique(rf, return_inverse=True)
        polys = shapely.polygons(rings, indices=poly_idx.reshape(-1))
        fine = shapely.is_valid(polys)
        for f, poly in zip(holed[~fine].tolist(), polys[~fine], strict=True):
            reasons[f] = hole_reason(poly)
            bad[f] = True
    ok = ~bad
    face_source = np.flatnonzero(ok)
    ring_ok = ok[ring_face]
    hole_flip = np.zeros(R, dtype=bool)
    if R:
        hole_flip = ~is_outer & (np.einsum("ij,ij->i", va, nrm[ring_face]) > 0)
    every = bool(ring_ok[has_corners].all())  # (then copies, not masked gathers)
    corner_ok = ring_ok[:0] if every else np.repeat(ring_ok, L2)
    return RingValidation(
        positions=np.array(p) if every else np.ascontiguousarray(p[corner_ok]),
        corner_source=keep.copy() if every else keep[corner_ok],
        ring_lengths=L2[ring_ok],
        rings_per_face=rpf[ok],
        face_source=face_source,
        normals=nrm[ok],
        hole_flip=hole_flip[ring_ok],
        removed=removed,
        reasons=dict(sorted(reasons.items())),
    )


def _dense(ids: NDArray[np.int64]) -> NDArray[np.int64]:
    """Sorted ids renumbered 0, 1, 2, ... (shapely wants every index present)."""
    if len(ids) == 0:
        return np.zeros(0, dtype=np.int64)
    return np.cumsum(np.r_[False, ids[1:] != ids[:-1]]).astype(np.int64)


def _member(ids: NDArray[np.int64], chosen: NDArray[np.int64], n: int) -> NDArray[np.bool_]:
    """``np.isin(ids, chosen)`` for ids in ``0..n-1``, by a table."""
    table = np.zeros(n, dtype=bool)
    table[chosen] = True
    return table[ids]
