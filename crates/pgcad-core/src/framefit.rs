//! The fitted tileset frame: positions from two plan cubics, for many points in one pass.

use crate::error::{CoreError, Result};
use crate::validate;

/// Number of monomials `u^i v^j` (`i + j <= 3`) of one cubic.
pub const TERMS: usize = 10;

/// The fit of `pgcad.io.tileset_frame` at local points `local` (`x, y, z` per point):
/// `(x + F0x, y + F0y, F0z) + (z - z0) * F1` with `F0`, `F1` cubics in
/// `u = (x - center[0]) / half[0]`, `v = (y - center[1]) / half[1]`.
///
/// `coef` is row-major `(10, 6)`: row `r` is monomial `u^i v^j` for `(i, j)` in the
/// order `(0,0) (0,1) (0,2) (0,3) (1,0) (1,1) (1,2) (2,0) (2,1) (3,0)`, columns
/// `F0x F0y F0z F1x F1y F1z`. Each cubic is evaluated by Horner's rule, in `v` and then
/// in `u`, in plain `f64` arithmetic (no fused operations): the same bits everywhere.
///
/// # Errors
/// [`CoreError`] naming the argument when `local` is not 3 per point, `center` or
/// `half` is not 2 values, `coef` not 60, `half` not finite and positive, or a value of
/// `local`, `center`, `coef` or `z0` not finite.
///
/// # Examples
/// ```
/// // F0 = (1, 0, 2u), F1 = (0, 0, 1): x + 1, y, 2u + (z - 5)
/// let mut coef = [0.0; 60];
/// coef[0] = 1.0;
/// coef[4 * 6 + 2] = 2.0;
/// coef[5] = 1.0;
/// let out = pgcad_core::framefit::frame_fit(&[3.0, 4.0, 7.0], &[1.0, 0.0], &[2.0, 2.0], 5.0, &coef)
///     .unwrap();
/// assert_eq!(out, vec![4.0, 4.0, 4.0]);
/// ```
pub fn frame_fit(
    local: &[f64],
    center: &[f64],
    half: &[f64],
    z0: f64,
    coef: &[f64],
) -> Result<Vec<f64>> {
    validate::tuples("local", local.len(), 3)?;
    validate::length("center", center.len(), 2, "2 values")?;
    validate::length("half", half.len(), 2, "2 values")?;
    validate::length("coef", coef.len(), 6 * TERMS, "60 values")?;
    validate::finite("local", local)?;
    validate::finite("center", center)?;
    validate::finite("coef", coef)?;
    if !z0.is_finite() {
        return Err(CoreError::invalid("z0", format!("{z0} is not finite")));
    }
    if let Some(at) = half.iter().position(|h| !(h.is_finite() && *h > 0.0)) {
        return Err(CoreError::invalid(
            "half",
            format!("half[{at}] is not finite and positive"),
        ));
    }
    // row of (i, j) in the order above: the rows of u^i start at START[i]
    const START: [usize; 4] = [0, 4, 7, 9];
    let mut out = Vec::with_capacity(local.len());
    for p in local.chunks_exact(3) {
        let u = (p[0] - center[0]) / half[0];
        let v = (p[1] - center[1]) / half[1];
        let dz = p[2] - z0;
        let mut val = [0.0f64; 6];
        for (col, slot) in val.iter_mut().enumerate() {
            let mut acc = 0.0;
            for i in (0..4).rev() {
                let mut q = coef[(START[i] + 3 - i) * 6 + col];
                for j in (0..3 - i).rev() {
                    q = q * v + coef[(START[i] + j) * 6 + col];
                }
                acc = if i == 3 { q } else { acc * u + q };
            }
            *slot = acc;
        }
        out.push(p[0] + val[0] + dz * val[3]);
        out.push(p[1] + val[1] + dz * val[4]);
        out.push(val[2] + dz * val[5]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_monomial_in_its_row() {
        // coefficient 1 in row r of column col: the value is that monomial
        let terms = [
            (0, 0),
            (0, 1),
            (0, 2),
            (0, 3),
            (1, 0),
            (1, 1),
            (1, 2),
            (2, 0),
            (2, 1),
            (3, 0),
        ];
        let (u, v) = (0.5f64, -2.0f64);
        for (r, &(i, j)) in terms.iter().enumerate() {
            let mut coef = [0.0; 60];
            coef[r * 6 + 2] = 1.0; // F0z
            coef[r * 6 + 3] = 1.0; // F1x
            let out = frame_fit(
                &[u * 10.0 + 1.0, v * 4.0, 3.0],
                &[1.0, 0.0],
                &[10.0, 4.0],
                1.0,
                &coef,
            )
            .unwrap();
            let m = u.powi(i) * v.powi(j);
            assert_eq!(out[2], m, "term {i} {j}");
            assert_eq!(out[0], u * 10.0 + 1.0 + 2.0 * m);
            assert_eq!(out[1], v * 4.0);
        }
    }

    #[test]
    fn bad_arguments_are_named() {
        let coef = [0.0; 60];
        let e = |r: Result<Vec<f64>>| format!("{}", r.unwrap_err());
        assert!(e(frame_fit(&[0.0; 4], &[0.0; 2], &[1.0; 2], 0.0, &coef)).contains("local"));
        assert!(e(frame_fit(&[0.0; 3], &[0.0; 3], &[1.0; 2], 0.0, &coef)).contains("center"));
        assert!(e(frame_fit(&[0.0; 3], &[0.0; 2], &[1.0, 0.0], 0.0, &coef)).contains("half"));
        assert!(e(frame_fit(&[0.0; 3], &[0.0; 2], &[1.0; 2], 0.0, &coef[..59])).contains("coef"));
        assert!(frame_fit(&[], &[0.0; 2], &[1.0; 2], 0.0, &coef)
            .unwrap()
            .is_empty());
    }
}
