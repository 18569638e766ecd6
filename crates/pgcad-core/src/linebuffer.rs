//! Flat-ended, mitre-joined buffers of many line strings at once: GEOS's own polygons,
//! coordinate for coordinate, for the lines whose buffer is one simple ring.
//!
//! `shapely.buffer(line, d, cap_style="flat", join_style="mitre", mitre_limit=...)`
//! (GEOS 3.14 `BufferBuilder`) first draws the line's raw offset curve
//! (`OffsetCurveBuilder::computeLineBufferCurve`: the left offsets forward with a join at
//! each corner, the flat end cap, the left offsets of the reversed line, the start cap),
//! then nodes it, builds a planar graph and extracts the polygon. When the raw curve is
//! already a simple ring, the noding adds nothing and the polygon is that ring, as drawn.
//! Here the raw curve is drawn with GEOS's arithmetic (its offset segments, its
//! double-double line intersection, its near-point rule), and kept only when every
//! step took a branch reproduced here and the ring is certainly simple (orientation
//! signs outside their rounding error); every other line is left to GEOS.
//!
//! The same certain simplicity test tells, for many closed rings, those that are
//! certainly simple ([`certainly_simple_rings`]): a polygon of one such ring is valid
//! for GEOS, whose exact predicates cannot find the crossings it has not.

use crate::error::{CoreError, Result};
use crate::validate;

/// `OffsetSegmentGenerator::CURVE_VERTEX_SNAP_DISTANCE_FACTOR`: a point closer than this
/// times the distance to the last point drawn is not drawn.
const SNAP_FACTOR: f64 = 1.0e-4;
/// `OFFSET_SEGMENT_SEPARATION_FACTOR`: an outside turn whose offsets end closer than
/// this times the distance is drawn as the first offset's end.
const SEPARATION_FACTOR: f64 = 1.0e-3;
/// `OffsetCurveBuilder::SIMPLIFY_FACTOR`: the input simplification tolerance is the
/// distance over this.
const SIMPLIFY_FACTOR: f64 = 100.0;
/// Orientation determinants within this factor of their magnitude sum are not trusted.
const ORIENT_EPS: f64 = 1.0e-12;
/// A corner nearer than this factor above the simplification tolerance to the chord of
/// its neighbours is left to GEOS (its simplifier might drop it).
const SHALLOW_MARGIN: f64 = 1.0 + 1.0e-6;

type P = (f64, f64);

/// The buffers drawn: which lines, and their rings.
#[derive(Debug, Default, PartialEq)]
pub struct LineBuffers {
    /// Index of each line buffered here (ascending).
    pub done: Vec<i64>,
    /// Points of each of their rings (closed: the last repeats the first).
    pub lengths: Vec<i64>,
    /// The rings' points, x and y interleaved, ring after ring.
    pub xy: Vec<f64>,
}

/// Buffers of the lines `xy[2 offsets[i] .. 2 offsets[i + 1]]` (x, y interleaved) by
/// `half[i]` with flat caps and mitre joins (`mitre_limit`), as GEOS draws them, for
/// every line it can draw exactly (see the module docs); the others are not in `done`.
///
/// A line is left to GEOS when it has fewer than 2 points, a point that is not finite,
/// two equal consecutive points, its ends equal (a ring), a distance that is not
/// positive and finite, a corner its simplifier may drop, a straight or uncertain turn,
/// a mitre beyond the limit, an inside turn whose offsets do not cross, or a drawn ring
/// that is not certainly simple.
///
/// # Errors
/// [`CoreError`] naming the argument when `xy` has an odd length, `offsets` are not CSR
/// offsets of the points of `xy` (from 0, non-decreasing, ending at their count), or `half` has not one value per line.
pub fn flat_mitre_buffers(
    xy: &[f64],
    offsets: &[usize],
    half: &[f64],
    mitre_limit: f64,
) -> Result<LineBuffers> {
    validate::csr("offsets", offsets, validate::tuples("xy", xy.len(), 2)?)?;
    if half.len() + 1 != offsets.len() {
        return Err(CoreError::invalid(
            "half",
            format!("{} distances for {} lines", half.len(), offsets.len() - 1),
        ));
    }
    let mut out = LineBuffers::default();
    let mut line: Vec<P> = Vec::new();
    let mut ring: Vec<P> = Vec::new();
    for (i, w) in offsets.windows(2).enumerate() {
        line.clear();
        line.extend((w[0]..w[1]).map(|k| (xy[2 * k], xy[2 * k + 1])));
        if buffer_line(&line, half[i], mitre_limit, &mut ring).is_some() {
            out.done.push(i as i64);
            out.lengths.push(ring.len() as i64);
            out.xy.extend(ring.iter().flat_map(|&(x, y)| [x, y]));
        }
    }
    Ok(out)
}

