"""The CityJSON writer's columnar paths against their per-shape definitions: label codes
and attribute texts (against ``label_values`` and ``shape_labels``), the per-feature
vertex renumbering of CityJSONSeq (against the sort-based numbering it replaced, and
on holed and degenerate samples), the closed-shell check and the bytes of flat objects
(what orjson writes for the parsed document)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import orjson
import pytest

import pgcad
from pgcad import FaceExtrusion, ShapeList, ShapeType
from pgcad.build import faces_from_rings
from pgcad.copying import copy_shapes
from pgcad.geometry import shells_closed
from pgcad.io import cityjson as cj
from pgcad.io.cityjson.common import closed_shells
from pgcad.io.cityjson.encode import local_ids
from pgcad.io.cityjson.labelcodes import attribute_texts, label_codes, label_keys
from pgcad.io.cityjson.objects import shape_labels
from pgcad.io.cityjson.semantics import RESERVED_KEYS


def _rects(n: int, holes: bool = False) -> np.ndarray:
    """Positions of ``n`` 6 x 4 rectangles 10 m apart (with a 2 x 1 hole each)."""
    out = []
    for i in range(n):
        x = 10.0 * i
        out.append([[x, 0, 0], [x + 6, 0, 0], [x + 6, 4, 0], [x, 4, 0]])
        if holes:
            out.append([[x + 2, 1, 0], [x + 2, 2, 0], [x + 4, 2, 0], [x + 4, 1, 0]])
    return np.array(out, float).reshape(-1, 3)


def labelled(n: int = 12) -> tuple[pgcad.Model, ShapeList]:
    """Extruded rectangles with labels of every column kind: constants, categories,
    floats with NaN and inf, ints, bools, a later batch overriding some shapes, a value
    JSON cannot hold, and shells copied with their labels."""
    m = pgcad.Model()
    with m:
        faces = faces_from_rings(_rects(n), np.full(n, 4), np.ones(n, np.int64))
        h = 3.0 + np.arange(n, dtype=float)
        h[2] = np.nan
        m.labels.add_batch(
            int(ShapeType.FACE),
            faces.indices,
            {
                "Use": "home",
                "BuildingId": np.array([f"B{i % 5}" for i in range(n)], dtype=object),
                "Height": h,
                "Levels": np.arange(n) % 3,
                "Flat": np.arange(n) % 2 == 0,
            },
        )
        shells = FaceExtrusion("E", faces).set_value(lambda f: 3.0 + f.index % 4).apply()
        shells = shells.of_type(ShapeType.SHELL)
        shells[1].add_label(Height=float("inf"), Note='ü "quoted"')
        shells[3].add_label(Levels=7.0, Use="shed", lod=2)
        shells[4].add_label(Depth=float("-inf"))
        shells[5].add_label(CityObjectId="obj-5", Flat=1)
        moves = np.eye(4)[None].repeat(4, axis=0)
        moves[:, 1, 3] = 100.0
        copies = copy_shapes(shells[:4], moves)
    m.crs = "EPSG:32635"
    m.origin = np.array([500000.0, 4600000.0, 0.0])
    return m, shells + copies


def test_label_codes_are_the_label_values() -> None:
    _m, shapes = labelled()
    sparse = shapes[::3]  # not dense: the store's latest() path
    for sel in (shapes, sparse, shapes.unfold(ShapeType.FACE)):
        for key in ("Use", "BuildingId", "Height", "Levels", "Flat", "Note", "Depth", "Gone"):
            cats, codes = label_codes(sel, key)
            got = [cats[c] for c in codes.tolist()]
            want = [
                None if (isinstance(v, float) and v != v) else v
                for v in np.asarray(sel.label_values(key), dtype=object).tolist()
            ]
            assert len(got) == len(want) == len(sel)
            for g, w in zip(got, want, strict=True):
                # label_values gives floats for numeric keys; the codes keep each type
                assert g == w and (type(g) is type(w) or isinstance(w, float)), key
    # different types stay different categories
    cats, codes = label_codes(shapes, "Levels")
    assert 7.0 in cats and any(type(c) is int for c in cats)


def test_attribute_texts_are_the_shape_labels() -> None:
    _m, shapes = labelled()
    keys = label_keys(shapes)
    labs = shape_labels(shapes)
    assert all(list(lab) == [k for k in keys if k in lab] for lab in labs)  # same order
    attrs = [k for k in keys if k not in RESERVED_KEYS]
    texts = attribute_texts(shapes, attrs)
    for lab, t in zip(labs, texts, strict=True):
        want = {k: v for k, v in lab.items() if k not in RESERVED_KEYS}
        assert t == (orjson.dumps(want) if want else b"")


def _local_ids_by_sort(feature: np.ndarray, vids: np.ndarray, n_vertices: int) -> tuple:
    """The renumbering the Rust pass replaced: np.unique over (feature, vertex) keys."""
    n_feat = int(feature.max()) + 1 if len(feature) else 0
    nv = max(n_vertices, 1)
    uk, inv = np.unique(feature * nv + vids, return_inverse=True)
    kf = uk // nv
    start = np.searchsorted(kf, np.arange(n_feat + 1))
    local = np.arange(len(uk)) - start[kf]
    return local[inv.reshape(-1)], start, uk % nv


@pytest.mark.parametrize("ordered", [True, False])
def test_local_ids_match_the_sort(ordered: bool) -> None:
    rng = np.random.default_rng(7)
    feature = rng.integers(0, 50, 5000)
    if ordered:
        feature = np.sort(feature)
    vids = rng.integers(0, 800, 5000)
    got, want = local_ids(feature, vids, 800), _local_ids_by_sort(feature, vids, 800)
    assert all(np.array_equal(a, b) for a, b in zip(got, want, strict=True))
    # features without corners at the end and in between
    f, v = np.array([0, 0, 3, 3]), np.array([4, 1, 1, 9])
    got, want = local_ids(f, v, 10), _local_ids_by_sort(f, v, 10)
    assert all(np.array_equal(a, b) for a, b in zip(got, want, strict=True))
    with pytest.raises(ValueError, match="ids"):
        local_ids(np.array([0]), np.array([5]), 3)


def _world_rings(doc: dict, vertices: list, geom: dict) -> list:
    """The rings of a Solid's boundaries as world coordinates (rounded to the scale)."""
    sc, tr = np.array(doc["transform"]["scale"]), np.array(doc["transform"]["translate"])
    v = np.asarray(vertices, dtype=float) * sc + tr
    return [
        [np.round(v[ring], 6).tolist() for ring in surface]
        for shell in geom["boundaries"]
        for surface in shell
    ]


