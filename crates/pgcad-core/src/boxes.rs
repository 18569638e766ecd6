//! All pairs of intersecting axis-aligned boxes between two sets (a uniform grid).
//!
//! Shared walls ask, for every footprint edge of a city, which other footprint edges lie
//! within half a metre of it: a box query of every edge's box against every edge's box.
//! Through shapely that meant one GEOS line string per edge for the tree, one box polygon
//! per query and the tree's build: most of the time went into making geometries whose
//! only use was their envelope. Here the boxes are plain numbers, bucketed by a uniform
//! grid (many small boxes spread over a plane, the case a grid suits best) and each pair
//! is reported once, from the cell holding the lower-left corner of the two boxes'
//! intersection.

use crate::error::{CoreError, Result};
use crate::validate;

/// For `query` and `tree` (`4 m` and `4 n` values: `xmin, ymin, xmax, ymax` per box),
/// every pair `(i, j)` whose boxes intersect, boundaries included (touching boxes and
/// zero-width boxes count, as GEOS envelopes do). Pairs come sorted by `i`, then `j`.
///
/// # Errors
/// [`CoreError`] naming the argument when its length is not a multiple of 4, a value is
/// not finite, or a box has `xmin > xmax` or `ymin > ymax`.
pub fn box_pairs(query: &[f64], tree: &[f64]) -> Result<(Vec<i64>, Vec<i64>)> {
    let m = validate::tuples("query", query.len(), 4)?;
    let n = validate::tuples("tree", tree.len(), 4)?;
    check_boxes("query", query)?;
    check_boxes("tree", tree)?;
    let (mut pi, mut pj) = (Vec::new(), Vec::new());
    if m == 0 || n == 0 {
        return Ok((pi, pj));
    }
    let grid = BoxGrid::new(tree);
    let mut hits: Vec<i64> = Vec::new();
    for i in 0..m {
        let q = [
            query[4 * i],
            query[4 * i + 1],
            query[4 * i + 2],
            query[4 * i + 3],
        ];
        hits.clear();
        let (cx0, cx1, cy0, cy1) = grid.span(&q);
        for cy in cy0..=cy1 {
            for cx in cx0..=cx1 {
                let c = cy * grid.nx + cx;
                for &j in &grid.items[grid.start[c]..grid.start[c + 1]] {
                    let j = j as usize;
                    let t = &tree[4 * j..4 * j + 4];
                    if q[0] > t[2] || t[0] > q[2] || q[1] > t[3] || t[1] > q[3] {
                        continue;
                    }
                    // once: in the cell of the intersection's lower-left corner
                    let (x, y) = (q[0].max(t[0]), q[1].max(t[1]));
                    if grid.cell_x(x) == cx && grid.cell_y(y) == cy {
                        hits.push(j as i64);
                    }
                }
            }
        }
        hits.sort_unstable();
        pi.extend(std::iter::repeat_n(i as i64, hits.len()));
        pj.extend_from_slice(&hits);
    }
    Ok((pi, pj))
}

/// Finite values and `min <= max` on both axes of every box.
fn check_boxes(arg: &'static str, b: &[f64]) -> Result<()> {
    validate::finite(arg, b)?;
    for (k, w) in b.chunks_exact(4).enumerate() {
        if w[0] > w[2] || w[1] > w[3] {
            return Err(CoreError::invalid(
                arg,
                format!(
                    "box {k} has its minimum above its maximum: ({}, {}, {}, {})",
                    w[0], w[1], w[2], w[3]
                ),
            ));
        }
    }
    Ok(())
}

/// Boxes bucketed by the square cells they overlap (CSR). Also the grid of
/// [`crate::spatial`]'s nearest-segment search (over the segments' boxes).
pub(crate) struct BoxGrid {
    pub(crate) x0: f64,
    pub(crate) y0: f64,
    pub(crate) h: f64,
    pub(crate) nx: usize,
    pub(crate) ny: usize,
    /// The boxes of cell `c` are `items[start[c]..start[c + 1]]`.
    pub(crate) start: Vec<usize>,
    pub(crate) items: Vec<u32>,
}

impl BoxGrid {
    /// The grid of the boxes `tree` (`4 n` values, `n > 0`), cells about the size of a box.
    fn new(tree: &[f64]) -> BoxGrid {
        let size: f64 = tree
            .chunks_exact(4)
            .map(|t| (t[2] - t[0]).max(t[3] - t[1]))
            .sum();
        BoxGrid::with_size(tree, size / (tree.len() / 4) as f64)
    }

    /// The grid of the boxes `tree` (`4 n` values, `n > 0`) with cells about `size` wide,
    /// and not many more cells than boxes, at most 2048 a side.
    pub(crate) fn with_size(tree: &[f64], size: f64) -> BoxGrid {
        let n = tree.len() / 4;
        let (mut x0, mut y0, mut x1, mut y1) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for t in tree.chunks_exact(4) {
            x0 = x0.min(t[0]);
            y0 = y0.min(t[1]);
            x1 = x1.max(t[2]);
            y1 = y1.max(t[3]);
        }
        let extent = (x1 - x0).max(y1 - y0).max(1e-9);
        let by_count = ((x1 - x0).max(1e-9) * (y1 - y0).max(1e-9) / n as f64).sqrt();
        let h = size.max(by_count).max(extent / 2048.0).max(1e-9);
        let nx = ((x1 - x0) / h) as usize + 1;
        let ny = ((y1 - y0) / h) as usize + 1;
        let mut grid = BoxGrid {
            x0,
            y0,
            h,
            nx,
            ny,
            start: Vec::new(),
            items: Vec::new(),
        };
        let mut count = vec![0usize; nx * ny + 1];
        for t in tree.chunks_exact(4) {
            let (cx0, cx1, cy0, cy1) = grid.span(t);
            for cy in cy0..=cy1 {
                for cx in cx0..=cx1 {
                    count[cy * nx + cx + 1] += 1;
                }
            }
        }
        for c in 1..count.len() {
            count[c] += count[c - 1];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; count[nx * ny]];
        for (j, t) in tree.chunks_exact(4).enumerate() {
            let (cx0, cx1, cy0, cy1) = grid.span(t);
            for cy in cy0..=cy1 {
                for cx in cx0..=cx1 {
                    let c = cy * nx + cx;
                    items[fill[c]] = j as u32;
                    fill[c] += 1;
                }
            }
        }
        grid.start = count;
        grid.items = items;
        grid
    }

