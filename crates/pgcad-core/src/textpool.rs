//! Texts kept once in a pool and written many times: the label tokens and values of a
//! tile, whose hundred thousand entries use a few thousand distinct texts.
//!
//! A pool is one byte buffer and the CSR offsets of its items; an entry names its text
//! by its item number.
//!
//! * [`gather`]: the texts of many item numbers one after the other and their offsets
//!   (the values of an `EXT_structural_metadata` STRING column, from the pool of the
//!   distinct values).
//! * [`labels_json_pooled`]: [`crate::labeltext::labels_json`] with every token, key
//!   text and suffix named by its item number.
//! * [`latest_by_key`]: each key's shapes and the number of their most recent value,
//!   from the labels' long form, in one pass.

use crate::error::{CoreError, Result};
use crate::labeltext::{labels_json, Entries};
use crate::validate;

/// The items of a pool as slices (the offsets checked against the buffer).
fn items<'a>(blob: &'a [u8], offsets: &[usize]) -> Result<Vec<&'a [u8]>> {
    validate::csr("offsets", offsets, blob.len())?;
    Ok(offsets.windows(2).map(|w| &blob[w[0]..w[1]]).collect())
}

/// The texts of items `refs` of the pool `blob` (CSR `offsets`) one after the other,
/// and their offsets (`refs.len() + 1`, first 0).
///
/// # Errors
/// [`crate::CoreError`] naming `offsets` when they are not CSR offsets into `blob`, or
/// `refs` when an item number is out of range.
///
/// # Examples
/// ```
/// let (blob, off) = pgcad_core::textpool::gather(b"abcde", &[0, 2, 2, 5], &[2, 0, 1, 0]).unwrap();
/// assert_eq!((blob.as_slice(), off), (b"cdeabab".as_slice(), vec![0, 3, 5, 5, 7]));
/// ```
pub fn gather(blob: &[u8], offsets: &[usize], refs: &[i64]) -> Result<(Vec<u8>, Vec<i64>)> {
    let n = validate::csr("offsets", offsets, blob.len())?;
    validate::indices("refs", refs, n)?;
    let total = refs
        .iter()
        .map(|&r| offsets[r as usize + 1] - offsets[r as usize])
        .sum();
    let mut out = Vec::with_capacity(total);
    let mut off = Vec::with_capacity(refs.len() + 1);
    off.push(0i64);
    for &r in refs {
        let r = r as usize;
        out.extend_from_slice(&blob[offsets[r]..offsets[r + 1]]);
        off.push(out.len() as i64);
    }
    Ok((out, off))
}

/// JSON array text of each of `n` shapes' labels (see [`labels_json`]) with its texts in
/// one pool (`blob`, CSR `offsets`): entry `i` of shape `pos[i]` and label `label[i]` is
/// `key_text:token` with the key text item `key[i]` (-1: an empty label's placeholder)
/// and the token item `refs[i]`; shape `suffix_node[j]` gets item `suffixes[j]` as its
/// last label.
///
/// Returns the texts one after the other and their offsets (`n + 1`).
///
/// # Errors
/// [`crate::CoreError`] naming the argument at fault: offsets that are not CSR offsets
/// into `blob`, an item number out of range (`refs`, `key` below -1, `suffixes`), or
/// what [`labels_json`] refuses.
///
/// # Examples
/// ```
/// use pgcad_core::textpool::labels_json_pooled;
/// // items: "K", 1, 2, {"G":7}
/// let blob = b"\"K\"12{\"G\":7}";
/// let (text, off) = labels_json_pooled(
///     2, &[0, 0], &[0, 1], &[0, 0], &[1, 2], blob, &[0, 3, 4, 5, 12], &[1], &[3],
/// )
/// .unwrap();
/// assert_eq!(std::str::from_utf8(&text).unwrap(), "[{\"K\":1},{\"K\":2}][{\"G\":7}]");
/// assert_eq!(off, vec![0, 17, 26]);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn labels_json_pooled(
    n: usize,
    pos: &[i64],
    label: &[i64],
    key: &[i64],
    refs: &[i64],
    blob: &[u8],
    offsets: &[usize],
    suffix_node: &[i64],
    suffixes: &[i64],
) -> Result<(Vec<u8>, Vec<i64>)> {
    let pool = items(blob, offsets)?;
    validate::length("refs", refs.len(), pos.len(), "one per entry")?;
    validate::length(
        "suffixes",
        suffixes.len(),
        suffix_node.len(),
        "one per suffix node",
    )?;
    validate::indices("refs", refs, pool.len())?;
    validate::indices("suffixes", suffixes, pool.len())?;
    let tok: Vec<&[u8]> = refs.iter().map(|&r| pool[r as usize]).collect();
    let suf: Vec<&[u8]> = suffixes.iter().map(|&r| pool[r as usize]).collect();
    let e = Entries {
        n,
        pos,
        label,
        key,
        tok: &tok,
    };
    // the keys are pool items too: `labels_json` checks `key` against the pool
    labels_json(&e, &pool, suffix_node, &suf)
}

