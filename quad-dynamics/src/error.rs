//! The crate's error type.

/// Errors of this crate; each names the offending field or argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Error {
    /// The value must be positive.
    NonPositive(&'static str),
    /// The value must not be negative.
    Negative(&'static str),
    /// The value must be finite.
    NonFinite(&'static str),
    /// The value is outside its admissible range.
    OutOfRange(&'static str),
    /// A lower limit is not below its upper limit (names the lower one).
    EmptyRange(&'static str),
    /// A matrix could not be inverted (e.g. M(η) at θ = ±90°).
    Singular(&'static str),
}

impl core::fmt::Display for Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NonPositive(n) => write!(f, "`{n}` must be positive"),
            Self::Negative(n) => write!(f, "`{n}` must not be negative"),
            Self::NonFinite(n) => write!(f, "`{n}` must be finite"),
            Self::OutOfRange(n) => write!(f, "`{n}` is out of range"),
            Self::EmptyRange(n) => write!(f, "`{n}` must be below its upper limit"),
            Self::Singular(n) => write!(f, "`{n}` is singular"),
        }
    }
}

impl core::error::Error for Error {}
