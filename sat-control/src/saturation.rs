//! Saturations: the paper's smooth `sat`, a hard clamp, a per-component box and a norm ball.
//!
//! All of them are pure, allocation-free and total: NaN maps to zero (the centre of the
//! admissible set) and `±∞` to the boundary, so their output is always finite and bounded.

use nalgebra::{RealField, SVector, convert};

use crate::checks::divisor;
use crate::error::Error;

/// A pure map from a requested vector to an admissible one.
///
/// The laws a property test checks: the output is finite and bounded whatever the input
/// (NaN included), the map is the identity on its linear region, and it is odd.
pub trait Saturation<T: RealField + Copy, const N: usize> {
    /// The admissible vector for the requested `v`.
    fn saturate(&self, v: &SVector<T, N>) -> SVector<T, N>;
}

/// The paper's smooth saturation (`observer-math` §2.3), applied per component:
///
/// ```text
/// sat(v) = sgn(v)·{ |v|                        if |v| ≤ 1
///                   |v| − (|v| − 1)²/(4 h_s)    if 1 < |v| < 1 + 2h_s
///                   1 + h_s                     if |v| ≥ 1 + 2h_s }
/// ```
///
/// Odd, nondecreasing and C¹ (`sat′(1) = 1`, `sat′(1 + 2h_s) = 0`), the identity on
/// `|v| ≤ 1`, `0 ≤ sat′ ≤ 1`, and bounded by `1 + h_s`. The paper's
/// `lim sat(v) = v(1 + h)` is a typo for `1 + h` (`observer-math` §3.5 #1). Smoothness
/// matters for the paper's proof: `sat′` enters the closed-loop error dynamics as the `Δ`
/// term. Cost: an abs, two compares and four flops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothSat<T: RealField + Copy> {
    overshoot: T,
    knee: T,
    inv_four_h: T,
}

impl<T: RealField + Copy> SmoothSat<T> {
    /// The smooth saturation with overshoot `h_s` \[-\], `0 < h_s ≤ 1` (the paper's `h`).
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] (`"h_s"`) outside `(0, 1]`, or when
    /// `h_s` or `1/(4 h_s)` is not representable in `T` (`h_s = 1e-46` in `f32`).
    pub fn new(h_s: f64) -> Result<Self, Error> {
        if !h_s.is_finite() {
            return Err(Error::NonFinite("h_s"));
        }
        if !(h_s > 0.0 && h_s <= 1.0) {
            return Err(Error::OutOfRange("h_s"));
        }
        let sat = SmoothSat::<T> {
            overshoot: convert(h_s),
            knee: convert(1.0 + 2.0 * h_s),
            inv_four_h: convert(0.25 / h_s),
        };
        // Checked in `T`: `h_s = 1e-46` is zero in `f32` and `1/(4 h_s)` overflows it.
        if !(sat.overshoot > T::zero() && sat.inv_four_h.is_finite()) {
            return Err(Error::OutOfRange("h_s"));
        }
        Ok(sat)
    }

    /// `h_s = 0.5`, the value of the reference closed-loop test (`observer-math` §6.5) \[peer\].
    #[must_use]
    pub fn closed_loop_test() -> Self {
        SmoothSat {
            overshoot: convert(0.5),
            knee: convert(2.0),
            inv_four_h: convert(0.5),
        }
    }

    /// The overshoot `h_s`: the output never exceeds `1 + h_s` in magnitude.
    #[must_use]
    pub fn overshoot(&self) -> T {
        self.overshoot
    }

    /// The bound `1 + h_s` on `|sat(v)|`.
    #[must_use]
    pub fn ceiling(&self) -> T {
        T::one() + self.overshoot
    }

    /// `sat(v)` for one scalar. NaN maps to 0, `±∞` to `±(1 + h_s)`.
    #[must_use]
    pub fn apply(&self, v: T) -> T {
        let a = v.abs();
        let magnitude = if a <= T::one() {
            return v;
        } else if a < self.knee {
            let over = a - T::one();
            a - over * over * self.inv_four_h
        } else if a >= self.knee {
            self.ceiling()
        } else {
            // NaN: every comparison above was false.
            return T::zero();
        };
        if v > T::zero() { magnitude } else { -magnitude }
    }

    /// `sat′(v)`, in `[0, 1]` and continuous. NaN maps to 0.
    #[must_use]
    pub fn derivative(&self, v: T) -> T {
        let a = v.abs();
        if a <= T::one() {
            T::one()
        } else if a < self.knee {
            T::one() - (a - T::one()) * self.inv_four_h * convert::<f64, T>(2.0)
        } else {
            T::zero()
        }
    }
}

impl<T: RealField + Copy, const N: usize> Saturation<T, N> for SmoothSat<T> {
    fn saturate(&self, v: &SVector<T, N>) -> SVector<T, N> {
        v.map(|x| self.apply(x))
    }
}

/// The hard clamp to `[−1, 1]` per component (the limit `h_s → 0` of [`SmoothSat`]).
/// NaN maps to 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct HardClamp;

impl HardClamp {
    /// The clamp of one scalar to `[−1, 1]`; NaN maps to 0.
    #[must_use]
    pub fn apply<T: RealField + Copy>(v: T) -> T {
        clamp_symmetric(v, T::one())
    }
}

