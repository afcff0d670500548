//! The quaternion truth model: construction from the parameters, the stated ranges and the
//! RK4 step of the rigid body with its rotors.

use nalgebra::{Quaternion, RealField, SVector, UnitQuaternion, Vector3, convert};

use crate::Error;
use crate::checks::{clamp, finite3};
use crate::integrator::rk4_step;
use crate::mixer::Mixer;
use crate::params::{ParasiticDragLaw, QuadParams};
use crate::state::{Inputs, RigidBodyState, StepReport, Wrench};
use crate::wind::WindField;

mod dynamics;

use dynamics::{X, to_x};

/// Upper bound on the sub-steps of one [`Quadrotor::step`]; a longer `dt` is rejected.
pub const MAX_SUBSTEPS: u32 = 100_000;

/// The quaternion truth model of an X-layout quadrotor (see the crate docs for the equations).
///
/// Built once from validated [`QuadParams`]; every coefficient is converted to `T` at
/// construction, so [`step`](Self::step) is allocation-free, infallible and panic-free.
#[derive(Debug, Clone, Copy)]
pub struct Quadrotor<T: RealField + Copy> {
    params: QuadParams,
    mixer: Mixer<T>,
    mass: T,
    inv_mass: T,
    gravity: T,
    inertia: Vector3<T>,
    inv_inertia: Vector3<T>,
    k_t: T,
    k_q: T,
    speed_min: T,
    speed_max: T,
    inv_tau_up: T,
    inv_tau_down: T,
    parasitic: Vector3<T>,
    parasitic_law: ParasiticDragLaw,
    rotor_drag: T,
    rotor_inflow_drag: T,
    /// Rotor hub positions, body axes, from the centre of mass \[m\].
    hubs: [Vector3<T>; 4],
    inv_efficiency: T,
    idle_power: T,
    max_step: T,
    max_force: T,
    max_torque: T,
    hover: T,
    /// The stated state and wind ranges (see [`Quadrotor::velocity_limit`]).
    position_limit: T,
    velocity_limit: T,
    rate_limit: T,
}

/// Largest accepted position component \[m\] of a state given to [`Quadrotor::step`].
pub const POSITION_LIMIT: f64 = 1e6;
/// Absolute cap on the velocity and wind limits \[m/s\] (six times the speed of sound).
pub const SPEED_CAP: f64 = 2e3;
/// Absolute cap on the body-rate limit \[rad/s\].
pub const RATE_CAP: f64 = 1e4;

impl<T: RealField + Copy> Quadrotor<T> {
    /// Builds the model.
    ///
    /// # Errors
    /// Whatever [`QuadParams::validate`] reports, and [`Error::OutOfRange`] naming the field at
    /// fault when a coefficient, a stated range or the largest force, torque or power of the
    /// ranges is not representable in `T` with margin: the field which, alone restored to the
    /// paper drone's value, makes the model buildable (the check's own field when no single
    /// field does).
    pub fn new(params: QuadParams) -> Result<Self, Error> {
        params.validate()?;
        match Self::build(params) {
            Err(Error::OutOfRange(name)) => {
                Err(Error::OutOfRange(params.blame(name, |p| {
                    p.validate().is_ok() && Self::build(*p).is_ok()
                })))
            }
            other => other,
        }
    }

