"""StreetContext's labels: the columns made from codes equal those of per-value arrays."""

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import ShapeList, ShapeType, StreetContext
from pgcad.build import faces_from_polygons


def _walls_and_roads(names):
    """Walls of three footprints, and road faces (one per name) south of each."""
    fps = faces_from_polygons([shapely.box(20 * k, 0, 20 * k + 10, 8) for k in range(3)])
    walls = (
        pgcad.FaceExtrusion("E", fps)
        .set_value(6.0)
        .apply()
        .unfold(ShapeType.FACE)
        .labeled(Location="Side")
    )
    labels = [{} if n is None else {"name": n} for n in names]
    boxes = [shapely.box(20 * k - 5, -9, 20 * k + 15, -4) for k in range(len(names))]
    roads = faces_from_polygons(boxes, labels=labels)
    return walls, roads


def _labels(walls):
    return [
        (lab.get("Street"), lab.get("StreetDistance"), lab.get("StreetName"))
        for lab in (w.labels[-1] for w in walls)
    ]


@pytest.mark.parametrize(
    "names",
    [
        ["Main", None, "Side"],
        [None, None, None],
        ["Main", "Main", "Main"],
        [7, "Main", "Side"],
        [7, None, "Side"],
        [7, None, 8],
    ],  # (a number, e.g. read from a GIS file's column, and a gap)
)
def test_street_labels_whatever_the_names(names):
    with pgcad.Model():
        walls, roads = _walls_and_roads(names)
        StreetContext("Street", walls).set_value(roads).apply()
        got = _labels(walls)
    kinds = [k for k, _, _ in got]
    assert kinds.count("Front") == 3 and kinds.count("Back") == 3 and kinds.count("Side") == 6
    fronts = [(d, n) for k, d, n in got if k == "Front"]
    assert [d for d, _ in fronts] == pytest.approx([4.0, 4.0, 4.0])
    # every wall learns the name of the road it is nearest to (None: absent)
    assert [n for _, n in fronts] == names
    assert all(n is None or n in names for _, _, n in got)


def test_unsorted_walls_get_the_same_labels():
    with pgcad.Model():
        walls, roads = _walls_and_roads(["Main", None, "Side"])
        StreetContext("Street", walls).set_value(roads).apply()
        ordered = _labels(walls)
    with pgcad.Model():
        walls, roads = _walls_and_roads(["Main", None, "Side"])
        back = ShapeList.from_arrays(walls.model, walls.types[::-1], walls.indices[::-1])
        StreetContext("Street", back).set_value(roads).apply()
        assert _labels(walls) == ordered
    assert np.isfinite([d for _, d, _ in ordered]).all()
