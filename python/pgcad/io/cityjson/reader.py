"""The CityJSON reader (:func:`read`): versions 1.0, 1.1, 2.0 and CityJSONSeq, into a
new model with labels, materials and UVs, and an :class:`~pgcad.io.report.ImportReport`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import csr_gather
from pgcad.io import FormatError
from pgcad.io.cityjson.appearance import Looks, apply_looks
from pgcad.io.cityjson.common import COMPOUND, FACE, SHELL, SOLID, closed_shells, loads
from pgcad.io.cityjson.flatten import Flat, corner_uvs, flatten_geometries
from pgcad.io.cityjson.metadata import crs_from_reference_system, document_transform, triples
from pgcad.io.cityjson.surfaces import clean_surfaces
from pgcad.io.report import ImportReport
from pgcad.io.salvage import face_masks, faces_from_rings_salvaged
from pgcad.model import Model
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

# ============================================================================ reader
#: The counts of :func:`read` in ``report.counts`` (and ``meta["cityjson"]["report"]``).
READ_COUNTS = ("objects", "objects_with_geometry", "shapes", "solids", "faces", "surfaces",
               "triangulated_surfaces", "skipped_surfaces", "dropped_holes",
               "skipped_geometries")  # fmt: skip


#: Vertices farther than this from 0 (CRS units) are refused (reported).
MAX_COORDINATE = 1e9


def _report_dict(rep: ImportReport, version: str) -> dict[str, Any]:
    """The plain-data summary kept in ``model.meta["cityjson"]["report"]``."""
    out: dict[str, Any] = {"version": version}
    out.update({k: int(rep.counts[k]) for k in READ_COUNTS})
    out["messages"] = [str(e) for e in rep.entries[:100]]
    return out


def _load(path: Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The CityJSON document, and the CityJSONFeatures of a CityJSONSeq file."""
    data = path.read_bytes()
    err: Exception
    try:
        return loads(data), []
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError) as e:
        err = e
    lines = [ln for ln in data.splitlines() if ln.strip()]
    try:
        docs = [loads(ln) for ln in lines]
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError):
        docs = []
    if len(docs) < 2 or not isinstance(docs[0], dict):
        where = f"byte {err.pos}" if isinstance(err, json.JSONDecodeError) else None
        if isinstance(err, RecursionError):
            why = "JSON nested too deeply"
        elif isinstance(err, UnicodeDecodeError):
            why, where = f"not UTF-8 ({err.reason})", f"byte {err.start}"
        else:
            why = f"not JSON ({err})"
        raise FormatError(why, path=path, where=where) from err
    bad = [k for k, d in enumerate(docs[1:]) if not isinstance(d, dict)]
    if bad:
        raise FormatError("a line is not a JSON object", path=path, where=f"line {bad[0] + 2}")
    return docs[0], docs[1:]


