//! Kernels on planar polygons with holes given as CSR arrays: triangulation, and
//! normals, areas and centroids.

pub mod geometry;
pub mod triangulate;
