//! Bindings of the small-ring simplicity kernel (`pgcad_core::crossings`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

/// The first meeting pair of non-adjacent edges of each of many small rings.
///
/// Arguments: `q` float64 `[2 * c]` (x, y interleaved) the corners, `starts` and
/// `lengths` int64 `[r]` each ring's first corner and corner count. Returns int64 `[r]`:
/// -1 for a simple ring, else the position of the first meeting pair in
/// `pgcad.validation.RING_PAIRS[m]` order.
#[pyfunction]
fn small_ring_crossings<'py>(
    py: Python<'py>,
    q: Arr<'py, f64>,
    starts: Arr<'py, i64>,
    lengths: Arr<'py, i64>,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let q = slice(&q, "q")?;
    let starts = slice(&starts, "starts")?;
    let lengths = slice(&lengths, "lengths")?;
    let out = run(py, "small_ring_crossings", || {
        pgcad_core::crossings::small_ring_crossings(&q, &starts, &lengths)
    })?;
    Ok(out.into_pyarray_bound(py))
}

/// Register the small-ring simplicity kernel on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(small_ring_crossings, m)?)?;
    Ok(())
}