impl<T: RealField + Copy, const N: usize> Saturation<T, N> for HardClamp {
    fn saturate(&self, v: &SVector<T, N>) -> SVector<T, N> {
        v.map(HardClamp::apply)
    }
}

/// `v` clamped to `[−limit, limit]`, NaN to 0 (`f32::clamp` would pass NaN through).
pub(crate) fn clamp_symmetric<T: RealField + Copy>(v: T, limit: T) -> T {
    clamp_finite(v, -limit, limit, T::zero())
}

/// `true` for NaN (which compares unordered with everything).
pub(crate) fn is_nan<T: RealField + Copy>(x: T) -> bool {
    x.partial_cmp(&T::zero()).is_none()
}

/// `v` clamped to `[lo, hi]`, NaN to `fallback`.
pub(crate) fn clamp_finite<T: RealField + Copy>(v: T, lo: T, hi: T, fallback: T) -> T {
    if v >= hi {
        hi
    } else if v <= lo {
        lo
    } else if v > lo && v < hi {
        v
    } else {
        fallback
    }
}

/// [`clamp_finite`] per channel: `v_i` clamped to `[lo_i, hi_i]`, NaN to `fallback_i`.
// A loop over the channels rather than `SVector::from_fn`, which the Cortex-M builds left
// as an out-of-line call.
#[inline]
pub(crate) fn clamp_each<T: RealField + Copy, const N: usize>(
    v: &SVector<T, N>,
    lo: &SVector<T, N>,
    hi: &SVector<T, N>,
    fallback: &SVector<T, N>,
) -> SVector<T, N> {
    let mut out = *v;
    for (i, o) in out.iter_mut().enumerate() {
        *o = clamp_finite(v[i], lo[i], hi[i], fallback[i]);
    }
    out
}

/// A per-component box `|v_i| ≤ limit_i`. NaN components map to 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxLimit<T: RealField + Copy, const N: usize> {
    limits: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> BoxLimit<T, N> {
    /// The box with half-widths `limits` (in the units of the vector).
    ///
    /// # Errors
    /// [`Error::NonPositive`] or [`Error::NonFinite`] (`"limits"`); [`Error::OutOfRange`]
    /// (`"limits"`) for a limit that overflows `T` or flushes to zero in it (`1e39` or
    /// `1e-46` in `f32`).
    pub fn new(limits: [f64; N]) -> Result<Self, Error> {
        let mut out = SVector::<T, N>::zeros();
        for (o, &l) in out.iter_mut().zip(limits.iter()) {
            *o = divisor(l, "limits")?;
        }
        Ok(BoxLimit { limits: out })
    }

    /// The half-widths.
    #[must_use]
    pub fn limits(&self) -> SVector<T, N> {
        self.limits
    }
}

impl<T: RealField + Copy, const N: usize> Saturation<T, N> for BoxLimit<T, N> {
    fn saturate(&self, v: &SVector<T, N>) -> SVector<T, N> {
        v.zip_map(&self.limits, clamp_symmetric)
    }
}

/// The Euclidean ball `‖v‖ ≤ radius`: a vector outside is scaled back onto the sphere,
/// **keeping its direction** (for a thrust vector: a saturated command still points where
/// the controller wanted, at reduced magnitude). Idempotent.
///
/// Robust to bad input: the norm is computed scaled by the largest component (no overflow
/// for `1e30` in `f32`); NaN components count as 0; infinite components give the direction
/// of the infinite components alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormBall<T: RealField + Copy, const N: usize> {
    radius: T,
}

impl<T: RealField + Copy, const N: usize> NormBall<T, N> {
    /// The ball of the given radius (in the units of the vector).
    ///
    /// # Errors
    /// [`Error::NonPositive`] or [`Error::NonFinite`] (`"radius"`); [`Error::OutOfRange`]
    /// (`"radius"`) for a radius that overflows `T` or flushes to zero in it (`1e39` in
    /// `f32`, which would return `[inf, NaN, NaN]`).
    pub fn new(radius: f64) -> Result<Self, Error> {
        Ok(NormBall {
            radius: divisor(radius, "radius")?,
        })
    }

    /// The radius.
    #[must_use]
    pub fn radius(&self) -> T {
        self.radius
    }
}

impl<T: RealField + Copy, const N: usize> Saturation<T, N> for NormBall<T, N> {
    fn saturate(&self, v: &SVector<T, N>) -> SVector<T, N> {
        let infinite = v.iter().any(|x| !x.is_finite() && !is_nan(*x));
        // Replace NaN by 0; with an infinite component keep only the signs of the infinite ones.
        let clean = if infinite {
            v.map(|x| {
                if x.is_finite() || is_nan(x) {
                    T::zero()
                } else if x > T::zero() {
                    T::one()
                } else {
                    -T::one()
                }
            })
        } else {
            v.map(|x| if x.is_finite() { x } else { T::zero() })
        };
        let largest = clean.iter().fold(T::zero(), |m, x| m.max(x.abs()));
        if largest == T::zero() {
            return clean;
        }
        let unit_scaled = clean / largest;
        let norm = unit_scaled.norm() * largest;
        if norm <= self.radius && !infinite {
            clean
        } else {
            unit_scaled * (self.radius / unit_scaled.norm())
        }
    }
}
