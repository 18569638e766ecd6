//! Triangle meshes of model faces in one call: the faces' ring corners gathered from the
//! model's CSR arrays, their positions and normals, and the triangles of
//! [`triangulate_batch_3d`] with the face of every corner and triangle.

use crate::buffers;
use crate::csr::face_rings;
use crate::error::Result;
use crate::polygons::triangulate::triangulate_batch_3d;
use crate::validate;

/// The corners and triangles of a list of faces (see [`face_mesh`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FaceMesh {
    /// Model vertex of every corner, face after face, ring after ring.
    pub corner_vertex: Vec<i64>,
    /// Position in `faces` of the face of every corner.
    pub corner_face: Vec<i64>,
    /// `x, y, z` of every corner (the model's positions of its vertex).
    pub coords: Vec<f64>,
    /// `x, y, z` of the normal of every face of `faces`.
    pub normals: Vec<f64>,
    /// Corner indices, three per triangle, counter-clockwise seen from the normal.
    pub triangles: Vec<u32>,
    /// Position in `faces` of the face of every triangle.
    pub triangle_face: Vec<i64>,
}

/// Triangulate model faces: the rings of `faces` (rows of `f_woff`/`f_w`, wires
/// `w_voff`/`w_v`), their corners' positions from `pos` (`x, y, z` per model vertex)
/// and normals from `f_normal` (`x, y, z` per model face), ear-clipped by
/// [`triangulate_batch_3d`] (the same triangles as calling it on the gathered arrays).
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when a face, wire or
/// vertex id is out of range, a CSR row is malformed, `pos` or `f_normal` is not 3 per
/// row, a used position is not finite (`pos`), or there are more than `2^32` corners.
#[allow(clippy::too_many_arguments)]
pub fn face_mesh(
    f_woff: &[i64],
    f_w: &[i64],
    w_voff: &[i64],
    w_v: &[i64],
    pos: &[f64],
    f_normal: &[f64],
    faces: &[i64],
) -> Result<FaceMesh> {
    let nv = validate::tuples("pos", pos.len(), 3)?;
    let n_model_faces = validate::tuples("f_normal", f_normal.len(), 3)?;
    validate::indices("faces", faces, n_model_faces)?;
    let rc = face_rings(f_woff, f_w, w_voff, w_v, faces)?;
    validate::indices("w_v", &rc.verts, nv)?;
    validate::finite_points("pos", pos, 3, &rc.verts)?;
    let nc = rc.verts.len();
    let mut coords: Vec<f64> = buffers::with_capacity(3 * nc);
    for &v in &rc.verts {
        let at = 3 * v as usize;
        coords.extend_from_slice(&pos[at..at + 3]);
    }
    let mut normals: Vec<f64> = buffers::with_capacity(3 * faces.len());
    for &f in faces {
        let at = 3 * f as usize;
        normals.extend_from_slice(&f_normal[at..at + 3]);
    }
    // ring and polygon offsets; every corner's face
    let mut ring_off: Vec<usize> = Vec::with_capacity(rc.ring_len.len() + 1);
    let mut poly_off: Vec<usize> = vec![0; faces.len() + 1];
    let mut corner_face: Vec<i64> = buffers::with_capacity(nc);
    ring_off.push(0);
    let mut total = 0usize;
    for (&len, &face) in rc.ring_len.iter().zip(&rc.ring_face) {
        total += len as usize;
        ring_off.push(total);
        poly_off[face as usize + 1] += 1;
        corner_face.extend(std::iter::repeat_n(face, len as usize));
    }
    for p in 0..faces.len() {
        poly_off[p + 1] += poly_off[p];
    }
    let (triangles, tri_off) = triangulate_batch_3d(&coords, &normals, &ring_off, &poly_off)?;
    let mut triangle_face: Vec<i64> = buffers::with_capacity(triangles.len() / 3);
    for p in 0..faces.len() {
        triangle_face.extend(std::iter::repeat_n(p as i64, tri_off[p + 1] - tri_off[p]));
    }
    Ok(FaceMesh {
        corner_vertex: rc.verts,
        corner_face,
        coords,
        normals,
        triangles,
        triangle_face,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `f_woff, f_w, w_voff, w_v, pos, f_normal` of a model.
    type Model = (Vec<i64>, Vec<i64>, Vec<i64>, Vec<i64>, Vec<f64>, Vec<f64>);

    /// A model of two faces: a unit square (face 0) and a square with a square hole
    /// (face 1, wires 1 and 2).
    fn model() -> Model {
        let pos = vec![
            0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, // square
            0.0, 0.0, 1.0, 4.0, 0.0, 1.0, 4.0, 4.0, 1.0, 0.0, 4.0, 1.0, // outer
            1.0, 1.0, 1.0, 1.0, 2.0, 1.0, 2.0, 2.0, 1.0, 2.0, 1.0, 1.0, // hole
        ];
        let f_woff = vec![0, 1, 3];
        let f_w = vec![0, 1, 2];
        let w_voff = vec![0, 4, 8, 12];
        let w_v: Vec<i64> = (0..12).collect();
        let f_normal = vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
        (f_woff, f_w, w_voff, w_v, pos, f_normal)
    }

    #[test]
    fn same_triangles_as_the_batch_call() {
        let (f_woff, f_w, w_voff, w_v, pos, f_normal) = model();
        let m = face_mesh(&f_woff, &f_w, &w_voff, &w_v, &pos, &f_normal, &[1, 0]).unwrap();
        assert_eq!(m.corner_vertex, vec![4, 5, 6, 7, 8, 9, 10, 11, 0, 1, 2, 3]);
        assert_eq!(m.corner_face, vec![0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1]);
        assert_eq!(&m.coords[..3], &[0.0, 0.0, 1.0]);
        let (t, o) =
            triangulate_batch_3d(&m.coords, &m.normals, &[0, 4, 8, 12], &[0, 2, 3]).unwrap();
        assert_eq!(m.triangles, t);
        assert_eq!(o, vec![0, 8, 10]);
        assert_eq!(m.triangle_face, [vec![0; 8], vec![1; 2]].concat());
    }

    #[test]
    fn bad_ids_are_errors() {
        let (f_woff, f_w, w_voff, mut w_v, pos, f_normal) = model();
        assert!(face_mesh(&f_woff, &f_w, &w_voff, &w_v, &pos, &f_normal, &[2]).is_err());
        w_v[3] = 99;
        assert!(face_mesh(&f_woff, &f_w, &w_voff, &w_v, &pos, &f_normal, &[0]).is_err());
        assert!(face_mesh(&f_woff, &f_w, &w_voff, &w_v, &pos[..5], &f_normal, &[1]).is_err());
    }
}
