//! Binding of the streamed OBJ body (`pgcad_core::objtext`).

use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::convert::{run, size, slice, Arr};
use pgcad_core::objtext::{ObjMesh, ObjText};

/// Bytes per chunk handed to `write`: a buffer that stays in the cache.
const CHUNK: usize = 1 << 18;

/// Write the `v`, `vn`, `vt` and `f` lines (with `g` / `usemtl` heads) of an OBJ body
/// through `write` (called with `bytes` chunks of about 256 KiB); returns the bytes
/// written. See `pgcad_core::objtext::ObjText` for the arrays.
#[pyfunction]
#[pyo3(signature = (write, pos, corner_vertex, shift, y_up, decimals, normals, uv, corner_face,
    rings, triangles, triangle_face, groups, materials, prim_node, prim_material, prim_face))]
#[allow(clippy::too_many_arguments)]
fn obj_text<'py>(
    py: Python<'py>,
    write: &Bound<'py, PyAny>,
    pos: Arr<'py, f64>,
    corner_vertex: Arr<'py, i64>,
    shift: Arr<'py, f64>,
    y_up: bool,
    decimals: &Bound<'py, PyAny>,
    normals: Arr<'py, f64>,
    uv: Option<Arr<'py, f64>>,
    corner_face: Arr<'py, i64>,
    rings: Arr<'py, i64>,
    triangles: Arr<'py, i64>,
    triangle_face: Arr<'py, i64>,
    groups: Vec<String>,
    materials: Vec<String>,
    prim_node: Arr<'py, i64>,
    prim_material: Arr<'py, i64>,
    prim_face: Arr<'py, i64>,
) -> PyResult<usize> {
    let pos = slice(&pos, "pos")?;
    let corner_vertex = slice(&corner_vertex, "corner_vertex")?;
    let shift = slice(&shift, "shift")?;
    let decimals = size(decimals, "decimals")?;
    let normals = slice(&normals, "normals")?;
    let uv = uv.as_ref().map(|a| slice(a, "uv")).transpose()?;
    let corner_face = slice(&corner_face, "corner_face")?;
    let rings = slice(&rings, "rings")?;
    let triangles = slice(&triangles, "triangles")?;
    let triangle_face = slice(&triangle_face, "triangle_face")?;
    let prim_node = slice(&prim_node, "prim_node")?;
    let prim_material = slice(&prim_material, "prim_material")?;
    let prim_face = slice(&prim_face, "prim_face")?;
    let groups: Vec<&str> = groups.iter().map(String::as_str).collect();
    let materials: Vec<&str> = materials.iter().map(String::as_str).collect();
    let mesh = ObjMesh {
        pos: &pos,
        corner_vertex: &corner_vertex,
        shift: &shift,
        y_up,
        decimals,
        normals: &normals,
        uv: uv.as_deref(),
        corner_face: &corner_face,
        rings: &rings,
        triangles: &triangles,
        triangle_face: &triangle_face,
        groups: &groups,
        materials: &materials,
        prim_node: &prim_node,
        prim_material: &prim_material,
        prim_face: &prim_face,
    };
    let mut text = run(py, "obj_text", || ObjText::new(mesh))?;
    let mut buf: Vec<u8> = vec![0; CHUNK + (CHUNK >> 2)];
    let mut total = 0;
    loop {
        let (n, done) = run(py, "obj_text", || Ok(text.fill(&mut buf, CHUNK)))?;
        if n > 0 {
            write.call1((PyBytes::new_bound(py, &buf[..n]),))?;
            total += n;
        }
        if done {
            return Ok(total);
        }
    }
}

/// Register the OBJ body writer on the `pgcad._core` module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(obj_text, m)?)?;
    Ok(())
}
