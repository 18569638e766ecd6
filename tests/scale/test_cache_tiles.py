"""The tile cache's pre-pass: the Rust core's cut of a PBF file into tiles is the cut
made of the extract in numpy (the boxes of :func:`feature_bounds` against the tiles'),
and the cache stores the extract as :func:`store_extract` does."""

from __future__ import annotations

import filecmp

import numpy as np
import pytest

import pgcad.data
from pgcad.io.osm.extract import feature_bounds, take_features
from pgcad.io.osm.pbf import read_extract, read_extract_tiles
from pgcad.io.osm.stored import store_extract
from pgcad.scale import plan
from pgcad.scale.cache import build_cache, tile_pairs
from pgcad.scale.tiles import CACHE_FEATURES, lonlat_bounds

DEMO = pgcad.data.demo_path()


def _reference(x: dict, boxes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """The cut in numpy: the row order (by first tile, file order within, rows in no tile
    last), the tiles' rows in that order, the tiles' starts, the rows with no location."""
    b = feature_bounds(x)
    fi, ti = tile_pairs(b, boxes)
    n = len(x["id"])
    first = np.full(n, len(boxes), dtype=np.int64)
    first[fi[::-1]] = ti[::-1]
    order = np.argsort(first, kind="stable")
    at = np.empty(n, dtype=np.int64)
    at[order] = np.arange(n)
    starts = np.searchsorted(ti, np.arange(len(boxes) + 1))
    return order, at[fi], starts, int((~np.isfinite(b).all(axis=1)).sum())


def _boxes(x: dict, k: int, seed: int) -> np.ndarray:
    """``k`` random boxes over the extract, and one touching a feature's box."""
    b = feature_bounds(x)
    lo, hi = np.nanmin(b[:, :2], axis=0), np.nanmax(b[:, 2:], axis=0)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(k):
        p, q = rng.uniform(lo, hi), rng.uniform(lo, hi)
        out.append([*np.minimum(p, q), *np.maximum(p, q)])
    f = b[np.flatnonzero(np.isfinite(b).all(axis=1))[3]]
    out.append([f[2], f[3], f[2] + 0.01, f[3] + 0.01])  # touching one corner
    return np.array(out)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_cores_cut_is_the_numpy_cut(seed):
    x = read_extract(DEMO, coded=True)
    boxes = _boxes(x, 9, seed)
    order, rows, starts, unlocated = _reference(x, boxes)
    y = read_extract_tiles(DEMO, boxes)
    assert y["tile_rows"].dtype == np.int32
    assert y["tile_rows"].tolist() == rows.tolist()
    assert y["tile_starts"].tolist() == starts.tolist()
    assert y["unlocated"] == unlocated > 0
    want = take_features(x, order)
    for k in ("kind", "id", "closed", "n_nodes", "missing", "cut", "assembled",
              "tag_offsets", "key_codes", "value_codes", "point_offsets", "coords_e7",
              "ring_feature", "ring_offsets", "ring_coords_e7"):  # fmt: skip
        assert np.array_equal(np.asarray(y[k]).reshape(-1), np.asarray(want[k]).reshape(-1)), k
    assert y["strings"] == x["strings"]


def test_the_cache_stores_what_store_extract_stores(tmp_path):
    jobs = plan(DEMO, "unused", tile_size=400.0)
    folder, index = build_cache(jobs, tmp_path / "c")
    x = read_extract(DEMO, coded=True)
    boxes = np.array([lonlat_bounds(j.crs, j.origin, j.grid.read_bounds(j.key)) for j in jobs])
    order, rows, starts, unlocated = _reference(x, boxes)
    store_extract(tmp_path / "ref.arrays", x, order=order, tile_rows=rows.astype(np.int32))
    assert filecmp.cmp(folder / CACHE_FEATURES, tmp_path / "ref.arrays", shallow=False)
    assert index["unlocated"] == unlocated and index["features"] == len(x["id"])
    assert [index["tiles"][j.name] for j in jobs] == [
        starts[t : t + 2].tolist() for t in range(len(jobs))
    ]
