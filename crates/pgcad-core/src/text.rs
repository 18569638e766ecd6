//! Text encoders of the exporters: many numbers written in one call.
//!
//! Python's `%`-formatting and `str.join` cost about a microsecond per number; the
//! CityJSON writers print millions. These kernels write whole blocks of JSON arrays from
//! flat arrays (the OBJ body has its own streaming kernel, [`crate::objtext`]):
//!
//! * [`json_int_lists`]: nested JSON arrays of integers (CityJSON `boundaries`,
//!   semantic `values`) described by CSR offsets, one JSON text per outermost list.
//!   ([`json_int_lists_csr`]: the same texts in one buffer with CSR offsets.)
//! * [`json_objects`]: JSON objects of one row each from per-key member texts (CityJSON
//!   `attributes` from label columns).
//! * [`local_ids`]: ids renumbered per group (CityJSONSeq: every feature line numbers
//!   its own vertices), the renumbering those texts are written with.

use crate::error::{CoreError, Result};
use crate::validate;

/// The most nesting levels [`json_int_lists`] takes (CityJSON needs five).
pub const MAX_LEVELS: usize = 16;

/// Nested JSON arrays of integers, one JSON text per outermost list.
///
/// `levels[0]` are CSR offsets grouping `values` into lists, `levels[1]` group those
/// lists into lists, and so on; the groups of the last level are returned, each as
/// one compact JSON array (at most [`MAX_LEVELS`] levels). Negative values are written as `null` (CityJSON semantic
/// values of surfaces without a semantic). With no level, each value is its own text.
///
/// # Errors
/// [`CoreError`] naming `levels` when a level is not CSR over the groups of the one
/// below (the first: over `values`).
///
/// # Examples
/// ```
/// // one Solid: a shell of two surfaces, of one ring each
/// let t = pgcad_core::text::json_int_lists(
///     &[0, 1, 2, 2, 1, -1], &[vec![0, 3, 6], vec![0, 1, 2], vec![0, 2], vec![0, 1]]).unwrap();
/// assert_eq!(t, vec![b"[[[[0,1,2]],[[2,1,null]]]]".to_vec()]);
/// ```
pub fn json_int_lists(values: &[i64], levels: &[Vec<usize>]) -> Result<Vec<Vec<u8>>> {
    let (blob, off) = json_int_lists_csr(values, levels)?;
    Ok(off.windows(2).map(|w| blob[w[0]..w[1]].to_vec()).collect())
}

/// [`json_int_lists`] as one buffer: the texts one after the other and their CSR
/// offsets (one entry more than texts), without a vector per text.
///
/// # Errors
/// As [`json_int_lists`].
///
/// # Examples
/// ```
/// let (b, off) = pgcad_core::text::json_int_lists_csr(&[4, 5, -1], &[vec![0, 2, 3]]).unwrap();
/// assert_eq!((b, off), (b"[4,5][null]".to_vec(), vec![0, 5, 11]));
/// ```
pub fn json_int_lists_csr(values: &[i64], levels: &[Vec<usize>]) -> Result<(Vec<u8>, Vec<usize>)> {
    validate::at_most("levels", levels.len(), MAX_LEVELS)?;
    let mut n = values.len();
    for lv in levels {
        n = validate::csr("levels", lv, n)?;
    }
    let mut ibuf = itoa::Buffer::new();
    let mut write = |out: &mut Vec<u8>, v: i64| {
        if v < 0 {
            out.extend_from_slice(b"null");
        } else {
            out.extend_from_slice(ibuf.format(v).as_bytes());
        }
    };
    let mut out = Vec::with_capacity(values.len() * 8 + n * 4);
    let mut offs = Vec::with_capacity(n + 1);
    offs.push(0);
    let Some((top, inner)) = levels.split_last() else {
        for &v in values {
            write(&mut out, v);
            offs.push(out.len());
        }
        return Ok((out, offs));
    };
    // Recursive descent without recursion: for group g of level k, its children are
    // the groups levels[k][g]..levels[k][g + 1] of level k - 1 (values for k = 0).
    fn emit(
        out: &mut Vec<u8>,
        levels: &[Vec<usize>],
        k: usize,
        g: usize,
        values: &[i64],
        write: &mut dyn FnMut(&mut Vec<u8>, i64),
    ) {
        out.push(b'[');
        let (a, b) = (levels[k][g], levels[k][g + 1]);
        for c in a..b {
            if c > a {
                out.push(b',');
            }
            if k == 0 {
                write(out, values[c]);
            } else {
                emit(out, levels, k - 1, c, values, write);
            }
        }
        out.push(b']');
    }
    let depth = inner.len();
    for g in 0..top.len() - 1 {
        emit(&mut out, levels, depth, g, values, &mut write);
        offs.push(out.len());
    }
    Ok((out, offs))
}

