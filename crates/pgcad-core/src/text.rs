//! Text encoders of the exporters: many numbers written in one call.
//!
//! Python's `%`-formatting and `str.join` cost about a microsecond per number; the OBJ
//! and CityJSON writers print millions. These kernels write whole blocks of lines (or
//! JSON arrays) from flat arrays:
//!
//! * [`fixed_lines`]: rows of floats with a fixed number of decimals, digit for digit
//!   what C's (and Python's) `%.Nf` prints: the exact binary value correctly rounded,
//!   ties to even, `-` on negative values (also when they round to zero).
//! * [`index_records`]: OBJ-style records of index tuples (`f 1/2/3 4/5/6 ...`) with
//!   header lines (`g`, `usemtl`) between them.
//! * [`json_int_lists`]: nested JSON arrays of integers (CityJSON `boundaries`,
//!   semantic `values`) described by CSR offsets, one JSON text per outermost list.
//!   ([`json_int_lists_csr`]: the same texts in one buffer with CSR offsets.)
//! * [`json_objects`]: JSON objects of one row each from per-key member texts (CityJSON
//!   `attributes` from label columns).
//! * [`local_ids`]: ids renumbered per group (CityJSONSeq: every feature line numbers
//!   its own vertices), the renumbering those texts are written with.

use crate::error::{CoreError, Result};
use crate::validate;

/// Powers of ten exactly representable as `f64` (up to 10^22).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The most nesting levels [`json_int_lists`] takes (CityJSON needs five).
pub const MAX_LEVELS: usize = 16;

/// The largest `decimals` accepted by [`fixed_lines`].
pub const MAX_DECIMALS: usize = 17;

/// Append `x` with `decimals` digits after the point (C's `%.{decimals}f`).
///
/// The scaled value `|x| 10^d` is split exactly (`fma` gives the rounding error of the
/// product), so the rounding is that of the exact binary value, ties to even; values
/// too large for that (`|x| 10^d >= 2^52`) go through the standard library's exact
/// formatting.
fn push_fixed(out: &mut Vec<u8>, x: f64, decimals: usize, ibuf: &mut itoa::Buffer) {
    let a = x.abs();
    let p = POW10[decimals];
    let y = a * p;
    if y >= 4_503_599_627_370_496.0 {
        // 2^52: beyond exact integer arithmetic in f64
        use std::io::Write;
        let _ = write!(out, "{x:.decimals$}");
        return;
    }
    if x.is_sign_negative() {
        out.push(b'-');
    }
    let err = a.mul_add(p, -y); // a * p == y + err exactly
    let t = y.floor();
    let d = (y - t) - 0.5; // exact: multiples of ulp(y) in [-0.5, 0.5)
    let mut n = t as u64;
    if d > -err || (d == -err && n % 2 == 1) {
        n += 1;
    }
    if decimals == 0 {
        out.extend_from_slice(ibuf.format(n).as_bytes());
        return;
    }
    let scale = 10u64.pow(decimals as u32);
    out.extend_from_slice(ibuf.format(n / scale).as_bytes());
    out.push(b'.');
    let frac = ibuf.format(n % scale).as_bytes();
    out.resize(out.len() + decimals - frac.len(), b'0');
    out.extend_from_slice(frac);
}

/// Lines of `ncols` floats each: `prefix`, the values with `decimals` decimals
/// separated by single spaces, `\n` (`values` row after row).
///
/// # Errors
/// [`CoreError`] naming `values` when its length is not a multiple of `ncols` or a
/// value is not finite, `ncols` when it is 0, `decimals` above [`MAX_DECIMALS`].
///
/// # Examples
/// ```
/// let b = pgcad_core::text::fixed_lines(&[1.0, -0.25, 2.5e-7, 3.0], 2, 6, "v ").unwrap();
/// assert_eq!(b, b"v 1.000000 -0.250000\nv 0.000000 3.000000\n");
/// ```
pub fn fixed_lines(values: &[f64], ncols: usize, decimals: usize, prefix: &str) -> Result<Vec<u8>> {
    if ncols == 0 {
        return Err(CoreError::invalid("ncols", "must be at least 1"));
    }
    validate::at_most("decimals", decimals, MAX_DECIMALS)?;
    let rows = validate::tuples("values", values.len(), ncols)?;
    validate::finite("values", values)?;
    let mut out = Vec::with_capacity(rows * (prefix.len() + ncols * (decimals + 9)));
    let mut ibuf = itoa::Buffer::new();
    for row in values.chunks_exact(ncols) {
        out.extend_from_slice(prefix.as_bytes());
        for (j, &x) in row.iter().enumerate() {
            if j > 0 {
                out.push(b' ');
            }
            push_fixed(&mut out, x, decimals, &mut ibuf);
        }
        out.push(b'\n');
    }
    Ok(out)
}

