//! Point and ring passes of the OSM import (`pgcad.io.osm`, `pgcad.build`) over flat
//! arrays, each one loop instead of several numpy passes.
//!
//! * [`distinct_points`]: the distinct x, y pairs of many points (bit for bit) and where
//!   each point's pair is, so a projection runs once per distinct point (the nodes that
//!   several ways share, or a closed ring's repeated first point).
//! * [`open_rings_xyz`]: closed x, y rings as a face builder's corners: one point of each
//!   dropped, a ring read backwards where flipped, and z = 0, in one pass.
//! * [`gather_pairs`]: rows of a CSR array of points (pairs of 8-byte values: float64
//!   x, y as their bits), as [`crate::csr::gather`] gathers single values.

use crate::error::{CoreError, Result};
use crate::validate;

/// A hash of the bits of a point (two multiplications, mixed by a rotation).
fn point_hash(x: u64, y: u64) -> u64 {
    let h = x.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ y.rotate_left(31).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    h ^ (h >> 29)
}

/// The distinct points of `xy` (`[2 n]`, x, y interleaved), compared bit for bit (so
/// `0.0` and `-0.0` differ, and NaNs with the same bits are one point): the position of
/// the first point of each distinct pair, in order of first appearance, and for each
/// point the rank of its pair among them (`xy[2 first[inverse[i]]..]` holds point
/// `i`'s bits).
///
/// # Errors
/// [`CoreError`] naming `xy` when its length is odd.
///
/// # Examples
/// ```
/// use pgcad_core::readpoints::distinct_points;
/// let (first, inv) = distinct_points(&[0., 1., 2., 3., 0., 1., -0., 1.]).unwrap();
/// assert_eq!(first, vec![0, 1, 3]);
/// assert_eq!(inv, vec![0, 1, 0, 2]);
/// ```
pub fn distinct_points(xy: &[f64]) -> Result<(Vec<i64>, Vec<i64>)> {
    let n = validate::tuples("xy", xy.len(), 2)?;
    let mut cap = 16usize;
    while cap < 2 * n {
        cap *= 2;
    }
    let mask = cap - 1;
    // open addressing: the slot holds 1 + the rank of the distinct point in it (0: empty)
    let mut table = vec![0u32; cap];
    let mut first: Vec<i64> = Vec::new();
    let mut inverse = Vec::with_capacity(n);
    if n > u32::MAX as usize - 1 {
        return Err(CoreError::TooLarge {
            arg: "xy",
            value: n as u64,
            limit: u64::from(u32::MAX) - 1,
        });
    }
    for i in 0..n {
        let (bx, by) = (xy[2 * i].to_bits(), xy[2 * i + 1].to_bits());
        let mut s = point_hash(bx, by) as usize & mask;
        loop {
            let t = table[s];
            if t == 0 {
                table[s] = first.len() as u32 + 1;
                inverse.push(first.len() as i64);
                first.push(i as i64);
                break;
            }
            let f = first[t as usize - 1] as usize;
            if xy[2 * f].to_bits() == bx && xy[2 * f + 1].to_bits() == by {
                inverse.push(i64::from(t) - 1);
                break;
            }
            s = (s + 1) & mask;
        }
    }
    Ok((first, inverse))
}

