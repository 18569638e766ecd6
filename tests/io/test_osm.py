"""OpenStreetMap import: the embedded Helsinki extract, shared XML/bz2 files, broken data."""

from __future__ import annotations

import collections
from pathlib import Path

import numpy as np
import osmium
import pytest
import shapely
from tests.conftest import shared  # ../shared/data, or skip with the reason

import pgcad
import pgcad.io
from pgcad import F, ShapeType
from pgcad.crs import WGS84, transformer
from pgcad.data import demo_path
from pgcad.io import osm
from pgcad.io.report import ImportReport


@pytest.fixture(scope="module")
def helsinki() -> pgcad.ShapeList:
    return osm.read(demo_path(), kinds=osm.KINDS)


def kinds(shapes: pgcad.ShapeList) -> collections.Counter:
    return collections.Counter(shapes.label_values("Kind").tolist())


# ----------------------------------------------------------------------------- Helsinki
def test_helsinki_counts(helsinki: pgcad.ShapeList) -> None:
    k = kinds(helsinki)
    assert k["Building"] == 446 and k["BuildingPart"] == 126
    b = helsinki.labeled(Kind="Building")
    ids = b.label_values("Id")
    assert len(set(ids)) == 446  # one face per building polygon
    n_rel = sum(i.startswith("relation/") for i in ids)
    assert n_rel == 61 and 446 - n_rel == 385  # of 67 multipolygons, 433 ways
    assert sum(len(f.holes) for f in b) == 72  # courtyards
    rep = helsinki.model.meta["import_report"]
    assert isinstance(rep, ImportReport)
    # The 48 building ways and 6 multipolygons cut by the extract are reported.
    assert rep.reasons("skipped")["incomplete multipolygon"] == 7  # 6 buildings + 1 part
    assert rep.reasons("note")["building inside another building"] >= 5  # the cathedral
    cut = set(rep.ids("skipped", "incomplete (nodes outside the extract)"))
    blocks = helsinki.labeled(Kind="Block", BlockSource="osm")
    assert len(blocks) == 29
    # 41 place=city_block ways: 29 complete, 12 cut by the extract boundary (reported).
    n_cut_blocks = sum(1 for i in cut if i in _tagged_ways("place", "city_block"))
    assert len(blocks) + n_cut_blocks == 41
    assert k["Road"] > 2400 and k["RoadCenterline"] > 2400
    # Every highway way is a road face, a reported skip, or an area=yes polygon.
    hw = _tagged_ways("highway")
    assert len(hw) == 2650
    road_ids = set(helsinki.labeled(Kind="Road").label_values("Id"))
    skipped = set(rep.ids("skipped"))
    assert hw <= road_ids | skipped


def _tagged_ways(key: str, value: str | None = None) -> set[str]:
    out = set()
    for o in (
        osmium.FileProcessor(str(demo_path()))
        .with_filter(osmium.filter.EntityFilter(osmium.osm.WAY))
        .with_filter(osmium.filter.KeyFilter(key))
    ):
        if value is None or o.tags.get(key) == value:
            out.add(f"way/{o.id}")
    return out


def test_helsinki_geometry_is_metric(helsinki: pgcad.ShapeList) -> None:
    b = helsinki.labeled(Kind="Building")
    a = b.areas
    assert np.all(a > 0.1) and 100 < np.median(a) < 2000 and a.max() < 20000
    assert 3e5 < a.sum() < 8e5  # ~166 ha, a third of it built
    assert np.allclose(b.normals, [0, 0, 1])
    lo, hi = helsinki.bbox
    assert np.all(hi[:2] - lo[:2] < 3000) and np.all(np.abs(lo[:2]) < 2000)
    roads = helsinki.labeled(Kind="Road")
    w = roads.label_values("RoadWidth")
    assert np.nanmin(w) >= 0.3 and np.nanmax(w) <= 100.0 and np.isnan(w).sum() < 100
    cl = helsinki.labeled(Kind="RoadCenterline")
    assert set(cl.types.tolist()) == {int(ShapeType.WIRE)}
    # Road surface area ~ width x length of its centre line.
    rid = cl.label_values("Id")
    by_id = dict(zip(rid, cl.lengths * cl.label_values("RoadWidth"), strict=True))
    ra = roads.areas
    ids = roads.label_values("Id")
    est = np.array([by_id.get(i, np.nan) for i in ids])
    ok = np.isfinite(est) & (est > 200)
    ratio = ra[ok] / est[ok]
    assert 0.8 < np.median(ratio) < 1.1


