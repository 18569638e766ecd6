//! Numbers as text, written in place into a growing buffer (the OBJ writer's numbers).
//!
//! * [`push_fixed`]: a float with a fixed number of decimals, digit for digit what C's
//!   (and Python's) `%.Nf` prints: the exact binary value (`m 2^e`, scaled by `10^N` in
//!   128-bit integers) correctly rounded, ties to even, `-` on negative values (also when
//!   they round to zero, `-0.000000`).
//! * [`Cursor`]: the buffer and write position the kernels write lines at, and the
//!   decimal integers (`itoa`-like, two digits a step).

/// The largest number of decimals [`push_fixed`] takes.
pub const MAX_DECIMALS: usize = 17;

/// Two decimal digits per number `0..100`.
const PAIRS: &[u8; 200] = b"0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// `5^d` for `d <= MAX_DECIMALS`.
const POW5: [u128; MAX_DECIMALS + 1] = {
    let mut p = [1u128; MAX_DECIMALS + 1];
    let mut i = 1;
    while i <= MAX_DECIMALS {
        p[i] = p[i - 1] * 5;
        i += 1;
    }
    p
};

/// `10^d` for `d <= MAX_DECIMALS`.
const POW10: [u64; MAX_DECIMALS + 1] = {
    let mut p = [1u64; MAX_DECIMALS + 1];
    let mut i = 1;
    while i <= MAX_DECIMALS {
        p[i] = p[i - 1] * 10;
        i += 1;
    }
    p
};

/// A write position in a buffer that grows (zero-filled) when a piece needs more room
/// than is left: the pieces are written in place, without a capacity check per byte.
pub(crate) struct Cursor<'b> {
    /// The buffer (its length is the room made so far).
    pub(crate) buf: &'b mut Vec<u8>,
    /// Bytes written.
    pub(crate) pos: usize,
}

impl Cursor<'_> {
    /// Make room for `n` more bytes.
    #[inline(always)]
    pub(crate) fn room(&mut self, n: usize) {
        if self.pos + n > self.buf.len() {
            self.buf.resize((self.pos + n).max(2 * self.buf.len()), 0);
        }
    }

    /// Write one byte (room made before).
    #[inline(always)]
    pub(crate) fn byte(&mut self, b: u8) {
        self.buf[self.pos] = b;
        self.pos += 1;
    }

    /// Write bytes, making room for them.
    #[inline(always)]
    pub(crate) fn bytes(&mut self, s: &[u8]) {
        self.room(s.len());
        self.buf[self.pos..self.pos + s.len()].copy_from_slice(s);
        self.pos += s.len();
    }

    /// Write the decimal digits of `n` (room for 20 made before).
    #[inline(always)]
    pub(crate) fn int(&mut self, n: u64) {
        let len = dec_len(n);
        self.pos += len;
        let mut end = self.pos;
        let mut n = n;
        let buf = &mut self.buf[..];
        while n >= 100 {
            let r = (n % 100) as usize;
            n /= 100;
            end -= 2;
            buf[end..end + 2].copy_from_slice(&PAIRS[2 * r..2 * r + 2]);
        }
        if n >= 10 {
            buf[end - 2..end].copy_from_slice(&PAIRS[2 * n as usize..2 * n as usize + 2]);
        } else {
            buf[end - 1] = b'0' + n as u8;
        }
    }
}

/// The number of decimal digits of `n` (1 for 0).
#[inline(always)]
fn dec_len(n: u64) -> usize {
    if n < 10 {
        return 1;
    }
    let t = (((64 - n.leading_zeros()) * 1233) >> 12) as usize; // floor(log10(2^bits)) or 1 more
    t + usize::from(n >= POW10_ALL[t])
}

/// `10^d` for `d < 20`.
const POW10_ALL: [u64; 20] = {
    let mut p = [1u64; 20];
    let mut i = 1;
    while i < 20 {
        p[i] = p[i - 1] * 10;
        i += 1;
    }
    p
};

/// `|x| 10^D` rounded to an integer, ties to even, from the exact binary value of `x`
/// (`x = m 2^e`, so `|x| 10^D = m 5^D 2^(e + D)`, exact in 128 bits); None when that is
/// `10^19` or more.
#[inline(always)]
fn scaled<const D: usize>(x: f64) -> Option<u64> {
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    let (m, e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), exp - 1075)
    };
    if x.abs() * POW10[D] as f64 >= 1e19 {
        return None;
    }
    let big = u128::from(m) * POW5[D]; // < 2^53 * 5^17 < 2^93
    let s = -(e + D as i32); // value = big * 2^-s
    if s <= 0 {
        return Some((big << -s) as u64); // < 10^19 * (1 + 2^-52): fits
    }
    if s >= 100 {
        return Some(0); // big < 2^93 <= half of 2^s: rounds to 0
    }
    let n = (big >> s) as u64;
    let rest = big & ((1u128 << s) - 1);
    let half = 1u128 << (s - 1);
    Some(n + u64::from(rest > half || (rest == half && n & 1 == 1)))
}

/// Write `x` with `D` decimals, digit for digit C's `%.{D}f` (`x` finite; room for 40
/// bytes made before: more for the rare numbers of 19 digits or more, which make their
/// own).
#[inline(always)]
pub(crate) fn fixed_d<const D: usize>(out: &mut Cursor<'_>, x: f64) {
    let Some(n) = scaled::<D>(x) else {
        let text = format!("{x:.D$}"); // std's formatting is exact, ties to even
        out.bytes(text.as_bytes());
        return;
    };
    if x.is_sign_negative() {
        out.byte(b'-');
    }
    out.int(n / POW10[D]);
    if D > 0 {
        out.byte(b'.');
        out.pos += D;
        let (buf, mut end) = (&mut out.buf[..], out.pos);
        let mut f = n % POW10[D];
        let mut left = D;
        while left >= 2 {
            let r = (f % 100) as usize;
            f /= 100;
            end -= 2;
            buf[end..end + 2].copy_from_slice(&PAIRS[2 * r..2 * r + 2]);
            left -= 2;
        }
        if left == 1 {
            buf[end - 1] = b'0' + f as u8;
        }
    }
}

