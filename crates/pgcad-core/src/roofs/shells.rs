//! The shells of the roof construction: planarity, closedness and volume of polyhedra,
//! the distinct edges of rings, and the kinds of roof edges (ridge, hip, eave, ...).

use super::next;
use crate::error::Result;
use crate::validate;
use crate::vector::v3;

/// Check that every corner is a point id in `0..n_points` (`points`: the argument that
/// gives their number), and that ids and corners fit the `u32` the kernels store.
pub(crate) fn check_ids(corners: &[i64], n_points: usize, points: &'static str) -> Result<()> {
    validate::fits_u32("corners", corners.len())?;
    validate::indices("corners", corners, n_points)?;
    let used = corners.iter().max().map_or(0, |&v| v as usize + 1);
    validate::fits_u32(points, used)
}

/// Bucket the corners by the smaller point of their edge, then sort each (small) bucket
/// by the larger point and the corner: no hashing, and the edges come out sorted by
/// their point pair. Returns [`RingEdges`]; the corners must be valid point ids below
/// `n_points` (see [`check_ids`]).
pub(crate) fn edge_index(corners: &[i64], ring_offsets: &[usize], n_points: usize) -> RingEdges {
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

/// Result of [`check_polyhedra`]: per ring the largest distance of a corner from the
/// ring's plane, per polyhedron whether it is closed and its volume.
pub type PolyhedraCheck = (Vec<f64>, Vec<bool>, Vec<f64>);

/// Planarity, closedness and volume of many polyhedra in one pass.
///
/// * `pts`: interleaved `x, y, z`; `corners`, `ring_offsets`: the rings (CSR);
///   `face_rings`: CSR offsets of each face's rings (outer ring first);
/// * `face_poly`: the polyhedron (`0..n_poly`) of each face; `n_poly` at most the number
///   of faces plus the number of points (more is not a size the inputs can describe).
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
) -> Result<PolyhedraCheck> {
    let n_points = validate::tuples("pts", pts.len(), 3)?;
    let nr = validate::csr("ring_offsets", ring_offsets, corners.len())?;
    let nf = validate::csr("face_rings", face_rings, nr)?;
    check_ids(corners, n_points, "pts")?;
    validate::fits_u32("pts", n_points)?;
    validate::length("face_poly", face_poly.len(), nf, "one per face")?;
    validate::at_most("n_poly", n_poly, nf + n_points)?;
    validate::indices("face_poly", face_poly, n_poly)?;
    validate::finite_points("pts", pts, 3, corners)?;
    let p = |c: usize| v3::at(pts, corners[c] as usize);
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
                vol += v3::dot(o, v3::cross(v3::sub(a, o), v3::sub(b, o)));
                let cr = v3::cross(v3::sub(a, q0), v3::sub(b, q0));
                for k in 0..3 {
                    va[k] += cr[k];
                }
            }
            let len = v3::norm(va);
            if len > 0.0 {
                let nrm = [va[0] / len, va[1] / len, va[2] / len];
                for c in c0..c1 {
                    *d = d.max(v3::dot(v3::sub(p(c), q0), nrm).abs());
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

/// Distinct undirected edges of many rings (CSR `corners`, `ring_offsets`; corners are
/// point ids in `0..n_points`), see [`RingEdges`].
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when `ring_offsets` is not
/// CSR over `corners` or a corner is out of range.
pub fn ring_edges(corners: &[i64], ring_offsets: &[usize], n_points: usize) -> Result<RingEdges> {
    validate::csr("ring_offsets", ring_offsets, corners.len())?;
    check_ids(corners, n_points, "n_points")?;
    // the buckets only need the points used (`n_points` may be any larger count)
    let used = corners.iter().max().map_or(0, |&v| v as usize + 1);
    Ok(edge_index(corners, ring_offsets, used))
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
) -> Result<RoofEdgeKinds> {
    let n_points = validate::tuples("pos", pos.len(), 3)?;
    let nr = validate::csr("ring_offsets", ring_offsets, corners.len())?;
    let nf = validate::csr("face_rings", face_rings, nr)?;
    check_ids(corners, n_points, "pos")?;
    validate::length("normals", normals.len(), 3 * nf, "3 per face")?;
    validate::length("face_group", face_group.len(), nf, "one per face")?;
    validate::length("face_part", face_part.len(), nf, "one per face")?;
    validate::length("face_src", face_src.len(), nf, "one per face")?;
    let ng = validate::tuples("group_up", group_up.len(), 3)?;
    validate::indices("face_group", face_group, ng)?;
    let nc = corners.len();
    validate::tuples("edge_corners", edge_corners.len(), 2)?;
    validate::indices("edge_corners", edge_corners, nc)?;
    validate::finite_points("pos", pos, 3, corners)?;
    validate::finite("normals", normals)?;
    validate::finite("group_up", group_up)?;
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
    let p = |v: usize| v3::at(pos, v);
    let nrm = |f: usize| v3::at(normals, f);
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
        let d = v3::sub(
            p(corners[corner_next[c1] as usize] as usize),
            p(corners[c1] as usize),
        );
        let g = 3 * face_group[f1] as usize;
        let hz = v3::dot(d, [group_up[g], group_up[g + 1], group_up[g + 2]]);
        let horizontal = hz.abs() <= 1e-7 * v3::norm(d).max(1e-12);
        kind[e] = if gable {
            if p1 == PART_GABLE && p2 == PART_GABLE {
                EDGE_SEAM
            } else {
                EDGE_RAKE
            }
        } else if s1 && s2 {
            let cr = v3::cross(nrm(f1), nrm(f2));
            let turn = v3::dot(cr, d);
            if face_src[f1] == face_src[f2] {
                if horizontal {
                    EDGE_BREAK
                } else {
                    EDGE_SEAM
                }
            } else if v3::norm(cr) < 1e-6 {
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

    #[test]
    fn bad_arguments_are_errors_naming_them() {
        let (pts, corners, offs) = cube();
        let fr: Vec<usize> = (0..=6).collect();
        let cp = |p: &[f64], c: &[i64], o: &[usize], f: &[usize], g: &[i64], n: usize| {
            check_polyhedra(p, c, o, f, g, n).unwrap_err().arg()
        };
        assert_eq!(
            cp(&pts, &corners, &offs[..6], &fr, &[0; 6], 1),
            "ring_offsets"
        );
        assert_eq!(
            cp(&pts, &corners, &offs, &fr[..6], &[0; 5], 1),
            "face_rings"
        );
        // face rings that go back used to index past the rings
        assert_eq!(
            cp(&pts, &corners, &offs, &[0, 5, 3, 6], &[0; 3], 1),
            "face_rings"
        );
        assert_eq!(cp(&pts, &corners, &offs, &fr, &[0; 5], 1), "face_poly");
        assert_eq!(cp(&pts, &corners, &offs, &fr, &[0; 6], 1 << 40), "n_poly");
        assert_eq!(cp(&pts[..23], &corners, &offs, &fr, &[0; 6], 1), "pts");
        let mut bad = corners.clone();
        bad[3] = 8;
        assert_eq!(cp(&pts, &bad, &offs, &fr, &[0; 6], 1), "corners");
        let mut nan = pts.clone();
        nan[5] = f64::NAN;
        assert_eq!(cp(&nan, &corners, &offs, &fr, &[0; 6], 1), "pts");
        // empty polyhedra are closed
        let (_, closed, vol) = check_polyhedra(&[], &[], &[0], &[0], &[], 0).unwrap();
        assert!(closed.is_empty() && vol.is_empty());

        assert_eq!(
            ring_edges(&corners, &offs[1..], 8).unwrap_err().arg(),
            "ring_offsets"
        );
        assert_eq!(
            ring_edges(&[0, -1, 2], &[0, 3], 8).unwrap_err().arg(),
            "corners"
        );
        // a huge point count does not size the buckets
        let (ep, _, _) = ring_edges(&corners, &offs, 1 << 40).unwrap();
        assert_eq!(ep.len(), 24);

        let normals = [0.0; 18];
        let (_, _, ec) = ring_edges(&corners, &offs, 8).unwrap();
        let up = [0.0, 0.0, 1.0];
        let src = [0, 1, 2, 3, 4, 5];
        let rk = |ring: &[usize], n: &[f64], g: &[i64], u: &[f64], ec: &[i64]| {
            roof_edge_kinds(&pts, &corners, ring, &fr, n, g, u, &[1; 6], &src, ec)
                .unwrap_err()
                .arg()
        };
        assert_eq!(
            rk(&[0, 4, 3, 12, 16, 20, 24], &normals, &[0; 6], &up, &ec),
            "ring_offsets"
        );
        assert_eq!(rk(&offs, &normals[..15], &[0; 6], &up, &ec), "normals");
        assert_eq!(
            rk(&offs, &normals, &[0, 0, 0, 0, 0, 1], &up, &ec),
            "face_group"
        );
        assert_eq!(rk(&offs, &normals, &[0; 6], &up[..2], &ec), "group_up");
        assert_eq!(rk(&offs, &normals, &[0; 6], &up, &ec[..23]), "edge_corners");
        assert_eq!(rk(&offs, &normals, &[0; 6], &up, &[0, 24]), "edge_corners");
        assert_eq!(rk(&offs, &[f64::NAN; 18], &[0; 6], &up, &ec), "normals");
        // no faces, no edges
        let r = roof_edge_kinds(&[], &[], &[0], &[0], &[], &[], &[], &[], &[], &[]);
        assert_eq!(r, Ok((vec![], vec![], vec![])));
    }
}
