//! The recess soup of the facade (`pgcad.ops.facade`): for every window or door pane of
//! a wall, its 8 points (the pane's corners P0..P3 on the wall, then Q0..Q3 pushed
//! back along the wall's normal), its reveals (a rectangle per pane side, the bottom
//! one left out for a door on the wall's bottom edge) and its back, with each face's
//! normal, area and centroid and its corners' points, in one pass and without a
//! temporary per step. The arithmetic is that of the numpy steps it replaces, operation
//! for operation, so the results are bitwise theirs.

use crate::buffers;
use crate::error::Result;
use crate::validate;

/// The 12 edges of a recess (pane points P0..P3 = 0..3, Q0..Q3 = 4..7) as point pairs,
/// sorted as `ring_edges` numbers them.
pub const EDGES: [[i64; 2]; 12] = [
    [0, 1],
    [0, 3],
    [0, 4],
    [1, 2],
    [1, 5],
    [2, 3],
    [2, 6],
    [3, 7],
    [4, 5],
    [4, 7],
    [5, 6],
    [6, 7],
];

/// Per ring of a recess (the reveals of sides 0..3, then the back): the edge (into
/// [`EDGES`]) of each of its 4 corners.
const CORNER_EDGES: [[i64; 4]; 5] = [
    [0, 4, 8, 2],
    [3, 6, 10, 4],
    [5, 7, 11, 6],
    [1, 2, 9, 7],
    [8, 10, 11, 9],
];

/// The faces of a recess soup (see [`recess_soup`]): reveals first, then one back per
/// pane.
pub struct RecessSoup {
    /// Unit normal of each face, flat `x, y, z` (`3 (r + n)`).
    pub normals: Vec<f64>,
    /// Area of each face (`r + n`).
    pub areas: Vec<f64>,
    /// Centroid of each face, flat `x, y, z` (`3 (r + n)`).
    pub centroids: Vec<f64>,
    /// The point (into the `8 n` points) of each face's 4 corners (`4 (r + n)`).
    pub corners: Vec<i64>,
    /// The distinct edges, flat point pairs (`2 e`: 12 per pane, 11 without its bottom
    /// reveal), numbered as `ring_edges` numbers the soup's edges (by point pair).
    pub edges: Vec<i64>,
    /// The edge of each face's 4 corners (`4 (r + n)`), from the corner to the next.
    pub corner_edges: Vec<i64>,
    /// The pane of each reveal (`r`).
    pub reveal_pane: Vec<i64>,
    /// The pane side of each reveal, 0 bottom, 1 right, 2 top, 3 left (`r`).
    pub reveal_side: Vec<i64>,
}

