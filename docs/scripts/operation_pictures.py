"""Render one picture per modeling operation into docs/img/ops/ (matplotlib only).

Run from the repository root: ``python docs/scripts/operation_pictures.py``. Each picture
shows the input in grey and what the operation selected or created in colour, with the
labels the operation wrote deciding the colours, so the pictures double as a check that
selections by label pick what they should.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import shapely
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

import pgcad
from pgcad import F, ShapeList, ShapeType
from pgcad.build import faces_from_polygons
from pgcad.mesh import triangulate_faces

OUT = Path(__file__).resolve().parents[1] / "img" / "ops"
LIGHT = np.array([0.4, -0.6, 0.7]) / np.linalg.norm([0.4, -0.6, 0.7])
PALETTE = [
    (0.85, 0.33, 0.22),
    (0.23, 0.49, 0.77),
    (0.36, 0.66, 0.31),
    (0.93, 0.69, 0.13),
    (0.58, 0.40, 0.74),
    (0.40, 0.76, 0.79),
]


def draw(ax, faces: ShapeList, color_of: Callable[[ShapeList], list], alpha: float = 1.0):  # type: ignore[no-untyped-def]
    mesh = triangulate_faces(faces.model, faces.indices)
    tri = mesh.vertices[mesh.triangles.astype(np.int64)]
    base = np.array(color_of(faces), dtype=float)[mesh.triangle_face]
    shade = 0.55 + 0.45 * np.clip(mesh.face_normals[mesh.triangle_face] @ LIGHT, 0, 1)
    ax.add_collection3d(
        Poly3DCollection(
            tri,
            facecolors=np.clip(base * shade[:, None], 0, 1),
            edgecolors=(0.2, 0.2, 0.2, 0.25),
            linewidths=0.3,
            alpha=alpha,
        )
    )
    return mesh.vertices


def finish(ax, pts: np.ndarray, title: str, path: Path) -> None:  # type: ignore[no-untyped-def]
    lo, hi = pts.min(0), pts.max(0)
    c, r = (lo + hi) / 2, (hi - lo).max() / 2 + 0.5
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(max(c[2] - r, lo[2] - 0.1), c[2] + r)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=28, azim=-60)
    ax.set_axis_off()
    ax.set_title(title, fontsize=9)
    path.parent.mkdir(parents=True, exist_ok=True)
    plt.savefig(path, dpi=100, bbox_inches="tight")
    plt.close()


def by_label(key: str, values: list) -> Callable[[ShapeList], list]:  # type: ignore[type-arg]
    def color(fs: ShapeList) -> list:  # type: ignore[type-arg]
        v = fs.label_values(key).tolist()
        return [
            PALETTE[values.index(x) % len(PALETTE)] if x in values else (0.8, 0.8, 0.8) for x in v
        ]

    return color


def footprint_with_hole(m: pgcad.Model) -> ShapeList:
    poly = shapely.box(0, 0, 10, 8).difference(shapely.box(3, 3, 6, 5))
    return faces_from_polygons([poly], model=m)


def extrusion() -> None:
    with pgcad.Model() as m:
        f = footprint_with_hole(m)
        out = pgcad.FaceExtrusion("Extr1", f).set_value(4.0).apply()
        faces = out.of_type(ShapeType.SHELL).unfold(ShapeType.FACE)
        fig = plt.figure(figsize=(4, 3))
        ax = fig.add_subplot(projection="3d")
        color = by_label("RingNumber", [0, 1])
        pts = draw(ax, faces.labeled(Location="Side"), color)
        draw(ax, faces.labeled(Location="Top"), lambda s: [(0.9, 0.9, 0.85)] * len(s), 0.5)
        finish(
            ax,
            pts,
            "FaceExtrusion: side faces by RingNumber (0 red, 1 blue)",
            OUT / "face_extrusion.png",
        )


def transformation() -> None:
    with pgcad.Model() as m:
        f = faces_from_polygons([shapely.box(x * 6, 0, x * 6 + 4, 3) for x in range(3)], model=m)
        shells = (
            pgcad.FaceExtrusion("E", f)
            .set_value(F.centroid.x / 3 + 1)
            .apply()
            .of_type(ShapeType.SHELL)
        )
        turned = (
            pgcad.Transformation("Turn", shells)
            .set_value(
                lambda s: (
                    pgcad.Transform.translation((0, 7, 0))
                    @ pgcad.Transform.rotation((0, 0, 1), 30, center=s.centroid)
                )
            )
            .apply()
        )
        fig = plt.figure(figsize=(4, 3))
        ax = fig.add_subplot(projection="3d")
        pts = draw(ax, shells.unfold(ShapeType.FACE), lambda s: [(0.8, 0.8, 0.8)] * len(s))
        pts2 = draw(ax, turned.unfold(ShapeType.FACE), lambda s: [PALETTE[1]] * len(s))
        finish(
            ax,
            np.vstack([pts, pts2]),
            "Transformation: copies rotated about their centroid",
            OUT / "transformation.png",
        )


def materials_and_uvs() -> None:
    with pgcad.Model() as m:
        f = footprint_with_hole(m)
        faces = pgcad.FaceExtrusion("E", f).set_value(5.0).apply().unfold(ShapeType.FACE)
        walls = faces.labeled(Location="Side")
        pgcad.MaterialApplication("Paint", walls.where(F.normal.y < -0.5)).set_value(
            pgcad.Material("brick", "#a0522d")
        ).apply()
        pgcad.TextureMapping("UV", walls).set_value(
            pgcad.Projection("planar", tile_size=2.0)
        ).apply()

        def color(fs: ShapeList) -> list:  # type: ignore[type-arg]
            return [
                m_.base_color[:3] if m_ is not None else (0.85, 0.85, 0.8) for m_ in fs.materials
            ]

        fig = plt.figure(figsize=(4, 3))
        ax = fig.add_subplot(projection="3d")
        pts = draw(ax, walls, color)
        finish(
            ax,
            pts,
            "MaterialApplication: front walls (normal.y < -0.5) brick",
            OUT / "materials.png",
        )


def neighbours() -> None:
    with pgcad.Model():
        rng = np.random.default_rng(3)
        vs = ShapeList([pgcad.Vertex(*p, 0) for p in rng.uniform(0, 10, (40, 2))])
        out = pgcad.ConnectNeighbors("Net", vs).set_value(2.5).apply()
        edges = out.of_type(ShapeType.EDGE)
        fig = plt.figure(figsize=(4, 3))
        ax = fig.add_subplot(projection="3d")
        p = vs.model.pos.view()
        ev = vs.model.ev.view()[edges.indices]
        ax.add_collection3d(Line3DCollection(p[ev], colors=[PALETTE[1]], linewidths=1))
        ax.scatter(p[vs.indices, 0], p[vs.indices, 1], p[vs.indices, 2], color=PALETTE[0], s=8)
        finish(
            ax,
            p[vs.indices],
            f"ConnectNeighbors: {len(edges)} edges within 2.5 m",
            OUT / "connect_neighbors.png",
        )


def street_context() -> None:
    with pgcad.Model():
        fp = faces_from_polygons([shapely.box(0, 0, 10, 8), shapely.box(14, 2, 20, 9)])
        road = pgcad.Wire([pgcad.Vertex(-5, -4), pgcad.Vertex(25, -4)])
        walls = (
            pgcad.FaceExtrusion("E", fp)
            .set_value(6.0)
            .apply()
            .unfold(ShapeType.FACE)
            .labeled(Location="Side")
        )
        pgcad.StreetContext("Street", walls).set_value(ShapeList([road])).apply()
        fig = plt.figure(figsize=(4, 3))
        ax = fig.add_subplot(projection="3d")
        pts = draw(ax, walls, by_label("Street", ["Front", "Side", "Back"]))
        ax.plot([-5, 25], [-4, -4], [0, 0], color="k", linewidth=3)
        finish(
            ax, pts, "StreetContext: Front red, Side blue, Back green", OUT / "street_context.png"
        )


def main() -> None:
    for fn in (extrusion, transformation, materials_and_uvs, neighbours, street_context):
        fn()
        print("wrote", fn.__name__)


if __name__ == "__main__":
    main()
