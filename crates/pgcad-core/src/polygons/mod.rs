//! Kernels on planar polygons with holes given as CSR arrays: triangulation, and
//! normals, areas and centroids.

pub mod flat_ring;
pub mod geometry;
pub mod monotone;
pub mod triangulate;
