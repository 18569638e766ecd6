"""glTF / GLB writer and reader: validity (Khronos validator), layout, metadata, round trips."""

from __future__ import annotations

import json
import os
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pgcad
from pgcad import ShapeList, ShapeType
from pgcad.io import FormatError, gltf
from pgcad.io.gltf import writer as gltf_writer

Sample = Any


def load(path: Path) -> tuple[dict[str, Any], bytes]:
    """The JSON document and binary buffer of a .glb or .gltf file."""
    raw = path.read_bytes()
    if raw[:4] == b"glTF":
        _magic, version, length = struct.unpack_from("<III", raw)
        assert (version, length) == (2, len(raw))
        jlen, _jtype = struct.unpack_from("<II", raw, 12)
        doc = json.loads(raw[20 : 20 + jlen])
        blen, _btype = struct.unpack_from("<II", raw, 20 + jlen)
        return doc, raw[28 + jlen : 28 + jlen + blen]
    doc = json.loads(raw)
    import base64

    uri = doc["buffers"][0]["uri"]
    if uri.startswith("data:"):
        return doc, base64.b64decode(uri.split(",", 1)[1])
    return doc, (path.parent / uri).read_bytes()


def accessor(doc: dict[str, Any], binary: bytes, i: int) -> np.ndarray:
    a = doc["accessors"][i]
    bv = doc["bufferViews"][a["bufferView"]]
    dt = {5126: "<f4", 5123: "<u2", 5125: "<u4"}[a["componentType"]]
    k = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}[a["type"]]
    stride = bv.get("byteStride", np.dtype(dt).itemsize * k)
    off = bv["byteOffset"] + a.get("byteOffset", 0)
    rows = [np.frombuffer(binary, dt, k, off + j * stride) for j in range(a["count"])]
    return np.array(rows)


def table_column(doc: dict[str, Any], binary: bytes, prop: str) -> list[Any]:
    """Decode one column of the EXT_structural_metadata property table."""
    ext = doc["extensions"]["EXT_structural_metadata"]
    cls = ext["schema"]["classes"]["shape"]["properties"][prop]
    t = ext["propertyTables"][0]
    col = t["properties"][prop]
    n = t["count"]

    def view(i: int) -> bytes:
        bv = doc["bufferViews"][i]
        assert bv["byteOffset"] % 8 == 0
        return binary[bv["byteOffset"] : bv["byteOffset"] + bv["byteLength"]]

    if cls["type"] == "STRING":
        ot = {"UINT8": "<u1", "UINT16": "<u2", "UINT32": "<u4"}[col["stringOffsetType"]]
        offs = np.frombuffer(view(col["stringOffsets"]), ot)
        assert len(offs) == n + 1
        data = view(col["values"])
        return [data[offs[i] : offs[i + 1]].decode() for i in range(n)]
    if cls["type"] == "BOOLEAN":
        bits = np.unpackbits(np.frombuffer(view(col["values"]), np.uint8), bitorder="little")
        return [bool(b) for b in bits[:n]]
    dt = {"FLOAT64": "<f8", "INT64": "<i8"}[cls["componentType"]]
    return np.frombuffer(view(col["values"]), dt)[:n].tolist()


# ----------------------------------------------------------------------------- validity
@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_validator_reports_no_error(
    sample: Sample, suffix: str, tmp_path: Path, gltf_errors: Any
) -> None:
    p = gltf.write(tmp_path / f"{sample.name}{suffix}", sample.shapes)
    assert gltf_errors(p) == []


@pytest.mark.parametrize(
    "options",
    [
        {"group_by": "BuildingId"},
        {"group_by": lambda s: s.index % 2},
        {"features": False},
        {"center": False},
        {"merge": True},
        {"merge": True, "group_by": "BuildingId"},
    ],
)
@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_validator_options(
    town: Sample, options: dict[str, Any], suffix: str, tmp_path: Path, gltf_errors: Any
) -> None:
    p = gltf.write(tmp_path / f"town{suffix}", town.shapes, **options)
    assert gltf_errors(p) == []


