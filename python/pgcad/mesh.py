"""Triangle meshes of faces (Rust earcut over flat CSR arrays) with per-triangle provenance."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad._arrays import offsets_from_lengths
from pgcad.geometry import face_corners

if TYPE_CHECKING:
    from pgcad.model import Model

__all__ = ["TriangleMesh", "triangulate_faces"]


@dataclass
class TriangleMesh:
    """Triangles of a set of faces.

    Attributes
    ----------
    vertices : (n, 3) float64
        One row per face corner (faces do not share rows, so per-face normals and UVs fit).
    triangles : (m, 3) uint32
        Corner indices, counter-clockwise seen from the face normal.
    corner_face : (n,) int64
        Position (in the input face array) of the face of each corner.
    corner_vertex : (n,) int64
        Model vertex index of each corner.
    triangle_face : (m,) int64
        Position (in the input face array) of the face of each triangle (provenance).
    face_normals : (k, 3) float64
        Unit normal of each input face.
    normals : (n, 3) float64
        Face normal at each corner (computed on access).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, Vertex, Wire
    >>> with pgcad.Model() as m:
    ...     ring = [Vertex(0, 0, 0), Vertex(2, 0, 0), Vertex(2, 1, 0), Vertex(0, 1, 0)]
    ...     f = Face(Wire(ring, closed=True))
    >>> mesh = triangulate_faces(m, np.array([f.index]))
    >>> mesh.vertices.shape, mesh.triangles.shape, mesh.triangle_face.tolist()
    ((4, 3), (2, 3), [0, 0])
    >>> mesh.normals[0]
    array([0., 0., 1.])
    """

    vertices: NDArray[np.float64]
    triangles: NDArray[np.uint32]
    corner_face: NDArray[np.int64]
    corner_vertex: NDArray[np.int64]
    triangle_face: NDArray[np.int64]
    face_normals: NDArray[np.float64]

    @property
    def normals(self) -> NDArray[np.float64]:
        """``(n, 3) float64`` the face normal at each corner."""
        return self.face_normals[self.corner_face]


def triangulate_faces(model: Model, faces: NDArray[np.int64]) -> TriangleMesh:
    """Triangulate faces of a model in one batch call.

    Each face is projected into its own plane (x along its first edge, y = normal x x)
    and ear-clipped with holes by ``pgcad._core.triangulate_batch``.

    Parameters
    ----------
    model : Model
    faces : ndarray of int64, shape (k,)
        Face indices.

    Returns
    -------
    TriangleMesh
        The corners and triangles, with the face of each.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, Vertex, Wire
    >>> with pgcad.Model() as m:
    ...     ring = [Vertex(0, 0, 0), Vertex(2, 0, 0), Vertex(2, 1, 0), Vertex(0, 1, 0)]
    ...     f = Face(Wire(ring, closed=True))
    >>> mesh = triangulate_faces(m, np.array([f.index, f.index]))
    >>> len(mesh.triangles), mesh.triangle_face.tolist()
    (4, [0, 0, 1, 1])
    """
    faces = np.asarray(faces, dtype=np.int64)
    verts, ring_len, ring_face, _ring_no = face_corners(model, faces)
    # row gathers by np.take: one copy per row (fancy indexing of (n, 3) rows is slower)
    pos = np.take(model.pos.view(), verts, axis=0)
    normals_f = np.take(model.f_normal.view(), faces, axis=0)
    corner_face = np.repeat(ring_face, ring_len)
    ring_off = offsets_from_lengths(ring_len)
    poly_off = offsets_from_lengths(np.bincount(ring_face, minlength=len(faces)))
    tris, tri_off = _core.triangulate_batch_3d(
        np.ascontiguousarray(pos).reshape(-1),
        np.ascontiguousarray(normals_f).reshape(-1),
        ring_off,
        poly_off,
    )
    tri = tris.reshape(-1, 3)
    tri_face = np.repeat(np.arange(len(faces)), np.diff(tri_off))
    return TriangleMesh(
        vertices=pos,
        triangles=tri,
        corner_face=corner_face,
        corner_vertex=verts,
        triangle_face=tri_face,
        face_normals=normals_f,
    )
