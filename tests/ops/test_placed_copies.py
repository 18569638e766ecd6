"""placed_copies: bulk asset copies against the generic copy, mirrored ones included."""

from __future__ import annotations

import numpy as np
import pytest

import pgcad
from pgcad import ShapeType
from pgcad.assets import balcony, door, window_frame
from pgcad.copying import copy_shapes
from pgcad.geometry import face_geometry, shell_defect
from pgcad.ops.insert import import_shapes, placed_copies

T = ShapeType


def _matrices(k, seed):
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.normal(size=(k, 3, 3)))
    mats = np.zeros((k, 4, 4))
    mats[:, :3, :3] = q * rng.uniform(0.3, 3.0, (k, 1, 3))  # rotations (some mirrored), scales
    mats[:, :3, 3] = rng.uniform(-50, 50, (k, 3))
    mats[:, 3, 3] = 1.0
    mats[::2, :3, 0] *= -1.0  # every other copy mirrored
    return mats


@pytest.mark.parametrize("make", [window_frame, lambda: window_frame(seated=True), door, balcony])
def test_copies_equal_the_generic_copy(make):
    asset = make()
    m = asset.model
    mats = _matrices(7, 3)
    assert (np.linalg.det(mats[:, :3, :3]) < 0).any() and (np.linalg.det(mats[:, :3, :3]) > 0).any()
    fast = placed_copies(asset, mats)
    slow = copy_shapes(asset[np.tile(np.arange(len(asset)), 7)], np.repeat(mats, len(asset), 0))
    assert fast.types.tolist() == slow.types.tolist()
    ff, sf = fast.unfold(T.FACE), slow.unfold(T.FACE)
    assert len(ff) == len(sf)

    def stored(f):
        return m.f_normal.view()[f], m.f_area.view()[f], m.f_centroid.view()[f]

    fresh = face_geometry(m, ff.indices)  # from the stored rings
    for a, b, c in zip(stored(ff.indices), fresh, stored(sf.indices), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-9)
        np.testing.assert_allclose(a, c, atol=1e-9)
    for a, b in zip(fast, slow, strict=True):
        if a.type == T.SHELL and b.is_closed:
            assert a.is_closed and shell_defect(m, a.index) is None
            assert a.volume == pytest.approx(b.volume, rel=1e-9)
    # the copies share their points as the asset does
    assert len(fast.unfold(T.VERTEX)) == 7 * len(asset.unfold(T.VERTEX))


def test_an_imported_asset_shares_its_points():
    with pgcad.Model() as m:
        asset = import_shapes(window_frame(seated=True), m)  # rebuilt corner by corner
        copies = placed_copies(asset, _matrices(3, 1))
    assert len(asset.unfold(T.VERTEX)) == 44
    assert len(copies.unfold(T.VERTEX)) == 3 * 20 and len(copies.unfold(T.FACE)) == 27
