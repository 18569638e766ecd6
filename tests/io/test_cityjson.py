"""Tests of the CityJSON writer and reader (pgcad.io.cityjson), validated with cjval."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pgcad
import pgcad.io
from pgcad import FaceExtrusion, ShapeList, ShapeType
from pgcad.build import faces_from_rings
from pgcad.io import FormatError
from pgcad.io import cityjson as cj
from pgcad.io.cityjson import writer as cj_writer
from pgcad.io.cityjson.semantics import surface_semantics

REPO = Path(__file__).resolve().parents[2]
DATA = REPO.parent / "shared" / "data" / "cityjson"
REAL = {
    "DH_01_subs.city.json": "1.1",
    "rotterdam_subset.city.json": "2.0",
    "delft_3dfier.city.json": "2.0",
}


def _cjval() -> str | None:
    exe = shutil.which("cjval")
    if exe is None:
        cand = Path(os.environ.get("CARGO_HOME", Path.home() / ".cargo")) / "bin" / "cjval"
        exe = str(cand) if cand.exists() else None
    return exe


CJVAL = _cjval()
needs_cjval = pytest.mark.skipif(
    CJVAL is None, reason="cjval not installed (cargo install cjval --features build-binary)"
)


def cjval(path: Path) -> str:
    """cjval's one-line verdict on a file."""
    assert CJVAL is not None
    out = subprocess.run([CJVAL, "-s", str(path)], capture_output=True, text=True, timeout=120)
    return (out.stdout + out.stderr).strip()


def assert_valid(path: Path) -> None:
    verdict = cjval(path)
    assert "is valid" in verdict and "invalid" not in verdict, verdict


def real(name: str) -> Path:
    p = DATA / name
    if not p.exists():
        pytest.skip(f"{p} not present (shared data is not committed)")
    return p


# ----------------------------------------------------------------------------- samples
def square(x0: float, y0: float, w: float) -> np.ndarray:
    return np.array([[x0, y0, 0], [x0 + w, y0, 0], [x0 + w, y0 + w, 0], [x0, y0 + w, 0]], float)


def blocks(model: pgcad.Model, holes: bool = True) -> ShapeList:
    """Two extruded blocks: a 10x10 courtyard block (4x4 hole) 6 m high and a 5x5 one 9 m."""
    with model:
        pos = np.vstack([square(0, 0, 10), square(3, 3, 4), square(20, 0, 5)])
        if holes:
            faces = faces_from_rings(pos, [4, 4, 4], [2, 1])
        else:
            faces = faces_from_rings(np.vstack([pos[:4], pos[8:]]), [4, 4], [1, 1])
        faces.add_label(lambda f: {"BuildingId": "B1", "Name": f"n{f.index}", "Levels": 2})
        hs = np.array([6.0, 9.0])
        out = FaceExtrusion("Extr", faces).set_value(lambda f: hs[f.index]).apply()
    model.crs = "EPSG:32635"
    model.origin = np.array([500000.0, 4600000.0, 10.0])
    return out.of_type(ShapeType.SHELL)


@pytest.fixture
def tmp(tmp_path: Path) -> Path:
    return tmp_path


# ----------------------------------------------------------------------------- CRS helpers
def test_reference_system_roundtrip() -> None:
    assert cj.reference_system("EPSG:32635") == "https://www.opengis.net/def/crs/EPSG/0/32635"
    assert cj.reference_system(7415) == "https://www.opengis.net/def/crs/EPSG/0/7415"
    url = "https://www.opengis.net/def/crs/EPSG/0/28992"
    assert cj.reference_system(url) == url
    assert cj.crs_from_reference_system(url) == "EPSG:28992"
    assert cj.crs_from_reference_system("urn:ogc:def:crs:EPSG::7415") == "EPSG:7415"
    assert cj.crs_from_reference_system("http://www.opengis.net/def/crs/EPSG/0/7415") == "EPSG:7415"
    assert cj.crs_from_reference_system("nonsense") is None
    with pytest.raises(FormatError):
        cj.reference_system("WGS84-ish")


# ----------------------------------------------------------------------------- writer
@needs_cjval
def test_write_blocks_valid(tmp: Path) -> None:
    m = pgcad.Model()
    shells = blocks(m)
    p = pgcad.io.write(tmp / "blocks.city.json", shells)
    assert_valid(p)
    d = json.loads(p.read_text())
    assert d["type"] == "CityJSON" and d["version"] == "2.0"
    assert d["metadata"]["referenceSystem"] == "https://www.opengis.net/def/crs/EPSG/0/32635"
    objs = d["CityObjects"]
    assert len(objs) == 2
    o = objs["pgcad_0"]
    assert o["type"] == "Building"
    assert o["attributes"]["BuildingId"] == "B1" and o["attributes"]["Levels"] == 2
    g = o["geometry"][0]
    assert g["type"] == "Solid" and g["lod"] == "1"
    shell = g["boundaries"][0]
    assert len(shell) == 2 + 8  # bottom, top, 4 + 4 sides
    assert len(shell[0]) == 2 and len(shell[1]) == 2  # bottom and top keep the hole
    sem = g["semantics"]
    types = [sem["surfaces"][i]["type"] for i in sem["values"][0]]
    assert types[:2] == ["GroundSurface", "RoofSurface"] and set(types[2:]) == {"WallSurface"}
    # Quantized, deduplicated vertices, real-world coordinates.
    assert len(d["vertices"]) == 16 + 8
    t = d["transform"]
    assert t["scale"] == [0.001] * 3 and t["translate"] == [500000.0, 4600000.0, 10.0]
    assert d["metadata"]["geographicalExtent"] == [500000.0, 4600000.0, 10.0, 500025.0,
                                                   4600010.0, 19.0]  # fmt: skip
    v = np.array(d["vertices"])
    assert len(np.unique(v, axis=0)) == len(v)
    used = {i for o in objs.values() for g in o["geometry"] for sh in g["boundaries"]
            for s in sh for r in s for i in r}  # fmt: skip
    assert used == set(range(len(v)))


