//! Bindings of the scope boxes (`pgcad_core::scopes`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

/// The lower and upper corners of the boxes.
type BoundArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Per shape, the box `(lo, hi)` (float64 `[3 n]` each) of its vertices (`verts` int64
/// into `pos` float64 `[3 p]`, `owner` int64 the shape of each) in its frame (`axes`
/// float64 `[9 n]`, `anchor` float64 `[3 n]`), see `pgcad_core::scopes::scope_bounds`.
#[pyfunction]
fn scope_bounds<'py>(
    py: Python<'py>,
    axes: Arr<'py, f64>,
    anchor: Arr<'py, f64>,
    pos: Arr<'py, f64>,
    verts: Arr<'py, i64>,
    owner: Arr<'py, i64>,
) -> PyResult<BoundArrays<'py>> {
    let (axes, anchor, pos) = (
        slice(&axes, "axes")?,
        slice(&anchor, "anchor")?,
        slice(&pos, "pos")?,
    );
    let (verts, owner) = (slice(&verts, "verts")?, slice(&owner, "owner")?);
    let (lo, hi) = run(py, "scope_bounds", || {
        pgcad_core::scopes::scope_bounds(&axes, &anchor, &pos, &verts, &owner)
    })?;
    Ok((lo.into_pyarray_bound(py), hi.into_pyarray_bound(py)))
}

/// Add the functions of this module to `pgcad._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(scope_bounds, m)?)?;
    Ok(())
}
