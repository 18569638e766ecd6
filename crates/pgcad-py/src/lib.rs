//! Python bindings of `pgcad-core`, importable as `pgcad._core`.
//!
//! This crate only converts arrays and errors (module `convert`); every algorithm, and
//! every check of the arrays' contents, lives in `pgcad-core`.

// pyo3 0.22's `#[pyfunction]` expansion converts `PyErr` into itself
#![allow(clippy::useless_conversion)]

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

mod boxes;
mod convert;
mod crossings;
mod csr;
mod expand;
mod exportmesh;
mod facemesh;
mod framefit;
mod groupbounds;
mod inplan;
mod instances;
mod jsonrows;
mod labeltext;
mod linebuffer;
mod objtext;
mod osm;
mod placed;
mod readpoints;
mod recess;
mod ringclean;
mod ringcover;
mod ringfan;
mod ringorient;
mod rings;
mod roofs;
mod scopes;
mod skeleton;
mod spatial;
mod tagcolumns;
mod text;
mod textpool;
mod tilecontent;
mod uv;

use convert::{offsets, run, size, slice, usize_array, Arr};

/// Triangles (`uint32`, three per triangle) and their offsets per polygon.
type TriangleArrays<'py> = (Bound<'py, PyArray1<u32>>, Bound<'py, PyArray1<i64>>);

/// Corner coordinates in face frames and the shift of each face.
type PlaneArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Triangulate many 2D polygons with holes given as CSR arrays.
///
/// Returns `(triangles, triangle_offsets)`: flat `uint32` vertex indices, three per
/// triangle, and per polygon the CSR offsets into triangles.
#[pyfunction]
fn triangulate_batch<'py>(
    py: Python<'py>,
    coords: Arr<'py, f64>,
    ring_offsets: Arr<'py, i64>,
    poly_offsets: Arr<'py, i64>,
) -> PyResult<TriangleArrays<'py>> {
    let coords = slice(&coords, "coords")?;
    let rings = offsets(&ring_offsets, "ring_offsets")?;
    let polys = offsets(&poly_offsets, "poly_offsets")?;
    let (tris, offs) = run(py, "triangulate_batch", || {
        pgcad_core::polygons::triangulate::triangulate_batch(&coords, &rings, &polys)
    })?;
    Ok((tris.into_pyarray_bound(py), usize_array(py, offs)))
}

/// Triangulate many planar 3D polygons with holes (CSR arrays), each counter-clockwise
/// seen from its normal. Returns `(triangles, triangle_offsets)`.
#[pyfunction]
fn triangulate_batch_3d<'py>(
    py: Python<'py>,
    coords: Arr<'py, f64>,
    normals: Arr<'py, f64>,
    ring_offsets: Arr<'py, i64>,
    poly_offsets: Arr<'py, i64>,
) -> PyResult<TriangleArrays<'py>> {
    let coords = slice(&coords, "coords")?;
    let normals = slice(&normals, "normals")?;
    let rings = offsets(&ring_offsets, "ring_offsets")?;
    let polys = offsets(&poly_offsets, "poly_offsets")?;
    let (tris, offs) = run(py, "triangulate_batch_3d", || {
        pgcad_core::polygons::triangulate::triangulate_batch_3d(&coords, &normals, &rings, &polys)
    })?;
    Ok((tris.into_pyarray_bound(py), usize_array(py, offs)))
}

/// Give the C allocator's free memory back to the system; whether glibc is the
/// allocator. See `pgcad_core::buffers::release_free_memory`.
#[pyfunction]
fn release_free_memory() -> bool {
    pgcad_core::buffers::release_free_memory()
}

/// Positions of the first occurrence of each distinct id (order of first appearance).
#[pyfunction]
fn unique_first<'py>(
    py: Python<'py>,
    ids: Arr<'py, i64>,
    bound: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let ids = slice(&ids, "ids")?;
    let bound = size(bound, "bound")?;
    let out = run(py, "unique_first", || {
        pgcad_core::unique::unique_first(&ids, bound)
    })?;
    Ok(out.into_pyarray_bound(py))
}

