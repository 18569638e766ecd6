"""build_roofs: footprints in, closed roof shells out, with per-footprint fallbacks.

The kinds are built one after the other, each for all its footprints at once (one
skeleton call per kind). A footprint whose roof cannot be built as asked is re-queued
under another kind (the fallback tables of :mod:`pgcad.roofs.params`) and labelled
with the reason (``RoofStatus``); nothing a single footprint does fails the batch.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pgcad.roofs.assemble import Outcome, assemble
from pgcad.roofs.bands import skeleton_available
from pgcad.roofs.context import context_directions, default_directions, label_choice
from pgcad.roofs.footprint import (
    Footprints,
    Frames,
    local_frames,
    merge_close_corners,
    overhang_offset,
    scales,
)
from pgcad.roofs.kinds import (
    edge_weights,
    fit_height,
    flat0_soup,
    flat_soup,
    onion_soup,
    pyramid_soup,
    skeleton_soup,
    skillion_soup,
)
from pgcad.roofs.params import (
    GABLE_FAMILY,
    I64,
    KINDS,
    MIN_HEIGHT,
    NEXT_KIND,
    NO_GABLE,
    B,
    Roof,
    public_kind,
)
from pgcad.roofs.soup import Soup, concat_soups, keep_roofs, planar, validate, weld
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["build_roofs", "footprints_of"]


def footprints_of(fr: Frames, roofs: list[Roof]) -> Footprints:
    """The footprints of the framed faces with the parameters of ``roofs`` (one per
    face) as arrays; ``direction`` is turned into a unit vector of each face's frame.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad.build import faces_from_rings
    >>> sq = np.array([[0, 0, 0], [4, 0, 0], [4, 2, 0], [0, 2, 0]], float)
    >>> fs = faces_from_rings(sq, [4], [1], model=pgcad.Model())
    >>> fp = footprints_of(local_frames(fs.model, fs.indices), [Roof("skillion", direction=90)])
    >>> fp.pitch.tolist(), fp.dirv.round(12).tolist()
    ([15.0], [[1.0, 0.0]])
    """
    k = len(roofs)
    pitch = np.array([r.pitch_or_default() for r in roofs], dtype=float)
    height = np.array([np.nan if r.height is None else float(r.height) for r in roofs])
    dirv = np.full((k, 2), np.nan)
    for i, r in enumerate(roofs):
        if r.direction is not None and r.direction != "auto":
            a = math.radians(float(r.direction))
            dw = np.array([math.sin(a), math.cos(a), 0.0])
            dl = np.array([dw @ fr.X[i], dw @ fr.Y[i]])
            nrm = np.hypot(*dl)
            if nrm > 1e-9:
                dirv[i] = dl / nrm
    orient = np.array(
        [{None: 0, "along": 1, "across": 2, "auto": 0}[r.orientation] for r in roofs],
        dtype=np.int8,
    )
    C = len(fr.uv)
    return Footprints(
        fr.uv, fr.L, fr.ring_face, fr.ring_no, np.arange(C), k, pitch, height, dirv, orient, ""
    )


class _Queue:
    """Footprints waiting per kind, and what became of every footprint so far."""

    def __init__(self, kinds: np.ndarray) -> None:
        k = len(kinds)
        self.pending: dict[str, I64] = {
            kd: np.flatnonzero(kinds == kd) for kd in KINDS if (kinds == kd).any()
        }
        self.status = np.full(k, "", dtype=object)
        self.fallback = np.full(k, "", dtype=object)

    def take(self, idx: I64) -> None:
        """Remove footprints ``idx`` from every kind's queue."""
        for kd in list(self.pending):
            rest = self.pending[kd][~np.isin(self.pending[kd], idx)]
            if len(rest):
                self.pending[kd] = rest
            else:
                del self.pending[kd]

    def push(self, kind: str, idx: I64 | list[int]) -> None:
        """Queue footprints ``idx`` for ``kind``."""
        old = self.pending.get(kind, np.zeros(0, np.int64))
        self.pending[kind] = np.concatenate([old, np.asarray(idx, dtype=np.int64)])

    def pop(self) -> tuple[str, I64]:
        """The next kind and its footprints (sorted, unique)."""
        kd, idx = next(iter(self.pending.items()))
        del self.pending[kd]
        return kd, np.unique(idx)  # subsets need footprints in ascending order

    def route(self, idx: I64, kind: str, status: str | np.ndarray, fallback: bool = True) -> None:
        """Send footprints ``idx`` to ``kind`` with a reason."""
        if not len(idx):
            return
        self.status[idx] = status
        if fallback:
            self.fallback[idx] = kind
        self.push(kind, idx)


