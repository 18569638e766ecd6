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
from pgcad.city.recipes.detail import (
    COINCIDENT_DEPTH,
    COINCIDENT_FRAME,
    DOOR_DEPTH,
    WINDOW_DEPTH,
    tag_colour,
)
from pgcad.geometry import face_corners, shell_defect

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
    """Volume of the recesses of a shell: each window / door back face times its depth,
    and each pushed-back coincident piece times ``COINCIDENT_DEPTH``."""
    faces = shell.faces
    sem = np.asarray(faces.label_values("SemanticType"), dtype=object)
    hit = (sem == "Window") | (sem == "Door")
    depth = np.where(sem[hit] == "Door", DOOR_DEPTH, WINDOW_DEPTH)
    # and the coincident pieces pushed back (behind the wall that shows there)
    loc = np.asarray(faces.label_values("Location"), dtype=object)
    wall = np.asarray(faces.label_values("Wall"), dtype=object)
    back = np.flatnonzero((loc == "Back") & (wall == "Coincident"))
    pushed = float(faces[back].areas.sum()) * COINCIDENT_DEPTH
    return float((faces[np.flatnonzero(hit)].areas * depth).sum()) + pushed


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
            # on the ground: not on a part lifted onto another, nor above a neighbour
            z = s.model.pos.view()[:, 2]
            door_f = faces.indices[doors]
            low = [z[face_corners(s.model, f)[0]].min() for f in (door_f, faces.indices)]
            assert low[0] == pytest.approx(low[1], abs=1e-6)
            assert not faces[doors].label_values("MinHeight")[0] > 0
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


def _plane_boxes(faces: pgcad.ShapeList):
    """Normals, plane offsets ``n . p``, and lower / upper extents along the wall
    (``t = -n_y x + n_x y``) and up (z) of vertical faces."""
    m = faces.model
    n = m.f_normal.view()[faces.indices]
    verts, ring_len, ring_face, _rn = face_corners(m, faces.indices)
    own = np.repeat(ring_face, ring_len)
    P = m.pos.view()[verts]
    x = np.stack([-n[:, 1], n[:, 0]], 1)
    x /= np.linalg.norm(x, axis=1)[:, None]
    t = np.einsum("ij,ij->i", P[:, :2], x[own])
    lo = np.full((len(faces), 2), np.inf)
    hi = np.full((len(faces), 2), -np.inf)
    for j, v in enumerate((t, P[:, 2])):
        np.minimum.at(lo[:, j], own, v)
        np.maximum.at(hi[:, j], own, v)
    d = np.einsum("ij,ij->i", n, m.f_centroid.view()[faces.indices])
    return n, d, lo, hi


def doubled_openings(backs: pgcad.ShapeList, plane_tol: float = 0.02, min_area: float = 1e-3):
    """Pairs of window / door backs of different buildings lying on one plane (within
    ``plane_tol``), facing the same way and overlapping by more than ``min_area`` m^2:
    openings drawn twice, one building's recessed into the other's. Every pair of
    backs is compared (no rounding of planes into bins, whose edges would split a plane)."""
    n, d, lo, hi = _plane_boxes(backs)
    bid = np.asarray(backs.label_values("BuildingId"), dtype=object).astype(str)
    # candidates: same facing (normals within ~2.5 degrees), then planes and extents
    a, b = np.triu_indices(len(backs), 1) if len(backs) < 3000 else _near_pairs(n, d, plane_tol)
    ok = (bid[a] != bid[b]) & (np.einsum("ij,ij->i", n[a], n[b]) > 0.999)
    ok &= np.abs(d[a] - d[b]) <= plane_tol
    a, b = a[ok], b[ok]
    over = np.clip(np.minimum(hi[a], hi[b]) - np.maximum(lo[a], lo[b]), 0, None)
    hit = over.prod(axis=1) > min_area
    return a[hit], b[hit]


def _near_pairs(n, d, tol):
    """Pairs (i < j) whose (normal, plane offset) points lie within a small box: a tree
    over the 3-vector (nx, ny, d), so large sets need no n^2 comparison."""
    pts = shapely.points(n[:, 0] * 100, n[:, 1] * 100)
    key = shapely.buffer(pts, 5.0)  # normals within ~2.9 degrees (100 x 0.05 rad)
    a, b = shapely.STRtree(key).query(pts)
    keep = (a < b) & (np.abs(d[a] - d[b]) <= tol)
    return a[keep], b[keep]


