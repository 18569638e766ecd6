"""Small procedural assets for :class:`~pgcad.ops.insert.Insert`: a window frame, a door, a
balcony. Each is built by code in its own model (or a given one), in asset coordinates:
x across (width), y up (height), z out of the wall (depth), one metre wide by default.
"""

from __future__ import annotations

import numpy as np
import shapely

from pgcad.build import faces_from_polygons
from pgcad.copying import copy_shapes
from pgcad.material import Material
from pgcad.model import Model
from pgcad.ops.extrusion import FaceExtrusion
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType
from pgcad.topology.shell import Shell

__all__ = ["balcony", "door", "window_frame"]


def _prisms(
    model: Model, polys: list[shapely.Polygon], z0: float, z1: float, labels: list[dict]
) -> ShapeList:
    """Prisms of plan polygons (x, y) between depths z0 < z1, as closed shells."""
    with model:
        base = faces_from_polygons(polys, z=z0, model=model, labels=labels)
        shells = FaceExtrusion("Asset", base).set_value(z1 - z0).apply().of_type(ShapeType.SHELL)
    return shells


def window_frame(
    width: float = 1.0,
    height: float = 1.0,
    depth: float = 0.1,
    bar: float = 0.06,
    model: Model | None = None,
    seated: bool = False,
) -> ShapeList:
    """A window frame: a rectangular ring of ``bar`` metres with a middle mullion (half a
    bar wide), lying from ``z = 0`` to ``z = depth``.

    By default two closed shells: the ring (a prism with a hole) and the mullion (16
    faces). ``seated=True`` gives the frame as seen when it sits in a window recess
    at least as deep as the frame, its back on the pane and its outer sides on the
    recess's reveals: one open shell of the 9 faces that stay visible there, the front
    (the ring and the mullion as one face with the two panes as holes) and the 8 faces
    around the panes, facing into them. The faces it leaves out would lie on the pane
    and on the reveals (hidden, and flickering against them when drawn).

    Labels: ``Asset="WindowFrame"``, ``Part="Frame"`` / ``"Mullion"`` (seated: ``Part=
    "Frame"``); material ``frame`` (white).

    Examples
    --------
    >>> f = window_frame()
    >>> len(f), all(s.is_closed for s in f), f.first.labels[0]["Asset"]
    (2, True, 'WindowFrame')
    >>> s = window_frame(seated=True)
    >>> len(s), len(s.first.faces), s.first.is_closed, s.bbox[1].round(6).tolist()
    (1, 9, False, [1.0, 1.0, 0.1])
    """
    m = model or Model()
    if min(width, height) <= 2 * bar or bar <= 0 or depth <= 0:
        raise ValueError("window_frame: width and height must exceed two bars; bar, depth > 0")
    ring = shapely.box(0, 0, width, height).difference(
        shapely.box(bar, bar, width - bar, height - bar)
    )
    mullion = shapely.box(width / 2 - bar / 4, bar, width / 2 + bar / 4, height - bar)
    frame_material = Material("frame", base_color=(0.95, 0.95, 0.93, 1.0))
    if seated:
        front = ring.union(mullion)
        solid = _prisms(m, [front], 0.0, depth, [{"Asset": "WindowFrame", "Part": "Frame"}])
        faces = solid.unfold(ShapeType.FACE)
        loc = np.asarray(faces.label_values("Location"), dtype=object)
        ring_no = np.asarray(faces.label_values("RingNumber"), dtype=object)
        inner = (loc == "Side") & np.array([r is not None and r > 0 for r in ring_no.tolist()])
        visible = faces[np.flatnonzero((loc == "Top") | inner)]
        visible.set_material(frame_material)
        shell = Shell(list(visible))
        shell.add_label(Asset="WindowFrame", Part="Frame")
        return ShapeList([shell])
    out = _prisms(
        m,
        [ring, mullion],
        0.0,
        depth,
        [
            {"Asset": "WindowFrame", "Part": "Frame"},
            {"Asset": "WindowFrame", "Part": "Mullion"},
        ],
    )
    out.unfold(ShapeType.FACE).set_material(frame_material)
    return out


def door(
    width: float = 1.0,
    height: float = 2.1,
    thickness: float = 0.05,
    model: Model | None = None,
) -> ShapeList:
    """A door: a panel ``thickness`` thick with a handle on the panel's front.

    Labels: ``Asset="Door"``, ``Part="Panel"`` / ``"Handle"``; materials ``door`` (brown)
    and ``metal``.

    Examples
    --------
    >>> d = door()
    >>> [s.labels[0]["Part"] for s in d], round(float(d.volumes.sum()), 6)
    (['Panel', 'Handle'], 0.105144)
    """
    m = model or Model()
    if min(width, height, thickness) <= 0:
        raise ValueError("door: width, height and thickness must be > 0")
    panel = _prisms(
        m, [shapely.box(0, 0, width, height)], 0.0, thickness, [{"Asset": "Door", "Part": "Panel"}]
    )
    hx, hy = 0.82 * width, 0.48 * height
    handle = _prisms(
        m,
        [shapely.box(hx - 0.06, hy - 0.015, hx + 0.06, hy + 0.015)],
        thickness,
        thickness + 0.04,
        [{"Asset": "Door", "Part": "Handle"}],
    )
    panel.unfold(ShapeType.FACE).set_material(Material("door", base_color=(0.45, 0.3, 0.2, 1.0)))
    handle.unfold(ShapeType.FACE).set_material(Material("metal", base_color=(0.7, 0.7, 0.72, 1.0)))
    return panel + handle


def balcony(
    width: float = 2.0,
    depth: float = 1.0,
    rail: float = 1.0,
    slab: float = 0.15,
    model: Model | None = None,
) -> ShapeList:
    """A balcony: a slab ``depth`` deep out of the wall (``z`` from 0 to ``depth``) with
    three railing panels ``rail`` high on its edges; the asset's y runs up.

    Labels: ``Asset="Balcony"``, ``Part="Slab"`` / ``"Railing"``.

    Examples
    --------
    >>> b = balcony()
    >>> len(b), sorted({s.labels[0]["Part"] for s in b}), all(s.is_closed for s in b)
    (4, ['Railing', 'Slab'], True)
    """
    m = model or Model()
    if min(width, depth, rail, slab) <= 0:
        raise ValueError("balcony: sizes must be > 0")
    t = 0.05
    # built lying in plan (x across, y out of the wall), then turned so y is up
    parts = _prisms(
        m,
        [
            shapely.box(0, 0, width, depth),
            shapely.box(0, depth - t, width, depth),
            shapely.box(0, 0, t, depth - t),
            shapely.box(width - t, 0, width, depth - t),
        ],
        0.0,
        1.0,
        [{"Asset": "Balcony", "Part": "Slab"}] + [{"Asset": "Balcony", "Part": "Railing"}] * 3,
    )
    heights = [slab, slab + rail, slab + rail, slab + rail]
    mats = []
    for h in heights:
        # plan (x, y, z) -> asset (x, z * h, y): y up = extrusion height, z out = plan y
        mats.append(np.array([[1, 0, 0, 0], [0, 0, h, 0], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=float))
    turned = copy_shapes(parts, np.stack(mats))
    return turned
