"""The LoD3 city recipe (pgcad.city.recipes.detail) on the embedded Helsinki demo."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely

import pgcad
import pgcad.data
from pgcad import ShapeType
from pgcad.build import faces_from_polygons
from pgcad.city import City, run
from pgcad.city.generate import DEMO_CENTRE, square_bbox
from pgcad.city.recipes import detail
from pgcad.city.recipes.detail import DOOR_DEPTH, WINDOW_DEPTH, tag_colour
from pgcad.geometry import shell_defect

T = ShapeType


def _cjval() -> str | None:
    exe = shutil.which("cjval")
    if exe is None:
        cand = Path(os.environ.get("CARGO_HOME", Path.home() / ".cargo")) / "bin" / "cjval"
        exe = str(cand) if cand.exists() else None
    return exe


CJVAL = _cjval()


@pytest.fixture(scope="module", params=[1, 5], ids=["1ha", "5ha"])
def demo(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("lod3") / f"h{request.param}.city.json"
    bbox = square_bbox(DEMO_CENTRE, request.param)
    city, _result = run(pgcad.data.demo_path(), out, recipe=detail.recipe, bbox=bbox)
    return city, out, bbox


def _buildings(city: City) -> pgcad.ShapeList:
    return city.groups["buildings"].of_type(T.SHELL).where(pgcad.F.label("BuildingId").exists())


def test_every_building_is_closed(demo):
    city, _, _ = demo
    shells = _buildings(city)
    assert len(shells) >= 2
    assert all(s.is_closed for s in shells)
    # the Facade marks its shells closed by construction: check every edge independently
    defects = {int(s.index): shell_defect(s.model, s.index) for s in shells}
    assert all(d is None for d in defects.values()), defects


def _recessed(shell: pgcad.Shape) -> float:
    """Volume of the recesses of a shell: each window / door back face times its depth."""
    faces = shell.faces
    sem = np.asarray(faces.label_values("SemanticType"), dtype=object)
    hit = (sem == "Window") | (sem == "Door")
    depth = np.where(sem[hit] == "Door", DOOR_DEPTH, WINDOW_DEPTH)
    return float((faces[np.flatnonzero(hit)].areas * depth).sum())


def test_volume_is_mass_minus_recesses(demo, tmp_path):
    """Against the LoD2 run of the same box: per building, the LoD3 volume is the LoD2
    (mass) volume minus the recesses."""
    city, _, bbox = demo
    lod2, _r = run(pgcad.data.demo_path(), tmp_path / "lod2.city.json", bbox=bbox)
    mass = {}
    b2 = _buildings(lod2)
    for s, bid in zip(b2, b2.label_values("BuildingId").tolist(), strict=True):
        if s.is_closed:
            mass[str(bid)] = s.volume
    checked = recessed = 0
    b3 = _buildings(city)
    for s, bid in zip(b3, b3.label_values("BuildingId").tolist(), strict=True):
        if bid not in mass:
            continue
        lost = _recessed(s)
        assert s.volume == pytest.approx(mass[bid] - lost, rel=1e-6, abs=1e-6), bid
        checked += 1
        recessed += lost > 0
    assert checked >= 0.8 * len(mass) and recessed > 0


def test_windows_only_on_exposed_walls_doors_on_front(demo):
    city, _, _ = demo
    n_win = n_door = 0
    for s in _buildings(city):
        faces = s.faces
        sem = np.asarray(faces.label_values("SemanticType"), dtype=object)
        wall = np.asarray(faces.label_values("Wall"), dtype=object)
        opening = (sem == "Window") | (sem == "Door")
        assert not np.any(opening & (wall == "Shared"))
        doors = np.flatnonzero(sem == "Door")
        # a door's back and its wall piece: at most one door per building, on a front
        assert len(doors) <= 1
        if len(doors):
            assert faces[doors].label_values("Street")[0] == "Front"
        n_win += int(opening.sum()) - len(doors)
        n_door += len(doors)
    assert n_win >= 10 and n_door >= 1


def test_shared_walls_are_blank(demo, request):
    city, _, _ = demo
    faces = _buildings(city).unfold(T.FACE)
    wall = np.asarray(faces.label_values("Wall"), dtype=object)
    if "1ha" in request.node.name and not (wall == "Shared").any():
        pytest.skip("the two buildings of the 1 ha box share no wall")
    assert (wall == "Shared").any()
    shared = faces[np.flatnonzero(wall == "Shared")]
    ops = np.asarray(shared.label_values("Operation"), dtype=object)
    assert not np.isin(ops, ["Floors", "Tiles", "Panes", "Recess"]).any()


def test_cityjson_lod3_semantics_and_cjval(demo):
    _, out, _ = demo
    d = json.loads(out.read_text())
    types = set()
    for o in d["CityObjects"].values():
        for g in o.get("geometry", []):
            for sfc in g.get("semantics", {}).get("surfaces", []):
                types.add(sfc["type"])
    assert {"WallSurface", "RoofSurface", "GroundSurface", "Window", "Door"} <= types
    # the window frames are installations of their building, not buildings of their own
    objs = d["CityObjects"]
    frames = [o for o in objs.values() if o.get("attributes", {}).get("Asset") == "WindowFrame"]
    assert frames and all(o["type"] == "BuildingInstallation" for o in frames)
    for o in frames:
        parent = objs[o["parents"][0]]
        assert parent["type"] == "Building" and any(o is objs[c] for c in parent["children"])
        assert [g["lod"] for g in o["geometry"]] == ["3"]
    if CJVAL is None:
        pytest.skip("cjval not installed (cargo install cjval --features build-binary)")
    verdict = subprocess.run([CJVAL, "-s", str(out)], capture_output=True, text=True,
                             timeout=300)  # fmt: skip
    text = (verdict.stdout + verdict.stderr).strip()
    assert "is valid" in text and "invalid" not in text, text


def test_colours_and_materials_applied():
    with pgcad.Model() as m:
        fp = faces_from_polygons(
            [shapely.box(0, 0, 12, 9), shapely.box(30, 0, 40, 8)],
            labels=[
                {"Kind": "Building", "Id": "way/1", "building": "yes", "building:levels": "3",
                 "building:colour": "#c04020", "roof:colour": "darkgreen", "shop": "bakery",
                 "roof:shape": "gabled", "building:material": "brick"},
                {"Kind": "Building", "Id": "way/2", "building": "yes",
                 "building:colour": "rgb(10, 200, 30)", "roof:material": "metal"},
            ],
        )  # fmt: skip
        city = City(m)
        detail.recipe(fp, city)
        b = _buildings(city)
        assert all(s.is_closed for s in b)
        colours = {}
        for s, bid in zip(b, b.label_values("BuildingId").tolist(), strict=True):
            faces = s.faces
            walls = faces[np.flatnonzero(np.asarray(faces.label_values("Location"),
                                                    dtype=object) == "Side")]  # fmt: skip
            colours[bid] = {mat.base_color[:3] for mat in walls.materials if mat is not None}
        assert (0.753, 0.251, 0.125) in {tuple(round(c, 3) for c in x) for x in colours["way/1"]}
        assert (0.039, 0.784, 0.118) in {tuple(round(c, 3) for c in x) for x in colours["way/2"]}


def test_tag_colour_forms():
    c = tag_colour(["red", "#0f0", "#0000ff", "rgb(255, 0, 0)", "Dark Green", "nope", None])
    assert c[:4, :3].tolist() == [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 0]]
    assert not np.isnan(c[4]).any() and np.isnan(c[5:]).all()


def test_cli_lod3_flag(tmp_path):
    out = tmp_path / "x.glb"
    lo, la, hi, ha = square_bbox(DEMO_CENTRE, 1)
    cmd = [sys.executable, "-m", "pgcad.cli", "city", str(pgcad.data.demo_path()), "-o",
           str(out), "--lod", "3", "--quiet", "--bbox", *map(str, (lo, la, hi, ha))]  # fmt: skip
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 0
    bad = subprocess.run([*cmd, "--recipe", "x.py"], capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "--lod" in bad.stderr
