"""Country scale: tiled runs of the city generator on every core or on a Dask cluster.

:func:`run` cuts the input into square tiles in the output CRS
(:class:`TileGrid`), generates each tile with its halo of context as an independent task
(:class:`TileJob`, :func:`run_tile`), and writes the tiles straight into the output
folder, then ``manifest.json``. ``pgcad city INPUT -o OUT/ --tile-size METRES`` calls it.
An OSM PBF input is read once into a tile cache (:mod:`~pgcad.scale.cache`) from which
each tile reads only its own features.

Examples
--------
>>> import pgcad.data, tempfile
>>> from pgcad.scale import run
>>> with tempfile.TemporaryDirectory() as d:
...     r = run(pgcad.data.demo_path(), d, tile_size=1000.0, workers=0, cache_dir=d)
>>> len(r.records) == len(r.jobs), r.failed
(True, [])
"""

from pgcad.scale.cluster import DEFAULT_HALO, TiledRun, input_bounds, plan, run
from pgcad.scale.grid import TileGrid, TileKey
from pgcad.scale.tiles import TileJob, run_tile, tile_shapes

__all__ = [
    "DEFAULT_HALO",
    "TileGrid",
    "TileJob",
    "TileKey",
    "TiledRun",
    "input_bounds",
    "plan",
    "run",
    "run_tile",
    "tile_shapes",
]
