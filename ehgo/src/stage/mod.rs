//! First-order high-gain stages and their cascades (the building blocks of the observers).

mod cascade;
mod high_gain;

pub use cascade::Cascade;
pub use high_gain::HighGainStage;
pub(crate) use high_gain::ringing;

use crate::{Advisories, Error};

/// The implementer side of [`Stage`]: how one sample is split into a pure correction and a
/// commit, so that a cascade can check every stage's candidate before any state changes.
///
/// Sealed: the module is private, so no type outside this crate implements [`Chain`] and
/// hence [`Stage`], and the rule that a NaN or an overflow anywhere in a chain must reach
/// the last stage's rate (the one value [`Stage::observe`] checks) cannot be broken from
/// outside. None of this is part of the public API.
///
/// [`Chain`] names the block's values only through its type parameters, which [`Stage`]
/// binds to its own associated types (`Stage: Chain<Self::Signal, Self::Rate, Self::Known,
/// Self::Rates>`): the names are [`Stage`]'s alone, so `S::Known` is never ambiguous, and
/// since every `S: Stage` is a `Chain` of its own values, a [`Cascade`] of any two
/// (generic) stages is a stage again.
pub(crate) mod chain {
    use nalgebra::{RealField, SVector};

    use crate::Error;

    /// Values that can say whether every number in them is finite.
    pub trait AllFinite {
        /// `true` when no component is NaN or ±∞.
        fn all_finite(&self) -> bool;
    }

    impl<T: RealField + Copy, const N: usize> AllFinite for SVector<T, N> {
        #[inline]
        #[allow(clippy::eq_op)] // `v − v` is the point: 0 when finite, NaN otherwise
        fn all_finite(&self) -> bool {
            // `x − x` is 0 for a finite `x` and NaN for ±∞ or NaN: a float comparison, which
            // the compiler evaluates for all channels at once in vector registers (instead of
            // moving each channel to an integer register to test its exponent bits), with
            // `&`, not `&&`, so that there is one branch for all channels.
            // (`<=` rather than `==`: one flag test on x86, where an equality needs two.)
            self.iter().fold(true, |ok, &v| ok & (v - v <= T::zero()))
        }
    }

    impl<A: AllFinite, B: AllFinite> AllFinite for (A, B) {
        #[inline]
        fn all_finite(&self) -> bool {
            self.0.all_finite() & self.1.all_finite()
        }
    }

    impl AllFinite for () {
        #[inline]
        fn all_finite(&self) -> bool {
            true
        }
    }

    /// One differentiating block as the cascade sees it: the parameters are the block's
    /// [`Stage::Signal`](super::Stage::Signal), [`Rate`](super::Stage::Rate),
    /// [`Known`](super::Stage::Known) and [`Rates`](super::Stage::Rates). What a stage can
    /// tell without a candidate (its committed rates, advisories, finiteness) is
    /// [`Stage`](super::Stage)'s own.
    pub trait Chain<Signal, Rate, Known, Rates> {
        /// A correction computed from a signal but not yet committed.
        type Correction: Copy;
        /// The state words alone (no coefficient): what a reset replaces and a refused
        /// reset restores.
        type State: Copy;

        /// What observing `signal` at the current sample would give, changing nothing. A
        /// NaN or ∞ in the signal, or an overflow anywhere in the chain, must show in
        /// [`correction_output`](Self::correction_output).
        fn correct(&self, signal: &Signal) -> Self::Correction;
        /// The rates a correction carries.
        fn correction_rates(correction: &Self::Correction) -> Rates;
        /// The last stage's rate a correction carries.
        fn correction_output(correction: &Self::Correction) -> Rate;
        /// Makes a correction (from `correct` on this state) the current sample, unchecked.
        fn commit(&mut self, correction: &Self::Correction);
        /// Advances one sample period with `known` entering the last stage; leaves the
        /// state unchanged and returns [`Error::Overflow`] if the result would not be finite.
        fn advance(&mut self, known: &Known) -> Result<(), Error>;
        /// Advances one sample period with no known input (a stage ahead of the last);
        /// a stage whose result would not be finite keeps its state.
        fn coast(&mut self);
        /// Sets the state at rest on `signal`, unchecked.
        fn set_at_rest(&mut self, signal: &Signal);
        /// Sets the state so that observing `signal` again returns `rates`, unchecked.
        fn set_to(&mut self, signal: &Signal, rates: &Rates);
        /// A copy of the state words.
        fn state(&self) -> Self::State;
        /// Puts back a copy taken with [`state`](Self::state).
        fn restore(&mut self, state: &Self::State);
        /// The first stage's signal at the last committed sample, which `propagate`
        /// restarts on when the state has become unusable.
        fn last_signal(&self) -> Signal;
    }

