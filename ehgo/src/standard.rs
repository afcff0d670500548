//! Khalil's (standard) extended high-gain observer, the paper's baseline.

use nalgebra::{Matrix3, RealField, SVector};

use crate::InputRange;
use crate::discretization::{expm1, period_and_step, to_scalar};
use crate::gate::{self, Gate, Gated};
use crate::predictor::{self, PredictorConfig, PredictorState, StepStart};
use crate::stage::chain::AllFinite;
use crate::{Advisories, Discretization, Error, Estimate, InputGain};

/// Parameters of a [`StandardEhgo`] over `N` channels, in `f64`.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StandardEhgoParams<const N: usize> {
    /// `α = (α1, α2, α3)`: `s³ + α1 s² + α2 s + α3` must be Hurwitz. The binomial
    /// `(3, 3, 1)` puts a triple pole at `−1/ε`.
    pub alpha: [f64; 3],
    /// High-gain parameter `ε` per channel \[s\].
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))]
    pub epsilon: [f64; N],
    /// Sampling period `h` \[s\].
    pub sample_period: f64,
    /// [`MatchedPole`](Discretization::MatchedPole): the discrete design of
    /// `observer-math` §4.2, poles at `e^(hσ_i/ε)`. [`ForwardEuler`](Discretization::ForwardEuler):
    /// the continuous observer stepped by Euler, refused when unstable.
    pub discretization: Discretization,
    /// How the applied input becomes the known acceleration `ν`.
    pub input_gain: InputGain<N>,
    /// Return the filtered estimate `x̂_k|k` (which uses `y_k`) from
    /// [`observe`](crate::Observer::observe) instead of the one-step prediction `x̂_k|k−1`
    /// (default `false`, the predictor of `observer-math` §4.2). The recursion is the same:
    /// `x̂_k|k = x̂_k|k−1 + L_f(y_k − x̂1_k|k−1)` with `L = A_d·L_f`; a controller that uses the
    /// filtered estimate sees the measurement one sample earlier.
    pub filtered: bool,
}

impl<const N: usize> StandardEhgoParams<N> {
    /// The same parameters, returning the filtered estimate `x̂_k|k`.
    #[must_use]
    pub fn with_filtered_estimate(mut self) -> Self {
        self.filtered = true;
        self
    }

    /// Binomial gains `α = (3, 3, 1)`, the same `ε` on every channel, matched poles, `ν = u`.
    #[must_use]
    pub fn binomial(epsilon: f64, sample_period: f64) -> Self {
        StandardEhgoParams {
            alpha: [3.0, 3.0, 1.0],
            epsilon: [epsilon; N],
            sample_period,
            discretization: Discretization::MatchedPole,
            input_gain: InputGain::Acceleration,
            filtered: false,
        }
    }

    /// Binomial gains `α = (3, 3, 1)` with its own `ε` per channel (a triple pole at
    /// `−1/ε_i` on channel `i`), matched poles, `ν = u`, predictor estimate.
    ///
    /// ```
    /// use ehgo::{StandardEhgo, StandardEhgoParams};
    /// let params = StandardEhgoParams::binomial_per_channel([0.02, 0.05], 1e-3);
    /// assert_eq!(params.alpha, [3.0, 3.0, 1.0]);
    /// let observer = StandardEhgo::<f32, 2>::new(&params)?;
    /// # let _ = observer;
    /// # Ok::<(), ehgo::Error>(())
    /// ```
    #[must_use]
    pub fn binomial_per_channel(epsilon: [f64; N], sample_period: f64) -> Self {
        StandardEhgoParams {
            epsilon,
            ..Self::binomial(1.0, sample_period)
        }
    }

    /// The characteristic polynomial's `α` and `ε` per channel (matched poles, `ν = u`,
    /// predictor estimate).
    ///
    /// ```
    /// use ehgo::{StandardEhgo, StandardEhgoParams};
    ///
    /// // A triple pole at −1/ε on each channel, with its own ε.
    /// let params = StandardEhgoParams::per_channel([3.0, 3.0, 1.0], [0.02, 0.05], 1e-3);
    /// let observer = StandardEhgo::<f64, 2>::new(&params)?;
    /// # let _ = observer;
    /// # Ok::<(), ehgo::Error>(())
    /// ```
    #[must_use]
    pub fn per_channel(alpha: [f64; 3], epsilon: [f64; N], sample_period: f64) -> Self {
        StandardEhgoParams {
            alpha,
            epsilon,
            ..Self::binomial(1.0, sample_period)
        }
    }