def test_validator_sidecar_bin(town: Sample, tmp_path: Path, gltf_errors: Any) -> None:
    p = gltf.write(tmp_path / "town.gltf", town.shapes, embed=False)
    assert (tmp_path / "town.bin").is_file()
    assert json.loads(p.read_text())["buffers"][0]["uri"] == "town.bin"
    assert gltf_errors(p) == []


def test_textured_glb_embeds_image(tmp_path: Path, gltf_errors: Any, make_sample: Any) -> None:
    s = make_sample("textured")
    for suffix in (".glb", ".gltf"):
        p = gltf.write(tmp_path / f"t{suffix}", s.shapes)
        doc, binary = load(p)
        assert gltf_errors(p) == []
        mat = doc["materials"][0]
        assert mat["name"] == "facade"
        tex = mat["pbrMetallicRoughness"]["baseColorTexture"]["index"]
        image = doc["images"][doc["textures"][tex]["source"]]
        prim = doc["meshes"][0]["primitives"][0]
        uv = accessor(doc, binary, prim["attributes"]["TEXCOORD_0"])
        # glTF's v runs down: (u, 1 - v) of the stored UVs.
        assert sorted(map(tuple, uv.tolist())) == sorted([(0, 1), (1, 1), (1, 0), (0, 0)])
        if suffix == ".glb":
            assert image["mimeType"] == "image/png" and "uri" not in image
            bv = doc["bufferViews"][image["bufferView"]]
            assert binary[bv["byteOffset"] : bv["byteOffset"] + 8] == b"\x89PNG\r\n\x1a\n"
        else:
            assert image["uri"].startswith("data:image/png;base64,")


def test_texture_from_file_path(tmp_path: Path, make_sample: Any, png: bytes) -> None:
    img = tmp_path / "brick.png"
    img.write_bytes(png)
    s = make_sample("box")
    s.shapes.set_material(pgcad.Material("brick", texture=str(img)))
    doc, _ = load(gltf.write(tmp_path / "b.glb", s.shapes))
    assert doc["images"][0]["mimeType"] == "image/png"
    # No UVs in the model: planar ones are generated for the texture.
    assert "TEXCOORD_0" in doc["meshes"][0]["primitives"][0]["attributes"]


def test_bad_texture_is_a_format_error(tmp_path: Path, make_sample: Any) -> None:
    s = make_sample("box")
    s.shapes.set_material(pgcad.Material("x", texture=b"GIF89a...."))
    with pytest.raises(FormatError, match="PNG or JPEG"):
        gltf.write(tmp_path / "b.glb", s.shapes)
    s.shapes.set_material(pgcad.Material("y", texture=str(tmp_path / "missing.png")))
    with pytest.raises(FormatError, match=r"missing\.png"):
        gltf.write(tmp_path / "b.glb", s.shapes)
    assert os.listdir(tmp_path) == []


# ----------------------------------------------------------------------------- layout
def test_node_extras_layout(sample: Sample, tmp_path: Path) -> None:
    doc, _ = load(gltf.write(tmp_path / "s.glb", sample.shapes))
    assert len(doc["nodes"]) == len(sample.shapes)
    assert doc["scenes"][doc["scene"]]["nodes"] == list(range(len(sample.shapes)))
    for node, shape in zip(doc["nodes"], sample.shapes, strict=True):
        assert list(node["extras"]) == ["pgcad"]
        assert node["extras"]["pgcad"] == {
            "id": f"{shape.type.name.capitalize()}#{shape.index}",
            "type": shape.type.name,
            "labels": shape.labels.to_list(),
        }
    origin = doc["scenes"][0]["extras"]["pgcad"]
    assert origin["crs"] == sample.model.crs
    lo, hi = sample.world_bbox
    want = (lo + hi) / 2
    want[2] = sample.model.origin[2]  # plan centre only: the ground stays at y = 0
    np.testing.assert_allclose(origin["origin"], want)
    assert doc["asset"]["extras"]["pgcad"]["origin"] == origin["origin"]


