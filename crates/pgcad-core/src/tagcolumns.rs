//! The label columns of many OSM features' tags (`pgcad.io.osm.tags.TagRows.columns`)
//! from their codes, in one pass over the tags and one over the rows taken.
//!
//! The numpy version numbers the keys and the distinct (key, value) pairs by tables and
//! sorts, checks for a key repeated in a row by a sort, and scatters the codes of the
//! rows taken into a matrix of one row per key: a dozen passes over the tags. Here the
//! keys and pairs are numbered as they are met (first appearance), a key repeated in a
//! row is found by the last row that had it, and the matrix is written row by row.

use crate::buffers;
use crate::error::{CoreError, Result};
use crate::validate;

/// The columns of tags: per key (in order of first appearance among the tags) its text,
/// its categories and, per row taken, the code of its value. Where a row has a key
/// twice, every part is empty (`cat_offsets` too): the caller then makes the columns of
/// the rows as dicts, where the last value of a key wins.
#[derive(Debug, Clone, PartialEq)]
pub struct TagColumns {
    /// The text code of each key, in order of first appearance.
    pub keys: Vec<i64>,
    /// The text codes of the categories, key after key, each key's in order of first
    /// appearance among the tags.
    pub cats: Vec<i64>,
    /// Offsets of each key's categories in `cats` (`keys.len() + 1`).
    pub cat_offsets: Vec<i64>,
    /// Per key, per row taken, the code of the row's value among the key's categories
    /// (-1: the row has no such tag): `keys.len() * rows.len()`, key after key.
    pub codes: Vec<i32>,
}

/// An open-addressing table of `u64` keys to `u32` values (no removal).
struct Table {
    keys: Vec<u64>,
    vals: Vec<u32>,
    mask: usize,
}

impl Table {
    fn with_capacity(n: usize) -> Table {
        let mut cap = 16usize;
        while cap < 2 * n {
            cap *= 2;
        }
        Table {
            keys: vec![u64::MAX; cap],
            vals: vec![0; cap],
            mask: cap - 1,
        }
    }

    /// The value of `key`, inserting `fresh` when it is new: `(value, inserted)`.
    fn get_or_insert(&mut self, key: u64, fresh: u32) -> (u32, bool) {
        let h = key.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let mut s = (h ^ (h >> 31)) as usize & self.mask;
        loop {
            if self.keys[s] == key {
                return (self.vals[s], false);
            }
            if self.keys[s] == u64::MAX {
                self.keys[s] = key;
                self.vals[s] = fresh;
                return (fresh, true);
            }
            s = (s + 1) & self.mask;
        }
    }
}

