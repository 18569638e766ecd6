//! Texts of many labels at once: what the exporters write per shape, in one pass.
//!
//! * [`concat`]: many byte strings one after the other and their CSR offsets (the
//!   values and `stringOffsets` of an `EXT_structural_metadata` STRING column).
//! * [`coded_present`]: the rows and codes of the present values of many coded label
//!   columns (code -1: absent), column after column, in one pass over each.
//! * [`string_offsets`]: the `stringOffsets` of many sparse STRING columns of one
//!   property table at once (each a step function of the row).
//! * [`labels_json`]: the JSON array of every shape's labels (`[{"k":v,...},...]`)
//!   from the labels' long form (one entry per value, ordered by shape, then label),
//!   with an optional last label per shape (a group's `{"BuildingId":...}`), written
//!   shape after shape into one buffer.

use crate::error::{CoreError, Result};
use crate::validate;

/// The parts one after the other and the offsets of each (`parts.len() + 1`, first 0).
///
/// # Examples
/// ```
/// let (blob, off) = pgcad_core::labeltext::concat(&[b"ab".as_slice(), b"", b"c"]);
/// assert_eq!((blob.as_slice(), off), (b"abc".as_slice(), vec![0, 2, 2, 3]));
/// ```
pub fn concat(parts: &[&[u8]]) -> (Vec<u8>, Vec<i64>) {
    let total = parts.iter().map(|p| p.len()).sum();
    let mut blob = Vec::with_capacity(total);
    let mut off = Vec::with_capacity(parts.len() + 1);
    off.push(0);
    for p in parts {
        blob.extend_from_slice(p);
        off.push(blob.len() as i64);
    }
    (blob, off)
}

/// The most shapes [`labels_json`] writes (each takes two bytes at least).
pub const MAX_SHAPES: usize = 1 << 31;

/// The present values of coded columns: for each column in order, the rows whose code
/// is not negative and those codes; and the number of them per column.
///
/// # Examples
/// ```
/// let (rows, codes, counts) = pgcad_core::labeltext::coded_present(&[&[-1, 0, 2], &[1, -1, -1]]);
/// assert_eq!((rows, codes, counts), (vec![1, 2, 0], vec![0, 2, 1], vec![2, 1]));
/// ```
pub fn coded_present(columns: &[&[i32]]) -> (Vec<i64>, Vec<i64>, Vec<i64>) {
    let mut rows = Vec::new();
    let mut codes = Vec::new();
    let mut counts = Vec::with_capacity(columns.len());
    const BLOCK: usize = 32;
    for c in columns {
        let before = rows.len();
        // sparse columns are mostly -1: skip whole blocks whose codes are all negative
        // (the AND of their sign bits, a vectorized test)
        for (b, block) in c.chunks(BLOCK).enumerate() {
            if block.iter().fold(-1i32, |a, &v| a & v) < 0 {
                continue;
            }
            for (i, &v) in block.iter().enumerate() {
                if v >= 0 {
                    rows.push((b * BLOCK + i) as i64);
                    codes.push(i64::from(v));
                }
            }
        }
        counts.push((rows.len() - before) as i64);
    }
    (rows, codes, counts)
}

/// The most rows times columns [`string_offsets`] fills.
pub const MAX_OFFSETS: usize = 1 << 32;

