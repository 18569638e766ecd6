//! Bindings of the ring orientation kernel (`pgcad_core::ringorient`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{offsets as csr_offsets, run, slice, Arr};

/// Per closed ring of `xy` float64 `[2 c]` (CSR `offsets` int64 `[r + 1]`): GEOS's
/// `isCCW` (int8 `[r]`: 1 true, 0 false, -1 left to GEOS).
#[pyfunction]
fn ring_ccw<'py>(
    py: Python<'py>,
    xy: Arr<'py, f64>,
    offsets: Arr<'py, i64>,
) -> PyResult<Bound<'py, PyArray1<i8>>> {
    let xy = slice(&xy, "xy")?;
    let offsets = csr_offsets(&offsets, "offsets")?;
    let out = run(py, "ring_ccw", || {
        pgcad_core::ringorient::ring_ccw(&xy, &offsets)
    })?;
    Ok(out.into_pyarray_bound(py))
}

/// Register the ring orientation kernel on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(ring_ccw, m)?)?;
    Ok(())
}
