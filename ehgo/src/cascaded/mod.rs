//! The paper's cascaded extended high-gain observer.

use nalgebra::{RealField, SVector};

use crate::gate::{self, Gate, Gated};
use crate::observer::InputMap;
use crate::stage::chain::Chain;
use crate::{Advisories, Cascade, Error, Estimate, HighGainStage, InputRange, Stage};

mod params;

pub use params::{CascadedEhgoParams, CascadedGains};

/// The cascaded extended high-gain observer of the perching-drone paper (its Section IV),
/// over `N` channels of `x1' = x2`, `x2' = x3 + ν`, `y = x1`:
///
/// ```text
/// stage 1:  ξ1' = (l1/ε)(y − ξ1),           x̂2 = (l1/ε)(y − ξ1)     velocity (a dirty derivative of y)
/// stage 2:  ξ2' = (l2/ε)(x̂2 − ξ2) + ν,      x̂3 = (l2/ε)(x̂2 − ξ2)    lumped disturbance
/// ν = b0·u + κ   (b0 = 1/m0, or M0⁻¹ for attitude; κ an optional known acceleration)
/// ```
///
/// It is a [`Cascade`] of two [`HighGainStage`]s plus the input map. The estimation error is
/// `O(ε)` in both `x̂2` (`= τ1 × acceleration` in steady state) and `x̂3`, for any nominal
/// gain of the right sign in continuous time; see the crate docs for the exact sampled
/// bounds the tests prove.
///
/// Sign convention: `y` is the measured output minus its reference (`s − s_d`), so that
/// `b0 = +1/m0` (the paper's `x_p1 = s_d − s` contradicts its own model; `observer-math`
/// §3.5 #5). Feed a known acceleration such as gravity through
/// [`set_known_acceleration`](crate::Observer::set_known_acceleration) or let `x̂3` absorb it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CascadedEhgo<T: RealField + Copy, const N: usize> {
    // Configuration, fixed at construction.
    input: InputMap<T, N>,
    range: InputRange<T>,
    // State.
    stages: Cascade<HighGainStage<T, N>, HighGainStage<T, N>>,
    known_acceleration: SVector<T, N>,
    /// Started or not, and the restarts: state, with the stages' own.
    gate: Gate<T>,
}

impl<T: RealField + Copy, const N: usize> CascadedEhgo<T, N> {
    /// Builds the observer. It has seen no measurement yet: the first one given to
    /// `observe` starts it at rest there (as `reset_at_rest` would), so forgetting the reset
    /// costs no peaking.
    ///
    /// # Errors
    /// A typed [`Error`] naming the first invalid parameter: `l1`, `l2`, `epsilon`,
    /// `sample_period` non-positive or non-finite; forward Euler with `h·l/ε ≥ 2`; an input
    /// gain that is zero, non-finite or singular; `r_max·β2 ≥ 2` ([`Error::GainRatioTooLarge`],
    /// with the channel and the product); [`Error::NoChannels`]
    /// for `N = 0`.
    pub fn new(params: &CascadedEhgoParams<N>) -> Result<Self, Error> {
        let d = params.discretization;
        let h = crate::range::check_channels_and_period::<N>(params.sample_period)?;
        let velocity = HighGainStage::with_gain_name(params.l1, params.epsilon, h, d, "l1")?;
        let disturbance = HighGainStage::with_gain_name(params.l2, params.epsilon, h, d, "l2")?;
        if let Some(r_max) = params.max_gain_ratio {
            crate::discretization::positive(r_max, "max_gain_ratio")?;
            for (channel, (&l2, &eps)) in params.l2.iter().zip(params.epsilon.iter()).enumerate() {
                let product = r_max * d.beta(h * l2 / eps);
                if product >= 2.0 {
                    return Err(Error::GainRatioTooLarge { channel, product });
                }
            }
        }
        let (input, input_norm) = params.input_gain.converted()?;
        let range = cascade_range(
            velocity.amplification(),
            disturbance.amplification(),
            h,
            input_norm,
        )?;
        Ok(CascadedEhgo {
            input,
            range,
            stages: Cascade::new(velocity, disturbance),
            known_acceleration: SVector::zeros(),
            gate: Gate::unstarted(),
        })
    }

    /// The magnitudes this observer accepts (see [`InputRange`]).
    #[must_use]
    pub fn input_range(&self) -> InputRange<T> {
        self.range
    }

    /// The known acceleration the observer's model predicts for the applied input `u`:
    /// `b0·u + κ`.
    #[must_use]
    #[inline]
    pub fn known_acceleration_for(&self, applied: &SVector<T, N>) -> SVector<T, N> {
        self.input.apply(applied) + self.known_acceleration
    }

