"""The paper's modeling example (section 3.3, equations 1 to 11), end to end.

A triangle and a 10 x 10 face with a 2 x 2 hole are built by direct references,
extruded by one operation, and then pieces are picked by their labels the way a
person picks faces with a mouse. Run: ``python examples/paper_example.py``.
"""

from __future__ import annotations

import pgcad
from pgcad import (
    F,
    Face,
    FaceExtrusion,
    Material,
    MaterialApplication,
    ShapeType,
    Transform,
    Transformation,
    Vertex,
    Wire,
    create_shape_list,
)


def square(x0: float, y0: float, size: float) -> Wire:
    """A closed square wire, counter-clockwise seen from +z."""
    return Wire(
        [
            Vertex(x0, y0, 0),
            Vertex(x0 + size, y0, 0),
            Vertex(x0 + size, y0 + size, 0),
            Vertex(x0, y0 + size, 0),
        ],
        closed=True,
    )


def run(verbose: bool = True) -> dict[str, int | float]:
    """Run the example; return what each step selected (the test checks these counts)."""
    counts: dict[str, int | float] = {}

    def show(name: str, shapes: pgcad.ShapeList) -> None:
        counts[name] = len(shapes)
        if verbose:
            print(f"{name:<44} {len(shapes):>4}   {shapes!r}")

    with pgcad.Model() as model:
        # (1)-(2) a triangle by direct references; its wire runs clockwise (normal -z).
        W1 = Wire([Vertex(0, 0, 0), Vertex(0, 5, 0), Vertex(5, 0, 0)], closed=True)
        F1 = Face(W1)
        # (3) a 10 x 10 face with a 2 x 2 hole, normal +z.
        F2 = Face(square(10, 0, 10), holes=[square(14, 4, 2)])
        # (4)-(5) one extrusion for both: 3 m along each face's +z (a vector value),
        # only for faces larger than 1 m^2 (a vectorized condition).
        extr1 = (
            FaceExtrusion("Extr1", [F1, F2])
            .set_condition(F.area > 1.0)
            .set_value(pgcad.Vector(0, 0, 3))
        )
        S1 = extr1.apply()
        show("(5) apply(): originals + shells", S1)
        shells = S1.of_type(ShapeType.SHELL)
        show("    shells", shells)
        # (6) every edge of the result, the paper's function form.
        E1 = create_shape_list(S1, ShapeType.EDGE)
        show("(6) edges of the result", E1)
        # (7) the vertical edges of the outer rings, with a per-shape predicate (LINQ Where).
        E2 = E1.where(lambda e: e.labels.exists(Location="Side", RingNumber=0))
        show("(7) vertical+ring edges, Location=Side ring 0", E2)
        # (8) the same selection, vectorized.
        E3 = E1.labeled(Location="Side", RingNumber=0)
        assert E3 == E2
        show("(8) same with labeled(...)", E3)
        # (9) the side faces of the hole: RingNumber 1.
        faces = create_shape_list(S1, ShapeType.FACE)
        hole_sides = faces.where((F.label("Location") == "Side") & (F.label("RingNumber") == 1))
        show("(9) side faces of the hole", hole_sides)
        # (10) a second extrusion on the top faces only, 2 m more on big ones, 1 m otherwise.
        tops = faces.labeled(Location="Top")
        show("(10) top faces", tops)
        extr2 = FaceExtrusion("Extr2", tops).set_value(lambda f: 2.0 if f.area > 20 else 1.0)
        S2 = extr2.apply()
        show("     shells of Extr2", S2.of_type(ShapeType.SHELL))
        # (11) materials on every side face of both extrusions, and a rotated copy of F2's shell.
        all_faces = create_shape_list(S1 + S2, ShapeType.FACE)
        walls = all_faces.labeled(Location="Side")
        MaterialApplication("Paint", walls).set_value(Material("brick", "#a0522d")).apply()
        show("(11) walls painted brick", walls)
        big = shells.where(F.volume > 100)
        turned = (
            Transformation("Turn", big)
            .set_value(lambda s: Transform.rotation((0, 0, 1), 30, center=s.centroid))
            .apply()
        )
        show("     rotated copies", turned)
        for s in shells:
            counts[f"volume_{s.index}"] = round(s.volume, 9)
            if verbose:
                print(f"     shell {s.index}: closed={s.is_closed} volume={s.volume:.3f}")
        counts["model_faces"] = model.count(ShapeType.FACE)
    return counts


if __name__ == "__main__":
    run()
