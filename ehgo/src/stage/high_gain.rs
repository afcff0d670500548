//! One first-order high-gain stage.

use nalgebra::{RealField, SVector};

use super::Stage;
use super::chain::{AllFinite, Chain, StageCorrection};
use crate::discretization::to_scalar;
use crate::range::{flush_constant, flushed};
use crate::{Advisories, Discretization, Error};

/// One first-order high-gain stage over `N` channels: `rate ≈ dw/dt − ν`.
///
/// It differentiates a signal `w` (over `N` channels) with the transfer
/// function `s/(1 + τs)`, `τ = ε/l`, minus a known input `ν` that it is told about:
///
/// ```text
/// continuous:  ξ' = (l/ε)(w − ξ) + ν,       rate = (l/ε)(w − ξ)
/// discrete:    rate_k = (β/h)(w_k − ξ_k),   ξ_{k+1} = ξ_k + h(rate_k + ν_k)
/// ```
///
/// # Stored form
///
/// The stage does not store `ξ`. It stores the previous input `w_prev` and the *residual*
/// `r = w_prev − ξ`, which is small (about `τ·rate`), and corrects with
/// `w − ξ = (w − w_prev) + r`. This is algebraically the consistent form of
/// `observer-math` §4.1, with the same 10 flops per channel for two stages (11 with the
/// known input), but it never adds a small increment to a large absolute state: in `f32`
/// with `|y|` near 100 the error stays at the level of the difference form (§4.4's table)
/// instead of the ξ-form's 10× larger one. It also gives clean semantics to a real loop's
/// irregularities: observing the same instant twice replaces the first measurement, and
/// propagating without observing coasts over a missed sample with the rates held.
///
/// # Channels and coefficients
/// Per channel `i` it has its own gain `l_i` and `ε_i` (time constant `τ_i = ε_i/l_i`);
/// the sampling period `h` is shared. Coefficients are computed once, in `f64`, and kept
/// apart from the state, so a reset is one assignment of the state and never touches them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HighGainStage<T: RealField + Copy, const N: usize> {
    config: StageConfig<T, N>,
    state: StageState<T, N>,
}

/// The coefficients of a [`HighGainStage`], fixed at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StageConfig<T: RealField + Copy, const N: usize> {
    /// Output gain `β/h` per channel \[1/s\].
    gain: SVector<T, N>,
    /// `β` per channel, as computed in `f64`.
    beta: [f64; N],
    /// Sampling period `h` \[s\].
    sample_period: T,
    /// Flushes decayed residuals (see `range::flush_constant`).
    flush: T,
    advisories: Advisories,
    /// `max_i (1 + β_i/h)·c_i` in `f64`, `c_i` the ringing factor of forward Euler: how much
    /// the stage can multiply a signal step (the observers derive their input range from it).
    amplification: f64,
}

/// The state words of a [`HighGainStage`]; the default is at rest on a zero signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageState<T: RealField + Copy, const N: usize> {
    /// The signal at the last committed sample.
    previous_signal: SVector<T, N>,
    /// `w_prev − ξ`: the part of the next correction already known.
    residual: SVector<T, N>,
    /// The last committed rate estimate.
    rate: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> StageState<T, N> {
    /// At rest on `signal`: no rate, no residual.
    fn at_rest(signal: &SVector<T, N>) -> Self {
        StageState {
            previous_signal: *signal,
            residual: SVector::zeros(),
            rate: SVector::zeros(),
        }
    }
}

#[cfg(test)]
impl<T: RealField + Copy, const N: usize> crate::range::StateWords<T> for StageState<T, N> {
    fn state_words(&self, visit: &mut dyn FnMut(T)) {
        for v in [&self.previous_signal, &self.residual, &self.rate] {
            v.iter().for_each(|&x| visit(x));
        }
    }
}

impl<T: RealField + Copy, const N: usize> Default for StageState<T, N> {
    fn default() -> Self {
        Self::at_rest(&SVector::zeros())
    }
}

impl<T: RealField + Copy, const N: usize> HighGainStage<T, N> {
    /// A stage with per-channel gains `l` and `ε`, sampling period `h` \[s\], at rest on a
    /// zero signal.
    ///
    /// # Errors
    /// [`Error::NonPositive`] / [`Error::NonFinite`] naming `l`, `epsilon` or
    /// `sample_period`; [`Error::UnstableStage`] (naming the first refused channel) for forward Euler with
    /// `h·l/ε ≥ 2`.
    pub fn new(
        l: [f64; N],
        epsilon: [f64; N],
        sample_period: f64,
        discretization: Discretization,
    ) -> Result<Self, Error> {
        Self::with_gain_name(l, epsilon, sample_period, discretization, "l")
    }

    pub(crate) fn with_gain_name(
        l: [f64; N],
        epsilon: [f64; N],
        sample_period: f64,
        discretization: Discretization,
        gain_name: &'static str,
    ) -> Result<Self, Error> {
        crate::range::check_channels_and_period::<N>(sample_period)?;
        let mut gain = SVector::<T, N>::zeros();
        let mut betas = [0.0_f64; N];
        let mut advisories = Advisories::default();
        let mut amplification = 1.0_f64;
        for (channel, ((g, &l_i), &eps_i)) in gain
            .iter_mut()
            .zip(l.iter())
            .zip(epsilon.iter())
            .enumerate()
        {
            let (x, beta) =
                discretization.checked_beta(l_i, eps_i, sample_period, gain_name, channel)?;
            *g = to_scalar(beta / sample_period, "h*l/epsilon", true)?;
            betas[channel] = beta;
            advisories = advisories.merge(Advisories::of(discretization, x));
            amplification = amplification.max((1.0 + beta / sample_period) * ringing(beta));
        }
        Ok(HighGainStage {
            config: StageConfig {
                gain,
                beta: betas,
                sample_period: to_scalar(sample_period, "sample_period", true)?,
                flush: flush_constant(),
                advisories,
                amplification,
            },
            state: StageState::default(),
        })
    }

