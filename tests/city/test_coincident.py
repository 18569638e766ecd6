"""Coincident wall pieces pushed back into their building (pgcad.city.recipes.coincident)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import ShapeType
from pgcad.build import faces_from_polygons
from pgcad.city.recipes.coincident import push_back, recess_fits
from pgcad.geometry import shell_defect

T = ShapeType


def _box(poly, h=6.0, bid="a"):
    fp = faces_from_polygons([poly], labels=[{"BuildingId": bid}])
    shell = pgcad.FaceExtrusion("E", fp).set_value(h).apply().of_type(T.SHELL)
    return fp, shell, shell.unfold(T.FACE).labeled(Location="Side")


def test_push_back_keeps_the_shell_closed_and_faces_the_recess():
    with pgcad.Model():
        _fp, _shell, walls = _box(shapely.box(0, 0, 10, 8))
        front = walls[np.flatnonzero(np.abs(walls.normals[:, 1] + 1) < 1e-9)]  # y = 0
        assert len(front) == 1
        out = push_back(front, 0.7, 0.05, 0.75, "Back")
        assert len(out) == 1
        s = out.first
        assert s.is_closed and shell_defect(s.model, s.index) is None
        recess = (10 - 1.5) * (6 - 0.1) * 0.7
        assert s.volume == pytest.approx(10 * 8 * 6 - recess)
        faces = s.faces.labeled(Operation="Back")
        loc = np.asarray(faces.label_values("Location"), dtype=object)
        assert sorted(loc.tolist()) == ["Back", "Frame", "Reveal", "Reveal", "Reveal", "Reveal"]
        assert set(faces.label_values("SemanticType").tolist()) == {"WallSurface"}
        back = faces[np.flatnonzero(loc == "Back")].first
        assert np.allclose(back.normal, [0, -1, 0]) and back.centroid[1] == pytest.approx(0.7)
        frame = faces[np.flatnonzero(loc == "Frame")].first
        assert len(frame.wires) == 2 and frame.area == pytest.approx(60 - 8.5 * 5.9)
        # every reveal faces into the recess: towards the recess' axis
        mid = np.array([5.0, 0.35, 3.0])
        for r in faces[np.flatnonzero(loc == "Reveal")]:
            assert np.dot(r.normal, mid - r.centroid) > 0


def test_recess_fits_the_footprint():
    """An L-shaped building: a recess behind the wall of its short arm would leave the
    footprint (the arm is 0.5 m deep) and is refused; the long wall's fits."""
    with pgcad.Model():
        ell = shapely.Polygon([(0, 0), (12, 0), (12, 0.5), (4, 0.5), (4, 8), (0, 8)])
        fp, _shell, walls = _box(ell)
        fits = recess_fits(walls, fp, 0.7, 0.75)
        n = walls.normals
        south = np.abs(n[:, 1] + 1) < 1e-9  # y = 0: 12 m long, behind it 0.5 m at x > 4
        west = np.abs(n[:, 0] + 1) < 1e-9  # x = 0: 8 m, 4 m deep behind
        assert south.sum() == 1 and west.sum() == 1
        assert not fits[south].any() and fits[west].all()
        # no footprint for the building: nothing fits
        other = faces_from_polygons([ell], labels=[{"BuildingId": "b"}])
        assert not recess_fits(walls, other, 0.7, 0.75).any()