    /// A correction of one [`HighGainStage`](super::HighGainStage), not yet committed.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct StageCorrection<T: RealField + Copy, const N: usize> {
        pub(crate) signal: SVector<T, N>,
        pub(crate) innovation: SVector<T, N>,
        pub(crate) rate: SVector<T, N>,
    }
}

use chain::{AllFinite, Chain};

/// A differentiating block: one high-gain stage or a cascade of them.
///
/// The public face of a block is small: [`observe`](Stage::observe) a sample,
/// [`propagate`](Stage::propagate) to the next one, read the [`rates`](Stage::rates), and
/// restart with [`reset_at_rest`](Stage::reset_at_rest) or [`reset_to`](Stage::reset_to).
/// The trait is **sealed**: it is implemented for [`HighGainStage`],
/// [`LowPassStage`](crate::LowPassStage) and every [`Cascade`] of them, and for nothing
/// outside this crate, so that the guarantees below hold for every block. (Its supertrait
/// is the crate's private implementer side, which no outside type can implement, and
/// `AllFinite`, the bound on its values, the crate's private test for NaN and ±∞.)
///
/// Every call leaves the state exactly as it was when it fails. A finite signal or known
/// input that only an unusable state cannot take is not a failure: the block restarts at
/// rest and goes on (the observers count these restarts, see
/// [`ChannelObserver::restarts`](crate::ChannelObserver::restarts)).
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
///
/// Generic code composes any stages whose signals line up, and the cascade is a stage:
///
/// ```
/// use ehgo::{Cascade, Stage};
/// fn first_sample<A: Stage, B: Stage<Signal = A::Rate>>(
///     head: A,
///     tail: B,
///     signal: &A::Signal,
/// ) -> Result<(A::Rates, B::Rates), ehgo::Error> {
///     let mut chain = Cascade::new(head, tail);
///     chain.reset_at_rest(signal)?;
///     chain.observe(signal)
/// }
/// # use ehgo::{Discretization, HighGainStage};
/// # let s = HighGainStage::<f32, 2>::new([1.0; 2], [0.05; 2], 1e-3, Discretization::MatchedPole)?;
/// # let y = nalgebra::Vector2::new(1.0, 2.0);
/// assert_eq!(first_sample(s, s, &y)?, (nalgebra::Vector2::zeros(), nalgebra::Vector2::zeros()));
/// # Ok::<(), ehgo::Error>(())
/// ```
///
/// No type outside this crate is a stage:
///
/// ```compile_fail,E0277
/// use ehgo::{Advisories, Stage};
/// use nalgebra::Vector1;
/// #[derive(Clone, Copy)]
/// struct Differentiator;
/// // error[E0277]: `Differentiator` does not implement the crate's private supertrait.
/// impl Stage for Differentiator {
///     type Signal = Vector1<f64>;
///     type Rate = Vector1<f64>;
///     type Known = Vector1<f64>;
///     type Rates = Vector1<f64>;
///     fn rates(&self) -> Vector1<f64> { Vector1::zeros() }
///     fn last_rate(&self) -> Vector1<f64> { Vector1::zeros() }
///     fn advisories(&self) -> Advisories { Advisories::default() }
///     fn is_finite(&self) -> bool { true }
/// }
/// ```
pub trait Stage: Chain<Self::Signal, Self::Rate, Self::Known, Self::Rates> {
    /// The signal the first stage differentiates.
    type Signal: Copy + AllFinite;
    /// The rate estimate of the last stage: what a following stage would differentiate.
    type Rate: Copy + AllFinite;
    /// The known input that enters the last stage.
    type Known: Copy + AllFinite;
    /// The rate estimates of every stage, first stage first, nested to the right
    /// (`(x̂2, (x̂3, x̂4))` for three stages).
    type Rates: Copy + AllFinite;

    /// Observes `signal` at the current sample and returns every stage's rate estimate.
    /// Observing again before [`propagate`](Stage::propagate) replaces the sample.
    ///
    /// A bare stage or cascade has no stated input range (the observers do, see
    /// [`InputRange`](crate::InputRange)): a finite signal that overflows the chain means
    /// the state and the signal are too far apart to be differentiated, so the chain
    /// **restarts at rest on the signal** and returns its rates at rest (zero): it can never
    /// be trapped by an absurd state, and the next sample is processed normally.
    ///
    /// # Errors
    /// [`Error::NonFiniteMeasurement`] for a NaN or infinite signal (the state is unchanged).
    #[inline(always)]
    fn observe(&mut self, signal: &Self::Signal) -> Result<Self::Rates, Error> {
        observe_or_restart(self, signal).map(|(rates, _)| rates)
    }

    /// Advances to the next sample with the known input that was applied over it.
    ///
    /// When the update overflows for a finite input, the chain finds out which was absurd:
    /// if a chain at rest on the last signal can take the input, the state was unusable and
    /// the chain restarts there (and advances with the input); otherwise the input was.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`], or [`Error::Overflow`] for an input that even a chain at
    /// rest cannot take, with the state unchanged.
    #[inline(always)]
    fn propagate(&mut self, known: &Self::Known) -> Result<(), Error> {
        propagate_or_restart(self, known).map(|_| ())
    }

