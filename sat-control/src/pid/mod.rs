//! The classical PID, the paper's baseline and a controller in its own right.

use nalgebra::{RealField, SVector, convert};

use crate::checks::{refusal, within};
use crate::controller::{ControlOutput, Controller, Reference, Status};
use crate::error::Error;
use crate::saturation::clamp_each;

mod config;
mod params;

use config::{PidConfig, StepCoefficients, gains, ranges};
pub use params::{AntiWindup, PidParams};

fn all_finite<T: RealField + Copy, const N: usize>(v: &SVector<T, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// A PID over `N` independent channels with an explicit time step, derivative on the
/// (filtered) measurement, anti-windup driven by the applied output, output limits, reset,
/// and bumpless gain changes. See [`PidParams`] for the law and the sign convention.
///
/// - `dt` is passed to every [`update`](Self::update); a zero, negative or non-finite `dt`
///   (or a NaN/∞ measurement or reference) holds the previous output, changes nothing and
///   says so in [`ControlOutput::status`]. The `dt` of a rejected measurement or reference still
///   counts: the next accepted update spans the time since the last accepted one.
/// - The derivative acts on `y`, and the reference rate `ṙ` is taken as given, so a
///   set-point step moves the output only through `kp` (no derivative kick). The filter is
///   `ẏ_f ← a·ẏ_f + (1 − a)·Δy/dt`, `a = T_f/(T_f + dt)` (backward Euler, stable for every
///   `dt`). The first update after construction or reset has no derivative.
/// - The integral is stored in output units (`I = ∫ki·e`), so changing `ki` never bumps the
///   output, and [`set_gains`](Self::set_gains) rescales it so that changing `kp` or `kd`
///   does not either. Under every anti-windup scheme but
///   [`AntiWindup::None`] it is clamped to `[output_min − bias, output_max − bias]` (see
///   [`AntiWindup`]); without one it is only kept finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid<T: RealField + Copy, const N: usize> {
    config: PidConfig<T, N>,
    state: PidState<T, N>,
}

/// What an update changes. A reset is one assignment of it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PidState<T: RealField + Copy, const N: usize> {
    integral: SVector<T, N>,
    previous_measurement: SVector<T, N>,
    rate: SVector<T, N>,
    requested: SVector<T, N>,
    applied: SVector<T, N>,
    output: SVector<T, N>,
    last_error: SVector<T, N>,
    last_rate_error: SVector<T, N>,
    /// Time \[s\] covered by samples rejected since the last accepted update (not by
    /// invalid time steps): the next accepted update spans it as well.
    skipped_time: T,
    /// `false` until the first update after construction: that one has no derivative.
    started: bool,
}

impl<T: RealField + Copy, const N: usize> PidState<T, N> {
    /// At rest with `output` held (the clamped bias or zero), `measurement` as the last one.
    fn at_rest(measurement: &SVector<T, N>, output: SVector<T, N>, started: bool) -> Self {
        PidState {
            integral: SVector::zeros(),
            previous_measurement: *measurement,
            rate: SVector::zeros(),
            requested: output,
            applied: output,
            output,
            last_error: SVector::zeros(),
            last_rate_error: SVector::zeros(),
            skipped_time: T::zero(),
            started,
        }
    }
}

impl<T: RealField + Copy, const N: usize> Pid<T, N> {
    /// Builds the PID at rest (zero integral, zero output; the first update has no
    /// derivative).
    ///
    /// # Errors
    /// [`Error::Negative`]/[`Error::NonFinite`] for `kp`, `ki`, `kd`, `derivative_filter`;
    /// [`Error::NonPositive`] for `tracking_time` or `sample_period`; [`Error::NonFinite`]
    /// for the limits, `bias`, `feed_forward`; [`Error::EmptyRange`]`("output")` when
    /// `output_min ≥ output_max` (also after conversion to `T`). Every coefficient is
    /// checked again after the conversion to `T`: one that overflows `T` (say `kp = 1e39`
    /// for `f32`) is [`Error::OutOfRange`] naming it, and so is a `sample_period` that
    /// underflows to 0.
    pub fn new(params: &PidParams<N>) -> Result<Self, Error> {
        let config = PidConfig::new(params)?;
        // Zero clamped into the limits: the output a PID that has never run holds.
        let zero = SVector::zeros();
        let resting = clamp_each(&zero, &config.output_min, &config.output_max, &zero);
        let pid = Pid {
            config,
            state: PidState::at_rest(&SVector::zeros(), resting, false),
        };
        Ok(pid)
    }

