"""glTF GPU instancing of Insert copies: layout, validator, round trip, fall backs."""

from __future__ import annotations

import json
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import ShapeList, ShapeType
from pgcad.assets import window_frame
from pgcad.build import faces_from_polygons
from pgcad.geometry import face_corners
from pgcad.io.gltf import read, write

T = ShapeType


def _doc(path: Path) -> dict[str, Any]:
    raw = path.read_bytes()
    jlen = struct.unpack_from("<I", raw, 12)[0]
    return json.loads(raw[20 : 20 + jlen])  # type: ignore[no-any-return]


def _town() -> tuple[ShapeList, ShapeList]:
    """Two houses (BuildingId a, b) with a frame Inserted on each side wall; the frames
    carry their house's BuildingId."""
    with pgcad.Model():
        fp = faces_from_polygons(
            [shapely.box(0, 0, 10, 8), shapely.Polygon([(20, 0), (30, 3), (28, 12), (19, 9)])],
            labels=[{"BuildingId": "a"}, {"BuildingId": "b"}],
        )
        houses = pgcad.FaceExtrusion("E", fp).set_value(6.0).apply().of_type(T.SHELL)
        sides = houses.unfold(T.FACE).labeled(Location="Side")
        frames = pgcad.Insert("Win", sides, window_frame(seated=True)).apply().of_type(T.SHELL)
    bid = np.array(["a"] * 4 + ["b"] * 4, dtype=object)
    frames.add_label({"BuildingId": bid, "SemanticType": "Window"})
    return houses, frames


def _per_building(shapes: ShapeList) -> dict[str, tuple[int, float]]:
    out = {}
    for s in shapes:
        faces = s.faces
        bid = s.labels.to_list()[-1].get("BuildingId") if s.labels.to_list() else None
        out[str(bid)] = (len(faces), round(sum(f.area for f in faces), 4))
    return out


def test_frames_become_one_instanced_mesh(tmp_path: Path, gltf_errors: Any) -> None:
    houses, frames = _town()
    sl = houses + frames
    p = write(tmp_path / "t.glb", sl, merge=True, group_by="BuildingId")
    doc = _doc(p)
    assert gltf_errors(p) == []
    assert {"EXT_mesh_gpu_instancing", "EXT_instance_features"} <= set(doc["extensionsUsed"])
    inst = [n for n in doc["nodes"] if "EXT_mesh_gpu_instancing" in n.get("extensions", {})]
    assert len(inst) == 1 and doc["scenes"][0]["nodes"] == [0, 1]
    attrs = inst[0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]
    assert {doc["accessors"][a]["count"] for a in attrs.values()} == {8}
    fids = inst[0]["extensions"]["EXT_instance_features"]["featureIds"][0]
    assert fids["featureCount"] == 2 and fids["propertyTable"] == 0
    # the instanced mesh holds one frame: 9 faces' corners, not 8 frames'
    mesh = doc["meshes"][inst[0]["mesh"]]
    pos = doc["accessors"][mesh["primitives"][0]["attributes"]["POSITION"]]
    corners = face_corners(frames.model, frames.first.faces.indices)[0]
    assert pos["count"] == len(corners) == 44
    plain = write(tmp_path / "plain.glb", sl, merge=True, group_by="BuildingId", instancing=False)
    assert "EXT_mesh_gpu_instancing" not in json.dumps(_doc(plain))
    assert p.stat().st_size < plain.stat().st_size


def test_round_trip_expands_instances_with_labels(tmp_path: Path) -> None:
    houses, frames = _town()
    sl = houses + frames
    p = write(tmp_path / "t.glb", sl, merge=True, group_by="BuildingId")
    back = read(p)
    assert sorted(back.label_values("BuildingId").tolist()) == ["a", "b"]
    got = _per_building(back)
    truth = {}
    for b, hs in (("a", 0), ("b", 1)):
        fr = frames[4 * hs : 4 * hs + 4]
        faces = list(houses[hs].faces) + [f for s in fr for f in s.faces]
        truth[b] = (len(faces), round(sum(f.area for f in faces), 4))
    assert got == truth
    # the frames' material came back on their faces
    mats = {m.name for m in back.model.materials}
    assert "frame" in mats
    # same corners (to float32) as without instancing, in the same place
    lo, hi = back.bbox
    plain = read(write(tmp_path / "p.glb", sl, merge=True, group_by="BuildingId",
                       instancing=False))  # fmt: skip
    lo2, hi2 = plain.bbox
    assert np.allclose(lo, lo2, atol=1e-4) and np.allclose(hi, hi2, atol=1e-4)
    assert np.allclose(back.model.origin, plain.model.origin)


def test_ungrouped_instances_keep_their_own_labels(tmp_path: Path) -> None:
    houses, frames = _town()
    p = write(tmp_path / "t.glb", houses + frames, merge=True)
    back = read(p)
    assert len(back) == len(houses) + len(frames)
    assert back.label_values("SemanticType").tolist()[2:] == ["Window"] * 8
    assert [len(s.faces) for s in back][2:] == [9] * 8


def test_edited_copy_falls_back_to_triangles(tmp_path: Path) -> None:
    houses, frames = _town()
    m = houses.model
    v = frames[3].faces.unfold(T.VERTEX).indices[0]
    m.pos.writable()[v] += [0.0, 0.0, 0.05]  # one corner of copy 3 moved after Insert
    p = write(tmp_path / "t.glb", houses + frames, merge=True)
    doc = _doc(p)
    inst = [n for n in doc["nodes"] if "EXT_mesh_gpu_instancing" in n.get("extensions", {})]
    attrs = inst[0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]
    assert doc["accessors"][attrs["TRANSLATION"]]["count"] == 7
    back = read(p)
    moved = back[2 + 3]
    zs = back.model.pos.view()[moved.faces.unfold(T.VERTEX).indices][:, 2]
    want = m.pos.view()[frames[3].faces.unfold(T.VERTEX).indices][:, 2]
    assert np.isclose(zs.max(), want.max(), atol=1e-4)


