"""Extracts: the flat feature arrays the Rust PBF reader returns, cut and stored.

An *extract* is the dict :func:`pgcad.io.osm.pbf.read_extract` returns (one row per way
or area relation with a scanned key: ``kind``, ``id``, tags as CSR ``tag_offsets`` into
``keys``/``values`` (or, *coded*, into ``key_codes``/``value_codes``: indices into the
distinct texts ``strings``, see :func:`decode_tags`), located points as CSR
``point_offsets`` into ``coords`` (degrees; or as the reader gives them, ``coords_e7`` in
OSM's fixed point, see :func:`decode_coords`), the rings of assembled relations as
``ring_feature``/``ring_offsets``/``ring_coords``).
:func:`~pgcad.io.osm.pbf.scan_extract` turns one into an
:class:`~pgcad.io.osm.scan.OsmScan`, so a stored extract reads exactly as the file does.

:func:`feature_bounds` gives each row's lon/lat box (the box the reader's ``bbox`` test
uses), :func:`take_features` a subset of rows (file order kept), and
:func:`save_extract`/:func:`load_extract` store one in a ``.npz`` file (no pickle).
"""

from __future__ import annotations

import os
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pgcad._arrays import csr_gather, factorize_strings
from pgcad.errors import FormatError

__all__ = ["MISSING_E7", "ROW_FIELDS", "decode_coords", "decode_tags", "degrees",
           "empty_extract", "feature_bounds", "load_extract", "rings_of", "save_extract",
           "take_features"]  # fmt: skip

#: The per-row arrays of an extract, with their dtypes.
ROW_FIELDS: dict[str, type] = {
    "kind": np.uint8, "id": np.int64, "closed": np.bool_, "n_nodes": np.uint32,
    "missing": np.uint32, "cut": np.uint32, "assembled": np.bool_,
}  # fmt: skip


def empty_extract() -> dict[str, Any]:
    """An extract with no rows.

    Examples
    --------
    >>> x = empty_extract()
    >>> len(x["id"]), x["tag_offsets"].tolist(), x["keys"]
    (0, [0], [])
    """
    x: dict[str, Any] = {k: np.zeros(0, dtype=t) for k, t in ROW_FIELDS.items()}
    for k in ("tag_offsets", "point_offsets", "ring_offsets"):
        x[k] = np.zeros(1, dtype=np.int64)
    x["keys"], x["values"] = [], []
    x["coords"] = np.zeros(0, dtype=np.float64)
    x["ring_feature"] = np.zeros(0, dtype=np.int64)
    x["ring_coords"] = np.zeros(0, dtype=np.float64)
    return x


def decode_tags(x: dict[str, Any]) -> dict[str, Any]:
    """``x`` with its tags as the lists ``keys``/``values`` (an extract that has them is
    returned as it is; a coded one gets them from ``key_codes``/``value_codes`` into
    ``strings``, a list or an object array, whose entries the lists share rather than
    copy).

    Examples
    --------
    >>> x = dict(empty_extract(), tag_offsets=np.array([0, 2]), strings=["building", "yes"],
    ...          key_codes=np.array([0, 0], np.uint32), value_codes=np.array([1, 0], np.uint32))
    >>> del x["keys"], x["values"]
    >>> y = decode_tags(x)
    >>> y["keys"], y["values"], "key_codes" in y
    (['building', 'building'], ['yes', 'building'], False)
    """
    if "keys" in x:
        return x
    y = {k: v for k, v in x.items() if k not in ("key_codes", "value_codes", "strings")}
    table = x["strings"]
    if not isinstance(table, np.ndarray):  # (a caller cutting many extracts passes one)
        table = np.empty(len(x["strings"]), dtype=object)
        table[:] = x["strings"]
    y["keys"] = table[np.asarray(x["key_codes"], dtype=np.intp)].tolist()
    y["values"] = table[np.asarray(x["value_codes"], dtype=np.intp)].tolist()
    return y


#: The fixed-point coordinate of a node missing from the file (``coords_e7``).
MISSING_E7 = np.iinfo(np.int32).min


