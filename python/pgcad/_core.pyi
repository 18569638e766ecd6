"""Typed stub of the Rust extension module ``pgcad._core`` (crate ``pgcad-py``).

Every function checks its arguments before it reads them (``pgcad_core::validate``):
arrays must be 1-D numpy arrays of the dtype shown (another dtype or a list is a
``TypeError`` naming the argument; non-contiguous arrays are copied); CSR offsets start
at 0, never decrease and end at the length of what they index; indices are in range;
coordinates are finite; sizes are Python ints in ``0..2**63`` and no larger than the other
arguments can need. A bad argument is a ``ValueError`` whose message starts with the
argument's name (``OSError`` for a file that cannot be read); no argument makes a
function panic, abort or run forever. Checked by ``python -m mypy.stubtest pgcad._core``.
"""

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "__version__",
    "triangulate_batch",
    "triangulate_batch_3d",
    "unique_first",
    "release_free_memory",
    "line_points",
    "csr_gather",
    "distinct_points",
    "open_rings_xyz",
    "gather_pairs",
    "tag_columns",
    "face_rings",
    "face_mesh",
    "expand_level",
    "gltf_corners",
    "gltf_placed_corners",
    "gltf_uvs",
    "corner_uvs",
    "plane_coords",
    "face_planes",
    "polygon_geometry",
    "frame_points",
    "copies_in_frames",
    "copies_in_frames_into",
    "recess_soup",
    "copy_errors",
    "placed_bounds",
    "scope_bounds",
    "planar_uvs",
    "trs_batch",
    "copy_check",
    "check_flat_ring",
    "check_flat_face",
    "band_split",
    "weld_clusters",
    "check_polyhedra",
    "ring_edges",
    "roof_edge_kinds",
    "piecewise_linear",
    "SKELETON_OK",
    "SKELETON_PERTURBED",
    "SKELETON_FAILED",
    "skeleton_batch",
    "nearest_segments",
    "box_pairs",
    "points_in_faces",
    "small_ring_crossings",
    "flat_mitre_buffers",
    "certainly_simple_rings",
    "ring_ccw",
    "rings_in_rings",
    "clean_rings",
    "ring_extents",
    "ring_fan_areas",
    "read_osm_pbf",
    "read_osm_pbf_tiles",
    "json_int_lists",
    "local_ids",
    "json_objects",
    "json_int_lists_csr",
    "json_objects_csr",
    "json_array_items",
    "concat_rows",
    "utf8_concat",
    "labels_json",
    "labels_json_pooled",
    "latest_by_key",
    "text_gather",
    "coded_present",
    "string_offsets",
    "narrow_string_offsets",
    "value_kinds",
    "planar_corner_uvs_into",
    "group_bounds",
    "obj_text",
    "frame_fit",
]

__version__: str

def triangulate_batch(
    coords: NDArray[np.float64],
    ring_offsets: NDArray[np.int64],
    poly_offsets: NDArray[np.int64],
) -> tuple[NDArray[np.uint32], NDArray[np.int64]]:
    """Triangulate many 2D polygons with holes.

    Convex rings are fanned; a polygon with holes is swept into monotone pieces (every
    ring vertex a corner, every ring edge a triangle edge: no T-junctions), earcut where
    that sweep's check refuses it (touching rings) and for concave rings without holes.
    ``coords`` is ``(2 * n_vertices,)`` interleaved x, y; ``ring_offsets`` ``(n_rings + 1,)``
    CSR into vertices; ``poly_offsets`` ``(n_polys + 1,)`` CSR into rings (outer ring first).
    Returns the flat triangle vertex indices ``(3 * n_triangles,)`` and per polygon the CSR
    offsets into triangles ``(n_polys + 1,)``.

    Degenerate rings cost only themselves: repeated consecutive vertices are skipped, a
    hole with fewer than 3 distinct vertices, no area, or a vertex outside the outer ring
    is left out, and a polygon whose outer ring has fewer than 3 distinct vertices or no
    area gets no triangles (its two offsets are equal).
    """

def triangulate_batch_3d(
    coords: NDArray[np.float64],
    normals: NDArray[np.float64],
    ring_offsets: NDArray[np.int64],
    poly_offsets: NDArray[np.int64],
) -> tuple[NDArray[np.uint32], NDArray[np.int64]]:
    """Triangulate many planar 3D polygons with holes (as :func:`triangulate_batch`).

    ``coords`` is ``(3 * n_vertices,)`` interleaved x, y, z; ``normals`` ``(3 * n_polys,)``
    the unit normal of each polygon (where it is zero, the Newell normal of the polygon's
    outer ring is used; a polygon whose normal is not finite gets no triangles). Each
    polygon is projected on its dominant world plane;
    triangles come back counter-clockwise seen from the normal (same layout as
    :func:`triangulate_batch`).
    """

def unique_first(ids: NDArray[np.int64], bound: int) -> NDArray[np.int64]:
    """Positions of the first occurrence of each distinct id in ``0..bound``, in order.

    Memory is proportional to ``ids`` whatever ``bound`` is (sparse ids are sorted).
    """

def release_free_memory() -> bool:
    """Give the C allocator's free memory back to the system (glibc's ``malloc_trim``);
    whether glibc is the allocator (elsewhere nothing is done)."""

