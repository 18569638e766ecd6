"""Tiled runs on every core or on a Dask cluster: plan the tiles, run them, write the index.

``run(input, out_dir, tile_size=...)`` is ``pgcad city INPUT -o OUT/ --tile-size METRES``:

1. **Plan** (the client): the input's extent gives one frame for the whole run (the
   output CRS and a local origin, :func:`pgcad.crs.local_frame`), the extent in that
   frame the tiles (:class:`~pgcad.scale.grid.TileGrid`).
2. **Run** (the workers): each tile is a :class:`~pgcad.scale.tiles.TileJob` handed to
   :func:`~pgcad.scale.tiles.run_tile`, which reads only its tile plus halo (a bbox
   read, or for an OSM PBF its own features from the tile cache the client wrote in one
   pass over the file, :mod:`~pgcad.scale.cache`), generates, and writes its content and
   record straight into the output folder.
   Tasks run through ``dask.distributed``: a ``LocalCluster`` of ``workers`` processes by
   default, or an existing scheduler (``scheduler="tcp://host:8786"`` or the environment
   variable ``PGCAD_SCHEDULER``). A worker that dies costs only its running tiles, which
   Dask runs again elsewhere; a tile whose data is broken is recorded and skipped.
3. **Index** (the client, last): ``manifest.json`` lists every tile with its record, so a
   folder with a manifest is complete; ``resume=True`` skips the tiles whose record and
   content are already there.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pgcad.crs import WGS84, local_frame, transformer
from pgcad.errors import PgcadError
from pgcad.ops.neighbors import StreetContext
from pgcad.scale.cache import build_cache, cached_jobs, is_cached_input
from pgcad.scale.grid import TileGrid
from pgcad.scale.store import OutputStore
from pgcad.scale.tiles import TILES3D, TileJob, job_dict, read_record, run_tile, write_record

__all__ = [
    "DEFAULT_HALO",
    "WORKER_PRELOAD",
    "TiledRun",
    "input_bounds",
    "local_config",
    "plan",
    "run",
]

#: Default halo: the farthest context any step of the default recipe looks at (the
#: street a wall faces may be this far away).
DEFAULT_HALO = StreetContext.max_distance


@dataclass
class TiledRun:
    """What a tiled run did.

    Attributes
    ----------
    jobs : list of TileJob
        Every tile of the plan.
    records : list of dict
        One record per tile (see :func:`~pgcad.scale.tiles.run_tile`), in plan order.
    skipped : int
        Tiles found complete and not run again (``resume``).
    seconds : float
        Wall time of the run.
    manifest : Path or str
        The index written last (a URL for an fsspec output).
    cache : dict, optional
        The tile cache's index (OSM PBF inputs, :func:`~pgcad.scale.cache.build_cache`):
        ``folder``, ``features``, ``seconds`` (the pre-pass), ``reused``.

    Examples
    --------
    >>> r = TiledRun([], records=[{"buildings": 3, "error": None}, {"buildings": 0,
    ...                                                        "error": "FormatError: x"}])
    >>> r.buildings, len(r.failed)
    (3, 1)
    """

    jobs: list[TileJob]
    records: list[dict[str, Any]] = field(default_factory=list)
    skipped: int = 0
    seconds: float = 0.0
    manifest: Path | str | None = None
    cache: dict[str, Any] | None = None

    @property
    def buildings(self) -> int:
        """Buildings written by all tiles."""
        return sum(int(r.get("buildings", 0)) for r in self.records)

    @property
    def failed(self) -> list[dict[str, Any]]:
        """The records of the tiles that failed (reported and skipped)."""
        return [r for r in self.records if r.get("error")]


def input_bounds(path: str | os.PathLike[str]) -> tuple[float, float, float, float]:
    """The lon/lat extent of an input file, read cheaply (file header or the metadata of
    every layer with geometry, each layer's box transformed with its edges densified; a
    scan of node locations for OSM files without a header box).

    Raises
    ------
    pgcad.io.FormatError
        If the extent cannot be found (no data).

    Examples
    --------
    >>> import pgcad.data
    >>> [round(v, 2) for v in input_bounds(pgcad.data.demo_path())]
    [24.94, 60.16, 24.95, 60.18]
    """
    from pgcad.io import FormatError

    p = Path(path)
    name = p.name.lower()
    if name.endswith((".pbf", ".osm", ".osm.bz2")):
        import osmium

        try:
            box = osmium.io.Reader(str(p), osmium.osm.osm_entity_bits.NOTHING).header().box()
            if box.valid():
                return (box.bottom_left.lon, box.bottom_left.lat,
                        box.top_right.lon, box.top_right.lat)  # fmt: skip
            lo = [math.inf, math.inf]
            hi = [-math.inf, -math.inf]
            for n in osmium.FileProcessor(str(p), osmium.osm.NODE):
                loc = n.location  # type: ignore[union-attr]
                if loc.valid():
                    lo = [min(lo[0], loc.lon), min(lo[1], loc.lat)]
                    hi = [max(hi[0], loc.lon), max(hi[1], loc.lat)]
        except (RuntimeError, osmium.InvalidLocationError) as e:
            raise FormatError(f"cannot read {str(p)!r}: {e}") from e
        if not math.isfinite(lo[0]):
            raise FormatError(f"cannot read {str(p)!r}: no node has a location")
        return (lo[0], lo[1], hi[0], hi[1])
    import pyogrio

    lo, hi = [math.inf, math.inf], [-math.inf, -math.inf]
    try:  # every layer with geometry: the reader reads them all
        layers = [(str(n), g) for n, g in pyogrio.list_layers(p)]
        for name, geometry_type in layers:
            if geometry_type is None:
                continue  # a table without geometry
            info = pyogrio.read_info(p, layer=name, force_total_bounds=True)
            b = np.asarray(info.get("total_bounds"), dtype=float)
            if b.shape != (4,) or not np.isfinite(b).all():
                continue  # an empty layer
            src = info.get("crs") or WGS84
            x0, y0, x1, y1 = (float(v) for v in b)
            ll = transformer(src, WGS84).transform_bounds(x0, y0, x1, y1, densify_pts=21)
            lo = [min(lo[0], ll[0]), min(lo[1], ll[1])]
            hi = [max(hi[0], ll[2]), max(hi[1], ll[3])]
    except Exception as e:  # pyogrio raises its own DataSourceError family
        raise FormatError(f"cannot read {str(p)!r}: {e}") from e
    if not math.isfinite(lo[0]):
        raise FormatError(f"cannot read {str(p)!r}: no layer has an extent")
    return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def plan(
    input: str | os.PathLike[str],
    out_dir: str | os.PathLike[str],
    *,
    tile_size: float,
    halo: float = DEFAULT_HALO,
    crs: Any = None,
    suffix: str = ".glb",
    recipe: str | None = None,
    options: dict[str, Any] | None = None,
) -> list[TileJob]:
    """The tiles of a run over ``input``, each a :class:`TileJob`, row by row.

    Examples
    --------
    >>> import pgcad.data
    >>> jobs = plan(pgcad.data.demo_path(), "out", tile_size=500.0)
    >>> len(jobs) > 4, jobs[0].crs, jobs[0].grid.halo
    (True, 'EPSG:32635', 150.0)
    """
    bounds = input_bounds(input)
    frame = local_frame(np.array(bounds, dtype=float), crs)
    origin = tuple(float(v) for v in frame.origin)
    corners = frame.to_local(
        np.array([bounds[0], bounds[2], bounds[0], bounds[2]]),
        np.array([bounds[1], bounds[1], bounds[3], bounds[3]]),
    )
    ext = (*corners[:, :2].min(axis=0), *corners[:, :2].max(axis=0))
    grid = TileGrid(float(tile_size), float(halo))
    return [
        TileJob(
            str(Path(input).resolve()),
            key,
            grid,
            frame.crs,
            origin,  # type: ignore[arg-type]
            OutputStore(out_dir).url,
            suffix,
            recipe,
            dict(options or {}),
        )
        for key in grid.covering(ext)
    ]


#: Modules every local worker imports as it starts (while the client runs the pre-pass),
#: so that no tile pays for them.
WORKER_PRELOAD = (
    "pgcad.scale.tiles", "pgcad.io", "pgcad.io.osm.reader", "pgcad.io.gltf.writer",
    "pgcad.city.recipes.default",
)  # fmt: skip


def local_config() -> dict[str, Any]:
    """The Dask settings of a local cluster's workers, as a ``dask.config.set`` mapping.

    A tile is one long task of Python and numpy, so some of Dask's defaults cost without
    serving it: the worker's statistical profiler (a thread that takes the GIL every
    10 ms to walk the task's stack) and ``MALLOC_TRIM_THRESHOLD_=65536`` in the workers'
    environment, which makes glibc hand freed memory back to the system at once, so
    every array of the next step is faulted in again (3-4x the system time of a tile
    run in-process). A worker's memory is bounded by its tile either way.

    Examples
    --------
    >>> cfg = local_config()
    >>> cfg["distributed.worker.profile.enabled"]
    False
    >>> "MALLOC_TRIM_THRESHOLD_" in cfg["distributed.nanny.pre-spawn-environ"]
    False
    >>> cfg["distributed.admin.tick.interval"]
    '1s'
    """
    import dask

    env = dict(dask.config.get("distributed.nanny.pre-spawn-environ", default={}) or {})
    env.pop("MALLOC_TRIM_THRESHOLD_", None)
    return {
        "distributed.worker.profile.enabled": False,
        "distributed.nanny.pre-spawn-environ": env,
        # the client's process runs the scheduler and the nannies, beside the workers on
        # the same cores: their periodic work (each nanny's memory check every 100 ms,
        # system monitors every 500 ms, and every server's and worker's event-loop tick
        # every 20 ms: 4.6 % of a core for an idle 2-worker cluster's client, 1.0 % with
        # these) slows the workers. (Work stealing stays on: tiles submitted one by one
        # are assigned to workers at once, and stealing is what evens out the queues.)
        "distributed.worker.memory.monitor-interval": "1s",
        "distributed.admin.system-monitor.interval": "2s",
        "distributed.admin.tick.interval": "1s",  # (it warns of a loop blocked for 3 s)
    }


def _open_client(workers: int, scheduler: str | None) -> tuple[Any, Any]:
    """A Dask client of an existing scheduler, or of a new local cluster (returned too,
    to be closed after the client), its workers set up for tiles
    (:class:`~pgcad.scale.worker.TileWorkerSetup`)."""
    import dask
    from distributed import Client, LocalCluster

    from pgcad.scale.worker import TileWorkerSetup

    if scheduler:
        client = Client(scheduler)
        client.register_plugin(TileWorkerSetup())
        return client, None
    with dask.config.set(local_config()):
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
            preload=list(WORKER_PRELOAD),
        )  # fmt: skip
    try:
        client = Client(cluster)
        client.register_plugin(TileWorkerSetup())
        return client, cluster
    except BaseException:
        cluster.close()
        raise


@contextlib.contextmanager
def _client_soon(workers: int, scheduler: str | None) -> Iterator[Callable[[], Any]]:
    """Start a Dask client in the background; yield a function that waits for it.

    A local cluster's start-up (spawning the workers, their imports) then overlaps what
    the client does meanwhile (the tile cache's pre-pass). The client and its cluster are
    closed on exit, whether or not they were used.
    """
    pool = ThreadPoolExecutor(1, thread_name_prefix="pgcad-dask-start")
    starting = pool.submit(_open_client, workers, scheduler)
    pool.shutdown(wait=False)
    try:
        yield lambda: starting.result()[0]
    finally:
        try:
            client, cluster = starting.result()
        except Exception:  # it failed to start: what used it has raised already
            client = cluster = None
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


class _Progress:
    """One line on stderr: tiles done/total, buildings per second, ETA."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total, self.enabled = total, enabled and sys.stderr.isatty()
        self.done = self.buildings = 0
        self.t0 = time.perf_counter()

    def __call__(self, record: dict[str, Any]) -> None:
        self.done += 1
        self.buildings += int(record.get("buildings", 0))
        if not self.enabled:
            return
        dt = max(time.perf_counter() - self.t0, 1e-9)
        eta = dt / self.done * (self.total - self.done)
        sys.stderr.write(
            f"\rtiles {self.done}/{self.total}  {self.buildings / dt:,.0f} buildings/s  "
            f"ETA {time.strftime('%H:%M:%S', time.gmtime(eta))} "
        )
        if self.done == self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def run(
    input: str | os.PathLike[str],
    out_dir: str | os.PathLike[str],
    *,
    tile_size: float,
    halo: float = DEFAULT_HALO,
    crs: Any = None,
    suffix: str = ".glb",
    recipe: str | None = None,
    options: dict[str, Any] | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = False,
    on_record: Callable[[dict[str, Any]], None] | None = None,
    cache: bool = True,
    cache_dir: str | os.PathLike[str] | None = None,
) -> TiledRun:
    """Run the city generator over ``input`` tile by tile and write ``out_dir``.

    Parameters
    ----------
    input : str or PathLike
        An OSM/GIS file :func:`pgcad.io.read` reads with a ``bbox``.
    out_dir : str or PathLike
        The output folder, or an fsspec URL (``s3://bucket/run``, ``memory://run``; see
        :class:`~pgcad.scale.store.OutputStore`): ``tiles/`` (one content file and one
        record per tile), for 3D Tiles ``tileset.json``, and ``manifest.json`` (last).
    tile_size : float
        Tile edge in metres in the output CRS.
    halo : float
        Context read around each tile, metres (default :data:`DEFAULT_HALO`).
    crs : str, optional
        Output CRS (default: the UTM zone of the data's centre).
    suffix : str
        Format of the tile contents (any :func:`pgcad.io.write` suffix, or ``"3dtiles"``
        for one 3D Tiles 1.1 tileset).
    recipe : str, optional
        Recipe file (default: the built-in recipe).
    options : dict, optional
        Writer options.
    workers : int, optional
        Worker processes of the local cluster (default: the core count); ``0`` runs the
        tiles one after the other in this process (no Dask).
    scheduler : str, optional
        Address of an existing Dask scheduler (default: ``$PGCAD_SCHEDULER``, else a
        local cluster).
    resume : bool
        Skip tiles already written completely by an earlier run.
    progress : bool
        Show tiles done/total, buildings per second and the ETA on a terminal.
    on_record : callable, optional
        Called with each tile's record as it completes.
    cache : bool
        OSM PBF inputs: read the file once into a tile cache
        (:func:`~pgcad.scale.cache.build_cache`) that each tile reads its own features
        from (default), instead of a bbox read of the whole file per tile. The output
        is the same either way.
    cache_dir : str or PathLike, optional
        Where the tile cache goes (default ``.pgcad-cache/`` beside the input, see
        :func:`~pgcad.scale.cache.cache_folder`); workers must be able to read it.

    Returns
    -------
    TiledRun

    Examples
    --------
    >>> import pgcad.data, tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     r = run(pgcad.data.demo_path(), d, tile_size=800.0, workers=0, cache_dir=d)
    ...     ok = r.manifest.is_file()
    >>> ok, r.buildings > 400, r.failed, r.cache["features"] > 3000
    (True, True, [], True)
    """
    t0 = time.perf_counter()
    jobs = plan(
        input, out_dir, tile_size=tile_size, halo=halo, crs=crs, suffix=suffix,
        recipe=recipe, options=options,
    )  # fmt: skip
    result = TiledRun(jobs)
    records: dict[str, dict[str, Any]] = {}
    todo: list[TileJob] = []
    for job in jobs:
        done = read_record(job) if resume else None
        if done is not None and not done.get("error"):
            records[job.name] = done
        else:
            todo.append(job)
    result.skipped = len(records)
    scheduler = scheduler or os.environ.get("PGCAD_SCHEDULER") or None
    on_dask = bool(todo) and (workers != 0 or bool(scheduler))
    with contextlib.ExitStack() as stack:
        client = (
            stack.enter_context(_client_soon(workers or os.cpu_count() or 1, scheduler))
            if on_dask
            else None
        )
        say = _Progress(len(todo), progress)

        def got(record: dict[str, Any]) -> None:
            records[record["name"]] = record
            say(record)
            if on_record is not None:
                on_record(record)

        tiles = _DaskTiles(client) if client is not None else None
        if todo and cache and is_cached_input(input):
            folder, index = build_cache(jobs, cache_dir)
            todo = cached_jobs(todo, folder, index)
            result.cache = {"folder": str(folder),
                            **{k: v for k, v in index.items() if k != "tiles"}}  # fmt: skip
        if tiles is None:
            for job in todo:
                try:
                    got(run_tile(job))
                except Exception as e:  # a bug met by one tile's data costs only that tile
                    got(_failure(job, e))
        else:
            tiles.run(todo, got)
    result.records = [records[j.name] for j in jobs if j.name in records]
    result.seconds = time.perf_counter() - t0
    result.manifest = _write_manifest(OutputStore(out_dir), jobs, result)
    return result


class _DaskTiles:
    """Tiles run on a Dask client's workers in the order they are given (a cached run
    gives them costliest first, so that no large tile is left for the end while the
    other workers idle; the bytes of each tile do not depend on the order).

    The tiles go to the scheduler in one graph (``client.map``, whose priorities follow
    the order), and a completed tile's record is read from the output (the worker wrote
    it last, atomically) instead of fetched through the scheduler: the client's CPU per
    tile is a third of one ``submit`` and one ``result`` per tile (1.4 against 4.2 ms
    measured on a local cluster; at 10^6 buildings in 2 km tiles, 960 of them).
    """

    def __init__(self, client: Callable[[], Any]) -> None:
        self._client = client  # client(): waits for it to be up

    def run(self, jobs: Sequence[TileJob], got: Callable[[dict[str, Any]], None]) -> None:
        """Run ``jobs``; call ``got`` with each tile's record as it completes (a failed
        task's too)."""
        from distributed import as_completed

        if not jobs:
            return
        stamp = time.time_ns()
        keys = [f"pgcad-tile-{job.name}-{stamp}" for job in jobs]
        futures = self._client().map(run_tile, list(jobs), key=keys, pure=False)
        job_of = dict(zip(keys, jobs, strict=True))
        for fut in as_completed(futures):
            job = job_of[fut.key]
            try:
                record = read_record(job) if fut.status == "finished" else None
                got(record if record is not None else fut.result())
            except Exception as e:  # the task failed for good (Dask retried lost workers)
                got(_failure(job, e))
            fut.release()


def _failure(job: TileJob, error: Exception) -> dict[str, Any]:
    """The record of a tile that raised: written like any record, so the run goes on."""
    record = {
        "key": list(job.key), "name": job.name, "buildings": 0, "faces": 0, "content": None,
        "error": f"{type(error).__name__}: {error}", "seconds": None,
    }  # fmt: skip
    write_record(OutputStore(job.out_dir), job.record_rel, record)
    return record


def _write_manifest(
    store: OutputStore, jobs: Sequence[TileJob], result: TiledRun
) -> Path | str:  # fmt: skip
    if not jobs:
        raise PgcadError("nothing to run: the input has no extent")
    first = jobs[0]
    if first.suffix == TILES3D:
        from pgcad.io.tiles3d import Tile, write_tileset

        tiles = [Tile.from_dict(r["tile"]) for r in result.records if r.get("tile")]
        if tiles:
            with store.writing("tileset.json") as path:
                write_tileset(path, tiles, crs=first.crs, origin=first.origin)
    manifest = {
        "generator": "pgcad",
        "input": first.input,
        "crs": first.crs,
        "origin": list(first.origin),
        "grid": {"size": first.grid.size, "halo": first.grid.halo},
        "format": first.suffix,
        "tiles": list(result.records),
        "buildings": result.buildings,
        "failed": [r["name"] for r in result.failed],
        "plan": [job_dict(j)["key"] for j in jobs],
    }
    write_record(store, "manifest.json", manifest)
    return store.local / "manifest.json" if store.local is not None else store.join("manifest.json")