def degrees(e7: NDArray[np.int32]) -> NDArray[np.float64]:
    """OSM fixed-point coordinates (1e-7 degrees) in degrees, exactly as libosmium
    computes them (``v / 1e7``); NaN for :data:`MISSING_E7`.

    Examples
    --------
    >>> degrees(np.array([249384512, MISSING_E7], np.int32)).tolist()
    [24.9384512, nan]
    """
    out = np.asarray(e7, dtype=np.float64) / 1e7
    out[np.asarray(e7) == MISSING_E7] = np.nan
    return out


def decode_coords(x: dict[str, Any]) -> dict[str, Any]:
    """``x`` with its points in degrees, ``coords``/``ring_coords`` float64 (an extract that
    has them is returned as it is; one with the reader's fixed-point ``coords_e7``/
    ``ring_coords_e7`` gets them through :func:`degrees`).

    Examples
    --------
    >>> x = dict(empty_extract(), coords_e7=np.array([10, MISSING_E7], np.int32))
    >>> del x["coords"]
    >>> decode_coords(x)["coords"].tolist()
    [1e-06, nan]
    """
    if "coords_e7" not in x and "ring_coords_e7" not in x:
        return x
    y = dict(x)
    for k in ("coords", "ring_coords"):
        if f"{k}_e7" in y:
            y[k] = degrees(y.pop(f"{k}_e7"))
    return y


def _points(x: dict[str, Any], key: str) -> NDArray[Any]:
    """``(p, 2)`` points ``key`` (``"coords"`` or ``"ring_coords"``) of ``x`` as stored:
    int32 fixed point (``KEY_e7``) or float64 degrees."""
    if f"{key}_e7" in x:
        return np.asarray(x[f"{key}_e7"], dtype=np.int32).reshape(-1, 2)
    return np.asarray(x[key], dtype=np.float64).reshape(-1, 2)


def _segment_bounds(pts: NDArray[Any], offsets: NDArray[np.int64]) -> NDArray[np.float64]:
    """``(n, 4)`` box of the located points of each CSR segment (NaN when it has none);
    ``pts`` ``(p, 2)`` in degrees (NaN: missing) or fixed point (``MISSING_E7``)."""
    n = len(offsets) - 1
    out = np.full((n, 4), np.nan)
    size = np.diff(offsets)
    has = np.flatnonzero(size > 0)
    if len(has) == 0:
        return out
    starts = offsets[:-1][has]
    if pts.dtype == np.int32:  # the fixed point's order is the degrees' order
        top = np.iinfo(np.int32).max
        for j in (0, 1):
            v = pts[:, j]
            lo = np.minimum.reduceat(v, starts)
            if (lo == MISSING_E7).any():  # (missing nodes: the least of the others)
                lo = np.minimum.reduceat(np.where(v == MISSING_E7, top, v), starts)
            hi = np.maximum.reduceat(v, starts)  # MISSING_E7 is the least value
            none = hi == MISSING_E7
            out[has, j] = np.where(none, np.nan, lo / 1e7)
            out[has, j + 2] = np.where(none, np.nan, hi / 1e7)
        return out
    with np.errstate(invalid="ignore"):
        out[has, 0] = np.fmin.reduceat(pts[:, 0], starts)
        out[has, 1] = np.fmin.reduceat(pts[:, 1], starts)
        out[has, 2] = np.fmax.reduceat(pts[:, 0], starts)
        out[has, 3] = np.fmax.reduceat(pts[:, 1], starts)
    return out


