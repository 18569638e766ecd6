//! Bindings of `pgcad_core::textpool`: texts named by their item number in one pool.

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::convert::{run, size, slice, Arr};

/// Bytes and their offsets.
type Blob<'py> = (Bound<'py, PyBytes>, Bound<'py, PyArray1<i64>>);

/// The texts of items `refs` of a pool (`blob`, CSR `offsets`) one after the other and
/// their offsets; see `pgcad_core::textpool::gather`.
#[pyfunction]
fn text_gather<'py>(
    py: Python<'py>,
    blob: &[u8],
    offsets: Arr<'py, i64>,
    refs: Arr<'py, i64>,
) -> PyResult<Blob<'py>> {
    let offs = crate::convert::offsets(&offsets, "offsets")?;
    let refs = slice(&refs, "refs")?;
    let (out, off) = run(py, "text_gather", || {
        pgcad_core::textpool::gather(blob, &offs, &refs)
    })?;
    Ok((PyBytes::new_bound(py, &out), off.into_pyarray_bound(py)))
}

/// The JSON array texts of many shapes' labels with every text an item of one pool;
/// see `pgcad_core::textpool::labels_json_pooled`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn labels_json_pooled<'py>(
    py: Python<'py>,
    n: &Bound<'py, PyAny>,
    pos: Arr<'py, i64>,
    label: Arr<'py, i64>,
    key: Arr<'py, i64>,
    refs: Arr<'py, i64>,
    blob: &[u8],
    offsets: Arr<'py, i64>,
    suffix_node: Arr<'py, i64>,
    suffixes: Arr<'py, i64>,
) -> PyResult<Blob<'py>> {
    let n = size(n, "n")?;
    let (pos, label) = (slice(&pos, "pos")?, slice(&label, "label")?);
    let (key, refs) = (slice(&key, "key")?, slice(&refs, "refs")?);
    let offs = crate::convert::offsets(&offsets, "offsets")?;
    let (suffix_node, suffixes) = (
        slice(&suffix_node, "suffix_node")?,
        slice(&suffixes, "suffixes")?,
    );
    let (out, off) = run(py, "labels_json_pooled", || {
        pgcad_core::textpool::labels_json_pooled(
            n,
            &pos,
            &label,
            &key,
            &refs,
            blob,
            &offs,
            &suffix_node,
            &suffixes,
        )
    })?;
    Ok((PyBytes::new_bound(py, &out), off.into_pyarray_bound(py)))
}

/// Each key's shapes and the number of their most recent value, from the labels' long
/// form; see `pgcad_core::textpool::latest_by_key`.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn latest_by_key<'py>(
    py: Python<'py>,
    pos: Arr<'py, i64>,
    key: Arr<'py, i64>,
    refs: Arr<'py, i64>,
    n_keys: &Bound<'py, PyAny>,
) -> PyResult<(
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
)> {
    let (pos, key, refs) = (
        slice(&pos, "pos")?,
        slice(&key, "key")?,
        slice(&refs, "refs")?,
    );
    let n_keys = size(n_keys, "n_keys")?;
    let (off, p, r) = run(py, "latest_by_key", || {
        pgcad_core::textpool::latest_by_key(&pos, &key, &refs, n_keys)
    })?;
    Ok((
        off.into_pyarray_bound(py),
        p.into_pyarray_bound(py),
        r.into_pyarray_bound(py),
    ))
}

/// Register the text pool kernels on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(text_gather, m)?)?;
    m.add_function(wrap_pyfunction!(labels_json_pooled, m)?)?;
    m.add_function(wrap_pyfunction!(latest_by_key, m)?)?;
    Ok(())
}
