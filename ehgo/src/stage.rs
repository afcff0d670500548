//! First-order high-gain stages and their cascades (the building blocks of the observers).

use nalgebra::{RealField, SVector};

use crate::discretization::to_scalar;
use crate::{Advisories, Discretization, Error};

/// The implementer side of [`Stage`]: how one sample is split into a pure correction and a
/// commit, so that a cascade can check every stage's candidate before any state changes.
///
/// Sealed: the module is private, so no type outside this crate implements [`Stage`], and
/// the rule that a NaN or an overflow anywhere in a chain must reach the last stage's rate
/// (the one value [`Stage::observe`] checks) cannot be broken from outside. None of this is
/// part of the public API.
pub(crate) mod chain {
    use nalgebra::{RealField, SVector};

    use crate::{Advisories, Error};

    /// Values that can say whether every number in them is finite.
    pub trait AllFinite {
        /// `true` when no component is NaN or ±∞.
        fn all_finite(&self) -> bool;
    }

    impl<T: RealField + Copy, const N: usize> AllFinite for SVector<T, N> {
        #[inline]
        fn all_finite(&self) -> bool {
            self.iter().all(|v| v.is_finite())
        }
    }

    impl<A: AllFinite, B: AllFinite> AllFinite for (A, B) {
        #[inline]
        fn all_finite(&self) -> bool {
            self.0.all_finite() && self.1.all_finite()
        }
    }

    impl AllFinite for () {
        #[inline]
        fn all_finite(&self) -> bool {
            true
        }
    }

    /// One differentiating block as the cascade sees it. The associated types are
    /// [`Stage`](super::Stage)'s under other names (the public trait re-exposes them).
    pub trait Chain {
        /// The signal the first stage differentiates.
        type Input: Copy + AllFinite;
        /// The last stage's rate: what a following stage would differentiate.
        type Output: Copy + AllFinite;
        /// The known input that enters the last stage.
        type Forcing: Copy + AllFinite;
        /// Every stage's rate, first stage first, nested to the right.
        type AllRates: Copy + AllFinite;
        /// A correction computed from a signal but not yet committed.
        type Correction: Copy;
        /// The state words alone (no coefficient): what a reset replaces and a refused
        /// reset restores.
        type State: Copy;

        /// What observing `signal` at the current sample would give, changing nothing. A
        /// NaN or ∞ in the signal, or an overflow anywhere in the chain, must show in
        /// [`correction_output`](Self::correction_output).
        fn correct(&self, signal: &Self::Input) -> Self::Correction;
        /// The rates a correction carries.
        fn correction_rates(correction: &Self::Correction) -> Self::AllRates;
        /// The last stage's rate a correction carries.
        fn correction_output(correction: &Self::Correction) -> Self::Output;
        /// Makes a correction (from `correct` on this state) the current sample, unchecked.
        fn commit(&mut self, correction: &Self::Correction);
        /// Advances one sample period with `known` entering the last stage; leaves the
        /// state unchanged and returns [`Error::Overflow`] if the result would not be finite.
        fn advance(&mut self, known: &Self::Forcing) -> Result<(), Error>;
        /// Advances one sample period with no known input (a stage ahead of the last);
        /// a stage whose result would not be finite keeps its state.
        fn coast(&mut self);
        /// The last committed rates.
        fn committed_rates(&self) -> Self::AllRates;
        /// The last committed rate of the last stage.
        fn committed_output(&self) -> Self::Output;
        /// Sets the state at rest on `signal`, unchecked.
        fn set_at_rest(&mut self, signal: &Self::Input);
        /// Sets the state so that observing `signal` again returns `rates`, unchecked.
        fn set_to(&mut self, signal: &Self::Input, rates: &Self::AllRates);
        /// A copy of the state words.
        fn state(&self) -> Self::State;
        /// Puts back a copy taken with [`state`](Self::state).
        fn restore(&mut self, state: &Self::State);
        /// `true` when every number in the state is finite.
        fn state_is_finite(&self) -> bool;
        /// What the design flags.
        fn design_advisories(&self) -> Advisories;
        /// The first stage's signal at the last committed sample, which `propagate`
        /// restarts on when the state has become unusable.
        fn last_signal(&self) -> Self::Input;
    }

