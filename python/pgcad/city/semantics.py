"""OSM building semantics, kept here under its old name: the parsing of Simple 3D Buildings
tags lives with the OSM reader, in :mod:`pgcad.io.osm.semantics` (the interchange layer),
and recipes may import it from either place.

Examples
--------
>>> from pgcad.city.semantics import building_parameters
>>> building_parameters([{"building": "yes", "height": "12"}]).height.tolist()
[12.0]
"""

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
