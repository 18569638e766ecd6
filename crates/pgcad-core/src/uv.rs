//! Planar texture coordinates of faces in one pass: the corners in each face's scope
//! frame (as [`crate::frames::face_planes`] computes them) divided by a tile size,
//! without the frames and corner arrays that function also returns.

use crate::buffers;
use crate::error::Result;
use crate::frames;
use crate::vector::v3;

/// Interleaved `u, v` of every corner of `faces` (face after face, rings in order):
/// the corner's coordinates in its face's scope frame (x along the outer ring's first
/// edge, z the stored normal, y = z x x, shifted to the face's bounding rectangle),
/// divided by `tile_u` and `tile_v`: bitwise `face_planes(...).uv / (tile_u, tile_v)`.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when a face, wire or vertex id is out of range, a
/// gathered CSR row is malformed, `normals` or `pos` are not whole points, or a used
/// coordinate is not finite (as [`crate::frames::face_planes`]).
#[allow(clippy::too_many_arguments)]
pub fn planar_uvs(
    f_woff: &[i64],
    f_w: &[i64],
    w_voff: &[i64],
    w_v: &[i64],
    pos: &[f64],
    normals: &[f64],
    faces: &[i64],
    tile_u: f64,
    tile_v: f64,
) -> Result<Vec<f64>> {
    let (rc, ends) = frames::plane_corners(f_woff, f_w, w_voff, w_v, pos, normals, faces)?;
    let mut uv = buffers::filled(2 * rc.verts.len(), 0.0f64);
    for f in 0..faces.len() {
        let (c0, c1) = (ends[f], ends[f + 1]);
        let z = frames::face_normal(normals, faces[f])?;
        if c1 == c0 {
            continue;
        }
        let verts = &rc.verts[c0..c1];
        let x = frames::first_edge_axis(pos, verts);
        let y = v3::cross(z, x);
        let out = &mut uv[2 * c0..2 * c1];
        frames::shifted_coords(pos, verts, v3::at(pos, verts[0] as usize), x, y, out);
        for q in out.chunks_exact_mut(2) {
            q[0] /= tile_u;
            q[1] /= tile_v;
        }
    }
    Ok(uv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::face_planes;

    /// The model arrays: `f_woff`, `f_w`, `w_voff`, `w_v`, `pos`, `normals`.
    type Arrays = (Vec<i64>, Vec<i64>, Vec<i64>, Vec<i64>, Vec<f64>, Vec<f64>);

    /// Two faces: a tilted quad, and a triangle with a hole ring.
    fn model() -> Arrays {
        let pos = vec![
            0.3, 0.1, 0.0, 2.9, 0.7, 1.1, 3.1, 0.9, 4.2, 0.5, 0.3, 3.3, // quad
            0.0, 0.0, 5.0, 7.0, 0.0, 5.0, 0.0, 6.0, 5.0, // triangle
            1.0, 1.0, 5.0, 1.0, 2.0, 5.0, 2.0, 1.0, 5.0, // hole
        ];
        let d = [2.6f64, 0.6, 1.1];
        let e = [0.2f64, 0.2, 3.3];
        let c = v3::cross(d, e);
        let l = v3::norm(c);
        let normals = vec![c[0] / l, c[1] / l, c[2] / l, 0.0, 0.0, 1.0];
        let w_v = vec![0, 1, 2, 3, 4, 5, 6, 7, 8, 9];
        let w_voff = vec![0, 4, 7, 10];
        let f_w = vec![0, 1, 2];
        let f_woff = vec![0, 1, 3];
        (f_woff, f_w, w_voff, w_v, pos, normals)
    }

    #[test]
    fn bitwise_the_plane_coordinates_divided() {
        let (f_woff, f_w, w_voff, w_v, pos, normals) = model();
        let faces = [1, 0, 1];
        let planes = face_planes(&f_woff, &f_w, &w_voff, &w_v, &pos, &normals, &faces).unwrap();
        let uv = planar_uvs(
            &f_woff, &f_w, &w_voff, &w_v, &pos, &normals, &faces, 4.0, 3.0,
        );
        let uv = uv.unwrap();
        assert_eq!(uv.len(), planes.uv.len());
        for (i, (a, b)) in uv.iter().zip(&planes.uv).enumerate() {
            let want = b / if i % 2 == 0 { 4.0 } else { 3.0 };
            assert_eq!(a.to_bits(), want.to_bits(), "value {i}");
        }
    }

    #[test]
    fn bad_ids_are_named() {
        let (f_woff, f_w, w_voff, w_v, pos, normals) = model();
        let r = planar_uvs(&f_woff, &f_w, &w_voff, &w_v, &pos, &normals, &[2], 1.0, 1.0);
        assert_eq!(r.unwrap_err().arg(), "faces");
        let r = planar_uvs(
            &f_woff,
            &f_w,
            &w_voff,
            &w_v,
            &pos[..29],
            &normals,
            &[0],
            1.0,
            1.0,
        );
        assert_eq!(r.unwrap_err().arg(), "pos");
    }
}
