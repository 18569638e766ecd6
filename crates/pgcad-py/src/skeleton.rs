//! Bindings of the straight-skeleton kernel (`pgcad_core::skeleton`).

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

use crate::convert::{offsets, run, slice, usize_array, Arr};

type SkeletonArrays<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<u8>>,
);

/// Weighted straight skeletons of many polygons with holes (CSR arrays, one call).
///
/// Arguments: `coords` float64 `[2 * n_vertices]` (x, y interleaved), `ring_offsets` int64
/// `[n_rings + 1]`, `poly_offsets` int64 `[n_polys + 1]` (first ring of a polygon is the
/// outer ring), `weights` float64 `[n_vertices]` (edge j of a ring goes from vertex j to
/// vertex j+1 mod ring length; 0 = gable).
///
/// Returns `(nodes, node_offsets, face_offsets, face_nodes, status)`:
/// `nodes` float64 `(n_nodes, 3)` of `(x, y, t)`; `node_offsets` int64 `[n_polys + 1]`
/// (the first nodes of a polygon are its input vertices, in input order, t = 0);
/// `face_offsets` int64 `[n_vertices + 1]` (one face per input edge); `face_nodes` int64
/// node indices local to the polygon (CCW, starting with the edge's endpoints);
/// `status` uint8 `[n_polys]`: 0 ok, 1 ok after perturbation, 2 failed (empty faces).
#[pyfunction]
fn skeleton_batch<'py>(
    py: Python<'py>,
    coords: Arr<'py, f64>,
    ring_offsets: Arr<'py, i64>,
    poly_offsets: Arr<'py, i64>,
    weights: Arr<'py, f64>,
) -> PyResult<SkeletonArrays<'py>> {
    let coords = slice(&coords, "coords")?;
    let weights = slice(&weights, "weights")?;
    let rings = offsets(&ring_offsets, "ring_offsets")?;
    let polys = offsets(&poly_offsets, "poly_offsets")?;
    let out = run(py, "skeleton_batch", || {
        pgcad_core::skeleton::skeleton_batch(&coords, &rings, &polys, &weights)
    })?;
    let n_nodes = out.nodes.len() / 3;
    let nodes = out.nodes.into_pyarray_bound(py).reshape([n_nodes, 3])?;
    let face_nodes: Vec<i64> = out.face_nodes.into_iter().map(i64::from).collect();
    Ok((
        nodes,
        usize_array(py, out.node_offsets),
        usize_array(py, out.face_offsets),
        face_nodes.into_pyarray_bound(py),
        out.status.into_pyarray_bound(py),
    ))
}

/// Register the skeleton functions on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SKELETON_OK", pgcad_core::skeleton::STATUS_OK)?;
    m.add("SKELETON_PERTURBED", pgcad_core::skeleton::STATUS_PERTURBED)?;
    m.add("SKELETON_FAILED", pgcad_core::skeleton::STATUS_FAILED)?;
    m.add_function(wrap_pyfunction!(skeleton_batch, m)?)?;
    Ok(())
}