def line_points(
    wall: NDArray[np.int64], c: NDArray[np.float64], t: NDArray[np.float64], q: float
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Distinct points on lines ``(wall, round(c q))`` sorted by ``round(t q)``: the sorted
    line keys, the point keys ``(line rank << 32) + round(t q)`` and each one's first
    input point."""

def csr_gather(
    offsets: NDArray[np.int64], values: NDArray[np.int64], rows: NDArray[np.int64]
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The CSR rows ``rows`` concatenated, and per value the position of its row in
    ``rows``; only the gathered rows' offsets are read and checked."""

def face_rings(
    f_woff: NDArray[np.int64],
    f_w: NDArray[np.int64],
    w_voff: NDArray[np.int64],
    w_v: NDArray[np.int64],
    faces: NDArray[np.int64],
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """The ring corners of ``faces``: ``(verts, ring_lengths, ring_face, ring_number)``."""

def face_mesh(
    f_woff: NDArray[np.int64],
    f_w: NDArray[np.int64],
    w_voff: NDArray[np.int64],
    w_v: NDArray[np.int64],
    pos: NDArray[np.float64],
    f_normal: NDArray[np.float64],
    faces: NDArray[np.int64],
) -> tuple[
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.uint32],
    NDArray[np.int64],
]:
    """Triangulate model faces in one call: the faces' rings from the model's CSR
    arrays, positions ``pos`` ``(3 n,)`` and face normals ``f_normal`` ``(3 f,)``.
    Returns ``(corner_vertex, corner_face, coords, normals, triangles, triangle_face)``:
    per corner its vertex and position in ``faces`` ``(c,)``, the corners' positions
    ``(3 c,)``, the faces' normals ``(3 k,)``, the triangles (corner indices, three per
    triangle, counter-clockwise seen from the normal, as :func:`triangulate_batch_3d`)
    ``(3 m,)`` and per triangle its position in ``faces`` ``(m,)``."""

def gltf_corners(
    pos: NDArray[np.float64],
    center: NDArray[np.float64],
    face_normals: NDArray[np.float64],
    corner_face: NDArray[np.int64],
    face_node: NDArray[np.int64],
) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]]:
    """glTF vertex attributes of ``c`` mesh corners, each value rounded once to float32:
    positions ``pos`` ``(3 c,)`` minus ``center`` ``(3,)`` turned Y-up (``(x, y, z) ->
    (x, z, -y)``), the normal of each corner's face (``face_normals`` ``(3 k,)``,
    ``corner_face`` ``(c,)``) turned the same way and the node ``face_node`` ``(k,)`` of
    each corner's face. Returns ``(positions (3 c,), normals (3 c,), feature (c,))``."""

def gltf_placed_corners(
    pos: NDArray[np.float64],
    corner_vertex: NDArray[np.int64],
    center: NDArray[np.float64],
    face_normals: NDArray[np.float64],
    corner_face: NDArray[np.int64],
    face_node: NDArray[np.int64],
    prim_corners: NDArray[np.int64],
) -> tuple[
    NDArray[np.float32],
    NDArray[np.float32],
    NDArray[np.float32],
    NDArray[np.float64],
    NDArray[np.float64],
    bool,
]:
    """:func:`gltf_corners` of ``c`` corners at rows ``corner_vertex`` ``(c,)`` of the
    per-vertex positions ``pos`` ``(3 m,)``, with the float64 box of each primitive's
    corners (``prim_corners`` ``(p + 1,)`` CSR offsets). Returns ``(positions (3 c,),
    normals (3 c,), feature (c,), lo (3 p,), hi (3 p,), finite)``: ``finite`` is False
    when a used position is not finite (no error)."""

def gltf_uvs(uv: NDArray[np.float64]) -> NDArray[np.float32]:
    """glTF texture coordinates ``(u, 1 - v)`` of ``uv`` ``(2 c,)`` as float32 ``(2 c,)``."""

def corner_uvs(
    uv_start: NDArray[np.int64],
    face_corners: NDArray[np.int64],
    uv_data: NDArray[np.float64],
    n_corners: int,
) -> NDArray[np.float64]:
    """Stored texture coordinates per corner ``(2 c,)``: the ``n_corners`` corners of
    the faces (``face_corners`` ``(k + 1,)`` CSR offsets), face ``f``'s reading the rows
    ``uv_start[f]..`` of ``uv_data`` ``(2 m,)`` in order, ``(0, 0)`` where ``uv_start``
    ``(k,)`` is negative."""

