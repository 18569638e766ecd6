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

use crate::error::Result;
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

#[cfg(test)]
mod tests {
    use super::*;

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
