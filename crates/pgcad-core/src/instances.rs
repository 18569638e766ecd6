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
        assert_eq!(copy_errors(&pts, &frames, &verts, &pos).unwrap(), vec![0.0, 0.0]);
        pos[3 * 4 + 2] += 0.5; // copy 1, corner 1, z
        assert_eq!(copy_errors(&pts, &frames, &verts, &pos).unwrap(), vec![0.0, 0.5]);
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
    fn bad_arguments_are_named() {
        let pts = [0.0; 3];
        let fr = [0.0; 12];
        assert_eq!(copy_errors(&pts, &fr, &[5], &[0.0; 3]).unwrap_err().arg(), "verts");
        assert_eq!(copy_errors(&pts, &fr, &[0, 0], &[0.0; 3]).unwrap_err().arg(), "verts");
        assert_eq!(copy_errors(&pts, &fr[..5], &[], &[0.0; 3]).unwrap_err().arg(), "frames");
        assert_eq!(copy_errors(&[f64::NAN; 3], &fr, &[0], &[0.0; 3]).unwrap_err().arg(), "points");
        assert_eq!(placed_bounds(&pts, &[f64::INFINITY; 12]).unwrap_err().arg(), "frames");
        assert_eq!(placed_bounds(&pts, &[]).unwrap_err().arg(), "frames");
        assert_eq!(placed_bounds(&[], &fr).unwrap_err().arg(), "points");
    }
}
