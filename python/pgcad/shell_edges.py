"""The edges of a few faces matched by end positions, in pure Python.

The per-shape twins of :func:`pgcad.geometry.face_components` and
:func:`pgcad.geometry.shells_closed`: ``Shell(faces)`` checks a handful of faces, where
the numpy versions spend their time on calls over tiny arrays. Both paths quantize
positions the same way (to ``rel_tol`` of the largest coordinate magnitude, at least 1,
rounding half to even) and so give the same verdicts; the geometry functions call these
below :data:`SMALL_FACES` faces.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from pgcad.model import Model

__all__ = ["SMALL_FACES", "components_small", "directed_edges_small", "shell_closed_small"]

#: Sets of at most this many faces take the pure-Python path.
SMALL_FACES = 32


def directed_edges_small(
    model: Model, faces: list[int], rel_tol: float = 1e-9
) -> list[tuple[int, int, int]]:
    """The ring edges of ``faces`` as ``(face position, a, b)``, running from point id
    ``a`` to ``b``, where ids are equal for positions equal after quantization; edges of
    zero length are left out.

    Examples
    --------
    >>> import pgcad
    >>> f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(1, 0),
    ...                            pgcad.Vertex(0, 1)], closed=True))
    >>> directed_edges_small(f.model, [f.index])
    [(0, 0, 1), (0, 1, 2), (0, 2, 0)]
    """
    f_woff, f_w, w_voff, w_v, pos = model.f_woff, model.f_w, model.w_voff, model.w_v, model.pos
    rings: list[tuple[int, list[int]]] = []
    for k, f in enumerate(faces):
        for w in f_w.items(f_woff.item(f), f_woff.item(f + 1)):
            rings.append((k, w_v.items(w_voff.item(w), w_voff.item(w + 1))))
    points = {v: pos.item(v) for _, ring in rings for v in ring}
    scale = 1.0
    for p in points.values():
        scale = max(scale, abs(p[0]), abs(p[1]), abs(p[2]))
    d = scale * rel_tol
    ids: dict[tuple[int, int, int], int] = {}
    vid = {
        v: ids.setdefault((round(p[0] / d), round(p[1] / d), round(p[2] / d)), len(ids))
        for v, p in points.items()
    }
    out = []
    for k, ring in rings:
        q = [vid[v] for v in ring]
        for a, b in zip(q, q[1:] + q[:1], strict=True):
            if a != b:
                out.append((k, a, b))
    return out


def components_small(model: Model, faces: list[int]) -> list[int]:
    """Edge-connected components of ``faces``: a component id per face, numbered from 0
    in order of first appearance (as :func:`pgcad.geometry.face_components`).

    Examples
    --------
    >>> import pgcad.build, numpy as np
    >>> tri = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    >>> fs = pgcad.build.faces_from_rings(
    ...     np.array(tri + [[1, 0, 0], [1, 1, 0], [0, 1, 0]] + [[5, 5, 0], [6, 5, 0], [5, 6, 0]]),
    ...     [3, 3, 3], [1, 1, 1])
    >>> components_small(fs.model, fs.indices.tolist())
    [0, 0, 1]
    """
    parent = list(range(len(faces)))

    def root(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    first_face: dict[tuple[int, int], int] = {}
    for k, a, b in directed_edges_small(model, faces):
        other = first_face.setdefault((a, b) if a < b else (b, a), k)
        if other != k:
            ra, rb = root(other), root(k)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    number: dict[int, int] = {}
    return [number.setdefault(root(k), len(number)) for k in range(len(faces))]


def shell_closed_small(model: Model, faces: list[int]) -> bool:
    """Whether ``faces`` form a closed, consistently oriented shell: every edge used
    exactly twice, once in each direction (as :func:`pgcad.geometry.shells_closed`).

    Examples
    --------
    >>> import pgcad
    >>> from pgcad import Face, FaceExtrusion, ShapeType, Vertex, Wire
    >>> f = Face(Wire([Vertex(0, 0), Vertex(1, 0), Vertex(0, 1)], closed=True))
    >>> box = FaceExtrusion("E", [f]).set_value(1.0).apply().of_type(ShapeType.SHELL).first
    >>> faces = box.faces.indices.tolist()
    >>> shell_closed_small(f.model, faces), shell_closed_small(f.model, faces[:-1])
    (True, False)
    """
    uses: dict[tuple[int, int], list[int]] = {}
    for _k, a, b in directed_edges_small(model, faces):
        u = uses.setdefault((a, b) if a < b else (b, a), [0, 0])
        u[0] += 1
        u[1] += 1 if a < b else -1
    return bool(faces) and all(n == 2 and turn == 0 for n, turn in uses.values())
