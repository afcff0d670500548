//! Low-pass filtering of the measurement in front of a high-gain cascade (Khalil, *High-Gain
//! Observers in Nonlinear Feedback Control*, ch. 8; Astolfi, Zaccarian & Jungers, SCL 2021).

use nalgebra::{RealField, SVector};

use crate::analysis::ChannelModel;
use crate::discretization::to_scalar;
use crate::gate::{self, Gate, Gated};
use crate::observer::InputMap;
use crate::stage::chain::{AllFinite, Chain};
use crate::{
    Advisories, Cascade, CascadedEhgoParams, Discretization, Error, Estimate, HighGainStage,
    InputRange, Stage,
};

/// A first-order low-pass filter over `N` channels, `w_f = w/(1 + τ_f s)`, as a [`Stage`]
/// that goes **in front of** a cascade: `Cascade::new(LowPassStage, cascade)`.
///
/// Discretised like the high-gain stages: `w_f,k = w_f,k−1 + γ(w_k − w_f,k−1)` with
/// `γ = 1 − e^(−h/τ_f)` (matched pole) or `h/τ_f` (forward Euler, refused at `≥ 2`). Unit DC
/// gain. Its known input is `()`: a filter cannot be the last stage that receives `ν`.
///
/// Stored as the previous input and the lag `w_prev − w_f`, which is small, so that `f32`
/// keeps its digits at large `|w|` like [`HighGainStage`]. The filter steps once per
/// instant, as the high-gain stages do: observing the same instant twice replaces the first
/// observation (the lag of the filter before the instant is kept until the propagation).
///
/// ```
/// use ehgo::{Discretization, LowPassStage, Stage};
/// use nalgebra::Vector1;
///
/// let mut f = LowPassStage::<f64, 1>::new([0.01], 1e-3, Discretization::MatchedPole)?;
/// let mut once = f;
/// f.observe(&Vector1::new(5.0))?;
/// let twice = f.observe(&Vector1::new(1.0))?;
/// assert_eq!(once.observe(&Vector1::new(1.0))?, twice);
/// # Ok::<(), ehgo::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPassStage<T: RealField + Copy, const N: usize> {
    config: FilterConfig<T, N>,
    state: FilterState<T, N>,
}

/// The coefficients of a [`LowPassStage`], fixed at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FilterConfig<T: RealField + Copy, const N: usize> {
    /// `1 − γ` per channel.
    retain: SVector<T, N>,
    /// Flushes decayed lags (see `range::flush_constant`).
    flush: T,
    advisories: Advisories,
    /// The filter's peak gain (1 unless forward Euler rings).
    amplification: f64,
}

#[cfg(test)]
impl<T: RealField + Copy, const N: usize> crate::range::StateWords<T> for FilterState<T, N> {
    fn state_words(&self, visit: &mut dyn FnMut(T)) {
        for v in [&self.previous_signal, &self.lag, &self.prior_lag] {
            v.iter().for_each(|&x| visit(x));
        }
    }
}

/// The state words of a [`LowPassStage`]; the default is at rest on a zero signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterState<T: RealField + Copy, const N: usize> {
    previous_signal: SVector<T, N>,
    /// `w_prev − w_f`.
    lag: SVector<T, N>,
    /// `w_prev − w_f` with the filter as it was before this instant's observation: what a
    /// second observation of the same instant corrects instead (so that it replaces the
    /// first). Equal to `lag` after a propagation.
    prior_lag: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> Default for FilterState<T, N> {
    fn default() -> Self {
        FilterState {
            previous_signal: SVector::zeros(),
            lag: SVector::zeros(),
            prior_lag: SVector::zeros(),
        }
    }
}

/// A correction of one [`LowPassStage`], not yet committed (crate-private: the module is).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPassCorrection<T: RealField + Copy, const N: usize> {
    signal: SVector<T, N>,
    /// `w − w_f` before the correction.
    prior_lag: SVector<T, N>,
    lag: SVector<T, N>,
    filtered: SVector<T, N>,
}

/// `γ` per channel for time constants `tau` at period `h`.
fn filter_gains<const N: usize>(
    tau: &[f64; N],
    sample_period: f64,
    discretization: Discretization,
) -> Result<([f64; N], Advisories), Error> {
    crate::range::check_channels_and_period::<N>(sample_period)?;
    let mut gamma = [0.0; N];
    let mut advisories = Advisories::default();
    for (channel, (g, &t)) in gamma.iter_mut().zip(tau.iter()).enumerate() {
        crate::discretization::positive(t, "filter_time_constant")?;
        let (x, beta) =
            discretization.checked_beta(1.0, t, sample_period, "filter_time_constant", channel)?;
        *g = beta;
        advisories = advisories.merge(Advisories::of(discretization, x));
    }
    Ok((gamma, advisories))
}

