"""Tiled LoD3 runs: every building as detailed as in a single-model LoD3 run."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

import pgcad.data
import pgcad.io
from pgcad import ShapeType
from pgcad.city import generate
from pgcad.city.recipes import detail
from pgcad.scale import plan, tile_shapes
from pgcad.scale.cache import build_cache, cached_jobs

DEMO = pgcad.data.demo_path()
TILE = 600.0


def _per_building(shapes: pgcad.ShapeList) -> dict[str, tuple[float, int, int, int]]:
    """Per building: volume of its closed shells (recesses taken out), windows, doors,
    coincident faces."""
    out: dict[str, list[float]] = {}
    shells = shapes.of_type(ShapeType.SHELL)
    bids = shells.label_values("BuildingId").tolist()
    for b, v in zip(bids, shells.volumes.tolist(), strict=True):
        if b is not None:  # (window frames are open shells: no volume)
            out.setdefault(b, [0.0, 0, 0, 0])[0] += v if np.isfinite(v) else 0.0
    faces = shells.unfold(ShapeType.FACE)
    sem = faces.label_values("SemanticType").tolist()
    wall = faces.label_values("Wall").tolist()
    for b, s, w in zip(faces.label_values("BuildingId").tolist(), sem, wall, strict=True):
        if b in out:
            e = out[b]
            e[1] += s == "Window"
            e[2] += s == "Door"
            e[3] += w == "Coincident"
    return {b: (round(v, 4), int(w), int(d), int(c)) for b, (v, w, d, c) in out.items()}


def test_lod3_tiles_equal_a_single_lod3_run(tmp_path):
    jobs = plan(DEMO, "unused", tile_size=TILE, recipe=detail.__file__)
    assert len(jobs) >= 4
    jobs = cached_jobs(jobs, *build_cache(jobs, tmp_path))
    single = pgcad.io.read(DEMO, crs=jobs[0].crs, origin=list(jobs[0].origin))
    expected = _per_building(generate(single, detail.recipe).shapes)
    got: dict[str, tuple[float, int, int, int]] = {}
    for job in jobs:
        per = _per_building(tile_shapes(job))
        assert not set(per) & set(got), "a building was written by two tiles"
        got.update(per)
    assert len(expected) > 400
    assert sum(w for _v, w, _d, _c in expected.values()) > 10_000  # detailed
    assert sum(c for *_r, c in expected.values()) > 0  # buildings drawn inside others
    # the same windows, doors, coincident pieces and volumes, building by building
    diff = {b: (got.get(b), e) for b, e in expected.items() if got.get(b) != e}
    assert not diff, list(diff.items())[:5]


def _tiled_cli(tmp_path, out: str, *extra: str) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "pgcad.cli", "city", str(DEMO), "-o", str(tmp_path / out),
           "--tile-size", "1500", "--workers", "0", "--quiet",
           "--cache-dir", str(tmp_path / "cache"), *extra]  # fmt: skip
    return subprocess.run(cmd, capture_output=True, text=True, timeout=900)


def _faces(folder) -> int:
    return sum(t["faces"] for t in json.loads((folder / "manifest.json").read_text())["tiles"])


def test_cli_tiled_lod3(tmp_path):
    lod3 = _tiled_cli(tmp_path, "lod3", "--lod", "3")
    assert lod3.returncode == 0, lod3.stderr
    lod2 = _tiled_cli(tmp_path, "lod2", "--lod", "2")
    assert lod2.returncode == 0, lod2.stderr
    # floors, window tiles, recesses and frames: many times the massing's faces
    assert _faces(tmp_path / "lod3") > 20 * _faces(tmp_path / "lod2")
    default = _tiled_cli(tmp_path, "default")  # LoD3 is the command's default
    assert default.returncode == 0, default.stderr
    assert _faces(tmp_path / "default") == _faces(tmp_path / "lod3")
    both = _tiled_cli(tmp_path, "x", "--lod", "3", "--recipe", str(tmp_path / "x.py"))
    assert both.returncode == 2 and "give --lod or --recipe" in both.stderr
