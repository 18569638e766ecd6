"""OBJ/MTL (+ labels sidecar), binary STL and binary PLY writers."""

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
from pgcad.io import FormatError, obj, ply, stl

Sample = Any


def polygon_area(p: np.ndarray) -> float:
    """Area of a planar 3D polygon (k, 3)."""
    c = np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0)
    return float(np.linalg.norm(c) / 2)


def parse_obj(path: Path) -> dict[str, Any]:
    v, vn, vt, faces, groups, mtls = [], [], [], [], [], []
    group, mtl = None, None
    for line in path.read_text().splitlines():
        tok = line.split()
        if not tok or tok[0].startswith("#"):
            continue
        if tok[0] == "v":
            v.append([float(x) for x in tok[1:4]])
        elif tok[0] == "vn":
            vn.append([float(x) for x in tok[1:4]])
        elif tok[0] == "vt":
            vt.append([float(x) for x in tok[1:3]])
        elif tok[0] == "g":
            group = tok[1]
            groups.append(group)
        elif tok[0] == "usemtl":
            mtl = tok[1]
            mtls.append((group, mtl))
        elif tok[0] == "f":
            corners = [c.split("/") for c in tok[1:]]
            faces.append((group, mtl, corners))
    return {
        "v": np.array(v),
        "vn": np.array(vn),
        "vt": np.array(vt),
        "faces": faces,
        "groups": groups,
        "mtls": mtls,
    }


def test_obj_groups_faces_and_area(sample: Sample, tmp_path: Path) -> None:
    p = pgcad.io.write(tmp_path / "s.obj", sample.shapes)
    o = parse_obj(p)
    assert o["groups"] == [f"{s.type.name.capitalize()}_{s.index}" for s in sample.shapes]
    # OBJ is Y up by default: (x, y, z) -> (x, z, -y)
    pts = o["v"][:, [0, 2, 1]] * [1, -1, 1]
    lo, hi = sample.shapes.bbox
    np.testing.assert_allclose(pts.min(axis=0), lo, atol=1e-6)
    np.testing.assert_allclose(pts.max(axis=0), hi, atol=1e-6)
    area = sum(
        polygon_area(pts[[int(c[0]) - 1 for c in corners]]) for _g, _m, corners in o["faces"]
    )
    assert area == pytest.approx(sample.area, rel=1e-6)
    assert all(len(c) == 3 and c[2] for _g, _m, cs in o["faces"] for c in cs)
    np.testing.assert_allclose(np.linalg.norm(o["vn"], axis=1), 1, atol=1e-5)
    labels = json.loads((tmp_path / "s.labels.json").read_text())
    assert labels == {
        g: s.labels.to_list() for g, s in zip(o["groups"], sample.shapes, strict=True)
    }
    mtl = (tmp_path / "s.mtl").read_text()
    assert "mtllib s.mtl" in p.read_text()
    for _g, m in o["mtls"]:
        assert f"newmtl {m}" in mtl


def test_obj_holes_are_triangulated(make_sample: Any, tmp_path: Path) -> None:
    s = make_sample("holed")
    o = parse_obj(obj.write(tmp_path / "h.obj", s.shapes, y_up=False))
    sizes = sorted(len(c) for _g, _m, c in o["faces"])
    # 8 side quads, top and bottom (with a hole) as triangles
    assert sizes.count(4) == 8 and set(sizes) == {3, 4}


def test_obj_material_terms_and_texture(make_sample: Any, tmp_path: Path) -> None:
    s = make_sample("textured")
    p = obj.write(tmp_path / "t.obj", s.shapes)
    o = parse_obj(p)
    assert len(o["vt"]) == 4 and all(len(c) == 3 and c[1] for _g, _m, cs in o["faces"] for c in cs)
    assert sorted(map(tuple, o["vt"].tolist())) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    mtl = (tmp_path / "t.mtl").read_text().splitlines()
    assert "newmtl facade" in mtl and "map_Kd t_facade.png" in mtl
    assert (tmp_path / "t_facade.png").read_bytes() == s.shapes[0].material.texture
    box = make_sample("box")
    obj.write(tmp_path / "b.obj", box.shapes)
    entry = (tmp_path / "b.mtl").read_text().split("newmtl brick")[1].splitlines()
    assert "Kd 0.700000 0.300000 0.200000" in entry
    assert "Ka 0.140000 0.060000 0.040000" in entry
    assert "Ns 16.000000" in entry and "d 1.000000" in entry
    assert any(ln.startswith("Ks ") for ln in entry)


