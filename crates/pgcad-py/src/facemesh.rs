//! Binding of `pgcad_core::facemesh`: triangle meshes of model faces in one call.

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

/// Corner vertices and faces, corner coordinates, face normals, triangles and their faces.
type FaceMeshArrays<'py> = (
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<u32>>,
    Bound<'py, PyArray1<i64>>,
);

/// Triangulate model faces given by the model's CSR arrays; see
/// `pgcad_core::facemesh::face_mesh`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn face_mesh<'py>(
    py: Python<'py>,
    f_woff: Arr<'py, i64>,
    f_w: Arr<'py, i64>,
    w_voff: Arr<'py, i64>,
    w_v: Arr<'py, i64>,
    pos: Arr<'py, f64>,
    f_normal: Arr<'py, f64>,
    faces: Arr<'py, i64>,
) -> PyResult<FaceMeshArrays<'py>> {
    let (f_woff, f_w) = (slice(&f_woff, "f_woff")?, slice(&f_w, "f_w")?);
    let (w_voff, w_v) = (slice(&w_voff, "w_voff")?, slice(&w_v, "w_v")?);
    let (pos, f_normal) = (slice(&pos, "pos")?, slice(&f_normal, "f_normal")?);
    let faces = slice(&faces, "faces")?;
    let m = run(py, "face_mesh", || {
        pgcad_core::facemesh::face_mesh(&f_woff, &f_w, &w_voff, &w_v, &pos, &f_normal, &faces)
    })?;
    Ok((
        m.corner_vertex.into_pyarray_bound(py),
        m.corner_face.into_pyarray_bound(py),
        m.coords.into_pyarray_bound(py),
        m.normals.into_pyarray_bound(py),
        m.triangles.into_pyarray_bound(py),
        m.triangle_face.into_pyarray_bound(py),
    ))
}

/// Register the face meshes on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(face_mesh, m)?)?;
    Ok(())
}
