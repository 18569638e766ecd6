"""CityJSON metadata: the reference system (CRS) and the vertex transform."""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad.io import FormatError


# ============================================================================ CRS
def reference_system(crs: str | int | None) -> str | None:
    """The CityJSON ``referenceSystem`` URL of a CRS (``"EPSG:32635"``, ``32635``, a URL).

    Examples
    --------
    >>> reference_system("EPSG:32635")
    'https://www.opengis.net/def/crs/EPSG/0/32635'
    >>> reference_system(None) is None
    True
    """
    if crs is None:
        return None
    if isinstance(crs, int | np.integer):
        return f"https://www.opengis.net/def/crs/EPSG/0/{int(crs)}"
    s = str(crs).strip()
    if s.startswith(("http://", "https://")):
        return s
    code = crs_from_reference_system(s)
    if code is None:
        m = re.fullmatch(r"(?i)epsg:(\d+)", s)
        if not m:
            raise FormatError(
                f"cannot express CRS {crs!r} as a CityJSON referenceSystem (it needs an EPSG "
                "code): import with crs='EPSG:XXXX' (pgcad city --crs EPSG:XXXX)"
            )
        code = f"EPSG:{m.group(1)}"
    return f"https://www.opengis.net/def/crs/EPSG/0/{code.split(':')[1]}"


def crs_from_reference_system(ref: str | None) -> str | None:
    """``"EPSG:XXXX"`` from a CityJSON ``referenceSystem`` (any version), else None.

    Examples
    --------
    >>> crs_from_reference_system("https://www.opengis.net/def/crs/EPSG/0/7415")
    'EPSG:7415'
    >>> crs_from_reference_system("urn:ogc:def:crs:EPSG::28992")
    'EPSG:28992'
    """
    if not ref:
        return None
    m = re.search(r"(?i)epsg(?:/\d+(?:\.\d+)*/|:[^:]*:|:)(\d+)\s*$", str(ref))
    return f"EPSG:{m.group(1)}" if m else None


def triples(v: Any, path: Path, where: str) -> NDArray[np.float64]:
    """A JSON list of ``[x, y, z]`` as a ``(n, 3)`` float64 array (FormatError if not)."""
    try:
        a = np.asarray(v if v is not None else [], dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as e:
        raise FormatError(f"not a list of numbers ({e})", path=path, where=where) from e
    if a.size == 0:
        return np.zeros((0, 3))
    if a.ndim != 2 or a.shape[1] != 3:
        raise FormatError(f"not a list of [x, y, z] (shape {a.shape})", path=path, where=where)
    return a


def document_transform(doc: Mapping[str, Any], path: Path) -> tuple[NDArray[np.float64], ...]:
    """The ``scale`` and ``translate`` of a document (finite; scale not zero)."""
    tr = doc.get("transform") or {}
    if not isinstance(tr, Mapping):
        raise FormatError("not an object", path=path, where="/transform")
    out = []
    for key, default in (("scale", 1.0), ("translate", 0.0)):
        v = triples([tr.get(key, [default] * 3)], path, f"/transform/{key}")[0]
        if not np.isfinite(v).all() or (key == "scale" and (v == 0).any()):
            raise FormatError(f"{key} {v.tolist()} is not usable", path=path,
                              where=f"/transform/{key}")  # fmt: skip
        out.append(v)
    return out[0], out[1]