@needs_cjval
def test_write_lod2_roof_labels_and_options(tmp: Path) -> None:
    m = pgcad.Model()
    shells = blocks(m, holes=False)
    faces = shells.unfold(ShapeType.FACE)
    faces.labeled(Location="Top").add_label({"RoofPart": "Flat"})
    # A wall labelled as a gable stays a wall.
    faces.labeled(Location="Side").add_label({"RoofPart": "Gable"})
    p = cj.write(tmp / "lod2.city.json", shells, crs="EPSG:7415", scale=0.01,
                 metadata={"title": "test"}, indent=1)  # fmt: skip
    assert_valid(p)
    d = json.loads(p.read_text())
    assert d["metadata"]["title"] == "test"
    assert d["metadata"]["referenceSystem"].endswith("/7415")
    assert d["transform"]["scale"] == [0.01] * 3
    for o in d["CityObjects"].values():
        g = o["geometry"][0]
        assert g["lod"] == "2"
        types = [g["semantics"]["surfaces"][i]["type"] for i in g["semantics"]["values"][0]]
        assert types.count("RoofSurface") == 1 and types.count("GroundSurface") == 1
    p = cj.write(tmp / "lod.city.json", shells, lod=1.3, semantics=False)
    d = json.loads(p.read_text())
    g = d["CityObjects"]["pgcad_0"]["geometry"][0]
    assert g["lod"] == "1.3" and "semantics" not in g
    assert_valid(p)


@needs_cjval
def test_group_by_and_parts(tmp: Path) -> None:
    m = pgcad.Model()
    shells = blocks(m)
    p = cj.write(tmp / "group.city.json", shells, group_by="BuildingId")
    assert_valid(p)
    d = json.loads(p.read_text())
    assert list(d["CityObjects"]) == ["B1"]
    b = d["CityObjects"]["B1"]
    # Two disjoint solids: Building allows no MultiSolid, so a MultiSurface.
    assert b["geometry"][0]["type"] == "MultiSurface" and len(b["geometry"][0]["boundaries"]) == 16
    assert "Name" not in b["attributes"] and b["attributes"]["Levels"] == 2  # only shared values
    p = cj.write(tmp / "parts.city.json", shells, group_by="BuildingId", parts=True)
    assert_valid(p)
    d = json.loads(p.read_text())
    objs = d["CityObjects"]
    assert objs["B1"]["children"] == ["B1-part1", "B1-part2"] and "geometry" not in objs["B1"]
    assert [objs[c]["parents"] for c in objs["B1"]["children"]] == [["B1"], ["B1"]]
    assert {objs[c]["type"] for c in objs["B1"]["children"]} == {"BuildingPart"}
    # Parts by label.
    shells[1:].add_label({"CityObjectType": "BuildingPart"})
    p = cj.write(tmp / "labelparts.city.json", shells, group_by="BuildingId")
    assert_valid(p)
    objs = json.loads(p.read_text())["CityObjects"]
    assert objs["B1"]["geometry"][0]["type"] == "Solid" and objs["B1"]["children"] == ["B1-part1"]


def test_semantics_precedence() -> None:
    with pgcad.Model() as m:
        pos = np.vstack([square(3 * k, 0, 1) for k in range(8)])
        faces = faces_from_rings(pos, np.full(8, 4), np.ones(8, int), model=m)
    labels = [
        {"SemanticType": "WallSurface", "Location": "Roof"},  # a valid type wins
        {"SemanticType": "Bogus", "Location": "Bottom"},  # invalid type: Location decides
        {"RoofPart": "Gable", "Location": "Roof"},  # a gable is a wall
        {"RoofPart": 3},  # any other RoofPart is a roof
        {"Location": "Top"},
        {"Location": "Side"},
        {"Location": "Elsewhere"},
        {"SemanticType": "+GreenRoof"},  # extension types pass
    ]
    m.labels.add_rows(int(ShapeType.FACE), faces.indices, labels)
    sem, roof = surface_semantics(faces)
    assert sem == ["WallSurface", "GroundSurface", "WallSurface", "RoofSurface", "RoofSurface",
                   "WallSurface", None, "+GreenRoof"]  # fmt: skip
    assert roof.tolist() == [True, False, True, True, False, False, False, False]
    sem, roof = surface_semantics(faces[:0])
    assert sem == [] and len(roof) == 0


