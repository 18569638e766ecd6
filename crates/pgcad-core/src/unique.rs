//! Order-preserving de-duplication of integer ids in O(n).

use crate::error::Result;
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

#[cfg(test)]
mod tests {
    use super::unique_first;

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
}
