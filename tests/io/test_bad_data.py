"""Bad data never costs a run: the corpus of broken files, and fuzzed real files.

``tests/corpus/bad/`` holds one small file per failure class (written by
``tests/corpus/make_bad.py``; ``expect.json`` says what reading each must give). The
property tests mutate good files of every readable format (byte flips, truncations,
JSON edits) and check that :func:`pgcad.io.read` gives either a
:class:`pgcad.FormatError` or shapes with an import report, finite geometry and
solids of positive volume. ``PGCAD_FUZZ=1`` runs many more cases (default: a few
derandomized ones per format).
"""

from __future__ import annotations

import atexit
import copy
import json
import os
import shutil
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pgcad
import pgcad.io
from pgcad import ShapeType
from pgcad.io.report import ImportReport

CORPUS = Path(__file__).parents[1] / "corpus" / "bad"
EXPECT: dict[str, Any] = json.loads((CORPUS / "expect.json").read_text())
FUZZ = os.environ.get("PGCAD_FUZZ") == "1"
N_CASES = int(os.environ.get("PGCAD_FUZZ_CASES", 1000 if FUZZ else 10))
FormatError = getattr(pgcad, "FormatError", pgcad.io.FormatError)
#: (suffix, outcome) -> number of reads; written to $PGCAD_FUZZ_TALLY (JSON) at exit
TALLY: Counter[str] = Counter()
if os.environ.get("PGCAD_FUZZ_TALLY"):
    atexit.register(
        lambda: Path(os.environ["PGCAD_FUZZ_TALLY"]).write_text(json.dumps(TALLY, indent=1))
    )


def check_result(shapes: Any) -> ImportReport:
    """The invariants of a read that did not raise: a report, finite geometry, faces
    of positive area, solids of positive volume."""
    m = shapes.model
    rep = m.meta["import_report"]
    assert isinstance(rep, ImportReport)
    assert np.isfinite(m.pos.view()).all()
    if len(shapes):
        faces = shapes.unfold(ShapeType.FACE)
        if len(faces):
            a = faces.areas
            assert np.isfinite(a).all() and (a > 0).all()
        solids = shapes.unfold(ShapeType.SOLID)
        if len(solids):
            v = solids.volumes
            assert np.isfinite(v).all() and (v > 0).all(), v
    return rep


def read_checked(path: Path, **kw: Any) -> ImportReport | pgcad.FormatError:
    """Read; a FormatError is returned, any other exception fails the test."""
    fmt = "".join(path.suffixes)
    try:
        shapes = pgcad.io.read(path, **kw)
    except FormatError as e:
        TALLY[f"{fmt} FormatError"] += 1
        assert str(path) in str(e) or path.name in str(e)
        return e
    except BaseException as e:
        TALLY[f"{fmt} {type(e).__name__}"] += 1
        raise
    TALLY[f"{fmt} read"] += 1
    return check_result(shapes)


# ----------------------------------------------------------------------------- corpus
@pytest.mark.parametrize("name", sorted(EXPECT))
def test_corpus_file(name: str, tmp_path: Path) -> None:
    kind, what, *rest = EXPECT[name]
    p = tmp_path / name  # a copy: nothing beside it (the URI files must not find data)
    shutil.copy(CORPUS / name, p)
    got = read_checked(p)
    if kind == "error":
        assert isinstance(got, pgcad.FormatError), f"{name}: read without error"
        assert what in str(got)
    elif kind == "report":
        assert isinstance(got, ImportReport), f"{name}: {got}"
        reasons = {e.reason for e in got if e.action != "note"}
        assert set(what) <= reasons, reasons
        assert got.n_read == rest[0]
        with pytest.raises(pgcad.FormatError, match="strict"):
            pgcad.io.read(p, strict=True)


def test_corpus_is_current(tmp_path: Path) -> None:
    """Every corpus file is listed, and the generator's classes are all there."""
    files = {p.name for p in CORPUS.iterdir()} - {"expect.json"}
    assert files == set(EXPECT)
    assert len(files) >= 30
    assert sum((CORPUS / f).stat().st_size for f in files) < 100_000


def test_format_error_parts(tmp_path: Path) -> None:
    p = tmp_path / "t.osm.pbf"
    shutil.copy(CORPUS / "truncated_in_blob_prefix.osm.pbf", p)
    with pytest.raises(pgcad.FormatError) as ei:
        pgcad.io.read(p)
    e = ei.value
    assert e.path == str(p) and e.where == "byte 410" and "truncated" in e.what
    assert isinstance(e, pgcad.PgcadError) and isinstance(e, ValueError)
    assert pgcad.io.FormatError is pgcad.FormatError