def test_helsinki_crs_round_trip(helsinki: pgcad.ShapeList) -> None:
    m = helsinki.model
    assert m.crs == "EPSG:32635" and m.origin.shape == (3,)
    # The first building way's nodes, from the file, against its face's corners.
    b = helsinki.labeled(Kind="Building")
    f = next(s for s in b if s.labels[0]["Id"].startswith("way/"))
    wid = int(f.labels[0]["Id"].split("/")[1])
    (way,) = [
        [(n.lon, n.lat) for n in o.nodes]
        for o in osmium.FileProcessor(str(demo_path()))
        .with_locations()
        .with_filter(osmium.filter.IdFilter([wid]))
        .with_filter(osmium.filter.EntityFilter(osmium.osm.WAY))
    ]
    world = f.outer.positions + m.origin
    lon, lat = transformer(m.crs, WGS84).transform(world[:, 0], world[:, 1])
    ll = np.array(way)
    d = np.abs(ll[None, :, :] - np.column_stack([lon, lat])[:, None, :]).max(axis=2).min(axis=1)
    assert d.max() < 1e-6


def test_helsinki_labels(helsinki: pgcad.ShapeList) -> None:
    b = helsinki.labeled(Kind="Building")
    lab = b[0].labels
    assert len(lab) == 1 and lab[0]["Source"] == "osm" and lab[0]["building"] is not None
    assert len(helsinki.labeled(building="yes")) > 100
    levels = helsinki.labeled(**{"building:levels": "5"})
    assert len(levels) > 0 and all(
        isinstance(v, str) for v in levels.label_values("building:levels")
    )
    tagged = b.where(F.label("building:levels").isin(["4", "5", "6", "7"]))
    assert 0 < len(tagged) < len(b)
    has = np.array([bool(v) for v in b.label_values("HasParts")])
    assert 20 < has.sum() < 100
    cov = b.label_values("PartCoverage")
    assert np.all(cov[has] >= osm.HAS_PARTS_COVERAGE) and np.median(cov[has]) > 0.9
    assert np.all(cov[~has] < osm.HAS_PARTS_COVERAGE) and (cov[~has] > 0).any()
    parts = helsinki.labeled(Kind="BuildingPart")
    assert all(v is not None for v in parts.label_values("building:part"))
    r = helsinki.labeled(Kind="Road", highway="primary")
    assert len(r) > 0 and np.all(r.label_values("RoadWidth") > 0)
    assert "name" in helsinki.model.labels.keys
    rb = helsinki.labeled(Kind="Block", BlockSource="roads")
    assert len(rb) > 10 and np.all(rb.areas >= osm.MIN_BLOCK_AREA)


def test_helsinki_bad_tag_reported(helsinki: pgcad.ShapeList) -> None:
    rep = helsinki.model.meta["import_report"]
    bad = [e for e in rep.of("invalid") if e.reason == "invalid roof:shape"]
    assert bad and all("'9.0'" in e.detail for e in bad)
    assert "invalid roof:shape" in str(rep)
    # The shape keeps the tag as given.
    f = helsinki.labeled(Id=bad[0].id)
    assert f.label_values("roof:shape").tolist()[0] == "9.0"


