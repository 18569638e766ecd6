"""Tests of TextureMapping / Projection / copy_uvs (pgcad.ops.texture)."""

from __future__ import annotations

import time

import numpy as np
import pytest

import pgcad
from pgcad import F, Face, FaceExtrusion, Projection, ShapeList, ShapeType, TextureMapping
from pgcad.build import faces_from_rings
from pgcad.copying import copy_shapes
from pgcad.geometry import face_corners
from pgcad.mesh import triangulate_faces
from pgcad.ops.texture import copy_uvs, project_uvs, set_face_uvs


def rect(w: float, h: float, model: pgcad.Model) -> ShapeList:
    return faces_from_rings([[0, 0, 0], [w, 0, 0], [w, h, 0], [0, h, 0]], [4], [1], model=model)


def box(model: pgcad.Model, w: float = 4, d: float = 2, h: float = 3) -> ShapeList:
    return (
        FaceExtrusion("E", rect(w, d, model)).set_value(float(h)).apply().of_type(ShapeType.SHELL)
    )


def corner_positions(model: pgcad.Model, face: int) -> np.ndarray:
    verts, *_ = face_corners(model, np.array([face]))
    return model.pos.view()[verts]


# ----------------------------------------------------------------------------- Projection
def test_projection_values() -> None:
    assert Projection("planar").tile_size is None
    assert Projection("box", 2).tile_size == (2.0, 2.0)
    assert Projection("box", (1, 3)).tile_size == (1.0, 3.0)
    assert Projection.of("cylindrical") == Projection("cylindrical")
    assert Projection.of(("planar", 2.0)) == Projection("planar", 2.0)
    assert Projection.of((1.0, 2.0)) == Projection("planar", (1.0, 2.0))
    with pytest.raises(ValueError, match="unknown projection"):
        Projection("spherical")
    with pytest.raises(ValueError, match="positive"):
        Projection("planar", 0)
    with pytest.raises(ValueError):
        Projection("planar", (1, 2, 3))
    with pytest.raises(TypeError):
        Projection.of(object())
    assert hash(Projection("box", 1)) == hash(Projection("box", 1.0))


# ----------------------------------------------------------------------------- planar
def test_planar_tile_and_fit() -> None:
    with pgcad.Model() as m:
        f = rect(4, 2, m)
    out = TextureMapping("UV", f).set_value(Projection("planar", (2.0, 1.0))).apply()
    assert out == f
    assert np.allclose(f.first.uvs, [[0, 0], [2, 0], [2, 2], [0, 2]])
    TextureMapping("UV", f).set_value("planar").apply()
    assert np.allclose(f.first.uvs, [[0, 0], [1, 0], [1, 1], [0, 1]])


def test_planar_follows_scope_of_vertical_face() -> None:
    with pgcad.Model() as m:
        f = faces_from_rings([[0, 0, 0], [3, 0, 0], [3, 0, 6], [0, 0, 6]], [4], [1], model=m)
    TextureMapping("UV", f).set_value(Projection("planar", 3.0)).apply()
    sc = f.first.scope
    local = sc.to_local(corner_positions(m, f.indices[0]))
    assert np.allclose(f.first.uvs, local[:, :2] / 3.0)
    assert np.allclose(f.first.uvs, [[0, 0], [1, 0], [1, 2], [0, 2]])


def test_holes_corner_order() -> None:
    with pgcad.Model() as m:
        sq = np.array([[0, 0, 0], [4, 0, 0], [4, 4, 0], [0, 4, 0]], float)
        hole = np.array([[1, 1, 0], [3, 1, 0], [3, 3, 0], [1, 3, 0]], float)
        f = faces_from_rings(np.vstack([sq, hole]), [4, 4], [2], model=m)
    TextureMapping("UV", f).set_value(Projection("planar", 1.0)).apply()
    uv = f.first.uvs
    assert uv.shape == (8, 2)
    p = corner_positions(m, f.indices[0])
    assert np.allclose(uv, p[:, :2])  # scope origin (0, 0), axes x, y


