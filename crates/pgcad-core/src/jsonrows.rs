//! JSON texts of many rows assembled from column pieces: the CityJSON writer's
//! `CityObjects` (and CityJSONSeq feature lines) of all objects in one pass.
//!
//! * [`concat_rows`]: row `r` is the concatenation of one piece of every column, a
//!   column being texts cut at CSR offsets and picked per row (the row's own piece, a
//!   code into a table of pieces, or one constant piece).
//! * [`json_array_items`]: the items of a compact JSON array text (what `orjson` writes
//!   for a list of strings), cut apart, so that texts escaped once by the JSON library
//!   can be placed row by row.

use crate::error::{CoreError, Result};
use crate::validate;

/// One column of [`concat_rows`]: the pieces `blob[offsets[k]..offsets[k + 1]]` and how
/// each row picks one.
#[derive(Debug, Clone, Copy)]
pub struct RowColumn<'a> {
    /// The pieces one after the other.
    pub blob: &'a [u8],
    /// CSR offsets of the pieces in `blob` (one entry more than pieces).
    pub offsets: &'a [usize],
    /// Per row, the piece it takes (negative: none, an empty text); `None`: row `r`
    /// takes piece `r` (one piece per row), or piece 0 for every row when the column
    /// has one piece (a constant).
    pub codes: Option<&'a [i64]>,
}

