"""An immutable 3D vector."""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Vector"]


class Vector:
    """An immutable ``(x, y, z)`` vector with arithmetic; ``np.asarray(v)`` gives ``(3,) float64``.

    Examples
    --------
    >>> v = Vector(1, 2, 2)
    >>> v.length, (v * 2).z, v + Vector(0, 0, 1)
    (3.0, 4.0, Vector(1.0, 2.0, 3.0))
    >>> Vector(1, 0, 0).cross(Vector(0, 1, 0))
    Vector(0.0, 0.0, 1.0)
    """

    __slots__ = ("_v",)

    def __init__(self, x: float | ArrayLike = 0.0, y: float = 0.0, z: float = 0.0) -> None:
        if np.ndim(x) == 1:
            arr = np.asarray(x, dtype=np.float64)
            if arr.shape not in ((2,), (3,)):
                raise ValueError(f"a Vector needs 2 or 3 components, got shape {arr.shape}")
            self._v = (float(arr[0]), float(arr[1]), float(arr[2]) if len(arr) == 3 else 0.0)
        else:
            self._v = (float(x), float(y), float(z))  # type: ignore[arg-type]

    x = property(lambda self: self._v[0], doc="x component")
    y = property(lambda self: self._v[1], doc="y component")
    z = property(lambda self: self._v[2], doc="z component")

    @property
    def length(self) -> float:
        """Euclidean length."""
        return math.sqrt(sum(c * c for c in self._v))

    def normalized(self) -> Vector:
        """This vector scaled to length 1.

        Raises
        ------
        ValueError
            For the zero vector.

        Examples
        --------
        >>> Vector(3, 0, 4).normalized()
        Vector(0.6, 0.0, 0.8)
        """
        n = self.length
        if n == 0:
            raise ValueError("cannot normalise a zero-length Vector")
        return self / n

    def dot(self, other: ArrayLike) -> float:
        """Dot product with a vector or any 3-sequence.

        Examples
        --------
        >>> Vector(1, 2, 3).dot((4, 5, 6))
        32.0
        """
        return float(np.dot(self._v, np.asarray(other, dtype=float)))

    def cross(self, other: ArrayLike) -> Vector:
        """Cross product with a vector or any 3-sequence.

        Examples
        --------
        >>> Vector(0, 1, 0).cross((0, 0, 1))
        Vector(1.0, 0.0, 0.0)
        """
        return Vector(np.cross(self._v, np.asarray(other, dtype=float)))

    def __array__(self, dtype: Any = None, copy: Any = None) -> NDArray[np.float64]:
        return np.array(self._v, dtype=dtype or np.float64)

    def __iter__(self) -> Iterator[float]:
        return iter(self._v)

    def __len__(self) -> int:
        return 3

    def __getitem__(self, i: int) -> float:
        return self._v[i]

    def __add__(self, o: ArrayLike) -> Vector:
        return Vector(np.add(self._v, np.asarray(o, dtype=float)))

    __radd__ = __add__

    def __sub__(self, o: ArrayLike) -> Vector:
        return Vector(np.subtract(self._v, np.asarray(o, dtype=float)))

    def __rsub__(self, o: ArrayLike) -> Vector:
        return Vector(np.subtract(np.asarray(o, dtype=float), self._v))

    def __mul__(self, s: float) -> Vector:
        return Vector(*(c * s for c in self._v))

    __rmul__ = __mul__

    def __truediv__(self, s: float) -> Vector:
        return Vector(*(c / s for c in self._v))

    def __neg__(self) -> Vector:
        return Vector(*(-c for c in self._v))

    def __eq__(self, o: object) -> bool:
        if isinstance(o, Vector):
            return self._v == o._v
        return NotImplemented

    def __hash__(self) -> int:
        return hash(self._v)

    def is_close(self, o: ArrayLike, tol: float = 1e-9) -> bool:
        """Whether ``o`` is within ``tol`` of this vector (absolute, per component).

        Examples
        --------
        >>> Vector(1, 0, 0).is_close((1, 1e-12, 0)), Vector(1, 0, 0).is_close((1.1, 0, 0))
        (True, False)
        """
        return bool(np.allclose(self._v, np.asarray(o, dtype=float), atol=tol, rtol=0))

    def __repr__(self) -> str:
        return f"Vector({self._v[0]!r}, {self._v[1]!r}, {self._v[2]!r})"
