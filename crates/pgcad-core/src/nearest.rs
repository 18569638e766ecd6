//! The nearest segment of many points: [`crate::spatial::nearest_segments`]'s answers,
//! found with fewer and cheaper segment tests.
//!
//! The same uniform grid over the segments' boxes and the same search (rings of cells
//! around the point's cell until no unvisited cell can hold anything nearer), with two
//! changes that leave every answer as it was:
//!
//! * each cell's segments are stored with their end points, in the cell's order, so a
//!   test reads one contiguous run instead of two scattered arrays;
//! * a cell of a ring whose box lies farther from the point than the best distance so
//!   far (plus a margin far above rounding) is skipped: nothing in it can be nearer or
//!   as near, so the best after every ring, and with it the end of the search, is the
//!   one of the full search.

use crate::boxes::BoxGrid;
use crate::error::Result;
use crate::spatial::{nearest_each, to_segment, Nearest};

/// For each point of `points` (`2 n` interleaved x, y) the nearest of the segments
/// `a[i]`–`b[i]` (each `2 m` interleaved) within `max_distance`: bitwise the answers of
/// [`crate::spatial::nearest_segments`] (ties to the lowest segment index).
///
/// # Errors
/// As [`crate::spatial::nearest_segments`].
pub fn nearest_segments_packed(
    a: &[f64],
    b: &[f64],
    points: &[f64],
    max_distance: f64,
) -> Result<Nearest> {
    nearest_each(a, b, points, max_distance, Packed::new, |grid, p| {
        grid.nearest(p, max_distance)
    })
}

/// The grid of [`crate::spatial`] (cells from the same boxes and size), each cell's
/// segments with their ends.
struct Packed {
    grid: BoxGrid,
    /// `[ax, ay, bx, by]` of `grid.items`, item by item.
    ends: Vec<[f64; 4]>,
    /// Rounding slack of a cell's box against its segments' distances.
    slack: f64,
}

impl Packed {
    fn new(a: &[f64], b: &[f64]) -> Packed {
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
        Packed { grid, ends, slack }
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

    /// [`crate::spatial`]'s search, skipping the cells that cannot hold a better answer.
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
    use crate::spatial::nearest_segments;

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
    fn answers_bitwise_as_the_full_search() {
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
                let want = nearest_segments(&a, &b, &pts, md).unwrap();
                let got = nearest_segments_packed(&a, &b, &pts, md).unwrap();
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
        let got = nearest_segments_packed(&a, &b, &[0.5, 1.0], f64::INFINITY).unwrap();
        assert_eq!(got.segment, vec![0]);
        assert!(nearest_segments_packed(&a, &b[..4], &[0.0, 0.0], 1.0).is_err());
    }
}
