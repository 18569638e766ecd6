//! Batch kernels of the roof construction (`pgcad.ops.roof`): band splitting of skeleton
//! faces, welding of near points, validation of closed polyhedra and edge topology.
//!
//! Every function works on flat arrays: points as interleaved `x, y, z` (or `x, y, t`),
//! polygons as rings of point ids in CSR form (`corners`, `ring_offsets`), and, where
//! faces may have holes, CSR offsets of each face's rings (`face_rings`).

pub mod shells;

pub use shells::{
    check_polyhedra, ring_edges, roof_edge_kinds, PolyhedraCheck, RingEdges, RoofEdgeKinds,
    EDGE_BREAK, EDGE_EAVE, EDGE_HIP, EDGE_RAKE, EDGE_RIDGE, EDGE_SEAM, EDGE_VALLEY, PART_BOTTOM,
    PART_FLAT, PART_GABLE, PART_SLOPE, PART_WALL,
};

use crate::error::{CoreError, Result};
use crate::validate;

/// The corner after `c` in its ring `c0..c1`.
#[inline]
pub(crate) fn next(c: usize, c0: usize, c1: usize) -> usize {
    if c + 1 == c1 {
        c0
    } else {
        c + 1
    }
}

/// Pieces of polygons split along level lines of their third coordinate.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Bands {
    /// New points (the crossings of ring edges and levels), interleaved `x, y, t`.
    pub points: Vec<f64>,
    /// The ring that created each new point.
    pub point_ring: Vec<usize>,
    /// Point ids of every piece's corners (existing points first, new ones numbered
    /// from the number of input points on).
    pub corners: Vec<i64>,
    /// CSR offsets of the pieces into `corners`.
    pub offsets: Vec<usize>,
    /// The input ring of each piece.
    pub source: Vec<usize>,
}

