"""One tile of a tiled run: read the tile and its halo, generate, keep and write its own.

:func:`tile_shapes` and :func:`run_tile` are pure functions of a :class:`TileJob` (the
input, the tile, the recipe, the frame and the options): no global state, so any worker
of any machine can run any tile, a rerun gives the same bytes, and a tile that fails
costs only itself.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pgcad._arrays import none_mask
from pgcad.city.generate import writer_options
from pgcad.city.recipe import City, building_context
from pgcad.crs import WGS84, transformer
from pgcad.errors import PgcadError
from pgcad.heap import bulk_phase
from pgcad.scale.clip import clip_faces, face_boxes
from pgcad.scale.grid import TileGrid, TileKey
from pgcad.scale.store import OutputStore
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType
from pgcad.spatial import box_pairs

__all__ = [
    "BUILDING_KINDS",
    "CACHE_FEATURES",
    "FEATURE_KINDS",
    "TILES3D",
    "TileJob",
    "lonlat_bounds",
    "run_tile",
    "tile_shapes",
]

#: The ``suffix`` of 3D Tiles runs.
TILES3D = "3dtiles"
#: The array file of a tile cache (:mod:`pgcad.scale.cache`): the input's features and
#: every tile's rows of them.
CACHE_FEATURES = "features.arrays"
#: The imported feature kinds that tiles own (by their footprint's centroid); roads
#: (``Kind=Road`` faces) are clipped to the tiles instead (:func:`~pgcad.scale.clip.clip_faces`).
FEATURE_KINDS = ("Building", "BuildingPart", "Block")
#: The feature kinds whose footprints make buildings.
BUILDING_KINDS = ("Building", "BuildingPart")


@dataclass(frozen=True)
class TileJob:
    """Everything one tile needs (picklable; sent to a worker as it is).

    Attributes
    ----------
    input : str
        The input file (any :func:`pgcad.io.read` format that takes ``bbox``).
    key : (int, int)
        The tile.
    grid : TileGrid
        Tile size and halo.
    crs : str
        The output CRS (projected, metres), shared by every tile.
    origin : (3,) float
        World coordinates of the local origin, shared by every tile.
    out_dir : str
        The run's output folder or fsspec URL (:class:`~pgcad.scale.store.OutputStore`);
        the tile writes ``tiles/NAME.SUFFIX`` and ``tiles/NAME.json`` (its record,
        written last) below it.
    suffix : str
        Output format of the tile contents: any :func:`pgcad.io.write` suffix (``".glb"``,
        ``".city.json"``, ``".obj"``, ...), or ``"3dtiles"``: a GLB content per tile with
        its buildings as features, gathered by one ``tileset.json``.
    recipe : str, optional
        A recipe file (default: the built-in recipe).
    options : dict
        Writer options.
    cache : str, optional
        The run's tile cache (:func:`pgcad.scale.cache.build_cache`): the tile takes its
        features from the cache's array file (:data:`CACHE_FEATURES`) instead of reading
        the input (OSM PBF inputs).
    cache_rows : (int, int), optional
        With ``cache``: where the tile's rows are in the cache's ``tile_rows``
        (``start, stop``).

    Examples
    --------
    >>> job = TileJob("in.osm.pbf", (1, -2), TileGrid(500.0, 150.0), "EPSG:32635",
    ...               (386000.0, 6672000.0, 0.0), "/out", ".city.jsonl")
    >>> job.name, job.content_path.as_posix(), job.record_path.name
    ('1_m2', '/out/tiles/1_m2.city.jsonl', '1_m2.json')
    """

    input: str
    key: TileKey
    grid: TileGrid
    crs: str
    origin: tuple[float, float, float]
    out_dir: str
    suffix: str = ".glb"
    recipe: str | None = None
    options: dict[str, Any] = field(default_factory=dict)
    cache: str | None = None
    cache_rows: tuple[int, int] | None = None

    @property
    def name(self) -> str:
        """The tile's name in file names (:meth:`TileGrid.name`)."""
        return TileGrid.name(self.key)

    @property
    def content_rel(self) -> str:
        """The tile's content below the output: ``tiles/NAME.EXT`` (a GLB for 3D Tiles)."""
        ext = ".glb" if self.suffix == TILES3D else self.suffix
        return f"tiles/{self.name}{ext}"

    @property
    def record_rel(self) -> str:
        """The tile's record below the output: ``tiles/NAME.json``."""
        return f"tiles/{self.name}.json"

    @property
    def content_path(self) -> Path:
        """Where the tile's content goes in a local output folder: ``OUT/tiles/NAME.EXT``."""
        return Path(self.out_dir) / self.content_rel

    @property
    def cache_path(self) -> Path | None:
        """The array file of the run's tile cache that holds the tile's features (None:
        read from the input)."""
        return None if self.cache is None else Path(self.cache) / CACHE_FEATURES

    @property
    def record_path(self) -> Path:
        """Where the tile's record goes in a local output folder, after its content:
        ``OUT/tiles/NAME.json``."""
        return Path(self.out_dir) / self.record_rel


