//! The output-feedback loop: an observer and the saturated law, fed the applied input.

use ehgo::{Estimate, Observer};
use nalgebra::{RealField, SVector};

use crate::controller::{Command, Controller, Reference, Status};
use crate::error::Error;
use crate::law::SaturatedLaw;
use crate::saturation::{Saturation, SmoothSat};

/// One output-feedback loop over `N` channels (a position loop: `N = 3` with nominal
/// masses; an attitude loop: `N = 3` with the inertia matrix): any [`Observer`] of
/// `x1' = x2`, `x2' = x3 + ν` (the paper's cascaded EHGO, Khalil's standard EHGO) and the
/// [`SaturatedLaw`].
///
/// One [`tick`](Self::tick) per sampling period does, in this order:
/// 1. **propagate** the observer over the previous period with the input actually applied
///    (the previous command, or what [`report_applied`](Self::report_applied) said after
///    downstream clipping; `observer-math` §3.6);
/// 2. **observe** the measurement `y_k`;
/// 3. **compute** `u_k` from `y_k`, the estimate and the reference.
///
/// The observer observes the **measurement itself**, not the tracking error `y − r`: the
/// reference enters only the law, so a reference step gives no observer kick (its
/// `x̂2, x̂3` would otherwise peak like `1/ε`, `1/ε²`). This is the one intentional
/// difference from the paper, which observes `s − s_d`; for a constant reference the two are
/// identical, and for a moving one the law's `ṙ`, `r̈` terms restore the paper's
/// error dynamics exactly (the paper's `x̂3` contains `−s̈_d`, ours does not and adds the
/// feed-forward instead).
///
/// The command is never non-finite: a NaN/∞ (or overflowing) measurement is refused, the
/// observer coasts over the sample and the previous command (zero if none) is held,
/// reported as [`Status::HeldMeasurementRejected`]; a bad reference holds the command
/// likewise ([`Status::HeldReferenceRejected`]). The first tick after construction or
/// [`reset`](Self::reset) starts the observer at rest on the measurement (no peaking from the
/// initial position). When the observer refuses to propagate the applied input (a finite
/// but absurd reported input that would overflow its state), it stays where it was, the
/// tick still observes and computes a fresh command, and reports
/// [`Status::ObserverRejectedInput`] (unless the command is held for another reason).
///
/// The loop has a single known acceleration `κ`, the law's: [`new`](Self::new) gives it to
/// the observer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputFeedbackLoop<O, T: RealField + Copy, const N: usize, S = SmoothSat<T>> {
    observer: O,
    law: SaturatedLaw<T, N, S>,
    /// The input applied over the current period (propagated at the next tick).
    applied: SVector<T, N>,
    /// The last command returned.
    last: SVector<T, N>,
    /// The observer has observed at least once since construction or reset.
    started: bool,
    /// A period has passed since the last observation or coast (something to propagate).
    pending: bool,
}

