"""Vectorized field expressions: ``pgcad.F``.

``F.area > 10``, ``(F.label("Location") == "Side") & (F.normal.z < 0.1)``: an
expression is evaluated column-wise over a whole :class:`~pgcad.ShapeList` with
numpy, and can be used wherever a per-shape callable is accepted (``where``,
``set_condition``, ``set_value``). Called on one shape it gives that shape's value.
"""

from __future__ import annotations

import operator
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from pgcad import measure

if TYPE_CHECKING:
    from pgcad.shapelist import ShapeList
    from pgcad.topology.shape import Shape

__all__ = ["Expr", "F", "per_shape_broadcast"]


def _arr(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return x
    if hasattr(x, "__array__") and not isinstance(x, str | bytes):
        return np.asarray(x)
    return x


class Expr:
    """A vectorized per-shape expression. Build them from :data:`F`.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import F, ShapeList, Vertex
    >>> vs = ShapeList([Vertex(x, 0, 0) for x in range(4)])
    >>> (F.centroid.x * 2 + 1).evaluate(vs).tolist()
    [1.0, 3.0, 5.0, 7.0]
    >>> ((F.centroid.x > 0) & ~(F.centroid.x > 2)).evaluate(vs).tolist()
    [False, True, True, False]
    """

    def evaluate(self, shapes: ShapeList) -> NDArray:
        """One value (or row) per shape.

        Examples
        --------
        >>> import pgcad
        >>> from pgcad import F
        >>> vs = pgcad.ShapeList([pgcad.Vertex(x, 0) for x in range(3)])
        >>> F.centroid.evaluate(vs).shape, F.centroid.x.evaluate(vs).tolist()  # (n, 3), (n,)
        ((3, 3), [0.0, 1.0, 2.0])
        """
        raise NotImplementedError

    def __call__(self, shape: Shape) -> Any:
        v = self.evaluate(shape.as_list())[0]
        return v.item() if isinstance(v, np.generic) else v

    def __bool__(self) -> bool:
        raise TypeError("an F expression has no truth value: combine with & | ~, not and/or/not")

    # arithmetic and comparison build new expressions
    def _bin(self, other: Any, op: Callable[[Any, Any], Any], name: str, rev: bool = False) -> Expr:
        return _Bin(op, other, self, name) if rev else _Bin(op, self, other, name)

    def __add__(self, o: Any) -> Expr:
        return self._bin(o, operator.add, "+")

    def __radd__(self, o: Any) -> Expr:
        return self._bin(o, operator.add, "+", True)

    def __sub__(self, o: Any) -> Expr:
        return self._bin(o, operator.sub, "-")

    def __rsub__(self, o: Any) -> Expr:
        return self._bin(o, operator.sub, "-", True)

    def __mul__(self, o: Any) -> Expr:
        return self._bin(o, operator.mul, "*")

    def __rmul__(self, o: Any) -> Expr:
        return self._bin(o, operator.mul, "*", True)

    def __truediv__(self, o: Any) -> Expr:
        return self._bin(o, operator.truediv, "/")

    def __rtruediv__(self, o: Any) -> Expr:
        return self._bin(o, operator.truediv, "/", True)

    def __pow__(self, o: Any) -> Expr:
        return self._bin(o, operator.pow, "**")

    def __neg__(self) -> Expr:
        return _Unary(operator.neg, self, "-")

    def __abs__(self) -> Expr:
        return _Unary(np.abs, self, "abs")

    def __lt__(self, o: Any) -> Expr:
        return self._bin(o, operator.lt, "<")

    def __le__(self, o: Any) -> Expr:
        return self._bin(o, operator.le, "<=")

    def __gt__(self, o: Any) -> Expr:
        return self._bin(o, operator.gt, ">")

    def __ge__(self, o: Any) -> Expr:
        return self._bin(o, operator.ge, ">=")

    def __eq__(self, o: Any) -> Expr:  # type: ignore[override]
        return self._bin(o, operator.eq, "==")

    def __ne__(self, o: Any) -> Expr:  # type: ignore[override]
        return self._bin(o, operator.ne, "!=")

    def __and__(self, o: Any) -> Expr:
        return self._bin(o, np.logical_and, "&")

    def __rand__(self, o: Any) -> Expr:
        return self._bin(o, np.logical_and, "&", True)

    def __or__(self, o: Any) -> Expr:
        return self._bin(o, np.logical_or, "|")

    def __ror__(self, o: Any) -> Expr:
        return self._bin(o, np.logical_or, "|", True)

    def __invert__(self) -> Expr:
        return _Unary(np.logical_not, self, "~")

    __hash__ = object.__hash__

    # vector helpers
    @property
    def x(self) -> Expr:
        """First component of a vector expression."""
        return _Component(self, 0)

    @property
    def y(self) -> Expr:
        """Second component of a vector expression."""
        return _Component(self, 1)

    @property
    def z(self) -> Expr:
        """Third component of a vector expression."""
        return _Component(self, 2)

    def dot(self, v: Any) -> Expr:
        """Row-wise dot product of a vector expression with a vector.

        Examples
        --------
        >>> import pgcad
        >>> from pgcad import F
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
        ...                           closed=True))
        >>> F.normal.dot((0, 0, 1)).evaluate(pgcad.ShapeList([f])).tolist()
        [1.0]
        """
        return _Fn(lambda a: a @ np.asarray(v, dtype=float), self, "dot")

    def is_close(self, v: Any, tol: float = 1e-6) -> Expr:
        """Whether each row is within ``tol`` of ``v`` (scalars or vectors).

        Examples
        --------
        >>> import pgcad
        >>> from pgcad import F
        >>> vs = pgcad.ShapeList([pgcad.Vertex(x, 0) for x in (0, 1e-9, 1)])
        >>> F.centroid.x.is_close(0).evaluate(vs).tolist()
        [True, True, False]
        >>> F.centroid.is_close((1, 0, 0)).evaluate(vs).tolist()
        [False, False, True]
        """
        target = np.asarray(v, dtype=float)

        def close(a: NDArray) -> NDArray:
            d = np.abs(np.asarray(a, dtype=float) - target)
            return (d <= tol).all(axis=-1) if d.ndim > 1 else d <= tol

        return _Fn(close, self, "is_close")

    def isin(self, values: Iterable[Any]) -> Expr:
        """Whether each value is one of ``values``.

        Examples
        --------
        >>> import pgcad
        >>> from pgcad import F
        >>> vs = pgcad.ShapeList([pgcad.Vertex(x, 0) for x in range(4)])
        >>> F.centroid.x.isin([1, 3]).evaluate(vs).tolist()
        [False, True, False, True]
        """
        vals = list(values)
        return _Fn(
            lambda a: np.isin(np.asarray(a, dtype=object), np.array(vals, dtype=object)),
            self,
            "isin",
        )

    def __repr__(self) -> str:
        return f"<F expression {self._text()}>"

    def _text(self) -> str:
        return "?"


def _eval(x: Any, shapes: ShapeList) -> Any:
    return x.evaluate(shapes) if isinstance(x, Expr) else _arr(x)


def per_shape_broadcast(a: Any, a_per_shape: bool, b: Any, b_per_shape: bool) -> tuple[Any, Any]:
    """Align two operands of a binary expression shape by shape.

    A per-shape operand (an expression's value) has one row per shape: ``(n,)`` for a
    scalar, ``(n, k)`` for a vector. A constant is a scalar or one ``(k,)`` vector for every
    shape. A per-shape scalar meeting a vector (per-shape or constant) becomes ``(n, 1)``,
    so that it scales each shape's row, at every ``n`` (also ``n == k``).

    Examples
    --------
    >>> normals, heights = np.eye(3), np.array([1.0, 2.0, 3.0])
    >>> a, b = per_shape_broadcast(normals, True, heights, True)
    >>> (a * b).tolist()
    [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]]
    >>> a, b = per_shape_broadcast(heights, True, [0.0, 0.0, 1.0], False)
    >>> (a * b).shape
    (3, 3)
    """
    na, nb = np.ndim(a), np.ndim(b)
    if a_per_shape and na == 1 and (nb == 2 or (nb == 1 and not b_per_shape)):
        a = np.asarray(a)[:, None]
    elif b_per_shape and nb == 1 and (na == 2 or (na == 1 and not a_per_shape)):
        b = np.asarray(b)[:, None]
    return a, b


class _Bin(Expr):
    __slots__ = ("a", "b", "name", "op")

    def __init__(self, op: Callable[[Any, Any], Any], a: Any, b: Any, name: str) -> None:
        self.op, self.a, self.b, self.name = op, a, b, name

    def evaluate(self, shapes: ShapeList) -> NDArray:
        a, b = _eval(self.a, shapes), _eval(self.b, shapes)
        a, b = per_shape_broadcast(a, isinstance(self.a, Expr), b, isinstance(self.b, Expr))
        with np.errstate(invalid="ignore", divide="ignore"):
            out = self.op(a, b)
        return np.asarray(out)

    def _text(self) -> str:
        t = lambda x: x._text() if isinstance(x, Expr) else repr(x)  # noqa: E731
        return f"({t(self.a)} {self.name} {t(self.b)})"


class _Unary(Expr):
    __slots__ = ("a", "name", "op")

    def __init__(self, op: Callable[[Any], Any], a: Expr, name: str) -> None:
        self.op, self.a, self.name = op, a, name

    def evaluate(self, shapes: ShapeList) -> NDArray:
        return np.asarray(self.op(self.a.evaluate(shapes)))

    def _text(self) -> str:
        return f"{self.name}{self.a._text()}"


class _Fn(_Unary):
    def _text(self) -> str:
        return f"{self.a._text()}.{self.name}(...)"


class _Component(Expr):
    __slots__ = ("a", "k")

    def __init__(self, a: Expr, k: int) -> None:
        self.a, self.k = a, k

    def evaluate(self, shapes: ShapeList) -> NDArray:
        v = self.a.evaluate(shapes)
        if v.ndim != 2:
            if not len(v):
                return np.zeros(0)
            raise TypeError(
                f"{self._text()}: components need a vector expression; "
                f"{self.a._text()} has one value per shape"
            )
        return v[:, self.k]

    def _text(self) -> str:
        return f"{self.a._text()}.{'xyz'[self.k]}"


class _Field(Expr):
    __slots__ = ("fn", "name")

    def __init__(self, name: str, fn: Callable[[ShapeList], NDArray]) -> None:
        self.name, self.fn = name, fn

    def evaluate(self, shapes: ShapeList) -> NDArray:
        if not len(shapes):
            return np.zeros(0)
        return self.fn(shapes)

    def _text(self) -> str:
        return f"F.{self.name}"


class _LabelField(Expr):
    """The most recent value of one label key (NaN or None where absent)."""

    __slots__ = ("key",)

    def __init__(self, key: str) -> None:
        self.key = key

    def evaluate(self, shapes: ShapeList) -> NDArray:
        if not len(shapes):
            return np.zeros(0)
        return shapes.model.labels.values(shapes.types, shapes.indices, self.key)

    def __eq__(self, o: Any) -> Expr:  # type: ignore[override]
        if isinstance(o, Expr):
            return super().__eq__(o)
        return _LabelEq(self.key, o)

    def __ne__(self, o: Any) -> Expr:  # type: ignore[override]
        if isinstance(o, Expr):
            return super().__ne__(o)
        return ~_LabelEq(self.key, o)

    __hash__ = Expr.__hash__

    def exists(self) -> Expr:
        """Whether the shape has a label with this key."""
        key = self.key
        return _Field(
            f"label({key!r}).exists()",
            lambda s: s.model.labels.latest(s.types, s.indices, key)[1],
        )

    def _text(self) -> str:
        return f"F.label({self.key!r})"


class _LabelEq(Expr):
    __slots__ = ("key", "value")

    def __init__(self, key: str, value: Any) -> None:
        self.key, self.value = key, value

    def evaluate(self, shapes: ShapeList) -> NDArray:
        if not len(shapes):
            return np.zeros(0, dtype=bool)
        return shapes.model.labels.equals(shapes.types, shapes.indices, self.key, self.value)

    def _text(self) -> str:
        return f"(F.label({self.key!r}) == {self.value!r})"


def _scope_sizes(s: ShapeList) -> NDArray:
    from pgcad.scope import scopes

    return scopes(s)[2]


class _FieldNamespace:
    """The namespace of fields: ``F.area``, ``F.normal``, ``F.label("Key")``, ...

    Examples
    --------
    >>> from pgcad import F
    >>> F.area > 3
    <F expression (F.area > 3)>
    """

    area = _Field("area", lambda s: measure.areas(s.model, s.types, s.indices))
    normal = _Field("normal", lambda s: measure.normals(s.model, s.types, s.indices))
    centroid = _Field("centroid", lambda s: measure.centroids(s.model, s.types, s.indices))
    length = _Field("length", lambda s: measure.lengths(s.model, s.types, s.indices))
    volume = _Field("volume", lambda s: measure.volumes(s.model, s.types, s.indices))
    type = _Field("type", lambda s: s.types.astype(np.int64))
    index = _Field("index", lambda s: s.indices)
    size = _Field("size", _scope_sizes)

    @staticmethod
    def label(key: str) -> _LabelField:
        """The most recent value of label ``key`` per shape."""
        return _LabelField(key)

    @staticmethod
    def neighbor_count(distance: float, type: Any = None) -> Expr:
        """Number of shapes (of ``type``, default the shape's own) within ``distance``."""
        from pgcad.spatial import neighbor_counts

        return _Field(f"neighbor_count({distance!r})", lambda s: neighbor_counts(s, distance, type))

    @staticmethod
    def const(value: Any) -> Expr:
        """A constant, broadcast to every shape."""
        return _Field(repr(value), lambda s: np.full(len(s), value))

    @staticmethod
    def apply(fn: Callable[[Any], Any]) -> Expr:
        """Wrap a per-shape Python callable as an expression (slow path)."""
        return _Field(getattr(fn, "__name__", "fn"), lambda s: np.asarray([fn(x) for x in s]))

    def __repr__(self) -> str:
        return "F"


F = _FieldNamespace()
