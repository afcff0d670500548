//! The Astolfi–Marconi "limited gain power" high-gain observer (IEEE TAC 60(11), 2015,
//! arXiv:1501.04330) for the extended chain `x1' = x2`, `x2' = x3 + ν`, `x3' = ẋ3`.

use nalgebra::{RealField, SVector};

use crate::analysis::ChannelModel;
use crate::discretization::to_scalar;
use crate::gate::{self, Gate, Gated};
use crate::predictor::{self, PredictorConfig, PredictorState, StepStart};
use crate::stage::chain::AllFinite;
use crate::{Advisories, Discretization, Error, Estimate, InputGain, InputRange};

mod design;

pub use design::low_power_gains;

/// Parameters of a [`LowPowerEhgo`] over `N` channels, in `f64`.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPowerEhgoParams<const N: usize> {
    /// The block gains `(k11, k12, k21, k22)` of the continuous design, all positive, with
    /// the error polynomial `s⁴ + (k11+k21)s³ + (k11k21+k12)s² + k12k21 s + k12k22` Hurwitz.
    /// [`binomial`](Self::binomial) uses `(2, 2, 2, ½)`: `(s + 1)⁴`.
    pub gains: [f64; 4],
    /// High-gain parameter `ε = 1/ℓ` per channel \[s\].
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))]
    pub epsilon: [f64; N],
    /// Sampling period `h` \[s\].
    pub sample_period: f64,
    /// How the applied input becomes the known acceleration `ν`.
    pub input_gain: InputGain<N>,
}

impl<const N: usize> LowPowerEhgoParams<N> {
    /// Gains placing a quadruple pole at `−1/ε`, the same `ε` on every channel, `ν = u`.
    #[must_use]
    pub fn binomial(epsilon: f64, sample_period: f64) -> Self {
        LowPowerEhgoParams {
            gains: [2.0, 2.0, 2.0, 0.5],
            epsilon: [epsilon; N],
            sample_period,
            input_gain: InputGain::Acceleration,
        }
    }

    /// The four stage gains and `ε` per channel (`ν = u`).
    ///
    /// ```
    /// use ehgo::{LowPowerEhgo, LowPowerEhgoParams};
    ///
    /// let binomial = LowPowerEhgoParams::<1>::binomial(0.02, 1e-3);
    /// let params = LowPowerEhgoParams::per_channel(binomial.gains, [0.02, 0.04], 1e-3);
    /// let observer = LowPowerEhgo::<f32, 2>::new(&params)?;
    /// # let _ = observer;
    /// # Ok::<(), ehgo::Error>(())
    /// ```
    #[must_use]
    pub fn per_channel(gains: [f64; 4], epsilon: [f64; N], sample_period: f64) -> Self {
        LowPowerEhgoParams {
            gains,
            epsilon,
            ..Self::binomial(1.0, sample_period)
        }
    }

    crate::observer::params_setters!(input_gain);
}

/// Astolfi and Marconi's high-gain observer with **limited gain power**, over `N` channels
/// of `x1' = x2`, `x2' = x3 + ν`, `y = x1`: two 2-state blocks in series instead of one
/// 3-state block, so that no gain grows faster than `1/ε²` (the standard EHGO's `x̂3` gain
/// is `α3/ε³`):
///
/// ```text
/// block 1 (x1, x2):  ξ11' = ξ12 + (k11/ε)(y − ξ11),        ξ12' = ξ22 + ν + (k12/ε²)(y − ξ11)
/// block 2 (x2, x3):  ξ21' = ξ22 + ν + (k21/ε)(ξ12 − ξ21),  ξ22' = (k22/ε²)(ξ12 − ξ21)
/// x̂2 = ξ21,  x̂3 = ξ22
/// ```
///
/// Block 2 sees only block 1's velocity estimate, so `x̂3` rolls off like `1/ω²` above the
/// observer's bandwidth, where the standard EHGO's rolls off like `1/ω` and the cascaded
/// EHGO's is flat (see [`analysis`](crate::analysis) for the numbers). The paper's `N` and
/// `D(ℓ)` matrices are written out above with `ℓ = 1/ε`; its output `x̂ = (ξ11, ξ21, ξ22)` is
/// the one taken here.
///
/// Discretised as a one-step predictor on the exact sampled chain (`x3` held over a sample),
/// with the matched-pole gains of [`low_power_gains`]: the error obeys
/// `ε_{k+1} = F ε_k + [0,0,0,1]ᵀΔx3_k` whatever the known input, with the poles of `F` at
/// `e^(hσ_i/ε)`, stable for every `h/ε`.
///
/// ```
/// use ehgo::{LowPowerEhgo, LowPowerEhgoParams, Observer};
/// use nalgebra::Vector1;
/// let mut observer = LowPowerEhgo::<f32, 1>::new(&LowPowerEhgoParams::binomial(0.05, 1e-3))?;
/// let estimate = observer.observe(&Vector1::new(0.0))?;
/// observer.propagate(&Vector1::new(0.0))?;
/// # let _ = estimate;
/// # Ok::<(), ehgo::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPowerEhgo<T: RealField + Copy, const N: usize> {
    config: PredictorConfig<T, N, 4>,
    known_acceleration: SVector<T, N>,
    state: LowPowerEhgoState<T, N>,
    /// Started or not, and the restarts: state, next to the state words.
    gate: Gate<T>,
}

