"""F expressions evaluate column-wise and agree with per-shape callables."""

from __future__ import annotations

import numpy as np
import pytest

import pgcad
from pgcad import F, ShapeList, ShapeType


@pytest.fixture
def shells(model):
    from tests.conftest import SAMPLES

    faces = ShapeList([SAMPLES[k]() for k in sorted(SAMPLES)])
    return pgcad.FaceExtrusion("E", faces).set_value(F.area / 10).apply()


def test_expressions_match_callables(shells):
    faces = shells.unfold(ShapeType.FACE)
    exprs = [
        (F.area > 5, lambda f: f.area > 5),
        (
            (F.normal.z > 0.5) & (F.label("Location") == "Top"),
            lambda f: f.normal.z > 0.5 and f.labels.get("Location") == "Top",
        ),
        (
            ~(F.label("Location") == "Side") | (F.area < 1),
            lambda f: f.labels.get("Location") != "Side" or f.area < 1,
        ),
        (F.label("RingNumber") == 1, lambda f: f.labels.get("RingNumber") == 1),
        (F.centroid.x * 2 - 1 > F.centroid.y, lambda f: f.centroid.x * 2 - 1 > f.centroid.y),
        (F.type == ShapeType.FACE, lambda f: True),
    ]
    for expr, fn in exprs:
        assert faces.where(expr) == faces.where(fn), expr


def test_expression_on_one_shape_and_bool_is_an_error(shells):
    shell = shells.of_type(ShapeType.SHELL).first
    assert F.volume(shell) == pytest.approx(shell.volume)
    with pytest.raises(TypeError, match=r"& \| ~"):
        bool(F.area > 1)
    with pytest.raises(TypeError):
        _ = (F.area > 1) and (F.area < 3)


def test_vector_fields(shells):
    faces = shells.unfold(ShapeType.FACE)
    assert (F.normal.dot((0, 0, 1)) > 0.99).evaluate(faces).sum() > 0
    assert np.allclose(F.centroid.evaluate(faces), faces.centroids)
    assert F.normal.is_close((0, 0, 1)).evaluate(faces).any()
    assert F.label("Location").isin(["Top", "Bottom"]).evaluate(faces).sum() == 2 * len(
        shells.of_type(ShapeType.SHELL)
    )
