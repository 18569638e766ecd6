"""Vector GIS import through pyogrio: GeoJSON written here, the shared Prague GeoPackage."""

from __future__ import annotations

import collections
import json
from pathlib import Path

import numpy as np
import pyproj
import pytest
import shapely
from tests.conftest import shared  # ../shared/data, or skip with the reason

import pgcad
import pgcad.io
from pgcad import ShapeType
from pgcad.crs import WGS84, transformer
from pgcad.io import vector
from pgcad.io.report import ImportReport


def _ring(x0: float, y0: float, dx: float, dy: float) -> list[list[float]]:
    return [[x0, y0], [x0 + dx, y0], [x0 + dx, y0 + dy], [x0, y0 + dy], [x0, y0]]


def _feature(geom: dict | None, **props: object) -> dict:
    return {"type": "Feature", "properties": props, "geometry": geom}


@pytest.fixture
def geojson(tmp_path: Path) -> Path:
    lon, lat = 24.94, 60.17
    d = 0.001
    outer = _ring(lon, lat, d, d)
    hole = _ring(lon + d / 4, lat + d / 4, d / 2, d / 2)
    bowtie = [[lon, lat + 2 * d], [lon + d, lat + 3 * d], [lon + d, lat + 2 * d],
              [lon, lat + 3 * d], [lon, lat + 2 * d]]  # fmt: skip
    feats = [
        _feature({"type": "Polygon", "coordinates": [outer, hole]}, name="courtyard", levels=5),
        _feature(
            {
                "type": "MultiPolygon",
                "coordinates": [[_ring(lon + 2 * d, lat, d, d)], [_ring(lon + 4 * d, lat, d, d)]],
            },
            name="twins",
            levels=None,
        ),
        _feature({"type": "Polygon", "coordinates": [bowtie]}, name="bowtie", levels=2),
        _feature(
            {"type": "LineString", "coordinates": [[lon, lat - d], [lon + 3 * d, lat - d]]},
            name="street",
            levels=None,
        ),
        _feature({"type": "Point", "coordinates": [lon, lat]}, name="tree", levels=None),
        _feature({"type": "LineString", "coordinates": [[lon, lat], [lon, lat]]}, name="dot"),
        _feature(None, name="nothing", levels=None),
    ]
    p = tmp_path / "buildings.geojson"
    p.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    return p


def test_geojson_kinds_labels_report(geojson: Path) -> None:
    s = vector.read(geojson)
    types = collections.Counter(int(t) for t in s.types)
    # courtyard 1 + twins 2 + bowtie 2 halves; 1 wire; 1 vertex.
    assert types == {int(ShapeType.FACE): 5, int(ShapeType.WIRE): 1, int(ShapeType.VERTEX): 1}
    faces = s.of_type(ShapeType.FACE)
    assert np.allclose(faces.normals, [0, 0, 1])
    court = faces.labeled(name="courtyard")
    assert len(court) == 1 and len(court[0].holes) == 1
    a = court.areas[0]
    assert abs(a - 0.75 * 55.5 * 111.3) < 50  # 0.001 deg square at 60 N minus a quarter
    lab = court[0].labels
    assert len(lab) == 1
    assert lab[0]["Source"] == "buildings.geojson" and lab[0]["Layer"] == "buildings"
    assert lab[0]["Kind"] == "Building" and lab[0]["levels"] == 5
    assert isinstance(lab[0]["Id"], int)
    twins = faces.labeled(name="twins")
    assert len(twins) == 2 and len(set(twins.label_values("Id"))) == 1
    assert twins[0].labels[0]["levels"] is None  # null attributes are absent
    # Lines and points get no building Kind from a "buildings" layer.
    assert s.of_type(ShapeType.WIRE)[0].labels[0]["Kind"] is None
    assert s.of_type(ShapeType.VERTEX)[0].labels[0]["name"] == "tree"
    rep = s.model.meta["import_report"]
    assert rep.reasons("repaired") == {"self-intersection": 1}
    assert rep.reasons("skipped") == {"no geometry": 1, "degenerate line": 1}
    assert s.model.crs == "EPSG:32635"
    assert "1 repaired" in str(rep)