/// Per closed ring `xy[2 offsets[r] .. 2 offsets[r + 1]]` (x, y interleaved, the last
/// point repeating the first): whether it is certainly simple: at least 4 points, all
/// finite, no two consecutive ones equal, every turn certainly not straight and no two
/// non-adjacent edges meeting, each sign beyond its rounding error. Rings of more than
/// `max_points` points are not tested (false).
///
/// # Errors
/// [`CoreError`] naming the argument when `xy` has an odd length or `offsets` are not CSR
/// offsets of the points of `xy` (from 0, non-decreasing, ending at their count).
pub fn certainly_simple_rings(
    xy: &[f64],
    offsets: &[usize],
    max_points: usize,
) -> Result<Vec<bool>> {
    validate::csr("offsets", offsets, validate::tuples("xy", xy.len(), 2)?)?;
    let mut ring: Vec<P> = Vec::new();
    let out = offsets
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            if b - a < 4 || b - a > max_points {
                return false;
            }
            ring.clear();
            ring.extend((a..b).map(|k| (xy[2 * k], xy[2 * k + 1])));
            ring.iter().all(|p| p.0.is_finite() && p.1.is_finite())
                && ring[0] == ring[ring.len() - 1]
                && certainly_simple(&ring)
        })
        .collect();
    Ok(out)
}

/// The ring of one line's buffer into `ring`, or `None` for a line left to GEOS.
fn buffer_line(line: &[P], d: f64, mitre_limit: f64, ring: &mut Vec<P>) -> Option<()> {
    let n = line.len();
    if n < 2 || !(d.is_finite() && d > 0.0) || !(mitre_limit.is_finite()) {
        return None;
    }
    if line.iter().any(|p| !(p.0.is_finite() && p.1.is_finite())) {
        return None;
    }
    if line.windows(2).any(|w| w[0] == w[1]) || line[0] == line[n - 1] {
        return None;
    }
    // BufferInputLineSimplifier (both sides) deletes only shallow corners 2 .. n - 2, and
    // of those only one nearer than the tolerance to the corner kept before it
    // (`isShallowSampled` starts at that corner, a segment of length 0): while no corner
    // is deleted that is the corner before it, so with no corner both shallow and that
    // near its predecessor nothing is deleted
    let tol = d / SIMPLIFY_FACTOR;
    for k in 2..n.saturating_sub(1) {
        if point_segment_distance(line[k], line[k - 1], line[k + 1]) < tol * SHALLOW_MARGIN
            && dist(line[k], line[k - 1]) < tol * SHALLOW_MARGIN
        {
            return None;
        }
    }
    ring.clear();
    let min_dist = d * SNAP_FACTOR;
    let mut rev: Vec<P> = line.to_vec();
    rev.reverse();
    side(line, d, mitre_limit, min_dist, ring)?;
    end_cap(line[n - 2], line[n - 1], d, min_dist, ring);
    side(&rev, d, mitre_limit, min_dist, ring)?;
    end_cap(rev[n - 2], rev[n - 1], d, min_dist, ring);
    let first = ring[0];
    if ring[ring.len() - 1] != first {
        ring.push(first);
    }
    if ring.len() < 4 || !certainly_simple(ring) {
        return None;
    }
    Some(())
}