impl<O, T, const N: usize, S> OutputFeedbackLoop<O, T, N, S>
where
    T: RealField + Copy,
    S: Saturation<T, N>,
    O: Observer<Measurement = SVector<T, N>, Input = SVector<T, N>, Estimate = Estimate<T, N>>,
    Error: From<O::Error>,
{
    /// Wraps an observer (built with the nominal gain matching the law's) and a law. The
    /// observer is restarted at rest on the first measurement.
    ///
    /// **The loop has one known acceleration `κ`, the law's** ([`SaturatedLaw::known_acceleration`]):
    /// `new` gives it to the observer (`Observer::set_known_acceleration`), replacing whatever
    /// the observer was built with, so that the observer's `x̂3` excludes exactly what the law
    /// cancels. (Two different values would leave a silent steady offset `(κ_obs − κ_law)/kp`,
    /// `g/kp` for a forgotten gravity.) Setting another `κ` later through
    /// [`observer_mut`](Self::observer_mut) re-creates that mismatch.
    ///
    /// The observers of [`ehgo`] refuse only a non-finite `κ`, which the law has already
    /// excluded (it is checked finite in `T`), so for them this cannot fail; for an observer
    /// that may refuse, use [`try_new`](Self::try_new).
    #[must_use]
    pub fn new(observer: O, law: SaturatedLaw<T, N, S>) -> Self {
        let mut observer = observer;
        // Cannot fail for a finite κ (see above). An observer that refuses anyway keeps its
        // own κ; `try_new` is the checked form for such observers.
        let _ = observer.set_known_acceleration(&law.known_acceleration());
        Self::assemble(observer, law)
    }

    /// [`new`](Self::new), reporting the observer's refusal of the law's `κ`.
    ///
    /// # Errors
    /// The observer's error (converted), when it refuses `set_known_acceleration`; the
    /// observer and the law are dropped.
    pub fn try_new(observer: O, law: SaturatedLaw<T, N, S>) -> Result<Self, Error> {
        let mut observer = observer;
        observer.set_known_acceleration(&law.known_acceleration())?;
        Ok(Self::assemble(observer, law))
    }

    fn assemble(observer: O, law: SaturatedLaw<T, N, S>) -> Self {
        OutputFeedbackLoop {
            observer,
            law,
            applied: SVector::zeros(),
            last: SVector::zeros(),
            started: false,
            pending: false,
        }
    }

    /// One sampling period: propagate with the applied input, observe `measurement`,
    /// compute the command (see the type's docs for the order and the rejections).
    pub fn tick(
        &mut self,
        measurement: &SVector<T, N>,
        reference: &Reference<T, N>,
    ) -> Command<T, N> {
        // The applied input was checked finite when it was stored, but a finite, absurd one
        // can still overflow the observer, which then refuses it and does not advance: say so.
        let propagated = !self.pending || self.observer.propagate(&self.applied).is_ok();
        self.pending = false;
        // The observer refuses a NaN, ∞ or overflowing measurement itself (and coasts).
        let estimate = if self.started {
            self.observer.observe(measurement)
        } else {
            self.observer
                .reset_at_rest(measurement)
                .and_then(|()| self.observer.observe(measurement))
        }
        .ok();
        let mut command = match estimate {
            None => Command {
                u: self.last,
                status: Status::HeldMeasurementRejected,
            },
            Some(estimate) => self
                .law
                .checked_command(measurement, &estimate, reference)
                .unwrap_or(Command {
                    u: self.last,
                    status: Status::HeldReferenceRejected,
                }),
        };
        if !propagated && command.status.is_fresh() {
            command.status = Status::ObserverRejectedInput;
        }
        if estimate.is_some() {
            self.started = true;
        }
        // Propagate at the next tick, also after a rejected sample (the observer coasts),
        // but only once the observer has been started on a measurement.
        self.pending = self.started;
        self.applied = command.u;
        self.last = command.u;
        command
    }

    /// Reports the input actually applied since the last tick (after downstream clipping);
    /// the next tick propagates the observer with it.
    ///
    /// A finite report is taken as it is, not clamped: the loop knows no actuator authority
    /// (a failed-high actuator can apply more than was commanded, and the saturation may be
    /// any [`Saturation`]), and a clipped value would feed the observer an input that was
    /// not applied. A report large enough to overflow the observer is refused by it at the
    /// next tick, which says [`Status::ObserverRejectedInput`]; a smaller absurd one is a
    /// disturbance impulse the estimate absorbs and forgets at the observer's speed.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`]; the command stays the applied input.
    pub fn report_applied(&mut self, applied: &SVector<T, N>) -> Result<(), Error> {
        if applied.iter().all(|v| v.is_finite()) {
            self.applied = *applied;
            Ok(())
        } else {
            Err(Error::NonFiniteInput)
        }
    }

    /// Restarts the observer at rest on `measurement` (zero rate and disturbance estimate)
    /// and forgets the previous command; the next tick observes without propagating, so
    /// there is no kick.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] (or the observer's refusal); nothing changes.
    pub fn reset(&mut self, measurement: &SVector<T, N>) -> Result<(), Error> {
        if !measurement.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFiniteInput);
        }
        self.observer.reset_at_rest(measurement)?;
        self.started = true;
        self.pending = false;
        self.applied = SVector::zeros();
        self.last = SVector::zeros();
        Ok(())
    }

    /// The observer's current estimate.
    #[must_use]
    pub fn estimate(&self) -> Estimate<T, N> {
        self.observer.estimate()
    }

    /// The observer.
    #[must_use]
    pub fn observer(&self) -> &O {
        &self.observer
    }

    /// The observer, mutably. Changing it between ticks is the caller's responsibility; in
    /// particular a known acceleration set here that differs from the law's
    /// ([`SaturatedLaw::known_acceleration`]) leaves a steady offset.
    pub fn observer_mut(&mut self) -> &mut O {
        &mut self.observer
    }

    /// The law.
    #[must_use]
    pub fn law(&self) -> &SaturatedLaw<T, N, S> {
        &self.law
    }

    /// The last command returned (zero before the first tick).
    #[must_use]
    pub fn last_command(&self) -> SVector<T, N> {
        self.last
    }
}

impl<O, T, const N: usize, S> Controller<T, N> for OutputFeedbackLoop<O, T, N, S>
where
    T: RealField + Copy,
    S: Saturation<T, N>,
    O: Observer<Measurement = SVector<T, N>, Input = SVector<T, N>, Estimate = Estimate<T, N>>,
    Error: From<O::Error>,
{
    fn tick(&mut self, measurement: &SVector<T, N>, reference: &Reference<T, N>) -> Command<T, N> {
        OutputFeedbackLoop::tick(self, measurement, reference)
    }

    fn report_applied(&mut self, applied: &SVector<T, N>) -> Result<(), Error> {
        OutputFeedbackLoop::report_applied(self, applied)
    }

    fn reset(&mut self, measurement: &SVector<T, N>) -> Result<(), Error> {
        OutputFeedbackLoop::reset(self, measurement)
    }
}
