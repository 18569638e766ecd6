//! Bindings of the ring containment kernel (`pgcad_core::ringcover`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{offsets as csr_offsets, run, slice, Arr};

/// Per pair: whether ring `pairs_b[k]` of `b` certainly lies in or on (simple) ring
/// `pairs_a[k]` of `a` (bool `[k]`; false: undecided). Rings closed, x, y interleaved
/// (float64 `[2 c]`), CSR offsets int64 `[r + 1]`, pairs int64 `[k]`.
#[pyfunction]
fn rings_in_rings<'py>(
    py: Python<'py>,
    a: Arr<'py, f64>,
    a_off: Arr<'py, i64>,
    b: Arr<'py, f64>,
    b_off: Arr<'py, i64>,
    pairs_a: Arr<'py, i64>,
    pairs_b: Arr<'py, i64>,
) -> PyResult<Bound<'py, PyArray1<bool>>> {
    let a = slice(&a, "a")?;
    let a_off = csr_offsets(&a_off, "a_off")?;
    let b = slice(&b, "b")?;
    let b_off = csr_offsets(&b_off, "b_off")?;
    let pairs_a = slice(&pairs_a, "pairs_a")?;
    let pairs_b = slice(&pairs_b, "pairs_b")?;
    let out = run(py, "rings_in_rings", || {
        pgcad_core::ringcover::rings_in_rings(&a, &a_off, &b, &b_off, &pairs_a, &pairs_b)
    })?;
    Ok(out.into_pyarray_bound(py))
}

/// Register the ring containment kernel on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rings_in_rings, m)?)?;
    Ok(())
}