/// Offsets of `m` STRING columns of `n` rows, `m * (n + 1)` values, column after column.
///
/// Column `j` holds `counts[j]` texts (the next ones of `rows` / `bounds`, column after
/// column) at `rows` (increasing within the column); text `s` is `bounds[s]..bounds[s +
/// 1]` of the column's bytes. Offset `i` of a column is the byte length of its texts in
/// rows `< i` (absent rows are empty), truncated to 32 bits (the caller checks each
/// column's total).
///
/// # Errors
/// [`CoreError`] naming the argument when `counts` do not add up to the texts, `bounds`
/// is not one longer or decreases, a row is out of `0..n` or does not increase within
/// its column, or the table is too large.
///
/// # Examples
/// ```
/// // column 0: "ab" at row 1; column 1: "c" at 0 and "de" at 2 (3 rows)
/// let off = pgcad_core::labeltext::string_offsets(&[1, 0, 2], &[0, 2, 3, 5], &[1, 2], 3).unwrap();
/// assert_eq!(off, vec![0, 0, 2, 2, 0, 1, 1, 3]);
/// ```
/// Check the arguments of [`string_offsets`] (and of its narrow form,
/// [`crate::tilecontent::narrow_string_offsets`]): `bounds` one more than the texts and
/// not decreasing, `counts` non-negative and adding up to the texts, `rows` indices below
/// `n`, `n` and the offsets' number (columns times `n + 1`) at most `max_offsets`.
/// Returns the number of columns.
///
/// # Errors
/// [`CoreError::Invalid`] naming the argument at fault.
pub(crate) fn check_string_columns(
    rows: &[i64],
    bounds: &[i64],
    counts: &[i64],
    n: usize,
    max_offsets: usize,
) -> Result<usize> {
    let k = rows.len();
    validate::length("bounds", bounds.len(), k + 1, "one more than the texts")?;
    if let Some(i) = bounds.windows(2).position(|w| w[1] < w[0]) {
        return Err(CoreError::invalid(
            "bounds",
            format!("decreases at {}", i + 1),
        ));
    }
    if let Some(at) = counts.iter().position(|&c| c < 0) {
        return Err(CoreError::invalid(
            "counts",
            format!("counts[{at}] is negative"),
        ));
    }
    if counts.iter().map(|&c| c as u64).sum::<u64>() != k as u64 {
        return Err(CoreError::invalid(
            "counts",
            format!("do not add up to the {k} texts"),
        ));
    }
    validate::at_most("n", n, max_offsets)?;
    let m = counts.len();
    validate::at_most("counts", m.saturating_mul(n + 1), max_offsets)?;
    validate::indices("rows", rows, n)?;
    Ok(m)
}

pub fn string_offsets(rows: &[i64], bounds: &[i64], counts: &[i64], n: usize) -> Result<Vec<u32>> {
    let m = check_string_columns(rows, bounds, counts, n, MAX_OFFSETS)?;
    let mut out = vec![0u32; m * (n + 1)];
    let mut s = 0usize;
    for (j, &c) in counts.iter().enumerate() {
        let col = &mut out[j * (n + 1)..(j + 1) * (n + 1)];
        let first = s;
        let mut next = 0usize; // first offset not yet written
        for t in s..s + c as usize {
            let r = rows[t] as usize;
            if r < next {
                return Err(CoreError::invalid("rows", format!("not increasing at {t}")));
            }
            let cur = (bounds[t] - bounds[first]) as u64 as u32;
            col[next..=r].fill(cur);
            next = r + 1;
        }
        s += c as usize;
        col[next..].fill((bounds[s] - bounds[first]) as u64 as u32);
    }
    Ok(out)
}

/// The labels of many shapes in long form, as [`labels_json`] reads them.
#[derive(Debug, Clone, Copy)]
pub struct Entries<'a> {
    /// Number of shapes.
    pub n: usize,
    /// Shape of each entry, non-decreasing, in `0..n`.
    pub pos: &'a [i64],
    /// Label number of each entry; a new number (or shape) starts a new label.
    pub label: &'a [i64],
    /// Key of each entry (index into the key texts), -1: an empty label's placeholder.
    pub key: &'a [i64],
    /// The JSON token of each entry's value (ignored for a placeholder).
    pub tok: &'a [&'a [u8]],
}

