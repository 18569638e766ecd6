"""CityJSON of a generated city: types, hierarchy, source ids, LoD, semantics; cjval-valid."""

from __future__ import annotations

import collections
import json
import os
import shutil
import subprocess
import sys
import warnings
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
from pgcad.io import FormatError
from pgcad.io import cityjson as cj
from pgcad.shapetype import ShapeType


def _cjval() -> str | None:
    exe = shutil.which("cjval")
    cand = Path(os.environ.get("CARGO_HOME", Path.home() / ".cargo")) / "bin" / "cjval"
    return exe or (str(cand) if cand.exists() else None)


CJVAL = _cjval()
needs_cjval = pytest.mark.skipif(CJVAL is None, reason="cjval not installed (scripts/install.sh)")


def assert_valid(path: Path) -> None:
    assert CJVAL is not None
    out = subprocess.run([CJVAL, "-s", str(path)], capture_output=True, text=True, timeout=300)
    verdict = (out.stdout + out.stderr).strip()
    assert "is valid" in verdict and "invalid" not in verdict, verdict


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    from pgcad.city.generate import generate

    city = generate(pgcad.io.read(pgcad.data.demo_path(), crs="EPSG:32635"))
    p = tmp_path_factory.mktemp("cj") / "helsinki.city.json"
    with warnings.catch_warnings():  # slivers shorter than 1 mm are reported, not written
        warnings.filterwarnings("ignore", "degenerate", UserWarning)
        pgcad.io.write(p, city.shapes)
    return p, json.loads(p.read_text())


@needs_cjval
def test_demo_city_is_valid(demo: tuple[Path, dict[str, Any]]) -> None:
    assert_valid(demo[0])


def test_demo_types_ids_and_hierarchy(demo: tuple[Path, dict[str, Any]]) -> None:
    _p, d = demo
    objs = d["CityObjects"]
    types = collections.Counter(o["type"] for o in objs.values())
    assert types["Road"] > 2000 and types["LandUse"] == 29
    assert types["Building"] > 400 and types["BuildingPart"] > 100
    assert types["TransportSquare"] > 0
    assert all(k.startswith("osm:way/") or k.startswith("osm:relation/") for k in objs)
    for oid, o in objs.items():
        for parent in o.get("parents", []):
            assert oid in objs[parent]["children"]
        for child in o.get("children", []):
            assert objs[child]["parents"] == [oid]
        if o["type"] == "BuildingPart":
            assert objs[o["parents"][0]]["type"] == "Building"
    # outlines replaced by their parts come back as parents without geometry, tags kept
    stubs = [o for o in objs.values() if o["type"] == "Building" and "geometry" not in o]
    assert stubs and all(o["children"] and "building" in o["attributes"] for o in stubs)


def test_demo_lod_semantics_attributes(demo: tuple[Path, dict[str, Any]]) -> None:
    _p, d = demo
    objs = d["CityObjects"]
    ateneum = objs["osm:way/8033120"]
    assert ateneum["attributes"]["name"] == "Ateneum"
    assert ateneum["attributes"]["measuredHeight"] == 10.5
    assert ateneum["attributes"]["roofType"] == "flat"
    assert "Operation" not in ateneum["attributes"] and "WallHeight" not in ateneum["attributes"]
    for o in objs.values():
        for g in o.get("geometry", []):
            sem = {s["type"] for s in g.get("semantics", {}).get("surfaces", [])}
            if o["type"] in ("Building", "BuildingPart"):
                assert g["lod"] == "2"
                assert {"RoofSurface", "WallSurface"} <= sem
            elif o["type"] in ("Road", "TransportSquare"):
                assert sem == {"TrafficArea"}
    # gabled roofs and their walls are one object (walls and roof shells together)
    gabled = [o for o in objs.values() if o.get("attributes", {}).get("roofType") == "gabled"]
    assert gabled and all(len(o["geometry"]) == 1 for o in gabled)
    meta = d["metadata"]
    assert meta["referenceSystem"] == "https://www.opengis.net/def/crs/EPSG/0/32635"
    ext = np.array(meta["geographicalExtent"])
    assert 385_000 < ext[0] < ext[3] < 387_000 and 6_671_000 < ext[1] < ext[4] < 6_674_000


def test_demo_round_trip_keeps_types_hierarchy_ids(demo: tuple[Path, dict[str, Any]]) -> None:
    p, d = demo
    back = pgcad.io.read(p)
    objs = d["CityObjects"]
    ids = back.label_values("CityObjectId").tolist()
    with_geometry = {k for k, o in objs.items() if "geometry" in o}
    assert set(ids) == with_geometry
    types = back.label_values("CityObjectType").tolist()
    assert all(objs[i]["type"] == t for i, t in zip(ids, types, strict=True))
    parents = back.label_values("CityObjectParent").tolist()
    for i, par in zip(ids, parents, strict=True):
        assert (par if isinstance(par, str) else None) == (objs[i].get("parents") or [None])[0]


