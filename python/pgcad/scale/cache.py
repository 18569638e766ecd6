"""The tile cache of a tiled run over an OSM PBF: the file read once, cut into tiles.

A PBF file has no spatial index: read with a bbox, every tile would decode the whole
file again. :func:`build_cache` reads it once instead (the Rust core's bulk reader: node
locations indexed, ways located, multipolygon rings joined), gives every way and area
relation to each tile whose read box (tile plus halo, in lon/lat) meets the box of its
located nodes, the test a bbox read makes, and stores one extract per tile
(:mod:`pgcad.io.osm.extract`, a ``.npz`` file of plain arrays). A tile then reads only
its own file: the same features in the same order as a bbox read of the PBF, so the
same output bytes, and a worker holds one tile's features, not the input's.

The cache lives in ``.pgcad-cache/`` beside the input (or the output folder when the
input's folder is read-only, or ``cache_dir``), in a folder named by the input's name
and a key of its size, modification time, the grid and the frame: a rerun of the same
input and grid reuses it, any change makes a new one. Each tile's file is written
atomically (a temporary name renamed into place), the costliest tile first, and
``index.json`` last: a cache with an index is whole, and a run starts each tile as soon
as its own file is there (``on_tile``), while the client still cuts the others. A cache
left without an index (an interrupted pre-pass) is written again; its files are the same
bytes, since they depend only on the key.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad.heap import release_free_memory
from pgcad.io.osm.extract import feature_bounds, save_extract, take_features
from pgcad.scale.tiles import TileJob, lonlat_bounds
from pgcad.spatial import box_pairs

__all__ = ["CACHE_VERSION", "build_cache", "cache_folder", "is_cached_input", "tile_pairs"]

#: Bumped whenever the stored layout changes (old caches are then not reused).
CACHE_VERSION = 3

#: Feature boxes tested against the tiles at a time (bounds the temporaries).
_QUERY_CHUNK = 1 << 18


def is_cached_input(path: str | os.PathLike[str]) -> bool:
    """Whether tiled runs over ``path`` go through a tile cache (OSM PBF files; vector
    files are read per tile through their own spatial index instead).

    Examples
    --------
    >>> is_cached_input("x.osm.pbf"), is_cached_input("x.gpkg")
    (True, False)
    """
    return Path(path).name.lower().endswith(".pbf")


def _key(jobs: Sequence[TileJob]) -> str:
    job = jobs[0]
    st = Path(job.input).stat()
    doc = {
        "version": CACHE_VERSION, "size": st.st_size, "mtime_ns": st.st_mtime_ns,
        "tile": job.grid.size, "halo": job.grid.halo, "crs": job.crs,
        "origin": list(job.origin), "tiles": sorted(j.name for j in jobs),
    }  # fmt: skip
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(folder, os.W_OK)


def cache_folder(jobs: Sequence[TileJob], cache_dir: str | os.PathLike[str] | None = None) -> Path:
    """Where the tile cache of a run's tiles lives (it may not exist yet).

    ``cache_dir/NAME.KEY``, by default in ``.pgcad-cache/`` beside the input, else (a
    read-only input folder) in the output folder (the temporary folder for an fsspec
    output).

    Examples
    --------
    >>> import pgcad.data, tempfile
    >>> from pgcad.scale import plan
    >>> jobs = plan(pgcad.data.demo_path(), "unused", tile_size=500.0)
    >>> d = tempfile.mkdtemp()
    >>> f = cache_folder(jobs, d)
    >>> f.parent == Path(d), f.name.startswith("helsinki")
    (True, True)
    """
    inp = Path(jobs[0].input)
    if cache_dir is not None:
        base = Path(cache_dir)
    else:
        base = inp.parent / ".pgcad-cache"
        if not _writable(base):
            out = jobs[0].out_dir
            base = (Path(out) if "://" not in out else Path(tempfile.gettempdir())) / ".pgcad-cache"
    return base / f"{inp.name}.{_key(jobs)}"


def tile_pairs(
    bounds: NDArray[np.float64], boxes: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Pairs ``(feature, tile)`` of feature boxes meeting tile boxes (touching counts, as
    in a bbox read); features with NaN boxes (no location) meet none.

    The Rust core's uniform grid (:func:`pgcad.spatial.box_pairs`), a bounded chunk of
    features at a time: a country's millions of features cost no geometry objects.

    Parameters
    ----------
    bounds : (n, 4) float
        Feature boxes ``(xmin, ymin, xmax, ymax)``.
    boxes : (t, 4) float
        Tile boxes.

    Returns
    -------
    feature, tile : (k,) int64
        Sorted by tile, then feature.

    Examples
    --------
    >>> f = np.array([[0, 0, 1, 1], [5, 5, 5, 5], [np.nan] * 4])
    >>> t = np.array([[1, 1, 4, 4], [4, 4, 9, 9]])
    >>> [a.tolist() for a in tile_pairs(f, t)]
    [[0, 1], [0, 1]]
    """
    bounds = np.asarray(bounds, dtype=np.float64).reshape(-1, 4)
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    ok = np.flatnonzero(np.isfinite(bounds).all(axis=1))
    if len(ok) == 0 or len(boxes) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    fis, tis = [], []
    for a in range(0, len(ok), _QUERY_CHUNK):
        rows = ok[a : a + _QUERY_CHUNK]
        f, t = box_pairs(bounds[rows], boxes)
        fis.append(rows[f])
        tis.append(t)
    fi, ti = np.concatenate(fis), np.concatenate(tis)  # by feature, then tile
    # by tile, then feature: a stable sort by tile alone, on 16 bits a radix sort (a
    # tenth of the lexsort of both keys on a region's millions of pairs)
    order = np.argsort(ti.astype(np.uint16) if len(boxes) <= 1 << 16 else ti, kind="stable")
    return fi[order].astype(np.int64), ti[order].astype(np.int64)