    crate::observer::params_setters!(input_gain, discretization);
}

/// The standard extended high-gain observer (Khalil and co-workers) over `N` channels:
///
/// ```text
/// x̂1' = x̂2 + (α1/ε)(y − x̂1),   x̂2' = x̂3 + ν + (α2/ε²)(y − x̂1),   x̂3' = (α3/ε³)(y − x̂1)
/// ```
///
/// Discretised as a one-step predictor on the exact sampled model of the extended chain
/// (`x3` held over a sample):
/// `x̂_{k+1} = A_d x̂_k + B_d ν_k + L(y_k − x̂1_k)`, `A_d = [[1,h,h²/2],[0,1,h],[0,0,1]]`,
/// `B_d = [h²/2, h, 0]`. The estimation error obeys `e_{k+1} = (A_d − LC)e_k + [0,0,1]ᵀΔx3_k`
/// **whatever the input** (the known input cancels exactly, unlike the cascaded observer's).
/// With the default matched-pole design the poles of `A_d − LC` sit at `e^(hσ_i/ε)`, so the
/// observer and the nominal sampled closed loop are stable for every `h/ε`; the usual zero-
/// order hold of the continuous observer is not (it destabilises the closed loop from
/// `h/ε ≥ 0.5`, `observer-math` §4.2).
///
/// Being a predictor, the estimate at sample `k` is formed from `y_0 … y_{k−1}`: `observe`
/// records the innovation, `propagate` uses it. `x̂1` is stored relative to the last
/// measurement so that `f32` keeps its digits at large `|y|`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StandardEhgo<T: RealField + Copy, const N: usize> {
    config: PredictorConfig<T, N, 3>,
    /// `(L2 − h·L3, L3)` per channel when the filtered estimate is requested.
    filter_gains: Option<[SVector<T, N>; 2]>,
    known_acceleration: SVector<T, N>,
    state: StandardEhgoState<T, N>,
    /// Started or not, and the restarts: state, next to the state words.
    gate: Gate<T>,
}

/// The state words of a [`StandardEhgo`]: `[x̂1 − reference, x̂2, x̂3]`.
type StandardEhgoState<T, const N: usize> = PredictorState<T, N, 3>;

