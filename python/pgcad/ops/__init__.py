"""Modeling operations as objects: one module per family of operations."""

from pgcad.ops.base import ConstantValue, Operation, PerShape
from pgcad.ops.boolean import Boolean
from pgcad.ops.extrusion import FaceExtrusion
from pgcad.ops.facade import Facade, FacadeLayout
from pgcad.ops.fuse import fuse_shells
from pgcad.ops.insert import Insert
from pgcad.ops.inset import Inset, Setback
from pgcad.ops.material import MaterialApplication
from pgcad.ops.neighbors import ConnectNeighbors, StreetContext
from pgcad.ops.opening import Opening
from pgcad.ops.roof import Roof, RoofConstruction
from pgcad.ops.shared_walls import SharedWalls
from pgcad.ops.sizes import Floating, Relative, Repeat
from pgcad.ops.split import Split
from pgcad.ops.taper import Taper
from pgcad.ops.texture import Projection, TextureMapping
from pgcad.ops.transformation import Transformation

__all__ = [
    "Boolean",
    "ConstantValue",
    "ConnectNeighbors",
    "Facade",
    "FacadeLayout",
    "Floating",
    "Relative",
    "Repeat",
    "Setback",
    "SharedWalls",
    "Split",
    "StreetContext",
    "FaceExtrusion",
    "Insert",
    "Inset",
    "Opening",
    "MaterialApplication",
    "Operation",
    "PerShape",
    "Projection",
    "Roof",
    "RoofConstruction",
    "Taper",
    "TextureMapping",
    "Transformation",
    "fuse_shells",
]