/// One JSON object per row from member texts: with `codes` key-major (`n_keys` blocks of
/// one code per row), row `r`'s members are the texts `pieces[c]` (`pieces` is `blob`
/// cut at the CSR `offsets`, each text a `"key":value` member) of `codes[k * n_rows + r]`
/// for every key `k` in order (negative: absent), joined by `,` in `{...}`. A row
/// without members gives an empty text (not `{}`).
///
/// # Errors
/// [`CoreError`] naming `offsets` (not CSR over `blob`) or `codes` (not a multiple of
/// `n_keys` long, or a code past the pieces).
///
/// # Examples
/// ```
/// let blob = br#""a":1"b":"x""#;
/// let t = pgcad_core::text::json_objects(&[0, -1, 1, 1], 2, blob, &[0, 5, 12]).unwrap();
/// assert_eq!(t, vec![br#"{"a":1,"b":"x"}"#.to_vec(), br#"{"b":"x"}"#.to_vec()]);
/// ```
pub fn json_objects(
    codes: &[i64],
    n_keys: usize,
    blob: &[u8],
    offsets: &[usize],
) -> Result<Vec<Vec<u8>>> {
    let (text, off) = json_objects_csr(codes, n_keys, blob, offsets)?;
    Ok(off.windows(2).map(|w| text[w[0]..w[1]].to_vec()).collect())
}

/// [`json_objects`] as one buffer: the rows' texts one after the other and their CSR
/// offsets (one entry more than rows; a row without members is an empty text).
///
/// # Errors
/// As [`json_objects`].
///
/// # Examples
/// ```
/// let blob = br#""a":1"b":"x""#;
/// let (t, off) = pgcad_core::text::json_objects_csr(&[0, -1, -1, 1], 2, blob, &[0, 5, 12]).unwrap();
/// assert_eq!((t, off), (br#"{"a":1}{"b":"x"}"#.to_vec(), vec![0, 7, 16]));
/// ```
pub fn json_objects_csr(
    codes: &[i64],
    n_keys: usize,
    blob: &[u8],
    offsets: &[usize],
) -> Result<(Vec<u8>, Vec<usize>)> {
    let n_pieces = validate::csr("offsets", offsets, blob.len())?;
    if n_keys == 0 {
        validate::length("codes", codes.len(), 0, "no codes without keys")?;
        return Ok((Vec::new(), vec![0]));
    }
    let n_rows = validate::tuples("codes", codes.len(), n_keys)?;
    if let Some(at) = codes.iter().position(|&c| c >= n_pieces as i64) {
        return Err(CoreError::Index {
            arg: "codes",
            at,
            value: codes[at],
            bound: n_pieces,
        });
    }
    let mut t = Vec::with_capacity(n_rows * 16);
    let mut off = Vec::with_capacity(n_rows + 1);
    off.push(0);
    for r in 0..n_rows {
        let start = t.len();
        for k in 0..n_keys {
            let c = codes[k * n_rows + r];
            if c < 0 {
                continue;
            }
            t.push(if t.len() == start { b'{' } else { b',' });
            let c = c as usize;
            t.extend_from_slice(&blob[offsets[c]..offsets[c + 1]]);
        }
        if t.len() > start {
            t.push(b'}');
        }
        off.push(t.len());
    }
    Ok((t, off))
}