def _assemble(
    m: Model, fl: Flat, fidx: NDArray[np.int64], face_surf: NDArray[np.int64], rep: ImportReport
) -> tuple[NDArray[np.int8], NDArray[np.int64]]:
    """Shells, solids and compounds of the built faces, one top-level shape per geometry,
    labelled with the object's attributes; returns the top-level types and indices."""
    geos, no_geo = fl.geos, fl.no_geo
    surf_geo, surf_solid, surf_shell = fl.surf_geo, fl.surf_solid, fl.surf_shell
    # Shells: one per (geometry, solid, shell) in order.
    sg = np.asarray(surf_geo, dtype=np.int64)[face_surf]
    ss = np.asarray(surf_solid, dtype=np.int64)[face_surf]
    sh = np.asarray(surf_shell, dtype=np.int64)[face_surf]
    out_t: list[int] = []
    out_i: list[int] = []
    out_rows: list[dict[str, Any]] = []
    if len(fidx):
        key = np.stack([sg, ss, sh], axis=1)
        brk = np.r_[True, np.any(key[1:] != key[:-1], axis=1)]
        starts = np.flatnonzero(brk)
        lengths = np.diff(np.r_[starts, len(fidx)])
        s0 = m.add_shells(lengths, fidx)
        shell_ids = s0 + np.arange(len(starts))
        closed = closed_shells(m, shell_ids)
        sk = key[starts]
        geo_of_shell = sk[:, 0]
        bounds = np.searchsorted(geo_of_shell, np.arange(len(geos) + 1))
    else:
        bounds = np.zeros(len(geos) + 1, dtype=np.int64)
    solid_rows: list[tuple[int, list[int]]] = []
    if len(fidx):
        solid_no, shell_list, closed_list = sk[:, 1].tolist(), shell_ids.tolist(), closed.tolist()
    pending: list[tuple[int, str, list[tuple[str, Any]]]] = []
    for gno, gi in enumerate(geos):
        a, b = int(bounds[gno]), int(bounds[gno + 1])
        if a == b:
            rep.skip(gi["id"], "no valid surface")
            no_geo[gi["id"]] = gi["info"]
            continue
        members: list[tuple[str, Any]] = []
        # Shells of one solid are consecutive (sorted by geometry, solid, shell).
        k = a
        while k < b:
            e = k + 1
            while e < b and solid_no[e] == solid_no[k]:
                e += 1
            ids = shell_list[k:e]
            if all(closed_list[k:e]):
                members.append(("solid", ids))
            elif len(ids) == 1:
                members.append(("shell", ids[0]))
            else:
                fs = csr_gather(m.s_foff.view(), m.s_f.view(), ids)[0]
                members.append(("shell", m.add_shells(np.array([len(fs)]), fs)))
            k = e
        pending.append((gno, gi["id"], members))
    for _gno, _oid, members in pending:
        for kind, val in members:
            if kind == "solid":
                solid_rows.append((len(solid_rows), val))
    if solid_rows:
        so0 = m.add_solids(np.array([len(v) for _, v in solid_rows]),
                           np.concatenate([np.asarray(v) for _, v in solid_rows]))  # fmt: skip
    solid_it = iter(range(len(solid_rows)))
    comp_lengths: list[int] = []
    comp_t: list[int] = []
    comp_i: list[int] = []
    comp_slots: list[int] = []
    shell_labels: list[tuple[int, dict[str, Any]]] = []
    for gno, oid, members in pending:
        gi = geos[gno]
        info = gi["info"]
        olab: dict[str, Any] = dict(info["attributes"])
        olab.update({"CityObjectId": oid, "CityObjectType": info["type"],
                    "lod": str(gi["lod"]), "GeometryType": gi["type"]})  # fmt: skip
        if info["parents"]:
            olab["CityObjectParent"] = str(info["parents"][0])
        if info["children"]:
            olab["CityObjectChildren"] = ",".join(str(c) for c in info["children"])
        items: list[tuple[int, int]] = []
        for kind, val in members:
            if kind == "solid":
                items.append((SOLID, so0 + next(solid_it)))
                shell_labels.extend((int(x), olab) for x in val)
                rep.counts["solids"] += 1
            else:
                items.append((SHELL, int(val)))
        if len(items) == 1:
            out_t.append(items[0][0])
            out_i.append(items[0][1])
        else:
            comp_slots.append(len(out_t))
            comp_lengths.append(len(items))
            comp_t.extend(t for t, _ in items)
            comp_i.extend(i for _, i in items)
            out_t.append(COMPOUND)
            out_i.append(-1)
        out_rows.append(olab)
    if comp_lengths:
        c0 = m.add_compounds(np.asarray(comp_lengths), np.asarray(comp_t, dtype=np.int8),
                             np.asarray(comp_i, dtype=np.int64))  # fmt: skip
        for k, slot in enumerate(comp_slots):
            out_i[slot] = c0 + k
    tt = np.asarray(out_t, dtype=np.int8)
    ii = np.asarray(out_i, dtype=np.int64)
    for t in np.unique(tt).tolist():
        sel = np.flatnonzero(tt == t)
        order = sel[np.argsort(ii[sel], kind="stable")]
        m.labels.add_rows(int(t), ii[order], [out_rows[k] for k in order])
    if shell_labels:
        shell_labels.sort(key=lambda x: x[0])
        m.labels.add_rows(SHELL, np.asarray([s for s, _ in shell_labels], dtype=np.int64),
                          [lab for _, lab in shell_labels])  # fmt: skip
    rep.counts["shapes"] = len(out_t)
    for row in out_rows:
        rep.count_read(str(row["CityObjectType"]))
    return tt, ii