@needs_cjval
def test_open_shells_faces_compounds_and_types(tmp: Path) -> None:
    m = pgcad.Model()
    shells = blocks(m, holes=False)
    with m:
        open_shell = pgcad.Shell(list(shells[0].faces)[1:])  # no bottom
        face = faces_from_rings(square(40, 0, 3), [4], [1], model=m)
        comp = pgcad.Compound([shells[0], shells[1]])
        solid = pgcad.Solid(shells[1])
    ShapeList([face.first]).add_label({"CityObjectType": "LandUse", "SemanticType": "X"})
    sel = ShapeList([open_shell, face.first, comp, solid])
    ShapeList([comp]).add_label({"CityObjectType": "GenericCityObject"})
    p = cj.write(tmp / "mixed.city.json", sel)
    assert_valid(p)
    objs = json.loads(p.read_text())["CityObjects"]
    kinds = [o["type"] + ":" + o["geometry"][0]["type"] for o in objs.values()]
    assert kinds == ["Building:MultiSurface", "LandUse:MultiSurface",
                     "GenericCityObject:MultiSolid", "Building:Solid"]  # fmt: skip
    # Shape labels with non-JSON values are skipped, reserved keys are not attributes.
    ShapeList([solid]).add_label({"Bad": float("nan"), "Inf": float("inf"), "Ok": 1.5})
    p = cj.write(tmp / "attrs.city.json", ShapeList([solid]))
    a = json.loads(p.read_text())["CityObjects"]["pgcad_0"]["attributes"]
    assert a["Ok"] == 1.5 and "Bad" not in a and "Inf" not in a and "CityObjectType" not in a


def test_write_errors_and_atomic(tmp: Path) -> None:
    m = pgcad.Model()
    shells = blocks(m)
    with pytest.raises(FormatError, match="empty"):
        cj.write(tmp / "e.city.json", ShapeList([]))
    with pytest.raises(FormatError, match="scale"):
        cj.write(tmp / "e.city.json", shells, scale=0)
    with pytest.raises(FormatError, match="CRS"):
        cj.write(tmp / "e.city.json", shells, crs="bogus")
    with pytest.raises(FormatError, match="does not exist"):
        cj.write(tmp / "nofolder" / "e.city.json", shells)
    with m:
        v = pgcad.Vertex(0, 0, 0)
    with pytest.raises(FormatError, match="no faces"):
        cj.write(tmp / "e.city.json", ShapeList([v]))
    assert list(tmp.iterdir()) == []
    p = pgcad.io.write(tmp / "x.cityjson", shells)
    assert p.exists() and [q.name for q in tmp.iterdir()] == ["x.cityjson"]


def test_tiny_edges_collapse(tmp: Path) -> None:
    """Corners closer than the scale merge; faces that collapse are left out."""
    with pgcad.Model():
        ring = np.array([[0, 0, 0], [4, 0, 0], [4, 0.0001, 0], [4, 3, 0], [0, 3, 0]], float)
        sliver = np.array([[10, 0, 0], [14, 0, 0], [14, 0.0002, 0]], float)
        f = faces_from_rings(np.vstack([ring, sliver]), [5, 3], [1, 1])
    with pytest.warns(UserWarning, match="1 degenerate"):
        p = cj.write(tmp / "tiny.city.json", f)
    d = json.loads(p.read_text())
    assert list(d["CityObjects"]) == ["pgcad_0"]  # the collapsed sliver is left out
    (bnd,) = [o["geometry"][0]["boundaries"] for o in d["CityObjects"].values()]
    assert [len(r[0]) for r in bnd] == [4]
    if CJVAL:
        assert_valid(p)


@needs_cjval
def test_parent_after_its_part_and_ungrouped(tmp: Path) -> None:
    m = pgcad.Model()
    shells = blocks(m)
    shells[:1].add_label({"CityObjectId": "P-1", "CityObjectType": "BuildingPart",
                          "CityObjectParent": "P"})  # fmt: skip
    shells[1:].add_label({"CityObjectId": "P"})
    p = cj.write(tmp / "order.city.json", shells)
    assert_valid(p)
    objs = json.loads(p.read_text())["CityObjects"]
    assert sorted(objs) == ["P", "P-1"]
    assert objs["P"]["children"] == ["P-1"] and objs["P"]["geometry"][0]["type"] == "Solid"
    assert objs["P-1"]["parents"] == ["P"]
    # group_by: shapes without the key keep their own object.
    m2 = pgcad.Model()
    shells2 = blocks(m2)
    extra = faces_from_rings(square(50, 0, 2), [4], [1], model=m2)
    p = cj.write(tmp / "ungrouped.city.json", shells2 + extra, group_by="BuildingId")
    assert list(json.loads(p.read_text())["CityObjects"]) == ["B1", "pgcad_2"]
    assert_valid(p)


