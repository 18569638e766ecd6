//! Bindings of `pgcad_core::groupbounds`: boxes of groups of points.

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, size, slice, Arr};

/// The lower and upper corners of each group's box.
type BoundArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Boxes of groups of points, `(lo, hi)` of `3 * k` values each; see
/// `pgcad_core::groupbounds::group_bounds`.
#[pyfunction]
fn group_bounds<'py>(
    py: Python<'py>,
    pos: Arr<'py, f64>,
    verts: Arr<'py, i64>,
    group: Arr<'py, i64>,
    k: &Bound<'py, PyAny>,
) -> PyResult<BoundArrays<'py>> {
    let (pos, verts, group) = (
        slice(&pos, "pos")?,
        slice(&verts, "verts")?,
        slice(&group, "group")?,
    );
    let k = size(k, "k")?;
    let (lo, hi) = run(py, "group_bounds", || {
        pgcad_core::groupbounds::group_bounds(&pos, &verts, &group, k)
    })?;
    Ok((lo.into_pyarray_bound(py), hi.into_pyarray_bound(py)))
}

/// Register the group bounds kernel on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(group_bounds, m)?)?;
    Ok(())
}