impl<T: RealField + Copy, const N: usize> LowPassStage<T, N> {
    /// A filter with time constants `tau` \[s\] per channel at sampling period `h` \[s\], at
    /// rest on a zero signal.
    ///
    /// # Errors
    /// [`Error::NonPositive`] / [`Error::NonFinite`] naming `filter_time_constant` or
    /// `sample_period`; [`Error::UnstableStage`] for forward Euler with `h/τ ≥ 2`;
    /// [`Error::Unrepresentable`] for a `τ` so long against `h` that the retain factor
    /// `1 − γ ≈ 1 − h/τ` rounds to 1 in `T` (`τ` beyond about `2h/ε_T`, `1.7·10⁷·h` in
    /// `f32`): such a filter would never pass the measurement.
    pub fn new(
        tau: [f64; N],
        sample_period: f64,
        discretization: Discretization,
    ) -> Result<Self, Error> {
        let (gamma, advisories) = filter_gains(&tau, sample_period, discretization)?;
        let mut retain = SVector::<T, N>::zeros();
        let mut amplification = 1.0_f64;
        for ((r, &g), &t) in retain.iter_mut().zip(gamma.iter()).zip(tau.iter()) {
            *r = to_scalar(1.0 - g, "filter_time_constant", false)?;
            if *r >= T::one() {
                let unit_roundoff = nalgebra::try_convert::<T, f64>(T::default_epsilon())
                    .unwrap_or(f64::EPSILON)
                    / 2.0;
                return Err(Error::Unrepresentable {
                    name: "filter_time_constant",
                    value: t,
                    bound: sample_period / unit_roundoff,
                });
            }
            amplification = amplification.max(crate::stage::ringing(g));
        }
        Ok(LowPassStage {
            config: FilterConfig {
                retain,
                flush: crate::range::flush_constant(),
                advisories,
                amplification,
            },
            state: FilterState::default(),
        })
    }

    /// The filtered signal at the last committed sample.
    #[must_use]
    pub fn filtered(&self) -> SVector<T, N> {
        self.state.previous_signal - self.state.lag
    }
}

/// Its rate is the filtered signal, and it takes no known input (`()`).
impl<T: RealField + Copy, const N: usize> Stage for LowPassStage<T, N> {
    type Signal = SVector<T, N>;
    type Rate = SVector<T, N>;
    type Known = ();
    type Rates = SVector<T, N>;

    fn rates(&self) -> SVector<T, N> {
        self.filtered()
    }

    fn last_rate(&self) -> SVector<T, N> {
        self.filtered()
    }

    fn advisories(&self) -> Advisories {
        self.config.advisories
    }

    fn is_finite(&self) -> bool {
        // `prior_lag` needs no check of its own: `lag = (1 − γ)·prior_lag` (flushed), so a
        // non-finite `prior_lag` makes `lag` non-finite too.
        self.state.previous_signal.all_finite() && self.state.lag.all_finite()
    }
}

impl<T: RealField + Copy, const N: usize> Chain<SVector<T, N>, SVector<T, N>, (), SVector<T, N>>
    for LowPassStage<T, N>
{
    type Correction = LowPassCorrection<T, N>;
    type State = FilterState<T, N>;

    #[inline]
    fn correct(&self, signal: &SVector<T, N>) -> LowPassCorrection<T, N> {
        // w − w_f,new = (1 − γ)(w − w_f,old), with w − w_f,old = (w − w_prev) + prior lag
        // (w_f,old the filter before this instant's observation, so that observing the same
        // instant again replaces the first observation). A lag decayed to nothing becomes
        // zero, not a subnormal (`range::flush_constant`).
        let prior_lag = (signal - self.state.previous_signal) + self.state.prior_lag;
        let lag = crate::range::flushed(
            self.config.retain.component_mul(&prior_lag),
            self.config.flush,
        );
        LowPassCorrection {
            signal: *signal,
            prior_lag,
            lag,
            filtered: signal - lag,
        }
    }

    #[inline]
    fn correction_rates(correction: &LowPassCorrection<T, N>) -> SVector<T, N> {
        correction.filtered
    }

    #[inline]
    fn correction_output(correction: &LowPassCorrection<T, N>) -> SVector<T, N> {
        correction.filtered
    }

    #[inline]
    fn commit(&mut self, correction: &LowPassCorrection<T, N>) {
        self.state = FilterState {
            previous_signal: correction.signal,
            lag: correction.lag,
            prior_lag: correction.prior_lag,
        };
    }

    /// Closes the instant: the filter's output becomes the one the next observation starts
    /// from.
    #[inline]
    fn advance(&mut self, _known: &()) -> Result<(), Error> {
        self.coast();
        Ok(())
    }

    #[inline]
    fn coast(&mut self) {
        self.state.prior_lag = self.state.lag;
    }

    fn set_at_rest(&mut self, signal: &SVector<T, N>) {
        self.state = FilterState {
            previous_signal: *signal,
            lag: SVector::zeros(),
            prior_lag: SVector::zeros(),
        };
    }

    fn set_to(&mut self, signal: &SVector<T, N>, filtered: &SVector<T, N>) {
        let lag = signal - filtered;
        self.state = FilterState {
            previous_signal: *signal,
            lag,
            prior_lag: lag,
        };
    }

    fn state(&self) -> FilterState<T, N> {
        self.state
    }

    fn restore(&mut self, state: &FilterState<T, N>) {
        self.state = *state;
    }

    fn last_signal(&self) -> SVector<T, N> {
        self.state.previous_signal
    }
}

