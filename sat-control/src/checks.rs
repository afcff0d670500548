//! The crate's one path from a parameter in `f64` to a coefficient in `T`, and its range
//! predicates: the hot paths' one range check of an input ([`within`], [`within3`]) and the
//! error naming what failed it ([`refusal`]).
//!
//! Every constructor checks its parameters here, once: a value that is NaN or ±∞ in `f64`
//! is [`Error::NonFinite`]; one of the wrong sign is [`Error::NonPositive`] or
//! [`Error::Negative`]; and one that is fine in `f64` but that `T` cannot hold (it
//! overflows `T`, or a divisor flushes to zero or has a reciprocal that overflows, such as
//! `1e-46` or `1e39` in `f32`) is [`Error::OutOfRange`]. All of them name the parameter.

use nalgebra::{RealField, SVector, convert};

use crate::Error;

/// `value` if finite.
pub(crate) fn finite(value: f64, name: &'static str) -> Result<f64, Error> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite(name))
    }
}

/// `value` if finite and strictly positive.
pub(crate) fn positive(value: f64, name: &'static str) -> Result<f64, Error> {
    if finite(value, name)? > 0.0 {
        Ok(value)
    } else {
        Err(Error::NonPositive(name))
    }
}

/// `value` if finite and not negative.
pub(crate) fn non_negative(value: f64, name: &'static str) -> Result<f64, Error> {
    if finite(value, name)? >= 0.0 {
        Ok(value)
    } else {
        Err(Error::Negative(name))
    }
}

/// A finite `value` in `T`; [`Error::OutOfRange`] when it overflows `T`.
pub(crate) fn scalar<T: RealField + Copy>(value: f64, name: &'static str) -> Result<T, Error> {
    let t: T = convert(finite(value, name)?);
    if t.is_finite() {
        Ok(t)
    } else {
        Err(Error::OutOfRange(name))
    }
}

/// A positive `value` in `T` that can be divided by: [`Error::OutOfRange`] when it
/// overflows `T`, flushes to zero in it, or has a reciprocal that overflows it.
pub(crate) fn divisor<T: RealField + Copy>(value: f64, name: &'static str) -> Result<T, Error> {
    invertible(scalar(positive(value, name)?, name)?, name)
}

/// A finite value already in `T` that can be divided by: positive, with a finite
/// reciprocal (zero and subnormals too small to invert fail); else [`Error::OutOfRange`].
pub(crate) fn invertible<T: RealField + Copy>(t: T, name: &'static str) -> Result<T, Error> {
    if (T::one() / t).is_finite() && t > T::zero() {
        Ok(t)
    } else {
        Err(Error::OutOfRange(name))
    }
}

/// Every component through `check` (one of the above), or the first refusal.
pub(crate) fn vector<T: RealField + Copy, const N: usize>(
    values: &[f64; N],
    name: &'static str,
    check: fn(f64, &'static str) -> Result<T, Error>,
) -> Result<SVector<T, N>, Error> {
    let mut out = SVector::<T, N>::zeros();
    for (o, &v) in out.iter_mut().zip(values.iter()) {
        *o = check(v, name)?;
    }
    Ok(out)
}

/// The largest finite value of `T` and its machine epsilon, in `f64` (for the range
/// derivations done once at construction).
pub(crate) fn float_limits<T: RealField + Copy>() -> (f64, f64) {
    let max = T::max_value()
        .and_then(|m| m.to_subset())
        .unwrap_or(f64::from(f32::MAX));
    let eps = T::default_epsilon()
        .to_subset()
        .unwrap_or(f64::from(f32::EPSILON));
    (max, eps)
}

/// `true` when every component lies in `[−limit, limit]`: the one range check of a hot path
/// (NaN compares false, so NaN and `±∞` fail it as well).
#[inline]
pub(crate) fn within<T: RealField + Copy, const N: usize>(v: &SVector<T, N>, limit: T) -> bool {
    // `&`, not `&&`: one branch for all channels, not one per channel.
    v.iter().fold(true, |ok, x| ok & (x.abs() <= limit))
}

/// Why `v` failed [`within`]: [`Error::NonFiniteInput`] for NaN/`±∞`, else
/// [`Error::InputOutOfRange`] naming it. Only called off the hot path, after a refusal.
pub(crate) fn refusal<T: RealField + Copy, const N: usize>(
    v: &SVector<T, N>,
    name: &'static str,
) -> Error {
    if v.iter().all(|x| x.is_finite()) {
        Error::InputOutOfRange(name)
    } else {
        Error::NonFiniteInput
    }
}

/// `true` when every component of the three vectors lies in `[−limit, limit]` (NaN fails):
/// the range check of a reference (position, velocity, acceleration) as one fold with one
/// branch (three [`within`]s compile to a branch each).
#[inline]
pub(crate) fn within3<T: RealField + Copy, const N: usize>(
    a: &SVector<T, N>,
    b: &SVector<T, N>,
    c: &SVector<T, N>,
    limit: T,
) -> bool {
    (0..N).fold(true, |ok, i| {
        ok & (a[i].abs() <= limit) & (b[i].abs() <= limit) & (c[i].abs() <= limit)
    })
}