/// `OffsetSegmentString::addPt`: `p` unless within `min_dist` of the last point.
fn add(ring: &mut Vec<P>, p: P, min_dist: f64) {
    if let Some(&last) = ring.last() {
        if dist(p, last) < min_dist {
            return;
        }
    }
    ring.push(p);
}

/// `Coordinate::distance`.
fn dist(a: P, b: P) -> f64 {
    let dx = a.0 - b.0;
    let dy = a.1 - b.1;
    (dx * dx + dy * dy).sqrt()
}

/// `OffsetSegmentGenerator::computeOffsetSegment` (`sign` +1 left, -1 right).
fn offset(p0: P, p1: P, sign: f64, d: f64) -> (P, P) {
    let dx = p1.0 - p0.0;
    let dy = p1.1 - p0.1;
    let len = (dx * dx + dy * dy).sqrt();
    let ux = sign * d * dx / len;
    let uy = sign * d * dy / len;
    ((p0.0 - uy, p0.1 + ux), (p1.0 - uy, p1.1 + ux))
}

/// The left side of `seq` (`initSideSegments`, `addNextSegment` per later point,
/// `addLastSegment`), or `None` for a branch not reproduced.
fn side(seq: &[P], d: f64, mitre_limit: f64, min_dist: f64, ring: &mut Vec<P>) -> Option<()> {
    let (mut s1, mut s2) = (seq[0], seq[1]);
    let mut off1 = offset(s1, s2, 1.0, d);
    for &p in &seq[2..] {
        let s0 = s1;
        s1 = s2;
        s2 = p;
        let off0 = offset(s0, s1, 1.0, d);
        off1 = offset(s1, s2, 1.0, d);
        if orientation(s0, s1, s2)? < 0 {
            // outside turn (clockwise on the left side)
            if dist(off0.1, off1.0) < d * SEPARATION_FACTOR {
                add(ring, off0.1, min_dist);
                continue;
            }
            let ip = intersection_dd(off0.0, off0.1, off1.0, off1.1)?;
            if dist(ip, s1) > mitre_limit * d {
                return None; // bevelled: left to GEOS
            }
            add(ring, ip, min_dist);
        } else {
            // inside turn: the offsets' proper crossing (RobustLineIntersector)
            let ip = proper_crossing(off0.0, off0.1, off1.0, off1.1)?;
            add(ring, ip, min_dist);
        }
    }
    add(ring, off1.1, min_dist);
    Some(())
}

/// `addLineEndCap` with flat caps: the left then the right offset of `p1`.
fn end_cap(p0: P, p1: P, d: f64, min_dist: f64, ring: &mut Vec<P>) {
    let left = offset(p0, p1, 1.0, d);
    let right = offset(p0, p1, -1.0, d);
    add(ring, left.1, min_dist);
    add(ring, right.1, min_dist);
}

/// The sign of the turn `a`, `b`, `c` (+1 counter-clockwise, -1 clockwise), `None` when
/// it is zero or within its rounding error.
fn orientation(a: P, b: P, c: P) -> Option<i32> {
    let l = (b.0 - a.0) * (c.1 - a.1);
    let r = (b.1 - a.1) * (c.0 - a.0);
    let det = l - r;
    let bound = ORIENT_EPS * (l.abs() + r.abs());
    if det > bound {
        Some(1)
    } else if det < -bound {
        Some(-1)
    } else {
        None
    }
}

/// `Envelope::intersects(p1, p2, q1, q2)`: the boxes of two segments meet.
fn boxes_meet(p1: P, p2: P, q1: P, q2: P) -> bool {
    let (pminx, pmaxx) = (p1.0.min(p2.0), p1.0.max(p2.0));
    let (pminy, pmaxy) = (p1.1.min(p2.1), p1.1.max(p2.1));
    let (qminx, qmaxx) = (q1.0.min(q2.0), q1.0.max(q2.0));
    let (qminy, qmaxy) = (q1.1.min(q2.1), q1.1.max(q2.1));
    !(qminx > pmaxx || qmaxx < pminx || qminy > pmaxy || qmaxy < pminy)
}