def test_non_trs_matrix_falls_back(tmp_path: Path) -> None:
    from pgcad.instancing import find_instances, record_instances
    from pgcad.ops.insert import placed_copies

    a = window_frame(seated=True)
    shear = np.eye(4)
    shear[0, 1] = 0.5  # x += 0.5 y: not a rotation with scales
    mats = np.stack([np.eye(4), shear])
    mats[1, :3, 3] = [3, 0, 0]
    c = placed_copies(a, mats)
    record_instances(a.model, a.types, a.indices, c.indices.reshape(2, -1), mats)
    found = find_instances(a.model, c.types, c.indices)
    assert found.prototype.tolist() == [0, -1]
    p = write(tmp_path / "s.glb", c, merge=True)
    doc = _doc(p)
    inst = [n for n in doc["nodes"] if "EXT_mesh_gpu_instancing" in n.get("extensions", {})]
    assert len(inst) == 1
    back = read(p)
    plain = read(write(tmp_path / "p.glb", c, merge=True, instancing=False))
    assert np.allclose(back.bbox, plain.bbox, atol=1e-5)
    assert [len(s.faces) for s in back] == [len(s.faces) for s in plain]


def test_mirrored_copies_and_stale_records_are_not_instances() -> None:
    from pgcad.instancing import find_instances, record_instances
    from pgcad.ops.insert import placed_copies

    a = window_frame(seated=True)
    mirror = np.diag([-1.0, 1.0, 1.0, 1.0])
    c = placed_copies(a, np.stack([np.eye(4), mirror]))
    record_instances(a.model, a.types, a.indices, c.indices.reshape(2, -1),
                     np.stack([np.eye(4), mirror]))  # fmt: skip
    assert find_instances(a.model, c.types, c.indices).prototype.tolist() == [0, -1]
    # a record saying copy 0 was moved by 1 m while it was not: refused
    moved = np.eye(4)
    moved[0, 3] = 1.0
    record_instances(a.model, a.types, a.indices, c.indices[:1].reshape(1, -1), moved[None])
    assert find_instances(a.model, c.types, c.indices).prototype.tolist() == [-1, -1]


def test_transaction_rollback_drops_the_record() -> None:
    houses, _frames = _town()
    m = houses.model
    before = m.meta.get("instances", ())
    sides = houses.unfold(T.FACE).labeled(Location="Side")
    with pytest.raises(RuntimeError), m.transaction():
        pgcad.Insert("Win2", sides, window_frame(seated=True)).apply()
        raise RuntimeError("undo")
    assert m.meta.get("instances", ()) == before


def test_city_lod3_instances_frames(tmp_path: Path, gltf_errors: Any) -> None:
    import pgcad.data
    from pgcad.city.generate import DEMO_CENTRE, run, square_bbox
    from pgcad.city.recipes.detail import recipe

    out = tmp_path / "c.glb"
    city, _r = run(pgcad.data.demo_path(), out, recipe=recipe, bbox=square_bbox(DEMO_CENTRE, 1))
    doc = _doc(out)
    inst = [n for n in doc["nodes"] if "EXT_mesh_gpu_instancing" in n.get("extensions", {})]
    frames = city.groups["frames"]
    attrs = inst[0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]
    assert doc["accessors"][attrs["TRANSLATION"]]["count"] == len(frames)
    assert gltf_errors(out) == []
    back = read(out)
    ids = set(back.label_values("BuildingId").tolist())
    assert set(frames.label_values("BuildingId").tolist()) <= ids


def test_textured_copies_are_not_instances(tmp_path: Path, png: bytes) -> None:
    from pgcad.instancing import find_instances

    houses, frames = _town()
    frames.unfold(T.FACE).set_material(pgcad.Material("tex", texture=png))
    found = find_instances(frames.model, frames.types, frames.indices)
    assert not found.any
    doc = _doc(write(tmp_path / "t.glb", houses + frames, merge=True))
    assert "EXT_mesh_gpu_instancing" not in doc["extensionsUsed"]


def test_copies_need_the_prototype_rings_corner_for_corner() -> None:
    from pgcad.instancing import find_instances, record_instances

    square_with_triangle = shapely.Polygon(
        [(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (2, 1), (1, 2)]]
    )
    triangle_with_square = shapely.Polygon(
        [(10, 0), (16, 0), (10, 6)], [[(11, 1), (12, 1), (12, 2), (11, 2)]]
    )
    with pgcad.Model() as m:
        fp = faces_from_polygons([square_with_triangle, square_with_triangle, triangle_with_square])
    f = fp.indices
    rings = [face_corners(m, f[i : i + 1])[1].tolist() for i in range(3)]
    assert rings == [[4, 3], [4, 3], [3, 4]]  # the same counts, other ring lengths
    eye = np.stack([np.eye(4)] * 2)
    record_instances(m, fp.types[:1], f[:1], f[1:].reshape(2, 1), eye)
    # copy 1 is the prototype itself (moved by the identity): an instance; copy 2 has
    # 2 rings and 7 corners too, but not the prototype's rings
    assert find_instances(m, fp.types[1:], f[1:]).prototype.tolist() == [0, -1]
    m.pos.writable()[face_corners(m, f[1:2])[0][4]] += [0.0, 1e-3, 0.0]  # a hole corner
    assert find_instances(m, fp.types[1:], f[1:]).prototype.tolist() == [-1, -1]
