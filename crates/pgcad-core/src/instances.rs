//! Checks of placed copies against their prototype: how far each copy's corners lie
//! from the prototype's points placed by the copy's frame, and the bounds of the placed
//! points, in one pass without the `(k, c, 3)` temporaries of
//! [`copies_in_frames`](crate::frames::copies_in_frames).
//!
//! A frame is 12 floats: the image of the origin, then the images of the x, y and z
//! axes; point `p` placed by frame `f` is, per axis `a`,
//! `f[a] + p[0] * f[3 + a] + p[1] * f[6 + a] + p[2] * f[9 + a]` (evaluated in this
//! order, as [`copies_in_frames`](crate::frames::copies_in_frames) does, so the numbers
//! are the same).

use crate::buffers;
use crate::csr::row;
use crate::error::{CoreError, Result};
use crate::validate;

/// The point `p` placed by the frame `f`, as `copies_in_frames` computes it.
#[inline]
fn placed(f: &[f64], p: &[f64]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (a, o) in out.iter_mut().enumerate() {
        *o = f[a] + p[0] * f[3 + a] + p[1] * f[6 + a] + p[2] * f[9 + a];
    }
    out
}

/// Per copy, the largest deviation of its corners from the placed prototype.
///
/// * `points`: flat `x, y, z` of the prototype's `c` corners, finite.
/// * `frames`: 12 floats per copy (see the module docs), finite.
/// * `verts`: `k * c` vertex ids: copy `i`'s corner `j` is `verts[i * c + j]`.
/// * `pos`: flat `x, y, z` of the vertices.
///
/// Returns `k` values: `max |pos[verts[i c + j]][a] - placed(frame i, point j)[a]|` over
/// the corners `j` and axes `a` (NaN if a deviation is NaN, like numpy's `max`).
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when `points`, `frames` or
/// `pos` are not whole tuples, `verts` is not `k * c` long, a vertex id is out of range,
/// or a value of `points` or `frames` is not finite.
pub fn copy_errors(points: &[f64], frames: &[f64], verts: &[i64], pos: &[f64]) -> Result<Vec<f64>> {
    let c = validate::tuples("points", points.len(), 3)?;
    let k = validate::tuples("frames", frames.len(), 12)?;
    let nv = validate::tuples("pos", pos.len(), 3)?;
    validate::length("verts", verts.len(), k * c, "one per copy and corner")?;
    validate::indices("verts", verts, nv)?;
    validate::finite("points", points)?;
    validate::finite("frames", frames)?;
    let mut out = buffers::with_capacity(k);
    for (i, f) in frames.chunks_exact(12).enumerate() {
        let mut err = if c == 0 { f64::NAN } else { 0.0f64 };
        'corners: for (j, p) in points.chunks_exact(3).enumerate() {
            let want = placed(f, p);
            let v = verts[i * c + j] as usize;
            for a in 0..3 {
                let d = (pos[3 * v + a] - want[a]).abs();
                if d.is_nan() {
                    err = f64::NAN;
                    break 'corners;
                }
                if d > err {
                    err = d;
                }
            }
        }
        out.push(err);
    }
    Ok(out)
}

/// The bounding box of every point placed by every frame: `(lo, hi)`, 3 values each.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when `points` or `frames`
/// are empty (no box), not whole tuples or hold a value that is not finite.
pub fn placed_bounds(points: &[f64], frames: &[f64]) -> Result<([f64; 3], [f64; 3])> {
    for (arg, len, k) in [("points", points.len(), 3), ("frames", frames.len(), 12)] {
        if validate::tuples(arg, len, k)? == 0 {
            return Err(CoreError::Length {
                arg,
                len,
                expected: format!("at least {k} (one placed point)"),
            });
        }
    }
    validate::finite("points", points)?;
    validate::finite("frames", frames)?;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for f in frames.chunks_exact(12) {
        for p in points.chunks_exact(3) {
            let q = placed(f, p);
            for a in 0..3 {
                lo[a] = lo[a].min(q[a]);
                hi[a] = hi[a].max(q[a]);
            }
        }
    }
    Ok((lo, hi))
}

