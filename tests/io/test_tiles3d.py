"""3D Tiles writer: the official validator, tileset structure, placement on the globe."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import shapely

import pgcad
import pgcad.data
import pgcad.io
from pgcad import FaceExtrusion
from pgcad.build import faces_from_polygons
from pgcad.crs import transformer
from pgcad.io import FormatError, gltf, tiles3d
from pgcad.io.tiles3d import Tile
from pgcad.shapetype import ShapeType

UTM35 = "EPSG:32635"
ORIGIN = (385_000.0, 6_672_000.0, 0.0)  # Helsinki, UTM zone 35N


def validator_home() -> Path:
    """Where ``3d-tiles-validator/install.sh`` (../shared/tools, scripts/install.sh) puts it."""
    env = os.environ.get("TILES_VALIDATOR_HOME")
    if env:
        return Path(env)
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(Path.home(), ".cache")
    return Path(cache) / "3d-tiles-validator"


@pytest.fixture(scope="session")
def tiles_validator() -> Any:
    """``validate(tileset) -> report``: the official 3D Tiles validator (CesiumGS), which
    also runs the Khronos glTF validator on every GLB content."""
    node = shutil.which("node")
    home = validator_home()
    if node is None:
        pytest.skip("node is not installed: the 3D Tiles validator cannot run")
    if not (home / "node_modules" / ".installed").exists():
        pytest.skip(f"3d-tiles-validator is not installed in {home}: run scripts/install.sh")

    def validate(path: Path) -> dict[str, Any]:
        r = subprocess.run(
            [node, str(home / "build" / "main.js"), "--tilesetFile", str(path)],
            capture_output=True,
            text=True,
            timeout=300,
        )
        start = r.stdout.find("{")
        assert start >= 0, r.stdout + r.stderr
        return json.loads(r.stdout[start:])  # type: ignore[no-any-return]

    return validate


def grid_town(n: int = 6, crs: str | None = UTM35) -> pgcad.ShapeList:
    """``n * n`` buildings of two shells each (BuildingId shared) on a 30 m grid."""
    m = pgcad.Model()
    polys, labels = [], []
    for i in range(n):
        for j in range(n):
            for k in range(2):  # two parts per building
                x, y = 30.0 * i + 8 * k, 30.0 * j
                polys.append(shapely.box(x, y, x + 8, y + 12))
                labels.append(
                    {"BuildingId": f"way/{i * n + j}", "Height": 5.0 + i + k, "name": f"B{i}{j}"}
                )
    faces = faces_from_polygons(polys, model=m, labels=labels)
    shells = FaceExtrusion("E", faces).set_value(pgcad.F.label("Height")).apply()
    if crs is not None:
        m.crs, m.origin = crs, np.array(ORIGIN)
    return shells.of_type(ShapeType.SHELL)


def walk(tile: dict[str, Any], depth: int = 0) -> list[tuple[int, dict[str, Any]]]:
    out = [(depth, tile)]
    for c in tile.get("children", []):
        out += walk(c, depth + 1)
    return out


def ecef_of(doc: dict[str, Any], leaf: dict[str, Any], p: np.ndarray) -> np.ndarray:
    """ECEF of a point of a leaf's content frame (z-up), through root and leaf transforms."""
    root = np.array(doc["root"]["transform"]).reshape(4, 4).T
    own = np.array(leaf["transform"]).reshape(4, 4).T
    return (root @ own @ np.r_[p, 1.0])[:3]


# ----------------------------------------------------------------------------- validity
def test_validator_reports_no_error(tiles_validator: Any, tmp_path: Path) -> None:
    p = pgcad.io.write(tmp_path / "tileset.json", grid_town(), max_features=8)
    report = tiles_validator(p)
    assert report["numErrors"] == 0, json.dumps(report, indent=1)[:4000]
    assert len(list((tmp_path / "tileset").glob("*.glb"))) > 4


def test_validator_on_demo_city(tiles_validator: Any, tmp_path: Path) -> None:
    from pgcad.city.generate import run

    city, _ = run(pgcad.data.demo_path(), None)
    p = tiles3d.write(tmp_path / "tileset.json", city.shapes, max_features=400)
    report = tiles_validator(p)
    assert report["numErrors"] == 0, json.dumps(report, indent=1)[:4000]


