//! Bindings of the row assembler of JSON texts (`pgcad_core::jsonrows`) and of the
//! one-buffer forms of the JSON encoders of `pgcad_core::text`.

use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::convert::{offsets, run, size, slice, usize_array, Arr};
use numpy::PyArray1;

/// A column of `concat_rows`: the pieces' bytes, their int64 CSR offsets (None: one
/// piece, the whole bytes) and per-row int64 codes (None: piece `r` for row `r`, or the
/// one piece).
type PyColumn<'py> = (Bound<'py, PyBytes>, Option<Arr<'py, i64>>, Option<Arr<'py, i64>>);

/// Rows of texts made of column pieces (see `pgcad_core::jsonrows::concat_rows`):
/// `(text, offsets)` of the rows `rows` (int64; None: all `n_rows` in order).
#[pyfunction]
#[pyo3(signature = (n_rows, columns, rows=None))]
fn concat_rows<'py>(
    py: Python<'py>,
    n_rows: &Bound<'py, PyAny>,
    columns: Vec<PyColumn<'py>>,
    rows: Option<Arr<'py, i64>>,
) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyArray1<i64>>)> {
    let n_rows = size(n_rows, "n_rows")?;
    let mut offs = Vec::with_capacity(columns.len());
    let mut codes = Vec::with_capacity(columns.len());
    for (blob, off, c) in &columns {
        offs.push(match off {
            Some(o) => offsets(o, "offsets")?,
            None => vec![0, blob.as_bytes().len()],
        });
        codes.push(match c {
            Some(c) => Some(slice(c, "codes")?),
            None => None,
        });
    }
    let rows = match &rows {
        Some(r) => Some(offsets(r, "rows")?),
        None => None,
    };
    let blobs: Vec<&[u8]> = columns.iter().map(|(b, _, _)| b.as_bytes()).collect();
    let (text, off) = run(py, "concat_rows", || {
        let cols: Vec<pgcad_core::jsonrows::RowColumn<'_>> = blobs
            .iter()
            .zip(&offs)
            .zip(&codes)
            .map(|((b, o), c)| pgcad_core::jsonrows::RowColumn {
                blob: b,
                offsets: o,
                codes: c.as_deref(),
            })
            .collect();
        pgcad_core::jsonrows::concat_rows(n_rows, &cols, rows.as_deref())
    })?;
    Ok((PyBytes::new_bound(py, &text), usize_array(py, off)))
}

/// The items of a compact JSON array text, one after the other, and their CSR offsets.
#[pyfunction]
fn json_array_items<'py>(
    py: Python<'py>,
    text: &[u8],
) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyArray1<i64>>)> {
    let (b, off) = run(py, "json_array_items", || {
        pgcad_core::jsonrows::json_array_items(text)
    })?;
    Ok((PyBytes::new_bound(py, &b), usize_array(py, off)))
}

/// `json_int_lists` as one buffer: `(texts, offsets)`.
#[pyfunction]
fn json_int_lists_csr<'py>(
    py: Python<'py>,
    values: Arr<'py, i64>,
    levels: Vec<Arr<'py, i64>>,
) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyArray1<i64>>)> {
    let values = slice(&values, "values")?;
    let lv = levels
        .iter()
        .map(|l| offsets(l, "levels"))
        .collect::<PyResult<Vec<_>>>()?;
    let (b, off) = run(py, "json_int_lists_csr", || {
        pgcad_core::text::json_int_lists_csr(&values, &lv)
    })?;
    Ok((PyBytes::new_bound(py, &b), usize_array(py, off)))
}

/// `json_objects` as one buffer: `(texts, offsets)`.
#[pyfunction]
fn json_objects_csr<'py>(
    py: Python<'py>,
    codes: Arr<'py, i64>,
    n_keys: &Bound<'py, PyAny>,
    blob: &[u8],
    offsets: Arr<'py, i64>,
) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyArray1<i64>>)> {
    let codes = slice(&codes, "codes")?;
    let n_keys = size(n_keys, "n_keys")?;
    let offs = crate::convert::offsets(&offsets, "offsets")?;
    let (t, off) = run(py, "json_objects_csr", || {
        pgcad_core::text::json_objects_csr(&codes, n_keys, blob, &offs)
    })?;
    Ok((PyBytes::new_bound(py, &t), usize_array(py, off)))
}

/// Register the row assembler on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(concat_rows, m)?)?;
    m.add_function(wrap_pyfunction!(json_array_items, m)?)?;
    m.add_function(wrap_pyfunction!(json_int_lists_csr, m)?)?;
    m.add_function(wrap_pyfunction!(json_objects_csr, m)?)?;
    Ok(())
}