def _backs(city: City) -> pgcad.ShapeList:
    faces = _buildings(city).unfold(T.FACE)
    sem = np.asarray(faces.label_values("SemanticType"), dtype=object)
    return faces[np.flatnonzero((sem == "Window") | (sem == "Door"))]


def _nested_city(boxes, heights, ids, road=None):
    labels = [{"Kind": "Building", "Id": i, "building": "yes", "height": str(h)}
              for i, h in zip(ids, heights, strict=True)]  # fmt: skip
    polys = list(boxes)
    if road is not None:
        polys.append(road)
        labels.append({"Kind": "Road", "Id": "way/9", "highway": "residential"})
    fp = faces_from_polygons(polys, labels=labels)
    city = City(fp.model)
    detail.recipe(fp, city)
    return city


def _check_nested(city, mass, shows, hidden_plane):
    """Closed shells, each the mass volume minus its recesses; no opening drawn twice;
    the building ``shows`` has openings on the common plane, the other none there."""
    b = _buildings(city)
    assert len(b) == len(mass)
    for s, bid in zip(b, b.label_values("BuildingId").tolist(), strict=True):
        assert s.is_closed and shell_defect(s.model, s.index) is None, bid
        assert s.volume == pytest.approx(mass[bid] - _recessed(s), rel=1e-9), bid
    backs = _backs(city)
    a, _b = doubled_openings(backs)
    assert len(a) == 0
    normal, offset, lo_t, hi_t = hidden_plane
    n, d, lo, hi = _plane_boxes(backs)
    on = (np.abs(n - normal).max(axis=1) < 1e-9) & (np.abs(d - offset) < 0.5)
    on &= (lo[:, 0] >= lo_t - 1e-6) & (hi[:, 0] <= hi_t + 1e-6)
    owner = np.asarray(backs.label_values("BuildingId"), dtype=object)[on]
    assert len(owner) > 0 and set(owner.tolist()) == {shows}


def test_lod3_building_inside_another_windows_once():
    """A 15 m building drawn in the corner of a 10 m one, touching its outline: on the
    two common planes only the taller one has windows."""
    outer, inner = shapely.box(0, 0, 20, 12), shapely.box(0, 0, 6, 5)
    with pgcad.Model():
        city = _nested_city([outer, inner], [10, 15], ["way/1", "way/2"])
        mass = {"way/1": 20 * 12 * 10.0, "way/2": 6 * 5 * 15.0}
        # x = 0, facing -x, along the wall t = -n_y x + n_x y = -y: the inner's y 0..5
        _check_nested(city, mass, "way/2", ((-1.0, 0.0, 0.0), 0.0, -5.0, 0.0))
        faces = _buildings(city).unfold(T.FACE)
        wall = np.asarray(faces.label_values("Wall"), dtype=object)
        hidden = faces[np.flatnonzero(wall == "Coincident")]
        assert set(hidden.label_values("BuildingId").tolist()) == {"way/1"}
        # the outer's pieces behind the inner's walls (5 x 10 and 6 x 10 m) are pushed
        # back behind the inner's window recesses, inside a frame (sides: depth + frame)
        loc = np.asarray(hidden.label_values("Location"), dtype=object)
        back = hidden[np.flatnonzero(loc == "Back")]
        side, frame = COINCIDENT_DEPTH + COINCIDENT_FRAME, COINCIDENT_FRAME
        assert sorted(back.areas.tolist()) == pytest.approx(
            [(w - 2 * side) * (10 - 2 * frame) for w in (5.0, 6.0)]
        )
        d = np.abs(np.einsum("ij,ij->i", back.normals, back.centroids))
        assert d.tolist() == pytest.approx([COINCIDENT_DEPTH] * 2)
        assert COINCIDENT_DEPTH > DOOR_DEPTH + detail.SHARED_TOLERANCE
        border = hidden[np.flatnonzero(loc == "Frame")]
        assert border.areas.sum() == pytest.approx(110.0 - back.areas.sum())


