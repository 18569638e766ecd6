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
        return Err(format!(
            "{} frame values for {n} faces (9 each)",
            frames.len()
        ));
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

/// Points given in local frames, in world coordinates: `o + u x + v y + w z`.
///
/// * `local`: interleaved `u, v, w` of the points; `group`: the frame of each point;
/// * `frames`: per frame 12 values: the origin `o`, then the axes `x`, `y`, `z`.
pub fn frame_points(local: &[f64], group: &[i64], frames: &[f64]) -> Result<Vec<f64>, String> {
    let n = local.len() / 3;
    if group.len() != n || 3 * n != local.len() {
        return Err(format!("{} coordinates, {} frames of points", local.len(), group.len()));
    }
    let nf = frames.len() / 12;
    if let Some(i) = group.iter().position(|&g| g < 0 || g as usize >= nf) {
        return Err(format!("point {i}: frame {} out of range 0..{nf}", group[i]));
    }
    let mut out = vec![0.0f64; 3 * n];
    for (i, (q, &g)) in out.chunks_exact_mut(3).zip(group).enumerate() {
        let f = &frames[12 * g as usize..12 * g as usize + 12];
        let (u, v, w) = (local[3 * i], local[3 * i + 1], local[3 * i + 2]);
        for k in 0..3 {
            q[k] = f[k] + u * f[3 + k] + v * f[6 + k] + w * f[9 + k];
        }
    }
    Ok(out)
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
    fn points_in_a_rotated_frame() {
        // origin (1, 2, 3), x = +y, y = -x, z = +z
        let frames = [1.0, 2.0, 3.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        let w = frame_points(&[1.0, 0.0, 0.0, 0.0, 2.0, 5.0], &[0, 0], &frames).unwrap();
        assert_eq!(w, vec![1.0, 3.0, 3.0, -1.0, 2.0, 8.0]);
        assert!(frame_points(&[0.0; 3], &[1], &frames).is_err());
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(plane_coords(&[0.0; 3], &[1], &[0, 1], &[0.0; 9]).is_err());
        assert!(plane_coords(&[0.0; 3], &[0], &[0, 1], &[0.0; 8]).is_err());
        assert!(plane_coords(&[0.0; 3], &[0], &[0, 2], &[0.0; 9]).is_err());
    }
}

/// Per polygon: unit normals (3 values), areas, centroids (3 values).
pub type PolygonGeometry = (Vec<f64>, Vec<f64>, Vec<f64>);

/// Unit normal, area and centroid of many planar polygons with holes.
///
/// * `pos`: interleaved `x, y, z` of the vertices.
/// * `verts`: the vertex of every ring corner, ring after ring.
/// * `ring_offsets`: CSR offsets of each ring's corners (length `r + 1`).
/// * `face_rings`: CSR offsets of each face's rings into the rings (length `n + 1`); the
///   first ring of a face is its outer ring, holes run the other way.
///
/// The normal follows the right-hand rule of the outer ring (zero for a degenerate one);
/// every ring is fanned from the first vertex of the face's outer ring, so the area (holes
/// subtracted) and the centroid are exact for planar faces. Returns `(normals, areas,
/// centroids)` with 3, 1 and 3 values per face; a face of zero area gets its first vertex
/// as centroid.
pub fn polygon_geometry(
    pos: &[f64],
    verts: &[i64],
    ring_offsets: &[usize],
    face_rings: &[usize],
) -> Result<PolygonGeometry, String> {
    let n = face_rings.len().saturating_sub(1);
    let nr = ring_offsets.len().saturating_sub(1);
    if face_rings.last().copied().unwrap_or(0) > nr {
        return Err("face ring offsets point past the rings".into());
    }
    if ring_offsets.last().copied().unwrap_or(0) > verts.len() {
        return Err("ring offsets point past the corners".into());
    }
    let nv = pos.len() / 3;
    if let Some(c) = verts[..ring_offsets.last().copied().unwrap_or(0)]
        .iter()
        .position(|&v| v < 0 || v as usize >= nv)
    {
        return Err(format!("corner {c}: vertex {} out of range", verts[c]));
    }
    if ring_offsets.windows(2).any(|w| w[1] < w[0]) || face_rings.windows(2).any(|w| w[1] < w[0]) {
        return Err("decreasing offsets".into());
    }
    let mut normals = vec![0.0f64; 3 * n];
    let mut areas = vec![0.0f64; n];
    let mut cents = vec![0.0f64; 3 * n];
    for f in 0..n {
        let (r0, r1) = (face_rings[f], face_rings[f + 1]);
        if r1 <= r0 || ring_offsets[r0 + 1] <= ring_offsets[r0] {
            continue; // no ring or an empty outer ring: zeros
        }
        let o = vertex(pos, verts, ring_offsets[r0]);
        let mut vo = [0.0f64; 3];
        fan(
            pos,
            verts,
            o,
            ring_offsets[r0],
            ring_offsets[r0 + 1],
            |cr, _, _| {
                for k in 0..3 {
                    vo[k] += cr[k];
                }
            },
        );
        let len = (vo[0] * vo[0] + vo[1] * vo[1] + vo[2] * vo[2]).sqrt();
        let nrm = if len > 0.0 {
            [vo[0] / len, vo[1] / len, vo[2] / len]
        } else {
            [0.0; 3]
        };
        let (mut area, mut cx) = (0.0f64, [0.0f64; 3]);
        for r in r0..r1 {
            fan(
                pos,
                verts,
                o,
                ring_offsets[r],
                ring_offsets[r + 1],
                |cr, a, b| {
                    let w = (cr[0] * nrm[0] + cr[1] * nrm[1] + cr[2] * nrm[2]) / 2.0;
                    area += w;
                    for k in 0..3 {
                        cx[k] += w * (a[k] + b[k]) / 3.0;
                    }
                },
            );
        }
        normals[3 * f..3 * f + 3].copy_from_slice(&nrm);
        areas[f] = area.abs();
        for k in 0..3 {
            cents[3 * f + k] = o[k] + if area != 0.0 { cx[k] / area } else { 0.0 };
        }
    }
    Ok((normals, areas, cents))
}

/// The position of corner `c` (its vertex id checked by the caller).
#[inline]
fn vertex(pos: &[f64], verts: &[i64], c: usize) -> [f64; 3] {
    let i = 3 * verts[c] as usize;
    [pos[i], pos[i + 1], pos[i + 2]]
}

/// Visit the fan triangles of ring corners `c0..c1` from `o`: `(2 x vector area, a, b)`
/// with `a`, `b` the triangle's corners relative to `o`.
#[inline]
fn fan(
    pos: &[f64],
    verts: &[i64],
    o: [f64; 3],
    c0: usize,
    c1: usize,
    mut emit: impl FnMut([f64; 3], [f64; 3], [f64; 3]),
) {
    let mut p = vertex(pos, verts, c0);
    for c in c0..c1 {
        let q = vertex(pos, verts, if c + 1 == c1 { c0 } else { c + 1 });
        let a = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
        let b = [q[0] - o[0], q[1] - o[1], q[2] - o[2]];
        emit(
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ],
            a,
            b,
        );
        p = q;
    }
}

