"""Affine transforms as 4 x 4 matrices."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Transform"]


class Transform:
    """An affine transform of 3D space. Compose with ``@`` (``(a @ b)(p) == a(b(p))``).

    Examples
    --------
    >>> t = Transform.translation((1, 0, 0)) @ Transform.scaling(2)
    >>> t.apply([[1.0, 1.0, 1.0]]).tolist()
    [[3.0, 2.0, 2.0]]
    >>> Transform.rotation((0, 0, 1), 90).apply([[1, 0, 0]]).round(12).tolist()
    [[0.0, 1.0, 0.0]]
    """

    __slots__ = ("matrix",)

    def __init__(self, matrix: ArrayLike | None = None) -> None:
        m = np.eye(4) if matrix is None else np.array(matrix, dtype=np.float64)
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            raise ValueError(f"a Transform needs a finite 4x4 matrix, got shape {m.shape}")
        m.flags.writeable = False
        self.matrix: NDArray[np.float64] = m

    @classmethod
    def identity(cls) -> Transform:
        """The identity.

        Examples
        --------
        >>> Transform.identity().apply([[1.0, 2.0, 3.0]])
        array([[1., 2., 3.]])
        """
        return cls()

    @classmethod
    def translation(cls, v: ArrayLike) -> Transform:
        """Translation by ``v``, a 3-vector.

        Examples
        --------
        >>> Transform.translation((1, 0, 0)).apply([[0.0, 0.0, 0.0]])
        array([[1., 0., 0.]])
        """
        m = np.eye(4)
        m[:3, 3] = np.asarray(v, dtype=float)[:3]
        return cls(m)

    @classmethod
    def rotation(
        cls, axis: ArrayLike, degrees: float, center: ArrayLike | None = None
    ) -> Transform:
        """Rotation by ``degrees`` about ``axis`` through ``center`` (the origin by default).

        Examples
        --------
        >>> t = Transform.rotation((0, 0, 1), 90, center=(1, 0, 0))
        >>> t.apply([[2.0, 0.0, 0.0]]).round(9)
        array([[1., 1., 0.]])
        """
        a = np.asarray(axis, dtype=float)
        n = np.linalg.norm(a)
        if n == 0:
            raise ValueError("rotation axis must not be zero")
        x, y, z = a / n
        t = math.radians(degrees)
        c, s, C = math.cos(t), math.sin(t), 1 - math.cos(t)
        m = np.eye(4)
        m[:3, :3] = [
            [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
        ]
        return cls._about(m, center)

    @classmethod
    def scaling(cls, s: float | ArrayLike, center: ArrayLike | None = None) -> Transform:
        """Uniform (a number) or per-axis (3 numbers) scaling about ``center``.

        Examples
        --------
        >>> Transform.scaling(2).apply([[1.0, 1.0, 1.0]])
        array([[2., 2., 2.]])
        >>> Transform.scaling((1, 1, 3), center=(0, 0, 1)).apply([[1.0, 1.0, 2.0]])
        array([[1., 1., 4.]])
        """
        m = np.eye(4)
        m[:3, :3] = np.diag(np.broadcast_to(np.asarray(s, dtype=float), (3,)))
        return cls._about(m, center)

    @classmethod
    def mirror(cls, normal: ArrayLike, point: ArrayLike = (0, 0, 0)) -> Transform:
        """Reflection in the plane through ``point`` with ``normal``.

        Examples
        --------
        >>> m = Transform.mirror((1, 0, 0), point=(1, 0, 0))
        >>> m.apply([[3.0, 2.0, 0.0]]), m.is_orientation_reversing
        (array([[-1.,  2.,  0.]]), True)
        """
        nv = np.asarray(normal, dtype=float)
        nv = nv / np.linalg.norm(nv)
        m = np.eye(4)
        m[:3, :3] -= 2 * np.outer(nv, nv)
        return cls._about(m, point)

    @classmethod
    def _about(cls, m: NDArray[np.float64], center: ArrayLike | None) -> Transform:
        if center is None:
            return cls(m)
        c = np.asarray(center, dtype=float)[:3]
        return cls.translation(c) @ cls(m) @ cls.translation(-c)

    def __matmul__(self, other: Transform) -> Transform:
        if not isinstance(other, Transform):
            return NotImplemented
        return Transform(self.matrix @ other.matrix)

    def inverse(self) -> Transform:
        """The inverse transform.

        Examples
        --------
        >>> t = Transform.translation((1, 2, 3)) @ Transform.scaling(2)
        >>> (t.inverse() @ t) == Transform.identity()
        True
        """
        return Transform(np.linalg.inv(self.matrix))

    @property
    def is_orientation_reversing(self) -> bool:
        """Whether the transform mirrors (negative determinant)."""
        return bool(np.linalg.det(self.matrix[:3, :3]) < 0)

    def apply(self, points: ArrayLike) -> NDArray[np.float64]:
        """Transform points.

        Parameters
        ----------
        points : array_like, shape (n, 3)
            Points.

        Returns
        -------
        ndarray, shape (n, 3)
            The transformed points.

        Examples
        --------
        >>> Transform.translation((0, 0, 5)).apply([[1.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        array([[1., 1., 5.],
               [0., 0., 6.]])
        """
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        return p @ self.matrix[:3, :3].T + self.matrix[:3, 3]

    def apply_vectors(self, vectors: ArrayLike) -> NDArray[np.float64]:
        """Transform direction vectors (the linear part only: no translation).

        Parameters
        ----------
        vectors : array_like, shape (n, 3)
            Directions.

        Returns
        -------
        ndarray, shape (n, 3)
            The transformed directions (not renormalised).

        Examples
        --------
        >>> t = Transform.translation((5, 5, 5)) @ Transform.scaling(2)
        >>> t.apply_vectors([[0.0, 0.0, 1.0]])
        array([[0., 0., 2.]])
        """
        return np.asarray(vectors, dtype=np.float64).reshape(-1, 3) @ self.matrix[:3, :3].T

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Transform) and bool(np.allclose(self.matrix, other.matrix))

    def __hash__(self) -> int:
        return hash(self.matrix.round(12).tobytes())

    def __repr__(self) -> str:
        return f"Transform({self.matrix.round(6).tolist()})"