def test_lod3_tower_on_a_podium_edge():
    """A 30 m tower on the street edge of a 5 m podium: the tower's front keeps its
    windows from the ground up (and the building's door); the podium's front is blank
    behind the tower and has windows beside it."""
    podium, tower = shapely.box(0, 0, 30, 20), shapely.box(10, 0, 20, 8)
    road = shapely.box(-20, -14, 50, -6)
    with pgcad.Model():
        city = _nested_city([podium, tower], [5, 30], ["way/1", "way/2"], road=road)
        mass = {"way/1": 30 * 20 * 5.0, "way/2": 10 * 8 * 30.0}
        # y = 0 facing -y: t = -n_y x + n_x y = x, the tower's front at x 10..20
        _check_nested(city, mass, "way/2", ((0.0, -1.0, 0.0), 0.0, 10.0, 20.0))
        backs = _backs(city)
        n, _d, lo, _hi = _plane_boxes(backs)
        bid = np.asarray(backs.label_values("BuildingId"), dtype=object)
        front = np.abs(n[:, 1] + 1) < 1e-9
        tower = front & (bid == "way/2")
        assert (lo[tower, 1] < 5.0).any() and (lo[tower, 1] > 5.0).any()  # below and above
        assert ((bid == "way/1") & front).any()  # the podium's front beside the tower
        sem = np.asarray(backs.label_values("SemanticType"), dtype=object)
        doors = {str(b): int(((sem == "Door") & (bid == b)).sum()) for b in ("way/1", "way/2")}
        assert doors["way/1"] <= 1 and doors["way/2"] <= 1 and sum(doors.values()) >= 1


def test_demo_no_openings_drawn_twice():
    """The 10 ha square of the demo has buildings drawn inside others (12 noted by the
    reader) whose walls lie on one plane: no window or door of one building lies on
    another's (before the coincident walls were told apart: 481 such pairs)."""
    bbox = square_bbox(DEMO_CENTRE, 10)
    city, _result = run(pgcad.data.demo_path(), None, recipe=detail.recipe, bbox=bbox)
    faces = _buildings(city).unfold(T.FACE)
    wall = np.asarray(faces.label_values("Wall"), dtype=object)
    hidden = faces[np.flatnonzero(wall == "Coincident")]
    assert len(hidden) >= 10
    pairs = set(zip(hidden.label_values("BuildingId").tolist(),
                    hidden.label_values("Neighbor").tolist(), strict=True))  # fmt: skip
    assert {tuple(sorted(p)) for p in pairs} >= {("relation/9630", "way/675858716")}
    backs = _backs(city)
    assert len(backs) > 1000
    a, b = doubled_openings(backs)
    ids = np.asarray(backs.label_values("BuildingId"), dtype=object).astype(str)
    assert len(a) == 0, sorted(set(zip(ids[a].tolist(), ids[b].tolist(), strict=True)))


def test_lod3_no_door_on_a_lifted_part():
    """A part standing on another (``min_height``) has no ground floor: its front gets
    windows but no door (the door of the part below it is on the ground)."""
    low, high = shapely.box(0, 0, 12, 10), shapely.box(0, 0, 12, 10)
    road = shapely.box(-20, -14, 40, -6)
    labels = [{"Kind": "BuildingPart", "Id": "way/1", "building:part": "yes", "height": "6"},
              {"Kind": "BuildingPart", "Id": "way/2", "building:part": "yes", "height": "20",
               "min_height": "6"},
              {"Kind": "Road", "Id": "way/9", "highway": "residential"}]  # fmt: skip
    with pgcad.Model():
        fp = faces_from_polygons([low, high, road], labels=labels)
        city = City(fp.model)
        detail.recipe(fp, city)
        backs = _backs(city)
        sem = np.asarray(backs.label_values("SemanticType"), dtype=object)
        bid = np.asarray(backs.label_values("BuildingId"), dtype=object)
        assert ((sem == "Window") & (bid == "way/2")).sum() > 10
        assert ((sem == "Door") & (bid == "way/1")).sum() == 1
        assert ((sem == "Door") & (bid == "way/2")).sum() == 0
