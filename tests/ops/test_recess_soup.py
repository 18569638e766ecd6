"""``pgcad._core.recess_soup``: bitwise the numpy steps the facade's recess soup was
computed with (points, reveal and back normals, areas, centroids, corners)."""

import numpy as np

from pgcad import _core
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
    for g, w in zip(got, want[1:], strict=True):
        assert g.dtype == w.dtype
        assert np.array_equal(g.view(np.int64), np.asarray(w).view(np.int64))
    assert len(got[4]) == 4 * n - int(no_bottom.sum())
