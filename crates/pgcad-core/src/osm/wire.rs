//! The protobuf wire format as the PBF reader ([`super::pbf`]) reads it: a cursor over
//! the fields of a message ([`Wire`]), varints decoded a word at a time, and the packed
//! repeated scalars of OSM's messages.

/// What is wrong with a file (a message for [`crate::error::CoreError::Io`]).
#[derive(Debug)]
pub(super) struct PbfError(pub String);

pub(super) type Res<T> = std::result::Result<T, PbfError>;

pub(super) fn bad<T>(what: &str) -> Res<T> {
    Err(PbfError(what.to_owned()))
}

/// One field's value: a varint, or the bytes of a length-delimited field (fixed-size
/// values are skipped: no message read here has one).
pub(super) enum Value<'a> {
    Varint(u64),
    Bytes(&'a [u8]),
    Fixed,
}

/// A cursor over the fields of one protobuf message.
pub(super) struct Wire<'a> {
    buf: &'a [u8],
    pub(super) pos: usize,
}

impl<'a> Wire<'a> {
    pub(super) fn new(buf: &'a [u8]) -> Self {
        Self { buf, pos: 0 }
    }

    /// The next varint: up to 8 bytes decoded from one word (every varint of a block
    /// but the rare 9- and 10-byte ones, when 8 bytes are left), else byte by byte
    /// ([`Self::varint_bytes`], which also says what is wrong with a damaged one).
    #[inline]
    pub(super) fn varint(&mut self) -> Res<u64> {
        let rest = &self.buf[self.pos.min(self.buf.len())..];
        let Some(w) = rest.get(..8) else {
            // (the last bytes of a message: a small packed list is all of them)
            return self.varint_bytes();
        };
        let word = u64::from_le_bytes(w.try_into().expect("8 bytes"));
        let stops = !word & 0x8080_8080_8080_8080;
        if stops == 0 {
            return self.varint_bytes();
        }
        let n = stops.trailing_zeros() / 8 + 1; // its length in bytes, 1..=8
        let low = if n == 8 {
            word
        } else {
            word & ((1u64 << (8 * n)) - 1)
        };
        self.pos += n as usize;
        Ok(compact_varint(low))
    }

    /// [`Self::varint`] byte by byte.
    #[inline]
    pub(super) fn varint_bytes(&mut self) -> Res<u64> {
        let mut v = 0u64;
        let mut shift = 0u32;
        loop {
            let Some(&b) = self.buf.get(self.pos) else {
                return bad("truncated varint");
            };
            self.pos += 1;
            v |= u64::from(b & 0x7f) << shift;
            if b < 0x80 {
                return Ok(v);
            }
            shift += 7;
            if shift > 63 {
                return bad("varint longer than 10 bytes");
            }
        }
    }

    pub(super) fn take(&mut self, n: usize) -> Res<&'a [u8]> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.buf.len());
        let Some(end) = end else {
            return bad("truncated field");
        };
        let s = &self.buf[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    /// The next field `(number, value)`, None at the end of the message.
    #[inline]
    pub(super) fn field(&mut self) -> Res<Option<(u64, Value<'a>)>> {
        if self.pos >= self.buf.len() {
            return Ok(None);
        }
        let key = self.varint()?;
        let value = match key & 7 {
            0 => Value::Varint(self.varint()?),
            1 => {
                self.take(8)?;
                Value::Fixed
            }
            2 => {
                let n = usize::try_from(self.varint()?).unwrap_or(usize::MAX);
                Value::Bytes(self.take(n)?)
            }
            5 => {
                self.take(4)?;
                Value::Fixed
            }
            _ => return bad("unsupported protobuf wire type"),
        };
        Ok(Some((key >> 3, value)))
    }
}

/// The value of the varint bytes of `w` (least significant first, at most 8, the
/// bytes after the last zeroed): their 7-bit groups joined, a pair, a quad, then all.
#[inline]
pub(super) fn compact_varint(w: u64) -> u64 {
    let v = w & 0x7f7f_7f7f_7f7f_7f7f;
    let v = ((v & 0x7f00_7f00_7f00_7f00) >> 1) | (v & 0x007f_007f_007f_007f);
    let v = ((v & 0x3fff_0000_3fff_0000) >> 2) | (v & 0x0000_3fff_0000_3fff);
    ((v & 0x0fff_ffff_0000_0000) >> 4) | (v & 0x0000_0000_0fff_ffff)
}

/// Call `f` with each varint of a repeated scalar field's occurrence (packed, or one).
#[inline]
pub(super) fn each_varint(v: &Value<'_>, mut f: impl FnMut(u64)) -> Res<()> {
    match v {
        Value::Varint(x) => f(*x),
        Value::Bytes(b) => {
            let mut w = Wire::new(b);
            while w.pos < b.len() {
                f(w.varint()?);
            }
        }
        Value::Fixed => return bad("a repeated varint field of fixed size"),
    }
    Ok(())
}

pub(super) fn varint_of(v: &Value<'_>) -> Res<u64> {
    match v {
        Value::Varint(x) => Ok(*x),
        _ => bad("a varint field of another wire type"),
    }
}

pub(super) fn bytes_of<'a>(v: &Value<'a>) -> Res<&'a [u8]> {
    match v {
        Value::Bytes(b) => Ok(b),
        _ => bad("a message field of another wire type"),
    }
}

