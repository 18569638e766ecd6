//! Pure-Rust geometry kernels of pgcad.
//!
//! Every entry point works on flat arrays in CSR form so that the Python
//! side makes one call for thousands of polygons.

pub mod frames;
pub mod osm;
pub mod roofs;
pub mod skeleton;
pub mod spatial;
pub mod triangulate;
pub mod unique;