    /// The column of `x`, clamped to the grid (monotone in `x`).
    pub(crate) fn cell_x(&self, x: f64) -> usize {
        // the floor of a non-negative value is its truncation (`as`, no libm call: a
        // quarter of a grid's build); below 0 and NaN give 0, beyond the grid its last cell
        (((x - self.x0) / self.h).max(0.0) as usize).min(self.nx - 1)
    }

    /// The row of `y`, clamped to the grid (monotone in `y`).
    pub(crate) fn cell_y(&self, y: f64) -> usize {
        (((y - self.y0) / self.h).max(0.0) as usize).min(self.ny - 1)
    }

    /// The cells a box overlaps: `(first column, last column, first row, last row)`.
    fn span(&self, b: &[f64]) -> (usize, usize, usize, usize) {
        (
            self.cell_x(b[0]),
            self.cell_x(b[2]),
            self.cell_y(b[1]),
            self.cell_y(b[3]),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_the_clamped_floor() {
        let grid = BoxGrid::with_size(&[0.0, -3.0, 10.0, 7.0], 1.0);
        let floor = |v: f64, n: usize| v.floor().clamp(0.0, (n - 1) as f64) as usize;
        let mut v = -5.0;
        while v < 15.0 {
            assert_eq!(
                grid.cell_x(v),
                floor((v - grid.x0) / grid.h, grid.nx),
                "{v}"
            );
            assert_eq!(
                grid.cell_y(v),
                floor((v - grid.y0) / grid.h, grid.ny),
                "{v}"
            );
            v += 0.37;
        }
        for v in [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e300,
            -0.0,
            10.0,
            9.999_999,
        ] {
            assert_eq!(
                grid.cell_x(v),
                floor((v - grid.x0) / grid.h, grid.nx),
                "{v}"
            );
        }
    }

    fn brute(query: &[f64], tree: &[f64]) -> (Vec<i64>, Vec<i64>) {
        let (mut pi, mut pj) = (Vec::new(), Vec::new());
        for (i, q) in query.chunks_exact(4).enumerate() {
            for (j, t) in tree.chunks_exact(4).enumerate() {
                if !(q[0] > t[2] || t[0] > q[2] || q[1] > t[3] || t[1] > q[3]) {
                    pi.push(i as i64);
                    pj.push(j as i64);
                }
            }
        }
        (pi, pj)
    }

    /// A deterministic pseudo-random box set (an LCG), some boxes long, some points.
    fn boxes(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut out = Vec::with_capacity(4 * n);
        for k in 0..n {
            let (x, y) = (next() * 100.0, next() * 100.0);
            let (w, h) = match k % 5 {
                0 => (0.0, 0.0),
                1 => (next() * 40.0, 0.0),
                _ => (next() * 3.0, next() * 3.0),
            };
            out.extend_from_slice(&[x, y, x + w, y + h]);
        }
        out
    }

    #[test]
    fn equals_brute_force() {
        for seed in 1..6 {
            let (q, t) = (boxes(300, seed), boxes(500, seed + 100));
            assert_eq!(box_pairs(&q, &t).unwrap(), brute(&q, &t));
        }
    }

    #[test]
    fn touching_boxes_and_points_count() {
        let t = [0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0];
        let q = [1.0, 1.0, 2.0, 2.0, 5.0, 5.0, 6.0, 6.0];
        assert_eq!(box_pairs(&q, &t).unwrap(), (vec![0, 0], vec![0, 1]));
    }

    #[test]
    fn every_tree_box_alike() {
        // one cell: all boxes identical, each pair once
        let t = [3.0, 3.0, 3.0, 3.0].repeat(4);
        let q = [2.0, 2.0, 4.0, 4.0];
        assert_eq!(box_pairs(&q, &t).unwrap(), (vec![0; 4], vec![0, 1, 2, 3]));
    }

    #[test]
    fn empty_sets_give_no_pairs() {
        assert_eq!(box_pairs(&[], &[0.0, 0.0, 1.0, 1.0]).unwrap().0.len(), 0);
        assert_eq!(box_pairs(&[0.0, 0.0, 1.0, 1.0], &[]).unwrap().1.len(), 0);
    }

    #[test]
    fn bad_boxes_are_refused_by_name() {
        let ok = [0.0, 0.0, 1.0, 1.0];
        let e = box_pairs(&[0.0, 0.0, 1.0], &ok).unwrap_err();
        assert!(e.to_string().contains("query"), "{e}");
        let e = box_pairs(&ok, &[0.0, f64::NAN, 1.0, 1.0]).unwrap_err();
        assert!(e.to_string().contains("tree"), "{e}");
        let e = box_pairs(&ok, &[2.0, 0.0, 1.0, 1.0]).unwrap_err();
        assert!(e.to_string().contains("minimum above"), "{e}");
    }
}