def test_lod3_frames_are_gpu_instances(tiles_validator: Any, tmp_path: Path) -> None:
    """The LoD3 recipe's window frames go into the tiles as GPU instances, checked
    against the exactly projected positions; the validator accepts them and reading a
    tile back gives (at least) the faces of the same tile written without instancing."""
    from pgcad.city.generate import DEMO_CENTRE, run, square_bbox
    from pgcad.city.recipes.detail import recipe

    city, _ = run(pgcad.data.demo_path(), None, recipe=recipe, bbox=square_bbox(DEMO_CENTRE, 1))
    (tmp_path / "a").mkdir()
    p = tiles3d.write(tmp_path / "a" / "tileset.json", city.shapes, max_features=40)
    report = tiles_validator(p)
    assert report["numErrors"] == 0, json.dumps(report, indent=1)[:4000]
    (tmp_path / "b").mkdir()
    q = tiles3d.write(tmp_path / "b" / "tileset.json", city.shapes, max_features=40,
                      instancing=False)  # fmt: skip
    n_inst = 0
    for glb in sorted((p.parent / "tileset").glob("*.glb")):
        doc = json.loads(
            glb.read_bytes()[20 : 20 + int.from_bytes(glb.read_bytes()[12:16], "little")]
        )
        for node in doc["nodes"]:
            ext = node.get("extensions", {}).get("EXT_mesh_gpu_instancing")
            if ext:
                n_inst += doc["accessors"][ext["attributes"]["TRANSLATION"]]["count"]
        a, b = gltf.read(glb), gltf.read(q.parent / "tileset" / glb.name)
        fa, fb = a.unfold(ShapeType.FACE), b.unfold(ShapeType.FACE)
        # the plain tile loses some frame faces on reading (float32 world corners of the
        # holed front face, see the reader); the instanced tile does not lose more
        assert len(fa) >= len(fb)
        assert fa.areas.sum() >= fb.areas.sum() - 1e-6 * fb.areas.sum()
        assert np.allclose(a.bbox, b.bbox, atol=1e-3)
    assert n_inst == len(city.groups["frames"])


# ----------------------------------------------------------------------------- structure
def test_quadtree_errors_and_boxes(tmp_path: Path) -> None:
    town = grid_town()
    p = pgcad.io.write(tmp_path / "tileset.json", town, max_features=8)
    doc = json.loads(p.read_text())
    assert doc["asset"]["version"] == "1.1"
    nodes = walk(doc["root"])
    leaves = [t for _, t in nodes if "content" in t]
    assert len(leaves) >= 5 and max(d for d, _ in nodes) >= 2
    for _, t in nodes:
        if "content" in t:
            assert t["geometricError"] == 0 and "children" not in t
        else:
            assert "content" not in t and t["refine"] == "ADD"
            for c in t["children"]:
                assert c["geometricError"] <= t["geometricError"]
    assert doc["geometricError"] >= doc["root"]["geometricError"] > 0
    # every feature once; a building (two shells) is one feature
    metas = []
    for leaf in leaves:
        back = gltf.read(tmp_path / leaf["content"]["uri"])
        metas += back.label_values("BuildingId").tolist()
        # the content lies in the leaf's box (leaf frame: local minus its translation),
        # and the box is tight
        lo, hi = back.bbox
        own = np.array(leaf["transform"]).reshape(4, 4).T[:3, 3]
        shift = np.asarray(back.model.origin) - np.array(ORIGIN) - own
        box = np.array(leaf["boundingVolume"]["box"])
        c, half = box[:3], np.diag(box[3:].reshape(3, 3))
        assert np.all(lo + shift >= c - half - 1e-4) and np.all(hi + shift <= c + half + 1e-4)
        np.testing.assert_allclose(hi - lo, 2 * half, atol=0.02)
    assert sorted(metas) == sorted({f"way/{k}" for k in range(36)})


def test_leaf_geometric_error_is_largest_feature(tmp_path: Path) -> None:
    p = pgcad.io.write(tmp_path / "tileset.json", grid_town(2), max_features=100)
    doc = json.loads(p.read_text())
    # one leaf; largest building: two 8 x 12 parts side by side, 7 m high
    assert len([t for _, t in walk(doc["root"]) if "content" in t]) == 1
    # in the tileset frame's metres: the projection's scale factor (1 + 5e-6 here) apart
    assert doc["root"]["geometricError"] == pytest.approx(np.linalg.norm([16, 12, 7]), rel=1e-4)


