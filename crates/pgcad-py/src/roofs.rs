//! Bindings of the roof construction kernels (`pgcad_core::roofs`).

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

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
    pts: PyReadonlyArray1<'py, f64>,
    corners: PyReadonlyArray1<'py, i64>,
    ring_offsets: PyReadonlyArray1<'py, i64>,
    ring_row: PyReadonlyArray1<'py, i64>,
    levels: PyReadonlyArray1<'py, f64>,
    m: usize,
) -> PyResult<BandArrays<'py>> {
    let (pts, corners, ring_row, levels) = (
        pts.as_slice()?,
        corners.as_slice()?,
        ring_row.as_slice()?,
        levels.as_slice()?,
    );
    let rings = to_usize(ring_offsets.as_slice()?, "ring_offsets")?;
    let b = py
        .allow_threads(|| pgcad_core::roofs::band_split(pts, corners, &rings, ring_row, levels, m))
        .map_err(PyValueError::new_err)?;
    let to_i64 = |v: Vec<usize>| -> Vec<i64> { v.into_iter().map(|o| o as i64).collect() };
    Ok((
        b.points.into_pyarray_bound(py),
        to_i64(b.point_ring).into_pyarray_bound(py),
        b.corners.into_pyarray_bound(py),
        to_i64(b.offsets).into_pyarray_bound(py),
        to_i64(b.source).into_pyarray_bound(py),
    ))
}

/// Cluster labels of near points (per group, closer than `r` in every coordinate,
/// transitively; the smallest index of the cluster), see
/// `pgcad_core::roofs::weld_clusters`.
#[pyfunction]
fn weld_clusters<'py>(
    py: Python<'py>,
    pts: PyReadonlyArray1<'py, f64>,
    group: PyReadonlyArray1<'py, i64>,
    r: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let (pts, group, r) = (pts.as_slice()?, group.as_slice()?, r.as_slice()?);
    let lab = py
        .allow_threads(|| pgcad_core::roofs::weld_clusters(pts, group, r))
        .map_err(PyValueError::new_err)?;
    Ok(lab.into_pyarray_bound(py))
}

/// Per ring the largest distance of a corner from its plane, per polyhedron whether it is
/// closed and its volume: `(deviation, closed, volume)`, see
/// `pgcad_core::roofs::check_polyhedra`.
#[pyfunction]
fn check_polyhedra<'py>(
    py: Python<'py>,
    pts: PyReadonlyArray1<'py, f64>,
    corners: PyReadonlyArray1<'py, i64>,
    ring_offsets: PyReadonlyArray1<'py, i64>,
    face_rings: PyReadonlyArray1<'py, i64>,
    face_poly: PyReadonlyArray1<'py, i64>,
    n_poly: usize,
) -> PyResult<CheckArrays<'py>> {
    let (pts, corners, face_poly) = (pts.as_slice()?, corners.as_slice()?, face_poly.as_slice()?);
    let rings = to_usize(ring_offsets.as_slice()?, "ring_offsets")?;
    let faces = to_usize(face_rings.as_slice()?, "face_rings")?;
    let (dev, closed, vol) = py
        .allow_threads(|| {
            pgcad_core::roofs::check_polyhedra(pts, corners, &rings, &faces, face_poly, n_poly)
        })
        .map_err(PyValueError::new_err)?;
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
    corners: PyReadonlyArray1<'py, i64>,
    ring_offsets: PyReadonlyArray1<'py, i64>,
    n_points: usize,
) -> PyResult<EdgeArrays<'py>> {
    let corners = corners.as_slice()?;
    let rings = to_usize(ring_offsets.as_slice()?, "ring_offsets")?;
    let (ep, ce, ec) = py
        .allow_threads(|| pgcad_core::roofs::ring_edges(corners, &rings, n_points))
        .map_err(PyValueError::new_err)?;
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
    pos: PyReadonlyArray1<'py, f64>,
    corners: PyReadonlyArray1<'py, i64>,
    ring_offsets: PyReadonlyArray1<'py, i64>,
    face_rings: PyReadonlyArray1<'py, i64>,
    normals: PyReadonlyArray1<'py, f64>,
    face_group: PyReadonlyArray1<'py, i64>,
    group_up: PyReadonlyArray1<'py, f64>,
    face_part: PyReadonlyArray1<'py, i64>,
    face_src: PyReadonlyArray1<'py, i64>,
    edge_corners: PyReadonlyArray1<'py, i64>,
) -> PyResult<EdgeKindArrays<'py>> {
    let (pos, corners, normals) = (pos.as_slice()?, corners.as_slice()?, normals.as_slice()?);
    let (face_group, group_up) = (face_group.as_slice()?, group_up.as_slice()?);
    let (face_part, face_src) = (face_part.as_slice()?, face_src.as_slice()?);
    let edge_corners = edge_corners.as_slice()?;
    let rings = to_usize(ring_offsets.as_slice()?, "ring_offsets")?;
    let faces = to_usize(face_rings.as_slice()?, "face_rings")?;
    let (f1, f2, kind) = py
        .allow_threads(|| {
            pgcad_core::roofs::roof_edge_kinds(
                pos,
                corners,
                &rings,
                &faces,
                normals,
                face_group,
                group_up,
                face_part,
                face_src,
                edge_corners,
            )
        })
        .map_err(PyValueError::new_err)?;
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
    t: PyReadonlyArray1<'py, f64>,
    row: PyReadonlyArray1<'py, i64>,
    knots: PyReadonlyArray1<'py, f64>,
    values: PyReadonlyArray1<'py, f64>,
    m: usize,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (t, row, knots, values) = (
        t.as_slice()?,
        row.as_slice()?,
        knots.as_slice()?,
        values.as_slice()?,
    );
    let h = py
        .allow_threads(|| pgcad_core::roofs::piecewise_linear(t, row, knots, values, m))
        .map_err(PyValueError::new_err)?;
    Ok(h.into_pyarray_bound(py))
}

fn to_usize(a: &[i64], name: &str) -> PyResult<Vec<usize>> {
    a.iter()
        .map(|&v| {
            usize::try_from(v)
                .map_err(|_| PyValueError::new_err(format!("{name}: negative offset {v}")))
        })
        .collect()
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