# ----------------------------------------------------------------------------- round trip
@needs_cjval
def test_round_trip(tmp: Path) -> None:
    m = pgcad.Model()
    shells = blocks(m)
    roofs = shells.unfold(ShapeType.FACE).labeled(Location="Top")
    roofs.add_label({"RoofPart": "Flat"})
    p = cj.write(tmp / "rt.city.json", shells)
    assert_valid(p)
    back = cj.read(p)
    m2 = back.model
    assert m2 is not m and len(back) == len(shells)
    assert m2.crs == "EPSG:32635" and np.allclose(m2.origin, m.origin)
    assert [s.type for s in back] == [ShapeType.SOLID, ShapeType.SOLID]
    assert np.allclose(back.volumes, shells.volumes, rtol=1e-6)
    assert np.allclose(back.areas, shells.areas, rtol=1e-6)
    lo, hi = back.bbox
    lo0, hi0 = shells.bbox
    assert np.allclose(lo, lo0, atol=1e-3) and np.allclose(hi, hi0, atol=1e-3)
    for s0, s in zip(shells, back, strict=True):
        for k in ("BuildingId", "Name", "Levels", "Operation"):
            assert s.labels.get(k) == s0.labels.get(k)
        assert s.labels.get("CityObjectType") == "Building" and s.labels.get("lod") == "2"
        assert s.labels.get("GeometryType") == "Solid"
        f = s.shells.first.faces
        assert len(f.labeled(Location="Roof", SemanticType="RoofSurface")) == 1
        assert len(f.labeled(Location="Bottom")) == 1
        assert len(f.labeled(Location="Side")) == len(f) - 2
        assert s.shells.first.labels.get("CityObjectId") == s.labels.get("CityObjectId")
    # Holes came back as holes.
    top = back[0].shells.first.faces.labeled(Location="Roof").first
    assert len(top.holes) == 1 and top.area == pytest.approx(84.0)
    # Writing what was read gives the same file content (ids, attributes, geometry).
    p2 = cj.write(tmp / "rt2.city.json", back)
    assert_valid(p2)
    d1, d2 = json.loads(p.read_text()), json.loads(p2.read_text())
    assert d1["vertices"] == d2["vertices"]
    assert [o["geometry"] for o in d1["CityObjects"].values()] == [
        o["geometry"] for o in d2["CityObjects"].values()
    ]
    assert list(d2["CityObjects"]) == list(d1["CityObjects"])


def test_indented_output_is_the_same_document(tmp: Path) -> None:
    """The pretty-printed file (stdlib json) holds the same document as the compact one
    (orjson)."""
    m = pgcad.Model()
    shells = blocks(m)
    fast = json.loads(cj.write(tmp / "fast.city.json", shells).read_text())
    slow_p = cj.write(tmp / "slow.city.json", shells, indent=2)
    assert json.loads(slow_p.read_text()) == fast
    back = cj.read(slow_p)
    assert np.allclose(back.volumes, shells.volumes)


def test_round_trip_parts(tmp: Path) -> None:
    m = pgcad.Model()
    shells = blocks(m)
    p = cj.write(tmp / "parts.city.json", shells, group_by="BuildingId", parts=True)
    back = cj.read(p)
    assert len(back) == 2  # the parent has no geometry
    assert back.label_values("CityObjectParent").tolist() == ["B1", "B1"]
    meta = back.model.meta["cityjson"]["objects_without_geometry"]
    assert meta["B1"]["type"] == "Building"
    assert meta["B1"]["children"] == ["B1-part1", "B1-part2"]
    # Writing again rebuilds the parent from the labels.
    p2 = cj.write(tmp / "parts2.city.json", back)
    objs = json.loads(p2.read_text())["CityObjects"]
    assert len(objs) == 3 and objs["B1"]["children"] == ["B1-part1", "B1-part2"]
    if CJVAL:
        assert_valid(p2)


# ----------------------------------------------------------------------------- reader
def _doc(**kw: Any) -> dict[str, Any]:
    d: dict[str, Any] = {
        "type": "CityJSON",
        "version": "2.0",
        "transform": {"scale": [0.001, 0.001, 0.001], "translate": [1000.0, 2000.0, 5.0]},
        "CityObjects": {},
        "vertices": [],
    }
    d.update(kw)
    return d


