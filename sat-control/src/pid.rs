//! The classical PID, the paper's baseline and a controller in its own right.

use nalgebra::{RealField, SVector, convert};

use crate::controller::{Command, Controller, Reference, Status};
use crate::error::{Error, finite, non_negative, positive};
use crate::saturation::clamp_finite;

/// How the integral is kept from winding up while the output is limited. Both schemes are
/// driven by the **applied** output (the controller's own limit, or what
/// [`Pid::report_applied`] says after downstream clipping), not by the requested one.
///
/// Every scheme but [`None`](Self::None) also clamps the integral after each update to
/// `[output_min − bias, output_max − bias]` per channel (integrator clamping): conditional
/// integration only blocks an increment once the output is already limited, so without the
/// clamp one finite outlier (a measurement of `1e30`) would push the integral far beyond
/// anything the limits can use, and the output would stay at its limit for good.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AntiWindup {
    /// No protection (to show what windup does): not even the integrator clamping the
    /// other schemes add.
    None,
    /// Back-calculation: `İ = ki·e + (u_applied − u_requested)/T_t`, discretised implicitly
    /// (gain `dt/(T_t + dt)`, stable for every `dt`).
    BackCalculation {
        /// Tracking time constant `T_t` \[s\], `> 0`. A common choice is `√(T_i·T_d)`
        /// (`T_i = kp/ki`, `T_d = kd/kp`), or `T_i/2` for a PI.
        tracking_time: f64,
    },
    /// Conditional integration: the integral does not move in a direction that would push a
    /// limited output further into its limit.
    ConditionalIntegration,
    /// Both: conditional integration and back-calculation.
    Both {
        /// Tracking time constant `T_t` \[s\], `> 0`.
        tracking_time: f64,
    },
}

/// Parameters of a [`Pid`] over `N` independent channels, in `f64`.
///
/// Convention (the usual PID one): the error is `e = r − y` (**reference − measured**),
/// gains are non-negative, and
/// `u = clamp( kp·e + I + kd·(ṙ − ẏ_f) + bias + ff·r̈ )`, `İ = ki·e` (+ anti-windup), where
/// `ẏ_f` is the measurement's derivative through a first-order filter `1/(T_f s + 1)`.
/// On a double integrator `m ÿ = u` this is the same sign as the saturated law's
/// `u = −m0·(kp·(y − r) + …)` with `kp_pid = m0·kp_law`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidParams<const N: usize> {
    /// Proportional gain per channel \[N/m\] (output per unit error), `≥ 0`.
    pub kp: [f64; N],
    /// Integral gain per channel \[N/(m·s)\], `≥ 0`.
    pub ki: [f64; N],
    /// Derivative gain per channel \[N·s/m\], `≥ 0`; acts on the measurement.
    pub kd: [f64; N],
    /// Derivative filter time constant `T_f` \[s\], `≥ 0` (0: a plain backward difference).
    /// A common choice is `T_d/N_f` with `N_f` in 5–20.
    pub derivative_filter: f64,
    /// Anti-windup scheme.
    pub anti_windup: AntiWindup,
    /// Lower output limit per channel \[N\].
    pub output_min: [f64; N],
    /// Upper output limit per channel \[N\], `> output_min`.
    pub output_max: [f64; N],
    /// Constant output offset per channel \[N\] (for example hover thrust `m0·g` on `z`).
    pub bias: [f64; N],
    /// Reference-acceleration feed-forward gain per channel \[kg\] (`m0`, or 0 for none).
    pub feed_forward: [f64; N],
    /// Nominal sampling period \[s\], used by [`Controller::tick`].
    pub sample_period: f64,
}

impl<const N: usize> PidParams<N> {
    /// The same gains on every channel, symmetric limits `±limit`, no derivative filter,
    /// conditional integration, no bias, no feed-forward.
    #[must_use]
    pub fn uniform(kp: f64, ki: f64, kd: f64, limit: f64, sample_period: f64) -> Self {
        PidParams {
            kp: [kp; N],
            ki: [ki; N],
            kd: [kd; N],
            derivative_filter: 0.0,
            anti_windup: AntiWindup::ConditionalIntegration,
            output_min: [-limit; N],
            output_max: [limit; N],
            bias: [0.0; N],
            feed_forward: [0.0; N],
            sample_period,
        }
    }

    /// The same parameters with a derivative filter time constant \[s\].
    #[must_use]
    pub fn with_derivative_filter(mut self, time_constant: f64) -> Self {
        self.derivative_filter = time_constant;
        self
    }

    /// The same parameters with another anti-windup scheme.
    #[must_use]
    pub fn with_anti_windup(mut self, anti_windup: AntiWindup) -> Self {
        self.anti_windup = anti_windup;
        self
    }

