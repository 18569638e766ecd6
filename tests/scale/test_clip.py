"""Road clipping's face boxes: one kernel pass, bit for bit ``np.minimum.at``'s."""

from __future__ import annotations

import numpy as np

import pgcad.build
from pgcad.geometry import face_corners
from pgcad.scale.clip import clip_faces, face_boxes


def _reference(faces: pgcad.ShapeList) -> np.ndarray:
    m, idx = faces.model, faces.indices
    out = np.empty((len(idx), 4))
    out[:, :2], out[:, 2:] = np.inf, -np.inf
    verts, ring_len, ring_face, _n = face_corners(m, idx)
    xy = m.pos.view()[verts][:, :2]
    owner = np.repeat(ring_face, ring_len)
    for j in range(2):
        np.minimum.at(out[:, j], owner, xy[:, j])
        np.maximum.at(out[:, 2 + j], owner, xy[:, j])
    return out


def test_face_boxes_are_those_of_minimum_at():
    rng = np.random.default_rng(3)
    pts, lens, polys = [], [], []
    for _ in range(50):
        k = int(rng.integers(3, 7))
        a = np.sort(rng.uniform(0, 2 * np.pi, k))
        c = np.round(rng.normal(size=2) * 3)  # centres near 0: boxes at 0.0 and -0.0
        ring = np.c_[c + np.c_[np.cos(a), np.sin(a)] * rng.uniform(1, 3), np.full(k, c[0])]
        ring[np.abs(ring) < 0.5] = -0.0
        pts.append(ring)
        lens.append(k)
        polys.append(1)
    faces = pgcad.build.faces_from_rings(np.concatenate(pts), lens, polys)
    got, want = face_boxes(faces), _reference(faces)
    assert got.shape == (50, 4)
    assert np.array_equal(got.view(np.uint64), want.view(np.uint64))
    sub = faces[np.array([5, 2, 2, 40])]  # any selection, repeats included
    assert np.array_equal(face_boxes(sub).view(np.uint64), _reference(sub).view(np.uint64))
    empty = face_boxes(faces[np.zeros(0, dtype=np.int64)])
    assert empty.shape == (0, 4)


def test_clip_faces_halves_tile_a_face():
    f = pgcad.build.faces_from_rings([[0, 0, 0], [10, 0, 0], [10, 2, 0], [0, 2, 0]], [4], [1])
    left, right = clip_faces(f, (-5, -5, 4, 5), "a"), clip_faces(f, (4, -5, 20, 5), "b")
    assert np.isclose(left.areas.sum() + right.areas.sum(), 20.0)
    assert face_boxes(left)[:, 2].max() <= 4.0 <= face_boxes(right)[:, 0].min()
