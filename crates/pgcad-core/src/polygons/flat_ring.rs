//! The check of one horizontal ring with nothing to repair: the per-shape fast path of
//! `pgcad.validation.check_ring` (what `Face(...)` calls for a footprint).
//!
//! It performs the same floating-point operations, in the same order, as the Python
//! `_check_flat` it stands in for, so both give bit-identical normals, areas and
//! centroids. Whatever this path does not decide (a ring that is not horizontal, needs a
//! repair, is degenerate or self-intersects, or a long non-convex ring) it leaves to the
//! Python path by returning `None`, which then gives the verdict and its message.

/// Corners closer than this times the ring's size are duplicates (`DUPLICATE_REL`).
pub const DUPLICATE_REL: f64 = 1e-9;
/// Squared spike threshold (`SPIKE2 = SPIKE_REL ** 2`).
pub const SPIKE2: f64 = 1e-9 * 1e-9;
/// Outer rings whose area is at most this times the squared size are degenerate.
pub const AREA_REL: f64 = 1e-12;
/// Rings of at most this many corners are tested for simplicity pair by pair.
pub const SMALL_RING: usize = 12;

/// A valid horizontal ring: its normal's z component (`+1` or `-1`), area and centroid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlatRing {
    /// `+1.0` for a counter-clockwise ring seen from above, `-1.0` otherwise.
    pub nz: f64,
    /// The ring's area.
    pub area: f64,
    /// The area centroid `(x, y, z)`.
    pub centroid: [f64; 3],
}

/// Check a ring of corners `(x, y, z)` (without a repeated closing corner).
///
/// Returns `Some` for a valid horizontal ring with nothing to repair, `None` when the
/// general path must decide (see the module documentation). Never panics.
pub fn check_flat_ring(pts: &[[f64; 3]]) -> Option<FlatRing> {
    check_flat_ring_sized(pts, None).map(|(r, _)| r)
}

/// [`check_flat_ring`] with the duplicate tolerance taken from `size` (the outer ring's
/// size, for a hole) instead of the ring's own extent; also returns that own extent.
fn check_flat_ring_sized(pts: &[[f64; 3]], size: Option<f64>) -> Option<(FlatRing, f64)> {
    let n = pts.len();
    let first = pts.first()?;
    if n < 3 {
        return None;
    }
    let z = first[2];
    let (mut xlo, mut xhi, mut ylo, mut yhi) = (first[0], first[0], first[1], first[1]);
    for p in pts {
        // the same as Python's min/max over finite floats; a NaN falls through to the
        // general path below (every comparison with it is false)
        if p[2] != z {
            return None;
        }
        if p[0] < xlo {
            xlo = p[0];
        }
        if p[0] > xhi {
            xhi = p[0];
        }
        if p[1] < ylo {
            ylo = p[1];
        }
        if p[1] > yhi {
            yhi = p[1];
        }
    }
    let own = (xhi - xlo).max(yhi - ylo).max(0.0);
    let size = size.unwrap_or(own);
    let tol = DUPLICATE_REL * size;
    let tol2 = tol * tol;
    let (x0, y0) = (first[0], first[1]);
    let last_pt = pts[n - 1];
    let (mut ux, mut uy) = (x0 - last_pt[0], y0 - last_pt[1]);
    let (mut sz, mut cx, mut cy) = (0.0f64, 0.0f64, 0.0f64);
    let (mut pos, mut neg, mut changes) = (0usize, 0usize, 0usize);
    let mut first_sign: Option<bool> = None;
    let mut last_sign: Option<bool> = None;
    for (k, p) in pts.iter().enumerate() {
        let q = pts[(k + 1) % n];
        let (x, y, x1, y1) = (p[0], p[1], q[0], q[1]);
        let (vx, vy) = (x1 - x, y1 - y);
        let vv = vx * vx + vy * vy;
        // `!(a > b)`, not `a <= b`: a NaN must take the general path
        if vv.partial_cmp(&tol2) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let cz = ux * vy - uy * vx;
        if cz * cz <= SPIKE2 * (ux * ux + uy * uy) * vv && ux * vx + uy * vy < 0.0 {
            return None;
        }
        if cz > 0.0 {
            pos += 1;
        } else if cz < 0.0 {
            neg += 1;
        }
        if vx != 0.0 {
            let s = vx > 0.0;
            match last_sign {
                None => first_sign = Some(s),
                Some(l) if l != s => changes += 1,
                Some(_) => {}
            }
            last_sign = Some(s);
        }
        let (ax, ay, bx, by) = (x - x0, y - y0, x1 - x0, y1 - y0);
        let t = ax * by - ay * bx;
        sz += t;
        cx += t * (ax + bx);
        cy += t * (ay + by);
        ux = vx;
        uy = vy;
    }
    if last_sign.is_some() && last_sign != first_sign {
        changes += 1;
    }
    let vz = sz / 2.0;
    let area = (vz * vz).sqrt();
    if area.partial_cmp(&(AREA_REL * own * own)) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let nz = vz / area;
    let convex = (pos == n || neg == n) && changes == 2;
    if !convex && (n > SMALL_RING || crosses(pts)) {
        return None;
    }
    let w = 3.0 * sz;
    Some((
        FlatRing {
            nz,
            area,
            centroid: [x0 + cx / w, y0 + cy / w, z],
        },
        own,
    ))
}