def test_textures_are_named_after_the_output(demo: tuple[Path, dict[str, Any]]) -> None:
    p, d = demo
    images = [t["image"] for t in d.get("appearance", {}).get("textures", [])]
    assert images and all(i.startswith("helsinki_") for i in images)
    assert all((p.parent / i).is_file() for i in images)


def small_city(model: pgcad.Model) -> pgcad.ShapeList:
    """An outline replaced by two parts (one with a roof shell), a road, a block."""
    polys = [
        shapely.box(0, 0, 10, 10),  # outline, HasParts
        shapely.box(0, 0, 5, 10),  # part 1
        shapely.box(5, 0, 10, 10),  # part 2
        shapely.box(-20, -8, 30, -2),  # road
        shapely.box(-20, 20, 30, 40),  # block
    ]
    labels = [
        {"Kind": "Building", "Source": "osm", "Id": "way/1", "building": "yes", "HasParts": True},
        {"Kind": "BuildingPart", "Source": "osm", "Id": "way/2", "building:part": "yes"},
        {"Kind": "BuildingPart", "Source": "osm", "Id": "way/3", "building:levels": "4"},
        {"Kind": "Road", "Source": "osm", "Id": "way/4", "highway": "primary"},
        {"Kind": "Block", "Source": "osm", "Id": "way/5", "place": "city_block"},
    ]
    with model:
        faces = faces_from_polygons(polys, model=model, labels=labels)
        parts = faces[[1, 2]]
        parts.add_label(RoofShape="flat", WallHeight=12.0, RoofHeight=0.0)
        shells = FaceExtrusion("E", parts).set_value(12.0).apply().of_type(ShapeType.SHELL)
    model.crs, model.origin = "EPSG:32635", np.array([385_000.0, 6_672_000.0, 0.0])
    return shells + faces[[3, 4]]


@needs_cjval
def test_parts_under_their_replaced_outline(tmp_path: Path) -> None:
    shapes = small_city(pgcad.Model())
    p = pgcad.io.write(tmp_path / "s.city.json", shapes)
    assert_valid(p)
    objs = json.loads(p.read_text())["CityObjects"]
    assert objs["osm:way/1"] == {
        "type": "Building",
        "attributes": {"building": "yes"},
        "children": ["osm:way/2", "osm:way/3"],
    }
    assert objs["osm:way/3"]["attributes"]["storeysAboveGround"] == 4
    assert objs["osm:way/4"]["type"] == "Road" and objs["osm:way/5"]["type"] == "LandUse"
    seq = pgcad.io.write(tmp_path / "s.city.jsonl", shapes)
    lines = seq.read_text().splitlines()
    assert len(lines) == 1 + 3  # header; the building with its parts; road; block
    proc = subprocess.run([CJVAL or "cjval", "-s"], input=seq.read_text(), capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert "invalid:  0/4" in proc.stdout and "valid:    4/4" in proc.stdout, proc.stdout


def test_city_labels_can_be_turned_off(tmp_path: Path) -> None:
    shapes = small_city(pgcad.Model())
    p = cj.write(tmp_path / "flat.city.json", shapes, city=False)
    objs = json.loads(p.read_text())["CityObjects"]
    assert set(objs) == {f"pgcad_{k}" for k in range(4)}


def test_custom_frame_error_suggests_epsg(tmp_path: Path) -> None:
    shapes = small_city(pgcad.Model())
    shapes.model.crs = "+proj=tmerc +lat_0=60.17 +lon_0=24.94 +k=1 +x_0=0 +y_0=0 +ellps=WGS84"
    with pytest.raises(FormatError, match="EPSG"):
        pgcad.io.write(tmp_path / "x.city.json", shapes)


@needs_cjval
def test_cli_demo_city_json_is_valid(tmp_path: Path) -> None:
    out = tmp_path / "demo.city.json"
    cmd = [sys.executable, "-m", "pgcad.cli", "city", "--demo", "--crs", "EPSG:32635"]
    r = subprocess.run([*cmd, "-o", str(out), "--no-png", "--quiet"], capture_output=True,
                       text=True, timeout=600)  # fmt: skip
    if r.returncode == 2 and "--crs" in r.stderr:
        pytest.skip("this pgcad city has no --crs yet")
    assert r.returncode == 0, r.stderr
    assert_valid(out)
    types = {o["type"] for o in json.loads(out.read_text())["CityObjects"].values()}
    assert {"Building", "BuildingPart", "Road", "LandUse"} <= types


@needs_cjval
def test_window_and_door_faces(tmp_path: Path) -> None:
    shapes = small_city(pgcad.Model())
    shell = shapes[0]
    walls = pgcad.ShapeList([f for f in shell.faces if abs(f.normal.z) < 0.5])
    walls[0].add_label(Kind="Window")
    walls[1].add_label(Kind="Door")
    p = pgcad.io.write(tmp_path / "o.city.json", shapes)
    assert_valid(p)
    g = json.loads(p.read_text())["CityObjects"]["osm:way/2"]["geometry"][0]
    sem = {s["type"] for s in g["semantics"]["surfaces"]}
    assert {"Window", "Door", "WallSurface", "RoofSurface", "GroundSurface"} <= sem
