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
        """The identity."""
        return cls()

    @classmethod
    def translation(cls, v: ArrayLike) -> Transform:
        """Translation by ``v``."""
        m = np.eye(4)
        m[:3, 3] = np.asarray(v, dtype=float)[:3]
        return cls(m)

    @classmethod
    def rotation(
        cls, axis: ArrayLike, degrees: float, center: ArrayLike | None = None
    ) -> Transform:
        """Rotation by ``degrees`` about ``axis`` through ``center`` (the origin by default)."""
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
        """Uniform (a number) or per-axis (3 numbers) scaling about ``center``."""
        m = np.eye(4)
        m[:3, :3] = np.diag(np.broadcast_to(np.asarray(s, dtype=float), (3,)))
        return cls._about(m, center)

    @classmethod
    def mirror(cls, normal: ArrayLike, point: ArrayLike = (0, 0, 0)) -> Transform:
        """Reflection in the plane through ``point`` with ``normal``."""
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
        """The inverse transform."""
        return Transform(np.linalg.inv(self.matrix))

    @property
    def is_orientation_reversing(self) -> bool:
        """Whether the transform mirrors (negative determinant)."""
        return bool(np.linalg.det(self.matrix[:3, :3]) < 0)

    def apply(self, points: ArrayLike) -> NDArray[np.float64]:
        """Transform ``(n, 3)`` points."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        return p @ self.matrix[:3, :3].T + self.matrix[:3, 3]

    def apply_vectors(self, vectors: ArrayLike) -> NDArray[np.float64]:
        """Transform ``(n, 3)`` direction vectors (no translation)."""
        return np.asarray(vectors, dtype=np.float64).reshape(-1, 3) @ self.matrix[:3, :3].T

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Transform) and bool(np.allclose(self.matrix, other.matrix))

    def __hash__(self) -> int:
        return hash(self.matrix.round(12).tobytes())

    def __repr__(self) -> str:
        return f"Transform({self.matrix.round(6).tolist()})"
