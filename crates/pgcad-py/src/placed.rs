//! Bindings of the placed copies written in place (`pgcad_core::placed`).

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

/// Every point of an asset (float64 `[3 c]`) placed by every frame (float64 `[12 k]`),
/// copy after copy, written into `out` (a contiguous writable float64 `[3 c k]`), see
/// `pgcad_core::placed::copies_in_frames_into`.
#[pyfunction]
fn copies_in_frames_into<'py>(
    py: Python<'py>,
    points: Arr<'py, f64>,
    frames: Arr<'py, f64>,
    out: &Bound<'py, PyArray1<f64>>,
) -> PyResult<()> {
    let (points, frames) = (slice(&points, "points")?, slice(&frames, "frames")?);
    let mut out = out.try_readwrite()?;
    let out = out
        .as_slice_mut()
        .map_err(|_| PyValueError::new_err("out: expected a contiguous array"))?;
    run(py, "copies_in_frames_into", || {
        pgcad_core::placed::copies_in_frames_into(&points, &frames, out)
    })
}

/// Add the functions of this module to `pgcad._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(copies_in_frames_into, m)?)?;
    Ok(())
}
