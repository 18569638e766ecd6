//! Bindings of `pgcad_core::labeltext`: many Python strings as one UTF-8 buffer, and
//! the JSON texts of many shapes' labels.
//!
//! Strings are read in place (their UTF-8 form, which CPython keeps for ASCII text and
//! caches for any other), so no Python string is made per item.

use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::ffi;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyList};

use crate::convert::{size, slice, Arr};
use numpy::{PyArrayMethods, PyUntypedArrayMethods};

/// Three int64 arrays.
type Int64Triple<'py> = (
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
);

/// Bytes and their offsets.
type Blob<'py> = (Bound<'py, PyBytes>, Bound<'py, PyArray1<i64>>);

/// The UTF-8 bytes of the items of a list of `str` (None: empty), read in place.
///
/// The slices borrow the strings' UTF-8 form, which lives as long as the strings; the
/// list holds them and is borrowed for `'a`, and nothing here runs Python code that
/// could change it.
fn utf8<'a>(items: &'a Bound<'_, PyList>, name: &str) -> PyResult<Vec<&'a [u8]>> {
    let py = items.py();
    let n = items.len();
    let mut out = Vec::with_capacity(n);
    let none = py.None();
    for i in 0..n {
        // SAFETY: `i < len`; the borrowed item is kept alive by the list, which the
        // caller holds for `'a` (no Python code runs meanwhile)
        let item = unsafe { ffi::PyList_GetItem(items.as_ptr(), i as ffi::Py_ssize_t) };
        if item.is_null() {
            return Err(PyErr::fetch(py));
        }
        if item == none.as_ptr() {
            out.push(&b""[..]);
            continue;
        }
        if unsafe { ffi::PyUnicode_Check(item) } == 0 {
            let got = unsafe { Bound::from_borrowed_ptr(py, item) };
            return Err(PyTypeError::new_err(format!(
                "{name}[{i}]: expected str or None, got {}",
                got.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            )));
        }
        let mut size: ffi::Py_ssize_t = 0;
        // SAFETY: `item` is a str; the UTF-8 buffer belongs to it (see above)
        let data = unsafe { ffi::PyUnicode_AsUTF8AndSize(item, &mut size) };
        if data.is_null() {
            return Err(PyErr::fetch(py));
        }
        out.push(unsafe { std::slice::from_raw_parts(data.cast::<u8>(), size as usize) });
    }
    Ok(out)
}

/// Run a kernel with the GIL held (it reads Python strings in place); its error becomes
/// a Python exception and a panic a `RuntimeError` naming the function.
fn held<T>(
    py: Python<'_>,
    name: &str,
    f: impl FnOnce() -> pgcad_core::error::Result<T>,
) -> PyResult<T> {
    let _ = py;
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .map_err(|_| {
            PyRuntimeError::new_err(format!(
                "pgcad._core.{name}: internal error; please report it"
            ))
        })?
        .map_err(crate::convert::error)
}

/// A list of `str` (or None, as empty) as one UTF-8 buffer and the byte offsets of the
/// items (`len + 1`); see `pgcad_core::labeltext::concat`.
#[pyfunction]
fn utf8_concat<'py>(py: Python<'py>, items: &Bound<'py, PyList>) -> PyResult<Blob<'py>> {
    let parts = utf8(items, "items")?;
    let (blob, off) = pgcad_core::labeltext::concat(&parts);
    Ok((PyBytes::new_bound(py, &blob), off.into_pyarray_bound(py)))
}