/// The label columns of tags (rows of CSR `offsets` into the entries `key_codes`,
/// `value_codes`, codes into `n_strings` texts) at rows `rows` (repeats allowed): see
/// [`TagColumns`]. Keys are numbered by their first entry, each key's categories by
/// the first entry of each of its values (over all rows, not only those taken).
///
/// # Errors
/// [`CoreError`] naming `offsets` when they are not CSR offsets into the entries,
/// `value_codes` when its length differs from `key_codes`', a code outside
/// `0..n_strings`, or `rows` when it is empty or a row is out of range.
///
/// # Examples
/// ```
/// use pgcad_core::tagcolumns::tag_columns;
/// // rows {a: x, b: y} and {a: z}; texts a=0 b=1 x=2 y=3 z=4
/// let c = tag_columns(&[0, 2, 3], &[0, 1, 0], &[2, 3, 4], 5, &[1, 1]).unwrap();
/// assert_eq!((c.keys, c.cats, c.cat_offsets), (vec![0, 1], vec![2, 4, 3], vec![0, 2, 3]));
/// assert_eq!(c.codes, vec![1, 1, -1, -1]);
/// ```
pub fn tag_columns(
    offsets: &[usize],
    key_codes: &[i64],
    value_codes: &[i64],
    n_strings: usize,
    rows: &[i64],
) -> Result<TagColumns> {
    let t = key_codes.len();
    let n = validate::csr("offsets", offsets, t)?;
    validate::length("value_codes", value_codes.len(), t, "one per key code")?;
    validate::indices("key_codes", key_codes, n_strings)?;
    validate::indices("value_codes", value_codes, n_strings)?;
    validate::indices("rows", rows, n)?;
    if rows.is_empty() {
        return Err(CoreError::invalid("rows", "empty (no row to take)"));
    }
    if t > u32::MAX as usize / 2 {
        return Err(CoreError::TooLarge {
            arg: "key_codes",
            value: t as u64,
            limit: u64::from(u32::MAX / 2),
        });
    }
    // keys by first appearance, and each entry's key rank
    let mut rank_of = vec![u32::MAX; n_strings];
    let mut keys: Vec<i64> = Vec::new();
    let mut k = Vec::with_capacity(t);
    for &c in key_codes {
        let r = &mut rank_of[c as usize];
        if *r == u32::MAX {
            *r = keys.len() as u32;
            keys.push(c);
        }
        k.push(*r);
    }
    let nk = keys.len();
    // a key twice in a row: the caller's dicts keep the last value
    let mut last_row = vec![usize::MAX; nk];
    for row in 0..n {
        for &kr in &k[offsets[row]..offsets[row + 1]] {
            if last_row[kr as usize] == row {
                return Ok(TagColumns {
                    keys: Vec::new(),
                    cats: Vec::new(),
                    cat_offsets: Vec::new(),
                    codes: Vec::new(),
                });
            }
            last_row[kr as usize] = row;
        }
    }
    // the distinct (key, value) pairs: each entry's category code within its key
    let mut pairs = Table::with_capacity(t);
    let mut per_key: Vec<Vec<i64>> = vec![Vec::new(); nk];
    let mut code = Vec::with_capacity(t);
    for (e, &kr) in k.iter().enumerate() {
        let v = value_codes[e];
        let fresh = per_key[kr as usize].len() as u32;
        let (c, new) = pairs.get_or_insert(u64::from(kr) * n_strings as u64 + v as u64, fresh);
        if new {
            per_key[kr as usize].push(v);
        }
        code.push(c as i32);
    }
    let mut cats = Vec::with_capacity(per_key.iter().map(Vec::len).sum());
    let mut cat_offsets = Vec::with_capacity(nk + 1);
    cat_offsets.push(0i64);
    for p in &per_key {
        cats.extend_from_slice(p);
        cat_offsets.push(cats.len() as i64);
    }
    // the codes of the rows taken, key after key
    let m = rows.len();
    let total = nk.checked_mul(m).ok_or(CoreError::TooLarge {
        arg: "rows",
        value: m as u64,
        limit: (usize::MAX / nk.max(1)) as u64,
    })?;
    let mut codes = buffers::filled(total, -1i32); // (huge pages: one fault per 2 MiB)
    for (j, &r) in rows.iter().enumerate() {
        let r = r as usize;
        for e in offsets[r]..offsets[r + 1] {
            codes[k[e] as usize * m + j] = code[e];
        }
    }
    Ok(TagColumns {
        keys,
        cats,
        cat_offsets,
        codes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_twice_in_a_row_is_left_to_the_caller() {
        let c = tag_columns(&[0, 2], &[0, 0], &[1, 2], 3, &[0]).unwrap();
        assert!(c.cat_offsets.is_empty() && c.keys.is_empty());
    }

    #[test]
    fn categories_follow_first_appearance_over_all_rows() {
        // rows {a: y}, {a: x}, {a: y}; only the last taken
        let c = tag_columns(&[0, 1, 2, 3], &[0, 0, 0], &[2, 1, 2], 3, &[2]).unwrap();
        assert_eq!(c.cats, vec![2, 1]);
        assert_eq!(c.codes, vec![0]);
    }

    #[test]
    fn bad_arguments_are_errors() {
        assert!(tag_columns(&[0, 1], &[0], &[5], 3, &[0]).is_err());
        assert!(tag_columns(&[0, 1], &[0], &[1], 3, &[1]).is_err());
        assert!(tag_columns(&[0, 2], &[0], &[1], 3, &[0]).is_err());
        assert!(tag_columns(&[0, 1], &[0], &[1], 3, &[]).is_err());
    }
}
