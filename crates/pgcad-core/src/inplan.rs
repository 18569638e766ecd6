//! Whether points lie in plan polygons given as flat rings, as GEOS answers it.
//!
//! The street context asks, for every wall and every road surface whose box holds the
//! wall's centre, whether the centre lies in the road (then the road is at distance 0).
//! Through shapely that meant one polygon per candidate road and a prepared
//! point-in-polygon test per pair. Here the rings are the model's corners and each pair
//! is GEOS's ray-crossing count (`RayCrossingCounter`: the segments of every ring of
//! the polygon, a point on one of them on the boundary) with GEOS's orientation filter
//! (`CGAlgorithmsDD::orientationIndexFilter`). Where that filter cannot tell a sign in
//! double precision (GEOS then turns to double-double arithmetic) the pair is reported
//! unsure, for the caller to ask GEOS itself; every other answer is exact, so the same.

use crate::error::{CoreError, Result};
use crate::validate;

/// A pair whose answer needs more than double precision (ask GEOS).
pub const UNSURE: i8 = -1;

/// For each pair `(pair_point[p], pair_face[p])`: 1 when the point (of `points`, `2 n`
/// interleaved x, y) lies in the closed polygon of the face (interior or boundary), 0
/// when outside, [`UNSURE`] when double precision cannot tell.
///
/// Face `f` has the rings `face_off[f]..face_off[f + 1]`; ring `r` the corners
/// `ring_off[r]..ring_off[r + 1]` of `xy` (`2 c` interleaved x, y), each ring closed
/// from its last corner back to its first. A point counts as inside when an odd number
/// of ring segments (holes included) cross the ray from it towards +x.
///
/// # Errors
/// [`CoreError`] naming the argument for odd lengths, pairs of different lengths, ids
/// out of range, offsets that are not CSR, or a coordinate that is not finite.
pub fn points_in_faces(
    points: &[f64],
    pair_point: &[i64],
    pair_face: &[i64],
    xy: &[f64],
    ring_off: &[i64],
    face_off: &[i64],
) -> Result<Vec<i8>> {
    let n = validate::tuples("points", points.len(), 2)?;
    let c = validate::tuples("xy", xy.len(), 2)?;
    validate::length(
        "pair_face",
        pair_face.len(),
        pair_point.len(),
        "as many as pair_point",
    )?;
    validate::finite("points", points)?;
    validate::finite("xy", xy)?;
    validate::fits_u32("xy", c)?;
    let ring_off = offsets("ring_off", ring_off)?;
    let face_off = offsets("face_off", face_off)?;
    let r = validate::csr("ring_off", &ring_off, c)?;
    let k = validate::csr("face_off", &face_off, r)?;
    validate::indices("pair_point", pair_point, n)?;
    validate::indices("pair_face", pair_face, k)?;
    let at = |i: usize| [xy[2 * i], xy[2 * i + 1]];
    // faces with many segments: their segments by horizontal band, built once per face
    let mut bands: Vec<Option<Bands>> = (0..k).map(|_| None).collect();
    let out = pair_point
        .iter()
        .zip(pair_face)
        .map(|(&p, &f)| {
            let q = [points[2 * p as usize], points[2 * p as usize + 1]];
            let f = f as usize;
            let mut rc = Crossings::default();
            let (r0, r1) = (face_off[f], face_off[f + 1]);
            if ring_off[r1] - ring_off[r0] > BANDED {
                let b = bands[f].get_or_insert_with(|| Bands::new(xy, &ring_off[r0..=r1]));
                for &[i, j] in b.at(q[1]) {
                    rc.count(q, at(i as usize), at(j as usize));
                }
                return rc.answer();
            }
            for ring in r0..r1 {
                let (s, e) = (ring_off[ring], ring_off[ring + 1]);
                for i in s..e {
                    let j = if i + 1 == e { s } else { i + 1 };
                    rc.count(q, at(i), at(j));
                }
            }
            rc.answer()
        })
        .collect();
    Ok(out)
}

/// Faces with more segments than this have their segments banded ([`Bands`]).
const BANDED: usize = 16;

/// The segments of one face by horizontal band: a segment is in every band its `y`
/// range meets, so the band of a point's `y` holds every segment whose `y` range holds
/// it (the only ones that count for the point: the others neither cross its ray nor
/// hold it).
struct Bands {
    y0: f64,
    y1: f64,
    h: f64,
    n: usize,
    /// The segments of band `b` are `seg[start[b]..start[b + 1]]`, as corner pairs.
    start: Vec<usize>,
    seg: Vec<[u32; 2]>,
}

