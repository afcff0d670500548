//! The scalars under test and their tolerances.

use nalgebra::{RealField, convert};

/// The scalars under test (`f32` and `f64`), with what their rounding costs.
pub trait Scalar: RealField + Copy + Into<f64> + core::fmt::Debug {
    /// Whether this is `f32`.
    const IS_F32: bool;
    /// Unit roundoff (2⁻²⁴ or 2⁻⁵³).
    const UNIT: f64;
    /// Relative slack on tight bounds.
    const RELATIVE: f64;
    /// Multiplier of the measurement-rounding term of the observer bounds (`observer-math`
    /// §6.6; 0 for `f64`, where it has none).
    const KAPPA: f64;
    /// The largest finite value, in `f64`.
    const MAX: f64;

    /// The tolerance for this scalar: `f64_tol` or `f32_tol`.
    fn tol(f64_tol: f64, f32_tol: f64) -> f64 {
        if Self::IS_F32 { f32_tol } else { f64_tol }
    }
}

impl Scalar for f32 {
    const IS_F32: bool = true;
    const UNIT: f64 = 5.960_464_477_539_063e-8; // 2^-24
    const RELATIVE: f64 = 1e-5;
    const KAPPA: f64 = 8.0;
    const MAX: f64 = f32::MAX as f64;
}

impl Scalar for f64 {
    const IS_F32: bool = false;
    const UNIT: f64 = 1.110_223_024_625_156_5e-16; // 2^-53
    const RELATIVE: f64 = 1e-9;
    const KAPPA: f64 = 0.0;
    const MAX: f64 = f64::MAX;
}

/// An `f64` in the scalar under test (rounded to nearest; out of range becomes ±∞).
pub fn to<T: RealField + Copy>(v: f64) -> T {
    convert(v)
}
