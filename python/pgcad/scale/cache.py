"""The tile cache of a tiled run over an OSM PBF: the file read once, stored for the tiles.

A PBF file has no spatial index: read with a bbox, every tile would decode the whole
file again. :func:`build_cache` reads it once instead (the Rust core's bulk reader: node
locations indexed, ways located, multipolygon rings joined), gives every way and area
relation to each tile whose read box (tile plus halo, in lon/lat) meets the box of its
located nodes, the test a bbox read makes, and stores the whole extract, tile by tile,
with each tile's rows in one array file (the layout of
:func:`pgcad.io.osm.stored.store_extract`, ``features.arrays``). The read, the cut into
tiles and the reordering run in the Rust core on every core
(:func:`pgcad.io.osm.pbf.read_extract_tiles`); the client then writes the arrays as they
are (:func:`~pgcad.io.osm.stored.store_extract` without an order).
A tile maps that file and takes its own rows (:func:`pgcad.io.osm.stored.take_stored`):
the same features in the same order as a bbox read of the PBF, so the same output bytes,
and a worker holds one tile's features, not the input's. The client's share of the
pre-pass is the read and one write; the cut is spread over the tiles.

The cache lives in ``.pgcad-cache/`` beside the input (or the output folder when the
input's folder is read-only, or ``cache_dir``), in a folder named by the input's name
and a key of its size, modification time, the grid and the frame: a rerun of the same
input and grid reuses it, any change makes a new one. The array file is written
atomically (a temporary name renamed into place) and ``index.json`` last: a cache with
an index whose array file maps is whole. A cache without an index (an interrupted
pre-pass), or whose array file does not map, is written again, with the same bytes,
since they depend only on the key.
"""

from __future__ import annotations

import dataclasses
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

from pgcad.errors import FormatError
from pgcad.heap import release_free_memory
from pgcad.io.arrayfile import map_arrays
from pgcad.io.osm.stored import store_extract
from pgcad.scale.tiles import CACHE_FEATURES, TileJob, lonlat_bounds
from pgcad.spatial import box_pairs

__all__ = [
    "CACHE_VERSION",
    "build_cache",
    "cache_folder",
    "cached_jobs",
    "is_cached_input",
    "tile_pairs",
]

#: Bumped whenever the stored layout changes (old caches are then not reused).
CACHE_VERSION = 4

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
    jobs: Sequence[TileJob], cache_dir: str | os.PathLike[str] | None = None
) -> tuple[Path, dict[str, Any]]:
    """Read the input of ``jobs`` once and store its features for the tiles (see the
    module docstring); reuse the cache when it exists and is whole.

    Parameters
    ----------
    jobs : sequence of TileJob
        The tiles of one run (one input, grid and frame).
    cache_dir : str or PathLike, optional
        Parent folder of the cache (default: see :func:`cache_folder`).

    Returns
    -------
    folder : Path
        The cache: ``features.arrays`` (:data:`~pgcad.scale.tiles.CACHE_FEATURES`: the
        extract and ``tile_rows``, the rows of every tile one tile after the other) and
        ``index.json``.
    index : dict
        ``features`` (rows read), ``unlocated`` (rows with no location, in no tile),
        ``tiles`` (per tile name its ``[start, stop)`` in ``tile_rows``: the positions in
        the stored extract of the tile's rows, in the file's order), ``seconds``,
        ``reused``.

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
    >>> folder, index = build_cache(jobs, d)
    >>> sorted(index["tiles"]) == sorted(j.name for j in jobs), index["reused"]
    (True, False)
    >>> sorted(p.name for p in folder.iterdir())
    ['features.arrays', 'index.json']
    >>> build_cache(jobs, d)[1]["reused"]
    True
    """
    from pgcad.io.osm.pbf import read_extract_tiles

    folder = cache_folder(jobs, cache_dir)
    index_path = folder / "index.json"
    if index_path.is_file() and _is_whole(folder):
        index = json.loads(index_path.read_text(encoding="utf-8"))
        return folder, dict(index, reused=True)
    t0 = time.perf_counter()
    inp = Path(jobs[0].input)
    boxes = np.array(
        [lonlat_bounds(j.crs, j.origin, j.grid.read_bounds(j.key)) for j in jobs], dtype=float
    ).reshape(-1, 4)
    try:
        # read, cut into the tiles and reordered tile by tile by the Rust core, on every
        # core (tags as codes: 8 bytes each)
        x = read_extract_tiles(inp, boxes)
    except RuntimeError as e:
        raise FormatError(f"cannot read {str(inp)!r} as OpenStreetMap data: {e}") from e
    cut = x.pop("tile_starts").tolist()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        index_path.unlink(missing_ok=True)  # (a damaged cache: whole again only at the end)
        store_extract(folder / CACHE_FEATURES, x, tile_rows=x.pop("tile_rows"))
        index = {
            "version": CACHE_VERSION, "input": str(inp), "features": len(x["id"]),
            "unlocated": int(x.pop("unlocated")),
            "tiles": {j.name: cut[t : t + 2] for t, j in enumerate(jobs)},
            "seconds": round(time.perf_counter() - t0, 3),
        }  # fmt: skip
        text = json.dumps(index, sort_keys=True, indent=1) + "\n"
        _write_atomic(index_path, functools.partial(Path.write_text, data=text, encoding="utf-8"))
    finally:
        del x
        release_free_memory()  # the client runs on: its pre-pass pages go back (1 GB at 10^6)
    return folder, dict(index, reused=False)


def _is_whole(folder: Path) -> bool:
    """Whether the cache's array file maps (a damaged file: the cache is written again)."""
    try:
        with map_arrays(folder / CACHE_FEATURES) as m:
            return "tile_rows" in m
    except FormatError:
        return False


def cached_jobs(jobs: Sequence[TileJob], folder: Path, index: dict[str, Any]) -> list[TileJob]:
    """``jobs`` reading their features from the cache ``folder`` (each with its rows in
    it, from the cache's ``index``), the costliest first: the tile with the most rows
    first (ties in their order), the order a run hands tiles to its workers, so that no
    large tile is left for the end while the other workers idle.

    Examples
    --------
    >>> from pgcad.scale.grid import TileGrid
    >>> jobs = [TileJob("in.osm.pbf", (i, 0), TileGrid(500.0, 150.0), "EPSG:32635",
    ...                 (0.0, 0.0, 0.0), "out") for i in range(3)]
    >>> index = {"tiles": {"0_0": [0, 5], "1_0": [5, 25], "2_0": [25, 30]}}
    >>> [(j.name, j.cache_rows) for j in cached_jobs(jobs, Path("c"), index)]
    [('1_0', (5, 25)), ('0_0', (0, 5)), ('2_0', (25, 30))]
    """
    rows = [tuple(int(v) for v in index["tiles"][j.name]) for j in jobs]
    size = np.array([b - a for a, b in rows], dtype=np.int64)
    return [
        dataclasses.replace(jobs[t], cache=str(folder), cache_rows=rows[t])  # type: ignore[arg-type]
        for t in np.argsort(-size, kind="stable").tolist()
    ]


def _write_atomic(path: Path, write: Callable[[Path], object]) -> None:
    """``write(tmp)`` to a temporary name beside ``path``, then rename it into place (two
    runs writing the same cache at once both write the same bytes)."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}-{time.time_ns()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