/// Split rings along the level lines `t = level` of their points' third coordinate.
///
/// * `pts`: interleaved `x, y, t` of the points.
/// * `corners`, `ring_offsets`: the rings (CSR); every ring's `t` must rise and fall at
///   most once along it (cyclically), so that a level cuts it in one segment at most.
/// * `ring_row`: the row of `levels` of each ring (its roof).
/// * `levels`: `m` increasing levels per row, row after row.
///
/// Each ring is cut into one piece per band between consecutive levels (below the first
/// and above the last included): the ring's corners whose `t` lies in the band, with the
/// crossing points inserted in order (a Sutherland-Hodgman clip by the band's slab). A
/// point within `1e-9 max(|level|, 1)` of a level lies on it (it is a corner of both
/// pieces and no crossing is made). Pieces with fewer than three corners, or with no
/// point strictly inside their band, are dropped. Crossing points are shared by the rings
/// that share the edge (keyed by the edge's two point ids and the level) and interpolated
/// along the edge from its lower point id, so neighbouring pieces stay watertight. Pieces
/// come ring by ring, bands bottom up; each starts at its first corner in ring order.
pub fn band_split(
    pts: &[f64],
    corners: &[i64],
    ring_offsets: &[usize],
    ring_row: &[i64],
    levels: &[f64],
    m: usize,
) -> Result<Bands> {
    let n_points = validate::tuples("pts", pts.len(), 3)?;
    let nr = validate::csr("ring_offsets", ring_offsets, corners.len())?;
    shells::check_ids(corners, n_points, "pts")?;
    validate::fits_u32("pts", n_points)?;
    validate::length("ring_row", ring_row.len(), nr, "one per ring")?;
    let rows = match m {
        0 if levels.is_empty() => 0,
        0 => {
            return Err(CoreError::invalid(
                "m",
                "0 levels per row, but levels are given",
            ))
        }
        _ => validate::tuples("levels", levels.len(), m)?,
    };
    if m > 0 {
        validate::indices("ring_row", ring_row, rows)?;
    }
    validate::finite_points("pts", pts, 3, corners)?;
    validate::finite("levels", levels)?;
    if let Some(i) = (1..levels.len()).find(|&i| i % m != 0 && levels[i] < levels[i - 1]) {
        return Err(CoreError::invalid(
            "levels",
            format!("row {} decreases at {}", i / m, i % m),
        ));
    }
    let mut out = Bands {
        offsets: vec![0],
        ..Bands::default()
    };
    // the crossings of an edge are made once, by the first ring that uses it: `first[e]`
    // is the id of the first, in increasing level order (`usize::MAX`: none made yet)
    let (edge_points, corner_edge, _) = shells::edge_index(corners, ring_offsets, n_points);
    let mut first = vec![usize::MAX; edge_points.len() / 2];
    let mut edge_row = vec![usize::MAX; edge_points.len() / 2];
    drop(edge_points);
    // the refined ring: (point id, t) with the crossings inserted
    let mut refined: Vec<(usize, f64)> = Vec::new();
    // (with no rings, `m` need not be backed by levels: allocate nothing for it)
    let mw = if nr > 0 { m } else { 0 };
    let mut crossed: Vec<usize> = Vec::with_capacity(mw);
    let mut eps = vec![0.0f64; mw];
    for r in 0..nr {
        let (c0, c1) = (ring_offsets[r], ring_offsets[r + 1]);
        let row = ring_row[r] as usize;
        let lv = &levels[row * m..row * m + m];
        for (e, l) in eps.iter_mut().zip(lv) {
            *e = 1e-9 * l.abs().max(1.0);
        }
        refined.clear();
        for c in c0..c1 {
            let (a, b) = (corners[c] as usize, corners[next(c, c0, c1)] as usize);
            let (ta, tb) = (pts[3 * a + 2], pts[3 * b + 2]);
            refined.push((a, ta));
            let (lo, hi) = (a.min(b), a.max(b));
            let (tl, th) = (pts[3 * lo + 2], pts[3 * hi + 2]);
            let (tmin, tmax) = (tl.min(th), tl.max(th));
            crossed.clear();
            crossed.extend((0..m).filter(|&j| tmin < lv[j] - eps[j] && tmax > lv[j] + eps[j]));
            if a == b || crossed.is_empty() {
                continue;
            }
            let e = corner_edge[c] as usize;
            if first[e] == usize::MAX || edge_row[e] != row {
                // new crossings (a second row on one edge only with malformed rows)
                first[e] = n_points + out.point_ring.len();
                edge_row[e] = row;
                let (p, q) = (&pts[3 * lo..3 * lo + 3], &pts[3 * hi..3 * hi + 3]);
                for &j in &crossed {
                    let lam = (lv[j] - p[2]) / (q[2] - p[2]);
                    out.points.extend_from_slice(&[
                        p[0] + lam * (q[0] - p[0]),
                        p[1] + lam * (q[1] - p[1]),
                        lv[j],
                    ]);
                    out.point_ring.push(r);
                }
            }
            let n = crossed.len();
            for k in 0..n {
                let i = if ta < tb { k } else { n - 1 - k };
                refined.push((first[e] + i, lv[crossed[i]]));
            }
        }
        for band in 0..=m {
            let (lo, elo) = if band == 0 {
                (f64::NEG_INFINITY, 0.0)
            } else {
                (lv[band - 1], eps[band - 1])
            };
            let (hi, ehi) = if band == m {
                (f64::INFINITY, 0.0)
            } else {
                (lv[band], eps[band])
            };
            let start = out.corners.len();
            let (mut below_hi, mut above_lo) = (false, false);
            for &(id, t) in &refined {
                if t >= lo - elo && t <= hi + ehi {
                    out.corners.push(id as i64);
                    below_hi |= t < hi - ehi;
                    above_lo |= t > lo + elo;
                }
            }
            if out.corners.len() - start >= 3 && below_hi && above_lo {
                out.offsets.push(out.corners.len());
                out.source.push(r);
            } else {
                out.corners.truncate(start);
            }
        }
    }
    Ok(out)
}