    /// The model of validated parameters; a refusal names the check that failed (see
    /// [`new`](Self::new)).
    fn build(params: QuadParams) -> Result<Self, Error> {
        let mixer = Mixer::build(&params)?;
        let c = |x: f64, name: &'static str| crate::checks::in_type::<T>(x, name);
        let [ix, iy, iz] = params.inertia;
        let [dx, dy, dz] = params.parasitic_drag;
        // The stated ranges: the RK4 sub-step stays well inside its stability region for the
        // stiffest term. Drag relaxes the airspeed at rate 2·c_max·|v_a|/m
        // (+ 4·max(k_d, k_z)·ω_max/m from the rotors): |v_a| ≤ 2·velocity_limit keeps
        // h·rate ≤ 1/4; rotation needs h·|ω| ≤ 1/2 for the quaternion.
        let h = params.max_step;
        let c_max = dx.max(dy).max(dz);
        let rotor_rate =
            4.0 * params.rotor_drag.max(params.rotor_inflow_drag) * params.rotor_speed_max
                / params.mass;
        let speed_from_drag = if c_max > 0.0 {
            (0.25 / h - rotor_rate).max(0.0) * params.mass / (2.0 * c_max) / 2.0
        } else {
            SPEED_CAP
        };
        let velocity_limit = speed_from_drag.min(SPEED_CAP);
        if !(velocity_limit >= 1.0) || h * rotor_rate > 0.25 {
            // An airframe whose drag is so stiff that 1 m/s of airspeed destabilises RK4.
            return Err(Error::OutOfRange("max_step"));
        }
        let rate_limit = (0.5 / h).min(RATE_CAP);
        let model = Self {
            params,
            mixer,
            mass: c(params.mass, "mass")?,
            inv_mass: c(1.0 / params.mass, "mass")?,
            gravity: c(params.gravity, "gravity")?,
            inertia: Vector3::new(c(ix, "inertia")?, c(iy, "inertia")?, c(iz, "inertia")?),
            inv_inertia: Vector3::new(
                c(1.0 / ix, "inertia")?,
                c(1.0 / iy, "inertia")?,
                c(1.0 / iz, "inertia")?,
            ),
            k_t: c(params.thrust_coefficient, "thrust_coefficient")?,
            k_q: c(params.torque_coefficient, "torque_coefficient")?,
            speed_min: c(params.rotor_speed_min, "rotor_speed_min")?,
            speed_max: c(params.rotor_speed_max, "rotor_speed_max")?,
            inv_tau_up: c(
                1.0 / params.motor_time_constant_up,
                "motor_time_constant_up",
            )?,
            inv_tau_down: c(
                1.0 / params.motor_time_constant_down,
                "motor_time_constant_down",
            )?,
            parasitic: Vector3::new(
                c(dx, "parasitic_drag")?,
                c(dy, "parasitic_drag")?,
                c(dz, "parasitic_drag")?,
            ),
            parasitic_law: params.parasitic_drag_law,
            rotor_drag: c(params.rotor_drag, "rotor_drag")?,
            rotor_inflow_drag: c(params.rotor_inflow_drag, "rotor_inflow_drag")?,
            hubs: mixer.rotor_positions(),
            inv_efficiency: c(1.0 / params.motor_efficiency, "motor_efficiency")?,
            idle_power: c(params.idle_power, "idle_power")?,
            max_step: c(params.max_step, "max_step")?,
            max_force: c(params.max_external_force, "max_external_force")?,
            max_torque: c(params.max_external_torque, "max_external_torque")?,
            hover: c(params.hover_rotor_speed(), "mass")?,
            position_limit: c(POSITION_LIMIT, "position_limit")?,
            velocity_limit: c(velocity_limit, "max_step")?,
            rate_limit: c(rate_limit, "max_step")?,
        };
        // The largest forces and powers of the stated ranges must be finite in T with
        // margin (this refuses mass f64::MAX, or inertia 1e-46 in f32).
        let (t_max, _) = crate::checks::float_limits::<T>();
        let speed2 = params.rotor_speed_max * params.rotor_speed_max;
        let airspeed = 2.0 * velocity_limit;
        let worst_force = 4.0 * params.thrust_coefficient * speed2
            + c_max * airspeed * airspeed
            + 4.0
                * params.rotor_drag.max(params.rotor_inflow_drag)
                * params.rotor_speed_max
                * (airspeed + rate_limit * params.arm_length)
            + params.max_external_force;
        let worst_torque = worst_force * params.arm_length.max(1.0)
            + params.max_external_torque
            + ix.max(iy).max(iz) * rate_limit * rate_limit;
        let worst_power = 4.0 * params.torque_coefficient * speed2 * params.rotor_speed_max
            / params.motor_efficiency
            + 4.0 * params.idle_power;
        let fits = |x: f64| x.is_finite() && x <= t_max / 1e6;
        if !fits(worst_force / params.mass) || !fits(worst_force) {
            return Err(Error::OutOfRange("mass"));
        }
        if !fits(worst_torque / ix.min(iy).min(iz)) {
            return Err(Error::OutOfRange("inertia"));
        }
        if !fits(worst_power * h * 1e5) {
            return Err(Error::OutOfRange("torque_coefficient"));
        }
        Ok(model)
    }