/// A valid horizontal face with holes: the normal, area (holes subtracted), centroid and,
/// per hole, whether it runs like the outer ring (and must be reversed).
#[derive(Debug, Clone, PartialEq)]
pub struct FlatFace {
    /// Unit normal (`(0, 0, +-1)`, zeros signed as the general path computes them).
    pub normal: [f64; 3],
    /// Area of the outer ring minus the holes.
    pub area: f64,
    /// Area centroid.
    pub centroid: [f64; 3],
    /// Per hole: runs in the outer ring's direction.
    pub flips: Vec<bool>,
}

/// Largest number of edges of a face checked pair by pair here (beyond it GEOS, in the
/// general path, is faster).
pub const SMALL_FACE: usize = 64;

/// Check a horizontal face with holes (outer ring first) with nothing to repair, where no
/// two rings touch: the fast path of `pgcad.validation.check_face`, with its arithmetic.
///
/// Returns `None` whenever the general path must decide: a ring that is not horizontal
/// at the outer ring's height, needs a repair, is degenerate or self-intersects; rings
/// that touch or cross; a hole outside the outer ring or inside another hole; more than
/// [`SMALL_FACE`] edges. Never panics.
pub fn check_flat_face(rings: &[Vec<[f64; 3]>]) -> Option<FlatFace> {
    let outer = rings.first()?;
    let edges: usize = rings.iter().map(Vec::len).sum();
    if edges > SMALL_FACE {
        return None;
    }
    let z0 = outer.first()?[2];
    let (o, size) = check_flat_ring_sized(outer, None)?;
    for h in &rings[1..] {
        if h.first()?[2] != z0 {
            return None;
        }
        check_flat_ring_sized(h, Some(size))?;
    }
    // rings apart: no two edges of different rings share a point, every hole inside the
    // outer ring and outside every other hole
    for (a, ra) in rings.iter().enumerate() {
        for rb in &rings[a + 1..] {
            if rings_meet(ra, rb) {
                return None;
            }
        }
        if a > 0 {
            let p = ra[0];
            if !inside(outer, p)
                || rings[1..]
                    .iter()
                    .any(|h| !std::ptr::eq(h, ra) && inside(h, p))
            {
                return None;
            }
        }
    }
    // the general path's normal (Newell sum of corners relative to the first) and fans
    let r0 = outer[0];
    let rel = |p: [f64; 3]| [p[0] - r0[0], p[1] - r0[1], p[2] - r0[2]];
    let (mut sx, mut sy, mut sz) = (0.0f64, 0.0f64, 0.0f64);
    for (k, p) in outer.iter().enumerate() {
        let (a, b) = (rel(*p), rel(outer[(k + 1) % outer.len()]));
        sx += a[1] * b[2] - a[2] * b[1];
        sy += a[2] * b[0] - a[0] * b[2];
        sz += a[0] * b[1] - a[1] * b[0];
    }
    let (vx, vy, vz) = (sx / 2.0, sy / 2.0, sz / 2.0);
    let area = (vx * vx + vy * vy + vz * vz).sqrt();
    debug_assert!(area == o.area);
    let n = [vx / area, vy / area, vz / area];
    let (w_o, c_o) = fan(outer, n);
    let mut total = w_o;
    let mut acc = [c_o[0] * w_o, c_o[1] * w_o, c_o[2] * w_o];
    let mut flips = Vec::with_capacity(rings.len() - 1);
    for h in &rings[1..] {
        let (w, c) = fan(h, n);
        flips.push(w > 0.0);
        let aw = w.abs();
        total -= aw;
        acc = [acc[0] - c[0] * aw, acc[1] - c[1] * aw, acc[2] - c[2] * aw];
    }
    Some(FlatFace {
        normal: n,
        area: total / 2.0,
        centroid: [acc[0] / total, acc[1] / total, acc[2] / total],
        flips,
    })
}

