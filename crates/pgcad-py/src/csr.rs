//! Bindings of `pgcad_core::csr`: gathers of CSR rows.

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, slice, Arr};

type Int64<'py> = Bound<'py, PyArray1<i64>>;

/// Concatenate CSR rows: `(values, owner)`, see `pgcad_core::csr::gather`.
#[pyfunction]
pub fn csr_gather<'py>(
    py: Python<'py>,
    offsets: Arr<'py, i64>,
    values: Arr<'py, i64>,
    rows: Arr<'py, i64>,
) -> PyResult<(Int64<'py>, Int64<'py>)> {
    let offsets = slice(&offsets, "offsets")?;
    let values = slice(&values, "values")?;
    let rows = slice(&rows, "rows")?;
    let (g, o) = run(py, "csr_gather", || {
        pgcad_core::csr::gather(&offsets, &values, &rows)
    })?;
    Ok((g.into_pyarray_bound(py), o.into_pyarray_bound(py)))
}

/// The ring corners of faces: `(verts, ring_lengths, ring_face, ring_number)`, see
/// `pgcad_core::csr::face_rings`.
#[pyfunction]
pub fn face_rings<'py>(
    py: Python<'py>,
    f_woff: Arr<'py, i64>,
    f_w: Arr<'py, i64>,
    w_voff: Arr<'py, i64>,
    w_v: Arr<'py, i64>,
    faces: Arr<'py, i64>,
) -> PyResult<(Int64<'py>, Int64<'py>, Int64<'py>, Int64<'py>)> {
    let f_woff = slice(&f_woff, "f_woff")?;
    let f_w = slice(&f_w, "f_w")?;
    let w_voff = slice(&w_voff, "w_voff")?;
    let w_v = slice(&w_v, "w_v")?;
    let faces = slice(&faces, "faces")?;
    let r = run(py, "face_rings", || {
        pgcad_core::csr::face_rings(&f_woff, &f_w, &w_voff, &w_v, &faces)
    })?;
    Ok((
        r.verts.into_pyarray_bound(py),
        r.ring_len.into_pyarray_bound(py),
        r.ring_face.into_pyarray_bound(py),
        r.ring_number.into_pyarray_bound(py),
    ))
}
