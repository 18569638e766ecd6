//! Bindings of the placed-copy checks (`pgcad_core::instances`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{run, size, slice, Arr};

/// Per copy, the largest deviation of its corners (`verts` int64 `[k * c]` into `pos`)
/// from the prototype's `points` float64 `[3 * c]` placed by its frame (`frames` float64
/// `[12 * k]`), see `pgcad_core::instances::copy_errors`.
#[pyfunction]
fn copy_errors<'py>(
    py: Python<'py>,
    points: Arr<'py, f64>,
    frames: Arr<'py, f64>,
    verts: Arr<'py, i64>,
    pos: Arr<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (points, frames) = (slice(&points, "points")?, slice(&frames, "frames")?);
    let (verts, pos) = (slice(&verts, "verts")?, slice(&pos, "pos")?);
    let err = run(py, "copy_errors", || {
        pgcad_core::instances::copy_errors(&points, &frames, &verts, &pos)
    })?;
    Ok(err.into_pyarray_bound(py))
}

/// The bounding box `(lo, hi)` of every point (float64 `[3 * c]`) placed by every frame
/// (float64 `[12 * k]`), see `pgcad_core::instances::placed_bounds`.
#[pyfunction]
fn placed_bounds(
    py: Python<'_>,
    points: Arr<'_, f64>,
    frames: Arr<'_, f64>,
) -> PyResult<([f64; 3], [f64; 3])> {
    let (points, frames) = (slice(&points, "points")?, slice(&frames, "frames")?);
    run(py, "placed_bounds", || {
        pgcad_core::instances::placed_bounds(&points, &frames)
    })
}

/// Translations, rotations, scales (float64 `[3 k]`, `[4 k]`, `[3 k]`) of row-major 4x4
/// `matrices` (float64 `[16 k]`) and whether each is a TRS within `tol`, see
/// `pgcad_core::instances::trs`.
#[pyfunction]
fn trs_batch<'py>(py: Python<'py>, matrices: Arr<'py, f64>, tol: f64) -> PyResult<TrsArrays<'py>> {
    let matrices = slice(&matrices, "matrices")?;
    let (t, q, s, ok) = run(py, "trs_batch", || {
        pgcad_core::instances::trs(&matrices, tol)
    })?;
    Ok((
        t.into_pyarray_bound(py),
        q.into_pyarray_bound(py),
        s.into_pyarray_bound(py),
        ok.into_pyarray_bound(py),
    ))
}

/// Translations, rotations, scales and TRS flags.
type TrsArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
);

/// Per copy (`faces` int64 `[k * nf]`, copy after copy; `frames` float64 `[12 k]`):
/// whether it has the prototype's ring and corner counts, whether its rings have the
/// prototype's lengths and faces (`ring_len`, `ring_face`), and its largest corner
/// deviation from the prototype's `points` placed by its frame, read from the model's
/// CSR arrays; see `pgcad_core::instances::copy_check`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn copy_check<'py>(
    py: Python<'py>,
    f_woff: Arr<'py, i64>,
    f_w: Arr<'py, i64>,
    w_voff: Arr<'py, i64>,
    w_v: Arr<'py, i64>,
    pos: Arr<'py, f64>,
    faces: Arr<'py, i64>,
    nf: &Bound<'py, PyAny>,
    ring_len: Arr<'py, i64>,
    ring_face: Arr<'py, i64>,
    points: Arr<'py, f64>,
    frames: Arr<'py, f64>,
) -> PyResult<CheckArrays<'py>> {
    let (f_woff, f_w) = (slice(&f_woff, "f_woff")?, slice(&f_w, "f_w")?);
    let (w_voff, w_v) = (slice(&w_voff, "w_voff")?, slice(&w_v, "w_v")?);
    let (pos, faces) = (slice(&pos, "pos")?, slice(&faces, "faces")?);
    let nf = size(nf, "nf")?;
    let (ring_len, ring_face) = (
        slice(&ring_len, "ring_len")?,
        slice(&ring_face, "ring_face")?,
    );
    let (points, frames) = (slice(&points, "points")?, slice(&frames, "frames")?);
    let (same, ok, err) = run(py, "copy_check", || {
        let proto = pgcad_core::instances::Prototype {
            nf,
            ring_len: &ring_len,
            ring_face: &ring_face,
            points: &points,
        };
        pgcad_core::instances::copy_check(
            &f_woff, &f_w, &w_voff, &w_v, &pos, &faces, &proto, &frames,
        )
    })?;
    Ok((
        same.into_pyarray_bound(py),
        ok.into_pyarray_bound(py),
        err.into_pyarray_bound(py),
    ))
}

/// Per copy: same ring and corner counts, same rings, largest corner deviation.
type CheckArrays<'py> = (
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<f64>>,
);

/// Register the placed-copy checks on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(copy_errors, m)?)?;
    m.add_function(wrap_pyfunction!(placed_bounds, m)?)?;
    m.add_function(wrap_pyfunction!(trs_batch, m)?)?;
    m.add_function(wrap_pyfunction!(copy_check, m)?)?;
    Ok(())
}