def test_sequence_numbering_on_holed_and_degenerate_samples(tmp_path: Path) -> None:
    """Every feature's own vertices give the same world rings as the CityJSON file."""
    with pgcad.Model() as m:
        pos = _rects(4, holes=True)
        # a corner closer than the scale to the next one: merged
        pos = np.insert(pos, 2, pos[1] + [0, 0.0002, 0], axis=0)
        faces = faces_from_rings(pos, [5] + [4] * 7, np.full(4, 2))
        shells = FaceExtrusion("E", faces).set_value(3.0).apply().of_type(ShapeType.SHELL)
        # a degenerate sliver of its own (collapses, left out with a warning)
        sliver = faces_from_rings(
            np.array([[50, 0, 0], [54, 0, 0], [54, 0.0002, 0]], float), [3], [1]
        )
    m.crs = "EPSG:32635"
    shapes = shells + sliver
    with pytest.warns(UserWarning, match="degenerate"):
        a = cj.write(tmp_path / "a.city.json", shapes)
    with pytest.warns(UserWarning, match="degenerate"):
        b = cj.write(tmp_path / "a.city.jsonl", shapes)
    doc = json.loads(a.read_text())
    lines = [json.loads(x) for x in b.read_text().splitlines()]
    head, feats = lines[0], lines[1:]
    assert [f["id"] for f in feats] == list(doc["CityObjects"]) == [f"pgcad_{i}" for i in range(4)]
    for f in feats:
        ((oid, obj),) = f["CityObjects"].items()
        want = doc["CityObjects"][oid]
        g, gw = obj["geometry"][0], want["geometry"][0]
        assert obj["attributes"] == want["attributes"] and g["semantics"] == gw["semantics"]
        assert _world_rings(head, f["vertices"], g) == _world_rings(doc, doc["vertices"], gw)
        # each feature numbers exactly the vertices it uses, in their global order
        used = sorted({i for shell in g["boundaries"] for s in shell for r in s for i in r})
        assert used == list(range(len(f["vertices"])))
    solids = [f["CityObjects"][f["id"]]["geometry"][0]["boundaries"] for f in feats]
    assert any(len(surface) == 2 for b in solids for surface in b[0])  # the holes are kept


def test_written_bytes_are_what_orjson_writes(tmp_path: Path) -> None:
    """The objects written as texts are byte for byte orjson's encoding of the document."""
    _m, shapes = labelled()
    p = cj.write(tmp_path / "l.city.json", shapes)
    data = p.read_bytes()
    assert orjson.dumps(orjson.loads(data)) == data
    q = cj.write(tmp_path / "l.city.jsonl", shapes)
    for line in q.read_bytes().splitlines():
        assert orjson.dumps(orjson.loads(line)) == line
    doc = orjson.loads(data)
    objs = doc["CityObjects"]
    assert "obj-5" in objs and objs["pgcad_3"]["type"] == "Building"
    assert objs["pgcad_1"]["attributes"]["Note"] == 'ü "quoted"'
    assert "Height" not in objs["pgcad_1"]["attributes"]  # inf is not JSON
    assert "Depth" not in objs["pgcad_4"]["attributes"]
    assert objs["pgcad_3"]["geometry"][0]["lod"] == "2"
    assert objs["pgcad_3"]["attributes"]["Levels"] == 7.0
    assert objs["obj-5"]["attributes"]["Flat"] == 1


def test_closed_shells_agree_with_the_geometry_check() -> None:
    with pgcad.Model() as m:
        faces = faces_from_rings(_rects(6, holes=True), np.full(12, 4), np.full(6, 2))
        shells = FaceExtrusion("E", faces).set_value(3.0).apply().of_type(ShapeType.SHELL)
        # open shells: a shell of some faces of a closed one
        opened = [pgcad.Shell(list(s.faces)[:-1]) for s in list(shells)[:3]]
    ids = np.concatenate([shells.indices, [s.index for s in opened]]).astype(np.int64)
    got = closed_shells(m, ids)
    assert got.tolist() == shells_closed(m, ids).tolist() == [True] * 6 + [False] * 3
