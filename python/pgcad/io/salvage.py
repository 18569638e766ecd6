"""Face building for readers: one face the builders refuse costs only itself.

:func:`pgcad.build.faces_from_rings` checks a whole batch and raises
:class:`~pgcad.errors.GeometryError` for its first bad face. A reader cannot let one
bad surface cost the file, so :func:`faces_from_rings_salvaged` builds the batch in one
call when it is good (the usual case) and otherwise splits it in halves until every
refused face is found alone; those are reported as skipped and left out.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pgcad.build import faces_from_rings
from pgcad.errors import GeometryError
from pgcad.io.report import ImportReport
from pgcad.model import Model
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["faces_from_rings_salvaged"]


def faces_from_rings_salvaged(
    positions: ArrayLike,
    ring_lengths: ArrayLike,
    rings_per_face: ArrayLike,
    *,
    model: Model,
    report: ImportReport,
    face_id: Callable[[int], str] | Sequence[str] | None = None,
) -> tuple[ShapeList, NDArray[np.int64]]:
    """Build faces from flat ring corners, skipping (and reporting) the refused ones.

    Parameters
    ----------
    positions : (c, 3) float64
        Corners of every ring, ring after ring (see :func:`pgcad.build.faces_from_rings`).
    ring_lengths : (r,) int
        Corners per ring.
    rings_per_face : (k,) int
        Rings per face (outer ring first).
    model : Model
        Target model.
    report : ImportReport
        Receives one ``skipped`` entry (reason ``"invalid face"``) per refused face.
    face_id : callable or sequence of str, optional
        The report id of input face ``i`` (default ``"face <i>"``).

    Returns
    -------
    faces : ShapeList
        The faces built, in input order.
    kept : (n,) int64
        For each built face, its input face number.

    Examples
    --------
    >>> import numpy as np, pgcad
    >>> sq = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]], float)
    >>> line = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], float)
    >>> rep = ImportReport()
    >>> fs, kept = faces_from_rings_salvaged(np.vstack([sq, line, sq + 5]), [4, 3, 4],
    ...                                      [1, 1, 1], model=pgcad.Model(), report=rep)
    >>> fs.areas.tolist(), kept.tolist(), rep.ids("skipped")
    ([4.0, 4.0], [0, 2], ['face 1'])
    """
    pos = np.ascontiguousarray(positions, dtype=np.float64).reshape(-1, 3)
    L = np.asarray(ring_lengths, dtype=np.int64).reshape(-1)
    rpf = np.asarray(rings_per_face, dtype=np.int64).reshape(-1)
    k = len(rpf)
    ring_off = np.r_[0, np.cumsum(rpf)]
    corner_off = np.r_[0, np.cumsum(L)]

    def name(i: int) -> str:
        if face_id is None:
            return f"face {i}"
        return face_id(i) if callable(face_id) else str(face_id[i])

    def build(a: int, b: int) -> ShapeList:
        r0, r1 = int(ring_off[a]), int(ring_off[b])
        c0, c1 = int(corner_off[r0]), int(corner_off[r1])
        return faces_from_rings(pos[c0:c1], L[r0:r1], rpf[a:b], model=model)

    built: list[ShapeList] = []
    kept: list[NDArray[np.int64]] = []
    stack = [(0, k)] if k else []
    while stack:
        a, b = stack.pop()
        try:
            fs = build(a, b)
        except GeometryError as e:
            if b - a == 1:
                report.skip(name(a), "invalid face", str(e).removeprefix("face 0: "))
                continue
            mid = (a + b) // 2
            stack.extend([(mid, b), (a, mid)])  # the first half first
            continue
        built.append(fs)
        kept.append(np.arange(a, b, dtype=np.int64))
    if not built:
        n = model.count(ShapeType.FACE)
        return ShapeList.of_type_range(model, int(ShapeType.FACE), n, n), np.zeros(0, np.int64)
    return ShapeList.concat(built, model=model), np.concatenate(kept)
