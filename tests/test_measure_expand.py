"""measure.expand on mixed selections: the same sub-shapes, in the same order, as
expanding every shape on its own and concatenating (the scatter path has no sort)."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import pgcad
from pgcad.build import faces_from_polygons
from pgcad.measure import expand

T = pgcad.ShapeType


def _pool() -> pgcad.ShapeList:
    with pgcad.Model():
        polys = [shapely.box(3 * i, 0, 3 * i + 2, 2) for i in range(4)]
        polys.append(shapely.box(20, 0, 30, 10).difference(shapely.box(22, 2, 24, 4)))
        fp = faces_from_polygons(polys)
        sh = pgcad.FaceExtrusion("E", fp).set_value(3.0).apply()
        shells = sh.of_type(T.SHELL)
        comp = pgcad.Compound([*shells[:2], *fp[:2]])
        return (
            sh + fp + shells.unfold(T.EDGE)[:8] + shells.unfold(T.WIRE)[:6]
            + shells.unfold(T.VERTEX)[:4] + pgcad.ShapeList([comp])
        )  # fmt: skip


POOL = _pool()


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(0, len(POOL) - 1), max_size=40), st.integers(0, 6))
def test_mixed_expand_equals_one_by_one(picks: list[int], target: int) -> None:
    sub = POOL[np.array(picks, dtype=np.int64)]
    m = POOL.model
    got, owner = expand(m, sub.types, sub.indices, target)
    want, want_owner = [], []
    for pos, (t, i) in enumerate(zip(sub.types.tolist(), sub.indices.tolist(), strict=True)):
        one, _o = expand(m, np.array([t], np.int8), np.array([i]), target)
        want.extend(one.tolist())
        want_owner.extend([pos] * len(one))
    assert got.tolist() == want
    assert owner.tolist() == want_owner