    /// The stated velocity range: a state given to [`step`](Self::step) must have every
    /// velocity component within `±velocity_limit` \[m/s\], and every wind component is
    /// accepted within the same bound (beyond it the wind is refused like NaN: zero wind,
    /// [`StepReport::wind_rejected`]).
    /// `velocity_limit = min(2000, m·(1/(4h) − 4·max(k_d, k_z)·ω_max/m)/(4 c_max))` keeps the
    /// drag term inside the RK4 stability region (`h = max_step`); 2000 m/s for the
    /// paper drone. Positions are accepted within `±1e6` m, body rates within
    /// [`rate_limit`](Self::rate_limit), rotor speeds within the speed limits, attitudes with a
    /// quaternion norm in `[0.5, 2]`; any other state is refused
    /// ([`StepReport::state_rejected`], returned unchanged).
    #[must_use]
    pub fn velocity_limit(&self) -> T {
        self.velocity_limit
    }

    /// The stated body-rate range: `|ω_i| ≤ min(1e4, 1/(2h))` \[rad/s\] (500 rad/s for the paper
    /// drone's 1 ms sub-step), beyond which the quaternion integration is not accurate.
    #[must_use]
    pub fn rate_limit(&self) -> T {
        self.rate_limit
    }

    /// `true` when `state` lies in the stated ranges (see
    /// [`velocity_limit`](Self::velocity_limit)).
    #[must_use]
    pub fn accepts(&self, state: &RigidBodyState<T>) -> bool {
        let q2 = state.attitude.coords.norm_squared();
        let quarter: T = convert(0.25);
        let four: T = convert(4.0);
        // Folded with `&`, not `&&`: one branch for the seventeen numbers on the normal path
        // (NaN fails every comparison, so it is refused too).
        let within =
            |v: &Vector3<T>, limit: T| v.iter().fold(true, |ok, x| ok & (x.abs() <= limit));
        within(&state.position, self.position_limit)
            & within(&state.velocity, self.velocity_limit)
            & within(&state.body_rate, self.rate_limit)
            & state.rotor_speed.iter().fold(true, |ok, w| {
                ok & (*w >= self.speed_min) & (*w <= self.speed_max)
            })
            & (q2 >= quarter)
            & (q2 <= four)
    }

    /// The parameters the model was built from.
    #[must_use]
    pub fn params(&self) -> &QuadParams {
        &self.params
    }

    /// The mixer with this airframe's geometry, coefficients and speed limits.
    #[must_use]
    pub fn mixer(&self) -> &Mixer<T> {
        &self.mixer
    }

    /// Mass \[kg\].
    #[must_use]
    pub fn mass(&self) -> T {
        self.mass
    }

    /// Gravitational acceleration \[m/s²\].
    #[must_use]
    pub fn gravity(&self) -> T {
        self.gravity
    }

    /// Principal inertia diagonal \[kg·m²\].
    #[must_use]
    pub fn inertia(&self) -> Vector3<T> {
        self.inertia
    }

    /// Rotor speed at which 4 k_T ω² = m g \[rad/s\]: with all four rotors at this speed, level, at
    /// zero airspeed and rest, the state is an equilibrium.
    #[must_use]
    pub fn hover_rotor_speed(&self) -> T {
        self.hover
    }

    /// Hovering at `position` with heading `yaw` \[rad\] (about world z), rotors at hover speed.
    #[must_use]
    pub fn hover_state(&self, position: Vector3<T>, yaw: T) -> RigidBodyState<T> {
        RigidBodyState {
            position,
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            body_rate: Vector3::zeros(),
            rotor_speed: SVector::repeat(self.hover),
        }
    }

    /// The inputs that keep [`hover_state`](Self::hover_state) in equilibrium.
    #[must_use]
    pub fn hover_inputs(&self) -> Inputs<T> {
        Inputs::rotors(SVector::repeat(self.hover))
    }

