"""Simple-3D-Buildings tag parsing: units, defaults, bad values, the Helsinki demo."""

from __future__ import annotations

import numpy as np
import pytest

from pgcad.city.semantics import (
    DEFAULT_LEVELS_OTHER,
    ROOF_SHAPES,
    STOREY_HEIGHT,
    building_parameters,
    parse_building,
    parse_direction,
    parse_length,
    parse_levels,
    parse_roof_shape,
)
from pgcad.data import demo_path
from pgcad.io import osm
from pgcad.io.report import ImportReport


@pytest.mark.parametrize(
    ("text", "value", "problem"),
    [
        ("9", 9.0, None),
        ("9 m", 9.0, None),
        ("9m", 9.0, None),
        ("9.5 metres", 9.5, None),
        ("12.", 12.0, None),
        ("30 ft", 9.144, None),
        ("30 feet", 9.144, None),
        ("30'", 9.144, None),
        ("10'6\"", 3.2004, None),
        ("9,5", 9.5, "decimal comma"),
        ("9,5 m", 9.5, "decimal comma"),
        ("12;15", 12.0, "several values"),
        ("tall", None, "unparseable"),
        ("", None, None),
        (None, None, None),
        ("-3", None, "negative"),
        (7, 7.0, None),
        ("nan", None, "unparseable"),
    ],
)
def test_parse_length(text: object, value: float | None, problem: str | None) -> None:
    assert parse_length(text) == (value, problem)


def test_parse_levels_direction_shape() -> None:
    assert parse_levels("4") == (4.0, None)
    assert parse_levels("4 m") == (None, "unparseable")
    assert parse_levels("3;4") == (3.0, "several values")
    assert parse_direction("0") == (0.0, None)
    assert parse_direction("450") == (90.0, None)
    assert parse_direction("wsw") == (247.5, None)
    assert parse_direction("90°") == (90.0, None)
    assert parse_direction("north-ish") == (None, "unparseable")
    for s in ROOF_SHAPES:
        assert parse_roof_shape(s) == (s, None)
        assert parse_roof_shape(s.upper().replace("-", "_")) == (s, None)
    assert parse_roof_shape("9.0") == (None, "unknown shape")
    assert parse_roof_shape("pyramid") == ("pyramidal", "alias")


def test_building_heights_and_defaults() -> None:
    rep = ImportReport()
    p = building_parameters(
        [
            {"building": "yes", "height": "20", "min_height": "5", "roof:shape": "gabled"},
            {"building": "house"},
            {"building": "yes", "building:levels": "4", "roof:levels": "1", "roof:shape": "hipped"},
            {"building:part": "yes", "building:levels": "6", "building:min_level": "2"},
            {"building": "garage", "height": "9,5"},
            {"building": "yes", "height": "tall", "roof:shape": "9.0", "Id": "way/7"},
            {"building": "yes", "height": "10", "roof:height": "30"},
            {"building": "yes", "height": "4", "min_height": "6"},
        ],
        report=rep,
    )
    s = STOREY_HEIGHT
    assert p.height.tolist() == [
        20.0,
        2 * s,
        5 * s,
        6 * s,
        9.5,
        DEFAULT_LEVELS_OTHER * s,
        10.0,
        4.0,
    ]
    assert p.min_height.tolist() == [5.0, 0.0, 0.0, 2 * s, 0.0, 0.0, 0.0, 0.0]
    # A tagged height with an untagged pitched roof: at most half of the building.
    assert p.roof_height.tolist() == [3.0, 0.0, s, 0.0, 0.0, 0.0, 10.0, 0.0]
    assert p.height_source.tolist() == [
        "height",
        "default",
        "levels",
        "levels",
        "height",
        "default",
        "height",
        "height",
    ]
    assert p.roof_shape.tolist() == [
        "gabled",
        "flat",
        "hipped",
        "flat",
        "flat",
        None,
        "flat",
        "flat",
    ]
    assert np.all(p.min_height + p.roof_height <= p.height)
    inv = rep.reasons("invalid")
    assert inv == {
        "invalid height": 1,
        "invalid roof:shape": 1,
        "invalid roof:height": 1,
        "invalid min_height": 1,
    }
    assert rep.ids("invalid", "invalid roof:shape") == ["way/7"]
    assert rep.reasons("repaired") == {"height: decimal comma": 1}


def test_colours_materials_orientation() -> None:
    rep = ImportReport()
    p = building_parameters(
        [
            {
                "building": "yes",
                "building:colour": "#ff0000",
                "roof:colour": "grey",
                "building:material": "Brick",
                "roof:material": "metal",
                "roof:orientation": "across",
                "roof:direction": "SE",
            },
            {"building": "yes", "building:colour": "sparkly", "roof:orientation": "diagonal"},
        ],
        report=rep,
    )
    assert p.building_colour[0].tolist() == [1.0, 0.0, 0.0, 1.0]
    assert np.isnan(p.building_colour[1]).all() and np.isnan(p.roof_colour[1]).all()
    assert p.roof_colour[0, 0] == pytest.approx(128 / 255)
    assert p.building_material.tolist() == ["brick", None]
    assert p.roof_material.tolist() == ["metal", None]
    assert p.roof_orientation.tolist() == ["across", None]
    assert p.roof_direction[0] == 135.0 and np.isnan(p.roof_direction[1])
    assert set(rep.reasons("invalid")) == {"invalid building:colour", "invalid roof:orientation"}
    row = p.row(0)
    assert row["roof_direction"] == 135.0 and row["building_colour"] == (1.0, 0.0, 0.0, 1.0)


def test_parse_building_and_empty() -> None:
    d = parse_building({"building": "apartments"})
    assert d["height"] == 4 * STOREY_HEIGHT and d["roof_shape"] == "flat"
    p = building_parameters([])
    assert len(p) == 0 and p.building_colour.shape == (0, 4)


def test_helsinki_buildings_from_shapes() -> None:
    shapes = osm.read(demo_path(), kinds=("building", "building:part"))
    rep = ImportReport()
    p = building_parameters(shapes, report=rep)
    assert len(p) == len(shapes) == 446 + 126
    assert np.all(np.isfinite(p.height)) and np.all(p.height > 0)
    assert np.all(p.min_height + p.roof_height <= p.height + 1e-9)
    assert (p.height_source == "height").sum() >= 30
    assert (p.height_source == "levels").sum() >= 200
    assert 5 < np.median(p.height) < 40 and p.height.max() < 150
    # roof:shape=9.0, the one bad value in the extract.
    bad = [e for e in rep.of("invalid") if e.reason == "invalid roof:shape"]
    assert bad and all(e.detail.startswith("'9.0'") for e in bad)
    assert all(e.id.startswith(("way/", "relation/")) for e in bad)
    shapes_ = set(p.roof_shape.tolist()) - {None}
    assert shapes_ <= set(ROOF_SHAPES) and {"gabled", "dome", "flat"} <= shapes_
    assert np.isfinite(p.building_colour[:, 0]).sum() >= 20
