"""Shared sample models of the io tests, and the Khronos glTF validator fixture.

Every sample is built in a fresh :class:`pgcad.Model` and returned as a :class:`Sample`:
the shapes to export plus their expected measures.
"""

from __future__ import annotations

import json
import shutil
import struct
import subprocess
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import shapely

import pgcad
from pgcad import FaceExtrusion, ShapeList, ShapeType
from pgcad.build import faces_from_polygons

NODE_DIR = Path(__file__).parent / "node"


def png_bytes(width: int = 4, height: int = 4) -> bytes:
    """A small RGB checkerboard PNG."""
    raw = b"".join(
        b"\x00"
        + b"".join(b"\xff\x20\x20" if (x + y) % 2 else b"\x20\x20\xff" for x in range(width))
        for y in range(height)
    )

    def chunk(tag: bytes, data: bytes) -> bytes:
        body = tag + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(raw))
        + chunk(b"IEND", b"")
    )


@dataclass
class Sample:
    """Shapes to export and what a reader must find again."""

    name: str
    shapes: ShapeList
    closed: bool  # every shape is a closed shell (volumes are defined)
    textured: bool = False

    @property
    def model(self) -> pgcad.Model:
        return self.shapes.model

    @property
    def area(self) -> float:
        return float(self.shapes.unfold(ShapeType.FACE).areas.sum())

    @property
    def world_bbox(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.shapes.bbox
        return lo + self.model.origin, hi + self.model.origin


def _extruded(name: str, polys: list[shapely.Polygon], heights: list[float]) -> Sample:
    m = pgcad.Model()
    m.crs = "EPSG:32635"
    m.origin = np.array([500000.0, 4400000.0, 10.0])
    labels = [
        {"BuildingId": f"{name}-{i}", "Height": h, "Floors": i + 1} for i, h in enumerate(heights)
    ]
    faces = faces_from_polygons(polys, model=m, labels=labels)
    out = FaceExtrusion("Extr1", faces).set_value(pgcad.F.label("Height")).apply()
    shells = out.of_type(ShapeType.SHELL)
    shells[0].material = pgcad.Material("brick", (0.7, 0.3, 0.2), metallic=0.1, roughness=0.8)
    return Sample(name, shells, closed=True)


def make_box() -> Sample:
    return _extruded("box", [shapely.box(0, 0, 4, 3)], [2.5])


def make_l_shape() -> Sample:
    ell = shapely.Polygon([(0, 0), (6, 0), (6, 2), (2, 2), (2, 5), (0, 5)])
    return _extruded("ell", [ell, shapely.box(10, 0, 12, 2)], [3.0, 6.0])


def make_holed() -> Sample:
    ring = shapely.box(0, 0, 10, 8).difference(shapely.box(3, 2, 7, 6))
    return _extruded("holed", [ring], [4.0])


def make_triangle() -> Sample:
    with pgcad.Model():
        f = pgcad.Face(
            pgcad.Wire(
                [pgcad.Vertex(0, 0, 1), pgcad.Vertex(3, 0, 1), pgcad.Vertex(0, 2, 2)], closed=True
            )
        )
    f.add_label({"Kind": "sail", "Weight": 1.5, "Flag": True})
    f.add_label(Kind="sail2")
    return Sample("triangle", ShapeList([f]), closed=False)


def make_textured() -> Sample:
    with pgcad.Model() as m:
        f = pgcad.Face(
            pgcad.Wire(
                [
                    pgcad.Vertex(0, 0, 0),
                    pgcad.Vertex(2, 0, 0),
                    pgcad.Vertex(2, 0, 3),
                    pgcad.Vertex(0, 0, 3),
                ],
                closed=True,
            )
        )
    # UVs in the canonical corner order (as TextureMapping writes them).
    start = m.uv_data.extend(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float))
    m.uv_start.writable()[f.index] = start
    f.material = pgcad.Material("facade", (1, 1, 1), texture=png_bytes())
    f.add_label(Location="Facade")
    return Sample("textured", ShapeList([f]), closed=False, textured=True)


SAMPLES: dict[str, Callable[[], Sample]] = {
    "box": make_box,
    "l_shape": make_l_shape,
    "holed": make_holed,
    "triangle": make_triangle,
    "textured": make_textured,
}


@pytest.fixture(params=sorted(SAMPLES))
def sample(request: pytest.FixtureRequest) -> Sample:
    """Each sample model in turn."""
    return SAMPLES[request.param]()


@pytest.fixture
def make_sample() -> Callable[[str], Sample]:
    """``make_sample(name)`` builds one sample model (``box``, ``l_shape``, ``holed``,
    ``triangle``, ``textured``)."""
    return lambda name: SAMPLES[name]()


@pytest.fixture
def png() -> bytes:
    """A small PNG image."""
    return png_bytes()


@pytest.fixture
def town() -> Sample:
    """Six extruded buildings; two BuildingIds span two shells each (for grouping)."""
    m = pgcad.Model()
    polys = [shapely.box(10 * i, 0, 10 * i + 6, 5) for i in range(6)]
    ids = ["A", "A", "B", "C", "C", "D"]
    faces = faces_from_polygons(
        polys,
        model=m,
        labels=[{"BuildingId": b, "Part": i, "Height": i + 3.0} for i, b in enumerate(ids)],
    )
    out = FaceExtrusion("Extr1", faces).set_value(pgcad.F.label("Height")).apply()
    return Sample("town", out.of_type(ShapeType.SHELL), closed=True)


# ----------------------------------------------------------------------------- validator
@pytest.fixture(scope="session")
def gltf_validator() -> Callable[[Path], dict[str, Any]]:
    """``validate(path) -> report`` with the Khronos glTF validator (npm gltf-validator,
    installed by ``npm ci --prefix tests/io/node``); skips when node or it is missing."""
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed: the Khronos glTF validator cannot run")
    if not (NODE_DIR / "node_modules" / "gltf-validator").is_dir():
        pytest.skip("gltf-validator is missing: run `npm ci --prefix tests/io/node`")

    def validate(path: Path) -> dict[str, Any]:
        r = subprocess.run(
            [node, str(NODE_DIR / "validate.js"), str(path)],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout)[0]  # type: ignore[no-any-return]

    return validate


@pytest.fixture(scope="session")
def gltf_errors(gltf_validator: Callable[[Path], dict[str, Any]]) -> Callable[[Path], list[Any]]:
    """``errors(path)``: the error messages (severity 0) the validator reports."""

    def errors(path: Path) -> list[Any]:
        report = gltf_validator(path)
        errs = [m for m in report["issues"]["messages"] if m["severity"] == 0]
        assert len(errs) == report["issues"]["numErrors"]
        return errs

    return errors