def lonlat_bounds(
    crs: str, origin: tuple[float, float, float], local: tuple[float, float, float, float]
) -> tuple[float, float, float, float]:
    """The lon/lat box holding a local-frame rectangle (its edges sampled, so the box
    holds the whole curved outline).

    Examples
    --------
    >>> b = lonlat_bounds("EPSG:32635", (386182.0, 6669884.0, 0.0), (-500, -500, 500, 500))
    >>> [round(v, 3) for v in b]
    [24.941, 60.145, 24.959, 60.155]
    """
    x0, y0, x1, y1 = local
    t = np.linspace(0.0, 1.0, 9)
    xs = np.concatenate([x0 + (x1 - x0) * t, np.full(9, x1), x1 - (x1 - x0) * t, np.full(9, x0)])
    ys = np.concatenate([np.full(9, y0), y0 + (y1 - y0) * t, np.full(9, y1), y1 - (y1 - y0) * t])
    lon, lat = transformer(crs, WGS84).transform(xs + origin[0], ys + origin[1])
    return (float(np.min(lon)), float(np.min(lat)), float(np.max(lon)), float(np.max(lat)))


def _owned_and_needed(
    shapes: ShapeList, grid: TileGrid, key: TileKey, reach: float | None
) -> tuple[set[Any], ShapeList]:
    """The ids of the features the tile owns, and the shapes to build.

    A feature (its faces labelled ``Kind`` in :data:`FEATURE_KINDS`, one ``Id``) is owned
    when its footprint's centroid, area-weighted over all its faces, lies in the tile.
    With ``reach`` (a recipe's :func:`~pgcad.city.recipe.building_context`), the shapes
    to build leave out the building footprints (``Kind`` in :data:`BUILDING_KINDS`) the
    tile neither owns nor needs: those whose box lies farther than ``reach`` from every
    owned footprint's box (a feature of several faces is kept or dropped whole). The
    owned buildings then come out the same whether the others are built or not, and the
    others stay in the model as its context. One pass over the labels serves both.
    """
    kinds = np.asarray(shapes.label_values("Kind"), dtype=object)
    at = np.flatnonzero((shapes.types == int(ShapeType.FACE)) & np.isin(kinds, FEATURE_KINDS))
    if not len(at):
        return set(), shapes
    faces = shapes[at]
    ids = np.asarray(faces.label_values("Id"), dtype=object).astype(str)
    m = shapes.model
    area = m.f_area.view()[faces.indices]
    cxy = m.f_centroid.view()[faces.indices][:, :2]
    uid, inv = np.unique(ids, return_inverse=True)
    inv = inv.reshape(-1)
    w = np.bincount(inv, weights=area, minlength=len(uid))
    w = np.where(w > 0, w, 1.0)
    cx = np.bincount(inv, weights=area * cxy[:, 0], minlength=len(uid)) / w
    cy = np.bincount(inv, weights=area * cxy[:, 1], minlength=len(uid)) / w
    owned = (grid.keys_of(np.stack([cx, cy], 1)) == np.asarray(key)).all(axis=1)
    owned_ids = set(uid[owned].tolist())
    footprint = np.isin(kinds[at], BUILDING_KINDS)
    if reach is None or not footprint.any():
        return owned_ids, shapes
    rows = np.flatnonzero(footprint)  # positions in ``at`` of the building footprints
    mine = owned[inv[rows]]
    keep = owned.copy()  # per feature id: built
    if mine.any() and not mine.all():
        boxes = face_boxes(faces[rows])
        grown = boxes[mine] + np.array([-reach, -reach, reach, reach])
        others = rows[~mine]
        near, _owner = box_pairs(boxes[~mine], grown)
        keep[inv[others[near]]] = True
    drop = np.zeros(len(shapes), dtype=bool)
    drop[at[rows]] = ~keep[inv[rows]]
    return owned_ids, (shapes[~drop] if drop.any() else shapes)


