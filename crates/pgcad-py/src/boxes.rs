//! Bindings of the box-pair kernel (`pgcad_core::boxes`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

type PairArrays<'py> = (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>);

/// Every pair of intersecting boxes between two sets (boundaries included).
///
/// Arguments: `query` float64 `[4 * m]` and `tree` float64 `[4 * n]`, `xmin, ymin, xmax,
/// ymax` per box. Returns `(i, j)`: int64 arrays of the query and tree box of each pair,
/// sorted by `i` then `j`.
#[pyfunction]
fn box_pairs<'py>(
    py: Python<'py>,
    query: Arr<'py, f64>,
    tree: Arr<'py, f64>,
) -> PyResult<PairArrays<'py>> {
    let (query, tree) = (slice(&query, "query")?, slice(&tree, "tree")?);
    let (pi, pj) = run(py, "box_pairs", || {
        pgcad_core::boxes::box_pairs(&query, &tree)
    })?;
    Ok((pi.into_pyarray_bound(py), pj.into_pyarray_bound(py)))
}

/// Register the box-pair kernel on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(box_pairs, m)?)?;
    Ok(())
}