def test_root_transform_places_local_frame_in_ecef(tmp_path: Path) -> None:
    town = grid_town()
    p = pgcad.io.write(tmp_path / "tileset.json", town, max_features=8)
    doc = json.loads(p.read_text())
    to_ecef = transformer(UTM35, "EPSG:4978")
    for leaf in [t for _, t in walk(doc["root"]) if "content" in t]:
        box = np.array(leaf["boundingVolume"]["box"])
        for corner in (box[:3] - np.diag(box[3:].reshape(3, 3)), box[:3]):
            got = ecef_of(doc, leaf, corner)
            own = np.array(leaf["transform"]).reshape(4, 4).T[:3, 3]
            world = corner + own + np.array(ORIGIN)
            want = np.array(to_ecef.transform(*world))
            assert np.linalg.norm(got - want) < 0.01  # a 180 m town: curvature < 1 cm
    # z is up: the local z axis maps to the ellipsoid normal at the site
    m = np.array(doc["root"]["transform"]).reshape(4, 4).T
    up = m[:3, 2] / np.linalg.norm(m[:3, 2])
    lon, lat = transformer(UTM35, "EPSG:4326").transform(*ORIGIN[:2])
    normal = [
        np.cos(np.radians(lat)) * np.cos(np.radians(lon)),
        np.cos(np.radians(lat)) * np.sin(np.radians(lon)),
        np.sin(np.radians(lat)),
    ]
    assert float(up @ normal) > 1 - 1e-9


def test_tile_contents_keep_features_and_labels(tmp_path: Path) -> None:
    t = tiles3d.write_tile(tmp_path / "a.glb", grid_town(2), uri="x/a.glb")
    assert t.uri == "x/a.glb" and t.features == 4
    doc, _ = _glb_json(tmp_path / "a.glb")
    assert "EXT_mesh_features" in doc["extensionsUsed"]
    table = doc["extensions"]["EXT_structural_metadata"]["propertyTables"][0]
    assert table["count"] == 4
    props = doc["extensions"]["EXT_structural_metadata"]["schema"]["classes"]["shape"]
    assert {"BuildingId", "Height", "name"} <= {v["name"] for v in props["properties"].values()}
    assert "CESIUM_RTC" not in json.dumps(doc)


def test_write_tile_is_deterministic(tmp_path: Path) -> None:
    town = grid_town(3)
    tiles3d.write_tile(tmp_path / "a.glb", town)
    tiles3d.write_tile(tmp_path / "b.glb", town)
    assert (tmp_path / "a.glb").read_bytes() == (tmp_path / "b.glb").read_bytes()


def test_tileset_from_descriptors(tmp_path: Path) -> None:
    """The distributed path: tiles written apart, the index assembled from descriptors."""
    town = grid_town(4)
    west = town.where(lambda s: s.centroid[0] < 60)
    east = town.where(lambda s: s.centroid[0] >= 60)
    (tmp_path / "t").mkdir()
    tiles = [
        Tile.from_dict(
            tiles3d.write_tile(tmp_path / "t" / f"{k}.glb", s, uri=f"t/{k}.glb").as_dict()
        )
        for k, s in enumerate([west, east])
    ]
    p = tiles3d.write_tileset(tmp_path / "tileset.json", tiles, crs=UTM35, origin=ORIGIN)
    doc = json.loads(p.read_text())
    assert [c["content"]["uri"] for c in doc["root"]["children"]] == ["t/0.glb", "t/1.glb"]


def test_refused_without_crs(tmp_path: Path) -> None:
    with pytest.raises(FormatError, match="no CRS"):
        pgcad.io.write(tmp_path / "tileset.json", grid_town(2, crs=None))
    assert list(tmp_path.iterdir()) == []


def test_refused_with_unusable_crs(tmp_path: Path) -> None:
    town = grid_town(2, crs="EPSG:4326")  # degrees: no local metric frame
    town.model.origin = np.array([500.0, 500.0, 0.0])
    with pytest.raises(FormatError, match="cannot place CRS"):
        pgcad.io.write(tmp_path / "tileset.json", town)