@pytest.mark.parametrize(
    ("crs", "epsg"),
    [("EPSG:32635", 32635), ("+proj=tmerc +lat_0=60 +lon_0=25 +k=1 +ellps=WGS84 +units=m", None)],
)
def test_ground_at_y0_and_placement_in_asset_extras(
    town: Sample, tmp_path: Path, crs: str, epsg: int | None
) -> None:
    town.model.crs, town.model.origin = crs, np.array([385_000.0, 6_672_000.0, 12.0])
    doc, _ = load(gltf.write(tmp_path / "t.glb", town.shapes))
    ys = [doc["accessors"][p["attributes"]["POSITION"]]["min"][1]
          for m in doc["meshes"] for p in m["primitives"]]  # fmt: skip
    assert min(ys) == 0.0  # the ground (local z = 0) stays at y = 0, no CESIUM_RTC
    assert "CESIUM_RTC" not in json.dumps(doc)
    place = doc["asset"]["extras"]["pgcad"]
    assert place["crs"] == crs and place["epsg"] == epsg and place["origin"][2] == 12.0


def test_y_up_and_local_origin(sample: Sample, tmp_path: Path) -> None:
    doc, binary = load(gltf.write(tmp_path / "s.glb", sample.shapes))
    lo = np.min(
        [
            doc["accessors"][p["attributes"]["POSITION"]]["min"]
            for m in doc["meshes"]
            for p in m["primitives"]
        ],
        axis=0,
    )
    hi = np.max(
        [
            doc["accessors"][p["attributes"]["POSITION"]]["max"]
            for m in doc["meshes"]
            for p in m["primitives"]
        ],
        axis=0,
    )
    # glTF (x, y, z) = pgcad (x, z, -y) about the plan centre of the bbox, heights kept
    blo, bhi = sample.shapes.bbox
    size = bhi - blo
    np.testing.assert_allclose(hi - lo, [size[0], size[2], size[1]], atol=1e-5)
    np.testing.assert_allclose((hi + lo)[[0, 2]], 0, atol=1e-5)
    np.testing.assert_allclose([lo[1], hi[1]], [blo[2], bhi[2]], atol=1e-5)
    # min/max are exact bounds of the data
    for m in doc["meshes"]:
        for p in m["primitives"]:
            a = doc["accessors"][p["attributes"]["POSITION"]]
            pos = accessor(doc, binary, p["attributes"]["POSITION"])
            assert pos.min(axis=0).tolist() == pytest.approx(a["min"], abs=0)
            assert pos.max(axis=0).tolist() == pytest.approx(a["max"], abs=0)
            nrm = accessor(doc, binary, p["attributes"]["NORMAL"])
            np.testing.assert_allclose(np.linalg.norm(nrm, axis=1), 1, atol=1e-6)


def test_buffer_views_aligned_and_indices_small(town: Sample, tmp_path: Path) -> None:
    doc, binary = load(gltf.write(tmp_path / "t.glb", town.shapes))
    assert all(bv["byteOffset"] % 4 == 0 for bv in doc["bufferViews"])
    assert len(binary) % 4 == 0
    idx = {
        doc["accessors"][p["indices"]]["componentType"]
        for m in doc["meshes"]
        for p in m["primitives"]
    }
    assert idx == {5123}  # uint16 when every primitive is small


def test_materials(town: Sample, tmp_path: Path) -> None:
    town.shapes[1].material = pgcad.Material(
        "glass", (0.2, 0.4, 0.9, 0.5), metallic=0.7, roughness=0.1
    )
    # a face with its own material inside the shell splits the node into two primitives
    town.shapes[2].faces[1].material = pgcad.Material("roof", "red")
    doc, _ = load(gltf.write(tmp_path / "t.glb", town.shapes))
    names = [m["name"] for m in doc["materials"]]
    assert set(names) == {"pgcad-default", "glass", "roof"}
    glass = doc["materials"][names.index("glass")]
    pbr = glass["pbrMetallicRoughness"]
    assert pbr["baseColorFactor"] == [0.2, 0.4, 0.9, 0.5]
    assert (pbr["metallicFactor"], pbr["roughnessFactor"]) == (0.7, 0.1)
    assert glass["alphaMode"] == "BLEND"
    mats = [[names[p["material"]] for p in m["primitives"]] for m in doc["meshes"]]
    assert mats[1] == ["glass"]
    assert sorted(mats[2]) == ["pgcad-default", "roof"]
    assert all(len(m) == 1 for k, m in enumerate(mats) if k != 2)


