"""SharedWalls: party walls of terraced houses, partial overlaps, tolerance, building ids."""

from __future__ import annotations

import pytest
import shapely

import pgcad
from pgcad import ShapeType, SharedWalls
from pgcad.build import faces_from_polygons

T = ShapeType


def _row(polys, labels=None, h=6.0):
    fp = faces_from_polygons(polys, labels=labels)
    shells = pgcad.FaceExtrusion("E", fp).set_value(h).apply().of_type(T.SHELL)
    return shells, shells.unfold(T.FACE).labeled(Location="Side")


def test_terraced_row():
    with pgcad.Model():
        shells, walls = _row([shapely.box(6 * i, 0, 6 * i + 6, 9) for i in range(3)])
        out = SharedWalls("Party", walls).set_value(0.05).apply()
        shared = out.labeled(Wall="Shared")
        assert len(shared) == 4
        assert shared.areas.tolist() == pytest.approx([54.0] * 4)
        nb = sorted(shared.label_values("Neighbor").tolist())
        ids = shells.indices.tolist()
        assert nb == sorted([ids[1], ids[0], ids[2], ids[1]])
        # untouched walls are labelled exposed in place
        exposed = walls.labeled(Wall="Exposed")
        assert len(exposed) == 12 - 4
        # every party wall lies whole on its neighbour's: labelled in place, so the
        # walls are the originals and no shell is rebuilt
        assert set(shared.indices.tolist()) <= set(walls.indices.tolist())
        assert len(out.of_type(T.SHELL).labeled(Operation="Party")) == 0
        assert all(s.is_closed for s in shells)
        assert sorted(shells.volumes.tolist()) == pytest.approx([324.0] * 3)


def test_wall_covered_whole_is_labelled_in_place_its_neighbour_split():
    with pgcad.Model():
        # the small house's wall at x = 6 lies whole on the big house's
        shells, walls = _row([shapely.box(0, 0, 6, 9), shapely.box(6, 2, 10, 6)])
        out = SharedWalls("Party", walls).set_value(0.05).apply()
        shared = out.labeled(Wall="Shared")
        assert sorted(shared.areas.tolist()) == pytest.approx([24.0, 24.0])
        small_wall = walls.indices[(walls.label_values("Wall") == "Shared")]
        assert len(small_wall) == 1  # the original wall, labelled in place
        assert shared.label_values("Neighbor").tolist().count(shells.indices[0]) == 1
        rebuilt = out.of_type(T.SHELL).labeled(Operation="Party")
        assert len(rebuilt) == 1 and rebuilt.first.is_closed  # only the big house
        assert rebuilt.volumes.tolist() == pytest.approx([6 * 9 * 6.0])
        pieces = (out - walls).labeled(Wall="Exposed")
        assert sorted(pieces.areas.tolist()) == pytest.approx([12.0, 18.0])


def test_partial_overlap_and_heights():
    with pgcad.Model():
        fp = faces_from_polygons([shapely.box(0, 0, 6, 8), shapely.box(6, 2, 12, 12)])
        shells = pgcad.FaceExtrusion("E", fp).set_value(pgcad.PerShape([3.0, 5.0])).apply()
        walls = shells.of_type(T.SHELL).unfold(T.FACE).labeled(Location="Side")
        out = SharedWalls("P", walls).set_value(0.01).apply()
        shared = out.labeled(Wall="Shared")
        # the common rectangle: 6 m wide (y 2..8), 3 m high (the lower building)
        assert sorted(shared.areas.tolist()) == pytest.approx([18.0, 18.0])
        exposed = (out - walls).labeled(Wall="Exposed")
        # low house: y 0..2 strip; tall house: y 8..12 strip and the part above 3 m
        assert sorted(exposed.areas.tolist()) == pytest.approx([6.0, 6 * 2 + 4 * 5 + 0.0])
        for s in out.of_type(T.SHELL).labeled(Operation="P"):
            assert s.is_closed


def test_gap_larger_than_tolerance_and_same_building():
    with pgcad.Model():
        _s, walls = _row(
            [shapely.box(0, 0, 6, 9), shapely.box(6.2, 0, 12, 9)],
            labels=[{"bid": "a"}, {"bid": "a"}],
        )
        assert len(SharedWalls("P", walls).set_value(0.1).apply().labeled(Wall="Shared")) == 0
        out = SharedWalls("Q", walls).set_value(0.3).apply()
        assert len(out.labeled(Wall="Shared")) == 2
        # the same building on both sides (by label): nothing is shared
        same = SharedWalls("R", walls, by="bid").set_value(0.3).apply()
        assert len(same.labeled(Operation="R", Wall="Shared")) == 0
