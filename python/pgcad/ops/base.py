"""The Operation base class: a tag, input shapes, a condition and a value."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any, ClassVar, Self

import numpy as np
from numpy.typing import NDArray

from pgcad.query import Expr
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType
from pgcad.topology.shape import Shape

__all__ = ["ConstantValue", "Operation", "PerShape"]


class PerShape:
    """Explicit per-shape values: one entry per input shape of the operation, in order.

    The fast path when values were computed in bulk (e.g. from label arrays): no
    callable runs per shape. Entries of shapes the operation ignores are never used.

    Examples
    --------
    >>> import pgcad
    >>> vs = [pgcad.Face(pgcad.Wire([pgcad.Vertex(x, 0), pgcad.Vertex(x + 1, 0),
    ...                             pgcad.Vertex(x, 1)], closed=True)) for x in (0, 5)]
    >>> out = pgcad.FaceExtrusion("E", vs).set_value(PerShape([1.0, 3.0])).apply()
    >>> out.of_type(pgcad.ShapeType.SHELL).volumes.tolist()
    [0.5, 1.5]
    """

    __slots__ = ("values",)

    def __init__(self, values: Any) -> None:
        self.values = values


class Operation:
    """A modeling operation acting on a set of shapes.

    An operation acts on the shapes of the kinds it handles that meet its
    condition, with a value that may be a constant, a per-shape callable or an
    ``F`` expression. It never changes its input geometry, and every shape it
    creates carries a label with ``Operation=<tag>`` plus the operation's keys.

    Parameters
    ----------
    tag : str
        The name written into ``Operation`` labels.
    shapes : iterable of Shape
        Input shapes (a ShapeList or any iterable).

    Examples
    --------
    >>> import pgcad
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
    ...                closed=True))
    >>> op = pgcad.FaceExtrusion("Extr1", [f]).set_condition(pgcad.F.area > 0.1).set_value(2.0)
    >>> out = op.apply()
    >>> len(out.of_type(pgcad.ShapeType.SHELL)), out.last.labels[-1]["Operation"]
    (1, 'Extr1')
    """

    #: Shape types the operation acts on (None: all).
    acts_on: ClassVar[tuple[ShapeType, ...] | None] = None
    #: Whether ``apply`` returns the operated originals before the created shapes.
    returns_originals: ClassVar[bool] = True
    #: The value used when ``set_value`` was never called.
    default_value: ClassVar[Any] = None

    def __init__(self, tag: str, shapes: Iterable[Shape] | ShapeList) -> None:
        if not isinstance(tag, str) or not tag:
            raise ValueError("an Operation needs a non-empty string tag")
        self.tag = tag
        self.shapes = shapes if isinstance(shapes, ShapeList) else ShapeList(shapes)
        self._condition: Callable[[Any], Any] | Expr | None = None
        self._value: Any = self.default_value
        self.inherit_labels = True

    def set_condition(self, condition: Callable[[Any], Any] | Expr | None) -> Self:
        """Only act on shapes for which ``condition`` holds (callable or ``F`` expression).

        Examples
        --------
        >>> import pgcad
        >>> V = pgcad.Vertex
        >>> big = pgcad.Face(pgcad.Wire([V(0, 0), V(2, 0), V(0, 2)], closed=True))
        >>> small = pgcad.Face(pgcad.Wire([V(5, 0), V(6, 0), V(5, 1)], closed=True))
        >>> op = pgcad.FaceExtrusion("E", [big, small]).set_value(1.0)
        >>> op.set_condition(pgcad.F.area > 1).selection().tolist()
        [True, False]
        >>> op.set_condition(lambda f: f.centroid.x > 4).selection().tolist()
        [False, True]
        """
        if condition is not None and not (callable(condition) or isinstance(condition, Expr)):
            raise TypeError("a condition is a callable or an F expression")
        self._condition = condition
        return self

    def set_value(self, value: Any) -> Self:
        """The operation's parameter: a constant, a per-shape callable or an ``F`` expression.

        Examples
        --------
        >>> import pgcad
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0), pgcad.Vertex(2, 2),
        ...                           pgcad.Vertex(0, 2)], closed=True))
        >>> for value in (3.0, pgcad.F.area / 2, lambda face: 2 * face.area):  # 12, 8, 32 m³
        ...     out = pgcad.FaceExtrusion("E", [f]).set_value(value).apply()
        ...     print(out.of_type(pgcad.ShapeType.SHELL).volumes.tolist())
        [12.0]
        [8.0]
        [32.0]
        """
        self._value = value
        return self

    def selection(self) -> NDArray[np.bool_]:
        """``(n,) bool``: which input shapes the operation acts on.

        Examples
        --------
        >>> import pgcad
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
        ...                           closed=True))
        >>> op = pgcad.FaceExtrusion("E", [f, f.vertices[0]])  # acts on faces only
        >>> op.selection().tolist()
        [True, False]
        """
        s = self.shapes
        mask = np.ones(len(s), dtype=bool)
        if self.acts_on is not None:
            acts = [int(t) for t in self.acts_on]
            mask &= s.types == acts[0] if len(acts) == 1 else np.isin(s.types, acts)
        if self._condition is not None and mask.any():
            sub = s[mask]
            mask[np.flatnonzero(mask)] = sub.mask(self._condition)
        return mask

    def values_for(self, shapes: ShapeList, positions: NDArray[np.int64] | None = None) -> Any:
        """The value evaluated for each selected shape: an array (``F`` or :class:`PerShape`
        arrays), a list (callable, or :class:`PerShape` sequences) or a list of one
        repeated constant. ``positions`` are the selected shapes' positions in the input
        (needed for :class:`PerShape`).

        Examples
        --------
        >>> import pgcad
        >>> V = pgcad.Vertex
        >>> fs = [pgcad.Face(pgcad.Wire([V(x, 0), V(x + 2, 0), V(x, s)], closed=True))
        ...       for x, s in ((0, 1), (5, 3))]
        >>> op = pgcad.FaceExtrusion("E", fs).set_value(pgcad.F.area * 10)
        >>> op.values_for(op.shapes).tolist()  # (n,) float64 for an F expression
        [10.0, 30.0]
        >>> list(op.set_value(2.0).values_for(op.shapes))  # a constant, repeated
        [2.0, 2.0]
        """
        if self._value is None:
            raise ValueError(f"{type(self).__name__} {self.tag!r}: set_value(...) was not called")
        if isinstance(self._value, PerShape):
            vals = self._value.values
            if len(vals) != len(self.shapes):
                raise ValueError(
                    f"{type(self).__name__} {self.tag!r}: PerShape has {len(vals)} values for "
                    f"{len(self.shapes)} input shapes"
                )
            pos = np.arange(len(shapes)) if positions is None else positions
            if isinstance(vals, np.ndarray):
                return vals[pos]
            return [vals[i] for i in pos.tolist()]
        if isinstance(self._value, Expr):
            return self._value.evaluate(shapes)
        if callable(self._value) and not isinstance(self._value, type):
            return [self._value(s) for s in shapes]
        return ConstantValue(self._value, len(shapes))

    def label(self, **keys: Any) -> dict[str, Any]:
        """The label columns of created shapes: ``Operation`` plus ``keys``.

        Examples
        --------
        >>> import pgcad
        >>> pgcad.FaceExtrusion("Walls", []).label(Floor=2)
        {'Operation': 'Walls', 'Floor': 2}
        """
        return {"Operation": self.tag, **keys}

    def apply(self) -> ShapeList:
        """Run the operation: the ignored shapes, then (for most operations) the operated
        originals, then the created shapes.

        Examples
        --------
        >>> import pgcad
        >>> V = pgcad.Vertex
        >>> sq = pgcad.Face(pgcad.Wire([V(0, 0), V(2, 0), V(2, 2), V(0, 2)], closed=True))
        >>> tri = pgcad.Face(pgcad.Wire([V(5, 0), V(6, 0), V(5, 1)], closed=True))
        >>> out = pgcad.FaceExtrusion("E", [sq, tri]).set_condition(pgcad.F.area > 1).set_value(3.0)
        >>> out = out.apply()  # ignored (tri), operated original (sq), created shell
        >>> out, out[0] == tri, out[1] == sq
        (ShapeList(3 shapes; FACE: 2, SHELL: 1; labels: Operation), True, True)
        """
        s = self.shapes
        if not len(s):
            return s
        mask = self.selection()
        selected = s[mask]
        ignored = s[~mask]
        if not len(selected):
            return ignored
        model = s.model
        with model.transaction():
            created = self._run(selected, self.values_for(selected, np.flatnonzero(mask)))
        out = ignored + selected if self.returns_originals else ignored
        return out + created

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.tag!r}, {len(self.shapes)} shapes)"


class ConstantValue(list):  # type: ignore[type-arg]
    """The values an operation's shapes get when one value was set for all of them.

    :meth:`Operation.values_for` returns one: a list of ``n`` times ``value`` that knows
    it is constant, so an operation can take its fast path (one transform for all, one
    material, one distance) with ``isinstance(values, ConstantValue)`` and read
    ``values.value``, while per-shape values (an ``F`` expression, a callable, a
    :class:`PerShape`) come as arrays or lists.

    Examples
    --------
    >>> v = ConstantValue(3.0, 2)
    >>> list(v), v.value, isinstance(v, list)
    ([3.0, 3.0], 3.0, True)
    """

    def __init__(self, value: Any, n: int) -> None:
        super().__init__([value] * n)
        self.value = value