def expand_level(
    offsets: NDArray[np.int64],
    values: NDArray[np.int64],
    items: NDArray[np.int64],
    mode: NDArray[np.int64],
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """One level of a mixed expansion: per item ``(n,)``, by ``mode`` ``(n,)``, nothing
    (0), the item itself (1) or the values of its row of the CSR array (``offsets``,
    ``values``) (2). Returns the values and the position of each one's item."""

def plane_coords(
    pos: NDArray[np.float64],
    verts: NDArray[np.int64],
    face_offsets: NDArray[np.int64],
    frames: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Corners of planar faces in their faces' frames.

    ``pos`` ``(3 nv,)`` vertex coordinates, ``verts`` ``(c,)`` the vertex of each corner
    (face after face), ``face_offsets`` ``(n + 1,)`` CSR offsets of each face's corners,
    ``frames`` ``(9 n,)`` per face a plane point and the unit x and y axes. Returns
    ``uv (2 c,)`` (shifted so that each face starts at 0, 0) and ``mins (2 n,)`` (the
    shift of each face).
    """

def check_flat_ring(
    points: Sequence[Sequence[float]],
) -> tuple[float, float, float, float, float] | None:
    """The check of one horizontal ring with nothing to repair: ``(nz, area, cx, cy, cz)``
    for a valid ring of corners ``(x, y, z)``, ``None`` when the general path of
    :func:`pgcad.validation.check_ring` must decide (not horizontal, a repair, degenerate,
    self-intersecting)."""

def check_flat_face(
    rings: Sequence[Sequence[Sequence[float]]],
) -> tuple[tuple[float, float, float], float, tuple[float, float, float], list[bool]] | None:
    """A horizontal face with holes (outer ring first) with nothing to repair and rings
    apart: ``(normal, area, centroid, flips)``, ``flips[k]`` when hole ``k`` runs like the
    outer ring; ``None`` when the general path of :func:`pgcad.validation.check_face`
    must decide."""

def copies_in_frames(
    points: NDArray[np.float64], frames: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Every point ``(c, 3)`` (flat) in every frame ``(k, 12)`` (origin, x, y, z images):
    ``(k * c * 3,)``, copy after copy."""

def copies_in_frames_into(
    points: NDArray[np.float64], frames: NDArray[np.float64], out: NDArray[np.float64]
) -> None:
    """:func:`copies_in_frames` written into ``out`` (contiguous, writable, flat
    ``(k * c * 3,)``; a ``ValueError`` naming ``out`` otherwise), bitwise the same."""

def recess_soup(
    frames: NDArray[np.float64],
    wall: NDArray[np.int64],
    x0: NDArray[np.float64],
    x1: NDArray[np.float64],
    y0: NDArray[np.float64],
    y1: NDArray[np.float64],
    depth: NDArray[np.float64],
    no_bottom: NDArray[np.int64],
    points: NDArray[np.float64],
) -> tuple[
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
]:
    """The facade's recess soup of ``n`` panes: each pane's P0..P3 (its corners
    ``(x0, y0), (x1, y0), (x1, y1), (x0, y1)`` in its wall's frame ``frames (k * 12,)``:
    origin, x, y, normal) then Q0..Q3 (``P - depth * normal``) written into ``points``
    (contiguous, writable, ``(24 n,)``); returns, for the reveals (a rectangle per pane
    side, none at the bottom where ``no_bottom``) then the backs, the unit normals
    ``(3 f,)``, areas ``(f,)``, centroids ``(3 f,)``, corner points ``(4 f,)``, each
    reveal's pane and side ``(r,)``, the distinct edges as point pairs ``(2 e,)`` and the
    edge of each corner ``(4 f,)`` (numbered as ``ring_edges`` numbers them): bitwise
    what the numpy steps of ``pgcad.ops.facade`` compute. A ``ValueError`` names an
    argument of the wrong length, a wall out of range or a value not finite."""

def copy_errors(
    points: NDArray[np.float64],
    frames: NDArray[np.float64],
    verts: NDArray[np.int64],
    pos: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Per copy ``(k,)``: the largest deviation of its corners ``verts (k * c,)`` (rows of
    ``pos``, flat ``(n * 3,)``) from the prototype's ``points`` (flat ``(c * 3,)``) placed by
    its frame (``frames`` flat ``(k * 12,)``, as :func:`copies_in_frames`); NaN propagates."""

def placed_bounds(
    points: NDArray[np.float64], frames: NDArray[np.float64]
) -> tuple[list[float], list[float]]:
    """``(lo, hi)``: the bounding box (3 floats each) of every point ``(c, 3)`` (flat, at
    least one) placed by every frame ``(k, 12)`` (flat, at least one), as
    :func:`copies_in_frames` places them."""

def planar_uvs(
    f_woff: NDArray[np.int64],
    f_w: NDArray[np.int64],
    w_voff: NDArray[np.int64],
    w_v: NDArray[np.int64],
    pos: NDArray[np.float64],
    normals: NDArray[np.float64],
    faces: NDArray[np.int64],
    tile_u: float,
    tile_v: float,
) -> NDArray[np.float64]:
    """Interleaved ``u, v`` ``(c * 2,)`` of every corner of ``faces`` in its face's scope
    frame (as :func:`face_planes`), divided by ``tile_u`` and ``tile_v``: bitwise
    ``face_planes(...)[0] / (tile_u, tile_v)`` without the frames and corner arrays."""

def scope_bounds(
    axes: NDArray[np.float64],
    anchor: NDArray[np.float64],
    pos: NDArray[np.float64],
    verts: NDArray[np.int64],
    owner: NDArray[np.int64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per shape, the box ``(lo, hi)`` (``(3 n,)`` each; ``+inf`` / ``-inf`` without a
    vertex) of its vertices ``verts`` (rows of ``pos``, flat ``(p * 3,)``; ``owner``: the
    shape of each, reduced in this order) along its unit axes ``axes`` (flat ``(n * 9,)``,
    rows x, y, z) from its ``anchor`` (flat ``(n * 3,)``), bitwise as
    ``np.einsum("nij,nj->ni")`` and ``np.minimum`` / ``np.maximum`` compute it."""

def trs_batch(
    matrices: NDArray[np.float64], tol: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Translations ``(3 k,)``, unit quaternions ``x, y, z, w`` ``(4 k,)``, scales
    ``(3 k,)`` of row-major 4x4 ``matrices`` (flat ``(16 k,)``, any values) and whether
    each is a TRS within ``tol`` ``(k,)`` (:func:`pgcad.instancing.trs`'s numbers)."""

def copy_check(
    f_woff: NDArray[np.int64],
    f_w: NDArray[np.int64],
    w_voff: NDArray[np.int64],
    w_v: NDArray[np.int64],
    pos: NDArray[np.float64],
    faces: NDArray[np.int64],
    nf: int,
    ring_len: NDArray[np.int64],
    ring_face: NDArray[np.int64],
    points: NDArray[np.float64],
    frames: NDArray[np.float64],
) -> tuple[NDArray[np.bool_], NDArray[np.bool_], NDArray[np.float64]]:
    """Per copy ``(k,)`` of a prototype (``faces (k * nf,)`` copy after copy, ``frames``
    flat ``(k * 12,)``), read from the model's CSR arrays: whether it has the prototype's
    ring and corner counts, whether its rings have the prototype's lengths and faces
    (``ring_len``, ``ring_face`` ``(r,)``), and (NaN when the counts differ) its largest
    corner deviation from the prototype's ``points`` (flat ``(c * 3,)``) placed by its
    frame, as :func:`copy_errors`."""

def face_planes(
    f_woff: NDArray[np.int64],
    f_w: NDArray[np.int64],
    w_voff: NDArray[np.int64],
    w_v: NDArray[np.int64],
    pos: NDArray[np.float64],
    normals: NDArray[np.float64],
    faces: NDArray[np.int64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """Scope frames of ``faces`` and their corners in them (flat): ``(uv, frames,
    starts, corner_face)``, frames 12 per face (origin, x, y, z), ``starts`` the first
    corner of each face."""

def frame_points(
    local: NDArray[np.float64],
    group: NDArray[np.int64],
    frames: NDArray[np.float64],
) -> NDArray[np.float64]:
    """World coordinates ``(3 n,)`` of points ``local`` ``(3 n,)`` (u, v, w) given in the
    frames ``group`` ``(n,)``: ``o + u x + v y + w z`` with per frame ``(12 k,)`` the
    origin ``o`` and the axes ``x``, ``y``, ``z``.
    """

def polygon_geometry(
    pos: NDArray[np.float64],
    verts: NDArray[np.int64],
    ring_offsets: NDArray[np.int64],
    face_rings: NDArray[np.int64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Unit normals ``(3 n,)``, areas ``(n,)`` (holes subtracted) and centroids ``(3 n,)``
    of planar polygons with holes: ``verts`` ``(c,)`` the vertex of each ring corner,
    ``ring_offsets`` ``(r + 1,)`` the corners of each ring, ``face_rings`` ``(n + 1,)`` the
    rings of each face (outer ring first). The normal follows the outer ring's order.
    """

# --- skeleton section (pgcad_core::skeleton) ---

SKELETON_OK: int  # 0: computed and validated
SKELETON_PERTURBED: int  # 1: validated after a tiny deterministic perturbation of the input
SKELETON_FAILED: int  # 2: no valid skeleton (all faces of the polygon are empty)

def skeleton_batch(
    coords: NDArray[np.float64],
    ring_offsets: NDArray[np.int64],
    poly_offsets: NDArray[np.int64],
    weights: NDArray[np.float64],
) -> tuple[
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.uint8],
]:
    """Weighted straight skeletons of many polygons with holes, in one call.

    Inputs (same CSR layout as :func:`triangulate_batch`):

    * ``coords`` ``(2 * n_vertices,)`` float64, x, y interleaved, every ring vertex.
    * ``ring_offsets`` ``(n_rings + 1,)`` int64, CSR of the rings into vertices, from 0.
    * ``poly_offsets`` ``(n_polys + 1,)`` int64, CSR of the polygons into rings, from 0 to
      ``n_rings``; the first ring of a polygon is its outer ring (any orientation).
    * ``weights`` ``(n_vertices,)`` float64, one per edge: edge ``j`` of a ring goes from its
      vertex ``j`` to vertex ``j + 1`` (mod ring length). Weight = edge speed; 0 = gable
      (the edge does not move, its face is vertical). Negative/NaN -> status 2.

    Returns ``(nodes, node_offsets, face_offsets, face_nodes, status)``:

    * ``nodes`` ``(n_nodes, 3)`` float64 ``(x, y, t)``: ``t`` is the wavefront time at which
      the node is reached (a point at distance ``d`` from an edge of weight ``w`` has
      ``t = d / w``); roof height is ``t * tan(pitch)``.
    * ``node_offsets`` ``(n_polys + 1,)`` int64, CSR of the polygons into ``nodes``. The
      first nodes of polygon ``p`` are its ORIGINAL input vertices in input order (t = 0,
      unmodified coordinates), so node ``i`` of polygon ``p`` is its ``i``-th input vertex
      (counting over all its rings); skeleton nodes (t > 0) follow.
    * ``face_offsets`` ``(n_vertices + 1,)`` int64, CSR into ``face_nodes``: exactly one face
      per input edge, in input order (face ``g`` = edge of global vertex ``g``).
    * ``face_nodes`` int64, node indices LOCAL to the polygon (add ``node_offsets[p]``).
      A face is a CCW polygon starting with the edge's start and end vertex, then the
      skeleton nodes. If the ring had the wrong orientation it was reversed, so the face
      starts ``[end, start, ...]`` (still CCW). Edges removed by cleaning (zero-length
      edges of duplicate points, a spike's shorter half) have an EMPTY face; a spike's
      remaining edge ends at the original vertex where the cleaned edge ends. Collinear
      vertices are kept (each edge keeps its own face; equal weights: the shared plane is
      split by the perpendicular at the vertex). Faces of weight-0 edges are degenerate in
      2D (all nodes on the edge line). With unequal weights a face may enclose other faces;
      it is then one weakly simple polygon whose inner boundary is joined by a zero-width
      bridge (two nodes repeated; earcut accepts such rings).
    * ``status`` ``(n_polys,)`` uint8: 0 ok, 1 ok after perturbation (skeleton nodes may be
      off by ~1e-7..1e-6 of the polygon size), 2 failed (only the input vertices as nodes,
      all faces empty: fall back to a simpler roof).

    Raises ``ValueError`` on malformed offsets or array lengths and non-finite
    coordinates (negative or non-finite weights fail their polygon only: status 2).
    """

# --- spatial section (pgcad_core::spatial) ---

def points_in_faces(
    points: NDArray[np.float64],
    pair_point: NDArray[np.int64],
    pair_face: NDArray[np.int64],
    xy: NDArray[np.float64],
    ring_off: NDArray[np.int64],
    face_off: NDArray[np.int64],
) -> NDArray[np.int8]:
    """For each pair, whether the point (``points`` ``(2 n,)``) lies in the closed plan
    polygon of the face, as GEOS answers it: face ``f`` has the rings
    ``face_off[f]:face_off[f + 1]``, ring ``r`` the corners ``ring_off[r]:ring_off[r + 1]``
    of ``xy`` ``(2 c,)`` (closed back to the first). int8: 1 inside or on the boundary,
    0 outside, -1 where double precision cannot tell (ask GEOS). ``ValueError`` naming
    the argument for bad lengths, ids, offsets or non-finite values."""

def box_pairs(
    query: NDArray[np.float64], tree: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Every pair ``(i, j)`` of intersecting boxes of ``query`` ``(4 m,)`` and ``tree``
    ``(4 n,)`` (``xmin, ymin, xmax, ymax`` per box; boundaries included), as two int64
    arrays sorted by ``i`` then ``j``. A uniform grid of the tree boxes. ``ValueError``
    naming the argument for a length that is not a multiple of 4, a value that is not
    finite or a box whose minimum is above its maximum.
    """

def clean_rings(
    points: NDArray[np.float64],
    lengths: NDArray[np.int64],
    tol2: NDArray[np.float64],
    spike2: float,
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The corners kept of rings ``points`` ``(3 c,)`` (x, y, z interleaved, ``lengths``
    ``(r,)`` corners per ring) after removing, to a fixed point, every corner not
    farther than ``sqrt(tol2[r])`` from the next one, then every spike (the edges into
    and out of it anti-parallel within ``spike2``): their indices ``(c',)`` ascending and
    the new lengths ``(r,)`` (the numpy repair of ``pgcad.validation_batch``, bit for
    bit). ``ValueError`` naming the argument for inconsistent lengths.
    """

def ring_extents(points: NDArray[np.float64], lengths: NDArray[np.int64]) -> NDArray[np.float64]:
    """The largest of the x, y and z extents of each ring of ``points`` ``(3 c,)`` (x, y,
    z interleaved, ``lengths`` ``(r,)`` corners per ring): ``(r,)``, 0 for an empty ring
    (``pgcad.validation_batch``'s ring size, bit for bit). ``ValueError`` naming the
    argument for inconsistent lengths or coordinates that are not finite.
    """

def ring_fan_areas(points: NDArray[np.float64], lengths: NDArray[np.int64]) -> NDArray[np.float64]:
    """Twice the vector area of each ring (rings as in :func:`ring_extents`): ``(3 r,)``
    x, y, z interleaved, the sum over the corners of ``a x b``, ``a`` and ``b`` the corner
    and the next one relative to the ring's first corner, in corner order
    (``pgcad.validation_batch``'s numpy sums, bit for bit). ``ValueError`` as
    :func:`ring_extents`.
    """

def flat_mitre_buffers(
    xy: NDArray[np.float64],
    offsets: NDArray[np.int64],
    half: NDArray[np.float64],
    mitre_limit: float,
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
    """Flat-ended, mitre-joined buffers of the lines ``xy[2 offsets[i] : 2 offsets[i + 1]]``
    (x, y interleaved) by ``half[i]``, exactly as GEOS 3.14 draws them, for the lines
    whose raw offset curve is one certainly simple ring (the others, e.g. bevelled
    mitres, straight or uncertain turns, rings, repeated points, are left out): the
    lines done ``(k,)`` ascending, their closed rings' point counts ``(k,)`` and the
    points ``(2 p,)``. ``ValueError`` naming the argument for inconsistent arrays.
    """

def certainly_simple_rings(
    xy: NDArray[np.float64], offsets: NDArray[np.int64], max_points: int
) -> NDArray[np.bool_]:
    """Per closed ring ``xy[2 offsets[r] : 2 offsets[r + 1]]`` (x, y interleaved, the
    last point repeating the first): whether it is certainly simple (at least 4 points,
    finite, no repeated consecutive point, every turn and every pair of non-adjacent
    edges apart beyond the rounding of their orientation signs); ``(r,)`` bool, false
    for rings above ``max_points`` points. ``ValueError`` naming a bad argument.
    """

def ring_ccw(xy: NDArray[np.float64], offsets: NDArray[np.int64]) -> NDArray[np.int8]:
    """Per closed ring ``xy[2 offsets[r] : 2 offsets[r + 1]]`` (x, y interleaved, the
    last point repeating the first): GEOS's ``Orientation::isCCW`` (what
    ``shapely.is_ccw`` answers), ``(r,)`` int8: 1 true, 0 false, -1 left to GEOS (fewer
    than 4 points, a non-finite coordinate, or a cap orientation within its rounding).
    ``ValueError`` naming a bad argument.
    """

def rings_in_rings(
    a: NDArray[np.float64],
    a_off: NDArray[np.int64],
    b: NDArray[np.float64],
    b_off: NDArray[np.int64],
    pairs_a: NDArray[np.int64],
    pairs_b: NDArray[np.int64],
) -> NDArray[np.bool_]:
    """Per pair ``k``: whether the polygon of closed ring ``pairs_b[k]`` of ``b`` certainly
    lies in or on that of (simple) ring ``pairs_a[k]`` of ``a`` (x, y interleaved, CSR
    offsets), by orientation signs GEOS finds too; ``(k,)`` bool, false when undecided.
    ``ValueError`` naming a bad argument.
    """

def small_ring_crossings(
    q: NDArray[np.float64], starts: NDArray[np.int64], lengths: NDArray[np.int64]
) -> NDArray[np.int64]:
    """Per ring of corners ``q[2 s : 2 (s + m)]`` (x, y interleaved; ``s = starts[r]``,
    ``m = lengths[r]``): -1 if it is simple, else the position of its first pair of
    non-adjacent edges that meet, in ``pgcad.validation.RING_PAIRS[m]`` order (the test
    of ``pgcad.validation``, bit for bit; rings turning one way and winding once are not
    tested). ``ValueError`` naming the argument for a non-finite corner, a negative
    length or a ring past the end of ``q``.
    """

def nearest_segments(
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    points: NDArray[np.float64],
    max_distance: float,
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """The nearest of the segments ``a[i]``-``b[i]`` (``(2 m,)`` interleaved x, y) for
    each of ``points`` ``(2 n,)``, searched up to ``max_distance``: the segment ``(n,)``
    (-1 when none; ties to the lowest index), its distance ``(n,)`` (inf when none) and
    the closest point on it ``(2 n,)`` (NaN when none; also for a query point that is
    not finite). A uniform grid of the segments.
    """

def band_split(
    pts: NDArray[np.float64],
    corners: NDArray[np.int64],
    ring_offsets: NDArray[np.int64],
    ring_row: NDArray[np.int64],
    levels: NDArray[np.float64],
    m: int,
) -> tuple[
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
    NDArray[np.int64],
]:
    """Split rings along the level lines ``t = level`` of their points' third coordinate.

    ``pts`` ``(3 n,)`` interleaved x, y, t; ``corners`` / ``ring_offsets`` ``(r + 1,)``
    the rings (CSR; ``t`` rises and falls at most once along each ring); ``ring_row``
    ``(r,)`` the row of ``levels`` of each ring; ``levels`` ``(rows * m,)`` ``m``
    increasing levels per row. Every ring becomes one piece per band (below the first
    level, between levels, above the last), its corners in the band with the crossing
    points inserted; pieces with fewer than 3 corners or no point strictly inside the band
    are dropped; a point within ``1e-9 max(|level|, 1)`` of a level lies on it. Returns
    ``(points (3 q,), point_ring (q,), corners, offsets, source)``: the new crossing points
    (ids ``n..n + q``, shared by the rings of an edge), the ring that made each, the pieces
    (CSR, ring by ring, bands bottom up) and the input ring of each piece.
    """

def weld_clusters(
    pts: NDArray[np.float64],
    group: NDArray[np.int64],
    r: NDArray[np.float64],
) -> NDArray[np.int64]:
    """Cluster labels ``(n,)`` of points ``(3 n,)``: points of one ``group`` ``(n,)``
    closer than ``r`` ``(n,)`` in every coordinate are joined (transitively); each point
    gets the smallest index of its cluster.
    """

def check_polyhedra(
    pts: NDArray[np.float64],
    corners: NDArray[np.int64],
    ring_offsets: NDArray[np.int64],
    face_rings: NDArray[np.int64],
    face_poly: NDArray[np.int64],
    n_poly: int,
) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.float64]]:
    """Planarity, closedness and volume of polyhedra in one pass: ``pts`` ``(3 n,)``,
    rings ``corners`` / ``ring_offsets`` ``(r + 1,)``, ``face_rings`` ``(f + 1,)`` the
    rings of each face (outer first), ``face_poly`` ``(f,)`` the polyhedron of each face.
    Returns per ring the largest distance of a corner from its plane ``(r,)``, per
    polyhedron whether every directed edge is used once and its reverse once (no edge from
    a point to itself) ``(n_poly,)`` and its volume ``(n_poly,)`` (fans from each face's
    first corner). ``n_poly`` is at most the number of faces plus the number of points.
    """

def ring_edges(
    corners: NDArray[np.int64],
    ring_offsets: NDArray[np.int64],
    n_points: int,
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Distinct undirected edges of rings (CSR): ``(edge_points (2 e,), corner_edge (c,),
    edge_corners (2 e,))``: per edge its two points (smaller first; edges numbered in the
    order of these pairs), the edge of every corner (to the next corner of its ring), and
    per edge its first two corners (the first repeated if it has one only). ``n_points``
    only bounds the corners (memory follows the points used).
    """

def roof_edge_kinds(
    pos: NDArray[np.float64],
    corners: NDArray[np.int64],
    ring_offsets: NDArray[np.int64],
    face_rings: NDArray[np.int64],
    normals: NDArray[np.float64],
    face_group: NDArray[np.int64],
    group_up: NDArray[np.float64],
    face_part: NDArray[np.int64],
    face_src: NDArray[np.int64],
    edge_corners: NDArray[np.int64],
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.uint8]]:
    """Classify the edges of roof shells: ``pos`` ``(3 n,)``, the faces' rings
    (``corners``, ``ring_offsets``, ``face_rings`` as in :func:`check_polyhedra`), unit
    ``normals`` ``(3 f,)``, the roof of each face ``(f,)`` with a unit up vector per roof
    ``(3 k,)``, part codes per face (0 bottom, 1 slope, 2 gable, 3 flat, 4 wall), a source
    per face (pieces of one skeleton face share it), and per edge two corners using it
    ``(2 e,)`` (the first gives its direction). Returns per edge the faces of the two
    corners and its kind: 0 none, 1 ridge, 2 hip, 3 valley, 4 seam, 5 break, 6 eave,
    7 rake (see ``pgcad_core::roofs::roof_edge_kinds``).
    """

def piecewise_linear(
    t: NDArray[np.float64],
    row: NDArray[np.int64],
    knots: NDArray[np.float64],
    values: NDArray[np.float64],
    m: int,
) -> NDArray[np.float64]:
    """Piecewise linear functions, one per row of ``m`` increasing ``knots`` and
    ``values`` (``(rows * m,)`` each), at ``t`` ``(n,)`` with the row of each ``(n,)``;
    extended linearly beyond the first and last segments (a segment of zero width gives
    its first value).
    """

# --- osm section (pgcad_core::osm) ---

def read_osm_pbf(
    path: str, keys: list[str], bbox: tuple[float, float, float, float] | None = None
) -> dict[str, Any]:
    """Every way and area relation (``type=multipolygon|boundary``) of an OpenStreetMap
    PBF file carrying one of the tag ``keys`` (and, with ``bbox`` ``(min_lon, min_lat,
    max_lon, max_lat)``, whose located nodes' bounding box meets it), as flat arrays:
    ``kind`` ``(n,)`` uint8
    (0 way, 1 relation; ways first), ``id`` ``(n,)`` int64, ``tag_offsets`` ``(n + 1,)``
    into ``key_codes`` and ``value_codes`` ``(t,)`` uint32 (indices into ``strings``, the
    distinct tag texts, a list of str), ``point_offsets`` ``(n + 1,)`` into
    ``coords_e7`` ``(2 p,)`` int32 (lon, lat in OSM's fixed point, 1e-7 degrees;
    ``-2**31`` for a node not in the file; runs of repeated locations collapsed),
    ``closed`` ``(n,)`` bool (first node = last node), ``n_nodes``
    ``(n,)`` uint32 (nodes of a way, member ways of a relation), ``missing`` ``(n,)``
    uint32 (nodes of a way, member ways of a relation, not in the file), ``cut``
    ``(n,)`` uint32 (member ways with missing nodes), ``assembled`` ``(n,)`` bool (the
    members joined into closed rings), ``ring_feature`` ``(r,)`` int64,
    ``ring_offsets`` ``(r + 1,)`` into ``ring_coords_e7`` ``(2 q,)`` int32 (closed rings).

    Raises OSError when the file cannot be read as PBF, ValueError when ``bbox`` is not
    finite or its minimum exceeds its maximum.
    """

def read_osm_pbf_tiles(
    path: str, keys: list[str], boxes: Sequence[Sequence[float]]
) -> dict[str, Any]:
    """:func:`read_osm_pbf` (no bbox) cut into the tiles of ``boxes`` (``(min_lon,
    min_lat, max_lon, max_lat)`` each), on every core: every feature given to each tile
    whose box meets the box of its located points (touching counts; a feature with no
    location to none), and the features reordered tile by tile (each with the first tile
    it is in, those in none last; file order within), each relation's rings after it.
    The dict of :func:`read_osm_pbf` in that order, and ``tile_rows`` ``(k,)`` int32
    (int64 past ``2**31`` features: the positions of every tile's features, tile after
    tile, each tile's in the file's order), ``tile_starts`` ``(len(boxes) + 1,)`` int64
    and ``unlocated`` (int).

    Raises OSError when the file cannot be read as PBF, ValueError when a box is not
    finite or its minimum exceeds its maximum.
    """

# --- text section (pgcad_core::text) ---

def json_int_lists(values: NDArray[np.int64], levels: list[NDArray[np.int64]]) -> list[bytes]:
    """Nested JSON arrays of ints: ``levels[0]`` (CSR offsets) groups ``values`` into
    lists, ``levels[1]`` groups those, ... (at most 16 levels); one compact JSON text per
    group of the last level. Negative values are written as ``null``.
    """

def local_ids(
    offsets: NDArray[np.int64], ids: NDArray[np.int64], n_ids: int
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Ids renumbered per group (CityJSONSeq: each feature numbers its own vertices):
    the items come group after group (CSR ``offsets``); returns ``(local, group_offsets,
    members)``: every item's number among its group's distinct ids (numbered in
    ascending order), and those ids group after group (CSR ``group_offsets``).
    ValueError for bad offsets or an id outside ``0..n_ids``.
    """

def json_objects(
    codes: NDArray[np.int64], n_keys: int, blob: bytes, offsets: NDArray[np.int64]
) -> list[bytes]:
    """One JSON object per row from member texts (``blob`` cut at the CSR ``offsets``,
    each a ``"key":value`` member): ``codes`` holds ``n_keys`` blocks of one code per
    row; row ``r`` joins the pieces ``codes[k * n_rows + r]`` of every key ``k`` in
    order (negative: absent) in ``{...}``; a row without members gives ``b""``.
    ValueError for a code past the pieces, bad offsets or a length that is not a
    multiple of ``n_keys``.
    """

def json_int_lists_csr(
    values: NDArray[np.int64], levels: list[NDArray[np.int64]]
) -> tuple[NDArray[np.uint8], NDArray[np.int64]]:
    """:func:`json_int_lists` as one buffer: the texts one after the other (a uint8
    array, the kernel's buffer) and their CSR offsets ``(texts + 1,)``.
    """

def json_objects_csr(
    codes: NDArray[np.int64], n_keys: int, blob: bytes, offsets: NDArray[np.int64]
) -> tuple[bytes, NDArray[np.int64]]:
    """:func:`json_objects` as one buffer: the rows' texts one after the other (a row
    without members: empty) and their CSR offsets ``(rows + 1,)``.
    """

def json_array_items(text: bytes) -> tuple[bytes, NDArray[np.int64]]:
    """The items of a compact JSON array text (``[a,b,...]`` as orjson writes it) one
    after the other and their CSR offsets. ValueError naming ``text`` when it is not
    one array.
    """

def concat_rows(
    n_rows: int,
    columns: list[
        tuple[bytes | NDArray[np.uint8], NDArray[np.int64] | None, NDArray[np.int64] | None]
    ],
    rows: NDArray[np.int64] | None = None,
) -> tuple[bytes, NDArray[np.int64]]:
    """Rows of texts made of column pieces: each column is ``(blob, offsets, codes)``,
    its pieces ``blob`` (bytes or a uint8 array) cut at the CSR ``offsets`` (None: one
    piece, all of ``blob``); row ``r`` takes piece ``codes[r]`` (negative: none;
    ``codes`` None: piece ``r``, or the one piece of a constant column). Returns the
    rows ``rows`` (None: all, in order) one after the other, each the concatenation of
    its pieces, and their CSR offsets.
    ValueError naming ``offsets``, ``codes``, ``columns`` or ``rows``.
    """

def utf8_concat(items: list[str] | list[str | None]) -> tuple[bytes, NDArray[np.int64]]:
    """The strings' UTF-8 bytes one after the other (None: empty) and their byte
    offsets ``(len(items) + 1,)``. TypeError for an item that is not a str or None.
    """

def text_gather(
    blob: bytes, offsets: NDArray[np.int64], refs: NDArray[np.int64]
) -> tuple[bytes, NDArray[np.int64]]:
    """The texts of items ``refs`` of a pool (``blob``, CSR byte ``offsets`` of its items)
    one after the other and their byte offsets ``(len(refs) + 1,)``. ValueError for
    offsets that are not CSR offsets into ``blob`` or an item number out of range.
    """

def labels_json_pooled(
    n: int,
    pos: NDArray[np.int64],
    label: NDArray[np.int64],
    key: NDArray[np.int64],
    refs: NDArray[np.int64],
    blob: bytes,
    offsets: NDArray[np.int64],
    suffix_node: NDArray[np.int64],
    suffixes: NDArray[np.int64],
) -> tuple[bytes, NDArray[np.int64]]:
    """:func:`labels_json` with every text an item of one pool (``blob``, CSR byte
    ``offsets``): entry ``i`` is key text item ``key[i]`` (-1: an empty label's
    placeholder) and token item ``refs[i]``; shape ``suffix_node[j]`` gets item
    ``suffixes[j]`` as its last label. ValueError for item numbers out of range or
    what :func:`labels_json` refuses.
    """

def latest_by_key(
    pos: NDArray[np.int64], key: NDArray[np.int64], refs: NDArray[np.int64], n_keys: int
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """The most recent value of every key of every shape from the labels' long form
    (entry ``i``: value item ``refs[i]`` of key ``key[i]``, -1 a placeholder, of shape
    ``pos[i]``, non-decreasing; a shape's labels oldest first): the CSR offsets
    ``(n_keys + 1,)`` of the keys over the shapes that have each key (increasing) and the
    item of their last value. ValueError for a decreasing ``pos`` or a key out of range.
    """

def labels_json(
    n: int,
    pos: NDArray[np.int64],
    label: NDArray[np.int64],
    key: NDArray[np.int64],
    tok: list[str] | list[str | None],
    keys: list[str],
    suffix_node: NDArray[np.int64],
    suffixes: list[str],
) -> tuple[bytes, NDArray[np.int64]]:
    """The JSON array text of the labels of each of ``n`` shapes (UTF-8, one after the
    other) and their byte offsets ``(n + 1,)``, from the long form: entry ``i`` is value
    token ``tok[i]`` of key ``keys[key[i]]`` (a JSON string token; -1: an empty label)
    in label ``label[i]`` of shape ``pos[i]`` (non-decreasing); shape ``suffix_node[j]``
    (increasing) gets ``suffixes[j]`` as its last label. ValueError for entries out of
    order or range.
    """

def coded_present(
    columns: list[NDArray[np.int32]],
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """``(rows, codes, counts)``: the rows whose code is not negative and those codes, of
    each int32 column in turn, and their number per column. TypeError for a column that
    is not a 1-D int32 array.
    """

def string_offsets(
    rows: NDArray[np.int64], bounds: NDArray[np.int64], counts: NDArray[np.int64], n: int
) -> NDArray[np.uint32]:
    """The ``stringOffsets`` of ``m = len(counts)`` STRING columns of ``n`` rows, column
    after column, ``(m * (n + 1),)`` uint32: column ``j`` has the next ``counts[j]`` texts
    at ``rows`` (increasing in the column), text ``s`` being bytes ``bounds[s]`` to
    ``bounds[s + 1]``; offset ``i`` is the column's byte length in rows ``< i``
    (truncated to 32 bits). ValueError for rows out of order or range, counts that do not
    add up, decreasing bounds or a table too large.
    """

def narrow_string_offsets(
    rows: NDArray[np.int64], bounds: NDArray[np.int64], counts: NDArray[np.int64], n: int
) -> tuple[NDArray[np.uint8], NDArray[np.int64], NDArray[np.uint8]]:
    """:func:`string_offsets`, each column's ``n + 1`` offsets in the narrowest of
    UINT8, UINT16, UINT32 holding its total text length (below 2^8, 2^16; else 32 bits,
    truncated). Returns ``(data, start, width)``: the little-endian offsets of every
    column one after the other, each starting at a multiple of 8 bytes, the byte start
    of each column ``(m + 1,)`` (the last: the length) and its bytes per offset ``(m,)``.
    """

def planar_corner_uvs_into(
    uv: NDArray[np.float64],
    corner: NDArray[np.float64],
    corner_face: NDArray[np.int64],
    face_slot: NDArray[np.int64],
    origin: NDArray[np.float64],
    x_axis: NDArray[np.float64],
    y_axis: NDArray[np.float64],
) -> None:
    """Write planar texture coordinates into ``uv`` ``(2 c,)``: corner ``i`` (``corner``
    ``(3 c,)``) of a face with slot ``s = face_slot[corner_face[i]] >= 0`` gets
    ``d . x_axis[s]``, ``d . y_axis[s]`` with ``d = corner[i] - origin[s]`` (``(3 k,)``
    each), summed as numpy's ``einsum("ij,ij->i")``; other corners keep their values."""

def value_kinds(values: list[Any], offsets: NDArray[np.int64]) -> NDArray[np.uint8]:
    """The value types of columns of Python values, one mask per column ``(m,) uint8``:
    column ``j`` is ``values[offsets[j]:offsets[j + 1]]`` (``offsets`` ``(m + 1,)`` CSR
    over the list); bit 1 an exact ``str``, 2 a ``bool``, 4 an exact ``int``, 8 an exact
    ``float``, 16 anything else (subclasses, None, ...), 32 some value is not ``""``.
    """

def group_bounds(
    pos: NDArray[np.float64], verts: NDArray[np.int64], group: NDArray[np.int64], k: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Boxes ``(lo, hi)``, ``(3 * k,)`` each, of ``k`` groups of points: point ``verts[i]``
    of ``pos`` (x, y, z per point) is in group ``group[i]`` (negative: none); minimum and
    maximum as numpy's in the points' order (NaN propagates, of equal values the later
    is kept); an empty group keeps +inf / -inf. ValueError for a point or group out of
    range, or ``k`` larger than the points.
    """

# --- OBJ body (pgcad_core::objtext) ---

def obj_text(
    write: Callable[[bytes], Any],
    pos: NDArray[np.float64],
    corner_vertex: NDArray[np.int64],
    shift: NDArray[np.float64],
    y_up: bool,
    decimals: int,
    normals: NDArray[np.float64],
    uv: NDArray[np.float64] | None,
    corner_face: NDArray[np.int64],
    rings: NDArray[np.int64],
    triangles: NDArray[np.int64],
    triangle_face: NDArray[np.int64],
    groups: list[str],
    materials: list[str],
    prim_node: NDArray[np.int64],
    prim_material: NDArray[np.int64],
    prim_face: NDArray[np.int64],
) -> int:
    """The body of an OBJ file, handed to ``write`` in ``bytes`` chunks of about 256 KiB;
    returns the bytes written. ``v`` lines: the model vertices ``pos`` (x, y, z per
    vertex) the ``n`` corners use (``corner_vertex`` ``(n,)``), ascending, minus
    ``shift`` ``(3,)``, ``(x, z, -y)`` when ``y_up``, with ``decimals`` (at most 17)
    decimals; ``vn`` lines: ``normals`` ``(3 k,)``, one per face (6 decimals, ``y_up``
    too); ``vt`` lines: ``uv`` ``(2 n,)`` (6 decimals; None: no ``vt``); numbers digit
    for digit C's ``%.Nf``. Then face after face (``corner_face`` ``(n,)``
    non-decreasing): a face of one ring (``rings`` ``(k,)``) is one record ``f v/t/n ...``
    of its corners, another one record per triangle (``triangles`` ``(3 t,)`` corner
    indices, ``triangle_face`` ``(t,)``, in their order); ``v`` is the 1-based ``v``
    line of the corner's vertex, ``t`` the corner's (empty without ``uv``), ``n`` the
    face's. Before the first face ``prim_face[i]`` (non-decreasing, at most ``k``) of
    each primitive: ``g <groups[prim_node[i]]>`` when the group changes, then
    ``usemtl <materials[prim_material[i]]>``. ValueError naming the argument for
    inconsistent arrays or a coordinate that is not finite (before anything is written).
    """

# --- Tileset frame fit (pgcad_core::framefit) ---

def frame_fit(
    local: NDArray[np.float64],
    center: NDArray[np.float64],
    half: NDArray[np.float64],
    z0: float,
    coef: NDArray[np.float64],
) -> NDArray[np.float64]:
    """The fitted tileset-frame positions ``(3 * k,)`` of local points ``(3 * k,)``:
    ``(x + F0x, y + F0y, F0z) + (z - z0) * F1`` with ``F0``, ``F1`` the cubics of
    ``coef`` (row-major ``(10, 6)``: monomials ``u**i * v**j`` for ``(i, j)`` =
    (0,0) (0,1) (0,2) (0,3) (1,0) (1,1) (1,2) (2,0) (2,1) (3,0), columns F0 then F1) in
    ``u = (x - center[0]) / half[0]``, ``v = (y - center[1]) / half[1]``, by Horner's
    rule. ValueError for arrays of the wrong sizes, a half size not positive or a value
    that is not finite.
    """

def distinct_points(xy: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The distinct points of ``xy`` ``(2 n,)`` (x, y interleaved), compared bit for bit
    (NaN allowed): ``(first, inverse)``, the first position of each distinct point in
    order of first appearance and each point's rank among them."""

def open_rings_xyz(
    xy: NDArray[np.float64], offsets: NDArray[np.int64], flip: NDArray[np.int64]
) -> NDArray[np.float64]:
    """Closed rings of ``xy`` ``(2 c,)`` (CSR ``offsets`` ``(r + 1,)``, each ring at least
    its closing point) as x, y, 0 corners ``(3 (c - r),)``: without the closing point, or
    where ``flip`` is not 0 backwards from the closing point down to the second point."""

def gather_pairs(
    offsets: NDArray[np.int64], values: NDArray[np.int64], rows: NDArray[np.int64]
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Concatenate the CSR rows ``rows`` of pairs (``offsets`` into the pairs of
    ``values`` ``(2 p,)``, e.g. float64 points viewed as int64): ``(values (2 t,), owner
    (t,))``, as :func:`csr_gather` gathers single values (offsets read and checked at
    the rows gathered only)."""

def tag_columns(
    offsets: NDArray[np.int64],
    key_codes: NDArray[np.int64],
    value_codes: NDArray[np.int64],
    n_strings: int,
    rows: NDArray[np.int64],
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int32]]:
    """The label columns of tags (CSR ``offsets`` into entries ``key_codes``/``value_codes``,
    codes into ``n_strings`` texts) at rows ``rows`` (not empty): ``(keys, cats,
    cat_offsets, codes)``, the keys' text codes by first appearance, each key's category
    text codes by first appearance (``cat_offsets`` per key), and per key per row taken
    the category code (-1: none), key after key. All empty (``cat_offsets`` too) when a
    row has a key twice."""
