"""The import's point passes: each distinct point projected once, CSR gathers of points
in the Rust core (:func:`pgcad._arrays.csr_gather`), and closed rings opened in one pass:
the same values as before."""

from __future__ import annotations

import numpy as np
import pytest

from pgcad import _core
from pgcad._arrays import csr_gather
from pgcad.build import faces_from_xy_rings
from pgcad.crs import local_frame, transformer
from pgcad.model import Model


def test_to_local_projects_each_distinct_point_once_with_the_same_values() -> None:
    rng = np.random.default_rng(1)
    lon = 24.9 + rng.integers(0, 50, 5000) * 1e-4
    lat = 60.1 + rng.integers(0, 50, 5000) * 1e-4
    lon[7], lat[7] = np.nan, np.nan  # a missing node
    f = local_frame([24.9, 60.1, 24.91, 60.11], "EPSG:32635")
    got = f.to_local(lon, lat)
    wx, wy = transformer(f.source_crs, f.crs).transform(lon, lat)
    want = np.column_stack([wx - f.origin[0], wy - f.origin[1]])
    np.testing.assert_array_equal(got, want)
    assert got.shape == (5000, 2) and got.flags.c_contiguous


def test_distinct_points_tells_zero_signs_apart() -> None:
    first, inv = _core.distinct_points(np.array([0.0, 1.0, -0.0, 1.0, 0.0, 1.0]))
    assert first.tolist() == [0, 1] and inv.tolist() == [0, 1, 0]


@pytest.mark.parametrize("dtype", [np.float64, np.int32])
def test_csr_gather_of_points_gives_each_rows_points(dtype: type) -> None:
    rng = np.random.default_rng(2)
    off = np.r_[0, np.cumsum(rng.integers(0, 6, 300))].astype(np.int64)
    pts = (rng.random((int(off[-1]), 2)) * 1000).astype(dtype)
    rows = rng.permutation(300)[:200]
    want = np.concatenate([pts[off[r] : off[r + 1]] for r in rows])
    want_owner = np.repeat(np.arange(len(rows)), off[rows + 1] - off[rows])
    g, owner = csr_gather(off, pts, rows)  # the core's one pass (C-ordered points)
    assert g.dtype == dtype and g.shape == want.shape
    np.testing.assert_array_equal(g, want)
    np.testing.assert_array_equal(owner, want_owner)
    # a strided array takes the numpy path, with the same result
    g2, owner2 = csr_gather(off, np.asfortranarray(pts), rows)
    np.testing.assert_array_equal(g2, want)
    np.testing.assert_array_equal(owner2, want_owner)
    empty, no_owner = csr_gather(off, pts, np.zeros(0, np.int64))
    assert empty.shape == (0, 2) and empty.dtype == dtype and len(no_owner) == 0


def test_faces_from_xy_rings_reads_flipped_rings_from_their_closing_point() -> None:
    cw = np.array([[0, 0], [0, 2], [2, 2], [2, 0], [0, 0]], float)  # turned
    ccw = cw[::-1] + 5
    fs = faces_from_xy_rings(np.vstack([cw, ccw]), [5, 5], [0, 1], 2, model=Model())
    assert fs.areas.tolist() == [4.0, 4.0]
    m = fs.model
    first = m.pos.view()[m.w_v.view()[m.w_voff.view()[m.f_w.view()[m.f_woff.view()[fs.indices]]]]]
    # the turned ring starts at its closing point, as numpy's gather gave it
    assert first[:, :2].tolist() == [[0.0, 0.0], [5.0, 5.0]]


def test_tag_columns_at_rows_are_the_columns_of_the_dicts() -> None:
    from pgcad.io.osm.tags import TagRows

    rng = np.random.default_rng(3)
    for trial in range(200):
        lens = rng.integers(0, 5, 120)
        off = np.r_[0, np.cumsum(lens)].astype(np.int64)
        kc = np.concatenate([rng.choice(30, n, replace=False) for n in lens]).astype(np.int64)
        if trial % 5 == 0:  # a key twice in a row: the dicts keep its last value
            kc[1] = kc[0]
        vc = rng.integers(0, 30, len(kc)).astype(np.int64)
        t = TagRows(off, kc, vc, [f"t{i}" for i in range(30)])
        rows = rng.integers(0, 120, 150)
        got, want = t.columns(rows), t._dict_columns(rows)
        assert list(got) == list(want)
        for k, c in got.items():
            assert c.codes.dtype == np.int32
            assert c.codes.tolist() == want[k].codes.tolist() and c.cats == want[k].cats
