"""Embedded demo data.

``helsinki_center.osm.pbf``: an OpenStreetMap extract of central Helsinki (data to
2019-04; ~166 ha: 446 building polygons, 126 building parts, 2,650 highways, 41
``place=city_block`` areas). (c) OpenStreetMap contributors, ODbL 1.0; see
``ATTRIBUTION.md`` beside it.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["DEMO_ATTRIBUTION", "demo_path"]

#: The attribution that must accompany anything made from the demo data.
DEMO_ATTRIBUTION = "(c) OpenStreetMap contributors, ODbL 1.0"


def demo_path() -> Path:
    """The path of the embedded demo data set (central Helsinki, OSM PBF).

    Examples
    --------
    >>> p = demo_path()
    >>> p.name, p.is_file()
    ('helsinki_center.osm.pbf', True)
    """
    return Path(__file__).with_name("helsinki_center.osm.pbf")
