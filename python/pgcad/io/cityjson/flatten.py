"""The reader's first pass: every chosen CityObject geometry flattened into rings,
surfaces and their labels, attributes and appearance (:class:`Flat`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from itertools import chain
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad.io.cityjson.appearance import Looks, SourceIds, surface_uvs
from pgcad.io.cityjson.common import json_safe
from pgcad.io.cityjson.semantics import surface_label
from pgcad.io.report import ImportReport

_SURFACE_TYPES = {"MultiSurface": 1, "CompositeSurface": 1, "Solid": 2, "MultiSolid": 3,
                  "CompositeSolid": 3}  # fmt: skip


#: Attributes nested deeper than this are not read (reported).
MAX_ATTRIBUTE_DEPTH = 32


def _same_lod(a: Any, b: Any) -> bool:
    """``"2"``, ``2`` and ``2.0`` are the same LoD; ``"2.2"`` is not ``"2"``."""
    return str(a) == str(b) or (_lod_key(a) == _lod_key(b) and _lod_key(a) >= 0)


def _lod_key(lod: Any) -> float:
    try:
        return float(str(lod))
    except ValueError:
        return -1.0


def _flat_attrs(
    attrs: Mapping[str, Any], prefix: str = "", *, deep: list[str], depth: int = 0
) -> dict[str, Any]:
    """Nested attributes as ``a.b.c`` keys (deeper than :data:`MAX_ATTRIBUTE_DEPTH`:
    left out, their keys appended to ``deep``)."""
    out: dict[str, Any] = {}
    for k, v in attrs.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            if depth >= MAX_ATTRIBUTE_DEPTH:
                deep.append(key)
                continue
            out.update(_flat_attrs(v, key + ".", deep=deep, depth=depth + 1))
            continue
        sv = json_safe(v)
        if sv is not None and key:
            out[key] = sv
    return out


@dataclass
class Flat:
    """Every chosen geometry of a dataset flattened into rings (see :func:`flatten_geometries`)."""

    ring_len: list[int] = field(default_factory=list)
    corner_ids: list[int] = field(default_factory=list)  # into the concatenated vertices
    uv_chunks: list[tuple[int, list[int]]] = field(default_factory=list)  # (corner, uv ids)
    surf_rings: list[int] = field(default_factory=list)
    surf_geo: list[int] = field(default_factory=list)  # geometry number of each surface
    surf_solid: list[int] = field(default_factory=list)
    surf_shell: list[int] = field(default_factory=list)
    surf_label: list[dict[str, Any] | None] = field(default_factory=list)
    surf_app: list[tuple[int, int]] = field(default_factory=list)  # (material, texture)
    geos: list[dict[str, Any]] = field(default_factory=list)  # object info per geometry
    no_geo: dict[str, Any] = field(default_factory=dict)
    local: list[NDArray[np.float64]] = field(default_factory=list)  # vertices per source


def flatten_geometries(
    sources: list[tuple[dict[str, Any], NDArray[np.float64], dict[str, Any]]],
    origin: NDArray[np.float64],
    doc: Mapping[str, Any],
    lod: str | float | None,
    looks: Looks,
    rep: ImportReport,
) -> Flat:
    """Choose one geometry per CityObject and flatten its surfaces (the only per-surface
    Python loop of the reader); bad surfaces are counted and left out."""
    fl = Flat()
    geos, no_geo, locals_ = fl.geos, fl.no_geo, fl.local
    gt = doc.get("geometry-templates")
    templates = (gt.get("templates") if isinstance(gt, Mapping) else None) or []
    try:
        tverts = np.asarray(gt.get("vertices-templates") or [], np.float64).reshape(-1, 3)  # type: ignore[union-attr]
    except (AttributeError, TypeError, ValueError):
        tverts = np.zeros((0, 3))

    def resolve(g: dict[str, Any]) -> dict[str, Any] | None:
        """The geometry to read: itself, or the template of a GeometryInstance."""
        if g.get("type") in _SURFACE_TYPES:
            return g
        t = g.get("template")
        if g.get("type") == "GeometryInstance" and isinstance(t, int) and 0 <= t < len(templates):
            tg = templates[t]
            if isinstance(tg, dict) and tg.get("type") in _SURFACE_TYPES:
                return tg
        return None

    base = 0
    for objects, world, src_doc in sources:
        base = sum(len(x) for x in locals_)
        locals_.append(world - origin)
        n_src = len(world)
        src_app = looks.add_source(src_doc.get("appearance") or doc.get("appearance"))
        for oid, o in objects.items():
            rep.counts["objects"] += 1
            if not isinstance(o, Mapping):
                rep.skip(str(oid), "not a CityObject", f"/CityObjects/{oid}")
                continue
            otype = str(o.get("type", "GenericCityObject"))
            attrs_in = o.get("attributes") or {}
            deep: list[str] = []
            attrs = _flat_attrs(attrs_in, deep=deep) if isinstance(attrs_in, Mapping) else {}
            if deep:
                why = f"nested deeper than {MAX_ATTRIBUTE_DEPTH} levels; left out"
                rep.invalid(str(oid), "attribute", deep[0], why)
            gs = [g for g in (o.get("geometry") or []) if isinstance(g, dict)]
            usable = [(g, r) for g in gs if (r := resolve(g)) is not None]
            rep.counts["skipped_geometries"] += len(gs) - len(usable)
            if lod is not None:
                chosen = [gr for gr in usable if _same_lod(gr[1].get("lod"), lod)]
            else:
                chosen = sorted(usable, key=lambda gr: _lod_key(gr[1].get("lod")))[-1:]
            info = {"type": otype, "attributes": attrs,
                    "children": list(o.get("children") or []),
                    "parents": list(o.get("parents") or [])}  # fmt: skip
            if not chosen:
                no_geo[str(oid)] = info
                continue
            inst, g = chosen[0]
            gno = len(geos)
            geos.append({"id": str(oid), "info": info, "type": g["type"], "lod": g.get("lod")})
            sizes = [len(x) for x in _flat_lists(fl)]
            n_blocks = len(locals_)
            try:
                if inst is g:
                    _add_geometry(fl, g, gno, str(oid), n_src, base, src_app, looks, rep)
                else:
                    # A template placed by its 4x4 matrix at the reference point.
                    mat = np.asarray(inst["transformationMatrix"], np.float64).reshape(4, 4)
                    ref = world[int(inst["boundaries"][0])]
                    placed = tverts @ mat[:3, :3].T + mat[:3, 3] + ref - origin
                    tbase = sum(len(x) for x in locals_)
                    locals_.append(placed)
                    _add_geometry(fl, g, gno, str(oid), len(placed), tbase, src_app, looks, rep)
            except (TypeError, ValueError, KeyError, AttributeError, IndexError,
                    OverflowError, RecursionError) as e:  # fmt: skip
                for lst, n in zip(_flat_lists(fl), sizes, strict=True):
                    del lst[n:]
                del locals_[n_blocks:]
                geos.pop()
                no_geo[str(oid)] = info
                rep.counts["skipped_geometries"] += 1
                rep.skip(str(oid), "malformed geometry", f"{type(e).__name__}: {e}")
    return fl


def _flat_lists(fl: Flat) -> list[list[Any]]:
    return [fl.ring_len, fl.corner_ids, fl.uv_chunks, fl.surf_rings, fl.surf_geo,
            fl.surf_solid, fl.surf_shell, fl.surf_label, fl.surf_app]  # fmt: skip


class _BadIndex(Exception):
    """A vertex index out of range (the geometry is re-read surface by surface)."""


def _add_geometry(
    fl: Flat,
    g: Mapping[str, Any],
    gno: int,
    oid: str,
    n_src: int,
    base: int,
    src_app: SourceIds,
    looks: Looks,
    rep: ImportReport,
) -> None:
    """Append the surfaces of one geometry (vertex ids offset by ``base``) to ``fl``.

    Vertex indices are checked once per geometry; only a geometry with a bad index is
    re-read with per-surface checks (bad surfaces skipped)."""
    sizes = [len(x) for x in _flat_lists(fl)]
    c0 = len(fl.corner_ids)
    mark = rep.checkpoint()
    try:
        _add_surfaces(fl, g, gno, oid, base, src_app, looks, rep, None)
        ids = fl.corner_ids[c0:]
        if ids and (min(ids) < base or max(ids) >= base + n_src):
            raise _BadIndex
    except (_BadIndex, TypeError):
        for lst, n in zip(_flat_lists(fl), sizes, strict=True):
            del lst[n:]
        rep.rollback(mark)
        _add_surfaces(fl, g, gno, oid, base, src_app, looks, rep, n_src)


def _add_surfaces(
    fl: Flat,
    g: Mapping[str, Any],
    gno: int,
    oid: str,
    base: int,
    src_app: SourceIds,
    looks: Looks,
    rep: ImportReport,
    check: int | None,
) -> None:
    """The surface loop of :func:`_add_geometry`; ``check``: vertex count to validate
    every ring against (None: no per-ring check)."""
    depth = _SURFACE_TYPES[g["type"]]
    bnd = g.get("boundaries") or []
    sem = g.get("semantics") or {}
    surfaces = sem.get("surfaces") or []
    values = sem.get("values")
    sem_labels = [surface_label(x) if isinstance(x, Mapping) else None for x in surfaces]
    solids = [[bnd]] if depth == 1 else ([bnd] if depth == 2 else bnd)
    svals = [[values]] if depth == 1 else ([values] if depth == 2 else values)
    mwrap, mconst = looks.values(g.get("material"), depth)
    twrap, _ = looks.values(g.get("texture"), depth)
    ids, rl = fl.corner_ids, fl.ring_len
    for si, solid in enumerate(solids):
        for hi, shell in enumerate(solid):
            vals = _nested(svals, si, hi)
            mvals = _nested(mwrap, si, hi)
            tvals = _nested(twrap, si, hi)
            for k, surface in enumerate(shell):
                if check is not None:
                    try:
                        ok = all(len(r) > 0 and min(r) >= 0 and max(r) < check for r in surface)
                    except TypeError:
                        ok = False
                else:
                    ok = True
                if not ok or not isinstance(surface, list) or not surface:
                    rep.skip(oid, "bad surface", f"surface {k} has no ring or a bad vertex index")
                    rep.counts["skipped_surfaces"] += 1
                    continue
                c = len(ids)
                if base == 0:
                    ids.extend(chain.from_iterable(surface))
                else:
                    ids.extend(x + base for x in chain.from_iterable(surface))
                rl.extend(map(len, surface))
                sv = vals[k] if isinstance(vals, list) and k < len(vals) else None
                lab = sem_labels[sv] if isinstance(sv, int) and 0 <= sv < len(sem_labels) else None
                ti = -1
                if tvals is not None:
                    tv = tvals[k] if isinstance(tvals, list) and k < len(tvals) else None
                    ti, uvs = surface_uvs(surface, tv, src_app.n_uv)
                    if ti >= 0:
                        fl.uv_chunks.append((c, [x + src_app.uv_base for x in uvs]))
                mi = mvals[k] if isinstance(mvals, list) and k < len(mvals) else mconst
                fl.surf_app.append((src_app.mat(mi), src_app.tex(ti)))
                fl.surf_rings.append(len(surface))
                fl.surf_geo.append(gno)
                fl.surf_solid.append(si)
                fl.surf_shell.append(hi)
                fl.surf_label.append(lab)


def corner_uvs(fl: Flat, n: int) -> NDArray[np.int64]:
    """Texture vertex of every flattened corner (-1: none)."""
    out = np.full(n, -1, dtype=np.int64)
    for c, uvs in fl.uv_chunks:
        out[c : c + len(uvs)] = uvs
    return out


def _nested(vals: Any, si: int, hi: int) -> Any:
    try:
        return vals[si][hi]
    except (IndexError, TypeError, KeyError):
        return None