def test_unknown_option_is_a_type_error(tmp_path: Path) -> None:
    p = tmp_path / "a.glb"
    shutil.copy(CORPUS / "nan_vertex.glb", p)
    with pytest.raises(TypeError, match="colour"):
        pgcad.io.read(p, colour=True)


def test_unexpected_errors_become_format_errors(monkeypatch: Any, tmp_path: Path) -> None:
    """Whatever escapes a reader (here a RecursionError) leaves io.read as FormatError."""
    import pgcad.io.gltf as gltf

    def boom(path: Any, **kw: Any) -> Any:
        raise RecursionError("maximum recursion depth exceeded")

    monkeypatch.setattr(gltf, "read", boom)
    p = tmp_path / "a.glb"
    p.write_bytes(b"x")
    with pytest.raises(pgcad.FormatError, match="RecursionError") as ei:
        pgcad.io.read(p)
    assert isinstance(ei.value.__cause__, RecursionError)

    class PanicException(BaseException):  # what a Rust panic raises through pyo3
        pass

    def panic(path: Any, **kw: Any) -> Any:
        raise PanicException("index out of bounds")

    monkeypatch.setattr(gltf, "read", panic)
    with pytest.raises(pgcad.FormatError, match="PanicException: index out of bounds"):
        pgcad.io.read(p)

    def interrupted(path: Any, **kw: Any) -> Any:
        raise KeyboardInterrupt

    monkeypatch.setattr(gltf, "read", interrupted)
    with pytest.raises(KeyboardInterrupt):
        pgcad.io.read(p)


def test_nan_vertex_costs_only_its_triangle(tmp_path: Path) -> None:
    p = tmp_path / "n.glb"
    shutil.copy(CORPUS / "nan_vertex.glb", p)
    s = pgcad.io.read(p)
    faces = s.unfold(ShapeType.FACE)
    # the other triangle of the shared buffer view is kept (it was emptied before)
    assert len(faces) == 1 and faces.areas.tolist() == pytest.approx([0.5])
    (e,) = s.model.meta["import_report"].of("skipped")
    assert e.id == "node 1" and "1 vertices, 1 triangles" in e.detail


def test_hole_outside_is_dropped(tmp_path: Path) -> None:
    p = tmp_path / "h.city.json"
    shutil.copy(CORPUS / "hole_outside.city.json", p)
    s = pgcad.io.read(p)
    assert s.unfold(ShapeType.FACE).areas.tolist() == pytest.approx([100.0])  # not 300
    rep = s.model.meta["import_report"]
    assert rep.ids("repaired", "hole outside its outer ring") == ["b"]
    assert s.model.meta["cityjson"]["report"]["dropped_holes"] == 1


def test_pbf_bad_multipolygon_beside_good_ones(tmp_path: Path) -> None:
    p = tmp_path / "m.osm.pbf"
    shutil.copy(CORPUS / "bad_multipolygon.osm.pbf", p)
    s = pgcad.io.read(p)
    ids = s.label_values("Id").tolist()
    assert ids.count("relation/303") == 1  # the courtyard after the bow tie
    (yard,) = [f for f, i in zip(s, ids, strict=True) if i == "relation/303"]
    assert len(yard.wires) == 2  # with its hole
    rep = s.model.meta["import_report"]
    assert set(rep.ids("repaired", "irregular multipolygon")) == {"relation/301", "relation/302"}


def test_plausibility_limits(tmp_path: Path) -> None:
    from pgcad.city.semantics import MAX_HEIGHT, building_parameters

    p = tmp_path / "h.osm"
    shutil.copy(CORPUS / "implausible_height.osm", p)
    s = pgcad.io.read(p)
    bp = building_parameters(s.labeled(Kind="Building"))
    assert (bp.height <= MAX_HEIGHT).all() and (bp.min_height >= 0).all()
    details = [e.detail for e in bp.report.of("invalid")]
    assert any("implausible (above 1000 m)" in d for d in details)
    assert any("implausible (above 200 levels)" in d for d in details)
    from pgcad.io.osm import road_widths

    rep = ImportReport()
    w = road_widths([{"highway": "primary", "width": "1e3"}, {"highway": "primary",
                     "lanes": "1000"}], ["way/1", "way/2"], rep)  # fmt: skip
    assert w.tolist() == [10.0, 10.0] and rep.n_invalid == 2


