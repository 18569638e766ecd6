"""A tiny GLB writer for the viewer tests (pure Python: struct, json, zlib).

It follows the pgcad model metadata contract: every shape is a glTF node whose
``extras`` is ``{"pgcad": {"id": ..., "type": ..., "labels": [{...}, ...]}}``.
"""

from __future__ import annotations

import json
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Box", "demo_boxes", "glb_bytes", "png_bytes", "write_glb", "write_gltf"]


@dataclass
class Box:
    """An axis-aligned box shape: centre, size, colour and pgcad metadata."""

    id: str
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    color: tuple[float, float, float, float] = (0.8, 0.8, 0.8, 1.0)
    labels: list[dict[str, Any]] = field(default_factory=list)
    type: str = "SOLID"
    textured: bool = False
    #: put the pgcad extras on a parent group node instead of the mesh node
    grouped: bool = False


def png_bytes(width: int = 8, height: int = 8) -> bytes:
    """A small RGB checkerboard PNG."""
    rows = b""
    for y in range(height):
        row = b"\x00"
        for x in range(width):
            row += b"\xff\xd0\x20" if (x + y) % 2 else b"\x20\x40\xc0"
        rows += row

    def chunk(tag: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data))
            + tag
            + data
            + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
        )

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(rows))
        + chunk(b"IEND", b"")
    )


