"""Tiled runs: the tiles partition the city, equal a single-model run, and survive faults."""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import os
import signal
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.io.test_tiles3d import tiles_validator  # noqa: F401  (the validator fixture)

import pgcad.data
import pgcad.io
from pgcad import ShapeType
from pgcad.city import generate
from pgcad.io.osm.extract import (
    decode_coords,
    decode_tags,
    feature_bounds,
    load_extract,
    save_extract,
    take_features,
)
from pgcad.io.osm.pbf import read_extract
from pgcad.scale import TileGrid, plan, run, tile_shapes
from pgcad.scale.cache import build_cache, cache_folder, cached_jobs, tile_pairs
from pgcad.scale.clip import face_boxes
from pgcad.scale.tiles import CACHE_FEATURES, run_tile

DEMO = pgcad.data.demo_path()
TILE = 450.0


def _per_building(shapes: pgcad.ShapeList) -> dict[str, tuple[float, int, str]]:
    """Per building: total shell volume, faces facing a street, roof kinds and the roof
    choices made from context (reason, orientation, ridge azimuth, skillion direction)."""
    shells = shapes.of_type(ShapeType.SHELL)
    out: dict[str, list] = {}
    choice = [
        shells.label_values(k).tolist()
        for k in ("RoofOrientationReason", "RoofOrientation", "RoofRidgeAzimuth", "RoofDirection")
    ]
    for b, v, r, *c in zip(
        shells.label_values("BuildingId").tolist(),
        shells.volumes.tolist(),
        shells.label_values("RoofShape").tolist(),
        *choice,
        strict=True,
    ):
        if b is not None:
            e = out.setdefault(b, [0.0, 0, set()])
            e[0] += v
            e[2].add("/".join([str(r), *map(_choice_text, c)]))
    faces = shapes.unfold(ShapeType.FACE)
    for b, s in zip(
        faces.label_values("BuildingId").tolist(),
        faces.label_values("Street").tolist(),
        strict=True,
    ):
        if b in out and s == "Front":
            out[b][1] += 1
    return {b: (round(v, 6), n, ",".join(sorted(r))) for b, (v, n, r) in out.items()}


def _choice_text(x: object) -> str:
    """A roof choice label as text ('-': none; None or NaN, as the model has the key)."""
    if x is None or (isinstance(x, float) and np.isnan(x)):
        return "-"
    return f"{x:.6g}" if isinstance(x, float) else str(x)


def _road_faces(shapes: pgcad.ShapeList) -> pgcad.ShapeList:
    return shapes.labeled(Kind="Road").of_type(ShapeType.FACE)


def _digests(folder: Path) -> dict[str, str]:
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted((folder / "tiles").glob("*.glb"))
    }


def test_grid_keys_and_bounds():
    g = TileGrid(100.0, halo=10.0)
    assert g.keys_of([[-0.1, 0.0], [99.99, 199.0]]).tolist() == [[-1, 0], [0, 1]]
    assert g.covering((-5, -5, 105, 5)) == [(-1, -1), (0, -1), (1, -1), (-1, 0), (0, 0), (1, 0)]
    with pytest.raises(ValueError, match="tile size"):
        TileGrid(0.0)
    with pytest.raises(ValueError, match="halo"):
        TileGrid(10.0, halo=float("nan"))


