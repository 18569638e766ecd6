//! Small fixed-size vector helpers (`[f64; 2]` and `[f64; 3]`), shared by every kernel.

/// Plane vectors `[x, y]`.
pub mod v2 {
    /// `a - b`.
    #[inline]
    pub fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        [a[0] - b[0], a[1] - b[1]]
    }

    /// The dot product.
    #[inline]
    pub fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
        a[0] * b[0] + a[1] * b[1]
    }

    /// The z component of the cross product (twice the signed triangle area).
    #[inline]
    pub fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
        a[0] * b[1] - a[1] * b[0]
    }

    /// The Euclidean distance of two points.
    #[inline]
    pub fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
        let d = sub(a, b);
        dot(d, d).sqrt()
    }
}

/// Space vectors `[x, y, z]`.
pub mod v3 {
    /// `a - b`.
    #[inline]
    pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }

    /// `a + b`.
    #[inline]
    pub fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
    }

    /// `s a`.
    #[inline]
    pub fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
        [a[0] * s, a[1] * s, a[2] * s]
    }

    /// The dot product.
    #[inline]
    pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }

    /// The cross product.
    #[inline]
    pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }

    /// The Euclidean length.
    #[inline]
    pub fn norm(a: [f64; 3]) -> f64 {
        dot(a, a).sqrt()
    }

    /// Point `i` of interleaved `x, y, z` coordinates.
    #[inline]
    pub fn at(pos: &[f64], i: usize) -> [f64; 3] {
        [pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]]
    }
}

#[cfg(test)]
mod tests {
    use super::{v2, v3};

    #[test]
    fn products() {
        assert_eq!(v2::cross([1.0, 0.0], [0.0, 1.0]), 1.0);
        assert_eq!(v2::dot([1.0, 2.0], [3.0, 4.0]), 11.0);
        assert_eq!(v2::dist([0.0, 0.0], [3.0, 4.0]), 5.0);
        assert_eq!(v3::cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
        assert_eq!(v3::dot([1.0, 2.0, 3.0], [1.0, 1.0, 1.0]), 6.0);
        assert_eq!(v3::norm([2.0, 3.0, 6.0]), 7.0);
        assert_eq!(
            v3::add(
                v3::sub([1.0, 1.0, 1.0], [1.0, 0.0, 0.0]),
                v3::scale([1.0; 3], 2.0)
            ),
            [2.0, 3.0, 3.0]
        );
        assert_eq!(v3::at(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0], 1), [3.0, 4.0, 5.0]);
    }
}
