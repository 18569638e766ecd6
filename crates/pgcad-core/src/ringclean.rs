//! Repair of many rings at once: duplicate corners and spikes removed, ring by ring, to
//! a fixed point (the batch validation's repair, `pgcad.validation_batch`).
//!
//! The numpy version removes, in each pass over every ring, all corners within a ring's
//! tolerance of the next one, then all spikes of what is left, and repeats while any
//! ring changes. A ring that did not change in a pass does not change in the next, so
//! each ring is taken to its own fixed point here, in one loop. The arithmetic is the
//! numpy version's (the same operations in the same order, no fused multiply-adds), so
//! the corners kept are identical.

use crate::error::Result;
use crate::validate;

/// The corners kept of each ring (`points` `[3 c]`, x, y, z interleaved, ring after
/// ring; `lengths[r]` corners in ring `r`) after removing, repeatedly: every corner
/// whose squared distance to the next corner of its ring is not above `tol2[r]`
/// (duplicates), then every corner where the ring turns back on itself (spikes: the
/// squared cross product of the edges into and out of it at most `spike2` times the
/// product of their squared lengths, and their dot product negative).
///
/// Returns the kept corners' indices (ascending) and the new length of every ring.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when `points` is not a multiple of 3 long or not
/// finite, the lengths are negative or do not sum to the corners, or `tol2` is not one
/// per ring (an infinite or NaN tolerance, as in numpy, removes every corner).
pub fn clean_rings(
    points: &[f64],
    lengths: &[i64],
    tol2: &[f64],
    spike2: f64,
) -> Result<(Vec<i64>, Vec<i64>)> {
    let c = validate::tuples("points", points.len(), 3)?;
    validate::finite("points", points)?;
    validate::length("tol2", tol2.len(), lengths.len(), "one per ring")?;
    validate::ring_lengths("lengths", lengths, c)?;
    let at = |i: usize, k: usize| points[3 * i + k];
    let mut keep: Vec<i64> = Vec::with_capacity(c);
    let mut out_len = vec![0i64; lengths.len()];
    let mut cur: Vec<usize> = Vec::new();
    let mut next: Vec<usize> = Vec::new();
    let mut d: Vec<[f64; 3]> = Vec::new();
    let mut start = 0usize;
    for (r, &len) in lengths.iter().enumerate() {
        let len = len as usize;
        cur.clear();
        cur.extend(start..start + len);
        start += len;
        let t2 = tol2[r];
        // the edge out of every corner (to the next corner of the ring)
        let edges = |cur: &[usize], d: &mut Vec<[f64; 3]>| {
            d.clear();
            let m = cur.len();
            for i in 0..m {
                let (a, b) = (cur[i], cur[(i + 1) % m]);
                d.push([
                    at(b, 0) - at(a, 0),
                    at(b, 1) - at(a, 1),
                    at(b, 2) - at(a, 2),
                ]);
            }
        };
        loop {
            if cur.is_empty() {
                break;
            }
            edges(&cur, &mut d);
            next.clear();
            for (i, e) in d.iter().enumerate() {
                if e[0] * e[0] + e[1] * e[1] + e[2] * e[2] > t2 {
                    next.push(cur[i]);
                }
            }
            let mut changed = next.len() != cur.len();
            if changed {
                std::mem::swap(&mut cur, &mut next);
                edges(&cur, &mut d);
            }
            let m = cur.len();
            next.clear();
            for i in 0..m {
                let u = d[(i + m - 1) % m]; // the edge into corner i
                let v = d[i];
                let cx = u[1] * v[2] - u[2] * v[1];
                let cy = u[2] * v[0] - u[0] * v[2];
                let cz = u[0] * v[1] - u[1] * v[0];
                let uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
                let vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
                let spike = cx * cx + cy * cy + cz * cz <= spike2 * uu * vv
                    && u[0] * v[0] + u[1] * v[1] + u[2] * v[2] < 0.0;
                if !spike {
                    next.push(cur[i]);
                }
            }
            if next.len() != m {
                changed = true;
                std::mem::swap(&mut cur, &mut next);
            }
            if !changed {
                break;
            }
        }
        out_len[r] = cur.len() as i64;
        keep.extend(cur.iter().map(|&i| i as i64));
    }
    Ok((keep, out_len))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicates_and_spikes_go() {
        // a square with a repeated corner, then a triangle with a spike
        let p = [
            0., 0., 0., 1., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0., //
            0., 0., 0., 2., 0., 0., 2., 2., 0., 2., 5., 0., 2., 2.5, 0.,
        ];
        let (keep, len) = clean_rings(&p, &[5, 5], &[1e-12, 1e-12], 1e-16).unwrap();
        assert_eq!(len, vec![4, 4]);
        assert_eq!(keep, vec![0, 2, 3, 4, 5, 6, 7, 9]);
    }

    #[test]
    fn a_ring_collapses_to_nothing() {
        let p = [1., 1., 1., 1., 1., 1.];
        let (keep, len) = clean_rings(&p, &[2], &[0.0], 1e-16).unwrap();
        assert!(keep.is_empty());
        assert_eq!(len, vec![0]);
    }

    #[test]
    fn bad_arguments_are_named() {
        assert!(clean_rings(&[0.0; 4], &[1], &[0.0], 0.0).is_err());
        assert!(clean_rings(&[0.0; 3], &[2], &[0.0], 0.0).is_err());
        assert!(clean_rings(&[0.0; 3], &[1], &[], 0.0).is_err());
        assert!(clean_rings(&[f64::NAN, 0.0, 0.0], &[1], &[0.0], 0.0).is_err());
        assert!(clean_rings(&[0.0; 3], &[i64::MAX, i64::MAX, 3], &[0.0; 3], 0.0).is_err());
    }
}