# Unit cube faces: normal, then four corners (counter-clockwise seen from outside).
_FACES = [
    ((1, 0, 0), [(1, -1, -1), (1, 1, -1), (1, 1, 1), (1, -1, 1)]),
    ((-1, 0, 0), [(-1, -1, 1), (-1, 1, 1), (-1, 1, -1), (-1, -1, -1)]),
    ((0, 1, 0), [(-1, 1, 1), (1, 1, 1), (1, 1, -1), (-1, 1, -1)]),
    ((0, -1, 0), [(-1, -1, -1), (1, -1, -1), (1, -1, 1), (-1, -1, 1)]),
    ((0, 0, 1), [(-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]),
    ((0, 0, -1), [(1, -1, -1), (-1, -1, -1), (-1, 1, -1), (1, 1, -1)]),
]


def _box_arrays(size: tuple[float, float, float]) -> tuple[bytes, bytes, bytes, bytes, list[float]]:
    hx, hy, hz = (s / 2 for s in size)
    pos, nor, uv, idx = [], [], [], []
    for n, corners in _FACES:
        base = len(pos) // 3
        for (cx, cy, cz), (u, v) in zip(corners, [(0, 0), (1, 0), (1, 1), (0, 1)], strict=True):
            pos += [cx * hx, cy * hy, cz * hz]
            nor += list(n)
            uv += [u, v]
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return (
        struct.pack(f"<{len(pos)}f", *pos),
        struct.pack(f"<{len(nor)}f", *nor),
        struct.pack(f"<{len(uv)}f", *uv),
        struct.pack(f"<{len(idx)}H", *idx),
        [hx, hy, hz],
    )


def glb_bytes(boxes: list[Box]) -> bytes:
    """Encode ``boxes`` as a binary glTF 2.0 file, one node (or group) per box."""
    buf = bytearray()
    views: list[dict[str, Any]] = []
    accessors: list[dict[str, Any]] = []
    meshes: list[dict[str, Any]] = []
    materials: list[dict[str, Any]] = []
    nodes: list[dict[str, Any]] = []
    roots: list[int] = []
    images: list[dict[str, Any]] = []
    textures: list[dict[str, Any]] = []

    def add_view(data: bytes, target: int | None) -> int:
        while len(buf) % 4:
            buf.append(0)
        view: dict[str, Any] = {"buffer": 0, "byteOffset": len(buf), "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        buf.extend(data)
        views.append(view)
        return len(views) - 1

    def add_accessor(view: int, comp: int, count: int, kind: str, **extra: Any) -> int:
        accessors.append(
            {"bufferView": view, "componentType": comp, "count": count, "type": kind, **extra}
        )
        return len(accessors) - 1

    if any(b.textured for b in boxes):
        images.append({"bufferView": add_view(png_bytes(), None), "mimeType": "image/png"})
        textures.append({"source": 0, "sampler": 0})

    for box in boxes:
        pos, nor, uv, idx, half = _box_arrays(box.size)
        a_pos = add_accessor(
            add_view(pos, 34962),
            5126,
            24,
            "VEC3",
            min=[-h for h in half],
            max=half,
        )
        a_nor = add_accessor(add_view(nor, 34962), 5126, 24, "VEC3")
        a_uv = add_accessor(add_view(uv, 34962), 5126, 24, "VEC2")
        a_idx = add_accessor(add_view(idx, 34963), 5123, 36, "SCALAR")
        pbr: dict[str, Any] = {"baseColorFactor": list(box.color), "metallicFactor": 0.0}
        if box.textured:
            pbr["baseColorTexture"] = {"index": 0}
        materials.append({"name": f"mat-{box.id}", "pbrMetallicRoughness": pbr})
        attrs = {"POSITION": a_pos, "NORMAL": a_nor, "TEXCOORD_0": a_uv}
        meshes.append(
            {
                "name": f"box-{box.id}",
                "primitives": [
                    {"attributes": attrs, "indices": a_idx, "material": len(materials) - 1}
                ],
            }
        )
        extras = {"pgcad": {"id": box.id, "type": box.type, "labels": box.labels}}
        mesh_node: dict[str, Any] = {"name": f"shape-{box.id}", "mesh": len(meshes) - 1}
        if box.grouped:
            nodes.append(mesh_node)
            child = len(nodes) - 1
            nodes.append(
                {
                    "name": f"group-{box.id}",
                    "translation": list(box.center),
                    "children": [child],
                    "extras": extras,
                }
            )
        else:
            mesh_node["translation"] = list(box.center)
            mesh_node["extras"] = extras
            nodes.append(mesh_node)
        roots.append(len(nodes) - 1)

    while len(buf) % 4:
        buf.append(0)
    gltf: dict[str, Any] = {
        "asset": {"version": "2.0", "generator": "pgcad tests/viewer/glb_fixture.py"},
        "scene": 0,
        "scenes": [{"nodes": roots}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(buf)}],
    }
    if images:
        gltf["images"] = images
        gltf["textures"] = textures
        gltf["samplers"] = [{"magFilter": 9728, "minFilter": 9728}]
    js = json.dumps(gltf, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    total = 12 + 8 + len(js) + 8 + len(buf)
    return (
        struct.pack("<4sII", b"glTF", 2, total)
        + struct.pack("<I4s", len(js), b"JSON")
        + js
        + struct.pack("<I4s", len(buf), b"BIN\x00")
        + bytes(buf)
    )


def demo_boxes() -> list[Box]:
    """Four well separated boxes on a row (glTF is Y up), with varied labels."""
    return [
        Box(
            "1",
            (-4.5, 1.0, 0.0),
            (2.0, 2.0, 2.0),
            color=(0.85, 0.3, 0.25, 1.0),
            labels=[{"kind": "house", "name": "Alpha"}, {"kind": "shed", "height": 3}],
        ),
        Box(
            "2",
            (-1.5, 1.5, 0.0),
            (2.0, 3.0, 2.0),
            color=(1.0, 1.0, 1.0, 1.0),
            labels=[{"kind": "tower", "name": "Beta"}],
            textured=True,
        ),
        Box(
            "3",
            (1.5, 0.75, 0.0),
            (2.0, 1.5, 2.0),
            color=(0.3, 0.7, 0.35, 1.0),
            labels=[{"kind": "garage", "name": "Gamma"}],
            type="COMPOUND",
            grouped=True,
        ),
        Box(
            "4",
            (4.5, 1.0, 0.0),
            (2.0, 2.0, 2.0),
            color=(0.3, 0.4, 0.9, 1.0),
            labels=[{"name": "Delta"}],
            type="FACE",
        ),
    ]


def write_glb(path: str | Path, boxes: list[Box] | None = None) -> Path:
    """Write ``boxes`` (default :func:`demo_boxes`) to ``path`` as GLB."""
    path = Path(path)
    path.write_bytes(glb_bytes(demo_boxes() if boxes is None else boxes))
    return path


def write_gltf(folder: str | Path, boxes: list[Box] | None = None) -> Path:
    """Write ``folder/demo.gltf`` with its buffer in ``folder/bin/demo.bin`` (a relative URI)."""
    folder = Path(folder)
    data = glb_bytes(demo_boxes() if boxes is None else boxes)
    (jlen,) = struct.unpack("<I", data[12:16])
    doc = json.loads(data[20 : 20 + jlen])
    binary = data[20 + jlen + 8 :]
    (folder / "bin").mkdir(parents=True, exist_ok=True)
    (folder / "bin" / "demo.bin").write_bytes(binary)
    doc["buffers"] = [{"byteLength": len(binary), "uri": "bin/demo.bin"}]
    out = folder / "demo.gltf"
    out.write_text(json.dumps(doc), encoding="utf-8")
    return out


if __name__ == "__main__":  # pragma: no cover
    import sys

    print(write_glb(sys.argv[1] if len(sys.argv) > 1 else "demo.glb"))