def test_tiles_equal_a_single_model_run(tmp_path):
    jobs = plan(DEMO, "unused", tile_size=TILE)
    assert len(jobs) >= 9
    jobs = cached_jobs(jobs, *build_cache(jobs, tmp_path))  # each tile takes its features
    single = pgcad.io.read(DEMO, crs=jobs[0].crs, origin=list(jobs[0].origin))
    single_out = generate(single).shapes
    expected = _per_building(single_out)
    got: dict[str, tuple[float, int, str]] = {}
    road_area: dict[str, float] = {}
    for job in jobs:
        shapes = tile_shapes(job)
        per = _per_building(shapes)
        assert not set(per) & set(got), "a building was written by two tiles"
        got.update(per)
        # roads: cut at the tile's edges, every piece inside it, named by its road
        roads = _road_faces(shapes)
        if len(roads):
            x0, y0, x1, y1 = job.grid.bounds(job.key)
            b = face_boxes(roads)
            assert (b[:, 0] >= x0 - 1e-6).all() and (b[:, 2] <= x1 + 1e-6).all()
            assert (b[:, 1] >= y0 - 1e-6).all() and (b[:, 3] <= y1 + 1e-6).all()
            for i, a in zip(roads.label_values("Id").tolist(), roads.areas.tolist(), strict=True):
                road_area[i] = road_area.get(i, 0.0) + a
    assert len(expected) > 400
    # the pieces of every road add up to the road of the single run
    whole: dict[str, float] = {}
    single_roads = _road_faces(single_out)
    for i, a in zip(single_roads.label_values("Id").tolist(), single_roads.areas.tolist(),
                    strict=True):  # fmt: skip
        whole[i] = whole.get(i, 0.0) + a
    assert set(road_area) == set(whole) and len(whole) > 100
    assert all(abs(road_area[i] - whole[i]) <= 1e-6 * max(1.0, whole[i]) for i in whole)
    # Same buildings, same volumes (roofs included), same street fronts, same roof kinds:
    # every building saw its whole context through the halo.
    assert got == expected


_SEEING_RECIPE = """
import json
from pathlib import Path
from pgcad.city.recipes.default import recipe as default
{declare}
def recipe(shapes, city):
    fp = shapes.labeled(Kind="Building") | shapes.labeled(Kind="BuildingPart")
    ids = fp.label_values("Id").tolist()
    with open(Path(__file__).with_suffix(".seen"), "a") as f:
        f.write(json.dumps(ids) + "\\n")
    default(shapes, city)
"""


def _seeing_recipe(folder: Path, declare: str) -> Path:
    p = folder / "seeing.py"
    p.write_text(_SEEING_RECIPE.format(declare=declare))
    return p


def test_a_recipe_with_a_building_context_builds_only_what_the_tile_needs(tmp_path):
    # the tile with the most buildings of a 300 m grid: most of what its halo reads lies
    # farther than 10 m from the buildings it owns
    jobs = plan(DEMO, "unused", tile_size=300.0)
    job = max(jobs, key=lambda j: len(tile_shapes(j).labeled(Kind="Building")))
    outs, seen = {}, {}
    for name, declare in (("all", ""), ("near", "BUILDING_CONTEXT = 10.0")):
        d = tmp_path / name
        d.mkdir()
        recipe = _seeing_recipe(d, declare)
        outs[name] = _per_building(tile_shapes(dataclasses.replace(job, recipe=str(recipe))))
        seen[name] = set(json.loads(recipe.with_suffix(".seen").read_text()))
    # the same buildings come out, the same in every figure (roof choices included)
    assert outs["near"] == outs["all"] and len(outs["all"]) > 20
    # every owned building was built, fewer others than the halo holds
    owned = {b for b in outs["all"] if b.startswith("way/") or b.startswith("relation/")}
    assert owned <= seen["near"] < seen["all"]
    assert len(seen["all"] - seen["near"]) > len(seen["all"]) // 4
    # what was left out lies farther than 10 m from every owned footprint
    read = pgcad.io.read(DEMO, crs=job.crs, origin=list(job.origin))
    faces = (read.labeled(Kind="Building") | read.labeled(Kind="BuildingPart")).of_type(
        ShapeType.FACE
    )
    ids = np.asarray(faces.label_values("Id"), dtype=object)
    boxes = face_boxes(faces)
    mine = boxes[np.isin(ids, sorted(owned))]
    for b in boxes[np.isin(ids, sorted(seen["all"] - seen["near"]))]:
        gap = np.maximum(np.maximum(mine[:, 0] - b[2], b[0] - mine[:, 2]),
                         np.maximum(mine[:, 1] - b[3], b[1] - mine[:, 3]))  # fmt: skip
        assert gap.min() > 10.0


