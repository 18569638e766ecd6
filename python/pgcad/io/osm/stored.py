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
>>> t = x["tag_offsets"]
>>> keys = [x["strings"][c] for r in (0, 5) for c in x["key_codes"][t[r] : t[r + 1]]]
>>> [part["strings"][c] for c in part["key_codes"]] == keys
True
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pgcad._arrays import csr_gather, factorize_strings, offsets_from_lengths
from pgcad.errors import FormatError
from pgcad.io.arrayfile import ArrayFileWriter, MappedArrays, array_file
from pgcad.io.osm.extract import MISSING_E7, ROW_FIELDS, rings_of, take_features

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


#: Rows gathered at a time when an extract is stored in another order (bounds the
#: temporaries: a region's points are never copied whole).
_CHUNK = 1 << 18


def _points_e7(x: Mapping[str, Any], key: str) -> NDArray[np.int32]:
    """``(p, 2)`` points ``key`` of ``x`` in OSM's fixed point (degrees converted back:
    ``v / 1e7`` in float64 rounds back to ``v`` exactly)."""
    if f"{key}_e7" in x:
        return np.asarray(x[f"{key}_e7"], dtype=np.int32).reshape(-1, 2)
    deg = np.asarray(x[key], dtype=np.float64).reshape(-1, 2)
    e7 = np.full(deg.shape, MISSING_E7, dtype=np.int32)
    ok = np.isfinite(deg)
    e7[ok] = np.rint(deg[ok] * 1e7).astype(np.int32)
    return e7


def _write_csr(
    w: ArrayFileWriter, name: str, offsets: NDArray[np.int64], values: NDArray[Any],
    rows: NDArray[np.int64], new_offsets: NDArray[np.int64],
) -> None:  # fmt: skip
    """Write the values of CSR rows ``rows`` as array ``name``, a chunk of rows at a time."""
    for a in range(0, len(rows), _CHUNK):
        part = rows[a : a + _CHUNK]
        w.write(name, csr_gather(offsets, values, part)[0], start=int(new_offsets[a]))


def store_extract(
    path: str | os.PathLike[str],
    x: Mapping[str, Any],
    order: ArrayLike | None = None,
    **extra: ArrayLike,
) -> None:
    """Store the extract ``x`` whole in an array file, with ``extra`` arrays beside it.

    Parameters
    ----------
    path : str or PathLike
    x : dict
        An extract (:mod:`pgcad.io.osm.extract`), coded or not, points in degrees or in
        fixed point (stored in fixed point: the reader's own coordinates, exactly).
    order : (n,) int, optional
        The rows in the order to store them (a permutation of ``x``'s rows), so that a
        tile's rows lie together in the file whatever the order of the ids. Gathered a
        chunk of rows at a time: the stored copy is not held in memory. Default: as
        they are, each array written whole, none gathered (a tiled run's pre-pass has
        the reader give the extract already in its tiles' order,
        :func:`~pgcad.io.osm.pbf.read_extract_tiles`); the file is the same as with
        ``order=arange(n)``.
    **extra : array_like
        More arrays for the same file (a tiled run's cache stores its tiles' rows).

    Raises
    ------
    ValueError
        If ``order`` is not a permutation of the rows, or an ``extra`` name is one of
        the extract's own.

    Examples
    --------
    >>> import os, tempfile, pgcad.data
    >>> from pgcad.io.arrayfile import map_arrays
    >>> from pgcad.io.osm.pbf import read_extract
    >>> x = read_extract(pgcad.data.demo_path())  # texts and degrees
    >>> p = os.path.join(tempfile.mkdtemp(), "y.arrays")
    >>> back = np.arange(len(x["id"]))[::-1]
    >>> store_extract(p, x, order=back, rows=np.arange(3))
    >>> with map_arrays(p) as m:
    ...     m["rows"].tolist(), m["coords_e7"].dtype.name, bool(m["id"][0] == x["id"][-1])
    ([0, 1, 2], 'int32', True)
    """
    n = len(x["id"])
    perm = None if order is None else _permutation(order, n)
    clash = sorted(set(extra) & {*ROW_FIELDS, *_CSR_FIELDS, *_TEXTS})
    if clash:
        raise ValueError(f"store_extract: {clash} are names of the extract's own arrays")
    if "keys" in x:
        codes, strings = factorize_strings(list(x["keys"]) + list(x["values"]))
        nk = len(x["keys"])
        kc, vc = codes[:nk], codes[nk:]
    else:
        kc, vc, strings = x["key_codes"], x["value_codes"], list(x["strings"])
    kc, vc = np.asarray(kc, dtype=np.uint32), np.asarray(vc, dtype=np.uint32)
    utf8, text_offsets = _texts(strings)
    toff = np.asarray(x["tag_offsets"], dtype=np.int64)
    poff = np.asarray(x["point_offsets"], dtype=np.int64)
    roff = np.asarray(x["ring_offsets"], dtype=np.int64)
    pts, ring_pts = _points_e7(x, "coords"), _points_e7(x, "ring_coords")
    ring_feature = np.asarray(x["ring_feature"], dtype=np.int64)
    csr: tuple[tuple[NDArray[np.int64], NDArray[Any]], ...] = (
        (toff, kc), (toff, vc), (poff, pts), (roff, ring_pts)
    )  # fmt: skip
    if perm is None and _in_row_order(ring_feature, *csr):
        # stored as they are (a pre-pass's extract, already in its tiles' order): every
        # array written whole, none gathered again
        gathered: NDArray[np.int64] | None = None
        ring_rows = np.arange(len(ring_feature), dtype=np.int64)
        new_toff, new_poff, new_roff = toff, poff, roff
    else:
        gathered = np.arange(n, dtype=np.int64) if perm is None else perm
        ring_rows, per_row = rings_of(ring_feature, gathered)
        new_toff = offsets_from_lengths(np.diff(toff)[gathered])
        new_poff = offsets_from_lengths(np.diff(poff)[gathered])
        new_roff = offsets_from_lengths(np.diff(roff)[ring_rows])
        ring_feature = np.repeat(np.arange(n, dtype=np.int64), per_row)
    extras = {k: np.asarray(v) for k, v in extra.items()}
    specs: dict[str, tuple[Any, Any]] = {k: (t, (n,)) for k, t in ROW_FIELDS.items()}
    specs |= {
        "tag_offsets": (np.int64, (n + 1,)), "key_codes": (np.uint32, (len(kc),)),
        "value_codes": (np.uint32, (len(vc),)), "point_offsets": (np.int64, (n + 1,)),
        "coords_e7": (np.int32, pts.shape), "ring_feature": (np.int64, (len(ring_rows),)),
        "ring_offsets": (np.int64, (len(ring_rows) + 1,)),
        "ring_coords_e7": (np.int32, ring_pts.shape),
        "strings_utf8": (np.uint8, utf8.shape), "strings_offsets": (np.int64, (len(strings) + 1,)),
        **{k: (a.dtype, a.shape) for k, a in extras.items()},
    }  # fmt: skip
    with array_file(path, specs) as w:
        for k, t in ROW_FIELDS.items():
            column: NDArray[Any] = np.asarray(x[k], dtype=t)
            w.write(k, column if gathered is None else column[gathered])
        w.write("tag_offsets", new_toff)
        w.write("point_offsets", new_poff)
        w.write("ring_offsets", new_roff)
        w.write("ring_feature", ring_feature)
        names = ("key_codes", "value_codes", "coords_e7", "ring_coords_e7")
        new_offsets: tuple[NDArray[np.int64], ...] = (new_toff, new_toff, new_poff, new_roff)
        for name, (offsets, values), new in zip(names, csr, new_offsets, strict=True):
            if gathered is None:
                w.write(name, values)
            else:
                rows = ring_rows if name == "ring_coords_e7" else gathered
                _write_csr(w, name, offsets, values, rows, new)
        w.write("strings_utf8", utf8)
        w.write("strings_offsets", text_offsets)
        for k, a in extras.items():
            w.write(k, a)