    #[inline]
    fn clamp(&self, v: &SVector<T, N>, fallback: &SVector<T, N>) -> SVector<T, N> {
        clamp_each(
            v,
            &self.config.output_min,
            &self.config.output_max,
            fallback,
        )
    }

    fn hold(&self, status: Status) -> ControlOutput<T, N> {
        ControlOutput {
            u: self.state.output,
            status,
        }
    }

    /// One update over the time step `dt` \[s\] since the previous one.
    ///
    /// A sample refused for a non-finite (or overflowing) measurement or reference still
    /// lets its `dt` pass: the next accepted update differentiates and integrates over the
    /// whole span since the last accepted one (`Δy` over the summed time, `ki·e` times it),
    /// so one dropped sample neither doubles the derivative nor loses integration time. An
    /// invalid `dt` passes no time.
    pub fn update(
        &mut self,
        measurement: &SVector<T, N>,
        reference: &Reference<T, N>,
        dt: T,
    ) -> ControlOutput<T, N> {
        let r = self.config.ranges;
        if !(dt >= r.dt_min && dt <= r.dt_max) {
            return self.hold(Status::HeldInvalidTimeStep);
        }
        if !within(measurement, r.input_limit) {
            return self.reject(Status::HeldMeasurementRejected, dt);
        }
        if !reference.within(r.input_limit) {
            return self.reject(Status::HeldReferenceRejected, dt);
        }
        // The time since the last accepted update, at most `dt_max` (a select, not `min`,
        // which is a `fminf` call on a Cortex-M4F; both operands are finite here).
        let since = self.state.skipped_time + dt;
        let span = if since > r.dt_max { r.dt_max } else { since };
        let g = &self.config.gains;
        let error = reference.position - measurement;
        let (rate, integral) = if self.state.started {
            // No division on the nominal path: the coefficients of one sample period were
            // computed at construction; another span computes its own (out of line).
            let c = StepCoefficients::select(
                &self.config.nominal,
                span,
                self.config.filter,
                self.config.tracking_time,
            );
            let rate = self.state.rate * c.retain
                + (measurement - self.state.previous_measurement) * c.rate_gain;
            let mut increment = g.ki.component_mul(&error) * span;
            if self.config.conditional {
                // While the actuator holds the output below the request, no increment may
                // push further up (`min(·, 0)`), and while it holds it above, none further
                // down (`max(·, 0)`); an increment back toward the limit passes. For a finite
                // x (the ranges keep it below T::MAX/64), min(x, 0) = (x − |x|)/2 and
                // max(x, 0) = (x + |x|)/2 exactly, with no branch and no `fminf` call.
                let half = convert::<f64, T>(0.5);
                for (i, x) in increment.iter_mut().enumerate() {
                    if self.state.requested[i] > self.state.applied[i] {
                        *x = (*x - x.abs()) * half;
                    } else if self.state.requested[i] < self.state.applied[i] {
                        *x = (*x + x.abs()) * half;
                    }
                }
            }
            if self.config.tracking_time.is_some() {
                increment += (self.state.applied - self.state.requested) * c.tracking;
            }
            (
                rate,
                self.clamp_integral(&(self.state.integral + increment)),
            )
        } else {
            (SVector::zeros(), self.state.integral)
        };
        // No finiteness check here: the ranges above keep every term below T::MAX/64
        // (`ranges`), and the hostile-input campaign (tests/sat_control/hostile_inputs/values.rs) checks it.
        let rate_error = reference.velocity - rate;
        let requested = g.kp.component_mul(&error)
            + integral
            + g.kd.component_mul(&rate_error)
            + self.config.bias
            + self
                .config
                .feed_forward
                .component_mul(&reference.acceleration);
        let output = self.clamp(&requested, &self.state.output);
        let status = if output == requested {
            Status::Ok
        } else {
            Status::Saturated
        };
        self.state.integral = integral;
        self.state.rate = rate;
        self.state.previous_measurement = *measurement;
        // A non-finite request (overflow) must not enter the back-calculation.
        self.state.requested = if all_finite(&requested) {
            requested
        } else {
            output
        };
        self.state.applied = output;
        self.state.output = output;
        self.state.last_error = error;
        self.state.last_rate_error = rate_error;
        self.state.skipped_time = T::zero();
        self.state.started = true;
        ControlOutput { u: output, status }
    }

