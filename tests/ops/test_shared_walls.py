"""SharedWalls: party walls of terraced houses, partial overlaps, tolerance, building ids."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import ShapeType, SharedWalls
from pgcad.build import faces_from_polygons
from pgcad.geometry import shell_defect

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


def _nested(polys, tops, ids):
    labels = [{"Id": i, "Top": t} for i, t in zip(ids, tops, strict=True)]
    fp = faces_from_polygons(polys, labels=labels)
    shells = pgcad.FaceExtrusion("E", fp).set_value(pgcad.F.label("Top")).apply()
    shells = shells.of_type(T.SHELL)
    return shells, shells.unfold(T.FACE).labeled(Location="Side")


def _by_wall(out, walls, kind):
    """{(building, wall normal): area} of the ``Wall=kind`` faces among ``out``."""
    got = {}
    faces = out.labeled(Wall=kind)
    for f, bid in zip(faces, faces.label_values("Id").tolist(), strict=True):
        key = (bid, tuple(np.round(f.normal, 6).tolist()))
        got[key] = got.get(key, 0.0) + f.area
    return got


def test_building_inside_another_touching_its_outline():
    with pgcad.Model():
        # the inner (15 m) stands in the outer's (10 m) corner: two walls on one plane each
        shells, walls = _nested(
            [shapely.box(0, 0, 20, 12), shapely.box(0, 0, 6, 5)], [10.0, 15.0], ["outer", "in"]
        )
        out = SharedWalls("N", walls, by="Id", rank="Top").set_value(0.05).apply()
        assert len(out.labeled(Wall="Shared")) == 0
        # only the lower building's walls are cut: the taller inner one shows there
        assert _by_wall(out, walls, "Coincident") == pytest.approx(
            {("outer", (-1.0, 0.0, 0.0)): 50.0, ("outer", (0.0, -1.0, 0.0)): 60.0}
        )
        hidden = out.labeled(Wall="Coincident")
        assert set(hidden.label_values("Neighbor").tolist()) == {"in"}
        # the pieces of each cut wall make up the wall
        rebuilt = out.of_type(T.SHELL).labeled(Operation="N")
        assert len(rebuilt) == 1
        outer = rebuilt.first
        faces = outer.faces
        side = faces[np.flatnonzero(np.abs(faces.normals[:, 2]) < 1e-9)]
        per = {}
        for f in side:
            k = tuple(np.round(f.normal, 6).tolist())
            per[k] = per.get(k, 0.0) + f.area
        assert per == pytest.approx({(-1.0, 0.0, 0.0): 120.0, (0.0, -1.0, 0.0): 200.0,
                                     (1.0, 0.0, 0.0): 120.0, (0.0, 1.0, 0.0): 200.0})  # fmt: skip
        assert outer.is_closed and shell_defect(outer.model, outer.index) is None
        assert outer.volume == pytest.approx(20 * 12 * 10.0)
        # the inner building's walls are untouched: exposed in place
        inner = shells[1]
        assert set(inner.faces.labeled(Location="Side").label_values("Wall").tolist()) == {
            "Exposed"
        }


def test_tower_on_a_podium_edge():
    with pgcad.Model():
        shells, walls = _nested(
            [shapely.box(0, 0, 30, 20), shapely.box(10, 0, 20, 8)], [5.0, 30.0],
            ["podium", "tower"],
        )  # fmt: skip
        out = SharedWalls("N", walls, by="Id", rank="Top").set_value(0.05).apply()
        assert _by_wall(out, walls, "Coincident") == pytest.approx(
            {("podium", (0.0, -1.0, 0.0)): 50.0}
        )
        exposed = _by_wall(out - walls, walls, "Exposed")
        assert exposed == pytest.approx({("podium", (0.0, -1.0, 0.0)): 100.0})
        assert len((out - walls).labeled(Wall="Exposed")) == 2  # left and right of the tower
        podium = out.of_type(T.SHELL).labeled(Operation="N")
        assert len(podium) == 1 and podium.first.is_closed
        assert podium.first.volume == pytest.approx(30 * 20 * 5.0)
        # the tower's wall stays whole (it shows, over the podium's height and above)
        tower_front = [f for f in shells[1].faces if np.allclose(f.normal, [0, -1, 0])]
        assert len(tower_front) == 1 and tower_front[0].area == pytest.approx(300.0)
        assert tower_front[0].labels[-1]["Wall"] == "Exposed"


def test_coincident_rank_ties_and_the_order_of_the_walls():
    """Equal tops: the larger footprint shows, then the smaller id; the same whichever
    order the walls come in."""
    with pgcad.Model():
        polys = [shapely.box(0, 0, 10, 10), shapely.box(0, 0, 4, 4), shapely.box(0, 0, 4, 4)]
        for ids in (["a", "b", "c"], ["c", "b", "a"]):
            labels = [
                {"Id": i, "Top": 6.0, "Area": p.area} for i, p in zip(ids, polys, strict=True)
            ]
            fp = faces_from_polygons(polys, labels=labels)
            shells = pgcad.FaceExtrusion("E", fp).set_value(pgcad.F.label("Top")).apply()
            walls = shells.of_type(T.SHELL).unfold(T.FACE).labeled(Location="Side")
            for w in (walls, walls[::-1]):
                out = SharedWalls("N", w, by="Id", rank=("Top", "Area")).set_value(0.05).apply()
                got = _by_wall(out, w, "Coincident")
                big, first = ids[0], min(ids[1:])
                second = max(ids[1:])
                # the big one shows on its walls; of the two small ones (one drawn twice)
                # the smaller id shows where the big one does not
                assert got == pytest.approx({
                    (second, (-1.0, 0.0, 0.0)): 24.0, (second, (0.0, -1.0, 0.0)): 24.0,
                    (second, (1.0, 0.0, 0.0)): 24.0, (second, (0.0, 1.0, 0.0)): 24.0,
                    (first, (-1.0, 0.0, 0.0)): 24.0, (first, (0.0, -1.0, 0.0)): 24.0,
                })  # fmt: skip
                hidden = out.labeled(Wall="Coincident")
                keys = [
                    (i, tuple(np.round(f.normal, 6).tolist()))
                    for i, f in zip(hidden.label_values("Id").tolist(), hidden, strict=True)
                ]
                nb = dict(zip(keys, hidden.label_values("Neighbor").tolist(), strict=True))
                # the neighbour is the building that shows there
                assert nb == {
                    (second, (-1.0, 0.0, 0.0)): big,
                    (second, (0.0, -1.0, 0.0)): big,
                    (second, (1.0, 0.0, 0.0)): first,
                    (second, (0.0, 1.0, 0.0)): first,
                    (first, (-1.0, 0.0, 0.0)): big,
                    (first, (0.0, -1.0, 0.0)): big,
                }
                assert all(s.is_closed for s in out.of_type(T.SHELL))


def test_rank_by_building_id_mapping():
    """``rank`` as a mapping from building id: the same pieces as the labels give; a
    building missing from it ranks lowest."""
    with pgcad.Model():
        polys = [shapely.box(0, 0, 30, 20), shapely.box(10, 0, 20, 8)]
        _s, walls = _nested(polys, [5.0, 30.0], ["podium", "tower"])
        by_label = SharedWalls("L", walls, by="Id", rank="Top").set_value(0.05).apply()
        by_map = SharedWalls("M", walls, by="Id", rank={"podium": 5.0, "tower": (30.0, 1.0)})
        by_map = by_map.set_value(0.05).apply()
        assert _by_wall(by_map, walls, "Coincident") == pytest.approx(
            _by_wall(by_label, walls, "Coincident")
        )
        # the tower missing: it ranks lowest, so its wall is cut behind the podium's
        low = SharedWalls("N", walls, by="Id", rank={"podium": 5.0}).set_value(0.05).apply()
        assert _by_wall(low, walls, "Coincident") == pytest.approx(
            {("tower", (0.0, -1.0, 0.0)): 50.0}
        )