# ----------------------------------------------------------------------------- box
def test_box_projection_on_extruded_box() -> None:
    with pgcad.Model() as m:
        shell = box(m, 4, 2, 3)
    out = TextureMapping("UV", shell).set_value(Projection("box", 1.0)).apply()
    assert out == shell
    faces = shell.unfold(ShapeType.FACE)
    for f in faces:
        n = np.asarray(f.normal)
        p = corner_positions(m, f.index)
        ax = int(np.argmax(np.abs(n)))
        other = [k for k in range(3) if k != ax]
        uv = f.uvs
        # The UVs are the two other world coordinates, up to sign: the face's extent.
        assert np.allclose(
            np.sort(np.abs(np.ptp(uv, axis=0))), np.sort(np.ptp(p[:, other], axis=0))
        )
        if ax != 2:
            assert np.allclose(uv[:, 1], p[:, 2])  # v is height on walls
    # Fit to 0..1
    TextureMapping("UV", shell).set_value("box").apply()
    for f in faces:
        uv = f.uvs
        assert np.allclose(uv.min(0), 0) and np.allclose(uv.max(0), 1)


def test_box_not_mirrored_from_outside() -> None:
    """Seen from outside, u runs to the right: (du x dv) points along the normal."""
    with pgcad.Model() as m:
        shell = box(m, 4, 2, 3)
    TextureMapping("UV", shell).set_value(Projection("box", 1.0)).apply()
    for f in shell.unfold(ShapeType.FACE):
        p = corner_positions(m, f.index)
        uv = f.uvs
        # Gradient of u and v in 3D over the face: solve p - p0 = a du + b dv.
        A = np.column_stack([uv[1:] - uv[0]])
        coef, *_ = np.linalg.lstsq(A, p[1:] - p[0], rcond=None)
        du, dv = coef[0], coef[1]
        assert np.dot(np.cross(du, dv), np.asarray(f.normal)) > 0


# ----------------------------------------------------------------------------- cylindrical
def test_cylindrical() -> None:
    k, r = 24, 2.0
    a = np.linspace(0, 2 * np.pi, k, endpoint=False)
    ring = np.column_stack([10 + r * np.cos(a), 5 + r * np.sin(a), np.zeros(k)])
    with pgcad.Model() as m:
        base = faces_from_rings(ring, [k], [1], model=m)
        shell = FaceExtrusion("E", base).set_value(4.0).apply().of_type(ShapeType.SHELL)
    TextureMapping("UV", shell).set_value(Projection("cylindrical", 1.0)).apply()
    sides = shell.unfold(ShapeType.FACE).labeled(Location="Side")
    assert len(sides) == k
    for f in sides:
        uv, p = f.uvs, corner_positions(m, f.index)
        assert np.allclose(uv[:, 1], p[:, 2])
        # Each side face spans one k-th of the circumference (no seam jump).
        width = np.ptp(uv[:, 0])
        assert width == pytest.approx(2 * np.pi * r / k, rel=0.05)
    TextureMapping("UV", shell).set_value("cylindrical").apply()
    for f in sides:
        uv = f.uvs
        assert np.ptp(uv[:, 0]) == pytest.approx(1 / k, rel=0.05)
        assert np.allclose(np.sort(np.unique(np.round(uv[:, 1], 9))), [0, 1])


# ----------------------------------------------------------------------------- operation
def test_acts_on_solids_and_ignores_others() -> None:
    with pgcad.Model() as m:
        shell = box(m)
        solid = pgcad.Solid(shell.first)
        v = pgcad.Vertex(0, 0, 0)
    inputs = ShapeList([v, solid])
    out = TextureMapping("UV", inputs).set_value("box").apply()
    assert out == inputs  # ignored first, then operated; nothing created
    assert all(f.uvs is not None for f in solid.shells.first.faces)
    assert len(shell.unfold(ShapeType.FACE).labeled(Operation="UV", Projection="box")) == 6


def test_condition_and_per_shape_values() -> None:
    with pgcad.Model() as m:
        faces = ShapeList([*rect(1, 1, m), *rect(4, 4, m), *rect(8, 8, m)])
    op = (
        TextureMapping("UV", faces)
        .set_condition(F.area > 3)
        .set_value(lambda f: Projection("planar", 2.0 if f.area < 20 else 4.0))
    )
    out = op.apply()
    assert out == ShapeList([faces[0], faces[1], faces[2]])
    assert faces[0].uvs is None
    assert np.allclose(faces[1].uvs.max(0), [2, 2])
    assert np.allclose(faces[2].uvs.max(0), [2, 2])