/// Cluster labels of points: points of one group closer than `r` of the first (in every
/// coordinate) are joined, transitively; each point gets the smallest index of its
/// cluster.
///
/// * `pts`: interleaved `x, y, z`; `group`: a group id per point (points of different
///   groups are never joined, points of a negative group never); `r`: a radius per point
///   (the same within a group).
pub fn weld_clusters(pts: &[f64], group: &[i64], r: &[f64]) -> Result<Vec<i64>> {
    let n = validate::tuples("pts", pts.len(), 3)?;
    validate::length("group", group.len(), n, "one per point")?;
    validate::length("r", r.len(), n, "one per point")?;
    validate::finite("pts", pts)?;
    validate::finite("r", r)?;
    if let Some(i) = r.iter().position(|&x| x < 0.0) {
        return Err(CoreError::invalid(
            "r",
            format!("r[{i}] = {} is negative", r[i]),
        ));
    }
    // bucket the points by group (negative groups: never joined), then sort each bucket
    // by x (a few dozen points each); sparse group ids are renumbered first, so the
    // buckets never outnumber the points
    let ng = group.iter().map(|&g| g.max(-1) + 1).max().unwrap_or(0) as usize;
    let dense: Vec<i64>;
    let group = if ng <= 4 * n + 1024 {
        group
    } else {
        let mut ids: Vec<i64> = group.iter().copied().filter(|&g| g >= 0).collect();
        ids.sort_unstable();
        ids.dedup();
        dense = group
            .iter()
            .map(|&g| {
                if g < 0 {
                    -1
                } else {
                    ids.binary_search(&g).unwrap_or(0) as i64
                }
            })
            .collect();
        &dense
    };
    let ng = group.iter().map(|&g| g.max(-1) + 1).max().unwrap_or(0) as usize;
    let mut start = vec![0usize; ng + 1];
    for &g in group {
        if g >= 0 {
            start[g as usize + 1] += 1;
        }
    }
    for g in 0..ng {
        start[g + 1] += start[g];
    }
    let mut fill = start.clone();
    let mut order = vec![0usize; start[ng]];
    for (i, &g) in group.iter().enumerate() {
        if g >= 0 {
            order[fill[g as usize]] = i;
            fill[g as usize] += 1;
        }
    }
    for g in 0..ng {
        order[start[g]..start[g + 1]]
            .sort_unstable_by(|&i, &j| pts[3 * i].total_cmp(&pts[3 * j]).then(i.cmp(&j)));
    }
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (s, &i) in order.iter().enumerate() {
        let ri = r[i];
        for &j in &order[s + 1..] {
            if group[j] != group[i] || pts[3 * j] - pts[3 * i] >= ri {
                break;
            }
            if (pts[3 * j + 1] - pts[3 * i + 1]).abs() < ri
                && (pts[3 * j + 2] - pts[3 * i + 2]).abs() < ri
            {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                if a != b {
                    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                    parent[hi] = lo;
                }
            }
        }
    }
    Ok((0..n).map(|i| find(&mut parent, i) as i64).collect())
}