/// Whether `p` lies in the box of `a`, `b` (`Envelope::contains`).
fn in_box(p: P, a: P, b: P) -> bool {
    p.0 >= a.0.min(b.0) && p.0 <= a.0.max(b.0) && p.1 >= a.1.min(b.1) && p.1 <= a.1.max(b.1)
}

/// `RobustLineIntersector::computeIntersection` of two segments that certainly cross
/// properly: the crossing point GEOS computes; `None` for any other case.
fn proper_crossing(p1: P, p2: P, q1: P, q2: P) -> Option<P> {
    if !boxes_meet(p1, p2, q1, q2) {
        return None;
    }
    let (pq1, pq2) = (orientation(p1, p2, q1)?, orientation(p1, p2, q2)?);
    let (qp1, qp2) = (orientation(q1, q2, p1)?, orientation(q1, q2, p2)?);
    if pq1 == pq2 || qp1 == qp2 {
        return None;
    }
    let ip = intersection_dd(p1, p2, q1, q2)?;
    if !(in_box(ip, p1, p2) && in_box(ip, q1, q2)) {
        return None; // GEOS takes the nearest end point instead
    }
    Some(ip)
}

/// Whether no two non-adjacent edges of the closed ring meet and no two adjacent ones
/// overlap, each certainly (orientation signs beyond their rounding error).
fn certainly_simple(ring: &[P]) -> bool {
    let m = ring.len() - 1; // edges; edge k runs from ring[k] to ring[k + 1]
    for k in 0..m {
        let (a, b, c) = (ring[k], ring[k + 1], ring[(k + 2) % m]);
        if orientation(a, b, c).is_none() {
            return false;
        }
    }
    for i in 0..m {
        for j in i + 2..m {
            if i == 0 && j == m - 1 {
                continue;
            }
            let (p1, p2, q1, q2) = (ring[i], ring[i + 1], ring[j], ring[j + 1]);
            if !boxes_meet(p1, p2, q1, q2) {
                continue;
            }
            let apart =
                |o1: Option<i32>, o2: Option<i32>| matches!((o1, o2), (Some(x), Some(y)) if x == y);
            if !(apart(orientation(p1, p2, q1), orientation(p1, p2, q2))
                || apart(orientation(q1, q2, p1), orientation(q1, q2, p2)))
            {
                return false;
            }
        }
    }
    true
}

/// `Distance::pointToSegment`-like distance of `p` to the segment `a`-`b` (used only
/// with a margin).
fn point_segment_distance(p: P, a: P, b: P) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    if len2 == 0.0 {
        return dist(p, a);
    }
    let t = (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0);
    dist(p, (a.0 + t * dx, a.1 + t * dy))
}

/// GEOS's double-double number (`geos::math::DD`), with its operations as written.
#[derive(Clone, Copy)]
struct Dd {
    hi: f64,
    lo: f64,
}

const SPLIT: f64 = 134_217_729.0; // 2^27 + 1

