"""The one validation of polygon rings that every face builder shares.

A face is a planar outer ring and holes inside it. Before a face is stored, its rings are
repaired where the repair is unambiguous and refused otherwise:

* consecutive duplicate corners (closer than ``DUPLICATE_REL`` times the face's size) and
  collinear spikes (a corner where the ring turns back on itself) are removed, repeatedly,
  and counted;
* a ring left with fewer than 3 corners, an outer ring of zero area (below
  ``AREA_REL`` times the squared size), a corner farther than ``PLANAR_REL`` times
  ``max(size, 1)`` from the outer ring's plane, a self-intersecting ring, or a hole not
  inside its outer ring (or overlapping another hole) refuses the face.

"Size" is the largest extent of the face's own outer ring: no threshold depends on the
other faces of a batch or on where the face lies.

Two implementations give identical verdicts (the same floating-point operations in the
same order): :func:`check_ring` in pure Python for one ring at a time (what ``Face``
calls: no numpy call on a tiny array) and :func:`validate_rings` in numpy for batches
(what the bulk builders call). Simplicity is tested by pairwise segment tests for rings of
up to ``SMALL_RING`` corners and by GEOS for longer ones and for faces with holes, in both.
"""

from __future__ import annotations

from pgcad.validation.batch import RingValidation, validate_rings
from pgcad.validation.rings import (
    AREA_REL,
    DUPLICATE_REL,
    PLANAR_REL,
    SMALL_RING,
    SPIKE_REL,
    FaceFix,
    GeometryWarning,
    RingFix,
    check_face,
    check_ring,
)

__all__ = [
    "AREA_REL",
    "DUPLICATE_REL",
    "GeometryWarning",
    "PLANAR_REL",
    "SMALL_RING",
    "SPIKE_REL",
    "FaceFix",
    "RingFix",
    "RingValidation",
    "check_face",
    "check_ring",
    "validate_rings",
]
