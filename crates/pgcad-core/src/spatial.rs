//! Nearest-segment queries for many points at once (a uniform grid of the segments).
//!
//! Street context asks, for every wall of a city, which road boundary segment is nearest
//! and where on it. GEOS answers one point at a time through a priority queue over
//! polygon envelopes (about 20 us a point on a city's road network). Road boundaries are
//! many short segments spread over a plane, the case a uniform grid suits best: built in
//! one counting pass, it answers a query from the few cells around the point (rstar's
//! R-tree took ten times as long to build for the same answers on a city's roads). Each
//! cell keeps its segments' end points beside their indices and the search skips the
//! cells that cannot hold a better answer: fewer and contiguous segment tests, the same
//! answers as trying every segment, bitwise (tested).

use crate::boxes::BoxGrid;
use crate::error::{CoreError, Result};
use crate::validate;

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
/// Ties go to the lowest segment index. Degenerate segments (a = b) are points.
///
/// A point with a non-finite coordinate has no nearest segment.
///
/// # Errors
/// [`CoreError`] naming the argument when an array has an odd length, `a` and `b`
/// differ in length, a segment coordinate is not finite, or `max_distance` is negative
/// or NaN.
pub fn nearest_segments(
    a: &[f64],
    b: &[f64],
    points: &[f64],
    max_distance: f64,
) -> Result<Nearest> {
    let m = validate::tuples("a", a.len(), 2)?;
    validate::length("b", b.len(), 2 * m, "as many segment ends as a")?;
    validate::tuples("points", points.len(), 2)?;
    if max_distance.is_nan() || max_distance < 0.0 {
        return Err(CoreError::invalid(
            "max_distance",
            format!("must be >= 0, got {max_distance}"),
        ));
    }
    validate::finite("a", a)?;
    validate::finite("b", b)?;
    let n = points.len() / 2;
    let mut out = Nearest {
        segment: vec![-1; n],
        distance: vec![f64::INFINITY; n],
        closest: vec![f64::NAN; 2 * n],
    };
    if m == 0 {
        return Ok(out);
    }
    let grid = Grid::new(a, b);
    for k in 0..n {
        let p = [points[2 * k], points[2 * k + 1]];
        if !(p[0].is_finite() && p[1].is_finite()) {
            continue;
        }
        if let Some((s, d, c)) = grid.nearest(p, max_distance) {
            out.segment[k] = s as i64;
            out.distance[k] = d;
            out.closest[2 * k] = c[0];
            out.closest[2 * k + 1] = c[1];
        }
    }
    Ok(out)
}

/// Squared distance from `p` to the segment `a`–`b`, and the closest point.
#[inline]
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, [f64; 2]) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let c = [a[0] + t * dx, a[1] + t * dy];
    let (ex, ey) = (p[0] - c[0], p[1] - c[1]);
    (ex * ex + ey * ey, c)
}

/// Segments bucketed by the square cells their bounding boxes overlap (the box grid of
/// [`crate::boxes`], cells about the size of a segment), each cell's segments stored
/// with their end points in the cell's order, so that a test reads one contiguous run.
struct Grid {
    grid: BoxGrid,
    /// `[ax, ay, bx, by]` of `grid.items`, item by item.
    ends: Vec<[f64; 4]>,
    /// Rounding slack of a cell's box against its segments' distances.
    slack: f64,
}

impl Grid {
    fn new(a: &[f64], b: &[f64]) -> Grid {
        let m = a.len() / 2;
        let mut boxes = Vec::with_capacity(4 * m);
        let mut total_len = 0.0;
        for i in 0..m {
            let (p, q) = ([a[2 * i], a[2 * i + 1]], [b[2 * i], b[2 * i + 1]]);
            boxes.extend([
                p[0].min(q[0]),
                p[1].min(q[1]),
                p[0].max(q[0]),
                p[1].max(q[1]),
            ]);
            total_len += (q[0] - p[0]).abs() + (q[1] - p[1]).abs();
        }
        let grid = BoxGrid::with_size(&boxes, total_len / m as f64);
        let ends = grid
            .items
            .iter()
            .map(|&i| {
                let i = i as usize;
                [a[2 * i], a[2 * i + 1], b[2 * i], b[2 * i + 1]]
            })
            .collect();
        let span = grid.x0.abs() + grid.y0.abs() + (grid.nx + grid.ny + 2) as f64 * grid.h;
        let slack = 1e-9 * span + 1e-9;
        Grid { grid, ends, slack }
    }

