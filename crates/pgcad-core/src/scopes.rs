//! Scope boxes: the extent of every shape's vertices in its own frame, in one pass.
//!
//! `pgcad.scope.scopes` gives each shape an anchor and three unit axes; the scope's box
//! is the smallest and largest coordinate of the shape's vertices along each axis. The
//! numpy version gathers a 3 x 3 matrix per vertex; this kernel reads the shape's axes
//! in place and reduces as it goes, with numpy's rounding: a coordinate is
//! `0 + ((a0 d0 + a2 d2) + a1 d1)` (the order `np.einsum("nij,nj->ni")` sums in, into
//! its zeroed output, which turns -0 into +0) and the
//! minimum and maximum keep the later of two equal values (as `np.minimum` does), so
//! the results are bitwise those of the numpy version.

use crate::error::Result;
use crate::validate;

/// `np.minimum(a, b)`: `b` unless `a` is smaller or NaN.
#[inline]
fn np_min(a: f64, b: f64) -> f64 {
    if a < b || a.is_nan() {
        a
    } else {
        b
    }
}

/// `np.maximum(a, b)`: `b` unless `a` is larger or NaN.
#[inline]
fn np_max(a: f64, b: f64) -> f64 {
    if a > b || a.is_nan() {
        a
    } else {
        b
    }
}

/// The box of every shape's vertices in its frame: `(lo, hi)`, 3 values per shape.
///
/// `axes` holds 9 values per shape (its unit x, y, z axes as rows), `anchor` 3 (the
/// frame's origin); vertex `verts[c]` (a point of `pos`, 3 values each) belongs to shape
/// `owner[c]`, and its coordinate along axis `i` is `axes_i . (p - anchor)`. Vertices
/// are reduced in the given order; a shape with no vertex keeps `lo = +inf`,
/// `hi = -inf`.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when `anchor` or `pos`
/// are not whole points, `axes` has not 9 values per shape, `verts` and `owner` differ
/// in length, an id is out of range, or a value used is not finite.
pub fn scope_bounds(
    axes: &[f64],
    anchor: &[f64],
    pos: &[f64],
    verts: &[i64],
    owner: &[i64],
) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = validate::tuples("anchor", anchor.len(), 3)?;
    validate::length("axes", axes.len(), 9 * n, "9 per shape")?;
    let np = validate::tuples("pos", pos.len(), 3)?;
    validate::length("owner", owner.len(), verts.len(), "one per vertex")?;
    validate::indices("verts", verts, np)?;
    validate::indices("owner", owner, n)?;
    validate::finite("axes", axes)?;
    validate::finite("anchor", anchor)?;
    validate::finite_points("pos", pos, 3, verts)?;
    let mut lo = vec![f64::INFINITY; 3 * n];
    let mut hi = vec![f64::NEG_INFINITY; 3 * n];
    for (&v, &o) in verts.iter().zip(owner) {
        let (v, o) = (3 * v as usize, o as usize);
        let d = [
            pos[v] - anchor[3 * o],
            pos[v + 1] - anchor[3 * o + 1],
            pos[v + 2] - anchor[3 * o + 2],
        ];
        for i in 0..3 {
            let a = &axes[9 * o + 3 * i..9 * o + 3 * i + 3];
            // einsum adds the sum to its zeroed output: -0.0 comes out +0.0
            let x = 0.0 + ((a[0] * d[0] + a[2] * d[2]) + a[1] * d[1]);
            lo[3 * o + i] = np_min(lo[3 * o + i], x);
            hi[3 * o + i] = np_max(hi[3 * o + i], x);
        }
    }
    Ok((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    const EYE: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

    #[test]
    fn boxes_in_frames() {
        // shape 0: world axes at (1, 0, 0); shape 1: x and y swapped, no vertex
        let axes = [EYE, [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]].concat();
        let anchor = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let pos = [1.0, 0.0, 0.0, 5.0, 2.0, 0.0, 3.0, -1.0, 4.0];
        let (lo, hi) = scope_bounds(&axes, &anchor, &pos, &[0, 1, 2], &[0, 0, 0]).unwrap();
        assert_eq!(&lo[..3], &[0.0, -1.0, 0.0]);
        assert_eq!(&hi[..3], &[4.0, 2.0, 4.0]);
        assert!(lo[3..].iter().all(|x| *x == f64::INFINITY));
        assert!(hi[3..].iter().all(|x| *x == f64::NEG_INFINITY));
    }

    #[test]
    fn zero_coordinates_are_positive() {
        // (-0) + (-0) + (-0) is -0; einsum's zeroed output makes it +0
        let axes = [-0.5, -0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let pos = [0.0, 0.0, -2.0];
        let (lo, hi) = scope_bounds(&axes, &[0.0; 3], &pos, &[0], &[0]).unwrap();
        assert!(lo[0] == 0.0 && lo[0].is_sign_positive() && hi[0].is_sign_positive());
    }

    #[test]
    fn equal_values_keep_the_later() {
        // -0.0 after 0.0 wins, as np.minimum(0.0, -0.0) gives -0.0
        assert!(np_min(0.0, -0.0).is_sign_negative());
        assert!(np_max(-0.0, 0.0).is_sign_positive());
        assert!(np_min(f64::NAN, 1.0).is_nan() && np_min(1.0, f64::NAN).is_nan());
    }

    #[test]
    fn bad_arguments_are_named() {
        let pos = [0.0; 3];
        let e = |r: Result<(Vec<f64>, Vec<f64>)>| r.unwrap_err().arg();
        assert_eq!(e(scope_bounds(&EYE, &[0.0; 2], &pos, &[], &[])), "anchor");
        assert_eq!(
            e(scope_bounds(&EYE[..8], &[0.0; 3], &pos, &[], &[])),
            "axes"
        );
        assert_eq!(e(scope_bounds(&EYE, &[0.0; 3], &pos, &[0], &[])), "owner");
        assert_eq!(e(scope_bounds(&EYE, &[0.0; 3], &pos, &[1], &[0])), "verts");
        assert_eq!(e(scope_bounds(&EYE, &[0.0; 3], &pos, &[0], &[1])), "owner");
        assert_eq!(
            e(scope_bounds(&EYE, &[0.0; 3], &[f64::NAN; 3], &[0], &[0])),
            "pos"
        );
    }
}
