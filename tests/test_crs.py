"""Local metric frames: default transverse Mercator, named CRS, round trips."""

from __future__ import annotations

import numpy as np
import pyproj
import pytest

from pgcad.crs import WGS84, Frame, crs_string, local_frame, tmerc_crs, transformer

HELSINKI = [24.92, 60.16, 24.96, 60.18]


def _lonlat_grid() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(1)
    return rng.uniform(24.92, 24.96, 500), rng.uniform(60.16, 60.18, 500)


def test_default_frame_is_tmerc_centred_on_data() -> None:
    f = local_frame(HELSINKI)
    assert f.crs == tmerc_crs(24.94, 60.17)
    assert f.crs.startswith("+proj=tmerc +lat_0=60.17 +lon_0=24.94 ")
    assert f.origin.tolist() == [0.0, 0.0, 0.0]
    xy = f.to_local([24.94], [60.17])
    assert np.abs(xy).max() < 1e-6
    # Scale 1 at the centre: 0.01 deg of latitude is ~1113 m.
    d = f.to_local([24.94, 24.94], [60.165, 60.175])
    assert abs((d[1, 1] - d[0, 1]) - 1113.0) < 5.0


def test_round_trip_local_world_lonlat() -> None:
    lon, lat = _lonlat_grid()
    for crs in (None, "EPSG:3067", "EPSG:32635"):
        f = local_frame(np.column_stack([lon, lat]), crs)
        xy = f.to_local(lon, lat)
        assert np.abs(xy).max() < 3000  # near the origin
        world = f.to_world(xy)
        lo, la = transformer(f.crs, WGS84).transform(world[:, 0], world[:, 1])
        assert np.abs(lo - lon).max() < 1e-6 and np.abs(la - lat).max() < 1e-6
        lo2, la2 = f.to_lonlat(xy[:, 0], xy[:, 1])
        assert np.abs(lo2 - lon).max() < 1e-9 and np.abs(la2 - lat).max() < 1e-9


def test_named_crs_origin_is_rounded_bbox_centre() -> None:
    f = local_frame(HELSINKI, "epsg:3067")
    assert f.crs == "EPSG:3067"
    assert f.origin[2] == 0.0 and np.all(f.origin == np.round(f.origin))
    t = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:3067", always_xy=True)
    px, py = t.transform(24.94, 60.17)
    xy = f.to_local([24.94], [60.17])[0]
    assert np.allclose(xy, [px - f.origin[0], py - f.origin[1]])
    assert np.abs(xy).max() < 50  # the bbox centre, up to the projection's curvature


def test_explicit_origin_and_source_crs() -> None:
    f = local_frame([0, 0, 1000, 1000], "EPSG:3067", origin=(500, 500), source_crs="EPSG:3067")
    assert f.identity
    assert f.to_local([600], [700]).tolist() == [[100.0, 200.0]]
    assert f.to_source([100.0], [200.0])[0].tolist() == [600.0]
    # A projected source with the default frame: centred tmerc.
    g = local_frame([2776000, 8437000, 2778000, 8439000], source_crs="EPSG:3857")
    assert g.crs.startswith("+proj=tmerc") and g.source_crs == "EPSG:3857"


def test_bad_crs_and_inputs() -> None:
    with pytest.raises(ValueError, match="geographic"):
        local_frame(HELSINKI, "EPSG:4326")
    with pytest.raises(ValueError, match="metres"):
        local_frame(HELSINKI, "EPSG:2227")  # US survey feet
    with pytest.raises(ValueError, match="finite"):
        local_frame(np.full((3, 2), np.nan))
    with pytest.raises(ValueError, match="origin"):
        local_frame(HELSINKI, "EPSG:3067", origin=[1.0])


def test_crs_string_and_apply() -> None:
    assert crs_string(pyproj.CRS.from_epsg(3857)) == "EPSG:3857"
    assert crs_string("  +proj=tmerc   +lat_0=1 +lon_0=2 ") == "+proj=tmerc +lat_0=1 +lon_0=2"

    class M:
        crs = None
        origin = np.zeros(3)

    m = M()
    Frame("EPSG:3067", np.array([1.0, 2.0, 3.0])).apply_to(m)
    assert m.crs == "EPSG:3067" and m.origin.tolist() == [1.0, 2.0, 3.0]