def test_building_context_is_a_distance():
    from pgcad.city.recipe import RecipeError, building_context
    from pgcad.city.recipes import default, detail

    assert building_context(default.recipe) == building_context(detail.recipe) == 10.0
    assert building_context(lambda shapes, city: None) is None

    def bad(shapes, city):  # its module's BUILDING_CONTEXT is read
        pass

    bad.__globals__["BUILDING_CONTEXT"] = -1.0
    try:
        with pytest.raises(RecipeError, match=r"BUILDING_CONTEXT -1\.0"):
            building_context(bad)
    finally:
        del bad.__globals__["BUILDING_CONTEXT"]


def test_tiled_run_1_2_4_workers_same_bytes_and_resume(tmp_path):
    serial = run(DEMO, tmp_path / "serial", tile_size=TILE, workers=0, cache_dir=tmp_path)
    assert serial.manifest is not None and serial.manifest.is_file()
    assert not serial.failed and serial.buildings > 400
    # 2 workers starting each tile as the pre-pass writes its file (a fresh cache), and
    # 1 and 4 workers on the cache the serial run left: the same bytes
    run(DEMO, tmp_path / "parallel", tile_size=TILE, workers=2, cache_dir=tmp_path / "fresh")
    assert _digests(tmp_path / "serial") == _digests(tmp_path / "parallel")
    assert len(_digests(tmp_path / "serial")) >= 4
    for n in (1, 4):
        run(DEMO, tmp_path / f"w{n}", tile_size=TILE, workers=n, cache_dir=tmp_path)
        assert _digests(tmp_path / f"w{n}") == _digests(tmp_path / "serial"), n

    # Resume: a tile lost after the run is the only one written again.
    lost = next(r for r in serial.records if r["content"])
    (tmp_path / "serial" / lost["content"]).unlink()
    seen: list[str] = []
    again = run(DEMO, tmp_path / "serial", tile_size=TILE, workers=0, resume=True,
                on_record=lambda r: seen.append(r["name"]), cache_dir=tmp_path)  # fmt: skip
    assert seen == [lost["name"]]
    assert again.skipped == len(serial.jobs) - 1
    assert _digests(tmp_path / "serial") == _digests(tmp_path / "parallel")


def test_a_killed_worker_costs_only_a_rerun(tmp_path):
    import psutil

    killed: list[int] = []

    def kill_one(record: dict) -> None:
        if killed:
            return
        me = psutil.Process()
        workers = [p for p in me.children(recursive=True) if "python" in p.name().lower()]
        # The nanny's child processes run the tasks; kill the newest one.
        victim = max(workers, key=lambda p: p.create_time())
        killed.append(victim.pid)
        os.kill(victim.pid, signal.SIGKILL)

    r = run(
        DEMO, tmp_path / "killed", tile_size=TILE, workers=2, on_record=kill_one, cache_dir=tmp_path
    )
    assert killed
    assert not r.failed
    run(DEMO, tmp_path / "ref", tile_size=TILE, workers=0, cache_dir=tmp_path)
    assert _digests(tmp_path / "killed") == _digests(tmp_path / "ref")


def test_a_broken_tile_is_reported_and_skipped(tmp_path):
    recipe = tmp_path / "fragile.py"
    recipe.write_text(
        "import numpy as np\n"
        "from pgcad import PgcadError\n"
        "from pgcad.city.recipes.default import recipe as default\n"
        "def recipe(shapes, city):\n"
        "    ids = set(np.asarray(shapes.label_values('Id'), dtype=object).tolist())\n"
        "    if 'way/8042215' in ids:\n"
        "        raise PgcadError('corrupt feature way/8042215')\n"
        "    default(shapes, city)\n"
    )
    r = run(
        DEMO, tmp_path / "out", tile_size=TILE, workers=0, recipe=str(recipe), cache_dir=tmp_path
    )
    assert r.failed, "the tile holding the corrupt feature is reported"
    assert all("corrupt feature" in f["error"] for f in r.failed)
    assert len(r.failed) < len(r.jobs)
    assert r.buildings > 0
    ok = [x for x in r.records if not x["error"] and x["content"]]
    assert ok and all((tmp_path / "out" / x["content"]).is_file() for x in ok)
    assert np.all([x["content"] is None for x in r.failed])