def test_grouping_by_label(town: Sample, tmp_path: Path) -> None:
    doc, binary = load(gltf.write(tmp_path / "t.glb", town.shapes, group_by="BuildingId"))
    ex = [n["extras"]["pgcad"] for n in doc["nodes"]]
    assert [e["id"] for e in ex] == ["A", "B", "C", "D"]
    assert {e["type"] for e in ex} == {"COMPOUND"}
    first = town.shapes[0].labels.to_list()
    assert ex[0]["labels"] == [*first, {"BuildingId": "A"}]
    # node A holds the faces of two shells: 2 x 6 faces, 24 + 24 corners
    prim = doc["meshes"][0]["primitives"][0]
    assert doc["accessors"][prim["attributes"]["POSITION"]]["count"] == 48
    assert table_column(doc, binary, "BuildingId") == ["A", "B", "C", "D"]


def test_grouping_by_callable(town: Sample, tmp_path: Path) -> None:
    doc, _ = load(gltf.write(tmp_path / "t.glb", town.shapes, group_by=lambda s: s.index < 2))
    ex = [n["extras"]["pgcad"] for n in doc["nodes"]]
    assert [e["id"] for e in ex] == ["True", "False"]
    assert ex[1]["labels"][-1] == {"Group": False}


def test_feature_ids_and_property_table(town: Sample, tmp_path: Path) -> None:
    doc, binary = load(gltf.write(tmp_path / "t.glb", town.shapes))
    assert set(doc["extensionsUsed"]) == {"EXT_mesh_features", "EXT_structural_metadata"}
    assert "extensionsRequired" not in doc
    for k, m in enumerate(doc["meshes"]):
        for p in m["primitives"]:
            fid = p["extensions"]["EXT_mesh_features"]["featureIds"]
            assert fid == [{"featureCount": 1, "attribute": 0, "propertyTable": 0}]
            vals = accessor(doc, binary, p["attributes"]["_FEATURE_ID_0"])
            assert set(vals.ravel().tolist()) == {k}
    ext = doc["extensions"]["EXT_structural_metadata"]
    props = ext["schema"]["classes"]["shape"]["properties"]
    assert props["BuildingId"]["type"] == "STRING"
    assert props["Part"] == {
        "name": "Part",
        "description": "pgcad label 'Part'",
        "type": "SCALAR",
        "componentType": "INT64",
    }
    assert ext["propertyTables"][0]["count"] == 6
    assert table_column(doc, binary, "id") == [f"Shell#{s.index}" for s in town.shapes]
    assert table_column(doc, binary, "BuildingId") == list("AABCCD")
    assert table_column(doc, binary, "Part") == [0, 1, 2, 3, 4, 5]
    assert table_column(doc, binary, "Operation") == ["Extr1"] * 6


def test_property_types_and_missing_values(tmp_path: Path, make_sample: Any) -> None:
    s = make_sample("triangle")
    with s.model:
        g = pgcad.Face(
            pgcad.Wire([pgcad.Vertex(5, 0), pgcad.Vertex(6, 0), pgcad.Vertex(5, 1)], closed=True)
        )
    g.add_label({"Weight": 2, "Odd key!": "x"})
    doc, binary = load(gltf.write(tmp_path / "t.glb", s.shapes + ShapeList([g])))
    props = doc["extensions"]["EXT_structural_metadata"]["schema"]["classes"]["shape"]["properties"]
    assert props["Kind"]["noData"] == ""
    assert table_column(doc, binary, "Kind") == ["sail2", ""]
    assert props["Weight"]["componentType"] == "FLOAT64"
    assert table_column(doc, binary, "Weight") == [1.5, 2.0]
    assert props["Odd_key_"]["name"] == "Odd key!"
    assert table_column(doc, binary, "Odd_key_") == ["", "x"]
    assert props["Flag"]["type"] == "STRING"  # missing booleans are stored as text


