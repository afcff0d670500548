//! The crate's range predicates and float limits: what the constructors and the hot path test
//! their numbers with, and the conversions of `f64` parameters into `T` that can fail.

use nalgebra::{RealField, Vector3};

use crate::Error;

/// Every component finite; folded with `&`, so that a caller testing several vectors at once
/// can compile the whole test to one branch.
#[inline]
pub(crate) fn finite3<T: RealField + Copy>(v: &Vector3<T>) -> bool {
    v.iter().fold(true, |ok, x| ok & x.is_finite())
}

/// `Ok(())` when every number of `values` (a scalar as `&[x]`, a vector as its slice) is
/// finite, else [`Error::NonFinite`]`(name)`.
pub(crate) fn finite<T: RealField + Copy>(values: &[T], name: &'static str) -> Result<(), Error> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite(name))
    }
}

/// `x` limited to `[lo, hi]` (`lo ≤ hi`; a NaN `x` passes through).
pub(crate) fn clamp<T: RealField + Copy>(x: T, lo: T, hi: T) -> T {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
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

/// `x` converted to `T`, refused as [`Error::OutOfRange`] when it overflows `T` or (for a
/// non-zero `x`) flushes to zero or a subnormal in it.
pub(crate) fn in_type<T: RealField + Copy>(x: f64, name: &'static str) -> Result<T, Error> {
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