/// Parameters of a [`FilteredCascadedEhgo`]: the cascaded EHGO's, plus the time constant
/// `τ_f` of the measurement filter per channel \[s\].
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilteredCascadedEhgoParams<const N: usize> {
    /// The cascade behind the filter (its discretisation is also the filter's).
    pub cascaded: CascadedEhgoParams<N>,
    /// `τ_f` per channel \[s\].
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_arrays"))]
    pub filter_time_constant: [f64; N],
}

impl<const N: usize> FilteredCascadedEhgoParams<N> {
    /// The cascade's parameters with the same `τ_f` on every channel.
    #[must_use]
    pub fn new(cascaded: CascadedEhgoParams<N>, filter_time_constant: f64) -> Self {
        FilteredCascadedEhgoParams {
            cascaded,
            filter_time_constant: [filter_time_constant; N],
        }
    }

    /// The cascade's parameters with `τ_f` per channel.
    #[must_use]
    pub fn per_channel(cascaded: CascadedEhgoParams<N>, filter_time_constant: [f64; N]) -> Self {
        FilteredCascadedEhgoParams {
            cascaded,
            filter_time_constant,
        }
    }
}

/// The cascaded EHGO behind a first-order low-pass filter of the measurement:
///
/// ```text
/// y_f = y/(1 + τ_f s),  ν_f = ν/(1 + τ_f s),  then the cascaded EHGO on (y_f, ν_f)
/// ```
///
/// The known acceleration goes through the same filter, so that the disturbance estimate is
/// the filtered disturbance with no bias from `ν` (`F·y = P·F·(x3 + ν)`: filter and plant
/// commute). The filter adds one pole at `−1/τ_f` in every estimate and turns the
/// cascade's flat high-frequency noise gain `l1 l2/ε²` into a roll-off; the price is a
/// slower disturbance estimate (the ramp error grows by `τ_f`, exactly `h(1/γ − 1)` sampled).
/// See [`analysis`](crate::analysis) for the numbers.
///
/// ```
/// use ehgo::{CascadedEhgoParams, FilteredCascadedEhgo, FilteredCascadedEhgoParams, Observer};
/// use nalgebra::Vector1;
/// let params = FilteredCascadedEhgoParams::new(CascadedEhgoParams::<1>::uniform(2.0, 1.0, 0.05, 1e-3), 0.01);
/// let mut observer = FilteredCascadedEhgo::<f32, 1>::new(&params)?;
/// let estimate = observer.observe(&Vector1::new(0.0))?;
/// observer.propagate(&Vector1::new(0.0))?;
/// # let _ = estimate;
/// # Ok::<(), ehgo::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilteredCascadedEhgo<T: RealField + Copy, const N: usize> {
    // Configuration, fixed at construction.
    /// The filter of the known acceleration (same `γ` as the measurement's).
    input_filter_retain: SVector<T, N>,
    input: InputMap<T, N>,
    range: InputRange<T>,
    // State.
    stages: Cascade<LowPassStage<T, N>, Cascade<HighGainStage<T, N>, HighGainStage<T, N>>>,
    filtered_input: SVector<T, N>,
    known_acceleration: SVector<T, N>,
    /// Started or not, and the restarts: state, with the stages' and `filtered_input`.
    gate: Gate<T>,
}