/// The most recent value of every key of every shape, from the labels' long form
/// (entries ordered by shape, then label, oldest first): entry `i` is value item
/// `refs[i]` of key `key[i]` (-1: a placeholder, skipped) of shape `pos[i]`.
///
/// Returns the CSR offsets of the keys (`n_keys + 1`) over the shapes that have each
/// key (increasing) and the item of their last value.
///
/// # Errors
/// [`crate::CoreError`] naming the argument when the arrays differ in length, `pos`
/// decreases, a key is below -1 or not below `n_keys`, or `n_keys` exceeds the entries
/// by more than `2^20`.
///
/// # Examples
/// ```
/// // shape 0: K=a, then K=b, J=c; shape 2: J=d
/// let (off, pos, refs) =
///     pgcad_core::textpool::latest_by_key(&[0, 0, 0, 2], &[0, 0, 1, 1], &[10, 11, 12, 13], 2)
///         .unwrap();
/// assert_eq!((off, pos, refs), (vec![0, 1, 3], vec![0, 0, 2], vec![11, 12, 13]));
/// ```
pub fn latest_by_key(
    pos: &[i64],
    key: &[i64],
    refs: &[i64],
    n_keys: usize,
) -> Result<(Vec<i64>, Vec<i64>, Vec<i64>)> {
    let e = pos.len();
    validate::length("key", key.len(), e, "one per entry")?;
    validate::length("refs", refs.len(), e, "one per entry")?;
    // a key costs two words whether it has entries or not: far more keys than entries
    // is a wrong argument, refused before it sizes anything
    validate::at_most("n_keys", n_keys, e + (1 << 20))?;
    if let Some(i) = pos.windows(2).position(|w| w[1] < w[0]) {
        return Err(CoreError::invalid("pos", format!("decreases at {}", i + 1)));
    }
    if let Some(at) = key.iter().position(|&k| k < -1 || k >= n_keys as i64) {
        return Err(CoreError::Index {
            arg: "key",
            at,
            value: key[at],
            bound: n_keys,
        });
    }
    // pass 1: the (shape, key) pairs per key (a shape's entries are contiguous)
    let mut last = vec![i64::MIN; n_keys];
    let mut count = vec![0usize; n_keys];
    for (&p, &k) in pos.iter().zip(key) {
        if k >= 0 && last[k as usize] != p {
            last[k as usize] = p;
            count[k as usize] += 1;
        }
    }
    let mut off = Vec::with_capacity(n_keys + 1);
    off.push(0i64);
    let mut next: Vec<usize> = Vec::with_capacity(n_keys);
    let mut total = 0usize;
    for &c in &count {
        next.push(total);
        total += c;
        off.push(total as i64);
    }
    // pass 2: each pair's slot, its value the last met (the most recent label)
    let mut out_pos = vec![0i64; total];
    let mut out_ref = vec![0i64; total];
    last.fill(i64::MIN);
    for ((&p, &k), &r) in pos.iter().zip(key).zip(refs) {
        if k < 0 {
            continue;
        }
        let k = k as usize;
        if last[k] != p {
            last[k] = p;
            out_pos[next[k]] = p;
            next[k] += 1;
        }
        out_ref[next[k] - 1] = r;
    }
    Ok((off, out_pos, out_ref))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latest_skips_placeholders_and_keeps_the_last_label() {
        let (off, pos, refs) = latest_by_key(
            &[0, 0, 1, 1, 1, 3],
            &[1, -1, 1, 0, 1, 1],
            &[5, 0, 6, 7, 8, 9],
            3,
        )
        .unwrap();
        assert_eq!(off, vec![0, 1, 4, 4]);
        assert_eq!(pos, vec![1, 0, 1, 3]);
        assert_eq!(refs, vec![7, 5, 8, 9]);
        assert!(latest_by_key(&[1, 0], &[0, 0], &[0, 0], 1).is_err());
        assert!(latest_by_key(&[0], &[1], &[0], 1).is_err());
        assert!(latest_by_key(&[0], &[-2], &[0], 1).is_err());
        assert_eq!(
            latest_by_key(&[], &[], &[], 0).unwrap(),
            (vec![0], vec![], vec![])
        );
    }

    #[test]
    fn gather_refuses_bad_numbers_and_offsets() {
        assert!(gather(b"ab", &[0, 1, 2], &[2]).is_err());
        assert!(gather(b"ab", &[0, 1, 2], &[-1]).is_err());
        assert!(gather(b"ab", &[0, 3], &[0]).is_err());
        assert_eq!(gather(b"", &[0], &[]).unwrap(), (vec![], vec![0]));
    }

    #[test]
    fn pooled_labels_match_the_direct_kernel() {
        // items: "K", "L", 1, "a", {"G":2}
        let blob = b"\"K\"\"L\"1\"a\"{\"G\":2}";
        let offs = [0, 3, 6, 7, 10, 17];
        let (got, off) = labels_json_pooled(
            3,
            &[0, 0, 2, 2],
            &[0, 0, 1, 2],
            &[0, 1, 0, -1],
            &[2, 3, 2, 0],
            blob,
            &offs,
            &[1],
            &[4],
        )
        .unwrap();
        let tok: Vec<&[u8]> = vec![b"1", b"\"a\"", b"1", b""];
        let e = Entries {
            n: 3,
            pos: &[0, 0, 2, 2],
            label: &[0, 0, 1, 2],
            key: &[0, 1, 0, -1],
            tok: &tok,
        };
        let want = labels_json(&e, &[b"\"K\"", b"\"L\""], &[1], &[b"{\"G\":2}"]).unwrap();
        assert_eq!((got, off), want);
        assert!(labels_json_pooled(1, &[0], &[0], &[5], &[0], blob, &offs, &[], &[]).is_err());
        assert!(labels_json_pooled(1, &[0], &[0], &[0], &[9], blob, &offs, &[], &[]).is_err());
    }
}
