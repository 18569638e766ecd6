"""Insert: assets of another model fitted into face scopes, with their labels and materials."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import GeometryError, Insert, ShapeType
from pgcad.assets import balcony, door, window_frame
from pgcad.build import faces_from_polygons

T = ShapeType


def _walls():
    fp = faces_from_polygons([shapely.box(0, 0, 10, 6)])
    box = pgcad.FaceExtrusion("E", fp).set_value(3.0).apply().of_type(T.SHELL)
    return box.unfold(T.FACE).labeled(Location="Side")


def test_stretch_fits_each_scope():
    with pgcad.Model() as m:
        walls = _walls()
        out = Insert("W", walls, window_frame(depth=0.1)).apply()
        shells = out.of_type(T.SHELL)
        assert len(shells) == 2 * len(walls)
        assert all(s.is_closed and s.volume > 0 for s in shells)
        assert shells.model is m
        for w in walls:
            mine = shells.labeled(InsertFace=w.index)
            lo, hi = mine.unfold(T.FACE).bbox
            # across and up the wall exactly; 0.1 m out along the outward normal
            n = np.asarray(w.normal)
            span = hi - lo
            assert span[2] == pytest.approx(3.0)
            assert float(np.abs(n) @ span) == pytest.approx(0.1)
            assert float((lo + hi) / 2 @ n - np.asarray(w.centroid) @ n) == pytest.approx(0.05)
        assert set(shells.label_values("Asset").tolist()) == {"WindowFrame"}
        assert {mat.name for mat in out.unfold(T.FACE).materials if mat} == {"frame"}


def test_keep_centres_the_asset_at_its_size():
    with pgcad.Model():
        walls = _walls()
        out = Insert("D", walls[:1], door(width=1.0, height=2.1), fit="keep").apply()
        lo, hi = out.of_type(T.SHELL).unfold(T.FACE).bbox
        assert hi[2] - lo[2] == pytest.approx(2.1)
        assert lo[2] == pytest.approx((3.0 - 2.1) / 2)
        assert {s.labels.get("Part") for s in out.of_type(T.SHELL)} == {"Panel", "Handle"}


def test_balcony_and_errors():
    with pgcad.Model():
        walls = _walls()
        out = Insert("B", walls[:1], balcony(width=2.0, depth=1.0)).apply()
        assert len(out.of_type(T.SHELL)) == 4
        assert all(s.is_closed for s in out.of_type(T.SHELL))
        with pytest.raises(ValueError, match="fit"):
            Insert("X", walls, window_frame(), fit="fill")
        with pytest.raises(GeometryError, match="non-empty"):
            Insert("X", walls, pgcad.ShapeList([]))


def test_placed_copies_match_the_generic_copy_and_share_the_pattern():
    from pgcad.copying import copy_shapes
    from pgcad.geometry import face_corners
    from pgcad.ops.insert import placed_copies

    asset = window_frame()  # two closed shells
    rng = np.random.default_rng(3)
    mats = np.tile(np.eye(4), (5, 1, 1))
    mats[:, :3, 3] = rng.uniform(-10, 10, (5, 3))
    mats[:, :3, :3] *= rng.uniform(0.5, 2.0, (5, 1, 3))
    for mirror in (False, True):
        if mirror:
            mats[2, 0, :3] *= -1  # one mirrored copy: the rings reversed
        m = asset.model
        nv0, ne0 = len(m.pos), len(m.ev)
        got = placed_copies(asset, mats)
        assert len(got) == 5 * len(asset) and all(s.is_closed for s in got)
        if not mirror:  # five copies of the asset's own points and edges
            per_v = (len(m.pos) - nv0) // 5
            assert len(m.pos) - nv0 == 5 * per_v and (len(m.ev) - ne0) % 5 == 0
        ref = copy_shapes(asset[np.tile(np.arange(len(asset)), 5)], np.repeat(mats, 2, axis=0))
        fg, fr = got.unfold(T.FACE), ref.unfold(T.FACE)
        np.testing.assert_allclose(fg.normals, fr.normals, atol=1e-9)
        np.testing.assert_allclose(fg.areas, fr.areas, rtol=1e-9)
        np.testing.assert_allclose(fg.centroids, fr.centroids, atol=1e-9)
        vg, lg, _f, _n = face_corners(m, fg.indices)
        vr, lr, _f, _n = face_corners(m, fr.indices)
        assert lg.tolist() == lr.tolist()
        np.testing.assert_allclose(m.pos.view()[vg], m.pos.view()[vr], atol=1e-9)
        assert np.allclose(got.volumes, ref.volumes) and (got.volumes > 0).all()


def test_insert_records_the_faces_it_placed_on():
    with pgcad.Model():
        walls = _walls()
        op = Insert("W", walls[1:3], window_frame(seated=True))
        shells = op.apply().of_type(T.SHELL)
        assert op.placed_on.tolist() == walls.indices[1:3].tolist()
        assert shells.label_values("InsertFace").astype(int).tolist() == op.placed_on.tolist()