/// The JSON array texts of many shapes' labels, one after the other in UTF-8, and their
/// offsets; see `pgcad_core::labeltext::labels_json`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn labels_json<'py>(
    py: Python<'py>,
    n: &Bound<'py, PyAny>,
    pos: Arr<'py, i64>,
    label: Arr<'py, i64>,
    key: Arr<'py, i64>,
    tok: &Bound<'py, PyList>,
    keys: &Bound<'py, PyList>,
    suffix_node: Arr<'py, i64>,
    suffixes: &Bound<'py, PyList>,
) -> PyResult<Blob<'py>> {
    let n = size(n, "n")?;
    let (pos, label, key) = (
        slice(&pos, "pos")?,
        slice(&label, "label")?,
        slice(&key, "key")?,
    );
    let suffix_node = slice(&suffix_node, "suffix_node")?;
    let (tok_b, keys_b, suf_b) = (
        utf8(tok, "tok")?,
        utf8(keys, "keys")?,
        utf8(suffixes, "suffixes")?,
    );
    // the GIL stays held: the slices borrow the strings of the lists
    let e = pgcad_core::labeltext::Entries {
        n,
        pos: &pos,
        label: &label,
        key: &key,
        tok: &tok_b,
    };
    let (blob, off) = held(py, "labels_json", || {
        pgcad_core::labeltext::labels_json(&e, &keys_b, &suffix_node, &suf_b)
    })?;
    Ok((PyBytes::new_bound(py, &blob), off.into_pyarray_bound(py)))
}

/// Rows and codes of the present values of coded label columns (int32 arrays, -1
/// absent), column after column, and their number per column; see
/// `pgcad_core::labeltext::coded_present`.
#[pyfunction]
fn coded_present<'py>(py: Python<'py>, columns: &Bound<'py, PyList>) -> PyResult<Int64Triple<'py>> {
    // hundreds of small arrays: read in place under the GIL (numpy's borrow registry
    // costs more per array than the scan)
    let arrays = columns
        .iter()
        .enumerate()
        .map(|(i, c)| {
            c.downcast_into::<PyArray1<i32>>().map_err(|e| {
                PyTypeError::new_err(format!(
                    "columns[{i}]: expected a 1-D numpy array of int32, got {}",
                    e.into_inner()
                        .get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default()
                ))
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let mut owned: Vec<Option<Vec<i32>>> = Vec::with_capacity(arrays.len());
    for a in &arrays {
        owned.push(if a.is_contiguous() {
            None
        } else {
            Some(a.to_vec()?)
        });
    }
    // SAFETY: the GIL is held throughout and nothing runs Python code meanwhile, so no
    // one writes to the arrays while they are read
    let views: Vec<&[i32]> = arrays
        .iter()
        .zip(&owned)
        .map(|(a, o)| match o {
            Some(v) => Ok(v.as_slice()),
            None => unsafe { a.as_slice() }.map_err(|e| PyTypeError::new_err(e.to_string())),
        })
        .collect::<PyResult<Vec<_>>>()?;
    let (rows, codes, counts) = pgcad_core::labeltext::coded_present(&views);
    Ok((
        rows.into_pyarray_bound(py),
        codes.into_pyarray_bound(py),
        counts.into_pyarray_bound(py),
    ))
}

/// The `stringOffsets` of many STRING columns of `n` rows, `(m * (n + 1),)` uint32; see
/// `pgcad_core::labeltext::string_offsets`.
#[pyfunction]
fn string_offsets<'py>(
    py: Python<'py>,
    rows: Arr<'py, i64>,
    bounds: Arr<'py, i64>,
    counts: Arr<'py, i64>,
    n: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<u32>>> {
    let (rows, bounds) = (slice(&rows, "rows")?, slice(&bounds, "bounds")?);
    let counts = slice(&counts, "counts")?;
    let n = size(n, "n")?;
    let out = crate::convert::run(py, "string_offsets", || {
        pgcad_core::labeltext::string_offsets(&rows, &bounds, &counts, n)
    })?;
    Ok(out.into_pyarray_bound(py))
}

/// Register the label text kernels on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(utf8_concat, m)?)?;
    m.add_function(wrap_pyfunction!(labels_json, m)?)?;
    m.add_function(wrap_pyfunction!(coded_present, m)?)?;
    m.add_function(wrap_pyfunction!(string_offsets, m)?)?;
    Ok(())
}