/// Distinct points on lines, sorted: `(lines, keys, first)`, see
/// `pgcad_core::unique::line_points`.
#[pyfunction]
fn line_points<'py>(
    py: Python<'py>,
    wall: Arr<'py, i64>,
    c: Arr<'py, f64>,
    t: Arr<'py, f64>,
    q: f64,
) -> PyResult<(Int64Array<'py>, Int64Array<'py>, Int64Array<'py>)> {
    let wall = slice(&wall, "wall")?;
    let c = slice(&c, "c")?;
    let t = slice(&t, "t")?;
    let (lines, keys, first) = run(py, "line_points", || {
        pgcad_core::unique::line_points(&wall, &c, &t, q)
    })?;
    Ok((
        lines.into_pyarray_bound(py),
        keys.into_pyarray_bound(py),
        first.into_pyarray_bound(py),
    ))
}

type Int64Array<'py> = Bound<'py, PyArray1<i64>>;

/// Corners of planar faces in their faces' frames: `(uv, mins)`, see
/// `pgcad_core::frames::plane_coords`.
#[pyfunction]
fn plane_coords<'py>(
    py: Python<'py>,
    pos: Arr<'py, f64>,
    verts: Arr<'py, i64>,
    face_offsets: Arr<'py, i64>,
    frames: Arr<'py, f64>,
) -> PyResult<PlaneArrays<'py>> {
    let pos = slice(&pos, "pos")?;
    let verts = slice(&verts, "verts")?;
    let offs = offsets(&face_offsets, "face_offsets")?;
    let frames = slice(&frames, "frames")?;
    let (uv, mins) = run(py, "plane_coords", || {
        pgcad_core::frames::plane_coords(&pos, &verts, &offs, &frames)
    })?;
    Ok((uv.into_pyarray_bound(py), mins.into_pyarray_bound(py)))
}

/// Points in local frames, in world coordinates (`o + u x + v y + w z`), see
/// `pgcad_core::frames::frame_points`.
#[pyfunction]
fn frame_points<'py>(
    py: Python<'py>,
    local: Arr<'py, f64>,
    group: Arr<'py, i64>,
    frames: Arr<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let local = slice(&local, "local")?;
    let group = slice(&group, "group")?;
    let frames = slice(&frames, "frames")?;
    let w = run(py, "frame_points", || {
        pgcad_core::frames::frame_points(&local, &group, &frames)
    })?;
    Ok(w.into_pyarray_bound(py))
}

/// Every point of an asset placed by every frame (origin, x, y, z images), copy after
/// copy, see `pgcad_core::frames::copies_in_frames`.
#[pyfunction]
fn copies_in_frames<'py>(
    py: Python<'py>,
    points: Arr<'py, f64>,
    frames: Arr<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let points = slice(&points, "points")?;
    let frames = slice(&frames, "frames")?;
    let w = run(py, "copies_in_frames", || {
        pgcad_core::frames::copies_in_frames(&points, &frames)
    })?;
    Ok(w.into_pyarray_bound(py))
}

