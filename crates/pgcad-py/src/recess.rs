//! Binding of `pgcad_core::recess`: the facade's recess soup in one call.

use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

/// Face normals, areas, centroids, corners, the pane and side of each reveal, the
/// edges and the edge of each corner.
type RecessArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
);

/// The recess soup of the facade's panes, their points written into `points` (a
/// contiguous writable float64 `[24 n]`); see `pgcad_core::recess::recess_soup`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn recess_soup<'py>(
    py: Python<'py>,
    frames: Arr<'py, f64>,
    wall: Arr<'py, i64>,
    x0: Arr<'py, f64>,
    x1: Arr<'py, f64>,
    y0: Arr<'py, f64>,
    y1: Arr<'py, f64>,
    depth: Arr<'py, f64>,
    no_bottom: Arr<'py, i64>,
    points: &Bound<'py, PyArray1<f64>>,
) -> PyResult<RecessArrays<'py>> {
    let (frames, wall) = (slice(&frames, "frames")?, slice(&wall, "wall")?);
    let (x0, x1) = (slice(&x0, "x0")?, slice(&x1, "x1")?);
    let (y0, y1) = (slice(&y0, "y0")?, slice(&y1, "y1")?);
    let (depth, no_bottom) = (slice(&depth, "depth")?, slice(&no_bottom, "no_bottom")?);
    let mut points = points.try_readwrite()?;
    let points = points
        .as_slice_mut()
        .map_err(|_| PyValueError::new_err("points: expected a contiguous array"))?;
    let s = run(py, "recess_soup", || {
        pgcad_core::recess::recess_soup(
            &frames, &wall, &x0, &x1, &y0, &y1, &depth, &no_bottom, points,
        )
    })?;
    Ok((
        s.normals.into_pyarray_bound(py),
        s.areas.into_pyarray_bound(py),
        s.centroids.into_pyarray_bound(py),
        s.corners.into_pyarray_bound(py),
        s.reveal_pane.into_pyarray_bound(py),
        s.reveal_side.into_pyarray_bound(py),
        s.edges.into_pyarray_bound(py),
        s.corner_edges.into_pyarray_bound(py),
    ))
}

/// Add the functions of this module to `pgcad._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(recess_soup, m)?)?;
    Ok(())
}
