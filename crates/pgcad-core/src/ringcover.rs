//! Whether one simple ring's polygon certainly lies in another's (boundaries may touch):
//! the pairs of polygons whose DE-9IM matrix (`shapely.relate`) need not be computed to
//! know that the second lies in the first (a building part in its building).
//!
//! Every test is an orientation sign that GEOS finds too: one its floating-point filter
//! takes as computed (exact zeros among them: shared nodes, axis-parallel edges) or one
//! beyond its rounding error; a sign within it, which GEOS's double-double arithmetic
//! may tell otherwise than exact arithmetic, leaves the pair undecided. A ring's corners lie in or on the other ring,
//! and each edge runs along one of its edges or, meeting its boundary at most at its own
//! ends, into its inside. Anything else (an edge crossing or touching the boundary
//! between its ends, or running partly along it) is left undecided.

use crate::error::{CoreError, Result};
use crate::validate;

type P = (f64, f64);

/// Orientation determinants within this factor of their two products' magnitude are
/// not trusted (GEOS's own filters trust 1e-15 and 3.3e-16).
const ORIENT_EPS: f64 = 1.0e-12;

/// Where a point lies relative to a ring.
#[derive(Clone, Copy, PartialEq)]
enum Loc {
    Inside,
    Boundary,
    Outside,
}

/// Per pair `k`: whether the polygon of ring `pairs_b[k]` of `b` certainly lies in the
/// polygon of ring `pairs_a[k]` of `a` (closed: boundaries may touch). Rings are closed
/// (the last point repeats the first), x, y interleaved, CSR `a_off`/`b_off`; the rings
/// of `a` must be simple (those of valid polygons). False means undecided (or not in it).
///
/// # Errors
/// [`CoreError`] naming the argument when an array of points has an odd length, offsets
/// are not CSR offsets of their points, a pair names no ring, or the two pair arrays
/// differ in length.
///
/// # Examples
/// ```
/// use pgcad_core::ringcover::rings_in_rings;
/// let big = [0.0, 0.0, 4.0, 0.0, 4.0, 4.0, 0.0, 4.0, 0.0, 0.0];
/// // a square sharing the big one's corner and two of its edges, then one crossing it
/// let small = [0.0, 0.0, 2.0, 0.0, 2.0, 2.0, 0.0, 2.0, 0.0, 0.0,
///              3.0, 3.0, 5.0, 3.0, 5.0, 5.0, 3.0, 5.0, 3.0, 3.0];
/// let got = rings_in_rings(&big, &[0, 5], &small, &[0, 5, 10], &[0, 0], &[0, 1]).unwrap();
/// assert_eq!(got, vec![true, false]);
/// ```
pub fn rings_in_rings(
    a: &[f64],
    a_off: &[usize],
    b: &[f64],
    b_off: &[usize],
    pairs_a: &[i64],
    pairs_b: &[i64],
) -> Result<Vec<bool>> {
    let na = validate::csr("a_off", a_off, validate::tuples("a", a.len(), 2)?)?;
    let nb = validate::csr("b_off", b_off, validate::tuples("b", b.len(), 2)?)?;
    validate::indices("pairs_a", pairs_a, na)?;
    validate::indices("pairs_b", pairs_b, nb)?;
    if pairs_a.len() != pairs_b.len() {
        return Err(CoreError::invalid(
            "pairs_b",
            format!("{} rings for {} pairs", pairs_b.len(), pairs_a.len()),
        ));
    }
    let ring = |xy: &[f64], off: &[usize], r: i64| -> Vec<P> {
        let (s, e) = (off[r as usize], off[r as usize + 1]);
        (s..e).map(|k| (xy[2 * k], xy[2 * k + 1])).collect()
    };
    let mut sign: Vec<Option<f64>> = vec![None; na];
    Ok(pairs_a
        .iter()
        .zip(pairs_b)
        .map(|(&ia, &ib)| {
            let ra = ring(a, a_off, ia);
            let rb = ring(b, b_off, ib);
            if !usable(&ra) || !usable(&rb) {
                return false;
            }
            let s = *sign[ia as usize].get_or_insert_with(|| orientation(&ra).unwrap_or(0.0));
            s != 0.0 && ring_in_ring(&ra, s, &rb) == Some(true)
        })
        .collect())
}

/// At least 4 points, finite, closed.
fn usable(r: &[P]) -> bool {
    r.len() >= 4 && r.iter().all(|p| p.0.is_finite() && p.1.is_finite()) && r[0] == r[r.len() - 1]
}