/// The recess soup of `n` panes, their points written into `points` (`24 n` values: pane
/// `i`'s P0..P3 then Q0..Q3).
///
/// * `frames`: flat `(k, 12)` wall frames: origin, x axis, y axis, normal.
/// * `wall`: the wall (frame) of each pane (`n`).
/// * `x0`, `x1`, `y0`, `y1`: each pane's rectangle in its wall's frame (`n` each); its
///   corners run `(x0, y0), (x1, y0), (x1, y1), (x0, y1)`.
/// * `depth`: how far each pane's back lies behind the wall (`n`).
/// * `no_bottom`: the panes without a bottom reveal (nonzero; `n`).
///
/// A point is `origin + u x + v y + 0 normal` (as `frame_points` computes it), its back
/// `P - depth normal`; a reveal of pane side `s` is the rectangle
/// `P[s], P[s+1], Q[s+1], Q[s]`, its vector area half the cross product of its
/// diagonals `(Q[s+1] - P[s]) x (Q[s] - P[s+1])`, its normal that over its length (at
/// least `1e-300`) and its centroid the mean of its corners; a back has the wall's
/// normal, the pane's area and the mean of the Q as centroid. A pane's edges are those
/// of its 8 points in [`EDGES`] order (P0-P1 missing without its bottom reveal).
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when an array's length
/// does not fit, a wall is not a frame of `frames` or a value is not finite.
#[allow(clippy::too_many_arguments)]
pub fn recess_soup(
    frames: &[f64],
    wall: &[i64],
    x0: &[f64],
    x1: &[f64],
    y0: &[f64],
    y1: &[f64],
    depth: &[f64],
    no_bottom: &[i64],
    points: &mut [f64],
) -> Result<RecessSoup> {
    let k = validate::tuples("frames", frames.len(), 12)?;
    let n = wall.len();
    validate::indices("wall", wall, k)?;
    let per_pane = [
        ("x0", x0),
        ("x1", x1),
        ("y0", y0),
        ("y1", y1),
        ("depth", depth),
    ];
    for (name, a) in per_pane {
        validate::length(name, a.len(), n, "one per pane")?;
    }
    validate::length("no_bottom", no_bottom.len(), n, "one per pane")?;
    validate::length("points", points.len(), 24 * n, "8 points per pane")?;
    validate::finite("frames", frames)?;
    for (name, a) in per_pane {
        validate::finite(name, a)?;
    }
    let nr = 4 * n - no_bottom.iter().filter(|&&b| b != 0).count();
    let nf = nr + n;
    let mut soup = RecessSoup {
        normals: buffers::filled(3 * nf, 0.0),
        areas: buffers::filled(nf, 0.0),
        centroids: buffers::filled(3 * nf, 0.0),
        corners: buffers::filled(4 * nf, 0),
        edges: buffers::with_capacity(2 * (nr + 8 * n)),
        corner_edges: buffers::filled(4 * nf, 0),
        reveal_pane: buffers::with_capacity(nr),
        reveal_side: buffers::with_capacity(nr),
    };
    let mut r = 0usize; // reveals so far
    let mut e0 = 0i64; // edges so far
    for i in 0..n {
        let nb = no_bottom[i] != 0;
        // pattern edge j of this pane is edge shift + j (P0-P1, j = 0, missing if nb)
        let shift = e0 - i64::from(nb);
        let b8 = 8 * i as i64;
        for (j, pair) in EDGES.iter().enumerate() {
            if j > 0 || !nb {
                soup.edges.extend_from_slice(&[b8 + pair[0], b8 + pair[1]]);
            }
        }
        e0 += if nb { 11 } else { 12 };
        let f = &frames[12 * wall[i] as usize..12 * wall[i] as usize + 12];
        let uv = [
            (x0[i], y0[i]),
            (x1[i], y0[i]),
            (x1[i], y1[i]),
            (x0[i], y1[i]),
        ];
        let dn = [depth[i] * f[9], depth[i] * f[10], depth[i] * f[11]];
        let pq = &mut points[24 * i..24 * i + 24];
        for (c, &(u, v)) in uv.iter().enumerate() {
            for a in 0..3 {
                let p = f[a] + u * f[3 + a] + v * f[6 + a] + 0.0 * f[9 + a];
                pq[3 * c + a] = p;
                pq[12 + 3 * c + a] = p - dn[a];
            }
        }
        let pt = |j: usize| [pq[3 * j], pq[3 * j + 1], pq[3 * j + 2]];
        let base = 8 * i as i64;
        for (s, side_edges) in CORNER_EDGES[..4].iter().enumerate() {
            if s == 0 && nb {
                continue;
            }
            let (i0, i1) = (s, (s + 1) % 4);
            let (p0, p1, q1, q0) = (pt(i0), pt(i1), pt(4 + i1), pt(4 + i0));
            let a = [q1[0] - p0[0], q1[1] - p0[1], q1[2] - p0[2]];
            let b = [q0[0] - p1[0], q0[1] - p1[1], q0[2] - p1[2]];
            let va = [
                0.5 * (a[1] * b[2] - a[2] * b[1]),
                0.5 * (a[2] * b[0] - a[0] * b[2]),
                0.5 * (a[0] * b[1] - a[1] * b[0]),
            ];
            // numpy's einsum("ij,ij->i") sums a row of 3 as (x0 x0 + x2 x2) + x1 x1
            let area = ((va[0] * va[0] + va[2] * va[2]) + va[1] * va[1]).sqrt();
            let len = if area.is_nan() {
                area
            } else {
                area.max(1e-300)
            };
            for c in 0..3 {
                soup.normals[3 * r + c] = va[c] / len;
                soup.centroids[3 * r + c] = 0.25 * (p0[c] + p1[c] + q1[c] + q0[c]);
            }
            soup.areas[r] = area;
            let (j0, j1) = (i0 as i64, i1 as i64);
            soup.corners[4 * r..4 * r + 4].copy_from_slice(&[
                base + j0,
                base + j1,
                base + 4 + j1,
                base + 4 + j0,
            ]);
            for (c, &e) in side_edges.iter().enumerate() {
                soup.corner_edges[4 * r + c] = shift + e;
            }
            soup.reveal_pane.push(i as i64);
            soup.reveal_side.push(s as i64);
            r += 1;
        }
        let b = nr + i;
        for c in 0..3 {
            soup.normals[3 * b + c] = f[9 + c];
            soup.centroids[3 * b + c] = 0.25 * (pq[12 + c] + pq[15 + c] + pq[18 + c] + pq[21 + c]);
        }
        soup.areas[b] = (x1[i] - x0[i]) * (y1[i] - y0[i]);
        soup.corners[4 * b..4 * b + 4].copy_from_slice(&[base + 4, base + 5, base + 6, base + 7]);
        for (c, &e) in CORNER_EDGES[4].iter().enumerate() {
            soup.corner_edges[4 * b + c] = shift + e;
        }
    }
    Ok(soup)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Vec<f64> {
        // a wall facing -y: origin (1, 2, 0), x along +x, y along +z, normal -y
        vec![1.0, 2.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0]
    }

    #[test]
    fn a_window_and_a_door() {
        let f = frame();
        let mut pts = vec![0.0; 48];
        let s = recess_soup(
            &f,
            &[0, 0],
            &[1.0, 4.0],
            &[2.0, 5.0],
            &[1.0, 0.0],
            &[2.5, 2.0],
            &[0.2, 0.3],
            &[0, 1],
            &mut pts,
        )
        .unwrap();
        assert_eq!(s.reveal_pane, vec![0, 0, 0, 0, 1, 1, 1]);
        assert_eq!(s.reveal_side, vec![0, 1, 2, 3, 1, 2, 3]);
        assert_eq!(s.areas.len(), 9);
        // the window's bottom reveal: 1 m wide, 0.2 m deep, facing up (+z)
        assert!((s.areas[0] - 0.2).abs() < 1e-12);
        assert!((s.normals[2] - 1.0).abs() < 1e-12);
        // the backs: the panes' areas, the wall's normal, behind it (+y)
        assert_eq!(s.areas[7], 1.5);
        assert_eq!(&s.normals[21..24], &[0.0, -1.0, 0.0]);
        assert!((s.centroids[22] - 2.2).abs() < 1e-12);
        assert_eq!(&s.corners[28..32], &[4, 5, 6, 7]);
        assert_eq!(&s.corners[32..36], &[12, 13, 14, 15]);
        // Q0 of the door: P0 pushed 0.3 m back (+y)
        assert_eq!(&pts[36..39], &[5.0, 2.3, 0.0]);
        // 12 edges of the window, 11 of the door (no P0-P1: its first is P0-P3)
        assert_eq!(s.edges.len(), 2 * 23);
        assert_eq!(&s.edges[24..26], &[8, 11]);
        // the door's first reveal (side 1) and back, numbered from its first edge (12)
        assert_eq!(&s.corner_edges[16..20], &[12 + 2, 12 + 5, 12 + 9, 12 + 3]);
        assert_eq!(&s.corner_edges[32..36], &[12 + 7, 12 + 9, 12 + 10, 12 + 8]);
    }

    #[test]
    fn bad_arguments_are_named() {
        let f = frame();
        let mut pts = vec![0.0; 24];
        let one = [0.0];
        let r = recess_soup(&f, &[1], &one, &one, &one, &one, &one, &[0], &mut pts);
        assert_eq!(r.err().unwrap().arg(), "wall");
        let r = recess_soup(&f, &[0], &one, &one, &one, &one, &one, &[0], &mut pts[..3]);
        assert_eq!(r.err().unwrap().arg(), "points");
    }
}
