//! The output-feedback loop: an observer and the saturated law, fed the applied input.

use ehgo::{ChannelObserver, Estimate};
use nalgebra::{RealField, SVector};

use crate::checks::{refusal, within};
use crate::controller::{ControlOutput, Controller, Reference, Status};
use crate::error::Error;
use crate::law::SaturatedLaw;
use crate::saturation::{Saturation, SmoothSat};

/// A report of the applied input is accepted up to `APPLIED_LIMIT_FACTOR·B` per channel
/// ([`OutputFeedbackLoop::applied_limit`]).
pub const APPLIED_LIMIT_FACTOR: f64 = 10.0;

/// After this many consecutive in-range measurements refused by the observer, the loop
/// restarts it at rest on the measurement ([`Status::ObserverReset`]).
pub const SELF_RESET_AFTER: u8 = 3;

/// One output-feedback loop over `N` channels (a position loop: `N = 3` with nominal
/// masses; an attitude loop: `N = 3` with the inertia matrix): any [`ChannelObserver`] of
/// `x1' = x2`, `x2' = x3 + ν` (the paper's cascaded EHGO, Khalil's standard EHGO, or one of
/// your own) and the [`SaturatedLaw`].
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
    /// Consecutive in-range measurements the observer refused.
    refused_in_range: u8,
}

