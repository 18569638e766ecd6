"""Roof heights: ``height`` is the highest roof point above the face, for every kind.

Property tests over random footprints (rectangles, L/T/U shapes, rectilinear unions,
star-shaped concave polygons, convex polygons, polygons with holes) and the real
footprints of the Helsinki extract: every roof tops out at ``height`` (never above, up to
a tiny relative tolerance, and above the face), and every roof shell is closed and
consistently oriented (checked on coordinates, not on the shell's flag) with a positive
volume.
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
import shapely
import shapely.affinity
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pgcad
from pgcad import ShapeType
from pgcad.build import faces_from_polygons
from pgcad.ops.base import PerShape
from pgcad.ops.roof import KINDS, Roof, RoofConstruction, skeleton_available
from pgcad.testing import (
    convex_polygons,
    lshape,
    rectilinear_polygons,
    star_polygons,
    tshape,
    ushape,
)
from tests.roofs.checks import check_roofs, find_data, roof_tops

pytestmark = pytest.mark.skipif(
    not skeleton_available(), reason="pgcad._core.skeleton_batch missing"
)

HELSINKI = find_data("helsinki_center.osm.pbf")
SHAPES = ["rect", "l", "t", "u", "rectilinear", "star", "convex", "holed"]


@st.composite
def footprint(draw) -> shapely.Polygon:  # type: ignore[no-untyped-def]
    """One footprint polygon (possibly invalid after rounding: filtered by the test),
    rotated and moved."""
    shape = draw(st.sampled_from(SHAPES))
    size = st.floats(0.5, 60)
    frac = st.floats(0.1, 0.9)
    if shape == "rect":
        ring = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float) * [draw(size), draw(size)]
        poly = shapely.Polygon(ring)
    elif shape in ("l", "t"):
        w, h = draw(st.floats(6, 40)), draw(st.floats(6, 40))
        make = lshape if shape == "l" else tshape
        poly = shapely.Polygon(make(w, h, w * draw(frac), h * draw(frac)))
    elif shape == "u":
        w, h = draw(st.floats(6, 40)), draw(st.floats(6, 40))
        poly = shapely.Polygon(ushape(w, h, w * draw(st.floats(0.05, 0.45)), h * draw(frac)))
    elif shape == "rectilinear":
        poly = shapely.Polygon(draw(rectilinear_polygons()))
    elif shape == "star":
        poly = shapely.Polygon(draw(star_polygons(max_vertices=16)))
    elif shape == "convex":
        poly = shapely.Polygon(draw(convex_polygons(max_vertices=12)))
    else:
        w, h = draw(size), draw(size)
        fx, fy = draw(st.floats(0.1, 0.7)), draw(st.floats(0.1, 0.7))
        x0, y0 = draw(st.floats(0.05, 0.95 - fx)), draw(st.floats(0.05, 0.95 - fy))
        hole = shapely.box(x0 * w, y0 * h, (x0 + fx) * w, (y0 + fy) * h)
        poly = shapely.box(0, 0, w, h).difference(hole)
    a = draw(st.floats(0, 2 * np.pi))
    c, s = np.cos(a), np.sin(a)
    dx, dy = draw(st.floats(-1000, 1000)), draw(st.floats(-1000, 1000))
    return shapely.affinity.affine_transform(poly, [c, -s, s, c, dx, dy])


def valid_polygons(polys: list[shapely.Polygon]) -> list[shapely.Polygon]:
    return [p for p in polys if p.geom_type == "Polygon" and p.is_valid and p.area > 0.1]


def _roofs(faces, values):  # type: ignore[no-untyped-def]
    op = RoofConstruction("R", faces).set_value(PerShape(values))
    return op.apply().of_type(ShapeType.SHELL)


@settings(max_examples=60, suppress_health_check=[HealthCheck.too_slow])
@given(
    polys=st.lists(footprint(), min_size=1, max_size=4),
    heights=st.lists(st.floats(0.05, 40), min_size=4, max_size=4),
    pitch=st.one_of(st.none(), st.floats(5, 80)),
    overhang=st.sampled_from([0.0, 0.0, 0.4]),
)
def test_every_kind_tops_out_at_its_height(polys, heights, pitch, overhang):
    polys = valid_polygons(polys)
    if not polys:
        return
    h = heights[: len(polys)]
    m = pgcad.Model()
    faces = faces_from_polygons(polys, model=m)
    for kind in KINDS:
        roofs = _roofs(faces, [Roof(kind, height=x, pitch=pitch, overhang=overhang) for x in h])
        check_roofs(m, faces, roofs, h)


@settings(max_examples=30, suppress_health_check=[HealthCheck.too_slow])
@given(polys=st.lists(footprint(), min_size=1, max_size=4), pitch=st.floats(5, 80))
def test_without_height_every_kind_is_closed_and_above_the_face(polys, pitch):
    polys = valid_polygons(polys)
    if not polys:
        return
    m = pgcad.Model()
    faces = faces_from_polygons(polys, model=m)
    for kind in KINDS:
        roofs = _roofs(faces, [Roof(kind, pitch=pitch)] * len(polys))
        check_roofs(m, faces, roofs, np.full(len(polys), np.inf))


@pytest.mark.skipif(HELSINKI is None, reason="helsinki_center.osm.pbf not found")
@pytest.mark.parametrize("kind", KINDS)
def test_real_footprints_top_out_at_their_height(kind):
    import pgcad.io.osm as osm

    m = pgcad.Model()
    faces = osm.read(HELSINKI, kinds=["building"], model=m).of_type(ShapeType.FACE)
    rng = np.random.default_rng(7)
    h = rng.uniform(0.5, 15.0, len(faces))
    over = np.where(rng.random(len(faces)) < 0.25, 0.5, 0.0)
    roofs = _roofs(faces, [Roof(kind, height=x, overhang=o) for x, o in zip(h, over, strict=True)])
    check_roofs(m, faces, roofs, h)
    # the top is the height asked for, not just below it
    top = roof_tops(m, faces.indices, roofs.indices)
    np.testing.assert_allclose(top, h, rtol=1e-9)
    print(f"\n{kind}: {len(roofs)} roofs, {Counter(map(str, roofs.label_values('RoofStatus')))}")