def test_read_messy_surfaces(tmp: Path) -> None:
    """Non-planar -> triangulated, degenerate / bad index -> skipped, tiny hole dropped."""
    v = [[0, 0, 0], [4000, 0, 0], [4000, 4000, 0], [0, 4000, 500],  # 0-3 non-planar quad
         [10000, 0, 0], [14000, 0, 0], [14000, 4000, 0], [10000, 4000, 0],  # 4-7 square
         [11000, 1000, 0], [12000, 1000, 0],  # 8-9 a 2-corner "hole"
         [20000, 0, 0], [20000, 0, 0], [21000, 0, 0]]  # fmt: skip  # 10-12 degenerate
    objs = {
        "a": {"type": "Building", "attributes": {"h": 3.5, "addr": {"street": "X", "n": 4},
                                                  "tags": [1, 2], "none": None},
              "geometry": [{"type": "MultiSurface", "lod": "2",
                            "boundaries": [[[0, 1, 2, 3]], [[4, 5, 6, 7], [8, 9]],
                                           [[10, 11, 12]], [[0, 1, 99]], []],
                            "semantics": {"surfaces": [{"type": "RoofSurface", "Slope": 30},
                                                       {"type": "GroundSurface"}],
                                          "values": [0, 1, None, 0, 0]}},
                           {"type": "MultiPoint", "lod": "0", "boundaries": [0, 1]}]},
        "b": {"type": "Building", "geometry": [{"type": "MultiSurface", "lod": "1",
                                                "boundaries": [[[10, 11, 12]]]}]},
        "c": {"type": "Building"},
    }  # fmt: skip
    p = tmp / "messy.city.json"
    p.write_text(json.dumps(_doc(CityObjects=objs, vertices=v)))
    shapes = pgcad.io.read(p)
    rep = shapes.model.meta["cityjson"]["report"]
    assert rep["objects"] == 3 and rep["shapes"] == 1
    assert rep["triangulated_surfaces"] == 1 and rep["dropped_holes"] == 1
    assert rep["skipped_surfaces"] == 4  # degenerate, bad index, empty, and b's sliver
    assert rep["skipped_geometries"] == 1
    assert set(shapes.model.meta["cityjson"]["objects_without_geometry"]) == {"b", "c"}
    (s,) = list(shapes)
    assert s.type == ShapeType.SHELL and not s.is_closed
    assert s.labels.get("h") == 3.5 and s.labels.get("addr.street") == "X"
    assert s.labels.get("addr.n") == 4 and s.labels.get("tags") is None
    faces = s.faces
    assert len(faces) == 3  # two triangles + the square
    tri = faces.labeled(Triangulated=True)
    assert len(tri) == 2 and len(tri.labeled(SemanticType="RoofSurface", Location="Roof")) == 2
    assert tri.first.labels.get("Slope") == 30
    sq = faces.labeled(SemanticType="GroundSurface").first
    assert sq.area == pytest.approx(16.0) and len(sq.holes) == 0
    assert np.allclose(shapes.model.origin, [1000, 2000, 5])
    local = shapes.model.pos.view()
    assert np.abs(local).max() < 25  # local coordinates stay small


def test_read_malformed_objects_never_crash(tmp: Path) -> None:
    v = [[0, 0, 0], [1000, 0, 0], [1000, 1000, 0], [0, 1000, 0]]
    objs = {
        "bad_solid": {"type": "Building", "geometry": [{"type": "Solid", "lod": "1",
                                                        "boundaries": [1, 2, 3]}]},
        "not_an_object": 42,
        "bad_semantics": {"type": "Building", "geometry": [{
            "type": "MultiSurface", "lod": "1", "boundaries": [[[0, 1, 2, 3]]],
            "semantics": {"surfaces": "x", "values": 7},
            "material": {"t": {"values": "nope"}}, "texture": {"t": 5}}]},
        "good": {"type": "Building", "geometry": [{"type": "MultiSurface", "lod": "1",
                                                   "boundaries": [[[0, 1, 2, 3]]]}]},
    }  # fmt: skip
    p = tmp / "bad.city.json"
    p.write_text(json.dumps(_doc(CityObjects=objs, vertices=v)))
    shapes = cj.read(p)
    assert shapes.label_values("CityObjectId").tolist() == ["bad_semantics", "good"]
    rep = shapes.model.meta["cityjson"]["report"]
    assert rep["skipped_geometries"] == 1 and rep["objects"] == 4
    assert any("malformed geometry" in x for x in rep["messages"])
    assert "bad_solid" in shapes.model.meta["cityjson"]["objects_without_geometry"]


def test_read_lod_choice_v10_and_no_transform(tmp: Path) -> None:
    box = [[[[0, 1, 2, 3]], [[4, 7, 6, 5]], [[0, 4, 5, 1]], [[1, 5, 6, 2]], [[2, 6, 7, 3]],
            [[3, 7, 4, 0]]]]  # fmt: skip
    v = [[0, 0, 0], [0, 2, 0], [2, 2, 0], [2, 0, 0], [0, 0, 3], [0, 2, 3], [2, 2, 3], [2, 0, 3]]
    v = [[x + 100.0, y + 200.0, z] for x, y, z in v]
    obj = {"type": "Building", "geometry": [
        {"type": "Solid", "lod": 1, "boundaries": box},
        {"type": "MultiSurface", "lod": 2, "boundaries": box[0][:2]}]}  # fmt: skip
    d = {"type": "CityJSON", "version": "1.0", "CityObjects": {"o": obj}, "vertices": v,
         "metadata": {"referenceSystem": "urn:ogc:def:crs:EPSG::28992"}}  # fmt: skip
    p = tmp / "v10.json"
    p.write_text(json.dumps(d))
    s = cj.read(p)
    assert s.model.crs == "EPSG:28992" and np.allclose(s.model.origin, [100, 200, 0])
    assert s.first.labels.get("lod") == "2" and len(s.first.faces) == 2
    s1 = cj.read(p, lod=1)
    assert s1.first.type == ShapeType.SOLID and s1.first.volume == pytest.approx(12.0)
    assert s1.first.labels.get("lod") == "1"
    assert len(cj.read(p, lod=3)) == 0
    assert len(cj.read(p, lod="1.0")) == 1 and len(cj.read(p, lod=2.0)) == 1