def test_obj_grouping(town: Sample, tmp_path: Path) -> None:
    o = parse_obj(obj.write(tmp_path / "t.obj", town.shapes, group_by="BuildingId"))
    assert o["groups"] == ["A", "B", "C", "D"]
    labels = json.loads((tmp_path / "t.labels.json").read_text())
    assert labels["A"][-1] == {"BuildingId": "A"}
    assert sum(1 for g, _m, _c in o["faces"] if g == "A") == 12


def test_obj_failure_leaves_nothing(make_sample: Any, tmp_path: Path) -> None:
    s = make_sample("box")
    s.shapes.set_material(pgcad.Material("x", texture=str(tmp_path / "nope.png")))
    with pytest.raises(FormatError, match=r"nope\.png"):
        obj.write(tmp_path / "b.obj", s.shapes)
    (tmp_path / "d.obj").mkdir()
    s.shapes.set_material(None)
    with pytest.raises(FormatError):
        obj.write(tmp_path / "d.obj", s.shapes)
    assert os.listdir(tmp_path) == ["d.obj"]  # no .mtl, .labels.json or temporary file
    with pytest.raises(FormatError, match="does not exist"):
        obj.write(tmp_path / "no" / "b.obj", s.shapes)
    # a coordinate that is not finite: refused before the body is written, nothing left
    with pytest.raises(FormatError, match="not finite"):
        obj.write(tmp_path / "n.obj", s.shapes, center=[np.nan, 0.0, 0.0])
    with pytest.raises(FormatError, match="precision"):
        obj.write(tmp_path / "n.obj", s.shapes, precision=18)
    assert os.listdir(tmp_path) == ["d.obj"]


def test_obj_body_is_streamed_in_chunks(make_sample: Any, tmp_path: Path) -> None:
    # a body of several 256 KiB chunks reads back whole: every face, every corner
    s = make_sample("box")
    n = 3000
    shapes = ShapeList([sh for sh in s.shapes for _ in range(n)])
    p = obj.write(tmp_path / "m.obj", shapes)
    assert p.stat().st_size > 3 * 2**18
    o = parse_obj(p)
    one = parse_obj(obj.write(tmp_path / "one.obj", s.shapes))
    k = len(one["faces"])
    assert len(o["faces"]) == n * k and len(o["v"]) == len(one["v"]) and len(o["groups"]) == n
    corners = [[c[0] for c in cs] for _g, _m, cs in o["faces"]]
    assert corners[-k:] == [[c[0] for c in cs] for _g, _m, cs in one["faces"]]
    assert o["faces"][-1][2][0][2] == str(n * k) == str(len(o["vn"]))  # one normal per face


# ----------------------------------------------------------------------------- STL
def read_stl(path: Path) -> tuple[np.ndarray, np.ndarray]:
    raw = path.read_bytes()
    (n,) = struct.unpack_from("<I", raw, 80)
    assert len(raw) == 84 + 50 * n
    rec = np.frombuffer(
        raw,
        dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]),
        count=n,
        offset=84,
    )
    return rec["n"], rec["v"]