impl Bands {
    /// The bands of the rings `ring_off[0]..ring_off[last]` of `xy` (about 4 segments
    /// a band).
    fn new(xy: &[f64], ring_off: &[usize]) -> Bands {
        let mut all: Vec<[u32; 2]> = Vec::new();
        for w in ring_off.windows(2) {
            let (s, e) = (w[0], w[1]);
            all.extend((s..e).map(|i| [i as u32, if i + 1 == e { s } else { i + 1 } as u32]));
        }
        let y = |i: u32| xy[2 * i as usize + 1];
        let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
        for &[i, _] in &all {
            y0 = y0.min(y(i));
            y1 = y1.max(y(i));
        }
        let n = (all.len() / 4).max(1);
        let h = (y1 - y0) / n as f64; // (finite: so is every y - y0 below it)
        let mut b = Bands {
            y0,
            y1,
            h,
            n: if h > 0.0 && h.is_finite() { n } else { 1 },
            start: Vec::new(),
            seg: Vec::new(),
        };
        let mut count = vec![0usize; b.n + 1];
        let span = |b: &Bands, [i, j]: [u32; 2]| {
            let (a, c) = (y(i), y(j));
            (b.band(a.min(c)), b.band(a.max(c)))
        };
        for &s in &all {
            let (lo, hi) = span(&b, s);
            for c in lo..=hi {
                count[c + 1] += 1;
            }
        }
        for c in 1..count.len() {
            count[c] += count[c - 1];
        }
        let mut fill = count.clone();
        let mut seg = vec![[0u32; 2]; count[b.n]];
        for &s in &all {
            let (lo, hi) = span(&b, s);
            for c in lo..=hi {
                seg[fill[c]] = s;
                fill[c] += 1;
            }
        }
        b.start = count;
        b.seg = seg;
        b
    }

    /// The band of `y` (monotone in `y`, clamped).
    fn band(&self, y: f64) -> usize {
        if self.n == 1 {
            return 0;
        }
        ((y - self.y0) / self.h)
            .floor()
            .clamp(0.0, (self.n - 1) as f64) as usize
    }

    /// The segments whose `y` range may hold `y` (none outside the face's range).
    fn at(&self, y: f64) -> &[[u32; 2]] {
        if !(y >= self.y0 && y <= self.y1) {
            return &[];
        }
        let b = self.band(y);
        &self.seg[self.start[b]..self.start[b + 1]]
    }
}

/// CSR offsets as `usize` (a negative value is refused by name).
fn offsets(arg: &'static str, off: &[i64]) -> Result<Vec<usize>> {
    off.iter()
        .map(|&v| {
            usize::try_from(v)
                .map_err(|_| CoreError::offsets(arg, format!("holds the negative value {v}")))
        })
        .collect()
}

/// GEOS's ray-crossing count of one point against segments.
#[derive(Default)]
struct Crossings {
    crossings: usize,
    on_segment: bool,
    unsure: bool,
}

impl Crossings {
    /// `RayCrossingCounter::countSegment(p1, p2)` for the point `q`.
    fn count(&mut self, q: [f64; 2], p1: [f64; 2], p2: [f64; 2]) {
        // strictly to the left of the point
        if p1[0] < q[0] && p2[0] < q[0] {
            return;
        }
        if q[0] == p2[0] && q[1] == p2[1] {
            self.on_segment = true;
            return;
        }
        // horizontal segments: only whether the point lies on it
        if p1[1] == q[1] && p2[1] == q[1] {
            let (lo, hi) = if p1[0] > p2[0] {
                (p2[0], p1[0])
            } else {
                (p1[0], p2[0])
            };
            if q[0] >= lo && q[0] <= hi {
                self.on_segment = true;
            }
            return;
        }
        // an upward edge holds its start, a downward edge its end
        if (p1[1] > q[1] && p2[1] <= q[1]) || (p2[1] > q[1] && p1[1] <= q[1]) {
            let Some(mut sign) = orientation_filter(p1, p2, q) else {
                self.unsure = true;
                return;
            };
            if sign == 0 {
                self.on_segment = true;
                return;
            }
            if p2[1] < p1[1] {
                sign = -sign;
            }
            if sign > 0 {
                self.crossings += 1;
            }
        }
    }

    /// 1 on the boundary or inside, 0 outside, [`UNSURE`].
    fn answer(&self) -> i8 {
        if self.on_segment {
            1
        } else if self.unsure {
            UNSURE
        } else {
            (self.crossings % 2) as i8
        }
    }
}