    /// The same parameters with other output limits.
    #[must_use]
    pub fn with_limits(mut self, output_min: [f64; N], output_max: [f64; N]) -> Self {
        self.output_min = output_min;
        self.output_max = output_max;
        self
    }

    /// The same parameters with a constant output offset.
    #[must_use]
    pub fn with_bias(mut self, bias: [f64; N]) -> Self {
        self.bias = bias;
        self
    }

    /// The same parameters with reference-acceleration feed-forward gains.
    #[must_use]
    pub fn with_feed_forward(mut self, gains: [f64; N]) -> Self {
        self.feed_forward = gains;
        self
    }
}

/// Validated gains.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Gains<T: RealField + Copy, const N: usize> {
    kp: SVector<T, N>,
    ki: SVector<T, N>,
    kd: SVector<T, N>,
}

fn gains<T: RealField + Copy, const N: usize>(
    kp: &[f64; N],
    ki: &[f64; N],
    kd: &[f64; N],
) -> Result<Gains<T, N>, Error> {
    Ok(Gains {
        kp: checked(kp, "kp", non_negative)?,
        ki: checked(ki, "ki", non_negative)?,
        kd: checked(kd, "kd", non_negative)?,
    })
}

fn checked<T: RealField + Copy, const N: usize>(
    values: &[f64; N],
    name: &'static str,
    check: fn(f64, &'static str) -> Result<f64, Error>,
) -> Result<SVector<T, N>, Error> {
    let mut out = SVector::<T, N>::zeros();
    for (o, &v) in out.iter_mut().zip(values.iter()) {
        *o = converted(check(v, name)?, name)?;
    }
    Ok(out)
}

/// `value` converted to `T`, refused when it is finite in `f64` but overflows `T`.
fn converted<T: RealField + Copy>(value: f64, name: &'static str) -> Result<T, Error> {
    let t: T = convert(value);
    if t.is_finite() {
        Ok(t)
    } else {
        Err(Error::NonFinite(name))
    }
}

fn all_finite<T: RealField + Copy, const N: usize>(v: &SVector<T, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// A PID over `N` independent channels with an explicit time step, derivative on the
/// (filtered) measurement, anti-windup driven by the applied output, output limits, reset,
/// and bumpless gain changes. See [`PidParams`] for the law and the sign convention.
///
/// - `dt` is passed to every [`update`](Self::update); a zero, negative or non-finite `dt`
///   (or a NaN/∞ measurement or reference) holds the previous output, changes nothing and
///   says so in [`Command::status`]. The `dt` of a rejected measurement or reference still
///   counts: the next accepted update spans the time since the last accepted one.
/// - The derivative acts on `y`, and the reference rate `ṙ` is taken as given, so a
///   set-point step moves the output only through `kp` (no derivative kick). The filter is
///   `ẏ_f ← a·ẏ_f + (1 − a)·Δy/dt`, `a = T_f/(T_f + dt)` (backward Euler, stable for every
///   `dt`). The first update after construction or reset has no derivative.
/// - The integral is stored in output units (`I = ∫ki·e`), so changing `ki` never bumps the
///   output, and [`set_gains`](Self::set_gains) rescales it so that changing `kp` or `kd`
///   does not either. Under every anti-windup scheme it is clamped to
///   `[output_min − bias, output_max − bias]` (see [`AntiWindup`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid<T: RealField + Copy, const N: usize> {
    gains: Gains<T, N>,
    filter: T,
    conditional: bool,
    tracking_time: Option<T>,
    output_min: SVector<T, N>,
    output_max: SVector<T, N>,
    bias: SVector<T, N>,
    /// `output_min − bias` and `output_max − bias`: the integrator clamp, precomputed.
    integral_min: SVector<T, N>,
    integral_max: SVector<T, N>,
    feed_forward: SVector<T, N>,
    sample_period: T,
    // state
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
    started: bool,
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
    /// for `f32`) is [`Error::NonFinite`] naming it, a `sample_period` that underflows to 0
    /// is [`Error::OutOfRange`]`("sample_period")`.
    pub fn new(params: &PidParams<N>) -> Result<Self, Error> {
        let gains = gains(&params.kp, &params.ki, &params.kd)?;
        let filter = converted(
            non_negative(params.derivative_filter, "derivative_filter")?,
            "derivative_filter",
        )?;
        let (conditional, tracking_time) = match params.anti_windup {
            AntiWindup::None => (false, None),
            AntiWindup::ConditionalIntegration => (true, None),
            AntiWindup::BackCalculation { tracking_time } => {
                (false, Some(positive(tracking_time, "tracking_time")?))
            }
            AntiWindup::Both { tracking_time } => {
                (true, Some(positive(tracking_time, "tracking_time")?))
            }
        };
        let tracking_time = match tracking_time {
            Some(tt) => Some(converted::<T>(tt, "tracking_time")?),
            None => None,
        };
        let output_min: SVector<T, N> = checked(&params.output_min, "output_min", finite)?;
        let output_max: SVector<T, N> = checked(&params.output_max, "output_max", finite)?;
        // Checked in `T`: limits distinct in `f64` may round to the same `f32`.
        if output_min
            .iter()
            .zip(output_max.iter())
            .any(|(lo, hi)| lo >= hi)
        {
            return Err(Error::EmptyRange("output"));
        }
        let sample_period: T = converted(
            positive(params.sample_period, "sample_period")?,
            "sample_period",
        )?;
        if sample_period <= T::zero() {
            // Underflowed: every `tick` would be refused as an invalid time step.
            return Err(Error::OutOfRange("sample_period"));
        }
        let bias: SVector<T, N> = checked(&params.bias, "bias", finite)?;
        let mut pid = Pid {
            gains,
            filter,
            conditional,
            tracking_time,
            output_min,
            output_max,
            bias,
            integral_min: output_min - bias,
            integral_max: output_max - bias,
            feed_forward: checked(&params.feed_forward, "feed_forward", finite)?,
            sample_period,
            integral: SVector::zeros(),
            previous_measurement: SVector::zeros(),
            rate: SVector::zeros(),
            requested: SVector::zeros(),
            applied: SVector::zeros(),
            output: SVector::zeros(),
            last_error: SVector::zeros(),
            last_rate_error: SVector::zeros(),
            skipped_time: T::zero(),
            started: false,
        };
        pid.output = pid.clamp(&SVector::zeros(), &SVector::zeros());
        pid.applied = pid.output;
        pid.requested = pid.output;
        Ok(pid)
    }

    fn clamp(&self, v: &SVector<T, N>, fallback: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            clamp_finite(v[i], self.output_min[i], self.output_max[i], fallback[i])
        })
    }

    fn hold(&self, status: Status) -> Command<T, N> {
        Command {
            u: self.output,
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
    ) -> Command<T, N> {
        if !(dt.is_finite() && dt > T::zero()) {
            return self.hold(Status::HeldInvalidTimeStep);
        }
        if !all_finite(measurement) {
            return self.reject(Status::HeldMeasurementRejected, dt);
        }
        if !reference.is_finite() {
            return self.reject(Status::HeldReferenceRejected, dt);
        }
        // The time since the last accepted update (an overflowing sum keeps `dt` alone).
        let span = {
            let total = self.skipped_time + dt;
            if total.is_finite() { total } else { dt }
        };
        let g = &self.gains;
        let error = reference.position - measurement;
        let (rate, integral) = if self.started {
            let raw = (measurement - self.previous_measurement) / span;
            let a = self.filter / (self.filter + span);
            let rate = self.rate * a + raw * (T::one() - a);
            let mut increment = g.ki.component_mul(&error) * span;
            if self.conditional {
                increment = SVector::from_fn(|i, _| {
                    let pushes_up = increment[i] > T::zero();
                    let pushes_down = increment[i] < T::zero();
                    let limited_high = self.requested[i] > self.applied[i];
                    let limited_low = self.requested[i] < self.applied[i];
                    if (pushes_up && limited_high) || (pushes_down && limited_low) {
                        T::zero()
                    } else {
                        increment[i]
                    }
                });
            }
            if let Some(tt) = self.tracking_time {
                increment += (self.applied - self.requested) * (span / (tt + span));
            }
            (rate, self.clamp_integral(&(self.integral + increment)))
        } else {
            (SVector::zeros(), self.integral)
        };
        if !(all_finite(&rate) && all_finite(&integral)) {
            // An absurd but finite sample would overflow the state: refuse it.
            return self.reject(Status::HeldMeasurementRejected, dt);
        }
        let rate_error = reference.velocity - rate;
        let requested = g.kp.component_mul(&error)
            + integral
            + g.kd.component_mul(&rate_error)
            + self.bias
            + self.feed_forward.component_mul(&reference.acceleration);
        let output = self.clamp(&requested, &self.output);
        let status = if output == requested {
            Status::Ok
        } else {
            Status::Saturated
        };
        self.integral = integral;
        self.rate = rate;
        self.previous_measurement = *measurement;
        // A non-finite request (overflow) must not enter the back-calculation.
        self.requested = if all_finite(&requested) {
            requested
        } else {
            output
        };
        self.applied = output;
        self.output = output;
        self.last_error = error;
        self.last_rate_error = rate_error;
        self.skipped_time = T::zero();
        self.started = true;
        Command { u: output, status }
    }

    /// Holds the output for a rejected sample whose time step `dt` (valid) still passes.
    fn reject(&mut self, status: Status, dt: T) -> Command<T, N> {
        if self.started {
            let total = self.skipped_time + dt;
            if total.is_finite() {
                self.skipped_time = total;
            }
        }
        self.hold(status)
    }

    /// Integrator clamping: the integral may not leave `[output_min − bias, output_max −
    /// bias]` per channel (beyond it the integral alone would hold the output at a limit, so
    /// one wild sample would wind it up for good). A value already outside that range (a
    /// bumpless [`set_gains`](Self::set_gains) may put it there) is not pulled back, only
    /// kept from moving further out.
    fn clamp_integral(&self, integral: &SVector<T, N>) -> SVector<T, N> {
        if !self.conditional && self.tracking_time.is_none() {
            // `AntiWindup::None`: no protection at all, by request.
            return *integral;
        }
        let mut clamped = *integral;
        for (((v, &old), &lo), &hi) in clamped
            .iter_mut()
            .zip(self.integral.iter())
            .zip(self.integral_min.iter())
            .zip(self.integral_max.iter())
        {
            let lo = if old < lo { old } else { lo };
            let hi = if old > hi { old } else { hi };
            *v = clamp_finite(*v, lo, hi, old);
        }
        clamped
    }

    /// Reports the output actually applied since the last update (after downstream
    /// clipping); anti-windup uses it at the next update.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`]; the controller's own output stays the applied one.
    pub fn report_applied(&mut self, applied: &SVector<T, N>) -> Result<(), Error> {
        if all_finite(applied) {
            self.applied = *applied;
            Ok(())
        } else {
            Err(Error::NonFiniteInput)
        }
    }

    /// Restarts at rest on `measurement`: zero integral, zero derivative, output at the
    /// clamped bias; the next update has no kick.
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`]; nothing changes.
    pub fn reset(&mut self, measurement: &SVector<T, N>) -> Result<(), Error> {
        if !all_finite(measurement) {
            return Err(Error::NonFiniteInput);
        }
        self.integral = SVector::zeros();
        self.rate = SVector::zeros();
        self.previous_measurement = *measurement;
        self.output = self.clamp(&self.bias, &SVector::zeros());
        self.requested = self.output;
        self.applied = self.output;
        self.last_error = SVector::zeros();
        self.last_rate_error = SVector::zeros();
        self.skipped_time = T::zero();
        self.started = true;
        Ok(())
    }

    /// Changes the gains without bumping the output: the integral absorbs
    /// `(kp_old − kp_new)·e + (kd_old − kd_new)·(ṙ − ẏ_f)` at the last update, so the next
    /// update with the same inputs requests the same output.
    ///
    /// # Errors
    /// [`Error::Negative`]/[`Error::NonFinite`] naming the gain; nothing changes.
    pub fn set_gains(&mut self, kp: [f64; N], ki: [f64; N], kd: [f64; N]) -> Result<(), Error> {
        let new = gains::<T, N>(&kp, &ki, &kd)?;
        let integral = self.integral
            + (self.gains.kp - new.kp).component_mul(&self.last_error)
            + (self.gains.kd - new.kd).component_mul(&self.last_rate_error);
        if !all_finite(&integral) {
            return Err(Error::NonFinite("integral"));
        }
        self.integral = integral;
        self.gains = new;
        Ok(())
    }

    /// The integral term `I` (output units).
    #[must_use]
    pub fn integral(&self) -> SVector<T, N> {
        self.integral
    }

    /// The filtered measurement rate `ẏ_f`.
    #[must_use]
    pub fn measurement_rate(&self) -> SVector<T, N> {
        self.rate
    }

    /// The last output.
    #[must_use]
    pub fn output(&self) -> SVector<T, N> {
        self.output
    }

    /// The nominal sampling period used by [`Controller::tick`].
    #[must_use]
    pub fn sample_period(&self) -> T {
        self.sample_period
    }

    /// The gains `(kp, ki, kd)`.
    #[must_use]
    pub fn gains(&self) -> (SVector<T, N>, SVector<T, N>, SVector<T, N>) {
        (self.gains.kp, self.gains.ki, self.gains.kd)
    }
}

impl<T: RealField + Copy, const N: usize> Controller<T, N> for Pid<T, N> {
    /// [`Pid::update`] with the nominal sampling period.
    fn tick(&mut self, measurement: &SVector<T, N>, reference: &Reference<T, N>) -> Command<T, N> {
        self.update(measurement, reference, self.sample_period)
    }

    fn report_applied(&mut self, applied: &SVector<T, N>) -> Result<(), Error> {
        Pid::report_applied(self, applied)
    }

    fn reset(&mut self, measurement: &SVector<T, N>) -> Result<(), Error> {
        Pid::reset(self, measurement)
    }
}