    /// Holds the output for a rejected sample whose time step `dt` (valid) still passes.
    fn reject(&mut self, status: Status, dt: T) -> ControlOutput<T, N> {
        if self.state.started {
            self.state.skipped_time = (self.state.skipped_time + dt).min(self.config.ranges.dt_max);
        }
        self.hold(status)
    }

    /// Integrator clamping: the integral is kept in `[output_min − bias, output_max − bias]`
    /// per channel (beyond it the integral alone would hold the output at a limit, so one
    /// wild sample would wind it up for good); [`set_gains`](Self::set_gains) clamps the
    /// absorbed integral the same way, and any value outside the range is pulled back here.
    /// Under [`AntiWindup::None`] the range is `±T::MAX/512`: no protection, only finite.
    #[inline]
    fn clamp_integral(&self, integral: &SVector<T, N>) -> SVector<T, N> {
        let c = &self.config;
        clamp_each(
            integral,
            &c.integral_min,
            &c.integral_max,
            &self.state.integral,
        )
    }

    /// Reports the output actually applied since the last update (after downstream
    /// clipping); anti-windup uses it at the next update.
    ///
    /// The stated range is [`applied_range`](Self::applied_range), three times the output
    /// range around it: a failed-high actuator may deliver more than the limits, but a report
    /// of `1e300` is garbage (it would pin the back-calculated integral at a limit for as long
    /// as the integral takes to unwind, seconds of full authority on the wrong side).
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`], or [`Error::InputOutOfRange`]`("applied")` outside
    /// [`applied_range`](Self::applied_range); the controller's own output stays the applied
    /// one.
    pub fn report_applied(&mut self, applied: &SVector<T, N>) -> Result<(), Error> {
        let inside = (0..N).all(|i| {
            applied[i] >= self.config.applied_min[i] && applied[i] <= self.config.applied_max[i]
        });
        if inside {
            self.state.applied = *applied;
            Ok(())
        } else {
            Err(refusal(applied, "applied"))
        }
    }

    /// Restarts at rest on `measurement`: zero integral, zero derivative, output at the
    /// clamped bias; the next update has no kick.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`], or [`Error::InputOutOfRange`]`("measurement")` beyond
    /// [`input_limit`](Self::input_limit); nothing changes.
    pub fn reset(&mut self, measurement: &SVector<T, N>) -> Result<(), Error> {
        if !within(measurement, self.config.ranges.input_limit) {
            return Err(refusal(measurement, "measurement"));
        }
        let output = self.clamp(&self.config.bias, &SVector::zeros());
        self.state = PidState::at_rest(measurement, output, true);
        Ok(())
    }

    /// Changes the gains without bumping the output: the integral absorbs
    /// `(kp_old − kp_new)·e + (kd_old − kd_new)·(ṙ − ẏ_f)` at the last update, so the next
    /// update with the same inputs requests the same output.
    ///
    /// The absorbed integral is clamped to its range (`[output_min − bias, output_max −
    /// bias]`, see [`AntiWindup`]): the transfer is bumpless as long as the output it keeps is
    /// one the limits can deliver, and a detour through absurd gains (1e300 for one update,
    /// then back) leaves the integral at most at a limit, from which it unwinds like after
    /// any saturation, never at `1e299`. The ranges ([`input_limit`](Self::input_limit),
    /// [`time_step_range`](Self::time_step_range)) are derived again from the new gains.
    ///
    /// # Errors
    /// [`Error::Negative`]/[`Error::NonFinite`] naming the gain;
    /// [`Error::OutOfRange`]`("kp")` for a `kp` that turns the rounding of a unit measurement
    /// into the whole output span (`kp·ε_T > output_max − output_min`, as [`new`](Self::new)
    /// refuses: `kp = 1e300` is a relay, and a
    /// bumpless transfer to it would load the integral to its clamp);
    /// [`Error::OutOfRange`]`("input_limit")` for gains so large that not even a unit
    /// measurement could be carried; nothing changes.
    pub fn set_gains(&mut self, kp: [f64; N], ki: [f64; N], kd: [f64; N]) -> Result<(), Error> {
        let new = gains::<T, N>(&kp, &ki, &kd)?;
        let ranges = ranges::<T, N>(
            &kp,
            &ki,
            &kd,
            &self.config.feed_forward64,
            self.config.sample_period64,
        )?;
        config::check_gain_bounds::<T, N>(&kp, &self.config.span64)?;
        let integral = self.state.integral
            + (self.config.gains.kp - new.kp).component_mul(&self.state.last_error)
            + (self.config.gains.kd - new.kd).component_mul(&self.state.last_rate_error);
        // Clamped against the range itself, not the current value (NaN from ∞ − ∞ keeps it).
        self.state.integral = self.clamp_integral(&integral);
        self.config.gains = new;
        self.config.ranges = ranges;
        Ok(())
    }

    /// The stated input range: every component of the measurement and of the reference
    /// (position, velocity, acceleration) must satisfy `|x| ≤ input_limit`; beyond it the
    /// sample is refused like NaN ([`Status::HeldMeasurementRejected`],
    /// [`Status::HeldReferenceRejected`]). Derived from the gains so that every term of the
    /// request stays below `T::MAX/512`: `input_limit = T::MAX/1024 / max(1/dt_min, kp,
    /// ki·dt_max, 1.5·kd/dt_min, |ff|/2)`. About `1e286` in `f64` and `1e25` in `f32` for the
    /// mission's gains at `h = 2 ms`.
    #[must_use]
    pub fn input_limit(&self) -> T {
        self.config.ranges.input_limit
    }

    /// The accepted time steps `[dt_min, dt_max] = [h·ε, h/ε]` (`h` the sampling period,
    /// `ε` the machine epsilon of `T`); outside it, [`Status::HeldInvalidTimeStep`].
    #[must_use]
    pub fn time_step_range(&self) -> (T, T) {
        (self.config.ranges.dt_min, self.config.ranges.dt_max)
    }

    /// The accepted range of [`report_applied`](Self::report_applied) per channel:
    /// `[output_min − span, output_max + span]`, `span = output_max − output_min`.
    #[must_use]
    pub fn applied_range(&self) -> (SVector<T, N>, SVector<T, N>) {
        (self.config.applied_min, self.config.applied_max)
    }

    /// The integral term `I` (output units).
    #[must_use]
    pub fn integral(&self) -> SVector<T, N> {
        self.state.integral
    }

    /// The filtered measurement rate `ẏ_f`.
    #[must_use]
    pub fn measurement_rate(&self) -> SVector<T, N> {
        self.state.rate
    }

    /// The last output.
    #[must_use]
    pub fn output(&self) -> SVector<T, N> {
        self.state.output
    }

    /// The nominal sampling period used by [`Controller::tick`].
    #[must_use]
    pub fn sample_period(&self) -> T {
        self.config.sample_period
    }

    /// The gains `(kp, ki, kd)`.
    #[must_use]
    pub fn gains(&self) -> (SVector<T, N>, SVector<T, N>, SVector<T, N>) {
        (
            self.config.gains.kp,
            self.config.gains.ki,
            self.config.gains.kd,
        )
    }
}

impl<T: RealField + Copy, const N: usize> Controller<T, N> for Pid<T, N> {
    /// [`Pid::update`] with the nominal sampling period.
    fn tick(
        &mut self,
        measurement: &SVector<T, N>,
        reference: &Reference<T, N>,
    ) -> ControlOutput<T, N> {
        self.update(measurement, reference, self.config.sample_period)
    }

    fn report_applied(&mut self, applied: &SVector<T, N>) -> Result<(), Error> {
        Pid::report_applied(self, applied)
    }

    fn reset(&mut self, measurement: &SVector<T, N>) -> Result<(), Error> {
        Pid::reset(self, measurement)
    }
}
