//! How a continuous first-order high-gain stage becomes a difference equation.

use num_traits::Float;

use crate::Error;

/// The discretisation of a first-order high-gain stage `ξ' = (l/ε)(w − ξ)`.
///
/// Both forms share one update (the *consistent form* of `observer-math` §4.1): with
/// `x = h·l/ε` the stage keeps `o_k = (β/h)(w_k − ξ_k)` and `ξ_{k+1} = ξ_k + h(o_k + ν_k)`.
/// They differ only in `β`, which is computed once, in `f64`, at construction.
///
/// | form | `β` | stable | monotone |
/// |---|---|---|---|
/// | [`MatchedPole`](Self::MatchedPole) (default) | `1 − e^(−x)` | every `x` | every `x` |
/// | [`ForwardEuler`](Self::ForwardEuler) | `x` | `x < 2` (refused otherwise) | `x ≤ 1` |
///
/// The matched-pole output gain `β/h` never exceeds `1/h`, so the stage degrades to a plain
/// backward difference as `ε → 0` instead of overflowing.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Discretization {
    /// Pole at `e^(−h·l/ε)`, the exact pole of the continuous stage. Stable and monotone for
    /// every sampling period.
    #[default]
    MatchedPole,
    /// Forward Euler, `β = h·l/ε`: bit-faithful to naive implementations; refused at
    /// construction when `h·l/ε ≥ 2`, flagged as oscillatory above 1.
    ForwardEuler,
}

impl Discretization {
    /// The stage coefficient `β` for the discretisation number `x = h·l/ε`.
    ///
    /// Exposed so that tests and tuning tools can compute the exact error constants of
    /// `observer-math` §6 (`C2 = h(1/β1 − 1/2)`, `C3x = h/β2`) in `f64`.
    #[must_use]
    pub fn beta(self, x: f64) -> f64 {
        match self {
            Discretization::MatchedPole => -Float::exp_m1(-x),
            Discretization::ForwardEuler => x,
        }
    }

    /// `β` for channel `channel`, with the parameters checked: `l`, `ε`, `h` finite and
    /// positive, and forward Euler stable.
    pub(crate) fn checked_beta(
        self,
        gain: f64,
        epsilon: f64,
        sample_period: f64,
        gain_name: &'static str,
        channel: usize,
    ) -> Result<(f64, f64), Error> {
        positive(gain, gain_name)?;
        positive(epsilon, "epsilon")?;
        positive(sample_period, "sample_period")?;
        let x = sample_period * gain / epsilon;
        if !x.is_finite() {
            return Err(Error::NonFinite("h*l/epsilon"));
        }
        if self == Discretization::ForwardEuler && x >= 2.0 {
            return Err(Error::UnstableStage {
                gain: gain_name,
                channel,
                step: x,
            });
        }
        let beta = self.beta(x);
        if beta <= 0.0 || beta.is_nan() {
            // x so small that β underflowed: the stage would never move.
            return Err(Error::NonPositive("h*l/epsilon"));
        }
        Ok((x, beta))
    }
}

/// Warnings about a design that is valid but outside the regime the continuous-time
/// tuning rules describe. Never an error: the observer works, but look at it again.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Advisories {
    /// Forward Euler with `1 < h·l/ε < 2` on some channel: stable, but the stage pole
    /// `1 − h·l/ε` is negative, so estimates ring from sample to sample, and the exact error
    /// bounds (which need `β ≤ 1`) no longer hold.
    pub oscillatory: bool,
    /// `h·l/ε > 1` on some channel: the stage is essentially a finite difference and the
    /// continuous-time `O(ε)` statements no longer describe it; shorten `h` or raise `ε`.
    pub finite_differencing: bool,
}

impl Advisories {
    pub(crate) fn of(discretization: Discretization, x: f64) -> Self {
        Advisories {
            oscillatory: discretization == Discretization::ForwardEuler && x > 1.0,
            finite_differencing: x > 1.0,
        }
    }

    pub(crate) fn merge(self, other: Self) -> Self {
        Advisories {
            oscillatory: self.oscillatory || other.oscillatory,
            finite_differencing: self.finite_differencing || other.finite_differencing,
        }
    }

    /// `true` when nothing is flagged.
    #[must_use]
    pub fn is_clear(&self) -> bool {
        !self.oscillatory && !self.finite_differencing
    }
}

pub(crate) fn positive(value: f64, name: &'static str) -> Result<f64, Error> {
    if !value.is_finite() {
        Err(Error::NonFinite(name))
    } else if value <= 0.0 {
        Err(Error::NonPositive(name))
    } else {
        Ok(value)
    }
}

/// The sample period `h` and the gain design's step `h/ε`, both checked: `h` and `ε`
/// positive and finite, `h/ε` finite.
pub(crate) fn period_and_step(epsilon: f64, sample_period: f64) -> Result<(f64, f64), Error> {
    let eps = positive(epsilon, "epsilon")?;
    let h = positive(sample_period, "sample_period")?;
    let x = h / eps;
    if !x.is_finite() {
        return Err(Error::NonFinite("h/epsilon"));
    }
    Ok((h, x))
}

pub(crate) fn finite(value: f64, name: &'static str) -> Result<f64, Error> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite(name))
    }
}

/// `value` in the observer's scalar, refused when the conversion overflows (an `f64`
/// coefficient that `f32` cannot hold) or underflows to zero from a non-zero value (which
/// would silently drop a term); with `nonzero`, a zero value is refused too.
pub(crate) fn to_scalar<T: nalgebra::RealField + Copy>(
    value: f64,
    name: &'static str,
    nonzero: bool,
) -> Result<T, Error> {
    let converted: T = nalgebra::convert(value);
    if !converted.is_finite() {
        Err(Error::NonFinite(name))
    } else if converted == T::zero() && (nonzero || value != 0.0) {
        Err(Error::Zero(name))
    } else {
        Ok(converted)
    }
}

/// `e^A − I` for a `D×D` matrix (the matched-pole designs' `e^(hΛ/ε) − I`) by scaling and
/// squaring, without the cancellation of `e^A − I` at small `‖A‖`:
/// `e^(2X) − 1 = (e^X − 1)(e^X − 1 + 2)`. `A` is halved until `‖X‖₁ ≤ 1/4` (at most 64
/// times), where the Taylor series `X + X²/2! + … + X^order/order!` is below `f64` rounding
/// for `order ≥ 14`.
pub(crate) fn expm1<const D: usize>(
    a: &nalgebra::SMatrix<f64, D, D>,
    order: u32,
) -> nalgebra::SMatrix<f64, D, D> {
    // The largest column sum, `‖A‖₁` (any norm bounds the series' terms).
    let norm = a.abs().row_sum().max();
    let mut squarings = 0u32;
    let mut scale = 1.0;
    while norm * scale > 0.25 && squarings < 64 {
        scale *= 0.5;
        squarings += 1;
    }
    let scaled = a * scale;
    let mut term = scaled;
    let mut sum = scaled;
    for k in 2..=order {
        term = term * scaled / f64::from(k);
        sum += term;
    }
    for _ in 0..squarings {
        sum = sum * (sum + nalgebra::SMatrix::<f64, D, D>::identity() * 2.0);
    }
    sum
}
