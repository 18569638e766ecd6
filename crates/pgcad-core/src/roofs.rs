//! Batch kernels of the roof construction (`pgcad.ops.roof`): band splitting of skeleton
//! faces, welding of near points, validation of closed polyhedra and edge topology.
//!
//! Every function works on flat arrays: points as interleaved `x, y, z` (or `x, y, t`),
//! polygons as rings of point ids in CSR form (`corners`, `ring_offsets`), and, where
//! faces may have holes, CSR offsets of each face's rings (`face_rings`).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A small multiplicative hasher for integer keys (the keys are point ids, not
/// attacker-controlled data).
#[derive(Default)]
struct IdHasher(u64);

impl Hasher for IdHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    fn write_usize(&mut self, i: usize) {
        self.write_u64(i as u64);
    }
}

type IdMap<K, V> = HashMap<K, V, BuildHasherDefault<IdHasher>>;

fn point_id(corners: &[i64], c: usize, n_points: usize) -> Result<usize, String> {
    let v = corners[c];
    usize::try_from(v)
        .ok()
        .filter(|&u| u < n_points)
        .ok_or_else(|| format!("corner {c}: point {v} out of range 0..{n_points}"))
}

fn check_offsets(offsets: &[usize], len: usize, what: &str) -> Result<(), String> {
    if offsets.windows(2).any(|w| w[1] < w[0]) {
        return Err(format!("{what}: decreasing offsets"));
    }
    if offsets.last().copied().unwrap_or(0) > len {
        return Err(format!("{what}: offsets point past the end ({len})"));
    }
    Ok(())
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
) -> Result<Bands, String> {
    let n_points = pts.len() / 3;
    let nr = ring_offsets.len().saturating_sub(1);
    check_offsets(ring_offsets, corners.len(), "ring_offsets")?;
    if ring_row.len() != nr {
        return Err(format!("{} ring rows for {nr} rings", ring_row.len()));
    }
    let rows = if m == 0 { 0 } else { levels.len() / m };
    if rows * m != levels.len() {
        return Err(format!("{} levels are not rows of {m}", levels.len()));
    }
    let mut out = Bands {
        offsets: vec![0],
        ..Bands::default()
    };
    let mut cross: IdMap<(usize, usize, usize), usize> = IdMap::default();
    // the refined ring: (point id, t) with the crossings inserted
    let mut refined: Vec<(usize, f64)> = Vec::new();
    let mut eps = vec![0.0f64; m];
    for r in 0..nr {
        let (c0, c1) = (ring_offsets[r], ring_offsets[r + 1]);
        let row = usize::try_from(ring_row[r])
            .ok()
            .filter(|&u| u < rows || m == 0)
            .ok_or_else(|| format!("ring {r}: row {} out of range", ring_row[r]))?;
        let lv = &levels[row * m..row * m + m];
        for (e, l) in eps.iter_mut().zip(lv) {
            *e = 1e-9 * l.abs().max(1.0);
        }
        refined.clear();
        for c in c0..c1 {
            let a = point_id(corners, c, n_points)?;
            let b = point_id(corners, if c + 1 == c1 { c0 } else { c + 1 }, n_points)?;
            let (ta, tb) = (pts[3 * a + 2], pts[3 * b + 2]);
            refined.push((a, ta));
            if a == b {
                continue;
            }
            let (lo, hi) = if a < b { (a, b) } else { (b, a) };
            let mut visit = |j: usize| {
                let l = lv[j];
                let id = *cross.entry((lo, hi, j)).or_insert_with(|| {
                    let (p, q) = (&pts[3 * lo..3 * lo + 3], &pts[3 * hi..3 * hi + 3]);
                    let lam = (l - p[2]) / (q[2] - p[2]);
                    out.points.extend_from_slice(&[
                        p[0] + lam * (q[0] - p[0]),
                        p[1] + lam * (q[1] - p[1]),
                        l,
                    ]);
                    out.point_ring.push(r);
                    n_points + out.point_ring.len() - 1
                });
                refined.push((id, l));
            };
            if ta < tb {
                for j in 0..m {
                    if ta < lv[j] - eps[j] && tb > lv[j] + eps[j] {
                        visit(j);
                    }
                }
            } else {
                for j in (0..m).rev() {
                    if tb < lv[j] - eps[j] && ta > lv[j] + eps[j] {
                        visit(j);
                    }
                }
            }
        }
        for band in 0..=m {
            let (lo, elo) = if band == 0 {
                (f64::NEG_INFINITY, 0.0)
            } else {
                (lv[band - 1], eps[band - 1])
            };
            let (hi, ehi) = if band == m { (f64::INFINITY, 0.0) } else { (lv[band], eps[band]) };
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
///   groups are never joined); `r`: a radius per point (the same within a group).
pub fn weld_clusters(pts: &[f64], group: &[i64], r: &[f64]) -> Result<Vec<i64>, String> {
    let n = pts.len() / 3;
    if group.len() != n || r.len() != n {
        return Err(format!("{n} points, {} groups, {} radii", group.len(), r.len()));
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_unstable_by(|&i, &j| {
        group[i].cmp(&group[j]).then(pts[3 * i].total_cmp(&pts[3 * j])).then(i.cmp(&j))
    });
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
            if (pts[3 * j + 1] - pts[3 * i + 1]).abs() < ri && (pts[3 * j + 2] - pts[3 * i + 2]).abs() < ri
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

/// Result of [`check_polyhedra`]: per ring the largest distance of a corner from the
/// ring's plane, per polyhedron whether it is closed and its volume.
pub type PolyhedraCheck = (Vec<f64>, Vec<bool>, Vec<f64>);

/// Planarity, closedness and volume of many polyhedra in one pass.
///
/// * `pts`: interleaved `x, y, z`; `corners`, `ring_offsets`: the rings (CSR);
///   `face_rings`: CSR offsets of each face's rings (outer ring first);
/// * `face_poly`: the polyhedron (`0..n_poly`) of each face.
///
/// Returns `(deviation, closed, volume)`:
///
/// * `deviation` per ring: the largest distance of its corners from the plane through
///   its first corner with the ring's own unit normal (a fan from the first corner);
/// * `closed` per polyhedron: every directed edge of its rings is used once and its
///   reverse once, and no edge joins a point to itself (a polyhedron without faces is
///   closed);
/// * `volume` per polyhedron: `sum det(o, a, b) / 6` over the fan triangles `(o, a, b)` of
///   every ring from the first corner `o` of its face (exact for closed polyhedra, holes
///   included; positive for outward-facing rings).
pub fn check_polyhedra(
    pts: &[f64],
    corners: &[i64],
    ring_offsets: &[usize],
    face_rings: &[usize],
    face_poly: &[i64],
    n_poly: usize,
) -> Result<PolyhedraCheck, String> {
    let n_points = pts.len() / 3;
    let nr = ring_offsets.len().saturating_sub(1);
    let nf = face_rings.len().saturating_sub(1);
    check_offsets(ring_offsets, corners.len(), "ring_offsets")?;
    check_offsets(face_rings, nr, "face_rings")?;
    if face_poly.len() != nf {
        return Err(format!("{} face polyhedra for {nf} faces", face_poly.len()));
    }
    let p = |v: usize| [pts[3 * v], pts[3 * v + 1], pts[3 * v + 2]];
    let mut dev = vec![0.0f64; nr];
    let mut volume = vec![0.0f64; n_poly];
    let mut closed = vec![true; n_poly];
    let mut poly_of = vec![0usize; nf];
    let mut n_corners = vec![0usize; n_poly + 1];
    for f in 0..nf {
        let g = usize::try_from(face_poly[f])
            .ok()
            .filter(|&u| u < n_poly)
            .ok_or_else(|| format!("face {f}: polyhedron {} out of range", face_poly[f]))?;
        poly_of[f] = g;
        let (r0, r1) = (face_rings[f], face_rings[f + 1]);
        n_corners[g + 1] += ring_offsets[r1] - ring_offsets[r0];
        if r1 == r0 || ring_offsets[r0 + 1] == ring_offsets[r0] {
            continue;
        }
        let o = p(point_id(corners, ring_offsets[r0], n_points)?);
        let mut vol = 0.0;
        for (r, d) in dev.iter_mut().enumerate().take(r1).skip(r0) {
            let (c0, c1) = (ring_offsets[r], ring_offsets[r + 1]);
            let q0 = p(point_id(corners, c0, n_points)?);
            let mut va = [0.0f64; 3];
            for c in c0..c1 {
                let a = p(point_id(corners, c, n_points)?);
                let b = p(point_id(corners, if c + 1 == c1 { c0 } else { c + 1 }, n_points)?);
                let (a, b, u, w) = (
                    sub(a, o),
                    sub(b, o),
                    sub(a, q0),
                    sub(b, q0),
                );
                vol += dot(o, cross(a, b));
                let cr = cross(u, w);
                for k in 0..3 {
                    va[k] += cr[k];
                }
            }
            let len = dot(va, va).sqrt();
            if len > 0.0 {
                let nrm = [va[0] / len, va[1] / len, va[2] / len];
                for c in c0..c1 {
                    let a = p(point_id(corners, c, n_points)?);
                    *d = d.max(dot(sub(a, q0), nrm).abs());
                }
            }
        }
        volume[g] += vol / 6.0;
    }
    // closedness, polyhedron by polyhedron: bucket the directed edges by polyhedron, then
    // one small sort each
    for g in 0..n_poly {
        n_corners[g + 1] += n_corners[g];
    }
    let mut fill = n_corners.clone();
    let mut edges = vec![(0u64, 0u64); corners.len()];
    for f in 0..nf {
        let g = poly_of[f];
        for r in face_rings[f]..face_rings[f + 1] {
            let (c0, c1) = (ring_offsets[r], ring_offsets[r + 1]);
            for c in c0..c1 {
                let a = point_id(corners, c, n_points)? as u64;
                let b = point_id(corners, if c + 1 == c1 { c0 } else { c + 1 }, n_points)? as u64;
                if a == b {
                    closed[g] = false;
                }
                edges[fill[g]] = (a, b);
                fill[g] += 1;
            }
        }
    }
    for g in 0..n_poly {
        if !closed[g] {
            continue;
        }
        let e = &mut edges[n_corners[g]..n_corners[g + 1]];
        // undirected key first, the direction last: each key must come as (lo, hi), (hi, lo)
        e.sort_unstable_by_key(|&(a, b)| (a.min(b), a.max(b), a > b));
        closed[g] = e.len() % 2 == 0
            && e.chunks_exact(2).all(|w| {
                let (x, y) = (w[0], w[1]);
                x.0 < x.1 && y.0 == x.1 && y.1 == x.0
            })
            && e.chunks_exact(2).zip(e.chunks_exact(2).skip(1)).all(|(w, v)| {
                (w[0].0, w[0].1) != (v[0].0, v[0].1)
            });
    }
    Ok((dev, closed, volume))
}

/// The distinct undirected edges of rings: `(edge_points, corner_edge, edge_corners)`.
///
/// * `edge_points`: per edge its two point ids, the smaller first (2 values per edge);
///   edges are numbered in the order of their first use;
/// * `corner_edge`: the edge of every corner (from the corner to the next one in its ring);
/// * `edge_corners`: per edge its first two corners in corner order (the first repeated
///   when it has only one).
pub type RingEdges = (Vec<i64>, Vec<i64>, Vec<i64>);

/// Distinct undirected edges of many rings (CSR `corners`, `ring_offsets`), see
/// [`RingEdges`].
pub fn ring_edges(
    corners: &[i64],
    ring_offsets: &[usize],
    n_points: usize,
) -> Result<RingEdges, String> {
    check_offsets(ring_offsets, corners.len(), "ring_offsets")?;
    let nr = ring_offsets.len().saturating_sub(1);
    let mut map: IdMap<(usize, usize), usize> = IdMap::default();
    map.reserve(corners.len() / 2 + 1);
    let mut edge_points = Vec::with_capacity(corners.len());
    let mut edge_corners: Vec<i64> = Vec::with_capacity(corners.len());
    let mut corner_edge = vec![0i64; corners.len()];
    for r in 0..nr {
        let (c0, c1) = (ring_offsets[r], ring_offsets[r + 1]);
        for c in c0..c1 {
            let a = point_id(corners, c, n_points)?;
            let b = point_id(corners, if c + 1 == c1 { c0 } else { c + 1 }, n_points)?;
            let key = (a.min(b), a.max(b));
            let next = map.len();
            let e = *map.entry(key).or_insert(next);
            if e == next {
                edge_points.extend_from_slice(&[key.0 as i64, key.1 as i64]);
                edge_corners.extend_from_slice(&[c as i64, c as i64]);
            } else if edge_corners[2 * e + 1] == edge_corners[2 * e] {
                edge_corners[2 * e + 1] = c as i64;
            }
            corner_edge[c] = e as i64;
        }
    }
    Ok((edge_points, corner_edge, edge_corners))
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube: 8 points, 6 outward quads (one ring each).
    fn cube() -> (Vec<f64>, Vec<i64>, Vec<usize>) {
        let mut pts = vec![];
        for i in 0..8 {
            pts.extend_from_slice(&[(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]);
        }
        let faces: [[i64; 4]; 6] = [
            [0, 2, 3, 1], // z = 0, normal -z
            [4, 5, 7, 6], // z = 1
            [0, 1, 5, 4], // y = 0
            [2, 6, 7, 3], // y = 1
            [0, 4, 6, 2], // x = 0
            [1, 3, 7, 5], // x = 1
        ];
        let corners: Vec<i64> = faces.iter().flatten().copied().collect();
        let offs = (0..=6).map(|i| 4 * i).collect();
        (pts, corners, offs)
    }

    #[test]
    fn band_split_of_a_triangle() {
        // a triangle rising from t = 0 (two corners) to t = 2, levels 0.5 and 1.5
        let pts = [0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 2.0, 2.0, 2.0];
        let b = band_split(&pts, &[0, 1, 2], &[0, 3], &[0], &[0.5, 1.5], 2).unwrap();
        assert_eq!(b.source, vec![0, 0, 0]);
        assert_eq!(b.offsets, vec![0, 4, 8, 11]);
        // crossings: on 1-2 at 0.5 (id 3), 1.5 (4); on 2-0 at 1.5 (5), 0.5 (6)
        assert_eq!(b.corners, vec![0, 1, 3, 6, 3, 4, 5, 6, 4, 2, 5]);
        assert_eq!(b.point_ring, vec![0; 4]);
        let want = [3.5, 0.5, 0.5, 2.5, 1.5, 1.5, 1.5, 1.5, 1.5, 0.5, 0.5, 0.5];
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
    fn welds_within_groups_only() {
        let pts = [0.0, 0.0, 0.0, 1e-9, 0.0, 0.0, 1.0, 0.0, 0.0, 2e-9, 1e-9, 0.0, 0.0, 0.0, 0.0];
        let lab = weld_clusters(&pts, &[0, 0, 0, 0, 1], &[2e-9; 5]).unwrap();
        assert_eq!(lab, vec![0, 0, 2, 0, 4]);
        assert!(weld_clusters(&pts, &[0], &[1.0]).is_err());
    }

    #[test]
    fn cube_is_closed_planar_with_unit_volume() {
        let (pts, corners, offs) = cube();
        let fr: Vec<usize> = (0..=6).collect();
        let (dev, closed, vol) = check_polyhedra(&pts, &corners, &offs, &fr, &[0; 6], 1).unwrap();
        assert!(dev.iter().all(|&d| d < 1e-15));
        assert_eq!(closed, vec![true]);
        assert!((vol[0] - 1.0).abs() < 1e-12);
        // a missing face: open; a flipped face: open
        let (_, closed, _) = check_polyhedra(&pts, &corners[..20], &offs[..6], &fr[..6], &[0; 5], 1).unwrap();
        assert_eq!(closed, vec![false]);
        let mut flipped = corners.clone();
        flipped[..4].reverse();
        let (_, closed, _) = check_polyhedra(&pts, &flipped, &offs, &fr, &[0; 6], 1).unwrap();
        assert_eq!(closed, vec![false]);
        // a bent face: its deviation
        let mut bent = pts.clone();
        bent[3 * 7 + 2] = 1.25;
        let (dev, _, _) = check_polyhedra(&bent, &corners, &offs, &fr, &[0; 6], 1).unwrap();
        assert!(dev[1] > 0.05 && dev[0] < 1e-15);
        assert!(check_polyhedra(&pts, &corners, &offs, &fr, &[0; 6], 0).is_err());
    }

    #[test]
    fn doubled_face_is_not_closed() {
        // the same triangle twice in each direction: every edge used four times
        let pts = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        let corners = [0, 1, 2, 0, 2, 1, 0, 1, 2, 0, 2, 1];
        let offs = [0, 3, 6, 9, 12];
        let (_, closed, vol) = check_polyhedra(&pts, &corners, &offs, &[0, 1, 2, 3, 4], &[0; 4], 1).unwrap();
        assert_eq!(closed, vec![false]);
        assert!(vol[0].abs() < 1e-15);
    }

    #[test]
    fn edges_of_a_cube() {
        let (_, corners, offs) = cube();
        let (ep, ce, ec) = ring_edges(&corners, &offs, 8).unwrap();
        assert_eq!(ep.len(), 24); // 12 edges
        assert_eq!(&ep[..4], &[0, 2, 2, 3]);
        for (c, &e) in ce.iter().enumerate() {
            let e = e as usize;
            assert!(ec[2 * e] as usize == c || ec[2 * e + 1] as usize == c);
            assert_ne!(ec[2 * e], ec[2 * e + 1]);
        }
        assert!(ring_edges(&corners, &offs, 7).is_err());
    }
}
