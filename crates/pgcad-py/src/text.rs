//! Bindings of the text encoders (`pgcad_core::text`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyList};

use crate::convert::{offsets, run, size, slice, Arr};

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
    m.add_function(wrap_pyfunction!(json_int_lists, m)?)?;
    m.add_function(wrap_pyfunction!(local_ids, m)?)?;
    m.add_function(wrap_pyfunction!(json_objects, m)?)?;
    Ok(())
}
