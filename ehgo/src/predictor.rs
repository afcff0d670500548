//! What the two one-step predictors on the exact sampled chain share (the standard EHGO and
//! the low-power one): a state whose first word is stored relative to the last measurement,
//! the sample `observe` records for `propagate`, the checked end of a step, and the restart
//! of an unusable state. Each observer writes only its step's arithmetic.

use nalgebra::{RealField, SVector};

use crate::discretization::to_scalar;
use crate::gate::Gated;
use crate::observer::InputMap;
use crate::stage::chain::AllFinite;
use crate::{Advisories, Error, Estimate, InputGain, InputRange};

/// The coefficients of a predictor with `G` gains per channel, fixed at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PredictorConfig<T: RealField + Copy, const N: usize, const G: usize> {
    /// The discrete injection gains, each per channel.
    pub(crate) gains: [SVector<T, N>; G],
    pub(crate) range: InputRange<T>,
    pub(crate) input: InputMap<T, N>,
    pub(crate) sample_period: T,
    /// `h²/2` for the exact sampled chain, zero for forward Euler.
    pub(crate) half_h_squared: T,
    /// Flushes decayed state words (see `range::flush_constant`).
    pub(crate) flush: T,
    pub(crate) advisories: Advisories,
}

impl<T: RealField + Copy, const N: usize, const G: usize> PredictorConfig<T, N, G> {
    /// The coefficients in `T`, from gains `gains` whose largest channel amplifies a
    /// measurement by `amplification = Π(1 + |L_i|)` per sample. The range:
    /// `|y| ≤ H/(amplification·(1+h)²)`, `|x̂2|, |x̂3|, |κ|, |ν| ≤ H/(1+h)²`.
    pub(crate) fn new(
        gains: [SVector<T, N>; G],
        amplification: f64,
        sample_period: f64,
        half_h_squared: f64,
        input_gain: InputGain<N>,
        advisories: Advisories,
    ) -> Result<Self, Error> {
        let (input, input_norm) = input_gain.converted()?;
        let h = to_scalar(sample_period, "sample_period", true)?;
        let half_h_squared = to_scalar(half_h_squared, "sample_period", false)?;
        let hold = (1.0 + sample_period) * (1.0 + sample_period);
        Ok(PredictorConfig {
            gains,
            range: InputRange::from_gains(amplification * hold, hold, hold, input_norm)?,
            input,
            sample_period: h,
            half_h_squared,
            flush: crate::range::flush_constant(),
            advisories,
        })
    }
}

/// The state of a predictor with `K` words: `words[0]` is the first estimate minus
/// `reference` (so that `f32` keeps its digits at large `|y|`), `words[K − 2]` is `x̂2` and
/// `words[K − 1]` is `x̂3`; the words between are other velocity estimates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PredictorState<T: RealField + Copy, const N: usize, const K: usize> {
    /// The measurement the first word is stored relative to.
    reference: SVector<T, N>,
    /// The first estimate minus `reference`, then the other estimates.
    pub(crate) words: [SVector<T, N>; K],
    /// `(y_k, y_k − x̂1_k)` once the current sample has been observed.
    pub(crate) pending: Option<(SVector<T, N>, SVector<T, N>)>,
}

