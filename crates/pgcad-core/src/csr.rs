//! Gathers of CSR rows: the walks (shells -> faces, faces -> wires -> vertices) every
//! array service starts with, in one pass each instead of numpy's chain of temporaries.
//!
//! Only the offsets of the rows gathered are read and checked, so a gather of a few rows
//! from a large model costs what it gathers, not the size of the model.

use crate::buffers;
use crate::error::{CoreError, Result};

/// Start and end of row `r` (at position `at` of the query) of CSR `offsets` into `len`
/// values, checked: `rows` names the query, `offs` the offsets.
pub(crate) fn row(
    (rows, offs): (&'static str, &'static str),
    offsets: &[i64],
    len: usize,
    r: i64,
    at: usize,
) -> Result<(usize, usize)> {
    let n = offsets.len().saturating_sub(1);
    if r < 0 || r as usize >= n {
        return Err(CoreError::Index {
            arg: rows,
            at,
            value: r,
            bound: n,
        });
    }
    let (a, b) = (offsets[r as usize], offsets[r as usize + 1]);
    if a < 0 || b < a || b as usize > len {
        return Err(CoreError::offsets(
            offs,
            format!("row {r} spans {a}..{b}, outside 0..{len} or reversed"),
        ));
    }
    Ok((a as usize, b as usize))
}

/// The spans of `rows` in (`offsets`, `len` values) and their total length.
fn spans(
    names: (&'static str, &'static str),
    offsets: &[i64],
    len: usize,
    rows: &[i64],
) -> Result<(Vec<(usize, usize)>, usize)> {
    let mut total = 0usize;
    let mut out = Vec::with_capacity(rows.len());
    for (at, &r) in rows.iter().enumerate() {
        let span = row(names, offsets, len, r, at)?;
        total += span.1 - span.0;
        out.push(span);
    }
    Ok((out, total))
}

/// Concatenate the rows `rows` (repeats allowed) of the CSR array (`offsets`,
/// `values`); also, per gathered value, the position in `rows` of its row.
///
/// # Errors
/// [`CoreError`] naming `rows` when a row is out of range, or `offsets` when a gathered
/// row's offsets are negative, reversed or beyond `values`.
pub fn gather(offsets: &[i64], values: &[i64], rows: &[i64]) -> Result<(Vec<i64>, Vec<i64>)> {
    gather_wide(offsets, values, 1, rows)
}

/// [`gather`] of a CSR array whose items are `width` values each (points as pairs:
/// `values` holds `width` per item the offsets count), the owner once per item.
pub(crate) fn gather_wide(
    offsets: &[i64],
    values: &[i64],
    width: usize,
    rows: &[i64],
) -> Result<(Vec<i64>, Vec<i64>)> {
    let (spans, total) = spans(("rows", "offsets"), offsets, values.len() / width, rows)?;
    let mut out = buffers::with_capacity(width * total);
    let mut owner = buffers::with_capacity(total);
    for (i, &(a, b)) in spans.iter().enumerate() {
        out.extend_from_slice(&values[width * a..width * b]);
        owner.extend(std::iter::repeat_n(i as i64, b - a));
    }
    Ok((out, owner))
}

/// The ring corners of faces, flattened: face `f`'s wires are
/// `f_w[f_woff[f]..f_woff[f + 1]]` (outer first), wire `w`'s vertices
/// `w_v[w_voff[w]..w_voff[w + 1]]`.
///
/// Returns `(verts, ring_lengths, ring_face, ring_number)`: the vertex of every corner
/// ring by ring, the corners per ring, the position in `faces` of each ring's face and
/// 0 for an outer ring, `k` for the `k`-th hole.
///
/// # Errors
/// As [`gather`], naming `faces` / `f_woff` for the first level and `f_w` (a wire id
/// out of range) / `w_voff` for the second.
pub fn face_rings(
    f_woff: &[i64],
    f_w: &[i64],
    w_voff: &[i64],
    w_v: &[i64],
    faces: &[i64],
) -> Result<RingCorners> {
    let (face_spans, n_rings) = spans(("faces", "f_woff"), f_woff, f_w.len(), faces)?;
    let mut ring_len = Vec::with_capacity(n_rings);
    let mut ring_face = Vec::with_capacity(n_rings);
    let mut ring_number = Vec::with_capacity(n_rings);
    let mut wire_spans = Vec::with_capacity(n_rings);
    let mut total = 0usize;
    for (i, &(a, b)) in face_spans.iter().enumerate() {
        for (k, &w) in f_w[a..b].iter().enumerate() {
            let (s, e) = row(("f_w", "w_voff"), w_voff, w_v.len(), w, a + k)?;
            wire_spans.push((s, e));
            ring_len.push((e - s) as i64);
            ring_face.push(i as i64);
            ring_number.push(k as i64);
            total += e - s;
        }
    }
    let mut verts = buffers::with_capacity(total);
    for &(s, e) in &wire_spans {
        verts.extend_from_slice(&w_v[s..e]);
    }
    Ok(RingCorners {
        verts,
        ring_len,
        ring_face,
        ring_number,
    })
}

