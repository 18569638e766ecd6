//! Per-ring measures of many rings at once for the batch validation
//! (`pgcad.validation_batch`): the largest extent of each ring and its fan vector area.
//!
//! The numpy version computes both with a pass over every corner per operation
//! (`reduceat` of the maxima and minima, gathers of the fan's corners, three
//! `bincount` sums). Here each ring is one loop over its corners, with the numpy
//! version's arithmetic (the same operations in the same order, sums from 0 in corner
//! order, no fused multiply-adds), so the results are identical to the bit.

use crate::error::Result;
use crate::validate;

/// Check `points` (`[3 c]`, finite) and `lengths` (non-negative, summing to `c`).
fn check(points: &[f64], lengths: &[i64]) -> Result<()> {
    let c = validate::tuples("points", points.len(), 3)?;
    validate::finite("points", points)?;
    validate::ring_lengths("lengths", lengths, c)?;
    Ok(())
}

/// The largest of the x, y and z extents (maximum minus minimum) of each ring
/// (`points` `[3 c]`, x, y, z interleaved, ring after ring; `lengths[r]` corners in
/// ring `r`); 0 for a ring without corners.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when `points` is not a multiple of 3 long or not
/// finite, or the lengths are negative or do not sum to the corners.
///
/// # Examples
/// ```
/// use pgcad_core::ringfan::ring_extents;
/// let p = [0., 0., 0., 4., 1., 0., 1., 2., 0.];
/// assert_eq!(ring_extents(&p, &[3, 0]).unwrap(), vec![4.0, 0.0]);
/// ```
pub fn ring_extents(points: &[f64], lengths: &[i64]) -> Result<Vec<f64>> {
    check(points, lengths)?;
    let mut out = vec![0.0; lengths.len()];
    let mut start = 0usize;
    for (r, &len) in lengths.iter().enumerate() {
        let len = len as usize;
        if len > 0 {
            let mut lo = [
                points[3 * start],
                points[3 * start + 1],
                points[3 * start + 2],
            ];
            let mut hi = lo;
            for i in start + 1..start + len {
                for k in 0..3 {
                    let v = points[3 * i + k];
                    lo[k] = lo[k].min(v);
                    hi[k] = hi[k].max(v);
                }
            }
            let (ex, ey, ez) = (hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
            out[r] = ex.max(ey).max(ez);
        }
        start += len;
    }
    Ok(out)
}

/// Twice the vector area of each ring (`[3 r]`, x, y, z interleaved; rings as in
/// [`ring_extents`]): the sum over its corners `i` of `a × b`, `a` and `b` corner `i`
/// and the next one (the first after the last) relative to the ring's first corner;
/// 0 for a ring without corners.
///
/// # Errors
/// As [`ring_extents`].
///
/// # Examples
/// ```
/// use pgcad_core::ringfan::ring_fan_areas;
/// let p = [0., 0., 0., 2., 0., 0., 2., 1., 0., 0., 1., 0.];
/// assert_eq!(ring_fan_areas(&p, &[4]).unwrap(), vec![0.0, 0.0, 4.0]);
/// ```
pub fn ring_fan_areas(points: &[f64], lengths: &[i64]) -> Result<Vec<f64>> {
    check(points, lengths)?;
    let mut out = vec![0.0; 3 * lengths.len()];
    let mut start = 0usize;
    for (r, &len) in lengths.iter().enumerate() {
        let len = len as usize;
        if len > 0 {
            let o = [
                points[3 * start],
                points[3 * start + 1],
                points[3 * start + 2],
            ];
            let rel = |i: usize| {
                [
                    points[3 * i] - o[0],
                    points[3 * i + 1] - o[1],
                    points[3 * i + 2] - o[2],
                ]
            };
            let (mut sx, mut sy, mut sz) = (0.0f64, 0.0f64, 0.0f64);
            for i in start..start + len {
                let a = rel(i);
                let b = rel(if i + 1 == start + len { start } else { i + 1 });
                sx += a[1] * b[2] - a[2] * b[1];
                sy += a[2] * b[0] - a[0] * b[2];
                sz += a[0] * b[1] - a[1] * b[0];
            }
            out[3 * r] = sx;
            out[3 * r + 1] = sy;
            out[3 * r + 2] = sz;
        }
        start += len;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extents_and_areas_of_two_rings() {
        // a 2 x 1 rectangle, then a tilted triangle
        let p = [
            0., 0., 0., 2., 0., 0., 2., 1., 0., 0., 1., 0., //
            0., 0., 0., 1., 0., 1., 0., 3., 0.,
        ];
        assert_eq!(ring_extents(&p, &[4, 3]).unwrap(), vec![2.0, 3.0]);
        let va = ring_fan_areas(&p, &[4, 3]).unwrap();
        assert_eq!(va, vec![0.0, 0.0, 4.0, -3.0, 0.0, 3.0]);
    }

    #[test]
    fn bad_arguments_are_errors() {
        assert!(ring_extents(&[0.0; 4], &[1]).is_err());
        assert!(ring_fan_areas(&[0.0; 3], &[2]).is_err());
        assert!(ring_fan_areas(&[0.0; 3], &[-1, 2]).is_err());
        assert!(ring_extents(&[f64::NAN, 0.0, 0.0], &[1]).is_err());
        assert!(ring_fan_areas(&[0.0; 3], &[i64::MAX, i64::MAX, 3]).is_err());
        assert_eq!(ring_fan_areas(&[], &[0, 0]).unwrap(), vec![0.0; 6]);
    }
}
