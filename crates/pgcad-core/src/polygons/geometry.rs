//! Normals, areas and centroids of planar polygons with holes.

use crate::buffers;
use crate::error::Result;
use crate::validate;
use crate::vector::v3;

/// Per polygon: unit normals (3 values), areas, centroids (3 values).
pub type PolygonGeometry = (Vec<f64>, Vec<f64>, Vec<f64>);

/// Unit normal, area and centroid of many planar polygons with holes.
///
/// * `pos`: interleaved `x, y, z` of the vertices (those used finite).
/// * `verts`: the vertex of every ring corner, ring after ring.
/// * `ring_offsets`: CSR offsets of each ring's corners (length `r + 1`, from 0 to the
///   number of corners).
/// * `face_rings`: CSR offsets of each face's rings into the rings (length `n + 1`, from
///   0 to `r`); the first ring of a face is its outer ring, holes run the other way.
///
/// The normal follows the right-hand rule of the outer ring (zero for a degenerate one);
/// every ring is fanned from the first vertex of the face's outer ring, so the area (holes
/// subtracted) and the centroid are exact for planar faces. Returns `(normals, areas,
/// centroids)` with 3, 1 and 3 values per face; a face of zero area gets its first vertex
/// as centroid, a face without rings or with an empty outer ring zeros.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when `pos` is not whole
/// points, an offsets array is not CSR, a vertex id is out of range or a used vertex is
/// not finite.
pub fn polygon_geometry(
    pos: &[f64],
    verts: &[i64],
    ring_offsets: &[usize],
    face_rings: &[usize],
) -> Result<PolygonGeometry> {
    let nv = validate::tuples("pos", pos.len(), 3)?;
    let nr = validate::csr("ring_offsets", ring_offsets, verts.len())?;
    let n = validate::csr("face_rings", face_rings, nr)?;
    validate::indices("verts", verts, nv)?;
    validate::finite_points("pos", pos, 3, verts)?;
    let mut normals = buffers::filled(3 * n, 0.0f64);
    let mut areas = buffers::filled(n, 0.0f64);
    let mut cents = buffers::filled(3 * n, 0.0f64);
    let vertex = |c: usize| v3::at(pos, verts[c] as usize);
    for f in 0..n {
        let (r0, r1) = (face_rings[f], face_rings[f + 1]);
        if r1 == r0 || ring_offsets[r0 + 1] == ring_offsets[r0] {
            continue; // no ring or an empty outer ring: zeros
        }
        let o = vertex(ring_offsets[r0]);
        let mut vo = [0.0f64; 3];
        fan(
            &vertex,
            o,
            ring_offsets[r0],
            ring_offsets[r0 + 1],
            |cr, _, _| {
                vo = v3::add(vo, cr);
            },
        );
        let len = v3::norm(vo);
        let nrm = if len > 0.0 {
            [vo[0] / len, vo[1] / len, vo[2] / len]
        } else {
            [0.0; 3]
        };
        let (mut area, mut cx) = (0.0f64, [0.0f64; 3]);
        for r in r0..r1 {
            fan(
                &vertex,
                o,
                ring_offsets[r],
                ring_offsets[r + 1],
                |cr, a, b| {
                    let w = v3::dot(cr, nrm) / 2.0;
                    area += w;
                    for k in 0..3 {
                        cx[k] += w * (a[k] + b[k]) / 3.0;
                    }
                },
            );
        }
        normals[3 * f..3 * f + 3].copy_from_slice(&nrm);
        areas[f] = area.abs();
        for k in 0..3 {
            cents[3 * f + k] = o[k] + if area != 0.0 { cx[k] / area } else { 0.0 };
        }
    }
    Ok((normals, areas, cents))
}

/// Visit the fan triangles of ring corners `c0..c1` from `o`: `(2 x vector area, a, b)`
/// with `a`, `b` the triangle's corners relative to `o`.
#[inline]
fn fan(
    vertex: &impl Fn(usize) -> [f64; 3],
    o: [f64; 3],
    c0: usize,
    c1: usize,
    mut emit: impl FnMut([f64; 3], [f64; 3], [f64; 3]),
) {
    let mut a = v3::sub(vertex(c0), o);
    for c in c0..c1 {
        let b = v3::sub(vertex(if c + 1 == c1 { c0 } else { c + 1 }), o);
        emit(v3::cross(a, b), a, b);
        a = b;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_a_hole() {
        // 4 x 4 square (CCW) with a 2 x 2 hole (CW) at (1, 1), in the plane z = 2
        let pos = [
            0.0, 0.0, 2.0, 4.0, 0.0, 2.0, 4.0, 4.0, 2.0, 0.0, 4.0, 2.0, //
            1.0, 1.0, 2.0, 1.0, 3.0, 2.0, 3.0, 3.0, 2.0, 3.0, 1.0, 2.0,
        ];
        let verts: Vec<i64> = (0..8).collect();
        let (n, a, c) = polygon_geometry(&pos, &verts, &[0, 4, 8], &[0, 2]).unwrap();
        assert_eq!(n, vec![0.0, 0.0, 1.0]);
        assert!((a[0] - 12.0).abs() < 1e-12);
        assert!(
            (c[0] - 2.0).abs() < 1e-12 && (c[1] - 2.0).abs() < 1e-12 && (c[2] - 2.0).abs() < 1e-12
        );
    }

    #[test]
    fn l_shape_centroid_and_errors() {
        let pos = [
            0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 2.0,
            0.0,
        ];
        let verts: Vec<i64> = (0..6).collect();
        let (_, a, c) = polygon_geometry(&pos, &verts, &[0, 6], &[0, 1]).unwrap();
        assert!((a[0] - 3.0).abs() < 1e-12);
        // centroid of an L of three unit squares: (5/6, 5/6)
        assert!((c[0] - 5.0 / 6.0).abs() < 1e-12 && (c[1] - 5.0 / 6.0).abs() < 1e-12);
        let arg = |r: Result<PolygonGeometry>| r.unwrap_err().arg();
        assert_eq!(arg(polygon_geometry(&pos, &[7], &[0, 1], &[0, 1])), "verts");
        assert_eq!(
            arg(polygon_geometry(&pos, &verts, &[0, 9], &[0, 1])),
            "ring_offsets"
        );
        assert_eq!(
            arg(polygon_geometry(&pos, &verts, &[0, 6], &[0, 2])),
            "face_rings"
        );
        assert_eq!(
            arg(polygon_geometry(&pos, &verts, &[0, 6, 3], &[0, 2])),
            "ring_offsets"
        );
        assert_eq!(
            arg(polygon_geometry(&pos[..17], &verts, &[0, 6], &[0, 1])),
            "pos"
        );
        let mut nan = pos;
        nan[4] = f64::INFINITY;
        assert_eq!(arg(polygon_geometry(&nan, &verts, &[0, 6], &[0, 1])), "pos");
        // an unused non-finite vertex does not matter
        assert!(polygon_geometry(&nan, &[0, 2, 3], &[0, 3], &[0, 1]).is_ok());
        // empty faces: zeros
        let (n, a, _) = polygon_geometry(&pos, &[], &[0, 0], &[0, 0, 1]).unwrap();
        assert_eq!((n, a), (vec![0.0; 6], vec![0.0; 2]));
    }
}
