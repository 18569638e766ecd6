"""What a city recipe sees: the :class:`City` it fills, the :class:`Recipe` protocol, and
the loading of recipe files.

This module sits below the recipes (``pgcad.city.recipes.*`` import it) and knows none
of them; :mod:`pgcad.city.generate` picks the default recipe and runs it.
"""

from __future__ import annotations

import importlib.util
import math
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from pgcad.errors import PgcadError
from pgcad.io.report import ImportReport
from pgcad.labels import values_codes
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["City", "Recipe", "RecipeError", "building_context", "load_recipe_file"]


class Recipe(Protocol):
    """A city recipe: a callable ``recipe(shapes, city)`` that builds into ``city``.

    ``shapes`` are the imported shapes (faces labelled ``Kind=Building/BuildingPart/
    Road/Block`` with their source tags); the recipe registers what it builds with
    :meth:`City.add` and may announce its steps and feature grouping with
    :meth:`City.plan`. Its return value is ignored.

    Examples
    --------
    >>> def boxes(shapes: ShapeList, city: City) -> None:
    ...     city.add("all", shapes)
    >>> r: Recipe = boxes
    """

    def __call__(self, shapes: ShapeList, city: City, /) -> object:
        """Build the city from ``shapes`` into ``city``."""


class RecipeError(PgcadError, ValueError):
    """A recipe file cannot be used: missing, not Python, or without ``recipe``.

    Examples
    --------
    >>> import os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "broken.py")
    >>> _ = open(p, "w").write("def recipe(shapes, city)\\n")
    >>> try:
    ...     load_recipe_file(p)
    ... except RecipeError as e:
    ...     print(str(e).endswith("broken.py' line 1: expected ':'"))
    True
    """