/// JSON array text of each shape's labels, oldest first: `[{"K":v,"L":w},{"M":x}]`, `[]`
/// for a shape without labels; shape `suffix_node[j]` gets `suffixes[j]` (a JSON object
/// text) as its last label. `keys` are the keys' JSON string tokens (`"K"`).
///
/// Returns the texts one after the other and their offsets (`n + 1`).
///
/// # Errors
/// [`CoreError`] naming the argument when the entry arrays differ in length, a shape or
/// key is out of range, shapes decrease, or `suffix_node` is not increasing in `0..n`.
///
/// # Examples
/// ```
/// use pgcad_core::labeltext::{labels_json, Entries};
/// let tok: Vec<&[u8]> = vec![b"1", b"2", b"\"a\""];
/// let e = Entries { n: 3, pos: &[0, 0, 2], label: &[0, 1, 2], key: &[0, 0, 1], tok: &tok };
/// let (blob, off) = labels_json(&e, &[b"\"K\"", b"\"L\""], &[1], &[b"{\"G\":7}"]).unwrap();
/// assert_eq!(
///     std::str::from_utf8(&blob).unwrap(),
///     "[{\"K\":1},{\"K\":2}][{\"G\":7}][{\"L\":\"a\"}]"
/// );
/// assert_eq!(off, vec![0, 17, 26, 37]);
/// ```
pub fn labels_json(
    e: &Entries<'_>,
    keys: &[&[u8]],
    suffix_node: &[i64],
    suffixes: &[&[u8]],
) -> Result<(Vec<u8>, Vec<i64>)> {
    let k = e.pos.len();
    validate::length("label", e.label.len(), k, "one per entry")?;
    validate::length("key", e.key.len(), k, "one per entry")?;
    validate::length("tok", e.tok.len(), k, "one per entry")?;
    validate::length(
        "suffixes",
        suffixes.len(),
        suffix_node.len(),
        "one per suffix node",
    )?;
    // two bytes per shape at least: a count beyond what a buffer can hold is refused
    validate::at_most("n", e.n, MAX_SHAPES)?;
    validate::indices("pos", e.pos, e.n)?;
    validate::indices("suffix_node", suffix_node, e.n)?;
    if let Some(i) = e.pos.windows(2).position(|w| w[1] < w[0]) {
        return Err(CoreError::invalid("pos", format!("decreases at {}", i + 1)));
    }
    if let Some(i) = suffix_node.windows(2).position(|w| w[1] <= w[0]) {
        return Err(CoreError::invalid(
            "suffix_node",
            format!("not increasing at {}", i + 1),
        ));
    }
    if let Some(at) = e.key.iter().position(|&v| v < -1 || v >= keys.len() as i64) {
        return Err(CoreError::Index {
            arg: "key",
            at,
            value: e.key[at],
            bound: keys.len(),
        });
    }
    let size = e.tok.iter().map(|t| t.len()).sum::<usize>()
        + keys.iter().map(|t| t.len()).sum::<usize>()
        + suffixes.iter().map(|t| t.len() + 4).sum::<usize>()
        + 4 * k
        + 2 * e.n;
    let mut out = Vec::with_capacity(size);
    let mut off = Vec::with_capacity(e.n + 1);
    off.push(0i64);
    let (mut i, mut s) = (0usize, 0usize); // next entry, next suffix
    for shape in 0..e.n as i64 {
        out.push(b'[');
        let mut first_label = true;
        while i < k && e.pos[i] == shape {
            // one label: the entries sharing its number
            let lab = e.label[i];
            out.extend_from_slice(if first_label { b"{" } else { b",{" });
            first_label = false;
            let mut first_entry = true;
            while i < k && e.pos[i] == shape && e.label[i] == lab {
                if e.key[i] >= 0 {
                    if !first_entry {
                        out.push(b',');
                    }
                    out.extend_from_slice(keys[e.key[i] as usize]);
                    out.push(b':');
                    out.extend_from_slice(e.tok[i]);
                    first_entry = false;
                }
                i += 1;
            }
            out.push(b'}');
        }
        if s < suffix_node.len() && suffix_node[s] == shape {
            if !first_label {
                out.push(b',');
            }
            out.extend_from_slice(suffixes[s]);
            s += 1;
        }
        out.push(b']');
        off.push(out.len() as i64);
    }
    Ok((out, off))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(e: &Entries<'_>, keys: &[&[u8]]) -> Vec<String> {
        let (blob, off) = labels_json(e, keys, &[], &[]).unwrap();
        off.windows(2)
            .map(|w| String::from_utf8(blob[w[0] as usize..w[1] as usize].to_vec()).unwrap())
            .collect()
    }

    #[test]
    fn labels_of_shapes_with_and_without_values() {
        // shape 0: two labels (one of two keys), shape 1: none, shape 2: an empty label
        let tok: Vec<&[u8]> = vec![b"\"post\"", b"2", b"true", b""];
        let e = Entries {
            n: 3,
            pos: &[0, 0, 0, 2],
            label: &[0, 0, 1, 2],
            key: &[0, 1, 0, -1],
            tok: &tok,
        };
        assert_eq!(
            text(&e, &[b"\"Kind\"", b"\"Level\""]),
            vec![
                "[{\"Kind\":\"post\",\"Level\":2},{\"Kind\":true}]",
                "[]",
                "[{}]"
            ]
        );
    }

    #[test]
    fn suffix_after_the_labels_or_alone() {
        let tok: Vec<&[u8]> = vec![b"1"];
        let e = Entries {
            n: 2,
            pos: &[1],
            label: &[0],
            key: &[0],
            tok: &tok,
        };
        let (blob, off) =
            labels_json(&e, &[b"\"K\""], &[0, 1], &[b"{}", b"{\"G\":\"x\"}"]).unwrap();
        assert_eq!(
            std::str::from_utf8(&blob).unwrap(),
            "[{}][{\"K\":1},{\"G\":\"x\"}]"
        );
        assert_eq!(off, vec![0, 4, 23]);
    }

    #[test]
    fn bad_arguments_are_named() {
        let tok: Vec<&[u8]> = vec![b"1", b"2"];
        let e = Entries {
            n: 2,
            pos: &[1, 0],
            label: &[0, 1],
            key: &[0, 0],
            tok: &tok,
        };
        assert_eq!(
            labels_json(&e, &[b"\"K\""], &[], &[]).unwrap_err().arg(),
            "pos"
        );
        let e = Entries {
            n: 2,
            pos: &[0, 1],
            label: &[0, 1],
            key: &[0, 3],
            tok: &tok,
        };
        assert_eq!(
            labels_json(&e, &[b"\"K\""], &[], &[]).unwrap_err().arg(),
            "key"
        );
        let e = Entries {
            n: 2,
            pos: &[0, 1],
            label: &[0, 1],
            key: &[0, 0],
            tok: &tok,
        };
        assert_eq!(
            labels_json(&e, &[b"\"K\""], &[1, 1], &[b"{}", b"{}"])
                .unwrap_err()
                .arg(),
            "suffix_node"
        );
        assert_eq!(
            labels_json(&e, &[b"\"K\""], &[0], &[]).unwrap_err().arg(),
            "suffixes"
        );
    }

    #[test]
    fn offsets_of_sparse_columns() {
        // an empty column, then one text at the last row
        let off = string_offsets(&[1], &[0, 4], &[0, 1], 2).unwrap();
        assert_eq!(off, vec![0, 0, 0, 0, 0, 4]);
        assert_eq!(
            string_offsets(&[1, 1], &[0, 1, 2], &[2], 2)
                .unwrap_err()
                .arg(),
            "rows"
        );
        assert_eq!(
            string_offsets(&[1], &[0, 1], &[2], 2).unwrap_err().arg(),
            "counts"
        );
        assert_eq!(
            string_offsets(&[2], &[0, 1], &[1], 2).unwrap_err().arg(),
            "rows"
        );
        assert_eq!(
            string_offsets(&[0], &[1, 0], &[1], 2).unwrap_err().arg(),
            "bounds"
        );
        assert_eq!(
            string_offsets(&[], &[0], &[0], 1 << 40).unwrap_err().arg(),
            "n"
        );
    }

    #[test]
    fn concat_of_nothing() {
        assert_eq!(concat(&[]), (vec![], vec![0]));
    }
}