    /// A correction of one [`HighGainStage`](super::HighGainStage), not yet committed.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct StageCorrection<T: RealField + Copy, const N: usize> {
        pub(crate) signal: SVector<T, N>,
        pub(crate) innovation: SVector<T, N>,
        pub(crate) rate: SVector<T, N>,
    }
}

use chain::{AllFinite, Chain, StageCorrection};

/// A differentiating block: one high-gain stage or a cascade of them.
///
/// The public face of a block is small: [`observe`](Stage::observe) a sample,
/// [`propagate`](Stage::propagate) to the next one, read the [`rates`](Stage::rates), and
/// restart with [`reset_at_rest`](Stage::reset_at_rest) or [`reset_to`](Stage::reset_to).
/// The trait is **sealed**: it is implemented for [`HighGainStage`],
/// [`LowPassStage`](crate::LowPassStage) and every [`Cascade`] of them, and for nothing
/// outside this crate, so that the guarantees below hold for every block.
///
/// Every call leaves the state exactly as it was when it fails, except
/// [`Error::Restarted`], which says that the block restarted at rest.
///
/// ```
/// use ehgo::{Cascade, Discretization, HighGainStage, Stage};
/// use nalgebra::Vector1;
/// let velocity = HighGainStage::<f64, 1>::new([2.0], [0.05], 1e-3, Discretization::MatchedPole)?;
/// let disturbance = HighGainStage::<f64, 1>::new([1.0], [0.05], 1e-3, Discretization::MatchedPole)?;
/// let mut chain = Cascade::new(velocity, disturbance);
/// chain.reset_at_rest(&Vector1::new(0.0))?;
/// for k in 1..=2000 {
///     let y = 0.5 * (f64::from(k) * 1e-3).powi(2); // y = t²/2: ẏ = t, ÿ = 1
///     chain.observe(&Vector1::new(y))?;
///     chain.propagate(&Vector1::new(0.0))?;
/// }
/// let (rate, second) = chain.rates();
/// assert!((rate.x - 2.0).abs() < 0.1 && (second.x - 1.0).abs() < 0.01);
/// # Ok::<(), ehgo::Error>(())
/// ```
pub trait Stage: Chain {
    /// The signal the first stage differentiates.
    type Signal: Copy;
    /// The rate estimate of the last stage: what a following stage would differentiate.
    type Rate: Copy;
    /// The known input that enters the last stage.
    type Known: Copy;
    /// The rate estimates of every stage, first stage first, nested to the right
    /// (`(x̂2, (x̂3, x̂4))` for three stages).
    type Rates: Copy;

    /// Observes `signal` at the current sample and returns every stage's rate estimate.
    /// Observing again before [`propagate`](Stage::propagate) replaces the sample.
    ///
    /// A bare stage or cascade has no stated input range (the observers do, see
    /// [`InputRange`](crate::InputRange)): a finite signal that overflows the chain means
    /// the state and the signal are too far apart to be differentiated, so the chain
    /// **restarts at rest on the signal** and says so ([`Error::Restarted`]): it can never be
    /// trapped by an absurd state, and the next sample is processed normally.
    ///
    /// # Errors
    /// [`Error::NonFiniteMeasurement`] for a NaN or infinite signal (the state is unchanged);
    /// [`Error::Restarted`] when a finite signal would overflow a stage.
    fn observe(&mut self, signal: &Self::Signal) -> Result<Self::Rates, Error>;

    /// Advances to the next sample with the known input that was applied over it.
    ///
    /// When the update overflows for a finite input, the chain finds out which was absurd:
    /// if a chain at rest on the last signal can take the input, the state was unusable and
    /// the chain restarts there (and advances with the input); otherwise the input was.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`], or [`Error::Overflow`] for an input that even a chain at
    /// rest cannot take, with the state unchanged; [`Error::Restarted`] when the state was
    /// unusable and the chain restarted.
    fn propagate(&mut self, known: &Self::Known) -> Result<(), Error>;