def feature_bounds(x: dict[str, Any]) -> NDArray[np.float64]:
    """``(n, 4)`` lon/lat box ``(min_lon, min_lat, max_lon, max_lat)`` of each row.

    Ways: their located nodes (the box the Rust reader's ``bbox`` test uses). Relations:
    their assembled rings. NaN for rows with no location (ways whose nodes are all
    missing, relations not assembled).

    Examples
    --------
    >>> import pgcad.data
    >>> from pgcad.io.osm.pbf import read_extract
    >>> x = read_extract(pgcad.data.demo_path())
    >>> b = feature_bounds(x)
    >>> located = ~np.isnan(b[:, 0])
    >>> b.shape == (len(x["id"]), 4), bool((b[located, 0] <= b[located, 2]).all())
    (True, True)
    >>> int((~located).sum())  # ways whose nodes are all outside the extract
    12
    """
    out = _segment_bounds(_points(x, "coords"), np.asarray(x["point_offsets"], dtype=np.int64))
    rf = np.asarray(x["ring_feature"], dtype=np.int64)
    if len(rf):
        rb = _segment_bounds(
            _points(x, "ring_coords"), np.asarray(x["ring_offsets"], dtype=np.int64)
        )
        if (np.diff(rf) >= 0).all():  # the reader's order: each row's rings together
            first = np.flatnonzero(np.r_[True, rf[1:] != rf[:-1]])
            rows = rf[first]
            for j, f in ((0, np.fmin), (1, np.fmin), (2, np.fmax), (3, np.fmax)):
                out[rows, j] = f(out[rows, j], f.reduceat(rb[:, j], first))
            return out
        for j, f in ((0, np.fmin), (1, np.fmin), (2, np.fmax), (3, np.fmax)):
            col = out[:, j].copy()
            f.at(col, rf, rb[:, j])
            out[:, j] = col
    return out


def _take_csr(
    offsets: NDArray[np.int64], values: Any, rows: NDArray[np.int64]
) -> tuple[NDArray[np.int64], Any]:
    sizes = offsets[rows + 1] - offsets[rows]
    new_off = np.zeros(len(rows) + 1, dtype=np.int64)
    np.cumsum(sizes, out=new_off[1:])
    got, _owner = csr_gather(offsets, values, rows)
    return new_off, got


