"""Triangle meshes of faces (Rust batch triangulation over flat CSR arrays) with per-triangle
provenance."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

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


def triangulate_faces(
    model: Model, faces: NDArray[np.int64], *, holes_only: bool = False
) -> TriangleMesh:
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
    holes_only : bool
        Triangulate only the faces with holes; the others get their corners and normal
        but no triangles (for writers that write them as polygons, as OBJ does).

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
    if holes_only:
        return _holed_triangles(model, faces)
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


def _holed_triangles(model: Model, faces: NDArray[np.int64]) -> TriangleMesh:
    """:func:`triangulate_faces` with triangles for the faces with holes only: the corners
    of every face (the same rings and order), the triangles of the holed ones, renumbered
    from their own corners to those of all faces."""
    from pgcad.geometry import face_corners

    verts, ring_len, ring_face, _n = face_corners(model, faces)
    corner_face = np.repeat(ring_face, ring_len)
    per_face = np.bincount(corner_face, minlength=len(faces))
    first = np.r_[0, np.cumsum(per_face)[:-1]]
    holed = np.flatnonzero(np.bincount(ring_face, minlength=len(faces)) > 1)
    tri = np.zeros((0, 3), dtype=np.uint32)
    tri_face = np.zeros(0, dtype=np.int64)
    if len(holed):
        sub = triangulate_faces(model, faces[holed])
        sub_first = np.r_[0, np.cumsum(np.bincount(sub.corner_face, minlength=len(holed)))[:-1]]
        shift = (first[holed] - sub_first)[sub.triangle_face]
        tri = (sub.triangles.astype(np.int64) + shift[:, None]).astype(np.uint32)
        tri_face = holed[sub.triangle_face]
    return _CornerMesh(
        model.pos.view(),
        triangles=tri,
        corner_face=corner_face,
        corner_vertex=verts,
        triangle_face=tri_face,
        face_normals=model.f_normal.view()[faces],
    )


class _CornerMesh(TriangleMesh):
    """A :class:`TriangleMesh` whose ``vertices`` (a copy of the model position of each
    corner) are gathered on first access: the writers of polygons (OBJ) read the model's
    positions themselves and most often never need them.

    Examples
    --------
    >>> m = _CornerMesh(np.array([[0.0, 0, 0], [1, 2, 3]]), triangles=np.zeros((0, 3), np.uint32),
    ...     corner_face=np.zeros(3, np.int64), corner_vertex=np.array([1, 0, 1]),
    ...     triangle_face=np.zeros(0, np.int64), face_normals=np.array([[0.0, 0, 1]]))
    >>> m.vertices[:, 2].tolist()
    [3.0, 0.0, 3.0]
    """

    def __init__(self, pos: NDArray[np.float64], **fields: NDArray[Any]) -> None:
        self._pos: NDArray[np.float64] | None = pos
        self._vertices: NDArray[np.float64] | None = None
        super().__init__(vertices=None, **fields)  # type: ignore[arg-type]

    @property  # type: ignore[override]
    def vertices(self) -> NDArray[np.float64]:
        """``(n, 3) float64`` the model position of each corner."""
        if self._vertices is None:
            assert self._pos is not None
            self._vertices = self._pos[self.corner_vertex]
            self._pos = None
        return self._vertices

    @vertices.setter
    def vertices(self, value: NDArray[np.float64] | None) -> None:
        self._vertices = value
