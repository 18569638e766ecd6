"""Helpers shared by the CityJSON writer and reader: shape-type codes, JSON encoding
(orjson), rounding, row ids and closed-shell checks.
"""

from __future__ import annotations

import functools
import gc
import importlib
import json
import math
from collections.abc import Callable
from typing import Any, ParamSpec, TypeVar

import numpy as np
from numpy.typing import NDArray

from pgcad._arrays import csr_gather
from pgcad.geometry import face_corners, ring_next, shells_closed
from pgcad.model import Model
from pgcad.shapetype import ShapeType

_orjson: Any = importlib.import_module("orjson")  # a dependency: fast, one nesting limit


#: The shape-type codes as plain ints (the model's arrays are indexed by them).
VERTEX, EDGE, WIRE, FACE, SHELL, SOLID, COMPOUND = (int(t) for t in ShapeType)


_P = ParamSpec("_P")
_R = TypeVar("_R")


def gc_paused(fn: Callable[_P, _R]) -> Callable[_P, _R]:
    """``fn`` run with Python's cyclic garbage collector paused (restored after).

    The writer builds a few small dicts and lists per object, none of them cyclic; with
    10^5 objects alive the collector would otherwise rescan them again and again (a
    quarter of the writer's time at 10^5 objects). Reference counting still frees
    everything as usual.

    Examples
    --------
    >>> @gc_paused
    ... def f() -> bool:
    ...     return gc.isenabled()
    >>> f(), gc.isenabled()
    (False, True)
    """

    @functools.wraps(fn)
    def run(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        was = gc.isenabled()
        gc.disable()
        try:
            return fn(*args, **kwargs)
        finally:
            if was:
                gc.enable()

    return run


def json_safe(v: Any) -> Any:
    """A JSON scalar, or None when the value cannot be written."""
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bool | str | int):
        return v
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    return None


def column_min(a: NDArray[Any]) -> NDArray[Any]:
    """``a.min(axis=0)`` of an ``(n, w)`` array, column by column (a reduction along a
    strided column is a few times faster than along the short axis).

    Examples
    --------
    >>> column_min(np.array([[3, 1], [2, 5]])).tolist()
    [2, 1]
    """
    return np.array([a[:, j].min() for j in range(a.shape[1])], dtype=a.dtype)


def column_max(a: NDArray[Any]) -> NDArray[Any]:
    """``a.max(axis=0)`` column by column (see :func:`column_min`).

    Examples
    --------
    >>> column_max(np.array([[3, 1], [2, 5]])).tolist()
    [3, 5]
    """
    return np.array([a[:, j].max() for j in range(a.shape[1])], dtype=a.dtype)


