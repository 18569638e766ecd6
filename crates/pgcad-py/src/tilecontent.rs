//! Bindings of `pgcad_core::tilecontent`: one-pass kernels of a 3D Tiles content.

use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::ffi;
use pyo3::prelude::*;
use pyo3::types::PyList;

use crate::convert::{offsets, run, size, slice, Arr};

/// Y-up float32 positions, normals and feature ids per corner, each primitive's float64
/// box (lower, upper) and whether every used position is finite.
type PlacedCornerArrays<'py> = (
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    bool,
);

/// glTF vertex attributes of corners at rows of per-vertex positions, with each
/// primitive's box; see `pgcad_core::tilecontent::gltf_placed_corners`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn gltf_placed_corners<'py>(
    py: Python<'py>,
    pos: Arr<'py, f64>,
    corner_vertex: Arr<'py, i64>,
    center: Arr<'py, f64>,
    face_normals: Arr<'py, f64>,
    corner_face: Arr<'py, i64>,
    face_node: Arr<'py, i64>,
    prim_corners: Arr<'py, i64>,
) -> PyResult<PlacedCornerArrays<'py>> {
    let (pos, corner_vertex) = (slice(&pos, "pos")?, slice(&corner_vertex, "corner_vertex")?);
    let center = slice(&center, "center")?;
    let face_normals = slice(&face_normals, "face_normals")?;
    let corner_face = slice(&corner_face, "corner_face")?;
    let face_node = slice(&face_node, "face_node")?;
    let prim_corners = offsets(&prim_corners, "prim_corners")?;
    let g = run(py, "gltf_placed_corners", || {
        pgcad_core::tilecontent::gltf_placed_corners(
            &pos,
            &corner_vertex,
            &center,
            &face_normals,
            &corner_face,
            &face_node,
            &prim_corners,
        )
    })?;
    Ok((
        g.positions.into_pyarray_bound(py),
        g.normals.into_pyarray_bound(py),
        g.feature.into_pyarray_bound(py),
        g.lo.into_pyarray_bound(py),
        g.hi.into_pyarray_bound(py),
        g.finite,
    ))
}

/// Every column's offsets (bytes), the byte start of each column and its offset width.
type NarrowOffsetArrays<'py> = (
    Bound<'py, PyArray1<u8>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<u8>>,
);

/// The `stringOffsets` of many STRING columns, each in its narrowest unsigned type; see
/// `pgcad_core::tilecontent::narrow_string_offsets`.
#[pyfunction]
fn narrow_string_offsets<'py>(
    py: Python<'py>,
    rows: Arr<'py, i64>,
    bounds: Arr<'py, i64>,
    counts: Arr<'py, i64>,
    n: &Bound<'py, PyAny>,
) -> PyResult<NarrowOffsetArrays<'py>> {
    let (rows, bounds) = (slice(&rows, "rows")?, slice(&bounds, "bounds")?);
    let counts = slice(&counts, "counts")?;
    let n = size(n, "n")?;
    let o = run(py, "narrow_string_offsets", || {
        pgcad_core::tilecontent::narrow_string_offsets(&rows, &bounds, &counts, n)
    })?;
    Ok((
        o.data.into_pyarray_bound(py),
        o.start.into_pyarray_bound(py),
        o.width.into_pyarray_bound(py),
    ))
}

/// Bits of [`value_kinds`]: an exact `str`, `bool`, `int`, `float`, anything else, and
/// "some value is not the empty string".
const STR: u8 = 1;
const BOOL: u8 = 2;
const INT: u8 = 4;
const FLOAT: u8 = 8;
const OTHER: u8 = 16;
const NOT_EMPTY: u8 = 32;

/// The value types of columns of Python values in one pass: column `j` is
/// `values[offsets[j]..offsets[j + 1]]` (CSR offsets over the list); its mask has bit 1
/// when it holds an exact `str`, 2 a `bool`, 4 an exact `int`, 8 an exact `float`, 16
/// anything else (a subclass, None, a list, ...) and 32 when some value is not an empty
/// `str` (any non-str counts, a str subclass too). Reads the list in place: no Python
/// code runs.
#[pyfunction]
fn value_kinds<'py>(
    py: Python<'py>,
    values: &Bound<'py, PyList>,
    offsets: Arr<'py, i64>,
) -> PyResult<Bound<'py, PyArray1<u8>>> {
    let offsets = crate::convert::offsets(&offsets, "offsets")?;
    pgcad_core::validate::csr("offsets", &offsets, values.len()).map_err(crate::convert::error)?;
    let mut out = Vec::with_capacity(offsets.len() - 1);
    for w in offsets.windows(2) {
        let mut mask = 0u8;
        for i in w[0]..w[1] {
            // SAFETY: `i < len` (checked CSR offsets); the borrowed item is kept alive by
            // the list, which the caller holds, and no Python code runs meanwhile
            let item = unsafe { ffi::PyList_GetItem(values.as_ptr(), i as ffi::Py_ssize_t) };
            if item.is_null() {
                return Err(PyErr::fetch(py));
            }
            // SAFETY: `item` is a live object (above); the checks only read its type
            mask |= unsafe {
                if ffi::PyUnicode_CheckExact(item) != 0 {
                    if ffi::PyUnicode_GetLength(item) > 0 {
                        STR | NOT_EMPTY
                    } else {
                        STR
                    }
                } else if ffi::PyBool_Check(item) != 0 {
                    BOOL | NOT_EMPTY
                } else if ffi::PyLong_CheckExact(item) != 0 {
                    INT | NOT_EMPTY
                } else if ffi::PyFloat_CheckExact(item) != 0 {
                    FLOAT | NOT_EMPTY
                } else {
                    OTHER | NOT_EMPTY
                }
            };
        }
        out.push(mask);
    }
    Ok(out.into_pyarray_bound(py))
}

/// Planar texture coordinates of the corners of slotted faces, written into `uv`; see
/// `pgcad_core::tilecontent::planar_corner_uvs_into`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn planar_corner_uvs_into<'py>(
    py: Python<'py>,
    uv: &Bound<'py, PyArray1<f64>>,
    corner: Arr<'py, f64>,
    corner_face: Arr<'py, i64>,
    face_slot: Arr<'py, i64>,
    origin: Arr<'py, f64>,
    x_axis: Arr<'py, f64>,
    y_axis: Arr<'py, f64>,
) -> PyResult<()> {
    let (corner, corner_face) = (
        slice(&corner, "corner")?,
        slice(&corner_face, "corner_face")?,
    );
    let (face_slot, origin) = (slice(&face_slot, "face_slot")?, slice(&origin, "origin")?);
    let (x_axis, y_axis) = (slice(&x_axis, "x_axis")?, slice(&y_axis, "y_axis")?);
    let mut uv = uv.try_readwrite()?;
    let uv = uv
        .as_slice_mut()
        .map_err(|_| PyValueError::new_err("uv: expected a contiguous array"))?;
    run(py, "planar_corner_uvs_into", || {
        pgcad_core::tilecontent::planar_corner_uvs_into(
            uv,
            &corner,
            &corner_face,
            &face_slot,
            &origin,
            &x_axis,
            &y_axis,
        )
    })
}

/// Register the tile content kernels on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(gltf_placed_corners, m)?)?;
    m.add_function(wrap_pyfunction!(narrow_string_offsets, m)?)?;
    m.add_function(wrap_pyfunction!(value_kinds, m)?)?;
    m.add_function(wrap_pyfunction!(planar_corner_uvs_into, m)?)?;
    Ok(())
}
