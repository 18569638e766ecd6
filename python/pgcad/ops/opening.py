"""Opening: faces recessed into their wall, with reveal faces and a back face."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import offsets_from_lengths
from pgcad.build import faces_from_rings
from pgcad.errors import GeometryError
from pgcad.geometry import face_corners, ring_next
from pgcad.ops.base import Operation
from pgcad.ops.pieces import label_pieces
from pgcad.ops.rebuild import rebuild_shells
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["Opening"]


class Opening(Operation):
    """Recess faces into their solid by a depth (windows, doors).

    The value is a depth in metres along each face's inward normal (negative depths
    push the face out instead, like a bay). Each face gives a back face (the face moved
    by the depth, same orientation, ``Location="Back"``) and one reveal face per ring
    edge (``Location="Reveal"``, ``SideIndex`` its edge, ``RingNumber`` its ring), facing
    into the recess. A face of a closed shell rebuilds that shell with the face replaced
    by its reveals and back, so the building stays watertight: its volume loses
    ``area x depth`` per opening. The original face is returned unchanged (it can serve
    as the glass pane). Labels of the face are carried over to its pieces.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import ShapeType
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(10, 0), pgcad.Vertex(10, 6),
    ...                pgcad.Vertex(0, 6)], closed=True))
    >>> box = pgcad.FaceExtrusion("E", [f]).set_value(3.0).apply().of_type(ShapeType.SHELL)
    >>> wall = box.unfold(ShapeType.FACE).labeled(Location="Side", SideIndex=0)
    >>> tiles = pgcad.Split("S", wall).set_value([4.0, 2.0]).apply().labeled(SplitIndex=1)
    >>> out = Opening("Win", tiles).set_value(0.25).apply()
    >>> house = out.of_type(ShapeType.SHELL).last
    >>> house.is_closed, round(house.volume, 9), len(out.labeled(Location="Reveal"))
    (True, 178.5, 4)
    """

    acts_on: ClassVar[tuple[ShapeType, ...] | None] = (ShapeType.FACE,)

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        m = selected.model
        faces = selected.indices
        depth = np.asarray(
            [float(v) for v in values] if not isinstance(values, np.ndarray) else values,
            dtype=float,
        )
        if not np.isfinite(depth).all():
            i = int(np.flatnonzero(~np.isfinite(depth))[0])
            raise GeometryError(f"Opening {self.tag!r}: the depth of Face#{faces[i]} is not finite")
        nz = np.abs(depth) > 1e-9
        if not nz.all():
            i = int(np.flatnonzero(~nz)[0])
            raise GeometryError(f"Opening {self.tag!r}: Face#{faces[i]} has a zero depth")
        verts, ring_len, ring_face, ring_no = face_corners(m, faces)
        P = m.pos.view()[verts]
        cring = np.repeat(np.arange(len(ring_len)), ring_len)
        cface = ring_face[cring]
        shift = -depth[cface, None] * m.f_normal.view()[faces][cface]
        Q = P + shift
        nxt = ring_next(ring_len)
        rpf = np.bincount(ring_face, minlength=len(faces))
        back = faces_from_rings(Q, ring_len, rpf, model=m)
        quads = np.stack([P, P[nxt], Q[nxt], Q], axis=1).reshape(-1, 3)
        C = len(P)
        reveals = faces_from_rings(quads, np.full(C, 4), np.ones(C, np.int64), model=m)
        j = np.arange(C) - offsets_from_lengths(ring_len)[:-1][cring]
        lab = self.label()
        label_pieces(m, back, faces, {**lab, "Location": "Back"}, self.inherit_labels)
        label_pieces(
            m,
            reveals,
            faces[cface],
            {**lab, "Location": "Reveal", "SideIndex": j, "RingNumber": ring_no[cring]},
            self.inherit_labels,
        )
        offsets, flat = _replacement(back.indices, reveals.indices, cface, len(faces))
        shells = rebuild_shells(m, faces, offsets, flat, lab)
        return ShapeList.concat([reveals, back, shells], model=m)


def _replacement(
    back: NDArray[np.int64], reveals: NDArray[np.int64], cface: NDArray[np.int64], k: int
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """CSR of each face's replacing faces: its reveals then its back face."""
    counts = np.bincount(cface, minlength=k) + 1
    offsets = offsets_from_lengths(counts)
    flat = np.empty(int(offsets[-1]), dtype=np.int64)
    flat[offsets[1:] - 1] = back
    within = np.arange(len(cface)) - offsets_from_lengths(np.bincount(cface, minlength=k))[cface]
    flat[offsets[cface] + within] = reveals
    return offsets, flat
