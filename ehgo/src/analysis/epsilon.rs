//! The choice of `ε` that balances the bias under a disturbance ramp against the noise.

use num_traits::Float;

use super::{ChannelModel, Quantity};
use crate::Error;

/// Measurement noise, as a standard deviation per sample or a density.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Noise {
    /// White noise of standard deviation `σ` per sample \[unit\].
    Rms(f64),
    /// A one-sided density `n_d` \[unit/√Hz\], white up to the Nyquist frequency:
    /// `σ = n_d·√(1/(2h))`.
    Density(f64),
}

impl Noise {
    /// `σ` per sample at sampling period `h`.
    #[must_use]
    pub fn rms(self, sample_period: f64) -> f64 {
        match self {
            Noise::Rms(sigma) => sigma,
            Noise::Density(density) => density * Float::sqrt(0.5 / sample_period),
        }
    }
}

/// The `ε` [`optimal_epsilon`] chose and what it predicts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpsilonChoice {
    /// The chosen `ε` \[s\].
    pub epsilon: f64,
    /// The predicted `x̂3` error `bias + noise` \[unit/s²\].
    pub predicted_error: f64,
    /// The steady error to a disturbance ramp at the stated rate: `D·ramp_error`.
    pub bias: f64,
    /// The RMS of `x̂3` due to the noise: `σ·noise_gain`.
    pub noise: f64,
}

/// The `ε` in `[min, max]` that minimises the predicted `x̂3` error
/// `D·ramp_error(ε) + σ·noise_gain(ε)`: the steady error to the worst disturbance ramp
/// (`|ẋ3| ≤ D`, a worst case for the observers whose error kernel is non-negative, such as
/// the cascaded and the binomial standard EHGO) plus one standard deviation of the noise in
/// `x̂3`.
///
/// `design` builds the observer's channel for a given `ε` (for example
/// `|eps| ChannelModel::cascaded(&CascadedEhgoParams::<1>::uniform(2.0, 1.0, eps, h), 0)`).
/// A logarithmic scan of 97 points, then a golden-section refinement around the best.
///
/// # Errors
/// [`Error::NonPositive`] / [`Error::NonFinite`] for the range, [`Error::NonFinite`] for the
/// noise or the rate (their signs are ignored),
/// [`Error::EmptyRange`] for `max ≤ min`; the
/// first error `design` returns for every `ε` of the scan.
pub fn optimal_epsilon<F>(
    design: F,
    noise: Noise,
    disturbance_rate: f64,
    min: f64,
    max: f64,
) -> Result<EpsilonChoice, Error>
where
    F: Fn(f64) -> Result<ChannelModel, Error>,
{
    let lo = crate::discretization::positive(min, "min epsilon")?;
    let hi = crate::discretization::positive(max, "max epsilon")?;
    if hi <= lo {
        return Err(Error::EmptyRange {
            name: "epsilon",
            min: lo,
            max: hi,
        });
    }
    let rate = crate::discretization::finite(disturbance_rate, "disturbance rate")?.abs();
    let evaluate = |eps: f64| -> Result<EpsilonChoice, Error> {
        // `exp(ln(x))` may round one ulp past the range's ends: the answer stays inside it.
        let eps = eps.max(lo).min(hi);
        let model = design(eps)?;
        let sigma = noise.rms(model.sample_period);
        crate::discretization::finite(sigma, "noise")?;
        let bias = rate * model.ramp_error(Quantity::Disturbance)?.abs();
        let noise = sigma.abs() * model.noise_gain(Quantity::Disturbance)?;
        Ok(EpsilonChoice {
            epsilon: eps,
            predicted_error: bias + noise,
            bias,
            noise,
        })
    };
    let (log_lo, log_hi) = (Float::ln(lo), Float::ln(hi));
    let points = 97usize;
    let at = |i: f64| Float::exp(log_lo + (log_hi - log_lo) * i / (points - 1) as f64);
    let mut best: Option<(usize, EpsilonChoice)> = None;
    let mut first_error = None;
    for i in 0..points {
        match evaluate(at(i as f64)) {
            Ok(choice) => {
                if best.is_none_or(|(_, b)| choice.predicted_error < b.predicted_error) {
                    best = Some((i, choice));
                }
            }
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    let Some((index, mut choice)) = best else {
        return Err(first_error.unwrap_or(Error::NonFinite("epsilon")));
    };
    // Golden section on log ε over the neighbouring grid cells.
    let (mut a, mut b) = (
        Float::ln(at(index.saturating_sub(1) as f64)),
        Float::ln(at((index + 1).min(points - 1) as f64)),
    );
    let ratio = 0.5 * (Float::sqrt(5.0) - 1.0);
    for _ in 0..60 {
        let c = b - ratio * (b - a);
        let d = a + ratio * (b - a);
        let fc = evaluate(Float::exp(c)).map_or(f64::INFINITY, |x| x.predicted_error);
        let fd = evaluate(Float::exp(d)).map_or(f64::INFINITY, |x| x.predicted_error);
        if fc < fd {
            b = d;
        } else {
            a = c;
        }
    }
    if let Ok(refined) = evaluate(Float::exp(0.5 * (a + b)))
        && refined.predicted_error <= choice.predicted_error
    {
        choice = refined;
    }
    Ok(choice)
}
