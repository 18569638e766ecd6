"""OpenStreetMap (PBF, XML, ``.osm.bz2``): the reader and its parts.

:mod:`~pgcad.io.osm.reader` (:func:`read`: buildings, parts, roads, blocks as faces and
wires), :mod:`~pgcad.io.osm.scan` (one pass over a file through pyosmium),
:mod:`~pgcad.io.osm.pbf` (PBF files in bulk through the Rust core) and
:mod:`~pgcad.io.osm.semantics` (Simple 3D Buildings tags -> numbers).
"""

from __future__ import annotations

from pgcad.io.osm.pbf import check_pbf_framing
from pgcad.io.osm.reader import (
    BLOCK_HIGHWAYS,
    DEFAULT_KINDS,
    DEFAULT_ROAD_WIDTH,
    HAS_PARTS_COVERAGE,
    KINDS,
    LANE_WIDTH,
    MAX_LANES,
    MAX_ROAD_WIDTH,
    MIN_BLOCK_AREA,
    ROAD_WIDTHS,
    read,
    road_widths,
)
from pgcad.io.osm.scan import NOT_BUILT

__all__ = [
    "BLOCK_HIGHWAYS",
    "DEFAULT_KINDS",
    "DEFAULT_ROAD_WIDTH",
    "HAS_PARTS_COVERAGE",
    "KINDS",
    "LANE_WIDTH",
    "NOT_BUILT",
    "ROAD_WIDTHS",
    "MAX_LANES",
    "MAX_ROAD_WIDTH",
    "MIN_BLOCK_AREA",
    "check_pbf_framing",
    "read",
    "road_widths",
]
