//! The plumbing every observer shares: the measurement gate (which also says whether the
//! observer has started), the self-restart count, and the range checks and bookkeeping
//! around `observe`, `propagate`, `propagate_acceleration` and the resets. Each observer
//! says what differs through [`Gated`] and writes only its own arithmetic.

use nalgebra::{RealField, SVector};

use crate::range::{INPUT, refuse_beyond, within};
use crate::{Error, Estimate, InputRange};

/// The part of an observer's state that every observer keeps the same way: whether it has
/// started, and how often it restarted itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Gate<T> {
    /// The measurement limit `observe` checks: the stated `range.measurement` once the
    /// observer has been reset or has propagated, and −1 (nothing passes) before, so that
    /// the first measurement takes the cold path, which starts the observer at rest on it
    /// instead of on a zero it never saw. One comparison serves both checks.
    limit: T,
    /// Self-restarts so far ([`ChannelObserver::restarts`](crate::ChannelObserver::restarts)).
    restarts: u32,
}

impl<T: RealField + Copy> Gate<T> {
    /// Not started (nothing passes), no restarts.
    pub(crate) fn unstarted() -> Self {
        Gate {
            limit: -T::one(),
            restarts: 0,
        }
    }

    /// Started: from now on a second observation replaces a sample, never primes.
    #[inline(always)]
    fn start(&mut self, measurement_range: T) {
        self.limit = measurement_range;
    }

    /// Counts one self-restart.
    #[inline(always)]
    pub(crate) fn count_restart(&mut self) {
        self.restarts = self.restarts.wrapping_add(1);
    }

    /// Self-restarts so far.
    pub(crate) fn restarts(&self) -> u32 {
        self.restarts
    }
}

/// What the shared plumbing needs from an observer: its range, its gate, and how it starts,
/// advances and observes. Implemented by the four observers of this crate and nothing else (the
/// module is private).
pub(crate) trait Gated<T: RealField + Copy, const N: usize> {
    /// The stated input range.
    fn stated_range(&self) -> &InputRange<T>;
    /// The gate, part of the state.
    fn gate(&self) -> &Gate<T>;
    /// The gate, to start it or count a restart.
    fn gate_mut(&mut self) -> &mut Gate<T>;
    /// Starts at rest on a measurement already checked to be within the range (so every
    /// state word it writes is representable); leaves the gate alone.
    fn start_at_rest(&mut self, measurement: &SVector<T, N>);
    /// Starts on a measurement and an estimate already checked to be within the range;
    /// leaves the gate alone. [`Error::Overflow`] (state unchanged) when the state they
    /// imply is not representable.
    fn start_at(&mut self, y: &SVector<T, N>, estimate: &Estimate<T, N>) -> Result<(), Error>;
    /// The known acceleration `ν = b0·u + κ` for an applied input within the range.
    fn known_acceleration_for(&self, applied: &SVector<T, N>) -> SVector<T, N>;
    /// One sample with an in-range `ν`; an unusable state restarts (and counts it).
    fn advance_known(&mut self, nu: &SVector<T, N>) -> Result<(), Error>;
    /// `observe` past the gate (the observer started, `y` within the range): the update,
    /// and its estimate; an unusable state restarts on `y` (and counts it).
    fn observe_in_range(&mut self, y: &SVector<T, N>) -> Result<Estimate<T, N>, Error>;
    /// The estimate as it stands ([`Observer::estimate`](crate::Observer::estimate)).
    fn current_estimate(&self) -> Estimate<T, N>;
}

/// The gate of every observer's `observe`: one comparison passes an in-range measurement
/// of a started observer; anything else takes [`first_measurement`] (cold).
#[inline(always)]
pub(crate) fn admit<T: RealField + Copy, const N: usize, O: Gated<T, N>>(
    observer: &mut O,
    measurement: &SVector<T, N>,
) -> Result<(), Error> {
    if !within(measurement, observer.gate().limit) {
        // Refused, or the observer's first measurement, which starts it at rest there and
        // goes on in the caller.
        first_measurement(observer, measurement)?;
    }
    Ok(())
}

/// The cold path of [`admit`], taken when the measurement fails the gate: a measurement
/// outside the range is refused (state unchanged); otherwise the observer has not propagated
/// since it was built, so it starts at rest on this measurement, and the caller goes on to
/// observe it (no peaking on the step from the zero it was built on). Until the first
/// propagation the gate stays shut, so a second measurement at that first instant replaces
/// the first, as observing twice does at every other instant.
///
/// Cold, and inlined as a cold block with no call in it: it only writes the state
/// ([`Gated::start_at_rest`], the range already checked) and does not observe, and the caller
/// goes on to its normal update, so the estimate has one path through `observe` (a call here
/// would make every one-channel update build a frame).
#[cold]
#[inline(always)]
fn first_measurement<T: RealField + Copy, const N: usize, O: Gated<T, N>>(
    observer: &mut O,
    measurement: &SVector<T, N>,
) -> Result<(), Error> {
    observer.stated_range().check_measurement(measurement)?;
    observer.start_at_rest(measurement);
    Ok(())
}

/// Every observer's `propagate`: one range check of the applied input (NaN fails it too),
/// then one sample with its `ν`, then the gate opens.
#[inline(always)]
pub(crate) fn propagate<T: RealField + Copy, const N: usize, O: Gated<T, N>>(
    observer: &mut O,
    applied: &SVector<T, N>,
) -> Result<(), Error> {
    refuse_beyond(applied, observer.stated_range().input, INPUT)?;
    let nu = observer.known_acceleration_for(applied);
    advance_and_start(observer, &nu)
}

