//! Bindings of the roof construction kernels (`pgcad_core::roofs`).

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{offsets, run, size, slice, usize_array, Arr};

type BandArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
);

type CheckArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<f64>>,
);

type EdgeArrays<'py> = (
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
);

/// Split rings along level lines of their points' third coordinate, see
/// `pgcad_core::roofs::band_split`.
///
/// Arguments: `pts` float64 `[3 * n]` (x, y, t), `corners` int64, `ring_offsets` int64
/// `[r + 1]`, `ring_row` int64 `[r]` (the row of `levels` of each ring), `levels` float64
/// `[rows * m]` (increasing per row), `m`. Returns `(points, point_ring, corners,
/// offsets, source)`: the new crossing points float64 `[3 * q]` (ids `n..n + q`), the ring
/// that made each, the pieces (CSR corners and offsets) and the input ring of each piece.
#[pyfunction]
fn band_split<'py>(
    py: Python<'py>,
    pts: Arr<'py, f64>,
    corners: Arr<'py, i64>,
    ring_offsets: Arr<'py, i64>,
    ring_row: Arr<'py, i64>,
    levels: Arr<'py, f64>,
    m: &Bound<'py, PyAny>,
) -> PyResult<BandArrays<'py>> {
    let (pts, corners) = (slice(&pts, "pts")?, slice(&corners, "corners")?);
    let (ring_row, levels) = (slice(&ring_row, "ring_row")?, slice(&levels, "levels")?);
    let rings = offsets(&ring_offsets, "ring_offsets")?;
    let m = size(m, "m")?;
    let b = run(py, "band_split", || {
        pgcad_core::roofs::band_split(&pts, &corners, &rings, &ring_row, &levels, m)
    })?;
    Ok((
        b.points.into_pyarray_bound(py),
        usize_array(py, b.point_ring),
        b.corners.into_pyarray_bound(py),
        usize_array(py, b.offsets),
        usize_array(py, b.source),
    ))
}

/// Cluster labels of near points (per group, closer than `r` in every coordinate,
/// transitively; the smallest index of the cluster), see
/// `pgcad_core::roofs::weld_clusters`.
#[pyfunction]
fn weld_clusters<'py>(
    py: Python<'py>,
    pts: Arr<'py, f64>,
    group: Arr<'py, i64>,
    r: Arr<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let (pts, group, r) = (
        slice(&pts, "pts")?,
        slice(&group, "group")?,
        slice(&r, "r")?,
    );
    let lab = run(py, "weld_clusters", || {
        pgcad_core::roofs::weld_clusters(&pts, &group, &r)
    })?;
    Ok(lab.into_pyarray_bound(py))
}

/// Per ring the largest distance of a corner from its plane, per polyhedron whether it is
/// closed and its volume: `(deviation, closed, volume)`, see
/// `pgcad_core::roofs::check_polyhedra`.
#[pyfunction]
fn check_polyhedra<'py>(
    py: Python<'py>,
    pts: Arr<'py, f64>,
    corners: Arr<'py, i64>,
    ring_offsets: Arr<'py, i64>,
    face_rings: Arr<'py, i64>,
    face_poly: Arr<'py, i64>,
    n_poly: &Bound<'py, PyAny>,
) -> PyResult<CheckArrays<'py>> {
    let (pts, corners) = (slice(&pts, "pts")?, slice(&corners, "corners")?);
    let face_poly = slice(&face_poly, "face_poly")?;
    let rings = offsets(&ring_offsets, "ring_offsets")?;
    let faces = offsets(&face_rings, "face_rings")?;
    let n_poly = size(n_poly, "n_poly")?;
    let (dev, closed, vol) = run(py, "check_polyhedra", || {
        pgcad_core::roofs::check_polyhedra(&pts, &corners, &rings, &faces, &face_poly, n_poly)
    })?;
    Ok((
        dev.into_pyarray_bound(py),
        closed.into_pyarray_bound(py),
        vol.into_pyarray_bound(py),
    ))
}

