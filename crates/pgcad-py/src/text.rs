//! Bindings of the text encoders (`pgcad_core::text`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyList};

use crate::convert::{offsets, run, size, slice, Arr};

/// Rows of `ncols` floats as text lines: `prefix`, the values with `decimals` decimals
/// (C's `%.Nf`, exactly) separated by spaces, `\n`. `values` float64 `[rows * ncols]`.
#[pyfunction]
fn fixed_lines<'py>(
    py: Python<'py>,
    values: Arr<'py, f64>,
    ncols: &Bound<'py, PyAny>,
    decimals: &Bound<'py, PyAny>,
    prefix: &str,
) -> PyResult<Bound<'py, PyBytes>> {
    let values = slice(&values, "values")?;
    let (ncols, decimals) = (size(ncols, "ncols")?, size(decimals, "decimals")?);
    let out = run(py, "fixed_lines", || {
        pgcad_core::text::fixed_lines(&values, ncols, decimals, prefix)
    })?;
    Ok(PyBytes::new_bound(py, &out))
}

/// OBJ-style records: per record `prefix` and its corners `offsets[r]..offsets[r+1]`,
/// each corner the `fields` (int64 arrays, one value per corner, or empty) joined by
/// `/`; `heads[k]` is written on its own line(s) before record `head_at[k]`.
#[pyfunction]
fn index_records<'py>(
    py: Python<'py>,
    prefix: &str,
    offsets: Arr<'py, i64>,
    fields: Vec<Arr<'py, i64>>,
    heads: Vec<String>,
    head_at: Arr<'py, i64>,
) -> PyResult<Bound<'py, PyBytes>> {
    let offs = crate::convert::offsets(&offsets, "offsets")?;
    let cols = fields
        .iter()
        .map(|f| slice(f, "fields"))
        .collect::<PyResult<Vec<_>>>()?;
    let at = crate::convert::offsets(&head_at, "head_at")?;
    let out = run(py, "index_records", || {
        let cols: Vec<&[i64]> = cols.iter().map(|c| c.as_ref()).collect();
        let heads: Vec<&str> = heads.iter().map(String::as_str).collect();
        pgcad_core::text::index_records(prefix, &offs, &cols, &heads, &at)
    })?;
    Ok(PyBytes::new_bound(py, &out))
}

/// Nested JSON arrays of ints: `levels[0]` (int64 CSR offsets) groups `values`,
/// `levels[1]` groups those lists, ...; returns one compact JSON text (bytes) per
/// group of the last level. Negative values are written as `null`.
#[pyfunction]
fn json_int_lists<'py>(
    py: Python<'py>,
    values: Arr<'py, i64>,
    levels: Vec<Arr<'py, i64>>,
) -> PyResult<Bound<'py, PyList>> {
    let values = slice(&values, "values")?;
    let lv = levels
        .iter()
        .map(|l| offsets(l, "levels"))
        .collect::<PyResult<Vec<_>>>()?;
    let texts = run(py, "json_int_lists", || {
        pgcad_core::text::json_int_lists(&values, &lv)
    })?;
    Ok(PyList::new_bound(
        py,
        texts.iter().map(|t| PyBytes::new_bound(py, t)),
    ))
}

/// One JSON object per row from member texts (`blob` cut at `offsets`): with `codes`
/// key-major (`n_keys` blocks of one code per row), row `r` joins the pieces
/// `codes[k * n_rows + r]` of every key `k` (negative: absent) in `{...}`; a row without
/// members is an empty text.
#[pyfunction]
fn json_objects<'py>(
    py: Python<'py>,
    codes: Arr<'py, i64>,
    n_keys: &Bound<'py, PyAny>,
    blob: &[u8],
    offsets: Arr<'py, i64>,
) -> PyResult<Bound<'py, PyList>> {
    let codes = slice(&codes, "codes")?;
    let n_keys = size(n_keys, "n_keys")?;
    let offs = crate::convert::offsets(&offsets, "offsets")?;
    let texts = run(py, "json_objects", || {
        pgcad_core::text::json_objects(&codes, n_keys, blob, &offs)
    })?;
    Ok(PyList::new_bound(
        py,
        texts.iter().map(|t| PyBytes::new_bound(py, t)),
    ))
}

/// Ids renumbered per group (CityJSONSeq: each feature numbers its own vertices): the
/// items group after group (CSR `offsets`); `(local, group_offsets, members)`, see
/// `pgcad_core::text::local_ids`.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn local_ids<'py>(
    py: Python<'py>,
    offsets: Arr<'py, i64>,
    ids: Arr<'py, i64>,
    n_ids: &Bound<'py, PyAny>,
) -> PyResult<(
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
)> {
    let offs = crate::convert::offsets(&offsets, "offsets")?;
    let ids = slice(&ids, "ids")?;
    let n_ids = size(n_ids, "n_ids")?;
    let (local, goff, members) = run(py, "local_ids", || {
        pgcad_core::text::local_ids(&offs, &ids, n_ids)
    })?;
    Ok((
        local.into_pyarray_bound(py),
        goff.into_pyarray_bound(py),
        members.into_pyarray_bound(py),
    ))
}

/// Register the text encoders on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fixed_lines, m)?)?;
    m.add_function(wrap_pyfunction!(index_records, m)?)?;
    m.add_function(wrap_pyfunction!(json_int_lists, m)?)?;
    m.add_function(wrap_pyfunction!(local_ids, m)?)?;
    m.add_function(wrap_pyfunction!(json_objects, m)?)?;
    Ok(())
}