def rings_of(
    owner: ArrayLike, rows: ArrayLike, *, ordered: bool = False
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The rings of rows ``rows``: the indices ``i`` with ``owner[i]`` (an extract's
    ``ring_feature``) in ``rows``, grouped row by row in the order of ``rows`` (each row's
    in their order in ``owner``), and how many each row has.

    The reader writes the rings feature by feature, so ``owner`` is sorted and each row's
    rings are one run found by bisection: a tile's cut costs its own rings, not a scan
    of all (an unsorted ``owner`` is sorted first, stably). ``ordered``: the caller
    knows ``owner`` sorted (a stored extract's, :mod:`pgcad.io.osm.stored`), so it is not
    even looked at but where the rows' runs are.

    Examples
    --------
    >>> [a.tolist() for a in rings_of([0, 0, 2, 3, 3], [3, 1, 0])]
    [[3, 4, 0, 1], [2, 0, 2]]
    """
    owner = np.asarray(owner, dtype=np.int64)
    rows = np.asarray(rows, dtype=np.int64)
    if len(owner) == 0 or len(rows) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(len(rows), dtype=np.int64)
    order = None
    if not ordered and len(owner) > 1 and (np.diff(owner) < 0).any():
        order = np.argsort(owner, kind="stable")
        owner = owner[order]
    lo = np.searchsorted(owner, rows, side="left")
    n = np.searchsorted(owner, rows, side="right") - lo
    at = (np.repeat(lo - np.cumsum(n) + n, n) + np.arange(int(n.sum()))).astype(np.int64)
    return (at if order is None else order[at].astype(np.int64)), n.astype(np.int64)


def take_features(x: dict[str, Any], rows: Any, *, ordered: bool = False) -> dict[str, Any]:
    """The extract of rows ``rows`` of ``x``, in the order given (distinct rows; give
    them ascending to keep the file order), with their tags (coded when ``x`` is,
    sharing its ``strings``), points and rings (as ``x`` holds them: degrees, or the
    reader's fixed point, half the bytes to store). ``ordered``: ``x``'s rings are known
    to lie row by row (see :func:`rings_of`).

    Examples
    --------
    >>> import pgcad.data
    >>> from pgcad.io.osm.pbf import read_extract
    >>> x = read_extract(pgcad.data.demo_path())
    >>> sub = take_features(x, [0, 5])
    >>> sub["id"].tolist() == x["id"][[0, 5]].tolist(), len(sub["tag_offsets"])
    (True, 3)
    >>> take_features(x, [5, 0])["id"].tolist() == x["id"][[5, 0]].tolist()
    True
    """
    r = np.asarray(rows, dtype=np.int64).reshape(-1)
    if len(r) > 1 and not (np.diff(r) > 0).all() and len(np.unique(r)) < len(r):
        raise ValueError("take_features: rows must be distinct")
    out: dict[str, Any] = {k: np.asarray(x[k])[r] for k in ROW_FIELDS}
    toff = np.asarray(x["tag_offsets"], dtype=np.int64)
    if "keys" in x:
        out["tag_offsets"], k = _take_csr(toff, np.asarray(x["keys"], dtype=object), r)
        _o, v = _take_csr(toff, np.asarray(x["values"], dtype=object), r)
        out["keys"], out["values"] = k.tolist(), v.tolist()
    else:  # coded: the codes gathered (one index for both), the texts shared
        size = toff[r + 1] - toff[r]
        out["tag_offsets"] = new_off = np.zeros(len(r) + 1, dtype=np.int64)
        np.cumsum(size, out=new_off[1:])
        idx = np.repeat(toff[r] - new_off[:-1], size) + np.arange(int(new_off[-1]))
        out["key_codes"] = np.asarray(x["key_codes"])[idx]
        out["value_codes"] = np.asarray(x["value_codes"])[idx]
        out["strings"] = x["strings"]

    pts = _points(x, "coords")
    ck, rk = ("coords_e7", "ring_coords_e7") if pts.dtype == np.int32 else ("coords", "ring_coords")
    poff, p = _take_csr(np.asarray(x["point_offsets"], dtype=np.int64), pts, r)
    out["point_offsets"], out[ck] = poff, p.reshape(-1)
    rf = np.asarray(x["ring_feature"], dtype=np.int64)
    ring_rows, per_row = rings_of(rf, r, ordered=ordered)
    out["ring_feature"] = np.repeat(np.arange(len(r), dtype=np.int64), per_row)
    roff = np.asarray(x["ring_offsets"], dtype=np.int64)
    if len(rf) == 0:
        out["ring_offsets"], out[rk] = np.zeros(1, np.int64), np.zeros(0, pts.dtype)
    else:
        ro, rp = _take_csr(roff, _points(x, "ring_coords"), ring_rows)
        out["ring_offsets"], out[rk] = ro, rp.reshape(-1).astype(pts.dtype, copy=False)
    return out


def _pack_strings(strings: list[str]) -> tuple[NDArray[np.uint8], NDArray[np.int64]]:
    """UTF-8 bytes of the concatenated strings and the strings' lengths (in characters)."""
    blob = "".join(strings).encode("utf-8", "surrogatepass")
    lens = np.fromiter(map(len, strings), dtype=np.int64, count=len(strings))
    return np.frombuffer(blob, dtype=np.uint8), lens


def _unpack_strings(blob: NDArray[np.uint8], lens: NDArray[np.int64]) -> list[str]:
    text = blob.tobytes().decode("utf-8", "surrogatepass")
    ends = np.cumsum(lens).tolist()
    starts = [0, *ends[:-1]] if ends else []  # (a tile with no features has no strings)
    return [text[a:b] for a, b in zip(starts, ends, strict=True)]


def _coded_tags(x: dict[str, Any]) -> tuple[list[str], NDArray[np.int64], NDArray[np.int64]]:
    """The distinct texts of an extract's tags and the codes of its keys and values into
    them: in order of first use (keys before values) for an extract of texts, in the
    order of the shared table for a coded one (the texts it uses, no sort: a tile of the
    cache uses a few hundred of a region's thousands)."""
    if "keys" in x:
        keys, values = list(x["keys"]), list(x["values"])
        codes, table = factorize_strings(keys + values)
        return table, codes[: len(keys)], codes[len(keys) :]
    kc = np.asarray(x["key_codes"], dtype=np.intp)
    vc = np.asarray(x["value_codes"], dtype=np.intp)
    strings = x["strings"]
    used = np.zeros(len(strings), dtype=bool)
    used[kc] = True
    used[vc] = True
    rank = np.cumsum(used, dtype=np.int64) - 1  # a used text's position among the used
    table = [strings[u] for u in np.flatnonzero(used).tolist()]
    return table, rank[kc], rank[vc]


def save_extract(path: str | os.PathLike[str], x: dict[str, Any]) -> None:
    """Store an extract in a ``.npz`` file (plain arrays: the distinct tag texts as UTF-8
    with their lengths, the keys and values as codes into them, coded or not, and the
    points as ``x`` holds them, degrees or fixed point; all read back the same, in
    degrees).

    Examples
    --------
    >>> import os, tempfile, pgcad.data
    >>> from pgcad.io.osm.pbf import read_extract
    >>> x = read_extract(pgcad.data.demo_path())
    >>> p = os.path.join(tempfile.mkdtemp(), "t.npz")
    >>> save_extract(p, x)
    >>> y = load_extract(p)
    >>> y["keys"] == x["keys"], np.array_equal(y["coords"], x["coords"], equal_nan=True)
    (True, True)
    >>> z = load_extract(p, codes=True)
    >>> [z["strings"][c] for c in z["key_codes"][:3]] == x["keys"][:3]
    True
    """
    skip = ("keys", "values", "key_codes", "value_codes", "strings")
    arrays = {k: np.asarray(v) for k, v in x.items() if k not in skip}
    table, kc, vc = _coded_tags(x)
    arrays["strings_utf8"], arrays["strings_len"] = _pack_strings(table)
    arrays["key_codes"], arrays["value_codes"] = kc.astype(np.uint32), vc.astype(np.uint32)
    with open(path, "wb") as f:
        np.savez(f, **arrays)  # type: ignore[arg-type]


def load_extract(path: str | os.PathLike[str], *, codes: bool = False) -> dict[str, Any]:
    """An extract stored by :func:`save_extract`.

    Parameters
    ----------
    path : str or PathLike
    codes : bool, default False
        Also keep the tags' codes beside the lists ``keys``/``values``:
        ``key_codes``/``value_codes`` into ``strings`` (what the file stores), which
        :func:`~pgcad.io.osm.pbf.scan_extract` then reads instead of coding the texts
        again (a little faster).

    Raises
    ------
    FormatError
        If the file is missing or is not a stored extract.

    Examples
    --------
    >>> load_extract("/nonexistent.npz")
    Traceback (most recent call last):
    ...
    pgcad.errors.FormatError: cannot read '/nonexistent.npz': not a stored OSM extract (...)
    """
    p = Path(path)
    try:
        with np.load(p, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        x: dict[str, Any] = {k: v for k, v in arrays.items() if not k.endswith(("_utf8", "_len"))}
        if "strings_utf8" in arrays:  # the distinct texts, shared by the lists of tags
            x["strings"] = _unpack_strings(arrays["strings_utf8"], arrays["strings_len"])
            coded = {k: x[k] for k in ("key_codes", "value_codes", "strings")} if codes else {}
            x = {**decode_tags(x), **coded}
        else:  # every key and value as its own text
            for k in ("keys", "values"):
                x[k] = _unpack_strings(arrays[f"{k}_utf8"], arrays[f"{k}_len"])
        x = decode_coords(x)  # (a fixed-point file: 8 bytes a point instead of 16)
        missing = set(empty_extract()) - set(x)
    except (OSError, ValueError, KeyError, EOFError, UnicodeDecodeError, zipfile.BadZipFile) as e:
        raise FormatError(f"not a stored OSM extract ({type(e).__name__}: {e})", path=p) from e
    if missing:
        raise FormatError(f"not a stored OSM extract (no {sorted(missing)})", path=p)
    return x
