//! Bindings of the line buffer kernel (`pgcad_core::linebuffer`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{offsets as csr_offsets, run, size, slice, Arr};

/// The lines done, their ring lengths (int64) and their rings' points (float64).
type Buffers<'py> = (
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
);

/// Flat-ended, mitre-joined buffers of many lines, as GEOS draws them, where the raw
/// offset curve is one certainly simple ring.
///
/// Arguments: `xy` float64 `[2 c]` (x, y interleaved, line after line), `offsets` int64
/// `[n + 1]` each line's first point, `half` float64 `[n]` the buffer distances,
/// `mitre_limit`. Returns the lines buffered int64 `[k]` (ascending), their rings'
/// point counts int64 `[k]` (closed rings) and the points float64 `[2 p]`.
#[pyfunction]
fn flat_mitre_buffers<'py>(
    py: Python<'py>,
    xy: Arr<'py, f64>,
    offsets: Arr<'py, i64>,
    half: Arr<'py, f64>,
    mitre_limit: f64,
) -> PyResult<Buffers<'py>> {
    let xy = slice(&xy, "xy")?;
    let offsets = csr_offsets(&offsets, "offsets")?;
    let half = slice(&half, "half")?;
    let b = run(py, "flat_mitre_buffers", || {
        pgcad_core::linebuffer::flat_mitre_buffers(&xy, &offsets, &half, mitre_limit)
    })?;
    Ok((
        b.done.into_pyarray_bound(py),
        b.lengths.into_pyarray_bound(py),
        b.xy.into_pyarray_bound(py),
    ))
}

/// Per closed ring of `xy` float64 `[2 c]` (CSR `offsets` int64 `[r + 1]`): whether
/// it is certainly simple (bool `[r]`; rings above `max_points` points: false).
#[pyfunction]
fn certainly_simple_rings<'py>(
    py: Python<'py>,
    xy: Arr<'py, f64>,
    offsets: Arr<'py, i64>,
    max_points: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<bool>>> {
    let xy = slice(&xy, "xy")?;
    let offsets = csr_offsets(&offsets, "offsets")?;
    let max_points = size(max_points, "max_points")?;
    let out = run(py, "certainly_simple_rings", || {
        pgcad_core::linebuffer::certainly_simple_rings(&xy, &offsets, max_points)
    })?;
    Ok(out.into_pyarray_bound(py))
}

/// Register the line buffer kernel on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(flat_mitre_buffers, m)?)?;
    m.add_function(wrap_pyfunction!(certainly_simple_rings, m)?)?;
    Ok(())
}
