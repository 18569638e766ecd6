"""Split: faces cut into pieces along a scope axis, closed shells cut into floors."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import shapely
from numpy.typing import NDArray

from pgcad.errors import GeometryError
from pgcad.ops.base import Operation
from pgcad.ops.pieces import build_pieces, face_planes, label_pieces
from pgcad.ops.rebuild import rebuild_shells
from pgcad.ops.sizes import Piece, resolve_pattern
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["Split", "split_faces"]


class Split(Operation):
    """Split faces along their scope's x or y axis, or closed shells along world z.

    The value is a split pattern: a list of sizes (floats in metres,
    :class:`~pgcad.Relative`, :class:`~pgcad.Floating`, at most one
    :class:`~pgcad.Repeat`), resolved per shape by :func:`pgcad.ops.sizes.resolve_pattern`
    over the scope size (the pieces always tile the scope: sizes past its end are
    clipped, a gap left by absolute sizes becomes a last piece labelled
    ``SplitRemainder=True``).

    Faces split into faces (``axis="x"`` along the first edge, ``"y"`` up a wall). A face
    of a closed shell also rebuilds that shell once with the face replaced by its pieces
    (see :mod:`pgcad.ops.rebuild`), so ``apply()`` returns the ignored shapes, the operated
    originals, the pieces, then the rebuilt shells. Closed shells split along ``axis="z"``
    into closed slabs (floors) from their lowest point up, with ``Location="Cap"`` faces on
    the cuts (manifold3d; see :func:`pgcad.ops.boolean.split_shells_z`).

    Labels of the pieces (on top of the parent's): ``SplitIndex`` (0 first),
    ``SplitCount``, ``PatternIndex`` (the size's position in its pattern, the inner one in
    a Repeat), ``RepeatIndex`` (only inside a Repeat), ``Axis``.

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import F, Floating, Repeat, ShapeType
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(10, 0), pgcad.Vertex(10, 6),
    ...                pgcad.Vertex(0, 6)], closed=True))
    >>> box = pgcad.FaceExtrusion("E", [f]).set_value(9.0).apply().of_type(ShapeType.SHELL)
    >>> walls = box.unfold(ShapeType.FACE).labeled(Location="Side")
    >>> out = Split("Floors", walls).set_value([4.0, Repeat([Floating(2.5)])]).set_axis("y").apply()
    >>> floors = out.of_type(ShapeType.FACE).labeled(Operation="Floors")
    >>> len(floors), round(float(floors.areas.sum()), 9) == round(float(walls.areas.sum()), 9)
    (12, True)
    >>> house = out.of_type(ShapeType.SHELL).last
    >>> house.is_closed, round(house.volume, 9)
    (True, 540.0)
    """

    acts_on: ClassVar[tuple[ShapeType, ...] | None] = (ShapeType.FACE, ShapeType.SHELL)

    def __init__(self, tag: str, shapes: Any, axis: str = "x") -> None:
        super().__init__(tag, shapes)
        self.set_axis(axis)

    def set_axis(self, axis: str) -> Split:
        """The split axis: ``"x"`` (along a face's first edge), ``"y"`` (up a wall) or
        ``"z"`` (shells, world z).

        Examples
        --------
        >>> import pgcad
        >>> from pgcad import ShapeType
        >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(6, 0), pgcad.Vertex(6, 2),
        ...                           pgcad.Vertex(0, 2)], closed=True))
        >>> along_x = Split("S", [f]).set_value([2.0, 2.0, 2.0]).set_axis("x").apply()
        >>> along_y = Split("S", [f]).set_value([1.0, 1.0]).set_axis("y").apply()
        >>> [out.labeled(Operation="S").areas.tolist() for out in (along_x, along_y)]
        [[4.0, 4.0, 4.0], [6.0, 6.0]]
        """
        if axis not in ("x", "y", "z"):
            raise ValueError(f"Split {self.tag!r}: axis is 'x', 'y' or 'z', not {axis!r}")
        self.axis = axis
        return self

    def _run(self, selected: ShapeList, values: Any) -> ShapeList:
        vals = list(values)
        t = selected.types
        m = selected.model
        parts: list[ShapeList] = []
        fsel = np.flatnonzero(t == int(ShapeType.FACE))
        ssel = np.flatnonzero(t == int(ShapeType.SHELL))
        if len(fsel):
            if self.axis == "z":
                raise GeometryError(
                    f"Split {self.tag!r}: faces split along 'x' or 'y'; 'z' splits shells"
                )
            faces = selected[fsel]
            pieces, offsets, flat = split_faces(
                faces, [vals[i] for i in fsel], self.axis, self.label(), self.inherit_labels
            )
            parts += [pieces, rebuild_shells(m, faces.indices, offsets, flat, self.label())]
        if len(ssel):
            if self.axis != "z":
                raise GeometryError(f"Split {self.tag!r}: shells split along axis 'z' only")
            from pgcad.ops.boolean import split_shells_z

            parts.append(
                split_shells_z(
                    selected[ssel], [vals[i] for i in ssel], self.label(), self.inherit_labels
                )
            )
        return ShapeList.concat(parts, model=m)


def split_faces(
    faces: ShapeList,
    patterns: list[Any],
    axis: str,
    label: dict[str, Any],
    inherit: bool = True,
) -> tuple[ShapeList, NDArray[np.int64], NDArray[np.int64]]:
    """Split ``faces`` by one pattern each along scope ``axis`` (``"x"`` or ``"y"``).

    Returns
    -------
    pieces : ShapeList
        The new faces, face after face, in pattern order.
    offsets : (k + 1,) int64
        CSR offsets of each face's pieces in ``pieces``.
    flat : (p,) int64
        Model indices of ``pieces`` (for :func:`pgcad.ops.rebuild.rebuild_shells`).

    Examples
    --------
    >>> import pgcad.build
    >>> f = pgcad.build.faces_from_rings([[0, 0, 0], [4, 0, 0], [4, 2, 0], [0, 2, 0]], [4], [1])
    >>> p, off, _ = split_faces(f, [[1.0, pgcad.Relative(0.5)]], "x", {"Operation": "S"})
    >>> p.areas.tolist(), off.tolist(), p.label_values("SplitRemainder").tolist()
    ([2.0, 4.0, 2.0], [0, 3], [None, None, True])
    """
    m = faces.model
    fp = face_planes(m, faces.indices)
    ax = 0 if axis == "x" else 1
    # one resolution per distinct (pattern, length): walls of one building share sizes
    resolved: dict[tuple[int, float], tuple[NDArray[np.float64], ...]] = {}
    chunks: list[tuple[NDArray[np.float64], ...]] = []
    sizes = fp.sizes[:, ax].tolist()
    for i, pat in enumerate(patterns):
        length = float(sizes[i])
        if length <= 1e-9:
            raise GeometryError(f"Split: Face#{faces.indices[i]} has zero size along {axis}")
        key = (id(pat), round(length, 9))
        res = resolved.get(key)
        if res is None:
            ps: list[Piece] = resolve_pattern(pat, length)
            k = len(ps)
            res = resolved[key] = (
                np.array([pc.start for pc in ps], dtype=float),
                np.array([pc.stop for pc in ps], dtype=float),
                np.arange(k, dtype=float),
                np.full(k, float(k)),
                np.array([pc.pattern_index for pc in ps], dtype=float),
                np.array([pc.repeat_index for pc in ps], dtype=float),
                np.array([pc.remainder for pc in ps], dtype=float),
            )
        chunks.append(res)
    counts = np.array([len(c[0]) for c in chunks], dtype=np.int64)
    table = [np.concatenate([c[j] for c in chunks]) if chunks else np.zeros(0) for j in range(7)]
    cols = dict(zip(("a", "b", "i", "n", "p", "r", "rem"), table, strict=True))
    cols["f"] = np.repeat(np.arange(len(chunks)), counts)
    f = np.asarray(cols["f"], dtype=np.int64)
    a, b = np.asarray(cols["a"]), np.asarray(cols["b"])
    pad = 1.0 + fp.sizes[f].max(axis=1)
    if ax == 0:
        boxes = shapely.box(a, -pad, b, fp.sizes[f, 1] + pad)
    else:
        boxes = shapely.box(-pad, a, fp.sizes[f, 0] + pad, b)
    # rectangles in their frame (the usual wall pieces, collinear corners allowed): the
    # pieces are the boxes themselves; other faces are cut by shapely
    area = m.f_area.view()[faces.indices]
    rect = np.abs(area - fp.sizes[:, 0] * fp.sizes[:, 1]) <= 1e-9 * np.maximum(area, 1.0)
    rect &= shapely.get_num_interior_rings(fp.polygons) == 0
    rr = rect[f]
    cut = np.empty(len(f), dtype=object)
    if ax == 0:
        cut[rr] = shapely.box(a[rr], 0.0, b[rr], fp.sizes[f[rr], 1])
    else:
        cut[rr] = shapely.box(0.0, a[rr], fp.sizes[f[rr], 0], b[rr])
    cut[~rr] = shapely.intersection(fp.polygons[f[~rr]], boxes[~rr])
    pieces, src = build_pieces(m, cut, fp.frames[f])
    r = np.asarray(cols["r"], dtype=np.int64)[src]
    rem = np.asarray(cols["rem"]).astype(bool)[src]
    label_pieces(
        m,
        pieces,
        faces.indices[f[src]],
        {
            **label,
            "SplitIndex": np.asarray(cols["i"], dtype=np.int64)[src],
            "SplitCount": np.asarray(cols["n"], dtype=np.int64)[src],
            "PatternIndex": np.asarray(cols["p"], dtype=np.int64)[src],
            "RepeatIndex": r,
            "SplitRemainder": rem,
            "Axis": axis,
        },
        inherit,
        present={"RepeatIndex": r >= 0, "SplitRemainder": rem},
    )
    offsets = np.zeros(len(faces) + 1, dtype=np.int64)
    np.cumsum(np.bincount(f[src], minlength=len(faces)), out=offsets[1:])
    return pieces, offsets, pieces.indices
