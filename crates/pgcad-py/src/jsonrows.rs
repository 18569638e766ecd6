//! Bindings of the row assembler of JSON texts (`pgcad_core::jsonrows`) and of the
//! one-buffer forms of the JSON encoders of `pgcad_core::text`.

use std::borrow::Cow;

use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::convert::{offsets, run, size, slice, usize_array, Arr};
use pgcad_core::jsonrows::RowColumn;

/// A column of `concat_rows`: the pieces' bytes (bytes or a uint8 array), their int64
/// CSR offsets (None: one piece, the whole blob) and per-row int64 codes (None: piece
/// `r` for row `r`, or the one piece).
type PyColumn<'py> = (
    Bound<'py, PyAny>,
    Option<Arr<'py, i64>>,
    Option<Arr<'py, i64>>,
);

/// The bytes of a blob argument: `bytes`, or a 1-D uint8 array (copied when not
/// contiguous).
enum Blob<'py> {
    Bytes(Bound<'py, PyBytes>),
    Array(Arr<'py, u8>),
}

impl Blob<'_> {
    fn bytes(&self) -> PyResult<Cow<'_, [u8]>> {
        match self {
            Blob::Bytes(b) => Ok(Cow::Borrowed(b.as_bytes())),
            Blob::Array(a) => slice(a, "columns"),
        }
    }
}

fn blob<'py>(ob: &Bound<'py, PyAny>) -> PyResult<Blob<'py>> {
    if let Ok(b) = ob.downcast::<PyBytes>() {
        return Ok(Blob::Bytes(b.clone()));
    }
    match Arr::<u8>::extract_bound(ob) {
        Ok(a) => Ok(Blob::Array(a)),
        Err(_) => Err(PyTypeError::new_err(format!(
            "columns: a blob must be bytes or a uint8 array, got {}",
            ob.get_type().name()?
        ))),
    }
}

/// Rows of texts made of column pieces (see `pgcad_core::jsonrows::concat_rows`):
/// `(text, offsets)` of the rows `rows` (int64; None: all `n_rows` in order), the text
/// written once, into the returned bytes.
#[pyfunction]
#[pyo3(signature = (n_rows, columns, rows=None))]
fn concat_rows<'py>(
    py: Python<'py>,
    n_rows: &Bound<'py, PyAny>,
    columns: Vec<PyColumn<'py>>,
    rows: Option<Arr<'py, i64>>,
) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyArray1<i64>>)> {
    let n_rows = size(n_rows, "n_rows")?;
    let mut blobs = Vec::with_capacity(columns.len());
    let mut offs = Vec::with_capacity(columns.len());
    let mut codes = Vec::with_capacity(columns.len());
    for (b, off, c) in &columns {
        blobs.push(blob(b)?);
        offs.push(off.as_ref().map(|o| offsets(o, "offsets")).transpose()?);
        codes.push(c.as_ref().map(|c| slice(c, "codes")).transpose()?);
    }
    let bytes = blobs
        .iter()
        .map(Blob::bytes)
        .collect::<PyResult<Vec<_>>>()?;
    let whole: Vec<[usize; 2]> = bytes.iter().map(|b| [0, b.len()]).collect();
    let rows = rows.as_ref().map(|r| offsets(r, "rows")).transpose()?;
    let cols: Vec<RowColumn<'_>> = bytes
        .iter()
        .zip(&offs)
        .zip(&codes)
        .zip(&whole)
        .map(|(((b, o), c), w)| RowColumn {
            blob: b,
            offsets: o.as_deref().unwrap_or(w),
            codes: c.as_deref(),
        })
        .collect();
    let rows = rows.as_deref();
    let len = run(py, "concat_rows", || {
        pgcad_core::jsonrows::concat_rows_len(n_rows, &cols, rows)
    })?;
    let mut off = Vec::new();
    let text = PyBytes::new_bound_with(py, len, |out| {
        off = pgcad_core::jsonrows::concat_rows_into(n_rows, &cols, rows, out);
        Ok(())
    })?;
    Ok((text, usize_array(py, off)))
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

/// A uint8 array of texts and their int64 CSR offsets.
type ArrayTexts<'py> = (Bound<'py, PyArray1<u8>>, Bound<'py, PyArray1<i64>>);

/// `json_int_lists` as one buffer: `(texts, offsets)`, the texts a uint8 array (the
/// kernel's buffer, not copied).
#[pyfunction]
fn json_int_lists_csr<'py>(
    py: Python<'py>,
    values: Arr<'py, i64>,
    levels: Vec<Arr<'py, i64>>,
) -> PyResult<ArrayTexts<'py>> {
    let values = slice(&values, "values")?;
    let lv = levels
        .iter()
        .map(|l| offsets(l, "levels"))
        .collect::<PyResult<Vec<_>>>()?;
    let (b, off) = run(py, "json_int_lists_csr", || {
        pgcad_core::text::json_int_lists_csr(&values, &lv)
    })?;
    Ok((b.into_pyarray_bound(py), usize_array(py, off)))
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
