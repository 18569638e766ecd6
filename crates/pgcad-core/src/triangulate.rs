//! Batch ear-clipping triangulation of planar polygons with holes.

/// Triangulate many polygons with holes in one call.
///
/// * `coords`: flat `x0, y0, x1, y1, ...` of every ring vertex (2D, in each polygon's own frame).
/// * `ring_offsets`: CSR offsets into vertices (length `n_rings + 1`).
/// * `poly_offsets`: CSR offsets into rings (length `n_polys + 1`); the first ring of a polygon is its outer ring.
///
/// Returns the flat triangle list as global vertex indices (three per triangle) and, per
/// polygon, the CSR offsets into triangles (length `n_polys + 1`).
pub fn triangulate_batch(
    coords: &[f64],
    ring_offsets: &[usize],
    poly_offsets: &[usize],
) -> Result<(Vec<u32>, Vec<usize>), String> {
    let n_polys = poly_offsets.len().saturating_sub(1);
    let mut tris: Vec<u32> = Vec::with_capacity(coords.len() * 3 / 2);
    let mut tri_offsets = Vec::with_capacity(n_polys + 1);
    tri_offsets.push(0usize);
    let mut buf: Vec<f64> = Vec::new();
    let mut holes: Vec<usize> = Vec::new();
    for p in 0..n_polys {
        let (r0, r1) = (poly_offsets[p], poly_offsets[p + 1]);
        if r1 < r0 || r1 >= ring_offsets.len() {
            return Err(format!("polygon {p}: ring offsets out of range"));
        }
        let v0 = ring_offsets[r0];
        let v1 = ring_offsets[r1];
        if v1 * 2 > coords.len() || v1 < v0 {
            return Err(format!("polygon {p}: vertex offsets out of range"));
        }
        let n = v1 - v0;
        if r1 == r0 || n < 3 {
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
        buf.extend_from_slice(&coords[2 * v0..2 * v1]);
        holes.clear();
        for r in r0 + 1..r1 {
            holes.push(ring_offsets[r] - v0);
        }
        let local = earcutr::earcut(&buf, &holes, 2).map_err(|e| format!("polygon {p}: {e:?}"))?;
        tris.extend(local.into_iter().map(|i| (i + v0) as u32));
        tri_offsets.push(tris.len() / 3);
    }
    Ok((tris, tri_offsets))
}

/// Triangulate many planar 3D polygons with holes in one call.
///
/// * `coords`: flat `x, y, z` of every ring vertex.
/// * `normals`: flat unit normal `x, y, z` of every polygon (its orientation).
/// * `ring_offsets`, `poly_offsets`: as in [`triangulate_batch`].
///
/// Each polygon is projected on the world plane its normal is most aligned with and
/// ear-clipped; every triangle is returned counter-clockwise seen from the normal.
pub fn triangulate_batch_3d(
    coords: &[f64],
    normals: &[f64],
    ring_offsets: &[usize],
    poly_offsets: &[usize],
) -> Result<(Vec<u32>, Vec<usize>), String> {
    let n_polys = poly_offsets.len().saturating_sub(1);
    if normals.len() != 3 * n_polys {
        return Err(format!("{} normal components for {n_polys} polygons", normals.len()));
    }
    if ring_offsets.last().map_or(0, |&v| v * 3) > coords.len() {
        return Err("ring offsets point past the coordinates".into());
    }
    let nv = coords.len() / 3;
    let mut uv = vec![0.0f64; 2 * nv];
    let mut up = vec![true; n_polys];
    for p in 0..n_polys {
        let nrm = &normals[3 * p..3 * p + 3];
        let ax = (0..3).max_by(|&a, &b| nrm[a].abs().total_cmp(&nrm[b].abs())).unwrap_or(2);
        let (i, j) = [(1, 2), (2, 0), (0, 1)][ax];
        up[p] = nrm[ax] > 0.0;
        let (r0, r1) = (poly_offsets[p], poly_offsets[p + 1]);
        if r1 < r0 || r1 >= ring_offsets.len() {
            return Err(format!("polygon {p}: ring offsets out of range"));
        }
        for v in ring_offsets[r0]..ring_offsets[r1] {
            uv[2 * v] = coords[3 * v + i];
            uv[2 * v + 1] = coords[3 * v + j];
        }
    }
    let (mut tris, offs) = triangulate_batch(&uv, ring_offsets, poly_offsets)?;
    for p in 0..n_polys {
        for t in offs[p]..offs[p + 1] {
            let (a, b, c) = (tris[3 * t] as usize, tris[3 * t + 1] as usize, tris[3 * t + 2] as usize);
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
        return true;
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
                let p = |k: u32| [c[3 * k as usize], c[3 * k as usize + 1], c[3 * k as usize + 2]];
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
    }
}