/// Where a step starts from: the reference the new state is stored relative to (the observed
/// measurement, or the old reference when nothing was observed), the innovation (zero when
/// nothing was), the first estimate relative to that reference, and the acceleration the
/// chain integrates over the sample, `x̂3 + ν`.
pub(crate) struct StepStart<T: RealField + Copy, const N: usize> {
    pub(crate) reference: SVector<T, N>,
    pub(crate) innovation: SVector<T, N>,
    pub(crate) offset: SVector<T, N>,
    pub(crate) acceleration: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize, const K: usize> PredictorState<T, N, K> {
    /// Started on `y` with `estimate`: the first estimate on `y`, every velocity word at
    /// `estimate.rate`, the last at `estimate.disturbance`; nothing pending.
    pub(crate) fn starting(y: &SVector<T, N>, estimate: &Estimate<T, N>) -> Self {
        PredictorState {
            reference: *y,
            words: core::array::from_fn(|i| match i {
                0 => SVector::zeros(),
                i if i + 1 == K => estimate.disturbance,
                _ => estimate.rate,
            }),
            pending: None,
        }
    }

    /// At rest on `y`, as if it had just been observed with a zero innovation (the restart of
    /// an unusable state).
    pub(crate) fn restarted(y: &SVector<T, N>) -> Self {
        PredictorState {
            pending: Some((*y, SVector::zeros())),
            ..Self::starting(y, &Estimate::zero())
        }
    }

    /// The last measurement: the one observed at this sample, else the reference.
    pub(crate) fn last_measurement(&self) -> SVector<T, N> {
        self.pending.map_or(self.reference, |(y, _)| y)
    }

    /// The first estimate `x̂1`.
    pub(crate) fn first_estimate(&self) -> SVector<T, N> {
        self.reference + self.words[0]
    }

    /// The innovation `y − x̂1`.
    #[inline(always)]
    pub(crate) fn innovation(&self, y: &SVector<T, N>) -> SVector<T, N> {
        (y - self.reference) - self.words[0]
    }

    /// The estimate `(x̂2, x̂3)` the state holds.
    #[inline(always)]
    pub(crate) fn estimate(&self) -> Estimate<T, N> {
        Estimate {
            rate: self.words[K - 2],
            disturbance: self.words[K - 1],
        }
    }

    /// Where the next step with the known acceleration `nu` starts from.
    #[inline(always)]
    pub(crate) fn step_start(&self, nu: &SVector<T, N>) -> StepStart<T, N> {
        let acceleration = self.words[K - 1] + nu;
        match self.pending {
            // Relative to the new reference y_k: x̂1_k − y_k = −innovation.
            Some((y, innovation)) => StepStart {
                reference: y,
                innovation,
                offset: -innovation,
                acceleration,
            },
            None => StepStart {
                reference: self.reference,
                innovation: SVector::zeros(),
                offset: self.words[0],
                acceleration,
            },
        }
    }

    /// The state after a step to `words` (the first relative to `reference`), with words
    /// decayed to nothing made zero, not subnormal (`range::flush_constant`);
    /// [`Error::Overflow`] when one is not finite.
    #[inline(always)]
    pub(crate) fn advanced(
        reference: SVector<T, N>,
        mut words: [SVector<T, N>; K],
        flush: T,
    ) -> Result<Self, Error> {
        for v in &mut words {
            *v = crate::range::flushed(*v, flush);
        }
        // `&`, not `&&`: one test of all the words, no branch per word.
        if !words.iter().fold(true, |all, v| all & v.all_finite()) {
            return Err(Error::Overflow);
        }
        Ok(PredictorState {
            reference,
            words,
            pending: None,
        })
    }

    /// `true` when the reference and every word are finite.
    pub(crate) fn is_finite(&self) -> bool {
        self.reference.all_finite() && self.words.iter().all(|v| v.all_finite())
    }

    /// Every number in the state, pending sample included, for the tests that inspect it.
    #[cfg(test)]
    pub(crate) fn visit(&self, visit: &mut dyn FnMut(T)) {
        let pending = self.pending.iter().flat_map(|(y, e)| [y, e]);
        for v in core::iter::once(&self.reference)
            .chain(&self.words)
            .chain(pending)
        {
            v.iter().for_each(|&x| visit(x));
        }
    }
}

impl<T: RealField + Copy, const N: usize, const K: usize> Default for PredictorState<T, N, K> {
    /// At rest on a zero measurement.
    fn default() -> Self {
        Self::starting(&SVector::zeros(), &Estimate::zero())
    }
}

/// A predictor as the shared step needs it: its own arithmetic and its state. Implemented
/// through [`predictor_impls`], which writes the checked step around the observer's inherent
/// `next_words`.
pub(crate) trait Predictor<T: RealField + Copy, const N: usize, const K: usize>:
    Gated<T, N>
{
    /// One step with an in-range `ν`: [`Error::Overflow`] (state unchanged) only from an
    /// unusable state.
    fn step(&mut self, nu: &SVector<T, N>) -> Result<(), Error>;
    /// The state words.
    fn predictor_state(&mut self) -> &mut PredictorState<T, N, K>;
}

/// What a predictor `$observer<T, N>` with `$words` state words shares with the other: the
/// checked step around its inherent `next_words(&self, &StepStart) -> [SVector; $words]`
/// (its arithmetic alone, before the flush and the finiteness test), `is_finite`, and the
/// state visit of the unit tests. The observer keeps its coefficients in `config` (a
/// [`PredictorConfig`]) and its words in `state`.
macro_rules! predictor_impls {
    ($observer:ident, $words:literal) => {
        impl<T: RealField + Copy, const N: usize> $observer<T, N> {
            #[cfg(test)]
            pub(crate) fn visit_state(&self, visit: &mut dyn FnMut(T)) {
                self.state.visit(visit);
            }

            /// `true` when every number in the state is finite (always, by construction).
            #[must_use]
            pub fn is_finite(&self) -> bool {
                self.state.is_finite()
            }
        }

        impl<T: RealField + Copy, const N: usize> crate::predictor::Predictor<T, N, $words>
            for $observer<T, N>
        {
            #[inline(always)]
            fn step(&mut self, nu: &SVector<T, N>) -> Result<(), Error> {
                let start = self.state.step_start(nu);
                let next = self.next_words(&start);
                self.state = crate::predictor::PredictorState::advanced(
                    start.reference,
                    next,
                    self.config.flush,
                )?;
                Ok(())
            }

            fn predictor_state(&mut self) -> &mut crate::predictor::PredictorState<T, N, $words> {
                &mut self.state
            }
        }
    };
}

/// The three [`Gated`] methods every predictor writes the same way, for use inside its
/// `impl Gated`: it starts by writing a fresh [`PredictorState`] and advances through
/// [`advance_or_restart`].
macro_rules! predictor_starts {
    () => {
        #[inline(always)]
        fn start_at_rest(&mut self, y: &SVector<T, N>) {
            self.state = crate::predictor::PredictorState::starting(y, &Estimate::zero());
        }

        fn start_at(&mut self, y: &SVector<T, N>, estimate: &Estimate<T, N>) -> Result<(), Error> {
            self.state = crate::predictor::PredictorState::starting(y, estimate);
            Ok(())
        }

        #[inline(always)]
        fn advance_known(&mut self, nu: &SVector<T, N>) -> Result<(), Error> {
            crate::predictor::advance_or_restart(self, nu)
        }
    };
}

pub(crate) use {predictor_impls, predictor_starts};

/// The predictor step with an in-range `ν`: a failure can only come from an unusable state,
/// which restarts at rest on the last measurement, advances from there, and is counted.
#[inline(always)]
pub(crate) fn advance_or_restart<T, const N: usize, const K: usize, P>(
    predictor: &mut P,
    nu: &SVector<T, N>,
) -> Result<(), Error>
where
    T: RealField + Copy,
    P: Predictor<T, N, K>,
{
    if predictor.step(nu).is_err() {
        restart_and_advance(predictor, nu);
    }
    Ok(())
}

/// The cold path of [`advance_or_restart`].
#[cold]
#[inline]
fn restart_and_advance<T, const N: usize, const K: usize, P>(predictor: &mut P, nu: &SVector<T, N>)
where
    T: RealField + Copy,
    P: Predictor<T, N, K>,
{
    let state = predictor.predictor_state();
    *state = PredictorState::restarted(&state.last_measurement());
    // From rest an in-range ν always fits; if not, the observer stays at rest.
    let _ = predictor.step(nu);
    predictor.gate_mut().count_restart();
}

/// The shared state's rules on states no public call builds (a non-finite word), and the
/// layout `starting` and `restarted` write.
#[cfg(test)]
mod tests {
    use super::PredictorState;
    use crate::{Error, Estimate};
    use nalgebra::Vector2;