    /// How much the stage can multiply a signal: `max_i (1 + β_i/h)·c_i`, with
    /// `c_i = β_i/(2 − β_i)` for forward Euler with `β_i > 1` (its ringing) and 1 otherwise.
    pub(crate) fn amplification(&self) -> f64 {
        self.config.amplification
    }

    /// The output gains `β_i/h` \[1/s\].
    #[must_use]
    pub fn gain(&self) -> SVector<T, N> {
        self.config.gain
    }

    /// `β_i = 1 − e^(−h·l_i/ε_i)` (forward Euler: `h·l_i/ε_i`) per channel, in `f64` as
    /// computed at construction: the fraction of the innovation the stage takes per sample
    /// ([`gain`](Self::gain) is `β/h` in `T`).
    #[must_use]
    pub fn beta(&self) -> [f64; N] {
        self.config.beta
    }

    /// The sampling period `h` \[s\].
    #[must_use]
    pub fn sample_period(&self) -> T {
        self.config.sample_period
    }
}

/// Signal, rate, known input and rates are all `N`-channel vectors.
impl<T: RealField + Copy, const N: usize> Stage for HighGainStage<T, N> {
    type Signal = SVector<T, N>;
    type Rate = SVector<T, N>;
    type Known = SVector<T, N>;
    type Rates = SVector<T, N>;

    #[inline]
    fn rates(&self) -> SVector<T, N> {
        self.state.rate
    }

    #[inline]
    fn last_rate(&self) -> SVector<T, N> {
        self.state.rate
    }

    fn advisories(&self) -> Advisories {
        self.config.advisories
    }

    fn is_finite(&self) -> bool {
        let s = &self.state;
        s.previous_signal.all_finite() && s.residual.all_finite() && s.rate.all_finite()
    }
}

impl<T: RealField + Copy, const N: usize>
    Chain<SVector<T, N>, SVector<T, N>, SVector<T, N>, SVector<T, N>> for HighGainStage<T, N>
{
    type Correction = StageCorrection<T, N>;
    type State = StageState<T, N>;

    #[inline(always)]
    fn correct(&self, signal: &SVector<T, N>) -> StageCorrection<T, N> {
        // w − ξ, formed from two small numbers instead of two large ones.
        let innovation = (signal - self.state.previous_signal) + self.state.residual;
        StageCorrection {
            signal: *signal,
            innovation,
            rate: self.config.gain.component_mul(&innovation),
        }
    }

    #[inline(always)]
    fn correction_rates(correction: &StageCorrection<T, N>) -> SVector<T, N> {
        correction.rate
    }

    #[inline(always)]
    fn correction_output(correction: &StageCorrection<T, N>) -> SVector<T, N> {
        correction.rate
    }

    #[inline(always)]
    fn commit(&mut self, correction: &StageCorrection<T, N>) {
        self.state = StageState {
            previous_signal: correction.signal,
            residual: correction.innovation,
            rate: correction.rate,
        };
    }

    #[inline(always)]
    fn advance(&mut self, known: &SVector<T, N>) -> Result<(), Error> {
        // ξ += h(rate + ν)  ⇔  r −= h(rate + ν); a residual decayed to nothing becomes zero
        // instead of a subnormal (see `range::flush_constant`).
        let residual = flushed(
            self.state.residual - (self.state.rate + known) * self.config.sample_period,
            self.config.flush,
        );
        if !residual.all_finite() {
            return Err(Error::Overflow);
        }
        self.state.residual = residual;
        Ok(())
    }

    #[inline(always)]
    fn coast(&mut self) {
        let residual = flushed(
            self.state.residual - self.state.rate * self.config.sample_period,
            self.config.flush,
        );
        if residual.all_finite() {
            self.state.residual = residual;
        }
    }

    fn set_at_rest(&mut self, signal: &SVector<T, N>) {
        self.state = StageState::at_rest(signal);
    }

    fn set_to(&mut self, signal: &SVector<T, N>, rates: &SVector<T, N>) {
        // rate = (β/h)(w − ξ) ⇒ w − ξ = rate/(β/h); β > 0 is checked at construction.
        self.state = StageState {
            previous_signal: *signal,
            residual: rates.component_div(&self.config.gain),
            rate: *rates,
        };
    }

    fn state(&self) -> StageState<T, N> {
        self.state
    }

    fn restore(&mut self, state: &StageState<T, N>) {
        self.state = *state;
    }

    fn last_signal(&self) -> SVector<T, N> {
        self.state.previous_signal
    }
}

/// The peak gain of the first-order recursion `ξ ← (1 − β)ξ + βw` over its input: 1 when it
/// is monotone (`β ≤ 1`), `β/(2 − β)` when it rings (forward Euler, `1 < β < 2`).
pub(crate) fn ringing(beta: f64) -> f64 {
    if beta <= 1.0 {
        1.0
    } else {
        beta / (2.0 - beta)
    }
}
