"""Local metric frames: default UTM zone (an EPSG code), named CRS, custom PROJ, round trips."""

from __future__ import annotations

import numpy as np
import pyproj
import pytest

from pgcad.crs import (
    WGS84,
    Frame,
    crs_string,
    is_projected_metric,
    local_frame,
    metric_crs,
    tmerc_crs,
    transformer,
    utm_crs,
)

HELSINKI = [24.92, 60.16, 24.96, 60.18]


def _lonlat_grid() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(1)
    return rng.uniform(24.92, 24.96, 500), rng.uniform(60.16, 60.18, 500)


def test_default_frame_is_the_utm_zone_of_the_data() -> None:
    f = local_frame(HELSINKI)
    assert f.crs == "EPSG:32635"
    t = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:32635", always_xy=True)
    cx, cy = t.transform(24.94, 60.17)
    # world = local + origin; the origin is the bbox centre rounded to whole metres
    assert f.origin[2] == 0.0 and np.all(f.origin == np.round(f.origin))
    assert np.abs(f.origin[:2] - [cx, cy]).max() < 60
    xy = f.to_local([24.94], [60.17])[0]
    assert np.allclose(xy + f.origin[:2], [cx, cy])
    # UTM scale near the central meridian (27 E): 0.9996-ish, lengths true to 0.1 %
    d = f.to_local([24.94, 24.94], [60.165, 60.175])
    assert abs((d[1, 1] - d[0, 1]) / 1113.0 - 1.0) < 2e-3
    for lon, lat, code in [
        (-122.27, 37.8, 32610),  # Oakland
        (151.2, -33.9, 32756),  # Sydney: south
        (-0.1, 51.5, 32630),  # London, just west of Greenwich
        (5.3, 60.4, 32632),  # Bergen: the widened 32V
        (15.6, 78.2, 32633),  # Longyearbyen: Svalbard's 33X
        (179.9, 0.0, 32660),
        (-180.0, 0.0, 32601),
    ]:
        assert utm_crs(lon, lat) == f"EPSG:{code}"
        if abs(lon) < 179:
            assert local_frame([lon - 0.01, lat - 0.01, lon + 0.01, lat + 0.01]).crs == (
                f"EPSG:{code}"
            )
    assert utm_crs(10, 85) == "EPSG:5041" and utm_crs(10, -85) == "EPSG:5042"
    with pytest.raises(ValueError, match="no UTM zone"):
        utm_crs(float("nan"), 0)
    with pytest.raises(ValueError, match="no UTM zone"):
        utm_crs(0, 91)


def test_custom_proj_frame_stays_possible() -> None:
    f = local_frame(HELSINKI, tmerc_crs(24.94, 60.17), origin=(0, 0))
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
    # A projected, true-to-scale source keeps its CRS as the world frame.
    g = local_frame([380000, 6670000, 390000, 6680000], source_crs="EPSG:3067")
    assert g.crs == "EPSG:3067" and g.origin.tolist() == [385000.0, 6675000.0, 0.0]
    # Web Mercator is projected and metric but 2x too large at 60 N: UTM instead.
    h = local_frame([2776000, 8437000, 2778000, 8439000], source_crs="EPSG:3857")
    assert h.crs == "EPSG:32635" and h.source_crs == "EPSG:3857"
    # US survey feet: not metric, UTM instead
    k = local_frame([6050000, 2110000, 6060000, 2120000], source_crs="EPSG:2227")
    assert k.crs == "EPSG:32610"


def test_metric_crs_checks() -> None:
    assert metric_crs("epsg:3067") == "EPSG:3067" and is_projected_metric("EPSG:32635")
    assert not is_projected_metric("EPSG:4326") and not is_projected_metric("EPSG:2227")
    with pytest.raises(ValueError, match="unknown CRS"):
        metric_crs("EPSG:999999")
    with pytest.raises(ValueError, match="geographic"):
        metric_crs("EPSG:4979")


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


def test_read_crs_override_and_default() -> None:
    import pgcad.data
    import pgcad.io
    from pgcad.city.generate import DEMO_CENTRE, square_bbox

    box = square_bbox(DEMO_CENTRE, 1)
    default = pgcad.io.read(pgcad.data.demo_path(), bbox=box)
    assert default.model.crs == "EPSG:32635"
    named = pgcad.io.read(pgcad.data.demo_path(), bbox=box, crs="EPSG:3067")
    assert named.model.crs == "EPSG:3067"
    # TM35FIN is UTM 35 on ETRS89: the same frame to a few decimetres, same shapes
    assert np.abs(named.model.origin - default.model.origin).max() < 2.0
    assert np.allclose(named.areas, default.areas, rtol=1e-6)
    custom = pgcad.io.read(pgcad.data.demo_path(), bbox=box, crs=tmerc_crs(*DEMO_CENTRE))
    assert custom.model.crs.startswith("+proj=tmerc")
    # UTM's scale near 25 E is 0.99976: areas 0.05 % below the true-scale tmerc's
    ratio = default.areas.sum() / custom.areas.sum()
    assert 0.9993 < ratio < 0.9997


def test_writer_that_cannot_state_a_custom_frame_suggests_crs(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import pgcad.data
    import pgcad.io
    from pgcad.city import run
    from pgcad.city.generate import DEMO_CENTRE, square_bbox

    with pytest.raises(pgcad.io.FormatError, match=r"--crs EPSG:XXXX"):
        run(
            pgcad.data.demo_path(),
            tmp_path / "x.city.json",
            bbox=square_bbox(DEMO_CENTRE, 1),
            crs=tmerc_crs(*DEMO_CENTRE),
        )
    assert list(tmp_path.iterdir()) == []


def test_grid_north_is_the_meridian_convergence() -> None:
    from pgcad.crs import grid_north

    t = transformer(WGS84, "EPSG:32635")
    assert abs(grid_north("EPSG:32635", t.transform(27.0, 45.0))) < 1e-6  # central meridian
    # West of the central meridian, north: true north leans east of grid north, by about
    # (lon - lon0) * sin(lat); east of it, west; south of the equator the other way round.
    g = grid_north("EPSG:32635", t.transform(24.94, 60.17))
    assert g > 0 and abs(g - 2.06 * np.sin(np.radians(60.17))) < 0.02
    assert grid_north("EPSG:32635", t.transform(29.0, 60.17)) < 0
    south = transformer(WGS84, "EPSG:32735").transform(25.0, -30.0)
    assert grid_north("EPSG:32735", south) < 0
    assert grid_north(tmerc_crs(24.94, 60.17)) == pytest.approx(0.0, abs=1e-9)