/// OBJ-style index records with header lines between them.
///
/// Record `r` is `prefix` then its corners `offsets[r]..offsets[r + 1]` separated by
/// spaces, each corner its `fields` values joined by `/` (an empty field array, e.g. no
/// texture coordinates, leaves its place empty: `1//3`), then `\n`. `heads[k]` (one or
/// more lines, without the final `\n`) is written before record `head_at[k]`
/// (`head_at` non-decreasing, `<= ` the number of records: at the end).
///
/// # Errors
/// [`CoreError`] naming `offsets` (not CSR over the corners), `fields` (none, or one
/// of a length other than the corner count or 0, or all empty), `head_at` (decreasing,
/// out of range, or not one per head).
///
/// # Examples
/// ```
/// let b = pgcad_core::text::index_records(
///     "f ", &[0, 3], &[&[1, 2, 3], &[], &[7, 7, 7]], &["g a"], &[0]).unwrap();
/// assert_eq!(b, b"g a\nf 1//7 2//7 3//7\n");
/// ```
pub fn index_records(
    prefix: &str,
    offsets: &[usize],
    fields: &[&[i64]],
    heads: &[&str],
    head_at: &[usize],
) -> Result<Vec<u8>> {
    let Some(corners) = fields.iter().map(|f| f.len()).max() else {
        return Err(CoreError::invalid("fields", "no field arrays"));
    };
    if corners == 0 && fields.iter().all(|f| f.is_empty()) && offsets.last() != Some(&0) {
        return Err(CoreError::invalid("fields", "every field array is empty"));
    }
    if let Some(k) = fields
        .iter()
        .position(|f| !f.is_empty() && f.len() != corners)
    {
        return Err(CoreError::Length {
            arg: "fields",
            len: fields[k].len(),
            expected: format!("{corners} (one per corner) or 0, in field {k}"),
        });
    }
    let records = validate::csr("offsets", offsets, corners)?;
    validate::length("head_at", head_at.len(), heads.len(), "one per head")?;
    if let Some(i) = head_at.windows(2).position(|w| w[1] < w[0]) {
        return Err(CoreError::invalid(
            "head_at",
            format!("decreases at {}", i + 1),
        ));
    }
    validate::at_most("head_at", head_at.last().copied().unwrap_or(0), records)?;
    let mut out = Vec::with_capacity(corners * 8 * fields.len() + records * 4);
    let mut ibuf = itoa::Buffer::new();
    let mut h = 0;
    for r in 0..=records {
        while h < heads.len() && head_at[h] == r {
            out.extend_from_slice(heads[h].as_bytes());
            out.push(b'\n');
            h += 1;
        }
        if r == records {
            break;
        }
        out.extend_from_slice(prefix.as_bytes());
        for c in offsets[r]..offsets[r + 1] {
            if c > offsets[r] {
                out.push(b' ');
            }
            for (j, f) in fields.iter().enumerate() {
                if j > 0 {
                    out.push(b'/');
                }
                if let Some(&v) = f.get(c) {
                    out.extend_from_slice(ibuf.format(v).as_bytes());
                }
            }
        }
        out.push(b'\n');
    }
    Ok(out)
}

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

    fn fixed(x: f64, d: usize) -> String {
        let mut o = Vec::new();
        push_fixed(&mut o, x, d, &mut itoa::Buffer::new());
        String::from_utf8(o).unwrap()
    }

    #[test]
    fn fixed_matches_c_printf() {
        // exact binary values: 0.125 is a tie (to even), 0.1 is below 0.1, 2.675 below
        for (x, d, want) in [
            (0.125, 2, "0.12"),
            (0.375, 2, "0.38"),
            (2.675, 2, "2.67"),
            (1.005, 2, "1.00"),
            (0.5, 0, "0"),
            (1.5, 0, "2"),
            (-0.0, 3, "-0.000"),
            (-1e-9, 6, "-0.000000"),
            (123456.7890125, 6, "123456.789012"),
            (999.9999995, 6, "999.999999"),
            (9.9999999, 6, "10.000000"),
            (4_400_000.123_456_7, 6, "4400000.123457"),
            (1e20, 2, "100000000000000000000.00"),
            (-7.0, 0, "-7"),
        ] {
            assert_eq!(fixed(x, d), want, "{x} with {d} decimals");
        }
    }

    #[test]
    fn fixed_agrees_with_std_exact_formatting() {
        // std's `{:.N}` is exact (round half to even) too
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..200_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let x = f64::from_bits(s) % 1e7;
            if !x.is_finite() {
                continue;
            }
            for d in [0, 3, 6, 9] {
                assert_eq!(fixed(x, d), format!("{x:.d$}"), "{x:e} with {d}");
            }
            let y = (s % 20_000_000) as f64 / 1024.0 - 9765.625; // ties at few decimals
            assert_eq!(fixed(y, 3), format!("{y:.3}"), "{y}");
        }
    }

    #[test]
    fn fixed_lines_checks() {
        assert_eq!(fixed_lines(&[], 3, 6, "v ").unwrap(), b"");
        assert_eq!(fixed_lines(&[1.5], 1, 0, "").unwrap(), b"2\n");
        assert_eq!(
            fixed_lines(&[1.0, 2.0], 3, 6, "").unwrap_err().arg(),
            "values"
        );
        assert_eq!(
            fixed_lines(&[f64::NAN], 1, 6, "").unwrap_err().arg(),
            "values"
        );
        assert_eq!(fixed_lines(&[1.0], 0, 6, "").unwrap_err().arg(), "ncols");
        assert_eq!(
            fixed_lines(&[1.0], 1, 18, "").unwrap_err().arg(),
            "decimals"
        );
    }

    #[test]
    fn records_and_heads() {
        let b = index_records(
            "f ",
            &[0, 3, 5],
            &[&[1, 2, 3, 4, 5], &[9, 9, 9, 8, 8], &[1, 1, 1, 2, 2]],
            &["g x\nusemtl m", "usemtl n", "# end"],
            &[0, 1, 2],
        )
        .unwrap();
        let want = "g x\nusemtl m\nf 1/9/1 2/9/1 3/9/1\nusemtl n\nf 4/8/2 5/8/2\n# end\n";
        assert_eq!(String::from_utf8(b).unwrap(), want);
        assert_eq!(
            index_records("f ", &[0, 2], &[&[1]], &[], &[])
                .unwrap_err()
                .arg(),
            "offsets"
        );
        assert_eq!(
            index_records("f ", &[0, 1], &[&[1], &[1, 2]], &[], &[])
                .unwrap_err()
                .arg(),
            "fields"
        );
        assert_eq!(
            index_records("f ", &[0], &[], &[], &[]).unwrap_err().arg(),
            "fields"
        );
        assert_eq!(
            index_records("f ", &[0, 1], &[&[1]], &["a", "b"], &[1, 0])
                .unwrap_err()
                .arg(),
            "head_at"
        );
        assert_eq!(
            index_records("f ", &[0, 1], &[&[1]], &["a"], &[2])
                .unwrap_err()
                .arg(),
            "head_at"
        );
        assert_eq!(
            index_records("f ", &[0, 1], &[&[1]], &["a"], &[])
                .unwrap_err()
                .arg(),
            "head_at"
        );
    }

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