impl<O, T, const N: usize, S> OutputFeedbackLoop<O, T, N, S>
where
    T: RealField + Copy,
    S: Saturation<T, N>,
    O: ChannelObserver<T, N>,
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
    /// The observers of [`ehgo`] refuse a `κ` beyond their acceleration range
    /// ([`ChannelObserver::input_range`]`().acceleration`, at most `T::MAX·2⁻³²`: about
    /// 7.9·10²⁸ in `f32`), while the law accepts one up to `T::MAX/(512·S)`. For a `κ` between
    /// the two the observer keeps its own, which is the mismatch above. For a `κ` any vehicle
    /// has, `new` cannot fail. [`try_new`](Self::try_new) reports the refusal instead, and it
    /// is the constructor for a `κ` that comes from outside (a parameter file, say).
    #[must_use]
    pub fn new(observer: O, law: SaturatedLaw<T, N, S>) -> Self {
        let mut observer = observer;
        // Refused only beyond the observer's acceleration range (see above); the observer
        // then keeps its own κ, and `try_new` is the form that reports it.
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
            refused_in_range: 0,
        }
    }

    /// The stated range of measurements and references, per channel: the smaller of the
    /// law's [`SaturatedLaw::input_limit`] and the observer's measurement range
    /// ([`ChannelObserver::input_range`]), so that every measurement the loop accepts the
    /// observer accepts too.
    #[must_use]
    #[inline]
    pub fn input_limit(&self) -> T {
        self.observer
            .input_range()
            .measurement
            .min(self.law.input_limit())
    }

    /// The stated range of [`report_applied`](Self::report_applied) per channel:
    /// `|u_i| ≤ APPLIED_LIMIT_FACTOR·B_i` (10·B: the law never asks more than `B(1 + h_s)`,
    /// `h_s ≤ 1`, and a failed-high actuator is not five times stronger than commanded).
    #[must_use]
    pub fn applied_limit(&self) -> SVector<T, N> {
        self.law.bound() * nalgebra::convert::<f64, T>(APPLIED_LIMIT_FACTOR)
    }

    /// The estimate lies within the law's [`SaturatedLaw::estimate_limit`].
    fn plausible(&self, e: &Estimate<T, N>) -> bool {
        let limit = self.law.estimate_limit();
        // `&`, not `&&`: one branch for all channels.
        (0..N).fold(true, |ok, i| {
            ok & (e.rate[i].abs() <= limit[i]) & (e.disturbance[i].abs() <= limit[i])
        })
    }

    /// Restarts the observer at rest on `measurement` and observes it: the defined
    /// self-reset for an observer whose state has become unusable.
    fn self_reset(&mut self, measurement: &SVector<T, N>) -> Option<Estimate<T, N>> {
        self.refused_in_range = 0;
        self.observer
            .reset_at_rest(measurement)
            .and_then(|()| self.observer.observe(measurement))
            .ok()
    }

    /// One sampling period: propagate with the applied input, observe `measurement`,
    /// compute the command (see the type's docs for the order and the rejections).
    ///
    /// A measurement with a component beyond [`input_limit`](Self::input_limit) (or NaN, ±∞)
    /// is refused before the observer sees it: the observer coasts and the previous command is
    /// held ([`Status::HeldMeasurementRejected`]). A reference beyond it holds the command
    /// likewise ([`Status::HeldReferenceRejected`]), after the observer has observed the
    /// (good) measurement. **No trapped state**: when the observer refuses
    /// [`SELF_RESET_AFTER`] in-range measurements in a row, or its estimate leaves the law's
    /// [`SaturatedLaw::estimate_limit`] (or makes the law's arithmetic non-finite), the loop restarts it at rest on the measurement and returns a
    /// fresh command, reported as [`Status::ObserverReset`]; from there the loop is a clean
    /// twin restarted at rest, and converges like one (`O(ε)` after a few `ε/l2`). An
    /// observer that restarts itself during the tick ([`ChannelObserver::restarts`]) is
    /// reported the same way.
    ///
    /// Always inlined into the caller's loop: without LTO (what a dependent crate's default
    /// release build gets) the call and the returned command through memory cost ~40 of the
    /// one-channel tick's instructions (`benches/README.md`, downstream profile).
    #[inline(always)]
    pub fn tick(
        &mut self,
        measurement: &SVector<T, N>,
        reference: &Reference<T, N>,
    ) -> ControlOutput<T, N> {
        let limit = self.input_limit();
        let restarts = self.observer.restarts();
        // The applied input was checked against its range when it was stored, but the
        // observer may still refuse it (its own range): it then does not advance, say so.
        let propagated = !self.pending || self.observer.propagate(&self.applied).is_ok();
        self.pending = false;
        let measurement_ok = within(measurement, limit);
        let mut estimate = if !measurement_ok {
            None
        } else if self.started {
            // A refused observation changes nothing; an observer that restarted itself on
            // this measurement returns its estimate at rest, and its restart count says so.
            self.observer.observe(measurement).ok()
        } else {
            self.observer
                .reset_at_rest(measurement)
                .and_then(|()| self.observer.observe(measurement))
                .ok()
        };
        let mut reset = self.observer.restarts() != restarts;
        if measurement_ok && estimate.is_none() {
            self.refused_in_range = self.refused_in_range.saturating_add(1);
            if self.refused_in_range >= SELF_RESET_AFTER {
                estimate = self.self_reset(measurement);
                reset = estimate.is_some();
            }
        } else if estimate.is_some() {
            self.refused_in_range = 0;
        }
        let reference_ok = reference.within(limit);
        let mut command = match estimate {
            None => ControlOutput {
                u: self.last,
                status: Status::HeldMeasurementRejected,
            },
            Some(_) if !reference_ok => ControlOutput {
                u: self.last,
                status: Status::HeldReferenceRejected,
            },
            Some(e) => match self
                .plausible(&e)
                .then(|| self.law.checked_command(measurement, &e, reference))
                .flatten()
            {
                Some(c) => c,
                // Measurement and reference are in range: the estimate is unusable
                // (beyond the law's estimate limit, or it made the law non-finite).
                None => match self.self_reset(measurement) {
                    Some(fresh) => {
                        reset = true;
                        self.law.command(measurement, &fresh, reference)
                    }
                    None => ControlOutput {
                        u: self.last,
                        status: Status::HeldMeasurementRejected,
                    },
                },
            },
        };
        if reset && command.status.is_fresh() {
            command.status = Status::ObserverReset;
        } else if !propagated && command.status.is_fresh() {
            command.status = Status::ObserverRejectedInput;
        }
        if estimate.is_some() || reset {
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
    /// A report within [`applied_limit`](Self::applied_limit) is taken as it is, not
    /// clamped: a clipped value would feed the observer an input that was not applied. A
    /// larger one is garbage and refused: one `1e300` report, taken, would cost ≈ 23 s of full
    /// authority in the wrong direction to forget; a report at the limit is a disturbance
    /// impulse of at most `10·B/m0` over one period, forgotten at the observer's speed.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`], or [`Error::InputOutOfRange`]`("applied")` beyond
    /// [`applied_limit`](Self::applied_limit); the command stays the applied input.
    pub fn report_applied(&mut self, applied: &SVector<T, N>) -> Result<(), Error> {
        let limit = self.applied_limit();
        if (0..N).all(|i| applied[i].abs() <= limit[i]) {
            self.applied = *applied;
            Ok(())
        } else {
            Err(refusal(applied, "applied"))
        }
    }

    /// Restarts the observer at rest on `measurement` (zero rate and disturbance estimate)
    /// and forgets the previous command; the next tick observes without propagating, so
    /// there is no kick.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`], [`Error::InputOutOfRange`]`("measurement")` beyond
    /// [`input_limit`](Self::input_limit) (the law's and the observer's), or the observer's
    /// refusal; nothing changes.
    pub fn reset(&mut self, measurement: &SVector<T, N>) -> Result<(), Error> {
        if !within(measurement, self.input_limit()) {
            return Err(refusal(measurement, "measurement"));
        }
        self.observer.reset_at_rest(measurement)?;
        self.started = true;
        self.pending = false;
        self.refused_in_range = 0;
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
    O: ChannelObserver<T, N>,
{
    #[inline]
    fn tick(
        &mut self,
        measurement: &SVector<T, N>,
        reference: &Reference<T, N>,
    ) -> ControlOutput<T, N> {
        OutputFeedbackLoop::tick(self, measurement, reference)
    }

    fn report_applied(&mut self, applied: &SVector<T, N>) -> Result<(), Error> {
        OutputFeedbackLoop::report_applied(self, applied)
    }

    fn reset(&mut self, measurement: &SVector<T, N>) -> Result<(), Error> {
        OutputFeedbackLoop::reset(self, measurement)
    }
}