    type State = PredictorState<f64, 2, 4>;

    fn estimate() -> Estimate<f64, 2> {
        Estimate {
            rate: Vector2::new(1.0, 2.0),
            disturbance: Vector2::new(3.0, 4.0),
        }
    }

    #[test]
    fn starting_puts_the_rate_in_every_velocity_word_and_the_disturbance_last() {
        let y = Vector2::new(5.0, 6.0);
        let s = State::starting(&y, &estimate());
        assert_eq!(s.words[0], Vector2::zeros());
        assert_eq!((s.words[1], s.words[2]), (estimate().rate, estimate().rate));
        assert_eq!(s.words[3], estimate().disturbance);
        assert_eq!((s.first_estimate(), s.estimate()), (y, estimate()));
        assert_eq!((s.pending, s.last_measurement()), (None, y));
        let r = State::restarted(&y);
        assert_eq!(r.pending, Some((y, Vector2::zeros())));
        assert_eq!(r.estimate(), Estimate::zero());
    }

    #[test]
    fn a_step_starts_from_the_observed_sample_or_from_the_old_reference() {
        let mut s = State::starting(&Vector2::new(1.0, 1.0), &estimate());
        s.words[0] = Vector2::new(0.5, -0.5);
        let nu = Vector2::new(0.25, -1.0);
        let none = s.step_start(&nu);
        assert_eq!(none.reference, Vector2::new(1.0, 1.0));
        assert_eq!(none.acceleration, s.words[3] + nu);
        assert_eq!(
            (none.innovation, none.offset),
            (Vector2::zeros(), s.words[0])
        );
        let y = Vector2::new(2.0, 0.0);
        let e = s.innovation(&y);
        assert_eq!(e, Vector2::new(0.5, -0.5));
        s.pending = Some((y, e));
        let observed = s.step_start(&nu);
        assert_eq!((observed.reference, observed.innovation), (y, e));
        assert_eq!(observed.acceleration, s.words[3] + nu);
        assert_eq!(observed.offset, -e);
        assert_eq!(s.last_measurement(), y);
    }

    #[test]
    fn a_non_finite_word_or_reference_is_not_finite() {
        let y = Vector2::new(1.0, 2.0);
        let s = State::starting(&y, &estimate());
        assert!(s.is_finite());
        for word in 0..4 {
            let mut bad = s;
            bad.words[word][1] = f64::NAN;
            assert!(!bad.is_finite(), "word {word}");
        }
        let mut bad = s;
        bad.reference[0] = f64::INFINITY;
        assert!(!bad.is_finite());
    }

    #[test]
    fn a_step_to_a_non_finite_word_overflows_and_decayed_words_flush_to_zero() {
        let y = Vector2::new(1.0, 2.0);
        let words = [Vector2::new(1e-300, 1.0); 4];
        let flush = 1e-200;
        let s = State::advanced(y, words, flush).unwrap();
        assert!(s.words.iter().all(|w| w[0] == 0.0 && w[1] == 1.0));
        assert_eq!((s.pending, s.last_measurement()), (None, y));
        for word in 0..4 {
            let mut next = words;
            next[word][0] = f64::INFINITY;
            assert_eq!(
                State::advanced(y, next, flush),
                Err(Error::Overflow),
                "{word}"
            );
        }
    }
}