/// The prototype of [`copy_check`]: its rings' lengths and faces (positions among its
/// `nf` faces) and its corners' points (flat `x, y, z`, ring by ring).
pub struct Prototype<'a> {
    /// Faces per copy.
    pub nf: usize,
    /// Corners per ring.
    pub ring_len: &'a [i64],
    /// The face (0..nf) of each ring.
    pub ring_face: &'a [i64],
    /// The points of its corners, ring by ring.
    pub points: &'a [f64],
}

/// Whether copies of a prototype have its rings, and how far their corners lie from
/// its points placed by their frames, read straight from the model's face -> wire ->
/// vertex arrays (no corner list is made).
///
/// * `f_woff`, `f_w`, `w_voff`, `w_v`: the model's CSR arrays (face -> wires, wire ->
///   vertices); `pos`: flat `x, y, z` of its vertices.
/// * `faces`: `k * nf` face ids, copy after copy.
/// * `frames`: 12 floats per copy (see the module docs), finite.
///
/// Returns per copy `(same, rings_ok, err)`: whether it has the prototype's numbers of
/// rings and corners; whether its rings also have the prototype's lengths and faces;
/// and (when `same`, else NaN) the largest deviation of its corners, ring by ring, from
/// the prototype's points placed by its frame, as [`copy_errors`] computes it.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when a face, wire or
/// vertex id is out of range, a CSR row is malformed, `faces` is not `k * nf` long,
/// the prototype's arrays disagree, or `points` or `frames` hold a non-finite value.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn copy_check(
    f_woff: &[i64],
    f_w: &[i64],
    w_voff: &[i64],
    w_v: &[i64],
    pos: &[f64],
    faces: &[i64],
    proto: &Prototype<'_>,
    frames: &[f64],
) -> Result<(Vec<bool>, Vec<bool>, Vec<f64>)> {
    let c = validate::tuples("points", proto.points.len(), 3)?;
    let k = validate::tuples("frames", frames.len(), 12)?;
    let nv = validate::tuples("pos", pos.len(), 3)?;
    let nr = proto.ring_len.len();
    validate::length("ring_face", proto.ring_face.len(), nr, "one per ring")?;
    let total = proto.ring_len.iter().try_fold(0usize, |t, &l| {
        usize::try_from(l).ok().and_then(|l| t.checked_add(l))
    });
    match total {
        Some(t) if t == c => {}
        _ => {
            return Err(CoreError::Invalid {
                arg: "ring_len",
                detail: format!("the ring lengths must be >= 0 and add up to the {c} points"),
            })
        }
    }
    let want = k.checked_mul(proto.nf).ok_or(CoreError::TooLarge {
        arg: "nf",
        value: proto.nf as u64,
        limit: (faces.len() / k.max(1)) as u64,
    })?;
    validate::length("faces", faces.len(), want, "nf per copy")?;
    validate::finite("points", proto.points)?;
    validate::finite("frames", frames)?;
    let (mut same, mut rings_ok, mut err) = (
        buffers::with_capacity(k),
        buffers::with_capacity(k),
        buffers::with_capacity(k),
    );
    let mut spans: Vec<(usize, usize, i64)> = Vec::with_capacity(nr);
    for (i, f) in frames.chunks_exact(12).enumerate() {
        // the copy's rings: (first corner, end, face position)
        spans.clear();
        let mut corners = 0usize;
        for j in 0..proto.nf {
            let at = i * proto.nf + j;
            let (a, b) = row(("faces", "f_woff"), f_woff, f_w.len(), faces[at], at)?;
            for (t, &w) in f_w[a..b].iter().enumerate() {
                let (s, e) = row(("f_w", "w_voff"), w_voff, w_v.len(), w, a + t)?;
                validate::indices("w_v", &w_v[s..e], nv)?;
                spans.push((s, e, j as i64));
                corners += e - s;
            }
        }
        let is_same = spans.len() == nr && corners == c;
        same.push(is_same);
        if !is_same {
            rings_ok.push(false);
            err.push(f64::NAN);
            continue;
        }
        rings_ok.push(
            spans.iter().enumerate().all(|(r, &(s, e, j))| {
                (e - s) as i64 == proto.ring_len[r] && j == proto.ring_face[r]
            }),
        );
        let mut e_max = if c == 0 { f64::NAN } else { 0.0f64 };
        let mut pt = proto.points.chunks_exact(3);
        'rings: for &(s, e, _) in &spans {
            for &v in &w_v[s..e] {
                let want = placed(f, pt.next().unwrap_or(&[0.0; 3]));
                for (a, &w) in want.iter().enumerate() {
                    let d = (pos[3 * v as usize + a] - w).abs();
                    if d.is_nan() {
                        e_max = f64::NAN;
                        break 'rings;
                    }
                    if d > e_max {
                        e_max = d;
                    }
                }
            }
        }
        err.push(e_max);
    }
    Ok((same, rings_ok, err))
}