def test_read_voids_and_multisolids(tmp: Path) -> None:
    def cube(o: int, flip: bool = False) -> list[Any]:
        faces = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
        return [[[o + i for i in (f[::-1] if flip else f)]] for f in faces]

    def verts(x0: float, w: float) -> list[list[float]]:
        c = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
        return [[(x0 + w * x) * 1000, w * y * 1000 + (1 - w) * 500, w * z * 1000] for x, y, z in c]

    v = verts(0, 1) + verts(0.25, 0.5) + verts(5, 1) + verts(8, 1)
    objs = {
        "void": {"type": "Building", "geometry": [
            {"type": "Solid", "lod": "1", "boundaries": [cube(0), cube(8, flip=True)]}]},
        "multi": {"type": "GenericCityObject", "geometry": [
            {"type": "MultiSolid", "lod": "1", "boundaries": [[cube(16)], [cube(24)]]}]},
        "open": {"type": "GenericCityObject", "geometry": [
            {"type": "MultiSolid", "lod": "1", "boundaries": [[cube(16)], [cube(24)[1:]]]}]},
    }  # fmt: skip
    p = tmp / "solids.city.json"
    p.write_text(json.dumps(_doc(CityObjects=objs, vertices=v)))
    s = cj.read(p)
    assert [x.type for x in s] == [ShapeType.SOLID, ShapeType.COMPOUND, ShapeType.COMPOUND]
    assert s[0].volume == pytest.approx(1 - 0.125) and len(s[0].shells) == 2
    members = s[1:2].unfold(ShapeType.SOLID)
    assert len(members) == 2 and np.allclose(members.volumes, 1.0)
    opened = s[2:3]
    assert len(opened.unfold(ShapeType.SOLID)) == 1 and len(opened.unfold(ShapeType.SHELL)) == 2
    assert s.model.meta["cityjson"]["report"]["solids"] == 4
    out = cj.write(tmp / "solids_out.city.json", s)
    objs_out = json.loads(out.read_text())["CityObjects"]
    assert objs_out["void"]["geometry"][0]["type"] == "Solid"
    assert len(objs_out["void"]["geometry"][0]["boundaries"]) == 2  # the void shell
    assert objs_out["multi"]["geometry"][0]["type"] == "MultiSolid"
    if CJVAL:
        assert_valid(out)


def test_read_geometry_instances(tmp: Path) -> None:
    """GeometryInstance: the template's vertices through the 4x4 matrix, at the anchor."""
    cube = [[[[0, 3, 2, 1]], [[4, 5, 6, 7]], [[0, 1, 5, 4]], [[1, 2, 6, 5]], [[2, 3, 7, 6]],
             [[3, 0, 4, 7]]]]  # fmt: skip
    tv = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
    scale2 = [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 3, 0, 0, 0, 0, 1]
    ident = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    objs = {
        f"tree{k}": {"type": "SolitaryVegetationObject", "geometry": [
            {"type": "GeometryInstance", "template": 0, "boundaries": [k],
             "transformationMatrix": m}]}
        for k, m in enumerate([ident, scale2])
    }  # fmt: skip
    objs["bad"] = {"type": "SolitaryVegetationObject", "geometry": [
        {"type": "GeometryInstance", "template": 7, "boundaries": [0],
         "transformationMatrix": ident}]}  # fmt: skip
    d = _doc(CityObjects=objs, vertices=[[0, 0, 0], [10000, 0, 0]])
    d["geometry-templates"] = {"templates": [{"type": "Solid", "lod": "2", "boundaries": cube}],
                               "vertices-templates": tv}  # fmt: skip
    p = tmp / "trees.city.json"
    p.write_text(json.dumps(d))
    shapes = cj.read(p)
    assert len(shapes) == 2 and all(s.type == ShapeType.SOLID for s in shapes)
    assert np.allclose(shapes.volumes, [1.0, 12.0])
    lo, hi = shapes[1:].bbox
    assert np.allclose(lo, [10, 0, 0]) and np.allclose(hi, [12, 2, 3])
    assert shapes.label_values("lod").tolist() == ["2", "2"]
    assert shapes.model.meta["cityjson"]["report"]["skipped_geometries"] == 1


def test_read_cityjsonseq(tmp: Path) -> None:
    m = pgcad.Model()
    shells = blocks(m)
    d = json.loads(cj.write(tmp / "a.city.json", shells).read_text())
    header = {k: d[k] for k in ("type", "version", "transform", "metadata")}
    header["CityObjects"], header["vertices"] = {}, []
    lines = [json.dumps(header)]
    verts = d["vertices"]
    for oid, o in d["CityObjects"].items():
        used = sorted(
            {i for sh in o["geometry"][0]["boundaries"] for s in sh for r in s for i in r}
        )
        remap = {old: new for new, old in enumerate(used)}
        g = json.loads(json.dumps(o["geometry"][0]))
        g["boundaries"] = [[[[remap[i] for i in r] for r in s] for s in sh]
                           for sh in g["boundaries"]]  # fmt: skip
        feat = {"type": "CityJSONFeature", "id": oid,
                "CityObjects": {oid: {**o, "geometry": [g]}},
                "vertices": [verts[i] for i in used]}  # fmt: skip
        lines.append(json.dumps(feat))
    p = tmp / "a.city.jsonl"
    p.write_text("\n".join(lines) + "\n")
    back = cj.read(p)
    assert len(back) == 2 and np.allclose(back.volumes, shells.volumes, rtol=1e-6)
    assert back.model.crs == "EPSG:32635"


