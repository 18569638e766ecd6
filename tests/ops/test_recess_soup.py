"""``pgcad._core.recess_soup``: bitwise the numpy steps the facade's recess soup was
computed with (points, reveal and back normals, areas, centroids, corners, edges)."""

from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad._arrays import offsets_from_lengths
from pgcad.geometry import cross


def _numpy_soup(frame, wall, x0, x1, y0, y1, depth, no_bottom):
    """The former numpy steps of ``pgcad.ops.facade._facade``."""
    npn = len(wall)
    local = np.zeros((4 * npn, 3))
    local[:, 0] = np.stack([x0, x1, x1, x0], 1).ravel()
    local[:, 1] = np.stack([y0, y0, y1, y1], 1).ravel()
    P = _core.frame_points(local.reshape(-1), np.repeat(wall, 4), frame.reshape(-1))
    P = P.reshape(npn, 4, 3)
    Q = P - (depth[:, None] * frame[wall, 3])[:, None, :]
    keep = np.ones((npn, 4), dtype=bool)
    keep[:, 0] = ~no_bottom
    rv_pane, rv_side = np.nonzero(keep)
    i0, i1 = rv_side, (rv_side + 1) % 4
    fp, fq = P.reshape(-1, 3), Q.reshape(-1, 3)
    p0, p1 = fp[4 * rv_pane + i0], fp[4 * rv_pane + i1]
    q1, q0 = fq[4 * rv_pane + i1], fq[4 * rv_pane + i0]
    va = 0.5 * cross(q1 - p0, q0 - p1)
    area = np.sqrt(np.einsum("ij,ij->i", va, va))
    base = 8 * rv_pane
    corners = np.concatenate([
        np.stack([base + i0, base + i1, base + 4 + i1, base + 4 + i0], 1).ravel(),
        (8 * np.arange(npn)[:, None] + 4 + np.arange(4)).ravel(),
    ])  # fmt: skip
    nrm = np.concatenate([va / np.maximum(area, 1e-300)[:, None], frame[wall, 3]])
    areas = np.concatenate([area, (x1 - x0) * (y1 - y0)])
    cen = np.concatenate(
        [0.25 * (p0 + p1 + q1 + q0), 0.25 * (Q[:, 0] + Q[:, 1] + Q[:, 2] + Q[:, 3])]
    )
    pts = np.concatenate([P, Q], axis=1).reshape(-1)
    return pts, nrm.reshape(-1), areas, cen.reshape(-1), corners, rv_pane, rv_side


# the former numpy numbering of the soup's edges (pgcad.ops.facade._recess_edges)
#: The 12 edges of a recess (pane points P0..P3 = 0..3, Q0..Q3 = 4..7) as point
#: pairs, sorted as ``pgcad._core.ring_edges`` numbers them; and per ring side (the
#: reveals of sides 0..3, then the back) the edge of each of its 4 corners.
_RECESS_EDGES = np.array(
    [[0, 1], [0, 3], [0, 4], [1, 2], [1, 5], [2, 3], [2, 6], [3, 7], [4, 5], [4, 7],
     [5, 6], [6, 7]], dtype=np.int64,
)  # fmt: skip
_RECESS_CORNER_EDGES = np.array(
    [[0, 4, 8, 2], [3, 6, 10, 4], [5, 7, 11, 6], [1, 2, 9, 7], [8, 10, 11, 9]], dtype=np.int64
)


def _numpy_edges(no_bottom: NDArray[np.bool_]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The distinct edges (point pairs, ``(e, 2)``) of the recess soup and the edge of each
    of its corners, numbered as ``pgcad._core.ring_edges`` would number them (by point
    pair), without the search: the soup holds the reveals of every pane (sides 0..3 in
    order; no bottom reveal where ``no_bottom``), then a back per pane; pane ``i`` owns
    points ``8 i .. 8 i + 7``, and lacks edge P0-P1 where it has no bottom reveal.
    Written pane by pane in full, then the missing rows squeezed out in place."""
    npn = len(no_bottom)
    gone = np.flatnonzero(no_bottom)
    pairs = np.empty((npn, 12, 2), dtype=np.int64)
    # a pane's 24 numbers in one inner loop (a (1, 12, 2) pattern loops over pairs)
    base = (8 * np.arange(npn, dtype=np.int64))[:, None]
    np.add(_RECESS_EDGES.reshape(1, 24), base, out=pairs.reshape(npn, 24))
    pairs_kept = _squeeze_rows(pairs.reshape(-1, 2), 12 * gone)
    # the first edge of each pane, less one where P0-P1 is missing (the pattern's
    # numbers count it)
    shift = offsets_from_lengths(np.where(no_bottom, 11, 12))[:-1] - no_bottom
    nr = 4 * npn - len(gone)
    out = np.empty(4 * (4 * npn + npn), dtype=np.int64)
    rv = out[: 16 * npn].reshape(npn, 16)
    np.add(_RECESS_CORNER_EDGES[:4].reshape(1, 16), shift[:, None], out=rv)
    _squeeze_rows(out[: 16 * npn].reshape(-1, 4), 4 * gone)
    bk = out[4 * nr : 4 * nr + 4 * npn].reshape(npn, 4)
    np.add(_RECESS_CORNER_EDGES[4][None, :], shift[:, None], out=bk)
    return pairs_kept, out[: 4 * (nr + npn)]


def _squeeze_rows(a: NDArray[Any], drop: NDArray[np.int64]) -> NDArray[Any]:
    """``a`` without the rows ``drop`` (sorted, distinct), moved up in place (a copy
    per stretch between dropped rows: they are few); the first ``len(a) - len(drop)``
    rows of ``a``."""
    bounds = [*drop.tolist(), len(a)]
    for j in range(len(drop)):
        lo, hi = bounds[j] + 1, bounds[j + 1]
        if hi > lo:
            a[lo - j - 1 : hi - j - 1] = a[lo:hi]
    return a[: len(a) - len(drop)]


def test_bitwise_the_numpy_steps():
    rng = np.random.default_rng(7)
    k, n = 40, 500
    frame = rng.normal(size=(k, 4, 3)) * rng.uniform(0.1, 1000, size=(k, 1, 1))
    frame[:, 0] += rng.uniform(-3e5, 3e5, size=(k, 3))  # UTM-sized origins
    wall = rng.integers(0, k, n)
    x0 = rng.uniform(0, 20, n)
    x1 = x0 + rng.uniform(0.5, 3, n)
    y0 = np.where(rng.random(n) < 0.2, 0.0, rng.uniform(0, 20, n))
    y1 = y0 + rng.uniform(0.5, 3, n)
    depth = rng.choice([0.2, 0.3], n)
    no_bottom = (y0 == 0.0) & (rng.random(n) < 0.8)
    want = _numpy_soup(frame, wall, x0, x1, y0, y1, depth, no_bottom)
    pts = np.empty(24 * n)
    got = _core.recess_soup(
        frame.reshape(-1), wall, x0, x1, y0, y1, depth, no_bottom.astype(np.int64), pts
    )
    assert np.array_equal(pts.view(np.int64), want[0].view(np.int64))
    want = (*want, *(a.ravel() for a in _numpy_edges(no_bottom)))
    for g, w in zip(got, want[1:], strict=True):
        assert g.dtype == w.dtype
        assert np.array_equal(g.view(np.int64), np.asarray(w).view(np.int64))
    assert len(got[4]) == 4 * n - int(no_bottom.sum())