@dataclass
class City:
    """What a recipe builds: named groups of shapes, timings of its steps, a report.

    Recipes call :meth:`plan` to name their steps and how an export groups shapes into
    features, :meth:`add` to register output groups (``"buildings"``, ``"roofs"``,
    ``"roads"``, ...), :meth:`step` to time their stages, and :meth:`roofs` to roof
    top faces by their ``RoofShape`` labels.

    Attributes
    ----------
    model : pgcad.Model
        The model the shapes live in.
    groups : dict of str to ShapeList
        The registered output groups, in order.
    timings : dict of str to float
        Seconds per step name.
    report : ImportReport
        The import report, which the recipe extends.
    steps : tuple of str
        The step names the recipe announced (:meth:`plan`), for progress displays.
    group_by : str or None
        The label key whose equal values make one exported feature (e.g. one glTF
        feature per building), or None: one feature per shape.

    Examples
    --------
    >>> import pgcad, shapely
    >>> from pgcad.build import faces_from_polygons
    >>> with pgcad.Model() as m:
    ...     city = City(m)
    ...     city.plan("boxes", group_by="Id")
    ...     _ = city.add("boxes", faces_from_polygons([shapely.box(0, 0, 1, 1)]))
    ...     city.step("boxes")
    >>> city.steps, city.group_by, len(city.shapes), list(city.timings)
    (('boxes',), 'Id', 1, ['boxes'])
    """

    model: Any
    groups: dict[str, ShapeList] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    report: ImportReport = field(default_factory=ImportReport)
    progress: Callable[[str], None] | None = None
    steps: tuple[str, ...] = ()
    group_by: str | None = None
    _t: float = field(default_factory=time.perf_counter)

    def plan(self, *steps: str, group_by: str | None = None) -> None:
        """Announce the names of the recipe's steps (in the order of its :meth:`step`
        calls) and the label key that groups exported shapes into features.

        Examples
        --------
        >>> import pgcad
        >>> city = City(pgcad.Model())
        >>> city.plan("footprints", "walls", "roofs", group_by="BuildingId")
        >>> city.steps, city.group_by
        (('footprints', 'walls', 'roofs'), 'BuildingId')
        """
        self.steps = tuple(str(s) for s in steps)
        self.group_by = group_by

    def add(self, name: str, shapes: ShapeList) -> ShapeList:
        """Register shapes under a group name (appends to an existing group); returns them.

        Examples
        --------
        >>> import pgcad, shapely
        >>> from pgcad.build import faces_from_polygons
        >>> with pgcad.Model() as m:
        ...     city = City(m)
        ...     a = city.add("lots", faces_from_polygons([shapely.box(0, 0, 1, 1)]))
        ...     _ = city.add("lots", faces_from_polygons([shapely.box(2, 0, 3, 1)]))
        >>> len(a), len(city.groups["lots"])
        (1, 2)
        """
        self.groups[name] = self.groups[name] + shapes if name in self.groups else shapes
        return shapes

    def step(self, name: str) -> None:
        """Record the time since the previous step under ``name``.

        Examples
        --------
        >>> import pgcad
        >>> city = City(pgcad.Model())
        >>> city.step("load"); city.step("walls")
        >>> list(city.timings), all(t >= 0 for t in city.timings.values())
        (['load', 'walls'], True)
        """
        now = time.perf_counter()
        self.timings[name] = self.timings.get(name, 0.0) + now - self._t
        self._t = now
        if self.progress:
            self.progress(name)

    def roofs(self, tops: ShapeList, tag: str = "Roof") -> ShapeList:
        """Roof the given top faces from their labels ``RoofShape``, ``RoofHeight``,
        ``roof:direction``, ``roof:orientation``; flat roofs keep the top face. Where the
        data gives no orientation or direction, the roof takes it from its context
        (``Roof(orientation="auto")``: gable ends on shared walls, ridges parallel to the
        street). The roof shells go into the ``roofs`` group and are returned.

        Examples
        --------
        >>> import pgcad, shapely
        >>> from pgcad.build import faces_from_polygons
        >>> with pgcad.Model() as m:
        ...     city = City(m)
        ...     lots = faces_from_polygons([shapely.box(0, 0, 10, 6)])
        ...     out = pgcad.FaceExtrusion("Walls", lots).set_value(3.0).apply()
        ...     shell = out.of_type(pgcad.ShapeType.SHELL).first
        ...     tops = shell.faces.labeled(Location="Top")
        ...     _ = tops.add_label({"RoofShape": "gabled", "RoofHeight": 2.0})
        ...     roofs = city.roofs(tops)
        >>> len(roofs), round(float(roofs.volumes[0]), 6), len(city.groups["roofs"])
        (1, 60.0, 1)
        """
        from pgcad.crs import grid_north
        from pgcad.io.osm.semantics import parse_direction
        from pgcad.ops.base import PerShape
        from pgcad.ops.roof import Roof, RoofConstruction
        from pgcad.query import F

        # Parameters of all roofs read column-wise; one Roof value per face, no callable.
        keys = ["RoofShape", "RoofHeight", "roof:direction", "roof:orientation"]
        values = tops.label_values_many(keys)  # the tops' label batches located once
        kinds = np.asarray(values["RoofShape"], dtype=object)
        heights = np.asarray(values["RoofHeight"], dtype=float)
        directions = np.asarray(values["roof:direction"], dtype=object)
        orientations = np.asarray(values["roof:orientation"], dtype=object)
        # roof:direction is a compass bearing; the frame's +y is grid north
        north = grid_north(self.model.crs, self.model.origin) if self.model.crs else 0.0
        # the roofs to build: RoofShape a string other than "flat" (decided once per
        # distinct value: the values as codes); the others are not operated (see the
        # condition)
        shape_codes, shapes = values_codes(
            self.model.labels, tops.types, tops.indices, ["RoofShape"]
        )["RoofShape"]
        built = np.array([isinstance(v, str) and v != "flat" for v in shapes] + [False])
        roofs: list[Roof | None] = [None] * len(tops)
        made: dict[tuple[Any, ...], Roof] = {}  # Roof values are immutable: share equal ones
        kinds_l, heights_l = kinds.tolist(), heights.tolist()
        directions_l, orientations_l = directions.tolist(), orientations.tolist()
        for i in np.flatnonzero(built[shape_codes]).tolist():
            kind, h, d, o = kinds_l[i], heights_l[i], directions_l[i], orientations_l[i]
            # absent values come as None or NaN; NaN would never match a key
            h = h if h == h and h > 0 else None
            d = d if d == d else None
            o = o if o == o else None
            key = (kind, h, d, o)
            r = made.get(key)
            if r is None:
                r = made[key] = Roof(
                    kind,
                    height=h,
                    direction=_grid_bearing(parse_direction(d)[0], north),
                    orientation=o if o in ("along", "across") else "auto",
                )
            roofs[i] = r
        op = RoofConstruction(tag, tops).set_condition(
            (F.label("RoofShape") != "flat") & F.label("RoofShape").exists()
        )
        out = op.set_value(PerShape(roofs)).apply().of_type(ShapeType.SHELL)
        return self.add("roofs", out)

    @property
    def shapes(self) -> ShapeList:
        """Every registered shape, group after group."""
        return ShapeList.concat(self.groups.values(), model=self.model)


