//! The crate's one error type.

use core::fmt;

/// Everything that can go wrong in this crate.
///
/// Parameter errors come from constructors (they name the offending parameter); the
/// sample errors come from [`Observer::observe`](crate::Observer::observe) and
/// [`Observer::propagate`](crate::Observer::propagate), which leave the observer's state
/// exactly as it was when they fail.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// A parameter that must be strictly positive is zero or negative.
    NonPositive(&'static str),
    /// A parameter is NaN or infinite, or a derived coefficient overflowed.
    NonFinite(&'static str),
    /// A parameter that must be non-zero (an input gain `b0`) is zero.
    Zero(&'static str),
    /// The nominal input matrix (for example the inertia `M0`) is singular.
    Singular(&'static str),
    /// Forward Euler would diverge: `h·l/ε ≥ 2` for a high-gain stage, or a pole of the
    /// discretised standard EHGO lies on or outside the unit circle.
    UnstableDiscretization(&'static str),
    /// The standard EHGO's `s³ + α1 s² + α2 s + α3` is not Hurwitz.
    NotHurwitz(&'static str),
    /// The requested plant-to-nominal input-gain ratio `r_max` would destabilise the
    /// sampled cascaded loop: `r_max·β2 ≥ 2` (`observer-math` §4.2).
    GainRatioTooLarge,
    /// A measurement contained NaN or ±∞; the sample was ignored.
    NonFiniteMeasurement,
    /// An applied input (or known acceleration) contained NaN or ±∞; it was ignored.
    NonFiniteInput,
    /// The update would have overflowed the state (a finite but absurd sample, such as
    /// 1e38 in `f32`); the sample was ignored.
    Overflow,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NonPositive(name) => write!(f, "parameter `{name}` must be strictly positive"),
            Error::NonFinite(name) => write!(f, "parameter `{name}` must be finite"),
            Error::Zero(name) => write!(f, "parameter `{name}` must be non-zero"),
            Error::Singular(name) => write!(f, "matrix `{name}` is singular"),
            Error::UnstableDiscretization(name) => write!(
                f,
                "forward Euler is unstable for `{name}` (h·l/ε ≥ 2 or a pole outside the unit circle); \
                 use the matched-pole discretisation or a shorter sampling period"
            ),
            Error::NotHurwitz(name) => write!(f, "`{name}` is not Hurwitz"),
            Error::GainRatioTooLarge => write!(
                f,
                "the sampled cascaded loop tolerates input-gain ratios only below 2/β2; \
                 lower `max_gain_ratio` or raise ε"
            ),
            Error::NonFiniteMeasurement => write!(f, "measurement is not finite; sample ignored"),
            Error::NonFiniteInput => write!(f, "input is not finite; sample ignored"),
            Error::Overflow => write!(
                f,
                "update would overflow the observer state; sample ignored"
            ),
        }
    }
}

impl core::error::Error for Error {}