def build_cache(
    jobs: Sequence[TileJob],
    cache_dir: str | os.PathLike[str] | None = None,
    on_tile: Callable[[int], None] | None = None,
) -> tuple[Path, dict[str, Any]]:
    """Read the input of ``jobs`` once and store each tile's features (see the module
    docstring); reuse the cache when it exists.

    Parameters
    ----------
    jobs : sequence of TileJob
        The tiles of one run (one input, grid and frame).
    cache_dir : str or PathLike, optional
        Parent folder of the cache (default: see :func:`cache_folder`).
    on_tile : callable, optional
        Called with the position in ``jobs`` of each tile as soon as its file is
        complete, the tile with the most features first (a reused cache: every tile at
        once, in the same order), so that the tile can start while the others are cut.

    Returns
    -------
    folder : Path
        The cache: ``NAME.npz`` per tile and ``index.json``.
    index : dict
        ``features`` (rows read), ``unlocated`` (rows with no location, in no tile),
        ``tiles`` (rows per tile name), ``seconds``, ``reused``.

    Raises
    ------
    pgcad.errors.FormatError
        If the input cannot be read as a PBF file.

    Examples
    --------
    >>> import pgcad.data, tempfile
    >>> from pgcad.scale import plan
    >>> jobs = plan(pgcad.data.demo_path(), "unused", tile_size=500.0)
    >>> d = tempfile.mkdtemp()
    >>> ready = []
    >>> folder, index = build_cache(jobs, d, on_tile=ready.append)
    >>> sorted(index["tiles"]) == sorted(j.name for j in jobs), index["reused"]
    (True, False)
    >>> sorted(ready) == list(range(len(jobs)))
    True
    >>> rows = [index["tiles"][jobs[t].name] for t in ready]
    >>> rows == sorted(rows, reverse=True), build_cache(jobs, d)[1]["reused"]
    (True, True)
    """
    from pgcad.errors import FormatError
    from pgcad.io.osm.pbf import read_extract

    folder = cache_folder(jobs, cache_dir)
    index_path = folder / "index.json"
    if index_path.is_file():
        index = json.loads(index_path.read_text(encoding="utf-8"))
        if on_tile is not None:
            rows = [int(index["tiles"].get(j.name, 0)) for j in jobs]
            for t in _costliest_first(rows):
                on_tile(t)
        return folder, dict(index, reused=True)
    t0 = time.perf_counter()
    inp = Path(jobs[0].input)
    try:
        x = read_extract(inp, coded=True)  # tags as codes: 8 bytes each
    except RuntimeError as e:
        raise FormatError(f"cannot read {str(inp)!r} as OpenStreetMap data: {e}") from e
    table = np.empty(len(x["strings"]), dtype=object)
    table[:] = x["strings"]
    x["strings"] = table  # one table for every tile's texts
    bounds = feature_bounds(x)
    boxes = np.array(
        [lonlat_bounds(j.crs, j.origin, j.grid.read_bounds(j.key)) for j in jobs], dtype=float
    ).reshape(-1, 4)
    fi, ti = tile_pairs(bounds, boxes)
    cut = np.searchsorted(ti, np.arange(len(jobs) + 1))
    rows_per_tile = np.diff(cut)
    part: dict[str, Any] | None = None
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for t in _costliest_first(rows_per_tile):
            part = take_features(x, fi[cut[t] : cut[t + 1]])
            _write_atomic(folder / f"{jobs[t].name}.npz", functools.partial(save_extract, x=part))
            if on_tile is not None:
                on_tile(t)
        index = {
            "version": CACHE_VERSION, "input": str(inp), "features": len(x["id"]),
            "unlocated": int((~np.isfinite(bounds).all(axis=1)).sum()),
            "tiles": {j.name: int(n) for j, n in zip(jobs, rows_per_tile.tolist(), strict=True)},
            "seconds": round(time.perf_counter() - t0, 3),
        }  # fmt: skip
        text = json.dumps(index, sort_keys=True, indent=1) + "\n"
        _write_atomic(index_path, functools.partial(Path.write_text, data=text, encoding="utf-8"))
    finally:
        del x, table, bounds, fi, ti, part
        release_free_memory()  # the client runs on: its pre-pass pages go back (1 GB at 10^6)
    return folder, dict(index, reused=False)


def _costliest_first(rows: Any) -> list[int]:
    """Tile positions by rows held, most first (ties in plan order): the order tiles are
    written and handed on, fresh or reused."""
    return [int(t) for t in np.argsort(-np.asarray(rows, dtype=np.int64), kind="stable")]


def _write_atomic(path: Path, write: Callable[[Path], object]) -> None:
    """``write(tmp)`` to a temporary name beside ``path``, then rename it into place (two
    runs writing the same cache at once both write the same bytes)."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}-{time.time_ns()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
