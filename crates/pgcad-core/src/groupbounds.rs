//! Bounding boxes of groups of points (the features of a 3D Tiles tile) in one pass.

use crate::error::Result;
use crate::validate;

/// The lower and upper corners of each group's box, `3 * k` values each.
pub type Bounds = (Vec<f64>, Vec<f64>);

/// Boxes of `k` groups of points: point `verts[i]` of `pos` (`x, y, z` per point)
/// belongs to group `group[i]` (negative: to none). A group without points keeps
/// `+inf` / `-inf`.
///
/// The minimum and maximum follow numpy's `np.minimum` / `np.maximum` applied in the
/// order of the points: NaN propagates, and of two equal values (`0.0` and `-0.0`) the
/// later is kept, so the boxes are bit for bit those of `np.minimum.reduceat` over runs
/// of points followed by `np.minimum.at` over the groups.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when `pos` is not 3 per
/// point, the arrays differ in length, a point or group is out of range, or `k` is more
/// than the points can fill.
///
/// # Examples
/// ```
/// let pos = [0.0, 0.0, 0.0, 2.0, 1.0, 5.0, -1.0, 3.0, 0.5];
/// let (lo, hi) = pgcad_core::groupbounds::group_bounds(&pos, &[0, 1, 2], &[0, 0, -1], 1).unwrap();
/// assert_eq!((lo, hi), (vec![0.0, 0.0, 0.0], vec![2.0, 1.0, 5.0]));
/// ```
pub fn group_bounds(pos: &[f64], verts: &[i64], group: &[i64], k: usize) -> Result<Bounds> {
    let m = validate::tuples("pos", pos.len(), 3)?;
    validate::length("group", group.len(), verts.len(), "one per point reference")?;
    validate::at_most("k", k, verts.len())?;
    validate::indices("verts", verts, m)?;
    if let Some(at) = group.iter().position(|&g| g >= k as i64) {
        return Err(crate::error::CoreError::Index {
            arg: "group",
            at,
            value: group[at],
            bound: k,
        });
    }
    let mut lo = vec![f64::INFINITY; 3 * k];
    let mut hi = vec![f64::NEG_INFINITY; 3 * k];
    for (&v, &g) in verts.iter().zip(group) {
        if g < 0 {
            continue;
        }
        let (p, b) = (3 * v as usize, 3 * g as usize);
        for d in 0..3 {
            let x = pos[p + d];
            let (a, c) = (lo[b + d], hi[b + d]);
            // numpy: minimum(a, x) = a if a < x or a is NaN, else x (ties: x)
            if !(a < x || a.is_nan()) {
                lo[b + d] = x;
            }
            if !(c > x || c.is_nan()) {
                hi[b + d] = x;
            }
        }
    }
    Ok((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signed_zeros_and_nan_as_numpy() {
        // ties keep the later value; a NaN stays
        let pos = [0.0, 1.0, f64::NAN, -0.0, 1.0, 2.0];
        let (lo, hi) = group_bounds(&pos, &[0, 1], &[0, 0], 1).unwrap();
        assert!(lo[0] == 0.0 && lo[0].is_sign_negative() && hi[0].is_sign_negative());
        assert!(lo[2].is_nan() && hi[2].is_nan());
        assert_eq!((lo[1], hi[1]), (1.0, 1.0));
    }

    #[test]
    fn bad_arguments_are_named() {
        let pos = [0.0; 6];
        assert_eq!(
            group_bounds(&pos, &[0, 2], &[0, 0], 1).unwrap_err().arg(),
            "verts"
        );
        assert_eq!(
            group_bounds(&pos, &[0, 1], &[0, 1], 1).unwrap_err().arg(),
            "group"
        );
        assert_eq!(
            group_bounds(&pos, &[0, 1], &[0], 1).unwrap_err().arg(),
            "group"
        );
        assert_eq!(group_bounds(&pos, &[0], &[0], 5).unwrap_err().arg(), "k");
        assert_eq!(
            group_bounds(&pos[..5], &[0], &[0], 1).unwrap_err().arg(),
            "pos"
        );
    }
}
