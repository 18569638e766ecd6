"""The city generator end to end on the embedded Helsinki extract."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import shapely

import pgcad
import pgcad.data
from pgcad import ShapeType
from pgcad.build import faces_from_polygons
from pgcad.city import RecipeError, generate, run, table


@pytest.fixture(scope="module")
def helsinki(tmp_path_factory):
    out = tmp_path_factory.mktemp("city") / "helsinki.glb"
    city, result = run(pgcad.data.demo_path(), out)
    return city, result, out


def test_demo_city_is_complete(helsinki):
    city, result, out = helsinki
    buildings = city.groups["buildings"]
    assert len(buildings) > 450  # outlines without parts + parts
    assert buildings.of_type(ShapeType.SHELL) == buildings
    assert np.all(pgcad.geometry.shells_closed(buildings.model, buildings.indices))
    assert (buildings.volumes > 0).all()
    ids = buildings.label_values("BuildingId")
    assert all(isinstance(i, str) and i.startswith(("way/", "relation/")) for i in ids)
    walls = buildings.unfold(ShapeType.FACE).labeled(Location="Side")
    assert all(m is not None for m in walls[:50].materials)
    assert walls[0].uvs is not None
    assert len(city.groups["roads"]) > 1000 and len(city.groups["blocks"]) > 10
    streets = walls.label_values("Street")
    assert {"Front", "Side", "Back"} <= set(streets.tolist())
    front = walls.labeled(Street="Front")
    assert (front.label_values("StreetDistance") <= 60).all()
    assert out.exists() and out.stat().st_size > 100_000
    assert result.buildings == len(buildings) and result.faces > 5000
    assert "loading (ms)" in table([("helsinki", result)])


def test_tagged_heights_are_used(helsinki):
    city, _, _ = helsinki
    b = city.groups["buildings"]
    tagged = b.where(pgcad.F.label("height").exists())
    heights = np.array(
        [
            float(str(h).split()[0].replace(",", "."))
            for h in tagged.label_values("height")
            if str(h).replace(".", "", 1).split()[0].isdigit()
        ]
    )
    assert len(heights) > 10
    tops = b.unfold(ShapeType.FACE).labeled(Operation="Walls", Location="Top")
    assert tops.centroids[:, 2].max() <= max(heights.max(), 200) + 1e-6


def test_custom_recipe_file(tmp_path, model):
    recipe = tmp_path / "tall.py"
    recipe.write_text(
        "import pgcad\n"
        "def recipe(shapes, city):\n"
        "    out = pgcad.FaceExtrusion('Tall', shapes).set_value(50.0).apply()\n"
        "    city.add('buildings', out.of_type(pgcad.ShapeType.SHELL))\n"
    )
    fp = faces_from_polygons([shapely.box(0, 0, 10, 10), shapely.box(20, 0, 25, 5)])
    city = generate(fp, recipe)
    assert city.groups["buildings"].volumes.tolist() == pytest.approx([5000.0, 1250.0])
    with pytest.raises(RecipeError, match=r"bad.py' defines no function recipe"):
        generate(fp, _write(tmp_path / "bad.py", "x = 1\n"))
    with pytest.raises(RecipeError, match=r"syntax.py' line 2: "):
        generate(fp, _write(tmp_path / "syntax.py", "x = 1\ndef recipe(:\n"))
    with pytest.raises(RecipeError, match=r"raises.py' line 2 failed to load: ZeroDivisionError"):
        generate(fp, _write(tmp_path / "raises.py", "x = 1\ny = 1 / 0\n"))
    with pytest.raises(RecipeError, match="does not exist"):
        generate(fp, tmp_path / "missing.py")


def _write(p, text):
    p.write_text(text)
    return p


def test_cli_demo(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pgcad.cli",
            "city",
            "--demo",
            "--no-png",
            "--quiet",
            "-o",
            str(tmp_path / "demo.glb"),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    assert "generation (ms)" in r.stdout and (tmp_path / "demo.glb").exists()
    bad = subprocess.run(
        [
            sys.executable,
            "-m",
            "pgcad.cli",
            "city",
            str(tmp_path / "missing.osm"),
            "-o",
            str(tmp_path / "x.glb"),
        ],
        capture_output=True,
        text=True,
    )
    assert bad.returncode != 0 and "missing.osm" in bad.stderr


def test_roof_direction_is_a_compass_bearing_in_a_utm_frame():
    """roof:direction counts from true north; the frame's +y is grid north, 1.79 degrees
    west of it at Helsinki in UTM 35N: the slope turns by the meridian convergence."""
    from pgcad.crs import grid_north, transformer

    def slope_bearing(crs, origin):
        with pgcad.Model() as m:
            m.crs, m.origin = crs, np.array([*origin, 0.0])
            fp = faces_from_polygons(
                [shapely.box(0, 0, 12, 12)],
                labels=[
                    {
                        "Kind": "Building",
                        "Id": "way/1",
                        "building": "yes",
                        "height": "10",
                        "roof:shape": "skillion",
                        "roof:height": "3",
                        "roof:direction": "0",
                    }
                ],
            )
            faces = generate(fp).shapes.unfold(ShapeType.FACE)
            n = np.array([f.normal for f in faces])
            sloped = n[(n[:, 2] > 0.1) & (n[:, 2] < 0.99)]
            assert len(sloped) == 1
            return float(np.degrees(np.arctan2(sloped[0, 0], sloped[0, 1])))

    origin = transformer("EPSG:4326", "EPSG:32635").transform(24.94, 60.17)
    north = grid_north("EPSG:32635", origin)
    assert slope_bearing("EPSG:32635", origin) == pytest.approx(north, abs=0.01)
    assert slope_bearing(None, (0.0, 0.0)) == pytest.approx(0.0, abs=0.01)  # no CRS: +y


def test_untagged_roofs_take_the_building_types_default_in_any_model():
    """Without any ``roof:shape`` tag in the model (its label then reads NaN, not None),
    a house still gets its type's default roof: the same as beside tagged neighbours."""

    def roof_of(with_tagged_neighbour: bool) -> str:
        with pgcad.Model():
            polys = [shapely.box(0, 0, 10, 8)]
            labels = [{"Kind": "Building", "Id": "way/1", "building": "house", "height": "8"}]
            if with_tagged_neighbour:
                polys.append(shapely.box(100, 0, 110, 8))
                labels.append({"Kind": "Building", "Id": "way/2", "building": "yes",
                               "height": "8", "roof:shape": "flat"})  # fmt: skip
            shells = generate(faces_from_polygons(polys, labels=labels)).shapes
            faces = shells.unfold(ShapeType.FACE)
            bid = np.asarray(faces.label_values("BuildingId"), dtype=object)
            kinds = set(faces[np.flatnonzero(bid == "way/1")].label_values("RoofShape").tolist())
            assert len(kinds) == 1
            return str(kinds.pop())

    assert roof_of(False) == roof_of(True) == "gabled"
