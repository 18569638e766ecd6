//! The error type of every entry point of `pgcad-core`.
//!
//! Each variant names the argument that is wrong (`arg`, as the bindings spell it), so
//! that the Python `ValueError` raised from it says which array to look at and where.

use std::fmt;

/// What is wrong with the arguments of a kernel (or the file it reads).
#[derive(Debug, Clone, PartialEq)]
pub enum CoreError {
    /// CSR offsets that do not start at 0, decrease, or do not end at the length of the
    /// data they index.
    Offsets {
        /// The offsets argument.
        arg: &'static str,
        /// What is wrong, with the position.
        detail: String,
    },
    /// An index outside its range.
    Index {
        /// The argument holding the index.
        arg: &'static str,
        /// Its position in the argument.
        at: usize,
        /// The index.
        value: i64,
        /// The exclusive upper bound of valid indices.
        bound: usize,
    },
    /// A coordinate or parameter that is NaN or infinite.
    NotFinite {
        /// The argument holding the value.
        arg: &'static str,
        /// Its position in the argument.
        at: usize,
    },
    /// An array of the wrong length.
    Length {
        /// The argument.
        arg: &'static str,
        /// Its length.
        len: usize,
        /// The length it must have, in words (`"3 per polygon (12)"`).
        expected: String,
    },
    /// A size or count larger than the inputs can need, or than the kernel can address.
    TooLarge {
        /// The argument.
        arg: &'static str,
        /// Its value.
        value: u64,
        /// The largest accepted value.
        limit: u64,
    },
    /// Any other invalid argument value.
    Invalid {
        /// The argument.
        arg: &'static str,
        /// What is wrong.
        detail: String,
    },
    /// A file that cannot be opened or read.
    Io {
        /// The path and what went wrong.
        detail: String,
    },
}

/// The result type of the kernels.
pub type Result<T> = std::result::Result<T, CoreError>;

impl CoreError {
    /// The argument the error is about (`"path"` for [`CoreError::Io`]).
    pub fn arg(&self) -> &'static str {
        match self {
            CoreError::Offsets { arg, .. }
            | CoreError::Index { arg, .. }
            | CoreError::NotFinite { arg, .. }
            | CoreError::Length { arg, .. }
            | CoreError::TooLarge { arg, .. }
            | CoreError::Invalid { arg, .. } => arg,
            CoreError::Io { .. } => "path",
        }
    }

    /// Shorthand for [`CoreError::Invalid`].
    pub fn invalid(arg: &'static str, detail: impl Into<String>) -> CoreError {
        CoreError::Invalid {
            arg,
            detail: detail.into(),
        }
    }

    /// Shorthand for [`CoreError::Offsets`].
    pub fn offsets(arg: &'static str, detail: impl Into<String>) -> CoreError {
        CoreError::Offsets {
            arg,
            detail: detail.into(),
        }
    }
}

impl fmt::Display for CoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CoreError::Offsets { arg, detail } => write!(f, "{arg}: {detail}"),
            CoreError::Index {
                arg,
                at,
                value,
                bound,
            } => write!(f, "{arg}[{at}] = {value} is out of range 0..{bound}"),
            CoreError::NotFinite { arg, at } => {
                write!(f, "{arg}[{at}] is not finite (NaN or infinite)")
            }
            CoreError::Length { arg, len, expected } => {
                write!(f, "{arg}: {len} values, expected {expected}")
            }
            CoreError::TooLarge { arg, value, limit } => {
                write!(
                    f,
                    "{arg}: {value} is larger than the inputs can need ({limit})"
                )
            }
            CoreError::Invalid { arg, detail } => write!(f, "{arg}: {detail}"),
            CoreError::Io { detail } => f.write_str(detail),
        }
    }
}

impl std::error::Error for CoreError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_argument() {
        let e = CoreError::Index {
            arg: "verts",
            at: 3,
            value: -1,
            bound: 8,
        };
        assert_eq!(e.to_string(), "verts[3] = -1 is out of range 0..8");
        assert_eq!(e.arg(), "verts");
        let e = CoreError::NotFinite {
            arg: "coords",
            at: 5,
        };
        assert!(e.to_string().starts_with("coords[5]"));
        let e = CoreError::TooLarge {
            arg: "bound",
            value: 1 << 40,
            limit: 10,
        };
        assert!(e.to_string().starts_with("bound: 1099511627776"));
        assert_eq!(
            CoreError::Io {
                detail: "x: gone".into()
            }
            .arg(),
            "path"
        );
        let boxed: Box<dyn std::error::Error> = Box::new(CoreError::invalid("m", "zero"));
        assert_eq!(boxed.to_string(), "m: zero");
    }
}
