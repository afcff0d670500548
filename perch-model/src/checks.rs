//! The crate's one set of input and parameter checks, the ranges they check against, and its
//! one `f64 → T` conversion.
//!
//! Every check takes the value first and its name second, and refuses with the crate's
//! [`Error`] naming it: NaN or ±∞ is [`Error::NonFinite`], the wrong sign
//! [`Error::NonPositive`] or [`Error::Negative`], and a value beyond its stated range (or one
//! that `T` cannot carry) [`Error::OutOfRange`]. The checks are generic over the scalar, so
//! the parameters (in `f64`) and the laws' inputs (in `T`) go through the same code.

use nalgebra::{RealField, SVector, Vector3};

use crate::Error;

/// Largest accepted deviation of the attitude quaternion's squared norm from 1 in
/// [`RelativeKinematics::validate`](crate::RelativeKinematics::validate).
pub const ATTITUDE_NORM_TOLERANCE: f64 = 1e-3;

/// Largest magnitude accepted for a component of a force \[N\] or moment \[N·m\] applied to
/// the tip ([`PerchBody::derivative`](crate::PerchBody::derivative),
/// [`PerchBody::pose`](crate::PerchBody::pose), [`TipPose::to_world`](crate::TipPose::to_world)).
pub const MAX_TIP_LOAD: f64 = 1.0e12;

/// Largest magnitude accepted for a component of a position \[m\], velocity \[m/s\] or angular
/// velocity \[rad/s\] in [`RelativeKinematics`](crate::RelativeKinematics).
pub const MAX_KINEMATIC: f64 = 1.0e6;

/// `x` if finite.
pub(crate) fn finite<T: RealField + Copy>(x: T, name: &'static str) -> Result<T, Error> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::NonFinite(name))
    }
}

/// `x` if finite and strictly positive.
pub(crate) fn positive<T: RealField + Copy>(x: T, name: &'static str) -> Result<T, Error> {
    if finite(x, name)? > T::zero() {
        Ok(x)
    } else {
        Err(Error::NonPositive(name))
    }
}

/// `x` if finite, strictly positive and at most `max`: [`Error::NonFinite`],
/// [`Error::NonPositive`] or [`Error::OutOfRange`] naming it, in that order.
pub(crate) fn positive_at_most<T: RealField + Copy>(
    x: T,
    max: f64,
    name: &'static str,
) -> Result<T, Error> {
    if positive(x, name)? <= conv(max) {
        Ok(x)
    } else {
        Err(Error::OutOfRange(name))
    }
}

/// `x` if finite and not negative.
pub(crate) fn non_negative<T: RealField + Copy>(x: T, name: &'static str) -> Result<T, Error> {
    if finite(x, name)? >= T::zero() {
        Ok(x)
    } else {
        Err(Error::Negative(name))
    }
}

/// `x` if finite and inside the closed interval `[lo, hi]` (bounds in `f64`, converted to `T`).
#[inline]
pub(crate) fn within<T: RealField + Copy>(
    x: T,
    name: &'static str,
    lo: f64,
    hi: f64,
) -> Result<T, Error> {
    if finite(x, name)? >= conv(lo) && x <= conv(hi) {
        Ok(x)
    } else {
        Err(Error::OutOfRange(name))
    }
}

/// `x` if finite and inside the open interval `(lo, hi)`.
pub(crate) fn open_range<T: RealField + Copy>(
    x: T,
    name: &'static str,
    lo: T,
    hi: T,
) -> Result<T, Error> {
    if finite(x, name)? > lo && x < hi {
        Ok(x)
    } else {
        Err(Error::OutOfRange(name))
    }
}

/// A kinematic vector (or the tip's state) within the stated range: finite, each component
/// at most [`MAX_KINEMATIC`] in magnitude.
pub(crate) fn bounded<T: RealField + Copy, const D: usize>(
    v: &SVector<T, D>,
    name: &'static str,
) -> Result<(), Error> {
    if within_kinematic_range(v) {
        Ok(())
    } else {
        Err(kinematic_fault(v, name))
    }
}

/// Whether [`bounded`] accepts `v`, in one fold and no branch (`|x| ≤ limit` is false for
/// NaN and ±∞ as well), for the checks that test several vectors at once.
#[inline]
pub(crate) fn within_kinematic_range<T: RealField + Copy, const D: usize>(
    v: &SVector<T, D>,
) -> bool {
    let limit = conv::<T>(MAX_KINEMATIC);
    v.iter().fold(true, |ok, x| ok & (x.abs() <= limit))
}

