"""The city generator: imported GIS shapes in, a labelled, textured 3D city out.

``generate(shapes, recipe=None)`` runs a recipe (the default one, a Python file path,
or a callable ``recipe(shapes, city)``) and returns the :class:`City` it built, with
timings. ``run(input, output, ...)`` is the whole job: import, generate, export; the
``pgcad city`` command calls it.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pgcad.city.recipe import City, Recipe, load_recipe_file
from pgcad.city.recipes.default import recipe as default_recipe
from pgcad.errors import PgcadError
from pgcad.geometry import face_corners
from pgcad.heap import bulk_phase
from pgcad.io.report import ImportReport
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = [
    "DEMO_CENTRE",
    "TABLE1_HECTARES",
    "CityResult",
    "generate",
    "load_recipe",
    "run",
    "same_file",
    "square_bbox",
    "table",
    "writer_options",
]

#: Lon/lat centre of the embedded Helsinki extract: the Table 1 cuts are squares around it.
DEMO_CENTRE = (24.944298, 60.171631)
#: The areas of the paper's Table 1 rows, hectares.
TABLE1_HECTARES = (1, 5, 10, 100)


def load_recipe(recipe: str | Path | Recipe | None) -> Recipe:
    """The recipe to run: the default one (None), a callable, or ``recipe`` from a file.

    Raises
    ------
    RecipeError
        For a file that cannot be used (see :func:`pgcad.city.recipe.load_recipe_file`).

    Examples
    --------
    >>> load_recipe(None).__module__
    'pgcad.city.recipes.default'
    """
    if recipe is None:
        return default_recipe
    if callable(recipe):
        return recipe
    return load_recipe_file(recipe)


def generate(
    shapes: ShapeList,
    recipe: str | Path | Recipe | None = None,
    *,
    progress: Callable[[str], None] | None = None,
    city: City | None = None,
) -> City:
    """Run a recipe over imported shapes and return the :class:`City` it built.

    Parameters
    ----------
    shapes : ShapeList
        The imported shapes; their model's ``meta["import_report"]`` becomes the
        city's report.
    recipe : str, Path or Recipe, optional
        The default recipe, a Python file defining ``recipe(shapes, city)``, or a callable.
    progress : callable, optional
        Called with each step name.
    city : City, optional
        The city to build into (default a new one).

    Returns
    -------
    City

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> with pgcad.Model():
    ...     fp = faces_from_polygons([shapely.box(0, 0, 10, 8)], labels=[
    ...         {"Kind": "Building", "Id": "way/1", "building": "yes", "height": "9"}])
    ...     city = generate(fp)
    >>> round(float(city.groups["buildings"].volumes.sum()), 6)
    720.0
    """
    fn = load_recipe(recipe)
    if city is None:
        city = City(model=shapes.model, progress=progress)
    rep = shapes.model.meta.get("import_report")
    if isinstance(rep, ImportReport):
        city.report = rep
    fn(shapes, city)
    return city


@dataclass
class CityResult:
    """Figures of one run (the columns of the paper's Table 1).

    Examples
    --------
    >>> r = CityResult(area_ha=1.0, load_s=0.1, generate_s=0.25, export_s=0.05, base_entities=40,
    ...                faces=900, vertices=2000, buildings=30, output=None)
    >>> round(r.total_s, 3)
    0.4
    """

    area_ha: float
    load_s: float
    generate_s: float
    export_s: float
    base_entities: int
    faces: int
    vertices: int
    buildings: int
    output: Path | None

    @property
    def total_s(self) -> float:
        """Seconds of the whole run: loading, generation and export."""
        return self.load_s + self.generate_s + self.export_s


def table(rows: Sequence[tuple[str, CityResult]]) -> str:
    """The paper's Table 1 for some runs, as text.

    Examples
    --------
    >>> r = CityResult(area_ha=1.0, load_s=0.1, generate_s=0.25, export_s=0.05, base_entities=40,
    ...                faces=900, vertices=2000, buildings=30, output=None)
    >>> print(table([("1 ha", r)]))  # doctest: +NORMALIZE_WHITESPACE
    case  area (ha)  total (ms)  loading (ms)  generation (ms)  export (ms)  base entities
    buildings  faces  vertices
    1 ha  1.0  400  100  250  50  40  30  900  2000
    """
    head = (
        "case",
        "area (ha)",
        "total (ms)",
        "loading (ms)",
        "generation (ms)",
        "export (ms)",
        "base entities",
        "buildings",
        "faces",
        "vertices",
    )
    lines = ["  ".join(f"{h:>15}" for h in head)]
    for name, r in rows:
        vals = (
            name,
            f"{r.area_ha:.1f}",
            f"{r.total_s * 1e3:.0f}",
            f"{r.load_s * 1e3:.0f}",
            f"{r.generate_s * 1e3:.0f}",
            f"{r.export_s * 1e3:.0f}",
            r.base_entities,
            r.buildings,
            r.faces,
            r.vertices,
        )
        lines.append("  ".join(f"{v!s:>15}" for v in vals))
    return "\n".join(lines)


def _area_ha(shapes: ShapeList) -> float:
    if not len(shapes):
        return 0.0
    lo, hi = shapes.bbox
    return float((hi[0] - lo[0]) * (hi[1] - lo[1]) / 1e4)


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    """Whether two paths name the same file: after resolving ``..`` and symlinks, or
    (when both exist) the same inode, which also catches hard links and other spellings
    on case-insensitive file systems.

    Examples
    --------
    >>> same_file("a/../x.glb", "x.glb"), same_file("x.glb", "y.glb")
    (True, False)
    """
    pa, pb = Path(a).expanduser(), Path(b).expanduser()
    if pa.resolve() == pb.resolve():
        return True
    try:
        return os.path.samefile(pa, pb)
    except OSError:
        return False


def square_bbox(centre: Sequence[float], hectares: float) -> tuple[float, float, float, float]:
    """A lon/lat box of ``hectares`` (a square, on a sphere of 6,371 km) around ``centre``.

    Examples
    --------
    >>> [round(v, 5) for v in square_bbox((24.94, 60.17), 1)]
    [24.939, 60.16955, 24.941, 60.17045]
    """
    lon, lat = float(centre[0]), float(centre[1])
    half = math.sqrt(hectares * 1e4) / 2
    dlat = half / 111_320.0
    dlon = half / (111_320.0 * math.cos(math.radians(lat)))
    return (lon - dlon, lat - dlat, lon + dlon, lat + dlat)


def writer_options(
    city: City, output: str | Path, export_options: dict[str, Any] | None = None
) -> dict[str, Any]:
    """The writer options of a city's output: for glTF one mesh (a primitive per
    material) in which every feature (each building, road and block of the default
    recipe: the recipe's ``group_by``) carries its labels, a few draw calls for a whole
    city; then ``export_options`` over these defaults.

    Examples
    --------
    >>> import pgcad
    >>> city = City(pgcad.Model())
    >>> city.plan("walls", group_by="BuildingId")
    >>> writer_options(city, "x.glb"), writer_options(city, "x.obj", {"a": 1})
    ({'merge': True, 'group_by': 'BuildingId'}, {'a': 1})
    """
    opts: dict[str, Any] = {}
    if str(output).lower().endswith((".glb", ".gltf")):
        opts["merge"] = True
        if city.group_by is not None:
            opts["group_by"] = city.group_by
    opts.update(export_options or {})
    return opts


def run(
    input: str | Path,
    output: str | Path | None,
    *,
    recipe: str | Path | Recipe | None = None,
    bbox: Sequence[float] | None = None,
    crs: Any = None,
    progress: bool = False,
    export_options: dict[str, Any] | None = None,
) -> tuple[City, CityResult]:
    """Import ``input``, generate the city, write ``output`` (any pgcad.io format).

    Parameters
    ----------
    input : str or Path
        A GIS file :func:`pgcad.io.read` reads (OSM PBF/XML, GeoPackage, GeoJSON, ...).
    output : str or Path or None
        The file to write (format from the suffix), or None to write nothing. Never the
        input itself.
    recipe : str, Path or Recipe, optional
        See :func:`generate`.
    bbox : (4,) float, optional
        Only features intersecting this lon/lat box ``(minlon, minlat, maxlon, maxlat)``.
    crs : str, optional
        The world CRS of the model (``"EPSG:XXXX"``, projected, metres) instead of the
        default frame (see :func:`pgcad.crs.local_frame`).
    progress : bool
        Show a progress bar on a terminal.
    export_options : dict, optional
        Options for the writer, over the defaults: for glTF ``merge=True`` and the
        recipe's ``group_by`` (:meth:`City.plan`), e.g. ``{"merge": False}`` for a node
        per building or ``{"center": False}``.

    Returns
    -------
    (City, CityResult)
        ``CityResult.output`` is None when nothing was written (no output, or no shapes).

    Raises
    ------
    PgcadError
        If ``output`` is ``input``; import and export errors (``pgcad.io.FormatError``).

    Examples
    --------
    >>> import pgcad.data
    >>> city, r = run(pgcad.data.demo_path(), None, bbox=square_bbox(DEMO_CENTRE, 1))
    >>> r.buildings > 0, r.output is None, city.shapes.model.crs
    (True, True, 'EPSG:32635')
    """
    import pgcad.io

    if output is not None and same_file(input, output):
        raise PgcadError(f"refusing to overwrite the input {str(input)!r} with the output")
    say = _Progress(enabled=progress)
    t0 = time.perf_counter()
    kw: dict[str, Any] = {}
    if bbox is not None:
        kw["bbox"] = tuple(bbox)
    if crs is not None:
        kw["crs"] = crs
    with bulk_phase():  # fewer full garbage collections over the growing heap
        shapes = pgcad.io.read(input, **kw)
        t1 = time.perf_counter()
        say("loaded")
        city = City(model=shapes.model, progress=say)
        say.city = city
        generate(shapes, recipe, city=city)
        t2 = time.perf_counter()
        out_shapes = city.shapes
        path = None
        if output is not None and len(out_shapes):
            # glTF: one mesh (a primitive per material) in which every feature (e.g. every
            # building, road and block of the default recipe) carries its labels: a few
            # draw calls for a whole city
            opts = writer_options(city, output, export_options)
            path = pgcad.io.write(output, out_shapes, **opts)
    t3 = time.perf_counter()
    say("exported")
    faces = out_shapes.unfold(ShapeType.FACE)
    result = CityResult(
        area_ha=_area_ha(shapes),
        load_s=t1 - t0,
        generate_s=t2 - t1,
        export_s=t3 - t2,
        base_entities=len(shapes),
        faces=len(faces),
        vertices=_vertex_count(faces),
        buildings=len(city.groups.get("buildings", ())),
        output=path,
    )
    return city, result


def _vertex_count(faces: ShapeList) -> int:
    """How many distinct vertices ``faces`` use (``len(faces.unfold(VERTEX))``, counted
    on a mask over the model's vertices instead of listing them in order)."""
    if not len(faces):
        return 0
    m = faces.model
    seen = np.zeros(m.count(ShapeType.VERTEX), dtype=bool)
    seen[face_corners(m, faces.indices)[0]] = True
    return int(np.count_nonzero(seen))


class _Progress:
    """A one-line progress display on stderr (only when enabled and a terminal); the
    steps between loading and export are those the recipe announced (:meth:`City.plan`)."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.t0 = time.perf_counter()
        self.i = 0
        self.city: City | None = None

    @property
    def steps(self) -> tuple[str, ...]:
        planned = self.city.steps if self.city is not None else ()
        return ("loaded", *planned, "exported")

    def __call__(self, name: str) -> None:
        if not self.enabled:
            return
        self.i += 1
        n = len(self.steps)
        done = min(self.i, n)
        bar = "#" * done + "." * (n - done)
        end = "\n" if name == "exported" else ""
        sys.stderr.write(f"\r[{bar}] {name:<12} {time.perf_counter() - self.t0:6.2f} s{end}")
        sys.stderr.flush()
