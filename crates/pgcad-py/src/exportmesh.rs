//! Bindings of `pgcad_core::exportmesh`: per-corner arrays of exported meshes.

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{offsets, run, size, slice, Arr};

/// Y-up float32 positions, normals and feature ids per corner.
type GltfCornerArrays<'py> = (
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<f32>>,
);

/// glTF vertex attributes of mesh corners; see `pgcad_core::exportmesh::gltf_corners`.
#[pyfunction]
fn gltf_corners<'py>(
    py: Python<'py>,
    pos: Arr<'py, f64>,
    center: Arr<'py, f64>,
    face_normals: Arr<'py, f64>,
    corner_face: Arr<'py, i64>,
    face_node: Arr<'py, i64>,
) -> PyResult<GltfCornerArrays<'py>> {
    let (pos, center) = (slice(&pos, "pos")?, slice(&center, "center")?);
    let face_normals = slice(&face_normals, "face_normals")?;
    let corner_face = slice(&corner_face, "corner_face")?;
    let face_node = slice(&face_node, "face_node")?;
    let g = run(py, "gltf_corners", || {
        pgcad_core::exportmesh::gltf_corners(&pos, &center, &face_normals, &corner_face, &face_node)
    })?;
    Ok((
        g.positions.into_pyarray_bound(py),
        g.normals.into_pyarray_bound(py),
        g.feature.into_pyarray_bound(py),
    ))
}

/// glTF texture coordinates `(u, 1 - v)` as float32; see
/// `pgcad_core::exportmesh::gltf_uvs`.
#[pyfunction]
fn gltf_uvs<'py>(py: Python<'py>, uv: Arr<'py, f64>) -> PyResult<Bound<'py, PyArray1<f32>>> {
    let uv = slice(&uv, "uv")?;
    let out = run(py, "gltf_uvs", || pgcad_core::exportmesh::gltf_uvs(&uv))?;
    Ok(out.into_pyarray_bound(py))
}

/// Stored texture coordinates per corner; see `pgcad_core::exportmesh::corner_uvs`.
#[pyfunction]
fn corner_uvs<'py>(
    py: Python<'py>,
    uv_start: Arr<'py, i64>,
    face_corners: Arr<'py, i64>,
    uv_data: Arr<'py, f64>,
    n_corners: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let uv_start = slice(&uv_start, "uv_start")?;
    let face_corners = offsets(&face_corners, "face_corners")?;
    let uv_data = slice(&uv_data, "uv_data")?;
    let n_corners = size(n_corners, "n_corners")?;
    let uv = run(py, "corner_uvs", || {
        pgcad_core::exportmesh::corner_uvs(&uv_start, &face_corners, &uv_data, n_corners)
    })?;
    Ok(uv.into_pyarray_bound(py))
}

/// Register the export mesh kernels on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(gltf_corners, m)?)?;
    m.add_function(wrap_pyfunction!(gltf_uvs, m)?)?;
    m.add_function(wrap_pyfunction!(corner_uvs, m)?)?;
    Ok(())
}
