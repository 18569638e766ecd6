"""A three-storey house with recessed windows, a door on the street front and a hipped roof,
made with the grammar operations; it stays one closed solid throughout.

Run: ``python examples/grammar_house.py``; prints the model and the house's figures and
checks that its volume is the mass volume minus the window and door recesses.
"""

from __future__ import annotations

import shapely

import pgcad
from pgcad import F, Floating, Inset, Opening, Repeat, ShapeType, Split
from pgcad.build import faces_from_polygons
from pgcad.ops.roof import RoofConstruction

T = ShapeType


def run(verbose: bool = True) -> dict[str, float]:
    """Build the house; return its figures (volumes, counts)."""
    with pgcad.Model() as m:
        footprint = faces_from_polygons([shapely.box(0, 0, 12, 8)], labels={"Building": "house"})
        body = pgcad.FaceExtrusion("Mass", footprint).set_value(9.0).apply().of_type(T.SHELL)
        top = body.unfold(T.FACE).labeled(Location="Top")
        roof = RoofConstruction("Roof", top).set_value("hipped").apply().of_type(T.SHELL)
        house = pgcad.fuse_shells(body.first, roof.first, tag="House")
        mass_volume = house.volume
        walls = house.faces.labeled(Location="Side")

        # floors: a 3.5 m ground floor and two upper floors
        floors = Split("Floors", walls, axis="y").set_value([3.5, Repeat([Floating(2.75)])])
        floors = floors.apply().of_type(T.FACE).labeled(Operation="Floors")
        ground_front = floors.labeled(SplitIndex=0).where(F.normal.y < -0.5)
        upper = floors - ground_front
        # the front's ground floor: wall, door (1.2 m), wall
        door_tile = Split("DoorTile", ground_front).set_value([Floating(1.0), 1.2, Floating(1.0)])
        door_tile = door_tile.apply().of_type(T.FACE).labeled(Operation="DoorTile", SplitIndex=1)
        door = Split("DoorHeight", door_tile, axis="y").set_value([2.3])
        door = door.apply().of_type(T.FACE).labeled(Operation="DoorHeight", SplitIndex=0)
        door.add_label({"Kind": "Door"})
        # window tiles on every other floor face: wall, 1.2 m window, wall
        tiles = Split("Tiles", upper).set_value([Repeat([Floating(1.0), 1.2, Floating(1.0)])])
        tiles = tiles.apply().of_type(T.FACE).labeled(Operation="Tiles", PatternIndex=1)
        sill = Split("Sill", tiles, axis="y").set_value([0.9, 1.4, Floating(0.5)])
        panes = sill.apply().of_type(T.FACE).labeled(Operation="Sill", SplitIndex=1)
        frames = Inset("Frame", panes).set_value(0.06).apply()
        glass = frames.of_type(T.FACE).labeled(Location="Inner")
        glass.add_label({"Kind": "Window"})
        windows = Opening("Window", glass).set_value(0.2).apply()
        doors = Opening("Door", door).set_value(0.3).apply()
        solid = doors.of_type(T.SHELL).last
        recess = 0.2 * float(glass.areas.sum()) + 0.3 * float(door.areas.sum())
        figures = {
            "mass_volume": mass_volume,
            "volume": solid.volume,
            "recess": recess,
            "windows": float(len(glass)),
            "doors": float(len(door)),
            "faces": float(len(solid.faces)),
            "closed": float(solid.is_closed),
        }
        if verbose:
            print(m)
            for k, v in figures.items():
                print(f"{k:12s} {v:.6g}")
        assert solid.is_closed, "the house is not closed"
        assert abs(solid.volume - (mass_volume - recess)) < 1e-6 * mass_volume
        assert len(windows.of_type(T.SHELL)) == 1
        return figures


if __name__ == "__main__":
    run()
