//! Corners of planar faces in their faces' plane frames, and points of local frames in
//! world coordinates.

use crate::buffers;
use crate::error::Result;
use crate::validate;
use crate::vector::v3;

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
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when `pos` is not whole
/// points, `face_offsets` is not CSR over `verts` (from 0 to its length), `frames` does
/// not have 9 values per face, a vertex id is out of range or a used value is not finite.
pub fn plane_coords(
    pos: &[f64],
    verts: &[i64],
    face_offsets: &[usize],
    frames: &[f64],
) -> Result<(Vec<f64>, Vec<f64>)> {
    let nv = validate::tuples("pos", pos.len(), 3)?;
    let n = validate::csr("face_offsets", face_offsets, verts.len())?;
    validate::length("frames", frames.len(), 9 * n, "9 per face")?;
    validate::indices("verts", verts, nv)?;
    validate::finite_points("pos", pos, 3, verts)?;
    validate::finite("frames", frames)?;
    let mut uv = buffers::filled(2 * verts.len(), 0.0f64);
    let mut mins = vec![0.0f64; 2 * n];
    for f in 0..n {
        let (c0, c1) = (face_offsets[f], face_offsets[f + 1]);
        let fr = &frames[9 * f..9 * f + 9];
        let (o, x, y) = (v3::at(fr, 0), v3::at(fr, 1), v3::at(fr, 2));
        let (umin, vmin) = shifted_coords(pos, &verts[c0..c1], o, x, y, &mut uv[2 * c0..2 * c1]);
        mins[2 * f] = umin;
        mins[2 * f + 1] = vmin;
    }
    Ok((uv, mins))
}

/// The unit vector along the first edge of a ring's corners (`verts`, at least two:
/// else, or for a zero-length edge, zero): a face's scope x axis.
pub(crate) fn first_edge_axis(pos: &[f64], verts: &[i64]) -> [f64; 3] {
    if verts.len() < 2 {
        return [0.0; 3];
    }
    let d = v3::sub(
        v3::at(pos, verts[1] as usize),
        v3::at(pos, verts[0] as usize),
    );
    let len = v3::norm(d);
    if len > 0.0 {
        [d[0] / len, d[1] / len, d[2] / len]
    } else {
        [0.0; 3]
    }
}

/// One face's corners `verts` in the frame (`o`, `x`, `y`), written to `uv` (two per
/// corner) shifted so that the face starts at its bounding rectangle's lower-left
/// corner; returns that corner `(umin, vmin)` (0, 0 for no corners).
pub(crate) fn shifted_coords(
    pos: &[f64],
    verts: &[i64],
    o: [f64; 3],
    x: [f64; 3],
    y: [f64; 3],
    uv: &mut [f64],
) -> (f64, f64) {
    if verts.is_empty() {
        return (0.0, 0.0);
    }
    let (mut umin, mut vmin) = (f64::INFINITY, f64::INFINITY);
    for (q, &v) in uv.chunks_exact_mut(2).zip(verts) {
        let d = v3::sub(v3::at(pos, v as usize), o);
        (q[0], q[1]) = (v3::dot(d, x), v3::dot(d, y));
        umin = umin.min(q[0]);
        vmin = vmin.min(q[1]);
    }
    for q in uv.chunks_exact_mut(2) {
        q[0] -= umin;
        q[1] -= vmin;
    }
    (umin, vmin)
}

/// Points given in local frames, in world coordinates: `o + u x + v y + w z`.
///
/// * `local`: interleaved `u, v, w` of the points (finite); `group`: the frame of each
///   point;
/// * `frames`: per frame 12 finite values: the origin `o`, then the axes `x`, `y`, `z`.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when a length does not
/// match, a frame id is out of range or a value is not finite.
pub fn frame_points(local: &[f64], group: &[i64], frames: &[f64]) -> Result<Vec<f64>> {
    let n = validate::tuples("local", local.len(), 3)?;
    validate::length("group", group.len(), n, "one per point")?;
    let nf = validate::tuples("frames", frames.len(), 12)?;
    validate::indices("group", group, nf)?;
    validate::finite("local", local)?;
    validate::finite("frames", frames)?;
    let mut out = buffers::filled(3 * n, 0.0f64);
    for (i, (q, &g)) in out.chunks_exact_mut(3).zip(group).enumerate() {
        let f = &frames[12 * g as usize..12 * g as usize + 12];
        let (u, v, w) = (local[3 * i], local[3 * i + 1], local[3 * i + 2]);
        for k in 0..3 {
            q[k] = f[k] + u * f[3 + k] + v * f[6 + k] + w * f[9 + k];
        }
    }
    Ok(out)
}

