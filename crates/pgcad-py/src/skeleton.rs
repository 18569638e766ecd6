//! Bindings of the straight-skeleton kernel (filled in with `pgcad_core::skeleton`).

use pyo3::prelude::*;

/// Register the skeleton functions on the `pgcad._core` module.
pub fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