    /// Electrical power drawn by each motor at the given rotor speeds \[W\]:
    /// P_i = k_Q |ω_i|³ / η + P_idle (shaft power of the rotor's drag torque over the motor + ESC
    /// efficiency, plus the idle draw). Paper drone at hover: ≈ 93 W shaft, ≈ 125 W electrical per
    /// motor, ≈ 500 W in all (≈ 34 A from 14.8 V, ≈ 14 min from 8 Ah).
    #[must_use]
    pub fn electrical_power(&self, rotor_speed: &SVector<T, 4>) -> SVector<T, 4> {
        rotor_speed.map(|w| {
            let a = w.abs();
            self.k_q * a * a * a * self.inv_efficiency + self.idle_power
        })
    }

    /// Total electrical power at the given rotor speeds \[W\] (sum of
    /// [`electrical_power`](Self::electrical_power)).
    #[must_use]
    pub fn total_power(&self, rotor_speed: &SVector<T, 4>) -> T {
        self.electrical_power(rotor_speed).sum()
    }

    /// Instantaneous accelerations for `state` with the given external wrench and a uniform wind
    /// velocity (world) \[m/s\]: (linear acceleration of the centre of mass, world \[m/s²\]; angular
    /// acceleration, body \[rad/s²\]). The external wrench is used as given (not validated). An
    /// accelerometer reads `attitude⁻¹ · (a + g e₃)`.
    #[must_use]
    pub fn accelerations(
        &self,
        state: &RigidBodyState<T>,
        external: &Wrench<T>,
        wind_velocity: &Vector3<T>,
    ) -> (Vector3<T>, Vector3<T>) {
        let x = to_x(state);
        let d = self.derivative(&x, &state.rotor_speed, external, wind_velocity);
        (d.v, d.w)
    }

    /// Advances `state` by `dt` \[s\] from time `t` \[s\] with the inputs held constant.
    ///
    /// The interval is split into the fewest equal sub-steps no longer than `max_step`, each a
    /// classic RK4 step of the full state (rigid body, rotor lag, energy); the wind field is
    /// evaluated at every RK4 stage's position and time; the quaternion is renormalised after each
    /// sub-step and rotor speeds are kept within their limits. Bad inputs are clamped or dropped as
    /// documented on [`Inputs`] and [`StepReport`]; the returned state is always finite when the
    /// input state is.
    pub fn step<W: WindField<T> + ?Sized>(
        &self,
        state: &RigidBodyState<T>,
        inputs: &Inputs<T>,
        wind: &W,
        t: T,
        dt: T,
    ) -> (RigidBodyState<T>, StepReport<T>) {
        let mut report = StepReport::default();
        let cmd = self.sanitize_command(&inputs.rotor_command, &mut report);
        let load = if self.accepts_wrench(&inputs.external) {
            inputs.external
        } else {
            report.wrench_rejected = true;
            Wrench::zero()
        };
        if !(dt.is_finite() && t.is_finite()) || dt <= T::zero() {
            report.dt_rejected = true;
            return (*state, report);
        }
        if !self.accepts(state) {
            report.state_rejected = true;
            return (*state, report);
        }
        let Some(n) = self.substeps(dt) else {
            report.dt_rejected = true;
            return (*state, report);
        };
        let h = dt / convert::<f64, T>(f64::from(n));
        let mut x = to_x(state);
        let mut time = t;
        for _ in 0..n {
            let mut wind_ok = true;
            let Ok(next) = rk4_step(&x, time, h, |stage_x, stage_t| {
                let (k, ok) = self.stage(stage_x, &cmd, &load, wind, stage_t);
                wind_ok &= ok;
                Ok::<_, core::convert::Infallible>(k)
            });
            if !wind_ok {
                report.wind_rejected = true;
            }
            x = next;
            // Renormalise (a unit quaternion cannot come back zero from a finite step of size
            // h·|ω| ≪ 1; the finiteness check below catches the rest).
            let norm = x.q.norm();
            if norm > T::zero() {
                x.q /= norm;
            }
            x.r = x.r.map(|w| clamp(w, self.speed_min, self.speed_max));
            time += h;
        }
        let next = RigidBodyState {
            position: x.p,
            velocity: x.v,
            attitude: UnitQuaternion::new_unchecked(Quaternion::from(x.q)),
            body_rate: x.w,
            rotor_speed: x.r,
        };
        report.substeps = n;
        if next.is_finite() && x.e.is_finite() {
            report.energy = x.e;
            (next, report)
        } else {
            report.state_rejected = true;
            (*state, report)
        }
    }

