//! The classical PID, the paper's baseline and a controller in its own right.

use nalgebra::{RealField, SVector, convert};

use crate::checks::{self, float_limits, non_negative, positive, scalar};
use crate::controller::{ControlOutput, Controller, Reference, Status};
use crate::error::Error;
use crate::saturation::{clamp_finite, refusal, within};

/// Every term of the PID's request (`kp·e`, `I`, `kd·(ṙ − ẏ_f)`, `bias`, `ff·r̈`) is kept below
/// `T::MAX / HEADROOM`, so their sum (and any difference of two requests) stays finite.
const HEADROOM: f64 = 64.0;

/// The stated ranges of a PID, derived from its parameters at construction (and again at
/// [`Pid::set_gains`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ranges<T: RealField + Copy> {
    /// `|y|, |r|, |ṙ|, |r̈| ≤ input_limit` per component.
    input_limit: T,
    /// Accepted time steps `[dt_min, dt_max]`.
    dt_min: T,
    dt_max: T,
}

/// The input limit and the time-step range for these gains (see [`Pid::input_limit`]).
fn ranges<T: RealField + Copy, const N: usize>(
    kp: &[f64; N],
    ki: &[f64; N],
    kd: &[f64; N],
    feed_forward: &[f64; N],
    sample_period: f64,
) -> Result<Ranges<T>, Error> {
    let (t_max, eps) = float_limits::<T>();
    let dt_min = sample_period * eps;
    let dt_max = sample_period / eps;
    // |e| ≤ 2L, |Δy/dt| ≤ 2L/dt_min, |ṙ − ẏ_f| ≤ 3L/dt_min (dt_min ≪ 1): each term of the
    // request at most M/8 with M = T::MAX/HEADROOM, i.e. L·D ≤ M/16 for
    let mut worst = 1.0 / dt_min;
    for i in 0..N {
        let terms = [
            kp.get(i).copied().unwrap_or(0.0),
            ki.get(i).copied().unwrap_or(0.0) * dt_max,
            1.5 * kd.get(i).copied().unwrap_or(0.0) / dt_min,
            0.5 * feed_forward.get(i).copied().unwrap_or(0.0).abs(),
        ];
        for t in terms {
            // NaN (0·∞ cannot occur: the gains are finite) would be skipped by `>`.
            if !(t <= worst) {
                worst = t;
            }
        }
    }
    let limit = t_max / HEADROOM / 16.0 / worst;
    let r = Ranges {
        input_limit: convert::<f64, T>(limit),
        dt_min: convert::<f64, T>(dt_min),
        dt_max: convert::<f64, T>(dt_max),
    };
    // A PID whose arithmetic cannot carry a unit measurement is refused.
    if !(limit.is_finite() && limit >= 1.0 && r.input_limit >= T::one()) {
        return Err(Error::OutOfRange("input_limit"));
    }
    if !(r.dt_min > T::zero() && r.dt_max.is_finite()) {
        return Err(Error::OutOfRange("sample_period"));
    }
    Ok(r)
}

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
        kp: checks::vector(kp, "kp", |v, n| scalar(non_negative(v, n)?, n))?,
        ki: checks::vector(ki, "ki", |v, n| scalar(non_negative(v, n)?, n))?,
        kd: checks::vector(kd, "kd", |v, n| scalar(non_negative(v, n)?, n))?,
    })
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
///   says so in [`ControlOutput::status`]. The `dt` of a rejected measurement or reference still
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
    config: PidConfig<T, N>,
    state: PidState<T, N>,
}