/// Signed doubled area along `n` and area centroid of a ring (triangle fan), as
/// `pgcad.validation._fan`.
fn fan(r: &[[f64; 3]], n: [f64; 3]) -> (f64, [f64; 3]) {
    let p0 = r[0];
    let (mut w, mut cx, mut cy, mut cz) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for k in 1..r.len().saturating_sub(1) {
        let (ax, ay, az) = (r[k][0] - p0[0], r[k][1] - p0[1], r[k][2] - p0[2]);
        let q = r[k + 1];
        let (bx, by, bz) = (q[0] - p0[0], q[1] - p0[1], q[2] - p0[2]);
        let t =
            (ay * bz - az * by) * n[0] + (az * bx - ax * bz) * n[1] + (ax * by - ay * bx) * n[2];
        w += t;
        cx += t * (ax + bx);
        cy += t * (ay + by);
        cz += t * (az + bz);
    }
    if w == 0.0 {
        return (0.0, p0);
    }
    let w3 = 3.0 * w;
    (w, [p0[0] + cx / w3, p0[1] + cy / w3, p0[2] + cz / w3])
}

/// Whether any edge of ring `a` shares a point with any edge of ring `b`.
fn rings_meet(a: &[[f64; 3]], b: &[[f64; 3]]) -> bool {
    let (na, nb) = (a.len(), b.len());
    (0..na).any(|i| {
        let (p, q) = (a[i], a[(i + 1) % na]);
        (0..nb).any(|j| {
            let (c, d) = (b[j], b[(j + 1) % nb]);
            hit(p[0], p[1], q[0], q[1], c[0], c[1], d[0], d[1])
        })
    })
}

/// Whether point `p` lies inside ring `r` (crossing number; `p` is on no edge of `r`).
fn inside(r: &[[f64; 3]], p: [f64; 3]) -> bool {
    let n = r.len();
    let mut odd = false;
    for i in 0..n {
        let (a, b) = (r[i], r[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                odd = !odd;
            }
        }
    }
    odd
}

/// Whether two non-adjacent edges of the ring share a point.
fn crosses(pts: &[[f64; 3]]) -> bool {
    let m = pts.len();
    for i in 0..m {
        for j in (i + 2)..m {
            if i == 0 && j == m - 1 {
                continue;
            }
            let (a, b) = (pts[i], pts[(i + 1) % m]);
            let (c, d) = (pts[j], pts[(j + 1) % m]);
            if hit(a[0], a[1], b[0], b[1], c[0], c[1], d[0], d[1]) {
                return true;
            }
        }
    }
    false
}