def test_f_expression_tile_sizes() -> None:
    with pgcad.Model() as m:
        faces = ShapeList([*rect(2, 2, m), *rect(4, 4, m)])
    TextureMapping("UV", faces).set_value(F.area**0.5).apply()  # tile = side: fits once
    for f in faces:
        assert np.allclose(f.uvs.max(0), [1, 1])


def test_per_face_values_stay_vectorized() -> None:
    """20 000 distinct tile sizes (an F expression) and mixed kinds (a callable)."""
    k = 20000
    rng = np.random.default_rng(2)
    base = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    pos = (base[None] * rng.uniform(1, 3, (k, 1, 1)) + rng.random((k, 1, 3)) * 100).reshape(-1, 3)
    with pgcad.Model() as m:
        faces = faces_from_rings(pos, np.full(k, 4), np.ones(k, int), model=m)
    t = time.perf_counter()
    TextureMapping("UV", faces).set_value(F.area**0.5).apply()  # tile = side: fits once
    assert time.perf_counter() - t < 3.0
    uv = m.uv_data.view()[m.uv_start.view()[faces.indices[:50]]]
    assert np.allclose(uv, 0)
    assert np.allclose(faces[7].uvs.max(0), 1) and np.allclose(faces[k - 1].uvs.max(0), 1)
    kinds = ["planar", Projection("box", 0.5), "cylindrical"]
    TextureMapping("UV", faces[:300]).set_value(lambda f: kinds[f.index % 3]).apply()
    labs = faces[:300].label_values("Projection").tolist()
    assert labs[:3] == ["planar", "box", "cylindrical"]
    assert np.allclose(faces[1].uvs, project_uvs(m, faces.indices[1:2], Projection("box", 0.5)))
    with pytest.raises(ValueError, match="positive"):
        TextureMapping("UV", faces[:2]).set_value(F.area * 0).apply()


def test_remapping_appends_and_repoints() -> None:
    with pgcad.Model() as m:
        f = rect(4, 2, m)
    TextureMapping("A", f).set_value("planar").apply()
    s0, n0 = int(m.uv_start.view()[f.indices[0]]), len(m.uv_data)
    TextureMapping("B", f).set_value(Projection("planar", 1.0)).apply()
    assert len(m.uv_data) == n0 + 4
    assert int(m.uv_start.view()[f.indices[0]]) == n0 != s0
    assert f.first.labels[-1] == {"Operation": "B", "Projection": "planar"}


def test_uvs_match_triangle_mesh_corners() -> None:
    with pgcad.Model() as m:
        shell = box(m)
    TextureMapping("UV", shell).set_value(Projection("box", 1.0)).apply()
    faces = shell.unfold(ShapeType.FACE).indices
    mesh = triangulate_faces(m, faces)
    starts = m.uv_start.view()[faces]
    first_corner = np.searchsorted(mesh.corner_face, np.arange(len(faces)))
    k = np.arange(len(mesh.corner_face)) - first_corner[mesh.corner_face]
    uv = m.uv_data.view()[starts[mesh.corner_face] + k]
    assert uv.shape == (len(mesh.vertices), 2)
    # box with tile 1: the UVs are coordinates of the corner (up to sign)
    p = mesh.vertices
    assert np.all(np.isclose(np.abs(uv[:, :, None]), np.abs(p[:, None, :])).any(axis=2))


def test_bad_value_rolls_back() -> None:
    with pgcad.Model() as m:
        f = rect(1, 1, m)
    n = len(m.uv_data)
    with pytest.raises(ValueError):
        TextureMapping("UV", f).set_value("spherical").apply()
    assert len(m.uv_data) == n and f.first.uvs is None


def test_vectorized_many_faces_fast() -> None:
    k = 20000
    rng = np.random.default_rng(1)
    base = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    pos = (base[None] + rng.random((k, 1, 3)) * 100).reshape(-1, 3)
    with pgcad.Model() as m:
        faces = faces_from_rings(pos, np.full(k, 4), np.ones(k, int), model=m)
    for proj in ("planar", Projection("box", 2.0), Projection("cylindrical", 2.0)):
        t = time.perf_counter()
        TextureMapping("UV", faces).set_value(proj).apply()
        assert time.perf_counter() - t < 2.0
    assert (m.uv_start.view()[faces.indices] >= 0).all()


