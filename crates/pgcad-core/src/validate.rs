//! Checks of the flat arrays every kernel takes, shared by all entry points.
//!
//! Each kernel checks its arguments with these before it indexes anything, so a
//! malformed array is a [`CoreError`] naming the argument, never a panic, an abort on a
//! huge allocation or an endless loop. All checks are one pass over the array.

use crate::error::{CoreError, Result};

/// Check CSR offsets into `len` items: at least one entry, the first 0, non-decreasing,
/// the last `len`. Returns the number of groups (`offsets.len() - 1`).
pub fn csr(arg: &'static str, offsets: &[usize], len: usize) -> Result<usize> {
    let Some((&first, &last)) = offsets.first().zip(offsets.last()) else {
        return Err(CoreError::offsets(
            arg,
            "empty (CSR offsets have one entry more than groups, the first 0)",
        ));
    };
    if first != 0 {
        return Err(CoreError::offsets(arg, format!("starts at {first}, not 0")));
    }
    if let Some(i) = offsets.windows(2).position(|w| w[1] < w[0]) {
        return Err(CoreError::offsets(
            arg,
            format!(
                "decreases at {}: {} after {}",
                i + 1,
                offsets[i + 1],
                offsets[i]
            ),
        ));
    }
    if last != len {
        return Err(CoreError::offsets(
            arg,
            format!("ends at {last}, not at the data length {len}"),
        ));
    }
    Ok(offsets.len() - 1)
}

/// Check that every id is in `0..bound`.
pub fn indices(arg: &'static str, ids: &[i64], bound: usize) -> Result<()> {
    // one comparison per id: a negative id is a huge u64
    let b = bound as u64;
    match ids.iter().position(|&v| v as u64 >= b) {
        Some(at) => Err(CoreError::Index {
            arg,
            at,
            value: ids[at],
            bound,
        }),
        None => Ok(()),
    }
}

/// Check that every value is finite.
pub fn finite(arg: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(at) => Err(CoreError::NotFinite { arg, at }),
        None => Ok(()),
    }
}

/// Check that the points `ids` (checked to be in range) of `pos` (`dim` values per
/// point) have finite coordinates: only the points used are looked at.
pub fn finite_points(arg: &'static str, pos: &[f64], dim: usize, ids: &[i64]) -> Result<()> {
    for &v in ids {
        let p = &pos[dim * v as usize..dim * v as usize + dim];
        if let Some(k) = p.iter().position(|x| !x.is_finite()) {
            return Err(CoreError::NotFinite {
                arg,
                at: dim * v as usize + k,
            });
        }
    }
    Ok(())
}

/// Check that an array of `len` values holds whole tuples of `k`; returns their number.
pub fn tuples(arg: &'static str, len: usize, k: usize) -> Result<usize> {
    if !len.is_multiple_of(k) {
        return Err(CoreError::Length {
            arg,
            len,
            expected: format!("a multiple of {k}"),
        });
    }
    Ok(len / k)
}

/// Check that an array has `want` values (`what`: their meaning, e.g. "3 per face").
pub fn length(arg: &'static str, len: usize, want: usize, what: &str) -> Result<()> {
    if len != want {
        return Err(CoreError::Length {
            arg,
            len,
            expected: format!("{want} ({what})"),
        });
    }
    Ok(())
}

/// Check that a count fits the `u32` ids a kernel stores.
pub fn fits_u32(arg: &'static str, n: usize) -> Result<()> {
    if n > u32::MAX as usize {
        return Err(CoreError::TooLarge {
            arg,
            value: n as u64,
            limit: u64::from(u32::MAX),
        });
    }
    Ok(())
}

/// Check that a size argument is at most `limit` (what the other inputs can need).
pub fn at_most(arg: &'static str, value: usize, limit: usize) -> Result<()> {
    if value > limit {
        return Err(CoreError::TooLarge {
            arg,
            value: value as u64,
            limit: limit as u64,
        });
    }
    Ok(())
}

/// Check ring lengths `lengths` (one per ring): none negative, summing to the `corners`
/// of the points they cut (no overflow).
pub fn ring_lengths(arg: &'static str, lengths: &[i64], corners: usize) -> Result<()> {
    if let Some(r) = lengths.iter().position(|&m| m < 0) {
        return Err(CoreError::invalid(
            arg,
            format!("ring {r} has a negative length {}", lengths[r]),
        ));
    }
    let total = lengths
        .iter()
        .try_fold(0u64, |a, &m| a.checked_add(m as u64));
    if total != Some(corners as u64) {
        return Err(CoreError::invalid(
            arg,
            format!("the ring lengths do not sum to the {corners} corners"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csr_offsets() {
        assert_eq!(csr("o", &[0, 2, 2, 5], 5), Ok(3));
        assert_eq!(csr("o", &[0], 0), Ok(0));
        for (offs, len, word) in [
            (&[][..], 0, "empty"),
            (&[1, 2][..], 2, "starts at 1"),
            (&[0, 3, 2][..], 2, "decreases at 2"),
            (&[0, 2][..], 3, "ends at 2"),
            (&[0, 4][..], 3, "ends at 4"),
        ] {
            let e = csr("ring_offsets", offs, len).unwrap_err();
            assert_eq!(e.arg(), "ring_offsets");
            assert!(e.to_string().contains(word), "{e}");
        }
    }

    #[test]
    fn ids_values_and_sizes() {
        assert!(indices("v", &[0, 3, 1], 4).is_ok());
        assert_eq!(
            indices("v", &[0, -1], 4),
            Err(CoreError::Index {
                arg: "v",
                at: 1,
                value: -1,
                bound: 4
            })
        );
        assert!(indices("v", &[4], 4).is_err());
        assert!(indices("v", &[0], 0).is_err());
        assert!(finite("c", &[0.0, 1e300]).is_ok());
        assert_eq!(
            finite("c", &[0.0, f64::NAN]),
            Err(CoreError::NotFinite { arg: "c", at: 1 })
        );
        assert!(finite("c", &[f64::NEG_INFINITY]).is_err());
        let pos = [0.0, 0.0, 1.0, f64::INFINITY];
        assert!(finite_points("pos", &pos, 2, &[0, 0]).is_ok());
        assert_eq!(
            finite_points("pos", &pos, 2, &[0, 1]),
            Err(CoreError::NotFinite { arg: "pos", at: 3 })
        );
        assert_eq!(tuples("p", 9, 3), Ok(3));
        assert!(tuples("p", 8, 3).is_err());
        assert!(length("n", 6, 6, "3 per face").is_ok());
        assert!(length("n", 5, 6, "3 per face")
            .unwrap_err()
            .to_string()
            .contains("3 per face"));
        assert!(fits_u32("n", 1 << 20).is_ok());
        assert!(fits_u32("n", 1 << 33).is_err());
        assert!(at_most("bound", 10, 10).is_ok());
        assert!(at_most("bound", 11, 10).is_err());
    }
}
