//! Corners of planar faces in their faces' plane frames.

/// Coordinates of every corner in its face's frame, shifted so that each face starts at
/// its bounding rectangle's lower-left corner.
///
/// * `pos`: interleaved `x, y, z` of the vertices.
/// * `verts`: the vertex of every corner, face after face.
/// * `face_offsets`: CSR offsets of each face's corners into `verts` (length `n + 1`).
/// * `frames`: per face 9 floats: a point of the plane, then the unit x and y axes.
///
/// Returns `(uv, mins)`: interleaved `u, v` per corner (`u = (p - p0)·x - umin`, ...) and
/// per face `umin, vmin` (the origin of the face's scope is `p0 + umin x + vmin y`).
pub fn plane_coords(
    pos: &[f64],
    verts: &[i64],
    face_offsets: &[usize],
    frames: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let n = face_offsets.len().saturating_sub(1);
    if frames.len() != 9 * n {
        return Err(format!("{} frame values for {n} faces (9 each)", frames.len()));
    }
    if face_offsets.last().copied().unwrap_or(0) > verts.len() {
        return Err("face offsets point past the corners".into());
    }
    let nv = pos.len() / 3;
    let mut uv = vec![0.0f64; 2 * verts.len()];
    let mut mins = vec![0.0f64; 2 * n];
    for f in 0..n {
        let (c0, c1) = (face_offsets[f], face_offsets[f + 1]);
        if c1 < c0 {
            return Err(format!("face {f}: decreasing offsets"));
        }
        let fr = &frames[9 * f..9 * f + 9];
        let (mut umin, mut vmin) = (f64::INFINITY, f64::INFINITY);
        for c in c0..c1 {
            let v = verts[c];
            if v < 0 || v as usize >= nv {
                return Err(format!("corner {c}: vertex {v} out of range"));
            }
            let p = &pos[3 * v as usize..3 * v as usize + 3];
            let d = [p[0] - fr[0], p[1] - fr[1], p[2] - fr[2]];
            let u = d[0] * fr[3] + d[1] * fr[4] + d[2] * fr[5];
            let w = d[0] * fr[6] + d[1] * fr[7] + d[2] * fr[8];
            uv[2 * c] = u;
            uv[2 * c + 1] = w;
            umin = umin.min(u);
            vmin = vmin.min(w);
        }
        if c1 == c0 {
            umin = 0.0;
            vmin = 0.0;
        }
        for c in c0..c1 {
            uv[2 * c] -= umin;
            uv[2 * c + 1] -= vmin;
        }
        mins[2 * f] = umin;
        mins[2 * f + 1] = vmin;
    }
    Ok((uv, mins))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_in_a_tilted_plane() {
        // a unit square in the plane z = x, frame x along (1, 0, 1)/sqrt 2, y = (0, 1, 0)
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let pos = [1.0, 1.0, 1.0, 2.0, 1.0, 2.0, 2.0, 2.0, 2.0, 1.0, 2.0, 1.0];
        let frames = [0.0, 0.0, 0.0, s, 0.0, s, 0.0, 1.0, 0.0];
        let (uv, mins) = plane_coords(&pos, &[0, 1, 2, 3], &[0, 4], &frames).unwrap();
        let want = [0.0, 0.0, 2f64.sqrt(), 0.0, 2f64.sqrt(), 1.0, 0.0, 1.0];
        for (a, b) in uv.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{uv:?}");
        }
        assert!((mins[0] - 2f64.sqrt()).abs() < 1e-12 && (mins[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(plane_coords(&[0.0; 3], &[1], &[0, 1], &[0.0; 9]).is_err());
        assert!(plane_coords(&[0.0; 3], &[0], &[0, 1], &[0.0; 8]).is_err());
        assert!(plane_coords(&[0.0; 3], &[0], &[0, 2], &[0.0; 9]).is_err());
    }
}