/// The corners of closed rings as a face builder takes them: ring `r`'s points
/// `offsets[r]..offsets[r + 1]` of `xy` (`[2 c]`, x, y interleaved, each ring closed:
/// its first point repeated last) without the closing point, or, where `flip[r]` is
/// not 0, read backwards without the first point (from the closing point down to the
/// second), as x, y, 0 triples (`[3 (c - r)]`).
///
/// # Errors
/// [`CoreError`] naming `xy` when its length is odd, `offsets` when they are not CSR
/// offsets into its points, `flip` when it has not one entry per ring, or `offsets` when
/// a ring has no point (nothing to drop).
///
/// # Examples
/// ```
/// use pgcad_core::readpoints::open_rings_xyz;
/// let xy = [0., 0., 1., 0., 0., 1., 0., 0.];
/// assert_eq!(open_rings_xyz(&xy, &[0, 4], &[0]).unwrap(),
///            vec![0., 0., 0., 1., 0., 0., 0., 1., 0.]);
/// assert_eq!(open_rings_xyz(&xy, &[0, 4], &[1]).unwrap(),
///            vec![0., 0., 0., 0., 1., 0., 1., 0., 0.]);
/// ```
pub fn open_rings_xyz(xy: &[f64], offsets: &[usize], flip: &[i64]) -> Result<Vec<f64>> {
    let c = validate::tuples("xy", xy.len(), 2)?;
    let r = validate::csr("offsets", offsets, c)?;
    validate::length("flip", flip.len(), r, "one per ring")?;
    if let Some(k) = offsets.windows(2).position(|w| w[1] == w[0]) {
        return Err(CoreError::invalid(
            "offsets",
            format!("ring {k} has no point (a closed ring repeats its first point)"),
        ));
    }
    let mut out = Vec::with_capacity(3 * (c - r));
    for k in 0..r {
        let (a, b) = (offsets[k], offsets[k + 1] - 1);
        if flip[k] != 0 {
            for i in (a + 1..=b).rev() {
                out.extend_from_slice(&[xy[2 * i], xy[2 * i + 1], 0.0]);
            }
        } else {
            for i in a..b {
                out.extend_from_slice(&[xy[2 * i], xy[2 * i + 1], 0.0]);
            }
        }
    }
    Ok(out)
}

/// Concatenate the rows `rows` (repeats allowed) of a CSR array of pairs: row `r` holds
/// pairs `offsets[r]..offsets[r + 1]` of `values` (`[2 p]`, two values per pair, e.g. a
/// point's x and y as the bits of float64s); also, per gathered pair, the position in
/// `rows` of its row.
///
/// # Errors
/// [`CoreError`] naming `values` when its length is odd, `rows` when a row is out of
/// range, or `offsets` when a gathered row's offsets are negative, reversed or beyond
/// the pairs.
///
/// # Examples
/// ```
/// use pgcad_core::readpoints::gather_pairs;
/// let (g, owner) = gather_pairs(&[0, 1, 3], &[1, 2, 3, 4, 5, 6], &[1, 0]).unwrap();
/// assert_eq!(g, vec![3, 4, 5, 6, 1, 2]);
/// assert_eq!(owner, vec![0, 0, 1]);
/// ```
pub fn gather_pairs(offsets: &[i64], values: &[i64], rows: &[i64]) -> Result<(Vec<i64>, Vec<i64>)> {
    validate::tuples("values", values.len(), 2)?;
    crate::csr::gather_wide(offsets, values, 2, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distinct_points_of_many_repeats() {
        let xy: Vec<f64> = (0..1000)
            .flat_map(|i| [(i % 7) as f64, (i % 3) as f64])
            .collect();
        let (first, inv) = distinct_points(&xy).unwrap();
        assert_eq!(first.len(), 21);
        for i in 0..1000 {
            let f = first[inv[i] as usize] as usize;
            assert_eq!((xy[2 * f], xy[2 * f + 1]), (xy[2 * i], xy[2 * i + 1]));
        }
    }

    #[test]
    fn nan_points_are_one_point() {
        let (first, inv) = distinct_points(&[f64::NAN, 1., f64::NAN, 1.]).unwrap();
        assert_eq!((first, inv), (vec![0], vec![0, 0]));
    }

    #[test]
    fn bad_arguments_are_errors() {
        assert!(distinct_points(&[1.0]).is_err());
        assert!(open_rings_xyz(&[0., 0.], &[0, 1, 1], &[0, 0]).is_err());
        assert!(open_rings_xyz(&[0., 0.], &[0, 1], &[0, 0]).is_err());
        assert!(gather_pairs(&[0, 2], &[1, 2, 3], &[0]).is_err());
        assert!(gather_pairs(&[0, 2], &[1, 2], &[0]).is_err());
        assert!(gather_pairs(&[0, 1], &[1, 2], &[1]).is_err());
    }
}
