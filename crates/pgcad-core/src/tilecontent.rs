//! One-pass kernels of a 3D Tiles content (a merged GLB): the corners' vertex
//! attributes gathered straight from per-vertex positions with each primitive's bounds,
//! and the `stringOffsets` of many STRING property columns, each in the narrowest
//! unsigned type that holds its offsets.

use crate::buffers;
use crate::error::{CoreError, Result};
use crate::validate;

/// The glTF vertex attributes and primitive bounds of mesh corners (see
/// [`gltf_placed_corners`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedCorners {
    /// `x - cx, z - cz, cy - y` of every corner, rounded to float32.
    pub positions: Vec<f32>,
    /// The normal of every corner's face turned Y-up the same way (no centre).
    pub normals: Vec<f32>,
    /// The node of every corner's face as float32 (exact below `2^24`).
    pub feature: Vec<f32>,
    /// `x, y, z` minimum of the (uncentred, float64) positions of each primitive.
    pub lo: Vec<f64>,
    /// `x, y, z` maximum of the positions of each primitive.
    pub hi: Vec<f64>,
    /// Whether every used position is finite (when false the other values are not
    /// meaningful).
    pub finite: bool,
}

/// glTF vertex attributes of mesh corners whose positions are rows of `pos` (`x, y, z`
/// per vertex, Z up): corner `c` is at `pos[corner_vertex[c]]`, moved by `-center` and
/// turned Y-up (`(x, y, z) -> (x, z, -y)`); the face normals `face_normals` of each
/// corner's face `corner_face` turned the same way; the node `face_node` of each
/// corner's face; and the float64 box of the positions of each primitive's corners
/// `prim_corners[p]..prim_corners[p + 1]` (CSR offsets; an empty primitive has an
/// infinite, inverted box). Values are computed in float64 and rounded once to float32,
/// as `pgcad_core::exportmesh::gltf_corners` does on the gathered positions.
///
/// # Errors
/// [`CoreError`] naming the argument when an array has the wrong length, a vertex or
/// face is out of range, or `prim_corners` is not CSR over the corners. A non-finite
/// used position is not an error: `finite` is false.
///
/// # Examples
/// ```
/// use pgcad_core::tilecontent::gltf_placed_corners;
/// let pos = [0.0, 0.0, 0.0, 2.0, 4.0, 1.0];
/// let g = gltf_placed_corners(&pos, &[1, 0], &[1.0, 1.0, 0.0], &[0.0, 0.0, 1.0], &[0, 0],
///                             &[7], &[0, 2]).unwrap();
/// assert_eq!(g.positions, vec![1.0, 1.0, -3.0, -1.0, 0.0, 1.0]);
/// assert_eq!((g.lo, g.hi, g.finite), (vec![0.0, 0.0, 0.0], vec![2.0, 4.0, 1.0], true));
/// assert_eq!(g.feature, vec![7.0, 7.0]);
/// ```
pub fn gltf_placed_corners(
    pos: &[f64],
    corner_vertex: &[i64],
    center: &[f64],
    face_normals: &[f64],
    corner_face: &[i64],
    face_node: &[i64],
    prim_corners: &[usize],
) -> Result<PlacedCorners> {
    let nv = validate::tuples("pos", pos.len(), 3)?;
    let nc = corner_vertex.len();
    validate::indices("corner_vertex", corner_vertex, nv)?;
    validate::length("center", center.len(), 3, "x, y, z")?;
    let nf = validate::tuples("face_normals", face_normals.len(), 3)?;
    validate::length("corner_face", corner_face.len(), nc, "one per corner")?;
    validate::length("face_node", face_node.len(), nf, "one per face")?;
    validate::indices("corner_face", corner_face, nf)?;
    let n_prim = validate::csr("prim_corners", prim_corners, nc)?;
    let (cx, cy, cz) = (center[0], center[1], center[2]);
    let mut positions: Vec<f32> = buffers::with_capacity(3 * nc);
    let mut lo = vec![f64::INFINITY; 3 * n_prim];
    let mut hi = vec![f64::NEG_INFINITY; 3 * n_prim];
    let mut finite = true;
    for p in 0..n_prim {
        let (mut l, mut h) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &v in &corner_vertex[prim_corners[p]..prim_corners[p + 1]] {
            let at = 3 * v as usize;
            let q = [pos[at], pos[at + 1], pos[at + 2]];
            finite &= q.iter().all(|x| x.is_finite());
            for d in 0..3 {
                l[d] = l[d].min(q[d]);
                h[d] = h[d].max(q[d]);
            }
            positions.extend_from_slice(&[
                (q[0] - cx) as f32,
                (q[2] - cz) as f32,
                (cy - q[1]) as f32,
            ]);
        }
        lo[3 * p..3 * p + 3].copy_from_slice(&l);
        hi[3 * p..3 * p + 3].copy_from_slice(&h);
    }
    let (normals, feature) =
        crate::exportmesh::corner_normals(face_normals, corner_face, face_node);
    Ok(PlacedCorners {
        positions,
        normals,
        feature,
        lo,
        hi,
        finite,
    })
}

