//! Bindings of the label columns of OSM tags (`pgcad_core::tagcolumns`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{offsets as csr_offsets, run, size, slice, Arr};

type Int64<'py> = Bound<'py, PyArray1<i64>>;

/// The label columns of tags at rows `rows`: `(keys, cats, cat_offsets, codes)`, see
/// `pgcad_core::tagcolumns::tag_columns` (`codes` int32, key after key; all empty where a
/// row has a key twice).
#[pyfunction]
fn tag_columns<'py>(
    py: Python<'py>,
    offsets: Arr<'py, i64>,
    key_codes: Arr<'py, i64>,
    value_codes: Arr<'py, i64>,
    n_strings: &Bound<'py, PyAny>,
    rows: Arr<'py, i64>,
) -> PyResult<(
    Int64<'py>,
    Int64<'py>,
    Int64<'py>,
    Bound<'py, PyArray1<i32>>,
)> {
    let offsets = csr_offsets(&offsets, "offsets")?;
    let key_codes = slice(&key_codes, "key_codes")?;
    let value_codes = slice(&value_codes, "value_codes")?;
    let n_strings = size(n_strings, "n_strings")?;
    let rows = slice(&rows, "rows")?;
    let c = run(py, "tag_columns", || {
        pgcad_core::tagcolumns::tag_columns(&offsets, &key_codes, &value_codes, n_strings, &rows)
    })?;
    Ok((
        c.keys.into_pyarray_bound(py),
        c.cats.into_pyarray_bound(py),
        c.cat_offsets.into_pyarray_bound(py),
        c.codes.into_pyarray_bound(py),
    ))
}

/// Register the label columns of tags on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(tag_columns, m)?)?;
    Ok(())
}
