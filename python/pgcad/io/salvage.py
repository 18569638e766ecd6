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

__all__ = ["build_salvaged", "face_masks", "faces_from_rings_salvaged"]


def faces_from_rings_salvaged(
    positions: ArrayLike,
    ring_lengths: ArrayLike,
    rings_per_face: ArrayLike,
    *,
    model: Model,
    report: ImportReport,
    face_id: Callable[[int], str] | Sequence[str] | None = None,
    precision: ArrayLike | None = None,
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
    precision : (k,) float64, optional
        How far each face's corners may be off their true position (the rounding of the
        file; see :func:`pgcad.build.faces_from_rings`). Default: exact input.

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
    prec = None if precision is None else np.asarray(precision, np.float64).reshape(-1)

    def build(a: int, b: int) -> ShapeList:
        r0, r1 = int(ring_off[a]), int(ring_off[b])
        c0, c1 = int(corner_off[r0]), int(corner_off[r1])
        pr = None if prec is None else prec[a:b]
        return faces_from_rings(pos[c0:c1], L[r0:r1], rpf[a:b], model=model, precision=pr)

    return build_salvaged(build, k, model=model, report=report, item_id=face_id)


def build_salvaged(
    build: Callable[[int, int], ShapeList],
    n: int,
    *,
    model: Model,
    report: ImportReport,
    item_id: Callable[[int], str] | Sequence[str] | None = None,
    reason: str = "invalid face",
) -> tuple[ShapeList, NDArray[np.int64]]:
    """``build(0, n)``, or when it raises GeometryError, the halves until each refused
    item is alone (reported as skipped with ``reason``).

    Parameters
    ----------
    build : callable
        ``build(a, b)`` builds items ``a..b-1`` (as one ShapeList of ``b - a`` shapes),
        raising :class:`~pgcad.errors.GeometryError` without changing the model.
    n : int
        Number of items.
    model : Model
    report : ImportReport
    item_id : callable or sequence of str, optional
        Report id of item ``i`` (default ``"face <i>"``).
    reason : str
        Report reason.

    Returns
    -------
    shapes : ShapeList
        What was built, in item order.
    kept : (m,) int64
        The item number of each built shape.

    Examples
    --------
    >>> import numpy as np, pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> polys = [shapely.box(0, 0, 1, 1), shapely.Polygon(), shapely.box(2, 0, 3, 1)]
    >>> m = pgcad.Model()
    >>> fs, kept = build_salvaged(lambda a, b: faces_from_polygons(polys[a:b], model=m),
    ...                           len(polys), model=m, report=ImportReport())
    >>> len(fs), kept.tolist()
    (2, [0, 2])
    """

    def name(i: int) -> str:
        if item_id is None:
            return f"face {i}"
        return item_id(i) if callable(item_id) else str(item_id[i])

    built: list[ShapeList] = []
    kept: list[NDArray[np.int64]] = []
    stack = [(0, n)] if n else []
    while stack:
        a, b = stack.pop()
        try:
            fs = build(a, b)
        except GeometryError as e:
            if b - a == 1:
                report.skip(name(a), reason, str(e).removeprefix("face 0: "))
                continue
            mid = (a + b) // 2
            stack.extend([(mid, b), (a, mid)])  # the first half first
            continue
        built.append(fs)
        kept.append(np.arange(a, b, dtype=np.int64))
    if not built:
        k = model.count(ShapeType.FACE)
        return ShapeList.of_type_range(model, int(ShapeType.FACE), k, k), np.zeros(0, np.int64)
    return ShapeList.concat(built, model=model), np.concatenate(kept)


def face_masks(
    kept: ArrayLike, ring_lengths: ArrayLike, rings_per_face: ArrayLike
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Corner and ring masks of the faces ``kept`` (to subset per-corner/per-ring arrays).

    Parameters
    ----------
    kept : (n,) int
        Face numbers kept (e.g. from :func:`faces_from_rings_salvaged`).
    ring_lengths : (r,) int
    rings_per_face : (k,) int

    Returns
    -------
    corners : (c,) bool
    rings : (r,) bool

    Examples
    --------
    >>> c, r = face_masks([1], [3, 4, 3], [2, 1])
    >>> c.astype(int).tolist(), r.tolist()
    ([0, 0, 0, 0, 0, 0, 0, 1, 1, 1], [False, False, True])
    """
    L = np.asarray(ring_lengths, dtype=np.int64).reshape(-1)
    rpf = np.asarray(rings_per_face, dtype=np.int64).reshape(-1)
    keep_f = np.zeros(len(rpf), dtype=bool)
    keep_f[np.asarray(kept, dtype=np.int64)] = True
    rings = np.repeat(keep_f, rpf)
    return np.repeat(rings, L), rings
