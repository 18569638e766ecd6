//! Order-preserving de-duplication of integer ids in O(n).

use crate::error::{CoreError, Result};
use crate::validate;

/// Positions of the first occurrence of each distinct id, in order of first appearance.
///
/// `bound` is an exclusive upper bound of the ids. A mark array is used when the ids are
/// dense enough (the largest id below a few times their number); otherwise the
/// positions are sorted by id, so memory stays proportional to `ids` whatever `bound`
/// says (a `bound` of `2^40` costs nothing more than the ids need).
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming `ids` when an id is outside `0..bound`.
pub fn unique_first(ids: &[i64], bound: usize) -> Result<Vec<i64>> {
    validate::indices("ids", ids, bound)?;
    let Some(&max) = ids.iter().max() else {
        return Ok(Vec::new());
    };
    let span = max as usize + 1;
    if span <= 4 * ids.len() + 1024 {
        let mut seen = vec![false; span];
        let mut out = Vec::new();
        for (i, &id) in ids.iter().enumerate() {
            let s = &mut seen[id as usize];
            if !*s {
                *s = true;
                out.push(i as i64);
            }
        }
        return Ok(out);
    }
    // sparse ids: the first position of each id by a sort of (id, position)
    let mut order: Vec<(i64, usize)> = ids.iter().copied().zip(0..).collect();
    order.sort_unstable();
    let mut out: Vec<i64> = order
        .iter()
        .enumerate()
        .filter(|&(k, &(id, _))| k == 0 || order[k - 1].0 != id)
        .map(|(_, &(_, i))| i as i64)
        .collect();
    out.sort_unstable();
    Ok(out)
}

/// Distinct points on lines, sorted: point `i` lies on line `(wall[i], c[i])` at `t[i]`,
/// coordinates quantized to `1 / q` (rounded half to even, as numpy does).
///
/// Returns `(lines, keys, first)`: the distinct line keys `(wall << 32) + round(c q)`
/// sorted, then per distinct point (sorted by line, then by `t`) the key
/// `(line rank << 32) + round(t q)` and the first input point holding it. One sort of
/// `(line, t)` pairs instead of two sorting passes.
///
/// # Errors
/// [`CoreError`] naming `c` or `t` when a length differs from `wall`'s or a value is not
/// finite, or `q` when it is not a finite positive number.
pub fn line_points(
    wall: &[i64],
    c: &[f64],
    t: &[f64],
    q: f64,
) -> Result<(Vec<i64>, Vec<i64>, Vec<i64>)> {
    let n = wall.len();
    validate::length("c", c.len(), n, "one per point")?;
    validate::length("t", t.len(), n, "one per point")?;
    validate::finite("c", c)?;
    validate::finite("t", t)?;
    if !(q.is_finite() && q > 0.0) {
        return Err(CoreError::invalid(
            "q",
            format!("must be finite and > 0, not {q}"),
        ));
    }
    let quant = |v: f64| (v * q).round_ties_even() as i64;
    let lk = |i: usize| wall[i].wrapping_shl(32).wrapping_add(quant(c[i]));
    let max = wall.iter().copied().max().unwrap_or(0);
    let dense = wall.iter().all(|&w| w >= 0) && (max as u64) < 4 * n as u64 + 1024;
    let mut pts: Vec<(i64, i64, usize)> = Vec::with_capacity(n);
    if dense {
        // bucket the points by wall (a counting sort), then sort each wall's few points:
        // far cheaper than one sort of them all (each wall holds a few dozen)
        let mut start = vec![0usize; max as usize + 2];
        for &w in wall {
            start[w as usize + 1] += 1;
        }
        for k in 1..start.len() {
            start[k] += start[k - 1];
        }
        let mut at = start.clone();
        pts.resize(n, (0, 0, 0));
        for i in 0..n {
            let w = wall[i] as usize;
            pts[at[w]] = (lk(i), quant(t[i]), i);
            at[w] += 1;
        }
        for k in 0..start.len() - 1 {
            pts[start[k]..start[k + 1]].sort_unstable();
        }
    } else {
        pts.extend((0..n).map(|i| (lk(i), quant(t[i]), i)));
        pts.sort_unstable();
    }
    let mut lines = Vec::new();
    let mut keys = Vec::new();
    let mut first = Vec::new();
    for (k, &(lk, qt, i)) in pts.iter().enumerate() {
        let new_line = k == 0 || pts[k - 1].0 != lk;
        if new_line {
            lines.push(lk);
        }
        if new_line || pts[k - 1].1 != qt {
            let rank = (lines.len() - 1) as i64;
            keys.push(rank.wrapping_shl(32).wrapping_add(qt));
            first.push(i as i64);
        }
    }
    Ok((lines, keys, first))
}

#[cfg(test)]
mod tests {
    use super::{line_points, unique_first};

    #[test]
    fn keeps_first_seen_order() {
        assert_eq!(unique_first(&[5, 3, 5, 1, 3], 6).unwrap(), vec![0, 1, 3]);
        let e = unique_first(&[7], 6).unwrap_err();
        assert_eq!(e.arg(), "ids");
        assert!(unique_first(&[-1], 6).is_err());
        assert_eq!(unique_first(&[], 0).unwrap(), Vec::<i64>::new());
    }

    #[test]
    fn huge_bounds_and_sparse_ids_need_no_huge_memory() {
        // a bound of 2^40 used to allocate a terabyte
        assert_eq!(unique_first(&[5, 3, 5], 1 << 40).unwrap(), vec![0, 1]);
        let big = (1i64 << 40) - 1;
        let ids = [big, 7, big, 7, 2, big - 1];
        assert_eq!(unique_first(&ids, 1 << 40).unwrap(), vec![0, 1, 4, 5]);
        assert_eq!(unique_first(&[3, 3], usize::MAX).unwrap(), vec![0]);
    }

    #[test]
    fn line_points_sort_and_deduplicate_per_line() {
        // wall 1 line c=0: t 2, 1, 2 (repeat); wall 0 line c=0.5: t 3
        let (lines, keys, first) = line_points(
            &[1, 1, 0, 1],
            &[0.0, 0.0, 0.5, 0.0],
            &[2.0, 1.0, 3.0, 2.0],
            10.0,
        )
        .unwrap();
        assert_eq!(lines, vec![5, 1 << 32]);
        assert_eq!(keys, vec![30, (1 << 32) + 10, (1 << 32) + 20]);
        assert_eq!(first, vec![2, 1, 0]);
        // half to even, as numpy's round
        let (_, k, _) = line_points(&[0, 0], &[0.0, 0.0], &[0.25, 0.35], 10.0).unwrap();
        assert_eq!(k, vec![2, 4]);
        assert_eq!(line_points(&[0], &[], &[0.0], 1.0).unwrap_err().arg(), "c");
        assert_eq!(
            line_points(&[0], &[0.0], &[f64::NAN], 1.0)
                .unwrap_err()
                .arg(),
            "t"
        );
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = line_points(&[0], &[0.0], &[0.0], bad).unwrap_err();
            assert_eq!(e.arg(), "q");
        }
        // sparse or negative walls take the one-sort path: the same kind of result
        let (l1, k1, f1) =
            line_points(&[1 << 40, 1 << 40, -3], &[0.0; 3], &[2.0, 1.0, 0.0], 1.0).unwrap();
        assert_eq!(l1.len(), 2);
        assert_eq!(f1, vec![2, 1, 0]);
        assert_eq!(k1, vec![0, (1 << 32) + 1, (1 << 32) + 2]);
    }
}
