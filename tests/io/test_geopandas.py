"""GeoPandas / shapely / trimesh bridges: round trips keep areas, CRS and label columns."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import pgcad
import pgcad.io
from pgcad.io import FormatError
from pgcad.shapetype import ShapeType

gpd = pytest.importorskip("geopandas", reason="geopandas (pgcad[geo]) is not installed")

X0, Y0 = 385_000.0, 6_672_000.0  # Helsinki in EPSG:3067 / UTM 35N metres


def blocks(crs: str | None = "EPSG:3067") -> gpd.GeoDataFrame:
    holed = shapely.Polygon(
        [(X0, Y0), (X0 + 30, Y0), (X0 + 30, Y0 + 20), (X0, Y0 + 20)],
        [[(X0 + 10, Y0 + 5), (X0 + 20, Y0 + 5), (X0 + 20, Y0 + 15), (X0 + 10, Y0 + 15)]],
    )
    twin = shapely.MultiPolygon(
        [shapely.box(X0 + 50, Y0, X0 + 60, Y0 + 10), shapely.box(X0 + 70, Y0, X0 + 75, Y0 + 8)]
    )
    return gpd.GeoDataFrame(
        {
            "name": ["court", "twins", "plain"],
            "levels": [4, 2, None],
            "h": [12.5, 6.0, 9.0],
            "use": ["Building", "Building", "Block"],
        },
        geometry=[holed, twin, shapely.box(X0 + 100, Y0, X0 + 112, Y0 + 9)],
        crs=crs,
    )


def test_projected_crs_is_kept_and_round_trip_keeps_areas_and_columns() -> None:
    gdf = blocks()
    shapes = pgcad.io.from_geodataframe(gdf, kind="use", height="h")
    assert shapes.model.crs == "EPSG:3067"
    assert len(shapes) == 4 and set(shapes.types.tolist()) == {int(ShapeType.FACE)}
    back = shapes.to_geodataframe()
    assert back.crs.to_epsg() == 3067
    # the multipolygon's parts are two faces with the row's labels
    assert back["name"].tolist() == ["court", "twins", "twins", "plain"]
    assert back["Kind"].tolist() == ["Building", "Building", "Building", "Block"]
    assert back["height"].tolist() == [12.5, 6.0, 6.0, 9.0]
    lv = back["levels"].tolist()
    assert lv[:3] == [4, 2, 2] and np.isnan(lv[3])
    by_name = back.dissolve("name").area
    np.testing.assert_allclose(by_name[gdf["name"]].to_numpy(), gdf.area.to_numpy(), rtol=1e-12)
    # same places, not only the same areas
    for g, want in zip(back.dissolve("name").geometry[gdf["name"]], gdf.geometry, strict=True):
        assert shapely.force_2d(g).symmetric_difference(want).area < 1e-6
    # and back again: a second import reads the first export the same way
    again = pgcad.io.read(back, kind="Kind")
    np.testing.assert_allclose(again.areas, shapes.areas)
    assert again.label_values("name").tolist() == back["name"].tolist()


def test_geographic_data_gets_a_metric_frame() -> None:
    gdf = blocks().to_crs("EPSG:4326")
    shapes = pgcad.io.from_geodataframe(gdf, kind="Building")
    import pyproj

    assert pyproj.CRS.from_user_input(shapes.model.crs).is_projected
    np.testing.assert_allclose(sorted(shapes.areas), sorted([500.0, 100.0, 40.0, 108.0]), rtol=2e-3)
    back = shapes.to_geodataframe()
    assert back.to_crs("EPSG:3067").area.sum() == pytest.approx(748.0, rel=1e-4)


def test_read_dispatches_a_geodataframe_and_kind_height_constants() -> None:
    shapes = pgcad.io.read(blocks(), kind="Building", height=7.0)
    assert set(shapes.label_values("Kind").tolist()) == {"Building"}
    assert set(shapes.label_values("height").tolist()) == {7.0}


def test_buildings_from_a_geodataframe_get_their_heights() -> None:
    from pgcad.city.generate import generate

    gdf = blocks()[lambda d: d["use"] == "Building"]
    city = generate(pgcad.io.from_geodataframe(gdf, kind="Building", height="h"))
    bldg = city.groups["buildings"]
    assert len(bldg) == 3
    tops = sorted(round(float(pgcad.ShapeList([s]).bbox[1][2]), 3) for s in bldg)
    assert tops == [6.0, 6.0, 12.5]


def test_footprints_of_shells_and_faces_rows() -> None:
    faces = pgcad.io.from_geodataframe(blocks(), kind="use", height="h")
    shells = pgcad.FaceExtrusion("E", faces).set_value(pgcad.F.label("height")).apply()
    shells = shells.of_type(ShapeType.SHELL)
    feet = shells.to_geodataframe()
    assert feet["pgcad_type"].tolist() == ["SHELL"] * 4
    np.testing.assert_allclose(feet.area.to_numpy(), faces.areas)
    per_face = shells.to_geodataframe(faces=True)
    assert len(per_face) == len(shells.unfold(ShapeType.FACE))
    assert set(per_face["pgcad_owner"]) == set(feet["pgcad_id"])
    assert set(per_face["name"]) == {"court", "twins", "plain"}  # the shell's labels
    assert per_face.geometry.has_z.all()


def test_to_shapely_and_trimesh_and_geo_interface() -> None:
    faces = pgcad.io.from_geodataframe(blocks(), height="h")
    g = faces.to_shapely()
    assert [x.geom_type for x in g] == ["Polygon"] * 4
    assert len(g[0].interiors) == 1
    local = faces.to_shapely(world=False)
    assert shapely.get_coordinates(local).max() < 200
    f = faces[0]
    assert shapely.geometry.shape(f).equals(g[0])
    pytest.importorskip("trimesh", reason="trimesh is not installed")
    shells = pgcad.FaceExtrusion("E", faces).set_value(pgcad.F.label("height")).apply()
    tm = shells.of_type(ShapeType.SHELL).to_trimesh()
    assert tm.is_watertight
    want = float(np.sum(faces.areas * faces.label_values("height").astype(float)))
    assert float(tm.volume) == pytest.approx(want, rel=1e-9)
    assert tm.metadata["crs"] == "EPSG:3067"


def test_kind_is_guessed_and_reported() -> None:
    gdf = gpd.GeoDataFrame(
        {"building": ["yes", None], "highway": [None, "residential"]},
        geometry=[
            shapely.box(X0, Y0, X0 + 10, Y0 + 10),
            shapely.LineString([(X0, Y0 - 5), (X0 + 40, Y0 - 5)]),
        ],
        crs="EPSG:3067",
    )
    shapes = pgcad.io.read(gdf)
    assert shapes.label_values("Kind").tolist() == ["Building", "RoadCenterline"]
    report = str(shapes.model.meta["import_report"])
    assert "kind guessed" in report


def test_without_crs_coordinates_are_kept() -> None:
    shapes = pgcad.io.from_geodataframe(blocks(crs=None))
    assert shapes.model.crs is None
    back = shapes.to_geodataframe()
    assert back.crs is None
    assert back.total_bounds[0] == pytest.approx(X0)


def test_bad_input_is_refused() -> None:
    with pytest.raises(FormatError, match="height 'nope' is not a column"):
        pgcad.io.from_geodataframe(blocks(), height="nope")
    with pytest.raises(FormatError, match="not numbers"):
        pgcad.io.from_geodataframe(blocks(), height="name")
    with pytest.raises(FormatError, match="needs a GeoDataFrame"):
        pgcad.io.from_geodataframe([1, 2])
