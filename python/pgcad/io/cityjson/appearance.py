"""CityJSON appearance (theme ``pgcad``): materials and textures, written from the
model's materials and UVs, and read back into them.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import offsets_from_lengths
from pgcad.geometry import face_corners
from pgcad.io import FormatError, resolve_beside
from pgcad.io.cityjson.common import FACE, SHELL, SOLID, rounded, row_ids
from pgcad.io.cityjson.objects import CityObject, nest_values
from pgcad.io.images import texture_image
from pgcad.io.naming import output_stem, unique_name
from pgcad.io.report import ImportReport
from pgcad.material import Material
from pgcad.model import Model


class Appearance:
    """Materials and textures of the faces being written (theme ``pgcad``)."""

    THEME = "pgcad"

    def __init__(
        self,
        m: Model,
        path: Path,
        objs: list[CityObject],
        geo: list[tuple[str, list[list[int]]] | None],
        faces: NDArray[np.int64],
        keep: NDArray[np.bool_],
        ring_face: NDArray[np.int64],
        ring_len: NDArray[np.int64],
        kept_rings: NDArray[np.bool_],
        new_len: NDArray[np.int64],
    ) -> None:
        if not m.materials:  # nothing to write (the common case: no per-object lookups)
            self.active = False
            return
        n = len(faces)
        fmat = m.material_ids(FACE)[faces].astype(np.int64)
        counts = [sum(sum(x) for x in g[1]) if g else 0 for g in geo]
        obj_mat = np.array([_object_material(m, o.members) for o in objs], dtype=np.int64)
        fmat = np.where(fmat >= 0, fmat, np.repeat(obj_mat, counts))
        used = np.unique(fmat[fmat >= 0])
        self.active = bool(len(used))
        self.materials = [m.materials[int(i)] for i in used]
        pos_of = np.full(max(len(m.materials), 1), -1, dtype=np.int64)
        pos_of[used] = np.arange(len(used))
        fpos = np.where(fmat >= 0, pos_of[np.maximum(fmat, 0)], -1)
        self.face_mat: list[int | None] = [None if x < 0 else x for x in fpos.tolist()]
        # Textures: one image per textured material (bytes or a readable file).
        stem = output_stem(path, (".city.jsonl", ".city.json", ".cityjson", ".jsonl", ".json"))
        self.folder = path.parent
        self.images: list[tuple[str, bytes]] = []
        tex_of = np.full(len(used), -1, dtype=np.int64)
        names: set[str] = set()
        for k, mat in enumerate(self.materials):
            if mat.texture is None:
                continue
            data, mime = texture_image(mat.texture)
            ext = "png" if mime == "image/png" else "jpg"
            base = re.sub(r"[^A-Za-z0-9_.-]+", "_", mat.name) or "texture"
            fname = unique_name(f"{stem}_{base}", names, sep="-", start=2) + f".{ext}"
            tex_of[k] = len(self.images)
            self.images.append((fname, data))
        uv_start = m.uv_start.view()
        fuv = np.full(n, -1, dtype=np.int64)
        has = faces < len(uv_start)
        fuv[has] = uv_start[faces[has]]
        ftex = np.where(fpos >= 0, tex_of[np.maximum(fpos, 0)] if len(tex_of) else -1, -1)
        textured = (ftex >= 0) & (fuv >= 0)
        self.face_tex: list[Any] = [[[None]]] * n
        self.vt: list[list[float]] = []
        if textured.any():
            cface = np.repeat(ring_face, ring_len)
            per_face = np.bincount(ring_face, weights=ring_len, minlength=n).astype(np.int64)
            rank = np.arange(len(cface)) - offsets_from_lengths(per_face)[:-1][cface]
            sel = keep & textured[cface]
            uv = m.uv_data.view()[fuv[cface[sel]] + rank[sel]]
            first, inv = row_ids(np.rint(uv * 1e7).astype(np.int64))
            self.vt = [[rounded(a), rounded(b)] for a, b in uv[first].tolist()]
            corner_uv = np.full(len(cface), -1, dtype=np.int64)
            corner_uv[sel] = inv
            kept_uv = corner_uv[keep]
            rings = np.split(kept_uv, np.cumsum(new_len[kept_rings])[:-1])
            tex_rings: dict[int, list[list[Any]]] = {}
            for r, lst in zip(np.flatnonzero(kept_rings).tolist(), rings, strict=True):
                f = int(ring_face[r])
                if textured[f]:
                    tex_rings.setdefault(f, []).append([int(ftex[f]), *lst.tolist()])
            for f, rl in tex_rings.items():
                self.face_tex[f] = rl
        self.textured = textured

    def add_to(
        self, gd: dict[str, Any], kind: str, solids: list[list[int]], span: slice,
        present: list[bool] | None,
    ) -> None:  # fmt: skip
        """Add ``material`` / ``texture`` members to a geometry (faces ``span``)."""
        if any(self.face_mat[f] is not None for f in range(span.start, span.stop)):
            vals = nest_values(kind, solids, span, self.face_mat, present)
            gd["material"] = {self.THEME: {"values": vals}}
        if self.textured[span].any():
            vals = nest_values(kind, solids, span, self.face_tex, present)
            gd["texture"] = {self.THEME: {"values": vals}}

    def appearance(self) -> dict[str, Any]:
        out: dict[str, Any] = {"materials": [_material_json(x) for x in self.materials]}
        if self.images and self.vt:
            out["textures"] = [
                {"type": "PNG" if f.endswith(".png") else "JPG", "image": f} for f, _ in self.images
            ]
            out["vertices-texture"] = self.vt
        return out

    def files(self) -> list[tuple[Path, bytes]]:
        """The texture images to write beside the document."""
        if not self.vt:
            return []
        return [(self.folder / fname, data) for fname, data in self.images]


def _object_material(m: Model, members: list[tuple[int, int]]) -> int:
    """The first material set on an object's member shapes (a solid's outer shell too)."""
    for t, i in members:
        mid = int(m.material_ids(t)[i])
        if mid >= 0:
            return mid
        if t == SOLID:
            sh = int(m.so_s.view()[m.so_soff.view()[i]])
            mid = int(m.material_ids(SHELL)[sh])
            if mid >= 0:
                return mid
    return -1


def _material_json(mat: Any) -> dict[str, Any]:
    r, g, b, a = mat.base_color
    return {
        "name": mat.name,
        "ambientIntensity": rounded(mat.ambient),
        "diffuseColor": [rounded(r), rounded(g), rounded(b)],
        "specularColor": [rounded(mat.specular)] * 3,
        "shininess": rounded(min(max(mat.shininess / 128.0, 0.0), 1.0)),
        "transparency": rounded(1.0 - a),
        "isSmooth": False,
    }


@dataclass
class SourceIds:
    mat_base: int = 0
    n_mat: int = 0
    tex_base: int = 0
    n_tex: int = 0
    uv_base: int = 0
    n_uv: int = 0

    def mat(self, i: Any) -> int:
        return self.mat_base + i if isinstance(i, int) and 0 <= i < self.n_mat else -1

    def tex(self, i: int) -> int:
        return self.tex_base + i if 0 <= i < self.n_tex else -1


class Looks:
    """Appearance of the sources read: materials, texture images and texture vertices."""

    def __init__(self, source: Path, theme: str | None, report: ImportReport) -> None:
        self.source = source
        self.report = report
        self.theme = theme
        self.materials: list[Mapping[str, Any]] = []
        self.images: list[str | None] = []
        self.names: list[str] = []
        self.uv: list[NDArray[np.float64]] = []
        self.n_uv = 0
        self.missing: list[str] = []
        self._seen: dict[int, SourceIds] = {}
        self._made: dict[tuple[int, int], Material] = {}

    def add_source(self, app: Any) -> SourceIds:
        if not isinstance(app, Mapping):
            return SourceIds(len(self.materials), 0, len(self.images), 0, self.n_uv, 0)
        if id(app) in self._seen:
            return self._seen[id(app)]
        mats = [x for x in (app.get("materials") or []) if isinstance(x, Mapping)]
        texs = [x for x in (app.get("textures") or []) if isinstance(x, Mapping)]
        try:
            vt = np.asarray(app.get("vertices-texture") or [], dtype=np.float64).reshape(-1, 2)
        except (TypeError, ValueError):
            vt = np.zeros((0, 2))
        src = SourceIds(
            len(self.materials), len(mats), len(self.images), len(texs), self.n_uv, len(vt)
        )
        self.materials.extend(mats)
        for k, t in enumerate(texs):
            img = str(t.get("image", ""))
            path = None
            if img:
                try:
                    path = resolve_beside(self.source, img, f"/appearance/textures/{k}/image")
                except FormatError as e:
                    self.report.skip(None, "texture outside the dataset's folder", e.what)
            ok = path is not None and path.is_file()
            self.images.append(str(path) if ok else None)
            self.names.append(Path(img).stem or "texture")
            if not ok and img and path is not None:
                self.missing.append(img)
        self.uv.append(vt)
        self.n_uv += len(vt)
        self._seen[id(app)] = src
        return src

    def values(self, member: Any, depth: int) -> tuple[Any, int | None]:
        """The theme's values of a geometry's ``material``/``texture`` member, wrapped to
        ``[solid][shell][surface]``, or a constant material ``value``."""
        if not isinstance(member, Mapping) or not member:
            return None, None
        key = self.theme if self.theme in member else next(iter(member))
        th = member.get(key)
        if not isinstance(th, Mapping):
            return None, None
        if isinstance(th.get("value"), int):
            return None, int(th["value"])
        v = th.get("values")
        return ([[v]] if depth == 1 else ([v] if depth == 2 else v)), None

    def material(self, mi: int, ti: int) -> Material:
        key = (mi, ti)
        made = self._made.get(key)
        if made is not None:
            return made
        tex = self.images[ti] if ti >= 0 else None
        if mi >= 0:
            made = _material_from_json(self.materials[mi], mi)
            if tex is not None:
                made = dataclasses.replace(made, texture=tex)
        else:
            made = Material(self.names[ti], base_color=(1.0, 1.0, 1.0, 1.0), texture=tex)
        self._made[key] = made
        return made


def _material_from_json(d: Mapping[str, Any], k: int) -> Material:
    def num(key: str, default: float) -> float:
        v = d.get(key, default)
        try:
            return min(max(float(v), 0.0), 1.0)
        except (TypeError, ValueError):
            return default

    def rgb(key: str, default: tuple[float, float, float]) -> tuple[float, float, float]:
        v = d.get(key)
        try:
            r, g, b = (min(max(float(c), 0.0), 1.0) for c in v)  # type: ignore[union-attr]
        except (TypeError, ValueError):
            return default
        return (r, g, b)

    r, g, b = rgb("diffuseColor", (0.8, 0.8, 0.8))
    spec = rgb("specularColor", (0.1, 0.1, 0.1))
    return Material(
        str(d.get("name") or f"material{k}"),
        base_color=(r, g, b, 1.0 - num("transparency", 0.0)),
        ambient=num("ambientIntensity", 0.2),
        specular=sum(spec) / 3.0,
        shininess=128.0 * num("shininess", 0.125),
    )


def surface_uvs(surface: list[list[int]], tv: Any, n_uv: int) -> tuple[int, list[int]]:
    """The texture index of a surface and the texture vertex of each of its corners
    (``(-1, [])`` when the surface has no valid texture)."""
    try:
        ok = (
            isinstance(tv, list)
            and len(tv) == len(surface)
            and all(
                isinstance(t, list) and len(t) == len(r) + 1 and isinstance(t[0], int)
                and t[0] == tv[0][0] and min(t[1:]) >= 0 and max(t[1:]) < n_uv
                for t, r in zip(tv, surface, strict=True)
            )
        )  # fmt: skip
    except TypeError:
        ok = False
    if not ok:
        return -1, []
    return int(tv[0][0]), [x for t in tv for x in t[1:]]


def apply_looks(
    m: Model,
    looks: Looks,
    fidx: NDArray[np.int64],
    face_pos: NDArray[np.float64],
    face_src: NDArray[np.int64],
    face_surf: NDArray[np.int64],
    surf_app: list[tuple[int, int]],
    corner_uv: NDArray[np.int64],
    rep: ImportReport,
) -> None:
    """Set face materials and UVs from the surfaces' appearance."""
    from pgcad.ops.texture import set_face_uvs

    sa = np.asarray(surf_app, dtype=np.int64).reshape(-1, 2)[face_surf]
    ids = np.full(len(fidx), -1, dtype=np.int32)
    combos, inv = np.unique(sa, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    for k, (mi, ti) in enumerate(combos.tolist()):
        if mi >= 0 or ti >= 0:
            ids[inv == k] = m.material_index(looks.material(int(mi), int(ti)))
    if (ids >= 0).any():
        m.material_ids(FACE)[fidx] = ids
    for img in dict.fromkeys(looks.missing):
        rep.note("texture image not found", img)
    textured = sa[:, 1] >= 0
    if not textured.any() or not looks.n_uv:
        return
    # UV of every face corner; faces_from_rings may have reversed hole rings.
    cu = corner_uv[face_src]
    verts, ring_len, _, _ = face_corners(m, fidx)
    cring = np.repeat(np.arange(len(ring_len)), ring_len)
    same = np.all(m.pos.view()[verts] == face_pos, axis=1)
    flipped = np.bincount(cring, weights=~same, minlength=len(ring_len)) > 0
    if flipped.any():
        start = offsets_from_lengths(ring_len)[:-1]
        j = np.arange(len(cu)) - start[cring]
        L = ring_len[cring]
        cu = cu[np.where(flipped[cring], start[cring] + (L - j) % L, np.arange(len(cu)))]
    corner_face = np.repeat(np.arange(len(fidx)), _corners_per_face(m, fidx))
    ok = textured.copy()
    np.logical_and.at(ok, corner_face, cu >= 0)
    sel = ok[corner_face]
    if ok.any():
        uv = np.concatenate(looks.uv)[cu[sel]]
        set_face_uvs(m, fidx[ok], uv)


def _corners_per_face(m: Model, faces: NDArray[np.int64]) -> NDArray[np.int64]:
    _, ring_len, ring_face, _ = face_corners(m, faces)
    return np.bincount(ring_face, weights=ring_len, minlength=len(faces)).astype(np.int64)
