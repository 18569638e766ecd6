"""Triangle meshes of faces (Rust batch triangulation over flat CSR arrays) with per-triangle
provenance."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from pgcad import _core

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
    and triangulated with holes (a face with holes swept into monotone pieces, every
    ring vertex a corner; concave faces ear-clipped), in one ``pgcad._core.face_mesh``
    call (rings gathered from the model, then ``triangulate_batch_3d``).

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
    # rings, corner positions, normals and triangles in one pass over the model's arrays
    verts, corner_face, pos, normals_f, tris, tri_face = _core.face_mesh(
        model.f_woff.view(), model.f_w.view(), model.w_voff.view(), model.w_v.view(),
        model.pos.view().reshape(-1), model.f_normal.view().reshape(-1), faces,
    )  # fmt: skip
    pos = pos.reshape(-1, 3)
    normals_f = normals_f.reshape(-1, 3)
    tri = tris.reshape(-1, 3)
    return TriangleMesh(
        vertices=pos,
        triangles=tri,
        corner_face=corner_face,
        corner_vertex=verts,
        triangle_face=tri_face,
        face_normals=normals_f,
    )