/// numpy's `maximum`: NaN if either is NaN, else the larger (`a` when equal).
#[inline]
fn np_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if a >= b {
        a
    } else {
        b
    }
}

/// `a . b` of 3-vectors, summed as numpy's `einsum("ki,ki->k")` sums them (its
/// unrolled inner loop: `(a0 b0 + a2 b2) + a1 b1`, measured with numpy 2.4 on x86-64),
/// so that [`trs`] gives the numbers of `pgcad.instancing`'s former numpy code.
#[inline]
fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] * b[0] + a[2] * b[2]) + a[1] * b[1]
}

/// Translation, rotation (unit quaternion `x, y, z, w`) and per-axis scale of 4x4
/// affine matrices (`M = T R S`), and whether each is one.
///
/// * `matrices`: 16 floats per matrix, row-major (any values: a non-finite matrix is
///   not a TRS).
/// * `tol`: the largest deviation of the normalised columns from an orthonormal,
///   right-handed basis.
///
/// Returns `(t, q, s, ok)`: 3, 4, 3 floats and one flag per matrix. The numbers are those
/// of `pgcad.instancing.trs`'s numpy formulas (the same operations in the same order:
/// column lengths, normalised columns, Shepperd's quaternion from the largest of `w`,
/// `x`, `y`, `z`, normalised, `w >= 0`).
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming `matrices` when it is not whole 4x4
/// matrices.
#[allow(clippy::type_complexity)]
pub fn trs(matrices: &[f64], tol: f64) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<bool>)> {
    let k = validate::tuples("matrices", matrices.len(), 16)?;
    let (mut t, mut q, mut s) = (
        buffers::with_capacity(3 * k),
        buffers::with_capacity(4 * k),
        buffers::with_capacity(3 * k),
    );
    let mut ok = buffers::with_capacity(k);
    for m in matrices.chunks_exact(16) {
        let col = |j: usize| [m[j], m[4 + j], m[8 + j]];
        let c = [col(0), col(1), col(2)];
        let sc = [
            dot3(c[0], c[0]).sqrt(),
            dot3(c[1], c[1]).sqrt(),
            dot3(c[2], c[2]).sqrt(),
        ];
        let mut u = [[0.0; 3]; 3];
        for j in 0..3 {
            let d = np_max(sc[j], 1e-300);
            for i in 0..3 {
                u[j][i] = c[j][i] / d;
            }
        }
        let off = np_max(
            np_max(dot3(u[0], u[1]).abs(), dot3(u[0], u[2]).abs()),
            dot3(u[1], u[2]).abs(),
        );
        let (a, b) = (u[1], u[2]);
        let cr = [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ];
        let det = dot3(u[0], cr);
        let ortho = off <= tol && (det - 1.0).abs() <= 3.0 * tol;
        let last = m[12].abs() + m[13].abs() + m[14].abs() + (m[15] - 1.0).abs() <= 1e-12;
        ok.push(ortho && sc.iter().all(|&x| x > 1e-12) && last && m.iter().all(|x| x.is_finite()));
        let (r00, r11, r22) = (u[0][0], u[1][1], u[2][2]);
        let (r01, r02, r10) = (u[1][0], u[2][0], u[0][1]);
        let (r12, r20, r21) = (u[2][1], u[0][2], u[1][2]);
        let tr = r00 + r11 + r22;
        let cand = [tr, r00, r11, r22];
        let mut big = 0; // numpy's argmax: the first largest, the first NaN
        for (i, &v) in cand.iter().enumerate().skip(1) {
            if !cand[big].is_nan() && (v.is_nan() || v > cand[big]) {
                big = i;
            }
        }
        let half_sqrt = |v: f64| np_max(v, 0.0).sqrt() / 2.0;
        let mut qq = match big {
            0 => {
                let w = half_sqrt(1.0 + tr);
                [
                    (r21 - r12) / (4.0 * w),
                    (r02 - r20) / (4.0 * w),
                    (r10 - r01) / (4.0 * w),
                    w,
                ]
            }
            1 => {
                let x = half_sqrt(1.0 + r00 - r11 - r22);
                [
                    x,
                    (r10 + r01) / (4.0 * x),
                    (r02 + r20) / (4.0 * x),
                    (r21 - r12) / (4.0 * x),
                ]
            }
            2 => {
                let y = half_sqrt(1.0 - r00 + r11 - r22);
                [
                    (r10 + r01) / (4.0 * y),
                    y,
                    (r21 + r12) / (4.0 * y),
                    (r02 - r20) / (4.0 * y),
                ]
            }
            _ => {
                let z = half_sqrt(1.0 - r00 - r11 + r22);
                [
                    (r02 + r20) / (4.0 * z),
                    (r21 + r12) / (4.0 * z),
                    z,
                    (r10 - r01) / (4.0 * z),
                ]
            }
        };
        let sq = [qq[0] * qq[0], qq[1] * qq[1], qq[2] * qq[2], qq[3] * qq[3]];
        let n = np_max((sq[0] + sq[1] + sq[2] + sq[3]).sqrt(), 1e-300);
        for v in qq.iter_mut() {
            *v /= n;
        }
        if qq[3] < 0.0 {
            for v in qq.iter_mut() {
                *v *= -1.0;
            }
        }
        t.extend_from_slice(&[m[3], m[7], m[11]]);
        q.extend_from_slice(&qq);
        s.extend_from_slice(&sc);
    }
    Ok((t, q, s, ok))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::copies_in_frames;

    #[test]
    fn errors_match_the_placed_points() {
        let pts = [0.0, 0.0, 0.0, 1.0, 0.5, 0.25, 0.3, 0.7, 1.1];
        let frames = [
            1.0, 2.0, 3.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 2.0, // rotated, scaled
            -4.0, 0.1, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, // moved
        ];
        let mut pos = copies_in_frames(&pts, &frames).unwrap();
        let verts: Vec<i64> = (0..6).collect();
        assert_eq!(
            copy_errors(&pts, &frames, &verts, &pos).unwrap(),
            vec![0.0, 0.0]
        );
        pos[3 * 4 + 2] += 0.5; // copy 1, corner 1, z
        assert_eq!(
            copy_errors(&pts, &frames, &verts, &pos).unwrap(),
            vec![0.0, 0.5]
        );
        pos[0] = f64::NAN;
        assert!(copy_errors(&pts, &frames, &verts, &pos).unwrap()[0].is_nan());
        let (lo, hi) = placed_bounds(&pts, &frames).unwrap();
        let all = copies_in_frames(&pts, &frames).unwrap();
        for a in 0..3 {
            let col = all.iter().skip(a).step_by(3);
            assert_eq!(lo[a], col.clone().copied().fold(f64::INFINITY, f64::min));
            assert_eq!(hi[a], col.copied().fold(f64::NEG_INFINITY, f64::max));
        }
    }

    #[test]
    fn trs_of_a_rotation_and_a_shear() {
        let mut m = [0.0; 32];
        // a quarter turn about z, scales 1, 2, 3, moved by (1, 2, 3)
        m[..16].copy_from_slice(&[
            0.0, -2.0, 0.0, 1.0, 1.0, 0.0, 0.0, 2.0, 0.0, 0.0, 3.0, 3.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        m[16..].copy_from_slice(&[
            1.0, 0.5, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        let (t, q, s, ok) = trs(&m, 1e-6).unwrap();
        assert_eq!(&t[..3], &[1.0, 2.0, 3.0]);
        assert_eq!(&s[..3], &[1.0, 2.0, 3.0]);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((q[2] - h).abs() < 1e-12 && (q[3] - h).abs() < 1e-12);
        assert_eq!(ok, vec![true, false]);
    }

    #[test]
    fn checks_copies_from_the_model_arrays() {
        // two copies of a triangle face (one ring), the second edited
        let pts = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        let frames = [
            0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, // identity
            5.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, // moved by x 5
        ];
        let mut pos = pts.to_vec();
        pos.extend_from_slice(&[5.0, 0.0, 0.0, 6.0, 0.0, 0.25, 5.0, 1.0, 0.0]);
        let (f_woff, f_w, w_voff, w_v) = ([0, 1, 2], [0, 1], [0, 3, 6], [0, 1, 2, 3, 4, 5]);
        let proto = Prototype {
            nf: 1,
            ring_len: &[3],
            ring_face: &[0],
            points: &pts,
        };
        let (same, ok, err) =
            copy_check(&f_woff, &f_w, &w_voff, &w_v, &pos, &[0, 1], &proto, &frames).unwrap();
        assert_eq!((same, ok), (vec![true, true], vec![true, true]));
        assert_eq!(err, vec![0.0, 0.25]);
        let square = Prototype {
            nf: 1,
            ring_len: &[4],
            ring_face: &[0],
            points: &[0.0; 12],
        };
        let (same, _, err) = copy_check(
            &f_woff,
            &f_w,
            &w_voff,
            &w_v,
            &pos,
            &[0, 1],
            &square,
            &frames,
        )
        .unwrap();
        assert_eq!(same, vec![false, false]);
        assert!(err[0].is_nan());
        let bad = copy_check(&f_woff, &f_w, &w_voff, &w_v, &pos, &[0, 7], &proto, &frames);
        assert_eq!(bad.unwrap_err().arg(), "faces");
    }

    #[test]
    fn bad_arguments_are_named() {
        let pts = [0.0; 3];
        let fr = [0.0; 12];
        assert_eq!(
            copy_errors(&pts, &fr, &[5], &[0.0; 3]).unwrap_err().arg(),
            "verts"
        );
        assert_eq!(
            copy_errors(&pts, &fr, &[0, 0], &[0.0; 3])
                .unwrap_err()
                .arg(),
            "verts"
        );
        assert_eq!(
            copy_errors(&pts, &fr[..5], &[], &[0.0; 3])
                .unwrap_err()
                .arg(),
            "frames"
        );
        assert_eq!(
            copy_errors(&[f64::NAN; 3], &fr, &[0], &[0.0; 3])
                .unwrap_err()
                .arg(),
            "points"
        );
        assert_eq!(
            placed_bounds(&pts, &[f64::INFINITY; 12]).unwrap_err().arg(),
            "frames"
        );
        assert_eq!(placed_bounds(&pts, &[]).unwrap_err().arg(), "frames");
        assert_eq!(placed_bounds(&[], &fr).unwrap_err().arg(), "points");
        assert_eq!(trs(&[0.0; 15], 1e-6).unwrap_err().arg(), "matrices");
    }
}
