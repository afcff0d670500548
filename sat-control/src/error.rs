//! The crate's one error type.

use core::fmt;

/// Everything that can go wrong in this crate.
///
/// Parameter errors come from constructors and setters and name the offending field; the
/// others come from the few fallible per-sample calls, which leave the state unchanged when
/// they fail.
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A parameter that must be strictly positive is zero or negative.
    NonPositive(&'static str),
    /// A parameter that must not be negative is negative.
    Negative(&'static str),
    /// A parameter is NaN or infinite, or a derived coefficient overflowed.
    NonFinite(&'static str),
    /// A parameter lies outside its documented range (for example `h_s` outside `(0, 1]`),
    /// or is finite in `f64` but cannot be held by the float type `T` (it overflows `T`, or
    /// a divisor flushes to zero in it).
    OutOfRange(&'static str),
    /// A lower limit is not below its upper limit.
    EmptyRange(&'static str),
    /// A nominal input matrix (the inertia `M0`) is singular or too badly conditioned to
    /// invert in `f64`.
    Singular(&'static str),
    /// A polynomial that must be Hurwitz (for example `s² + kd·s + kp`) is not.
    NotHurwitz(&'static str),
    /// The sampled cascaded loop would be unstable: `(m0/m)·β2 ≥ 2` (`observer-math` §4.2).
    SampledLoopUnstable,
    /// A sample (measurement, reference, applied input) was NaN or infinite; it was ignored.
    NonFiniteInput,
    /// A sample (measurement, applied input, reset value) was finite but outside the stated
    /// range of the controller (`input_limit`, `applied_range`): the arithmetic could not
    /// carry it with margin, so it was refused like NaN and nothing changed. Names the input.
    InputOutOfRange(&'static str),
    /// The observer refused a call; its state is unchanged.
    Observer(ehgo::Error),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NonPositive(name) => write!(f, "parameter `{name}` must be strictly positive"),
            Error::Negative(name) => write!(f, "parameter `{name}` must not be negative"),
            Error::NonFinite(name) => write!(f, "parameter `{name}` must be finite"),
            Error::OutOfRange(name) => write!(f, "parameter `{name}` is outside its valid range"),
            Error::EmptyRange(name) => {
                write!(
                    f,
                    "limits `{name}`: the lower limit must be below the upper one"
                )
            }
            Error::Singular(name) => write!(f, "matrix `{name}` is singular"),
            Error::NotHurwitz(name) => write!(f, "`{name}` is not Hurwitz"),
            Error::SampledLoopUnstable => write!(
                f,
                "the sampled cascaded loop needs (m0/m)·β2 < 2; raise ε or shorten the sampling period"
            ),
            Error::NonFiniteInput => write!(f, "input is not finite; ignored"),
            Error::InputOutOfRange(name) => {
                write!(
                    f,
                    "input `{name}` is outside the controller's stated range; ignored"
                )
            }
            Error::Observer(e) => write!(f, "observer: {e}"),
        }
    }
}

impl core::error::Error for Error {}

impl From<ehgo::Error> for Error {
    fn from(e: ehgo::Error) -> Self {
        Error::Observer(e)
    }
}