    /// The stages and the input map, for an observer built around this one.
    pub(crate) fn into_parts(
        self,
    ) -> (
        Cascade<HighGainStage<T, N>, HighGainStage<T, N>>,
        InputMap<T, N>,
    ) {
        (self.stages, self.input)
    }

    /// The two stages (velocity, then disturbance).
    #[must_use]
    pub fn stages(&self) -> &Cascade<HighGainStage<T, N>, HighGainStage<T, N>> {
        &self.stages
    }

    /// What the design flags (see [`Advisories`]).
    #[must_use]
    pub fn advisories(&self) -> Advisories {
        self.stages.advisories()
    }

    /// `true` when every number in the state is finite (always, by construction).
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.stages.head().is_finite() && self.stages.tail().is_finite()
    }

    /// `β_i = 1 − e^(−h·l_i/ε_i)` of the two stages (velocity, disturbance), per channel, in
    /// `f64` ([`HighGainStage::beta`]): the fraction of the innovation each stage takes per
    /// sample, from which the crate's error bounds are built (`C2 = h(1/β1 − 1/2)`,
    /// `C3x = h/β2`).
    #[must_use]
    pub fn betas(&self) -> ([f64; N], [f64; N]) {
        (self.stages.head().beta(), self.stages.tail().beta())
    }
}

gate::observer_impls!(CascadedEhgo);

impl<T: RealField + Copy, const N: usize> Gated<T, N> for CascadedEhgo<T, N> {
    gate::gated_fields!(range: range, input: input);

    #[inline(always)]
    fn observe_in_range(&mut self, y: &SVector<T, N>) -> Result<Estimate<T, N>, Error> {
        let ((rate, disturbance), restarted) =
            crate::stage::observe_or_restart(&mut self.stages, y)?;
        if restarted {
            self.gate.count_restart();
        }
        Ok(Estimate { rate, disturbance })
    }

    fn current_estimate(&self) -> Estimate<T, N> {
        let (rate, disturbance) = self.stages.rates();
        Estimate { rate, disturbance }
    }

    #[inline(always)]
    fn start_at_rest(&mut self, y: &SVector<T, N>) {
        self.stages.set_at_rest(y);
    }

    fn start_at(&mut self, y: &SVector<T, N>, estimate: &Estimate<T, N>) -> Result<(), Error> {
        self.stages
            .reset_to(y, &(estimate.rate, estimate.disturbance))
    }

    #[inline(always)]
    fn advance_known(&mut self, nu: &SVector<T, N>) -> Result<(), Error> {
        // The stages' own check of the new residual only fires for an unusable state (the
        // input is in range), which restarts.
        if crate::stage::propagate_or_restart(&mut self.stages, nu)? {
            self.gate.count_restart();
        }
        Ok(())
    }
}

/// The range of a two-stage cascade with stage amplifications `a1`, `a2` (see
/// [`InputRange`]): `|y| ≤ H/(a1·a2)`, `|x̂2| ≤ H/(a2(1+h))`, `|κ|, |ν|, |x̂3| ≤ H/(1+h)²`,
/// `|u| ≤ H/((1+h)²‖B‖∞)`, `H = T::MAX·2⁻³²`.
pub(crate) fn cascade_range<T: RealField + Copy>(
    a1: f64,
    a2: f64,
    sample_period: f64,
    input_norm: f64,
) -> Result<InputRange<T>, Error> {
    let hold = 1.0 + sample_period;
    InputRange::from_gains(a1 * a2, a2 * hold, hold * hold, input_norm)
}

/// A state no in-range measurement can be differentiated from cannot arise through the
/// public API (the stated range keeps a margin of `2^32`), so it is planted here: the
/// observer restarts at rest on the measurement, the call succeeds at rest, and the restart
/// is counted.
#[cfg(test)]
mod unusable_state {
    use crate::stage::chain::Chain;
    use crate::{CascadedEhgo, CascadedEhgoParams, ChannelObserver, Estimate, Observer};
    use nalgebra::Vector1;

    #[test]
    fn observing_from_an_unusable_state_restarts_and_counts() {
        let params = CascadedEhgoParams::<1>::uniform(4.0, 1.0, 0.02, 1e-3);
        let mut o = CascadedEhgo::<f32, 1>::new(&params).unwrap();
        o.reset_at_rest(&Vector1::new(0.0)).unwrap();
        o.stages.set_at_rest(&Vector1::new(f32::MAX * 0.5));
        assert_eq!(o.observe(&Vector1::new(0.25)), Ok(Estimate::zero()));
        assert_eq!(o.restarts(), 1);
        // At rest on the measurement: the next sample is a normal one.
        assert_eq!(o.observe(&Vector1::new(0.25)), Ok(Estimate::zero()));
        o.propagate(&Vector1::new(0.0)).unwrap();
        assert!(o.observe(&Vector1::new(0.5)).unwrap().rate[0] > 0.0);
        assert_eq!(o.restarts(), 1);
    }
}
