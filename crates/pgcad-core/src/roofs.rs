//! Batch kernels of the roof construction (`pgcad.ops.roof`): band splitting of skeleton
//! faces, welding of near points, validation of closed polyhedra and edge topology.
//!
//! Every function works on flat arrays: points as interleaved `x, y, z` (or `x, y, t`),
//! polygons as rings of point ids in CSR form (`corners`, `ring_offsets`), and, where
//! faces may have holes, CSR offsets of each face's rings (`face_rings`).

/// Check that every corner is a point id in `0..n_points` (ids and corners below `2^32`).
fn check_ids(corners: &[i64], n_points: usize) -> Result<(), String> {
    if n_points > u32::MAX as usize || corners.len() > u32::MAX as usize {
        return Err(format!(
            "{n_points} points, {} corners: at most 2^32 each",
            corners.len()
        ));
    }
    match corners
        .iter()
        .position(|&v| v < 0 || v as usize >= n_points)
    {
        Some(c) => Err(format!(
            "corner {c}: point {} out of range 0..{n_points}",
            corners[c]
        )),
        None => Ok(()),
    }
}

/// The corner after `c` in its ring `c0..c1`.
#[inline]
fn next(c: usize, c0: usize, c1: usize) -> usize {
    if c + 1 == c1 {
        c0
    } else {
        c + 1
    }
}

