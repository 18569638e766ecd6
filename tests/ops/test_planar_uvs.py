"""pgcad._core.planar_uvs (TextureMapping's one-tile path) against face_plane_coords
divided by the tile: the same bits on the faces of an LoD3 city (walls with holes,
reveals, roofs)."""

from __future__ import annotations

import numpy as np

import pgcad.data
from pgcad import ShapeType, _core
from pgcad.city import run
from pgcad.city.generate import DEMO_CENTRE, square_bbox
from pgcad.city.recipes.detail import recipe
from pgcad.geometry import face_plane_coords


def test_planar_uvs_are_the_plane_coordinates_divided() -> None:
    city, _ = run(pgcad.data.demo_path(), None, recipe=recipe, bbox=square_bbox(DEMO_CENTRE, 1))
    m = city.shapes.model
    faces = city.shapes.of_type(ShapeType.SHELL).unfold(ShapeType.FACE).indices[::-1].copy()
    assert len(faces) > 1000
    _cf, _st, uv, _fr = face_plane_coords(m, faces)
    for tile in ((4.0, 4.0), (2.0, 3.5)):
        got = _core.planar_uvs(
            m.f_woff.view(), m.f_w.view(), m.w_voff.view(), m.w_v.view(),
            m.pos.view().reshape(-1), m.f_normal.view().reshape(-1), faces, *tile,
        ).reshape(-1, 2)  # fmt: skip
        want = np.stack([uv[:, 0] / tile[0], uv[:, 1] / tile[1]], 1)
        assert got.tobytes() == want.tobytes()