def test_string_offsets_in_the_narrowest_type(tmp_path: Path, make_sample: Any) -> None:
    s = make_sample("triangle")
    with s.model:
        g = pgcad.Face(
            pgcad.Wire([pgcad.Vertex(5, 0), pgcad.Vertex(6, 0), pgcad.Vertex(5, 1)], closed=True)
        )
    s.shapes[0].add_label(
        {"Long": "x" * 300, "Short": "ab", "Empty": "", "Both": True, "Mixed": "a"}
    )
    g.add_label({"Both": False, "Empty": "", "Mixed": 2.5})
    doc, binary = load(gltf.write(tmp_path / "t.glb", s.shapes + ShapeList([g])))
    ext = doc["extensions"]["EXT_structural_metadata"]
    table = ext["propertyTables"][0]["properties"]
    props = ext["schema"]["classes"]["shape"]["properties"]
    assert table["Long"]["stringOffsetType"] == "UINT16"  # 300 bytes
    assert table["Short"]["stringOffsetType"] == "UINT8"
    assert table_column(doc, binary, "Long") == ["x" * 300, ""]
    assert table_column(doc, binary, "Short") == ["ab", ""]
    assert "Empty" not in table  # only empty strings: no column
    assert props["Both"]["type"] == "BOOLEAN"
    assert table_column(doc, binary, "Both") == [True, False]
    assert props["Mixed"]["type"] == "STRING"  # text and a number: text
    assert table_column(doc, binary, "Mixed") == ["a", "2.5"]


def test_merged_mesh_layout(town: Sample, tmp_path: Path) -> None:
    doc, binary = load(gltf.write(tmp_path / "t.glb", town.shapes, merge=True))
    assert len(doc["nodes"]) == len(doc["meshes"]) == 1
    assert doc["scenes"][0]["nodes"] == [0]
    feats = doc["nodes"][0]["extras"]["pgcad"]["features"]
    assert feats == {
        "count": 6,
        "propertyTable": 0,
        "id": "id",
        "type": "type",
        "labels": "pgcad_labels",
    }
    prims = doc["meshes"][0]["primitives"]
    assert len(prims) == len({p["material"] for p in prims})  # one primitive per material
    seen: set[int] = set()
    for p in prims:
        vals = set(accessor(doc, binary, p["attributes"]["_FEATURE_ID_0"]).ravel().tolist())
        fid = p["extensions"]["EXT_mesh_features"]["featureIds"][0]
        assert fid["featureCount"] == len(vals)
        seen |= vals
    assert seen == set(range(6))
    labels = [json.loads(t) for t in table_column(doc, binary, "pgcad_labels")]
    assert labels == [s.labels.to_list() for s in town.shapes]
    assert table_column(doc, binary, "id") == [f"Shell#{s.index}" for s in town.shapes]


def test_merge_by_default_above_threshold(town: Sample, tmp_path: Path, monkeypatch: Any) -> None:
    monkeypatch.setattr(gltf_writer, "MERGE_ABOVE", 5)
    doc, _ = load(gltf.write(tmp_path / "t.glb", town.shapes))
    assert len(doc["nodes"]) == 1
    doc, _ = load(gltf.write(tmp_path / "g.glb", town.shapes, group_by="BuildingId"))
    assert len(doc["nodes"]) == 4  # four groups: under the threshold
    doc, _ = load(gltf.write(tmp_path / "n.glb", town.shapes, merge=False))
    assert len(doc["nodes"]) == 6


def test_features_off(town: Sample, tmp_path: Path) -> None:
    doc, _ = load(gltf.write(tmp_path / "t.glb", town.shapes, features=False))
    assert "extensionsUsed" not in doc
    assert all(
        "_FEATURE_ID_0" not in p["attributes"] for m in doc["meshes"] for p in m["primitives"]
    )