#[inline]
pub(super) fn zigzag(v: u64) -> i64 {
    ((v >> 1) as i64) ^ -((v & 1) as i64)
}

/// Append the delta-coded `sint64` values of `v` to `out`, continuing from its last.
pub(super) fn push_deltas(v: &Value<'_>, out: &mut Vec<i64>) -> Res<()> {
    let mut cur = out.last().copied().unwrap_or(0);
    each_varint(v, |d| {
        cur = cur.wrapping_add(zigzag(d));
        out.push(cur);
    })
}

/// Append the plain `sint64` values of `v` to `out` (deltas decoded later).
pub(super) fn push_sint(v: &Value<'_>, out: &mut Vec<i64>) -> Res<()> {
    each_varint(v, |d| out.push(zigzag(d)))
}

pub(super) fn push_u32(v: &Value<'_>, out: &mut Vec<u32>) -> Res<()> {
    each_varint(v, |d| out.push(d as u32)) // protobuf's uint32: the low 32 bits
}

#[cfg(test)]
mod tests {
    use super::*;

    fn varint(mut v: u64) -> Vec<u8> {
        let mut out = Vec::new();
        loop {
            let b = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                out.push(b);
                return out;
            }
            out.push(b | 0x80);
        }
    }

    proptest::proptest! {
        /// The word-at-a-time varint reads what the byte-by-byte one reads, value,
        /// length and error, at any place of any bytes (cut varints and 9- to 11-byte
        /// ones included).
        #[test]
        fn varints_read_as_byte_by_byte(
            bytes in proptest::collection::vec(
                proptest::prop_oneof![0u8..0x80, 0x80u8..=0xff], 0..40
            ),
        ) {
            let (mut fast, mut slow) = (Wire::new(&bytes), Wire::new(&bytes));
            loop {
                let (a, b) = (fast.varint(), slow.varint_bytes());
                proptest::prop_assert_eq!(fast.pos, slow.pos);
                match (a, b) {
                    (Ok(x), Ok(y)) => proptest::prop_assert_eq!(x, y),
                    (Err(x), Err(y)) => {
                        proptest::prop_assert_eq!(x.0, y.0);
                        break;
                    }
                    (a, b) => proptest::prop_assert!(false, "{:?} {:?}", a.ok(), b.ok()),
                }
                if fast.pos == bytes.len() {
                    break;
                }
            }
        }
    }

    #[test]
    fn varint_lengths_and_values() {
        for v in [
            0,
            1,
            127,
            128,
            300,
            1 << 35,
            (1 << 56) - 1,
            1 << 56,
            u64::MAX,
        ] {
            let b = varint(v);
            let mut w = Wire::new(&b);
            assert_eq!(w.varint().unwrap(), v);
            assert_eq!(w.pos, b.len());
            // cut by the end of the message
            let mut w = Wire::new(&b[..b.len() - 1]);
            assert!(w.varint().is_err());
        }
    }
}
