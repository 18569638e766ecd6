"""pgcad._core.scope_bounds against the numpy it replaces in pgcad.scope.scopes: the
same bits (rounding order, signed zeros), any vertex order."""

from __future__ import annotations

import numpy as np
import pytest

from pgcad import _core


def _numpy_bounds(axes, anchor, pos, verts, owner):  # type: ignore[no-untyped-def]
    n = len(anchor)
    local = np.einsum("nij,nj->ni", axes[owner], pos[verts] - anchor[owner])
    lo, hi = np.full((n, 3), np.inf), np.full((n, 3), -np.inf)
    order = np.argsort(owner, kind="stable")
    o, loc = owner[order], local[order]
    if len(o):
        starts = np.flatnonzero(np.r_[True, o[1:] != o[:-1]])
        lo[o[starts]] = np.minimum.reduceat(loc, starts)
        hi[o[starts]] = np.maximum.reduceat(loc, starts)
    return lo, hi


@pytest.mark.parametrize("seed", range(6))
def test_bounds_bitwise_as_numpy(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, p, c = 50, 300, 400
    q, _ = np.linalg.qr(rng.normal(size=(n, 3, 3)))
    axes = np.ascontiguousarray(q)
    axes[::3] = np.eye(3)  # axis-aligned frames: products of exact zeros (signed)
    axes[1::3, 2] = [0.0, -0.0, 1.0]
    pos = np.round(rng.normal(size=(p, 3)), 1 if seed % 2 else 6)
    anchor = pos[rng.integers(0, p, n)].copy()  # vertices on the anchor: zero offsets
    verts = rng.integers(0, p, c)
    owner = rng.integers(0, n - 5, c)  # the last shapes own no vertex
    lo, hi = _core.scope_bounds(axes.reshape(-1), anchor.reshape(-1), pos.reshape(-1),
                                verts, owner)  # fmt: skip
    want_lo, want_hi = _numpy_bounds(axes, anchor, pos, verts, owner)
    for got, want in ((lo.reshape(n, 3), want_lo), (hi.reshape(n, 3), want_hi)):
        assert np.array_equal(got, want)
        assert (np.signbit(got) == np.signbit(want)).all()


def test_bad_ids_are_named() -> None:
    eye, zero = np.eye(3).reshape(-1), np.zeros(3)
    with pytest.raises(ValueError, match=r"^verts"):
        _core.scope_bounds(eye, zero, zero, np.array([1]), np.array([0]))
    with pytest.raises(ValueError, match=r"^owner"):
        _core.scope_bounds(eye, zero, zero, np.array([0]), np.array([3]))