def tile_shapes(job: TileJob) -> ShapeList:
    """Generate one tile: read the tile plus its halo, run the recipe on it, and return
    the output shapes of the features the tile owns.

    A feature (building, part, block) is owned by the tile holding the area-weighted
    centroid of its footprint, so every feature is output by exactly one tile, whole, and
    was generated with all its context within the halo around it. The recipe runs over
    everything read, or, when it declares how far it looks from one building at another
    (:func:`~pgcad.city.recipe.building_context`), over all but the buildings farther
    than that from the owned ones (they stay in the model as context). Road surfaces are cut
    at the tile's edges instead (:func:`~pgcad.scale.clip.clip_faces`): each tile writes
    the pieces inside it, labelled with their road's ``Id`` and ``ClippedTo``.

    Examples
    --------
    >>> import pgcad.data
    >>> job = TileJob(str(pgcad.data.demo_path()), (0, 0), TileGrid(200.0, 150.0),
    ...               "EPSG:32635", (386182.0, 6672600.0, 0.0), "unused")
    >>> shapes = tile_shapes(job)
    >>> len(shapes) > 0, shapes.model.crs
    (True, 'EPSG:32635')
    """
    return _generate(job)[0]


def _generate(job: TileJob) -> tuple[ShapeList, City | None]:
    import pgcad.io
    from pgcad.city import generate, load_recipe

    bbox = lonlat_bounds(job.crs, job.origin, job.grid.read_bounds(job.key))
    opts: dict[str, Any] = {}
    if job.cache_path is not None:  # the tile's own features, from the input read once
        opts["extract"] = _cached_features(job.cache_path, job.cache_rows)
        opts["checks"] = False  # the tile's import report is dropped: no report-only work
    shapes = pgcad.io.read(job.input, bbox=bbox, crs=job.crs, origin=list(job.origin), **opts)
    recipe = load_recipe(job.recipe)
    owned, needed = _owned_and_needed(shapes, job.grid, job.key, building_context(recipe))
    rect = job.grid.bounds(job.key)
    if not owned and not _meets(shapes.labeled(Kind="Road").of_type(ShapeType.FACE), rect):
        empty = ShapeList.from_arrays(shapes.model, np.zeros(0, np.int8), np.zeros(0, np.int64))
        return empty, None
    city = generate(needed, recipe)
    out = city.shapes
    v = out.label_values_many(["BuildingId", "Id", "Kind"])
    bid = np.asarray(v["BuildingId"], dtype=object)
    ident = np.where(none_mask(bid), np.asarray(v["Id"], dtype=object), bid).tolist()
    is_road = (np.asarray(v["Kind"], dtype=object) == "Road") & (out.types == int(ShapeType.FACE))
    owned_text = {str(i) for i in owned}  # (ids compared as text, whatever their type)
    mine = np.fromiter((str(i) in owned_text for i in ident), bool, len(ident)) & ~is_road
    roads = clip_faces(out[is_road], rect, job.name)
    return ShapeList.concat([out[mine], roads], model=out.model), city


def _cached_features(path: Path, rows: tuple[int, int] | None) -> dict[str, Any]:
    """The extract of a tile's rows ``rows`` (``start, stop`` in ``tile_rows``) of the
    cache's array file ``path``."""
    from pgcad.io.arrayfile import map_arrays
    from pgcad.io.osm.stored import take_stored

    if rows is None:
        raise PgcadError(f"a tile of the cache {str(path.parent)!r} without its rows")
    with map_arrays(path) as m:
        if "tile_rows" not in m:
            raise PgcadError(f"{str(path)!r} is not a tile cache (no tile_rows)")
        return take_stored(m, m["tile_rows"][rows[0] : rows[1]])


