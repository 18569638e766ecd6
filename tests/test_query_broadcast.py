"""F expressions broadcast per shape: vectors against scalar columns, both orders, any size.

``F.normal * F.label("height")`` scales each face's normal by that face's height, whether the
list holds 1, 3 (as many shapes as vector components) or 10^5 faces. Each drawn expression is
checked against the same arithmetic written by hand on the raw arrays, and against its
value on one shape.
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from functools import lru_cache
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pgcad
from pgcad import F, ShapeList
from pgcad.build import faces_from_rings
from pgcad.query import Expr

N_MAX = 10**5


@lru_cache(maxsize=1)
def _faces() -> tuple[ShapeList, dict[str, np.ndarray]]:
    """10^5 triangles with varied normals, labelled per face (built once, in bulk)."""
    rng = np.random.default_rng(7)
    p0 = rng.uniform(-50, 50, (N_MAX, 3))
    u = rng.normal(size=(N_MAX, 3))
    v = rng.normal(size=(N_MAX, 3))
    pos = np.stack([p0, p0 + u, p0 + v], axis=1).reshape(-1, 3)
    faces = faces_from_rings(pos, np.full(N_MAX, 3), np.ones(N_MAX, np.int64), model=pgcad.Model())
    height = rng.uniform(0.5, 30.0, N_MAX)
    level = rng.integers(1, 6, N_MAX).astype(float)
    faces.add_label({"height": height, "level": level})
    raw = {
        "normal": faces.normals,
        "centroid": faces.centroids,
        "area": faces.areas,
        "height": height,
        "level": level,
    }
    return faces, raw


VECTORS = ("normal", "centroid")
SCALARS = ("area", "height", "level")


def _field(name: str) -> Expr:
    return F.label(name) if name in ("height", "level") else getattr(F, name)


ARITH: list[tuple[Callable[[Any, Any], Any], str]] = [
    (operator.add, "+"),
    (operator.sub, "-"),
    (operator.mul, "*"),
    (operator.truediv, "/"),
]
COMPARE: list[Callable[[Any, Any], Any]] = [
    operator.lt,
    operator.le,
    operator.gt,
    operator.ge,
    operator.eq,
    operator.ne,
]


@st.composite
def _vector_expr(draw: st.DrawFn, depth: int = 2) -> tuple[Expr, Callable[[dict], np.ndarray]]:
    """A vector expression (value (n, 3)) and its reference over the raw arrays."""
    kind = draw(st.sampled_from(["field", "vec*scal", "scal*vec", "vec+vec", "vec/scal", "const"]))
    if depth == 0 or kind == "field":
        name = draw(st.sampled_from(VECTORS))
        return _field(name), lambda r: r[name]
    if kind == "const":
        a, ra = draw(_vector_expr(depth=depth - 1))
        c = draw(st.sampled_from([[0.0, 0.0, 1.0], [1.0, -2.0, 0.5]]))
        op, _ = draw(st.sampled_from(ARITH[:3]))
        if draw(st.booleans()):
            return op(a, c), lambda r: op(ra(r), np.asarray(c))
        return op(c, a), lambda r: op(np.asarray(c), ra(r))
    v, rv = draw(_vector_expr(depth=depth - 1))
    if kind == "vec+vec":
        w, rw = draw(_vector_expr(depth=depth - 1))
        op, _ = draw(st.sampled_from(ARITH[:3]))
        return op(v, w), lambda r: op(rv(r), rw(r))
    s, rs = draw(_scalar_expr(depth=depth - 1))
    if kind == "vec*scal":
        return v * s, lambda r: rv(r) * rs(r)[:, None]
    if kind == "scal*vec":
        return s * v, lambda r: rs(r)[:, None] * rv(r)
    return v / s, lambda r: rv(r) / rs(r)[:, None]


@st.composite
def _scalar_expr(draw: st.DrawFn, depth: int = 2) -> tuple[Expr, Callable[[dict], np.ndarray]]:
    """A scalar expression (value (n,)) and its reference."""
    kind = draw(st.sampled_from(["field", "component", "arith", "const"]))
    if depth == 0 or kind == "field":
        name = draw(st.sampled_from(SCALARS))
        return _field(name), lambda r: r[name]
    if kind == "component":
        v, rv = draw(_vector_expr(depth=depth - 1))
        k = draw(st.integers(0, 2))
        return getattr(v, "xyz"[k]), lambda r: rv(r)[:, k]
    a, ra = draw(_scalar_expr(depth=depth - 1))
    op, _ = draw(st.sampled_from(ARITH))
    if kind == "const":
        c = draw(st.sampled_from([2.0, 0.5, -3.0]))
        if draw(st.booleans()):
            return op(a, c), lambda r: op(ra(r), c)
        return op(c, a), lambda r: op(c, ra(r))
    b, rb = draw(_scalar_expr(depth=depth - 1))
    return op(a, b), lambda r: op(ra(r), rb(r))


_sizes = st.one_of(st.sampled_from([1, 2, 3, 4, 20_000, N_MAX]), st.integers(1, N_MAX))


def _check(expr: Expr, ref: Callable[[dict], np.ndarray], n: int) -> None:
    faces, raw = _faces()
    sub = faces[:n]
    got = expr.evaluate(sub)
    with np.errstate(all="ignore"):
        want = ref({k: v[:n] for k, v in raw.items()})
    assert got.shape == want.shape, expr
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12, equal_nan=True)
    # one shape: the same row
    i = n // 2
    one = expr(sub[i])
    np.testing.assert_allclose(np.asarray(one, float), want[i], rtol=1e-12, equal_nan=True)


@settings(max_examples=60)
@given(_vector_expr(), _sizes)
def test_vector_expressions_broadcast_per_shape(drawn, n) -> None:  # type: ignore[no-untyped-def]
    expr, ref = drawn
    _check(expr, ref, n)


@settings(max_examples=60)
@given(_scalar_expr(), _sizes)
def test_scalar_expressions_broadcast_per_shape(drawn, n) -> None:  # type: ignore[no-untyped-def]
    expr, ref = drawn
    _check(expr, ref, n)


@settings(max_examples=40)
@given(_scalar_expr(depth=1), _scalar_expr(depth=1), st.sampled_from(COMPARE), _sizes)
def test_comparisons_broadcast(a, b, op, n) -> None:  # type: ignore[no-untyped-def]
    (ea, ra), (eb, rb) = a, b
    faces, raw = _faces()
    sub = faces[:n]
    r = {k: v[:n] for k, v in raw.items()}
    with np.errstate(all="ignore"):
        want = op(ra(r), rb(r))
    got = op(ea, eb).evaluate(sub)
    assert got.dtype == np.bool_ and (got == want).all()
    assert len(sub.where(op(ea, eb))) == int(want.sum())


@pytest.mark.parametrize("n", [1, 3, 20_000])
def test_normal_times_height_as_in_the_issue(n: int) -> None:
    """The reported case: ``F.normal * F.label("height")`` at 20,000 faces (and 3)."""
    faces, raw = _faces()
    sub = faces[:n]
    want = raw["normal"][:n] * raw["height"][:n, None]
    for expr in (F.normal * F.label("height"), F.label("height") * F.normal):
        np.testing.assert_allclose(expr.evaluate(sub), want, rtol=1e-12)
    # a constant vector against a per-shape scalar gives one vector per shape
    up = (F.label("height") * [0.0, 0.0, 1.0]).evaluate(sub)
    np.testing.assert_allclose(up[:, 2], raw["height"][:n])


def test_component_of_a_scalar_is_an_error() -> None:
    faces, _raw = _faces()
    with pytest.raises(TypeError, match="components need a vector expression"):
        F.area.x.evaluate(faces[:5])
    assert F.normal.x.evaluate(ShapeList()).shape == (0,)