/// Ids renumbered per group: CityJSONSeq features each number their own vertices.
///
/// The items come group after group (CSR `offsets`; an item is a corner, its id a
/// global vertex id). Each group's distinct ids are numbered in ascending order;
/// returns `(local, group_offsets, members)`: the local number of every item, and the
/// groups' distinct ids group after group (`members`, CSR `group_offsets`). The same as
/// `np.unique` with `return_inverse` over `(group, id)` keys, in one pass per group.
///
/// # Errors
/// [`CoreError`] naming `offsets` (not CSR over the ids) or `ids` (negative or
/// `>= n_ids`).
///
/// # Examples
/// ```
/// let (local, off, members) =
///     pgcad_core::text::local_ids(&[0, 2, 4], &[5, 2, 5, 7], 8).unwrap();
/// assert_eq!((local, off, members), (vec![1, 0, 0, 1], vec![0, 2, 4], vec![2, 5, 5, 7]));
/// ```
pub fn local_ids(
    offsets: &[usize],
    ids: &[i64],
    n_ids: usize,
) -> Result<(Vec<i64>, Vec<i64>, Vec<i64>)> {
    let n_groups = validate::csr("offsets", offsets, ids.len())?;
    validate::indices("ids", ids, n_ids)?;
    let mut local = vec![0i64; ids.len()];
    let mut group_offsets = Vec::with_capacity(n_groups + 1);
    let mut members = Vec::with_capacity(ids.len());
    let mut buf: Vec<i64> = Vec::new();
    group_offsets.push(0i64);
    for g in 0..n_groups {
        let (a, b) = (offsets[g], offsets[g + 1]);
        buf.clear();
        buf.extend_from_slice(&ids[a..b]);
        buf.sort_unstable();
        buf.dedup();
        for i in a..b {
            // present by construction
            local[i] = buf.binary_search(&ids[i]).unwrap_or(0) as i64;
        }
        members.extend_from_slice(&buf);
        group_offsets.push(members.len() as i64);
    }
    Ok((local, group_offsets, members))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_lists() {
        // a MultiSurface of two surfaces, the second with a hole
        let t = json_int_lists(
            &[0, 1, 2, 3, 4, 5, 6, 7, 8],
            &[vec![0, 3, 6, 9], vec![0, 1, 3], vec![0, 2]],
        )
        .unwrap();
        assert_eq!(t, vec![b"[[[0,1,2]],[[3,4,5],[6,7,8]]]".to_vec()]);
        // two geometries, empty lists kept
        let t = json_int_lists(&[3, -1], &[vec![0, 0, 2], vec![0, 1, 2]]).unwrap();
        assert_eq!(t, vec![b"[[]]".to_vec(), b"[[3,null]]".to_vec()]);
        assert_eq!(
            json_int_lists(&[1, -2], &[]).unwrap(),
            vec![b"1".to_vec(), b"null".to_vec()]
        );
        assert_eq!(
            json_int_lists(&[1], &[vec![0, 2]]).unwrap_err().arg(),
            "levels"
        );
        assert_eq!(
            json_int_lists(&[1], &[vec![0, 1], vec![1, 1]])
                .unwrap_err()
                .arg(),
            "levels"
        );
        assert!(json_int_lists(&[], &[vec![0]]).unwrap().is_empty());
    }

    #[test]
    fn local_numbering() {
        // repeated ids, an empty group
        let (local, off, members) = local_ids(&[0, 3, 3, 6], &[9, 3, 9, 4, 4, 1], 10).unwrap();
        assert_eq!(local, vec![1, 0, 1, 1, 1, 0]);
        assert_eq!(off, vec![0, 2, 2, 4]);
        assert_eq!(members, vec![3, 9, 1, 4]);
        let (local, off, members) = local_ids(&[0], &[], 0).unwrap();
        assert!(local.is_empty() && members.is_empty());
        assert_eq!(off, vec![0]);
        assert_eq!(local_ids(&[0, 1], &[0, 1], 2).unwrap_err().arg(), "offsets");
        assert_eq!(local_ids(&[0, 1], &[2], 2).unwrap_err().arg(), "ids");
        assert_eq!(local_ids(&[0, 1], &[-1], 2).unwrap_err().arg(), "ids");
    }

    #[test]
    fn objects_of_members() {
        let blob = br#""k":1"k":2"j":true"#;
        let off = [0, 5, 10, 18];
        let t = json_objects(&[0, 1, -1, 2, -1, -1], 2, blob, &off).unwrap();
        assert_eq!(
            t,
            vec![
                br#"{"k":1,"j":true}"#.to_vec(),
                br#"{"k":2}"#.to_vec(),
                vec![]
            ]
        );
        assert!(json_objects(&[], 0, b"", &[0]).unwrap().is_empty());
        assert!(json_objects(&[], 3, b"", &[0]).unwrap().is_empty());
        assert_eq!(
            json_objects(&[0], 0, blob, &off).unwrap_err().arg(),
            "codes"
        );
        assert_eq!(
            json_objects(&[3], 1, blob, &off).unwrap_err().arg(),
            "codes"
        );
        assert_eq!(
            json_objects(&[0, 0, 0], 2, blob, &off).unwrap_err().arg(),
            "codes"
        );
        assert_eq!(
            json_objects(&[0], 1, blob, &[0, 30]).unwrap_err().arg(),
            "offsets"
        );
    }
}