def _permutation(order: ArrayLike, n: int) -> NDArray[np.int64]:
    """``order`` as int64, checked to be a permutation of ``n`` rows."""
    perm = np.asarray(order, np.int64)
    seen = np.zeros(n, dtype=bool)
    if perm.shape != (n,) or (n and (perm.min() < 0 or perm.max() >= n)):
        raise ValueError(f"store_extract: order is not a permutation of the {n} rows")
    seen[perm] = True
    if not seen.all():
        raise ValueError(f"store_extract: order is not a permutation of the {n} rows")
    return perm


def _in_row_order(ring_feature: NDArray[np.int64], *csr: tuple[NDArray[np.int64], Any]) -> bool:
    """Whether an extract's arrays are already what storing it in its own order writes:
    each CSR array's offsets from 0 to its end, the rings by feature."""
    return all(len(o) and o[0] == 0 and o[-1] == len(v) for o, v in csr) and not (
        len(ring_feature) > 1 and (np.diff(ring_feature) < 0).any()
    )


def take_stored(stored: MappedArrays | Mapping[str, Any], rows: ArrayLike) -> dict[str, Any]:
    """Rows ``rows`` of a stored extract, as a coded extract of their own.

    Parameters
    ----------
    stored : MappedArrays
        An array file of :func:`store_extract`, mapped
        (:func:`~pgcad.io.arrayfile.map_arrays`).
    rows : (k,) int
        Distinct rows, in the order wanted (a tiled run's cache lists each tile's rows
        in the file's order, wherever they are stored).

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
    part = take_features(x, r, ordered=True)  # (stored row by row: not scanned per tile)
    offsets, blob = stored["strings_offsets"], stored["strings_utf8"]
    kc = np.asarray(part["key_codes"], dtype=np.intp)
    vc = np.asarray(part["value_codes"], dtype=np.intp)
    used = np.zeros(len(offsets) - 1, dtype=bool)
    used[kc] = True
    used[vc] = True
    texts = np.flatnonzero(used)  # in the stored order (the codes a cut tile file gave)
    rank = np.empty(len(used), dtype=np.uint32)  # (set, and read, at the used texts only)
    rank[texts] = np.arange(len(texts), dtype=np.uint32)
    part["key_codes"], part["value_codes"] = rank[kc], rank[vc]
    bounds = zip(offsets[texts].tolist(), offsets[texts + 1].tolist(), strict=True)
    part["strings"] = [blob[a:b].tobytes().decode("utf-8", "surrogatepass") for a, b in bounds]
    return part