    /// The squared distance from `p` to the box of cell `(x, y)`.
    #[inline]
    fn cell_d2(&self, p: [f64; 2], x: i64, y: i64) -> f64 {
        let g = &self.grid;
        let (lx, ly) = (g.x0 + x as f64 * g.h, g.y0 + y as f64 * g.h);
        let dx = (lx - p[0]).max(p[0] - (lx + g.h)).max(0.0);
        let dy = (ly - p[1]).max(p[1] - (ly + g.h)).max(0.0);
        dx * dx + dy * dy
    }

    /// The nearest segment to `p` within `max_d`: rings of cells around the point's cell,
    /// until no unvisited cell can hold anything nearer; a cell of a ring whose box lies
    /// farther from the point than the best distance so far (plus a margin far above
    /// rounding) is skipped, since nothing in it can be nearer or as near.
    fn nearest(&self, p: [f64; 2], max_d: f64) -> Option<(usize, f64, [f64; 2])> {
        let g = &self.grid;
        let fx = (p[0] - g.x0) / g.h;
        let fy = (p[1] - g.y0) / g.h;
        let cx = fx.floor().clamp(0.0, (g.nx - 1) as f64) as i64;
        let cy = fy.floor().clamp(0.0, (g.ny - 1) as f64) as i64;
        let (nx, ny) = (g.nx as i64, g.ny as i64);
        let mut best: Option<(usize, f64, [f64; 2])> = None;
        let max2 = max_d * max_d;
        // a cell farther than this (squared) holds nothing nearer than the best
        let mut reach2 = f64::INFINITY;
        for r in 0i64.. {
            let (lx, hx, ly, hy) = (cx - r, cx + r, cy - r, cy + r);
            if lx < 0 && ly < 0 && hx >= nx && hy >= ny && r > 0 {
                break; // the whole grid is visited
            }
            for y in ly.max(0)..=hy.min(ny - 1) {
                let on_edge_row = y == ly || y == hy;
                let mut x = lx.max(0);
                while x <= hx.min(nx - 1) {
                    if on_edge_row || x == lx || x == hx {
                        if self.cell_d2(p, x, y) <= reach2 {
                            let c = (y * nx + x) as usize;
                            let (s, e) = (g.start[c], g.start[c + 1]);
                            for (&i, w) in g.items[s..e].iter().zip(&self.ends[s..e]) {
                                let i = i as usize;
                                let (d2, q) = to_segment(p, [w[0], w[1]], [w[2], w[3]]);
                                let better = match best {
                                    None => true,
                                    Some((j, bd2, _)) => d2 < bd2 || (d2 == bd2 && i < j),
                                };
                                if better && d2 <= max2 {
                                    best = Some((i, d2, q));
                                    let reach = d2.sqrt() + self.slack;
                                    reach2 = reach * reach;
                                }
                            }
                        }
                        x += 1;
                    } else {
                        x = hx; // the inside of the ring was visited before
                    }
                }
            }
            // every unvisited cell lies outside the square of rings 0..=r
            let gap = (fx - lx as f64)
                .min(hx as f64 + 1.0 - fx)
                .min(fy - ly as f64)
                .min(hy as f64 + 1.0 - fy)
                * g.h;
            if gap > max_d || best.is_some_and(|(_, d2, _)| d2.sqrt() <= gap) {
                break;
            }
        }
        best.map(|(i, d2, q)| (i, d2.sqrt(), q))
    }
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
    fn ties_go_to_the_lowest_index() {
        // the corner (1, 0) is shared by segments 0 and 1; a point beyond it is equally
        // near both
        let a = [0.0, 0.0, 1.0, 0.0];
        let b = [1.0, 0.0, 1.0, 1.0];
        let r = nearest_segments(&a, &b, &[2.0, -1.0], 5.0).unwrap();
        assert_eq!(r.segment, vec![0]);
        assert!((r.distance[0] - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(r.closest, vec![1.0, 0.0]);
    }

    #[test]
    fn far_points_and_long_segments() {
        // one long segment across many cells and many short ones; points far outside
        let mut a = vec![-1000.0, 0.0];
        let mut b = vec![1000.0, 0.0];
        for i in 0..100 {
            a.extend([i as f64, 50.0]);
            b.extend([i as f64 + 0.5, 50.0]);
        }
        let pts = [0.0, 5.0, 5000.0, 5000.0, 10.2, 49.0, -3000.0, 0.0];
        let r = nearest_segments(&a, &b, &pts, f64::INFINITY).unwrap();
        assert_eq!(r.segment[0], 0);
        assert_eq!(r.distance[0], 5.0);
        assert_eq!(r.segment[2], 11); // the short segment from (10, 50)
        assert_eq!(r.segment[3], 0);
        assert_eq!(r.distance[3], 2000.0);
        let bounded = nearest_segments(&a, &b, &pts, 100.0).unwrap();
        assert_eq!(bounded.segment[1], -1);
        assert_eq!(bounded.segment[0], 0);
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
            assert_eq!(r.segment[k] as usize, i, "point {k}");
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

    /// The answer of every segment tried, through the kernel's own distance and ties.
    fn every_segment(a: &[f64], b: &[f64], pts: &[f64], max_d: f64) -> Nearest {
        let n = pts.len() / 2;
        let mut out = Nearest {
            segment: vec![-1; n],
            distance: vec![f64::INFINITY; n],
            closest: vec![f64::NAN; 2 * n],
        };
        for k in 0..n {
            let p = [pts[2 * k], pts[2 * k + 1]];
            if !(p[0].is_finite() && p[1].is_finite()) {
                continue;
            }
            let mut best: Option<(usize, f64, [f64; 2])> = None;
            for i in 0..a.len() / 2 {
                let (d2, q) = to_segment(p, [a[2 * i], a[2 * i + 1]], [b[2 * i], b[2 * i + 1]]);
                if d2 <= max_d * max_d && best.is_none_or(|(_, bd2, _)| d2 < bd2) {
                    best = Some((i, d2, q));
                }
            }
            if let Some((i, d2, q)) = best {
                (out.segment[k], out.distance[k]) = (i as i64, d2.sqrt());
                (out.closest[2 * k], out.closest[2 * k + 1]) = (q[0], q[1]);
            }
        }
        out
    }

    /// A deterministic pseudo-random stream (an LCG) in [0, 1).
    fn stream(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn answers_bitwise_as_every_segment_tried() {
        for seed in 1..8 {
            let mut next = stream(seed);
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for k in 0..400 {
                let (x, y) = (next() * 500.0 - 250.0, next() * 500.0);
                let (w, h) = match k % 4 {
                    0 => (0.0, 0.0),
                    1 => (next() * 80.0, 0.0),
                    _ => (next() * 10.0 - 5.0, next() * 10.0 - 5.0),
                };
                a.extend([x, y]);
                b.extend([x + w, y + h]);
            }
            // points anywhere, on segment ends, on grid-aligned spots, far away
            let mut pts: Vec<f64> = (0..600).map(|_| next() * 700.0 - 300.0).collect();
            pts.extend_from_slice(&a[..200]);
            pts.extend([0.0, 0.0, 1e4, 1e4, -250.0, 0.0, f64::NAN, 1.0]);
            for &md in &[f64::INFINITY, 30.0, 0.0, 3.5] {
                let want = every_segment(&a, &b, &pts, md);
                let got = nearest_segments(&a, &b, &pts, md).unwrap();
                assert_eq!(got.segment, want.segment, "seed {seed} max {md}");
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&got.distance), bits(&want.distance));
                assert_eq!(bits(&got.closest), bits(&want.closest));
            }
        }
    }

    #[test]
    fn equal_segments_tie_to_the_lowest() {
        let a = [0.0, 0.0, 0.0, 0.0, 5.0, 5.0];
        let b = [1.0, 0.0, 1.0, 0.0, 6.0, 5.0];
        let got = nearest_segments(&a, &b, &[0.5, 1.0], f64::INFINITY).unwrap();
        assert_eq!(got.segment, vec![0]);
        assert!(nearest_segments(&a, &b[..4], &[0.0, 0.0], 1.0).is_err());
    }
}