# ----------------------------------------------------------------------------- round trip
@pytest.mark.parametrize("merge", [False, True], ids=["nodes", "merged"])
@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_round_trip(sample: Sample, suffix: str, merge: bool, tmp_path: Path) -> None:
    p = pgcad.io.write(tmp_path / f"s{suffix}", sample.shapes, merge=merge)
    back = pgcad.io.read(p)
    assert len(back) == len(sample.shapes)
    m = back.model
    assert m is not sample.model and m.crs == sample.model.crs
    assert back.unfold(ShapeType.FACE).areas.sum() == pytest.approx(sample.area, rel=1e-6)
    lo, hi = back.bbox
    elo, ehi = sample.world_bbox
    np.testing.assert_allclose(lo + m.origin, elo, atol=1e-4)
    np.testing.assert_allclose(hi + m.origin, ehi, atol=1e-4)
    for a, b in zip(back, sample.shapes, strict=True):
        assert a.labels.to_list() == b.labels.to_list()
        assert a.type == b.type
    if sample.closed:
        np.testing.assert_allclose(back.volumes, sample.shapes.volumes, rtol=1e-6)
        assert all(s.is_closed for s in back)
        # coplanar triangles were merged back: as many faces as before
        assert [len(s.faces) for s in back] == [len(s.faces) for s in sample.shapes]
    assert m.meta["gltf_ids"] == [f"{s.type.name.capitalize()}#{s.index}" for s in sample.shapes]


@pytest.mark.parametrize("merge", [False, True], ids=["nodes", "merged"])
def test_round_trip_materials_and_uvs(tmp_path: Path, make_sample: Any, merge: bool) -> None:
    s = make_sample("textured")
    back = gltf.read(gltf.write(tmp_path / "t.glb", s.shapes, merge=merge))
    f = back[0]
    assert f.type == ShapeType.FACE
    assert f.material.name == "facade"
    assert f.material.texture == s.shapes[0].material.texture
    uv = {
        tuple(np.round(p, 6)): tuple(q)
        for p, q in zip(
            back.model.pos.view()[f.vertices.indices] + back.model.origin, f.uvs, strict=True
        )
    }
    want = {
        tuple(np.round(p, 6)): tuple(q)
        for p, q in zip(
            s.model.pos.view()[s.shapes[0].vertices.indices], s.shapes[0].uvs, strict=True
        )
    }
    assert uv == want
    box = make_sample("box")
    back = gltf.read(gltf.write(tmp_path / "b.glb", box.shapes))
    mats = {fc.material.name if fc.material else None for fc in back[0].faces}
    assert mats == {"brick"}
    assert back[0].faces[0].material.metallic == pytest.approx(0.1)


def test_round_trip_groups(town: Sample, tmp_path: Path) -> None:
    back = gltf.read(gltf.write(tmp_path / "t.glb", town.shapes, group_by="BuildingId"))
    assert len(back) == 4
    assert back.label_values("BuildingId").tolist() == list("ABCD")
    assert back.volumes.sum() == pytest.approx(town.shapes.volumes.sum())


def test_read_without_merging(tmp_path: Path, make_sample: Any) -> None:
    s = make_sample("holed")
    p = gltf.write(tmp_path / "h.glb", s.shapes)
    back = gltf.read(p, merge=False)
    n_tri = len(s.shapes.triangulate()[1])
    assert len(back[0].faces) == n_tri
    assert back[0].area == pytest.approx(s.area)
    assert back[0].volume == pytest.approx(s.shapes[0].volume)


def test_read_rejects_garbage(tmp_path: Path) -> None:
    p = tmp_path / "x.glb"
    p.write_bytes(b"glTF\x01\x00\x00\x00")
    with pytest.raises(FormatError):
        gltf.read(p)
    q = tmp_path / "y.gltf"
    q.write_text("{not json")
    with pytest.raises(FormatError, match="invalid glTF JSON"):
        gltf.read(q)


