"""Facade: the bulk facade rule against the generic chain, closedness and volumes."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import pgcad
from pgcad import Facade, FacadeLayout, Floating, Opening, Repeat, ShapeType, Split
from pgcad.build import faces_from_polygons
from pgcad.geometry import shell_defect

T = ShapeType


def _houses(m, polys, heights):
    fp = faces_from_polygons(polys, model=m)
    body = pgcad.FaceExtrusion("E", fp).set_value(pgcad.PerShape(list(heights))).apply()
    shells = body.of_type(T.SHELL)
    return shells, shells.unfold(T.FACE).labeled(Location="Side")


def _depths(backs):
    kind = np.asarray(backs.label_values("Opening"), dtype=object)
    return np.where(kind == "Door", 0.3, 0.2)


def test_same_windows_and_volume_as_the_generic_chain():
    with pgcad.Model() as m:
        _shells, walls = _houses(m, [shapely.box(0, 0, 11, 7)], [9.5])
        out = Facade("F", walls).set_value(FacadeLayout(ground=3.5, storey=3.0)).apply()
        fast = out.of_type(T.SHELL).last
        backs = out.labeled(Location="Back")
    with pgcad.Model() as m2:
        _s2, walls2 = _houses(m2, [shapely.box(0, 0, 11, 7)], [9.5])
        fl = Split("Floors", walls2, axis="y").set_value([3.5, Repeat([Floating(3.0)])]).apply()
        floors = fl.of_type(T.FACE).labeled(Operation="Floors")
        tl = Split("Tiles", floors).set_value([Repeat([Floating(1.0), 1.2, Floating(1.0)])])
        cols = tl.apply().of_type(T.FACE).labeled(Operation="Tiles", PatternIndex=1)
        # the chain's window column: sill min(0.9, 0.3 fl), pane min(1.4, 0.5 fl), lintel
        pn = Split("Panes", cols, axis="y").set_value([0.9, 1.4, Floating(0.5)]).apply()
        panes = pn.of_type(T.FACE).labeled(Operation="Panes", SplitIndex=1)
        rec = Opening("Recess", panes).set_value(0.2).apply()
        slow = rec.of_type(T.SHELL).last
        backs2 = rec.labeled(Location="Back")
    assert len(backs) == len(backs2) == 30
    c1 = np.round(m.f_centroid.view()[backs.indices], 6)
    c2 = np.round(m2.f_centroid.view()[backs2.indices], 6)
    assert sorted(map(tuple, c1.tolist())) == sorted(map(tuple, c2.tolist()))
    assert fast.is_closed and slow.is_closed
    assert fast.volume == pytest.approx(slow.volume, rel=1e-12)
    assert fast.area == pytest.approx(slow.area, rel=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_random_footprints_stay_closed_with_mass_minus_recesses(seed):
    rng = np.random.default_rng(seed)
    polys, heights = [], []
    for i in range(8):
        pts = rng.uniform(0, 18, (7, 2)) + np.array([40.0 * i, 0.0])
        hull = shapely.convex_hull(shapely.MultiPoint(pts))
        polys.append(hull)
        heights.append(float(rng.uniform(2.5, 16)))
    with pgcad.Model() as m:
        shells, walls = _houses(m, polys, heights)
        n = len(walls)
        lay = FacadeLayout(ground=float(rng.uniform(2.6, 4.5)), storey=2.9,
                           door=rng.random(n) < 0.3, shop=rng.random(n) < 0.3)  # fmt: skip
        out = Facade("F", walls, verify=True).set_value(lay).apply()
        rebuilt = out.of_type(T.SHELL)
        assert len(rebuilt) == len(shells)
        backs = out.labeled(Location="Back")
        owner = np.asarray(backs.label_values("Operation"), dtype=object) == "F"
        assert owner.all() and len(backs) > 0
        for old, new in zip(shells, rebuilt, strict=True):
            assert shell_defect(m, new.index) is None
            cx = m.f_centroid.view()[backs.indices, 0]
            lo, hi = old.bbox[0][0] - 1e-6, old.bbox[1][0] + 1e-6
            mine = backs[np.flatnonzero((cx > lo) & (cx < hi))]
            lost = float((mine.areas * _depths(mine)).sum())
            assert new.volume == pytest.approx(old.volume - lost, rel=1e-9, abs=1e-9)


def test_door_notches_the_ground_and_labels():
    with pgcad.Model() as m:
        _shells, walls = _houses(m, [shapely.box(0, 0, 10, 8)], [7.0])
        door = np.array([True, False, False, False])
        out = Facade("F", walls).set_value(FacadeLayout(ground=3.5, storey=3.0, door=door)).apply()
        house = out.of_type(T.SHELL).last
        assert shell_defect(m, house.index) is None
        faces = house.faces
        kinds = np.asarray(faces.label_values("Opening"), dtype=object)
        backs = faces.labeled(Location="Back")
        doors = backs[np.flatnonzero(np.asarray(backs.label_values("Opening"), object) == "Door")]
        assert len(doors) == 1 and doors.areas[0] == pytest.approx(1.2 * 2.2)
        bottom = faces.labeled(Location="Bottom")
        assert bottom.areas.sum() == pytest.approx(80 - 1.2 * 0.3)
        parts = set(faces.label_values("Part").tolist()) - {None}
        assert parts == {"Margin", "Sill", "Lintel"}
        assert set(kinds.tolist()) == {None, "Window", "Door"}
        floors = np.asarray(faces.labeled(Part="Margin").label_values("Floor"), dtype=int)
        assert sorted(set(floors.tolist())) == [0, 1]


def test_low_floors_stay_blank_and_narrow_walls_are_ignored():
    with pgcad.Model() as m:
        _shells, walls = _houses(m, [shapely.box(0, 0, 10, 1.5)], [1.8])
        out = Facade("F", walls).set_value(FacadeLayout()).apply()
        made = out.labeled(Operation="F")
        parts = set(made.of_type(T.FACE).label_values("Part").tolist())
        assert parts == {"Wall"}  # 1.8 m is under min_floor: one blank floor per long wall
        assert len(made.of_type(T.FACE)) == 2  # the 1.5 m walls are narrower than a tile
        assert out.of_type(T.SHELL).last.is_closed


def test_bad_values_are_refused():
    with pgcad.Model() as m:
        _s, walls = _houses(m, [shapely.box(0, 0, 10, 8)], [7.0])
        with pytest.raises(ValueError, match="FacadeLayout"):
            Facade("F", walls).set_value(3.0).apply()
        with pytest.raises(ValueError, match="values for"):
            Facade("F", walls).set_value(FacadeLayout(ground=np.ones(2))).apply()
        with pytest.raises(pgcad.GeometryError, match="heights"):
            Facade("F", walls).set_value(FacadeLayout(storey=0.0)).apply()


@settings(max_examples=80, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, 5), st.integers(-300, 300), st.integers(-300, 300)),
        max_size=60,
    )
)
def test_line_points_equal_the_numpy_definition(rows: list[tuple[int, int, int]]) -> None:
    from pgcad.ops.facade_shells import _Q, line_points

    wall = np.array([r[0] for r in rows], dtype=np.int64)
    c = np.array([r[1] for r in rows], dtype=np.float64) / 7.0  # repeats and near-ties
    t = np.array([r[2] for r in rows], dtype=np.float64) / 3.0
    key, cc, tt, line_of = line_points(wall, c, t)
    qc = np.round(c * _Q).astype(np.int64)
    qt = np.round(t * _Q).astype(np.int64)
    _lines, line = np.unique((wall << 32) + qc, return_inverse=True)
    want, first = np.unique((line.astype(np.int64) << 32) + qt, return_index=True)
    assert key.tolist() == want.tolist()
    assert cc.tolist() == c[first].tolist() and tt.tolist() == t[first].tolist()
    if len(rows):
        assert line_of(wall, c).tolist() == line.tolist()


def test_recess_edges_numbered_as_the_edge_search():
    """The recess soup's edges, built from the pattern of a pane (with and without its
    bottom reveal), are those ``_core.ring_edges`` finds, numbered alike."""
    from pgcad import _core

    no_bottom = np.array([False, True, False, True, True])
    keep = np.ones((len(no_bottom), 4), dtype=bool)
    keep[:, 0] = ~no_bottom
    rv_pane, rv_side = np.nonzero(keep)
    pq = 8 * np.arange(len(no_bottom))
    base, i0, i1 = pq[rv_pane], rv_side, (rv_side + 1) % 4
    rv = np.stack([base + i0, base + i1, base + 4 + i1, base + 4 + i0], 1).ravel()
    bk = (pq[:, None] + 4 + np.arange(4)).ravel()
    corners = np.concatenate([rv, bk]).astype(np.int64)
    ring_off = np.arange(0, len(corners) + 1, 4, dtype=np.int64)
    ep, cedge, _ec = _core.ring_edges(corners, ring_off, 8 * len(no_bottom))
    n = len(no_bottom)
    frame = np.array([0.0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, 0])
    got = _core.recess_soup(
        frame, np.zeros(n, np.int64), *(np.full(n, v) for v in (1.0, 2.0, 1.0, 2.5, 0.2)),
        no_bottom.astype(np.int64), np.zeros(24 * n),
    )  # fmt: skip
    np.testing.assert_array_equal(got[3], corners)
    pairs, corner_edge = got[6], got[7]
    assert pairs.shape == (2 * (12 * 5 - 3),)
    np.testing.assert_array_equal(pairs, ep)
    np.testing.assert_array_equal(corner_edge, cedge)


@pytest.mark.parametrize("holes", [False, True])
def test_a_lifted_wall_gets_its_buildings_floors(holes):
    """A wall piece from 5 m up (above a lower neighbour) gets the windows of its
    building's 4 + 3 + 3 m floors where they are whole: the floor it cuts (4-7 m) stays
    blank, the 7-10 m floor's windows sit where the full walls' do."""
    with pgcad.Model() as m:
        _shells, walls = _houses(m, [shapely.box(0, 0, 12, 8)], [10.0])
        split = Split("S", walls[:1], axis="y").set_value([5.0, 5.0]).apply()
        upper = split.of_type(T.FACE).labeled(Operation="S", SplitIndex=1)  # 5..10 m
        base, span = np.r_[5.0, 0, 0, 0], np.r_[10.0, np.nan, np.nan, np.nan]
        layout = FacadeLayout(ground=4.0, storey=3.0, base=base, span=span)
        out = Facade("F", upper + walls[1:], holes=holes).set_value(layout).apply()
        backs = out.labeled(Location="Back")
        floor = np.asarray(backs.label_values("Floor"), dtype=int)
        c = backs.centroids
        n_up = m.f_normal.view()[upper.indices[0]]
        on_upper = np.abs((c - upper.centroids[0]) @ n_up) < 0.5
        assert on_upper.any() and set(floor[on_upper].tolist()) == {2}
        # sill 0.9, pane 1.4: centred 8.6 m up, on the piece as on the full walls
        z = np.round(c[:, 2], 9)
        assert set(z[on_upper].tolist()) == set(z[~on_upper & (floor == 2)].tolist()) == {8.6}
        assert set(floor[~on_upper].tolist()) == {0, 1, 2}
        assert out.of_type(T.SHELL).last.is_closed
