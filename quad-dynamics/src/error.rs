//! The crate's error type and the conversions of f64 parameters into `T` that can fail.

/// Errors of this crate; each names the offending field or argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
    WrongOrder(&'static str),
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
            Self::WrongOrder(n) => write!(f, "`{n}` must be below its upper limit"),
            Self::Singular(n) => write!(f, "`{n}` is singular"),
        }
    }
}

impl core::error::Error for Error {}

/// The largest finite value of `T` and its machine epsilon, in `f64` (for the range
/// derivations done once at construction).
pub(crate) fn float_limits<T: nalgebra::RealField + Copy>() -> (f64, f64) {
    let max = T::max_value()
        .and_then(|m| m.to_subset())
        .unwrap_or(f64::from(f32::MAX));
    let eps = T::default_epsilon()
        .to_subset()
        .unwrap_or(f64::from(f32::EPSILON));
    (max, eps)
}

/// `x` converted to `T`, refused as [`Error::OutOfRange`] when it overflows `T` or (for a
/// non-zero `x`) flushes to zero or a subnormal in it.
pub(crate) fn in_type<T: nalgebra::RealField + Copy>(
    x: f64,
    name: &'static str,
) -> Result<T, Error> {
    let t: T = nalgebra::convert(x);
    let (_, eps) = float_limits::<T>();
    // The smallest normal of f32 is 1.18e-38; of f64 2.2e-308. A value below
    // `min_positive` is a subnormal or zero.
    let min_normal = if eps > 1e-10 {
        f64::from(f32::MIN_POSITIVE)
    } else {
        f64::MIN_POSITIVE
    };
    if !t.is_finite() || (x != 0.0 && x.abs() < min_normal) {
        return Err(Error::OutOfRange(name));
    }
    Ok(t)
}