def test_stl(sample: Sample, tmp_path: Path) -> None:
    p = pgcad.io.write(tmp_path / "s.stl", sample.shapes)
    nrm, tri = read_stl(p)
    assert len(tri) == len(sample.shapes.triangulate()[1])
    cr = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]).astype(np.float64)
    assert np.linalg.norm(cr, axis=1).sum() / 2 == pytest.approx(sample.area, rel=1e-5)
    # normals are unit and agree with the winding
    np.testing.assert_allclose(np.linalg.norm(nrm, axis=1), 1, atol=1e-6)
    assert (np.einsum("ij,ij->i", cr, nrm) > 0).all()
    if sample.closed:
        vol = np.einsum("ij,ij->i", tri[:, 0].astype(float), cr).sum() / 6
        assert vol == pytest.approx(sample.shapes.volumes.sum(), rel=1e-5)


def test_stl_centre_and_errors(town: Sample, tmp_path: Path) -> None:
    _n, tri = read_stl(stl.write(tmp_path / "c.stl", town.shapes, center=True))
    lo, hi = tri.reshape(-1, 3).min(axis=0), tri.reshape(-1, 3).max(axis=0)
    np.testing.assert_allclose(lo + hi, 0, atol=1e-5)
    with pytest.raises(FormatError, match="empty"):
        pgcad.io.write(tmp_path / "e.stl", [])
    with pytest.raises(FormatError, match="does not exist"):
        stl.write(tmp_path / "x" / "e.stl", town.shapes)
    (tmp_path / "d.stl").mkdir()
    with pytest.raises(FormatError):
        stl.write(tmp_path / "d.stl", town.shapes)
    assert sorted(os.listdir(tmp_path)) == ["c.stl", "d.stl"]


# ----------------------------------------------------------------------------- PLY
def read_ply(path: Path) -> tuple[list[str], np.ndarray, np.ndarray]:
    raw = path.read_bytes()
    end = raw.index(b"end_header\n") + len(b"end_header\n")
    header = raw[:end].decode().splitlines()
    assert header[:2] == ["ply", "format binary_little_endian 1.0"]
    nv = int(next(h for h in header if h.startswith("element vertex")).split()[-1])
    nf = int(next(h for h in header if h.startswith("element face")).split()[-1])
    ft = "<f8" if "property double x" in header else "<f4"
    verts = np.frombuffer(raw, dtype=ft, count=3 * nv, offset=end).reshape(nv, 3)
    faces = np.frombuffer(
        raw,
        dtype=np.dtype([("n", "u1"), ("v", "<i4", 3), ("s", "<i4")]),
        count=nf,
        offset=end + verts.nbytes,
    )
    assert end + verts.nbytes + faces.nbytes == len(raw)
    return header, verts, faces


def test_ply(sample: Sample, tmp_path: Path) -> None:
    p = pgcad.io.write(tmp_path / "s.ply", sample.shapes)
    header, verts, faces = read_ply(p)
    assert "property int shape_id" in header
    assert (faces["n"] == 3).all()
    assert set(faces["s"].tolist()) == set(range(len(sample.shapes)))
    tri = verts[faces["v"]].astype(np.float64)
    cr = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    assert np.linalg.norm(cr, axis=1).sum() / 2 == pytest.approx(sample.area, rel=1e-5)
    # shared vertices: one per model vertex used
    assert len(verts) == len(sample.shapes.unfold(ShapeType.VERTEX))
    assert f"comment crs {sample.model.crs or 'none'}" in header


def test_ply_grouped_double(town: Sample, tmp_path: Path) -> None:
    header, _verts, faces = read_ply(
        ply.write(tmp_path / "t.ply", town.shapes, group_by="BuildingId", double=True)
    )
    assert "property double x" in header
    assert np.bincount(faces["s"]).tolist() == [24, 12, 24, 12]
    assert [h for h in header if h.startswith("comment shape")] == [
        "comment shape 0 A",
        "comment shape 1 B",
        "comment shape 2 C",
        "comment shape 3 D",
    ]


def test_ply_errors(tmp_path: Path) -> None:
    with pgcad.Model():
        e = pgcad.Edge(pgcad.Vertex(0, 0), pgcad.Vertex(1, 0))
    with pytest.raises(FormatError, match="no faces"):
        ply.write(tmp_path / "e.ply", ShapeList([e]))
    assert os.listdir(tmp_path) == []
