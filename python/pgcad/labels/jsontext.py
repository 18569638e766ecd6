"""JSON text of label values: the tokens exporters write.

Kept beside the labels because :class:`~pgcad.labels.LabelEntries` caches the token of every
stored value once per batch (copies share them), which exporters then join without
re-encoding; nothing here knows a file format.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["float_tokens", "json_strings", "json_tokens"]

_encode_basestring = json.encoder.encode_basestring  # type: ignore[attr-defined]
_NEEDS_ESCAPE = re.compile(r'["\\\x00-\x1f\x7f\u2028\u2029]')


def json_strings(values: list[str]) -> list[str]:
    """JSON string literals of many strings (fast path when nothing needs escaping).

    Examples
    --------
    >>> json_strings(["a", 'say "hi"'])
    ['"a"', '"say \\\\"hi\\\\""']
    """
    if not _NEEDS_ESCAPE.search("".join(values)):
        return ['"' + v + '"' for v in values]
    # what json.dumps(v, ensure_ascii=False) writes for a str, without its per-call setup
    return list(map(_encode_basestring, values))


def json_tokens(values: list[Any]) -> list[str | None]:
    """JSON tokens of label values (None stays None; non-finite floats become null).

    Examples
    --------
    >>> json_tokens(["a", 2, 0.5, True, float("nan"), None])
    ['"a"', '2', '0.5', 'true', 'null', None]
    """
    kinds = set(map(type, values))
    if kinds == {str}:
        return json_strings(values)  # type: ignore[return-value]
    out: list[str | None] = [None] * len(values)
    strs = [i for i, v in enumerate(values) if isinstance(v, str)]
    if strs:
        for i, t in zip(strs, json_strings([values[i] for i in strs]), strict=True):
            out[i] = t
    for i, v in enumerate(values):
        if out[i] is not None or v is None:
            continue
        if isinstance(v, bool):
            out[i] = "true" if v else "false"
        elif isinstance(v, float):
            out[i] = repr(v) if math.isfinite(v) else "null"
        else:
            out[i] = str(v)
    return out


def float_tokens(data: NDArray[np.floating]) -> list[str]:
    """JSON tokens of floats (shortest repr, non-finite as null), one C-level dump.

    Many repeated values (a label column of heights) are written once each: the
    distinct bit patterns (so ``-0.0`` stays apart from ``0.0``) are dumped and their
    tokens gathered.

    Examples
    --------
    >>> float_tokens(np.array([0.5, np.nan, 2.0]))
    ['0.5', 'null', '2.0']
    >>> float_tokens(np.array([3.0, -0.0, 0.0] * 30))[:3]
    ['3.0', '-0.0', '0.0']
    """
    if len(data) > 64:
        bits = np.ascontiguousarray(data, dtype=np.float64).view(np.int64)
        distinct, inv = np.unique(bits, return_inverse=True)
        if 2 * len(distinct) < len(bits):
            toks = np.empty(len(distinct), dtype=object)
            toks[:] = _dump_floats(distinct.view(np.float64))
            return toks[inv.reshape(-1)].tolist()  # type: ignore[no-any-return]
    return _dump_floats(data)


def _dump_floats(data: NDArray[np.floating]) -> list[str]:
    """:func:`float_tokens` of every value (one ``json.dumps`` of them all)."""
    if not len(data):
        return []
    txt = json.dumps(data.tolist(), allow_nan=True)[1:-1]
    return ["null" if t in ("NaN", "Infinity", "-Infinity") else t for t in txt.split(", ")]
