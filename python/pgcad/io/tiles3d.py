"""3D Tiles 1.1 writer: a ``tileset.json`` with GLB tile contents, placed on the globe.

Layout
------
* ``pgcad.io.write("out/tileset.json", shapes)`` groups the shapes into *features*
  (one per building: shapes sharing a ``BuildingId``; every other shape is its own
  feature), splits the features into a quadtree on their plan centres until a leaf
  holds at most ``max_features``, writes one GLB per leaf into ``out/tileset/``
  (:func:`write_tile`) and the ``tileset.json`` last (:func:`write_tileset`), so a
  tileset file on disk always refers to complete tiles.
* Tile contents are the merged GLB of :func:`pgcad.io.gltf.write`: one mesh, one
  primitive per material, ``EXT_mesh_features`` feature ids (one per feature) and an
  ``EXT_structural_metadata`` property table with each feature's id, type and latest
  label values. Coordinates are relative to the tile's box centre (float32 keeps
  millimetres) and glTF's y-up axes; the runtime turns them back to z-up, the leaf's
  ``transform`` translates them into the tileset frame.
* Placement, exact everywhere: the root ``transform`` is one affine map ``A`` from the
  *tileset frame* to ECEF (EPSG:4978), fitted through pyproj at the local frame's
  origin (:func:`frame_transform`; it depends on ``model.crs`` and ``model.origin``
  only, so tiles written apart agree on it). A projected frame is not an affine image
  of ECEF (the Earth's curvature alone is ``d**2 / 12700 km`` off at ``d`` from the
  fitting point: 2 m at 5 km), so the tile contents are not the local coordinates
  themselves but ``A^-1(ecef(world))``, each vertex taken through pyproj
  (:func:`frame_positions`): every vertex lands where pyproj puts it, to float32
  rounding of the tile-centred coordinates (sub-millimetre), at any distance. The
  frame differs from the local one by the curvature drop (metres at 5 km), smoothly,
  so boxes in it are as tight; normals keep the local frame's (a tilt of
  ``d / 6371 km``: 0.05 degrees at 5 km). Heights are read as ellipsoidal heights.
  Intermediate tiles have no content and refine by ``ADD``.
* Geometric errors: 0 on leaves; a tile without content has the size (box diagonal)
  of the largest feature beneath it, the error made by drawing nothing in its place.
* Bounding volumes are tight boxes (axis-aligned in the tileset frame) of the vertices.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pgcad import _core
from pgcad._arrays import factorize_strings
from pgcad.geometry import face_corners
from pgcad.io import FormatError, atomic_open
from pgcad.io._meshing import GroupBy
from pgcad.io.gltf import write as write_glb
from pgcad.io.tileset_frame import ecef_transform, frame_positions, frame_transform
from pgcad.measure import expand
from pgcad.shapelist import ShapeList
from pgcad.shapetype import ShapeType

__all__ = [
    "MAX_FEATURES",
    "Tile",
    "ecef_transform",
    "feature_bounds",
    "frame_positions",
    "frame_transform",
    "quadtree",
    "tileset_document",
    "write",
    "write_tile",
    "write_tileset",
]

#: Default largest number of features (buildings) in one tile.
MAX_FEATURES = 1000
#: Boxes are padded by this much (metres) so float32 contents stay inside them.
_PAD = 0.005
#: Deepest quadtree level (features sharing a plan centre stay together below it).
_MAX_LEVEL = 20
_TILE_NAME = re.compile(r"\d+-\d+-\d+\.glb")


@dataclass(frozen=True)
class Tile:
    """A written tile content, as :func:`write_tileset` needs it.

    Attributes
    ----------
    uri : str
        The content's URI relative to the ``tileset.json`` (``"tileset/2-1-3.glb"``).
    lo, hi : tuple of 3 float
        Bounding box of the content's vertices in the tileset frame
        (:func:`frame_positions`: the local frame corrected to place exactly).
    center : tuple of 3 float
        Tileset-frame point the content's coordinates are relative to (the leaf's
        translation).
    error : float
        Size (box diagonal) of the largest feature: the geometric error of drawing
        nothing in this tile's place.
    features : int
        Number of features (buildings, other shapes) in the content.

    Examples
    --------
    >>> t = Tile("t/0-0-0.glb", (0, 0, 0), (10, 20, 5), (5, 10, 2.5), 12.0, 3)
    >>> Tile.from_dict(json.loads(json.dumps(t.as_dict()))) == t
    True
    """

    uri: str
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    center: tuple[float, float, float]
    error: float
    features: int

    def as_dict(self) -> dict[str, Any]:
        """The tile as plain JSON values (for manifests of distributed runs).

        Examples
        --------
        >>> Tile("t/0-0-0.glb", (0, 0, 0), (10, 20, 5), (5, 10, 2.5), 12.0, 3).as_dict()
        {'uri': 't/0-0-0.glb', 'lo': [0, 0, 0], 'hi': [10, 20, 5], 'center': [5, 10, 2.5],
         'error': 12.0, 'features': 3}
        """
        return {
            "uri": self.uri,
            "lo": list(self.lo),
            "hi": list(self.hi),
            "center": list(self.center),
            "error": self.error,
            "features": self.features,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Tile:
        """A tile from :meth:`as_dict`'s output.

        Examples
        --------
        >>> d = {"uri": "t/1-0-1.glb", "lo": [0, 0, 0], "hi": [1, 2, 3], "center": [0.5, 1, 1.5],
        ...      "error": 2.5, "features": 1}
        >>> Tile.from_dict(d).hi, Tile.from_dict(d) == Tile.from_dict(json.loads(json.dumps(d)))
        ((1.0, 2.0, 3.0), True)
        """

        def v3(x: Any) -> tuple[float, float, float]:
            a, b, c = (float(t) for t in x)
            return (a, b, c)

        return cls(
            str(d["uri"]),
            v3(d["lo"]),
            v3(d["hi"]),
            v3(d["center"]),
            float(d["error"]),
            int(d["features"]),
        )


# ----------------------------------------------------------------------------- features
def feature_bounds(
    shapes: ShapeList,
    group_by: GroupBy = "BuildingId",
    positions: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """The feature of every shape and each feature's bounding box.

    Shapes with the same (latest) value of label ``group_by`` form one feature, the
    way :func:`pgcad.io.gltf.write` groups them; every other shape with faces is its
    own feature. Shapes without faces belong to none (-1).

    Parameters
    ----------
    shapes : ShapeList
        The selection, n shapes.
    group_by : str, callable or None
        Label key (or ``callable(shape) -> value``) that groups shapes into features.
    positions : (m, 3) float64, optional
        Positions of the model's vertices to bound (default ``model.pos``), e.g.
        :func:`frame_positions`.

    Returns
    -------
    feature : (n,) int64
        Feature number of each shape (features numbered by first appearance), or -1.
    lo, hi : (k, 3) float64
        Bounding box of each feature's vertices, local frame.

    Examples
    --------
    >>> import pgcad
    >>> with pgcad.Model() as m:
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(2, 0),
    ...                               pgcad.Vertex(2, 1)], closed=True))
    >>> feat, lo, hi = feature_bounds(pgcad.ShapeList([f]))
    >>> feat.tolist(), lo.tolist(), hi.tolist()
    ([0], [[0.0, 0.0, 0.0]], [[2.0, 1.0, 0.0]])
    """
    return _feature_bounds(shapes, group_by, positions, None)


_Refs = tuple[NDArray[np.int64], NDArray[np.int64]]


def _face_and_vertex_refs(shapes: ShapeList) -> tuple[_Refs | None, _Refs]:
    """The shapes' faces and their owners (``expand`` to faces, or None when not made)
    and their vertices and owners (``expand`` to vertices).

    A selection of faces and shells (a tile's buildings and roads) has no vertex outside
    its faces' rings, which ``expand`` walks in the same order: the vertices are then
    the faces' ring corners (one kernel pass instead of the walk down every level).
    """
    model, types, idx = shapes.model, shapes.types, shapes.indices
    kinds = np.unique(types).tolist()
    if not set(kinds) <= {int(ShapeType.FACE), int(ShapeType.SHELL)}:
        return None, expand(model, types, idx, int(ShapeType.VERTEX))
    faces, face_owner = expand(model, types, idx, int(ShapeType.FACE))
    corners, ring_len, ring_face, _number = face_corners(model, faces)
    return (faces, face_owner), (corners, np.repeat(face_owner[ring_face], ring_len))


def _feature_bounds(
    shapes: ShapeList,
    group_by: GroupBy,
    positions: NDArray[np.float64] | None,
    vertices: _Refs | None,
    faces: _Refs | None = None,
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """:func:`feature_bounds`, with the shapes' vertices and their owners (``expand`` to
    vertices) and their faces and owners when already known."""
    model = shapes.model
    types, idx = shapes.types, shapes.indices
    n = len(idx)
    _f, face_owner = expand(model, types, idx, int(ShapeType.FACE)) if faces is None else faces
    has_faces = np.bincount(face_owner, minlength=n) > 0
    if group_by is None:
        keys: list[Any] = [None] * n
    elif isinstance(group_by, str):
        keys = np.asarray(shapes.label_values(group_by), dtype=object).tolist()
    else:
        keys = [group_by(s) for s in shapes]
    codes = _group_codes(keys)
    # one key per feature: the group's code, or a fresh one for a shape on its own
    key = np.where(codes >= 0, codes, int(codes.max(initial=-1)) + 1 + np.arange(n))
    feature = np.full(n, -1, dtype=np.int64)
    sel = np.flatnonzero(has_faces)
    _u, first, inv = np.unique(key[sel], return_index=True, return_inverse=True)
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))  # first-appearance order
    feature[sel] = rank[inv.reshape(-1)]
    k = len(first)
    verts, owner = (
        expand(model, types, idx, int(ShapeType.VERTEX)) if vertices is None else vertices
    )
    # the feature of every vertex reference, boxes in one pass (numpy's minimum and
    # maximum in the vertices' order: the boxes of reduceat per shape, then per feature)
    pos = model.pos.view() if positions is None else positions
    pos = np.ascontiguousarray(pos, dtype=np.float64).reshape(-1)
    flo, fhi = _core.group_bounds(pos, verts, feature[owner], k)
    lo, hi = flo.reshape(k, 3), fhi.reshape(k, 3)
    return feature, lo, hi


def _group_codes(keys: list[Any]) -> NDArray[np.int64]:
    """``(n,)`` group code of each value (-1: None/NaN, no group), equal values equal."""
    kinds = set(map(type, keys))
    if any(issubclass(t, float) for t in kinds):  # NaN: no group (scanned for only then)
        keys = [None if isinstance(v, float) and v != v else v for v in keys]
        kinds = set(map(type, keys))
    if kinds <= {str, type(None)}:
        codes, _ = factorize_strings(keys)
        return codes
    out = np.full(len(keys), -1, dtype=np.int64)
    seen: dict[Any, int] = {}
    for i, v in enumerate(keys):
        if v is None or (isinstance(v, float) and v != v):
            continue
        try:
            hash(v)
        except TypeError:
            v = json.dumps(v, sort_keys=True, default=str)
        out[i] = seen.setdefault((type(v).__name__, v), len(seen))
    return out


def quadtree(
    xy: NDArray[np.float64], max_items: int, max_level: int = _MAX_LEVEL
) -> list[tuple[int, int, int, NDArray[np.int64]]]:
    """Split points on a quadtree until each leaf holds at most ``max_items``.

    Parameters
    ----------
    xy : (n, 2) float64
        Plan positions.
    max_items : int
        Largest leaf (points sharing a position below ``max_level`` stay together).
    max_level : int
        Deepest level.

    Returns
    -------
    list of (level, x, y, members)
        Non-empty leaves: quadtree address (``x``, ``y`` in ``[0, 2**level)`` on the
        square holding every point) and the point numbers, ``(m,) int64``, ascending.

    Examples
    --------
    >>> pts = np.array([[0.0, 0.0], [1.0, 1.0], [9.0, 9.0], [10.0, 10.0]])
    >>> [(lv, x, y, m.tolist()) for lv, x, y, m in quadtree(pts, 2)]
    [(1, 0, 0, [0, 1]), (1, 1, 1, [2, 3])]
    """
    if max_items < 1:
        raise ValueError(f"max_items must be at least 1, not {max_items}")
    n = len(xy)
    if n == 0:
        return []
    lo = xy.min(axis=0)
    side = max(float((xy.max(axis=0) - lo).max()), 1e-9) * (1 + 1e-9)
    out: list[tuple[int, int, int, NDArray[np.int64]]] = []
    stack = [(0, 0, 0, np.arange(n, dtype=np.int64))]
    while stack:
        level, x, y, members = stack.pop()
        if len(members) <= max_items or level >= max_level:
            out.append((level, x, y, members))
            continue
        s = side / 2 ** (level + 1)
        mid = lo + (np.array([x, y]) * 2 + 1) * s
        p = xy[members]
        qx = (p[:, 0] >= mid[0]).astype(np.int64)
        qy = (p[:, 1] >= mid[1]).astype(np.int64)
        q = qx + 2 * qy
        for j in (3, 2, 1, 0):  # popped in order 0..3
            sel = members[q == j]
            if len(sel):
                stack.append((level + 1, 2 * x + (j & 1), 2 * y + (j >> 1), sel))
    return out


# ----------------------------------------------------------------------------- contents
def write_tile(
    path: str | Path,
    shapes: ShapeList | Sequence[Any],
    *,
    uri: str | None = None,
    group_by: GroupBy = "BuildingId",
    positions: NDArray[np.float64] | None = None,
    instancing: bool = True,
    exact: bool = True,
) -> Tile:
    """Write one tile's content (a GLB) and describe it for :func:`write_tileset`.

    The GLB is :func:`pgcad.io.gltf.write`'s merged layout: every feature (a building:
    the shapes sharing a ``group_by`` value; any other shape) has its feature id and
    its property table row of labels. Coordinates are the vertices' positions in the
    tileset frame (:func:`frame_positions`; the local ones when the model has no CRS)
    relative to the box centre. The file is written atomically; the function is pure
    (same shapes, same bytes), so distributed runs can write tiles in any order and
    place.

    Parameters
    ----------
    path : str or Path
        The ``.glb`` to write.
    shapes : ShapeList
        The tile's shapes (those without faces are left out).
    uri : str, optional
        The content URI to record, relative to the future ``tileset.json`` (default:
        the file name).
    group_by : str, callable or None
        Label key grouping shapes into one feature.
    positions : (m, 3) float64, optional
        :func:`frame_positions` of the model's vertices, when already computed (a
        tileset of many tiles from one model); default: computed for these shapes.
    instancing : bool
        GPU instances of Insert's copies (see :func:`write`).
    exact : bool
        Every vertex through pyproj (True), or :func:`frame_positions`' checked fit
        (False: the same positions to nanometres; float32 coordinates may differ in
        their last bit). Unused when ``positions`` are given.

    Returns
    -------
    Tile

    Raises
    ------
    FormatError
        If no shape has faces, or the file cannot be written.

    Examples
    --------
    >>> import pgcad, tempfile, os
    >>> with pgcad.Model() as m:
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(4, 0),
    ...                               pgcad.Vertex(4, 2), pgcad.Vertex(0, 2)], closed=True))
    >>> t = write_tile(os.path.join(tempfile.mkdtemp(), "a.glb"), pgcad.ShapeList([f]))
    >>> t.uri, t.center, t.features, round(t.error, 3)
    ('a.glb', (2.0, 1.0, 0.0), 1, 4.472)
    """
    p = Path(path)
    sl = shapes if isinstance(shapes, ShapeList) else ShapeList(shapes)
    if len(sl) == 0:
        raise FormatError(f"cannot write {str(p)!r}: the selection of shapes is empty")
    faces, vertices = _face_and_vertex_refs(sl)
    if positions is None:
        positions = frame_positions(sl.model, vertices[0], exact=exact)
    feature, lo, hi = _feature_bounds(sl, group_by, positions, vertices, faces)
    if len(lo) == 0:
        raise FormatError(f"cannot write {str(p)!r}: the selected shapes have no faces")
    blo, bhi = lo.min(axis=0), hi.max(axis=0)
    center = (blo + bhi) / 2.0
    write_glb(p, sl[feature >= 0], group_by=group_by, center=center, merge=True,
              positions=positions, instancing=instancing)  # fmt: skip
    error = float(np.linalg.norm(hi - lo, axis=1).max())

    def v3(a: NDArray[np.float64]) -> tuple[float, float, float]:
        x, y, z = a.tolist()
        return (x, y, z)

    return Tile(uri or p.name, v3(blo), v3(bhi), v3(center), error, len(lo))


# ----------------------------------------------------------------------------- tileset
def _box(lo: NDArray[np.float64], hi: NDArray[np.float64], at: NDArray[np.float64]) -> list[float]:
    half = np.maximum((hi - lo) / 2.0, 0.0) + _PAD
    c = (lo + hi) / 2.0 - at
    return [*c.tolist(), half[0], 0.0, 0.0, 0.0, half[1], 0.0, 0.0, 0.0, half[2]]


def _column_major(m: NDArray[np.float64]) -> list[float]:
    return [float(v) for v in m.T.reshape(-1)]


def _tree(
    tiles: Sequence[Tile], members: NDArray[np.int64], xy: NDArray[np.float64]
) -> dict[str, Any]:
    """A tile JSON of ``members`` (tile numbers): a leaf for one, else children on the
    quadrants of their centres' square (one-quadrant levels are skipped)."""
    if len(members) == 1:
        t = tiles[int(members[0])]
        c = np.asarray(t.center)
        return {
            "boundingVolume": {"box": _box(np.asarray(t.lo), np.asarray(t.hi), c)},
            "geometricError": 0.0,
            "transform": _column_major(np.r_[np.c_[np.eye(3), c], [[0, 0, 0, 1]]]),
            "content": {"uri": t.uri},
        }
    p = xy[members]
    lo, hi = p.min(axis=0), p.max(axis=0)
    if float((hi - lo).max()) <= 1e-9:  # same centre: siblings
        groups = [members[i : i + 1] for i in range(len(members))]
    else:
        while True:
            mid = (lo + hi) / 2.0
            q = (p[:, 0] >= mid[0]).astype(np.int64) + 2 * (p[:, 1] >= mid[1])
            groups = [members[q == j] for j in range(4) if (q == j).any()]
            if len(groups) > 1:
                break
            # every centre in one quadrant: shrink the square to it
            lo = np.where([q[0] & 1, q[0] >> 1], mid, lo)
            hi = np.where([q[0] & 1, q[0] >> 1], hi, mid)
    children = [_tree(tiles, g, xy) for g in groups]
    tlo = np.min([tiles[int(i)].lo for i in members], axis=0)
    thi = np.max([tiles[int(i)].hi for i in members], axis=0)
    return {
        "boundingVolume": {"box": _box(tlo, thi, np.zeros(3))},
        "geometricError": max(
            _error_of(ch, tiles, g) for ch, g in zip(children, groups, strict=True)
        ),
        "refine": "ADD",
        "children": children,
    }