def _meets(faces: ShapeList, rect: tuple[float, float, float, float]) -> bool:
    """Whether some face's box overlaps ``rect`` with some area."""
    b = face_boxes(faces)
    x0, y0, x1, y1 = rect
    return bool(((b[:, 2] > x0) & (b[:, 0] < x1) & (b[:, 3] > y0) & (b[:, 1] < y1)).any())


def run_tile(job: TileJob) -> dict[str, Any]:
    """Generate and write one tile; return (and write, last) its record.

    The content goes to ``job.content_path`` and the record to ``job.record_path``, both
    atomically, the record after the content: a tile with a record is complete. A tile
    whose data is broken (a pgcad error) is reported in its record (``"error"``) and
    writes no content.

    Returns
    -------
    dict
        ``key``, ``name``, ``features`` (owned buildings and other features written),
        ``faces``, ``content`` (path relative to the output folder, or None), ``seconds``,
        ``error`` (or None).

    Examples
    --------
    >>> import pgcad.data, tempfile
    >>> d = tempfile.mkdtemp()
    >>> job = TileJob(str(pgcad.data.demo_path()), (0, 0), TileGrid(200.0, 150.0),
    ...               "EPSG:32635", (386182.0, 6672600.0, 0.0), d)
    >>> r = run_tile(job)
    >>> r["content"], r["error"], r["buildings"] > 0, job.record_path.is_file()
    ('tiles/0_0.glb', None, True, True)
    """
    import pgcad.io

    t0 = time.perf_counter()
    store = OutputStore(job.out_dir)
    record: dict[str, Any] = {"key": list(job.key), "name": job.name, "error": None}
    try:
        with bulk_phase():  # fewer full garbage collections
            shapes, city = _generate(job)
            faces = shapes.unfold(ShapeType.FACE)
            ids = np.asarray(shapes.label_values("BuildingId"), dtype=object)
            record["buildings"] = len({b for b in ids.tolist() if b is not None})
            record["faces"] = len(faces)
            record["content"] = None
            if len(shapes):
                uri = job.content_rel
                with store.writing(uri) as target:
                    if job.suffix == TILES3D:
                        from pgcad.io.tiles3d import write_tile

                        group_by = city.group_by if city is not None else None
                        # positions through the checked fit of the frame map (within
                        # FIT_TOLERANCE of pyproj's, deterministic): 0.86x the write
                        tile = write_tile(target, shapes, uri=uri, group_by=group_by,
                                          exact=False)  # fmt: skip
                        record["tile"] = tile.as_dict()
                    else:
                        assert city is not None
                        opts = writer_options(city, target, job.options)
                        pgcad.io.write(target, shapes, **opts)
                record["content"] = uri
    except PgcadError as e:
        record.pop("tile", None)
        record.update(buildings=0, faces=0, content=None, error=f"{type(e).__name__}: {e}")
    record["seconds"] = round(time.perf_counter() - t0, 3)
    write_record(store, job.record_rel, record)
    return record


def write_record(store: OutputStore, rel: str, record: dict[str, Any]) -> None:
    """Write a JSON record atomically (sorted keys: the same record gives the same bytes)."""
    store.write_text(rel, json.dumps(record, sort_keys=True, indent=1) + "\n")


def read_record(job: TileJob) -> dict[str, Any] | None:
    """The record of a completed tile (its content present), or None."""
    store = OutputStore(job.out_dir)
    text = store.read_text(job.record_rel)
    try:
        record = json.loads(text) if text is not None else None
    except ValueError:
        return None
    if not isinstance(record, dict):
        return None
    content = record.get("content")
    if content is not None and not store.exists(str(content)):
        return None
    return record


def job_dict(job: TileJob) -> dict[str, Any]:
    """A job as plain data (for the manifest)."""
    d = asdict(job)
    d["grid"] = {"size": job.grid.size, "halo": job.grid.halo}
    return d
