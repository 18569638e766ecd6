"""The Rust core's ring extents and fan vector areas are the numpy sums, bit for bit."""

from __future__ import annotations

import numpy as np

from pgcad import _core


def _numpy_extents(p: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    out = np.zeros(len(lengths))
    nz = lengths > 0
    starts = (np.cumsum(lengths) - lengths)[nz]
    ext = np.maximum.reduceat(p, starts, axis=0) - np.minimum.reduceat(p, starts, axis=0)
    out[nz] = np.maximum(np.maximum(ext[:, 0], ext[:, 1]), ext[:, 2])
    return out


def _numpy_fan(p: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    R = len(lengths)
    start = np.cumsum(lengths) - lengths
    ring = np.repeat(np.arange(R), lengths)
    nxt = np.arange(1, len(p) + 1)
    ends = np.cumsum(lengths)
    nz = lengths > 0
    nxt[ends[nz] - 1] = start[nz]
    x, y, z = (p[:, i] for i in range(3))
    f = start[ring]
    ax, ay, az = x - x[f], y - y[f], z - z[f]
    bx, by, bz = ax[nxt], ay[nxt], az[nxt]
    va = np.zeros((R, 3))
    va[:, 0] = np.bincount(ring, ay * bz - az * by, R)
    va[:, 1] = np.bincount(ring, az * bx - ax * bz, R)
    va[:, 2] = np.bincount(ring, ax * by - ay * bx, R)
    return va.reshape(-1)


def test_extents_and_fan_areas_are_the_numpy_ones() -> None:
    rng = np.random.default_rng(5)
    for flat in (True, False):
        lengths = rng.integers(0, 12, 400)
        p = rng.uniform(-1, 1, (int(lengths.sum()), 3)) * rng.choice([1e-3, 1, 1e3, 4e6], 1)
        p += rng.uniform(-5e5, 5e5, 3)  # far from the origin, as world coordinates
        if flat:
            p[:, 2] = 12.5
        flat_p = np.ascontiguousarray(p).reshape(-1)
        ext = _core.ring_extents(flat_p, lengths)
        assert ext.tobytes() == _numpy_extents(p, lengths).tobytes()
        fan = _core.ring_fan_areas(flat_p, lengths)
        assert fan.tobytes() == _numpy_fan(p, lengths).tobytes()
        assert (fan.reshape(-1, 3)[lengths == 0] == 0).all()