/// Planar texture coordinates of corners, written into `uv` (`u, v` per corner): every
/// corner `i` whose face's slot `face_slot[corner_face[i]]` is not negative gets
/// `d . x_axis[slot]`, `d . y_axis[slot]` with `d = corner[i] - origin[slot]`
/// (`corner`, `origin` and the axes `x, y, z` per row), each dot product summed left
/// to right as numpy's `einsum("ij,ij->i")` does on three components (bitwise the same
/// values); the other corners are left as they are.
///
/// # Errors
/// [`CoreError`] naming the argument when an array has the wrong length or a face or
/// slot is out of range.
///
/// # Examples
/// ```
/// use pgcad_core::tilecontent::planar_corner_uvs_into;
/// let mut uv = vec![9.0; 4];
/// let corner = [1.0, 2.0, 0.0, 5.0, 5.0, 5.0];
/// planar_corner_uvs_into(&mut uv, &corner, &[0, 1], &[-1, 0], &[1.0, 1.0, 1.0],
///                        &[1.0, 0.0, 0.0], &[0.0, 0.0, 1.0]).unwrap();
/// assert_eq!(uv, vec![9.0, 9.0, 4.0, 4.0]);
/// ```
pub fn planar_corner_uvs_into(
    uv: &mut [f64],
    corner: &[f64],
    corner_face: &[i64],
    face_slot: &[i64],
    origin: &[f64],
    x_axis: &[f64],
    y_axis: &[f64],
) -> Result<()> {
    let nc = validate::tuples("corner", corner.len(), 3)?;
    validate::length("uv", uv.len(), 2 * nc, "2 per corner")?;
    validate::length("corner_face", corner_face.len(), nc, "one per corner")?;
    validate::indices("corner_face", corner_face, face_slot.len())?;
    let ns = validate::tuples("origin", origin.len(), 3)?;
    validate::length("x_axis", x_axis.len(), 3 * ns, "3 per slot")?;
    validate::length("y_axis", y_axis.len(), 3 * ns, "3 per slot")?;
    if let Some(at) = face_slot.iter().position(|&s| s >= ns as i64) {
        return Err(CoreError::Index {
            arg: "face_slot",
            at,
            value: face_slot[at],
            bound: ns,
        });
    }
    for (i, &f) in corner_face.iter().enumerate() {
        let s = face_slot[f as usize];
        if s < 0 {
            continue;
        }
        let (a, c) = (3 * s as usize, 3 * i);
        let d = [
            corner[c] - origin[a],
            corner[c + 1] - origin[a + 1],
            corner[c + 2] - origin[a + 2],
        ];
        let (x, y) = (&x_axis[a..a + 3], &y_axis[a..a + 3]);
        uv[2 * i] = d[0] * x[0] + d[1] * x[1] + d[2] * x[2];
        uv[2 * i + 1] = d[0] * y[0] + d[1] * y[1] + d[2] * y[2];
    }
    Ok(())
}

/// The `stringOffsets` of many STRING columns (see [`narrow_string_offsets`]).
#[derive(Debug, Clone, PartialEq)]
pub struct NarrowOffsets {
    /// Every column's `n + 1` offsets, little-endian, one column after the other, each
    /// starting at a multiple of 8 bytes.
    pub data: Vec<u8>,
    /// Byte offset of each column's offsets in `data`, `m + 1` (the last: its length).
    pub start: Vec<i64>,
    /// Bytes per offset of each column: 1 (total text below 2^8), 2 (below 2^16) or 4.
    pub width: Vec<u8>,
}

