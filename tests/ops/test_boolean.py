"""Boolean with manifold3d: exact volumes, closed results, labels of the source faces."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import Boolean, GeometryError, ShapeType
from pgcad.build import faces_from_polygons

T = ShapeType


def _boxes(*polys, h=2.0):
    fp = faces_from_polygons(list(polys), labels=[{"Part": i} for i in range(len(polys))])
    return pgcad.FaceExtrusion("E", fp).set_value(h).apply().of_type(T.SHELL)


@pytest.mark.parametrize(
    ("op", "volume"), [("union", 14.0), ("difference", 6.0), ("intersection", 2.0)]
)
def test_two_overlapping_boxes(op, volume):
    with pgcad.Model():
        a, b = _boxes(shapely.box(0, 0, 2, 2), shapely.box(1, 1, 3, 3))
        out = Boolean("B", [a], op=op, other=b).apply()
        assert out[0] == a  # the operated original first, then the result
        s = out.of_type(T.SHELL).last
        assert s.is_closed
        assert s.volume == pytest.approx(volume, abs=1e-9)
        assert s.labels[-1]["Operation"] == "B"
        faces = s.faces
        assert set(faces.label_values("Operation").tolist()) == {"B"}
        # every face keeps the labels of the face it came from
        locs = set(faces.label_values("Location").tolist())
        assert locs == {"Top", "Bottom", "Side"}
        assert faces.areas.sum() == pytest.approx(s.area)
        # coplanar triangles of one source face are one face: top faces count
        tops = faces.labeled(Location="Top")
        assert len(tops) == (2 if op == "union" else 1)
        assert np.allclose(tops.normals, [0, 0, 1])


def test_difference_labels_the_cut_faces_with_the_cutter():
    with pgcad.Model():
        a, b = _boxes(shapely.box(0, 0, 2, 2), shapely.box(1, 1, 3, 3))
        s = Boolean("D", [a], op="difference", other=b).apply().of_type(T.SHELL).last
        parts = s.faces.label_values("Part").tolist()
        assert set(parts) == {0, 1}  # the notch walls come from b's side faces
        notch = s.faces.labeled(Part=1)
        assert len(notch) == 2 and notch.areas.sum() == pytest.approx(4.0)


def test_empty_intersection_and_errors():
    with pgcad.Model():
        a, b = _boxes(shapely.box(0, 0, 1, 1), shapely.box(5, 5, 6, 6))
        out = Boolean("I", [a], op="intersection", other=b).apply()
        assert len(out.of_type(T.SHELL)) == 1  # only the original
        with pytest.raises(ValueError, match="op is one of"):
            Boolean("X", [a], op="xor", other=b)
        with pytest.raises(ValueError, match="other"):
            Boolean("X", [a])
        open_shell = pgcad.Shell(list(b.faces)[:-1])
        with pytest.raises(GeometryError, match="not closed"):
            Boolean("X", [a], other=open_shell).apply()