    /// Every stage's last committed rate estimate.
    fn rates(&self) -> Self::Rates;

    /// The last stage's last committed rate estimate (the last element of
    /// [`rates`](Stage::rates)).
    fn last_rate(&self) -> Self::Rate;

    /// Restarts at rest on `signal`: every rate estimate zero, no peaking at the next sample.
    ///
    /// # Errors
    /// [`Error::NonFiniteMeasurement`]; the state is unchanged.
    fn reset_at_rest(&mut self, signal: &Self::Signal) -> Result<(), Error>;

    /// Restarts so that observing `signal` again returns `rates`.
    ///
    /// # Errors
    /// [`Error::NonFiniteMeasurement`] for the signal, [`Error::NonFiniteInput`] for the
    /// rates, [`Error::Overflow`] when the state they imply is not representable; the state
    /// is unchanged in every case.
    fn reset_to(&mut self, signal: &Self::Signal, rates: &Self::Rates) -> Result<(), Error>;

    /// What the design flags (see [`Advisories`]), merged over every stage.
    fn advisories(&self) -> Advisories;

    /// `true` when every number in the state is finite: always, since every update that
    /// would leave a non-finite number is refused; exposed for tests and health monitors.
    fn is_finite(&self) -> bool;
}

impl<C: Chain> Stage for C {
    type Signal = C::Input;
    type Rate = C::Output;
    type Known = C::Forcing;
    type Rates = C::AllRates;

    #[inline]
    fn observe(&mut self, signal: &Self::Signal) -> Result<Self::Rates, Error> {
        let correction = self.correct(signal);
        // One check for the whole chain: a NaN or ∞ anywhere (in the signal, or from an
        // overflow in any stage) reaches the last stage's rate, because every stage multiplies
        // its innovation by a positive finite gain and feeds the result on.
        if !C::correction_output(&correction).all_finite() {
            if !signal.all_finite() {
                return Err(Error::NonFiniteMeasurement);
            }
            self.set_at_rest(signal);
            return Err(Error::Restarted);
        }
        self.commit(&correction);
        Ok(C::correction_rates(&correction))
    }

    #[inline]
    fn propagate(&mut self, known: &Self::Known) -> Result<(), Error> {
        // A non-finite input makes the last stage's residual non-finite, which `advance`
        // refuses; only then is it worth finding out which it was.
        match self.advance(known) {
            Ok(()) => Ok(()),
            Err(_) if !known.all_finite() => Err(Error::NonFiniteInput),
            Err(_) => {
                let saved = self.state();
                let signal = self.last_signal();
                self.set_at_rest(&signal);
                match self.advance(known) {
                    Ok(()) => Err(Error::Restarted),
                    Err(refused) => {
                        self.restore(&saved);
                        Err(refused)
                    }
                }
            }
        }
    }

    #[inline]
    fn rates(&self) -> Self::Rates {
        self.committed_rates()
    }

    #[inline]
    fn last_rate(&self) -> Self::Rate {
        self.committed_output()
    }

    fn reset_at_rest(&mut self, signal: &Self::Signal) -> Result<(), Error> {
        if !signal.all_finite() {
            return Err(Error::NonFiniteMeasurement);
        }
        self.set_at_rest(signal);
        Ok(())
    }

    fn reset_to(&mut self, signal: &Self::Signal, rates: &Self::Rates) -> Result<(), Error> {
        if !signal.all_finite() {
            return Err(Error::NonFiniteMeasurement);
        }
        if !rates.all_finite() {
            return Err(Error::NonFiniteInput);
        }
        let saved = self.state();
        self.set_to(signal, rates);
        if !self.state_is_finite() {
            self.restore(&saved);
            return Err(Error::Overflow);
        }
        Ok(())
    }

