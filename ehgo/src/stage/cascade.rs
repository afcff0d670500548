//! Blocks in series.

use super::Stage;
use super::chain::Chain;
use crate::{Advisories, Error};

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

/// The head's signal in, the tail's rate out, the known input into the tail, and the rates of
/// both, head first.
impl<A, B> Stage for Cascade<A, B>
where
    A: Stage,
    B: Stage<Signal = A::Rate>,
{
    type Signal = A::Signal;
    type Rate = B::Rate;
    type Known = B::Known;
    type Rates = (A::Rates, B::Rates);

    #[inline]
    fn rates(&self) -> Self::Rates {
        (self.head.rates(), self.tail.rates())
    }

    #[inline]
    fn last_rate(&self) -> Self::Rate {
        self.tail.last_rate()
    }

    fn advisories(&self) -> Advisories {
        self.head.advisories().merge(self.tail.advisories())
    }

    fn is_finite(&self) -> bool {
        self.head.is_finite() && self.tail.is_finite()
    }
}

impl<A, B> Chain<A::Signal, B::Rate, B::Known, (A::Rates, B::Rates)> for Cascade<A, B>
where
    A: Stage,
    B: Stage<Signal = A::Rate>,
{
    type Correction = (A::Correction, B::Correction);
    type State = (A::State, B::State);

    #[inline(always)]
    fn correct(&self, signal: &A::Signal) -> Self::Correction {
        let head = self.head.correct(signal);
        let tail = self.tail.correct(&A::correction_output(&head));
        (head, tail)
    }

    #[inline(always)]
    fn correction_rates(correction: &Self::Correction) -> (A::Rates, B::Rates) {
        (
            A::correction_rates(&correction.0),
            B::correction_rates(&correction.1),
        )
    }

    #[inline(always)]
    fn correction_output(correction: &Self::Correction) -> B::Rate {
        B::correction_output(&correction.1)
    }

    #[inline(always)]
    fn commit(&mut self, correction: &Self::Correction) {
        self.head.commit(&correction.0);
        self.tail.commit(&correction.1);
    }

    #[inline(always)]
    fn advance(&mut self, known: &B::Known) -> Result<(), Error> {
        // The tail is the only part that can fail; advance it first so that a failure
        // leaves the whole chain untouched.
        self.tail.advance(known)?;
        self.head.coast();
        Ok(())
    }

    #[inline(always)]
    fn coast(&mut self) {
        self.tail.coast();
        self.head.coast();
    }

    fn set_at_rest(&mut self, signal: &A::Signal) {
        self.head.set_at_rest(signal);
        self.tail.set_at_rest(&self.head.last_rate());
    }

    fn set_to(&mut self, signal: &A::Signal, rates: &(A::Rates, B::Rates)) {
        self.head.set_to(signal, &rates.0);
        self.tail.set_to(&self.head.last_rate(), &rates.1);
    }

    fn state(&self) -> Self::State {
        (self.head.state(), self.tail.state())
    }

    fn restore(&mut self, state: &Self::State) {
        self.head.restore(&state.0);
        self.tail.restore(&state.1);
    }

    fn last_signal(&self) -> A::Signal {
        self.head.last_signal()
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector1;

    use super::super::chain::Chain;
    use super::super::{Cascade, HighGainStage, Stage};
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

    /// A reset whose implied state does not fit the scalar is refused, whichever stage it
    /// overflows, and leaves the chain exactly as it was.
    #[test]
    fn a_reset_that_overflows_any_stage_is_refused() {
        // h = 10 s: the gains β/h are below 1, so a residual rate/(β/h) can overflow.
        let slow =
            HighGainStage::<f64, 1>::new([1.0], [1.0], 10.0, Discretization::MatchedPole).unwrap();
        let big = Vector1::new(f64::MAX * 0.9);
        let small = Vector1::new(1.0);
        let y = Vector1::new(2.0);

        let mut single = slow;
        assert_eq!(single.reset_to(&y, &big), Err(crate::Error::Overflow));
        assert_eq!(single, slow);
        assert!(single.reset_to(&y, &small).is_ok());

        let chain = Cascade::new(slow, slow);
        for rates in [(big, small), (small, big)] {
            let mut c = chain;
            assert_eq!(c.reset_to(&y, &rates), Err(crate::Error::Overflow));
            assert_eq!(c, chain);
        }
        let mut c = chain;
        assert!(c.reset_to(&y, &(small, small)).is_ok());
        assert_eq!(c.rates(), (small, small));
    }

    /// A low-pass reset whose lag `signal − filtered` overflows is refused and changes nothing.
    #[test]
    fn a_low_pass_reset_that_overflows_is_refused() {
        let filter =
            crate::LowPassStage::<f64, 1>::new([0.01], 1e-3, Discretization::MatchedPole).unwrap();
        let mut f = filter;
        let (max, min) = (Vector1::new(f64::MAX), Vector1::new(-f64::MAX));
        assert_eq!(f.reset_to(&max, &min), Err(crate::Error::Overflow));
        assert_eq!(f, filter);
        assert!(f.reset_to(&max, &max).is_ok());
        assert_eq!(f.rates(), max);
    }
}