impl Dd {
    fn new(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    /// `DD::selfAdd(yhi, ylo)`.
    fn add(self, yhi: f64, ylo: f64) -> Dd {
        let (hi, lo) = (self.hi, self.lo);
        let s_ = hi + yhi;
        let t_ = lo + ylo;
        let mut e = s_ - hi;
        let f = t_ - lo;
        let mut s = s_ - e;
        let mut t = t_ - f;
        s = (yhi - e) + (hi - s);
        t = (ylo - f) + (lo - t);
        e = s + t_;
        let h_ = s_ + e;
        let h = e + (s_ - h_);
        e = t + h;
        let zhi = h_ + e;
        let zlo = e + (h_ - zhi);
        Dd { hi: zhi, lo: zlo }
    }

    /// `lhs - rhs` (`selfSubtract`: `selfAdd(-hi, -lo)`).
    fn sub(self, y: Dd) -> Dd {
        self.add(-y.hi, -y.lo)
    }

    /// `DD::selfMultiply(yhi, ylo)`.
    fn mul(self, y: Dd) -> Dd {
        let (hi, lo, yhi, ylo) = (self.hi, self.lo, y.hi, y.lo);
        let mut c_ = SPLIT * hi;
        let mut hx = c_ - hi;
        let mut c = SPLIT * yhi;
        hx = c_ - hx;
        let tx = hi - hx;
        let mut hy = c - yhi;
        c_ = hi * yhi;
        hy = c - hy;
        let ty = yhi - hy;
        c = ((((hx * hy - c_) + hx * ty) + tx * hy) + tx * ty) + (hi * ylo + lo * yhi);
        let zhi = c_ + c;
        hx = c_ - zhi;
        let zlo = c + hx;
        Dd { hi: zhi, lo: zlo }
    }

    /// `DD::selfDivide(yhi, ylo)`.
    fn div(self, y: Dd) -> Dd {
        let (hi, lo, yhi, ylo) = (self.hi, self.lo, y.hi, y.lo);
        let c_ = hi / yhi;
        let mut c = SPLIT * c_;
        let mut hc = c - c_;
        let mut u = SPLIT * yhi;
        hc = c - hc;
        let tc = c_ - hc;
        let mut hy = u - yhi;
        let u_ = c_ * yhi;
        hy = u - hy;
        let ty = yhi - hy;
        u = (((hc * hy - u_) + hc * ty) + tc * hy) + tc * ty;
        c = ((((hi - u_) - u) + lo) - c_ * ylo) / yhi;
        u = c_ + c;
        Dd {
            hi: u,
            lo: (c_ - u) + c,
        }
    }

    fn value(self) -> f64 {
        self.hi + self.lo
    }
}

/// `CGAlgorithmsDD::intersection`: the crossing of the lines through `p1`, `p2` and
/// `q1`, `q2` (`None` when not finite: parallel lines).
fn intersection_dd(p1: P, p2: P, q1: P, q2: P) -> Option<P> {
    let (q1x, q1y, q2x, q2y) = (Dd::new(q1.0), Dd::new(q1.1), Dd::new(q2.0), Dd::new(q2.1));
    let (p1x, p1y, p2x, p2y) = (Dd::new(p1.0), Dd::new(p1.1), Dd::new(p2.0), Dd::new(p2.1));
    let px = p1y.sub(p2y);
    let py = p2x.sub(p1x);
    let pw = p1x.mul(p2y).sub(p2x.mul(p1y));
    let qx = q1y.sub(q2y);
    let qy = q2x.sub(q1x);
    let qw = q1x.mul(q2y).sub(q2x.mul(q1y));
    let x = py.mul(qw).sub(qy.mul(pw));
    let y = qx.mul(pw).sub(px.mul(qw));
    let w = px.mul(qy).sub(qx.mul(py));
    let xi = x.div(w).value();
    let yi = y.div(w).value();
    if xi.is_finite() && yi.is_finite() {
        Some((xi, yi))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(lines: &[&[P]], d: f64) -> LineBuffers {
        let mut xy = Vec::new();
        let mut off = vec![0usize];
        for l in lines {
            xy.extend(l.iter().flat_map(|&(x, y)| [x, y]));
            off.push(off.last().unwrap() + l.len());
        }
        flat_mitre_buffers(&xy, &off, &vec![d; lines.len()], 2.0).unwrap()
    }

    fn points(b: &LineBuffers) -> Vec<P> {
        b.xy.chunks(2).map(|c| (c[0], c[1])).collect()
    }

    #[test]
    fn a_segment_is_its_rectangle_as_geos_draws_it() {
        // GEOS: POLYGON ((10 1, 10 -1, 0 -1, 0 1, 10 1))
        let b = run(&[&[(0.0, 0.0), (10.0, 0.0)]], 1.0);
        assert_eq!(b.done, vec![0]);
        let want = [
            (10.0, 1.0),
            (10.0, -1.0),
            (0.0, -1.0),
            (0.0, 1.0),
            (10.0, 1.0),
        ];
        assert_eq!(points(&b), want.to_vec());
    }

    #[test]
    fn right_angle_turns_give_the_mitre_and_the_inner_crossing() {
        // GEOS: POLYGON ((9 1, 9 10, 11 10, 11 -1, 0 -1, 0 1, 9 1)) and its mirror
        let left = run(&[&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)]], 1.0);
        let want = [
            (9.0, 1.0),
            (9.0, 10.0),
            (11.0, 10.0),
            (11.0, -1.0),
            (0.0, -1.0),
            (0.0, 1.0),
            (9.0, 1.0),
        ];
        assert_eq!(points(&left), want.to_vec());
        let right = run(&[&[(0.0, 0.0), (10.0, 0.0), (10.0, -10.0)]], 1.0);
        let want = [
            (11.0, 1.0),
            (11.0, -10.0),
            (9.0, -10.0),
            (9.0, -1.0),
            (0.0, -1.0),
            (0.0, 1.0),
            (11.0, 1.0),
        ];
        assert_eq!(points(&right), want.to_vec());
        assert_eq!(right.lengths, vec![7]);
    }