# ----------------------------------------------------------------------------- folders
def _gltf_with(uri: str, folder: Path, *, image: bool = False) -> Path:
    doc = json.loads((CORPUS / "uri_parent.gltf").read_text())
    data = (CORPUS / "nan_vertex.glb").read_bytes()
    # the binary chunk of nan_vertex.glb is the same layout; a good copy:
    doc["buffers"][0]["uri"] = "data/b.bin"
    (folder / "data").mkdir(exist_ok=True)
    import struct

    (jl,) = struct.unpack_from("<I", data, 12)
    (folder / "data" / "b.bin").write_bytes(data[20 + jl + 8 : 20 + jl + 8 + 72])
    if image:
        doc["images"] = [{"uri": uri}]
        doc["textures"] = [{"source": 0}]
        doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        doc["meshes"][0]["primitives"][0]["material"] = 0
    else:
        doc["buffers"][0]["uri"] = uri
    p = folder / "m.gltf"
    p.write_text(json.dumps(doc))
    return p


def test_gltf_reads_files_beside_it(tmp_path: Path) -> None:
    from tests.io.conftest import png_bytes

    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "t.png").write_bytes(png_bytes())
    s = pgcad.io.read(_gltf_with("data/t%2Epng", tmp_path, image=True))
    assert len(s) == 2 and s.unfold(ShapeType.FACE).materials[0].texture[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    "uri", ["../secret.bin", "data/../../secret.bin", "/etc/passwd", "file:///etc/passwd",
            "https://example.com/a.bin", "C:/x.bin", "%2E%2E/secret.bin", "link/secret.bin"],
)  # fmt: skip
@pytest.mark.parametrize("image", [False, True])
def test_gltf_refuses_uris_outside_its_folder(tmp_path: Path, uri: str, image: bool) -> None:
    inner = tmp_path / "model"
    inner.mkdir()
    (tmp_path / "secret.bin").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 80)
    (inner / "link").symlink_to(tmp_path)
    p = _gltf_with(uri, inner, image=image)
    with pytest.raises(pgcad.FormatError, match="/images/0/uri" if image else "/buffers/0/uri"):
        pgcad.io.read(p)


def test_cityjson_textures_stay_in_the_folder(tmp_path: Path) -> None:
    p = tmp_path / "t.city.json"
    shutil.copy(CORPUS / "texture_outside.city.json", p)
    s = pgcad.io.read(p)
    rep = s.model.meta["import_report"]
    refused = [e.detail for e in rep.of("skipped")]
    assert len(refused) == 2 and all("outside" in d or "absolute" in d for d in refused)
    assert all(m is None or m.texture is None for m in s.unfold(ShapeType.FACE).materials)


# ----------------------------------------------------------------------------- fuzzing
def _osm_xml() -> str:
    import tests.corpus.make_bad as mk

    body = mk.good_building(1, 1) + mk.good_building(11, 2, lon=24.9404)
    body += mk.square_nodes(21, 24.9410, 60.17, 0.001) + mk.square_nodes(31, 24.9413, 60.1703)
    body += mk.way(21, [21, 22, 23, 24, 21], {}) + mk.way(22, [31, 32, 33, 34, 31], {})
    body += (
        "<relation id='5' version='1'><member type='way' ref='21' role='outer'/>"
        "<member type='way' ref='22' role='inner'/><tag k='type' v='multipolygon'/>"
        "<tag k='building' v='yes'/><tag k='height' v='12'/></relation>\n"
    )
    body += mk.way(30, [1, 11, 21], {"highway": "residential", "lanes": "2"})
    return mk.osm(body)


@pytest.fixture(scope="module")
def seeds(tmp_path_factory: Any) -> dict[str, bytes]:
    """Good files of every readable format, small enough to read in milliseconds."""
    import osmium

    d = tmp_path_factory.mktemp("seeds")
    out: dict[str, bytes] = {}
    xml = d / "s.osm"
    xml.write_text(_osm_xml())
    out["s.osm"] = xml.read_bytes()
    for name, fmt in (("s.osm.pbf", "pbf"), ("raw.osm.pbf", "pbf,pbf_compression=none")):
        w = osmium.SimpleWriter(osmium.io.File(str(d / name), fmt))
        for o in osmium.FileProcessor(str(xml)):
            w.add(o)
        w.close()
        out[name] = (d / name).read_bytes()
    with pgcad.Model():

        def rect(x0: float, x1: float) -> pgcad.Face:
            pts = [(x0, 0), (x1, 0), (x1, 3), (x0, 3)]
            return pgcad.Face(pgcad.Wire([pgcad.Vertex(x, y) for x, y in pts], closed=True))

        sq, hole = rect(0, 4), rect(6, 9)
        ext = pgcad.FaceExtrusion("E", [sq, hole]).set_value(5.0).apply()
        solids = ext.of_type(ShapeType.SOLID)
        shapes = solids if len(solids) else ext.of_type(ShapeType.SHELL)
        shapes.add_label({"Name": "box"})
        for name in ("s.glb", "s.gltf", "s.city.json"):
            pgcad.io.write(d / name, shapes)
            out[name] = (d / name).read_bytes()
    src = CORPUS / "latitude_beyond_90.geojson"
    out["s.geojson"] = src.read_bytes()
    return out