/// Rows of texts made of column pieces: row `rows[j]` (every row in order when `rows`
/// is `None`) is the concatenation of its piece of every column ([`RowColumn`]);
/// returns the rows one after the other and their CSR offsets (one entry more than
/// rows written).
///
/// # Errors
/// [`CoreError`] naming `offsets` (not CSR over its blob), `codes` (not one per row, or
/// a code past the pieces), `columns` (no codes and neither one piece per row nor one
/// piece) or `rows` (a row `>= n_rows`).
///
/// # Examples
/// ```
/// use pgcad_core::jsonrows::{concat_rows, RowColumn};
/// let ids = RowColumn { blob: b"\"a\"\"b\"", offsets: &[0, 3, 6], codes: None };
/// let colon = RowColumn { blob: b":", offsets: &[0, 1], codes: None };
/// let kinds = RowColumn { blob: b"12", offsets: &[0, 1, 2], codes: Some(&[1, -1]) };
/// let (text, off) = concat_rows(2, &[ids, colon, kinds], None).unwrap();
/// assert_eq!((text, off), (b"\"a\":2\"b\":".to_vec(), vec![0, 5, 9]));
/// ```
pub fn concat_rows(
    n_rows: usize,
    columns: &[RowColumn<'_>],
    rows: Option<&[usize]>,
) -> Result<(Vec<u8>, Vec<usize>)> {
    let size = concat_rows_len(n_rows, columns, rows)?;
    let mut out = vec![0u8; size];
    let off = concat_rows_into(n_rows, columns, rows, &mut out);
    Ok((out, off))
}

/// The length of the text [`concat_rows`] writes, its arguments checked.
///
/// # Errors
/// As [`concat_rows`].
///
/// # Examples
/// ```
/// use pgcad_core::jsonrows::{concat_rows_len, RowColumn};
/// let c = RowColumn { blob: b"ab", offsets: &[0, 1, 2], codes: None };
/// assert_eq!(concat_rows_len(2, &[c, c], Some(&[1])).unwrap(), 2);
/// ```
pub fn concat_rows_len(
    n_rows: usize,
    columns: &[RowColumn<'_>],
    rows: Option<&[usize]>,
) -> Result<usize> {
    let mut constant = 0usize; // bytes every row takes from constant columns
    let mut varying: Vec<&RowColumn<'_>> = Vec::with_capacity(columns.len());
    for c in columns {
        let n_pieces = validate::csr("offsets", c.offsets, c.blob.len())?;
        match c.codes {
            Some(codes) => {
                validate::length("codes", codes.len(), n_rows, "one per row")?;
                if let Some(at) = codes.iter().position(|&k| k >= n_pieces as i64) {
                    return Err(CoreError::Index {
                        arg: "codes",
                        at,
                        value: codes[at],
                        bound: n_pieces,
                    });
                }
                varying.push(c);
            }
            None if n_pieces == n_rows => varying.push(c),
            None if n_pieces == 1 => constant += c.blob.len(),
            None => {
                return Err(CoreError::invalid(
                    "columns",
                    format!("a column without codes has {n_pieces} pieces, not {n_rows} or 1"),
                ))
            }
        }
    }
    if let Some(rs) = rows {
        if let Some(at) = rs.iter().position(|&r| r >= n_rows) {
            return Err(CoreError::Index {
                arg: "rows",
                at,
                value: rs[at] as i64,
                bound: n_rows,
            });
        }
    }
    let row_len = |r: usize| -> usize {
        varying
            .iter()
            .map(|c| match c.codes {
                Some(codes) if codes[r] < 0 => 0,
                Some(codes) => c.offsets[codes[r] as usize + 1] - c.offsets[codes[r] as usize],
                None => c.offsets[r + 1] - c.offsets[r],
            })
            .sum::<usize>()
            + constant
    };
    // the writer allocates the rows' offsets: refuse a count that no allocation holds
    let count = rows.map_or(n_rows, <[usize]>::len);
    let mut probe: Vec<usize> = Vec::new();
    if count
        .checked_add(1)
        .is_none_or(|c| probe.try_reserve_exact(c).is_err())
    {
        return Err(CoreError::invalid(
            "n_rows",
            format!("{count} rows: their offsets cannot be allocated"),
        ));
    }
    drop(probe);
    Ok(match rows {
        Some(rs) => rs.iter().map(|&r| row_len(r)).sum(),
        None => (0..n_rows).map(row_len).sum(),
    })
}

/// Write the text of [`concat_rows`] into `out` (exactly [`concat_rows_len`] bytes
/// long, the arguments checked by it) and return the rows' CSR offsets.
///
/// # Panics
/// When `out` is shorter than [`concat_rows_len`] or the arguments are not valid.
///
/// # Examples
/// ```
/// use pgcad_core::jsonrows::{concat_rows_into, RowColumn};
/// let c = RowColumn { blob: b"ab", offsets: &[0, 1, 2], codes: None };
/// let mut out = [0u8; 2];
/// assert_eq!(concat_rows_into(2, &[c], None, &mut out), vec![0, 1, 2]);
/// assert_eq!(&out, b"ab");
/// ```
pub fn concat_rows_into(
    n_rows: usize,
    columns: &[RowColumn<'_>],
    rows: Option<&[usize]>,
    out: &mut [u8],
) -> Vec<usize> {
    let fixed: Vec<bool> = columns
        .iter()
        .map(|c| c.codes.is_none() && c.offsets.len() == 2 && n_rows != 1)
        .collect();
    let count = rows.map_or(n_rows, <[usize]>::len);
    let mut off = Vec::with_capacity(count + 1);
    off.push(0);
    let mut at = 0usize;
    let mut put = |r: usize, at: &mut usize| {
        for (c, &f) in columns.iter().zip(&fixed) {
            let k = match c.codes {
                _ if f => 0,
                Some(codes) if codes[r] < 0 => continue,
                Some(codes) => codes[r] as usize,
                None => r,
            };
            let piece = &c.blob[c.offsets[k]..c.offsets[k + 1]];
            out[*at..*at + piece.len()].copy_from_slice(piece);
            *at += piece.len();
        }
    };
    match rows {
        Some(rs) => {
            for &r in rs {
                put(r, &mut at);
                off.push(at);
            }
        }
        None => {
            for r in 0..n_rows {
                put(r, &mut at);
                off.push(at);
            }
        }
    }
    off
}

/// The items of a compact JSON array (`[a,b,...]`, no whitespace between items, as
/// `orjson` writes it): the items one after the other and their CSR offsets.
///
/// Items may be any JSON values; commas inside strings, arrays and objects are no
/// separators.
///
/// # Errors
/// [`CoreError`] naming `text` when it is not one array (no brackets around it, or
/// unbalanced brackets and quotes).
///
/// # Examples
/// ```
/// let (b, off) = pgcad_core::jsonrows::json_array_items(br#"["a,\"b",[1,2],3]"#).unwrap();
/// assert_eq!((b, off), (br#""a,\"b"[1,2]3"#.to_vec(), vec![0, 7, 12, 13]));
/// ```
pub fn json_array_items(text: &[u8]) -> Result<(Vec<u8>, Vec<usize>)> {
    let bad = |what: &str| CoreError::invalid("text", what.to_string());
    if text.len() < 2 || text[0] != b'[' || text[text.len() - 1] != b']' {
        return Err(bad("not a JSON array"));
    }
    let inner = &text[1..text.len() - 1];
    let mut out = Vec::with_capacity(inner.len());
    let mut off = vec![0usize];
    if inner.is_empty() {
        return Ok((out, off));
    }
    let (mut depth, mut in_str, mut esc) = (0usize, false, false);
    for &b in inner {
        if in_str {
            if esc {
                esc = false;
            } else if b == b'\\' {
                esc = true;
            } else if b == b'"' {
                in_str = false;
            }
            out.push(b);
            continue;
        }
        match b {
            b'"' => in_str = true,
            b'[' | b'{' => depth += 1,
            b']' | b'}' => {
                depth = depth
                    .checked_sub(1)
                    .ok_or_else(|| bad("unbalanced brackets"))?
            }
            b',' if depth == 0 => {
                off.push(out.len());
                continue;
            }
            _ => {}
        }
        out.push(b);
    }
    if in_str || depth != 0 {
        return Err(bad("an unclosed string or bracket"));
    }
    off.push(out.len());
    Ok((out, off))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_of_pieces() {
        let ids = RowColumn {
            blob: b"abc",
            offsets: &[0, 1, 2, 3],
            codes: None,
        };
        let sep = RowColumn {
            blob: b",",
            offsets: &[0, 1],
            codes: Some(&[-1, 0, 0]),
        };
        let k = RowColumn {
            blob: b"xy",
            offsets: &[0, 1, 2],
            codes: Some(&[1, 1, 0]),
        };
        let (t, off) = concat_rows(3, &[sep, ids, k], None).unwrap();
        assert_eq!(t, b"ay,by,cx");
        assert_eq!(off, vec![0, 2, 5, 8]);
        // chosen rows, repeated and reordered
        let (t, off) = concat_rows(3, &[ids, k], Some(&[2, 0, 2])).unwrap();
        assert_eq!((t, off), (b"cxaycx".to_vec(), vec![0, 2, 4, 6]));
        let (t, off) = concat_rows(3, &[ids], Some(&[])).unwrap();
        assert_eq!((t, off), (vec![], vec![0]));
        let (t, off) = concat_rows(2, &[], None).unwrap();
        assert_eq!((t, off), (vec![], vec![0, 0, 0]));
    }

    #[test]
    fn rows_checks() {
        let one = |codes| RowColumn {
            blob: b"ab",
            offsets: &[0, 1, 2],
            codes,
        };
        assert_eq!(
            concat_rows(3, &[one(None)], None).unwrap_err().arg(),
            "columns"
        );
        assert_eq!(
            concat_rows(2, &[one(Some(&[0]))], None).unwrap_err().arg(),
            "codes"
        );
        assert_eq!(
            concat_rows(2, &[one(Some(&[0, 2]))], None)
                .unwrap_err()
                .arg(),
            "codes"
        );
        assert_eq!(
            concat_rows(2, &[one(None)], Some(&[2])).unwrap_err().arg(),
            "rows"
        );
        let bad = RowColumn {
            blob: b"ab",
            offsets: &[0, 3],
            codes: None,
        };
        assert_eq!(concat_rows(1, &[bad], None).unwrap_err().arg(), "offsets");
    }

    #[test]
    fn array_items() {
        let (b, off) = json_array_items(br#"["x\\","y\"]",{"a":[1,2]},null]"#).unwrap();
        assert_eq!(b, br#""x\\""y\"]"{"a":[1,2]}null"#.to_vec());
        assert_eq!(off, vec![0, 5, 11, 22, 26]);
        assert_eq!(json_array_items(b"[]").unwrap(), (vec![], vec![0]));
        for bad in [&b""[..], b"[", b"{}", b"[\"a]", b"[[1]", b"[1]]]"] {
            assert_eq!(json_array_items(bad).unwrap_err().arg(), "text", "{bad:?}");
        }
    }
}