impl<T: RealField + Copy, const N: usize> FilteredCascadedEhgo<T, N> {
    /// Builds the observer, unstarted as [`CascadedEhgo::new`](crate::CascadedEhgo::new)
    /// leaves one: its first measurement starts it at rest.
    ///
    /// # Errors
    /// What [`CascadedEhgo::new`](crate::CascadedEhgo::new) refuses, and a non-positive,
    /// non-finite or (forward Euler) unstable `filter_time_constant`.
    pub fn new(params: &FilteredCascadedEhgoParams<N>) -> Result<Self, Error> {
        let c = &params.cascaded;
        // The cascade with its own checks (max_gain_ratio included), behind the filter.
        let (cascade, input) = crate::CascadedEhgo::<T, N>::new(c)?.into_parts();
        let (velocity, disturbance) = (cascade.head(), cascade.tail());
        let h = c.sample_period;
        let filter = LowPassStage::new(params.filter_time_constant, h, c.discretization)?;
        let (_, input_norm) = c.input_gain.converted::<T>()?;
        // The filter multiplies y and ν by at most its peak gain before the cascade's.
        let af = filter.config.amplification;
        let hold = 1.0 + h;
        let (a1, a2) = (velocity.amplification(), disturbance.amplification());
        let range = InputRange::from_gains(af * a1 * a2, a2 * hold, af * hold * hold, input_norm)?;
        Ok(FilteredCascadedEhgo {
            input_filter_retain: filter.config.retain,
            input,
            range,
            stages: Cascade::new(filter, cascade),
            filtered_input: SVector::zeros(),
            known_acceleration: SVector::zeros(),
            gate: Gate::unstarted(),
        })
    }

    /// The filter and the two stages.
    #[must_use]
    pub fn stages(
        &self,
    ) -> &Cascade<LowPassStage<T, N>, Cascade<HighGainStage<T, N>, HighGainStage<T, N>>> {
        &self.stages
    }

    /// The magnitudes this observer accepts (see [`InputRange`]): those of the cascade
    /// behind it, divided by the filter's peak gain (1 for the matched pole).
    #[must_use]
    pub fn input_range(&self) -> InputRange<T> {
        self.range
    }

    /// One step with an in-range `ν`: a failure can only come from an unusable state, which
    /// restarts at rest on the last measurement (with the input filter restarted too).
    #[inline(always)]
    fn advance(&mut self, nu: &SVector<T, N>) -> Result<(), Error> {
        if self.try_advance(nu) {
            return Ok(());
        }
        self.restart_and_advance(nu)
    }

    /// The cold path of [`advance`](Self::advance): restart at rest on the last measurement.
    #[cold]
    #[inline]
    fn restart_and_advance(&mut self, nu: &SVector<T, N>) -> Result<(), Error> {
        let last = self.stages.last_signal();
        self.stages.set_at_rest(&last);
        self.filtered_input = SVector::zeros();
        // From rest an in-range ν always fits; if not, the observer stays at rest.
        let _ = self.try_advance(nu);
        self.gate.count_restart();
        Ok(())
    }

    #[inline(always)]
    fn try_advance(&mut self, nu: &SVector<T, N>) -> bool {
        // ν_f,k = ν_f,k−1 + γ(ν_k − ν_f,k−1) = ν_k − (1 − γ)(ν_k − ν_f,k−1).
        // A filtered input decayed to nothing becomes zero (`range::flush_constant`).
        let filtered = crate::range::flushed(
            nu - self
                .input_filter_retain
                .component_mul(&(nu - self.filtered_input)),
            self.stages.head().config.flush,
        );
        // A non-finite filtered input makes the last stage's new residual non-finite, which
        // its own check refuses: one check covers both.
        if self.stages.advance(&filtered).is_ok() {
            self.filtered_input = filtered;
            true
        } else {
            false
        }
    }

    /// What the design flags (see [`Advisories`]).
    #[must_use]
    pub fn advisories(&self) -> Advisories {
        self.stages.advisories()
    }

    #[cfg(test)]
    pub(crate) fn filtered_input_state(&self) -> SVector<T, N> {
        self.filtered_input
    }

    /// `true` when every number in the state is finite (always, by construction).
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.stages.is_finite() && self.filtered_input.all_finite()
    }
}

gate::observer_impls!(FilteredCascadedEhgo);

impl<T: RealField + Copy, const N: usize> Gated<T, N> for FilteredCascadedEhgo<T, N> {
    gate::gated_fields!(range: range, input: input);

    #[inline(always)]
    fn observe_in_range(&mut self, y: &SVector<T, N>) -> Result<Estimate<T, N>, Error> {
        let ((_, (rate, disturbance)), restarted) =
            crate::stage::observe_or_restart(&mut self.stages, y)?;
        if restarted {
            self.filtered_input = SVector::zeros();
            self.gate.count_restart();
        }
        Ok(Estimate { rate, disturbance })
    }

