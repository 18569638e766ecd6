//! Nearest-segment queries for many points at once (a bulk-loaded R-tree, `rstar`).
//!
//! Street context asks, for every wall of a city, which road boundary segment is nearest
//! and where on it. GEOS answers one point at a time through a priority queue over
//! polygon envelopes (about 20 us a point on a city's road network); a bulk-loaded
//! R-tree of the segments themselves answers in about a microsecond.

use rstar::primitives::{GeomWithData, Line};
use rstar::{PointDistance, RTree};

type Segment = GeomWithData<Line<[f64; 2]>, usize>;

/// The nearest segment of each query point.
#[derive(Debug, Clone, PartialEq)]
pub struct Nearest {
    /// Index of the nearest segment of each point, or -1 when none lies within the
    /// maximum distance.
    pub segment: Vec<i64>,
    /// Its distance (infinity when there is none).
    pub distance: Vec<f64>,
    /// The closest point on it, `2 n` interleaved x, y (NaN when there is none).
    pub closest: Vec<f64>,
}

/// For each point of `points` (`2 n` interleaved x, y) the nearest of the segments
/// `a[i]`–`b[i]` (each `2 m` interleaved), searched up to `max_distance` (inclusive).
/// Among equally near segments one is chosen, the same one on every run (the tree is
/// bulk-loaded deterministically). Degenerate segments (a = b) are points.
///
/// # Errors
/// When an array has an odd length, `a` and `b` differ in length, a coordinate is not
/// finite, or `max_distance` is negative or NaN.
pub fn nearest_segments(
    a: &[f64],
    b: &[f64],
    points: &[f64],
    max_distance: f64,
) -> Result<Nearest, String> {
    if !a.len().is_multiple_of(2) || !b.len().is_multiple_of(2) || !points.len().is_multiple_of(2) {
        return Err("coordinate arrays must hold x, y pairs".into());
    }
    if a.len() != b.len() {
        return Err(format!(
            "a has {} segment ends, b has {}",
            a.len() / 2,
            b.len() / 2
        ));
    }
    if max_distance.is_nan() || max_distance < 0.0 {
        return Err(format!("max_distance must be >= 0, got {max_distance}"));
    }
    if let Some(i) = a.iter().chain(b).position(|v| !v.is_finite()) {
        return Err(format!("segment coordinate {i} is not finite"));
    }
    let segs: Vec<Segment> = (0..a.len() / 2)
        .map(|i| {
            let (p, q) = ([a[2 * i], a[2 * i + 1]], [b[2 * i], b[2 * i + 1]]);
            GeomWithData::new(Line::new(p, q), i)
        })
        .collect();
    let tree = RTree::bulk_load(segs);
    let n = points.len() / 2;
    let mut out = Nearest {
        segment: vec![-1; n],
        distance: vec![f64::INFINITY; n],
        closest: vec![f64::NAN; 2 * n],
    };
    let max2 = max_distance * max_distance;
    for k in 0..n {
        let p = [points[2 * k], points[2 * k + 1]];
        if !(p[0].is_finite() && p[1].is_finite()) {
            continue;
        }
        let best = tree.nearest_neighbor(p).and_then(|s| {
            let d2 = s.distance_2(&p);
            (d2 <= max2).then_some((s, d2))
        });
        if let Some((s, d2)) = best {
            let c = s.geom().nearest_point(&p);
            out.segment[k] = s.data as i64;
            out.distance[k] = d2.sqrt();
            out.closest[2 * k] = c[0];
            out.closest[2 * k + 1] = c[1];
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(a: &[f64], b: &[f64], p: [f64; 2]) -> (usize, f64) {
        let mut best = (usize::MAX, f64::INFINITY);
        for i in 0..a.len() / 2 {
            let (ax, ay, bx, by) = (a[2 * i], a[2 * i + 1], b[2 * i], b[2 * i + 1]);
            let (dx, dy) = (bx - ax, by - ay);
            let l2 = dx * dx + dy * dy;
            let t = if l2 > 0.0 {
                (((p[0] - ax) * dx + (p[1] - ay) * dy) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d = (p[0] - ax - t * dx).hypot(p[1] - ay - t * dy);
            if d < best.1 {
                best = (i, d);
            }
        }
        best
    }

    #[test]
    fn square_and_far_points() {
        // the four sides of the unit square
        let a = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
        let b = [1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0];
        let pts = [0.5, -2.0, 3.0, 0.5, 0.5, 0.4, 50.0, 50.0];
        let r = nearest_segments(&a, &b, &pts, 10.0).unwrap();
        assert_eq!(r.segment, vec![0, 1, 0, -1]);
        assert_eq!(r.distance[..3], [2.0, 2.0, 0.4]);
        assert_eq!(r.closest[..6], [0.5, 0.0, 1.0, 0.5, 0.5, 0.0]);
        assert!(r.distance[3].is_infinite() && r.closest[6].is_nan());
    }

    #[test]
    fn ties_give_the_same_distance() {
        // the corner (1, 0) is shared by segments 0 and 1; a point beyond it is equally
        // near both
        let a = [0.0, 0.0, 1.0, 0.0];
        let b = [1.0, 0.0, 1.0, 1.0];
        let r = nearest_segments(&a, &b, &[2.0, -1.0], 5.0).unwrap();
        assert!(r.segment[0] == 0 || r.segment[0] == 1);
        assert!((r.distance[0] - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(r.closest, vec![1.0, 0.0]);
    }

    #[test]
    fn agrees_with_brute_force() {
        // a deterministic pseudo-random cloud (xorshift) of segments and points
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 100.0
        };
        let (mut a, mut b) = (vec![], vec![]);
        for _ in 0..300 {
            let (x, y) = (rnd(), rnd());
            a.extend([x, y]);
            b.extend([x + rnd() / 10.0 - 5.0, y + rnd() / 10.0 - 5.0]);
        }
        let pts: Vec<f64> = (0..2000).map(|_| rnd() * 1.2 - 10.0).collect();
        let r = nearest_segments(&a, &b, &pts, f64::INFINITY).unwrap();
        for k in 0..1000 {
            let (i, d) = brute(&a, &b, [pts[2 * k], pts[2 * k + 1]]);
            assert!((r.distance[k] - d).abs() < 1e-9, "point {k}");
            let j = r.segment[k] as usize;
            let dj = brute(
                &a[2 * j..2 * j + 2],
                &b[2 * j..2 * j + 2],
                [pts[2 * k], pts[2 * k + 1]],
            )
            .1;
            assert!(j == i || (dj - d).abs() < 1e-9, "point {k}");
        }
        let near = nearest_segments(&a, &b, &pts, 1.0).unwrap();
        for k in 0..1000 {
            assert_eq!(near.segment[k] >= 0, r.distance[k] <= 1.0, "point {k}");
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(nearest_segments(&[0.0], &[0.0], &[], 1.0).is_err());
        assert!(nearest_segments(&[0.0, 0.0], &[], &[], 1.0).is_err());
        assert!(nearest_segments(&[0.0, f64::NAN], &[0.0, 0.0], &[], 1.0).is_err());
        assert!(nearest_segments(&[], &[], &[], -1.0).is_err());
        let r = nearest_segments(&[], &[], &[1.0, 2.0], 1.0).unwrap();
        assert_eq!(r.segment, vec![-1]);
    }
}