def _grid_bearing(bearing: float | None, north: float) -> float | None:
    """A compass bearing (degrees) as a bearing from the grid's +y axis."""
    return None if bearing is None else (bearing + north) % 360.0


def load_recipe_file(path: str | Path) -> Recipe:
    """The function ``recipe`` of a Python file.

    Parameters
    ----------
    path : str or Path
        A Python file defining ``recipe(shapes, city)``.

    Returns
    -------
    Recipe

    Raises
    ------
    RecipeError
        If the file is missing, does not compile or fails while loading (the message
        names the file and line), or defines no callable ``recipe``.

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "mine.py")
    >>> _ = open(p, "w").write("def recipe(shapes, city):\\n    city.add('all', shapes)\\n")
    >>> load_recipe_file(p).__name__
    'recipe'
    >>> _ = open(p, "w").write("def build(shapes, city): pass\\n")
    >>> load_recipe_file(p)
    Traceback (most recent call last):
    ...
    pgcad.city.recipe.RecipeError: recipe file '...mine.py' defines no function recipe(shapes, city)
    """
    p = Path(path)
    if not p.is_file():
        raise RecipeError(f"recipe file {str(p)!r} does not exist")
    spec = importlib.util.spec_from_file_location(f"pgcad_recipe_{p.stem}", p)
    if spec is None or spec.loader is None:
        raise RecipeError(f"recipe file {str(p)!r} is not a Python file")
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except SyntaxError as e:
        raise RecipeError(f"recipe file {str(p)!r} line {e.lineno}: {e.msg}") from e
    except Exception as e:
        line = next(
            (f.lineno for f in reversed(traceback.extract_tb(e.__traceback__)) if f.filename
             == str(p)), None
        )  # fmt: skip
        at = f" line {line}" if line else ""
        raise RecipeError(
            f"recipe file {str(p)!r}{at} failed to load: {type(e).__name__}: {e}"
        ) from e
    fn = getattr(module, "recipe", None)
    if not callable(fn):
        raise RecipeError(f"recipe file {str(p)!r} defines no function recipe(shapes, city)")
    return fn  # type: ignore[no-any-return]


def building_context(recipe: Recipe) -> float | None:
    """How far, in metres, a recipe looks from one building at another, if it says so.

    A recipe declares it with a module-level ``BUILDING_CONTEXT`` (a number >= 0) beside
    its function: no step that builds a building reads the footprints or shapes of other
    buildings farther away than that (box to box, in plan) except as the model's
    context. A tiled run (:mod:`pgcad.scale`) then runs the recipe over the buildings a
    tile owns and their neighbours within that distance only, not over every building of
    its halo; the other buildings it read stay in the model, so steps that look at the
    model's buildings (the roofs' orientation) see the same ones. Without a declaration
    (None) every building read is built.

    Examples
    --------
    >>> from pgcad.city.recipes import default
    >>> building_context(default.recipe)
    10.0
    >>> building_context(lambda shapes, city: None) is None
    True
    """
    value = getattr(recipe, "__globals__", {}).get("BUILDING_CONTEXT")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    if not math.isfinite(value) or value < 0:
        raise RecipeError(f"BUILDING_CONTEXT {value!r}: must be a number of metres >= 0")
    return float(value)
