//! Bindings of `pgcad_core::framefit`: the fitted tileset frame.

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

/// The fitted tileset-frame positions of local points, `(3 * k,)`; see
/// `pgcad_core::framefit::frame_fit`.
#[pyfunction]
fn frame_fit<'py>(
    py: Python<'py>,
    local: Arr<'py, f64>,
    center: Arr<'py, f64>,
    half: Arr<'py, f64>,
    z0: f64,
    coef: Arr<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (local, center) = (slice(&local, "local")?, slice(&center, "center")?);
    let (half, coef) = (slice(&half, "half")?, slice(&coef, "coef")?);
    let out = run(py, "frame_fit", || {
        pgcad_core::framefit::frame_fit(&local, &center, &half, z0, &coef)
    })?;
    Ok(out.into_pyarray_bound(py))
}

/// Register the fitted frame kernel on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(frame_fit, m)?)?;
    Ok(())
}
