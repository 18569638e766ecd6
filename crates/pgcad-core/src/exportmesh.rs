//! Per-corner arrays of exported meshes in one pass each: the glTF vertex attributes of
//! a mesh's corners (Y-up float32 positions, normals and feature ids; float32 texture
//! coordinates) and the stored texture coordinates of faces' corners.

use crate::buffers;
use crate::error::{CoreError, Result};
use crate::validate;

/// The glTF vertex attributes of `c` mesh corners (see [`gltf_corners`]).
#[derive(Debug, Clone, PartialEq)]
pub struct GltfCorners {
    /// `x - cx, z - cz, cy - y` of every corner, rounded to float32.
    pub positions: Vec<f32>,
    /// The normal of every corner's face turned Y-up the same way (no centre).
    pub normals: Vec<f32>,
    /// The node of every corner's face as float32 (exact below `2^24`).
    pub feature: Vec<f32>,
}

/// glTF vertex attributes of mesh corners: `pos` (`x, y, z` per corner, Z up) moved
/// by `-center` and turned Y-up (`(x, y, z) -> (x, z, -y)`), the face normals
/// `face_normals` (`x, y, z` per face) of each corner's face `corner_face` turned the
/// same way, and the node `face_node` of each corner's face. Every value is computed
/// in float64 and rounded once to float32, as numpy's
/// `np.subtract(a, b, out=float32_array, casting="unsafe")` does.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when an array has the
/// wrong length or a corner's face is out of range.
pub fn gltf_corners(
    pos: &[f64],
    center: &[f64],
    face_normals: &[f64],
    corner_face: &[i64],
    face_node: &[i64],
) -> Result<GltfCorners> {
    let nc = validate::tuples("pos", pos.len(), 3)?;
    validate::length("center", center.len(), 3, "x, y, z")?;
    let nf = validate::tuples("face_normals", face_normals.len(), 3)?;
    validate::length("corner_face", corner_face.len(), nc, "one per corner")?;
    validate::length("face_node", face_node.len(), nf, "one per face")?;
    validate::indices("corner_face", corner_face, nf)?;
    let (cx, cy, cz) = (center[0], center[1], center[2]);
    let mut positions: Vec<f32> = buffers::with_capacity(3 * nc);
    for p in pos.chunks_exact(3) {
        positions.extend_from_slice(&[(p[0] - cx) as f32, (p[2] - cz) as f32, (cy - p[1]) as f32]);
    }
    let (normals, feature) = corner_normals(face_normals, corner_face, face_node);
    Ok(GltfCorners {
        positions,
        normals,
        feature,
    })
}

/// Each corner's normal (its face's, turned into glTF's y-up frame: `(x, z, -y)`, each
/// face's once) and feature id (its face's node), as float32. The indices are checked
/// by the callers.
pub(crate) fn corner_normals(
    face_normals: &[f64],
    corner_face: &[i64],
    face_node: &[i64],
) -> (Vec<f32>, Vec<f32>) {
    let turned: Vec<[f32; 3]> = face_normals
        .chunks_exact(3)
        .map(|n| [n[0] as f32, n[2] as f32, (0.0 - n[1]) as f32]) // (0.0 - y: +0.0 for -0.0, as numpy)
        .collect();
    let mut normals: Vec<f32> = buffers::with_capacity(3 * corner_face.len());
    let mut feature: Vec<f32> = buffers::with_capacity(corner_face.len());
    for &f in corner_face {
        normals.extend_from_slice(&turned[f as usize]);
        feature.push(face_node[f as usize] as f32);
    }
    (normals, feature)
}

/// glTF texture coordinates of `uv` (`u, v` per corner, pgcad's v up): `u, 1 - v`,
/// computed in float64 and rounded once to float32.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming `uv` when its length is odd.
pub fn gltf_uvs(uv: &[f64]) -> Result<Vec<f32>> {
    validate::tuples("uv", uv.len(), 2)?;
    let mut out: Vec<f32> = buffers::with_capacity(uv.len());
    for t in uv.chunks_exact(2) {
        out.extend_from_slice(&[t[0] as f32, (1.0 - t[1]) as f32]);
    }
    Ok(out)
}

