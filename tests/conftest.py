"""Shared sample shapes: every test that takes ``sample_face`` runs on all of them."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

import pgcad
from pgcad.testing import lshape, tshape, ushape

# The test command is reproducible: hypothesis draws the same examples on every run (the
# "ci" profile). `PGCAD_FUZZ=1 bash scripts/test.sh` explores fresh random examples.
settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("fuzz", max_examples=500, deadline=None, print_blob=True)
settings.load_profile("fuzz" if os.environ.get("PGCAD_FUZZ") else "ci")

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def ring_wire(ring2d, z: float = 0.0) -> pgcad.Wire:
    return pgcad.Wire([pgcad.Vertex(x, y, z) for x, y in ring2d], closed=True)


def _square(x0, y0, s):
    return np.array([[x0, y0], [x0 + s, y0], [x0 + s, y0 + s], [x0, y0 + s]], float)


SAMPLES = {
    "triangle": lambda: pgcad.Face(ring_wire([[0, 0], [5, 0], [0, 5]])),
    "triangle_cw": lambda: pgcad.Face(ring_wire([[0, 0], [0, 5], [5, 0]])),
    "square": lambda: pgcad.Face(ring_wire(_square(0, 0, 10))),
    "holed": lambda: pgcad.Face(ring_wire(_square(0, 0, 10)), [ring_wire(_square(4, 4, 2))]),
    "two_holes": lambda: pgcad.Face(
        ring_wire(_square(0, 0, 10)), [ring_wire(_square(1, 1, 2)), ring_wire(_square(6, 6, 3))]
    ),
    "lshape": lambda: pgcad.Face(ring_wire(lshape())),
    "tshape": lambda: pgcad.Face(ring_wire(tshape())),
    "ushape": lambda: pgcad.Face(ring_wire(ushape())),
    "tilted": lambda: pgcad.Face(
        pgcad.Wire(
            [
                pgcad.Vertex(0, 0, 0),
                pgcad.Vertex(4, 0, 0),
                pgcad.Vertex(4, 3, 3),
                pgcad.Vertex(0, 3, 3),
            ],
            closed=True,
        )
    ),
    "sliver": lambda: pgcad.Face(ring_wire([[0, 0], [100, 0], [100, 0.01], [0, 0.01]])),
    "near_collinear": lambda: pgcad.Face(
        ring_wire([[0, 0], [5, 1e-6], [10, 0], [10, 10], [0, 10]])
    ),
    "circle200": lambda: pgcad.Face(
        ring_wire(
            np.column_stack(
                [np.cos(a := np.linspace(0, 2 * np.pi, 200, endpoint=False)), np.sin(a)]
            )
            * 7
        )
    ),
}


@pytest.fixture(params=sorted(SAMPLES))
def sample_face(request) -> pgcad.Face:
    with pgcad.Model():
        return SAMPLES[request.param]()


@pytest.fixture
def model():
    with pgcad.Model() as m:
        yield m


def shared(path: str) -> Path:
    """A file of ../shared/data, or skip the test with the reason."""
    p = SHARED_DATA / path
    if not p.exists():
        pytest.skip(f"real data {path} not available (expected at {p})")
    return p