/// The state words of a [`LowPowerEhgo`]: `[ξ11 − reference, ξ12, ξ21 = x̂2, ξ22 = x̂3]`
/// (`ξ12` is block 1's velocity).
type LowPowerEhgoState<T, const N: usize> = PredictorState<T, N, 4>;

impl<T: RealField + Copy, const N: usize> LowPowerEhgo<T, N> {
    /// Builds the observer. It has seen no measurement yet: the first one given to
    /// `observe` starts it at rest there (as `reset_at_rest` would), so forgetting the reset
    /// costs no peaking.
    ///
    /// # Errors
    /// What [`low_power_gains`] refuses, and an input gain that is zero, non-finite or
    /// singular.
    pub fn new(params: &LowPowerEhgoParams<N>) -> Result<Self, Error> {
        let h = crate::range::check_channels_and_period::<N>(params.sample_period)?;
        let mut gains = [SVector::<T, N>::zeros(); 4];
        let mut advisories = Advisories::default();
        let mut amplification = 1.0_f64;
        for (i, &eps) in params.epsilon.iter().enumerate() {
            let channel = low_power_gains(params.gains, eps, h)?;
            amplification =
                amplification.max(channel.iter().map(|g| 1.0 + g.abs()).product::<f64>());
            for (gain, value) in gains.iter_mut().zip(channel) {
                if let Some(g) = gain.get_mut(i) {
                    *g = to_scalar(value, "discrete gains", true)?;
                }
            }
            advisories = advisories.merge(Advisories::of(Discretization::MatchedPole, h / eps));
        }
        Ok(LowPowerEhgo {
            config: PredictorConfig::new(
                gains,
                amplification,
                h,
                0.5 * h * h,
                params.input_gain,
                advisories,
            )?,
            known_acceleration: SVector::zeros(),
            state: LowPowerEhgoState::default(),
            gate: Gate::unstarted(),
        })
    }

    /// The magnitudes this observer accepts (see [`InputRange`]).
    #[must_use]
    pub fn input_range(&self) -> InputRange<T> {
        self.config.range
    }

    /// The discrete gains `[L11, L12, L21, L22]` per channel.
    #[must_use]
    pub fn gains(&self) -> [SVector<T, N>; 4] {
        self.config.gains
    }

    /// What the design flags (see [`Advisories`]): `h/ε > 1` on some channel.
    #[must_use]
    pub fn advisories(&self) -> Advisories {
        self.config.advisories
    }

    /// The words after one predictor step from `start` (the shared step flushes and checks
    /// them).
    #[inline(always)]
    fn next_words(&self, start: &StepStart<T, N>) -> [SVector<T, N>; 4] {
        let h = self.config.sample_period;
        let [l11, l12, l21, l22] = &self.config.gains;
        let [_, velocity_1, rate, disturbance] = self.state.words;
        let (e, acceleration) = (&start.innovation, start.acceleration);
        let block_innovation = velocity_1 - rate;
        [
            start.offset
                + velocity_1 * h
                + acceleration * self.config.half_h_squared
                + l11.component_mul(e),
            velocity_1 + acceleration * h + l12.component_mul(e),
            rate + acceleration * h + l21.component_mul(&block_innovation),
            disturbance + l22.component_mul(&block_innovation),
        ]
    }
}

predictor::predictor_impls!(LowPowerEhgo, 4);
gate::observer_impls!(LowPowerEhgo);

impl<T: RealField + Copy, const N: usize> Gated<T, N> for LowPowerEhgo<T, N> {
    gate::gated_fields!(range: config.range, input: config.input);

    #[inline(always)]
    fn observe_in_range(&mut self, y: &SVector<T, N>) -> Result<Estimate<T, N>, Error> {
        let innovation = self.state.innovation(y);
        // With an in-range measurement only an unusable state makes this non-finite.
        if !innovation.all_finite() {
            self.state = PredictorState::restarted(y);
            self.gate.count_restart();
            return Ok(self.current_estimate());
        }
        self.state.pending = Some((*y, innovation));
        Ok(self.current_estimate())
    }

    fn current_estimate(&self) -> Estimate<T, N> {
        self.state.estimate()
    }

    predictor::predictor_starts!();
}

impl ChannelModel {
    /// Channel `channel` of a [`LowPowerEhgo`] built from `params`; states
    /// `(ξ11, ξ12, ξ21, ξ22)`.
    ///
    /// # Errors
    /// What [`low_power_gains`] refuses, and [`Error::ChannelOutOfRange`] when `channel ≥ N`.
    pub fn low_power<const N: usize>(
        params: &LowPowerEhgoParams<N>,
        channel: usize,
    ) -> Result<Self, Error> {
        let eps = crate::analysis::channel_value(&params.epsilon, channel)?;
        let h = params.sample_period;
        let [l11, l12, l21, l22] = low_power_gains(params.gains, eps, h)?;
        let half_h2 = 0.5 * h * h;
        let a = [
            [1.0 - l11, h, 0.0, half_h2],
            [-l12, 1.0, 0.0, h],
            [0.0, l21, 1.0 - l21, h],
            [0.0, l22, -l22, 1.0],
        ];
        let b_nu = [half_h2, h, h, 0.0];
        let c = [[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
        Ok(ChannelModel::from_rows(
            a,
            [l11, l12, 0.0, 0.0],
            b_nu,
            c,
            [0.0; 2],
            h,
        ))
    }
}