# ----------------------------------------------------------------------------- storage helpers
def test_project_and_set_helpers() -> None:
    with pgcad.Model() as m:
        f = rect(2, 2, m)
    uv = project_uvs(m, f.indices, "planar")
    set_face_uvs(m, f.indices, uv)
    assert np.allclose(f.first.uvs, uv)
    with pytest.raises(pgcad.GeometryError):
        set_face_uvs(m, f.indices, uv[:3])
    with pytest.raises(pgcad.GeometryError):
        set_face_uvs(m, f.indices, np.full((4, 2), np.nan))


def test_copy_uvs_through_copy_shapes() -> None:
    with pgcad.Model() as m:
        shell = box(m)
    TextureMapping("UV", shell).set_value(Projection("box", 1.0)).apply()
    mat = np.eye(4)
    mat[:3, 3] = [10, 0, 0]
    copy = copy_shapes(shell, mat[None])
    old = shell.unfold(ShapeType.FACE)
    new = copy.unfold(ShapeType.FACE)
    assert len(new) == len(old)
    for a, b in zip(old, new, strict=True):
        assert np.array_equal(a.uvs, b.uvs)
    # Faces without UVs stay without.
    with pgcad.Model() as m2:
        g = rect(1, 1, m2)
    assert copy_shapes(g).first.uvs is None


@pytest.mark.parametrize("mirror", [False, True])
def test_copy_uvs_follow_corners_of_mirrored_copies(mirror: bool) -> None:
    with pgcad.Model() as m:
        sq = np.array([[0, 0, 0], [4, 0, 0], [4, 3, 0], [1, 3, 0], [0, 2, 0]], float)
        hole = np.array([[1, 1, 0], [2, 1, 0], [2, 2, 0]], float)
        f = faces_from_rings(np.vstack([sq, hole]), [5, 3], [2], model=m)
        shell = FaceExtrusion("E", f).set_value(2.0).apply().of_type(ShapeType.SHELL)
    TextureMapping("UV", shell).set_value(Projection("box", 1.0)).apply()
    mat = np.diag([-1.0 if mirror else 1.0, 1.0, 1.0, 1.0])
    mat[:3, 3] = [20, 0, 0]
    copy = copy_shapes(shell, mat[None])
    for a, b in zip(shell.unfold(ShapeType.FACE), copy.unfold(ShapeType.FACE), strict=True):
        pa = corner_positions(m, a.index) @ mat[:3, :3].T + mat[:3, 3]
        pb = corner_positions(m, b.index)
        # The UV of every copied corner is the UV of the original corner it came from.
        match = np.argmin(np.linalg.norm(pb[:, None] - pa[None], axis=2), axis=1)
        assert np.allclose(b.uvs, a.uvs[match])
    from pgcad.uvs import reversed_copies

    flips = reversed_copies(m, shell.unfold(ShapeType.FACE).indices,
                             copy.unfold(ShapeType.FACE).indices)  # fmt: skip
    assert flips.all() == mirror and flips.any() == mirror


def test_copy_uvs_reversed_rings() -> None:
    with pgcad.Model() as m:
        f = rect(2, 1, m)
        g = faces_from_rings([[0, 0, 0], [0, 1, 0], [2, 1, 0], [2, 0, 0]], [4], [1], model=m)
    set_face_uvs(m, f.indices, np.arange(8, dtype=float).reshape(4, 2))
    copy_uvs(m, f.indices, g.indices, reversed_rings=np.array([True]))
    assert g.first.uvs.tolist() == [[0, 1], [6, 7], [4, 5], [2, 3]]
    copy_uvs(m, f.indices, g.indices)
    assert np.array_equal(g.first.uvs, f.first.uvs)
    with pytest.raises(ValueError):
        copy_uvs(m, f.indices, np.array([], dtype=np.int64))


def test_face_class_exported() -> None:
    assert pgcad.TextureMapping is TextureMapping and pgcad.ops.Projection is Projection
    assert issubclass(TextureMapping, pgcad.Operation)
    assert Face is pgcad.Face