/// Scope frames of faces and their corners in them: `(uv, frames, starts,
/// corner_face)`, see `pgcad_core::frames::face_planes`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn face_planes<'py>(
    py: Python<'py>,
    f_woff: Arr<'py, i64>,
    f_w: Arr<'py, i64>,
    w_voff: Arr<'py, i64>,
    w_v: Arr<'py, i64>,
    pos: Arr<'py, f64>,
    normals: Arr<'py, f64>,
    faces: Arr<'py, i64>,
) -> PyResult<FacePlaneArrays<'py>> {
    let f_woff = slice(&f_woff, "f_woff")?;
    let f_w = slice(&f_w, "f_w")?;
    let w_voff = slice(&w_voff, "w_voff")?;
    let w_v = slice(&w_v, "w_v")?;
    let pos = slice(&pos, "pos")?;
    let normals = slice(&normals, "normals")?;
    let faces = slice(&faces, "faces")?;
    let r = run(py, "face_planes", || {
        pgcad_core::frames::face_planes(&f_woff, &f_w, &w_voff, &w_v, &pos, &normals, &faces)
    })?;
    Ok((
        r.uv.into_pyarray_bound(py),
        r.frames.into_pyarray_bound(py),
        r.starts.into_pyarray_bound(py),
        r.corner_face.into_pyarray_bound(py),
    ))
}

/// Corner coordinates, frames, first corners and corner faces of [`face_planes`].
type FacePlaneArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
);

type GeometryArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// Unit normals, areas and centroids of planar polygons with holes: `(normals, areas,
/// centroids)`, see `pgcad_core::polygons::geometry::polygon_geometry`.
#[pyfunction]
fn polygon_geometry<'py>(
    py: Python<'py>,
    pos: Arr<'py, f64>,
    verts: Arr<'py, i64>,
    ring_offsets: Arr<'py, i64>,
    face_rings: Arr<'py, i64>,
) -> PyResult<GeometryArrays<'py>> {
    let pos = slice(&pos, "pos")?;
    let verts = slice(&verts, "verts")?;
    let rings = offsets(&ring_offsets, "ring_offsets")?;
    let faces = offsets(&face_rings, "face_rings")?;
    let (n, a, c) = run(py, "polygon_geometry", || {
        pgcad_core::polygons::geometry::polygon_geometry(&pos, &verts, &rings, &faces)
    })?;
    Ok((
        n.into_pyarray_bound(py),
        a.into_pyarray_bound(py),
        c.into_pyarray_bound(py),
    ))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(triangulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(triangulate_batch_3d, m)?)?;
    m.add_function(wrap_pyfunction!(unique_first, m)?)?;
    m.add_function(wrap_pyfunction!(release_free_memory, m)?)?;
    m.add_function(wrap_pyfunction!(line_points, m)?)?;
    m.add_function(wrap_pyfunction!(csr::csr_gather, m)?)?;
    m.add_function(wrap_pyfunction!(csr::face_rings, m)?)?;
    m.add_function(wrap_pyfunction!(plane_coords, m)?)?;
    m.add_function(wrap_pyfunction!(polygon_geometry, m)?)?;
    m.add_function(wrap_pyfunction!(frame_points, m)?)?;
    m.add_function(wrap_pyfunction!(copies_in_frames, m)?)?;
    m.add_function(wrap_pyfunction!(face_planes, m)?)?;
    m.add_function(wrap_pyfunction!(rings::check_flat_ring, m)?)?;
    m.add_function(wrap_pyfunction!(rings::check_flat_face, m)?)?;
    boxes::register(m)?;
    crossings::register(m)?;
    ringclean::register(m)?;
    readpoints::register(m)?;
    ringfan::register(m)?;
    ringcover::register(m)?;
    ringorient::register(m)?;
    expand::register(m)?;
    exportmesh::register(m)?;
    facemesh::register(m)?;
    framefit::register(m)?;
    groupbounds::register(m)?;
    inplan::register(m)?;
    instances::register(m)?;
    jsonrows::register(m)?;
    labeltext::register(m)?;
    objtext::register(m)?;
    linebuffer::register(m)?;
    roofs::register(m)?;
    scopes::register(m)?;
    skeleton::register(m)?;
    spatial::register(m)?;
    tagcolumns::register(m)?;
    osm::register(m)?;
    placed::register(m)?;
    recess::register(m)?;
    text::register(m)?;
    textpool::register(m)?;
    tilecontent::register(m)?;
    uv::register(m)?;
    Ok(())
}
