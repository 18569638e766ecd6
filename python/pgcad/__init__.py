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

from importlib.metadata import PackageNotFoundError, version

from pgcad.errors import GeometryError, PgcadError
from pgcad.labels import Label, Labels
from pgcad.material import Material
from pgcad.model import Model, current_model
from pgcad.ops import (
    ConnectNeighbors,
    FaceExtrusion,
    MaterialApplication,
    Operation,
    PerShape,
    Projection,
    Roof,
    RoofConstruction,
    StreetContext,
    TextureMapping,
    Transformation,
    fuse_shells,
)
from pgcad.query import Expr, F
from pgcad.scope import Scope
from pgcad.shapelist import ShapeList, create_shape_list, set_display_hook
from pgcad.shapetype import ShapeType
from pgcad.topology import Compound, Edge, Face, Shape, Shell, Solid, Vertex, Wire
from pgcad.transform import Transform
from pgcad.vector import Vector



def _show_in_viewer(shapes: ShapeList, **options: object) -> object:
    # The package facade sits above every layer: the one place that may name the viewer.
    from pgcad.viewer import show

    return show(shapes, **options)  # type: ignore[arg-type]


set_display_hook(_show_in_viewer)

try:
    __version__ = version("pgcad")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

__all__ = [
    "Compound",
    "ConnectNeighbors",
    "Edge",
    "Expr",
    "F",
    "Face",
    "FaceExtrusion",
    "GeometryError",
    "Label",
    "Labels",
    "Material",
    "MaterialApplication",
    "Model",
    "Operation",
    "PerShape",
    "PgcadError",
    "Projection",
    "Roof",
    "RoofConstruction",
    "Scope",
    "Shape",
    "ShapeList",
    "ShapeType",
    "Shell",
    "Solid",
    "StreetContext",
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
