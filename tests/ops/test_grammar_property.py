"""Property: any sequence of Split/Inset/Opening on the walls of an extruded random footprint
leaves one closed, consistently oriented shell whose volume is the mass minus the recesses.

Openings act on inset faces (windows inside their wall piece): openings on the two walls of
a corner would intersect each other, which the operation does not resolve."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import pgcad
from pgcad import Floating, Inset, Opening, Relative, Repeat, ShapeType, Split
from pgcad.build import faces_from_polygons
from pgcad.geometry import face_corners, quantized_ids, ring_next

T = ShapeType


def oriented_closed(shell) -> bool:
    """Every directed edge a->b of the shell's rings is matched by exactly one b->a."""
    m = shell.model
    faces = shell.faces.indices
    verts, ring_len, _rf, _rn = face_corners(m, faces)
    ids = quantized_ids(m.pos.view()[verts])
    a, b = ids, ids[ring_next(ring_len)]
    keep = a != b
    a, b = a[keep], b[keep]
    fwd = a * (ids.max() + 1) + b
    bwd = b * (ids.max() + 1) + a
    _uf, cf = np.unique(fwd, return_counts=True)
    if (cf != 1).any():
        return False
    return bool(np.array_equal(np.sort(fwd), np.sort(bwd)))


def footprint(rng: np.random.Generator) -> shapely.Polygon:
    n = int(rng.integers(3, 9))
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = rng.uniform(6, 15, n)
    poly = shapely.Polygon(np.c_[r * np.cos(ang), r * np.sin(ang)])
    poly = shapely.make_valid(poly).buffer(0)
    if poly.geom_type != "Polygon" or poly.area < 20:
        poly = shapely.box(0, 0, 12, 9)
    return shapely.simplify(poly, 0.5)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), steps=st.integers(1, 5))
def test_random_facade_sequences_stay_watertight(seed, steps):
    rng = np.random.default_rng(seed)
    with pgcad.Model():
        fp = faces_from_polygons([footprint(rng)])
        h = float(rng.uniform(3, 12))
        box = pgcad.FaceExtrusion("E", fp).set_value(h).apply().of_type(T.SHELL)
        shell = box.first
        expected = shell.volume
        for step in range(steps):
            faces = shell.faces
            # the walls and their pieces (not the reveals and backs of earlier openings)
            walls = faces.where(
                lambda f: (
                    abs(f.normal.z) < 1e-9
                    and f.area > 1.0
                    and f.labels[-1].get("Location") not in ("Reveal", "Back")
                )
            )
            if not len(walls):
                break
            pick = walls[rng.random(len(walls)) < 0.6]
            if not len(pick):
                pick = walls[:1]
            kind = int(rng.integers(0, 4))
            tag = f"S{step}"
            if kind == 0:
                op = Split(tag, pick).set_value([Repeat([Floating(float(rng.uniform(0.8, 3)))])])
            elif kind == 1:
                op = Split(tag, pick, axis="y").set_value([1.0, Relative(0.3), Floating(1.0)])
            elif kind == 2:
                d = 0.05 * min(min(f.scope.size[:2]) for f in pick)
                op = Inset(tag, pick).set_value(d)
            else:
                # openings of inset faces: two openings meeting at an angle (on both walls
                # of a corner) would cut each other, which an Opening does not resolve
                inner = pick.where(lambda f: f.labels.get("Location") == "Inner")
                if not len(inner):
                    continue
                depth = float(rng.uniform(0.05, 0.4))
                op = Opening(tag, inner).set_value(depth)
                expected -= depth * float(inner.areas.sum())
            out = op.apply()
            shells = out.of_type(T.SHELL)
            assert len(shells) == 1
            shell = shells.first
            assert shell.is_closed
            assert oriented_closed(shell)
            assert abs(shell.volume - expected) <= 1e-6 * max(expected, 1.0)