def _build_kind(
    kd: str, fp: Footprints, idx: I64, q: _Queue
) -> tuple[Soup | None, Footprints, I64, B, B]:
    """The soup of kind ``kd`` over footprints ``fp`` (positions ``idx`` in the batch).
    Footprints the kind cannot take are routed on; returns ``(soup, the footprints whose
    corners the soup's ``pt_corner``/``face_corner`` number, idx of the soup's roofs,
    retry (roofs to rebuild as another kind), skeleton failed)``."""
    none = np.zeros(len(idx), dtype=bool)
    if kd == "flat0":
        return flat0_soup(fp), fp, idx, none, none
    if kd == "flat":
        return flat_soup(fp), fp, idx, none, none
    if kd == "skillion":
        return skillion_soup(fp), fp, idx, none, none
    if kd in ("pyramidal", "onion"):
        soup, ok = (pyramid_soup if kd == "pyramidal" else onion_soup)(fp)
        if (~ok).any() and kd == "onion":  # the banded onion on the skeleton
            q.push("onion~", idx[~ok])
        elif (~ok).any():
            st = np.where(fp.rings_per_face[~ok] > 1, "HasHole", "NotStarShaped")
            q.route(idx[~ok], "hipped", st)
        idx = idx[ok]
        return soup, fp, idx, np.zeros(len(idx), bool), np.zeros(len(idx), bool)
    if not skeleton_available():
        raise RuntimeError(
            f"RoofConstruction: pgcad._core.skeleton_batch is needed for {kd!r} roofs "
            "(rebuild the extension)"
        )
    weights = None
    if kd in GABLE_FAMILY:
        # footprints without a gable end go to the hipped member of the family straight
        # away (with all weights 1, their skeleton is the hipped one)
        w, found = edge_weights(fp)
        if not found.all():
            q.route(idx[~found], NO_GABLE[kd], "NoGableEnd")
            if not found.any():
                return None, fp, idx[:0], none[:0], none[:0]
            w = w[found[fp.cface]]
            fp = fp.subset(np.flatnonzero(found), kd)
            idx = idx[found]
        weights = (w, np.ones(len(idx), dtype=bool))
    soup, sk_status, found, broken = skeleton_soup(fp, weights)
    failed = sk_status >= 2
    retry = failed.copy()
    bad_hh = broken & ~failed
    q.status[idx[bad_hh]] = "Invalid"
    retry |= bad_hh
    q.status[idx[(sk_status == 1) & (q.status[idx] == "")]] = "Perturbed"
    nog = ~found & ~failed
    if nog.any() and kd in GABLE_FAMILY:
        # no gable end: the hipped member of the family
        q.status[idx[nog]] = "NoGableEnd"
        q.fallback[idx[nog]] = NO_GABLE[kd]
        retry |= nog
    return soup, fp, idx, retry, failed