/// Distinct undirected edges of rings: `(edge_points, corner_edge, edge_corners)`, see
/// `pgcad_core::roofs::ring_edges`.
#[pyfunction]
fn ring_edges<'py>(
    py: Python<'py>,
    corners: Arr<'py, i64>,
    ring_offsets: Arr<'py, i64>,
    n_points: &Bound<'py, PyAny>,
) -> PyResult<EdgeArrays<'py>> {
    let corners = slice(&corners, "corners")?;
    let rings = offsets(&ring_offsets, "ring_offsets")?;
    let n_points = size(n_points, "n_points")?;
    let (ep, ce, ec) = run(py, "ring_edges", || {
        pgcad_core::roofs::ring_edges(&corners, &rings, n_points)
    })?;
    Ok((
        ep.into_pyarray_bound(py),
        ce.into_pyarray_bound(py),
        ec.into_pyarray_bound(py),
    ))
}

type EdgeKindArrays<'py> = (
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<u8>>,
);

/// Classify the edges of roof shells: `(face1, face2, kind)`, see
/// `pgcad_core::roofs::roof_edge_kinds`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn roof_edge_kinds<'py>(
    py: Python<'py>,
    pos: Arr<'py, f64>,
    corners: Arr<'py, i64>,
    ring_offsets: Arr<'py, i64>,
    face_rings: Arr<'py, i64>,
    normals: Arr<'py, f64>,
    face_group: Arr<'py, i64>,
    group_up: Arr<'py, f64>,
    face_part: Arr<'py, i64>,
    face_src: Arr<'py, i64>,
    edge_corners: Arr<'py, i64>,
) -> PyResult<EdgeKindArrays<'py>> {
    let (pos, corners) = (slice(&pos, "pos")?, slice(&corners, "corners")?);
    let normals = slice(&normals, "normals")?;
    let (face_group, group_up) = (
        slice(&face_group, "face_group")?,
        slice(&group_up, "group_up")?,
    );
    let (face_part, face_src) = (
        slice(&face_part, "face_part")?,
        slice(&face_src, "face_src")?,
    );
    let edge_corners = slice(&edge_corners, "edge_corners")?;
    let rings = offsets(&ring_offsets, "ring_offsets")?;
    let faces = offsets(&face_rings, "face_rings")?;
    let (f1, f2, kind) = run(py, "roof_edge_kinds", || {
        pgcad_core::roofs::roof_edge_kinds(
            &pos,
            &corners,
            &rings,
            &faces,
            &normals,
            &face_group,
            &group_up,
            &face_part,
            &face_src,
            &edge_corners,
        )
    })?;
    Ok((
        f1.into_pyarray_bound(py),
        f2.into_pyarray_bound(py),
        kind.into_pyarray_bound(py),
    ))
}

/// Piecewise linear functions, one per row (`m` knots and values per row), at `t`:
/// see `pgcad_core::roofs::piecewise_linear`.
#[pyfunction]
fn piecewise_linear<'py>(
    py: Python<'py>,
    t: Arr<'py, f64>,
    row: Arr<'py, i64>,
    knots: Arr<'py, f64>,
    values: Arr<'py, f64>,
    m: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (t, row) = (slice(&t, "t")?, slice(&row, "row")?);
    let (knots, values) = (slice(&knots, "knots")?, slice(&values, "values")?);
    let m = size(m, "m")?;
    let h = run(py, "piecewise_linear", || {
        pgcad_core::roofs::piecewise_linear(&t, &row, &knots, &values, m)
    })?;
    Ok(h.into_pyarray_bound(py))
}

/// Register the roof kernels on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(band_split, m)?)?;
    m.add_function(wrap_pyfunction!(weld_clusters, m)?)?;
    m.add_function(wrap_pyfunction!(check_polyhedra, m)?)?;
    m.add_function(wrap_pyfunction!(ring_edges, m)?)?;
    m.add_function(wrap_pyfunction!(roof_edge_kinds, m)?)?;
    m.add_function(wrap_pyfunction!(piecewise_linear, m)?)?;
    Ok(())
}
