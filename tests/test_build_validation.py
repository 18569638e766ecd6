"""Bulk builders: geometry valid or refused, one bad face costs only itself.

Regression cases, one per failure class (issue 14, item 2 and 3)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import F, GeometryError, ShapeType
from pgcad.build import BuildReport, faces_from_polygons, faces_from_rings

SQ = [[0, 0, 0], [4, 0, 0], [4, 4, 0], [0, 4, 0]]


def test_duplicate_corner_gives_no_nan_after_extrusion(model):
    ring = [[0, 0, 0], [4, 0, 0], [4, 0, 0], [4, 3, 0], [0, 3, 0]]
    rep = BuildReport()
    f = faces_from_rings(ring, [5], [1], report=rep)
    assert rep.repaired == {0: 1} and len(f.first.outer.vertices) == 4
    shells = pgcad.FaceExtrusion("E", f).set_value(2.0).apply().of_type(ShapeType.SHELL)
    faces = shells.unfold(ShapeType.FACE)
    assert np.isfinite(faces.normals).all() and np.isfinite(faces.areas).all()
    assert shells.first.is_closed and shells.first.volume == pytest.approx(24.0)


def test_duplicate_corner_in_a_face_built_one_by_one(model):
    vs = [pgcad.Vertex(*p) for p in [[0, 0, 0], [4, 0, 0], [4, 0, 0], [4, 3, 0], [0, 3, 0]]]
    with pytest.warns(pgcad.GeometryWarning, match="1 duplicate or spike"):
        f = pgcad.Face(pgcad.Wire(vs, closed=True))
    assert f.area == 12.0 and len(f.outer.vertices) == 4
    side = pgcad.FaceExtrusion("E", [f]).set_value(1.0).apply().unfold(ShapeType.FACE)
    assert np.isfinite(side.normals).all()


def test_hole_outside_its_outer_ring_is_refused(model):
    hole = [[5, 5, 0], [6, 5, 0], [6, 6, 0]]
    with pytest.raises(GeometryError, match="face 0: hole 0 is not inside the outer ring"):
        faces_from_rings(SQ + hole, [4, 3], [2])
    assert model.count(ShapeType.FACE) == 0
    rep = BuildReport()
    fs = faces_from_rings(SQ + hole + SQ, [4, 3, 4], [2, 1], on_invalid="skip", report=rep)
    assert len(fs) == 1 and rep.built.tolist() == [1] and list(rep.skipped) == [0]
    assert fs.areas.tolist() == [16.0]


def test_small_face_beside_a_far_one(model):
    box = [[0, 0, 0], [0.3, 0, 0], [0.3, 0.3, 0], [0, 0.3, 0]]
    far = [[5e6, 0, 0], [5e6 + 10, 0, 0], [5e6 + 10, 10, 0], [5e6, 10, 0]]
    fs = faces_from_rings(box + far, [4, 4], [1, 1])
    assert fs.areas == pytest.approx([0.09, 100.0])


@pytest.mark.parametrize(
    ("ring", "reason"),
    [
        ([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]], "non-finite"),
        ([[0, 0, 0], [1, 0, 0], [2, 0, 0]], "degenerate"),
        ([[0, 0, 0], [2, 2, 0], [2, 0, 0], [0, 1, 0]], "self-intersects"),
        ([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 1]], "not planar"),
    ],
)
def test_one_bad_face_costs_only_itself(model, ring, reason):
    good = [[10, 0, 0], [11, 0, 0], [11, 1, 0]]
    pos = np.array(good + ring + good, float)
    labels = [{"i": 0}, {"i": 1}, {"i": 2}]
    with pytest.raises(GeometryError, match=f"face 1: .*{reason}"):
        faces_from_rings(pos, [3, len(ring), 3], [1, 1, 1])
    rep = BuildReport()
    fs = faces_from_rings(
        pos, [3, len(ring), 3], [1, 1, 1], labels=labels, on_invalid="skip", report=rep
    )
    assert len(fs) == 2 and rep.built.tolist() == [0, 2]
    assert reason in rep.skipped[1]
    assert fs.label_values("i").tolist() == [0, 2]


def test_polygons_invalid_ones_skipped_or_named(model):
    polys = [
        shapely.box(0, 0, 2, 2),
        shapely.Polygon([(0, 0), (2, 2), (2, 0), (0, 2)]),  # bow tie
        shapely.Polygon(),
        shapely.Polygon([(0, 0), (3, 0), (3, 3), (0, 3)], [[(5, 5), (6, 5), (6, 6)]]),
        shapely.box(5, 5, 6, 6),
    ]
    with pytest.raises(GeometryError, match="polygon 1 is not a valid Polygon"):
        faces_from_polygons(polys)
    rep = BuildReport()
    fs = faces_from_polygons(polys, z=np.arange(5.0), on_invalid="skip", report=rep)
    assert rep.built.tolist() == [0, 4] and list(rep.skipped) == [1, 2, 3]
    assert fs.areas.tolist() == [4.0, 1.0] and fs[1].centroid.z == 4.0


def test_polygon_with_spike_is_repaired(model):
    spiky = shapely.Polygon([(0, 0), (4, 0), (6, 0), (4, 0), (4, 3), (0, 3)])
    rep = BuildReport()
    fs = faces_from_polygons([spiky], report=rep)
    assert fs.areas.tolist() == [12.0] and rep.repaired == {0: 2}


def test_bulk_twin_of_per_shape_faces(model):
    """The same rings built both ways give the same faces."""
    rings = [SQ, [[0, 0, 0], [5, 0, 0], [5, 2, 0], [2, 2, 0], [2, 5, 0], [0, 5, 0]]]
    one = [pgcad.Face(pgcad.Wire([pgcad.Vertex(*p) for p in r], closed=True)) for r in rings]
    bulk = faces_from_rings(np.array([p for r in rings for p in r], float), [4, 6], [1, 1])
    assert [f.area for f in one] == pytest.approx(bulk.areas.tolist())
    assert np.allclose([list(f.normal) for f in one], bulk.normals)
    assert np.allclose([list(f.centroid) for f in one], bulk.centroids)


def test_extrusion_by_label_per_face(model):
    fs = faces_from_rings(np.array(SQ + [[p[0] + 10, p[1], 0] for p in SQ], float), [4, 4], [1, 1])
    for f, h in zip(fs, (3.0, 5.0), strict=True):
        f.add_label(height=h)
    shells = pgcad.FaceExtrusion("E", fs).set_value(F.label("height")).apply()
    assert shells.of_type(ShapeType.SHELL).volumes.tolist() == pytest.approx([48.0, 80.0])


def test_polygons_flagged_valid_get_the_same_verdicts(model):
    """``valid`` (polygons GEOS passed) skips only tests they pass: same faces, same
    reports, whatever the mix of valid, repaired and refused polygons."""
    star = shapely.Polygon([(np.cos(a) * (1 + (i % 2)), np.sin(a) * (1 + (i % 2)))
                            for i, a in enumerate(np.linspace(0, 2 * np.pi, 30)[:-1])])  # fmt: skip
    holed = shapely.box(0, 0, 10, 10).difference(shapely.box(2, 2, 4, 4))
    spiky = shapely.Polygon([(0, 0), (4, 0), (4, 4), (2, 4), (2, 9), (2, 4), (0, 4)])
    bowtie = shapely.Polygon([(0, 0), (2, 2), (2, 0), (0, 2)])
    dup = shapely.Polygon([(0, 0), (5, 0), (5, 0), (5, 5), (0, 5)])
    polys = [star, holed, spiky, bowtie, dup, shapely.box(20, 0, 21, 1)]
    flags = shapely.is_valid(np.array(polys, dtype=object))
    assert flags.tolist() == [True, True, False, False, True, True]
    r0, r1 = BuildReport(), BuildReport()
    a = faces_from_polygons(polys, on_invalid="skip", report=r0)
    b = faces_from_polygons(polys, on_invalid="skip", report=r1, valid=flags)
    assert r0.built.tolist() == r1.built.tolist() == [0, 1, 2, 4, 5]
    assert r0.skipped == r1.skipped and list(r1.skipped) == [3]
    assert r0.repaired == r1.repaired == {2: 2, 4: 1}
    assert np.array_equal(a.areas, b.areas)
    with pytest.raises(ValueError, match="validity flags"):
        faces_from_polygons(polys, valid=flags[:2])