def test_tiled_3d_tiles_validate(tmp_path, tiles_validator):  # noqa: F811
    r = run(DEMO, tmp_path / "t", tile_size=TILE, suffix="3dtiles", workers=0, cache_dir=tmp_path)
    tileset = tmp_path / "t" / "tileset.json"
    assert tileset.is_file() and not r.failed
    import json

    doc = json.loads(tileset.read_text())
    uris = []

    def walk(node):
        if "content" in node:
            uris.append(node["content"]["uri"])
        for c in node.get("children", []):
            walk(c)

    walk(doc["root"])
    written = sorted(x["content"] for x in r.records if x["content"])
    assert sorted(uris) == written
    assert doc["root"]["transform"], "placed on the globe (ECEF)"
    report = tiles_validator(tileset)
    assert report["numErrors"] == 0, report


def test_cli_tiled_run(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "tiles"
    cmd = [sys.executable, "-m", "pgcad.cli", "city", str(DEMO), "-o", str(out),
           "--tile-size", str(TILE), "--workers", "0", "--quiet",
           "--cache-dir", str(tmp_path / "cache")]  # fmt: skip
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    assert "tiles (0 already done" in r.stdout and (out / "manifest.json").is_file()
    again = subprocess.run([*cmd, "--resume"], capture_output=True, text=True, timeout=900)
    assert again.returncode == 0, again.stderr
    assert "0 written" in again.stdout or "already done" in again.stdout
    assert (tmp_path / "cache").is_dir()
    bad = subprocess.run([*cmd[:-6], "--tile-size", "-5"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--tile-size" in bad.stderr
    assert "Traceback" not in bad.stderr
    bad = subprocess.run([*cmd, "--halo", "-1"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--halo -1: must be 0 or more metres" in bad.stderr


def test_extract_subsets_round_trip(tmp_path):
    x = read_extract(DEMO)
    rows = sorted([*np.flatnonzero(x["kind"] == 1)[:5].tolist(), 0, 7])
    sub = take_features(x, rows)
    save_extract(tmp_path / "x.npz", sub)
    y = load_extract(tmp_path / "x.npz")
    assert y["id"].tolist() == x["id"][rows].tolist()
    toff = x["tag_offsets"]
    assert y["keys"] == [k for r in rows for k in x["keys"][toff[r] : toff[r + 1]]]
    assert len(y["ring_offsets"]) == len(y["ring_feature"]) + 1 and len(y["ring_feature"])
    # the relations' rings read back as the same polygons
    from pgcad.io.osm.pbf import scan_extract
    from pgcad.io.report import ImportReport

    want = frozenset({"building", "building:part", "highway", "block"})
    a = scan_extract(y, want, ImportReport())
    b = scan_extract(x, want, ImportReport())
    keep = [i for i, f in enumerate(b.poly_ids) if f in set(a.poly_ids)]
    assert a.poly_ids == [b.poly_ids[i] for i in keep]
    assert all(g.equals(b.poly_geoms[i]) for g, i in zip(a.poly_geoms, keep, strict=True))
    (tmp_path / "bad.npz").write_bytes(b"PK\x03\x04 not a zip")
    with pytest.raises(pgcad.PgcadError, match="not a stored OSM extract"):
        load_extract(tmp_path / "bad.npz")


@settings(max_examples=150, deadline=None)
@given(
    st.integers(0, 60), st.integers(1, 25), st.sampled_from([0.0, 0.1, 1.0, 5.0]),
    st.sampled_from([0.5, 2.0, 8.0]), st.booleans(), st.integers(0, 2**32 - 1),
)  # fmt: skip
def test_tile_pairs_are_every_meeting_pair(nf, nt, fsize, tsize, grid, seed):
    """The bucket hash finds exactly the pairs of boxes that meet (touching included),
    each once, whatever the boxes' sizes and overlaps."""
    rng = np.random.default_rng(seed)

    def boxes(n: int, size: float) -> np.ndarray:
        p = rng.uniform(0, 10, (n, 2))
        if grid:
            p = np.round(p)
        s = rng.exponential(size, (n, 2)) if size else np.zeros((n, 2))
        return np.column_stack([p, p + (np.round(s) if grid else s)])

    f, t = boxes(nf, fsize), boxes(nt, tsize)
    if nf:
        f[rng.integers(0, nf)] = np.nan  # a feature with no location meets nothing
    meet = ~(
        (f[:, None, 2] < t[None, :, 0]) | (f[:, None, 0] > t[None, :, 2])
        | (f[:, None, 3] < t[None, :, 1]) | (f[:, None, 1] > t[None, :, 3])
    ) & np.isfinite(f).all(axis=1)[:, None]  # fmt: skip
    ef, et = np.nonzero(meet)
    order = np.lexsort((ef, et))
    fi, ti = tile_pairs(f, t)
    assert fi.tolist() == ef[order].tolist() and ti.tolist() == et[order].tolist()


def test_a_tile_with_no_features_stores_and_loads(tmp_path):
    x = take_features(read_extract(DEMO, coded=True), [])
    save_extract(tmp_path / "empty.npz", x)
    y = load_extract(tmp_path / "empty.npz")
    assert len(y["id"]) == 0 and y["keys"] == [] and y["tag_offsets"].tolist() == [0]


def test_coded_extracts_read_and_store_as_decoded_ones(tmp_path):
    x, c = read_extract(DEMO), read_extract(DEMO, coded=True)
    assert "keys" not in c and c["key_codes"].dtype == np.uint32
    assert len(c["strings"]) == len(set(c["strings"])) < len(x["keys"]) / 10
    assert decode_tags(c)["keys"] == x["keys"] and decode_tags(c)["values"] == x["values"]
    assert c["coords_e7"].dtype == np.int32 and "coords" not in c
    assert np.array_equal(decode_coords(c)["coords"], x["coords"], equal_nan=True)
    assert np.array_equal(feature_bounds(c), feature_bounds(x), equal_nan=True)
    rows = np.array([0, 7, len(x["id"]) - 1])
    save_extract(tmp_path / "a.npz", take_features(x, rows))
    save_extract(tmp_path / "b.npz", take_features(c, rows))
    a, b = load_extract(tmp_path / "a.npz"), load_extract(tmp_path / "b.npz")
    assert sorted(a) == sorted(b)
    assert a["keys"] == b["keys"] and a["values"] == b["values"]
    for k in sorted(set(a) - {"keys", "values"}):  # the coded file numbers its texts otherwise
        assert np.array_equal(a[k], b[k], equal_nan=True), k


def test_cache_assignment_is_the_readers_bbox_test():
    """A tile's cached rows are exactly the rows a bbox read of the file keeps (bar rows
    with no location, which a bbox read keeps only to report them)."""
    x = read_extract(DEMO)
    b = feature_bounds(x)
    located = np.isfinite(b).all(axis=1)
    lo, hi = np.nanmin(b[:, :2], axis=0), np.nanmax(b[:, 2:], axis=0)
    rng = np.random.default_rng(7)
    boxes = []
    for _ in range(12):
        p, q = rng.uniform(lo, hi), rng.uniform(lo, hi)
        boxes.append([*np.minimum(p, q), *np.maximum(p, q)])
    boxes.append(b[np.flatnonzero(located)[3]].tolist())  # a box touching one feature
    fi, ti = tile_pairs(b, np.array(boxes))
    for t, box in enumerate(boxes):
        y = read_extract(DEMO, box)
        got = x["id"][fi[ti == t]].tolist()
        kinds = x["kind"][fi[ti == t]].tolist()
        ok = np.isfinite(feature_bounds(y)).all(axis=1)
        expected = list(zip(y["kind"][ok].tolist(), y["id"][ok].tolist(), strict=True))
        assert list(zip(kinds, got, strict=True)) == expected


def test_cached_tiles_write_the_bytes_of_bbox_reads_and_are_reused(tmp_path):
    bbox = run(DEMO, tmp_path / "bbox", tile_size=TILE, workers=0, cache=False)
    assert bbox.cache is None
    cached = run(DEMO, tmp_path / "cached", tile_size=TILE, workers=0, cache_dir=tmp_path / "c")
    assert cached.cache is not None and not cached.cache["reused"]
    assert _digests(tmp_path / "bbox") == _digests(tmp_path / "cached")
    again = run(DEMO, tmp_path / "again", tile_size=TILE, workers=0, cache_dir=tmp_path / "c")
    assert again.cache is not None and again.cache["reused"]
    assert again.cache["folder"] == cached.cache["folder"]
    # another grid, another cache
    other = plan(DEMO, "unused", tile_size=TILE + 50)
    assert str(cache_folder(other, tmp_path / "c")) != cached.cache["folder"]
    # a damaged cache is written again, with the same bytes
    folder = Path(cached.cache["folder"])
    stored = (folder / CACHE_FEATURES).read_bytes()
    (folder / CACHE_FEATURES).write_bytes(stored[: len(stored) // 2])
    healed = run(DEMO, tmp_path / "healed", tile_size=TILE, workers=0, cache_dir=tmp_path / "c")
    assert healed.cache is not None and not healed.cache["reused"] and not healed.failed
    assert (folder / CACHE_FEATURES).read_bytes() == stored
    assert _digests(tmp_path / "healed") == _digests(tmp_path / "bbox")
    # a cache damaged while the tiles run costs each tile only itself, reported
    cache = build_cache(plan(DEMO, "unused", tile_size=TILE), tmp_path / "c")
    jobs = cached_jobs(plan(DEMO, tmp_path / "broken", tile_size=TILE), *cache)
    (folder / CACHE_FEATURES).write_bytes(b"damaged")
    record = run_tile(jobs[0])
    assert record["error"].startswith("FormatError: ") and "not an array file" in record["error"]
    assert record["content"] is None


def test_fsspec_outputs(tmp_path):
    """Tiles written through fsspec: memory:// in this process, and a local:// URL (the
    fsspec route, not the local folder one) from two worker processes."""
    import fsspec

    ref = run(DEMO, tmp_path / "ref", tile_size=TILE, workers=0, cache_dir=tmp_path)
    url = f"memory://pgcad-test-{os.getpid()}/run"
    mem = run(DEMO, url, tile_size=TILE, workers=0, cache_dir=tmp_path)
    assert mem.manifest == f"{url}/manifest.json"
    fs = fsspec.filesystem("memory")
    root = url[len("memory://") :]
    for r in ref.records:
        if r["content"]:
            local = (tmp_path / "ref" / r["content"]).read_bytes()
            assert fs.cat_file(f"{root}/{r['content']}") == local
    assert fs.isfile(f"{root}/manifest.json")
    # resume reads the records back through fsspec: nothing left to do
    seen: list[str] = []
    again = run(DEMO, url, tile_size=TILE, workers=0, resume=True, cache_dir=tmp_path,
                on_record=lambda r: seen.append(r["name"]))  # fmt: skip
    assert seen == [] and again.skipped == len(ref.jobs)
    # two workers writing through fsspec: the same bytes
    remote = run(DEMO, f"local://{tmp_path}/remote", tile_size=TILE, workers=2,
                 cache_dir=tmp_path, suffix="3dtiles")  # fmt: skip
    assert not remote.failed and (tmp_path / "remote" / "tileset.json").is_file()
    run(DEMO, tmp_path / "ref3", tile_size=TILE, workers=0, cache_dir=tmp_path,
        suffix="3dtiles")  # fmt: skip
    assert _digests(tmp_path / "remote") == _digests(tmp_path / "ref3")
    tileset = (tmp_path / "remote" / "tileset.json").read_bytes()
    assert tileset == (tmp_path / "ref3" / "tileset.json").read_bytes()
    with pytest.raises(ValueError, match="cannot write to"):
        run(DEMO, "nosuchprotocol://x", tile_size=TILE, workers=0, cache_dir=tmp_path)


def test_an_interrupted_cache_is_written_again(tmp_path):
    """A pre-pass stopped before its index (killed client) leaves its array file, maybe
    half written, but no index: the next run writes the cache again, with the same bytes."""
    jobs = plan(DEMO, "unused", tile_size=TILE)
    folder, index = build_cache(jobs, tmp_path)
    assert sorted(p.name for p in folder.iterdir()) == [CACHE_FEATURES, "index.json"]
    first = (folder / CACHE_FEATURES).read_bytes()
    (folder / "index.json").unlink()
    (folder / CACHE_FEATURES).write_bytes(first[:1000])
    again, index2 = build_cache(jobs, tmp_path)
    assert again == folder and not index2["reused"]
    assert (folder / CACHE_FEATURES).read_bytes() == first and index2["tiles"] == index["tiles"]
    # every tile's rows, one tile after the other, in plan order
    spans = [index2["tiles"][j.name] for j in jobs]
    assert spans[0][0] == 0 and all(a[1] == b[0] for a, b in itertools.pairwise(spans))
    ordered = cached_jobs(jobs, folder, index2)
    sizes = [j.cache_rows[1] - j.cache_rows[0] for j in ordered]
    assert sizes == sorted(sizes, reverse=True) and {j.name for j in ordered} == {
        j.name for j in jobs
    }


def test_stored_extracts_hold_each_tag_text_once(tmp_path):
    x = read_extract(DEMO)
    save_extract(tmp_path / "x.npz", x)
    with np.load(tmp_path / "x.npz") as z:
        assert "keys_utf8" not in z.files and len(z["key_codes"]) == len(x["keys"])
        n_texts = len(z["strings_len"])
    assert n_texts == len(set(x["keys"]) | set(x["values"]))
    y = load_extract(tmp_path / "x.npz")
    assert y["keys"] == x["keys"] and y["values"] == x["values"]
    # the loaded tags share one object per distinct text
    assert len({id(s) for s in y["keys"] + y["values"]}) == n_texts


def test_vector_tiles_cover_every_layer(tmp_path):
    """A GeoPackage's grid covers the extent of all its layers (the reader reads them all),
    not only the first one's: a building 3 km beyond the first layer is in a tile."""
    import pyogrio
    import shapely

    p = tmp_path / "two_layers.gpkg"
    x0, y0 = 1602900.0, 6463700.0  # Prague, EPSG:3857
    near = shapely.box(x0, y0, x0 + 20, y0 + 12)
    far = shapely.box(x0 + 3000, y0 + 40, x0 + 3018, y0 + 50)
    pyogrio.raw.write(p, shapely.to_wkb(np.array([near.buffer(30)], dtype=object)),
                      [np.array(["p"], dtype=object)], ["name"], geometry_type="Polygon",
                      crs="EPSG:3857", layer="plots", driver="GPKG")  # fmt: skip
    pyogrio.raw.write(p, shapely.to_wkb(np.array([near, far], dtype=object)),
                      [np.array([9.0, 12.0])], ["height"], geometry_type="Polygon",
                      crs="EPSG:3857", layer="buildings", driver="GPKG", append=True)  # fmt: skip
    jobs = plan(p, "unused", tile_size=1000.0)
    got: dict[str, tuple[float, int, str]] = {}
    for job in jobs:
        per = _per_building(tile_shapes(job))
        assert not set(per) & set(got)
        got.update(per)
    single = generate(pgcad.io.read(p, crs=jobs[0].crs, origin=list(jobs[0].origin))).shapes
    expected = _per_building(single)
    assert len(expected) == 2 and got == expected


def test_clipped_pieces_continue_their_parents_texture_coordinates():
    from pgcad import Projection, TextureMapping
    from pgcad.build import faces_from_rings
    from pgcad.scale.clip import clip_faces

    with pgcad.Model():
        # a road slab, a holed one, a tilted one, and one whose UVs are not affine
        rings = [
            [[0, 0, 0], [10, 0, 0], [10, 2, 0], [0, 2, 0]],
            [[0, 5, 0], [10, 5, 0], [10, 9, 0], [0, 9, 0]],
            [[2, 6, 0], [3, 6, 0], [3, 8, 0], [2, 8, 0]],
            [[0, 12, 0], [10, 12, 1], [10, 14, 1], [0, 14, 0]],
            [[0, 20, 0], [10, 20, 0], [10, 22, 0], [5, 23, 0], [0, 22, 0]],
        ]
        pts = [p for r in rings for p in r]
        faces = faces_from_rings(pts, [len(r) for r in rings], [1, 2, 1, 1])
        textured = TextureMapping("UV", faces).set_value(Projection("planar", tile_size=3.0))
        textured.apply()
        odd = faces[3]
        bent = odd.uvs.copy()
        bent[3] += [0.7, -0.2]  # no longer an affine function of the plane
        from pgcad.uvs import set_face_uvs

        set_face_uvs(odd.model, np.array([odd.index]), bent)
        pieces = clip_faces(faces, (4.0, -1.0, 20.0, 30.0), "t")
        assert len(pieces) == 4 and set(pieces.label_values("ClippedTo").tolist()) == {"t"}
        for piece, parent in zip(pieces, faces[[0, 1, 2, 3]], strict=True):
            # the parent's UVs as a least-squares affine function of its corners (x, y)
            corners = np.array([tuple(v.position) for w in parent.wires for v in w.vertices])
            a = np.c_[corners[:, :2], np.ones(len(corners))]
            coef = np.linalg.lstsq(a, parent.uvs, rcond=None)[0]
            at = np.array([tuple(v.position) for w in piece.wires for v in w.vertices])
            want = np.c_[at[:, :2], np.ones(len(at))] @ coef
            assert np.allclose(piece.uvs, want, atol=1e-9)


def _huge_pages() -> bool:
    """Whether numpy asks for huge pages in this process (run on workers)."""
    core = getattr(np, "_core", None) or np.core
    return bool(core.multiarray._get_madvise_hugepage())


def test_workers_are_set_up_for_tiles():
    """The client of a tiled run registers the worker plugin: numpy no longer asks for
    huge pages in its workers (glibc keeping freed memory is not observable), also in a
    worker started after the registration."""
    from pgcad.scale.cluster import _client_soon

    with _client_soon(1, None) as client_of:
        client = client_of()
        assert list(client.run(_huge_pages).values()) == [False]
        client.cluster.scale(2)
        client.wait_for_workers(2)
        assert list(client.run(_huge_pages).values()) == [False, False]


def test_a_run_on_an_existing_cluster(tmp_path):
    """``scheduler=`` (``--scheduler`` / ``$PGCAD_SCHEDULER``) runs the same tasks on a
    cluster started apart, its workers set up by the run's plugin: the serial bytes."""
    from distributed import Client, LocalCluster

    serial = run(DEMO, tmp_path / "serial", tile_size=TILE, workers=0, cache_dir=tmp_path)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster:  # fmt: skip
        r = run(DEMO, tmp_path / "remote", tile_size=TILE, scheduler=cluster.scheduler_address,
                cache_dir=tmp_path)  # fmt: skip
        with Client(cluster) as client:
            assert list(client.run(_huge_pages).values()) == [False, False]
    assert not r.failed and r.buildings == serial.buildings
    assert _digests(tmp_path / "remote") == _digests(tmp_path / "serial")


def test_the_cache_stores_the_rows_tile_by_tile(tmp_path):
    """Each tile's rows lie in its own run of the stored extract or in earlier tiles'
    runs (the halo it shares with them), whatever the order of the ids in the file, and
    are listed in the file's order."""
    from pgcad.io.arrayfile import map_arrays

    jobs = plan(DEMO, "unused", tile_size=TILE)
    folder, index = build_cache(jobs, tmp_path)
    x = read_extract(DEMO, coded=True)
    with map_arrays(folder / CACHE_FEATURES) as m:
        stored = list(zip(m["kind"].tolist(), m["id"].tolist(), strict=True))
        rows = np.asarray(m["tile_rows"])
        in_file = list(zip(x["kind"].tolist(), x["id"].tolist(), strict=True))
        assert sorted(stored) == sorted(in_file)
        file_pos = {f: k for k, f in enumerate(in_file)}
        end = 0
        for job in jobs:  # plan order: each tile's own rows follow the earlier tiles'
            a, b = index["tiles"][job.name]
            at = rows[a:b]
            if len(at):
                assert at.max() < end + (b - a)
                end = max(end, int(at.max()) + 1)
            # in the file's order: the rows' positions in the file ascend
            order = [file_pos[stored[k]] for k in at.tolist()]
            assert order == sorted(order)
