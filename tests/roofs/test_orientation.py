"""Roof orientation from context (``Roof(..., orientation="auto")``): synthetic terraced
rows, streets, isolated footprints; the Den Haag comparison is in test_orientation_dh.py."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import Roof, RoofConstruction, ShapeType
from pgcad._arrays import csr_gather
from pgcad.build import faces_from_polygons

RIDGED = ["gabled", "half-hipped", "gambrel"]


def row(n: int, w: float, d: float, z: float | np.ndarray = 6.0, angle: float = 0.0):
    """``n`` terraced houses ``w`` wide (along the row, x before rotation) and ``d`` deep,
    their top faces at ``z``, rotated by ``angle`` degrees about the origin."""
    m = pgcad.Model()
    polys = [shapely.box(i * w, 0, (i + 1) * w, d) for i in range(n)]
    polys = [shapely.affinity.rotate(p, angle, origin=(0, 0)) for p in polys]
    return m, faces_from_polygons(polys, z, model=m)


def roofs(tops, value):
    return RoofConstruction("R", tops).set_value(value).apply().of_type(ShapeType.SHELL)


def shell_faces(m, shells):
    f, owner = csr_gather(m.s_foff.view(), m.s_f.view(), shells.indices)
    return f, owner


def gable_normals(m, shells):
    """Per shell the plan normals (unit) of its Gable faces."""
    f, owner = shell_faces(m, shells)
    sl = pgcad.ShapeList.from_arrays(m, np.full(len(f), int(ShapeType.FACE), np.int8), f)
    part = sl.label_values("RoofPart")
    g = part == "Gable"
    return owner[g], m.f_normal.view()[f[g], :2]


def ridge_dirs(m, shells):
    """Per shell the plan directions (unit) of its Ridge edges."""
    out_owner, out_dir = [], []
    for i, s in enumerate(shells):
        edges = s.edges
        kinds = edges.label_values("RoofEdge")
        for e, kd in zip(edges, kinds, strict=True):
            if kd == "Ridge":
                a, b = (np.array(v.position) for v in e.vertices)
                d = (b - a)[:2]
                out_owner.append(i)
                out_dir.append(d / np.linalg.norm(d))
    return np.array(out_owner, int), np.array(out_dir).reshape(-1, 2)


def unit(angle: float) -> np.ndarray:
    a = np.radians(angle)
    return np.array([np.cos(a), np.sin(a)])


@pytest.mark.parametrize("kind", RIDGED)
@pytest.mark.parametrize(("n", "w", "d"), [(5, 5.0, 11.0), (8, 6.0, 9.5), (10, 12.0, 7.0)])
@pytest.mark.parametrize("angle", [0.0, 27.0])
def test_terraced_row_gables_on_shared_walls(kind, n, w, d, angle):
    m, tops = row(n, w, d, angle=angle)
    out = roofs(tops, Roof(kind, orientation="auto"))
    assert all(s.is_closed for s in out)
    along_row = unit(angle)
    owner, nrm = gable_normals(m, out)
    # every roof has gables, all of them on the shared-wall direction (normal along the row)
    assert set(owner.tolist()) == set(range(n))
    np.testing.assert_allclose(np.abs(nrm @ along_row), 1.0, atol=1e-9)
    # ridges perpendicular to the shared walls: along the row, continuing across it (the
    # half-hip's short ridge is the hip of its upper part, which may turn: not checked)
    if kind != "half-hipped":
        ro, rd = ridge_dirs(m, out)
        assert set(ro.tolist()) == set(range(n))
        np.testing.assert_allclose(np.abs(rd @ along_row), 1.0, atol=1e-9)
    assert set(out.label_values("RoofOrientationReason").tolist()) == {"SharedWalls"}
    az = out.label_values("RoofRidgeAzimuth").astype(float)
    np.testing.assert_allclose(az, (90.0 - angle) % 180.0, atol=1e-6)
    want = "along" if w > d else "across"
    assert set(out.label_values("RoofOrientation").tolist()) == {want}
    if d > w:  # the default (ridge along the longest side) puts the gables on the street
        _, nd = gable_normals(m, roofs(tops, Roof(kind)))
        np.testing.assert_allclose(np.abs(nd @ along_row), 0.0, atol=1e-9)


@pytest.mark.parametrize(("w", "d"), [(5.0, 11.0), (12.0, 7.0)])
def test_terraced_row_skillion_against_taller_neighbour(w, d):
    # heights rising along the row: every house leans on its taller right neighbour,
    # the last one (no taller neighbour) on its only neighbour, the left one
    n = 6
    z = 5.0 + np.arange(n)
    _m, tops = row(n, w, d, z=z)
    out = roofs(tops, Roof("skillion", orientation="auto", pitch=10))
    assert all(s.is_closed for s in out)
    assert set(out.label_values("RoofOrientationReason").tolist()) == {"SharedWalls"}
    downhill = out.label_values("RoofDirection").astype(float)
    # compass: 270 = towards -x (high side on the right wall), 90 = towards +x
    np.testing.assert_allclose(downhill, [270.0] * (n - 1) + [90.0], atol=1e-6)
    for i, s in enumerate(out):
        p = np.array([v.position for v in s.vertices])
        high = p[np.isclose(p[:, 2], p[:, 2].max())]
        wall_x = (i + 1) * w if i < n - 1 else i * w
        np.testing.assert_allclose(high[:, 0], wall_x, atol=1e-9)


def test_skillion_direction_auto_alone():
    _m, tops = row(3, 5.0, 11.0)
    a = roofs(tops, Roof("skillion", direction="auto"))
    b = roofs(tops, Roof("skillion", orientation="auto"))
    assert a.label_values("RoofDirection").tolist() == b.label_values("RoofDirection").tolist()
    assert a.label_values("RoofOrientationReason").tolist() == ["SharedWalls"] * 3


def test_corner_house_longest_shared_wall():
    # a house touching a long neighbour on its left (whole depth) and a short one behind
    m = pgcad.Model()
    polys = [shapely.box(0, 0, 6, 12), shapely.box(-8, 0, 0, 12), shapely.box(0, 12, 3, 15)]
    tops = faces_from_polygons(polys, 6.0, model=m)
    out = roofs(tops, Roof("gabled", orientation="auto"))
    owner, nrm = gable_normals(m, out)
    np.testing.assert_allclose(np.abs(nrm[owner == 0, 0]), 1.0, atol=1e-9)  # on x = 0, 6


def test_model_buildings_count_as_neighbours():
    # the neighbours are not operated: footprints of the model labelled Kind=Building
    m = pgcad.Model()
    me = faces_from_polygons([shapely.box(0, 0, 5, 11)], 6.0, model=m)
    faces_from_polygons(
        [shapely.box(-5, 0, 0, 11), shapely.box(5, 0, 10, 11)],
        0.0,
        model=m,
        labels={"Kind": "Building"},
    )
    faces_from_polygons([shapely.box(20, 0, 25, 11)], 0.0, model=m)  # no Kind: ignored
    out = roofs(me, Roof("gabled", orientation="auto"))
    assert out.label_values("RoofOrientationReason").tolist() == ["SharedWalls"]
    _, nrm = gable_normals(m, out)
    np.testing.assert_allclose(np.abs(nrm[:, 0]), 1.0, atol=1e-9)


def test_own_building_outline_is_no_neighbour():
    # a building part inside its building's outline (and over its own footprint face):
    # neither overlapping footprint is a neighbour
    m = pgcad.Model()
    faces_from_polygons([shapely.box(-2, -2, 12, 8)], 0.0, model=m, labels={"Kind": "Building"})
    faces_from_polygons([shapely.box(0, 0, 4, 6)], 0.0, model=m, labels={"Kind": "BuildingPart"})
    part = faces_from_polygons(
        [shapely.box(0, 0, 4, 6)], 6.0, model=m, labels={"Kind": "BuildingPart"}
    )
    out = roofs(part, Roof("gabled", orientation="auto"))
    assert out.label_values("RoofOrientationReason").tolist() == ["Footprint"]


def test_ridge_parallel_to_street():
    # isolated deep houses: the ridge follows the street in front (a Kind=Road face or a
    # centre line), not the longest side
    for road in ("face", "line"):
        m = pgcad.Model()
        tops = faces_from_polygons(
            [shapely.box(0, 0, 6, 12), shapely.box(20, 0, 26, 12)], 6.0, model=m
        )
        if road == "face":
            faces_from_polygons(
                [shapely.box(-50, -12, 80, -4)], 0.0, model=m, labels={"Kind": "Road"}
            )
        else:
            w = pgcad.Wire([pgcad.Vertex(-50, -8, 0, model=m), pgcad.Vertex(80, -8, 0, model=m)])
            w.add_label(Kind="RoadCenterline")
        out = roofs(tops, Roof("gabled", orientation="auto"))
        assert out.label_values("RoofOrientationReason").tolist() == ["Street"] * 2
        assert out.label_values("RoofOrientation").tolist() == ["across"] * 2
        _, nrm = gable_normals(m, out)
        np.testing.assert_allclose(np.abs(nrm[:, 0]), 1.0, atol=1e-9)  # gables to the side
        _ro, rd = ridge_dirs(m, out)
        np.testing.assert_allclose(np.abs(rd[:, 0]), 1.0, atol=1e-9)  # ridge along the road


def test_no_neighbour_keeps_todays_roof():
    polys = [
        shapely.box(0, 0, 6, 12),
        shapely.box(30, 0, 45, 8),
        shapely.Polygon([(60, 0), (70, 0), (70, 4), (64, 4), (64, 10), (60, 10)]),
    ]
    for kind in ["gabled", "half-hipped", "gambrel", "saltbox", "skillion", "hipped"]:
        res = []
        for value in (Roof(kind), Roof(kind, orientation="auto")):
            m = pgcad.Model()
            tops = faces_from_polygons(polys, 3.0, model=m)
            out = roofs(tops, value)
            res.append((out, np.array([v.position for s in out for v in s.vertices])))
        (d_out, d_pts), (a_out, a_pts) = res
        np.testing.assert_array_equal(d_pts, a_pts)
        assert a_out.label_values("RoofOrientationReason").tolist() == ["Footprint"] * 3
        assert "RoofOrientationReason" not in set().union(*(lab for s in d_out for lab in s.labels))


def test_explicit_direction_wins_over_auto():
    m, tops = row(4, 5.0, 11.0)
    out = roofs(tops, Roof("gabled", orientation="auto", direction=90.0))
    _, nrm = gable_normals(m, out)
    np.testing.assert_allclose(np.abs(nrm[:, 1]), 1.0, atol=1e-9)  # slopes face east/west
    assert "RoofOrientationReason" not in set().union(*(lab for s in out for lab in s.labels))


def test_bad_values_refused():
    with pytest.raises(ValueError, match="orientation"):
        Roof("gabled", orientation="sideways")
    with pytest.raises(ValueError, match="direction"):
        Roof("skillion", direction="uphill")


def test_saltbox_gables_on_shared_walls():
    m, tops = row(5, 5.0, 11.0)
    out = roofs(tops, Roof("saltbox", orientation="auto"))
    assert all(s.is_closed for s in out)
    _, nrm = gable_normals(m, out)
    np.testing.assert_allclose(np.abs(nrm[:, 0]), 1.0, atol=1e-9)


def test_annex_wall_is_a_facade():
    # a deep house (5 x 11) with a porch (2.5 x 1.5) on its short front: the porch is an
    # annex, its wall a facade, so the ridge runs parallel to it (gables on the long
    # sides, as in a terraced row whose party walls are not in the data); the porch's
    # skillion leans on the house
    m = pgcad.Model()
    house = faces_from_polygons([shapely.box(0, 0, 5, 11)], 6.0, model=m)
    porch = faces_from_polygons(
        [shapely.box(1.2, -1.5, 3.7, 0)], 2.5, model=m, labels={"Kind": "BuildingPart"}
    )
    out = roofs(house, Roof("gabled", orientation="auto"))
    assert out.label_values("RoofOrientationReason").tolist() == ["Annex"]
    assert out.label_values("RoofOrientation").tolist() == ["across"]
    _, nrm = gable_normals(m, out)
    np.testing.assert_allclose(np.abs(nrm[:, 0]), 1.0, atol=1e-9)
    # the porch's neighbours: the house is operated with it here
    both = pgcad.ShapeList.concat([house, porch])
    sk = roofs(
        both,
        pgcad.PerShape([Roof("gabled", orientation="auto"), Roof("skillion", orientation="auto")]),
    )
    assert sk.label_values("RoofOrientationReason").tolist() == ["Annex", "SharedWalls"]
    assert sk.label_values("RoofDirection").tolist()[1] == pytest.approx(180.0)


def test_slightly_skewed_long_neighbour_wall():
    # the neighbour's wall is 40 m long and 1 degree off: it lies on this house's wall
    # where they overlap (0.09-0.28 m off, within the 0.5 m tolerance) though its far end
    # is 0.7 m away
    m = pgcad.Model()
    me = faces_from_polygons([shapely.box(0, 0, 5, 11)], 6.0, model=m)
    t = np.tan(np.radians(1.0))
    long_bld = shapely.Polygon([(5, -5), (30, -5), (30, 35), (5 + 40 * t, 35)])
    faces_from_polygons([long_bld], 0.0, model=m, labels={"Kind": "Building"})
    out = roofs(me, Roof("gabled", orientation="auto"))
    assert out.label_values("RoofOrientationReason").tolist() == ["SharedWalls"]
