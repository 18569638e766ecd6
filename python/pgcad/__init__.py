"""pgcad: a procedural geometry modeling kernel.

Shapes live in columnar arrays of a :class:`Model`; shapes are handles; operations
are objects that act on whole :class:`ShapeList` s, selected by conditions, with
values that may depend on each shape, and label everything they create.

Examples
--------
>>> import pgcad
>>> from pgcad import F, Face, FaceExtrusion, Vertex, Wire
>>> with pgcad.Model():
...     f = Face(Wire([Vertex(0, 0, 0), Vertex(0, 5, 0), Vertex(5, 0, 0)], closed=True))
...     shapes = FaceExtrusion("Extr1", [f]).set_value(-2.0).apply()
...     sides = shapes.unfold(pgcad.ShapeType.FACE).labeled(Location="Side")
>>> len(sides)
3
"""

import importlib
from typing import TYPE_CHECKING, Any

from pgcad.errors import FormatError, GeometryError, PgcadError
from pgcad.labels import Label, Labels
from pgcad.material import Material
from pgcad.model import Model, current_model
from pgcad.query import Expr, F
from pgcad.scope import Scope
from pgcad.shapelist import CONVERSIONS, ShapeList, create_shape_list, set_display_hook
from pgcad.shapetype import ShapeType
from pgcad.topology import Compound, Edge, Face, Shape, Shell, Solid, Vertex, Wire
from pgcad.transform import Transform
from pgcad.validation import GeometryWarning
from pgcad.vector import Vector

if TYPE_CHECKING:
    from pgcad.ops import (
        Boolean,
        ConnectNeighbors,
        Facade,
        FacadeLayout,
        FaceExtrusion,
        Floating,
        Insert,
        Inset,
        MaterialApplication,
        Opening,
        Operation,
        PerShape,
        Projection,
        Relative,
        Repeat,
        Roof,
        RoofConstruction,
        Setback,
        SharedWalls,
        Split,
        StreetContext,
        Taper,
        TextureMapping,
        Transformation,
        fuse_shells,
    )

#: The operations, loaded with :mod:`pgcad.ops` on first use (``pgcad.FaceExtrusion``,
#: ``from pgcad import Roof``): ``import pgcad`` need not load every operation family.
_FROM_OPS = frozenset(
    {
        "Boolean",
        "ConnectNeighbors",
        "Facade",
        "FacadeLayout",
        "FaceExtrusion",
        "Floating",
        "Insert",
        "Inset",
        "MaterialApplication",
        "Opening",
        "Operation",
        "PerShape",
        "Projection",
        "Relative",
        "Repeat",
        "Roof",
        "RoofConstruction",
        "Setback",
        "SharedWalls",
        "Split",
        "StreetContext",
        "Taper",
        "TextureMapping",
        "Transformation",
        "fuse_shells",
    }
)

#: Subpackages and modules that ``import pgcad`` gives on first attribute access (PEP 562),
#: so that ``pgcad.io.write(...)`` works after ``import pgcad`` without paying for the
#: readers, the city generator or the viewer at import time.
_LAZY = frozenset(
    {
        "build",
        "city",
        "cli",
        "colors",
        "copying",
        "crs",
        "geometry",
        "io",
        "labels",
        "material",
        "measure",
        "mesh",
        "model",
        "ops",
        "query",
        "scope",
        "shapelist",
        "spatial",
        "testing",
        "textures",
        "topology",
        "transform",
        "validation",
        "validation_batch",
        "vector",
        "viewer",
    }
)


def __getattr__(name: str) -> Any:
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            v = version("pgcad")
        except PackageNotFoundError:  # pragma: no cover - running from a source tree
            v = "0.0.0"
        globals()["__version__"] = v
        return v
    if name in _FROM_OPS:
        value = getattr(importlib.import_module("pgcad.ops"), name)
        globals()[name] = value
        return value
    if name in _LAZY:
        module = importlib.import_module(f"pgcad.{name}")
        globals()[name] = module
        return module
    raise AttributeError(f"module 'pgcad' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | _LAZY | _FROM_OPS)


def _show_in_viewer(shapes: ShapeList, **options: object) -> object:
    # The package facade sits above every layer: the one place that may name the viewer.
    from pgcad.viewer import show

    return show(shapes, **options)  # type: ignore[arg-type]


set_display_hook(_show_in_viewer)


def _conversion(name: str) -> Any:
    # ShapeList.to_geodataframe / to_shapely / to_trimesh live in the interchange layer,
    # loaded on first use (``import pgcad`` stays light).
    def convert(shapes: ShapeList, **options: Any) -> Any:
        from pgcad.io import geopandas

        return getattr(geopandas, name)(shapes, **options)

    return convert


for _name in ("to_geodataframe", "to_shapely", "to_trimesh"):
    CONVERSIONS.setdefault(_name, _conversion(_name))

__all__ = [
    "Boolean",
    "Compound",
    "ConnectNeighbors",
    "Edge",
    "Expr",
    "F",
    "Face",
    "FaceExtrusion",
    "Facade",
    "FacadeLayout",
    "Floating",
    "FormatError",
    "Insert",
    "Inset",
    "GeometryError",
    "GeometryWarning",
    "Label",
    "Labels",
    "Material",
    "MaterialApplication",
    "Model",
    "Opening",
    "Operation",
    "PerShape",
    "PgcadError",
    "Projection",
    "Relative",
    "Repeat",
    "Roof",
    "RoofConstruction",
    "Scope",
    "Shape",
    "ShapeList",
    "ShapeType",
    "Shell",
    "Solid",
    "Setback",
    "SharedWalls",
    "Split",
    "StreetContext",
    "Taper",
    "TextureMapping",
    "Transform",
    "Transformation",
    "Vector",
    "Vertex",
    "Wire",
    "__version__",
    "create_shape_list",
    "fuse_shells",
    "current_model",
]
