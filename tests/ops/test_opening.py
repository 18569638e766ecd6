"""Opening: reveals and back faces; the wall keeps one closed shell with the recess."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import GeometryError, Inset, Opening, ShapeType, Split
from pgcad.build import faces_from_polygons

T = ShapeType


def _house():
    fp = faces_from_polygons([shapely.box(0, 0, 10, 6)])
    return pgcad.FaceExtrusion("E", fp).set_value(3.0).apply().of_type(T.SHELL)


def test_reveals_and_back():
    with pgcad.Model():
        box = _house()
        walls = box.unfold(T.FACE).labeled(Location="Side")
        inner = Inset("I", walls).set_value(0.5).apply().labeled(Location="Inner")
        out = Opening("O", inner).set_value(0.25).apply()
        rev, back = out.labeled(Location="Reveal"), out.labeled(Location="Back")
        assert len(back) == 4 and len(rev) == 16
        assert np.allclose(back.areas, inner.areas)
        assert np.allclose(back.normals, inner.normals)
        # reveals face into the recess: towards the opening's centre
        d = inner.centroids[np.repeat(np.arange(4), 4)] - rev.centroids
        assert (np.einsum("ij,ij->i", d, rev.normals) > 0).all()
        s = out.of_type(T.SHELL)
        assert len(s) == 1 and s.first.is_closed
        assert s.first.volume == pytest.approx(180.0 - 0.25 * inner.areas.sum())
        assert set(rev.label_values("SideIndex").tolist()) == {0, 1, 2, 3}


def test_door_touching_the_ground():
    with pgcad.Model():
        box = _house()
        wall = box.unfold(T.FACE).labeled(Location="Side").where(pgcad.F.area > 20).first
        tiles = Split("S", [wall]).set_value([4.0, 1.2]).apply().labeled(SplitIndex=1)
        door = Split("D", tiles).set_value([2.2]).set_axis("y").apply().labeled(SplitIndex=0)
        out = Opening("O", door).set_value(0.3).apply()
        s = out.of_type(T.SHELL).first
        assert s.is_closed
        assert s.volume == pytest.approx(180.0 - 1.2 * 2.2 * 0.3)


def test_negative_depth_protrudes_and_zero_depth_raises():
    with pgcad.Model():
        box = _house()
        walls = box.unfold(T.FACE).labeled(Location="Side")
        inner = Inset("I", walls).set_value(0.5).apply().labeled(Location="Inner")
        out = Opening("O", inner).set_value(-0.2).apply()
        s = out.of_type(T.SHELL).first
        assert s.is_closed and s.volume == pytest.approx(180.0 + 0.2 * inner.areas.sum())
        with pytest.raises(GeometryError, match="zero depth"):
            Opening("Z", inner).set_value(0.0).apply()


def test_opening_outside_a_shell_makes_no_shell():
    with pgcad.Model():
        f = faces_from_polygons([shapely.box(0, 0, 2, 1)])
        out = Opening("O", f).set_value(0.1).apply()
        assert len(out.of_type(T.SHELL)) == 0
        assert len(out.labeled(Location="Reveal")) == 4


def test_grammar_house_example_is_one_watertight_solid():
    import runpy
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "examples" / "grammar_house.py"
    c = runpy.run_path(str(path))["run"](verbose=False)
    assert c["closed"] == 1.0 and c["doors"] == 1.0 and c["windows"] == 32.0
    assert c["volume"] == pytest.approx(c["mass_volume"] - c["recess"])