    #[test]
    fn hard_lines_are_left_to_geos() {
        let hairpin: &[P] = &[(0.0, 0.0), (10.0, 0.0), (0.0, 1.0)]; // bevelled mitre
        let straight: &[P] = &[(0.0, 0.0), (5.0, 0.0), (10.0, 0.0)]; // no turn
        let closed: &[P] = &[(0.0, 0.0), (5.0, 0.0), (5.0, 5.0), (0.0, 0.0)];
        let repeated: &[P] = &[(0.0, 0.0), (0.0, 0.0), (5.0, 0.0)];
        let short: &[P] = &[(0.0, 0.0), (0.5, 0.0), (0.5, 0.5)]; // offsets do not cross
        let ok: &[P] = &[(0.0, 0.0), (10.0, 0.0), (20.0, 5.0)];
        let b = run(&[hairpin, straight, closed, repeated, short, ok], 1.0);
        assert_eq!(b.done, vec![5]);
        assert_eq!(b.lengths, vec![7]);
    }

    #[test]
    fn simple_rings_are_told_from_the_others() {
        let sq = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0), (0.0, 0.0)];
        let bow = [(0.0, 0.0), (4.0, 4.0), (4.0, 0.0), (0.0, 4.0), (0.0, 0.0)];
        let touch = [
            (0.0, 0.0),
            (4.0, 0.0),
            (2.0, 2.0),
            (4.0, 4.0),
            (0.0, 4.0),
            (2.0, 2.0),
            (0.0, 0.0),
        ];
        let straight = [(0.0, 0.0), (2.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 0.0)];
        let open = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)];
        let rings: [&[P]; 5] = [&sq, &bow, &touch, &straight, &open];
        let mut xy = Vec::new();
        let mut off = vec![0usize];
        for r in rings {
            xy.extend(r.iter().flat_map(|&(x, y)| [x, y]));
            off.push(off.last().unwrap() + r.len());
        }
        let got = certainly_simple_rings(&xy, &off, 64).unwrap();
        assert_eq!(got, vec![true, false, false, false, false]);
        assert!(!certainly_simple_rings(&xy, &off, 4).unwrap()[0]);
        assert!(certainly_simple_rings(&xy, &[0, 99], 64).is_err());
    }

    #[test]
    fn bad_arrays_are_refused_by_name() {
        let e = flat_mitre_buffers(&[0.0], &[0], &[], 2.0).unwrap_err();
        assert!(e.to_string().contains("xy"), "{e}");
        let e = flat_mitre_buffers(&[0.0, 0.0], &[0, 2], &[1.0], 2.0).unwrap_err();
        assert!(e.to_string().contains("offsets"), "{e}");
        let e = flat_mitre_buffers(&[0.0, 0.0], &[0, 1], &[], 2.0).unwrap_err();
        assert!(e.to_string().contains("half"), "{e}");
    }

    #[test]
    fn double_double_crossing_of_axis_lines_is_exact() {
        assert_eq!(
            intersection_dd((0.0, 1.0), (10.0, 1.0), (3.0, -5.0), (3.0, 5.0)),
            Some((3.0, 1.0))
        );
        assert_eq!(
            intersection_dd((0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)),
            None
        );
    }
}