/// Largest table [`narrow_string_offsets`] fills (offsets over all columns).
const MAX_OFFSETS: usize = 1 << 34;

/// The `stringOffsets` of `m = counts.len()` STRING columns of `n` rows, each in the
/// narrowest of `UINT8`, `UINT16`, `UINT32` that holds its total text length.
///
/// Column `j` holds the next `counts[j]` texts; text `t` (byte range
/// `bounds[t]..bounds[t + 1]` of the texts one after the other) is its value at row
/// `rows[t]` (increasing within a column). Offset `i` of a column is the byte length of
/// its values at rows `< i` (absent rows are empty); a total of `2^32` or more is
/// truncated to 32 bits (the caller checks each column's total).
///
/// # Errors
/// [`CoreError`] naming the argument when `counts` do not add up to the texts, `bounds`
/// is not one longer or decreases, a row is out of `0..n` or does not increase within
/// its column, or the table is too large.
///
/// # Examples
/// ```
/// // column 0: "ab" at row 1; column 1: "c" at 0 and "de" at 2 (3 rows)
/// use pgcad_core::tilecontent::narrow_string_offsets;
/// let o = narrow_string_offsets(&[1, 0, 2], &[0, 2, 3, 5], &[1, 2], 3).unwrap();
/// assert_eq!((o.start, o.width), (vec![0, 8, 12], vec![1, 1]));
/// assert_eq!(o.data, vec![0, 0, 2, 2, 0, 0, 0, 0, 0, 1, 1, 3]);
/// ```
pub fn narrow_string_offsets(
    rows: &[i64],
    bounds: &[i64],
    counts: &[i64],
    n: usize,
) -> Result<NarrowOffsets> {
    let m = crate::labeltext::check_string_columns(rows, bounds, counts, n, MAX_OFFSETS)?;
    // each column's width from its total, then the layout
    let mut width = Vec::with_capacity(m);
    let mut start = Vec::with_capacity(m + 1);
    let (mut s, mut at) = (0usize, 0usize);
    for &c in counts {
        let total = (bounds[s + c as usize] - bounds[s]) as u64;
        let w: u8 = if total < 1 << 8 {
            1
        } else if total < 1 << 16 {
            2
        } else {
            4
        };
        width.push(w);
        start.push(at as i64);
        at += (n + 1) * w as usize;
        at = at.div_ceil(8) * 8;
        s += c as usize;
    }
    let end = start.last().map_or(0, |&a| {
        a as usize + (n + 1) * *width.last().unwrap_or(&1) as usize
    });
    start.push(end as i64);
    let mut data = buffers::filled(end, 0u8);
    let mut s = 0usize;
    for (j, &c) in counts.iter().enumerate() {
        let a = start[j] as usize;
        let w = width[j] as usize;
        let col = &mut data[a..a + (n + 1) * w];
        let first = s;
        let mut next = 0usize; // first offset not yet written
        for t in s..s + c as usize {
            let r = rows[t] as usize;
            if r < next {
                return Err(CoreError::invalid("rows", format!("not increasing at {t}")));
            }
            let cur = (bounds[t] - bounds[first]) as u64 as u32;
            fill(col, w, next, r + 1, cur);
            next = r + 1;
        }
        s += c as usize;
        fill(
            col,
            w,
            next,
            n + 1,
            (bounds[s] - bounds[first]) as u64 as u32,
        );
    }
    Ok(NarrowOffsets { data, start, width })
}

