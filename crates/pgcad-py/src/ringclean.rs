//! Bindings of the ring repair kernel (`pgcad_core::ringclean`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

/// Two int64 arrays.
type Pair<'py> = (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>);

/// The corners kept of many rings after removing duplicates and spikes to a fixed point.
///
/// Arguments: `points` float64 `[3 c]` (x, y, z interleaved, ring after ring),
/// `lengths` int64 `[r]` corners per ring, `tol2` float64 `[r]` each ring's squared
/// duplicate tolerance, `spike2` the squared spike threshold. Returns the kept corners
/// int64 `[c']` (ascending) and the new ring lengths int64 `[r]`.
#[pyfunction]
fn clean_rings<'py>(
    py: Python<'py>,
    points: Arr<'py, f64>,
    lengths: Arr<'py, i64>,
    tol2: Arr<'py, f64>,
    spike2: f64,
) -> PyResult<Pair<'py>> {
    let points = slice(&points, "points")?;
    let lengths = slice(&lengths, "lengths")?;
    let tol2 = slice(&tol2, "tol2")?;
    let (keep, len) = run(py, "clean_rings", || {
        pgcad_core::ringclean::clean_rings(&points, &lengths, &tol2, spike2)
    })?;
    Ok((keep.into_pyarray_bound(py), len.into_pyarray_bound(py)))
}

/// Register the ring repair kernel on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(clean_rings, m)?)?;
    Ok(())
}