# ----------------------------------------------------------------------------- errors
def test_empty_selection(tmp_path: Path) -> None:
    with pytest.raises(FormatError, match="empty"):
        pgcad.io.write(tmp_path / "e.glb", ShapeList([]))
    with pgcad.Model():
        v = pgcad.Vertex(0, 0, 0)
    with pytest.raises(FormatError, match="no faces"):
        gltf.write(tmp_path / "v.glb", ShapeList([v]))
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_unwritable_path_leaves_nothing(town: Sample, suffix: str, tmp_path: Path) -> None:
    with pytest.raises(FormatError, match="does not exist"):
        gltf.write(tmp_path / "missing" / f"t{suffix}", town.shapes)
    (tmp_path / f"dir{suffix}").mkdir()
    with pytest.raises(FormatError):
        gltf.write(tmp_path / f"dir{suffix}", town.shapes)
    assert os.listdir(tmp_path) == [f"dir{suffix}"]
    assert os.listdir(tmp_path / f"dir{suffix}") == []


def test_sidecar_failure_leaves_nothing(town: Sample, tmp_path: Path) -> None:
    (tmp_path / "t.gltf").mkdir()  # the JSON cannot be renamed into place
    with pytest.raises(FormatError):
        gltf.write(tmp_path / "t.gltf", town.shapes, embed=False)
    assert os.listdir(tmp_path) == ["t.gltf"]  # no .bin, no temporary file
    assert os.listdir(tmp_path / "t.gltf") == []


def test_texture_mapping_uvs_round_trip(
    make_sample: Any, png: bytes, tmp_path: Path, gltf_errors: Any
) -> None:
    mapping = getattr(pgcad, "TextureMapping", None)
    if mapping is None:
        pytest.skip("pgcad.TextureMapping is not available")
    s = make_sample("holed")
    mapping("UV", s.shapes).set_value("planar").apply()
    s.shapes.set_material(pgcad.Material("wall", texture=png))
    p = gltf.write(tmp_path / "m.glb", s.shapes)
    assert gltf_errors(p) == []
    back = gltf.read(p)
    m0, m1 = s.model, back.model

    def per_face(shapes: ShapeList, model: pgcad.Model) -> dict[Any, dict[Any, Any]]:
        out = {}
        for f in shapes.unfold(ShapeType.FACE):
            pos = model.pos.view()[f.vertices.indices] + model.origin
            key = (tuple(np.round(f.centroid + model.origin, 4)), tuple(np.round(f.normal, 4)))
            corners = [tuple(np.round(q, 4)) for q in pos]
            out[key] = dict(zip(corners, map(tuple, np.round(f.uvs, 5)), strict=True))
        return out

    assert per_face(back, m1) == per_face(s.shapes, m0)


def test_solids_and_compounds(town: Sample, tmp_path: Path, gltf_errors: Any) -> None:
    shells = list(town.shapes)
    with town.model:
        solid = pgcad.Solid(shells[0])
        comp = pgcad.Compound([shells[1], shells[2]])
    solid.add_label(Kind="solid")
    sel = ShapeList([solid, comp, shells[3]])
    p = gltf.write(tmp_path / "sc.glb", sel)
    assert gltf_errors(p) == []
    doc, _ = load(p)
    assert [n["extras"]["pgcad"]["type"] for n in doc["nodes"]] == ["SOLID", "COMPOUND", "SHELL"]
    back = gltf.read(p)
    assert [s.type for s in back] == [ShapeType.SOLID, ShapeType.SHELL, ShapeType.SHELL]
    assert back[0].labels.to_list() == [{"Kind": "solid"}]
    np.testing.assert_allclose(
        back.volumes,
        [shells[0].volume, shells[1].volume + shells[2].volume, shells[3].volume],
        rtol=1e-6,
    )


def test_read_foreign_gltf_with_transforms(tmp_path: Path) -> None:
    import base64

    # two triangles forming a 2 x 1 rectangle in the glTF x-z plane (y up), no indices,
    # no normals, under a translated parent node
    pos = np.array(
        [[0, 0, 0], [2, 0, 0], [2, 0, -1], [0, 0, 0], [2, 0, -1], [0, 0, -1]], dtype=np.float32
    )
    data = pos.tobytes()
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [
            {"translation": [10, 5, 0], "children": [1]},
            {"mesh": 0, "name": "roof", "scale": [1, 1, 1]},
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": 6,
                "type": "VEC3",
                "min": [0, 0, -1],
                "max": [2, 0, 0],
            }
        ],
        "bufferViews": [{"buffer": 0, "byteLength": len(data)}],
        "buffers": [
            {
                "byteLength": len(data),
                "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode(),
            }
        ],
    }
    p = tmp_path / "foreign.gltf"
    p.write_text(json.dumps(doc))
    back = pgcad.io.read(p)
    assert len(back) == 1 and back.model.meta["gltf_ids"] == ["roof"]
    s = back[0]
    assert len(s.faces) == 1 and s.area == pytest.approx(2.0)
    lo, hi = back.bbox
    # glTF (x, y, z) -> pgcad (x, -z, y); the parent's translation applies
    np.testing.assert_allclose(lo, [10, 0, 5])
    np.testing.assert_allclose(hi, [12, 1, 5])
    np.testing.assert_allclose(s.faces[0].normal, [0, 0, 1], atol=1e-12)