/// Calls `$f::<D>($args)` with the const `D` equal to the runtime `$d` (`<= 17`).
macro_rules! with_decimals {
    ($d:expr, $f:ident ( $($a:expr),* )) => {
        match $d {
            0 => $f::<0>($($a),*), 1 => $f::<1>($($a),*), 2 => $f::<2>($($a),*),
            3 => $f::<3>($($a),*), 4 => $f::<4>($($a),*), 5 => $f::<5>($($a),*),
            6 => $f::<6>($($a),*), 7 => $f::<7>($($a),*), 8 => $f::<8>($($a),*),
            9 => $f::<9>($($a),*), 10 => $f::<10>($($a),*), 11 => $f::<11>($($a),*),
            12 => $f::<12>($($a),*), 13 => $f::<13>($($a),*), 14 => $f::<14>($($a),*),
            15 => $f::<15>($($a),*), 16 => $f::<16>($($a),*), _ => $f::<17>($($a),*),
        }
    };
}

pub(crate) use with_decimals;

/// Append finite `x` with `decimals` (at most [`MAX_DECIMALS`]) decimals: C's
/// `%.{decimals}f`, digit for digit.
///
/// # Examples
/// ```
/// let mut out = Vec::new();
/// pgcad_core::decimal::push_fixed(&mut out, 2.675, 2); // 2.67499999999999982236431605997495353221893310546875
/// out.push(b' ');
/// pgcad_core::decimal::push_fixed(&mut out, -1e-9, 3);
/// assert_eq!(out, b"2.67 -0.000");
/// ```
pub fn push_fixed(out: &mut Vec<u8>, x: f64, decimals: usize) {
    let pos = out.len();
    let mut c = Cursor { buf: out, pos };
    c.room(40);
    with_decimals!(decimals.min(MAX_DECIMALS), fixed_d(&mut c, x));
    let end = c.pos;
    out.truncate(end);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed(x: f64, d: usize) -> String {
        let mut o = Vec::new();
        push_fixed(&mut o, x, d);
        String::from_utf8(o).unwrap()
    }

    #[test]
    fn fixed_matches_c_printf() {
        // exact binary values: 0.125 is a tie (to even), 0.1 is below 0.1, 2.675 below
        for (x, d, want) in [
            (0.125, 2, "0.12"),
            (0.375, 2, "0.38"),
            (2.675, 2, "2.67"),
            (1.005, 2, "1.00"),
            (0.5, 0, "0"),
            (1.5, 0, "2"),
            (2.5, 0, "2"),
            (-0.0, 3, "-0.000"),
            (0.0, 0, "0"),
            (-1e-9, 6, "-0.000000"),
            (5e-324, 17, "0.00000000000000000"),
            (123456.7890125, 6, "123456.789012"),
            (999.9999995, 6, "999.999999"),
            (9.9999999, 6, "10.000000"),
            (4_400_000.123_456_7, 6, "4400000.123457"),
            (1e20, 2, "100000000000000000000.00"),
            (1.8e19, 0, "18000000000000000000"),
            (-7.0, 0, "-7"),
            (0.05, 1, "0.1"), // 0.05000000000000000277
            (0.25, 1, "0.2"),
        ] {
            assert_eq!(fixed(x, d), want, "{x} with {d} decimals");
        }
    }

    #[test]
    fn fixed_agrees_with_std_exact_formatting() {
        // std's `{:.N}` is exact (round half to even) too
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..200_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let x = f64::from_bits(s);
            if !x.is_finite() {
                continue;
            }
            let d = (s % 18) as usize;
            for x in [x, x % 1e7, x % 1.0, (x % 1e3) * 1e-6] {
                assert_eq!(fixed(x, d), format!("{x:.d$}"), "{x:e} with {d}");
            }
            let y = (s % 20_000_000) as f64 / 1024.0 - 9765.625; // ties at few decimals
            for d in 0..=6 {
                assert_eq!(fixed(y, d), format!("{y:.d$}"), "{y}");
            }
        }
    }

    proptest::proptest! {
        #[test]
        fn fixed_is_std_exact(x in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL
                              | proptest::num::f64::ZERO, d in 0usize..=17) {
            proptest::prop_assert_eq!(fixed(x, d), format!("{x:.d$}"));
        }

        #[test]
        fn fixed_is_std_exact_near_halves(k in -10_000_000i64..10_000_000, e in 1u32..12,
                                          d in 0usize..=8) {
            // k / 2^e: many exact ties at d decimals
            let x = k as f64 / f64::from(1u32 << e);
            proptest::prop_assert_eq!(fixed(x, d), format!("{x:.d$}"));
        }
    }

    #[test]
    fn ints() {
        let mut many: Vec<u64> = (0..20)
            .flat_map(|d| [POW10_ALL[d] - 1, POW10_ALL[d]])
            .collect();
        many.extend([12345, u64::MAX, u64::MAX / 3]);
        for n in many {
            let mut o = Vec::new();
            let mut c = Cursor {
                buf: &mut o,
                pos: 0,
            };
            c.room(20);
            c.int(n);
            let end = c.pos;
            assert_eq!(&o[..end], n.to_string().as_bytes());
            assert_eq!(dec_len(n), n.to_string().len());
        }
    }
}
