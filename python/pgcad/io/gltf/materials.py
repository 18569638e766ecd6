"""glTF materials (PBR metallic-roughness with pgcad's extras) and their textures,
both directions.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pgcad.io._meshing import (
    DEFAULT_MATERIAL,
)
from pgcad.io.gltf.buffers import GltfDocument
from pgcad.material import Material


# ----------------------------------------------------------------------------- images
def material_json(m: Material, texture: int | None, double_sided: bool) -> dict[str, Any]:
    pbr: dict[str, Any] = {
        "baseColorFactor": [float(c) for c in m.base_color],
        "metallicFactor": float(m.metallic),
        "roughnessFactor": float(m.roughness),
    }
    if texture is not None:
        pbr["baseColorTexture"] = {"index": texture}
    out: dict[str, Any] = {"name": m.name, "pbrMetallicRoughness": pbr}
    if m.base_color[3] < 1.0:
        out["alphaMode"] = "BLEND"
    if double_sided:
        out["doubleSided"] = True
    extras: dict[str, Any] = {
        "ambient": m.ambient,
        "diffuse": m.diffuse,
        "specular": m.specular,
        "shininess": m.shininess,
    }
    if m is DEFAULT_MATERIAL:
        extras["default"] = True
    out["extras"] = {"pgcad": extras}
    return out


def pgcad_material(g: GltfDocument, i: int, cache: dict[int, Material | None]) -> Material | None:
    if i in cache:
        return cache[i]
    mj = g.doc["materials"][i]
    ex = (mj.get("extras") or {}).get("pgcad") or {}
    if ex.get("default"):
        cache[i] = None
        return None
    pbr = mj.get("pbrMetallicRoughness", {})
    tex = None
    if "baseColorTexture" in pbr:
        t = g.doc["textures"][pbr["baseColorTexture"]["index"]]
        if "source" in t:
            tex = g.image(t["source"])
    kw: dict[str, Any] = {}
    for k in ("ambient", "diffuse", "specular", "shininess"):
        if isinstance(ex.get(k), int | float):
            kw[k] = float(ex[k])
    mat = Material(
        mj.get("name") or f"material{i}",
        base_color=_rgba(pbr.get("baseColorFactor", [1, 1, 1, 1])),
        metallic=float(np.clip(pbr.get("metallicFactor", 1.0), 0, 1)),
        roughness=float(np.clip(pbr.get("roughnessFactor", 1.0), 0, 1)),
        texture=tex,
        **kw,
    )
    cache[i] = mat
    return mat


def _rgba(v: Any) -> tuple[float, float, float, float]:
    c = [float(np.clip(x, 0, 1)) for x in list(v)[:4]] + [1.0] * 4
    return (c[0], c[1], c[2], c[3])