/// Every observer's `propagate_acceleration`.
#[inline(always)]
pub(crate) fn propagate_acceleration<T: RealField + Copy, const N: usize, O: Gated<T, N>>(
    observer: &mut O,
    nu: &SVector<T, N>,
) -> Result<(), Error> {
    observer.stated_range().check_acceleration(nu)?;
    advance_and_start(observer, nu)
}

#[inline(always)]
fn advance_and_start<T: RealField + Copy, const N: usize, O: Gated<T, N>>(
    observer: &mut O,
    nu: &SVector<T, N>,
) -> Result<(), Error> {
    observer.advance_known(nu)?;
    mark_started(observer);
    Ok(())
}

/// Opens the gate to the stated measurement range: the observer has started.
#[inline(always)]
fn mark_started<T: RealField + Copy, const N: usize, O: Gated<T, N>>(observer: &mut O) {
    let limit = observer.stated_range().measurement;
    observer.gate_mut().start(limit);
}

/// Every observer's `reset_at_rest`.
pub(crate) fn reset_at_rest<T: RealField + Copy, const N: usize, O: Gated<T, N>>(
    observer: &mut O,
    measurement: &SVector<T, N>,
) -> Result<(), Error> {
    observer.stated_range().check_reset(measurement, None)?;
    observer.start_at_rest(measurement);
    mark_started(observer);
    Ok(())
}

/// Every observer's `reset_to`.
pub(crate) fn reset_to<T: RealField + Copy, const N: usize, O: Gated<T, N>>(
    observer: &mut O,
    measurement: &SVector<T, N>,
    estimate: &Estimate<T, N>,
) -> Result<(), Error> {
    observer
        .stated_range()
        .check_reset(measurement, Some((&estimate.rate, &estimate.disturbance)))?;
    observer.start_at(measurement, estimate)?;
    mark_started(observer);
    Ok(())
}

/// The [`Gated`] methods that read an observer's fields: its stated range and input map at
/// the paths given, its known acceleration (field `known_acceleration`) and its gate (field
/// `gate`), for its `impl Gated` block.
macro_rules! gated_fields {
    (range: $($range:ident).+, input: $($input:ident).+) => {
        #[inline(always)]
        fn stated_range(&self) -> &crate::InputRange<T> {
            &self.$($range).+
        }

        #[inline(always)]
        fn known_acceleration_for(&self, applied: &SVector<T, N>) -> SVector<T, N> {
            self.$($input).+.apply(applied) + self.known_acceleration
        }

        #[inline(always)]
        fn gate(&self) -> &crate::gate::Gate<T> {
            &self.gate
        }

        #[inline(always)]
        fn gate_mut(&mut self) -> &mut crate::gate::Gate<T> {
            &mut self.gate
        }
    };
}

/// The [`Observer`](crate::Observer) and [`ChannelObserver`](crate::ChannelObserver) impls
/// of the observer `$observer<T, N>`, the same for all four: every method goes through this
/// module (`observe` is [`admit`] then [`Gated::observe_in_range`]); `input_range` and
/// `is_finite` are its inherent methods, so that generic code sees what they say; the
/// restarts are its gate's.
macro_rules! observer_impls {
    ($observer:ident) => {
        impl<T: nalgebra::RealField + Copy, const N: usize> crate::Observer for $observer<T, N> {
            type Measurement = SVector<T, N>;
            type Input = SVector<T, N>;
            type Estimate = crate::Estimate<T, N>;
            type Error = crate::Error;

            #[inline(always)]
            fn observe(
                &mut self,
                measurement: &SVector<T, N>,
            ) -> Result<crate::Estimate<T, N>, crate::Error> {
                crate::gate::admit(self, measurement)?;
                crate::gate::Gated::observe_in_range(self, measurement)
            }

            #[inline(always)]
            fn propagate(&mut self, applied: &SVector<T, N>) -> Result<(), crate::Error> {
                crate::gate::propagate(self, applied)
            }

            fn propagate_acceleration(&mut self, nu: &SVector<T, N>) -> Result<(), crate::Error> {
                crate::gate::propagate_acceleration(self, nu)
            }

            fn set_known_acceleration(
                &mut self,
                kappa: &SVector<T, N>,
            ) -> Result<(), crate::Error> {
                crate::gate::Gated::stated_range(self).check_acceleration(kappa)?;
                self.known_acceleration = *kappa;
                Ok(())
            }

            fn reset_at_rest(&mut self, measurement: &SVector<T, N>) -> Result<(), crate::Error> {
                crate::gate::reset_at_rest(self, measurement)
            }

            fn reset_to(
                &mut self,
                measurement: &SVector<T, N>,
                estimate: &crate::Estimate<T, N>,
            ) -> Result<(), crate::Error> {
                crate::gate::reset_to(self, measurement, estimate)
            }

            fn estimate(&self) -> crate::Estimate<T, N> {
                crate::gate::Gated::current_estimate(self)
            }
        }

        impl<T: nalgebra::RealField + Copy, const N: usize> crate::ChannelObserver<T, N>
            for $observer<T, N>
        {
            fn input_range(&self) -> crate::InputRange<T> {
                $observer::input_range(self)
            }

            fn is_finite(&self) -> bool {
                $observer::is_finite(self)
            }

            fn restarts(&self) -> u32 {
                self.gate.restarts()
            }
        }
    };
}

pub(crate) use {gated_fields, observer_impls};
