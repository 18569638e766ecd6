//! Order-preserving de-duplication of integer ids in O(n).

/// Positions of the first occurrence of each distinct id, in order of first appearance.
///
/// `bound` is an exclusive upper bound of the ids (a mark array of that size is used).
/// Ids outside `0..bound` are an error.
pub fn unique_first(ids: &[i64], bound: usize) -> Result<Vec<i64>, String> {
    let mut seen = vec![false; bound];
    let mut out = Vec::new();
    for (i, &id) in ids.iter().enumerate() {
        let u = usize::try_from(id).ok().filter(|&u| u < bound).ok_or_else(|| {
            format!("id {id} at position {i} is outside 0..{bound}")
        })?;
        if !seen[u] {
            seen[u] = true;
            out.push(i as i64);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn keeps_first_seen_order() {
        assert_eq!(super::unique_first(&[5, 3, 5, 1, 3], 6).unwrap(), vec![0, 1, 3]);
        assert!(super::unique_first(&[7], 6).is_err());
    }
}