/// Every point of `points` (`(c, 3)`) in every frame of `frames` (`(k, 12)`: origin,
/// then the images of the x, y and z axes): `k * c` points, copy after copy, point `j`
/// of copy `i` at `o_i + p_j.x x_i + p_j.y y_i + p_j.z z_i` (an affine map per copy:
/// the placement of `k` copies of an asset, without tiling its points `k` times).
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming `points` or `frames` when their
/// length is not a multiple of 3 / 12 or a value is not finite.
pub fn copies_in_frames(points: &[f64], frames: &[f64]) -> Result<Vec<f64>> {
    let c = validate::tuples("points", points.len(), 3)?;
    let k = validate::tuples("frames", frames.len(), 12)?;
    validate::finite("points", points)?;
    validate::finite("frames", frames)?;
    let mut out = buffers::with_capacity(3 * c * k);
    for f in frames.chunks_exact(12) {
        for p in points.chunks_exact(3) {
            for a in 0..3 {
                out.push(f[a] + p[0] * f[3 + a] + p[1] * f[6 + a] + p[2] * f[9 + a]);
            }
        }
    }
    Ok(out)
}

/// The scope frames of faces and their corners in them, in one pass over the model's
/// face, wire and vertex arrays (see [`crate::csr::face_rings`] for their layout).
///
/// Per face: the frame's x axis runs along the first edge of the outer ring, z is the
/// face's stored normal (`normals`, 3 per face of the model) and y = z x x; corners are
/// then as in [`plane_coords`], shifted to the face's bounding rectangle, whose
/// lower-left corner is the frame's origin.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when a face, wire or
/// vertex id is out of range, a gathered CSR row is malformed, `normals` or `pos` are
/// not whole points, or a used coordinate is not finite.
pub fn face_planes(
    f_woff: &[i64],
    f_w: &[i64],
    w_voff: &[i64],
    w_v: &[i64],
    pos: &[f64],
    normals: &[f64],
    faces: &[i64],
) -> Result<FacePlanes> {
    let (rc, offsets) = plane_corners(f_woff, f_w, w_voff, w_v, pos, normals, faces)?;
    let n = faces.len();
    let mut frames = buffers::filled(12 * n, 0.0f64);
    let mut uv = buffers::filled(2 * rc.verts.len(), 0.0f64);
    let mut corner_face = buffers::filled(rc.verts.len(), 0i64);
    for f in 0..n {
        let (c0, c1) = (offsets[f], offsets[f + 1]);
        let z = face_normal(normals, faces[f])?;
        let p0 = if c1 > c0 {
            v3::at(pos, rc.verts[c0] as usize)
        } else {
            [0.0; 3]
        };
        let x = first_edge_axis(pos, &rc.verts[c0..c1]);
        let y = v3::cross(z, x);
        let (umin, vmin) =
            shifted_coords(pos, &rc.verts[c0..c1], p0, x, y, &mut uv[2 * c0..2 * c1]);
        corner_face[c0..c1].fill(f as i64);
        let fr = &mut frames[12 * f..12 * f + 12];
        for a in 0..3 {
            fr[a] = p0[a] + umin * x[a] + vmin * y[a];
            fr[3 + a] = x[a];
            fr[6 + a] = y[a];
            fr[9 + a] = z[a];
        }
    }
    let starts = offsets[..n].iter().map(|&o| o as i64).collect();
    Ok(FacePlanes {
        uv,
        frames,
        starts,
        corner_face,
    })
}

/// The checked corners of `faces` for a walk in their plane frames (the rings gathered,
/// every id and used coordinate checked) and each face's corner range: face `f` has
/// the corners `offsets[f]..offsets[f + 1]`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn plane_corners(
    f_woff: &[i64],
    f_w: &[i64],
    w_voff: &[i64],
    w_v: &[i64],
    pos: &[f64],
    normals: &[f64],
    faces: &[i64],
) -> Result<(crate::csr::RingCorners, Vec<usize>)> {
    let rc = crate::csr::face_rings(f_woff, f_w, w_voff, w_v, faces)?;
    let nv = validate::tuples("pos", pos.len(), 3)?;
    let nn = validate::tuples("normals", normals.len(), 3)?;
    validate::indices("faces", faces, nn)?;
    validate::indices("w_v", &rc.verts, nv)?;
    validate::finite_points("pos", pos, 3, &rc.verts)?;
    let n = faces.len();
    let mut offsets = vec![0usize; n + 1];
    for (&len, &f) in rc.ring_len.iter().zip(&rc.ring_face) {
        offsets[f as usize + 1] += len as usize;
    }
    for f in 0..n {
        offsets[f + 1] += offsets[f];
    }
    Ok((rc, offsets))
}

/// The stored normal of `face` (a checked id), refused when not finite.
pub(crate) fn face_normal(normals: &[f64], face: i64) -> Result<[f64; 3]> {
    let z = v3::at(normals, face as usize);
    if z.iter().all(|c| c.is_finite()) {
        Ok(z)
    } else {
        Err(crate::error::CoreError::NotFinite {
            arg: "normals",
            at: 3 * face as usize,
        })
    }
}

