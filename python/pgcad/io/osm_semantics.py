"""OSM building semantics, now :mod:`pgcad.io.osm.semantics` (this module re-exports it)."""

from __future__ import annotations

from pgcad.io.osm.semantics import (
    DEFAULT_LEVELS,
    DEFAULT_LEVELS_OTHER,
    MAX_HEIGHT,
    MAX_LEVELS,
    ROOF_SHAPES,
    STOREY_HEIGHT,
    BuildingParameters,
    building_parameters,
    parse_building,
    parse_direction,
    parse_length,
    parse_levels,
    parse_roof_shape,
)

__all__ = [
    "DEFAULT_LEVELS",
    "DEFAULT_LEVELS_OTHER",
    "MAX_HEIGHT",
    "MAX_LEVELS",
    "ROOF_SHAPES",
    "STOREY_HEIGHT",
    "BuildingParameters",
    "building_parameters",
    "parse_building",
    "parse_direction",
    "parse_length",
    "parse_levels",
    "parse_roof_shape",
]