def test_geojson_options(geojson: Path) -> None:
    # Named CRS and explicit origin.
    s = vector.read(geojson, crs="EPSG:3067", origin=(385000, 6672000), kind="Block")
    m = s.model
    assert m.crs == "EPSG:3067" and m.origin.tolist() == [385000.0, 6672000.0, 0.0]
    assert set(s.label_values("Kind").tolist()) == {"Block"}
    v = s.of_type(ShapeType.VERTEX).positions[0]
    lon, lat = transformer("EPSG:3067", WGS84).transform(v[0] + m.origin[0], v[1] + m.origin[1])
    assert abs(lon - 24.94) < 1e-6 and abs(lat - 60.17) < 1e-6
    # bbox (lon/lat): only the first column of features.
    b = vector.read(geojson, bbox=(24.9395, 60.1685, 24.9412, 60.1745))
    names = set(b.label_values("name").tolist())
    assert names == {"courtyard", "bowtie", "street", "tree"}
    # Into a model with a frame: same frame, and the registry.
    s2 = pgcad.io.read(geojson, model=m)
    assert s2.model is m and m.crs == "EPSG:3067"
    assert np.allclose(s2.of_type(ShapeType.VERTEX).positions, [v])
    rep = ImportReport()
    vector.read(geojson, report=rep)
    assert rep.n_read == 7


@pytest.mark.filterwarnings("ignore:'crs' was not provided")
def test_layer_without_crs(tmp_path: Path) -> None:
    import pyogrio

    p = tmp_path / "plain.gpkg"
    geoms = shapely.to_wkb(np.array([shapely.box(1000, 2000, 1010, 2020)], dtype=object))
    pyogrio.raw.write(
        p,
        geoms,
        [np.array(["x"], dtype=object)],
        ["name"],
        geometry_type="Polygon",
        crs=None,
        layer="blocks",
        driver="GPKG",
    )
    s = vector.read(p)
    assert s.model.crs is None and s.model.origin.tolist() == [1005.0, 2010.0, 0.0]
    assert s.areas.tolist() == [200.0]
    assert s[0].labels[0]["Kind"] == "Block"
    assert "no CRS" in s.model.meta["import_report"].reasons("note")


def test_wires_and_vertices_builders() -> None:
    m = pgcad.Model()
    ws = vector.wires_from_lines(
        [shapely.LineString([(0, 0, 1), (1, 0, 1), (1, 0, 1), (2, 0, 1)]),
         shapely.LinearRing([(0, 0), (1, 0), (1, 1)])],
        model=m,
    )  # fmt: skip
    assert [len(w.vertices) for w in ws] == [3, 3] and [len(w.edges) for w in ws] == [2, 3]
    assert [w.is_closed for w in ws] == [False, True]
    assert ws[0].positions[:, 2].tolist() == [1.0, 1.0, 1.0]
    assert len(vector.wires_from_lines([], model=m)) == 0
    with pytest.raises(ValueError, match="fewer than 2"):
        vector.wires_from_lines([shapely.LineString([(0, 0), (0, 0)])], model=m)


def test_prague_geopackage() -> None:
    p = shared("gpkg/prague_bubenec.gpkg")
    s = vector.read(p)
    by_layer = collections.Counter(s.label_values("Layer").tolist())
    assert by_layer["buildings"] == 144 and by_layer["streets"] == 35
    assert by_layer["plots"] >= 407
    b = s.labeled(Layer="buildings")
    assert set(b.label_values("Kind").tolist()) == {"Building"}
    assert set(s.labeled(Layer="streets").label_values("Kind").tolist()) == {"RoadCenterline"}
    # True metres: Web Mercator areas shrink by cos(lat)^2 into the local frame.
    import pyogrio

    _meta, _f, wkb, _fields = pyogrio.raw.read(p, layer="buildings")
    merc = shapely.area(shapely.from_wkb(wkb))
    lat = 50.1
    ratio = np.sort(b.areas).sum() / (merc.sum() * np.cos(np.radians(lat)) ** 2)
    assert abs(ratio - 1) < 0.01
    assert 20 < np.median(b.areas) < 2000
    # A named UTM CRS: the origin is the rounded bbox centre.
    u = vector.read(p, layer="buildings", crs="EPSG:32633")
    assert u.model.crs == "EPSG:32633" and len(u) == 144
    assert np.all(u.model.origin == np.round(u.model.origin))
    assert np.abs(u.centroids[:, :2]).max() < 1000
    c = u.centroids[:, :2].mean(axis=0) + u.model.origin[:2]
    lon, lat2 = pyproj.Transformer.from_crs("EPSG:32633", WGS84, always_xy=True).transform(*c)
    assert 14.3 < lon < 14.5 and 50.0 < lat2 < 50.2


@pytest.mark.parametrize(("suffix", "driver"), [(".shp", "ESRI Shapefile"), (".fgb", "FlatGeobuf"),
                                                (".gpkg", "GPKG")])  # fmt: skip