/// The orientation of `a`, `b`, `c` (positive counter-clockwise), GEOS's determinant
/// where its sign is certain: its two products of opposite signs (or one zero: the
/// sign GEOS's filter takes as it is, the true one), or the determinant beyond its
/// rounding error; `None` otherwise (where GEOS's double-double arithmetic decides).
fn orient(a: P, b: P, c: P) -> Option<f64> {
    let detleft = (a.0 - c.0) * (b.1 - c.1);
    let detright = (a.1 - c.1) * (b.0 - c.0);
    let det = detleft - detright;
    let opposite = (detleft >= 0.0 && detright <= 0.0) || (detleft <= 0.0 && detright >= 0.0);
    (opposite || det.abs() > ORIENT_EPS * (detleft.abs() + detright.abs())).then_some(det)
}

/// +1 counter-clockwise, -1 clockwise: the turn at the lowest (then leftmost) corner of
/// a simple ring.
fn orientation(r: &[P]) -> Option<f64> {
    let n = r.len() - 1;
    let k = (0..n)
        .min_by(|&i, &j| r[i].1.total_cmp(&r[j].1).then(r[i].0.total_cmp(&r[j].0)))
        .unwrap_or(0);
    let t = orient(r[(k + n - 1) % n], r[k], r[k + 1])?;
    (t != 0.0).then_some(t.signum())
}

fn in_box(p: P, u: P, v: P) -> bool {
    p.0 >= u.0.min(v.0) && p.0 <= u.0.max(v.0) && p.1 >= u.1.min(v.1) && p.1 <= u.1.max(v.1)
}

/// Where `p` lies relative to ring `a` (winding number, boundary first).
fn locate(a: &[P], p: P) -> Option<Loc> {
    let mut wn = 0i32;
    for w in a.windows(2) {
        let (u, v) = (w[0], w[1]);
        let o = orient(u, v, p)?;
        if o == 0.0 && in_box(p, u, v) {
            return Some(Loc::Boundary);
        }
        if u.1 <= p.1 {
            if v.1 > p.1 && o > 0.0 {
                wn += 1;
            }
        } else if v.1 <= p.1 && o < 0.0 {
            wn -= 1;
        }
    }
    Some(if wn != 0 { Loc::Inside } else { Loc::Outside })
}

/// Whether segment `u v` meets segment `p q` anywhere but at `p` or `q`.
fn meets_inside(p: P, q: P, u: P, v: P) -> Option<bool> {
    let (bx0, bx1) = (p.0.min(q.0), p.0.max(q.0));
    let (by0, by1) = (p.1.min(q.1), p.1.max(q.1));
    if u.0.max(v.0) < bx0 || u.0.min(v.0) > bx1 || u.1.max(v.1) < by0 || u.1.min(v.1) > by1 {
        return Some(false);
    }
    let (o1, o2) = (orient(p, q, u)?, orient(p, q, v)?);
    if (o1 > 0.0 && o2 > 0.0) || (o1 < 0.0 && o2 < 0.0) {
        return Some(false);
    }
    let (o3, o4) = (orient(u, v, p)?, orient(u, v, q)?);
    if (o3 > 0.0 && o4 > 0.0) || (o3 < 0.0 && o4 < 0.0) {
        return Some(false);
    }
    if o1 == 0.0 && o2 == 0.0 {
        // collinear: along the axis of p q, the common part of the two extents
        let t = |a: P| {
            if (q.0 - p.0).abs() >= (q.1 - p.1).abs() {
                a.0
            } else {
                a.1
            }
        };
        let (tp, tq, tu, tv) = (t(p), t(q), t(u), t(v));
        let lo = tp.min(tq).max(tu.min(tv));
        let hi = tp.max(tq).min(tu.max(tv));
        return Some(!(lo == hi && (lo == tp || lo == tq)));
    }
    // one common point: an end of p q only when p or q lies on u v
    Some(!(o3 == 0.0 || o4 == 0.0))
}

/// Whether, from `p` on the boundary of ring `a` (orientation `s`), the direction to
/// `q` enters its inside; `None` when along its boundary.
fn enters(a: &[P], s: f64, p: P, q: P) -> Option<bool> {
    let n = a.len() - 1;
    if let Some(k) = (0..n).find(|&k| a[k] == p) {
        let (prev, next) = (a[(k + n - 1) % n], a[k + 1]);
        let turn = s * orient(prev, p, next)?;
        let (i1, i2) = (s * orient(prev, p, q)?, s * orient(p, next, q)?);
        if (i1 == 0.0 && i2 == 0.0) || (turn == 0.0 && (i1 == 0.0 || i2 == 0.0)) {
            return None;
        }
        if i1 == 0.0 || i2 == 0.0 {
            // along the line of one edge, beyond the corner (along the edge itself the
            // segment would run on the boundary, refused before): inside only past a
            // reflex corner, on the inner side of the other edge
            return Some(turn < 0.0 && (i1 > 0.0 || i2 > 0.0));
        }
        return Some(if turn > 0.0 {
            i1 > 0.0 && i2 > 0.0
        } else if turn < 0.0 {
            i1 > 0.0 || i2 > 0.0
        } else {
            i1 > 0.0
        });
    }
    let w = a
        .windows(2)
        .find(|w| orient(w[0], w[1], p) == Some(0.0) && in_box(p, w[0], w[1]))?;
    let o = s * orient(w[0], w[1], q)?;
    (o != 0.0).then_some(o > 0.0)
}

