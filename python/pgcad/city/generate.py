"""The city generator: imported GIS shapes in, a labelled, textured 3D city out.

``generate(shapes, recipe=None)`` runs a recipe (the default one, a Python file path,
or a callable ``recipe(shapes, city)``) and returns the :class:`City` it built, with
timings. ``run(input, output, ...)`` is the whole job: import, generate, export; the
``pgcad city`` command calls it.
"""

from __future__ import annotations

import importlib.util
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pgcad.io.report import ImportReport
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = ["City", "CityResult", "generate", "load_recipe", "run", "table"]

Recipe = Callable[[ShapeList, "City"], Any]


@dataclass
class City:
    """What a recipe builds: named groups of shapes, timings of its steps, a report.

    Recipes call :meth:`add` to register output groups (``"buildings"``, ``"roofs"``,
    ``"roads"``, ...), :meth:`step` to time their stages, and :meth:`roofs` to roof
    top faces by their ``RoofShape`` labels.
    """

    model: Any
    groups: dict[str, ShapeList] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    report: ImportReport = field(default_factory=ImportReport)
    progress: Callable[[str], None] | None = None
    _t: float = field(default_factory=time.perf_counter)

    def add(self, name: str, shapes: ShapeList) -> ShapeList:
        """Register shapes under a group name (appends to an existing group)."""
        self.groups[name] = self.groups[name] + shapes if name in self.groups else shapes
        return shapes

    def step(self, name: str) -> None:
        """Record the time since the previous step under ``name``."""
        now = time.perf_counter()
        self.timings[name] = self.timings.get(name, 0.0) + now - self._t
        self._t = now
        if self.progress:
            self.progress(name)

    def roofs(self, tops: ShapeList, tag: str = "Roof") -> ShapeList:
        """Roof the given top faces from their labels ``RoofShape``, ``RoofHeight``,
        ``roof:direction``, ``roof:orientation``; flat roofs keep the top face. The roof
        shells go into the ``roofs`` group and are returned."""
        try:
            from pgcad.ops.roof import Roof, RoofConstruction
        except ImportError:  # pragma: no cover - roofs not available
            self.report.note("roofs unavailable", "pgcad.ops.roof is missing: flat roofs")
            return ShapeList._from_arrays(self.model, np.zeros(0, np.int8), np.zeros(0, np.int64))
        from pgcad.city.semantics import parse_direction
        from pgcad.ops.base import PerShape
        from pgcad.query import F

        # Parameters of all roofs read column-wise; one Roof value per face, no callable.
        kinds = np.asarray(tops.label_values("RoofShape"), dtype=object)
        heights = np.asarray(tops.label_values("RoofHeight"), dtype=float)
        directions = np.asarray(tops.label_values("roof:direction"), dtype=object)
        orientations = np.asarray(tops.label_values("roof:orientation"), dtype=object)
        roofs: list[Roof | None] = []
        made: dict[tuple[Any, ...], Roof] = {}  # Roof values are immutable: share equal ones
        for key in zip(
            kinds.tolist(),
            heights.tolist(),
            directions.tolist(),
            orientations.tolist(),
            strict=True,
        ):
            kind, h, d, o = key
            if not isinstance(kind, str) or kind == "flat":
                roofs.append(None)  # not operated (see the condition)
                continue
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
                    direction=parse_direction(d)[0] if d is not None else None,
                    orientation=o if o in ("along", "across") else None,
                )
            roofs.append(r)
        op = RoofConstruction(tag, tops).set_condition(
            (F.label("RoofShape") != "flat") & F.label("RoofShape").exists()
        )
        out = op.set_value(PerShape(roofs)).apply().of_type(ShapeType.SHELL)
        return self.add("roofs", out)

    @property
    def shapes(self) -> ShapeList:
        """Every registered shape, group after group."""
        return ShapeList.concat(self.groups.values(), model=self.model)


def load_recipe(recipe: str | Path | Recipe | None) -> Recipe:
    """The recipe function: the default one, a callable, or ``recipe`` from a Python file."""
    if recipe is None:
        from pgcad.city.recipes.default import recipe as default

        return default
    if callable(recipe):
        return recipe
    path = Path(recipe)
    if not path.is_file():
        raise FileNotFoundError(f"recipe file {str(path)!r} does not exist")
    spec = importlib.util.spec_from_file_location(f"pgcad_recipe_{path.stem}", path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load recipe {str(path)!r}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    fn = getattr(module, "recipe", None)
    if not callable(fn):
        raise AttributeError(f"recipe file {str(path)!r} defines no function recipe(shapes, city)")
    return fn  # type: ignore[no-any-return]


def generate(
    shapes: ShapeList,
    recipe: str | Path | Recipe | None = None,
    *,
    progress: Callable[[str], None] | None = None,
) -> City:
    """Run a recipe over imported shapes and return the :class:`City` it built.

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
    city = City(model=shapes.model, progress=progress)
    rep = shapes.model.meta.get("import_report")
    if isinstance(rep, ImportReport):
        city.report = rep
    load_recipe(recipe)(shapes, city)
    return city


@dataclass
class CityResult:
    """Figures of one run (the columns of the paper's Table 1)."""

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
        return self.load_s + self.generate_s + self.export_s


def table(rows: Sequence[tuple[str, CityResult]]) -> str:
    """The paper's Table 1 for some runs, as text."""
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


def run(
    input: str | Path,
    output: str | Path | None,
    *,
    recipe: str | Path | Recipe | None = None,
    bbox: Sequence[float] | None = None,
    progress: bool = False,
    export_options: dict[str, Any] | None = None,
) -> tuple[City, CityResult]:
    """Import ``input``, generate the city, write ``output`` (any pgcad.io format)."""
    import pgcad.io

    say = _Progress(enabled=progress)
    t0 = time.perf_counter()
    kw: dict[str, Any] = {}
    if bbox is not None:
        kw["bbox"] = tuple(bbox)
    shapes = pgcad.io.read(input, **kw)
    t1 = time.perf_counter()
    say("loaded")
    city = generate(shapes, recipe, progress=say)
    t2 = time.perf_counter()
    out_shapes = city.shapes
    path = None
    if output is not None and len(out_shapes):
        # glTF: one mesh (a primitive per material) in which every building, road and
        # block is a feature with its labels: a few draw calls for a whole city
        gltf = str(output).lower().endswith((".glb", ".gltf"))
        opts: dict[str, Any] = {"group_by": "BuildingId", "merge": True} if gltf else {}
        opts.update(export_options or {})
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
        vertices=len(faces.unfold(ShapeType.VERTEX)),
        buildings=len(city.groups.get("buildings", ())),
        output=path,
    )
    return city, result


class _Progress:
    """A one-line progress display on stderr (only when enabled and a terminal)."""

    steps = (
        "loaded",
        "footprints",
        "parameters",
        "walls",
        "roofs",
        "materials",
        "streets",
        "surfaces",
        "exported",
    )

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.t0 = time.perf_counter()
        self.i = 0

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
