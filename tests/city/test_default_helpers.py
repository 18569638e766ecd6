"""The default recipe's column helpers: wall materials, grouping, the model's room."""

import numpy as np
import shapely

import pgcad
from pgcad.build import faces_from_polygons
from pgcad.city.recipes.default import (
    BRICK_TYPES,
    WALL_MATERIALS,
    building_pairs,
    groups_by,
    reserve_room,
    wall_groups,
    wall_materials,
)


def _by_compares(building, tagged):
    """The materials by elementwise comparisons (the definition)."""
    out = np.full(len(building), "plaster", dtype=object)
    for t in BRICK_TYPES:
        out[np.equal(building, t)] = "brick"
    for tag, name in WALL_MATERIALS.items():
        out[np.equal(tagged, tag)] = name
    return out


def test_wall_materials_match_the_comparisons():
    rng = np.random.default_rng(3)
    pool_b = ["house", "church", "school", None, float("nan"), True, 3, "yes"]
    pool_t = ["brick", "wood", "metal", None, float("nan"), "unknown", 2.5]
    building = np.empty(500, dtype=object)
    tagged = np.empty(500, dtype=object)
    building[:] = [pool_b[i] for i in rng.integers(0, len(pool_b), 500)]
    tagged[:] = [pool_t[i] for i in rng.integers(0, len(pool_t), 500)]
    got = wall_materials(building, tagged)
    assert got.dtype == object and got.tolist() == _by_compares(building, tagged).tolist()
    assert {"brick", "plaster", "concrete"} <= set(got.tolist())


def test_wall_materials_of_unhashable_values():
    building = np.empty(2, dtype=object)
    building[:] = [["a"], "church"]
    tagged = np.array([None, "glass"], dtype=object)
    assert wall_materials(building, tagged).tolist() == ["plaster", "glass"]


def test_groups_by_first_appearance():
    keys = np.array(["b", "a", "b", "c", "a"], dtype=object)
    shapes = np.arange(5) * 10  # (indexed like a ShapeList)
    got = groups_by(shapes, keys)
    assert list(got) == ["b", "a", "c"]
    assert [v.tolist() for v in got.values()] == [[0, 20], [10, 40], [30]]
    # keys alike as strings are one group, as ``astype(str)`` makes them
    mixed = np.array([1, "1", 2], dtype=object)
    assert {k: v.tolist() for k, v in groups_by(shapes[:3], mixed).items()} == {
        "1": [0, 10],
        "2": [20],
    }


def test_reserve_room_moves_no_column_while_the_city_grows():
    with pgcad.Model() as m:
        fps = faces_from_polygons(
            [shapely.box(20 * k, 0, 20 * k + 10, 8) for k in range(5)],
            labels=[{"Kind": "Building", "Id": f"way/{k}", "building": "house"} for k in range(5)],
        )
        reserve_room(fps, fps)
        before = m.pos.view()
        out = pgcad.FaceExtrusion("Walls", fps).set_value(3.0).apply()
        assert np.shares_memory(before, m.pos.view())  # the walls fit in the room made
    assert len(out.of_type(pgcad.ShapeType.SHELL)) == 5


def test_wall_groups_are_the_groups_of_the_materials():
    rng = np.random.default_rng(5)
    pool_b = ["house", "church", "school", None, 3, True, "yes"]
    pool_t = ["brick", "wood", "metal", None, "unknown", 2.5, "glass"]
    n = 200
    with pgcad.Model():
        fps = faces_from_polygons(
            [shapely.box(20 * k, 0, 20 * k + 10, 8) for k in range(n)],
            labels=[
                {
                    k: v
                    for k, v in {
                        "Kind": "Building",
                        "building": pool_b[rng.integers(0, len(pool_b))],
                        "building:material": pool_t[rng.integers(0, len(pool_t))],
                    }.items()
                    if v is not None
                }
                for k in range(n)
            ],
        )
        fps[7].add_label(building="church")  # a later label wins
        walls = pgcad.FaceExtrusion("Walls", fps).set_value(3.0).apply()
        sides = walls.unfold(pgcad.ShapeType.FACE).labeled(Location="Side")
        tags = sides.label_values_many(["building", "building:material"])
        kinds = wall_materials(
            np.asarray(tags["building"], dtype=object),
            np.asarray(tags["building:material"], dtype=object),
        )
        want = groups_by(sides, kinds)
        got = wall_groups(sides)
        assert list(got) == list(want) and len(got) >= 3
        for k in want:
            assert got[k].indices.tolist() == want[k].indices.tolist()
        assert wall_groups(sides[:0]) == {}


def _pairs_by_dict(walls, roofs):
    """The definition: the last wall of each id (a dict), per roof."""
    position = {b: i for i, b in enumerate(walls.label_values("BuildingId").tolist())}
    return [position.get(b, -1) for b in roofs.label_values("BuildingId").tolist()]


def test_building_pairs_are_the_last_wall_of_each_id():
    with pgcad.Model():
        boxes = [shapely.box(20 * k, 0, 20 * k + 10, 8) for k in range(12)]
        ids = ["a", "b", "a", None, "c", "d", None, "b", "e", "f", "g", "h"]
        walls = faces_from_polygons(
            boxes[:8], labels=[{} if b is None else {"BuildingId": b} for b in ids[:8]]
        )
        roofs = faces_from_polygons(
            boxes[8:] + boxes[:2],
            labels=[{"BuildingId": b} for b in ["e", "a", "zz", "b"]] + [{}, {"Other": 1}],
        )
        got = building_pairs(walls, roofs)
        assert got.dtype == np.int64
        assert got.tolist() == _pairs_by_dict(walls, roofs) == [-1, 2, -1, 7, 6, 6]
        # number ids: absent (NaN) matches nothing, as the values' dict does
        walls2 = faces_from_polygons(boxes[:3], labels=[{"BuildingId": 5}, {}, {"BuildingId": 5}])
        roofs2 = faces_from_polygons(boxes[3:5], labels=[{"BuildingId": 5}, {}])
        assert building_pairs(walls2, roofs2).tolist() == _pairs_by_dict(walls2, roofs2) == [2, -1]