/// The result of [`face_rings`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RingCorners {
    /// Vertex of every corner, ring by ring.
    pub verts: Vec<i64>,
    /// Corners per ring.
    pub ring_len: Vec<i64>,
    /// Position in the queried faces of each ring's face.
    pub ring_face: Vec<i64>,
    /// 0 for an outer ring, `k` for the `k`-th hole.
    pub ring_number: Vec<i64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gathers_rows_with_repeats() {
        let off = [0, 2, 5, 5];
        let val = [10, 11, 20, 21, 22];
        let (g, o) = gather(&off, &val, &[1, 0, 2, 1]).unwrap();
        assert_eq!(g, vec![20, 21, 22, 10, 11, 20, 21, 22]);
        assert_eq!(o, vec![0, 0, 0, 1, 1, 3, 3, 3]);
        assert_eq!(gather(&off, &val, &[]).unwrap(), (vec![], vec![]));
    }

    #[test]
    fn refuses_bad_rows_and_offsets() {
        let val = [1, 2, 3];
        let e = gather(&[0, 2, 3], &val, &[0, 2]).unwrap_err();
        assert_eq!(e.arg(), "rows");
        assert!(e.to_string().contains('2'));
        assert_eq!(gather(&[0, 2, 3], &val, &[-1]).unwrap_err().arg(), "rows");
        assert_eq!(gather(&[0, 5, 3], &val, &[0]).unwrap_err().arg(), "offsets");
        assert_eq!(gather(&[0, 2, 1], &val, &[1]).unwrap_err().arg(), "offsets");
        assert_eq!(
            gather(&[-1, 2, 3], &val, &[0]).unwrap_err().arg(),
            "offsets"
        );
        assert!(gather(&[], &val, &[0]).is_err());
        // an untouched malformed row is not read
        assert!(gather(&[0, 1, 9], &val, &[0]).is_ok());
    }

    #[test]
    fn walks_faces_to_corners() {
        // face 0: wire 0 (3 corners); face 1: wires 1 (4) and 2 (3, a hole)
        let f_woff = [0, 1, 3];
        let f_w = [0, 1, 2];
        let w_voff = [0, 3, 7, 10];
        let w_v: Vec<i64> = (100..110).collect();
        let r = face_rings(&f_woff, &f_w, &w_voff, &w_v, &[1, 0]).unwrap();
        assert_eq!(
            r.verts,
            vec![103, 104, 105, 106, 107, 108, 109, 100, 101, 102]
        );
        assert_eq!(r.ring_len, vec![4, 3, 3]);
        assert_eq!(r.ring_face, vec![0, 0, 1]);
        assert_eq!(r.ring_number, vec![0, 1, 0]);
        assert_eq!(
            face_rings(&f_woff, &[0, 1, 7], &w_voff, &w_v, &[1])
                .unwrap_err()
                .arg(),
            "f_w"
        );
        assert_eq!(
            face_rings(&f_woff, &f_w, &[0, 3, 2, 10], &w_v, &[1])
                .unwrap_err()
                .arg(),
            "w_voff"
        );
        assert_eq!(
            face_rings(&f_woff, &f_w, &w_voff, &w_v, &[2])
                .unwrap_err()
                .arg(),
            "faces"
        );
    }
}
