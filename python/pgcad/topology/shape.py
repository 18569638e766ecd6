"""The abstract shape handle shared by every kind of shape."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from pgcad.shapetype import ShapeType
from pgcad.spatial import neighbors_of

if TYPE_CHECKING:
    from pgcad.labels import Labels
    from pgcad.material import Material
    from pgcad.model import Model
    from pgcad.scope import Scope
    from pgcad.shapelist import ShapeList
    from pgcad.vector import Vector

__all__ = ["Shape", "shape_list", "wrap"]

_CLASSES: dict[int, type[Shape]] = {}


def wrap(model: Model, shape_type: int, index: int) -> Shape:
    """A handle of the stored shape ``(shape_type, index)`` of ``model``.

    Examples
    --------
    >>> import pgcad
    >>> v = pgcad.Vertex(1, 2, 3)
    >>> w = wrap(v.model, int(pgcad.ShapeType.VERTEX), v.index)
    >>> w == v, type(w).__name__
    (True, 'Vertex')
    """
    obj = object.__new__(_CLASSES[int(shape_type)])
    obj._model = model
    obj._index = int(index)
    return obj


_LIST_TYPE: list[Any] = []


def register_list_type(cls: Any) -> None:
    """Name the class whose ``from_arrays(model, types, indices)`` makes the ShapeLists that
    shape methods return. :mod:`pgcad.shapelist` registers :class:`~pgcad.ShapeList` when
    it is imported (which ``import pgcad`` does), so that this module, below it, never
    imports it."""
    _LIST_TYPE[:] = [cls]


def shape_list(model: Model, types: np.ndarray, idx: np.ndarray) -> ShapeList:
    """A ShapeList over stored shapes ``(types[i], idx[i])`` of ``model``.

    Examples
    --------
    >>> import numpy as np, pgcad
    >>> v = pgcad.Vertex(1, 2, 3)
    >>> s = shape_list(v.model, np.array([0], np.int8), np.array([v.index]))
    >>> s.first == v
    True
    """
    return _LIST_TYPE[0].from_arrays(model, types, idx)  # type: ignore[no-any-return]


class Shape:
    """A lightweight handle ``(model, type, index)`` of a stored shape.

    Equality and hashing are by identity of the stored shape: two handles of
    the same shape are equal. Construct shapes through the subclasses.

    Examples
    --------
    >>> import pgcad
    >>> v = pgcad.Vertex(1, 2, 3)  # a Shape subclass: stored in v.model, v is a handle
    >>> v.shape_type, v.index == v.model.count(pgcad.ShapeType.VERTEX) - 1
    (<ShapeType.VERTEX: 0>, True)
    >>> v == pgcad.ShapeList([v])[0]  # another handle of the same stored shape
    True
    """

    __slots__ = ("_index", "_model")
    shape_type: ClassVar[ShapeType]
    _model: Model
    _index: int

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "shape_type" in cls.__dict__:
            _CLASSES[int(cls.shape_type)] = cls

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        # every concrete shape defines its own __init__ (no __new__: a Python-level
        # __new__ would cost every construction a call)
        raise TypeError("Shape is abstract: build a Vertex, Edge, Wire, Face, ... instead")

    # -- identity ----------------------------------------------------------------
    @property
    def model(self) -> Model:
        """The model that stores this shape."""
        return self._model

    @property
    def index(self) -> int:
        """Index of this shape among the model's shapes of its type."""
        return self._index

    @property
    def type(self) -> ShapeType:
        """The kind of shape."""
        return self.shape_type

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Shape)
            and other._model is self._model
            and other.shape_type == self.shape_type
            and other._index == self._index
        )

    def __hash__(self) -> int:
        return hash((id(self._model), int(self.shape_type), self._index))

    def __repr__(self) -> str:
        return f"{type(self).__name__}#{self._index}"

    # -- sub-shapes ----------------------------------------------------------------
    def as_list(self) -> ShapeList:
        """This shape alone as a :class:`~pgcad.ShapeList` (to use the list API on it).

        Examples
        --------
        >>> import pgcad
        >>> with pgcad.Model():
        ...     v = pgcad.Vertex(1, 2, 3)
        ...     one = v.as_list()
        >>> len(one), one[0] == v
        (1, True)
        """
        return shape_list(
            self._model,
            np.array([int(self.shape_type)], dtype=np.int8),
            np.array([self._index], dtype=np.int64),
        )

    @property
    def vertices(self) -> ShapeList:
        """Unique vertices, in order of first appearance."""
        return self.as_list().unfold(ShapeType.VERTEX)

    @property
    def edges(self) -> ShapeList:
        """Unique edges, in order of first appearance."""
        return self.as_list().unfold(ShapeType.EDGE)

    @property
    def wires(self) -> ShapeList:
        """Unique wires, in order of first appearance."""
        return self.as_list().unfold(ShapeType.WIRE)

    @property
    def faces(self) -> ShapeList:
        """Unique faces, in order of first appearance."""
        return self.as_list().unfold(ShapeType.FACE)

    @property
    def shells(self) -> ShapeList:
        """Unique shells, in order of first appearance."""
        return self.as_list().unfold(ShapeType.SHELL)

    @property
    def centroid(self) -> Vector:
        """Centroid (area-weighted for faces and the shapes made of faces)."""
        from pgcad.measure import centroids
        from pgcad.vector import Vector

        one = self.as_list()
        return Vector(centroids(self._model, one.types, one.indices)[0])

    @property
    def bbox(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounding box ``(min (3,), max (3,))``."""
        p = self._model.pos.view()[self.vertices.indices]
        return p.min(axis=0), p.max(axis=0)

    # -- properties of section 3.2 ------------------------------------------------
    @property
    def scope(self) -> Scope:
        """The shape's scope: an origin and three sized axes."""
        from pgcad.scope import scope_of

        return scope_of(self)

    @property
    def labels(self) -> Labels:
        """The labels of this shape, oldest first."""
        from pgcad.labels import Labels

        return Labels(self._model.labels.labels_of(int(self.shape_type), self._index))

    def add_label(self, label: Mapping[str, Any] | None = None, **pairs: Any) -> None:
        """Attach one label (a mapping and/or keyword pairs) to this shape.

        Examples
        --------
        >>> import pgcad
        >>> v = pgcad.Vertex(0, 0)
        >>> v.add_label({"Kind": "post"}, Height=3)
        >>> v.labels.get("Kind"), v.labels.get("Height")
        ('post', 3)
        """
        data = {**label, **pairs} if label else pairs
        self._model.labels.add_rows(int(self.shape_type), np.array([self._index]), [data])

    @property
    def material(self) -> Material | None:
        """The material of this shape (``None`` until set)."""
        ids = self._model.material_ids(int(self.shape_type))
        i = int(ids[self._index])
        return None if i < 0 else self._model.materials[i]

    @material.setter
    def material(self, value: Material | None) -> None:
        ids = self._model.material_ids(int(self.shape_type))
        ids[self._index] = -1 if value is None else self._model.material_index(value)

    def neighbors(self, distance: float, type: ShapeType | None = None) -> ShapeList:
        """Shapes of the model within ``distance`` of this one (``type`` defaults to its own).

        Examples
        --------
        >>> import pgcad
        >>> a, b, c = pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(50, 0)
        >>> near = a.neighbors(2.0)
        >>> b in near, c in near
        (True, False)
        """
        t = int(self.shape_type if type is None else type)
        hits = neighbors_of(self._model, self.shape_type, self._index, distance, t)
        return shape_list(self._model, np.full(len(hits), t, np.int8), hits)

    def show(self, **options: Any) -> Any:
        """Display this shape in a 3D view (see :meth:`pgcad.ShapeList.show`).

        Examples
        --------
        >>> import pgcad
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(0, 1)],
        ...                           closed=True))
        >>> f.show(widget=False).data[:4]  # in a notebook: f.show()
        b'glTF'
        """
        return self.as_list().show(**options)
