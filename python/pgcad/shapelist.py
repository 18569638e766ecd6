"""ShapeList: the ordered collection of shapes that every operation takes and returns.

A ShapeList is two numpy arrays (shape types and indices) over one model; shape
handles are made only when you iterate or index it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import TYPE_CHECKING, Any, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pgcad import measure
from pgcad._arrays import unique_first
from pgcad.errors import PgcadError
from pgcad.labels.batch import type_groups
from pgcad.shapetype import ShapeType
from pgcad.topology.shape import Shape, register_list_type, wrap

if TYPE_CHECKING:
    from pgcad.material import Material
    from pgcad.model import Model
    from pgcad.query import Expr

__all__ = ["CONVERSIONS", "ShapeList", "create_shape_list", "set_display_hook"]

#: Conversions to other libraries, ``name -> function(shapes, **options)``: the
#: interchange layer registers ``to_geodataframe``, ``to_shapely`` and ``to_trimesh``
#: (:mod:`pgcad.io.geopandas`, loaded with :mod:`pgcad.io`), so no import points up.
CONVERSIONS: dict[str, Callable[..., Any]] = {}


class ShapeList:
    """An ordered list of shapes of one model.

    Supports ``len``, iteration, indexing (an int gives a shape; a slice, an index
    array or a boolean mask gives a ShapeList), ``+`` (concatenation) and the set
    operations ``|``, ``&``, ``-`` (first-seen order kept).

    Examples
    --------
    >>> import pgcad
    >>> a, b, c = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(2, 0)
    >>> s = ShapeList([a, b]) | ShapeList([b, c])
    >>> len(s), s.first == a, s.last == c, len(s - ShapeList([b]))
    (3, True, True, 2)
    """

    __slots__ = ("_idx", "_model", "_types")
    _model: Model | None
    _types: NDArray[np.int8]
    _idx: NDArray[np.int64]

    def __init__(self, shapes: Iterable[Shape] = ()) -> None:
        if isinstance(shapes, ShapeList):
            self._model, self._types, self._idx = shapes._model, shapes._types, shapes._idx
            return
        items = list(shapes)
        model = None
        for k, s in enumerate(items):
            if not isinstance(s, Shape):
                raise TypeError(f"item {k} of a ShapeList is {type(s).__name__}, not a Shape")
            if model is None:
                model = s._model
            elif s._model is not model:
                raise PgcadError(f"item {k} of a ShapeList belongs to another model")
        self._model = model
        self._types = np.array([int(s.shape_type) for s in items], dtype=np.int8)
        self._idx = np.array([s._index for s in items], dtype=np.int64)
        self._types.flags.writeable = False
        self._idx.flags.writeable = False

    @classmethod
    def from_arrays(cls, model: Model | None, types: ArrayLike, indices: ArrayLike) -> ShapeList:
        """A ShapeList over the stored shapes ``(types[i], indices[i])`` of ``model``.

        The arrays are taken as they are (no copy, no check): this is the constructor
        for code that already holds valid index arrays, such as operations and readers.

        Parameters
        ----------
        model : Model or None
            The model of the shapes (``None`` only for an empty list).
        types : (n,) int8
            Shape type codes (:class:`~pgcad.ShapeType` values).
        indices : (n,) int64
            Indices into the model's arrays of each type.

        Examples
        --------
        >>> import numpy as np, pgcad
        >>> a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
        >>> s = ShapeList.from_arrays(a.model, np.zeros(2, np.int8), [a.index, b.index])
        >>> len(s), s.last == b
        (2, True)
        """
        obj = object.__new__(cls)
        obj._model = model
        obj._types = np.asarray(types, dtype=np.int8)
        obj._idx = np.asarray(indices, dtype=np.int64)
        return obj

    @classmethod
    def of_type_range(cls, model: Model, shape_type: int, start: int, stop: int) -> ShapeList:
        """The stored shapes ``start:stop`` of one type (used by operations).

        Examples
        --------
        >>> import numpy as np
        >>> from pgcad.model import Model
        >>> m = Model()
        >>> m.add_vertices(np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]))
        0
        >>> vs = ShapeList.of_type_range(m, 0, 1, 3)  # vertices 1 and 2
        >>> vs, [v.position.x for v in vs]
        (ShapeList(2 shapes; VERTEX: 2), [1.0, 2.0])
        """
        n = stop - start
        return cls.from_arrays(
            model, np.full(n, shape_type, np.int8), np.arange(start, stop, dtype=np.int64)
        )

    @classmethod
    def all(cls, model: Model, shape_type: ShapeType | int) -> ShapeList:
        """Every stored shape of a type in a model.

        Examples
        --------
        >>> import pgcad
        >>> a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
        >>> vs = ShapeList.all(a.model, pgcad.ShapeType.VERTEX)
        >>> len(vs) >= 2 and a in vs and b in vs
        True
        """
        return cls.of_type_range(model, int(shape_type), 0, model.count(shape_type))

    # -- sequence protocol ------------------------------------------------------------
    @property
    def model(self) -> Model:
        """The model of the shapes (an error for an empty list with no model)."""
        if self._model is None:
            from pgcad.model import current_model

            return current_model()
        return self._model

    @property
    def types(self) -> NDArray[np.int8]:
        """``(n,) int8`` ShapeType of each shape."""
        return self._types

    @property
    def indices(self) -> NDArray[np.int64]:
        """``(n,) int64`` index of each shape among its model's shapes of its type."""
        return self._idx

    @property
    def keys(self) -> NDArray[np.int64]:
        """``(n,) int64`` one integer per distinct shape (index * 8 + type)."""
        return self._idx * 8 + self._types

    def __len__(self) -> int:
        return len(self._idx)

    def __iter__(self) -> Iterator[Any]:
        m = self._model
        for t, i in zip(self._types.tolist(), self._idx.tolist(), strict=True):
            yield wrap(m, t, i)  # type: ignore[arg-type]

    @overload
    def __getitem__(self, i: int) -> Any: ...
    @overload
    def __getitem__(self, i: slice | NDArray | list) -> ShapeList: ...
    def __getitem__(self, i):  # type: ignore[no-untyped-def]
        if isinstance(i, int | np.integer):
            n = len(self)
            if not -n <= i < n:
                raise IndexError(f"ShapeList index {i} out of range for {n} shapes")
            return wrap(self._model, int(self._types[i]), int(self._idx[i]))  # type: ignore[arg-type]
        return ShapeList.from_arrays(self._model, self._types[i], self._idx[i])

    def __contains__(self, shape: object) -> bool:
        return (
            isinstance(shape, Shape)
            and shape._model is self._model
            and bool(np.any((self._idx == shape._index) & (self._types == int(shape.shape_type))))
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ShapeList):
            return NotImplemented
        return (
            len(self) == len(other)
            and (len(self) == 0 or self._model is other._model)
            and bool(np.array_equal(self.keys, other.keys))
        )

    __hash__ = None  # type: ignore[assignment]

    @property
    def first(self) -> Any:
        """The first shape."""
        if not len(self):
            raise IndexError("first of an empty ShapeList")
        return self[0]

    @property
    def last(self) -> Any:
        """The last shape."""
        if not len(self):
            raise IndexError("last of an empty ShapeList")
        return self[-1]

    def __repr__(self) -> str:
        if not len(self):
            return "ShapeList([])"
        counts = np.bincount(self._types, minlength=7)
        parts = ", ".join(f"{ShapeType(t).name}: {c}" for t, c in enumerate(counts) if c)
        keys = self._model.labels.keys_of(self._types, self._idx) if self._model else []
        if len(keys) > 8:
            keys = [*keys[:8], f"... {len(keys) - 8} more"]
        labels = f"; labels: {', '.join(keys)}" if keys else ""
        return f"ShapeList({len(self)} shapes; {parts}{labels})"

    # -- combination --------------------------------------------------------------
    def _model_with(self, other: ShapeList) -> Model | None:
        if not isinstance(other, ShapeList):
            raise TypeError(f"cannot combine a ShapeList with {type(other).__name__}")
        if self._model is None:
            return other._model
        if other._model is not None and other._model is not self._model:
            raise PgcadError("cannot combine ShapeLists of different models")
        return self._model

    def __add__(self, other: ShapeList) -> ShapeList:
        m = self._model_with(other)
        return ShapeList.from_arrays(
            m, np.concatenate([self._types, other._types]), np.concatenate([self._idx, other._idx])
        )

    @classmethod
    def concat(cls, parts: Iterable[ShapeList], model: Model | None = None) -> ShapeList:
        """Concatenate ShapeLists in one pass (``a + b + c`` copies the arrays each time).

        Examples
        --------
        >>> import pgcad
        >>> a, b = ShapeList([pgcad.Vertex(0, 0)]), ShapeList([pgcad.Vertex(1, 0)])
        >>> len(ShapeList.concat([a, b, a]))
        3
        """
        parts = list(parts)
        m = model
        for p in parts:
            m = p._model if m is None else m
            if p._model is not None and p._model is not m:
                raise PgcadError("cannot combine ShapeLists of different models")
        if not parts:
            return cls.from_arrays(m, np.zeros(0, np.int8), np.zeros(0, np.int64))
        return cls.from_arrays(
            m, np.concatenate([p._types for p in parts]), np.concatenate([p._idx for p in parts])
        )

    def unique(self) -> ShapeList:
        """Drop repeats, keeping first-seen order.

        Examples
        --------
        >>> import pgcad
        >>> a, b = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0)
        >>> ShapeList([a, b, a, b, a]).unique() == ShapeList([a, b])
        True
        """
        if len(self) < 2:
            return self
        k = unique_first(self.keys)
        return self[k] if len(k) < len(self) else self

    def __or__(self, other: ShapeList) -> ShapeList:
        return (self + other).unique()

    def _in(self, other: ShapeList) -> NDArray[np.bool_]:
        self._model_with(other)
        return np.isin(self.keys, other.keys)

    def __and__(self, other: ShapeList) -> ShapeList:
        return self[self._in(other)].unique()

    def __sub__(self, other: ShapeList) -> ShapeList:
        return self[~self._in(other)].unique()

    # -- queries ---------------------------------------------------------------------
    def mask(self, predicate: Callable[[Any], Any] | Expr) -> NDArray[np.bool_]:
        """``(n,) bool``: the predicate evaluated on every shape (vectorized for ``F``).

        Examples
        --------
        >>> import pgcad
        >>> from pgcad import F
        >>> vs = ShapeList([pgcad.Vertex(x, 0) for x in range(4)])
        >>> vs.mask(F.centroid.x >= 2).tolist(), vs.mask(lambda v: v.position.x == 0).tolist()
        ([False, False, True, True], [True, False, False, False])
        """
        from pgcad.query import Expr

        if isinstance(predicate, Expr):
            out = np.asarray(predicate.evaluate(self))
            if out.shape != (len(self),):
                raise ValueError(f"a condition must give one value per shape, got {out.shape}")
            return out.astype(bool)
        return np.fromiter((bool(predicate(s)) for s in self), dtype=bool, count=len(self))

    def where(self, predicate: Callable[[Any], Any] | Expr) -> ShapeList:
        """The shapes for which ``predicate`` holds: a per-shape callable or an ``F`` expression.

        Examples
        --------
        >>> import pgcad
        >>> from pgcad import F
        >>> vs = ShapeList([pgcad.Vertex(x, 0) for x in range(5)])
        >>> len(vs.where(lambda v: v.position.x > 1)), len(vs.where(F.centroid.x > 1))
        (3, 3)
        """
        return self[self.mask(predicate)]

    def values(self, value: Callable[[Any], Any] | Expr | Any) -> Any:
        """Evaluate a per-shape value: an ``F`` expression, a callable, or a constant.

        Examples
        --------
        >>> import pgcad
        >>> from pgcad import F
        >>> vs = ShapeList([pgcad.Vertex(x, 0) for x in range(3)])
        >>> vs.values(F.centroid.x * 10).tolist(), vs.values(lambda v: v.position.x > 0)
        ([0.0, 10.0, 20.0], [False, True, True])
        >>> vs.values(7)
        [7, 7, 7]
        """
        from pgcad.query import Expr

        if isinstance(value, Expr):
            return value.evaluate(self)
        if callable(value):
            return [value(s) for s in self]
        return [value] * len(self)

    def of_type(self, *shape_types: ShapeType) -> ShapeList:
        """The shapes of the given type(s).

        Examples
        --------
        >>> import pgcad
        >>> v = pgcad.Vertex(0, 0)
        >>> w = pgcad.Wire([v, pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)], closed=True)
        >>> mixed = ShapeList([pgcad.Face(w), w, v])
        >>> T = pgcad.ShapeType
        >>> mixed.of_type(T.FACE), len(mixed.of_type(T.WIRE, T.VERTEX))
        (ShapeList(1 shapes; FACE: 1), 2)
        """
        ts = [int(t) for t in shape_types]
        return self[self._types == ts[0] if len(ts) == 1 else np.isin(self._types, ts)]

    def unfold(self, shape_type: ShapeType) -> ShapeList:
        """Replace every shape by its sub-shapes of ``shape_type``; drop lower shapes.

        The result is unique, in order of first appearance.

        Examples
        --------
        >>> import pgcad
        >>> vs = [pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)]
        >>> w = pgcad.Wire(vs, closed=True)
        >>> f = pgcad.Face(w)
        >>> len(ShapeList([f, w]).unfold(pgcad.ShapeType.EDGE))
        3
        """
        if not len(self):
            return self
        t = int(shape_type)
        idx, _owner = measure.expand(self.model, self._types, self._idx, t)
        keep = unique_first(idx, self.model.count(t))
        sub = idx[keep]
        return ShapeList.from_arrays(self._model, np.full(len(sub), t, np.int8), sub)

    def labeled(self, **pairs: Any) -> ShapeList:
        """The shapes with one label holding every ``key=value`` pair.

        Examples
        --------
        >>> import pgcad
        >>> v = pgcad.Vertex(0, 0); v.add_label(Location="Side", RingNumber=0)
        >>> w = pgcad.Vertex(1, 0); w.add_label(Location="Side", RingNumber=1)
        >>> ShapeList([v, w]).labeled(Location="Side", RingNumber=0) == ShapeList([v])
        True
        """
        if not len(self):
            return self
        return self[self.model.labels.match(self._types, self._idx, pairs)]

    def label_values(self, key: str) -> NDArray:
        """``(n,)`` the most recent value of label ``key`` per shape (NaN / None if absent).

        Examples
        --------
        >>> import pgcad
        >>> vs = ShapeList([pgcad.Vertex(x, 0) for x in range(3)])
        >>> vs[0].add_label(Height=3.0); vs[1].add_label(Height=4.0); vs[1].add_label(Height=5.0)
        >>> vs.label_values("Height").tolist()  # (3,): the latest value, NaN where absent
        [3.0, 5.0, nan]
        """
        return self.model.labels.values(self._types, self._idx, key)

    def label_values_many(self, keys: Iterable[str]) -> dict[str, NDArray]:
        """:meth:`label_values` of several keys at once: ``{key: (n,) values}``, the
        shapes' label batches located once for all of them.

        Examples
        --------
        >>> import pgcad
        >>> vs = ShapeList([pgcad.Vertex(x, 0) for x in range(2)])
        >>> vs[0].add_label(Height=3.0, Kind="post"); vs[1].add_label(Kind="rail")
        >>> v = vs.label_values_many(["Height", "Kind"])
        >>> v["Height"].tolist(), v["Kind"].tolist()
        ([3.0, nan], ['post', 'rail'])
        """
        return self.model.labels.values_many(self._types, self._idx, keys)

    def _sort_values(self, key: Callable[[Any], Any] | Expr | str) -> Any:
        if isinstance(key, str):
            return self.label_values(key)
        return self.values(key)

    def sort_by(self, key: Callable[[Any], Any] | Expr | str, reverse: bool = False) -> ShapeList:
        """Stable sort by a per-shape key (callable, ``F`` expression, or label key).

        Examples
        --------
        >>> import pgcad
        >>> from pgcad import F
        >>> vs = ShapeList([pgcad.Vertex(x, 0) for x in (2, 0, 1)])
        >>> [v.position.x for v in vs.sort_by(F.centroid.x)]
        [0.0, 1.0, 2.0]
        >>> [v.position.x for v in vs.sort_by(lambda v: v.position.x, reverse=True)]
        [2.0, 1.0, 0.0]
        """
        vals = self._sort_values(key)
        if isinstance(vals, np.ndarray) and vals.dtype != object:
            order = np.argsort(-vals if reverse else vals, kind="stable")
        else:
            order = np.array(
                sorted(range(len(self)), key=lambda i: _sort_key(vals[i]), reverse=reverse),
                dtype=np.int64,
            )
        return self[order]

    def group_by(self, key: Callable[[Any], Any] | Expr | str) -> dict[Any, ShapeList]:
        """Split into groups of equal key (callable, ``F`` expression or label key), in order
        of first appearance.

        Examples
        --------
        >>> import pgcad
        >>> vs = ShapeList([pgcad.Vertex(x, 0) for x in range(4)])
        >>> _ = vs.add_label(lambda v: {"Side": "left" if v.position.x < 2 else "right"})
        >>> {k: len(g) for k, g in vs.group_by("Side").items()}
        {'left': 2, 'right': 2}
        >>> sorted(vs.group_by(lambda v: v.position.x % 2))
        [0.0, 1.0]
        """
        vals = self._sort_values(key)
        groups: dict[Any, list[int]] = {}
        for i, v in enumerate(np.asarray(vals, dtype=object).tolist()):
            if isinstance(v, float) and v != v:
                v = None
            groups.setdefault(_hashable(v), []).append(i)
        return {k: self[np.array(v, dtype=np.int64)] for k, v in groups.items()}

    # -- spatial queries (see pgcad.spatial) ----------------------------------------------
    def within(self, distance: float, of: Any) -> ShapeList:
        """The shapes within ``distance`` of a shape or a point (2.5D distance).

        Examples
        --------
        >>> import pgcad
        >>> vs = ShapeList([pgcad.Vertex(x, 0) for x in range(10)])
        >>> len(vs.within(2.0, of=(0, 0, 0))), len(vs.within(1.0, of=vs[5]))
        (3, 3)
        """
        from pgcad import spatial

        return self[spatial.within(self, distance, of)]

    def intersecting(self, shape: Any) -> ShapeList:
        """The shapes that touch or overlap ``shape``.

        Examples
        --------
        >>> import pgcad
        >>> def square(x0):
        ...     vs = [pgcad.Vertex(x0, 0), pgcad.Vertex(x0 + 2, 0), pgcad.Vertex(x0 + 2, 2),
        ...           pgcad.Vertex(x0, 2)]
        ...     return pgcad.Face(pgcad.Wire(vs, closed=True))
        >>> faces = ShapeList([square(0), square(1), square(10)])
        >>> faces.intersecting(faces[0]) == ShapeList(faces[:2])
        True
        """
        from pgcad import spatial

        return self[spatial.intersecting(self, shape)]

    def containing(self, point: Any) -> ShapeList:
        """The shapes whose plan geometry covers ``point`` (within their z range).

        Examples
        --------
        >>> import pgcad
        >>> def square(x0):
        ...     vs = [pgcad.Vertex(x0, 0), pgcad.Vertex(x0 + 2, 0), pgcad.Vertex(x0 + 2, 2),
        ...           pgcad.Vertex(x0, 2)]
        ...     return pgcad.Face(pgcad.Wire(vs, closed=True))
        >>> faces = ShapeList([square(0), square(10)])
        >>> faces.containing((11, 1, 0)) == ShapeList([faces[1]])
        True
        """
        from pgcad import spatial

        return self[spatial.containing(self, point)]

    def nearest(self, point: Any, k: int = 1) -> ShapeList:
        """The ``k`` shapes nearest to ``point``, nearest first.

        Examples
        --------
        >>> import pgcad
        >>> vs = ShapeList([pgcad.Vertex(x, 0) for x in (0, 5, 9)])
        >>> [v.position.x for v in vs.nearest((6, 0, 0), k=2)]
        [5.0, 9.0]
        """
        from pgcad import spatial

        return self[spatial.nearest(self, point, k)]

    # -- vector properties ------------------------------------------------------------
    @property
    def areas(self) -> NDArray[np.float64]:
        """``(n,) float64`` area per shape (NaN where undefined)."""
        return measure.areas(self.model, self._types, self._idx)

    @property
    def normals(self) -> NDArray[np.float64]:
        """``(n, 3) float64`` face normals (NaN rows for other shapes)."""
        return measure.normals(self.model, self._types, self._idx)

    @property
    def centroids(self) -> NDArray[np.float64]:
        """``(n, 3) float64`` centroid per shape."""
        return measure.centroids(self.model, self._types, self._idx)

    @property
    def lengths(self) -> NDArray[np.float64]:
        """``(n,) float64`` length of edges and wires (NaN otherwise)."""
        return measure.lengths(self.model, self._types, self._idx)

    @property
    def volumes(self) -> NDArray[np.float64]:
        """``(n,) float64`` enclosed volume of shells and solids (NaN otherwise)."""
        return measure.volumes(self.model, self._types, self._idx)

    @property
    def positions(self) -> NDArray[np.float64]:
        """``(n, 3) float64`` coordinates of the vertices among the shapes (in order)."""
        v = self.unfold(ShapeType.VERTEX)
        return self.model.pos.view()[v._idx]

    @property
    def bbox(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Axis-aligned bounding box ``(min (3,), max (3,))`` of all shapes."""
        p = self.positions
        if not len(p):
            raise ValueError("bbox of an empty ShapeList")
        return p.min(axis=0), p.max(axis=0)

    @property
    def labels(self) -> list[Any]:
        """The :class:`~pgcad.labels.Labels` of every shape (one Python object each)."""
        return [s.labels for s in self]

    # -- changes that are not geometry -------------------------------------------------
    def add_label(
        self,
        label: Mapping[str, Any] | Callable[[Any], Mapping[str, Any]] | None = None,
        **pairs: Any,
    ) -> ShapeList:
        """Attach one label to every shape. Returns ``self``.

        ``label`` is a mapping (the same for all shapes; a value may also be an ``(n,)``
        numpy array giving each shape its own value: the vectorized path) or a callable
        giving each shape its own mapping.

        Examples
        --------
        >>> import pgcad
        >>> vs = ShapeList([pgcad.Vertex(x, 0) for x in range(3)])
        >>> _ = vs.add_label({"Kind": "post"}).add_label(lambda v: {"X": v.position.x})
        >>> _ = vs.add_label({"Level": np.arange(3)})
        >>> vs[2].labels.get("X"), len(vs.labeled(Kind="post")), vs.label_values("Level").tolist()
        (2.0, 3, [0.0, 1.0, 2.0])
        """
        store = self.model.labels
        if callable(label):
            rows = [{**label(s), **pairs} for s in self]
            for t, sel in type_groups(self._types):
                order = sel[np.argsort(self._idx[sel], kind="stable")]
                store.add_rows(int(t), self._idx[order], [rows[i] for i in order])
            return self
        data = {**(label or {}), **pairs}
        n = len(self)
        for k, v in data.items():
            if isinstance(v, np.ndarray) and v.shape != (n,):
                raise ValueError(f"label column {k!r} has shape {v.shape}, expected ({n},)")
        for t, sel in type_groups(self._types):
            cols = {k: v[sel] if isinstance(v, np.ndarray) else v for k, v in data.items()}
            store.add_batch(int(t), self._idx[sel], cols)
        return self

    def set_material(self, material: Material | None) -> ShapeList:
        """Set the material of every shape. Returns ``self``.

        Examples
        --------
        >>> import pgcad
        >>> brick = pgcad.Material("brick", base_color=(0.7, 0.3, 0.2, 1.0))
        >>> vs = ShapeList([pgcad.Vertex(0, 0)]).set_material(brick)
        >>> vs[0].material.name
        'brick'
        """
        m = self.model
        mid = -1 if material is None else m.material_index(material)
        for t, sel in type_groups(self._types):
            m.material_ids(t)[self._idx[sel]] = mid
        return self

    @property
    def materials(self) -> list[Any]:
        """The material of every shape (``None`` where unset)."""
        m = self.model
        out: list[Any] = [None] * len(self)
        for t, sel in type_groups(self._types):
            ids = m.material_ids(int(t))[self._idx[sel]]
            for k, i in zip(sel.tolist(), ids.tolist(), strict=True):
                out[k] = None if i < 0 else m.materials[i]
        return out

    # -- meshing -----------------------------------------------------------------------
    def triangulate(self) -> tuple[NDArray[np.float64], NDArray[np.uint32]]:
        """Triangulate every face among the shapes in one Rust call.

        Returns
        -------
        vertices : (n, 3) float64
            One row per face corner (faces do not share rows).
        triangles : (m, 3) uint32
            Indices into ``vertices``.

        Examples
        --------
        >>> import pgcad
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0), pgcad.Vertex(2, 2),
        ...                pgcad.Vertex(0, 2)], closed=True))
        >>> v, t = ShapeList([f]).triangulate()
        >>> v.shape, t.shape
        ((4, 3), (2, 3))
        """
        from pgcad.mesh import triangulate_faces

        faces = self.unfold(ShapeType.FACE)
        mesh = triangulate_faces(self.model, faces.indices)
        return mesh.vertices, mesh.triangles

    # -- conversions (registered by pgcad.io, see CONVERSIONS) ---------------------------
    def _convert(self, name: str, **options: Any) -> Any:
        fn = CONVERSIONS.get(name)
        if fn is None:
            raise PgcadError(f"no conversion {name!r} is registered (pgcad.shapelist.CONVERSIONS)")
        return fn(self, **options)

    def to_geodataframe(self, **options: Any) -> Any:
        """A GeoDataFrame of the shapes (see :func:`pgcad.io.to_geodataframe`).

        Examples
        --------
        >>> import pgcad, pgcad.io
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0),
        ...                           pgcad.Vertex(0, 2)], closed=True))
        >>> ShapeList([f]).to_geodataframe().area.tolist()
        [2.0]
        """
        return self._convert("to_geodataframe", **options)

    def to_shapely(self, **options: Any) -> Any:
        """``(n,)`` shapely geometries of the shapes (see :func:`pgcad.io.to_shapely`).

        Examples
        --------
        >>> import pgcad, pgcad.io
        >>> ShapeList([pgcad.Vertex(1, 2, 3)]).to_shapely()[0].wkt
        'POINT Z (1 2 3)'
        """
        return self._convert("to_shapely", **options)

    def to_trimesh(self, **options: Any) -> Any:
        """A ``trimesh.Trimesh`` of the shapes' faces (see :func:`pgcad.io.to_trimesh`).

        Examples
        --------
        >>> import pgcad, pgcad.io
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0),
        ...                           pgcad.Vertex(0, 2)], closed=True))
        >>> float(ShapeList([f]).to_trimesh().area)
        2.0
        """
        return self._convert("to_trimesh", **options)

    def show(self, **options: Any) -> Any:
        """Display the shapes in a 3D view (in a notebook: inline).

        The display is done by the hook registered with :func:`set_display_hook` (``import
        pgcad`` registers the viewer's, loaded on first use), so this module never imports
        the viewer above it.

        Parameters
        ----------
        **options
            Passed to the hook (for the viewer: ``height``, ``camera``, ``color_by``, ...).

        Examples
        --------
        >>> import pgcad
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
        ...                           closed=True))
        >>> view = ShapeList([f]).show(widget=False)  # in a notebook: ShapeList([f]).show()
        >>> view.data[:4]
        b'glTF'
        """
        if not _DISPLAY_HOOK:
            raise PgcadError("no display hook is registered (see set_display_hook)")
        return _DISPLAY_HOOK[0](self, **options)


_DISPLAY_HOOK: list[Callable[..., Any]] = []


def set_display_hook(hook: Callable[..., Any] | None) -> None:
    """Register the function that :meth:`ShapeList.show` calls as ``hook(shapes, **options)``
    (``None`` removes it).

    Examples
    --------
    >>> import pgcad
    >>> seen = []
    >>> old = list(_DISPLAY_HOOK)
    >>> set_display_hook(lambda shapes, **kw: seen.append(len(shapes)))
    >>> ShapeList([pgcad.Vertex(0, 0)]).show()
    >>> seen
    [1]
    >>> _DISPLAY_HOOK[:] = old
    """
    _DISPLAY_HOOK[:] = [] if hook is None else [hook]


def _hashable(v: Any) -> Any:
    return tuple(v) if isinstance(v, list | np.ndarray) else v


def _sort_key(v: Any) -> tuple[int, Any]:
    if v is None or (isinstance(v, float) and v != v):
        return (2, 0)
    if isinstance(v, str):
        return (1, v)
    return (0, v)


def create_shape_list(shapes: Iterable[Shape], shape_type: ShapeType) -> ShapeList:
    """The paper's function form of :meth:`ShapeList.unfold`.

    Examples
    --------
    >>> import pgcad
    >>> w = pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)], closed=True)
    >>> len(create_shape_list([pgcad.Face(w)], pgcad.ShapeType.VERTEX))
    3
    """
    return ShapeList(shapes).unfold(shape_type)


register_list_type(ShapeList)
