//! Per-shape ring checks: one small ring in, a few floats out (no arrays, no GIL release:
//! the call costs about a microsecond, less than releasing the GIL would).

use pyo3::prelude::*;

/// The check of one horizontal ring with nothing to repair (`pgcad.validation.check_ring`'s
/// fast path): `(nz, area, cx, cy, cz)` for a valid ring, `None` when the general path
/// must decide.
#[pyfunction]
pub fn check_flat_ring(points: Vec<[f64; 3]>) -> Option<(f64, f64, f64, f64, f64)> {
    pgcad_core::polygons::flat_ring::check_flat_ring(&points).map(|r| {
        let [cx, cy, cz] = r.centroid;
        (r.nz, r.area, cx, cy, cz)
    })
}

/// A horizontal face with holes and nothing to repair, whose rings are apart
/// (`pgcad.validation.check_face`'s fast path): `(normal, area, centroid, flips)`, or
/// `None` when the general path must decide.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn check_flat_face(
    rings: Vec<Vec<[f64; 3]>>,
) -> Option<((f64, f64, f64), f64, (f64, f64, f64), Vec<bool>)> {
    pgcad_core::polygons::flat_ring::check_flat_face(&rings).map(|f| {
        let [nx, ny, nz] = f.normal;
        let [cx, cy, cz] = f.centroid;
        ((nx, ny, nz), f.area, (cx, cy, cz), f.flips)
    })
}
