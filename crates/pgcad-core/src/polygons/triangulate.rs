//! Batch triangulation of planar polygons with holes: convex rings fanned, polygons
//! with holes swept into monotone pieces ([`monotone`]), the rest (and what the sweep
//! refuses) ear-clipped.

use super::monotone;
use crate::buffers;
use crate::error::Result;
use crate::validate;
use crate::vector::{v2, v3};

/// Triangulate many polygons with holes in one call.
///
/// * `coords`: flat `x0, y0, x1, y1, ...` of every ring vertex (2D, in each polygon's own
///   frame), finite.
/// * `ring_offsets`: CSR offsets into vertices (length `n_rings + 1`, from 0 to
///   `n_vertices`).
/// * `poly_offsets`: CSR offsets into rings (length `n_polys + 1`, from 0 to `n_rings`);
///   the first ring of a polygon is its outer ring.
///
/// Returns the flat triangle list as global vertex indices (three per triangle) and, per
/// polygon, the CSR offsets into triangles (length `n_polys + 1`).
///
/// A polygon with holes is cut into monotone pieces by a sweep and those are
/// triangulated ([`monotone::triangulate`]: `O(n log n)`, every ring vertex a corner
/// and every ring edge a triangle edge, so the triangles meet the faces around the holes
/// without T-junctions); where that sweep's check refuses it (touching rings), and for
/// concave polygons without holes, earcut.
///
/// Degenerate rings are handled per ring, never for the batch: repeated consecutive
/// vertices are skipped, a hole with fewer than three distinct vertices or no area is
/// left out (it removes nothing), and a polygon whose outer ring has fewer than three
/// distinct vertices or no area gets no triangles (its two offsets are equal: that is
/// the report). The other polygons of the batch are triangulated as usual.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when `coords` has an odd
/// length, more than `2^32` vertices or a non-finite value, or an offsets array is not
/// CSR as above.
pub fn triangulate_batch(
    coords: &[f64],
    ring_offsets: &[usize],
    poly_offsets: &[usize],
) -> Result<(Vec<u32>, Vec<usize>)> {
    let nv = validate::tuples("coords", coords.len(), 2)?;
    validate::fits_u32("coords", nv)?;
    let nr = validate::csr("ring_offsets", ring_offsets, nv)?;
    validate::csr("poly_offsets", poly_offsets, nr)?;
    validate::finite("coords", coords)?;
    Ok(triangulate_checked(coords, ring_offsets, poly_offsets))
}

/// [`triangulate_batch`] on checked arguments.
fn triangulate_checked(
    coords: &[f64],
    ring_offsets: &[usize],
    poly_offsets: &[usize],
) -> (Vec<u32>, Vec<usize>) {
    let n_polys = poly_offsets.len() - 1;
    let mut tris: Vec<u32> = buffers::with_capacity(coords.len() * 3 / 2);
    let mut tri_offsets = Vec::with_capacity(n_polys + 1);
    tri_offsets.push(0usize);
    let mut buf: Vec<f64> = Vec::new();
    let mut ids: Vec<u32> = Vec::new();
    let mut holes: Vec<usize> = Vec::new();
    for p in 0..n_polys {
        let (r0, r1) = (poly_offsets[p], poly_offsets[p + 1]);
        let (v0, v1) = (ring_offsets[r0], ring_offsets[r1]);
        let n = v1 - v0;
        if r1 == r0 || ring_offsets[r0 + 1] - v0 < 3 {
            tri_offsets.push(tris.len() / 3);
            continue;
        }
        if r1 - r0 == 1 && is_strictly_convex(&coords[2 * v0..2 * v1]) {
            // Convex rings (most faces of a city: walls, rectangles) are fanned directly.
            for k in 1..n - 1 {
                tris.extend_from_slice(&[v0 as u32, (v0 + k) as u32, (v0 + k + 1) as u32]);
            }
            tri_offsets.push(tris.len() / 3);
            continue;
        }
        buf.clear();
        ids.clear();
        holes.clear();
        for r in r0..r1 {
            let start = ids.len();
            push_ring(
                coords,
                ring_offsets[r],
                ring_offsets[r + 1],
                &mut buf,
                &mut ids,
            );
            if ids.len() - start < 3 || ring_area2(&buf[2 * start..]) == 0.0 {
                if r == r0 {
                    break; // no outer ring: no triangles
                }
                buf.truncate(2 * start);
                ids.truncate(start);
                continue; // a hole without area removes nothing
            }
            if r > r0 {
                if outside(
                    &buf[2 * start..],
                    &buf[..2 * holes.first().unwrap_or(&start)],
                ) {
                    buf.truncate(2 * start);
                    ids.truncate(start);
                    continue; // not a hole of this polygon (earcut may not end on it)
                }
                holes.push(start);
            }
        }
        if ids.len() >= 3 {
            // holes: the monotone sweep (n log n); earcut where its check refuses them
            let swept = if holes.is_empty() {
                None
            } else {
                monotone::triangulate(&buf, &holes)
            };
            if let Some(local) = swept {
                tris.extend(local.into_iter().map(|i| ids[i]));
            } else if let Ok(local) = earcutr::earcut(&buf, &holes, 2) {
                // earcut fails only on malformed hole indices (not made here): no triangles
                tris.extend(local.into_iter().map(|i| ids[i]));
            }
        }
        tri_offsets.push(tris.len() / 3);
    }
    (tris, tri_offsets)
}