    /// Every stage's last committed rate estimate.
    fn rates(&self) -> Self::Rates;

    /// The last stage's last committed rate estimate (the last element of
    /// [`rates`](Stage::rates)).
    fn last_rate(&self) -> Self::Rate;

    /// Restarts at rest on `signal`: every rate estimate zero, no peaking at the next sample.
    ///
    /// # Errors
    /// [`Error::NonFiniteMeasurement`]; the state is unchanged.
    fn reset_at_rest(&mut self, signal: &Self::Signal) -> Result<(), Error> {
        if !signal.all_finite() {
            return Err(Error::NonFiniteMeasurement);
        }
        self.set_at_rest(signal);
        Ok(())
    }

    /// Restarts so that observing `signal` again returns `rates`.
    ///
    /// # Errors
    /// [`Error::NonFiniteMeasurement`] for the signal, [`Error::NonFiniteInput`] for the
    /// rates, [`Error::Overflow`] when the state they imply is not representable; the state
    /// is unchanged in every case.
    fn reset_to(&mut self, signal: &Self::Signal, rates: &Self::Rates) -> Result<(), Error> {
        if !signal.all_finite() {
            return Err(Error::NonFiniteMeasurement);
        }
        if !rates.all_finite() {
            return Err(Error::NonFiniteInput);
        }
        let saved = self.state();
        self.set_to(signal, rates);
        if !self.is_finite() {
            self.restore(&saved);
            return Err(Error::Overflow);
        }
        Ok(())
    }

    /// What the design flags (see [`Advisories`]), merged over every stage.
    fn advisories(&self) -> Advisories;

    /// `true` when every number in the state is finite: always, since every update that
    /// would leave a non-finite number is refused; exposed for tests and health monitors.
    fn is_finite(&self) -> bool;
}

/// Whether a call that succeeded restarted the chain at rest first (the observers count it).
pub(crate) type Restarted = bool;

/// [`Stage::observe`], saying whether the chain restarted on the signal.
#[inline(always)]
pub(crate) fn observe_or_restart<C: Stage + ?Sized>(
    chain: &mut C,
    signal: &C::Signal,
) -> Result<(C::Rates, Restarted), Error> {
    let correction = chain.correct(signal);
    // One check for the whole chain: a NaN or ∞ anywhere (in the signal, or from an
    // overflow in any stage) reaches the last stage's rate, because every stage multiplies
    // its innovation by a positive finite gain and feeds the result on.
    if !C::correction_output(&correction).all_finite() {
        return refused_signal(chain, signal);
    }
    chain.commit(&correction);
    Ok((C::correction_rates(&correction), false))
}

/// [`Stage::propagate`], saying whether the chain restarted on the last signal.
#[inline(always)]
pub(crate) fn propagate_or_restart<C: Stage + ?Sized>(
    chain: &mut C,
    known: &C::Known,
) -> Result<Restarted, Error> {
    // A non-finite input makes the last stage's residual non-finite, which `advance`
    // refuses; only then is it worth finding out which it was (a cold path: the hot path
    // is the one comparison).
    if chain.advance(known).is_ok() {
        return Ok(false);
    }
    refused_known(chain, known)
}

/// What [`Stage::observe`] does with a signal whose correction is not finite: refuse a
/// non-finite signal, or restart at rest on a finite one and return the rates at rest. Cold,
/// so that the compiler lays it out away from the hot path (the arithmetic and one branch);
/// inlined, because a call would make the caller save registers on every update (measured: 5
/// instructions of a one-channel stage update on the Cortex-M4F).
#[cold]
#[inline(always)]
fn refused_signal<C: Stage + ?Sized>(
    chain: &mut C,
    signal: &C::Signal,
) -> Result<(C::Rates, Restarted), Error> {
    if !signal.all_finite() {
        return Err(Error::NonFiniteMeasurement);
    }
    chain.set_at_rest(signal);
    Ok((chain.rates(), true))
}

/// What [`Stage::propagate`] does when `advance` refused: a non-finite input is refused; a
/// finite one that a chain at rest on the last signal can take means the state was unusable,
/// so the chain restarts there and advances; otherwise the input itself was absurd and
/// nothing changes.
#[cold]
#[inline(always)]
fn refused_known<C: Stage + ?Sized>(chain: &mut C, known: &C::Known) -> Result<Restarted, Error> {
    if !known.all_finite() {
        return Err(Error::NonFiniteInput);
    }
    let saved = chain.state();
    let signal = chain.last_signal();
    chain.set_at_rest(&signal);
    match chain.advance(known) {
        Ok(()) => Ok(true),
        Err(refused) => {
            chain.restore(&saved);
            Err(refused)
        }
    }
}