/// Piecewise linear functions, one per row: `h(t)` through the breakpoints
/// `(knots[row][i], values[row][i])`, `m` per row (increasing knots), extended linearly
/// beyond the first and last segment; a segment of zero width gives its first value.
///
/// * `t`, `row`: the arguments and the row of each.
pub fn piecewise_linear(
    t: &[f64],
    row: &[i64],
    knots: &[f64],
    values: &[f64],
    m: usize,
) -> Result<Vec<f64>> {
    validate::length("row", row.len(), t.len(), "one per argument t")?;
    if m < 2 {
        return Err(CoreError::invalid(
            "m",
            format!("{m} knots per row, at least 2"),
        ));
    }
    let rows = validate::tuples("knots", knots.len(), m)?;
    validate::length("values", values.len(), knots.len(), "one per knot")?;
    validate::indices("row", row, rows)?;
    validate::finite("t", t)?;
    validate::finite("knots", knots)?;
    validate::finite("values", values)?;
    if let Some(i) = (1..knots.len()).find(|&i| i % m != 0 && knots[i] < knots[i - 1]) {
        return Err(CoreError::invalid(
            "knots",
            format!("row {} decreases at {}", i / m, i % m),
        ));
    }
    Ok(t.iter()
        .zip(row)
        .map(|(&x, &r)| {
            let (k, v) = (
                &knots[r as usize * m..][..m],
                &values[r as usize * m..][..m],
            );
            // the segment: the number of inner knots below x
            let s = k[1..m - 1].iter().filter(|&&ki| x > ki).count();
            let (t0, t1, h0, h1) = (k[s], k[s + 1], v[s], v[s + 1]);
            let lam = if t1 > t0 { (x - t0) / (t1 - t0) } else { 0.0 };
            h0 + lam * (h1 - h0)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_split_of_a_triangle() {
        // a triangle rising from t = 0 (two corners) to t = 2, levels 0.5 and 1.5
        let pts = [0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 2.0, 2.0, 2.0];
        let b = band_split(&pts, &[0, 1, 2], &[0, 3], &[0], &[0.5, 1.5], 2).unwrap();
        assert_eq!(b.source, vec![0, 0, 0]);
        assert_eq!(b.offsets, vec![0, 4, 8, 11]);
        // crossings, by edge in increasing level: on 1-2 at 0.5 (id 3), 1.5 (4); on 0-2
        // at 0.5 (5), 1.5 (6)
        assert_eq!(b.corners, vec![0, 1, 3, 5, 3, 4, 6, 5, 4, 2, 6]);
        assert_eq!(b.point_ring, vec![0; 4]);
        let want = [3.5, 0.5, 0.5, 2.5, 1.5, 1.5, 0.5, 0.5, 0.5, 1.5, 1.5, 1.5];
        for (a, w) in b.points.iter().zip(want) {
            assert!((a - w).abs() < 1e-12, "{:?}", b.points);
        }
    }

    #[test]
    fn band_split_shares_crossings_and_keeps_points_on_levels() {
        // two triangles sharing the edge 1-2; point 3 lies on the level 1
        let pts = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 1.0, 2.0, 2.0, 3.0, 2.0, 1.0];
        let b = band_split(&pts, &[0, 1, 2, 1, 3, 2], &[0, 3, 6], &[0, 0], &[1.0], 1).unwrap();
        assert_eq!(b.source, vec![0, 0, 1, 1]);
        // the crossing of 1-2 at t = 1 (id 4) is shared; 3 is a corner of both pieces
        // of the second triangle and no crossing is made on its edges
        assert_eq!(b.corners, vec![0, 1, 4, 5, 4, 2, 5, 1, 3, 4, 3, 2, 4]);
        assert_eq!(b.point_ring, vec![0, 0]);
        assert!(band_split(&pts, &[0, 9, 2], &[0, 3], &[0], &[1.0], 1).is_err());
        assert!(band_split(&pts, &[0, 1, 2], &[0, 3], &[3], &[1.0], 1).is_err());
    }

    #[test]
    fn piecewise_linear_rows() {
        let knots = [0.0, 1.0, 3.0, 0.0, 2.0, 2.0];
        let values = [0.0, 2.0, 3.0, 0.0, 1.0, 5.0];
        let h = piecewise_linear(
            &[0.5, 2.0, 4.0, -1.0, 1.0, 2.0],
            &[0, 0, 0, 0, 1, 1],
            &knots,
            &values,
            3,
        )
        .unwrap();
        assert_eq!(h, vec![1.0, 2.5, 3.5, -2.0, 0.5, 1.0]);
        assert!(piecewise_linear(&[0.0], &[2], &knots, &values, 3).is_err());
        assert!(piecewise_linear(&[0.0], &[0], &knots, &values[..5], 3).is_err());
    }

    #[test]
    fn welds_within_groups_only() {
        let pts = [
            0.0, 0.0, 0.0, 1e-9, 0.0, 0.0, 1.0, 0.0, 0.0, 2e-9, 1e-9, 0.0, 0.0, 0.0, 0.0,
        ];
        let lab = weld_clusters(&pts, &[0, 0, 0, 0, 1], &[2e-9; 5]).unwrap();
        assert_eq!(lab, vec![0, 0, 2, 0, 4]);
        let lab = weld_clusters(&pts, &[-1, 0, 0, 0, -1], &[2e-9; 5]).unwrap();
        assert_eq!(lab, vec![0, 1, 2, 1, 4]);
        assert!(weld_clusters(&pts, &[0], &[1.0]).is_err());
    }

    #[test]
    fn bad_arguments_are_errors_naming_them() {
        let pts = [0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 2.0, 2.0, 2.0];
        let bs = |p: &[f64], c: &[i64], o: &[usize], rr: &[i64], l: &[f64], m: usize| {
            band_split(p, c, o, rr, l, m).unwrap_err().arg()
        };
        assert_eq!(
            bs(&pts, &[0, 1, 2], &[0, 2], &[0], &[1.0], 1),
            "ring_offsets"
        );
        assert_eq!(
            bs(&pts, &[0, 1, 2], &[0, 4, 3], &[0, 0], &[1.0], 1),
            "ring_offsets"
        );
        assert_eq!(bs(&pts[..8], &[0, 1, 2], &[0, 3], &[0], &[1.0], 1), "pts");
        assert_eq!(
            bs(&pts, &[0, 1, 2], &[0, 3], &[0, 0], &[1.0], 1),
            "ring_row"
        );
        assert_eq!(
            bs(&pts, &[0, 1, 2], &[0, 3], &[0], &[1.0, 2.0, 3.0], 2),
            "levels"
        );
        assert_eq!(
            bs(&pts, &[0, 1, 2], &[0, 3], &[0], &[2.0, 1.0], 2),
            "levels"
        );
        assert_eq!(
            bs(&pts, &[0, 1, 2], &[0, 3], &[0], &[f64::NAN], 1),
            "levels"
        );
        assert_eq!(bs(&pts, &[0, 1, 2], &[0, 3], &[0], &[1.0], 0), "m");
        let mut nan = pts;
        nan[8] = f64::NAN;
        assert_eq!(bs(&nan, &[0, 1, 2], &[0, 3], &[0], &[1.0], 1), "pts");
        // no rings: a huge m allocates nothing
        assert!(band_split(&pts, &[], &[0], &[], &[], 1 << 40).is_ok());
        // no levels: one band per ring
        let b = band_split(&pts, &[0, 1, 2], &[0, 3], &[7], &[], 0).unwrap();
        assert_eq!(b.offsets, vec![0, 3]);

        let wc = |p: &[f64], g: &[i64], r: &[f64]| weld_clusters(p, g, r).unwrap_err().arg();
        assert_eq!(wc(&pts[..8], &[0, 0], &[1.0; 2]), "pts");
        assert_eq!(wc(&pts, &[0, 0], &[1.0; 3]), "group");
        assert_eq!(wc(&pts, &[0; 3], &[1.0; 2]), "r");
        assert_eq!(wc(&pts, &[0; 3], &[1.0, -1.0, 1.0]), "r");
        assert_eq!(wc(&nan, &[0; 3], &[1.0; 3]), "pts");
        // sparse group ids: renumbered, not a bucket per id
        let lab = weld_clusters(&pts, &[1 << 50, 1 << 50, -5], &[5.0; 3]).unwrap();
        assert_eq!(lab, vec![0, 0, 2]);

        let pl = |t: &[f64], r: &[i64], k: &[f64], v: &[f64], m: usize| {
            piecewise_linear(t, r, k, v, m).unwrap_err().arg()
        };
        assert_eq!(pl(&[0.0], &[0, 0], &[0.0, 1.0], &[0.0, 1.0], 2), "row");
        assert_eq!(pl(&[0.0], &[0], &[0.0, 1.0], &[0.0, 1.0], 1), "m");
        assert_eq!(pl(&[0.0], &[0], &[0.0, 1.0, 2.0], &[0.0; 3], 2), "knots");
        assert_eq!(pl(&[0.0], &[0], &[1.0, 0.0], &[0.0; 2], 2), "knots");
        assert_eq!(pl(&[f64::NAN], &[0], &[0.0, 1.0], &[0.0; 2], 2), "t");
        assert_eq!(
            pl(&[0.0], &[0], &[0.0, 1.0], &[0.0, f64::INFINITY], 2),
            "values"
        );
        assert!(piecewise_linear(&[], &[], &[], &[], 1 << 40).is_ok());
    }
}
