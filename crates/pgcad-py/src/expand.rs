//! Binding of `pgcad_core::expand`: one level of a mixed sub-shape expansion.

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

/// The values and the position of each one's item.
type Expanded<'py> = (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>);

/// Values and the position of their item; see `pgcad_core::expand::expand_level`.
#[pyfunction]
fn expand_level<'py>(
    py: Python<'py>,
    offsets: Arr<'py, i64>,
    values: Arr<'py, i64>,
    items: Arr<'py, i64>,
    mode: Arr<'py, i64>,
) -> PyResult<Expanded<'py>> {
    let (offsets, values) = (slice(&offsets, "offsets")?, slice(&values, "values")?);
    let (items, mode) = (slice(&items, "items")?, slice(&mode, "mode")?);
    let (v, o) = run(py, "expand_level", || {
        pgcad_core::expand::expand_level(&offsets, &values, &items, &mode)
    })?;
    Ok((v.into_pyarray_bound(py), o.into_pyarray_bound(py)))
}

/// Register the expansion on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(expand_level, m)?)?;
    Ok(())
}