_NASTY = st.one_of(
    st.sampled_from(
        [
            None,
            True,
            False,
            0,
            -1,
            1,
            2**31,
            2**64,
            -(2**63),
            1e300,
            -1e300,
            1e-300,
            0.5,
            "",
            "x",
            "NaN",
            [],
            {},
            [[]],
            [0],
            [0, 0],
            [1e300] * 3,
            {"type": "Solid"},
            [[[[0]]]],
        ]
    ),
    st.integers(-5, 40),
    st.floats(allow_nan=False, allow_infinity=False),
    st.text(max_size=5),
)


def _paths(doc: Any, prefix: tuple[Any, ...] = (), out: list[Any] | None = None) -> list[Any]:
    out = [] if out is None else out
    if isinstance(doc, dict):
        for k, v in doc.items():
            out.append((*prefix, k))
            _paths(v, (*prefix, k), out)
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:50]):
            out.append((*prefix, i))
            _paths(v, (*prefix, i), out)
    return out


def _json_edit(data: bytes, picks: list[tuple[int, Any, int]]) -> bytes:
    """Replace (or delete) the values at some JSON paths."""
    doc = json.loads(data)
    for where, shared, how in picks:
        value = copy.deepcopy(shared)  # sampled values are shared between examples
        paths = _paths(doc)
        if not paths:
            break
        path = paths[where % len(paths)]
        parent = doc
        try:
            for k in path[:-1]:
                parent = parent[k]
            if how == 0 and isinstance(parent, dict):
                del parent[path[-1]]
            elif how == 1 and isinstance(parent, list):
                parent.append(value)
            else:
                parent[path[-1]] = value
        except (KeyError, IndexError, TypeError):
            continue
    return json.dumps(doc).encode()


def _glb_json_edit(data: bytes, picks: list[tuple[int, Any, int]]) -> bytes:
    import struct

    (jl,) = struct.unpack_from("<I", data, 12)
    js = _json_edit(data[20 : 20 + jl], picks)
    js += b" " * (-len(js) % 4)
    rest = data[20 + jl :]
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + rest
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