def test_engines_agree_on_the_demo() -> None:
    """The Rust PBF reader and pyosmium give the same shapes, labels and geometry."""
    a = osm.read(demo_path(), kinds=osm.KINDS, engine="pyosmium")
    b = osm.read(demo_path(), kinds=osm.KINDS, engine="pgcad")
    ids_a, ids_b = a.label_values("Id").tolist(), b.label_values("Id").tolist()
    assert sorted(ids_a) == sorted(ids_b) and len(ids_a) > 3000
    kinds_b = b.label_values("Kind").tolist()
    pos_b = {(i, k): j for j, (i, k) in enumerate(zip(ids_b, kinds_b, strict=True))}
    order = [pos_b[ik] for ik in zip(ids_a, a.label_values("Kind").tolist(), strict=True)]
    assert len(set(order)) == len(order)
    bb = b[np.array(order)]
    for shape_a, shape_b in zip(a[::97], bb[::97], strict=True):
        assert shape_a.labels.to_list() == shape_b.labels.to_list()
    np.testing.assert_allclose(bb.areas, a.areas, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(bb.centroids, a.centroids, atol=1e-7)
    ra, rb = a.model.meta["import_report"], b.model.meta["import_report"]
    assert ra.reasons("skipped") == rb.reasons("skipped")
    assert ra.reasons("invalid") == rb.reasons("invalid")
    # libosmium drops nodes cut off at the end of a line silently; pgcad says so
    assert set(ra.ids("repaired", "clipped at the extract boundary")) <= set(
        rb.ids("repaired", "clipped at the extract boundary")
    )


@pytest.mark.parametrize("half", [0.0005, 0.004])
def test_engines_agree_in_a_bbox(half: float) -> None:
    """The Rust reader leaves out features far from the bbox before the exact test: the
    same features remain."""
    c = (24.944298, 60.171631)
    bbox = (c[0] - 2 * half, c[1] - half, c[0] + 2 * half, c[1] + half)
    ids = [
        sorted(osm.read(demo_path(), bbox=bbox, engine=e, kinds=osm.KINDS).label_values("Id"))
        for e in ("pyosmium", "pgcad")
    ]
    assert ids[0] == ids[1] and len(ids[0]) > 10


@pytest.mark.parametrize("compression", ["lz4", "none"])
def test_pbf_blobs_compressed_as_libosmium_writes_them(tmp_path: Path, compression: str) -> None:
    """The demo written again by libosmium with LZ4 blocks (or none) reads into the same
    arrays as its zlib original."""
    from pgcad.io.osm.pbf import read_extract

    p = tmp_path / f"demo_{compression}.osm.pbf"
    w = osmium.SimpleWriter(osmium.io.File(str(p), f"pbf,pbf_compression={compression}"))
    try:
        for o in osmium.FileProcessor(str(demo_path())):
            w.add(o)
    finally:
        w.close()
    a, b = read_extract(demo_path()), read_extract(p)
    assert sorted(a) == sorted(b) and len(a["id"]) > 3000
    for k in sorted(a):
        if isinstance(a[k], list):
            assert a[k] == b[k], k
        else:
            assert np.array_equal(a[k], b[k], equal_nan=True), k


def test_engine_choice_errors(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="unknown engine"):
        osm.read(demo_path(), engine="gdal")
    p = tmp_path / "x.osm"
    p.write_text(BROKEN)
    with pytest.raises(ValueError, match=r"\.osm\.pbf files only"):
        osm.read(p, engine="pgcad")


def test_registry_and_kinds() -> None:
    s = pgcad.io.read(demo_path(), kinds=("building",))
    assert set(s.label_values("Kind").tolist()) == {"Building"}
    with pytest.raises(ValueError, match="unknown OSM kinds"):
        osm.read(demo_path(), kinds=("buildings",))
    c = osm.read(demo_path(), kinds=("road_centerline",))
    assert set(c.label_values("Kind").tolist()) == {"RoadCenterline"}
    assert all(w.type == ShapeType.WIRE for w in c[:10])


def test_named_crs_and_bbox() -> None:
    s = osm.read(
        demo_path(), crs="EPSG:3067", kinds=("building",), bbox=(24.935, 60.165, 24.945, 60.170)
    )
    m = s.model
    assert m.crs == "EPSG:3067" and np.all(m.origin == np.round(m.origin))
    assert 380000 < m.origin[0] < 390000 and 6670000 < m.origin[1] < 6675000
    assert 0 < len(s) < 446
    c = s.centroids + m.origin
    lon, lat = transformer("EPSG:3067", WGS84).transform(c[:, 0], c[:, 1])
    assert lon.min() > 24.93 and lon.max() < 24.95 and lat.min() > 60.16 and lat.max() < 60.175


def test_second_import_uses_model_frame() -> None:
    s = osm.read(demo_path(), kinds=("building",))
    m = s.model
    crs, origin = m.crs, m.origin.copy()
    s2 = osm.read(demo_path(), kinds=("building:part",), model=m)
    assert s2.model is m and m.crs == crs and np.all(m.origin == origin)
    # Parts lie inside buildings: same frame.
    u = shapely.union_all([shapely.Polygon(f.outer.positions[:, :2]) for f in s])
    inside = [u.buffer(1).contains(shapely.Point(c[:2])) for c in s2.centroids]
    assert np.mean(inside) > 0.9
    with pytest.raises(ValueError, match="model's CRS"):
        osm.read(demo_path(), kinds=("building",), model=m, crs="EPSG:3067")


# ----------------------------------------------------------------------------- shared files
def test_kirchberg_xml() -> None:
    s = osm.read(shared("osm/kirchberg_1ha.osm"), kinds=osm.KINDS)
    b = s.labeled(Kind="Building")
    assert len(set(b.label_values("Id"))) == 31
    rep = s.model.meta["import_report"]
    assert rep.reasons("repaired")["self-intersection"] == 1
    assert len(s.labeled(Kind="Road")) >= 14
    lo, hi = s.bbox
    assert np.all(hi[:2] - lo[:2] < 400)  # 220 m x 220 m and the roads beyond
    assert 20 < np.median(b.areas) < 500


def test_west_oakland_bz2() -> None:
    s = pgcad.io.read(shared("osm/west_oakland.osm.bz2"))
    k = kinds(s)
    assert k["Building"] == 23 and k["Road"] == 31
    assert s.model.crs == "EPSG:32610"


# ----------------------------------------------------------------------------- broken data
BROKEN = """<?xml version='1.0' encoding='UTF-8'?>
<osm version="0.6" generator="pgcad-test">
  <node id="1" lat="60.0000" lon="24.0000"/>
  <node id="2" lat="60.0000" lon="24.0010"/>
  <node id="3" lat="60.0005" lon="24.0010"/>
  <node id="4" lat="60.0005" lon="24.0000"/>
  <node id="11" lat="60.0010" lon="24.0000"/>
  <node id="12" lat="60.0010" lon="24.0010"/>
  <node id="13" lat="60.0015" lon="24.0000"/>
  <node id="14" lat="60.0015" lon="24.0010"/>
  <node id="21" lat="60.0020" lon="24.0000"/>
  <node id="22" lat="60.0020" lon="24.0010"/>
  <node id="23" lat="60.0025" lon="24.0010"/>
  <node id="31" lat="60.0030" lon="24.0000"/>
  <node id="32" lat="60.0030" lon="24.0020"/>
  <way id="100"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="1"/>
    <tag k="building" v="yes"/><tag k="height" v="9,5"/><tag k="roof:shape" v="9.0"/>
    <tag k="building:levels" v="many"/></way>
  <way id="101"><nd ref="11"/><nd ref="12"/><nd ref="13"/><nd ref="14"/><nd ref="11"/>
    <tag k="building" v="house"/></way>
  <way id="102"><nd ref="21"/><nd ref="22"/><nd ref="23"/></way>
  <way id="103"><nd ref="21"/><nd ref="22"/><nd ref="23"/><tag k="building" v="yes"/></way>
  <way id="104"><nd ref="31"/><nd ref="32"/><nd ref="999"/>
    <tag k="highway" v="residential"/><tag k="width" v="wide"/></way>
  <way id="105"><nd ref="31"/><nd ref="32"/><tag k="highway" v="proposed"/></way>
  <way id="106"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="1"/><tag k="building" v="no"/>
    <tag k="amenity" v="parking"/></way>
  <relation id="200"><member type="way" ref="102" role="outer"/>
    <tag k="type" v="multipolygon"/><tag k="building" v="yes"/></relation>
  <relation id="201"><member type="way" ref="998" role="outer"/>
    <tag k="type" v="multipolygon"/><tag k="building" v="yes"/></relation>
</osm>
"""


def _as_pbf(xml: str, path: Path) -> Path:
    """The same OSM data as a PBF file (written by pyosmium)."""
    src = path.with_suffix(".src.osm")
    src.write_text(xml)
    with osmium.SimpleWriter(str(path)) as w:
        for o in osmium.FileProcessor(str(src)):
            w.add(o)
    return path


@pytest.mark.parametrize("form", ["xml", "pbf-pgcad", "pbf-pyosmium"])
def test_broken_features_are_reported_not_fatal(tmp_path: Path, form: str) -> None:
    if form == "xml":
        p = tmp_path / "broken.osm"
        p.write_text(BROKEN)
    else:
        p = _as_pbf(BROKEN, tmp_path / "broken.osm.pbf")
    rep = ImportReport("mine")
    s = osm.read(p, report=rep, kinds=osm.KINDS, engine=form.split("-")[-1].replace("xml", "auto"))
    assert s.model.meta["import_report"] is rep
    ids = collections.Counter(s.labeled(Kind="Building").label_values("Id").tolist())
    # The square and both halves of the self-intersecting (bow-tie) way.
    assert ids == {"way/100": 1, "way/101": 2}
    assert rep.ids("repaired", "self-intersection") == ["way/101"]
    assert rep.ids("skipped", "broken multipolygon") == ["relation/200"]
    assert rep.ids("skipped", "incomplete multipolygon") == ["relation/201"]
    assert rep.ids("skipped", "unclosed outline") == ["way/103"]
    assert rep.ids("repaired", "clipped at the extract boundary") == ["way/104"]
    inv = rep.reasons("invalid")
    assert inv["invalid roof:shape"] == 1 and inv["invalid building:levels"] == 1
    assert inv["invalid width"] == 1
    assert rep.ids("repaired", "height: decimal comma") == ["way/100"]
    text = str(rep)
    assert "broken multipolygon" in text and "self-intersection" in text
    road = s.labeled(Kind="Road")
    assert len(road) == 1 and road.label_values("RoadWidth").tolist() == [6.0]
    sq = s.labeled(Id="way/100")
    assert abs(sq.areas[0] - 55.8 * 55.7) < 20  # 0.001 deg x 0.0005 deg at 60 N


def test_nothing_selected(tmp_path: Path) -> None:
    s = osm.read(demo_path(), bbox=(0.0, 0.0, 0.001, 0.001))
    assert len(s) == 0 and s.model.crs is None
    p = tmp_path / "empty.osm"
    p.write_text("<?xml version='1.0' encoding='UTF-8'?><osm version='0.6'></osm>")
    e = osm.read(p, kinds=osm.KINDS)
    assert len(e) == 0 and e.model.meta["import_report"].n_read == 0


def test_unreadable(tmp_path: Path) -> None:
    bad = tmp_path / "bad.osm.pbf"
    bad.write_bytes(b"garbage")
    with pytest.raises(pgcad.io.FormatError, match="at byte 0: blob header length"):
        osm.read(bad)
    with pytest.raises(pgcad.io.FormatError, match="no such file"):
        osm.read(tmp_path / "missing.osm")


MULTIPOLYGON = """<?xml version='1.0' encoding='UTF-8'?>
<osm version="0.6" generator="pgcad-test">
  <node id="1" lat="60.0000" lon="24.0000"/>
  <node id="2" lat="60.0000" lon="24.0020"/>
  <node id="3" lat="60.0010" lon="24.0020"/>
  <node id="4" lat="60.0010" lon="24.0000"/>
  <node id="5" lat="60.0003" lon="24.0005"/>
  <node id="6" lat="60.0003" lon="24.0010"/>
  <node id="7" lat="60.0006" lon="24.0010"/>
  <node id="8" lat="60.0006" lon="24.0005"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/></way>
  <way id="11"><nd ref="1"/><nd ref="4"/><nd ref="3"/></way>
  <way id="12"><nd ref="5"/><nd ref="6"/><nd ref="7"/><nd ref="8"/><nd ref="5"/></way>
  <relation id="20"><member type="way" ref="10" role="outer"/>
    <member type="way" ref="11" role="outer"/><member type="way" ref="12" role="inner"/>
    <tag k="type" v="multipolygon"/><tag k="building" v="yes"/><tag k="name" v="Court"/>
  </relation>
</osm>
"""


def test_multipolygon_with_joined_outer_and_a_hole(tmp_path: Path) -> None:
    """An outer ring from two ways (one reversed) and an inner ring: both readers make the
    same polygon with a hole, with the relation's tags but not its type."""
    p = _as_pbf(MULTIPOLYGON, tmp_path / "mp.osm.pbf")
    shapes = {e: osm.read(p, engine=e, kinds=("building",)) for e in ("pgcad", "pyosmium")}
    for s in shapes.values():
        assert len(s) == 1 and s.label_values("Id").tolist() == ["relation/20"]
        assert s.label_values("name").tolist() == ["Court"]
        assert "type" not in s.first.labels[0]
        assert len(s.first.holes) == 1
    a, b = shapes["pyosmium"].areas[0], shapes["pgcad"].areas[0]
    assert abs(a - b) < 1e-6 * a and a > 0


CUT_LINE = """<?xml version='1.0' encoding='UTF-8'?>
<osm version="0.6" generator="pgcad-test">
  <node id="1" lat="60.0000" lon="24.0000"/>
  <node id="2" lat="60.0000" lon="24.0010"/>
  <node id="4" lat="60.0000" lon="24.0030"/>
  <node id="5" lat="60.0000" lon="24.0040"/>
  <node id="6" lat="60.0000" lon="24.0050"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="5"/>
    <tag k="highway" v="residential"/></way>
  <way id="11"><nd ref="1"/><nd ref="3"/><nd ref="6"/><tag k="highway" v="service"/></way>
</osm>
"""


def test_lines_cut_in_the_middle_keep_both_runs(tmp_path: Path) -> None:
    """A missing node inside a line splits it into the runs on either side; a line with
    no run of two nodes left is skipped. Both reports say so."""
    p = _as_pbf(CUT_LINE, tmp_path / "cut.osm.pbf")
    rep = ImportReport()
    s = osm.read(p, engine="pgcad", kinds=("road_centerline",), report=rep)
    assert s.label_values("Id").tolist() == ["way/10", "way/10"]  # two wires, one per run
    assert sorted(len(w.vertices) for w in s) == [2, 2]
    assert rep.ids("repaired", "clipped at the extract boundary") == ["way/10"]
    assert rep.ids("skipped", "incomplete (nodes outside the extract)") == ["way/11"]


TWO_OUTERS = """<?xml version='1.0' encoding='UTF-8'?>
<osm version="0.6" generator="pgcad-test">
  <node id="1" lat="60.0000" lon="24.0000"/>
  <node id="2" lat="60.0000" lon="24.0010"/>
  <node id="3" lat="60.0005" lon="24.0010"/>
  <node id="4" lat="60.0005" lon="24.0000"/>
  <node id="5" lat="60.0000" lon="24.0020"/>
  <node id="6" lat="60.0000" lon="24.0030"/>
  <node id="7" lat="60.0005" lon="24.0030"/>
  <node id="8" lat="60.0005" lon="24.0020"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="1"/></way>
  <way id="11"><nd ref="5"/><nd ref="6"/><nd ref="7"/><nd ref="8"/><nd ref="5"/></way>
  <relation id="20"><member type="way" ref="10" role="outer"/>
    <member type="way" ref="11" role="outer"/>
    <tag k="type" v="multipolygon"/><tag k="building" v="yes"/></relation>
</osm>
"""


def test_multipolygon_with_two_outer_rings(tmp_path: Path) -> None:
    """Two disjoint outer rings (not one shell with holes): both readers make the same
    two faces of one relation."""
    p = _as_pbf(TWO_OUTERS, tmp_path / "two.osm.pbf")
    shapes = {e: osm.read(p, engine=e, kinds=("building",)) for e in ("pgcad", "pyosmium")}
    for s in shapes.values():
        assert s.label_values("Id").tolist() == ["relation/20", "relation/20"]
    a, b = np.sort(shapes["pyosmium"].areas), np.sort(shapes["pgcad"].areas)
    np.testing.assert_allclose(a, b, rtol=1e-9)


def test_checks_false_reads_the_same_shapes_without_the_report_only_findings() -> None:
    """``checks=False`` (what a tile of a tiled run reads with) skips only what the report
    alone tells: the same faces, geometry and labels, no building-in-building notes and
    no unparseable building tags."""
    full = osm.read(demo_path())
    lean = osm.read(demo_path(), checks=False)
    assert len(full) == len(lean) and (full.types == lean.types).all()
    assert np.array_equal(full.model.pos.view(), lean.model.pos.view())
    for key in ("Id", "Kind", "HasParts", "PartCoverage", "RoadWidth", "building", "height"):
        a = np.asarray(full.label_values(key), dtype=object)
        b = np.asarray(lean.label_values(key), dtype=object)
        assert a.tolist() == b.tolist() or np.allclose(
            np.asarray(a, float), np.asarray(b, float), equal_nan=True
        )
    rf, rl = full.model.meta["import_report"], lean.model.meta["import_report"]
    assert rf.reasons("note")["building inside another building"] >= 5
    assert rl.reasons("note")["building inside another building"] == 0
    assert rf.n_invalid > rl.n_invalid  # unparseable building tags are reported at import
    assert rf.reasons("skipped") == rl.reasons("skipped")  # the features kept are the same