    fn substeps(&self, dt: T) -> Option<u32> {
        // Fewest n with dt / n ≤ max_step (with a relative slack of 1e-9 so that dt = k·max_step
        // does not take an extra sub-step through rounding).
        let limit = self.max_step * convert::<f64, T>(1.0 + 1e-9);
        let mut n: u32 = 1;
        let mut lo: u32 = 0;
        // Exponential search, then bisection: O(log n) comparisons.
        while dt > limit * convert::<f64, T>(f64::from(n)) {
            if n >= MAX_SUBSTEPS {
                return None;
            }
            lo = n;
            n = n.saturating_mul(2).min(MAX_SUBSTEPS);
        }
        let mut hi = n;
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if dt > limit * convert::<f64, T>(f64::from(mid)) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(hi)
    }

    fn sanitize_command(
        &self,
        command: &SVector<T, 4>,
        report: &mut StepReport<T>,
    ) -> SVector<T, 4> {
        // Every rotor's flags are written, not branched on (the report arrives with every
        // flag down); a non-finite command holds the minimum speed.
        let mut out = SVector::<T, 4>::repeat(self.speed_min);
        let flags = report
            .command_nonfinite
            .iter_mut()
            .zip(report.command_clamped.iter_mut());
        for ((o, &c), (nonfinite, clamped)) in out.iter_mut().zip(command.iter()).zip(flags) {
            let finite = c.is_finite();
            let cl = clamp(c, self.speed_min, self.speed_max);
            *nonfinite = !finite;
            *clamped = finite & (cl != c);
            if finite {
                *o = cl;
            }
        }
        out
    }

    fn accepts_wrench(&self, w: &Wrench<T>) -> bool {
        // Norms scaled by the largest component, so that no square overflows: a force, couple
        // or lever whose squares exceed `T::MAX` (a 1e30 m lever in f32) is judged by its
        // magnitude, as the limits state. Each test is `≤`, which NaN fails, and the nine
        // numbers must be finite (an infinite lever with no force has no moment to judge).
        let f = scaled_norm(&w.force);
        let lever = w.point.iter().fold(T::zero(), |m, x| m.max(x.abs()));
        // |r|·|F| = m·(|r/m|·|F|) with |r/m| in [1, √3]: finite unless the moment itself
        // exceeds `T::MAX`, and zero for a zero force whatever the lever.
        let moment = if lever > T::zero() {
            lever * ((w.point / lever).norm() * f)
        } else {
            T::zero()
        };
        let mt = self.max_torque;
        finite3(&w.force)
            & finite3(&w.torque)
            & finite3(&w.point)
            & (f <= self.max_force)
            & (scaled_norm(&w.torque) <= mt)
            & (moment <= mt)
    }

    fn stage<W: WindField<T> + ?Sized>(
        &self,
        x: &X<T>,
        cmd: &SVector<T, 4>,
        load: &Wrench<T>,
        wind: &W,
        t: T,
    ) -> (X<T>, bool) {
        let wv = wind.velocity(&x.p, t);
        // One range check per component (NaN fails it too).
        let ok = wv.iter().all(|c| c.abs() <= self.velocity_limit);
        let wv = if ok { wv } else { Vector3::zeros() };
        (self.derivative(x, cmd, load, &wv), ok)
    }
}

/// The Euclidean norm of `v` without overflow or underflow of its squares: `m·|v/m|` with
/// `m` the largest component magnitude (0 for a zero vector; meaningless for a non-finite
/// `v`, which the callers refuse on their own).
#[inline]
pub(crate) fn scaled_norm<T: RealField + Copy>(v: &Vector3<T>) -> T {
    let m = v.iter().fold(T::zero(), |m, x| m.max(x.abs()));
    if m > T::zero() && m.is_finite() {
        m * (v / m).norm()
    } else {
        m
    }
}
