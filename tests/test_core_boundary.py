"""Every entry point of the Rust core (``pgcad._core``) refuses bad arguments with a
``ValueError`` naming the argument (``TypeError`` for a wrong dtype, ``OSError`` for an
unreadable file): never a ``PanicException`` (a ``BaseException``), an abort or a hang.

Each entry point has a small valid call (``CALLS``) and a description of its arguments
(``KINDS``: float arrays, CSR offsets, index arrays, sizes); the tests derive the bad
calls from them: 2-D, empty and wrongly typed arrays, NaN and infinite coordinates,
offsets that do not start at 0, decrease or end past the data, out-of-range and
negative indices, negative and huge sizes, and random arrays of random lengths
(hypothesis).
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pgcad.data
from pgcad import _core

F = np.float64
I = np.int64  # noqa: E741


def f64(*v: float) -> np.ndarray:
    return np.array(v, dtype=F)


def i64(*v: int) -> np.ndarray:
    return np.array(v, dtype=I)


# a unit square and a unit cube, the data of the valid calls
SQ2 = f64(0, 0, 1, 0, 1, 1, 0, 1)
SQ3 = f64(0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0)
CUBE_PTS = np.array([[(i & 1), (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=F).ravel()
CUBE_FACES = i64(0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5)
SIX = np.arange(0, 25, 4, dtype=I)
EDGES = _core.ring_edges(CUBE_FACES, SIX, 8)[2]

# per entry point: a valid call (positional arguments) ...
CALLS: dict[str, tuple[Any, ...]] = {
    "triangulate_batch": (SQ2, i64(0, 4), i64(0, 1)),
    "triangulate_batch_3d": (SQ3, f64(0, 0, 1), i64(0, 4), i64(0, 1)),
    "unique_first": (i64(3, 1, 3), 4),
    "line_points": (i64(1, 1, 0), f64(0, 0, 0.5), f64(2, 1, 3), 10.0),
    "plane_coords": (SQ3, i64(0, 1, 2, 3), i64(0, 4), f64(0, 0, 0, 1, 0, 0, 0, 1, 0)),
    "frame_points": (f64(1, 2, 3), i64(0), f64(0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1)),
    "copies_in_frames": (f64(1, 2, 3), f64(0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1)),
    "copy_errors": (
        f64(1, 2, 3),
        f64(0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1),
        i64(1),
        f64(0, 0, 0, 1, 2, 4),
    ),
    "placed_bounds": (f64(1, 2, 3, 0, 0, 0), f64(0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1)),
    "trs_batch": (np.eye(4).ravel(), 1e-6),
    "copy_check": (
        i64(0, 1),
        i64(0),
        i64(0, 3),
        i64(0, 1, 2),
        f64(0, 0, 0, 1, 0, 0, 0, 1, 0),
        i64(0),
        1,
        i64(3),
        i64(0),
        f64(0, 0, 0, 1, 0, 0, 0, 1, 0),
        f64(0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1),
    ),
    "csr_gather": (i64(0, 2, 5), i64(10, 11, 20, 21, 22), i64(1, 0)),
    "distinct_points": (f64(0, 1, 2, 3, 0, 1),),
    "open_rings_xyz": (f64(0, 0, 1, 0, 0, 1, 0, 0), i64(0, 4), i64(1)),
    "gather_pairs": (i64(0, 1, 3), i64(1, 2, 3, 4, 5, 6), i64(1, 0)),
    "tag_columns": (i64(0, 2, 3), i64(0, 1, 0), i64(2, 3, 4), 5, i64(1, 1)),
    "expand_level": (i64(0, 2, 5), i64(10, 11, 20, 21, 22), i64(7, 1, 3, 0), i64(1, 2, 0, 2)),
    "face_mesh": (
        i64(0, 1, 3),
        i64(0, 1, 2),
        i64(0, 3, 7, 10),
        np.arange(10, dtype=I),
        np.arange(30, dtype=F) % 7,
        f64(0, 0, 1, 0, 0, 1),
        i64(1, 0),
    ),
    "gltf_corners": (
        f64(1, 2, 3, 0.1, 0, 0),
        f64(1, 1, 0),
        f64(0, -1, 0, 0, 0, 1),
        i64(1, 0),
        i64(7, 9),
    ),
    "gltf_uvs": (f64(0.25, 0.75, 0, 1),),
    "gltf_placed_corners": (
        f64(1, 2, 3, 0.1, 0, 0),
        i64(1, 0, 1),
        f64(1, 1, 0),
        f64(0, -1, 0, 0, 0, 1),
        i64(1, 0, 0),
        i64(7, 9),
        i64(0, 1, 3),
    ),
    "corner_uvs": (i64(1, -1, 0), i64(0, 2, 3, 4), f64(0, 0, 1, 1, 2, 2, 3, 3), 4),
    "face_planes": (
        i64(0, 1, 2),
        i64(0, 1),
        i64(0, 3, 7),
        i64(0, 1, 2, 3, 4, 5, 6),
        f64(1, 1, 0, 4, 1, 0, 4, 3, 0, 0, 0, 0, 2, 0, 0, 2, 0, 3, 0, 0, 3),
        f64(0, 0, 1, 0, -1, 0),
        i64(1, 0),
    ),
    "planar_uvs": (
        i64(0, 1, 2),
        i64(0, 1),
        i64(0, 3, 7),
        i64(0, 1, 2, 3, 4, 5, 6),
        f64(1, 1, 0, 4, 1, 0, 4, 3, 0, 0, 0, 0, 2, 0, 0, 2, 0, 3, 0, 0, 3),
        f64(0, 0, 1, 0, -1, 0),
        i64(1, 0),
        2.0,
        4.0,
    ),
    "scope_bounds": (f64(1, 0, 0, 0, 1, 0, 0, 0, 1), f64(0, 0, 0), f64(1, 2, 3), i64(0), i64(0)),
    "copies_in_frames_into": (
        f64(1, 2, 3),
        f64(0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1),
        np.zeros(3, dtype=F),
    ),
    "recess_soup": (
        f64(0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, 0),
        i64(0),
        f64(1),
        f64(2),
        f64(1),
        f64(2.5),
        f64(0.2),
        i64(0),
        np.zeros(24, dtype=F),
    ),
    "face_rings": (i64(0, 1, 3), i64(0, 1, 2), i64(0, 3, 7, 10), np.arange(10, dtype=I), i64(1, 0)),
    "polygon_geometry": (SQ3, i64(0, 1, 2, 3), i64(0, 4), i64(0, 1)),
    "skeleton_batch": (SQ2, i64(0, 4), i64(0, 1), f64(1, 1, 1, 1)),
    "nearest_segments": (f64(0, 0), f64(1, 0), f64(0.5, 1), 2.0),
    "points_in_faces": (f64(0.5, 0.5), i64(0), i64(0), SQ2, i64(0, 4), i64(0, 1)),
    "box_pairs": (f64(0, 0, 1, 1), f64(0.5, 0.5, 2, 2, 3, 3, 4, 4)),
    "small_ring_crossings": (f64(0, 0, 4, 4, 4, 0, 0, 4), i64(0), i64(4)),
    "clean_rings": (f64(0, 0, 0, 1, 0, 0, 1, 0, 0, 1, 1, 0), i64(4), f64(1e-12), 1e-18),
    "ring_extents": (SQ3, i64(4)),
    "ring_fan_areas": (SQ3, i64(4)),
    "band_split": (f64(0, 0, 0, 4, 0, 0, 2, 2, 2), i64(0, 1, 2), i64(0, 3), i64(0), f64(1), 1),
    "weld_clusters": (f64(0, 0, 0, 1e-9, 0, 0), i64(0, 0), f64(1e-6, 1e-6)),
    "check_polyhedra": (CUBE_PTS, CUBE_FACES, SIX, np.arange(7, dtype=I), np.zeros(6, I), 1),
    "ring_edges": (CUBE_FACES, SIX, 8),
    "roof_edge_kinds": (
        CUBE_PTS,
        CUBE_FACES,
        SIX,
        np.arange(7, dtype=I),
        np.tile(f64(0, 0, 1), 6),
        np.zeros(6, I),
        f64(0, 0, 1),
        i64(0, 3, 1, 1, 1, 1),
        np.arange(6, dtype=I),
        EDGES,
    ),
    "piecewise_linear": (f64(0.5), i64(0), f64(0, 1), f64(0, 2), 2),
    "json_int_lists": (i64(0, 1, 2, -1), [i64(0, 2, 4), i64(0, 2)]),
    "local_ids": (i64(0, 2, 4), i64(5, 2, 5, 7), 8),
    "json_objects": (i64(0, -1, 1, 1), 2, b'"a":1"b":"x"', i64(0, 5, 12)),
    "utf8_concat": (["a", "é", ""],),
    "json_int_lists_csr": (i64(0, 1, 2, -1), [i64(0, 2, 4), i64(0, 2)]),
    "json_objects_csr": (i64(0, -1, 1, 1), 2, b'"a":1"b":"x"', i64(0, 5, 12)),
    "json_array_items": (b'["a,",[1,2]]',),
    "concat_rows": (2, [(b"ab", i64(0, 1, 2), None), (b":", None, i64(0, -1))], i64(1, 0)),
    "labels_json": (
        3,
        i64(0, 0, 2),
        i64(0, 1, 2),
        i64(0, 0, -1),
        ["1", "2", ""],
        ['"K"'],
        i64(1),
        ['{"G":"x"}'],
    ),
    "coded_present": ([np.array([-1, 0, 2], np.int32), np.array([1, -1, -1], np.int32)],),
    "text_gather": (b"abcde", i64(0, 2, 2, 5), i64(2, 0, 1, 0)),
    "latest_by_key": (i64(0, 0, 0, 2), i64(0, 0, 1, -1), i64(10, 11, 12, 13), 2),
    "labels_json_pooled": (
        3,
        i64(0, 0, 2),
        i64(0, 1, 2),
        i64(0, 0, -1),
        i64(1, 2, 0),
        b'"K"12{"G":"x"}',
        i64(0, 3, 4, 5, 14),
        i64(1),
        i64(3),
    ),
    "string_offsets": (i64(1, 0, 2), i64(0, 2, 3, 5), i64(1, 2), 3),
    "narrow_string_offsets": (i64(1, 0, 2), i64(0, 2, 3, 5), i64(1, 2), 3),
    "value_kinds": (["", "a", "b"], i64(0, 1, 3)),
    "planar_corner_uvs_into": (
        np.zeros(4, dtype=F),
        f64(1, 2, 3, 0, 0, 0),
        i64(1, 0),
        i64(-1, 0),
        f64(1, 0, 1),
        f64(0, 1, 0),
        f64(0.6, 0, 0.8),
    ),
    "group_bounds": (f64(0, 0, 0, 2, 1, 5, -1, 3, 0.5), i64(0, 1, 2), i64(0, 0, -1), 1),
    "frame_fit": (f64(1, 2, 3), f64(0, 0), f64(100, 100), 0.0, np.zeros(60)),
    "flat_mitre_buffers": (f64(0, 0, 10, 0, 10, 10), i64(0, 3), f64(1.0), 5.0),
    "certainly_simple_rings": (f64(0, 0, 1, 0, 1, 1, 0, 1, 0, 0), i64(0, 5), 64),
    "ring_ccw": (f64(0, 0, 1, 0, 1, 1, 0, 1, 0, 0), i64(0, 5)),
    "rings_in_rings": (
        f64(0, 0, 2, 0, 2, 2, 0, 2, 0, 0),
        i64(0, 5),
        f64(0, 0, 1, 0, 1, 1, 0, 0),
        i64(0, 4),
        i64(0),
        i64(0),
    ),
    "obj_text": (  # a quad (face 0) and a face of 2 rings written as 2 triangles (face 1)
        lambda b: None,
        f64(0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0),
        i64(0, 1, 2, 3, 0, 1, 2),
        f64(0, 0, 0),
        True,
        6,
        f64(0, 0, 1, 0, 0, 1),
        f64(0, 0, 1, 0, 1, 1, 0, 1, 0, 0, 1, 0, 1, 1),
        i64(0, 0, 0, 0, 1, 1, 1),
        i64(1, 2),
        i64(4, 5, 6, 6, 5, 4),
        i64(1, 1),
        ["g"],
        ["m"],
        i64(0),
        i64(0),
        i64(0),
    ),
}

# ... and what each argument is: "f" float array (finite), "f*" float array where NaN is
# allowed (per-item status), "o" CSR offsets, "g" CSR offsets read (and checked) only at
# the rows gathered, "i" index array, "v" int values, "n" size,
# "x" a float scalar, "s" a str, "S" a list of str, "O" a list
# of CSR offsets, "b" bytes, "C" a list of concat_rows columns (bytes, offsets or None,
# codes or None), "r" an optional array of rows (the whole selection when empty)
KINDS: dict[str, tuple[tuple[str, str], ...]] = {
    "triangulate_batch": (("coords", "f"), ("ring_offsets", "o"), ("poly_offsets", "o")),
    "triangulate_batch_3d": (
        ("coords", "f"),
        ("normals", "f*"),
        ("ring_offsets", "o"),
        ("poly_offsets", "o"),
    ),
    "unique_first": (("ids", "i"), ("bound", "n")),
    "line_points": (("wall", "v"), ("c", "f"), ("t", "f"), ("q", "x")),
    "plane_coords": (("pos", "f"), ("verts", "i"), ("face_offsets", "o"), ("frames", "f")),
    "frame_points": (("local", "f"), ("group", "i"), ("frames", "f")),
    "copies_in_frames": (("points", "f"), ("frames", "f")),
    "copy_errors": (("points", "f"), ("frames", "f"), ("verts", "i"), ("pos", "f*")),
    "placed_bounds": (("points", "f"), ("frames", "f")),
    "trs_batch": (("matrices", "f*"), ("tol", "x")),
    "copy_check": (
        ("f_woff", "g"),
        ("f_w", "i"),
        ("w_voff", "g"),
        ("w_v", "i"),
        ("pos", "f*"),
        ("faces", "i"),
        ("nf", "n"),
        ("ring_len", "v"),
        ("ring_face", "v"),
        ("points", "f"),
        ("frames", "f"),
    ),
    "csr_gather": (("offsets", "g"), ("values", "v"), ("rows", "i")),
    "distinct_points": (("xy", "f*"),),
    "open_rings_xyz": (("xy", "f*"), ("offsets", "o"), ("flip", "v")),
    "gather_pairs": (("offsets", "g"), ("values", "v"), ("rows", "i")),
    "tag_columns": (
        ("offsets", "o"),
        ("key_codes", "i"),
        ("value_codes", "i"),
        ("n_strings", "n"),
        ("rows", "i"),
    ),
    "expand_level": (("offsets", "g"), ("values", "v"), ("items", "i"), ("mode", "v")),
    "face_mesh": (
        ("f_woff", "g"),
        ("f_w", "i"),
        ("w_voff", "g"),
        ("w_v", "i"),
        ("pos", "f"),
        ("f_normal", "f*"),
        ("faces", "i"),
    ),
    "gltf_corners": (
        ("pos", "f*"),
        ("center", "f*"),
        ("face_normals", "f*"),
        ("corner_face", "i"),
        ("face_node", "v"),
    ),
    "gltf_uvs": (("uv", "f*"),),
    "gltf_placed_corners": (
        ("pos", "f*"),
        ("corner_vertex", "i"),
        ("center", "f*"),
        ("face_normals", "f*"),
        ("corner_face", "i"),
        ("face_node", "v"),
        ("prim_corners", "o"),
    ),
    "corner_uvs": (("uv_start", "v"), ("face_corners", "o"), ("uv_data", "f*"), ("n_corners", "n")),
    "face_planes": (
        ("f_woff", "g"),
        ("f_w", "i"),
        ("w_voff", "g"),
        ("w_v", "i"),
        ("pos", "f"),
        ("normals", "f"),
        ("faces", "i"),
    ),
    "planar_uvs": (
        ("f_woff", "g"),
        ("f_w", "i"),
        ("w_voff", "g"),
        ("w_v", "i"),
        ("pos", "f"),
        ("normals", "f"),
        ("faces", "i"),
        ("tile_u", "x"),
        ("tile_v", "x"),
    ),
    "scope_bounds": (
        ("axes", "f"),
        ("anchor", "f"),
        ("pos", "f"),
        ("verts", "i"),
        ("owner", "i"),
    ),
    # "w": an output array written in place (contiguous, of the size the others give)
    "copies_in_frames_into": (("points", "f"), ("frames", "f"), ("out", "w")),
    "recess_soup": (
        ("frames", "f"),
        ("wall", "i"),
        ("x0", "f"),
        ("x1", "f"),
        ("y0", "f"),
        ("y1", "f"),
        ("depth", "f"),
        ("no_bottom", "v"),
        ("points", "w"),
    ),
    "face_rings": (("f_woff", "g"), ("f_w", "i"), ("w_voff", "g"), ("w_v", "v"), ("faces", "i")),
    "polygon_geometry": (("pos", "f"), ("verts", "i"), ("ring_offsets", "o"), ("face_rings", "o")),
    "skeleton_batch": (
        ("coords", "f"),
        ("ring_offsets", "o"),
        ("poly_offsets", "o"),
        ("weights", "f*"),
    ),
    "nearest_segments": (("a", "f"), ("b", "f"), ("points", "f*"), ("max_distance", "x")),
    "points_in_faces": (
        ("points", "f"),
        ("pair_point", "i"),
        ("pair_face", "i"),
        ("xy", "f"),
        ("ring_off", "o"),
        ("face_off", "o"),
    ),
    "box_pairs": (("query", "f"), ("tree", "f")),
    "small_ring_crossings": (("q", "f"), ("starts", "v"), ("lengths", "v")),
    "clean_rings": (("points", "f"), ("lengths", "v"), ("tol2", "f*"), ("spike2", "x")),
    "ring_extents": (("points", "f"), ("lengths", "v")),
    "ring_fan_areas": (("points", "f"), ("lengths", "v")),
    "band_split": (
        ("pts", "f"),
        ("corners", "i"),
        ("ring_offsets", "o"),
        ("ring_row", "i"),
        ("levels", "f"),
        ("m", "n"),
    ),
    "weld_clusters": (("pts", "f"), ("group", "v"), ("r", "f")),
    "check_polyhedra": (
        ("pts", "f"),
        ("corners", "i"),
        ("ring_offsets", "o"),
        ("face_rings", "o"),
        ("face_poly", "i"),
        ("n_poly", "n"),
    ),
    "ring_edges": (("corners", "i"), ("ring_offsets", "o"), ("n_points", "n")),
    "roof_edge_kinds": (
        ("pos", "f"),
        ("corners", "i"),
        ("ring_offsets", "o"),
        ("face_rings", "o"),
        ("normals", "f"),
        ("face_group", "i"),
        ("group_up", "f"),
        ("face_part", "v"),
        ("face_src", "v"),
        ("edge_corners", "i"),
    ),
    "piecewise_linear": (("t", "f"), ("row", "i"), ("knots", "f"), ("values", "f"), ("m", "n")),
    "json_int_lists": (("values", "v"), ("levels", "O")),
    "local_ids": (("offsets", "o"), ("ids", "i"), ("n_ids", "n")),
    "json_objects": (("codes", "v"), ("n_keys", "n"), ("blob", "b"), ("offsets", "o")),
    "utf8_concat": (("items", "S"),),
    "json_int_lists_csr": (("values", "v"), ("levels", "O")),
    "json_objects_csr": (("codes", "v"), ("n_keys", "n"), ("blob", "b"), ("offsets", "o")),
    "json_array_items": (("text", "b"),),
    "concat_rows": (("n_rows", "n"), ("columns", "C"), ("rows", "r")),
    "labels_json": (
        ("n", "n"),
        ("pos", "i"),
        ("label", "v"),
        ("key", "v"),
        ("tok", "S"),
        ("keys", "S"),
        ("suffix_node", "i"),
        ("suffixes", "S"),
    ),
    # "J": a list of int32 arrays
    "coded_present": (("columns", "J"),),
    "text_gather": (("blob", "b"), ("offsets", "o"), ("refs", "i")),
    "latest_by_key": (("pos", "v"), ("key", "v"), ("refs", "v"), ("n_keys", "n")),
    "labels_json_pooled": (
        ("n", "n"),
        ("pos", "i"),
        ("label", "v"),
        ("key", "v"),
        ("refs", "i"),
        ("blob", "b"),
        ("offsets", "o"),
        ("suffix_node", "i"),
        ("suffixes", "i"),
    ),
    "string_offsets": (("rows", "i"), ("bounds", "v"), ("counts", "v"), ("n", "n")),
    "narrow_string_offsets": (("rows", "i"), ("bounds", "v"), ("counts", "v"), ("n", "n")),
    "value_kinds": (("values", "S"), ("offsets", "o")),
    "planar_corner_uvs_into": (
        ("uv", "w"),
        ("corner", "f*"),
        ("corner_face", "i"),
        ("face_slot", "v"),
        ("origin", "f*"),
        ("x_axis", "f*"),
        ("y_axis", "f*"),
    ),
    "group_bounds": (("pos", "f*"), ("verts", "i"), ("group", "v"), ("k", "n")),
    # "c" a callable taking bytes, "B" a bool
    "frame_fit": (("local", "f"), ("center", "f"), ("half", "f"), ("z0", "x"), ("coef", "f")),
    "flat_mitre_buffers": (("xy", "f*"), ("offsets", "o"), ("half", "f*"), ("mitre_limit", "x")),
    "certainly_simple_rings": (("xy", "f*"), ("offsets", "o"), ("max_points", "n")),
    "ring_ccw": (("xy", "f*"), ("offsets", "o")),
    "rings_in_rings": (
        ("a", "f*"),
        ("a_off", "o"),
        ("b", "f*"),
        ("b_off", "o"),
        ("pairs_a", "i"),
        ("pairs_b", "i"),
    ),
    "obj_text": (
        ("write", "c"),
        ("pos", "f"),
        ("corner_vertex", "i"),
        ("shift", "f"),
        ("y_up", "B"),
        ("decimals", "n"),
        ("normals", "f"),
        ("uv", "f"),
        ("corner_face", "i"),
        ("rings", "v"),
        ("triangles", "i"),
        ("triangle_face", "i"),
        ("groups", "S"),
        ("materials", "S"),
        ("prim_node", "i"),
        ("prim_material", "i"),
        ("prim_face", "i"),
    ),
}

ARRAY_KINDS = {"f", "f*", "o", "g", "i", "v"}


def call(name: str, args: tuple[Any, ...]) -> Any:
    """Call ``_core.name``; a panic (``BaseException`` that is no ``Exception``) fails."""
    try:
        return getattr(_core, name)(*args)
    except Exception:
        raise
    except BaseException as e:  # pyo3's PanicException
        pytest.fail(f"{name} panicked: {type(e).__name__}: {e}")


def refuses(name: str, args: tuple[Any, ...], arg: str, exc: type[Exception] = ValueError) -> None:
    """``_core.name(*args)`` raises ``exc`` naming ``arg``."""
    with pytest.raises(exc) as info:
        call(name, args)
    assert arg in str(info.value), f"{name}: {info.value!r} does not name {arg}"


# per-shape entry points: small Python sequences in, a few floats or None out
PER_SHAPE = {"check_flat_ring": 1, "check_flat_face": 2}

point = st.tuples(*[st.floats(allow_nan=True, allow_infinity=True)] * 3)


@settings(max_examples=300, deadline=None)
@given(st.lists(point, max_size=20))
def test_per_shape_ring_check_never_panics(ring: list[tuple[float, float, float]]) -> None:
    out = call("check_flat_ring", (ring,))
    assert out is None or (len(out) == 5 and out[1] > 0)
    if any(not np.isfinite(c) for p in ring for c in p):
        assert out is None  # a non-finite corner is left to the general path


@settings(max_examples=200, deadline=None)
@given(st.lists(st.lists(point, max_size=8), max_size=4))
def test_per_shape_face_check_never_panics(rings: list[list[tuple[float, float, float]]]) -> None:
    out = call("check_flat_face", (rings,))
    assert out is None or (len(out[3]) == len(rings) - 1 and out[1] > 0)


@pytest.mark.parametrize("name", sorted(PER_SHAPE))
@pytest.mark.parametrize("bad", [None, 3, "abc", [(1.0, 2.0)], [[1.0, "x", 2.0]], [None]])
def test_per_shape_checks_refuse_what_is_not_points(name: str, bad: Any) -> None:
    arg = [bad] if name == "check_flat_face" and isinstance(bad, list) else bad
    with pytest.raises((TypeError, ValueError)):
        call(name, (arg,))


def replaced(name: str, k: int, value: Any) -> tuple[Any, ...]:
    args = list(CALLS[name])
    args[k] = value
    return tuple(args)


def cases(kinds: set[str]) -> list[tuple[str, int, str]]:
    return [
        (name, k, arg)
        for name, spec in KINDS.items()
        for k, (arg, kind) in enumerate(spec)
        if kind in kinds
    ]


def ids(c: tuple[str, int, str]) -> str:
    return f"{c[0]}-{c[2]}"


def test_every_entry_point_is_covered() -> None:
    functions = {n for n in dir(_core) if callable(getattr(_core, n)) and not n.startswith("_")}
    # a path (and lists of boxes); nothing to check
    no_arrays = {"read_osm_pbf", "read_osm_pbf_tiles", "release_free_memory"}
    assert functions == set(KINDS) | no_arrays | set(PER_SHAPE)
    for name, args in CALLS.items():
        assert len(args) == len(KINDS[name]), name
        call(name, args)  # the valid calls work


@pytest.mark.parametrize("case", cases(ARRAY_KINDS), ids=ids)
def test_arrays_must_be_one_dimensional(case: tuple[str, int, str]) -> None:
    name, k, arg = case
    a = CALLS[name][k]
    refuses(name, replaced(name, k, np.stack([a, a])), arg)
    refuses(name, replaced(name, k, a.reshape(1, -1)), arg)


@pytest.mark.parametrize("case", cases(ARRAY_KINDS), ids=ids)
def test_wrong_dtypes_are_type_errors_naming_the_argument(case: tuple[str, int, str]) -> None:
    name, k, arg = case
    a = CALLS[name][k]
    other = a.astype(np.int32) if a.dtype == F else a.astype(F)
    refuses(name, replaced(name, k, other), arg, TypeError)
    refuses(name, replaced(name, k, a.tolist()), arg, TypeError)


@pytest.mark.parametrize("case", cases(ARRAY_KINDS), ids=ids)
def test_non_contiguous_arrays_are_read_correctly(case: tuple[str, int, str]) -> None:
    name, k, _arg = case
    a = CALLS[name][k]
    strided = np.repeat(a, 2)[::2]
    assert not strided.flags.c_contiguous or len(a) <= 1
    want, got = call(name, CALLS[name]), call(name, replaced(name, k, strided))
    for w, g in zip(want, got, strict=True) if isinstance(want, tuple) else [(want, got)]:
        np.testing.assert_array_equal(w, g)


# the arrays that may be empty while the others of the valid call are not: nothing to
# query or classify
MAY_BE_EMPTY = {
    ("nearest_segments", "points"),
    ("box_pairs", "query"),
    ("box_pairs", "tree"),
    ("roof_edge_kinds", "edge_corners"),
    ("unique_first", "ids"),
    ("copies_in_frames", "points"),
    ("copies_in_frames", "frames"),
    ("trs_batch", "matrices"),
    ("csr_gather", "rows"),
    ("text_gather", "refs"),
    ("distinct_points", "xy"),
    ("gather_pairs", "rows"),
    ("face_rings", "faces"),
    ("face_mesh", "faces"),
    ("gltf_uvs", "uv"),
    ("face_planes", "faces"),
    ("planar_uvs", "faces"),
    ("json_objects", "codes"),
    ("json_objects_csr", "codes"),
    ("frame_fit", "local"),
}


@pytest.mark.parametrize("case", cases(ARRAY_KINDS), ids=ids)
def test_empty_arrays_are_refused_or_give_empty_results(case: tuple[str, int, str]) -> None:
    name, k, arg = case
    a = CALLS[name][k]
    if (name, arg) not in MAY_BE_EMPTY:
        with pytest.raises(ValueError):
            call(name, replaced(name, k, a[:0]))
        return
    out = call(name, replaced(name, k, a[:0]))
    # (the CSR offsets of no texts are [0])
    assert all(len(o) == 0 or (isinstance(o, np.ndarray) and o.tolist() == [0])
               for o in (out if isinstance(out, tuple) else (out,)))  # fmt: skip


@pytest.mark.parametrize("case", cases({"f"}), ids=ids)
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coordinates_are_refused(case: tuple[str, int, str], bad: float) -> None:
    name, k, arg = case
    a = CALLS[name][k].copy()
    a[-1] = bad
    refuses(name, replaced(name, k, a), arg)


@pytest.mark.parametrize("case", cases({"o"}), ids=ids)
def test_malformed_offsets_are_refused(case: tuple[str, int, str]) -> None:
    name, k, arg = case
    o = CALLS[name][k]
    bad = {
        "negative": np.concatenate([[-1], o[1:]]),
        "not from 0": o + 1,
        "decreasing": np.concatenate([o[:1], [o[-1] + 5], o[1:]]),
        "short end": np.concatenate([o[:-1], [o[-1] - 1]]) if o[-1] > 0 else o + 1,
        "long end": np.concatenate([o[:-1], [o[-1] + 1]]),
        "huge": np.concatenate([o[:-1], [2**62]]),
        "empty": o[:0],
    }
    for what, v in bad.items():
        with pytest.raises(ValueError) as info:
            call(name, replaced(name, k, v.astype(I)))
        assert arg in str(info.value), (what, str(info.value))


@pytest.mark.parametrize("case", cases({"g"}), ids=ids)
def test_gathered_rows_with_malformed_offsets_are_refused(case: tuple[str, int, str]) -> None:
    name, k, arg = case
    o = CALLS[name][k]
    bad = {
        "negative": np.concatenate([[-1], o[1:]]),
        "decreasing": np.concatenate([o[:1], [o[-1] + 5], o[1:]]),
        "beyond the values": np.concatenate([o[:-1], [o[-1] + 1]]),
        "huge": np.concatenate([o[:-1], [2**62]]),
    }
    for what, v in bad.items():
        with pytest.raises(ValueError) as info:
            call(name, replaced(name, k, v.astype(I)))
        assert arg in str(info.value) or "rows" in str(info.value), (what, str(info.value))


def test_gathers_read_only_the_rows_they_take() -> None:
    # a malformed row that is not gathered is not read (no whole-model pass per call)
    g, owner = call("csr_gather", (i64(0, 2, -7), i64(1, 2), i64(0, 0)))
    assert g.tolist() == [1, 2, 1, 2] and owner.tolist() == [0, 0, 1, 1]
    verts, ring_len, ring_face, ring_no = call("face_rings", CALLS["face_rings"])
    assert verts.tolist() == [3, 4, 5, 6, 7, 8, 9, 0, 1, 2]
    assert ring_len.tolist() == [4, 3, 3] and ring_face.tolist() == [0, 0, 1]
    assert ring_no.tolist() == [0, 1, 0]
    uv, frames, starts, corner_face = call("face_planes", CALLS["face_planes"])
    assert starts.tolist() == [0, 4] and corner_face.tolist() == [0, 0, 0, 0, 1, 1, 1]
    assert uv[:8].tolist() == [0, 0, 2, 0, 2, 3, 0, 3] and frames[12:15].tolist() == [1, 1, 0]


@pytest.mark.parametrize("case", cases({"i"}), ids=ids)
@pytest.mark.parametrize("bad", [-1, 2**31, 2**62, -(2**63)])
def test_out_of_range_indices_are_refused(case: tuple[str, int, str], bad: int) -> None:
    name, k, arg = case
    a = CALLS[name][k].copy()
    a[-1] = bad
    refuses(name, replaced(name, k, a), arg)


@pytest.mark.parametrize("case", cases({"n"}), ids=ids)
@pytest.mark.parametrize("bad", [-1, -(2**70), 2**64, 2**70])
def test_sizes_out_of_range_are_refused(case: tuple[str, int, str], bad: int) -> None:
    name, k, arg = case
    refuses(name, replaced(name, k, bad), arg)


def test_huge_sizes_allocate_nothing_or_are_refused() -> None:
    # unique_first used to allocate a mark array of `bound` bytes (abort at 2**40)
    assert call("unique_first", (i64(3, 1, 3), 2**40)).tolist() == [0, 1]
    assert call("unique_first", (i64(2**40 - 1, 5, 2**40 - 1), 2**40)).tolist() == [0, 1]
    # ring_edges sizes its buckets by the points used, not by n_points
    assert len(call("ring_edges", (CUBE_FACES, SIX, 2**40))[0]) == 24
    # check_polyhedra: more polyhedra than faces and points can describe
    refuses("check_polyhedra", replaced("check_polyhedra", 5, 2**40), "n_poly")
    # band_split / piecewise_linear: `m` never sizes an allocation by itself
    refuses("band_split", replaced("band_split", 5, 2**40), "levels")
    empty = (f64(), i64(), i64(0), i64(), f64(), 2**40)
    assert len(call("band_split", empty)[3]) == 1
    assert len(call("piecewise_linear", (f64(), i64(), f64(), f64(), 2**40))) == 0
    # weld_clusters renumbers sparse groups instead of a bucket per group id
    lab = call("weld_clusters", replaced("weld_clusters", 1, i64(2**62, 2**62)))
    assert lab.tolist() == [0, 0]


def test_value_checks_of_parameters() -> None:
    refuses("nearest_segments", replaced("nearest_segments", 3, float("nan")), "max_distance")
    refuses("nearest_segments", replaced("nearest_segments", 3, -1.0), "max_distance")
    refuses("nearest_segments", replaced("nearest_segments", 1, f64(1, 0, 2, 0)), "b")
    refuses("points_in_faces", replaced("points_in_faces", 2, i64(0, 0)), "pair_face")
    refuses("weld_clusters", replaced("weld_clusters", 2, f64(1, -1)), "r")
    refuses("band_split", (*replaced("band_split", 4, f64(2, 1))[:5], 2), "levels")
    refuses("piecewise_linear", replaced("piecewise_linear", 2, f64(1, 0)), "knots")
    refuses("piecewise_linear", replaced("piecewise_linear", 4, 1), "m")
    refuses("plane_coords", replaced("plane_coords", 3, f64(0, 0, 0)), "frames")
    refuses("triangulate_batch_3d", replaced("triangulate_batch_3d", 1, f64(0, 1)), "normals")
    refuses("skeleton_batch", replaced("skeleton_batch", 3, f64(1, 1)), "weights")
    refuses("frame_points", replaced("frame_points", 0, f64(1, 2)), "local")
    for q in (0.0, -1.0, float("nan"), float("inf")):
        refuses("line_points", replaced("line_points", 3, q), "q")
    refuses("line_points", replaced("line_points", 1, f64(0, 0)), "c")
    assert all(len(o) == 0 for o in call("line_points", (i64(), f64(), f64(), 1.0)))


def test_nan_where_it_is_a_per_item_status() -> None:
    # a zero normal: the polygon's own orients it; a NaN normal: a broken face, no triangles
    tris, off = call("triangulate_batch_3d", replaced("triangulate_batch_3d", 1, f64(0, 0, 0)))
    assert off.tolist() == [0, 2] and sorted(set(tris.tolist())) == [0, 1, 2, 3]
    for bad in ([np.nan, 0, 1], [np.inf, 1, 1]):
        tris, off = call("triangulate_batch_3d", replaced("triangulate_batch_3d", 1, f64(*bad)))
        assert off.tolist() == [0, 0] and len(tris) == 0
    # a NaN weight fails only its polygon; a NaN query point has no nearest segment
    *_, status = call("skeleton_batch", replaced("skeleton_batch", 3, f64(1, np.nan, 1, 1)))
    assert status.tolist() == [_core.SKELETON_FAILED]
    seg, dist, _ = call("nearest_segments", replaced("nearest_segments", 2, f64(np.nan, 0)))
    assert seg.tolist() == [-1] and np.isinf(dist[0])


def test_text_encoders_list_and_value_arguments() -> None:
    # lists of arrays: each element is checked like an array argument
    levels = CALLS["json_int_lists"][1]
    refuses("json_int_lists", replaced("json_int_lists", 1, [levels[0].reshape(1, -1)]), "levels")
    refuses("json_int_lists", replaced("json_int_lists", 1, [levels[0] + 1]), "levels")
    refuses("json_int_lists", replaced("json_int_lists", 1, [i64(0, 4)] * 17), "levels")
    refuses("json_int_lists", replaced("json_int_lists", 1, [f64(0, 4)]), "levels", TypeError)
    # the valid calls' results
    assert call("json_int_lists", CALLS["json_int_lists"]) == [b"[[0,1],[2,null]]"]
    local, off, members = call("local_ids", CALLS["local_ids"])
    assert (local.tolist(), off.tolist(), members.tolist()) == (
        [1, 0, 0, 1],
        [0, 2, 4],
        [2, 5, 5, 7],
    )
    assert call("json_objects", CALLS["json_objects"]) == [b'{"a":1,"b":"x"}', b'{"b":"x"}']
    refuses("json_objects", replaced("json_objects", 0, i64(0, 0, 0)), "codes")  # 2 keys
    refuses("json_objects", replaced("json_objects", 0, i64(2, 0)), "codes")  # 2 pieces
    refuses("json_objects", replaced("json_objects", 1, 0), "codes")
    blob, off = call("json_int_lists_csr", CALLS["json_int_lists_csr"])
    assert (blob.tobytes(), off.tolist()) == (b"[[0,1],[2,null]]", [0, 16])  # a uint8 array
    blob, off = call("json_objects_csr", CALLS["json_objects_csr"])
    assert (blob, off.tolist()) == (b'{"a":1,"b":"x"}{"b":"x"}', [0, 15, 24])
    refuses("json_objects_csr", replaced("json_objects_csr", 0, i64(2, 0)), "codes")
    blob, off = call("json_array_items", CALLS["json_array_items"])
    assert (blob, off.tolist()) == (b'"a,"[1,2]', [0, 4, 9])
    for bad in (b"", b"[", b'["a]', b"[1]]"):
        refuses("json_array_items", (bad,), "text")
    blob, off = call("concat_rows", CALLS["concat_rows"])
    assert (blob, off.tolist()) == (b"ba:", [0, 1, 3])  # row 1 without its ":"
    assert call("concat_rows", replaced("concat_rows", 2, None))[0] == b"a:b"
    as_array = [(np.frombuffer(b"ab", np.uint8), i64(0, 1, 2), None)]
    assert call("concat_rows", (2, as_array, None))[0] == b"ab"
    refuses("concat_rows", (2, [("ab", i64(0, 1, 2), None)], None), "columns", TypeError)
    cols = CALLS["concat_rows"][1]
    refuses("concat_rows", replaced("concat_rows", 2, i64(2)), "rows")
    refuses("concat_rows", replaced("concat_rows", 2, i64(-1)), "rows")
    refuses("concat_rows", replaced("concat_rows", 0, 3), "columns")  # 2 pieces, 3 rows
    refuses("concat_rows", replaced("concat_rows", 1, [(b"a", None, i64(0))]), "codes")
    refuses("concat_rows", replaced("concat_rows", 1, [(b"a", None, i64(0, 1))]), "codes")
    refuses("concat_rows", replaced("concat_rows", 1, [(b"a", i64(0, 2), None)]), "offsets")
    refuses("concat_rows", replaced("concat_rows", 1, [(b"a", i64(0, 1), f64(0, 0))]), "columns",
            TypeError)  # fmt: skip
    refuses("concat_rows", replaced("concat_rows", 1, [cols[0], (b":", None, i64(0, 0, 0))]),
            "codes")  # fmt: skip
    blob, off = call("utf8_concat", CALLS["utf8_concat"])
    assert (blob, off.tolist()) == ("aé".encode(), [0, 1, 3, 3])
    assert call("utf8_concat", ([None, "x"],))[0] == b"x"
    refuses("utf8_concat", ([1],), "items[0]", TypeError)
    blob, off = call("labels_json", CALLS["labels_json"])
    assert (blob, off.tolist()) == (b'[{"K":1},{"K":2}][{"G":"x"}][{}]', [0, 17, 28, 32])
    refuses("labels_json", replaced("labels_json", 1, i64(1, 0, 2)), "pos")  # decreasing
    refuses("labels_json", replaced("labels_json", 3, i64(0, 0, 1)), "key")  # one key
    refuses("labels_json", replaced("labels_json", 4, ["1"]), "tok")
    refuses("labels_json", replaced("labels_json", 7, []), "suffixes")
    refuses("labels_json", replaced("labels_json", 0, 2**40), "n")
    refuses("labels_json", replaced("labels_json", 5, [1]), "keys[0]", TypeError)
    blob, off = call("text_gather", CALLS["text_gather"])
    assert (blob, off.tolist()) == (b"cdeabab", [0, 3, 5, 5, 7])
    off, pos, refs = call("latest_by_key", CALLS["latest_by_key"])
    assert (off.tolist(), pos.tolist(), refs.tolist()) == ([0, 1, 2], [0, 0], [11, 12])
    refuses("latest_by_key", replaced("latest_by_key", 0, i64(1, 0, 0, 2)), "pos")
    refuses("latest_by_key", replaced("latest_by_key", 1, i64(0, 0, 2, -1)), "key")
    refuses("latest_by_key", replaced("latest_by_key", 2, i64(1)), "refs")
    refuses("latest_by_key", replaced("latest_by_key", 3, 2**40), "n_keys")
    blob, off = call("labels_json_pooled", CALLS["labels_json_pooled"])
    assert (blob, off.tolist()) == (b'[{"K":1},{"K":2}][{"G":"x"}][{}]', [0, 17, 28, 32])
    refuses("labels_json_pooled", replaced("labels_json_pooled", 1, i64(1, 0, 2)), "pos")
    refuses("labels_json_pooled", replaced("labels_json_pooled", 3, i64(0, 0, 9)), "key")
    refuses("labels_json_pooled", replaced("labels_json_pooled", 4, i64(1)), "refs")
    refuses("labels_json_pooled", replaced("labels_json_pooled", 8, i64()), "suffixes")
    rows, codes, counts = call("coded_present", CALLS["coded_present"])
    assert (rows.tolist(), codes.tolist(), counts.tolist()) == ([1, 2, 0], [0, 2, 1], [2, 1])
    strided = np.arange(64, dtype=np.int32)[::2] - 20
    assert call("coded_present", ([strided],))[0].tolist() == list(range(10, 32))
    refuses("coded_present", ([i64(1, 2)],), "columns[0]", TypeError)
    refuses("coded_present", ([np.zeros((2, 2), np.int32)],), "columns[0]", TypeError)
    offs = call("string_offsets", CALLS["string_offsets"])
    assert offs.dtype == np.uint32 and offs.tolist() == [0, 0, 2, 2, 0, 1, 1, 3]
    refuses("string_offsets", replaced("string_offsets", 0, i64(1, 2, 0)), "rows")  # decreasing
    refuses("string_offsets", replaced("string_offsets", 1, i64(0, 3, 2, 5)), "bounds")
    refuses("string_offsets", replaced("string_offsets", 2, i64(1, 1)), "counts")
    refuses("string_offsets", replaced("string_offsets", 2, i64(-1, 4)), "counts")
    refuses("string_offsets", replaced("string_offsets", 3, 2**40), "n")
    data, start, width = call("narrow_string_offsets", CALLS["narrow_string_offsets"])
    assert (data.tolist(), start.tolist(), width.tolist()) == (
        [0, 0, 2, 2, 0, 0, 0, 0, 0, 1, 1, 3],
        [0, 8, 12],
        [1, 1],
    )
    refuses("narrow_string_offsets", replaced("narrow_string_offsets", 0, i64(1, 2, 0)), "rows")
    refuses("narrow_string_offsets", replaced("narrow_string_offsets", 2, i64(1, 1)), "counts")
    vals = ["", "a", True, 1, 1.5, None, "", ""]
    masks = call("value_kinds", (vals, i64(0, 2, 3, 4, 5, 6, 8)))
    assert masks.dtype == np.uint8 and masks.tolist() == [33, 34, 36, 40, 48, 1]
    refuses("value_kinds", (vals, i64(0, 9)), "offsets")
    uv = np.full(4, 7.0)
    args = CALLS["planar_corner_uvs_into"]
    assert call("planar_corner_uvs_into", (uv, *args[1:])) is None
    assert uv.tolist() == [2.0, 1.6, 7.0, 7.0]
    refuses("planar_corner_uvs_into", (uv, *args[1:3], i64(-1, 1), *args[4:]), "face_slot")
    g = call("gltf_placed_corners", CALLS["gltf_placed_corners"])
    want = call("gltf_corners", (f64(0.1, 0, 0, 1, 2, 3, 0.1, 0, 0), *CALLS["gltf_corners"][1:3],
                                 i64(1, 0, 0), i64(7, 9)))  # fmt: skip
    assert all(a.tolist() == b.tolist() for a, b in zip(g[:3], want, strict=True))
    assert (g[3].tolist(), g[4].tolist(), g[5]) == (
        [0.1, 0, 0, 0.1, 0, 0],
        [0.1, 0, 0, 1, 2, 3],
        True,
    )
    lo, hi = call("group_bounds", CALLS["group_bounds"])
    assert (lo.tolist(), hi.tolist()) == ([0, 0, 0], [2, 1, 5])
    refuses("group_bounds", replaced("group_bounds", 2, i64(0, 1, -1)), "group")
    refuses("group_bounds", replaced("group_bounds", 3, 4), "k")
    refuses("group_bounds", replaced("group_bounds", 0, f64(0, 0)), "pos")
    chunks: list[bytes] = []
    assert call("obj_text", replaced("obj_text", 0, chunks.append)) == sum(map(len, chunks))
    assert b"".join(chunks).decode().splitlines() == [
        "v 0.000000 0.000000 -0.000000",
        "v 1.000000 0.000000 -0.000000",
        "v 1.000000 0.000000 -1.000000",
        "v 0.000000 0.000000 -1.000000",
        *["vn 0.000000 1.000000 -0.000000"] * 2,
        *[f"vt {u}.000000 {v}.000000" for u, v in [(0, 0), (1, 0), (1, 1), (0, 1)]],
        *[f"vt {u}.000000 {v}.000000" for u, v in [(0, 0), (1, 0), (1, 1)]],
        "g g",
        "usemtl m",
        "f 1/1/1 2/2/1 3/3/1 4/4/1",
        "f 1/5/2 2/6/2 3/7/2",
        "f 3/7/2 2/6/2 1/5/2",
    ]
    refuses("obj_text", replaced("obj_text", 8, i64(0, 0, 1, 0, 1, 1, 1)), "corner_face")
    refuses("obj_text", replaced("obj_text", 7, f64(0, 1)), "uv")


def test_osm_reader_arguments(tmp_path: Any) -> None:
    missing = str(tmp_path / "missing.osm.pbf")
    with pytest.raises(OSError, match=r"missing\.osm\.pbf"):
        call("read_osm_pbf", (missing, ["building"]))
    for bbox in [(0, 0, float("nan"), 1), (0, 0, float("inf"), 1), (1, 0, 0, 1)]:
        refuses("read_osm_pbf", (missing, ["building"], bbox), "bbox")
    with pytest.raises(OSError, match=r"missing\.osm\.pbf"):
        call("read_osm_pbf_tiles", (missing, ["building"], [(0, 0, 1, 1)]))
    demo = str(pgcad.data.demo_path())
    for bbox in [(0, 0, float("nan"), 1), (0, 0, float("inf"), 1), (1, 0, 0, 1)]:
        refuses("read_osm_pbf_tiles", (demo, ["building"], [(0, 0, 1, 1), bbox]), "boxes")
    none = call("read_osm_pbf_tiles", (demo, ["building"], []))
    assert none["tile_starts"].tolist() == [0] and len(none["tile_rows"]) == 0
    junk = tmp_path / "junk.osm.pbf"
    for data in [b"", b"\x00\x00\x00\x0e\x0a\x09OSMHeader", bytes(range(256)) * 4]:
        junk.write_bytes(data)
        try:
            call("read_osm_pbf", (str(junk), ["building"]))
        except OSError:
            pass


def test_degenerate_rings_terminate_and_cost_only_themselves() -> None:
    # earcut looped forever on degenerate holes (1-2 points, repeated corners, outside
    # the outer ring); run in a subprocess so that a regression fails instead of hanging
    code = """