/// Whether ring `b` (its polygon) lies in or on simple ring `a` of orientation `s`
/// (`None`: undecided).
fn ring_in_ring(a: &[P], s: f64, b: &[P]) -> Option<bool> {
    let (mut x0, mut y0) = (f64::INFINITY, f64::INFINITY);
    let (mut x1, mut y1) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in a {
        x0 = x0.min(p.0);
        y0 = y0.min(p.1);
        x1 = x1.max(p.0);
        y1 = y1.max(p.1);
    }
    if b.iter()
        .any(|p| p.0 < x0 || p.0 > x1 || p.1 < y0 || p.1 > y1)
    {
        return Some(false);
    }
    let mut loc = Vec::with_capacity(b.len() - 1);
    for &p in &b[..b.len() - 1] {
        match locate(a, p)? {
            Loc::Outside => return Some(false),
            l => loc.push(l),
        }
    }
    let m = loc.len();
    for i in 0..m {
        let (p, q) = (b[i], b[i + 1]);
        let (lp, lq) = (loc[i], loc[(i + 1) % m]);
        if lp == Loc::Boundary && lq == Loc::Boundary {
            // along one edge of a: on its boundary
            let mut along = false;
            for w in a.windows(2) {
                if orient(w[0], w[1], p)? == 0.0
                    && orient(w[0], w[1], q)? == 0.0
                    && in_box(p, w[0], w[1])
                    && in_box(q, w[0], w[1])
                {
                    along = true;
                    break;
                }
            }
            if along {
                continue;
            }
        }
        for w in a.windows(2) {
            if meets_inside(p, q, w[0], w[1])? {
                return None;
            }
        }
        // the edge's inside misses a's boundary: wholly inside or wholly outside
        if !(lp == Loc::Inside || lq == Loc::Inside || enters(a, s, p, q)?) {
            return Some(false);
        }
    }
    Some(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(rings: &[&[P]]) -> (Vec<f64>, Vec<usize>) {
        let mut xy = Vec::new();
        let mut off = vec![0];
        for r in rings {
            for p in r.iter().chain(std::iter::once(&r[0])) {
                xy.extend([p.0, p.1]);
            }
            off.push(xy.len() / 2);
        }
        (xy, off)
    }

    #[test]
    fn parts_in_an_l_shaped_building() {
        // an L (reflex corner at 2, 2), both orientations
        let l: &[P] = &[
            (0.0, 0.0),
            (4.0, 0.0),
            (4.0, 2.0),
            (2.0, 2.0),
            (2.0, 4.0),
            (0.0, 4.0),
        ];
        let rev: Vec<P> = l.iter().rev().copied().collect();
        let (a, a_off) = flat(&[l, &rev]);
        let parts: &[&[P]] = &[
            &[(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)], // a corner square: in
            &[(1.0, 1.0), (3.0, 1.0), (3.0, 1.5), (1.0, 1.5)], // inside: in
            &[(0.0, 0.0), (4.0, 0.0), (2.0, 4.0)],             // across the notch: out
            &[(0.0, 2.0), (4.0, 2.0), (4.0, 0.0)],             // partly along an edge: undecided
            &[(2.0, 2.0), (4.0, 2.0), (2.0, 4.0)],             // in the notch: out
            &[(1.0, 0.0), (3.0, 0.0), (3.0, 0.0 - 1e-300)],    // a sliver below: out
        ];
        let (b, b_off) = flat(parts);
        for ia in [0i64, 1] {
            let pa = vec![ia; parts.len()];
            let pb: Vec<i64> = (0..parts.len() as i64).collect();
            let got = rings_in_rings(&a, &a_off, &b, &b_off, &pa, &pb).unwrap();
            assert_eq!(got, vec![true, true, false, false, false, false]);
        }
        assert!(rings_in_rings(&a, &a_off, &b, &b_off, &[2], &[0]).is_err());
        assert!(rings_in_rings(&a, &a_off, &b, &b_off, &[0], &[0, 1]).is_err());
        assert!(rings_in_rings(&a[1..], &a_off, &b, &b_off, &[0], &[0]).is_err());
    }
}
