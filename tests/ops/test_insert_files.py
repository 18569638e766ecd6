"""Insert from asset files (.obj, .glb) and the OBJ reader behind it."""

from __future__ import annotations

import numpy as np
import pytest

import pgcad
import pgcad.io
from pgcad import Insert, ShapeType
from pgcad.assets import door, window_frame
from pgcad.io.obj_read import read as read_obj

T = ShapeType


def _wall(m):
    return pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0, 0), pgcad.Vertex(2, 0, 0),
                                  pgcad.Vertex(2, 0, 1.5), pgcad.Vertex(0, 0, 1.5)],
                                 closed=True))  # fmt: skip


@pytest.mark.parametrize("suffix", [".obj", ".glb", ".gltf"])
def test_insert_from_a_file_matches_insert_from_shapes(tmp_path, suffix):
    asset = window_frame()
    path = pgcad.io.write(tmp_path / f"frame{suffix}", asset)
    with pgcad.Model() as m:
        wall = _wall(m)
        a = Insert("Win", [wall], asset).apply().of_type(T.SHELL)
        b = Insert("Win", [wall], path).apply().of_type(T.SHELL)
        assert len(a) == len(b) == 2
        assert b.volumes.sum() == pytest.approx(a.volumes.sum(), rel=1e-6)
        lo_a, hi_a = a.unfold(T.FACE).bbox
        lo_b, hi_b = b.unfold(T.FACE).bbox
        np.testing.assert_allclose(lo_b, lo_a, atol=1e-5)
        np.testing.assert_allclose(hi_b, hi_a, atol=1e-5)
        assert all(s.is_closed for s in b)
        assert set(b.label_values("Operation").tolist()) == {"Win"}


def test_obj_reader_round_trip_labels_and_colours(tmp_path):
    d = door()
    path = pgcad.io.write(tmp_path / "door.obj", d)
    back = pgcad.io.read(path)
    assert len(back) == len(d)
    assert all(s.is_closed for s in back)
    assert back.volumes.sum() == pytest.approx(d.volumes.sum(), rel=1e-6)
    assert "Asset" in back.first.labels[-1] or "Name" in back.first.labels[-1]
    mats = {mat.name for mat in back.model.materials}
    assert mats >= {mat.name for mat in d.model.materials if mat is not None} - {""}


def test_obj_reader_groups_negative_indices_and_bad_faces(tmp_path):
    p = tmp_path / "t.obj"
    p.write_text(
        "# two triangles in two groups, negative indices, one broken face\n"
        "v 0 0 0\nv 1 0 0\nv 0 1 0\no first\nf 1 2 3\n"
        "v 5 0 0\nv 6 0 0\nv 5 1 0\ng second\nf -3/1 -2/2 -1/3\nf 1 99 2\n"
    )
    rep = pgcad.io.report.ImportReport("t.obj")
    shells = read_obj(p, y_up=False, report=rep)
    assert len(shells) == 2
    assert shells.label_values("Name").tolist() == ["first", "second"]
    assert shells.unfold(T.FACE).areas.tolist() == [0.5, 0.5]
    assert any("bad face" in str(e) for e in rep.entries)
    # Y up (the default): (x, y, z) -> (x, -z, y), the triangle stands in the x-z plane
    up = read_obj(p)
    assert np.allclose(up.model.pos.view()[:, 1], 0.0)


def test_insert_from_an_unknown_suffix_or_an_empty_file_is_refused(tmp_path):
    bad = tmp_path / "a.stl"
    bad.write_text("solid x\nendsolid x\n")
    with pgcad.Model() as m, pytest.raises(pgcad.GeometryError, match="no asset reader"):
        Insert("I", [_wall(m)], bad)
    empty = tmp_path / "e.obj"
    empty.write_text("# nothing\nv 0 0 0\n")
    with pgcad.Model() as m, pytest.raises(pgcad.FormatError, match="no face"):
        Insert("I", [_wall(m)], empty)
