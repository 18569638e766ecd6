//! Binding of the nearest-segment kernel (`pgcad_core::spatial`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

type NearestArrays<'py> = (
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// The nearest of many segments for each of many points, within `max_distance`.
///
/// Arguments: `a`, `b` float64 `[2 * m]` (x, y interleaved) the ends of the segments,
/// `points` float64 `[2 * n]`. Returns `(segment, distance, closest)`: int64 `[n]` the
/// nearest segment (-1 if none within `max_distance`; ties to the lowest index), float64
/// `[n]` its distance (inf if none), float64 `[2 * n]` the closest point on it (NaN if none).
#[pyfunction]
fn nearest_segments<'py>(
    py: Python<'py>,
    a: Arr<'py, f64>,
    b: Arr<'py, f64>,
    points: Arr<'py, f64>,
    max_distance: f64,
) -> PyResult<NearestArrays<'py>> {
    let (a, b, points) = (slice(&a, "a")?, slice(&b, "b")?, slice(&points, "points")?);
    let r = run(py, "nearest_segments", || {
        pgcad_core::spatial::nearest_segments(&a, &b, &points, max_distance)
    })?;
    Ok((
        r.segment.into_pyarray_bound(py),
        r.distance.into_pyarray_bound(py),
        r.closest.into_pyarray_bound(py),
    ))
}

/// Register the nearest-segment kernel on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(nearest_segments, m)?)?;
    Ok(())
}