    fn advisories(&self) -> Advisories {
        self.design_advisories()
    }

    fn is_finite(&self) -> bool {
        self.state_is_finite()
    }
}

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
    design: StageDesign<T, N>,
    state: StageState<T, N>,
}

/// The coefficients of a [`HighGainStage`], fixed at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StageDesign<T: RealField + Copy, const N: usize> {
    /// Output gain `β/h` per channel \[1/s\].
    gain: SVector<T, N>,
    /// Sampling period `h` \[s\].
    sample_period: T,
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
    /// `sample_period`; [`Error::UnstableDiscretization`] for forward Euler with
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
        let mut advisories = Advisories::default();
        let mut amplification = 1.0_f64;
        for ((g, &l_i), &eps_i) in gain.iter_mut().zip(l.iter()).zip(epsilon.iter()) {
            let (x, beta) = discretization.checked_beta(l_i, eps_i, sample_period, gain_name)?;
            *g = to_scalar(beta / sample_period, "h*l/epsilon", true)?;
            advisories = advisories.merge(Advisories::of(discretization, x));
            amplification = amplification.max((1.0 + beta / sample_period) * ringing(beta));
        }
        Ok(HighGainStage {
            design: StageDesign {
                gain,
                sample_period: to_scalar(sample_period, "sample_period", true)?,
                advisories,
                amplification,
            },
            state: StageState::default(),
        })
    }

    /// How much the stage can multiply a signal: `max_i (1 + β_i/h)·c_i`, with
    /// `c_i = β_i/(2 − β_i)` for forward Euler with `β_i > 1` (its ringing) and 1 otherwise.
    pub(crate) fn amplification(&self) -> f64 {
        self.design.amplification
    }

    /// The output gains `β_i/h` \[1/s\].
    #[must_use]
    pub fn gain(&self) -> SVector<T, N> {
        self.design.gain
    }

    /// The sampling period `h` \[s\].
    #[must_use]
    pub fn sample_period(&self) -> T {
        self.design.sample_period
    }
}

impl<T: RealField + Copy, const N: usize> Chain for HighGainStage<T, N> {
    type Input = SVector<T, N>;
    type Output = SVector<T, N>;
    type Forcing = SVector<T, N>;
    type AllRates = SVector<T, N>;
    type Correction = StageCorrection<T, N>;
    type State = StageState<T, N>;

    #[inline]
    fn correct(&self, signal: &SVector<T, N>) -> StageCorrection<T, N> {
        // w − ξ, formed from two small numbers instead of two large ones.
        let innovation = (signal - self.state.previous_signal) + self.state.residual;
        StageCorrection {
            signal: *signal,
            innovation,
            rate: self.design.gain.component_mul(&innovation),
        }
    }

    #[inline]
    fn correction_rates(correction: &StageCorrection<T, N>) -> SVector<T, N> {
        correction.rate
    }

    #[inline]
    fn correction_output(correction: &StageCorrection<T, N>) -> SVector<T, N> {
        correction.rate
    }

    #[inline]
    fn commit(&mut self, correction: &StageCorrection<T, N>) {
        self.state = StageState {
            previous_signal: correction.signal,
            residual: correction.innovation,
            rate: correction.rate,
        };
    }

    #[inline]
    fn advance(&mut self, known: &SVector<T, N>) -> Result<(), Error> {
        // ξ += h(rate + ν)  ⇔  r −= h(rate + ν)
        let residual = self.state.residual - (self.state.rate + known) * self.design.sample_period;
        if !residual.all_finite() {
            return Err(Error::Overflow);
        }
        self.state.residual = residual;
        Ok(())
    }

    #[inline]
    fn coast(&mut self) {
        let residual = self.state.residual - self.state.rate * self.design.sample_period;
        if residual.all_finite() {
            self.state.residual = residual;
        }
    }

    #[inline]
    fn committed_rates(&self) -> SVector<T, N> {
        self.state.rate
    }