def build_roofs(
    selected: ShapeList,
    roofs: list[Roof],
    label: dict[str, Any],
    inherit: bool = True,
) -> ShapeList:
    """Vectorized construction of roof shells (what :class:`~pgcad.RoofConstruction` runs).

    Parameters
    ----------
    selected : ShapeList
        ``k`` planar faces of one model (any orientation: roofs rise along the normal).
    roofs : list of Roof
        One :class:`~pgcad.roofs.params.Roof` per face.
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
    SHELL = int(ShapeType.SHELL)
    if k == 0:
        return ShapeList.of_type_range(m, SHELL, 0, 0)
    fr = local_frames(m, faces)
    fp_all = footprints_of(fr, roofs)
    kinds = np.array([r.kind for r in roofs], dtype=object)
    auto = np.fromiter((r.is_auto for r in roofs), dtype=bool, count=k)
    ctx = None
    if auto.any():  # ridge / downhill from context, on the footprints before any overhang
        ctx = context_directions(m, faces, fr, auto, kinds, default_directions(fp_all))
        chosen = np.isfinite(ctx.dirv[:, 0])
        fp_all.dirv[chosen] = ctx.dirv[chosen]
    overhang = np.array([float(r.overhang) for r in roofs])
    q = _Queue(kinds)
    # overhangs
    has_oh = overhang > 0
    if has_oh.any():
        new_uv, ok = overhang_offset(fp_all, overhang)
        use = has_oh & ok
        fp_all.uv = np.where(use[fr.cface][:, None], new_uv, fr.uv)
        q.status[has_oh & ~ok] = "OverhangDropped"
        has_oh = use
    exact = ~has_oh  # corners at the face's own points
    scale_all = scales(fp_all)
    # the weld radius of each roof: 1e-7 of its size, or the coordinate resolution of the
    # kernel's closedness test (quantized_ids, 1e-9 of the extent) at the face's distance
    # from the origin; each roof by itself, never by its batch
    height = fp_all.height
    extent = np.abs(fr.origin).max(axis=1) + 3.0 * scale_all + np.nan_to_num(height)
    radius_all = 2.0 * np.maximum(1e-7 * np.maximum(scale_all, 1e-3), 2e-9 * extent)
    fp_all.radius = radius_all
    # consecutive corners closer than that (duplicates; a mitred overhang closing a short
    # edge) would give zero-length edges and degenerate walls: merge them
    fp_all, merged = merge_close_corners(fp_all, radius_all)
    q.status[merged] = "MergedCorners"
    # zero heights: a flat roof of zero thickness
    zero = np.isfinite(height) & (height <= np.maximum(MIN_HEIGHT * scale_all, radius_all))
    if zero.any():
        q.take(np.flatnonzero(zero))
        q.route(np.flatnonzero(zero & (kinds != "flat")), "flat0", "ZeroHeight")
        q.route(np.flatnonzero(zero & (kinds == "flat")), "flat0", "ZeroHeight", fallback=False)
    soups: list[Soup] = []
    while q.pending:
        kd, idx = q.pop()
        fp = fp_all.subset(idx, kd)
        soup, fp, idx, retry, failed_sk = _build_kind(kd, fp, idx, q)
        if soup is None:
            continue
        fit_height(soup, height[idx])
        check = None
        radius = radius_all[idx]
        if kd not in ("flat", "flat0", "skillion", "pyramidal"):  # planes, fans: exact
            soup, check = planar(weld(soup, radius), scale_all[idx])
        if kd == "flat0":  # closed by construction (see flat0_soup), volume 0
            valid = np.ones(len(idx), dtype=bool)
        else:
            valid = validate(soup, len(idx), scale_all[idx], check) & ~retry
        bad = ~valid & ~retry
        if bad.any():
            st = q.status[idx[bad]]
            q.status[idx[bad]] = np.where(np.isin(st, ["", "MergedCorners"]), "Invalid", st)
        for ii in np.flatnonzero(~valid).tolist():
            g = int(idx[ii])
            if q.status[g] == "NoGableEnd" and kd in GABLE_FAMILY and q.fallback[g] != kd:
                want = q.fallback[g]
            else:
                want = NEXT_KIND[kd]
                if q.status[g] in ("", "Perturbed", "MergedCorners"):
                    q.status[g] = "SkeletonFailed" if failed_sk[ii] else "Invalid"
            assert want is not None  # flat0 is always valid
            q.fallback[g] = want
            q.push(want, [g])
        if not valid.all():
            soup = keep_roofs(soup, valid)
            idx = idx[valid]
        if len(idx):
            soup.pt_roof = idx[soup.pt_roof]
            soup.face_roof = idx[soup.face_roof]
            # footprint corners: batch-local -> global corner index
            src = fp.src
            soup.pt_corner = np.where(soup.pt_corner >= 0, src[np.maximum(soup.pt_corner, 0)], -1)
            soup.face_corner = np.where(
                soup.face_corner >= 0, src[np.maximum(soup.face_corner, 0)], -1
            )
            soups.append(soup)
    fallback = q.fallback
    for internal in ("flat0", "onion~"):  # internal kinds are labelled by their public name
        fallback = np.where(fallback == internal, public_kind(internal), fallback)
    out = Outcome(kinds, q.status, fallback, exact)
    shells = assemble(m, faces, concat_soups(soups), fr, out, label, inherit)
    if ctx is not None:
        label_choice(shells, auto, kinds, ctx, fp_all, fr)
    return shells