def cjval_seq(path: Path) -> str:
    assert CJVAL is not None
    with open(path, "rb") as f:
        out = subprocess.run([CJVAL, "-s"], stdin=f, capture_output=True, timeout=120)
    return (out.stdout + out.stderr).decode("utf-8", "replace")


def test_write_cityjsonseq(tmp: Path) -> None:
    from pgcad import TextureMapping, textures

    m = pgcad.Model()
    shells = blocks(m)
    shells.set_material(textures.material("brick"))
    TextureMapping("UV", shells).set_value("box").apply()
    p = cj.write(tmp / "s.city.jsonl", shells, group_by="BuildingId", parts=True)
    lines = [json.loads(x) for x in p.read_text().splitlines()]
    assert [x["type"] for x in lines] == ["CityJSON", "CityJSONFeature"]
    head, feat = lines
    assert head["CityObjects"] == {} and head["vertices"] == [] and "transform" in head
    assert feat["id"] == "B1" and sorted(feat["CityObjects"]) == ["B1", "B1-part1", "B1-part2"]
    assert len(feat["vertices"]) == 24 and len(feat["appearance"]["vertices-texture"]) > 0
    if CJVAL:
        verdict = cjval_seq(p)
        assert "invalid:  0/2" in verdict and "valid:    2/2" in verdict, verdict
    back = cj.read(p)
    assert len(back) == 2 and np.allclose(back.volumes, shells.volumes)
    bf = back.unfold(ShapeType.FACE)
    for a, b in zip(shells.unfold(ShapeType.FACE), bf, strict=True):
        assert np.allclose(a.uvs, b.uvs, atol=1e-6)
    # seq=True forces it whatever the name.
    q = cj.write(tmp / "s2.city.json", shells, seq=True)
    assert len(q.read_text().splitlines()) == 3


def test_read_errors(tmp: Path) -> None:
    p = tmp / "x.json"
    p.write_text('{"type": "FeatureCollection", "features": []}')
    with pytest.raises(FormatError, match="not a CityJSON"):
        pgcad.io.read(p)
    p.write_text("{nope")
    with pytest.raises(FormatError, match="not JSON"):
        cj.read(p)
    with pytest.raises(FormatError, match="no such file"):
        cj.read(tmp / "missing.city.json")


# ----------------------------------------------------------------------------- real data
@pytest.mark.parametrize("name", sorted(REAL))
def test_read_real_files(name: str, tmp: Path) -> None:
    p = real(name)
    src = json.loads(p.read_text())
    shapes = pgcad.io.read(p)
    m = shapes.model
    info = m.meta["cityjson"]
    rep = info["report"]
    assert info["version"] == REAL[name] and rep["objects"] == len(src["CityObjects"])
    n_geo = sum(1 for o in src["CityObjects"].values() if o.get("geometry"))
    assert len(shapes) == n_geo == rep["shapes"]
    assert len(shapes) + len(info["objects_without_geometry"]) == rep["objects"]
    assert np.allclose(m.origin, src["transform"]["translate"])
    assert np.abs(m.pos.view()).max() < 2000
    n_surf = sum(len(s) for o in src["CityObjects"].values() for g in o.get("geometry", [])
                 for s in _surfaces(g))  # fmt: skip
    assert rep["faces"] >= n_surf - rep["skipped_surfaces"]
    ids = shapes.label_values("CityObjectId").tolist()
    assert ids == [k for k, o in src["CityObjects"].items() if o.get("geometry")]
    assert set(shapes.label_values("CityObjectType").tolist()) <= {
        o["type"] for o in src["CityObjects"].values()
    }
    ref = (src.get("metadata") or {}).get("referenceSystem")
    assert m.crs == (cj.crs_from_reference_system(ref) if ref else None)
    faces = shapes.unfold(ShapeType.FACE)
    assert len(faces) == rep["faces"] and np.all(faces.areas > 0)
    if name == "DH_01_subs.city.json":
        assert rep["solids"] == 9 and all(s.type == ShapeType.SOLID for s in shapes)
        parts = shapes.labeled(CityObjectType="BuildingPart")
        assert len(parts) == 8 and all(isinstance(v, str) for v in
                                       parts.label_values("CityObjectParent"))  # fmt: skip
        assert len(faces.labeled(SemanticType="RoofSurface", Location="Roof")) >= 13
        assert shapes.first.labels.get("roofType") == "1000"
        assert np.all(shapes.volumes > 0)
    if name == "rotterdam_subset.city.json":
        assert rep["skipped_surfaces"] == 12  # real zero-area walls in the data
        assert len(faces.labeled(Location="Side", SemanticType="WallSurface")) > 100
    # Write back: valid, same objects.
    out = cj.write(tmp / ("out_" + name), shapes)
    objs = json.loads(out.read_text())["CityObjects"]
    assert len(objs) == len(src["CityObjects"])
    assert set(objs) == set(src["CityObjects"])
    if CJVAL:
        assert_valid(out)
    again = cj.read(out)
    assert len(again) == len(shapes)
    assert np.allclose(again.areas, shapes.areas, rtol=1e-4)