#[cfg(test)]
mod geometry_tests {
    use super::*;

    #[test]
    fn square_with_a_hole() {
        // 4 x 4 square (CCW) with a 2 x 2 hole (CW) at (1, 1), in the plane z = 2
        let pos = [
            0.0, 0.0, 2.0, 4.0, 0.0, 2.0, 4.0, 4.0, 2.0, 0.0, 4.0, 2.0, //
            1.0, 1.0, 2.0, 1.0, 3.0, 2.0, 3.0, 3.0, 2.0, 3.0, 1.0, 2.0,
        ];
        let verts: Vec<i64> = (0..8).collect();
        let (n, a, c) = polygon_geometry(&pos, &verts, &[0, 4, 8], &[0, 2]).unwrap();
        assert_eq!(n, vec![0.0, 0.0, 1.0]);
        assert!((a[0] - 12.0).abs() < 1e-12);
        assert!(
            (c[0] - 2.0).abs() < 1e-12 && (c[1] - 2.0).abs() < 1e-12 && (c[2] - 2.0).abs() < 1e-12
        );
    }

    #[test]
    fn l_shape_centroid_and_errors() {
        let pos = [
            0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 2.0,
            0.0,
        ];
        let verts: Vec<i64> = (0..6).collect();
        let (_, a, c) = polygon_geometry(&pos, &verts, &[0, 6], &[0, 1]).unwrap();
        assert!((a[0] - 3.0).abs() < 1e-12);
        // centroid of an L of three unit squares: (5/6, 5/6)
        assert!((c[0] - 5.0 / 6.0).abs() < 1e-12 && (c[1] - 5.0 / 6.0).abs() < 1e-12);
        assert!(polygon_geometry(&pos, &[7], &[0, 1], &[0, 1]).is_err());
        assert!(polygon_geometry(&pos, &verts, &[0, 9], &[0, 1]).is_err());
    }
}
