"""Stored extracts: a whole extract in one array file, taken from by rows.

A tiled run's pre-pass reads an OSM PBF file once (:func:`~pgcad.io.osm.pbf.read_extract`,
coded) and stores the extract whole with :func:`store_extract`: its arrays as they are
(tags as codes, points in OSM's fixed point) and its distinct tag texts as one UTF-8
buffer with their byte offsets, in an array file (:mod:`pgcad.io.arrayfile`). Each tile
then maps that file and takes its own rows with :func:`take_stored`: it touches the
pages of its rows only, and decodes only the texts its rows use. Storing the extract
costs a write of its arrays; cutting it into one file per tile cost a gather and a
write per tile on the client, and a read per tile on the workers.

Examples
--------
>>> import os, tempfile, pgcad.data
>>> from pgcad.io.arrayfile import map_arrays
>>> from pgcad.io.osm.pbf import read_extract
>>> x = read_extract(pgcad.data.demo_path(), coded=True)
>>> p = os.path.join(tempfile.mkdtemp(), "x.arrays")
>>> store_extract(p, x)
>>> with map_arrays(p) as m:
...     part = take_stored(m, [0, 5])
>>> part["id"].tolist() == x["id"][[0, 5]].tolist()
True
>>> [part["strings"][c] for c in part["key_codes"]] == [
...     x["strings"][c] for c in x["key_codes"][x["tag_offsets"][0]:x["tag_offsets"][1]]]
...     + [x["strings"][c] for c in x["key_codes"][x["tag_offsets"][5]:x["tag_offsets"][6]]]
True
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pgcad._arrays import factorize_strings
from pgcad.errors import FormatError
from pgcad.io.arrayfile import MappedArrays, write_arrays
from pgcad.io.osm.extract import ROW_FIELDS, take_features

__all__ = ["store_extract", "take_stored"]

#: The arrays of a stored extract besides the per-row ones (:data:`ROW_FIELDS`).
_CSR_FIELDS = ("tag_offsets", "key_codes", "value_codes", "point_offsets", "coords_e7",
               "ring_feature", "ring_offsets", "ring_coords_e7")  # fmt: skip
_TEXTS = ("strings_utf8", "strings_offsets")


def _texts(strings: list[str]) -> tuple[NDArray[np.uint8], NDArray[np.int64]]:
    """The UTF-8 bytes of ``strings`` one after the other, and their byte offsets."""
    encoded = [s.encode("utf-8", "surrogatepass") for s in strings]
    offsets = np.zeros(len(encoded) + 1, dtype=np.int64)
    np.cumsum(np.fromiter(map(len, encoded), np.int64, len(encoded)), out=offsets[1:])
    return np.frombuffer(b"".join(encoded), dtype=np.uint8), offsets


def store_extract(path: str | os.PathLike[str], x: Mapping[str, Any], **extra: ArrayLike) -> None:
    """Store the extract ``x`` whole in an array file, with ``extra`` arrays beside it.

    Parameters
    ----------
    path : str or PathLike
    x : dict
        An extract (:mod:`pgcad.io.osm.extract`), coded or not, points in degrees or in
        fixed point (stored in fixed point: the reader's own coordinates, exactly).
    **extra : array_like
        More arrays for the same file (a tiled run's cache stores its tiles' rows).

    Examples
    --------
    >>> import os, tempfile, pgcad.data
    >>> from pgcad.io.arrayfile import map_arrays
    >>> from pgcad.io.osm.pbf import read_extract
    >>> x = read_extract(pgcad.data.demo_path())  # texts and degrees
    >>> p = os.path.join(tempfile.mkdtemp(), "y.arrays")
    >>> store_extract(p, x, rows=np.arange(3))
    >>> with map_arrays(p) as m:
    ...     m["rows"].tolist(), m["coords_e7"].dtype.name, len(m["id"]) == len(x["id"])
    ([0, 1, 2], 'int32', True)
    """
    arrays: dict[str, Any] = {k: np.asarray(x[k], dtype=t) for k, t in ROW_FIELDS.items()}
    for k in ("tag_offsets", "point_offsets", "ring_offsets", "ring_feature"):
        arrays[k] = np.asarray(x[k], dtype=np.int64)
    if "keys" in x:
        codes, strings = factorize_strings(list(x["keys"]) + list(x["values"]))
        nk = len(x["keys"])
        kc, vc = codes[:nk], codes[nk:]
    else:
        kc, vc, strings = x["key_codes"], x["value_codes"], list(x["strings"])
    arrays["key_codes"] = np.asarray(kc, dtype=np.uint32)
    arrays["value_codes"] = np.asarray(vc, dtype=np.uint32)
    for k in ("coords", "ring_coords"):
        if f"{k}_e7" in x:
            arrays[f"{k}_e7"] = np.asarray(x[f"{k}_e7"], dtype=np.int32)
        else:  # degrees from the fixed point (v / 1e7): back to it exactly
            from pgcad.io.osm.extract import MISSING_E7

            deg = np.asarray(x[k], dtype=np.float64)
            e7 = np.full(deg.shape, MISSING_E7, dtype=np.int32)
            ok = np.isfinite(deg)
            e7[ok] = np.rint(deg[ok] * 1e7).astype(np.int32)
            arrays[f"{k}_e7"] = e7
    arrays["strings_utf8"], arrays["strings_offsets"] = _texts(strings)
    clash = sorted(set(extra) & set(arrays))
    if clash:
        raise ValueError(f"store_extract: {clash} are names of the extract's own arrays")
    write_arrays(path, {**arrays, **{k: np.asarray(v) for k, v in extra.items()}})


def take_stored(stored: MappedArrays | Mapping[str, Any], rows: ArrayLike) -> dict[str, Any]:
    """Rows ``rows`` of a stored extract, as a coded extract of their own.

    Parameters
    ----------
    stored : MappedArrays
        An array file of :func:`store_extract`, mapped
        (:func:`~pgcad.io.arrayfile.map_arrays`).
    rows : (k,) int
        Ascending, distinct rows.

    Returns
    -------
    dict
        A coded extract (as :func:`~pgcad.io.osm.pbf.read_extract` with ``coded=True``
        gives): the rows' arrays, copied out of the map, their tags as codes into
        ``strings``, the texts they use (in the stored order), points in fixed point.

    Raises
    ------
    FormatError
        If ``stored`` lacks an array of a stored extract, or a row is not one of its rows.

    Examples
    --------
    >>> take_stored({"id": np.zeros(2)}, [0])
    Traceback (most recent call last):
    ...
    pgcad.errors.FormatError: not a stored OSM extract (no ['assembled', ...])
    """
    missing = sorted({*ROW_FIELDS, *_CSR_FIELDS, *_TEXTS} - set(stored))
    if missing:
        raise FormatError(f"not a stored OSM extract (no {missing})")
    r = np.asarray(rows, dtype=np.int64).reshape(-1)
    n = len(stored["id"])
    if len(r) and (int(r.min()) < 0 or int(r.max()) >= n):
        raise FormatError(f"not a stored OSM extract (rows outside its {n} rows)")
    x: dict[str, Any] = {k: stored[k] for k in (*ROW_FIELDS, *_CSR_FIELDS)}
    x["strings"] = None  # (taken below: only the texts the rows use)
    part = take_features(x, r)
    offsets, blob = stored["strings_offsets"], stored["strings_utf8"]
    kc = np.asarray(part["key_codes"], dtype=np.intp)
    vc = np.asarray(part["value_codes"], dtype=np.intp)
    used = np.zeros(len(offsets) - 1, dtype=bool)
    used[kc] = True
    used[vc] = True
    texts = np.flatnonzero(used)  # in the stored order, as a tile file numbered them
    rank = np.empty(len(used), dtype=np.uint32)  # (set, and read, at the used texts only)
    rank[texts] = np.arange(len(texts), dtype=np.uint32)
    part["key_codes"], part["value_codes"] = rank[kc], rank[vc]
    bounds = zip(offsets[texts].tolist(), offsets[texts + 1].tolist(), strict=True)
    part["strings"] = [blob[a:b].tobytes().decode("utf-8", "surrogatepass") for a, b in bounds]
    return part
