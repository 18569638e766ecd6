"""Wavefront OBJ reader: polygons grouped by ``o`` / ``g`` into shells, ``usemtl`` colours.

Reads what :mod:`pgcad.io.obj` writes and the OBJ files of modelling tools: ``v`` (with
``y_up``, the usual OBJ convention, ``(x, y, z)`` is pgcad's ``(x, -z, y)``), ``f``
with ``v``, ``v/vt``, ``v//vn`` or ``v/vt/vn`` corners (1-based, negative indices count
from the end), ``o`` / ``g`` groups, ``usemtl`` with the ``Kd`` / ``d`` colours of the
``mtllib`` files beside the OBJ, and pgcad's ``<stem>.labels.json`` sidecar. Texture
coordinates and normals are not read (normals follow from the corner order).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from pgcad.build import BuildReport, faces_from_rings
from pgcad.errors import FormatError
from pgcad.io.report import ImportReport
from pgcad.material import Material
from pgcad.model import Model
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["read"]


def _mtl_colours(obj: Path, libs: list[str], rep: ImportReport) -> dict[str, Material]:
    """Materials of the ``mtllib`` files beside ``obj``: name -> Material (Kd, d)."""
    out: dict[str, Material] = {}
    for lib in libs:
        p = (obj.parent / lib).resolve()
        if p.parent != obj.parent.resolve() or not p.is_file():
            rep.note("material library", f"{lib}: not beside the OBJ; colours left out")
            continue
        name, kd, d = None, (0.8, 0.8, 0.8), 1.0
        for line in [*p.read_text(errors="replace").splitlines(), "newmtl"]:
            tok = line.split()
            if not tok:
                continue
            if tok[0] == "newmtl":
                if name is not None:
                    out[name] = Material(name, base_color=(*kd, d))
                name, kd, d = (" ".join(tok[1:]) or None), (0.8, 0.8, 0.8), 1.0
            elif tok[0] == "Kd" and len(tok) >= 4:
                try:
                    kd = tuple(min(max(float(x), 0.0), 1.0) for x in tok[1:4])  # type: ignore[assignment]
                except ValueError:
                    rep.invalid(None, "Kd", " ".join(tok[1:]), f"{lib}: not numbers; grey used")
            elif tok[0] == "d" and len(tok) >= 2:
                try:
                    d = min(max(float(tok[1]), 0.0), 1.0)
                except ValueError:
                    rep.invalid(None, "d", tok[1], f"{lib}: not a number; opaque used")
    return out


def read(path: str | Path, *, y_up: bool = True, report: ImportReport | None = None) -> ShapeList:
    """Read a Wavefront OBJ file into shells in a new :class:`~pgcad.Model`.

    Parameters
    ----------
    path : str or Path
        The ``.obj`` file.
    y_up : bool
        The file is Y-up (the OBJ convention, and what :func:`pgcad.io.obj.write` writes
        by default): ``(x, y, z)`` becomes ``(x, -z, y)``. False reads coordinates as
        they are (Z up).
    report : ImportReport, optional
        Receives the faces left out (fewer than 3 corners, bad indices, not planar or
        zero area) and the colours that could not be read.

    Returns
    -------
    ShapeList
        One Shell per ``o`` / ``g`` group with faces (files without groups: one shell),
        in file order; labels from the ``<stem>.labels.json`` sidecar where it names the
        group (else ``Name=<group>``), materials from ``usemtl``.

    Raises
    ------
    FormatError
        If the file cannot be read or holds no face at all.

    Examples
    --------
    >>> import os, tempfile, pgcad
    >>> from pgcad.io.obj import write
    >>> with pgcad.Model():
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0),
    ...                               pgcad.Vertex(2, 1), pgcad.Vertex(0, 1)], closed=True))
    ...     box = pgcad.FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> back = read(write(os.path.join(tempfile.mkdtemp(), "box.obj"), box))
    >>> len(back), back.first.is_closed, round(back.first.volume, 6)
    (1, True, 6.0)
    """
    p = Path(path)
    rep = report if report is not None else ImportReport(p.name)
    try:
        text = p.read_text(errors="replace")
    except OSError as e:
        raise FormatError(f"cannot read: {e}", path=p) from e
    verts: list[tuple[float, float, float]] = []
    corners: list[int] = []
    lengths: list[int] = []
    face_group: list[int] = []
    face_mat: list[str | None] = []
    groups: list[str] = []
    libs: list[str] = []
    group = -1
    mat: str | None = None
    for no, line in enumerate(text.splitlines(), 1):
        tok = line.split()
        if not tok or tok[0].startswith("#"):
            continue
        key = tok[0]
        if key == "v":
            try:
                x, y, z = (float(t) for t in tok[1:4])
            except ValueError:
                rep.skip(f"line {no}", "bad vertex", line.strip()[:60])
                x = y = z = float("nan")
            verts.append((x, y, z))
        elif key == "f":
            idx: list[int] = []
            for t in tok[1:]:
                try:
                    i = int(t.split("/")[0])
                except ValueError:
                    idx = []
                    break
                idx.append(i - 1 if i > 0 else len(verts) + i)
            if len(idx) < 3 or min(idx) < 0 or max(idx) >= len(verts):
                rep.skip(f"line {no}", "bad face", line.strip()[:60])
                continue
            if group < 0:
                groups.append(p.stem)
                group = 0
            corners.extend(idx)
            lengths.append(len(idx))
            face_group.append(group)
            face_mat.append(mat)
        elif key in ("o", "g"):
            groups.append(" ".join(tok[1:]) or f"group {len(groups)}")
            group = len(groups) - 1
        elif key == "usemtl":
            mat = " ".join(tok[1:]) or None
        elif key == "mtllib":
            libs.extend(tok[1:])
    if not lengths:
        raise FormatError("no face in the file", path=p)
    pos = np.asarray(verts, dtype=np.float64)
    if y_up:
        pos = pos[:, [0, 2, 1]] * [1.0, -1.0, 1.0]
    model = Model()
    built = BuildReport()
    faces = faces_from_rings(pos[np.asarray(corners)], lengths, np.ones(len(lengths), np.int64),
                             model=model, on_invalid="skip", report=built)  # fmt: skip
    for f, why in built.skipped.items():
        rep.skip(f"face {f}", "invalid face", str(why))
    src = np.asarray(built.built, dtype=np.int64)
    fg = np.asarray(face_group, dtype=np.int64)[src]
    # materials
    mats = _mtl_colours(p, libs, rep)
    names = [face_mat[i] for i in src.tolist()]
    FACE = int(ShapeType.FACE)
    ids = model.material_ids(FACE)
    for name in sorted({n for n in names if n is not None}):
        m = mats.get(name, Material(name))
        sel = np.flatnonzero(np.asarray([n == name for n in names], dtype=bool))
        ids[faces.indices[sel]] = model.material_index(m)
    # one shell per group with faces
    order = np.argsort(fg, kind="stable")
    used, counts = np.unique(fg, return_counts=True)
    s0 = model.add_shells(counts, faces.indices[order])
    shells = ShapeList.of_type_range(model, int(ShapeType.SHELL), s0, s0 + len(used))
    sidecar = p.with_name(p.stem + ".labels.json")
    labels: dict[str, Any] = {}
    if sidecar.is_file():
        try:
            labels = json.loads(sidecar.read_text())
        except ValueError as e:
            rep.note("labels sidecar", f"{sidecar.name}: {e}; labels left out")
    rows = []
    for g in used.tolist():
        got = labels.get(groups[g])
        row: dict[str, Any] = {"Name": groups[g]}
        if isinstance(got, list):
            for lab in got:
                if isinstance(lab, dict):
                    row.update(lab)
        rows.append(row)
    model.labels.add_rows(int(ShapeType.SHELL), shells.indices, rows)
    rep.count_read("Shell", len(shells))
    model.meta["import_report"] = rep
    return shells
