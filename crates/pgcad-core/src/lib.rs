//! Pure-Rust geometry kernels of pgcad.
//!
//! Every entry point works on flat arrays in CSR form so that the Python side makes one
//! call for thousands of polygons, checks its arguments with [`validate`] before it
//! indexes anything, and reports a malformed argument as a [`error::CoreError`] naming
//! it: no panic, abort or endless loop for any argument values.

pub mod boxes;
pub mod buffers;
pub mod crossings;
pub mod csr;
pub mod decimal;
pub mod error;
pub mod expand;
pub mod exportmesh;
pub mod facemesh;
pub mod framefit;
pub mod frames;
pub mod groupbounds;
pub mod inplan;
pub mod instances;
pub mod jsonrows;
pub mod labeltext;
pub mod linebuffer;
pub mod objtext;
pub mod osm;
pub mod placed;
pub mod polygons;
pub mod readpoints;
pub mod recess;
pub mod ringclean;
pub mod ringcover;
pub mod ringfan;
pub mod ringorient;
pub mod roofs;
pub mod scopes;
pub mod skeleton;
pub mod spatial;
pub mod tagcolumns;
pub mod text;
pub mod textpool;
pub mod tilecontent;
pub mod unique;
pub mod uv;
pub mod validate;
pub mod vector;

pub use error::{CoreError, Result};