/// The result of [`face_planes`].
#[derive(Debug, Clone, PartialEq)]
pub struct FacePlanes {
    /// Interleaved `u, v` of every corner (face after face, rings in order).
    pub uv: Vec<f64>,
    /// Per face 12 values: the scope origin, then the unit x, y and z axes.
    pub frames: Vec<f64>,
    /// The first corner of each face (`n`; the corners run face after face).
    pub starts: Vec<i64>,
    /// The position in the queried faces of every corner's face.
    pub corner_face: Vec<i64>,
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
        let arg = |r: Result<(Vec<f64>, Vec<f64>)>| r.unwrap_err().arg();
        assert_eq!(
            arg(plane_coords(&[0.0; 3], &[1], &[0, 1], &[0.0; 9])),
            "verts"
        );
        assert_eq!(
            arg(plane_coords(&[0.0; 3], &[0], &[0, 1], &[0.0; 8])),
            "frames"
        );
        assert_eq!(
            arg(plane_coords(&[0.0; 3], &[0], &[0, 2], &[0.0; 9])),
            "face_offsets"
        );
        // offsets that decrease inside the array used to index past the corners
        let e = plane_coords(&[0.0; 12], &[0, 1, 2, 3], &[0, 5, 4], &[0.0; 18]);
        assert_eq!(arg(e), "face_offsets");
        assert_eq!(
            arg(plane_coords(&[0.0; 4], &[0], &[0, 1], &[0.0; 9])),
            "pos"
        );
        let e = plane_coords(&[f64::NAN, 0.0, 0.0], &[0], &[0, 1], &[0.0; 9]);
        assert_eq!(arg(e), "pos");
        let e = plane_coords(&[0.0; 3], &[0], &[0, 1], &[f64::INFINITY; 9]);
        assert_eq!(arg(e), "frames");
        assert_eq!(plane_coords(&[], &[], &[0], &[]), Ok((vec![], vec![])));
        let e = frame_points(&[0.0; 3], &[0], &[0.0; 11]).unwrap_err();
        assert_eq!(e.arg(), "frames");
        let e = frame_points(&[0.0; 3], &[0, 0], &[0.0; 12]).unwrap_err();
        assert_eq!(e.arg(), "group");
        let e = frame_points(&[f64::NAN, 0.0, 0.0], &[0], &[0.0; 12]).unwrap_err();
        assert_eq!(e.arg(), "local");
    }

    #[test]
    fn copies_of_points_in_frames() {
        let pts = [1.0, 0.0, 0.0, 0.0, 2.0, 3.0];
        // copy 0: identity; copy 1: shifted by (10, 0, 0), x and y swapped
        let frames = [
            0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, //
            10.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ];
        let out = copies_in_frames(&pts, &frames).unwrap();
        let want = [1.0, 0.0, 0.0, 0.0, 2.0, 3.0, 10.0, 1.0, 0.0, 12.0, 0.0, 3.0];
        assert_eq!(out, want);
        assert_eq!(
            copies_in_frames(&pts[..4], &frames).unwrap_err().arg(),
            "points"
        );
        assert_eq!(
            copies_in_frames(&pts, &frames[..11]).unwrap_err().arg(),
            "frames"
        );
        assert_eq!(
            copies_in_frames(&[f64::NAN; 3], &frames).unwrap_err().arg(),
            "points"
        );
        assert!(copies_in_frames(&pts, &[]).unwrap().is_empty());
    }

    #[test]
    fn face_planes_of_a_tilted_face_and_a_holed_one() {
        // face 0: a right triangle in z = 0 from (1, 1); face 1: a wall in y = 0
        let pos = [
            1.0, 1.0, 0.0, 4.0, 1.0, 0.0, 4.0, 3.0, 0.0, //
            0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 0.0, 3.0, 0.0, 0.0, 3.0,
        ];
        let normals = [0.0, 0.0, 1.0, 0.0, -1.0, 0.0];
        let (f_woff, f_w, w_voff, w_v) = ([0, 1, 2], [0, 1], [0, 3, 7], [0, 1, 2, 3, 4, 5, 6]);
        let r = face_planes(&f_woff, &f_w, &w_voff, &w_v, &pos, &normals, &[1, 0]).unwrap();
        assert_eq!(r.starts, vec![0, 4]);
        assert_eq!(r.corner_face, vec![0, 0, 0, 0, 1, 1, 1]);
        // the wall: x along +x, y = z x x = (0, -1, 0) x (1, 0, 0) = (0, 0, 1): up
        assert_eq!(&r.uv[..8], &[0.0, 0.0, 2.0, 0.0, 2.0, 3.0, 0.0, 3.0]);
        assert_eq!(
            &r.frames[..12],
            &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0]
        );
        assert_eq!(&r.uv[8..], &[0.0, 0.0, 3.0, 0.0, 3.0, 2.0]);
        assert_eq!(&r.frames[12..15], &[1.0, 1.0, 0.0]);
        let e = face_planes(&f_woff, &f_w, &w_voff, &w_v, &pos, &normals[..3], &[1]);
        assert_eq!(e.unwrap_err().arg(), "faces");
        let mut bad = pos;
        bad[0] = f64::NAN;
        let e = face_planes(&f_woff, &f_w, &w_voff, &w_v, &bad, &normals, &[0]);
        assert_eq!(e.unwrap_err().arg(), "pos");
    }
}
