//! One level of a mixed sub-shape expansion in one pass: items that are already of
//! the wanted type stay, items one level up are replaced by their CSR row, the others
//! are dropped, in input order (`pgcad.measure.expand`'s mixed selections).

use crate::buffers;
use crate::csr::row;
use crate::error::{CoreError, Result};
use crate::validate;

/// Keep the item itself.
pub const KEEP: i64 = 1;
/// Replace the item by its row of (`offsets`, `values`).
pub const CHILDREN: i64 = 2;

/// Expand `items` one level: per item, by `mode`, nothing (0), the item itself
/// ([`KEEP`]) or the values of its row of the CSR array (`offsets`, `values`)
/// ([`CHILDREN`]). Returns the values and, per value, the position of its item.
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument when `mode` is not one
/// per item or holds another code, an expanded item is out of range, or its row's
/// offsets are malformed.
pub fn expand_level(
    offsets: &[i64],
    values: &[i64],
    items: &[i64],
    mode: &[i64],
) -> Result<(Vec<i64>, Vec<i64>)> {
    validate::length("mode", mode.len(), items.len(), "one per item")?;
    let mut total = 0usize;
    for (at, (&it, &m)) in items.iter().zip(mode).enumerate() {
        total += match m {
            0 => 0,
            KEEP => 1,
            CHILDREN => {
                let (a, b) = row(("items", "offsets"), offsets, values.len(), it, at)?;
                b - a
            }
            _ => {
                return Err(CoreError::Invalid {
                    arg: "mode",
                    detail: format!("mode[{at}] = {m}: expected 0, 1 or 2"),
                })
            }
        };
    }
    let mut out: Vec<i64> = buffers::with_capacity(total);
    let mut owner: Vec<i64> = buffers::with_capacity(total);
    for (at, (&it, &m)) in items.iter().zip(mode).enumerate() {
        if m == KEEP {
            out.push(it);
            owner.push(at as i64);
        } else if m == CHILDREN {
            // checked in the first pass
            let (a, b) = (
                offsets[it as usize] as usize,
                offsets[it as usize + 1] as usize,
            );
            out.extend_from_slice(&values[a..b]);
            owner.extend(std::iter::repeat_n(at as i64, b - a));
        }
    }
    Ok((out, owner))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_expands_and_drops_in_order() {
        let offsets = [0, 2, 5];
        let values = [10, 11, 20, 21, 22];
        let (v, o) = expand_level(&offsets, &values, &[7, 1, 3, 0], &[1, 2, 0, 2]).unwrap();
        assert_eq!(v, vec![7, 20, 21, 22, 10, 11]);
        assert_eq!(o, vec![0, 1, 1, 1, 3, 3]);
    }

    #[test]
    fn bad_arguments_are_errors() {
        let (offsets, values) = ([0, 2, 5], [10, 11, 20, 21, 22]);
        assert!(expand_level(&offsets, &values, &[2], &[2]).is_err());
        assert!(expand_level(&offsets, &values, &[0], &[3]).is_err());
        assert!(expand_level(&offsets, &values, &[0], &[]).is_err());
        assert!(expand_level(&[0, 9], &values, &[0], &[2]).is_err());
    }
}