def _glb_json(path: Path) -> tuple[dict[str, Any], bytes]:
    data = path.read_bytes()
    n = int.from_bytes(data[12:16], "little")
    return json.loads(data[20 : 20 + n]), data[20 + n :]


def test_rewrite_leaves_only_the_tiles_in_use(tmp_path: Path) -> None:
    town = grid_town()
    pgcad.io.write(tmp_path / "tileset.json", town, max_features=4)
    p = pgcad.io.write(tmp_path / "tileset.json", town, max_features=100)
    uris = [
        t["content"]["uri"] for _, t in walk(json.loads(p.read_text())["root"]) if "content" in t
    ]
    assert sorted(f"tileset/{f.name}" for f in (tmp_path / "tileset").iterdir()) == sorted(uris)


def _glb_positions(path: Path) -> np.ndarray:
    """Every POSITION of a GLB's primitives, in the content's z-up frame (n, 3)."""
    doc, rest = _glb_json(path)
    blob = rest[8:]  # the BIN chunk's data
    out = []
    for mesh in doc["meshes"]:
        for prim in mesh["primitives"]:
            acc = doc["accessors"][prim["attributes"]["POSITION"]]
            view = doc["bufferViews"][acc["bufferView"]]
            start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
            stride = view.get("byteStride", 12) // 4
            raw = np.frombuffer(blob, np.float32, count=acc["count"] * stride, offset=start)
            xyz = raw.reshape(-1, stride)[:, :3].astype(np.float64)
            out.append(np.stack([xyz[:, 0], -xyz[:, 2], xyz[:, 1]], axis=1))  # y-up -> z-up
    return np.concatenate(out)


def test_vertices_land_where_pyproj_puts_them_km_from_the_origin(
    tiles_validator: Any, tmp_path: Path
) -> None:
    """A projected frame is not affine to ECEF (the Earth's curvature alone is 2 m at
    5 km), so every content vertex goes through pyproj: within 5 cm everywhere."""
    m = pgcad.Model()
    sites = [(0.0, 0.0), (6000.0, 4000.0), (-7000.0, 3000.0), (2500.0, -9000.0)]
    polys = [shapely.box(x, y, x + 10, y + 12) for x, y in sites]
    labels = [{"BuildingId": f"b{k}", "Height": 9.0} for k in range(len(sites))]
    faces = faces_from_polygons(polys, model=m, labels=labels)
    town = FaceExtrusion("E", faces).set_value(pgcad.F.label("Height")).apply()
    m.crs, m.origin = UTM35, np.array(ORIGIN)
    p = pgcad.io.write(tmp_path / "tileset.json", town.of_type(ShapeType.SHELL), max_features=1)
    doc = json.loads(p.read_text())
    root = np.array(doc["root"]["transform"]).reshape(4, 4).T
    to_ecef = transformer(UTM35, "EPSG:4978")
    world = m.pos.view() + np.array(ORIGIN)
    want = np.stack(to_ecef.transform(world[:, 0], world[:, 1], world[:, 2]), axis=1)
    leaves = [t for _, t in walk(doc["root"]) if "content" in t]
    assert len(leaves) == len(sites)
    far = 0.0
    for leaf in leaves:
        local = _glb_positions(tmp_path / leaf["content"]["uri"])
        own = np.array(leaf["transform"]).reshape(4, 4).T
        got = (root @ own @ np.c_[local, np.ones(len(local))].T).T[:, :3]
        d = np.linalg.norm(got[:, None, :] - want[None, :, :], axis=2)
        assert d.min(axis=1).max() <= 0.05  # every written vertex is a model vertex
        hit = np.flatnonzero(d.min(axis=0) <= 0.05)
        assert len(np.unique(world[hit].round(3), axis=0)) == 8  # its building's corners
        far = max(far, float(np.linalg.norm(world[hit[0], :2] - np.array(ORIGIN[:2]))))
        # the leaf's box holds the content
        box = np.array(leaf["boundingVolume"]["box"])
        half = np.diag(box[3:].reshape(3, 3))
        assert np.all(np.abs(local - box[:3]) <= half + 1e-4)
    assert far > 9000.0
    # the same vertices through the root's affine map alone are metres off out there
    naive = (root @ np.c_[m.pos.view(), np.ones(len(world))].T).T[:, :3]
    assert np.linalg.norm(naive - want, axis=1).max() > 1.0
    report = tiles_validator(p)
    assert report["numErrors"] == 0, json.dumps(report, indent=1)[:4000]