def _error_of(node: dict[str, Any], tiles: Sequence[Tile], members: NDArray[np.int64]) -> float:
    """Geometric error of drawing nothing in place of ``node``."""
    if "content" in node:
        return float(tiles[int(members[0])].error)
    return float(node["geometricError"])


def tileset_document(
    tiles: Sequence[Tile], *, crs: str, origin: Sequence[float], generator: str = "pgcad"
) -> dict[str, Any]:
    """The ``tileset.json`` of written tile contents (3D Tiles 1.1).

    The tiles become the leaves of a quadtree on their box centres; inner tiles have
    no content (``refine: ADD``) and the geometric error of the largest feature below
    them; the root's ``transform`` is :func:`frame_transform` (the tiles' contents are
    in its frame, see :func:`write_tile`).

    Parameters
    ----------
    tiles : sequence of Tile
        The leaves (at least one), e.g. from :func:`write_tile` on any machine.
    crs : str
        The local frame's CRS (``model.crs``).
    origin : (3,) float
        The local frame's origin in ``crs`` (``model.origin``).
    generator : str
        ``asset.generator``.

    Returns
    -------
    dict
        The tileset JSON.

    Examples
    --------
    >>> a = Tile("t/a.glb", (0, 0, 0), (10, 10, 5), (5, 5, 2.5), 14.0, 1)
    >>> b = Tile("t/b.glb", (90, 0, 0), (100, 10, 8), (95, 5, 4), 15.0, 1)
    >>> doc = tileset_document([a, b], crs="EPSG:32635", origin=[385000, 6672000, 0])
    >>> doc["root"]["geometricError"], [c["content"]["uri"] for c in doc["root"]["children"]]
    (15.0, ['t/a.glb', 't/b.glb'])
    """
    if not tiles:
        raise FormatError("cannot write a tileset without tiles")
    if not crs:
        raise FormatError(
            "cannot write 3D Tiles: the model has no CRS (read georeferenced data, or set "
            "model.crs and model.origin)"
        )
    xy = np.array([t.center[:2] for t in tiles], dtype=np.float64)
    root = _tree(tiles, np.arange(len(tiles), dtype=np.int64), xy)
    if "content" in root:  # one tile: wrap it, so the root holds the placement only
        leaf = root
        root = {
            "boundingVolume": {
                "box": _box(np.asarray(tiles[0].lo), np.asarray(tiles[0].hi), np.zeros(3))
            },
            "geometricError": float(tiles[0].error),
            "refine": "ADD",
            "children": [leaf],
        }
    lo = np.min([t.lo for t in tiles], axis=0)
    hi = np.max([t.hi for t in tiles], axis=0)
    root["transform"] = _column_major(frame_transform(crs, origin))
    size = float(np.linalg.norm(hi - lo))
    return {
        "asset": {"version": "1.1", "generator": generator},
        "geometricError": max(size, float(root["geometricError"])),
        "root": root,
    }