def test_read_far_from_origin_float32_noise(tmp_path: Path) -> None:
    # Without centring, UTM-sized coordinates lose precision in float32: the reader
    # still rebuilds planar faces (projecting noisy corners onto their plane).
    m = pgcad.Model()
    import shapely

    from pgcad.build import faces_from_polygons

    poly = shapely.affinity.rotate(shapely.box(0, 0, 7.3, 4.1), 17, origin=(0, 0))
    poly = shapely.affinity.translate(poly, 512345.678, 4412345.678)
    faces = faces_from_polygons([poly], model=m)
    shells = pgcad.FaceExtrusion("E", faces).set_value(5.0).apply().of_type(ShapeType.SHELL)
    back = gltf.read(gltf.write(tmp_path / "far.glb", shells, center=False))
    # float32 keeps only ~0.5 m here (hence centre=True by default): the shape is coarse
    # but every face is planar and valid.
    assert len(back) == 1 and back[0].area == pytest.approx(shells[0].area, rel=0.3)
    centred = gltf.read(gltf.write(tmp_path / "near.glb", shells))
    assert centred[0].area == pytest.approx(shells[0].area, rel=1e-6)
    assert centred[0].volume == pytest.approx(shells[0].volume, rel=1e-6)


def test_label_key_colliding_with_id(make_sample: Any, tmp_path: Path) -> None:
    s = make_sample("triangle")
    s.shapes[0].add_label({"id": 7, "9lives": "cat"})
    doc, binary = load(gltf.write(tmp_path / "t.glb", s.shapes))
    props = doc["extensions"]["EXT_structural_metadata"]["schema"]["classes"]["shape"]["properties"]
    assert props["id"]["type"] == "STRING" and props["id_1"]["name"] == "id"
    assert table_column(doc, binary, "id") == ["Face#0"]
    assert table_column(doc, binary, "id_1") == [7]
    assert props["_9lives"]["name"] == "9lives"


def test_read_merges_touching_and_nested_rings(tmp_path: Path, monkeypatch: Any) -> None:
    import shapely

    from pgcad.build import faces_from_polygons

    m = pgcad.Model()
    polys = [
        shapely.box(0, 0, 1, 1),
        shapely.box(1, 1, 2, 2),  # touches the first at one corner
        shapely.box(5, 0, 9, 4).difference(shapely.box(6, 1, 8, 3)),
        shapely.box(10, 0, 14, 4).difference(shapely.box(11, 1, 13, 3)),
    ]
    # two plane groups: touching squares (z = 0), two holed faces (z = 1)
    faces = faces_from_polygons(polys, z=np.array([0.0, 0.0, 1.0, 1.0]), model=m)
    with m:
        shell = pgcad.Compound(list(faces))  # disconnected faces: not a Shell
    unions = []
    real = shapely.union_all
    monkeypatch.setattr(shapely, "union_all", lambda g, **k: unions.append(1) or real(g, **k))
    back = gltf.read(gltf.write(tmp_path / "t.glb", ShapeList([shell])))
    got = back[0].faces
    assert len(unions) == 2  # touching rings, several outer rings with holes: shapely
    assert sorted(np.round(got.areas, 9).tolist()) == [1.0, 1.0, 12.0, 12.0]
    assert sorted(len(f.holes) for f in got) == [0, 0, 1, 1]