_FUZZ_SETTINGS = settings(
    max_examples=N_CASES,
    derandomize=not FUZZ,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
_BINARY = ["s.osm.pbf", "raw.osm.pbf", "s.glb", "s.osm"]
_JSON = ["s.gltf", "s.city.json", "s.geojson"]


def _write(tmp: Path, name: str, data: bytes) -> Path:
    d = tmp / f"case{len(list(tmp.iterdir()))}"
    d.mkdir()
    p = d / name
    p.write_bytes(data)
    return p


def test_seeds_read(seeds: dict[str, bytes], tmp_path: Path) -> None:
    for name, data in seeds.items():
        got = read_checked(_write(tmp_path, name, data))
        assert isinstance(got, ImportReport) and got.n_read > 0, (name, got)


@pytest.mark.parametrize("name", _BINARY + _JSON)
@_FUZZ_SETTINGS
@given(flips=st.lists(st.tuples(st.floats(0, 1, exclude_max=True), st.integers(0, 255)),
                      min_size=1, max_size=4))  # fmt: skip
def test_fuzz_byte_flips(
    seeds: dict[str, bytes], tmp_path: Path, name: str, flips: list[tuple[float, int]]
) -> None:
    data = bytearray(seeds[name])
    for at, byte in flips:
        data[int(at * len(data))] = byte
    read_checked(_write(tmp_path, name, bytes(data)))


@pytest.mark.parametrize("name", _BINARY + _JSON)
@_FUZZ_SETTINGS
@given(cut=st.floats(0, 1, exclude_max=True), extra=st.binary(max_size=3))
def test_fuzz_truncations(
    seeds: dict[str, bytes], tmp_path: Path, name: str, cut: float, extra: bytes
) -> None:
    data = seeds[name]
    read_checked(_write(tmp_path, name, data[: int(cut * len(data))] + extra))


@pytest.mark.parametrize("name", [*_JSON, "s.glb"])
@_FUZZ_SETTINGS
@given(picks=st.lists(st.tuples(st.integers(0, 10**6), _NASTY, st.integers(0, 3)),
                      min_size=1, max_size=3))  # fmt: skip
def test_fuzz_json_edits(
    seeds: dict[str, bytes], tmp_path: Path, name: str, picks: list[tuple[int, Any, int]]
) -> None:
    data = seeds[name]
    edited = _glb_json_edit(data, picks) if name.endswith(".glb") else _json_edit(data, picks)
    read_checked(_write(tmp_path, name, edited))


@pytest.mark.parametrize("name", ["s.osm"])
@_FUZZ_SETTINGS
@given(
    edits=st.lists(
        st.tuples(st.sampled_from(["lat", "lon", "ref", "k", "v", "id"]), st.integers(0, 40),
                  st.sampled_from(["nan", "1e30", "-91", "", "abc", "0", "-1",
                                   "99999999999999999999", "\xe9", "&amp;", "1e9"])),
        min_size=1, max_size=3,
    )
)  # fmt: skip
def test_fuzz_osm_attribute_edits(
    seeds: dict[str, bytes], tmp_path: Path, name: str, edits: list[tuple[str, int, str]]
) -> None:
    import re

    text = seeds[name].decode()
    for attr, nth, value in edits:
        hits = [m.span(1) for m in re.finditer(rf"\b{attr}='([^']*)'", text)]
        if hits:
            a, b = hits[nth % len(hits)]
            text = text[:a] + value + text[b:]
    read_checked(_write(tmp_path, name, text.encode()))


def test_gltf_mirroring_node_keeps_faces_outward(tmp_path: Path) -> None:
    """A node with a negative-determinant transform reverses the winding (glTF 3.7.2.1):
    the shell read back keeps its positive volume (it came back inside out before)."""
    with pgcad.Model():
        pts = [(0, 0), (2, 0), (2, 1), (0, 1)]
        f = pgcad.Face(pgcad.Wire([pgcad.Vertex(x, y) for x, y in pts], closed=True))
        ext = pgcad.FaceExtrusion("E", [f]).set_value(3.0).apply()
        sh = ext.of_type(ShapeType.SHELL)
    p = pgcad.io.write(tmp_path / "s.gltf", sh)
    doc = json.loads(p.read_text())
    for n in doc["nodes"]:
        if "mesh" in n:
            n["scale"] = [-1, 1, 1]
    p.write_text(json.dumps(doc))
    s = pgcad.io.read(p)
    assert s.volumes.tolist() == pytest.approx([6.0])


@pytest.mark.parametrize("reader", ["osm.reader", "vector"])
def test_a_face_the_builder_refuses_costs_only_itself(
    reader: str, monkeypatch: Any, tmp_path: Path
) -> None:
    """Until the builders judge each face alone, a batch they refuse is split until the
    refused face is found (pgcad.io.salvage); its feature is reported, the rest kept."""
    import importlib

    import shapely

    from pgcad.errors import GeometryError

    mod = importlib.import_module(f"pgcad.io.{reader}")
    if reader == "osm.reader":
        p = tmp_path / "m.osm.pbf"
        shutil.copy(CORPUS / "bad_multipolygon.osm.pbf", p)
    else:
        feats = [
            {"type": "Feature", "properties": {"n": i},
             "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [d, 0], [d, d], [0, 0]]]}}
            for i, d in enumerate([1.0, 2.0, 3.0])
        ]  # fmt: skip
        p = tmp_path / "t.geojson"
        p.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    good = pgcad.io.read(p)
    areas = good.areas
    k = next(i for i, a in enumerate(areas) if np.isclose(areas, a).sum() == 1)
    real = mod.faces_from_polygons

    def picky(polys: Any, *args: Any, **kw: Any) -> Any:
        if np.isclose(shapely.area(np.asarray(polys, dtype=object)), areas[k]).any():
            raise GeometryError("face 0: refused for the test")
        return real(polys, *args, **kw)

    monkeypatch.setattr(mod, "faces_from_polygons", picky)
    s = pgcad.io.read(p)
    assert len(s) == len(good) - 1
    ids = good.label_values("Id").tolist()
    assert s.label_values("Id").tolist() == ids[:k] + ids[k + 1 :]
    (e,) = s.model.meta["import_report"].of("skipped")[-1:]
    assert e.reason == "invalid face" and e.detail == "refused for the test"