def write_tileset(
    path: str | Path,
    tiles: Sequence[Tile],
    *,
    crs: str,
    origin: Sequence[float],
) -> Path:
    """Write the ``tileset.json`` of written tile contents (see :func:`tileset_document`).

    Write it after the contents: it is the run's manifest.

    Parameters
    ----------
    path : str or Path
        The ``tileset.json`` (tile URIs are relative to its folder).
    tiles : sequence of Tile
        The leaves.
    crs : str
        The local frame's CRS.
    origin : (3,) float
        The local frame's origin in ``crs``.

    Returns
    -------
    Path

    Examples
    --------
    >>> import tempfile, os
    >>> t = Tile("t/a.glb", (0, 0, 0), (10, 10, 5), (5, 5, 2.5), 14.0, 1)
    >>> p = write_tileset(os.path.join(tempfile.mkdtemp(), "tileset.json"), [t],
    ...                   crs="EPSG:32635", origin=[385000, 6672000, 0])
    >>> json.loads(p.read_text())["asset"]["version"]
    '1.1'
    """
    import pgcad

    p = Path(path)
    doc = tileset_document(tiles, crs=crs, origin=origin, generator=f"pgcad {pgcad.__version__}")
    with atomic_open(p, "w") as f:
        json.dump(doc, f, separators=(",", ":"), allow_nan=False)
    return p


