//! Input cleaning for the straight skeleton.
//!
//! Cleaning removes duplicate / near-duplicate points and zero-width spikes, drops
//! degenerate rings and fixes ring orientation (outer CCW, holes CW). Collinear
//! vertices are *kept*: the wavefront simulation moves a straight vertex between two
//! equal-weight edges perpendicular to them, so every original edge keeps its own face
//! (the merged face is split by the perpendicular at the collinear vertex).
//!
//! Every cleaned edge remembers the original input edge it comes from and the original
//! vertex ids at its two ends (in the cleaned, i.e. possibly reversed, direction).

use robust::{orient2d, Coord};

/// A cleaned polygon (local indices).
#[derive(Clone, Debug)]
pub(crate) struct Cleaned {
    /// Cleaned vertex coordinates, ring after ring.
    pub pts: Vec<[f64; 2]>,
    /// CSR offsets of the cleaned rings into `pts` (first ring is the outer ring).
    pub rings: Vec<usize>,
    /// Per cleaned edge (edge `i` goes from `pts[i]` to the next vertex of its ring): weight.
    pub w: Vec<f64>,
    /// Per cleaned edge: index of the original (polygon-local) input edge.
    pub orig_edge: Vec<usize>,
    /// Per cleaned edge: original vertex id at its start.
    pub orig_start: Vec<usize>,
    /// Per cleaned edge: original vertex id at its end.
    pub orig_end: Vec<usize>,
    /// Per cleaned vertex: a representative original vertex id.
    pub vert_orig: Vec<usize>,
    /// Size of the polygon (largest bounding-box extent).
    pub scale: f64,
    /// The cleaned coordinates are relative to this origin (bounding-box centre of the
    /// input), so that large absolute coordinates do not cost precision.
    pub origin: [f64; 2],
}

impl Cleaned {
    /// Index of the vertex following cleaned vertex `i` in its ring.
    pub fn next(&self, i: usize) -> usize {
        let r = self.ring_of(i);
        if i + 1 == self.rings[r + 1] {
            self.rings[r]
        } else {
            i + 1
        }
    }
    pub fn ring_of(&self, i: usize) -> usize {
        // rings are few: linear scan
        let mut r = 0;
        while self.rings[r + 1] <= i {
            r += 1;
        }
        r
    }
    /// Signed area of all cleaned rings (outer positive, holes negative).
    pub fn area(&self) -> f64 {
        let mut a = 0.0;
        for r in 0..self.rings.len() - 1 {
            a += ring_area(&self.pts[self.rings[r]..self.rings[r + 1]]);
        }
        a
    }
}

#[derive(Clone, Copy, Debug)]
struct Item {
    /// vertex position (start of the edge)
    p: [f64; 2],
    /// representative original vertex id of the vertex
    vid: usize,
    /// outgoing edge: original edge, weight, original start / end vertex ids
    oe: usize,
    w: f64,
    os: usize,
    oend: usize,
}

pub(crate) fn ring_area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    let mut a = 0.0;
    for i in 0..n {
        let (q, r) = (p[i], p[(i + 1) % n]);
        a += q[0] * r[1] - q[1] * r[0];
    }
    a * 0.5
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

