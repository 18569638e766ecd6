"""Split sizes of the shape grammar: absolute, relative, floating and repeated (CGA's ``{...}*``).

A split pattern is a list of sizes along one scope axis. :func:`resolve_pattern` turns a
pattern and a scope length into the intervals of the pieces.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from pgcad.errors import GeometryError

__all__ = ["Floating", "Piece", "Relative", "Repeat", "resolve_pattern"]


@dataclass(frozen=True)
class Relative:
    """A size given as a share of the scope size (CGA's ``'r``).

    Examples
    --------
    >>> resolve_pattern([Relative(0.25), Relative(0.75)], 8.0)[1].start
    2.0
    """

    share: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.share) and self.share >= 0):
            raise GeometryError(f"Relative({self.share!r}): a share must be finite and >= 0")


@dataclass(frozen=True)
class Floating:
    """A size of about ``size`` metres, stretched so that the pattern fills the scope (``~s``).

    Examples
    --------
    >>> [round(p.stop - p.start, 6) for p in resolve_pattern([1.0, Floating(1.0)], 4.0)]
    [1.0, 3.0]
    """

    size: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.size) and self.size > 0):
            raise GeometryError(f"Floating({self.size!r}): a floating size must be > 0")


@dataclass(frozen=True)
class Repeat:
    """An inner pattern tiled as many times as fits (CGA's ``{...}*``).

    With a floating size anywhere in the pattern the count is the rounded number of
    nominal widths that fit (at least one) and the floating sizes stretch to fill the
    scope; without one it is the number that fits entirely.

    Examples
    --------
    >>> ps = resolve_pattern([Repeat([Floating(3.0)])], 10.0)
    >>> len(ps), round(ps[0].stop, 6), ps[2].repeat_index
    (3, 3.333333, 2)
    """

    pattern: tuple[Any, ...]

    def __init__(self, pattern: Sequence[Any]) -> None:
        items = tuple(pattern)
        if not items:
            raise GeometryError("Repeat([]): the repeated pattern is empty")
        for it in items:
            if isinstance(it, Repeat):
                raise GeometryError("a Repeat cannot hold another Repeat")
            _check_item(it)
        object.__setattr__(self, "pattern", items)


@dataclass(frozen=True)
class Piece:
    """One resolved interval of a split: ``[start, stop)`` along the axis.

    ``pattern_index`` is the item's position in its pattern (the inner one inside a
    Repeat), ``repeat_index`` the repetition (-1 outside a Repeat) and ``remainder``
    tells the piece left over by sizes that do not fill the scope.

    Examples
    --------
    >>> pieces = resolve_pattern([1.0, Repeat([Floating(1.5)])], 4.0)
    >>> [(p.start, p.stop, p.pattern_index, p.repeat_index) for p in pieces]
    [(0.0, 1.0, 0, -1), (1.0, 2.5, 0, 0), (2.5, 4.0, 0, 1)]
    """

    start: float
    stop: float
    pattern_index: int
    repeat_index: int = -1
    remainder: bool = False


def _check_item(it: Any) -> None:
    if isinstance(it, Relative | Floating | Repeat):
        return
    if isinstance(it, bool) or not isinstance(it, int | float):
        raise GeometryError(
            f"a split size is a float, Relative, Floating or Repeat, not {type(it).__name__}"
        )
    if not (math.isfinite(it) and it >= 0):
        raise GeometryError(f"split size {it!r}: sizes must be finite and >= 0")


def _nominal(items: Sequence[Any], length: float) -> tuple[float, float]:
    """(fixed metres, floating metres) of a flat pattern."""
    fixed = floating = 0.0
    for it in items:
        if isinstance(it, Floating):
            floating += it.size
        elif isinstance(it, Relative):
            fixed += it.share * length
        else:
            fixed += float(it)
    return fixed, floating


def resolve_pattern(pattern: Sequence[Any], length: float) -> list[Piece]:
    """The pieces of ``pattern`` over a scope of ``length`` metres.

    Sizes that overrun the scope are clipped (pieces past its end are dropped, CGA's
    rule); sizes that do not fill it leave a last ``remainder`` piece, so the pieces always
    tile ``[0, length]``. Zero-width pieces are dropped.

    Parameters
    ----------
    pattern : sequence
        Floats (metres), :class:`Relative`, :class:`Floating` and at most one
        :class:`Repeat`.
    length : float
        The scope size along the split axis.

    Raises
    ------
    GeometryError
        Bad sizes, several Repeats, or a Repeat of zero nominal width.

    Examples
    --------
    >>> [(p.start, p.stop) for p in resolve_pattern([1.0, 2.0], 4.0)]
    [(0.0, 1.0), (1.0, 3.0), (3.0, 4.0)]
    >>> resolve_pattern([1.0, 2.0], 4.0)[-1].remainder
    True
    """
    if isinstance(pattern, int | float | Relative | Floating | Repeat):
        pattern = [pattern]
    items = list(pattern)
    if not items:
        raise GeometryError("a split pattern needs at least one size")
    for it in items:
        _check_item(it)
    reps = [i for i, it in enumerate(items) if isinstance(it, Repeat)]
    if len(reps) > 1:
        raise GeometryError("a split pattern holds at most one Repeat")
    outer = [it for it in items if not isinstance(it, Repeat)]
    fixed, floating = _nominal(outer, length)
    count = 0
    if reps:
        inner = items[reps[0]].pattern
        r_fixed, r_float = _nominal(inner, length)
        width = r_fixed + r_float
        if width <= 1e-12:
            raise GeometryError("Repeat: the repeated pattern has zero width")
        avail = length - fixed - floating
        if r_float > 0 or floating > 0:
            count = max(1, round(avail / width)) if avail > 0 else 0
        else:
            count = max(math.floor(avail / width + 1e-9), 0)
        fixed += count * r_fixed
        floating += count * r_float
    stretch = (length - fixed) / floating if floating > 0 else 0.0
    stretch = max(stretch, 0.0)

    def size(it: Any) -> float:
        if isinstance(it, Floating):
            return it.size * stretch
        if isinstance(it, Relative):
            return it.share * length
        return float(it)

    seq: list[tuple[float, int, int]] = []
    for i, it in enumerate(items):
        if isinstance(it, Repeat):
            for r in range(count):
                seq.extend((size(x), j, r) for j, x in enumerate(it.pattern))
        else:
            seq.append((size(it), i, -1))
    out: list[Piece] = []
    pos = 0.0
    eps = 1e-9 * max(length, 1.0)
    for w, j, r in seq:
        if pos >= length - eps:
            break
        stop = min(pos + w, length)
        if stop - pos > eps:
            out.append(Piece(pos, stop, j, r))
        pos = stop
    if out and length - out[-1].stop <= eps:
        last = out[-1]
        out[-1] = Piece(last.start, length, last.pattern_index, last.repeat_index)
    elif length > eps:
        out.append(Piece(out[-1].stop if out else 0.0, length, len(items), -1, True))
    return out
