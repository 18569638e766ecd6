"""Road surfaces: one-segment roads get GEOS's own buffer, byte for byte."""

from __future__ import annotations

import numpy as np
import shapely

from pgcad.io.osm import reader


def test_segment_buffers_are_geos_buffers() -> None:
    rng = np.random.default_rng(11)
    n = 4000
    p0 = rng.uniform(-3e5, 3e5, (n, 2))
    # lengths from 1e-5 m (left to GEOS) to kilometres
    p1 = p0 + rng.normal(0, 1, (n, 2)) * 10 ** rng.uniform(-5, 3, (n, 1))
    lines = shapely.linestrings(np.stack([p0, p1], 1))
    lines[:5] = shapely.linestrings([[(0, 0), (1, 0), (1, 1)]] * 5)  # not one segment
    lines[5] = shapely.multilinestrings([[(0, 0), (3, 0)], [(5, 0), (9, 0)]])
    lines[6] = shapely.linestrings([(0, 0, 1), (5, 0, 1)])  # with z
    half = rng.uniform(0.5, 6.0, n)
    half[7] = 0.0
    want = shapely.buffer(lines, half, cap_style="flat", join_style="mitre", mitre_limit=2.0)
    seg, rect = reader._segment_buffers(lines, half)
    assert len(seg) > n // 2 and not np.isin([0, 1, 2, 3, 4, 5, 6, 7], seg).any()
    assert shapely.to_wkb(rect).tolist() == shapely.to_wkb(want[seg]).tolist()
    ids = [f"way/{i}" for i in range(n)]
    got, src = reader._road_surfaces(lines, half * 2, ids)
    ref = shapely.buffer(lines, half, cap_style="flat", join_style="mitre", mitre_limit=2.0)
    parts, psrc = shapely.get_parts(ref, return_index=True)
    keep = shapely.area(parts) >= 0.1
    assert src.tolist() == psrc[keep].tolist()
    assert shapely.to_wkb(got).tolist() == shapely.to_wkb(parts[keep]).tolist()