/// What [`Pid::new`] derives from the parameters (and [`Pid::set_gains`] replaces): every
/// coefficient, limit and range, never touched by an update or a reset.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PidConfig<T: RealField + Copy, const N: usize> {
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
    /// `feed_forward` in `f64`, for re-deriving the ranges at `set_gains`.
    feed_forward64: [f64; N],
    sample_period: T,
    sample_period64: f64,
    ranges: Ranges<T>,
    /// The accepted applied outputs: `[output_min − span, output_max + span]`, `span =
    /// output_max − output_min`.
    applied_min: SVector<T, N>,
    applied_max: SVector<T, N>,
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
        let gains = gains(&params.kp, &params.ki, &params.kd)?;
        let filter = scalar(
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
            Some(tt) => Some(scalar::<T>(tt, "tracking_time")?),
            None => None,
        };
        let output_min: SVector<T, N> = checks::vector(&params.output_min, "output_min", scalar)?;
        let output_max: SVector<T, N> = checks::vector(&params.output_max, "output_max", scalar)?;
        // Checked in `T`: limits distinct in `f64` may round to the same `f32`.
        if output_min
            .iter()
            .zip(output_max.iter())
            .any(|(lo, hi)| lo >= hi)
        {
            return Err(Error::EmptyRange("output"));
        }
        let sample_period: T = scalar(
            positive(params.sample_period, "sample_period")?,
            "sample_period",
        )?;
        if sample_period <= T::zero() {
            // Underflowed: every `tick` would be refused as an invalid time step.
            return Err(Error::OutOfRange("sample_period"));
        }
        let bias: SVector<T, N> = checks::vector(&params.bias, "bias", scalar)?;
        let feed_forward: SVector<T, N> =
            checks::vector(&params.feed_forward, "feed_forward", scalar)?;
        let (t_max, _) = float_limits::<T>();
        let largest: T = convert(t_max / HEADROOM / 8.0);
        for i in 0..N {
            if !(output_min[i].abs() <= largest) {
                return Err(Error::OutOfRange("output_min"));
            }
            if !(output_max[i].abs() <= largest) {
                return Err(Error::OutOfRange("output_max"));
            }
            // A bias outside the limits would start the integral clamp empty-sided.
            if !(bias[i] >= output_min[i] && bias[i] <= output_max[i]) {
                return Err(Error::OutOfRange("bias"));
            }
        }
        let ranges = ranges::<T, N>(
            &params.kp,
            &params.ki,
            &params.kd,
            &params.feed_forward,
            params.sample_period,
        )?;
        let span = output_max - output_min;
        let (integral_min, integral_max) = if conditional || tracking_time.is_some() {
            (output_min - bias, output_max - bias)
        } else {
            // `AntiWindup::None`: unprotected, but kept finite (a term of the request).
            (SVector::repeat(-largest), SVector::repeat(largest))
        };
        let config = PidConfig {
            gains,
            filter,
            conditional,
            tracking_time,
            output_min,
            output_max,
            bias,
            integral_min,
            integral_max,
            feed_forward,
            feed_forward64: params.feed_forward,
            sample_period,
            sample_period64: params.sample_period,
            ranges,
            applied_min: output_min - span,
            applied_max: output_max + span,
        };
        // Zero clamped into the limits: the output a PID that has never run holds.
        let resting = SVector::from_fn(|i, _| {
            clamp_finite(T::zero(), output_min[i], output_max[i], T::zero())
        });
        let pid = Pid {
            config,
            state: PidState::at_rest(&SVector::zeros(), resting, false),
        };
        Ok(pid)
    }

    fn clamp(&self, v: &SVector<T, N>, fallback: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            clamp_finite(
                v[i],
                self.config.output_min[i],
                self.config.output_max[i],
                fallback[i],
            )
        })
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
        if !(within(&reference.position, r.input_limit)
            && within(&reference.velocity, r.input_limit)
            && within(&reference.acceleration, r.input_limit))
        {
            return self.reject(Status::HeldReferenceRejected, dt);
        }
        // The time since the last accepted update, at most `dt_max`.
        let span = (self.state.skipped_time + dt).min(r.dt_max);
        let g = &self.config.gains;
        let error = reference.position - measurement;
        let (rate, integral) = if self.state.started {
            let raw = (measurement - self.state.previous_measurement) / span;
            let a = self.config.filter / (self.config.filter + span);
            let rate = self.state.rate * a + raw * (T::one() - a);
            let mut increment = g.ki.component_mul(&error) * span;
            if self.config.conditional {
                increment = SVector::from_fn(|i, _| {
                    let pushes_up = increment[i] > T::zero();
                    let pushes_down = increment[i] < T::zero();
                    let limited_high = self.state.requested[i] > self.state.applied[i];
                    let limited_low = self.state.requested[i] < self.state.applied[i];
                    if (pushes_up && limited_high) || (pushes_down && limited_low) {
                        T::zero()
                    } else {
                        increment[i]
                    }
                });
            }
            if let Some(tt) = self.config.tracking_time {
                increment += (self.state.applied - self.state.requested) * (span / (tt + span));
            }
            (
                rate,
                self.clamp_integral(&(self.state.integral + increment)),
            )
        } else {
            (SVector::zeros(), self.state.integral)
        };
        // No finiteness check here: the ranges above keep every term below T::MAX/64
        // (`ranges`), and the garbage campaign (tests/garbage.rs) checks it.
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
    /// wild sample would wind it up for good), and a value outside that range (left by a
    /// [`set_gains`](Self::set_gains) before issue 16) is pulled back at the next update.
    /// Under [`AntiWindup::None`] the range is `±T::MAX/512`: no protection, only finite.
    fn clamp_integral(&self, integral: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            clamp_finite(
                integral[i],
                self.config.integral_min[i],
                self.config.integral_max[i],
                self.state.integral[i],
            )
        })
    }

    /// Reports the output actually applied since the last update (after downstream
    /// clipping); anti-windup uses it at the next update.
    ///
    /// The stated range is [`applied_range`](Self::applied_range), three times the output
    /// range around it: a failed-high actuator may deliver more than the limits, but a report
    /// of `1e300` is garbage (it would pin the back-calculated integral at a limit for as long
    /// as the integral takes to unwind, ≈ 23 s in the reproducer).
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
    /// [`Error::Negative`]/[`Error::NonFinite`] naming the gain,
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
        let integral = self.state.integral
            + (self.config.gains.kp - new.kp).component_mul(&self.state.last_error)
            + (self.config.gains.kd - new.kd).component_mul(&self.state.last_rate_error);
        // Clamped against the range itself, not the current value (NaN from ∞ − ∞ keeps it).
        self.state.integral = SVector::from_fn(|i, _| {
            clamp_finite(
                integral[i],
                self.config.integral_min[i],
                self.config.integral_max[i],
                self.state.integral[i],
            )
        });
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