/// What [`bounded`] refuses `v` with, for a `v` it does not accept: a non-finite component
/// first, else a component beyond the range.
pub(crate) fn kinematic_fault<T: RealField + Copy, const D: usize>(
    v: &SVector<T, D>,
    name: &'static str,
) -> Error {
    if v.iter().all(|x| x.is_finite()) {
        Error::OutOfRange(name)
    } else {
        Error::NonFinite(name)
    }
}

/// A force or moment on the tip within the stated range: finite, each component at most
/// [`MAX_TIP_LOAD`] in magnitude.
pub(crate) fn load_in_range<T: RealField + Copy>(
    v: &Vector3<T>,
    name: &'static str,
) -> Result<(), Error> {
    let limit: T = conv(MAX_TIP_LOAD);
    for x in v.iter() {
        if !(finite(*x, name)?.abs() <= limit) {
            return Err(Error::OutOfRange(name));
        }
    }
    Ok(())
}

/// `x` if it is a normal number of `T`: finite and at least `T`'s smallest positive normal.
/// Zero, a subnormal (which has lost precision, and whose reciprocal can overflow) or a value
/// `T` cannot hold (an infinity after conversion) is [`Error::OutOfRange`], since the
/// parameters reaching this check are already finite and positive in `f64`.
pub(crate) fn normal<T: RealField + Copy>(x: T, name: &'static str) -> Result<T, Error> {
    if x.is_finite() && x >= conv(min_normal::<T>()) {
        Ok(x)
    } else {
        Err(Error::OutOfRange(name))
    }
}

/// The smallest positive normal number of `T`, in `f64`: 1.18e-38 for `f32`, 2.2e-308 for
/// `f64` (told apart by their machine epsilons, 1.2e-7 and 2.2e-16).
pub(crate) fn min_normal<T: RealField + Copy>() -> f64 {
    let (_, eps) = float_limits::<T>();
    if eps > 1e-10 {
        f64::from(f32::MIN_POSITIVE)
    } else {
        f64::MIN_POSITIVE
    }
}

/// A unit vector or quaternion given by its coordinates: finite, with a squared norm within
/// [`ATTITUDE_NORM_TOLERANCE`] of 1 (a `Unit` built with `new_unchecked`, or one whose fields
/// were set by hand, may be anything).
pub(crate) fn unit_length<'a, T: RealField + Copy>(
    mut coords: impl Iterator<Item = &'a T>,
    name: &'static str,
) -> Result<(), Error> {
    let mut n2 = T::zero();
    let mut finite = true;
    for &x in coords.by_ref() {
        finite &= x.is_finite();
        n2 += x * x;
    }
    if !finite {
        return Err(Error::NonFinite(name));
    }
    if !((n2 - T::one()).abs() <= conv::<T>(ATTITUDE_NORM_TOLERANCE)) {
        return Err(Error::OutOfRange(name));
    }
    Ok(())
}

/// A stiffness or damping coefficient the laws can use: finite, not negative, and small enough
/// that its force over the largest deflection or velocity of the stated kinematic ranges
/// (`4·MAX_KINEMATIC`: twice a position, plus the perch) stays below `T::MAX/1000`.
pub(crate) fn coefficient_in_range<T: RealField + Copy>(
    v: T,
    name: &'static str,
) -> Result<(), Error> {
    non_negative(v, name)?;
    let (t_max, _) = float_limits::<T>();
    if v * conv(4.0 * MAX_KINEMATIC) > conv(t_max / 1e3) {
        return Err(Error::OutOfRange(name));
    }
    Ok(())
}

/// `v/|v|` and `|v|` of a finite, non-zero `v`, the norm taken after scaling by the largest
/// component: unscaled, a finite vector whose squares overflow (1e300) would have the norm ∞
/// and the direction (0, 0, 0). The callers have refused NaN, ±∞ and the zero vector.
pub(crate) fn direction_and_length<T: RealField + Copy>(v: &Vector3<T>) -> (Vector3<T>, T) {
    let largest = v.amax();
    let scaled = v / largest;
    let norm = scaled.norm();
    (scaled / norm, largest * norm)
}

/// The largest finite value of `T` and its machine epsilon, in `f64`.
pub(crate) fn float_limits<T: RealField + Copy>() -> (f64, f64) {
    let max = T::max_value()
        .and_then(|m| m.to_subset())
        .unwrap_or(f64::from(f32::MAX));
    let eps = T::default_epsilon()
        .to_subset()
        .unwrap_or(f64::from(f32::EPSILON));
    (max, eps)
}

/// `x` in `T` (rounded; the callers check what `T` cannot carry, see `Coeffs`).
pub(crate) fn conv<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert::<f64, T>(x)
}