/// Stored texture coordinates of the `n_corners` corners of `k` faces: the corners of
/// face `f` are `face_corners[f]..face_corners[f + 1]` (CSR offsets, `k + 1`) and read the rows
/// `uv_start[f]..` of `uv_data` (`u, v` per row) in order; faces with `uv_start < 0`
/// get `(0, 0)`. Returns `u, v` per corner.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when `face_corners` is
/// not CSR over `n_corners` or not `k + 1` long, `n_corners` is `2^32` or more, or a
/// face's rows run past the end of `uv_data`.
pub fn corner_uvs(
    uv_start: &[i64],
    face_corners: &[usize],
    uv_data: &[f64],
    n_corners: usize,
) -> Result<Vec<f64>> {
    let rows = validate::tuples("uv_data", uv_data.len(), 2)?;
    validate::fits_u32("n_corners", n_corners)?; // corner ids are u32 (as triangles')
    let nc = n_corners;
    let k = validate::csr("face_corners", face_corners, nc)?;
    validate::length("uv_start", uv_start.len(), k, "one per face")?;
    let mut out: Vec<f64> = buffers::filled(2 * nc, 0.0);
    for (f, &s) in uv_start.iter().enumerate() {
        if s < 0 {
            continue;
        }
        let (a, b) = (face_corners[f], face_corners[f + 1]);
        let s = s as usize;
        if s.checked_add(b - a).is_none_or(|e| e > rows) {
            return Err(CoreError::Invalid {
                arg: "uv_start",
                detail: format!(
                    "face {f}: rows {s}..{} are past the {rows} rows of uv_data",
                    s.saturating_add(b - a)
                ),
            });
        }
        out[2 * a..2 * b].copy_from_slice(&uv_data[2 * s..2 * (s + b - a)]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_turned_centred_and_rounded() {
        let pos = [1.0, 2.0, 3.0, 0.1, 0.0, -0.0];
        let nrm = [0.0, -1.0, 0.0, 0.0, 0.0, 1.0];
        let g = gltf_corners(&pos, &[1.0, 1.0, 0.0], &nrm, &[1, 0], &[7, 9]).unwrap();
        assert_eq!(
            g.positions,
            vec![0.0, 3.0, -1.0, (0.1f64 - 1.0) as f32, -0.0, 1.0]
        );
        assert_eq!(g.normals, vec![0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(
            gltf_uvs(&[0.25, 0.75, 0.0, 1.0]).unwrap(),
            vec![0.25, 0.25, 0.0, 0.0]
        );
        assert!(gltf_uvs(&[0.25]).is_err());
        assert_eq!(g.feature, vec![9.0, 7.0]);
        assert!(gltf_corners(&pos, &[0.0; 3], &nrm, &[2, 0], &[7, 9]).is_err());
        assert!(gltf_corners(&pos, &[0.0; 3], &nrm, &[0], &[7, 9]).is_err());
    }

    #[test]
    fn stored_uvs_or_zero() {
        let data = [0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 3.0];
        let uv = corner_uvs(&[1, -1, 0], &[0, 2, 3, 4], &data, 4).unwrap();
        assert_eq!(uv, vec![1.0, 1.0, 2.0, 2.0, 0.0, 0.0, 0.0, 0.0]);
        assert!(corner_uvs(&[3, -1, 0], &[0, 2, 3, 4], &data, 4).is_err());
        assert!(corner_uvs(&[0, 0], &[0, 2, 3, 4], &data, 4).is_err());
        assert!(corner_uvs(&[1, -1, 0], &[0, 2, 3, 4], &data, 5).is_err());
    }
}