def _spread_town(n: int = 40) -> pgcad.ShapeList:
    """``n * n`` buildings spread over 2 km, about 5 km from the origin (> 4096 vertices)."""
    m = pgcad.Model()
    polys = [
        shapely.box(4000.0 + 50 * i, -3000.0 + 50 * j, 4010.0 + 50 * i, -2988.0 + 50 * j)
        for i in range(n)
        for j in range(n)
    ]
    labels = [{"BuildingId": f"b{k}", "Height": 5.0 + k % 30} for k in range(len(polys))]
    faces = faces_from_polygons(polys, model=m, labels=labels)
    town = FaceExtrusion("E", faces).set_value(pgcad.F.label("Height")).apply()
    m.crs, m.origin = UTM35, np.array(ORIGIN)
    return town.of_type(ShapeType.SHELL)


def test_fitted_frame_positions_are_the_exact_ones_to_nanometres() -> None:
    town = _spread_town()
    m = town.model
    assert len(m.pos.view()) > 4096
    exact = tiles3d.frame_positions(m)
    fitted = tiles3d.frame_positions(m, exact=False)
    assert np.abs(exact - m.pos.view()).max() > 1.0  # metres of curvature corrected
    assert np.abs(fitted - exact).max() < 1e-7
    assert not np.array_equal(fitted, exact)  # the fit, not the exact path


def test_fitted_frame_falls_back_to_the_exact_path(monkeypatch: pytest.MonkeyPatch) -> None:
    from pgcad.io import tileset_frame

    town = _spread_town()
    monkeypatch.setattr(tileset_frame, "FIT_TOLERANCE", 0.0)  # every check fails
    got = tiles3d.frame_positions(town.model, exact=False)
    assert np.array_equal(got, tiles3d.frame_positions(town.model))


def test_fitted_tile_differs_from_the_exact_one_below_a_millimetre(tmp_path: Path) -> None:
    town = _spread_town()
    a = tiles3d.write_tile(tmp_path / "a.glb", town)
    b = tiles3d.write_tile(tmp_path / "b.glb", town, exact=False)
    assert a.center == pytest.approx(b.center, abs=1e-6)
    pa, pb = _glb_positions(tmp_path / "a.glb"), _glb_positions(tmp_path / "b.glb")
    assert pa.shape == pb.shape and np.abs(pa - pb).max() < 1e-3


def test_frame_fit_kernel_evaluates_the_cubics() -> None:
    from pgcad import _core

    rng = np.random.default_rng(3)
    coef = rng.normal(size=(10, 6))
    local = rng.uniform(-50.0, 50.0, size=(7, 3))
    c, h, z0 = np.array([1.0, -2.0]), np.array([40.0, 60.0]), 3.0
    got = _core.frame_fit(local.reshape(-1), c, h, z0, coef.reshape(-1)).reshape(-1, 3)
    u, v = (local[:, 0] - c[0]) / h[0], (local[:, 1] - c[1]) / h[1]
    terms = [(i, j) for i in range(4) for j in range(4 - i)]
    f = np.stack([u**i * v**j for i, j in terms], axis=1) @ coef
    want = np.c_[local[:, :2], np.zeros(7)] + f[:, :3] + (local[:, 2:] - z0) * f[:, 3:]
    assert np.allclose(got, want, rtol=0, atol=1e-9)
    with pytest.raises(ValueError, match="coef"):
        _core.frame_fit(local.reshape(-1), c, h, z0, coef.reshape(-1)[:59])


def test_fitted_tileset_passes_the_validator(tiles_validator: Any, tmp_path: Path) -> None:
    p = tiles3d.write(tmp_path / "tileset.json", _spread_town(), max_features=400, exact=False)
    report = tiles_validator(p)
    assert report["numErrors"] == 0, json.dumps(report, indent=1)[:4000]