/// The discrete injection gains `L = [L1, L2, L3]` of one channel of the standard EHGO.
///
/// Matched poles: `A_d − LC` has the characteristic polynomial of `e^(hΛ/ε)`, `Λ` the
/// companion matrix of `s³ + α1 s² + α2 s + α3`; for `(3,3,1)` this is the closed form
/// `L = [3(1−ρ), (1−ρ)²(5+ρ)/(2h), (1−ρ)³/h²]`, `ρ = e^(−h/ε)`. Forward Euler:
/// `L = h·[α1/ε, α2/ε², α3/ε³]` with the chain's `h²/2` term dropped.
///
/// # Errors
/// [`Error::NotHurwitz`] for `alpha`, [`Error::NonPositive`]/[`Error::NonFinite`] for
/// `epsilon` or `sample_period`, [`Error::UnstableDiscretization`] when Euler is unstable.
pub fn discrete_gains(
    alpha: [f64; 3],
    epsilon: f64,
    sample_period: f64,
    discretization: Discretization,
) -> Result<[f64; 3], Error> {
    let [a1, a2, a3] = alpha;
    if !alpha.iter().all(|a| a.is_finite()) {
        return Err(Error::NonFinite("alpha"));
    }
    if !(a1 > 0.0 && a3 > 0.0 && a1 * a2 > a3) {
        return Err(Error::NotHurwitz("alpha"));
    }
    let (h, x) = period_and_step(epsilon, sample_period)?;
    let gains = match discretization {
        Discretization::ForwardEuler => {
            let gains = [x * a1, x * x * a2 / h, x * x * x * a3 / (h * h)];
            // z = 1 + w: the error polynomial in w is w³ + L1 w² + h L2 w + h² L3.
            if !schur_stable_in_w(gains[0], h * gains[1], h * h * gains[2]) {
                return Err(Error::UnstableDiscretization("epsilon"));
            }
            gains
        }
        Discretization::MatchedPole => {
            let companion = Matrix3::new(-a1, -a2, -a3, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
            let e = expm1(&(companion * x), 14);
            // Characteristic polynomial of e^(xΛ) − I:  w³ + d2 w² + d1 w + d0.
            let d2 = -e.trace();
            let d1 = e[(0, 0)] * e[(1, 1)] - e[(0, 1)] * e[(1, 0)] + e[(0, 0)] * e[(2, 2)]
                - e[(0, 2)] * e[(2, 0)]
                + e[(1, 1)] * e[(2, 2)]
                - e[(1, 2)] * e[(2, 1)];
            let d0 = -e.determinant();
            // A_d − LC has, in w = z − 1, the polynomial w³ + L1 w² + (hL2 + h²L3/2) w + h²L3.
            [d2, (d1 - d0 / 2.0) / h, d0 / (h * h)]
        }
    };
    if gains.iter().all(|g| g.is_finite()) {
        Ok(gains)
    } else {
        Err(Error::NonFinite("discrete gains"))
    }
}

/// Jury's test for `z³ + c2 z² + c1 z + c0` written in `w = z − 1` as
/// `w³ + p2 w² + p1 w + p0`.
fn schur_stable_in_w(p2: f64, p1: f64, p0: f64) -> bool {
    // Expand (z − 1)³ + p2 (z − 1)² + p1 (z − 1) + p0.
    let c2 = p2 - 3.0;
    let c1 = 3.0 - 2.0 * p2 + p1;
    let c0 = -1.0 + p2 - p1 + p0;
    let at_one = 1.0 + c2 + c1 + c0;
    let at_minus_one = -1.0 + c2 - c1 + c0;
    at_one > 0.0
        && at_minus_one < 0.0
        && c0.abs() < 1.0
        && (c0 * c0 - 1.0).abs() > (c0 * c2 - c1).abs()
}

impl<T: RealField + Copy, const N: usize> StandardEhgo<T, N> {
    /// Builds the observer. It has seen no measurement yet: the first one given to
    /// `observe` starts it at rest there (as `reset_at_rest` would), so forgetting the reset
    /// costs no peaking.
    ///
    /// # Errors
    /// A typed [`Error`] naming the first invalid parameter (see [`discrete_gains`]) or an
    /// input gain that is zero, non-finite or singular.
    pub fn new(params: &StandardEhgoParams<N>) -> Result<Self, Error> {
        let mut gains = [SVector::<T, N>::zeros(); 3];
        let mut filter = [SVector::<T, N>::zeros(); 2];
        let h = crate::range::check_channels_and_period::<N>(params.sample_period)?;
        let mut amplification = 1.0_f64;
        for (i, &eps) in params.epsilon.iter().enumerate() {
            let channel = discrete_gains(params.alpha, eps, h, params.discretization)?;
            amplification =
                amplification.max(channel.iter().map(|g| 1.0 + g.abs()).product::<f64>());
            for (gain, value) in gains.iter_mut().zip(channel) {
                if let Some(g) = gain.get_mut(i) {
                    *g = to_scalar(value, "discrete gains", true)?;
                }
            }
            // L_f = A_d⁻¹ L, rows 2 and 3 (the x̂2, x̂3 corrections).
            for (gain, value) in filter
                .iter_mut()
                .zip([channel[1] - h * channel[2], channel[2]])
            {
                if let Some(g) = gain.get_mut(i) {
                    *g = to_scalar(value, "discrete gains", false)?;
                }
            }
        }
        // h/ε > 1 on some channel: essentially finite differencing (both forms); forward Euler
        // above 1 rings (its stage poles turn negative).
        let advisories = params
            .epsilon
            .iter()
            .fold(Advisories::default(), |a, &eps| {
                a.merge(Advisories::of(params.discretization, h / eps))
            });
        let half_h_squared = match params.discretization {
            Discretization::MatchedPole => 0.5 * h * h,
            Discretization::ForwardEuler => 0.0,
        };
        Ok(StandardEhgo {
            config: PredictorConfig::new(
                gains,
                amplification,
                h,
                half_h_squared,
                params.input_gain,
                advisories,
            )?,
            filter_gains: params.filtered.then_some(filter),
            known_acceleration: SVector::zeros(),
            state: StandardEhgoState::default(),
            gate: Gate::unstarted(),
        })
    }

    /// The magnitudes this observer accepts (see [`InputRange`]).
    #[must_use]
    pub fn input_range(&self) -> InputRange<T> {
        self.config.range
    }

    /// What the design flags (see [`Advisories`]): `h/ε > 1` on some channel.
    #[must_use]
    pub fn advisories(&self) -> Advisories {
        self.config.advisories
    }

    /// The injection gains `[L1, L2, L3]` per channel.
    #[must_use]
    pub fn gains(&self) -> [SVector<T, N>; 3] {
        self.config.gains
    }

    /// `x̂1`, the estimate of the measured output at the current sample.
    #[must_use]
    pub fn output_estimate(&self) -> SVector<T, N> {
        self.state.first_estimate()
    }

    /// The words after one predictor step from `start` (the shared step flushes and checks
    /// them).
    #[inline(always)]
    fn next_words(&self, start: &StepStart<T, N>) -> [SVector<T, N>; 3] {
        let h = self.config.sample_period;
        let [l1, l2, l3] = &self.config.gains;
        let [_, rate, disturbance] = self.state.words;
        let (e, acceleration) = (&start.innovation, start.acceleration);
        [
            start.offset
                + rate * h
                + acceleration * self.config.half_h_squared
                + l1.component_mul(e),
            rate + acceleration * h + l2.component_mul(e),
            disturbance + l3.component_mul(e),
        ]
    }
}

predictor::predictor_impls!(StandardEhgo, 3);
gate::observer_impls!(StandardEhgo);

impl<T: RealField + Copy, const N: usize> Gated<T, N> for StandardEhgo<T, N> {
    gate::gated_fields!(range: config.range, input: config.input);

    #[inline(always)]
    fn observe_in_range(&mut self, y: &SVector<T, N>) -> Result<Estimate<T, N>, Error> {
        let innovation = self.state.innovation(y);
        self.state.pending = Some((*y, innovation));
        let estimate = self.current_estimate();
        // With an in-range measurement only an unusable state can make this non-finite; the
        // filtered estimate is checked too (it multiplies the innovation by up to ~1/h²).
        let usable = match self.filter_gains {
            Some(_) => estimate.all_finite(),
            None => innovation.all_finite(),
        };
        if usable {
            Ok(estimate)
        } else {
            self.state = PredictorState::restarted(y);
            self.gate.count_restart();
            Ok(self.current_estimate())
        }
    }

    fn current_estimate(&self) -> Estimate<T, N> {
        let predicted = self.state.estimate();
        match (self.filter_gains, self.state.pending) {
            (Some([l2, l3]), Some((_, innovation))) => Estimate {
                rate: predicted.rate + l2.component_mul(&innovation),
                disturbance: predicted.disturbance + l3.component_mul(&innovation),
            },
            _ => predicted,
        }
    }

    predictor::predictor_starts!();
}

#[cfg(test)]
mod tests {
    use super::schur_stable_in_w;

    /// Jury's last condition is strict: `(z² − ½z + 1)(z − ½)` has a pair of roots on the unit
    /// circle, and its `|c0² − 1| = |c0·c2 − c1| = ¾` exactly (every coefficient is dyadic).
    /// In `w = z − 1` it is `w³ + 2w² + 2.25w + 0.75`. Pulling the pair inside (`z² − ½z + 0.9`)
    /// makes it stable.
    #[test]
    fn roots_on_the_unit_circle_are_not_stable() {
        assert!(!schur_stable_in_w(2.0, 2.25, 0.75));
        // (z² − ½z + 0.9)(z − ½) = z³ − z² + 1.15z − 0.45: p2 = 2, p1 = 2.15, p0 = 0.7.
        assert!(schur_stable_in_w(2.0, 2.15, 0.7));
    }
}
