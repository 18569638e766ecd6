//! The orientation of many closed rings at once, as GEOS tells it
//! (`Orientation::isCCW`, what `shapely.is_ccw` answers for a ring), where it can be
//! told for certain without GEOS's double-double fallback.
//!
//! GEOS finds the ring's highest point reached by a rising segment, then either the
//! flat top's direction or the orientation of the cap (the points before and after the
//! top): that orientation is GEOS's filtered determinant. Where the determinant is
//! beyond a bound that every GEOS filter accepts, its sign is GEOS's; otherwise (or
//! for a ring of fewer than 4 points, or with a non-finite coordinate) the ring is left
//! to GEOS.

use crate::error::Result;
use crate::validate;

/// A determinant within this factor of the magnitude of its two products is left to
/// GEOS (its filters accept 1e-15 and 3.3e-16).
const ORIENT_EPS: f64 = 1.0e-12;

/// Per closed ring `xy[2 offsets[r] .. 2 offsets[r + 1]]` (x, y interleaved, the last
/// point repeating the first): 1 when GEOS's `Orientation::isCCW` is true, 0 when it is
/// false, -1 when it is left to GEOS (fewer than 4 points, a coordinate not finite, or
/// a cap whose orientation is within the rounding of its determinant).
///
/// # Errors
/// [`crate::error::CoreError`] naming the argument when `xy` has an odd length or
/// `offsets` are not CSR offsets of its points.
///
/// # Examples
/// ```
/// use pgcad_core::ringorient::ring_ccw;
/// let sq = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0];
/// let rev = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0];
/// let short = [0.0, 0.0, 0.0, 0.0]; // two points: no ring, left to GEOS
/// let xy: Vec<f64> = sq.iter().chain(&rev).chain(&short).copied().collect();
/// assert_eq!(ring_ccw(&xy, &[0, 5, 10, 12]).unwrap(), vec![1, 0, -1]);
/// ```
pub fn ring_ccw(xy: &[f64], offsets: &[usize]) -> Result<Vec<i8>> {
    validate::csr("offsets", offsets, validate::tuples("xy", xy.len(), 2)?)?;
    Ok(offsets
        .windows(2)
        .map(|w| {
            let ring = &xy[2 * w[0]..2 * w[1]];
            if ring.iter().all(|v| v.is_finite()) {
                is_ccw(ring)
            } else {
                -1
            }
        })
        .collect())
}

/// GEOS's `Orientation::isCCW` of one closed ring (x, y interleaved): 1, 0, or -1 when
/// not certain here.
fn is_ccw(ring: &[f64]) -> i8 {
    let size = ring.len() / 2;
    if size < 4 {
        return -1;
    }
    let n = size - 1; // points without the closing one
    let x = |i: usize| ring[2 * i];
    let y = |i: usize| ring[2 * i + 1];
    // the first highest point after a lower point (a rising segment)
    let mut up_hi = 0usize;
    let mut up_low = usize::MAX;
    let mut hi_y = y(0);
    let mut prev_y = hi_y;
    for i in 1..=n {
        let py = y(i);
        if py > prev_y && py >= hi_y {
            up_hi = i;
            up_low = i - 1;
            hi_y = py;
        }
        prev_y = py;
    }
    if up_hi == 0 {
        return 0; // flat
    }
    // the next lower point after the high point (a falling segment)
    let mut down_low = up_hi;
    loop {
        down_low = (down_low + 1) % n;
        if down_low == up_hi || y(down_low) != hi_y {
            break;
        }
    }
    let down_hi = if down_low > 0 { down_low - 1 } else { n - 1 };
    let eq = |a: usize, b: usize| x(a) == x(b) && y(a) == y(b);
    if eq(up_hi, down_hi) {
        // a pointed cap: A-B-A caps are not counter-clockwise
        if eq(up_low, up_hi) || eq(down_low, up_hi) || eq(up_low, down_low) {
            return 0;
        }
        let (pax, pay) = (x(up_low), y(up_low));
        let (pbx, pby) = (x(up_hi), y(up_hi));
        let (pcx, pcy) = (x(down_low), y(down_low));
        let detleft = (pax - pcx) * (pby - pcy);
        let detright = (pay - pcy) * (pbx - pcx);
        let det = detleft - detright;
        let bound = ORIENT_EPS * (detleft.abs() + detright.abs());
        if det > bound {
            1
        } else if det < -bound {
            0
        } else {
            -1
        }
    } else {
        // a flat cap: its direction tells
        i8::from(x(down_hi) - x(up_hi) < 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientations_of_squares_caps_and_degenerate_rings() {
        let ccw = [0.0, 0.0, 2.0, 0.0, 2.0, 2.0, 0.0, 2.0, 0.0, 0.0];
        let tri = [0.0, 0.0, 2.0, 0.0, 1.0, 3.0, 0.0, 0.0];
        let flat = [0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 0.0, 0.0];
        let aba = [0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        let nan = [0.0, 0.0, 1.0, f64::NAN, 1.0, 1.0, 0.0, 0.0];
        let mut xy = Vec::new();
        let mut off = vec![0];
        for r in [&ccw[..], &tri[..], &flat[..], &aba[..], &nan[..]] {
            xy.extend_from_slice(r);
            off.push(xy.len() / 2);
        }
        assert_eq!(ring_ccw(&xy, &off).unwrap(), vec![1, 1, 0, 0, -1]);
        assert!(ring_ccw(&xy[1..], &[0, 2]).is_err());
        assert!(ring_ccw(&xy, &[0, 99]).is_err());
    }
}
