//! Placed copies written in place: the points of every copy of an asset, as
//! [`crate::frames::copies_in_frames`] computes them, into a buffer the caller owns (the
//! model's vertex column), so that no temporary of every copy's points is made and
//! copied again.

use crate::error::Result;
use crate::validate;

/// Every point of `points` (`(c, 3)`) in every frame of `frames` (`(k, 12)`: origin,
/// then the images of the x, y and z axes), copy after copy, into `out` (`3 c k`
/// values): bitwise what `copies_in_frames` returns.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming `points`, `frames` or `out` when their
/// lengths do not fit (3 per point, 12 per frame, `3 c k`) or a value is not finite.
pub fn copies_in_frames_into(points: &[f64], frames: &[f64], out: &mut [f64]) -> Result<()> {
    let c = validate::tuples("points", points.len(), 3)?;
    let k = validate::tuples("frames", frames.len(), 12)?;
    validate::length("out", out.len(), 3 * c * k, "3 per point of every copy")?;
    validate::finite("points", points)?;
    validate::finite("frames", frames)?;
    if c == 0 {
        return Ok(());
    }
    for (f, copy) in frames.chunks_exact(12).zip(out.chunks_exact_mut(3 * c)) {
        for (p, q) in points.chunks_exact(3).zip(copy.chunks_exact_mut(3)) {
            for a in 0..3 {
                q[a] = f[a] + p[0] * f[3 + a] + p[1] * f[6 + a] + p[2] * f[9 + a];
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::copies_in_frames;

    #[test]
    fn bitwise_the_copies() {
        let pts = [0.1, 0.2, 0.3, -1.7, 2.9, 0.0, 3.3, -0.4, 1.1];
        let frames = [
            1.5, -2.0, 0.25, 0.6, 0.8, 0.0, -0.8, 0.6, 0.0, 0.0, 0.0, 1.3, // copy 0
            -7.1, 3.3, 9.9, 0.0, -1.0, 0.1, 1.0, 0.0, 0.0, 0.3, 0.1, -2.0, // copy 1
        ];
        let want = copies_in_frames(&pts, &frames).unwrap();
        let mut out = vec![0.0; want.len()];
        copies_in_frames_into(&pts, &frames, &mut out).unwrap();
        assert!(out
            .iter()
            .zip(&want)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn bad_lengths_are_named() {
        let mut out = vec![0.0; 5];
        let r = copies_in_frames_into(&[0.0; 3], &[0.0; 12], &mut out);
        assert_eq!(r.unwrap_err().arg(), "out");
        let r = copies_in_frames_into(&[0.0; 4], &[0.0; 12], &mut out);
        assert_eq!(r.unwrap_err().arg(), "points");
        let r = copies_in_frames_into(&[f64::NAN; 3], &[0.0; 12], &mut out[..3]);
        assert_eq!(r.unwrap_err().arg(), "points");
    }
}
