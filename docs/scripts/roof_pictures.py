"""Render one picture per roof kind (a rectangle and an L-shape) into docs/img/roofs/.

Run from the repository root: ``python docs/scripts/roof_pictures.py`` (matplotlib only).
Each house is a 3 m FaceExtrusion with a RoofConstruction on its Top face; faces are
triangulated with :func:`pgcad.mesh.triangulate_faces` and coloured by ``RoofPart``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

import pgcad
from pgcad import FaceExtrusion, ShapeType
from pgcad.build import faces_from_rings
from pgcad.mesh import triangulate_faces
from pgcad.ops.roof import KINDS, Roof, RoofConstruction
from pgcad.testing import lshape

OUT = Path(__file__).resolve().parents[1] / "img" / "roofs"
COLORS = {
    "Slope": (0.72, 0.30, 0.22),
    "Gable": (0.93, 0.86, 0.70),
    "Flat": (0.55, 0.55, 0.58),
    "Wall": (0.93, 0.86, 0.70),
    None: (0.90, 0.90, 0.88),  # the body's walls
}
LIGHT = np.array([0.4, -0.6, 0.7]) / np.linalg.norm([0.4, -0.6, 0.7])


def houses(kind: str) -> tuple[pgcad.Model, pgcad.ShapeList]:
    """A 12 x 7 rectangle and an L-shape side by side, each extruded and roofed."""
    rect = np.array([[0, 0], [12, 0], [12, 7], [0, 7]], float)
    ell = lshape(12, 11, 6, 5) + np.array([17.0, -2.0])
    rings = [rect, ell]
    pos = np.concatenate([np.column_stack([r, np.zeros(len(r))]) for r in rings])
    m = pgcad.Model()
    faces = faces_from_rings(pos, [len(r) for r in rings], [1, 1], model=m)
    bodies = FaceExtrusion("Body", faces).set_value(3.0).apply().of_type(ShapeType.SHELL)
    tops = bodies.unfold(ShapeType.FACE).labeled(Location="Top")
    roofs = RoofConstruction("Roof", tops).set_value(Roof(kind)).apply().of_type(ShapeType.SHELL)
    fused = pgcad.fuse_shells(bodies, roofs)
    return m, fused


def render(kind: str, path: Path) -> None:
    m, shells = houses(kind)
    faces = shells.unfold(ShapeType.FACE)
    mesh = triangulate_faces(m, faces.indices)
    parts = faces.label_values("RoofPart")
    tri = mesh.vertices[mesh.triangles.astype(np.int64)]
    fpart = parts[mesh.triangle_face]
    n = mesh.face_normals[mesh.triangle_face]
    shade = 0.55 + 0.45 * np.clip(n @ LIGHT, 0, 1)
    base = np.array([COLORS.get(p if isinstance(p, str) else None, COLORS[None]) for p in fpart])
    col = np.clip(base * shade[:, None], 0, 1)
    fig = plt.figure(figsize=(4, 3), dpi=100)
    ax = fig.add_subplot(projection="3d")
    pc = Poly3DCollection(tri, facecolors=col, edgecolors=col, linewidths=0.2)
    ax.add_collection3d(pc)
    # the edges of the faces (not the triangulation's diagonals)
    ev = m.ev.view()[shells.unfold(ShapeType.EDGE).indices]
    segs = m.pos.view()[ev]
    ax.add_collection3d(Line3DCollection(segs, colors=(0.15, 0.15, 0.15, 0.35), linewidths=0.3))
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(0, hi[2])
    ax.set_box_aspect(tuple(hi - np.array([*lo[:2], 0.0])), zoom=1.05)
    ax.view_init(elev=30, azim=-58)
    ax.set_axis_off()
    ax.set_title(kind, fontsize=11, y=0.92)
    fig.subplots_adjust(0, 0, 1, 1)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for kind in KINDS:
        render(kind, OUT / f"{kind}.png")
        print(OUT / f"{kind}.png")


if __name__ == "__main__":
    main()