def read(
    path: str | os.PathLike[str],
    *,
    lod: str | float | None = None,
    model: Model | None = None,
    appearance: bool = True,
    theme: str | None = None,
    report: ImportReport | None = None,
) -> ShapeList:
    """Read a CityJSON (1.0/1.1/2.0) or CityJSONSeq (``.jsonl``) file into a new model.

    Parameters
    ----------
    path : str or PathLike
        ``.city.json``, ``.json`` or ``.city.jsonl``.
    lod : str or float, optional
        The LoD to read (objects without it are skipped); default the highest per object.
    model : Model, optional
        Target model (default a new one). Its ``crs``/``origin`` are set from the file
        when it has no shapes yet.
    appearance : bool
        Read materials (face materials) and textures (face UVs, and the image path as the
        material's ``texture`` when the file exists beside the dataset).
    theme : str, optional
        The appearance theme to read (default the first of each geometry).
    report : ImportReport, optional
        Receives every skipped surface, geometry and object, dropped hole and refused
        texture, with the counts of :data:`READ_COUNTS` in ``report.counts``; attached
        as ``model.meta["import_report"]``.

    Returns
    -------
    ShapeList
        One shape per CityObject with geometry, in file order: a Solid (closed), a Shell,
        or a Compound (multi-solids); geometry instances are read through their template.
        ``model.meta["cityjson"]`` holds the ``report`` (the counts and first 100
        entries of the import report as plain data),
        the ``version``, the ``metadata`` and the ``objects_without_geometry``
        (id -> type, attributes, children).

    Raises
    ------
    FormatError
        Not a CityJSON file, or an unreadable one (not JSON, nested too deeply, a
        ``transform`` or ``vertices`` list that is not numbers); bad objects and
        surfaces are reported instead. Texture images outside the dataset's folder
        (absolute paths, ``..``, URLs) are not read (reported).

    Examples
    --------
    >>> import pgcad, tempfile, os
    >>> from pgcad import Face, FaceExtrusion, Vertex, Wire, ShapeType
    >>> from pgcad.io.cityjson import write
    >>> with pgcad.Model():
    ...     f = Face(Wire([Vertex(0, 0), Vertex(8, 0), Vertex(8, 6), Vertex(0, 6)], closed=True))
    ...     shell = FaceExtrusion("Extr", [f]).set_value(9.0).apply().of_type(ShapeType.SHELL)
    >>> p = write(os.path.join(tempfile.mkdtemp(), "b.city.json"), shell)
    >>> shapes = read(p)
    >>> s = shapes.first
    >>> s.type.name, round(s.volume, 6), s.labels.get("CityObjectType"), s.labels.get("lod")
    ('SOLID', 432.0, 'Building', '1')
    >>> sorted(set(shapes.unfold(ShapeType.FACE).label_values("Location")))
    ['Bottom', 'Roof', 'Side']
    """
    p = Path(path)
    if not p.exists():
        raise FormatError(f"cannot read {str(p)!r}: no such file")
    doc, features = _load(p)
    if not isinstance(doc, dict) or doc.get("type") not in ("CityJSON", "CityJSONFeature"):
        raise FormatError(f"cannot read {str(p)!r}: not a CityJSON document")
    version = str(doc.get("version", ""))
    rep = report if report is not None else ImportReport(p.name)
    m = model if model is not None else Model()
    tr = doc.get("transform") or {}
    scale, translate = document_transform(doc, p)
    # Each source: (CityObjects, world vertices).
    sources: list[tuple[dict[str, Any], NDArray[np.float64], dict[str, Any]]] = []
    for k, d in enumerate([doc, *features]):
        where = "/vertices" if k == 0 else f"line {k + 1}: /vertices"
        with np.errstate(over="ignore", invalid="ignore"):
            w = triples(d.get("vertices"), p, where) * scale + translate
        bad = ~np.isfinite(w).all(axis=1) | (np.abs(w) > MAX_COORDINATE).any(axis=1)
        if bad.any():
            w[bad] = np.nan  # their surfaces are skipped (non-finite corners)
            rep.invalid(None, "vertices", f"{int(bad.sum())} of {len(w)}",
                        f"{where}: not finite or beyond {MAX_COORDINATE:g}; "
                        "their surfaces are left out")  # fmt: skip
        objs = d.get("CityObjects", {}) or {}
        if not isinstance(objs, Mapping):
            raise FormatError(
                "not an object", path=p, where=where.replace("vertices", "CityObjects")
            )
        sources.append((dict(objs), w, d))
    all_world = [w for _, w, _ in sources if np.isfinite(w).any()]
    fresh = m.count(ShapeType.VERTEX) == 0
    if fresh:
        if tr:
            m.origin = translate.copy()
        elif all_world:
            m.origin = np.min([np.nanmin(w, axis=0) for w in all_world], axis=0)
        ref = (doc.get("metadata") or {}).get("referenceSystem")
        m.crs = crs_from_reference_system(ref) if ref else m.crs
    origin = np.asarray(m.origin, dtype=np.float64)

    looks = Looks(p, theme, rep)
    fl = flatten_geometries(sources, origin, doc, lod, looks, rep)
    geos, surf_label, surf_app = fl.geos, fl.surf_label, fl.surf_app
    rep.counts["objects_with_geometry"] = len(geos)
    rep.counts["surfaces"] = len(fl.surf_rings)
    L = np.asarray(fl.ring_len, dtype=np.int64)
    all_local = np.concatenate(fl.local) if fl.local else np.zeros((0, 3))
    pos = all_local[np.asarray(fl.corner_ids, dtype=np.int64)]
    face_pos, face_len, face_rpf, face_src, face_surf, face_tri, rep_upd = clean_surfaces(
        pos, L, np.asarray(fl.surf_rings, dtype=np.int64)
    )
    rep.counts["triangulated_surfaces"] += rep_upd["triangulated"]
    rep.counts["skipped_surfaces"] += rep_upd["skipped"]
    rep.counts["dropped_holes"] += rep_upd["dropped_holes"]
    surf_oid = [geos[g]["id"] for g in fl.surf_geo]
    for k in rep_upd["outside_holes"]:
        rep.repair(surf_oid[k], "hole outside its outer ring", "the hole was dropped")

    with m.transaction():
        faces, kept = faces_from_rings_salvaged(
            face_pos, face_len, face_rpf, model=m, report=rep,
            face_id=lambda f: surf_oid[face_surf[f]],
        )  # fmt: skip
        if len(kept) < len(face_rpf):
            rep.counts["skipped_surfaces"] += len(face_rpf) - len(kept)
            keep_c, keep_r = face_masks(kept, face_len, face_rpf)
            face_pos, face_src, face_len = face_pos[keep_c], face_src[keep_c], face_len[keep_r]
            face_rpf, face_surf, face_tri = face_rpf[kept], face_surf[kept], face_tri[kept]
        rep.counts["faces"] = len(faces)
        fidx = faces.indices
        # Face labels: semantics (+ Triangulated), one constant batch per distinct label
        # when there are few (the common case), else one row per face.
        _label_faces(m, fidx, [surf_label[k] for k in face_surf.tolist()], face_tri)
        if appearance and len(fidx) and (looks.materials or looks.images):
            apply_looks(m, looks, fidx, face_pos, face_src, face_surf, surf_app,
                         corner_uvs(fl, len(pos)), rep)  # fmt: skip
        tt, ii = _assemble(m, fl, fidx, face_surf, rep)
    m.meta["cityjson"] = {
        "version": version,
        "metadata": doc.get("metadata") or {},
        "objects_without_geometry": fl.no_geo,
        "report": _report_dict(rep, version),
    }
    m.meta["import_report"] = rep
    return ShapeList.from_arrays(m, tt, ii)


