//! Bindings of the per-ring measures of the batch validation (`pgcad_core::ringfan`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

/// The largest of the x, y and z extents of each ring.
///
/// Arguments: `points` float64 `[3 c]` (x, y, z interleaved, ring after ring),
/// `lengths` int64 `[r]` corners per ring. Returns float64 `[r]` (0 for an empty ring).
#[pyfunction]
fn ring_extents<'py>(
    py: Python<'py>,
    points: Arr<'py, f64>,
    lengths: Arr<'py, i64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let points = slice(&points, "points")?;
    let lengths = slice(&lengths, "lengths")?;
    let out = run(py, "ring_extents", || {
        pgcad_core::ringfan::ring_extents(&points, &lengths)
    })?;
    Ok(out.into_pyarray_bound(py))
}

/// Twice the vector area of each ring (fan from its first corner).
///
/// Arguments as `ring_extents`. Returns float64 `[3 r]` (x, y, z interleaved).
#[pyfunction]
fn ring_fan_areas<'py>(
    py: Python<'py>,
    points: Arr<'py, f64>,
    lengths: Arr<'py, i64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let points = slice(&points, "points")?;
    let lengths = slice(&lengths, "lengths")?;
    let out = run(py, "ring_fan_areas", || {
        pgcad_core::ringfan::ring_fan_areas(&points, &lengths)
    })?;
    Ok(out.into_pyarray_bound(py))
}

/// Register the per-ring measures on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(ring_extents, m)?)?;
    m.add_function(wrap_pyfunction!(ring_fan_areas, m)?)?;
    Ok(())
}