/// Append the vertices `v0..v1` of a ring to `buf` (x, y) and `ids`, without repeated
/// consecutive vertices (the last one repeating the first included).
fn push_ring(coords: &[f64], v0: usize, v1: usize, buf: &mut Vec<f64>, ids: &mut Vec<u32>) {
    let start = ids.len();
    for v in v0..v1 {
        let p = [coords[2 * v], coords[2 * v + 1]];
        if ids.len() > start && buf[buf.len() - 2..] == p {
            continue;
        }
        buf.extend_from_slice(&p);
        ids.push(v as u32);
    }
    while ids.len() > start + 1 && buf[buf.len() - 2..] == buf[2 * start..2 * start + 2] {
        buf.truncate(buf.len() - 2);
        ids.pop();
    }
}

/// Whether a vertex of `hole` lies outside the ring `outer` (flat x, y pairs), farther
/// from it than `1e-9` of its size: such a ring is no hole of the polygon.
fn outside(hole: &[f64], outer: &[f64]) -> bool {
    let n = outer.len() / 2;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in outer.chunks_exact(2) {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let tol = 1e-9 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let edge = |i: usize| {
        let j = if i + 1 == n { 0 } else { i + 1 };
        (
            [outer[2 * i], outer[2 * i + 1]],
            [outer[2 * j], outer[2 * j + 1]],
        )
    };
    hole.chunks_exact(2).any(|q| {
        let q = [q[0], q[1]];
        if q[0] < lo[0] - tol || q[0] > hi[0] + tol || q[1] < lo[1] - tol || q[1] > hi[1] + tol {
            return true;
        }
        let mut inside = false;
        for i in 0..n {
            let (a, b) = edge(i);
            if (a[1] > q[1]) != (b[1] > q[1])
                && q[0] < a[0] + (q[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
            {
                inside = !inside;
            }
        }
        if inside {
            return false;
        }
        // outside: by more than the tolerance from every edge
        let d2 = (0..n)
            .map(|i| {
                let (a, b) = edge(i);
                let (ab, aq) = (v2::sub(b, a), v2::sub(q, a));
                let t = (v2::dot(aq, ab) / v2::dot(ab, ab).max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
                let e = v2::sub(aq, [ab[0] * t, ab[1] * t]);
                v2::dot(e, e)
            })
            .fold(f64::INFINITY, f64::min);
        d2.sqrt() > tol
    })
}

/// Twice the signed area of a ring (flat x, y pairs; shoelace).
fn ring_area2(ring: &[f64]) -> f64 {
    let n = ring.len() / 2;
    (0..n)
        .map(|i| {
            let j = if i + 1 == n { 0 } else { i + 1 };
            ring[2 * i] * ring[2 * j + 1] - ring[2 * j] * ring[2 * i + 1]
        })
        .sum()
}

/// Triangulate many planar 3D polygons with holes in one call.
///
/// * `coords`: flat `x, y, z` of every ring vertex, finite.
/// * `normals`: flat `x, y, z` of the normal of every polygon (its orientation); where
///   it is zero, the Newell normal of the polygon's outer ring is used; a polygon whose
///   normal is not finite (a broken face) gets no triangles.
/// * `ring_offsets`, `poly_offsets`: as in [`triangulate_batch`].
///
/// Each polygon is projected on the world plane its normal is most aligned with and
/// triangulated as in [`triangulate_batch`]; every triangle is returned counter-clockwise seen from the normal.
/// Degenerate rings are handled per ring as in [`triangulate_batch`].
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when an array has the
/// wrong length, a coordinate is not finite, or an offsets array is not CSR.
pub fn triangulate_batch_3d(
    coords: &[f64],
    normals: &[f64],
    ring_offsets: &[usize],
    poly_offsets: &[usize],
) -> Result<(Vec<u32>, Vec<usize>)> {
    let nv = validate::tuples("coords", coords.len(), 3)?;
    validate::fits_u32("coords", nv)?;
    let nr = validate::csr("ring_offsets", ring_offsets, nv)?;
    let n_polys = validate::csr("poly_offsets", poly_offsets, nr)?;
    validate::length("normals", normals.len(), 3 * n_polys, "3 per polygon")?;
    validate::finite("coords", coords)?;
    let mut uv = buffers::filled(2 * nv, 0.0f64);
    let mut up = vec![true; n_polys];
    let mut skip = vec![false; n_polys];
    for p in 0..n_polys {
        let (r0, r1) = (poly_offsets[p], poly_offsets[p + 1]);
        let mut nrm = v3::at(normals, p);
        if !nrm.iter().all(|c| c.is_finite()) {
            skip[p] = true; // a broken face: no triangles
            continue;
        }
        if nrm == [0.0; 3] {
            // no orientation given: the outer ring's own (Newell) normal
            if r1 > r0 {
                let (c0, c1) = (ring_offsets[r0], ring_offsets[r0 + 1]);
                for c in c0..c1 {
                    let a = v3::at(coords, c);
                    let b = v3::at(coords, if c + 1 == c1 { c0 } else { c + 1 });
                    nrm = v3::add(nrm, v3::cross(a, b));
                }
            }
        }
        let ax = (0..3)
            .max_by(|&a, &b| nrm[a].abs().total_cmp(&nrm[b].abs()))
            .unwrap_or(2);
        let (i, j) = [(1, 2), (2, 0), (0, 1)][ax];
        up[p] = nrm[ax] > 0.0;
        for v in ring_offsets[r0]..ring_offsets[r1] {
            uv[2 * v] = coords[3 * v + i];
            uv[2 * v + 1] = coords[3 * v + j];
        }
    }
    let (mut tris, mut offs) = triangulate_checked(&uv, ring_offsets, poly_offsets);
    if skip.iter().any(|&s| s) {
        let mut kept = Vec::with_capacity(tris.len());
        let mut o = vec![0usize; n_polys + 1];
        for p in 0..n_polys {
            if !skip[p] {
                kept.extend_from_slice(&tris[3 * offs[p]..3 * offs[p + 1]]);
            }
            o[p + 1] = kept.len() / 3;
        }
        (tris, offs) = (kept, o);
    }
    for p in 0..n_polys {
        for t in offs[p]..offs[p + 1] {
            let (a, b, c) = (
                tris[3 * t] as usize,
                tris[3 * t + 1] as usize,
                tris[3 * t + 2] as usize,
            );
            let cr = (uv[2 * b] - uv[2 * a]) * (uv[2 * c + 1] - uv[2 * a + 1])
                - (uv[2 * b + 1] - uv[2 * a + 1]) * (uv[2 * c] - uv[2 * a]);
            if (cr < 0.0) == up[p] {
                tris.swap(3 * t + 1, 3 * t + 2);
            }
        }
    }
    Ok((tris, offs))
}

/// Whether a ring (flat x, y pairs) turns the same way at every corner, with no
/// collinear or repeated corners (so a fan from the first vertex is a valid triangulation).
fn is_strictly_convex(ring: &[f64]) -> bool {
    let n = ring.len() / 2;
    if n == 3 {
        let cr =
            (ring[2] - ring[0]) * (ring[5] - ring[1]) - (ring[3] - ring[1]) * (ring[4] - ring[0]);
        return cr != 0.0;
    }
    let p = |i: usize| (ring[2 * (i % n)], ring[2 * (i % n) + 1]);
    let mut sign = 0.0f64;
    for i in 0..n {
        let (a, b, c) = (p(i), p(i + 1), p(i + 2));
        let cr = (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0);
        if cr == 0.0 {
            return false;
        }
        if sign == 0.0 {
            sign = cr.signum();
        } else if cr.signum() != sign {
            return false;
        }
    }
    // A star polygon turns the same way at every corner too; its fan area would differ.
    // Convex rings wind exactly once: check the winding via the shoelace of the ring.
    let mut area2 = 0.0;
    for i in 0..n {
        let (a, b) = (p(i), p(i + 1));
        area2 += a.0 * b.1 - b.0 * a.1;
    }
    let fan: f64 = (1..n - 1)
        .map(|k| {
            let (a, b, c) = (p(0), p(k), p(k + 1));
            ((b.0 - a.0) * (c.1 - a.1) - (c.0 - a.0) * (b.1 - a.1)).abs()
        })
        .sum();
    (fan - area2.abs()).abs() <= 1e-9 * area2.abs().max(f64::MIN_POSITIVE)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(coords: &[f64], t: &[u32]) -> f64 {
        let p = |i: u32| (coords[2 * i as usize], coords[2 * i as usize + 1]);
        t.chunks(3)
            .map(|c| {
                let (a, b, cc) = (p(c[0]), p(c[1]), p(c[2]));
                ((b.0 - a.0) * (cc.1 - a.1) - (cc.0 - a.0) * (b.1 - a.1)).abs() / 2.0
            })
            .sum()
    }

    #[test]
    fn square_with_hole() {
        let coords = [
            0.0, 0.0, 10.0, 0.0, 10.0, 10.0, 0.0, 10.0, // outer
            4.0, 4.0, 4.0, 6.0, 6.0, 6.0, 6.0, 4.0, // hole
            0.0, 0.0, 1.0, 0.0, 0.0, 1.0, // triangle
        ];
        let (t, off) = triangulate_batch(&coords, &[0, 4, 8, 11], &[0, 2, 3]).unwrap();
        assert_eq!(off, vec![0, 8, 9]);
        assert!((area(&coords, &t[..24]) - 96.0).abs() < 1e-9);
        assert!((area(&coords, &t[24..]) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn convex_fast_path_and_concave_rings() {
        // A concave L-shape must not be fanned; a pentagram turns one way but is not convex.
        let l = [0.0, 0.0, 2.0, 0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 2.0, 0.0, 2.0];
        let (t, _) = triangulate_batch(&l, &[0, 6], &[0, 1]).unwrap();
        assert!((area(&l, &t) - 3.0).abs() < 1e-12);
        let star: Vec<f64> = (0..5)
            .flat_map(|k| {
                let a = (k as f64) * 4.0 * std::f64::consts::PI / 5.0;
                [a.cos(), a.sin()]
            })
            .collect();
        assert!(!is_strictly_convex(&star));
        let quad = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
        assert!(is_strictly_convex(&quad));
    }

    #[test]
    fn triangles_follow_the_normal_in_3d() {
        // A unit square in the xz plane, seen from -y (normal (0, -1, 0)).
        let c = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0];
        for sign in [1.0, -1.0] {
            let (t, _) = triangulate_batch_3d(&c, &[0.0, -sign, 0.0], &[0, 4], &[0, 1]).unwrap();
            for tri in t.chunks(3) {
                let p = |k: u32| {
                    [
                        c[3 * k as usize],
                        c[3 * k as usize + 1],
                        c[3 * k as usize + 2],
                    ]
                };
                let (a, b, d) = (p(tri[0]), p(tri[1]), p(tri[2]));
                let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let e2 = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
                let ny = e1[2] * e2[0] - e1[0] * e2[2];
                assert!(ny * -sign > 0.0);
            }
        }
    }

    #[test]
    fn bad_offsets_are_an_error() {
        assert!(triangulate_batch(&[0.0; 6], &[0, 5], &[0, 1]).is_err());
        let sq = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
        for (rings, polys, arg) in [
            (&[0, 4][..], &[0, 2][..], "poly_offsets"),
            (&[0, 5, 4][..], &[0, 2][..], "ring_offsets"),
            (&[1, 4][..], &[0, 1][..], "ring_offsets"),
            (&[][..], &[0][..], "ring_offsets"),
            (&[0, 4][..], &[][..], "poly_offsets"),
        ] {
            let e = triangulate_batch(&sq, rings, polys).unwrap_err();
            assert_eq!(e.arg(), arg, "{e}");
        }
        let mut nan = sq;
        nan[3] = f64::NAN;
        assert_eq!(
            triangulate_batch(&nan, &[0, 4], &[0, 1]).unwrap_err().arg(),
            "coords"
        );
        assert_eq!(
            triangulate_batch(&sq[..7], &[0, 4], &[0, 1])
                .unwrap_err()
                .arg(),
            "coords"
        );
        let e = triangulate_batch_3d(&[0.0; 12], &[0.0, 0.0], &[0, 4], &[0, 1]).unwrap_err();
        assert_eq!(e.arg(), "normals");
        // a zero normal: the ring's own; a NaN normal: no triangles for that polygon
        let sq3 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0];
        let (t, _) = triangulate_batch_3d(&sq3, &[0.0; 3], &[0, 4], &[0, 1]).unwrap();
        assert_eq!(t.len(), 6);
        let two = [sq3, sq3].concat();
        let nrm = [f64::NAN, 0.0, 1.0, 0.0, 0.0, 1.0];
        let (t, o) = triangulate_batch_3d(&two, &nrm, &[0, 4, 8], &[0, 1, 2]).unwrap();
        assert_eq!((t.len(), o), (6, vec![0, 0, 2]));
        assert!(t.iter().all(|&v| v >= 4));
        let e = triangulate_batch_3d(&[0.0; 12], &[0.0, 0.0, 1.0], &[0, 5, 4], &[0, 2]);
        assert_eq!(e.unwrap_err().arg(), "ring_offsets");
        assert_eq!(triangulate_batch(&[], &[0], &[0]), Ok((vec![], vec![0])));
    }

    #[test]
    fn degenerate_rings_cost_only_themselves() {
        // earcut looped forever on this outer triangle with two degenerate holes (a
        // doubled point, and a ring through it with a repeated corner)
        let rings: [&[f64]; 3] = [
            &[
                8.911272873731255,
                9.781111877004136,
                3.67724622858563,
                2.5166517758152427,
                1.1082077354630926,
                4.362319172994092,
            ],
            &[3.0, 3.0, 3.0, 3.0],
            &[3.0, 2.0, 3.0, 3.0, 3.0, 3.0, 0.0, 0.0],
        ];
        let coords: Vec<f64> = rings.concat();
        let (t, off) = triangulate_batch(&coords, &[0, 3, 5, 9], &[0, 3]).unwrap();
        assert_eq!(off, vec![0, 1]);
        assert!((area(&coords, &t) - area(&coords, &[0, 1, 2])).abs() < 1e-12);
        // one- and two-point rings and a zero-area outer ring beside a square: the
        // square is triangulated, the others get no triangles
        let coords = [
            0.0, 0.0, 1.0, 1.0, // a 2-point outer ring
            5.0, 5.0, // a 1-point outer ring
            0.0, 0.0, 1.0, 0.0, 2.0, 0.0, // a flat triangle
            0.0, 0.0, 4.0, 0.0, 4.0, 4.0, 0.0, 4.0, 1.0, 1.0, 1.0, 1.0, 2.0,
            2.0, // square, holes
        ];
        let (t, off) =
            triangulate_batch(&coords, &[0, 2, 3, 6, 10, 11, 12, 13], &[0, 1, 2, 3, 7]).unwrap();
        assert_eq!(&off[..4], &[0, 0, 0, 0]);
        assert_eq!(off[4], 2);
        assert!((area(&coords, &t) - 16.0).abs() < 1e-12);
        assert!(t.iter().all(|&v| (6..10).contains(&v)));
    }
}