def _label_faces(
    m: Model,
    faces: NDArray[np.int64],
    labels: list[dict[str, Any] | None],
    triangulated: NDArray[np.bool_],
) -> None:
    """Attach each face's semantic label (plus ``Triangulated=True`` for triangles)."""
    # Surfaces share label dicts: group by identity first, by content second.
    by_id: dict[tuple[int, bool], list[int]] = {}
    first: dict[tuple[int, bool], dict[str, Any] | None] = {}
    for k, (lab, tri) in enumerate(zip(labels, triangulated.tolist(), strict=True)):
        if lab is None and not tri:
            continue
        key = (id(lab), tri)
        lst = by_id.get(key)
        if lst is None:
            by_id[key] = lst = []
            first[key] = lab
        lst.append(k)
    groups: dict[tuple[Any, ...], list[int]] = {}
    rows: dict[tuple[Any, ...], dict[str, Any]] = {}
    for key, ks in by_id.items():
        lab = first[key]
        row = dict(lab) if lab else {}
        if key[1]:
            row["Triangulated"] = True
        sig = tuple((k, type(v).__name__, v) for k, v in row.items())
        groups.setdefault(sig, []).extend(ks)
        rows.setdefault(sig, row)
    if not groups:
        return
    if len(groups) <= 64:
        for sig, ks in groups.items():
            m.labels.add_batch(FACE, faces[np.asarray(ks, dtype=np.int64)], rows[sig])
        return
    ks_all = sorted(k for ks in groups.values() for k in ks)
    by_k = {k: rows[sig] for sig, ks in groups.items() for k in ks}
    m.labels.add_rows(FACE, faces[np.asarray(ks_all, dtype=np.int64)], [by_k[k] for k in ks_all])