def write(
    path: str | Path,
    shapes: ShapeList | Sequence[Any],
    *,
    group_by: GroupBy = "BuildingId",
    max_features: int = MAX_FEATURES,
    instancing: bool = True,
    exact: bool = True,
) -> Path:
    """Write shapes as a 3D Tiles 1.1 tileset: ``path`` plus a folder of GLB tiles.

    Tile contents go to the folder named after the file (``out/tileset.json`` ->
    ``out/tileset/LEVEL-X-Y.glb``), the tileset last; tiles of an earlier run in that
    folder that the new tileset does not use are removed. See the module documentation.

    Parameters
    ----------
    path : str or Path
        The tileset file, ``*.json`` (conventionally ``tileset.json``).
    shapes : ShapeList
        The selection; its model needs a CRS (``model.crs``).
    group_by : str, callable or None
        Label key grouping shapes into one feature (default: a building).
    max_features : int
        Largest number of features in one tile.
    instancing : bool
        :class:`~pgcad.Insert`'s copies as GPU instances (:func:`pgcad.io.gltf.write`),
        checked against the exactly projected positions; False: plain triangles.
    exact : bool
        Every vertex through pyproj (True), or :func:`frame_positions`' checked fit.

    Returns
    -------
    Path
        The tileset file.

    Raises
    ------
    FormatError
        If the selection has no faces, the model has no CRS, or a file cannot be written.

    Examples
    --------
    >>> import pgcad, tempfile, os
    >>> with pgcad.Model() as m:
    ...     f = pgcad.Face(pgcad.Wire([pgcad.Vertex(0, 0), pgcad.Vertex(4, 0),
    ...                               pgcad.Vertex(4, 2), pgcad.Vertex(0, 2)], closed=True))
    ...     m.crs, m.origin = "EPSG:32635", [385000.0, 6672000.0, 0.0]
    >>> p = write(os.path.join(tempfile.mkdtemp(), "tileset.json"), pgcad.ShapeList([f]))
    >>> sorted(os.listdir(p.parent / "tileset"))
    ['0-0-0.glb']
    """
    p = Path(path)
    if not p.name.lower().endswith(".json"):
        raise FormatError(f"cannot write {str(p)!r}: a tileset file ends with .json")
    sl = shapes if isinstance(shapes, ShapeList) else ShapeList(shapes)
    if len(sl) == 0:
        raise FormatError(f"cannot write {str(p)!r}: the selection of shapes is empty")
    model = sl.model
    if not model.crs:
        raise FormatError(
            f"cannot write {str(p)!r}: the model has no CRS; 3D Tiles need the place on "
            "the globe (read georeferenced data, or set model.crs and model.origin)"
        )
    if not p.parent.is_dir():
        raise FormatError(f"cannot write {str(p)!r}: folder {str(p.parent)!r} does not exist")
    feature, lo, hi = feature_bounds(sl, group_by)
    if len(lo) == 0:
        raise FormatError(f"cannot write {str(p)!r}: the selected shapes have no faces")
    folder_name = p.name[: -len(".json")] or "tiles"
    folder = p.parent / folder_name
    folder.mkdir(exist_ok=True)
    xy = (lo[:, :2] + hi[:, :2]) / 2.0
    verts, _ = expand(model, sl.types, sl.indices, int(ShapeType.VERTEX))
    positions = frame_positions(model, verts, exact=exact)  # once for every tile
    tiles = []
    for level, x, y, members in sorted(quadtree(xy, max_features), key=lambda t: t[:3]):
        name = f"{level}-{x}-{y}.glb"
        sel = np.isin(feature, members)
        tiles.append(
            write_tile(
                folder / name,
                sl[sel],
                uri=f"{folder_name}/{name}",
                group_by=group_by,
                positions=positions,
                instancing=instancing,
            )
        )
    origin = [float(v) for v in np.asarray(model.origin, dtype=np.float64).reshape(3)]
    out = write_tileset(p, tiles, crs=str(model.crs), origin=origin)
    # tiles of an earlier run into the same folder that the new tileset does not use
    written = {t.uri.rsplit("/", 1)[-1] for t in tiles}
    for old in folder.iterdir():
        if _TILE_NAME.fullmatch(old.name) and old.name not in written:
            old.unlink(missing_ok=True)
    return out
