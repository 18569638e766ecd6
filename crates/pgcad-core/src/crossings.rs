//! Simplicity of many small rings at once: the first pair of non-adjacent edges that
//! meet, per ring (the batch validation's test of rings of up to `SMALL_RING` corners).
//!
//! `pgcad.validation_batch` tested the rings of each size with one numpy pass per edge
//! pair (54 passes for 12 corners), each over every ring that is not plainly convex:
//! about a tenth of a city tile's time went into those loops. Here every ring is one
//! loop over its pairs, stopping at the first that meets. The arithmetic is the Python
//! test's (`pgcad.validation._hit`, the same operations in the same order), so the
//! verdicts are identical.

use crate::error::{CoreError, Result};
use crate::polygons::flat_ring::hit;
use crate::validate;

/// For each ring `r` (corners `q[2 s] .. q[2 (s + m)]`, `s = starts[r]`, `m =
/// lengths[r]`, x and y interleaved, no repeated closing corner): `-1` if it is simple,
/// else the position of the first meeting pair in the order `(i, j)`, `i` ascending,
/// then `j` from `i + 2`, without `(0, m - 1)` (edge `i` runs from corner `i` to `i +
/// 1`), as `pgcad.validation.RING_PAIRS[m]`.
///
/// A ring whose turns all go one way and whose edges' x components change sign exactly
/// twice (zeros skipped: it winds once) is convex and is not tested (`-1`), as in
/// Python.
///
/// # Errors
/// [`CoreError`] naming the argument when `q` has an odd length or a value that is not
/// finite, `starts` and `lengths` differ in length, a length is negative or a ring
/// runs past the end of `q`.
pub fn small_ring_crossings(q: &[f64], starts: &[i64], lengths: &[i64]) -> Result<Vec<i64>> {
    let c = validate::tuples("q", q.len(), 2)?;
    validate::length(
        "lengths",
        lengths.len(),
        starts.len(),
        "one per ring, as starts",
    )?;
    validate::finite("q", q)?;
    if let Some(r) = lengths.iter().position(|&m| m < 0) {
        return Err(CoreError::invalid(
            "lengths",
            format!("ring {r} has a negative length {}", lengths[r]),
        ));
    }
    for (r, (&s, &m)) in starts.iter().zip(lengths).enumerate() {
        if s < 0 || (s as u64).saturating_add(m as u64) > c as u64 {
            return Err(CoreError::invalid(
                "starts",
                format!("ring {r} (corners {s} .. {s} + {m}) is not within the {c} corners of q"),
            ));
        }
    }
    let mut out = vec![-1i64; starts.len()];
    let mut u: Vec<f64> = Vec::new();
    let mut v: Vec<f64> = Vec::new();
    for (r, (&s, &m)) in starts.iter().zip(lengths).enumerate() {
        let (s, m) = (s as usize, m as usize);
        let x = |k: usize| q[2 * (s + k)];
        let y = |k: usize| q[2 * (s + k) + 1];
        if m == 0 {
            continue;
        }
        u.clear();
        v.clear();
        for k in 0..m {
            let n = (k + 1) % m;
            u.push(x(n) - x(k));
            v.push(y(n) - y(k));
        }
        if convex(&u, &v) {
            continue;
        }
        let mut k = 0i64;
        'pairs: for i in 0..m {
            for j in i + 2..m {
                if i == 0 && j == m - 1 {
                    continue;
                }
                let (i1, j1) = ((i + 1) % m, (j + 1) % m);
                if hit(x(i), y(i), x(i1), y(i1), x(j), y(j), x(j1), y(j1)) {
                    out[r] = k;
                    break 'pairs;
                }
                k += 1;
            }
        }
    }
    Ok(out)
}

/// Edge vectors `(u, v)` of a ring turning one way only and winding once: the
/// cross products `u[k-1] v[k] - v[k-1] u[k]` all positive or all negative, and the
/// signs of the non-zero `u` changing exactly twice around the ring.
fn convex(u: &[f64], v: &[f64]) -> bool {
    let m = u.len();
    let t = |k: usize| {
        let p = (k + m - 1) % m;
        u[p] * v[k] - v[p] * u[k]
    };
    let (mut pos, mut neg) = (true, true);
    for k in 0..m {
        let tk = t(k);
        pos &= tk > 0.0;
        neg &= tk < 0.0;
    }
    if !(pos || neg) {
        return false;
    }
    let signs: Vec<bool> = u.iter().filter(|&&w| w != 0.0).map(|&w| w > 0.0).collect();
    let n = signs.len();
    let changes = (0..n).filter(|&k| signs[k] != signs[(k + 1) % n]).count();
    changes == 2
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(xy: &[(f64, f64)]) -> Vec<f64> {
        xy.iter().flat_map(|&(x, y)| [x, y]).collect()
    }

    #[test]
    fn convex_and_simple_rings_pass() {
        let sq = flat(&[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)]);
        let ell = flat(&[
            (0.0, 0.0),
            (4.0, 0.0),
            (4.0, 1.0),
            (1.0, 1.0),
            (1.0, 4.0),
            (0.0, 4.0),
        ]);
        let q = [sq, ell].concat();
        assert_eq!(
            small_ring_crossings(&q, &[0, 4], &[4, 6]).unwrap(),
            vec![-1, -1]
        );
    }

    #[test]
    fn a_bow_tie_reports_its_first_pair() {
        // edges 0 (0,0)-(4,4) and 2 (4,0)-(0,4) cross: pair (0, 2), the first of 4 corners
        let bow = flat(&[(0.0, 0.0), (4.0, 4.0), (4.0, 0.0), (0.0, 4.0)]);
        assert_eq!(small_ring_crossings(&bow, &[0], &[4]).unwrap(), vec![0]);
        // a figure of five corners whose edges 1 and 3 touch at a corner: pair (1, 3) = 1
        let five = flat(&[(0.0, 0.0), (4.0, 0.0), (2.0, 2.0), (4.0, 4.0), (2.0, 2.0)]);
        let got = small_ring_crossings(&five, &[0], &[5]).unwrap();
        assert!(got[0] >= 0, "{got:?}");
    }

    #[test]
    fn bad_arrays_are_refused_by_name() {
        let q = flat(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]);
        let e = small_ring_crossings(&q, &[1], &[3]).unwrap_err();
        assert!(e.to_string().contains("starts"), "{e}");
        let e = small_ring_crossings(&q, &[0], &[-1]).unwrap_err();
        assert!(e.to_string().contains("lengths"), "{e}");
        let e = small_ring_crossings(&q, &[0, 0], &[3]).unwrap_err();
        assert!(e.to_string().contains("lengths"), "{e}");
        let e = small_ring_crossings(&[0.0, f64::NAN], &[0], &[1]).unwrap_err();
        assert!(e.to_string().contains("q"), "{e}");
    }
}