def test_other_formats(tmp_path: Path, suffix: str, driver: str) -> None:
    import pyogrio

    p = tmp_path / f"blocks{suffix}"
    polys = np.array([shapely.box(24.94, 60.17, 24.941, 60.1705),
                      shapely.box(24.942, 60.17, 24.943, 60.1705)], dtype=object)  # fmt: skip
    pyogrio.raw.write(p, shapely.to_wkb(polys), [np.array(["a", "b"], dtype=object),
                      np.array([1.5, 2.5])], ["name", "h"], geometry_type="Polygon",
                      crs="EPSG:4326", driver=driver)  # fmt: skip
    s = pgcad.io.read(p)
    assert len(s) == 2 and set(s.label_values("Kind").tolist()) == {"Block"}
    assert sorted(s.label_values("h").tolist()) == [1.5, 2.5]  # FlatGeobuf may reorder
    assert np.allclose(s.areas, s.areas[0]) and 1500 < s.areas[0] < 3500


def test_empty_selection(geojson: Path) -> None:
    s = vector.read(geojson, bbox=(0, 0, 1, 1))
    assert len(s) == 0 and s.model.meta["import_report"].n_read == 0


def test_unreadable(tmp_path: Path, geojson: Path) -> None:
    bad = tmp_path / "bad.gpkg"
    bad.write_bytes(b"not a geopackage")
    with pytest.raises(pgcad.io.FormatError, match="cannot read"):
        vector.read(bad)
    with pytest.raises(pgcad.io.FormatError, match="no layer 3"):
        vector.read(geojson, layer=3)
    with pytest.raises(pgcad.io.FormatError, match="cannot read"):
        vector.read(geojson, layer="roads")
    with pytest.raises(pgcad.io.FormatError, match="cannot read"):
        vector.read(tmp_path / "missing.geojson")


def test_clean_polygons_repeated_points_only_where_near() -> None:
    """Polygons with no consecutive points within the tolerance are kept as they are;
    the others lose their near repeats exactly as ``shapely.remove_repeated_points``."""
    rng = np.random.default_rng(3)
    polys = [shapely.box(x, 0, x + 1 + rng.random(), 2) for x in range(0, 40, 4)]
    near = shapely.Polygon([(0, 0), (1, 0), (1 + 4e-7, 1e-7), (1, 1), (0, 1)])
    far = shapely.Polygon([(0, 0), (1, 0), (1 + 3e-6, 0), (1, 1), (0, 1)])
    holed = shapely.Polygon(
        [(0, 0), (9, 0), (9, 9), (0, 9)], [[(1, 1), (1, 2), (1 + 5e-7, 2), (2, 2), (2, 1)]]
    )
    z = shapely.box(50, 0, 51, 1)
    z = shapely.force_3d(z, 2.0)
    g = np.array([*polys, near, far, holed, z], dtype=object)
    got, src = vector.clean_polygons(g, list(range(len(g))), ImportReport())
    want = shapely.remove_repeated_points(shapely.force_2d(g), 1e-6)
    assert src.tolist() == list(range(len(g)))
    assert [shapely.to_wkb(a) for a in got] == [shapely.to_wkb(b) for b in want]
    assert shapely.get_num_coordinates(got[len(polys)]) == 5  # the near point merged
    assert shapely.get_num_coordinates(got[len(polys) + 1]) == 6
    assert not shapely.has_z(got).any()
    # (far's last point meets holed's first: flagged too, then merely tested by GEOS)
    assert vector._near_repeats(g, 1e-6).tolist() == [len(polys), len(polys) + 1, len(polys) + 2]
    assert vector._near_repeats(g[[0, 1, len(polys) + 1]], 1e-6).tolist() == []


def test_is_valid_polygons_is_geos_is_valid() -> None:
    rng = np.random.default_rng(5)
    polys = []
    for k in rng.integers(3, 14, 3000).tolist():
        if rng.random() < 0.5:  # star-shaped (simple), some with a straight or spiky turn
            a = np.sort(rng.uniform(0, 2 * np.pi, k))
            r = rng.uniform(1, 10, k)
            p = np.stack([r * np.cos(a), r * np.sin(a)], 1)
        else:  # random corners on a coarse grid: crossings, touches, repeats
            p = rng.integers(0, 4, (k, 2)).astype(float)
        polys.append(shapely.Polygon(p + rng.uniform(-5e5, 5e5, 2)))
    polys += [shapely.box(0, 0, 4, 4).difference(shapely.box(1, 1, 2, 2)), None,
              shapely.Polygon(), shapely.MultiPolygon([shapely.box(0, 0, 1, 1)])]  # fmt: skip
    g = np.array(polys, dtype=object)
    want = shapely.is_valid(g)
    assert want.sum() > 1000 and (~want).sum() > 1000
    assert vector.is_valid_polygons(g).tolist() == want.tolist()
