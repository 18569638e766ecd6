//! Bindings of the points-in-faces kernel (`pgcad_core::inplan`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

/// Whether points lie in plan polygons given as flat rings, as GEOS answers it.
///
/// Arguments: `points` float64 `[2 * n]`; the pairs `pair_point`, `pair_face` int64
/// `[p]`; the corners `xy` float64 `[2 * c]`, ring offsets `ring_off` int64 `[r + 1]`
/// and the faces' ring offsets `face_off` int64 `[k + 1]`. Returns int8 `[p]`: 1 inside
/// or on the boundary, 0 outside, -1 where double precision cannot tell (ask GEOS).
#[pyfunction]
fn points_in_faces<'py>(
    py: Python<'py>,
    points: Arr<'py, f64>,
    pair_point: Arr<'py, i64>,
    pair_face: Arr<'py, i64>,
    xy: Arr<'py, f64>,
    ring_off: Arr<'py, i64>,
    face_off: Arr<'py, i64>,
) -> PyResult<Bound<'py, PyArray1<i8>>> {
    let points = slice(&points, "points")?;
    let (pp, pf) = (
        slice(&pair_point, "pair_point")?,
        slice(&pair_face, "pair_face")?,
    );
    let xy = slice(&xy, "xy")?;
    let (ro, fo) = (slice(&ring_off, "ring_off")?, slice(&face_off, "face_off")?);
    let out = run(py, "points_in_faces", || {
        pgcad_core::inplan::points_in_faces(&points, &pp, &pf, &xy, &ro, &fo)
    })?;
    Ok(out.into_pyarray_bound(py))
}

/// Register the points-in-faces kernel on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(points_in_faces, m)?)?;
    Ok(())
}