import numpy as np
from pgcad import _core
rings = [
    [8.911272873731255, 9.781111877004136, 3.67724622858563, 2.5166517758152427,
     1.1082077354630926, 4.362319172994092],
    [3.0, 3.0, 3.0, 3.0],
    [3.0, 2.0, 3.0, 3.0, 3.0, 3.0, 0.0, 0.0],
    [0, 0, 10, 0, 10, 10, 0, 10], [4, 4], [5, 5, 6, 6],
    [0, 0, 1, 1],
]
c = np.concatenate([np.array(r, float) for r in rings])
off = np.cumsum([0] + [len(r) // 2 for r in rings])
t, o = _core.triangulate_batch(c, off, np.array([0, 3, 6, 7]))
print(o.tolist())
"""
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    )
    # the triangle (its holes left out), the square (its 1- and 2-point holes left
    # out: two triangles), the 2-point polygon (no triangles)
    assert out.stdout.strip() == "[0, 1, 3, 3]"


def _array(kind: str) -> st.SearchStrategy[np.ndarray]:
    n = st.integers(0, 12)
    if kind in ("f", "f*", "w"):
        el = st.one_of(
            st.floats(allow_nan=True, allow_infinity=True),
            st.sampled_from([0.0, 1.0, 2.0]),
        )
        return n.flatmap(lambda k: st.lists(el, min_size=k, max_size=k)).map(
            lambda v: np.array(v, dtype=F)
        )
    el = st.one_of(st.integers(-3, 12), st.sampled_from([-(2**63), 2**40, 2**63 - 1]))
    return n.flatmap(lambda k: st.lists(el, min_size=k, max_size=k)).map(
        lambda v: np.array(v, dtype=I)
    )


def _arg(kind: str) -> st.SearchStrategy[Any]:
    if kind == "c":
        return st.just(lambda b: None)
    if kind == "B":
        return st.booleans()
    if kind == "s":
        return st.text(max_size=4)
    if kind == "b":
        return st.binary(max_size=8)
    if kind == "S":
        return st.lists(st.text(max_size=3), max_size=3)
    if kind == "O":
        return st.lists(_array("i"), max_size=4)
    if kind == "C":
        maybe = st.one_of(st.none(), _array("i"))
        return st.lists(st.tuples(st.binary(max_size=6), maybe, maybe), max_size=3)
    if kind == "r":
        return st.one_of(st.none(), _array("i"))
    if kind == "J":
        return st.lists(_array("i").map(lambda a: a.astype(np.int32)), max_size=4)
    if kind == "n":
        return st.one_of(st.integers(-2, 20), st.sampled_from([2**40, 2**64]))
    if kind == "x":
        return st.floats(allow_nan=True, allow_infinity=True)
    return _array(kind)


@settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_random_arguments_never_panic(data: st.DataObject) -> None:
    name = data.draw(st.sampled_from(sorted(KINDS)))
    args = tuple(data.draw(_arg(kind), label=arg) for arg, kind in KINDS[name])
    fn: Callable[..., Any] = getattr(_core, name)
    try:
        fn(*args)
    except ValueError:
        pass
    except Exception as e:
        pytest.fail(f"{name}: {type(e).__name__}: {e}")
    except BaseException as e:
        pytest.fail(f"{name} panicked: {type(e).__name__}: {e}")
