//! Bindings of the planar texture coordinates (`pgcad_core::uv`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

/// Interleaved `u, v` (float64 `[2 c]`) of every corner of `faces` in its face's scope
/// frame divided by `tile_u`, `tile_v`, see `pgcad_core::uv::planar_uvs`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn planar_uvs<'py>(
    py: Python<'py>,
    f_woff: Arr<'py, i64>,
    f_w: Arr<'py, i64>,
    w_voff: Arr<'py, i64>,
    w_v: Arr<'py, i64>,
    pos: Arr<'py, f64>,
    normals: Arr<'py, f64>,
    faces: Arr<'py, i64>,
    tile_u: f64,
    tile_v: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (f_woff, f_w) = (slice(&f_woff, "f_woff")?, slice(&f_w, "f_w")?);
    let (w_voff, w_v) = (slice(&w_voff, "w_voff")?, slice(&w_v, "w_v")?);
    let (pos, normals) = (slice(&pos, "pos")?, slice(&normals, "normals")?);
    let faces = slice(&faces, "faces")?;
    let uv = run(py, "planar_uvs", || {
        pgcad_core::uv::planar_uvs(
            &f_woff, &f_w, &w_voff, &w_v, &pos, &normals, &faces, tile_u, tile_v,
        )
    })?;
    Ok(uv.into_pyarray_bound(py))
}

/// Add the functions of this module to `pgcad._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(planar_uvs, m)?)?;
    Ok(())
}
