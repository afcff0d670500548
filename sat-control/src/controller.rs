//! The shape every controller of this crate shares: one call per tick, the applied input
//! reported back, a reset without a kick.

use nalgebra::{RealField, SVector};

use crate::Error;

/// What a channel should do: position, velocity and acceleration per channel, in the units
/// of the measurement (\[m\], \[m/s\], \[m/s²\] for a position loop; \[rad\], \[rad/s\],
/// \[rad/s²\] for attitude).
///
/// The velocity and acceleration are given, never differentiated from the position, so a
/// step in `position` is a step and nothing else (no derivative kick in any controller).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference<T: RealField + Copy, const N: usize> {
    /// Desired output `s_d`.
    pub position: SVector<T, N>,
    /// Desired rate `ṡ_d` (the derivative terms track it).
    pub velocity: SVector<T, N>,
    /// Desired acceleration `s̈_d` (feed-forward, where the controller uses it).
    pub acceleration: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> Reference<T, N> {
    /// A full reference.
    #[must_use]
    pub fn new(
        position: SVector<T, N>,
        velocity: SVector<T, N>,
        acceleration: SVector<T, N>,
    ) -> Self {
        Reference {
            position,
            velocity,
            acceleration,
        }
    }

    /// Hold `position` (zero velocity and acceleration): a set-point.
    #[must_use]
    pub fn hold(position: SVector<T, N>) -> Self {
        Reference {
            position,
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        }
    }

    /// The origin, at rest.
    #[must_use]
    pub fn zero() -> Self {
        Reference::hold(SVector::zeros())
    }

    /// `true` when every component of the three vectors lies in `[−limit, limit]` (NaN
    /// fails): the range check of the loop and the PID ([`within3`](crate::checks::within3)).
    #[inline]
    pub(crate) fn within(&self, limit: T) -> bool {
        crate::checks::within3(&self.position, &self.velocity, &self.acceleration, limit)
    }

    /// `true` when every component is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(self.velocity.iter())
            .chain(self.acceleration.iter())
            .all(|v| v.is_finite())
    }
}

/// What happened in a tick.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Status {
    /// A fresh command inside the linear region of the saturation / inside the limits.
    Ok,
    /// A fresh command, limited by the saturation or the output limits.
    Saturated,
    /// The measurement was NaN, infinite, beyond the controller's stated `input_limit`, or
    /// refused by the observer: the previous command
    /// (zero if none) is held and the observer coasted over the sample.
    HeldMeasurementRejected,
    /// The reference was NaN, infinite or beyond the stated `input_limit`: the previous
    /// command (zero if none) is held.
    HeldReferenceRejected,
    /// The time step was zero, negative, non-finite or outside the PID's
    /// `time_step_range`: the previous output is held
    /// and the state is unchanged.
    HeldInvalidTimeStep,
    /// A fresh command, but the observer refused to propagate over the last period with the
    /// applied input (finite but so large that its state would overflow): the observer did
    /// not advance, then observed the new measurement as usual. Whether the command is
    /// also saturated is not reported in that tick.
    ObserverRejectedInput,
    /// A fresh command, computed after the loop restarted its observer at rest on the
    /// measurement: the observer had refused several in-range measurements in a row, or its
    /// estimate made the law non-finite (the defined self-reset of an unusable state).
    ObserverReset,
}

impl Status {
    /// `true` for a freshly computed command ([`Ok`](Self::Ok),
    /// [`Saturated`](Self::Saturated), [`ObserverRejectedInput`](Self::ObserverRejectedInput)
    /// or [`ObserverReset`](Self::ObserverReset)), `false` when a previous command is held.
    #[must_use]
    pub fn is_fresh(self) -> bool {
        matches!(
            self,
            Status::Ok | Status::Saturated | Status::ObserverRejectedInput | Status::ObserverReset
        )
    }
}

/// The command to apply over the next sampling period, and how it was obtained. `u` is
/// always finite and within the controller's bound.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput<T: RealField + Copy, const N: usize> {
    /// The input to apply (a force \[N\], a torque \[N·m\], per channel).
    pub u: SVector<T, N>,
    /// How `u` was obtained.
    pub status: Status,
}

/// A sampled-data controller over `N` channels, driven once per tick. The PID and the
/// output-feedback loops (standard or cascaded EHGO) all implement it, so a harness drives
/// them the same way:
///
/// ```text
/// controller.reset(&y0)?;                      // at rest on the first measurement, no kick
/// every tick k:  cmd = controller.tick(&y_k, &reference_k);
///                applied = actuator(cmd.u);     // clipping, motor limits, mixer …
///                controller.report_applied(&applied)?;   // optional: when applied ≠ cmd.u
/// ```
pub trait Controller<T: RealField + Copy, const N: usize> {
    /// One sampling period: takes the measurement and the reference of tick `k` and returns
    /// the command to apply until tick `k + 1`. Never fails and never returns a non-finite
    /// command; a rejected sample is reported in [`ControlOutput::status`].
    fn tick(
        &mut self,
        measurement: &SVector<T, N>,
        reference: &Reference<T, N>,
    ) -> ControlOutput<T, N>;

    /// Reports the input actually applied since the last tick, when it differs from the
    /// command (downstream clipping, a failed actuator). The next tick uses it (observer
    /// propagation, anti-windup) instead of the command.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`], or [`Error::InputOutOfRange`]`("applied")` beyond the
    /// controller's stated range; the command is kept as the applied input.
    fn report_applied(&mut self, applied: &SVector<T, N>) -> Result<(), Error>;

    /// Restarts at rest on `measurement`: zero rates, zero integral, zero disturbance
    /// estimate, no kick on the next tick.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`], or [`Error::InputOutOfRange`]`("measurement")` beyond the
    /// controller's stated range; the state is unchanged.
    fn reset(&mut self, measurement: &SVector<T, N>) -> Result<(), Error>;
}