/// Whether the closed segments ab and cd share a point (bounding boxes, then exact
/// orientation tests), as `pgcad.validation._hit`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn hit(ax: f64, ay: f64, bx: f64, by: f64, cx: f64, cy: f64, dx: f64, dy: f64) -> bool {
    if ax.max(bx) < cx.min(dx)
        || cx.max(dx) < ax.min(bx)
        || ay.max(by) < cy.min(dy)
        || cy.max(dy) < ay.min(by)
    {
        return false;
    }
    let d1 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx);
    let d2 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx);
    let d3 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    let d4 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax);
    let opposite = |p: f64, q: f64| (p > 0.0 && q < 0.0) || (p < 0.0 && q > 0.0);
    if opposite(d1, d2) && opposite(d3, d4) {
        return true;
    }
    let within = |v: f64, lo: f64, hi: f64| lo.min(hi) <= v && v <= lo.max(hi);
    (d1 == 0.0 && within(ax, cx, dx) && within(ay, cy, dy))
        || (d2 == 0.0 && within(bx, cx, dx) && within(by, cy, dy))
        || (d3 == 0.0 && within(cx, ax, bx) && within(cy, ay, by))
        || (d4 == 0.0 && within(dx, ax, bx) && within(dy, ay, by))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(xy: &[(f64, f64)]) -> Vec<[f64; 3]> {
        xy.iter().map(|&(x, y)| [x, y, 2.0]).collect()
    }

    #[test]
    fn square_area_normal_centroid() {
        let r = check_flat_ring(&ring(&[(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]));
        assert_eq!(
            r,
            Some(FlatRing {
                nz: 1.0,
                area: 4.0,
                centroid: [1.0, 1.0, 2.0]
            })
        );
    }

    #[test]
    fn clockwise_l_shape_is_valid_with_negative_normal() {
        let l = [
            (0.0, 0.0),
            (0.0, 9.0),
            (4.0, 9.0),
            (4.0, 4.0),
            (10.0, 4.0),
            (10.0, 0.0),
        ];
        let r = check_flat_ring(&ring(&l)).expect("valid");
        assert_eq!(r.nz, -1.0);
        assert_eq!(r.area, 10.0 * 4.0 + 4.0 * 5.0);
    }

    #[test]
    fn left_to_the_general_path() {
        // a bow tie, a duplicate corner, a spike, a sloped ring, too few corners, NaN
        let bow = ring(&[(0.0, 0.0), (2.0, 2.0), (2.0, 0.0), (0.0, 2.0)]);
        let dup = ring(&[(0.0, 0.0), (2.0, 0.0), (2.0, 0.0), (2.0, 2.0)]);
        let spike = ring(&[(0.0, 0.0), (4.0, 0.0), (2.0, 0.0), (2.0, 2.0)]);
        let mut sloped = ring(&[(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)]);
        sloped[1][2] = 3.0;
        let nan = ring(&[(0.0, 0.0), (f64::NAN, 0.0), (2.0, 2.0)]);
        for r in [&bow, &dup, &spike, &sloped, &nan] {
            assert_eq!(check_flat_ring(r), None);
        }
        assert_eq!(check_flat_ring(&ring(&[(0.0, 0.0), (1.0, 0.0)])), None);
        assert_eq!(check_flat_ring(&[]), None);
    }

    #[test]
    fn face_with_holes() {
        let outer = ring(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]);
        let hole = ring(&[(4.0, 4.0), (6.0, 4.0), (6.0, 6.0), (4.0, 6.0)]);
        let f = check_flat_face(&[outer.clone(), hole.clone()]).expect("valid");
        assert_eq!(f.area, 96.0);
        assert_eq!(f.flips, vec![true]);
        assert_eq!(f.centroid, [5.0, 5.0, 2.0]);
        assert_eq!(f.normal[2], 1.0);
        // outside, touching, nested, at another height: the general path decides
        let out = ring(&[(14.0, 4.0), (16.0, 4.0), (16.0, 6.0)]);
        let touch = ring(&[(0.0, 4.0), (6.0, 4.0), (6.0, 6.0)]);
        let nested = ring(&[(4.5, 4.5), (5.5, 4.5), (5.5, 5.5)]);
        let mut high = hole.clone();
        for p in &mut high {
            p[2] = 3.0;
        }
        assert_eq!(check_flat_face(&[outer.clone(), out]), None);
        assert_eq!(check_flat_face(&[outer.clone(), touch]), None);
        assert_eq!(check_flat_face(&[outer.clone(), hole, nested]), None);
        assert_eq!(check_flat_face(&[outer, high]), None);
        assert_eq!(check_flat_face(&[]), None);
    }
}