/// Bucket the corners by the smaller point of their edge, then sort each (small) bucket
/// by the larger point and the corner: no hashing, and the edges come out sorted by
/// their point pair. Returns [`RingEdges`]; the corners must be valid point ids (see
/// [`check_ids`]).
fn edge_index(corners: &[i64], ring_offsets: &[usize], n_points: usize) -> RingEdges {
    let nc = corners.len();
    let nr = ring_offsets.len().saturating_sub(1);
    let mut bucket = vec![0usize; n_points + 1];
    for r in 0..nr {
        let (c0, c1) = (ring_offsets[r], ring_offsets[r + 1]);
        for c in c0..c1 {
            let (a, b) = (corners[c] as usize, corners[next(c, c0, c1)] as usize);
            bucket[a.min(b) + 1] += 1;
        }
    }
    for p in 0..n_points {
        bucket[p + 1] += bucket[p];
    }
    let mut fill = bucket.clone();
    let mut slots = vec![(0u32, 0u32); bucket[n_points]];
    for r in 0..nr {
        let (c0, c1) = (ring_offsets[r], ring_offsets[r + 1]);
        for c in c0..c1 {
            let (a, b) = (corners[c] as usize, corners[next(c, c0, c1)] as usize);
            let lo = a.min(b);
            slots[fill[lo]] = (a.max(b) as u32, c as u32);
            fill[lo] += 1;
        }
    }
    drop(fill);
    let mut corner_edge = vec![0i64; nc];
    let mut points: Vec<i64> = Vec::with_capacity(nc + 2);
    let mut edge_corners: Vec<i64> = Vec::with_capacity(nc + 2);
    for lo in 0..n_points {
        let b = &mut slots[bucket[lo]..bucket[lo + 1]];
        b.sort_unstable();
        let mut uses = 0;
        for (i, &(hi, c)) in b.iter().enumerate() {
            if i == 0 || b[i - 1].0 != hi {
                points.extend_from_slice(&[lo as i64, i64::from(hi)]);
                edge_corners.extend_from_slice(&[i64::from(c), i64::from(c)]);
                uses = 0;
            }
            uses += 1;
            let e = points.len() / 2 - 1;
            if uses == 2 {
                edge_corners[2 * e + 1] = i64::from(c);
            }
            corner_edge[c as usize] = e as i64;
        }
    }
    (points, corner_edge, edge_corners)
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

/// Per point the sorted list of points its ring edges go to (`incoming`: come from):
/// `(neighbours, offsets)` in CSR form (corners must be valid point ids).
fn neighbours(
    corners: &[i64],
    ring_offsets: &[usize],
    n_points: usize,
    incoming: bool,
) -> (Vec<u32>, Vec<usize>) {
    let nr = ring_offsets.len().saturating_sub(1);
    let mut start = vec![0usize; n_points + 1];
    let each = |f: &mut dyn FnMut(usize, usize)| {
        for r in 0..nr {
            let (c0, c1) = (ring_offsets[r], ring_offsets[r + 1]);
            for c in c0..c1 {
                let (a, b) = (corners[c] as usize, corners[next(c, c0, c1)] as usize);
                if incoming {
                    f(b, a)
                } else {
                    f(a, b)
                }
            }
        }
    };
    each(&mut |a, _| start[a + 1] += 1);
    for v in 0..n_points {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut nb = vec![0u32; start[n_points]];
    each(&mut |a, b| {
        nb[fill[a]] = b as u32;
        fill[a] += 1;
    });
    for v in 0..n_points {
        nb[start[v]..start[v + 1]].sort_unstable();
    }
    (nb, start)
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
    check_ids(corners, n_points)?;
    if ring_row.len() != nr {
        return Err(format!("{} ring rows for {nr} rings", ring_row.len()));
    }
    let rows = levels.len().checked_div(m).unwrap_or(0);
    if rows * m != levels.len() {
        return Err(format!("{} levels are not rows of {m}", levels.len()));
    }
    if let Some(r) = ring_row
        .iter()
        .position(|&w| w < 0 || (m > 0 && w as usize >= rows))
    {
        return Err(format!("ring {r}: row {} out of range", ring_row[r]));
    }
    let mut out = Bands {
        offsets: vec![0],
        ..Bands::default()
    };
    // the crossings of an edge are made once, by the first ring that uses it: `first[e]`
    // is the id of the first, in increasing level order (`usize::MAX`: none made yet)
    let (edge_points, corner_edge, _) = edge_index(corners, ring_offsets, n_points);
    let mut first = vec![usize::MAX; edge_points.len() / 2];
    let mut edge_row = vec![usize::MAX; edge_points.len() / 2];
    drop(edge_points);
    // the refined ring: (point id, t) with the crossings inserted
    let mut refined: Vec<(usize, f64)> = Vec::new();
    let mut crossed: Vec<usize> = Vec::with_capacity(m);
    let mut eps = vec![0.0f64; m];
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
pub fn weld_clusters(pts: &[f64], group: &[i64], r: &[f64]) -> Result<Vec<i64>, String> {
    let n = pts.len() / 3;
    if group.len() != n || r.len() != n {
        return Err(format!(
            "{n} points, {} groups, {} radii",
            group.len(),
            r.len()
        ));
    }
    // bucket the points by group (negative groups: never joined), then sort each bucket
    // by x (a few dozen points each)
    let ng = group.iter().map(|&g| g + 1).max().unwrap_or(0).max(0) as usize;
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
) -> Result<Vec<f64>, String> {
    if t.len() != row.len() {
        return Err(format!("{} arguments, {} rows", t.len(), row.len()));
    }
    let rows = knots.len().checked_div(m).unwrap_or(0);
    if m < 2 || rows * m != knots.len() || values.len() != knots.len() {
        return Err(format!(
            "{} knots, {} values: rows of {m} >= 2 each",
            knots.len(),
            values.len()
        ));
    }
    if let Some(i) = row.iter().position(|&r| r < 0 || r as usize >= rows) {
        return Err(format!("argument {i}: row {} out of range", row[i]));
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
    check_ids(corners, n_points)?;
    if face_poly.len() != nf {
        return Err(format!("{} face polyhedra for {nf} faces", face_poly.len()));
    }
    if let Some(f) = face_poly
        .iter()
        .position(|&g| g < 0 || g as usize >= n_poly)
    {
        return Err(format!(
            "face {f}: polyhedron {} out of range",
            face_poly[f]
        ));
    }
    let p = |c: usize| {
        let v = 3 * corners[c] as usize;
        [pts[v], pts[v + 1], pts[v + 2]]
    };
    let mut dev = vec![0.0f64; nr];
    let mut volume = vec![0.0f64; n_poly];
    let mut closed = vec![true; n_poly];
    for f in 0..nf {
        let g = face_poly[f] as usize;
        let (r0, r1) = (face_rings[f], face_rings[f + 1]);
        if r1 == r0 || ring_offsets[r0 + 1] == ring_offsets[r0] {
            continue;
        }
        let o = p(ring_offsets[r0]);
        let mut vol = 0.0;
        for (r, d) in dev.iter_mut().enumerate().take(r1).skip(r0) {
            let (c0, c1) = (ring_offsets[r], ring_offsets[r + 1]);
            let q0 = p(c0);
            let mut va = [0.0f64; 3];
            for c in c0..c1 {
                let (a, b) = (p(c), p(next(c, c0, c1)));
                vol += dot(o, cross(sub(a, o), sub(b, o)));
                let cr = cross(sub(a, q0), sub(b, q0));
                for k in 0..3 {
                    va[k] += cr[k];
                }
            }
            let len = dot(va, va).sqrt();
            if len > 0.0 {
                let nrm = [va[0] / len, va[1] / len, va[2] / len];
                for c in c0..c1 {
                    *d = d.max(dot(sub(p(c), q0), nrm).abs());
                }
            }
        }
        volume[g] += vol / 6.0;
    }
    // closedness: every directed edge a -> b once and b -> a once <=> for every point,
    // the points it has edges to (no repeats) are the points that have edges to it;
    // both lists bucketed by point, then compared point by point (a few entries each)
    let (out_nb, out_start) = neighbours(corners, ring_offsets, n_points, false);
    let (in_nb, in_start) = neighbours(corners, ring_offsets, n_points, true);
    let mut corner_poly = vec![u32::MAX; n_points];
    for f in 0..nf {
        let (c0, c1) = (ring_offsets[face_rings[f]], ring_offsets[face_rings[f + 1]]);
        for &v in &corners[c0..c1] {
            corner_poly[v as usize] = face_poly[f] as u32;
        }
    }
    for v in 0..n_points {
        let (o, i) = (
            &out_nb[out_start[v]..out_start[v + 1]],
            &in_nb[in_start[v]..in_start[v + 1]],
        );
        let ok = o == i && o.iter().all(|&w| w as usize != v) && o.windows(2).all(|w| w[0] != w[1]);
        if !ok && corner_poly[v] != u32::MAX {
            closed[corner_poly[v] as usize] = false;
        }
    }
    Ok((dev, closed, volume))
}

/// The distinct undirected edges of rings: `(edge_points, corner_edge, edge_corners)`.
///
/// * `edge_points`: per edge its two point ids, the smaller first (2 values per edge);
///   edges are numbered in the order of these pairs;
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
    check_ids(corners, n_points)?;
    Ok(edge_index(corners, ring_offsets, n_points))
}

/// Face part codes of [`roof_edge_kinds`] (`pgcad.ops.roof`'s `P_*`).
pub const PART_BOTTOM: i64 = 0;
/// A roof slope.
pub const PART_SLOPE: i64 = 1;
/// A vertical gable.
pub const PART_GABLE: i64 = 2;
/// A flat roof top.
pub const PART_FLAT: i64 = 3;
/// A vertical wall (skillion and flat roofs).
pub const PART_WALL: i64 = 4;

/// Edge kind codes of [`roof_edge_kinds`]: 0 none, then these (`RoofEdge` labels).
pub const EDGE_RIDGE: u8 = 1;
/// A sloped convex edge between roof surfaces.
pub const EDGE_HIP: u8 = 2;
/// A concave edge between roof surfaces.
pub const EDGE_VALLEY: u8 = 3;
/// A coplanar split, a triangulation diagonal or an edge between gables.
pub const EDGE_SEAM: u8 = 4;
/// A horizontal pitch change inside one skeleton face.
pub const EDGE_BREAK: u8 = 5;
/// The horizontal boundary edge of a roof surface.
pub const EDGE_EAVE: u8 = 6;
/// An edge of a gable, or a sloped boundary edge of a roof surface.
pub const EDGE_RAKE: u8 = 7;

/// Result of [`roof_edge_kinds`]: per edge the faces of its two corners and its kind.
pub type RoofEdgeKinds = (Vec<i64>, Vec<i64>, Vec<u8>);

/// Classify the edges of roof shells (ridges, hips, valleys, eaves, ...).
///
/// * `pos`: interleaved `x, y, z`; `corners`, `ring_offsets`, `face_rings`: the faces'
///   rings (CSR, as in [`check_polyhedra`]);
/// * `normals`: the unit normal of every face (3 values each);
/// * `face_group`, `group_up`: the roof of each face and the unit "up" vector of each
///   roof;
/// * `face_part`: the part code of each face (`PART_*`); `face_src`: the source of each
///   face (pieces of one skeleton face share it);
/// * `edge_corners`: per edge two corners using it (2 values each; the direction `d` of
///   the edge is that of the first corner, from it to the next corner of its ring).
///
/// An edge is horizontal when `|d . up| <= 1e-7 |d|` (up of the first face's roof), its
/// faces coplanar when `|n1 x n2| < 1e-6`, and convex when `(n1 x n2) . d > 0`. Between
/// two roof surfaces (slopes or flat tops) it is a `Break` (horizontal) or `Seam` when
/// both come from one source, else a `Seam` (coplanar), `Ridge` (convex, horizontal),
/// `Hip` (convex) or `Valley` (concave); between a roof surface and a bottom or wall an
/// `Eave` (horizontal) or `Rake`; on a gable a `Rake` (a `Seam` between two gables);
/// otherwise 0. Returns `(face1, face2, kind)` per edge.
#[allow(clippy::too_many_arguments)]
pub fn roof_edge_kinds(
    pos: &[f64],
    corners: &[i64],
    ring_offsets: &[usize],
    face_rings: &[usize],
    normals: &[f64],
    face_group: &[i64],
    group_up: &[f64],
    face_part: &[i64],
    face_src: &[i64],
    edge_corners: &[i64],
) -> Result<RoofEdgeKinds, String> {
    let n_points = pos.len() / 3;
    let nr = ring_offsets.len().saturating_sub(1);
    let nf = face_rings.len().saturating_sub(1);
    check_offsets(ring_offsets, corners.len(), "ring_offsets")?;
    check_offsets(face_rings, nr, "face_rings")?;
    check_ids(corners, n_points)?;
    if normals.len() != 3 * nf
        || face_group.len() != nf
        || face_part.len() != nf
        || face_src.len() != nf
    {
        return Err(format!(
            "{} normal values, {} groups, {} parts, {} sources for {nf} faces",
            normals.len(),
            face_group.len(),
            face_part.len(),
            face_src.len()
        ));
    }
    let ng = group_up.len() / 3;
    if let Some(f) = face_group.iter().position(|&g| g < 0 || g as usize >= ng) {
        return Err(format!("face {f}: group {} out of range", face_group[f]));
    }
    let nc = ring_offsets.last().copied().unwrap_or(0);
    if let Some(i) = edge_corners.iter().position(|&c| c < 0 || c as usize >= nc) {
        return Err(format!("edge corner {i}: {} out of range", edge_corners[i]));
    }
    // the face and the next corner of every corner
    let mut corner_face = vec![0u32; nc];
    let mut corner_next = vec![0u32; nc];
    for f in 0..nf {
        for r in face_rings[f]..face_rings[f + 1] {
            let (c0, c1) = (ring_offsets[r], ring_offsets[r + 1]);
            corner_face[c0..c1].fill(f as u32);
            for (c, nx) in corner_next.iter_mut().enumerate().take(c1).skip(c0) {
                *nx = next(c, c0, c1) as u32;
            }
        }
    }
    let ne = edge_corners.len() / 2;
    let (mut face1, mut face2, mut kind) = (vec![0i64; ne], vec![0i64; ne], vec![0u8; ne]);
    let p = |v: usize| [pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]];
    let nrm = |f: usize| [normals[3 * f], normals[3 * f + 1], normals[3 * f + 2]];
    let surface = |part: i64| part == PART_SLOPE || part == PART_FLAT;
    for e in 0..ne {
        let (c1, c2) = (
            edge_corners[2 * e] as usize,
            edge_corners[2 * e + 1] as usize,
        );
        let (f1, f2) = (corner_face[c1] as usize, corner_face[c2] as usize);
        face1[e] = f1 as i64;
        face2[e] = f2 as i64;
        let (p1, p2) = (face_part[f1], face_part[f2]);
        let (s1, s2) = (surface(p1), surface(p2));
        let gable = p1 == PART_GABLE || p2 == PART_GABLE;
        if !(s1 || s2 || gable) {
            continue;
        }
        let d = sub(
            p(corners[corner_next[c1] as usize] as usize),
            p(corners[c1] as usize),
        );
        let g = 3 * face_group[f1] as usize;
        let hz = dot(d, [group_up[g], group_up[g + 1], group_up[g + 2]]);
        let horizontal = hz.abs() <= 1e-7 * dot(d, d).sqrt().max(1e-12);
        kind[e] = if gable {
            if p1 == PART_GABLE && p2 == PART_GABLE {
                EDGE_SEAM
            } else {
                EDGE_RAKE
            }
        } else if s1 && s2 {
            let cr = cross(nrm(f1), nrm(f2));
            let turn = dot(cr, d);
            if face_src[f1] == face_src[f2] {
                if horizontal {
                    EDGE_BREAK
                } else {
                    EDGE_SEAM
                }
            } else if dot(cr, cr).sqrt() < 1e-6 {
                EDGE_SEAM
            } else if turn > 0.0 {
                if horizontal {
                    EDGE_RIDGE
                } else {
                    EDGE_HIP
                }
            } else if turn < 0.0 {
                EDGE_VALLEY
            } else {
                0
            }
        } else if horizontal {
            EDGE_EAVE
        } else {
            EDGE_RAKE
        };
    }
    Ok((face1, face2, kind))
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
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
    fn cube_is_closed_planar_with_unit_volume() {
        let (pts, corners, offs) = cube();
        let fr: Vec<usize> = (0..=6).collect();
        let (dev, closed, vol) = check_polyhedra(&pts, &corners, &offs, &fr, &[0; 6], 1).unwrap();
        assert!(dev.iter().all(|&d| d < 1e-15));
        assert_eq!(closed, vec![true]);
        assert!((vol[0] - 1.0).abs() < 1e-12);
        // a missing face: open; a flipped face: open
        let (_, closed, _) =
            check_polyhedra(&pts, &corners[..20], &offs[..6], &fr[..6], &[0; 5], 1).unwrap();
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
        let (_, closed, vol) =
            check_polyhedra(&pts, &corners, &offs, &[0, 1, 2, 3, 4], &[0; 4], 1).unwrap();
        assert_eq!(closed, vec![false]);
        assert!(vol[0].abs() < 1e-15);
    }

    #[test]
    fn edge_kinds_of_a_hipped_box() {
        // the cube's bottom (part 0), four slopes (walls of the box taken as slopes) and a
        // flat top: the vertical edges are hips, the top ones ridges, the bottom ones eaves
        let (pts, corners, offs) = cube();
        let fr: Vec<usize> = (0..=6).collect();
        let normals = [
            0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0,
            0.0,
        ];
        let part = [
            PART_BOTTOM,
            PART_FLAT,
            PART_SLOPE,
            PART_SLOPE,
            PART_SLOPE,
            PART_SLOPE,
        ];
        let src = [0, 1, 2, 3, 4, 5];
        let (_, _, ec) = ring_edges(&corners, &offs, 8).unwrap();
        let up = [0.0, 0.0, 1.0];
        let run = |part: &[i64], src: &[i64]| {
            roof_edge_kinds(
                &pts, &corners, &offs, &fr, &normals, &[0; 6], &up, part, src, &ec,
            )
        };
        let (f1, f2, kind) = run(&part, &src).unwrap();
        let count = |k: u8| kind.iter().filter(|&&x| x == k).count();
        assert_eq!(
            (count(EDGE_HIP), count(EDGE_RIDGE), count(EDGE_EAVE)),
            (4, 4, 4)
        );
        assert!(f1.iter().zip(&f2).all(|(a, b)| a != b));
        // one source for all roof surfaces: breaks (horizontal) and seams
        let (_, _, kind) = run(&part, &[0, 1, 1, 1, 1, 1]).unwrap();
        assert_eq!(kind.iter().filter(|&&x| x == EDGE_BREAK).count(), 4);
        assert_eq!(kind.iter().filter(|&&x| x == EDGE_SEAM).count(), 4);
        // two gables: rakes, no seam (they do not touch)
        let gabled = [
            PART_BOTTOM,
            PART_FLAT,
            PART_GABLE,
            PART_GABLE,
            PART_SLOPE,
            PART_SLOPE,
        ];
        let (_, _, kind) = run(&gabled, &src).unwrap();
        assert_eq!(kind.iter().filter(|&&x| x == EDGE_RAKE).count(), 8);
        assert!(run(&part[..5], &src).is_err());
    }

    #[test]
    fn edges_of_a_cube() {
        let (_, corners, offs) = cube();
        let (ep, ce, ec) = ring_edges(&corners, &offs, 8).unwrap();
        assert_eq!(ep.len(), 24); // 12 edges
        assert_eq!(&ep[..6], &[0, 1, 0, 2, 0, 4]); // sorted pairs
        for (c, &e) in ce.iter().enumerate() {
            let e = e as usize;
            assert!(ec[2 * e] as usize == c || ec[2 * e + 1] as usize == c);
            assert_ne!(ec[2 * e], ec[2 * e + 1]);
        }
        assert!(ring_edges(&corners, &offs, 7).is_err());
    }
}