fn c(p: [f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

/// Clean one polygon. `coords` are the polygon's interleaved coordinates, `rings` its
/// local ring CSR (starting at 0), `weights` one per ring vertex (= per edge).
///
/// Returns `None` when the polygon is degenerate (no usable outer ring) or has
/// non-finite input.
pub(crate) fn clean(
    coords: &[f64],
    rings: &[usize],
    weights: &[f64],
    rel_tol: f64,
) -> Option<Cleaned> {
    let n = rings.last().copied().unwrap_or(0);
    if n < 3 || coords.len() < 2 * n || weights.len() < n {
        return None;
    }
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for i in 0..n {
        let (x, y) = (coords[2 * i], coords[2 * i + 1]);
        if !x.is_finite() || !y.is_finite() || !weights[i].is_finite() || weights[i] < 0.0 {
            return None;
        }
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    let scale = (x1 - x0).max(y1 - y0);
    if !(scale > 0.0) {
        return None;
    }
    let tol = rel_tol * scale;
    let mut out = Cleaned {
        pts: vec![],
        rings: vec![0],
        w: vec![],
        orig_edge: vec![],
        orig_start: vec![],
        orig_end: vec![],
        vert_orig: vec![],
        scale,
        origin: [0.5 * (x0 + x1), 0.5 * (y0 + y1)],
    };
    let (ox, oy) = (out.origin[0], out.origin[1]);
    for r in 0..rings.len() - 1 {
        let (a, b) = (rings[r], rings[r + 1]);
        let mut items: Vec<Item> = (a..b)
            .map(|i| Item {
                p: [coords[2 * i] - ox, coords[2 * i + 1] - oy],
                vid: i,
                oe: i,
                w: weights[i],
                os: i,
                oend: if i + 1 == b { a } else { i + 1 },
            })
            .collect();
        // iterate until stable
        let mut changed = true;
        let mut guard = 0;
        while changed && items.len() >= 3 && guard < 4 * (b - a) + 8 {
            changed = false;
            guard += 1;
            // duplicates: remove edge k (zero length) and vertex k+1
            let mut k = 0;
            while k < items.len() && items.len() >= 3 {
                let m = items.len();
                let k1 = (k + 1) % m;
                if dist(items[k].p, items[k1].p) <= tol {
                    // item k keeps its vertex, takes the outgoing edge of k1
                    let nx = items[k1];
                    items[k].oe = nx.oe;
                    items[k].w = nx.w;
                    items[k].os = nx.os;
                    items[k].oend = nx.oend;
                    items.remove(k1);
                    changed = true;
                    if k1 < k {
                        k -= 1;
                    }
                } else {
                    k += 1;
                }
            }
            if items.len() < 3 {
                break;
            }
            // spikes: vertex k with antiparallel incoming/outgoing edges
            let mut k = 0;
            while k < items.len() && items.len() >= 3 {
                let m = items.len();
                let kp = (k + m - 1) % m;
                let kn = (k + 1) % m;
                let (p, q, s) = (items[kp].p, items[k].p, items[kn].p);
                let ua = [q[0] - p[0], q[1] - p[1]];
                let ub = [s[0] - q[0], s[1] - q[1]];
                let la = dist(p, q);
                let lb = dist(q, s);
                let cr = orient2d(c(p), c(q), c(s));
                let dot = ua[0] * ub[0] + ua[1] * ub[1];
                if dot < 0.0 && cr.abs() <= tol * la.max(lb) {
                    // remove vertex k; merged edge kp -> kn inherits the longer edge
                    let (ea, eb) = (items[kp], items[k]);
                    let inh = if la >= lb { ea } else { eb };
                    items[kp].oe = inh.oe;
                    items[kp].w = inh.w;
                    items[kp].os = ea.os;
                    items[kp].oend = eb.oend;
                    items.remove(k);
                    changed = true;
                } else {
                    k += 1;
                }
            }
        }
        if items.len() < 3 {
            if r == 0 {
                return None;
            }
            continue;
        }
        let pts: Vec<[f64; 2]> = items.iter().map(|it| it.p).collect();
        let area = ring_area(&pts);
        let perim: f64 = (0..pts.len())
            .map(|i| dist(pts[i], pts[(i + 1) % pts.len()]))
            .sum();
        if area.abs() <= tol * perim {
            if r == 0 {
                return None;
            }
            continue;
        }
        let want_ccw = r == 0;
        let m = items.len();
        if (area > 0.0) != want_ccw {
            // reverse: new vertex i = old vertex m-1-i, new edge i = old edge m-2-i reversed
            let old = items.clone();
            for i in 0..m {
                let ov = old[m - 1 - i];
                let oe = old[(2 * m - 2 - i) % m];
                items[i] = Item {
                    p: ov.p,
                    vid: ov.vid,
                    oe: oe.oe,
                    w: oe.w,
                    os: oe.oend,
                    oend: oe.os,
                };
            }
        }
        for it in &items {
            out.pts.push(it.p);
            out.vert_orig.push(it.vid);
            out.w.push(it.w);
            out.orig_edge.push(it.oe);
            out.orig_start.push(it.os);
            out.orig_end.push(it.oend);
        }
        out.rings.push(out.pts.len());
    }
    if out.rings.len() < 2 {
        return None;
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dedup_and_orientation() {
        // CW square with a duplicate point
        let c = [0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0];
        let cl = clean(&c, &[0, 5], &[1.0; 5], 1e-9).unwrap();
        assert_eq!(cl.pts.len(), 4);
        assert!(cl.area() > 0.0);
        // every cleaned edge maps to a distinct original edge with matching endpoints
        for e in 0..4 {
            let (s, t) = (cl.orig_start[e], cl.orig_end[e]);
            let o = cl.origin;
            let ps = [c[2 * s] - o[0], c[2 * s + 1] - o[1]];
            let pt = [c[2 * t] - o[0], c[2 * t + 1] - o[1]];
            assert!(dist(ps, cl.pts[e]) < 1e-12);
            assert!(dist(pt, cl.pts[cl.next(e)]) < 1e-12);
        }
    }

    #[test]
    fn spike_removed() {
        let c = [0.0, 0.0, 2.0, 0.0, 3.0, 0.0, 2.0, 0.0, 2.0, 2.0, 0.0, 2.0];
        let cl = clean(&c, &[0, 6], &[1.0; 6], 1e-9).unwrap();
        assert_eq!(cl.pts.len(), 4, "{:?}", cl.pts);
    }
}
