"""glTF 2.0 (``.gltf``) and GLB (``.glb``) writer and reader.

Writer layout
-------------
* One node (with one mesh) per top-level shape of the selection, or per group
  (``group_by``). Every node's ``extras`` is exactly
  ``{"pgcad": {"id": "Shell#12", "type": "SHELL", "labels": [{...}, ...]}}``.
* One primitive per material of a node; flat shading: per-corner ``POSITION``,
  ``NORMAL``, ``TEXCOORD_0`` (when the model has UVs or a material is textured) and
  ``_FEATURE_ID_0`` (the node's feature id), ``uint16``/``uint32`` indices.
* Merged layout (``merge=True``; by default above :data:`MERGE_ABOVE` nodes): one node,
  one mesh, one primitive per material; each shape is a feature (its ``_FEATURE_ID_0``
  row of the property table, whose ``pgcad_labels`` column holds its label list as
  JSON); the node's extras hold ``{"pgcad": {"features": {...}}}``. :func:`read` and
  the viewer split it back into shapes.
* Axes: pgcad is Z-up, glTF Y-up: ``(x, y, z) -> (x, z, -y)``. Coordinates are
  written relative to a local origin (by default the plan centre of the bounding box
  at height 0, so the ground stays at y = 0) so float32 keeps precision; the scene's
  ``extras`` holds ``{"pgcad": {"origin": [X, Y, Z], "crs": "EPSG:..." | null}}`` with
  the real-world (Z-up, CRS units) position of the glTF origin:
  ``world = (gx, -gz, gy) + origin``; ``asset.extras.pgcad`` repeats it with the
  ``epsg`` code (null for a custom frame).
* Per-feature metadata: ``EXT_mesh_features`` (one feature per node, ``featureId`` =
  node number) and ``EXT_structural_metadata`` (a property table ``shapes`` of class
  ``shape`` with one row per node: ``id``, ``type`` and one column per label key
  holding the node's most recent value of that key).
* Materials: PBR metallic-roughness from :class:`pgcad.Material`; textures embedded
  (GLB: in the binary chunk; .gltf: data URIs, or a ``.bin`` sidecar with
  ``embed=False``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from pgcad.io.gltf.metadata import epsg_code
from pgcad.io.gltf.writer import MERGE_ABOVE, write

if TYPE_CHECKING:
    from pgcad.io.gltf.reader import read

__all__ = ["MERGE_ABOVE", "epsg_code", "read", "write"]


def __getattr__(name: str) -> Any:
    # the reader (and its polygon code) is imported when first used: writing does not
    # pay for it
    if name == "read":
        from pgcad.io.gltf.reader import read

        return read
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
