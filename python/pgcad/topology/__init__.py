"""The topology: one module per dimension, imported in order of dimension."""

from pgcad.topology.compound import Compound
from pgcad.topology.edge import Edge
from pgcad.topology.face import Face
from pgcad.topology.shape import Shape
from pgcad.topology.shell import Shell
from pgcad.topology.solid import Solid
from pgcad.topology.vertex import Vertex
from pgcad.topology.wire import Wire

__all__ = ["Compound", "Edge", "Face", "Shape", "Shell", "Solid", "Vertex", "Wire"]
