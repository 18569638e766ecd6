"""Render one picture per grammar operation into docs/img/grammar/ (matplotlib only).

Run from the repository root: ``python docs/scripts/grammar_pictures.py``. Each picture
shows what the operation made, coloured by the labels it wrote (so the pictures double as
a check that selections by label pick what they should); the drawing helpers are those of
``operation_pictures.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parent))

from operation_pictures import PALETTE, by_label, draw, finish

import pgcad
from pgcad import (
    Boolean,
    F,
    Facade,
    FacadeLayout,
    Floating,
    Insert,
    Inset,
    Opening,
    Repeat,
    Setback,
    ShapeList,
    ShapeType,
    SharedWalls,
    Split,
    Taper,
)
from pgcad.assets import window_frame
from pgcad.build import faces_from_polygons

OUT = Path(__file__).resolve().parents[1] / "img" / "grammar"
T = ShapeType
GREY = (0.8, 0.8, 0.8)


def _box(m: pgcad.Model, w: float = 10.0, d: float = 6.0, h: float = 9.0) -> ShapeList:
    fp = faces_from_polygons([shapely.box(0, 0, w, d)], model=m)
    return pgcad.FaceExtrusion("Mass", fp).set_value(h).apply().of_type(T.SHELL)


def _ax():  # type: ignore[no-untyped-def]
    return plt.figure(figsize=(4, 4)).add_subplot(projection="3d")


def split() -> None:
    with pgcad.Model() as m:
        walls = _box(m).unfold(T.FACE).labeled(Location="Side")
        floors = Split("Floors", walls, axis="y").set_value([3.5, Repeat([Floating(2.75)])])
        floors = floors.apply().of_type(T.FACE).labeled(Operation="Floors")
        tiles = Split("Tiles", floors).set_value([Repeat([Floating(1.0), 1.2, Floating(1.0)])])
        shell = tiles.apply().of_type(T.SHELL).last
        ax = _ax()
        pts = draw(ax, shell.faces, lambda fs: [
            PALETTE[0] if p == 1 else (PALETTE[1] if s == 0 else GREY)
            for p, s in zip(fs.label_values("PatternIndex").tolist(),
                            fs.label_values("SplitIndex").tolist(), strict=True)])  # fmt: skip
        finish(ax, pts, "Split: floors (y), then window tiles (x); tiles red", OUT / "split.png")


def inset() -> None:
    with pgcad.Model() as m:
        wall = _box(m).unfold(T.FACE).labeled(Location="Side", SideIndex=0)
        out = Inset("Frame", wall).set_value(1.0).apply()
        shell = out.of_type(T.SHELL).last
        ax = _ax()
        pts = draw(ax, shell.faces, by_label("Location", ["Inner", "Border"]))
        finish(ax, pts, "Inset 1 m: Inner red, Border blue", OUT / "inset.png")


def setback() -> None:
    with pgcad.Model() as m:
        top = _box(m, 12, 8, 6).unfold(T.FACE).labeled(Location="Top")
        out = Setback("Back", top).set_value(2.0).on(lambda e: e.centroid[1] < 0.1).apply()
        faces = out.of_type(T.FACE).where(F.label("Location").isin(["Setback", "Remainder"]))
        rest = Taper("Upper", faces.labeled(Location="Remainder")).set_value(3.0).apply()
        ax = _ax()
        pts = draw(ax, faces, by_label("Location", ["Setback", "Remainder"]))
        draw(ax, rest.of_type(T.SHELL).unfold(T.FACE), lambda fs: [PALETTE[3]] * len(fs))
        finish(ax, pts, "Setback 2 m on the front edge (red); the rest tapered",
               OUT / "setback.png")  # fmt: skip


def taper() -> None:
    with pgcad.Model() as m:
        fp = faces_from_polygons([shapely.box(0, 0, 12, 6), shapely.box(16, 0, 22, 6)], model=m)
        out = Taper("Roof", fp).set_value(4.0).apply().of_type(T.SHELL)
        ax = _ax()
        pts = draw(ax, out.unfold(T.FACE), by_label("Location", ["Side", "Bottom"]))
        finish(ax, pts, "Taper 4 m: a ridge on the long face, an apex on the square",
               OUT / "taper.png")  # fmt: skip


def opening() -> None:
    with pgcad.Model() as m:
        wall = _box(m).unfold(T.FACE).labeled(Location="Side", SideIndex=0)
        tiles = Split("T", wall).set_value([Repeat([Floating(1.0), 1.5, Floating(1.0)])])
        panes = tiles.apply().of_type(T.FACE).labeled(PatternIndex=1)
        rows = Split("R", panes, axis="y").set_value([Repeat([Floating(0.8), 1.5, Floating(0.7)])])
        glass = rows.apply().of_type(T.FACE).labeled(Operation="R", PatternIndex=1)
        shell = Opening("Win", glass).set_value(0.4).apply().of_type(T.SHELL).last
        ax = _ax()
        pts = draw(ax, shell.faces, by_label("Location", ["Back", "Reveal"]))
        finish(ax, pts, f"Opening 0.4 m: Back red, Reveal blue (closed: {shell.is_closed})",
               OUT / "opening.png")  # fmt: skip


def insert() -> None:
    with pgcad.Model() as m:
        wall = _box(m).unfold(T.FACE).labeled(Location="Side", SideIndex=0)
        tiles = Split("T", wall).set_value([Repeat([Floating(1.0), 1.5, Floating(1.0)])])
        panes = tiles.apply().of_type(T.FACE).labeled(PatternIndex=1)
        rows = Split("R", panes, axis="y").set_value([Repeat([Floating(0.8), 1.5, Floating(0.7)])])
        glass = rows.apply().of_type(T.FACE).labeled(Operation="R", PatternIndex=1)
        frames = Insert("Frame", glass, window_frame()).apply().of_type(T.SHELL)
        ax = _ax()
        pts = draw(ax, wall, lambda fs: [GREY] * len(fs), alpha=0.6)
        draw(ax, frames.unfold(T.FACE), by_label("Part", ["Frame", "Mullion"]))
        finish(ax, pts, "Insert window_frame() into each pane: Frame red, Mullion blue",
               OUT / "insert.png")  # fmt: skip


def facade() -> None:
    with pgcad.Model() as m:
        walls = _box(m, 12.0, 8.0, 10.0).unfold(T.FACE).labeled(Location="Side")
        door = np.asarray(walls.label_values("SideIndex"), dtype=object) == 0
        op = Facade("Facade", walls).set_value(FacadeLayout(ground=4.0, storey=3.0, door=door))
        op.apply()
        house = op.rebuilt.last
        ax = _ax()
        colour = by_label("Part", ["Margin", "Sill", "Lintel"])

        def colours(fs: ShapeList) -> list:  # type: ignore[type-arg]
            base = colour(fs)
            where = np.asarray(fs.label_values("Location"), dtype=object)
            return [PALETTE[3] if w == "Back" else (0.3, 0.3, 0.3) if w == "Reveal" else c
                    for w, c in zip(where.tolist(), base, strict=True)]  # fmt: skip

        pts = draw(ax, house.faces, colours)
        title = f"Facade: Margin red, Sill blue, Lintel green, {len(op.backs)} Backs yellow"
        finish(ax, pts, f"{title} (closed: {house.is_closed})", OUT / "facade.png")


def boolean() -> None:
    with pgcad.Model() as m:
        fp = faces_from_polygons([shapely.box(0, 0, 6, 6)], model=m, labels={"Part": "A"})
        a = pgcad.FaceExtrusion("A", fp).set_value(6.0).apply().of_type(T.SHELL)
        fq = faces_from_polygons([shapely.box(3, 3, 9, 9)], model=m, labels={"Part": "B"})
        b = pgcad.FaceExtrusion("B", fq).set_value(4.0).apply().of_type(T.SHELL)
        out = Boolean("Cut", a, op="difference", other=b).apply().of_type(T.SHELL).last
        ax = _ax()
        pts = draw(ax, out.faces, by_label("Part", ["A", "B"]))
        finish(ax, pts, f"Boolean difference: A red, faces from B blue ({out.volume:.0f} m3)",
               OUT / "boolean.png")  # fmt: skip


def shared_walls() -> None:
    with pgcad.Model() as m:
        polys = [shapely.box(0, 0, 6, 8), shapely.box(6, 1, 12, 7), shapely.box(12, 0, 17, 9)]
        fp = faces_from_polygons(polys, model=m)
        hs = np.array([9.0, 6.0, 12.0])
        boxes = pgcad.FaceExtrusion("E", fp).set_value(pgcad.PerShape(hs)).apply()
        walls = boxes.of_type(T.SHELL).unfold(T.FACE).labeled(Location="Side")
        out = SharedWalls("Party", walls).set_value(0.05).apply()
        shells = out.of_type(T.SHELL).labeled(Operation="Party")
        ax = _ax()
        pts = draw(ax, shells.unfold(T.FACE), by_label("Wall", ["Shared", "Exposed"]), alpha=0.8)
        finish(ax, pts, "SharedWalls: Shared red, Exposed blue", OUT / "shared_walls.png")


def main() -> None:
    for fn in (split, inset, setback, taper, opening, insert, facade, boolean, shared_walls):
        fn()
        print("wrote", OUT / f"{fn.__name__}.png")


if __name__ == "__main__":
    main()