    #[inline]
    fn committed_output(&self) -> SVector<T, N> {
        self.state.rate
    }

    fn set_at_rest(&mut self, signal: &SVector<T, N>) {
        self.state = StageState::at_rest(signal);
    }

    fn set_to(&mut self, signal: &SVector<T, N>, rates: &SVector<T, N>) {
        // rate = (β/h)(w − ξ) ⇒ w − ξ = rate/(β/h); β > 0 is checked at construction.
        self.state = StageState {
            previous_signal: *signal,
            residual: rates.component_div(&self.design.gain),
            rate: *rates,
        };
    }

    fn state(&self) -> StageState<T, N> {
        self.state
    }

    fn restore(&mut self, state: &StageState<T, N>) {
        self.state = *state;
    }

    fn state_is_finite(&self) -> bool {
        let s = &self.state;
        s.previous_signal.all_finite() && s.residual.all_finite() && s.rate.all_finite()
    }

    fn design_advisories(&self) -> Advisories {
        self.design.advisories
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

/// Two blocks in series: `head`'s last rate is `tail`'s signal; the known input enters the
/// tail (the last stage of the whole chain).
///
/// Nest to any depth: `Cascade::new(a, Cascade::new(b, c))`.
///
/// A [`Cascade`] feeds one stage's rate into the next stage's signal; only the **last**
/// stage receives the known input. Two stages give the paper's cascaded EHGO (velocity,
/// then lumped disturbance); `ρ` stages estimate the `ρ` derivatives of a chain of `ρ`
/// integrators, the last one being the extended state. The type is the block diagram:
/// `Cascade<A, Cascade<B, C>>` is `y → A → B → C`.
///
/// Stages whose signals don't line up do not compose:
///
/// ```compile_fail
/// use ehgo::{Cascade, Discretization, HighGainStage};
/// let three = HighGainStage::<f64, 3>::new([1.0; 3], [0.02; 3], 1e-3, Discretization::MatchedPole).unwrap();
/// let two = HighGainStage::<f64, 2>::new([1.0; 2], [0.02; 2], 1e-3, Discretization::MatchedPole).unwrap();
/// // A 3-channel rate cannot feed a 2-channel stage.
/// let _ = Cascade::new(three, two);
/// ```
///
/// ```compile_fail
/// use ehgo::{Cascade, Discretization, HighGainStage};
/// let single = HighGainStage::<f32, 1>::new([1.0], [0.02], 1e-3, Discretization::MatchedPole).unwrap();
/// let double = HighGainStage::<f64, 1>::new([1.0], [0.02], 1e-3, Discretization::MatchedPole).unwrap();
/// // An f32 rate is not an f64 signal.
/// let _ = Cascade::new(single, double);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cascade<A, B> {
    head: A,
    tail: B,
}

impl<A, B> Cascade<A, B>
where
    A: Stage,
    B: Stage<Signal = A::Rate>,
{
    /// Connects `head`'s output to `tail`'s input. Only compiles when the signals line up
    /// (same scalar, same channel count).
    #[must_use]
    pub fn new(head: A, tail: B) -> Self {
        Cascade { head, tail }
    }

    /// The first block.
    #[must_use]
    pub fn head(&self) -> &A {
        &self.head
    }

    /// The rest of the chain.
    #[must_use]
    pub fn tail(&self) -> &B {
        &self.tail
    }
}

impl<A, B> Chain for Cascade<A, B>
where
    A: Chain,
    B: Chain<Input = A::Output>,
{
    type Input = A::Input;
    type Output = B::Output;
    type Forcing = B::Forcing;
    type AllRates = (A::AllRates, B::AllRates);
    type Correction = (A::Correction, B::Correction);
    type State = (A::State, B::State);

    #[inline]
    fn correct(&self, signal: &Self::Input) -> Self::Correction {
        let head = self.head.correct(signal);
        let tail = self.tail.correct(&A::correction_output(&head));
        (head, tail)
    }

    #[inline]
    fn correction_rates(correction: &Self::Correction) -> Self::AllRates {
        (
            A::correction_rates(&correction.0),
            B::correction_rates(&correction.1),
        )
    }

    #[inline]
    fn correction_output(correction: &Self::Correction) -> Self::Output {
        B::correction_output(&correction.1)
    }

    #[inline]
    fn commit(&mut self, correction: &Self::Correction) {
        self.head.commit(&correction.0);
        self.tail.commit(&correction.1);
    }

    #[inline]
    fn advance(&mut self, known: &Self::Forcing) -> Result<(), Error> {
        // The tail is the only part that can fail; advance it first so that a failure
        // leaves the whole chain untouched.
        self.tail.advance(known)?;
        self.head.coast();
        Ok(())
    }

    #[inline]
    fn coast(&mut self) {
        self.tail.coast();
        self.head.coast();
    }

    #[inline]
    fn committed_rates(&self) -> Self::AllRates {
        (self.head.committed_rates(), self.tail.committed_rates())
    }

    #[inline]
    fn committed_output(&self) -> Self::Output {
        self.tail.committed_output()
    }

    fn set_at_rest(&mut self, signal: &Self::Input) {
        self.head.set_at_rest(signal);
        self.tail.set_at_rest(&self.head.committed_output());
    }

    fn set_to(&mut self, signal: &Self::Input, rates: &Self::AllRates) {
        self.head.set_to(signal, &rates.0);
        self.tail.set_to(&self.head.committed_output(), &rates.1);
    }

    fn state(&self) -> Self::State {
        (self.head.state(), self.tail.state())
    }

    fn restore(&mut self, state: &Self::State) {
        self.head.restore(&state.0);
        self.tail.restore(&state.1);
    }

    fn state_is_finite(&self) -> bool {
        self.head.state_is_finite() && self.tail.state_is_finite()
    }

    fn design_advisories(&self) -> Advisories {
        self.head
            .design_advisories()
            .merge(self.tail.design_advisories())
    }

    fn last_signal(&self) -> Self::Input {
        self.head.last_signal()
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector1;

    use super::chain::Chain;
    use super::{Cascade, HighGainStage, Stage};
    use crate::Discretization;

    fn stage(l: f64) -> HighGainStage<f64, 1> {
        HighGainStage::new([l], [0.02], 1e-3, Discretization::MatchedPole).unwrap()
    }

    /// The signal a chain restarts on is its first stage's, however it is nested.
    #[test]
    fn the_last_signal_is_the_first_stages() {
        let mut right = Cascade::new(stage(3.0), Cascade::new(stage(2.0), stage(1.0)));
        let mut left = Cascade::new(Cascade::new(stage(3.0), stage(2.0)), stage(1.0));
        for k in 1..=50 {
            let y = Vector1::new(f64::from(k) * 0.1);
            right.observe(&y).unwrap();
            left.observe(&y).unwrap();
            assert_eq!(right.last_signal(), y);
            assert_eq!(left.last_signal(), y);
            right.propagate(&Vector1::new(0.3)).unwrap();
            left.propagate(&Vector1::new(0.3)).unwrap();
        }
    }

    /// A copy of the state put back restores the chain exactly, and the copy holds no
    /// coefficient: restoring it into a stage with other gains keeps those gains.
    #[test]
    fn state_and_restore_round_trip() {
        let mut chain = Cascade::new(stage(3.0), stage(1.0));
        chain.observe(&Vector1::new(1.0)).unwrap();
        chain.propagate(&Vector1::new(0.5)).unwrap();
        let saved = chain.state();
        let before = chain;
        chain.observe(&Vector1::new(7.0)).unwrap();
        chain.propagate(&Vector1::new(-2.0)).unwrap();
        assert_ne!(chain, before);
        chain.restore(&saved);
        assert_eq!(chain, before);

        let mut other = stage(5.0);
        other.restore(&chain.head().state());
        assert_eq!(other.gain(), stage(5.0).gain());
        assert_eq!(other.rates(), chain.head().rates());
    }
}
