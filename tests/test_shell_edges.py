"""The pure-Python shell checks for a few faces give the numpy path's verdicts."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pgcad
import pgcad.geometry as geometry
from pgcad import Face, FaceExtrusion, ShapeType, Vertex, Wire
from pgcad.topology.face import reversed_face


def _both(fn, *args):
    fast = fn(*args)
    with pytest.MonkeyPatch.context() as m:
        m.setattr(geometry, "SMALL_FACES", -1)
        slow = fn(*args)
    return fast, slow


@settings(max_examples=150, deadline=None)
@given(
    st.lists(st.tuples(st.integers(-3, 3), st.integers(-3, 3)), min_size=1, max_size=3),
    st.lists(st.integers(0, 40), max_size=12),
    st.lists(st.booleans(), min_size=16, max_size=16),
    st.floats(1e-3, 1e6),
)
def test_small_path_equals_numpy_path(offsets, drop, flip, scale):
    with pgcad.Model() as m:
        faces = []
        for dx, dy in offsets:  # unit boxes, possibly touching or overlapping
            x, y = dx * scale, dy * scale
            f = Face(
                Wire(
                    [Vertex(x, y), Vertex(x + scale, y), Vertex(x + scale, y + scale)],
                    closed=True,
                )
            )
            shell = FaceExtrusion("E", [f]).set_value(scale).apply().of_type(ShapeType.SHELL)
            faces += list(shell.first.faces)
        faces = [f for i, f in enumerate(faces) if i not in drop] or faces[:1]
        faces = [reversed_face(f) if flip[i % 16] else f for i, f in enumerate(faces)]
        idx = np.array([f.index for f in faces])
        fast, slow = _both(geometry.face_components, m, idx)
        assert fast.tolist() == slow.tolist()
        # three copies of the shell: one checked alone (the small path), two together
        # (the numpy path; closedness is cached per shell, so each copy is checked once)
        a, b, c = (m.add_shells(np.array([len(idx)]), idx) for _ in range(3))
        alone = geometry.shells_closed(m, np.array([a]))
        together = geometry.shells_closed(m, np.array([b, c]))
        assert [alone[0]] * 2 == together.tolist()


def test_shell_of_a_box_built_by_hand_is_closed_and_connected():
    with pgcad.Model():
        v = [Vertex(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
        quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
        faces = [Face(Wire([v[i] for i in q], closed=True)) for q in quads]
        s = pgcad.Shell(faces)
        assert s.is_closed and s.volume == pytest.approx(1.0)
        with pytest.raises(pgcad.GeometryError, match="edge-connected"):
            far = Face(Wire([Vertex(5, 5), Vertex(6, 5), Vertex(5, 6)], closed=True))
            pgcad.Shell([*faces, far])