def _surfaces(g: dict[str, Any]) -> list[Any]:
    b = g.get("boundaries", [])
    t = g.get("type")
    if t in ("MultiSurface", "CompositeSurface"):
        return [b]
    if t == "Solid":
        return list(b)
    if t in ("MultiSolid", "CompositeSolid"):
        return [sh for solid in b for sh in solid]
    return []


@needs_cjval
@pytest.mark.parametrize("name", sorted(REAL))
def test_real_files_valid_per_cjval(name: str) -> None:
    assert_valid(real(name))


def test_appearance_round_trip(tmp: Path) -> None:
    """Materials and textured UVs are written (images beside the file) and read back."""
    from pgcad import Projection, TextureMapping, textures

    m = pgcad.Model()
    shells = blocks(m)
    faces = shells.unfold(ShapeType.FACE)
    walls = faces.labeled(Location="Side")
    walls.set_material(textures.material("brick"))
    shells[1:].set_material(textures.material("plaster", textured=False))  # object fallback
    TextureMapping("UV", walls).set_value(Projection("planar", textures.TILE_SIZE["brick"])).apply()
    p = cj.write(tmp / "tex.city.json", shells)
    assert sorted(x.name for x in tmp.iterdir()) == ["tex.city.json", "tex_brick.png"]
    assert (tmp / "tex_brick.png").read_bytes() == textures.texture("brick")
    if CJVAL:
        assert_valid(p)
    d = json.loads(p.read_text())
    app = d["appearance"]
    assert [x["name"] for x in app["materials"]] == ["brick", "plaster"]
    assert app["textures"] == [{"type": "PNG", "image": "tex_brick.png"}]
    g0 = d["CityObjects"]["pgcad_0"]["geometry"][0]
    mv = g0["material"]["pgcad"]["values"][0]
    assert mv[:2] == [None, None] and set(mv[2:]) == {0}
    tv = g0["texture"]["pgcad"]["values"][0]
    assert tv[0] == [[None]] and all(len(r) == 5 and r[0] == 0 for s in tv[2:] for r in s)
    g1 = d["CityObjects"]["pgcad_1"]["geometry"][0]
    assert set(g1["material"]["pgcad"]["values"][0]) == {0, 1}  # walls brick, others plaster
    back = cj.read(p)
    bf = back.unfold(ShapeType.FACE)
    for a, b in zip(faces, bf, strict=True):
        if a.uvs is None:
            assert b.uvs is None
        else:
            assert np.allclose(a.uvs, b.uvs, atol=1e-6)
    mats = bf.materials
    assert {x.name for x in mats[:10] if x} == {"brick"}
    brick = bf.labeled(Location="Side").first.material
    assert brick.texture == str(tmp / "tex_brick.png") and brick.base_color == (1, 1, 1, 1)
    plain = back[1].shells.first.faces.labeled(Location="Roof").first.material
    assert plain.name == "plaster"
    assert plain.base_color[:3] == pytest.approx(textures.mean_color("plaster"), abs=1e-5)
    # appearance=False writes and reads none of it.
    p2 = cj.write(tmp / "plain.city.json", shells, appearance=False)
    assert "appearance" not in json.loads(p2.read_text())
    assert not (tmp / "plain_brick.png").exists()
    assert all(x is None for x in cj.read(p, appearance=False).unfold(ShapeType.FACE).materials)


def test_failed_write_leaves_nothing(tmp: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from pgcad import TextureMapping, textures

    m = pgcad.Model()
    shells = blocks(m)
    shells.set_material(textures.material("brick"))
    TextureMapping("UV", shells).set_value("box").apply()

    real_open = cj_writer.atomic_open

    def failing_open(path: Any, mode: str = "wb") -> Any:
        if str(path).endswith(".city.json"):
            raise FormatError("disk on fire")
        return real_open(path, mode)

    monkeypatch.setattr(cj_writer, "atomic_open", failing_open)
    with pytest.raises(FormatError, match="disk on fire"):
        cj.write(tmp / "x.city.json", shells)
    assert list(tmp.iterdir()) == []


def test_real_appearance(tmp: Path) -> None:
    p = real("rotterdam_subset.city.json")
    src = json.loads(p.read_text())
    shapes = cj.read(p)
    m = shapes.model
    n_tex = len(src["appearance"]["textures"])
    assert 0.9 * n_tex <= len(m.materials) <= n_tex  # one per (used) texture image
    assert (m.uv_start.view() >= 0).sum() > 200
    msgs = m.meta["cityjson"]["report"]["messages"]
    assert any("texture image not found" in x for x in msgs)  # the images are not shipped
    p = real("DH_01_subs.city.json")
    src = json.loads(p.read_text())
    shapes = cj.read(p)
    faces = shapes.unfold(ShapeType.FACE)
    assert all(x is not None for x in faces.materials)
    names = {x.name for x in faces.materials}
    assert names <= {x["name"] for x in src["appearance"]["materials"]}
