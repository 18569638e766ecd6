//! Python bindings of `pgcad-core`, importable as `pgcad._core`.
//!
//! This crate only converts arrays and errors; every algorithm lives in `pgcad-core`.

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

mod osm;
mod roofs;
mod skeleton;
mod spatial;

/// Triangulate many 2D polygons with holes given as CSR arrays.
///
/// Returns `(triangles, triangle_offsets)`: flat `uint32` vertex indices, three per
/// triangle, and per polygon the CSR offsets into triangles.
#[pyfunction]
fn triangulate_batch<'py>(
    py: Python<'py>,
    coords: PyReadonlyArray1<'py, f64>,
    ring_offsets: PyReadonlyArray1<'py, i64>,
    poly_offsets: PyReadonlyArray1<'py, i64>,
) -> PyResult<(Bound<'py, PyArray1<u32>>, Bound<'py, PyArray1<i64>>)> {
    let coords = coords.as_slice()?;
    let rings = to_usize(ring_offsets.as_slice()?, "ring_offsets")?;
    let polys = to_usize(poly_offsets.as_slice()?, "poly_offsets")?;
    let (tris, offs) = py
        .allow_threads(|| pgcad_core::triangulate::triangulate_batch(coords, &rings, &polys))
        .map_err(PyValueError::new_err)?;
    let offs: Vec<i64> = offs.into_iter().map(|o| o as i64).collect();
    Ok((tris.into_pyarray_bound(py), offs.into_pyarray_bound(py)))
}

/// Triangulate many planar 3D polygons with holes (CSR arrays), each counter-clockwise
/// seen from its normal. Returns `(triangles, triangle_offsets)`.
#[pyfunction]
fn triangulate_batch_3d<'py>(
    py: Python<'py>,
    coords: PyReadonlyArray1<'py, f64>,
    normals: PyReadonlyArray1<'py, f64>,
    ring_offsets: PyReadonlyArray1<'py, i64>,
    poly_offsets: PyReadonlyArray1<'py, i64>,
) -> PyResult<(Bound<'py, PyArray1<u32>>, Bound<'py, PyArray1<i64>>)> {
    let coords = coords.as_slice()?;
    let normals = normals.as_slice()?;
    let rings = to_usize(ring_offsets.as_slice()?, "ring_offsets")?;
    let polys = to_usize(poly_offsets.as_slice()?, "poly_offsets")?;
    let (tris, offs) = py
        .allow_threads(|| {
            pgcad_core::triangulate::triangulate_batch_3d(coords, normals, &rings, &polys)
        })
        .map_err(PyValueError::new_err)?;
    let offs: Vec<i64> = offs.into_iter().map(|o| o as i64).collect();
    Ok((tris.into_pyarray_bound(py), offs.into_pyarray_bound(py)))
}

/// Positions of the first occurrence of each distinct id (order of first appearance).
#[pyfunction]
fn unique_first<'py>(
    py: Python<'py>,
    ids: PyReadonlyArray1<'py, i64>,
    bound: usize,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let ids = ids.as_slice()?;
    let out = py
        .allow_threads(|| pgcad_core::unique::unique_first(ids, bound))
        .map_err(PyValueError::new_err)?;
    Ok(out.into_pyarray_bound(py))
}

/// Corners of planar faces in their faces' frames: `(uv, mins)`, see
/// `pgcad_core::frames::plane_coords`.
#[pyfunction]
fn plane_coords<'py>(
    py: Python<'py>,
    pos: PyReadonlyArray1<'py, f64>,
    verts: PyReadonlyArray1<'py, i64>,
    face_offsets: PyReadonlyArray1<'py, i64>,
    frames: PyReadonlyArray1<'py, f64>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
    let pos = pos.as_slice()?;
    let verts = verts.as_slice()?;
    let offs = to_usize(face_offsets.as_slice()?, "face_offsets")?;
    let frames = frames.as_slice()?;
    let (uv, mins) = py
        .allow_threads(|| pgcad_core::frames::plane_coords(pos, verts, &offs, frames))
        .map_err(PyValueError::new_err)?;
    Ok((uv.into_pyarray_bound(py), mins.into_pyarray_bound(py)))
}

/// Points in local frames, in world coordinates (`o + u x + v y + w z`), see
/// `pgcad_core::frames::frame_points`.
#[pyfunction]
fn frame_points<'py>(
    py: Python<'py>,
    local: PyReadonlyArray1<'py, f64>,
    group: PyReadonlyArray1<'py, i64>,
    frames: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (local, group, frames) = (local.as_slice()?, group.as_slice()?, frames.as_slice()?);
    let w = py
        .allow_threads(|| pgcad_core::frames::frame_points(local, group, frames))
        .map_err(PyValueError::new_err)?;
    Ok(w.into_pyarray_bound(py))
}

/// Unit normals, areas and centroids of planar polygons with holes: `(normals, areas,
/// centroids)`, see `pgcad_core::frames::polygon_geometry`.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn polygon_geometry<'py>(
    py: Python<'py>,
    pos: PyReadonlyArray1<'py, f64>,
    verts: PyReadonlyArray1<'py, i64>,
    ring_offsets: PyReadonlyArray1<'py, i64>,
    face_rings: PyReadonlyArray1<'py, i64>,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let pos = pos.as_slice()?;
    let verts = verts.as_slice()?;
    let rings = to_usize(ring_offsets.as_slice()?, "ring_offsets")?;
    let faces = to_usize(face_rings.as_slice()?, "face_rings")?;
    let (n, a, c) = py
        .allow_threads(|| pgcad_core::frames::polygon_geometry(pos, verts, &rings, &faces))
        .map_err(PyValueError::new_err)?;
    Ok((
        n.into_pyarray_bound(py),
        a.into_pyarray_bound(py),
        c.into_pyarray_bound(py),
    ))
}

fn to_usize(a: &[i64], name: &str) -> PyResult<Vec<usize>> {
    a.iter()
        .map(|&v| {
            usize::try_from(v)
                .map_err(|_| PyValueError::new_err(format!("{name}: negative offset {v}")))
        })
        .collect()
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(triangulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(triangulate_batch_3d, m)?)?;
    m.add_function(wrap_pyfunction!(unique_first, m)?)?;
    m.add_function(wrap_pyfunction!(plane_coords, m)?)?;
    m.add_function(wrap_pyfunction!(polygon_geometry, m)?)?;
    m.add_function(wrap_pyfunction!(frame_points, m)?)?;
    roofs::register(m)?;
    skeleton::register(m)?;
    spatial::register(m)?;
    osm::register(m)?;
    Ok(())
}
