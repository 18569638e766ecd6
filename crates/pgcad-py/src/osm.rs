//! Bindings of the OpenStreetMap PBF reader (`pgcad_core::osm`).

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{run, usize_array};

/// Every way and area relation of a PBF file with one of the tag `keys`, as flat arrays
/// (only those whose nodes' bounding box meets `bbox`, when given).
///
/// Returns a dict: `kind` uint8 (0 way, 1 relation), `id` int64, `tag_offsets` int64,
/// `key_codes`/`value_codes` uint32 (indices into `strings`, the distinct tag texts: a list
/// of str), `point_offsets` int64 and `coords_e7` int32 (lon, lat interleaved, in 1e-7
/// degrees; `i32::MIN` for nodes not in the file), `closed`/`assembled` bool,
/// `n_nodes`/`missing`/`cut` uint32, `ring_feature`/`ring_offsets` int64 and
/// `ring_coords_e7` int32 (the closed rings of assembled relations). See
/// `pgcad_core::osm::Extract`.
#[pyfunction]
#[pyo3(signature = (path, keys, bbox=None))]
fn read_osm_pbf<'py>(
    py: Python<'py>,
    path: &str,
    keys: Vec<String>,
    bbox: Option<[f64; 4]>,
) -> PyResult<Bound<'py, PyDict>> {
    let k: Vec<&str> = keys.iter().map(String::as_str).collect();
    let x = run(py, "read_osm_pbf", || {
        pgcad_core::osm::read_pbf(path, &k, bbox)
    })?;
    extract_dict(py, x)
}

/// An extract as the dict of `read_osm_pbf`.
fn extract_dict(py: Python<'_>, x: pgcad_core::osm::Extract) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new_bound(py);
    d.set_item("kind", x.kind.into_pyarray_bound(py))?;
    d.set_item("id", x.id.into_pyarray_bound(py))?;
    d.set_item("tag_offsets", usize_array(py, x.tag_offsets))?;
    d.set_item("key_codes", x.key_codes.into_pyarray_bound(py))?;
    d.set_item("value_codes", x.value_codes.into_pyarray_bound(py))?;
    d.set_item("strings", x.strings)?;
    d.set_item("point_offsets", usize_array(py, x.point_offsets))?;
    d.set_item("coords_e7", x.coords.into_pyarray_bound(py))?;
    d.set_item("closed", x.closed.into_pyarray_bound(py))?;
    d.set_item("n_nodes", x.n_nodes.into_pyarray_bound(py))?;
    d.set_item("missing", x.missing.into_pyarray_bound(py))?;
    d.set_item("cut", x.cut.into_pyarray_bound(py))?;
    d.set_item("assembled", x.assembled.into_pyarray_bound(py))?;
    d.set_item("ring_feature", usize_array(py, x.ring_feature))?;
    d.set_item("ring_offsets", usize_array(py, x.ring_offsets))?;
    d.set_item("ring_coords_e7", x.ring_coords.into_pyarray_bound(py))?;
    Ok(d)
}

/// `read_osm_pbf` (no bbox) cut into the tiles of `boxes` (a list of `(min_lon,
/// min_lat, max_lon, max_lat)`, one per tile), on every core: its dict with the
/// features reordered tile by tile, and `tile_rows` (int32, int64 past 2^31 rows: the
/// rows of every tile, tile after tile, each tile's in the file's order),
/// `tile_starts` int64 `(t + 1,)` and `unlocated` (an int). See
/// `pgcad_core::osm::cut_tiles`.
#[pyfunction]
fn read_osm_pbf_tiles<'py>(
    py: Python<'py>,
    path: &str,
    keys: Vec<String>,
    boxes: Vec<[f64; 4]>,
) -> PyResult<Bound<'py, PyDict>> {
    let k: Vec<&str> = keys.iter().map(String::as_str).collect();
    let (x, cut) = run(py, "read_osm_pbf_tiles", || {
        pgcad_core::osm::read_pbf_tiles(path, &k, &boxes)
    })?;
    let n = x.kind.len();
    let d = extract_dict(py, x)?;
    if i32::try_from(n).is_ok() {
        #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap)]
        let rows: Vec<i32> = cut.tile_rows.iter().map(|&r| r as i32).collect();
        d.set_item("tile_rows", rows.into_pyarray_bound(py))?;
    } else {
        d.set_item("tile_rows", usize_array(py, cut.tile_rows))?;
    }
    d.set_item("tile_starts", usize_array(py, cut.tile_starts))?;
    d.set_item("unlocated", cut.unlocated)?;
    Ok(d)
}

/// Register the PBF reader on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read_osm_pbf, m)?)?;
    m.add_function(wrap_pyfunction!(read_osm_pbf_tiles, m)?)?;
    Ok(())
}
