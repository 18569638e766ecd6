"""Tiled runs: the tiles partition the city, equal a single-model run, and survive faults."""

from __future__ import annotations

import hashlib
import os
import signal
from pathlib import Path

import numpy as np
import pytest
from tests.io.test_tiles3d import tiles_validator  # noqa: F401  (the validator fixture)

import pgcad.data
import pgcad.io
from pgcad import ShapeType
from pgcad.city import generate
from pgcad.scale import TileGrid, plan, run, tile_shapes

DEMO = pgcad.data.demo_path()
TILE = 450.0


def _per_building(shapes: pgcad.ShapeList) -> dict[str, tuple[float, int, str]]:
    """Per building: total shell volume, faces facing a street, roof kinds."""
    shells = shapes.of_type(ShapeType.SHELL)
    out: dict[str, list] = {}
    for b, v, r in zip(
        shells.label_values("BuildingId").tolist(),
        shells.volumes.tolist(),
        shells.label_values("RoofShape").tolist(),
        strict=True,
    ):
        if b is not None:
            e = out.setdefault(b, [0.0, 0, set()])
            e[0] += v
            e[2].add(str(r))
    faces = shapes.unfold(ShapeType.FACE)
    for b, s in zip(
        faces.label_values("BuildingId").tolist(),
        faces.label_values("Street").tolist(),
        strict=True,
    ):
        if b in out and s == "Front":
            out[b][1] += 1
    return {b: (round(v, 6), n, ",".join(sorted(r))) for b, (v, n, r) in out.items()}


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


def test_tiles_equal_a_single_model_run():
    jobs = plan(DEMO, "unused", tile_size=TILE)
    assert len(jobs) >= 9
    single = pgcad.io.read(DEMO, crs=jobs[0].crs, origin=list(jobs[0].origin))
    expected = _per_building(generate(single).shapes)
    got: dict[str, tuple[float, int, str]] = {}
    for job in jobs:
        per = _per_building(tile_shapes(job))
        assert not set(per) & set(got), "a building was written by two tiles"
        got.update(per)
    assert len(expected) > 400
    # Same buildings, same volumes (roofs included), same street fronts, same roof kinds:
    # every building saw its whole context through the halo.
    assert got == expected


def test_tiled_run_two_workers_same_bytes_and_resume(tmp_path):
    serial = run(DEMO, tmp_path / "serial", tile_size=TILE, workers=0)
    assert serial.manifest is not None and serial.manifest.is_file()
    assert not serial.failed and serial.buildings > 400
    run(DEMO, tmp_path / "parallel", tile_size=TILE, workers=2)
    assert _digests(tmp_path / "serial") == _digests(tmp_path / "parallel")
    assert len(_digests(tmp_path / "serial")) >= 4

    # Resume: a tile lost after the run is the only one written again.
    lost = next(r for r in serial.records if r["content"])
    (tmp_path / "serial" / lost["content"]).unlink()
    seen: list[str] = []
    again = run(DEMO, tmp_path / "serial", tile_size=TILE, workers=0, resume=True,
                on_record=lambda r: seen.append(r["name"]))  # fmt: skip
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

    r = run(DEMO, tmp_path / "killed", tile_size=TILE, workers=2, on_record=kill_one)
    assert killed
    assert not r.failed
    run(DEMO, tmp_path / "ref", tile_size=TILE, workers=0)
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
    r = run(DEMO, tmp_path / "out", tile_size=TILE, workers=0, recipe=str(recipe))
    assert r.failed, "the tile holding the corrupt feature is reported"
    assert all("corrupt feature" in f["error"] for f in r.failed)
    assert len(r.failed) < len(r.jobs)
    assert r.buildings > 0
    ok = [x for x in r.records if not x["error"] and x["content"]]
    assert ok and all((tmp_path / "out" / x["content"]).is_file() for x in ok)
    assert np.all([x["content"] is None for x in r.failed])


def test_tiled_3d_tiles_validate(tmp_path, tiles_validator):  # noqa: F811
    r = run(DEMO, tmp_path / "t", tile_size=TILE, suffix="3dtiles", workers=0)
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
           "--tile-size", str(TILE), "--workers", "0", "--quiet"]  # fmt: skip
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    assert "tiles (0 already done" in r.stdout and (out / "manifest.json").is_file()
    again = subprocess.run([*cmd, "--resume"], capture_output=True, text=True, timeout=900)
    assert again.returncode == 0, again.stderr
    assert "0 written" in again.stdout or "already done" in again.stdout
    bad = subprocess.run([*cmd[:-4], "--tile-size", "-5"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--tile-size" in bad.stderr
    assert "Traceback" not in bad.stderr
