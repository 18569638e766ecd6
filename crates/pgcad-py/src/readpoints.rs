//! Bindings of the point and ring passes of the OSM import (`pgcad_core::readpoints`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{offsets as csr_offsets, run, slice, Arr};

type Int64<'py> = Bound<'py, PyArray1<i64>>;

/// The distinct points of `xy` float64 `[2 n]` (bit for bit): `(first, inverse)` int64,
/// the first position of each distinct point (in order of first appearance) and each
/// point's rank among them.
#[pyfunction]
fn distinct_points<'py>(py: Python<'py>, xy: Arr<'py, f64>) -> PyResult<(Int64<'py>, Int64<'py>)> {
    let xy = slice(&xy, "xy")?;
    let (first, inverse) = run(py, "distinct_points", || {
        pgcad_core::readpoints::distinct_points(&xy)
    })?;
    Ok((first.into_pyarray_bound(py), inverse.into_pyarray_bound(py)))
}

/// Closed rings of `xy` float64 `[2 c]` (CSR `offsets` int64 `[r + 1]`, every ring
/// closed) without their closing point, backwards where `flip` int64 `[r]` is not 0, as
/// x, y, 0: float64 `[3 (c - r)]`.
#[pyfunction]
fn open_rings_xyz<'py>(
    py: Python<'py>,
    xy: Arr<'py, f64>,
    offsets: Arr<'py, i64>,
    flip: Arr<'py, i64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let xy = slice(&xy, "xy")?;
    let offsets = csr_offsets(&offsets, "offsets")?;
    let flip = slice(&flip, "flip")?;
    let out = run(py, "open_rings_xyz", || {
        pgcad_core::readpoints::open_rings_xyz(&xy, &offsets, &flip)
    })?;
    Ok(out.into_pyarray_bound(py))
}

/// Concatenate the rows `rows` int64 of a CSR array of pairs (`offsets` int64 into the
/// pairs of `values` int64 `[2 p]`): `(values [2 t], owner [t])`, see
/// `pgcad_core::readpoints::gather_pairs`.
#[pyfunction]
fn gather_pairs<'py>(
    py: Python<'py>,
    offsets: Arr<'py, i64>,
    values: Arr<'py, i64>,
    rows: Arr<'py, i64>,
) -> PyResult<(Int64<'py>, Int64<'py>)> {
    let offsets = slice(&offsets, "offsets")?;
    let values = slice(&values, "values")?;
    let rows = slice(&rows, "rows")?;
    let (g, o) = run(py, "gather_pairs", || {
        pgcad_core::readpoints::gather_pairs(&offsets, &values, &rows)
    })?;
    Ok((g.into_pyarray_bound(py), o.into_pyarray_bound(py)))
}

/// Register the point and ring passes of the import on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(distinct_points, m)?)?;
    m.add_function(wrap_pyfunction!(open_rings_xyz, m)?)?;
    m.add_function(wrap_pyfunction!(gather_pairs, m)?)?;
    Ok(())
}