def row_ids(q: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Unique rows of an ``(n, w)`` int array: the first row of each (sorted) and the
    inverse, through one packed int64 key when the ranges allow (much faster than
    ``np.unique(axis=0)``)."""
    if not len(q):
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    lo = column_min(q)
    span = column_max(q) - lo + 1
    if float(np.prod(span.astype(np.float64))) < 2.0**62:
        d = q - lo
        key = d[:, 0].copy()
        for j in range(1, q.shape[1]):
            key = key * span[j] + d[:, j]
        _, first, inv = np.unique(key, return_index=True, return_inverse=True)
        return first.astype(np.int64), inv.reshape(-1).astype(np.int64)
    # A stable lexicographic sort (the same ids as np.unique(axis=0), a few times faster);
    # leading columns packed into one key while they fit.
    d = q - lo
    keys = [d[:, 0].copy()]
    width = float(span[0])
    for j in range(1, q.shape[1]):
        if width * float(span[j]) < 2.0**62:
            keys[-1] = keys[-1] * span[j] + d[:, j]
            width *= float(span[j])
        else:
            keys.append(d[:, j].copy())
            width = float(span[j])
    order = np.lexsort(keys[::-1])
    s = np.stack([k[order] for k in keys], axis=1)
    new = np.r_[True, np.any(s[1:] != s[:-1], axis=1)]
    inv = np.empty(len(q), dtype=np.int64)
    inv[order] = np.cumsum(new) - 1
    return order[new].astype(np.int64), inv


#: The faces of some shells (:func:`pgcad._arrays.csr_gather` over the shell faces:
#: faces, owner) and what :func:`pgcad.geometry.face_corners` gives for those faces.
ShellCorners = tuple[
    NDArray[np.int64],
    NDArray[np.int64],
    tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]],
]


def shell_corners(m: Model, shells: NDArray[np.int64]) -> ShellCorners:
    """The faces of ``shells`` (shell after shell), their shell and their corners.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     sq = [pgcad.Vertex(0, 0), pgcad.Vertex(1, 0), pgcad.Vertex(1, 1), pgcad.Vertex(0, 1)]
    ...     out = pgcad.FaceExtrusion("E", [pgcad.Face(pgcad.Wire(sq, closed=True))])
    ...     shell = out.set_value(1.0).apply().of_type(pgcad.ShapeType.SHELL).first
    >>> faces, owner, (verts, ring_len, _rf, _rn) = shell_corners(m, np.array([shell.index]))
    >>> len(faces), owner.tolist(), int(ring_len.sum())
    (6, [0, 0, 0, 0, 0, 0], 24)
    """
    faces, owner = csr_gather(m.s_foff.view(), m.s_f.view(), shells)
    return faces, owner, face_corners(m, faces)


def closed_shells(
    m: Model, shells: NDArray[np.int64], corners: ShellCorners | None = None
) -> NDArray[np.bool_]:
    """:func:`pgcad.geometry.shells_closed` with packed integer keys (same tolerance):
    the model's known answers (``s_closed``: closed by construction or tested before,
    with orientation), every edge used twice for the others.

    ``corners``: :func:`shell_corners` of ``shells`` when already known."""
    flags = m.s_closed.view()[shells]
    todo = np.flatnonzero(flags == 0)
    if len(todo) < len(shells):
        out = flags == 1
        if len(todo):
            out[todo] = _edges_used_twice(m, shells[todo])
        return out
    return _edges_used_twice(m, shells, corners)


def _edges_used_twice(
    m: Model, shells: NDArray[np.int64], corners: ShellCorners | None = None
) -> NDArray[np.bool_]:
    """Whether every edge of each shell (vertices quantized at ``1e-9`` of the largest
    coordinate) is used exactly twice."""
    faces, owner, (verts, ring_len, ring_face, _) = (
        shell_corners(m, shells) if corners is None else corners
    )
    if not len(faces):
        return np.zeros(len(shells), dtype=bool)
    # Quantize each vertex used once (not each corner): a mark array over vertex ids.
    mark = np.zeros(m.count(VERTEX), dtype=bool)
    mark[verts] = True
    used = np.flatnonzero(mark)
    slot = np.cumsum(mark) - 1
    p = m.pos.view()[used]
    scale = max(float(np.abs(p).max()), 1.0)
    vids = _row_inverse(np.round(p / (scale * 1e-9)).astype(np.int64))
    ids = vids[slot[verts]]
    n = int(ids.max()) + 1
    if float(len(shells)) * n * n >= 2.0**62:
        return shells_closed(m, shells)
    nxt = ids[ring_next(ring_len)]
    # the shell of every corner: gathered per ring, then repeated
    cs = np.repeat(owner[ring_face], ring_len)
    key = (cs * n + np.minimum(ids, nxt)) * n + np.maximum(ids, nxt)
    key = np.sort(key[ids != nxt])
    # every edge of a closed shell is used exactly twice
    start = np.flatnonzero(np.r_[True, key[1:] != key[:-1]]) if len(key) else np.zeros(0, int)
    counts = np.diff(np.r_[start, len(key)])
    bad = np.zeros(len(shells), dtype=bool)
    bad[key[start[counts != 2]] // (n * n)] = True
    return ~bad


def _row_inverse(q: NDArray[np.int64]) -> NDArray[np.int64]:
    """The inverse of :func:`row_ids` alone (the same ids; an unstable sort is enough)."""
    lo = column_min(q)
    span = column_max(q) - lo + 1
    if float(np.prod(span.astype(np.float64))) >= 2.0**62:
        return row_ids(q)[1]
    d = q - lo
    key = d[:, 0].copy()
    for j in range(1, q.shape[1]):
        key = key * span[j] + d[:, j]
    order = np.argsort(key)
    sk = key[order]
    inv = np.empty(len(q), dtype=np.int64)
    inv[order] = np.cumsum(np.r_[True, sk[1:] != sk[:-1]]) - 1
    return inv


def dumps(doc: Any, indent: int | None) -> bytes:
    """JSON bytes (orjson unless an indent is asked for; ``orjson.Fragment`` texts
    are re-read for an indented document)."""
    if not indent:
        return bytes(_orjson.dumps(doc))
    doc = _orjson.loads(_orjson.dumps(doc))
    text = json.dumps(doc, indent=indent, separators=None if indent else (",", ":"))
    return text.encode("utf-8")


def rounded(x: float) -> float:
    return float(round(float(x), 6))


def loads(data: bytes | str) -> Any:
    """JSON decoding with orjson (a few times faster than the standard library on large files;
    nesting beyond 1024 levels is refused the same way everywhere)."""
    return _orjson.loads(data)