/// Offsets `a..b` of a column of `w`-byte offsets set to `v` (little-endian).
fn fill(col: &mut [u8], w: usize, a: usize, b: usize, v: u32) {
    if a >= b {
        return;
    }
    let span = &mut col[a * w..b * w];
    match w {
        1 => span.fill(v as u8),
        2 => {
            let bytes = (v as u16).to_le_bytes();
            for o in span.chunks_exact_mut(2) {
                o.copy_from_slice(&bytes);
            }
        }
        _ => {
            let bytes = v.to_le_bytes();
            for o in span.chunks_exact_mut(4) {
                o.copy_from_slice(&bytes);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exportmesh::gltf_corners;
    use crate::labeltext::string_offsets;

    #[test]
    fn corners_as_the_gathered_kernel() {
        let pos = [1.5, -2.0, 3.0, 4.0, 5.0, -6.25, 0.1, 0.2, 0.3];
        let cv = [2, 0, 1, 1, 2];
        let gathered: Vec<f64> = cv
            .iter()
            .flat_map(|&v| pos[3 * v as usize..3 * v as usize + 3].to_vec())
            .collect();
        let (c, fnorm, cf, fnode) = (
            [0.5, 1.0, -1.0],
            [0.0, -0.0, 1.0, 1.0, 0.0, 0.0],
            [0, 0, 1, 1, 1],
            [3, 9],
        );
        let want = gltf_corners(&gathered, &c, &fnorm, &cf, &fnode).unwrap();
        let got = gltf_placed_corners(&pos, &cv, &c, &fnorm, &cf, &fnode, &[0, 2, 5]).unwrap();
        assert_eq!(
            (want.positions, want.normals, want.feature),
            (got.positions, got.normals, got.feature)
        );
        assert_eq!(got.lo, vec![0.1, -2.0, 0.3, 0.1, 0.2, -6.25]);
        assert_eq!(got.hi, vec![1.5, 0.2, 3.0, 4.0, 5.0, 0.3]);
        assert!(got.finite);
        let bad = [f64::NAN, 0.0, 0.0, 4.0, 5.0, -6.25, 0.1, 0.2, 0.3];
        assert!(
            !gltf_placed_corners(&bad, &cv, &c, &fnorm, &cf, &fnode, &[0, 2, 5])
                .unwrap()
                .finite
        );
        assert!(gltf_placed_corners(&pos, &[3], &c, &fnorm, &[0], &fnode, &[0, 1]).is_err());
        assert!(gltf_placed_corners(&pos, &cv, &c, &fnorm, &cf, &fnode, &[0, 2]).is_err());
    }

    #[test]
    fn planar_uvs_of_the_slotted_faces_only() {
        let mut uv = vec![7.0; 6];
        let corner = [1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 2.0, 0.0, 1.0];
        let (o, x, y) = ([1.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.6, 0.0, 0.8]);
        planar_corner_uvs_into(&mut uv, &corner, &[1, 0, 1], &[-1, 0], &o, &x, &y).unwrap();
        assert_eq!(uv, vec![2.0, 0.0 * 0.6 + 2.0 * 0.8, 7.0, 7.0, 0.0, 0.6]);
        assert!(
            planar_corner_uvs_into(&mut uv, &corner, &[1, 0, 2], &[-1, 0], &o, &x, &y).is_err()
        );
        assert!(
            planar_corner_uvs_into(&mut uv, &corner, &[1, 0, 1], &[-1, 1], &o, &x, &y).is_err()
        );
        assert!(
            planar_corner_uvs_into(&mut uv[..4], &corner, &[1, 0, 1], &[0, 0], &o, &x, &y).is_err()
        );
    }

    #[test]
    fn offsets_as_the_wide_kernel() {
        // column 0: 300 bytes at rows 1 and 3; column 1: 2 bytes at row 0; column 2: none
        let (rows, bounds, counts, n) = ([1, 3, 0], [0, 100, 300, 302], [2, 1, 0], 5);
        let wide = string_offsets(&rows, &bounds, &counts, n).unwrap();
        let o = narrow_string_offsets(&rows, &bounds, &counts, n).unwrap();
        assert_eq!(o.width, vec![2, 1, 1]);
        assert_eq!(o.start, vec![0, 16, 24, 30]);
        for j in 0..3 {
            let (a, w) = (o.start[j] as usize, o.width[j] as usize);
            let got: Vec<u32> = (0..=n)
                .map(|i| {
                    let mut b = [0u8; 4];
                    b[..w].copy_from_slice(&o.data[a + i * w..a + (i + 1) * w]);
                    u32::from_le_bytes(b)
                })
                .collect();
            assert_eq!(got, wide[j * (n + 1)..(j + 1) * (n + 1)].to_vec());
        }
        assert!(narrow_string_offsets(&[3, 1], &[0, 1, 2], &[2], 5).is_err());
        assert!(narrow_string_offsets(&[9], &[0, 1], &[1], 5).is_err());
    }
}