/// `CGAlgorithmsDD::orientationIndexFilter(pa, pb, pc)`: the orientation of `pc` from
/// the line `pa`-`pb` (1 left, -1 right, 0 on it) where double precision is sure of it,
/// else None.
fn orientation_filter(pa: [f64; 2], pb: [f64; 2], pc: [f64; 2]) -> Option<i8> {
    const DP_SAFE_EPSILON: f64 = 1e-15;
    let detleft = (pa[0] - pc[0]) * (pb[1] - pc[1]);
    let detright = (pa[1] - pc[1]) * (pb[0] - pc[0]);
    let det = detleft - detright;
    let sign = |x: f64| -> i8 {
        if x > 0.0 {
            1
        } else if x < 0.0 {
            -1
        } else {
            0
        }
    };
    let detsum = if detleft > 0.0 {
        if detright <= 0.0 {
            return Some(sign(det));
        }
        detleft + detright
    } else if detleft < 0.0 {
        if detright >= 0.0 {
            return Some(sign(det));
        }
        -detleft - detright
    } else {
        return Some(sign(det));
    };
    let errbound = DP_SAFE_EPSILON * detsum;
    if det >= errbound || -det >= errbound {
        return Some(sign(det));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit square with a hole `[0.25, 0.75]^2`, and a triangle.
    fn shapes() -> (Vec<f64>, Vec<i64>, Vec<i64>) {
        let xy = vec![
            0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, // square
            0.25, 0.25, 0.25, 0.75, 0.75, 0.75, 0.75, 0.25, // hole
            2.0, 0.0, 3.0, 0.0, 2.0, 1.0, // triangle
        ];
        (xy, vec![0, 4, 8, 11], vec![0, 2, 3])
    }

    #[test]
    fn inside_outside_hole_and_boundary() {
        let (xy, ro, fo) = shapes();
        let pts = [
            0.1, 0.1, // in the square
            0.5, 0.5, // in the hole
            1.0, 0.5, // on the square's edge
            0.25, 0.5, // on the hole's edge
            1.5, 0.5, // outside
            2.2, 0.2, // in the triangle
            2.5, 0.5, // on the triangle's slope: GEOS goes on in double-double
            0.0, 0.0, // a corner
        ];
        let pp: Vec<i64> = vec![0, 1, 2, 3, 4, 5, 6, 7, 5];
        let pf: Vec<i64> = vec![0, 0, 0, 0, 0, 1, 1, 0, 0];
        let got = points_in_faces(&pts, &pp, &pf, &xy, &ro, &fo).unwrap();
        assert_eq!(got, vec![1, 0, 1, 1, 0, 1, UNSURE, 1, 0]);
    }

    #[test]
    fn collinear_in_rounding_is_unsure() {
        // (0.2, 0.2) on the line of (0.1, 0.1)-(0.3, 0.3), in rounded decimals: the
        // filter cannot tell, GEOS would go on in double-double
        assert_eq!(orientation_filter([0.1, 0.1], [0.3, 0.3], [0.2, 0.2]), None);
        let xy = [0.1, 0.1, 0.3, 0.3, 0.3, 0.1];
        let got = points_in_faces(&[0.2, 0.2], &[0], &[0], &xy, &[0, 3], &[0, 1]).unwrap();
        assert_eq!(got, vec![UNSURE]);
        assert_eq!(
            orientation_filter([0.0, 0.0], [1.0, 0.0], [0.5, 0.0]),
            Some(0)
        );
        assert_eq!(
            orientation_filter([0.0, 0.0], [1.0, 0.0], [0.5, 1.0]),
            Some(1)
        );
    }

    #[test]
    fn banded_faces_answer_as_the_plain_scan() {
        // a 40-gon with a 20-gon hole (banded), against the plain scan of its segments
        let ring = |n: usize, r: f64| -> Vec<f64> {
            (0..n)
                .flat_map(|k| {
                    let t = k as f64 * std::f64::consts::TAU / n as f64;
                    [r * t.cos(), r * t.sin()]
                })
                .collect()
        };
        let mut xy = ring(40, 10.0);
        xy.extend(ring(20, 4.0).chunks(2).rev().flatten());
        let (ro, fo) = (vec![0i64, 40, 60], vec![0i64, 2]);
        let mut pts = Vec::new();
        for a in 0..60 {
            for b in 0..60 {
                pts.extend([-12.0 + 0.4 * a as f64, -12.0 + 0.4 * b as f64]);
            }
        }
        pts.extend_from_slice(&xy); // every corner: on the boundary
        let m = pts.len() / 2;
        let pp: Vec<i64> = (0..m as i64).collect();
        let got = points_in_faces(&pts, &pp, &vec![0; m], &xy, &ro, &fo).unwrap();
        for (k, &g) in got.iter().enumerate() {
            let q = [pts[2 * k], pts[2 * k + 1]];
            let mut rc = Crossings::default();
            for (s, e) in [(0usize, 40usize), (40, 60)] {
                for i in s..e {
                    let j = if i + 1 == e { s } else { i + 1 };
                    rc.count(q, [xy[2 * i], xy[2 * i + 1]], [xy[2 * j], xy[2 * j + 1]]);
                }
            }
            assert_eq!(g, rc.answer(), "point {k} {q:?}");
        }
        assert!(got.iter().filter(|&&g| g == 1).count() > 1000);
        assert!(got[m - 60..].iter().all(|&g| g == 1));
    }

    #[test]
    fn bad_arguments_are_refused_by_name() {
        let (xy, ro, fo) = shapes();
        let e = points_in_faces(&[0.0, 0.0], &[0], &[5], &xy, &ro, &fo).unwrap_err();
        assert!(e.to_string().contains("pair_face"), "{e}");
        let e = points_in_faces(&[0.0, 0.0], &[0], &[0], &xy, &[0, 4, 8], &fo).unwrap_err();
        assert!(e.to_string().contains("ring_off"), "{e}");
        let e = points_in_faces(&[f64::NAN, 0.0], &[0], &[0], &xy, &ro, &fo).unwrap_err();
        assert!(e.to_string().contains("points"), "{e}");
    }
}