    fn current_estimate(&self) -> Estimate<T, N> {
        let (_, (rate, disturbance)) = self.stages.rates();
        Estimate { rate, disturbance }
    }

    #[inline(always)]
    fn start_at_rest(&mut self, y: &SVector<T, N>) {
        self.stages.set_at_rest(y);
        self.filtered_input = SVector::zeros();
    }

    fn start_at(&mut self, y: &SVector<T, N>, estimate: &Estimate<T, N>) -> Result<(), Error> {
        // The filter starts settled on the measurement.
        let rates = (*y, (estimate.rate, estimate.disturbance));
        self.stages.reset_to(y, &rates)?;
        self.filtered_input = SVector::zeros();
        Ok(())
    }

    #[inline(always)]
    fn advance_known(&mut self, nu: &SVector<T, N>) -> Result<(), Error> {
        self.advance(nu)
    }
}

impl ChannelModel {
    /// The [`cascaded`](Self::cascaded) channel behind its measurement filter, states
    /// `(w_f,k−1, ξ1, ξ2, ν_f,k−1)`; refuses what [`FilteredCascadedEhgo::new`] and
    /// [`cascaded`](Self::cascaded) refuse.
    pub fn filtered_cascaded<const N: usize>(
        params: &FilteredCascadedEhgoParams<N>,
        channel: usize,
    ) -> Result<Self, Error> {
        let c = &params.cascaded;
        let base = ChannelModel::cascaded(c, channel)?;
        let tau = crate::analysis::channel_value(&params.filter_time_constant, channel)?;
        let h = c.sample_period;
        let (_, gamma) =
            c.discretization
                .checked_beta(1.0, tau, h, "filter_time_constant", channel)?;
        base.behind_low_pass(gamma)
    }
}

/// As for the cascaded EHGO: a planted unusable state restarts the filter and the cascade at
/// rest on the measurement (the filtered input too), and the restart is counted.
#[cfg(test)]
mod unusable_state {
    use crate::stage::chain::Chain;
    use crate::{
        CascadedEhgoParams, ChannelObserver, Estimate, FilteredCascadedEhgo,
        FilteredCascadedEhgoParams, Observer,
    };
    use nalgebra::Vector1;

    /// A one-channel filtered EHGO started at rest on the measurement `y`.
    fn started_at(y: f32) -> FilteredCascadedEhgo<f32, 1> {
        let c = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3);
        let mut o = FilteredCascadedEhgo::new(&FilteredCascadedEhgoParams::new(c, 0.005)).unwrap();
        o.reset_at_rest(&Vector1::new(y)).unwrap();
        o
    }

    #[test]
    fn observing_from_an_unusable_state_restarts_and_counts() {
        let mut o = started_at(0.0);
        o.propagate_acceleration(&Vector1::new(3.0)).unwrap();
        assert!(o.filtered_input_state()[0] != 0.0);
        o.stages.set_at_rest(&Vector1::new(f32::MAX * 0.5));
        assert_eq!(o.observe(&Vector1::new(0.25)), Ok(Estimate::zero()));
        assert_eq!(o.restarts(), 1);
        assert_eq!(o.filtered_input_state()[0], 0.0);
    }

    /// `is_finite` covers the filtered input as well as the stages (planted: no public call
    /// makes it non-finite).
    #[test]
    fn a_non_finite_filtered_input_is_not_finite() {
        let mut o = started_at(0.25);
        assert!(o.is_finite() && ChannelObserver::is_finite(&o));
        o.filtered_input = Vector1::new(f32::NAN);
        assert!(!o.is_finite());
        assert!(!ChannelObserver::is_finite(&o));
    }

    /// Propagating from an unusable state (a disturbance stage's rate and a filtered input
    /// whose sum overflows) restarts the filter, the cascade and the input filter at rest on
    /// the last measurement, advances from there, and counts the restart.
    #[test]
    fn propagating_from_an_unusable_state_restarts_and_counts() {
        let mut o = started_at(0.25);
        let y = Vector1::new(0.25);
        let rates = (y, (Vector1::zeros(), Vector1::new(-f32::MAX)));
        o.stages.set_to(&y, &rates);
        o.filtered_input = Vector1::new(-f32::MAX);
        assert_eq!(o.propagate_acceleration(&Vector1::new(0.0)), Ok(()));
        assert_eq!(o.restarts(), 1);
        assert_eq!(o.filtered_input_state()[0], 0.0);
        assert!(o.is_finite());
        assert_eq!(o.estimate(), Estimate::zero());
    }
}
