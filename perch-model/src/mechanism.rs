//! The mechanism: state machine, closure dynamics, grip and the wrench on the airframe.

use nalgebra::{RealField, Vector3};

use crate::capacity::{GripCapacity, PinchCapstan};
use crate::checks::{conv, positive_at_most};
use crate::coefficients::Coeffs;
use crate::contact;
use crate::error::Error;
use crate::geometry::{MechanismWrench, RelativeKinematics};
use crate::grip::{self, GripSlip, SlipGains};
use crate::laws::{self, GripPoint, radial};
use crate::outcome::{self, CaptureOutcome, MissReason};
use crate::params::MechanismParams;
use crate::physics::{PerchPhysics, PhysicsCoeffs};
use crate::state::{MechanismCommand, State};

mod queries;

/// The longest `dt` one [`Mechanism::step`] accepts \[s\].
pub const MAX_STEP: f64 = 1.0;

/// Safety bound on the internal chunks of one step (never reached for `dt ≤ MAX_STEP` with valid
/// parameters; it only guarantees termination).
const MAX_CHUNKS: u32 = 100_000;

/// What the strips hold.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Grip<T: RealField + Copy> {
    diameter: T,
    full_capacity: T,
    point: GripPoint<T>,
    closure_fraction: T,
    holding: bool,
}

/// The Venus-flytrap perching mechanism.
///
/// Owns its state; advance it with [`Mechanism::step`], command it with [`Mechanism::trigger`],
/// [`Mechanism::escape`], [`Mechanism::tension`], [`Mechanism::arm`]. See the crate docs for the
/// model, frames and signs.
#[derive(Debug, Clone, PartialEq)]
pub struct Mechanism<T: RealField + Copy, C = PinchCapstan<T>> {
    config: Coeffs<T>,
    model: C,
    state: State,
    phase_time: T,
    s: T,
    s_dot: T,
    missed: bool,
    pulse_time: Option<T>,
    closure_time: Option<T>,
    grip: Option<Grip<T>>,
    load: T,
    physics: PhysicsCoeffs<T>,
    capture_gap: Option<T>,
    slip_angle: T,
    outcome: Option<CaptureOutcome<T>>,
}

fn min<T: RealField + Copy>(a: T, b: T) -> T {
    if a < b { a } else { b }
}

fn max<T: RealField + Copy>(a: T, b: T) -> T {
    if a > b { a } else { b }
}

impl<T: RealField + Copy> Mechanism<T, PinchCapstan<T>> {
    /// The paper's mechanism ([`MechanismParams::paper_mechanism`]) with the calibrated
    /// pinch × capstan capacity ([`PinchCapstan::paper`]), `Armed`. The two agree: the
    /// parameters' `coil_diameter` is the calibration's d₀ (a test checks it).
    pub fn paper() -> Self {
        Self::build(&MechanismParams::paper_mechanism(), PinchCapstan::paper())
    }

    /// The paper's mechanism with the physical contact, capture and grip
    /// ([`PerchPhysics::physical`]) on a perch of `material`, with the material's capacity
    /// ([`Material::capacity`](crate::Material::capacity)), `Armed`.
    ///
    /// # Errors
    /// What [`PerchPhysics::validate`] refuses (a [`Material::Custom`](crate::Material::Custom)
    /// friction outside (0, 2\]).
    pub fn physical(material: crate::Material) -> Result<Self, Error> {
        Self::with_physics(
            &MechanismParams::paper_mechanism(),
            material.capacity()?,
            &PerchPhysics::physical(material),
        )
    }
}

impl<T: RealField + Copy, C: GripCapacity<T>> Mechanism<T, C> {
    /// A mechanism with the given parameters and capacity model, starting `Armed` (latched open).
    ///
    /// The capacity model must agree with the parameters: when it has a natural coil diameter
    /// ([`GripCapacity::natural_diameter`]) it must be `params.coil_diameter` (relative
    /// tolerance 10⁻⁶), since the contact closes the strips down to `coil_diameter` and the model
    /// gives zero capacity at and below its own d₀. For another `coil_diameter` than the paper's,
    /// build the model from it, e.g.
    /// `PinchCapstan::with_coil_diameter(0.8 * PI, params.coil_diameter, PAPER_D_MIN, params.weight())`.
    ///
    /// # Errors
    /// The first invalid field of `params` (see [`MechanismParams::validate`]);
    /// [`Error::Mismatch`]`("coil_diameter")` when the capacity model's natural diameter differs.
    pub fn new(params: &MechanismParams, capacity: C) -> Result<Self, Error> {
        params.validate()?;
        if let Some(d0) = capacity.natural_diameter() {
            let expected: T = conv(params.coil_diameter);
            let tolerance: T = conv::<T>(1e-6) * expected;
            // A NaN d₀ is refused too.
            let agrees = (d0 - expected).abs() <= tolerance;
            if !agrees {
                return Err(Error::Mismatch("coil_diameter"));
            }
        }
        let mech = Self::build(params, capacity);
        mech.config.check_representable()?;
        Ok(mech)
    }

    /// A mechanism as [`Mechanism::new`] with the given contact, capture and grip physics
    /// ([`PerchPhysics`]; [`PerchPhysics::idealised`] gives exactly [`Mechanism::new`]).
    ///
    /// With [`CaptureRule::OnSurface`](crate::CaptureRule::OnSurface) its reach replaces
    /// `params.capture_reach`. The capacity model is used as given: for the material's
    /// capacity pass `physics.material.capacity()?` ([`Material::capacity`](crate::Material::capacity)),
    /// as [`Mechanism::physical`] does.
    ///
    /// # Errors
    /// As [`Mechanism::new`]; what [`PerchPhysics::validate`] refuses.
    pub fn with_physics(
        params: &MechanismParams,
        capacity: C,
        physics: &PerchPhysics,
    ) -> Result<Self, Error> {
        physics.validate()?;
        let mut mech = Self::new(params, capacity)?;
        mech.physics = physics.coefficients();
        if let Some(reach) = mech.physics.surface_reach {
            mech.config.reach = reach;
        }
        Ok(mech)
    }

    fn build(p: &MechanismParams, model: C) -> Self {
        let config = Coeffs::from_params(p);
        Self {
            config,
            model,
            state: State::Armed,
            phase_time: T::zero(),
            s: T::zero(),
            s_dot: T::zero(),
            missed: false,
            pulse_time: None,
            closure_time: None,
            grip: None,
            load: T::zero(),
            physics: PerchPhysics::idealised().coefficients(),
            capture_gap: None,
            slip_angle: T::zero(),
            outcome: None,
        }
    }

    // ----------------------------------------------------------------------------- commands

    /// Applies `command`.
    ///
    /// # Errors
    /// [`Error::IllegalCommand`] if the command is not legal in the current state
    /// ([`MechanismCommand::is_legal_in`]); the mechanism is then unchanged.
    pub fn command(&mut self, command: MechanismCommand) -> Result<(), Error> {
        if !command.is_legal_in(self.state) {
            return Err(Error::IllegalCommand {
                command,
                state: self.state,
            });
        }
        let zero = T::zero();
        self.phase_time = zero;
        match command {
            MechanismCommand::Trigger => {
                self.state = State::Triggered;
                self.s = zero;
                self.s_dot = zero;
                self.missed = false;
                self.closure_time = None;
                self.capture_gap = None;
                self.outcome = None;
            }
            MechanismCommand::Escape => self.state = State::Opening,
            MechanismCommand::Tension => {
                self.state = State::Tensioning;
                self.s = T::one();
                self.s_dot = zero;
            }
            MechanismCommand::Arm => {
                self.state = State::Armed;
                self.s = zero;
                self.s_dot = zero;
            }
        }
        Ok(())
    }

    /// `Armed → Triggered`: releases the caliper; the strips start closing after the trigger
    /// latency.
    ///
    /// # Errors
    /// [`Error::IllegalCommand`] outside `Armed` (nothing changes).
    pub fn trigger(&mut self) -> Result<(), Error> {
        self.command(MechanismCommand::Trigger)
    }

    /// `Gripped → Opening`: the reel re-tensions the strips; the capacity ramps to zero over the
    /// reel time, then `Released`.
    ///
    /// # Errors
    /// [`Error::IllegalCommand`] outside `Gripped` (nothing changes).
    pub fn escape(&mut self) -> Result<(), Error> {
        self.command(MechanismCommand::Escape)
    }

    /// `FreeClosed | Slipped → Tensioning`: the reel opens the closed strips, then `Armed`.
    ///
    /// # Errors
    /// [`Error::IllegalCommand`] in any other state (nothing changes).
    pub fn tension(&mut self) -> Result<(), Error> {
        self.command(MechanismCommand::Tension)
    }

    /// `Released → Armed`: latches the opened strips.
    ///
    /// # Errors
    /// [`Error::IllegalCommand`] outside `Released` (nothing changes).
    pub fn arm(&mut self) -> Result<(), Error> {
        self.command(MechanismCommand::Arm)
    }

    // ----------------------------------------------------------------------------- stepping

    /// Advances the mechanism by `dt` with the airframe held at `kin` over the interval (`kin` is
    /// the state at the end of the interval, i.e. now), checks the grip against its capacity, and
    /// returns the wrench on the airframe for `kin` after the update.
    ///
    /// Deterministic; the closure dynamics are sub-stepped internally (RK4, h ≤ 0.05/ω_n) and
    /// events (end of latency, contact, end of the reel) are placed inside the step, so the result
    /// does not depend on how `dt` is chosen beyond the kinematics being held.
    ///
    /// # Errors
    /// [`Error::NonFinite`]`("dt")`, [`Error::NonPositive`]`("dt")`,
    /// [`Error::OutOfRange`]`("dt")` above [`MAX_STEP`], or what
    /// [`RelativeKinematics::validate`] refuses of `kin` ([`Error::NonFinite`] or
    /// [`Error::OutOfRange`] naming its field). On error nothing changes.
    pub fn step(
        &mut self,
        dt: T,
        kin: &RelativeKinematics<T>,
    ) -> Result<MechanismWrench<T>, Error> {
        positive_at_most(dt, MAX_STEP, "dt")?;
        kin.validate()?;
        let mut remaining = dt;
        let mut chunks = 0;
        while remaining > T::zero() && chunks < MAX_CHUNKS {
            let was = self.state;
            let left = self.advance(remaining, kin);
            if was != State::Triggered {
                self.tick_pulse(remaining - left);
            }
            remaining = left;
            chunks += 1;
        }
        self.slide(kin);
        self.check_grip(kin);
        Ok(self.wrench_unchecked(kin))
    }

    fn tick_pulse(&mut self, h: T) {
        if let Some(t) = self.pulse_time {
            let t = t + h;
            self.pulse_time = if t < self.config.reaction_time {
                Some(t)
            } else {
                None
            };
        }
    }

    /// Advances the current state by at most `h`; returns the time left over (after an event).
    fn advance(&mut self, h: T, kin: &RelativeKinematics<T>) -> T {
        let zero = T::zero();
        match self.state {
            State::Triggered => {
                let left = max(self.config.latency - self.phase_time, zero);
                if h < left {
                    self.phase_time += h;
                    zero
                } else {
                    self.state = State::Closing;
                    self.phase_time = zero;
                    self.pulse_time = Some(zero);
                    h - left
                }
            }
            State::Closing => self.advance_closing(h, kin),
            State::Tensioning | State::Opening => {
                let left = max(self.config.reel_time - self.phase_time, zero);
                if h < left {
                    self.phase_time += h;
                    let u = self.phase_time / self.config.reel_time;
                    // Opening starts from the fraction the strips closed to on the bar (a
                    // grip that let go keeps it); tensioning from fully coiled.
                    let start = match self.state {
                        State::Opening => self.grip.map_or(zero, |g| g.closure_fraction),
                        _ => T::one(),
                    };
                    self.s = start * (T::one() - u);
                    zero
                } else {
                    self.state = if self.state == State::Opening {
                        State::Released
                    } else {
                        State::Armed
                    };
                    self.phase_time = zero;
                    self.s = zero;
                    self.s_dot = zero;
                    self.grip = None;
                    h - left
                }
            }
            State::Armed
            | State::Gripped
            | State::FreeClosed
            | State::Slipped
            | State::Released => {
                self.phase_time += h;
                zero
            }
        }
    }

    /// One RK4 sub-step of s̈ = ω²(1 − s) − 2ζω ṡ, with the contact event placed inside it.
    ///
    /// Never inlined: inlined into `step`, its wrap test's geometry (loop-invariant in
    /// `step`'s chunk loop, and free of traps) was hoisted out of the loop and computed on
    /// every step in every state, ≈ 230 of a 600-instruction step that closes only for a
    /// few tens of milliseconds per perching.
    #[inline(never)]
    fn advance_closing(&mut self, h: T, kin: &RelativeKinematics<T>) -> T {
        let hs = min(h, self.config.closure_substep);
        let (s0, v0) = (self.s, self.s_dot);
        let (s1, v1) = laws::raw::closure_step(s0, v0, hs, self.config.wn, self.config.zeta);
        let target = self.config.coil_diameter / kin.perch.diameter();
        if !self.missed && target < T::one() && s0 < target && s1 >= target {
            let alpha = (target - s0) / (s1 - s0);
            if laws::raw::wraps(
                kin,
                &self.config.hinge,
                self.config.reach,
                self.config.cos_misalignment,
            ) {
                let t_hit = alpha * hs;
                self.phase_time += t_hit;
                self.s = target;
                // The strips stop on the bar.
                self.s_dot = T::zero();
                self.capture(kin, target);
                return h - t_hit;
            }
            self.missed = true;
            self.outcome = Some(CaptureOutcome::Missed {
                gap: outcome::gap(kin),
                reason: outcome::miss_reason(
                    kin,
                    &self.config.hinge,
                    self.config.reach,
                    self.config.cos_misalignment,
                )
                .unwrap_or(MissReason::OutOfReach),
            });
        }
        self.phase_time += hs;
        if s1 >= T::one() {
            if self.outcome.is_none() {
                // (`missed` stays as it was: `missed_perch` keeps its meaning.)
                self.outcome = Some(CaptureOutcome::Missed {
                    gap: outcome::gap(kin),
                    reason: MissReason::TooThin,
                });
            }
            self.state = State::FreeClosed;
            self.phase_time = T::zero();
            self.s = T::one();
            self.s_dot = T::zero();
        } else {
            self.s = max(s1, T::zero());
            self.s_dot = v1;
        }
        h - hs
    }

    fn capture(&mut self, kin: &RelativeKinematics<T>, closure_fraction: T) {
        let axis = kin.perch.axis();
        let d = kin.perch.diameter();
        let r = radial(&kin.position, &axis);
        let normal = laws::raw::surface_normal(&axis, &kin.position);
        let half: T = conv(0.5);
        let radius = match self.physics.surface_reach {
            Some(_) => half * d,
            None => max(r.norm(), half * d),
        };
        self.capture_gap = Some(r.norm() - half * d);
        self.outcome = Some(CaptureOutcome::Captured {
            gap: r.norm() - half * d,
        });
        self.slip_angle = T::zero();
        let anchor = axis.as_ref() * axis.dot(&kin.position) + normal.as_ref() * radius;
        let f = self.model.capacity(d);
        let full_capacity = if f.is_finite() && f > T::zero() {
            f
        } else {
            T::zero()
        };
        self.closure_time = Some(self.config.latency + self.phase_time);
        self.grip = Some(Grip {
            diameter: d,
            full_capacity,
            point: GripPoint {
                anchor,
                normal,
                axis,
                attitude: kin.attitude,
            },
            closure_fraction,
            holding: true,
        });
        self.state = State::Gripped;
        self.phase_time = T::zero();
    }

    /// A slipping grip slides about the perch axis where its spring exceeds the slip torque:
    /// the grip point turns so that the spring sits at the limit ([`grip::slide`]).
    fn slide(&mut self, kin: &RelativeKinematics<T>) {
        let (Some(gains), Some(g)) = (self.physics.slip, self.grip.filter(|g| g.holding)) else {
            return;
        };
        let (point, slid) = grip::raw::slide(kin, &g.point, &self.slip_now(gains, &g));
        if slid != T::zero() {
            self.grip = Some(Grip { point, ..g });
            self.slip_angle += slid;
        }
    }

    /// The slipping grip's law now for the grip `g`: `gains`, the pinch build-up and the slip
    /// torque.
    fn slip_now(&self, gains: SlipGains<T>, g: &Grip<T>) -> GripSlip<T> {
        GripSlip {
            gains,
            build_up: self.build_up(),
            slip_torque: self.slip_torque_of(g),
        }
    }

    /// The slip torque μ·F·d/2 of the grip `g` with the capacity available now \[N·m\].
    fn slip_torque_of(&self, g: &Grip<T>) -> T {
        let half: T = conv(0.5);
        self.physics.friction * self.capacity_now() * g.diameter * half
    }

    /// The pinch build-up of the joint: the fraction of the pinch time since contact while
    /// `Gripped`, 1 otherwise.
    fn build_up(&self) -> T {
        match self.state {
            State::Gripped => min(T::one(), self.phase_time / self.config.pinch_time),
            _ => T::one(),
        }
    }

    fn check_grip(&mut self, kin: &RelativeKinematics<T>) {
        let Some(g) = self.grip.filter(|g| g.holding) else {
            self.load = T::zero();
            return;
        };
        self.load = self.joint(kin, &g).force.norm();
        if self.load > self.capacity_now() {
            match self.state {
                State::Opening => {
                    self.grip = Some(Grip {
                        holding: false,
                        ..g
                    });
                }
                _ => {
                    self.state = State::Slipped;
                    self.phase_time = T::zero();
                    self.grip = None;
                    self.s = T::one();
                    self.s_dot = T::zero();
                }
            }
        }
    }

    // ----------------------------------------------------------------------------- wrench

    /// The wrench on the airframe for `kin` in the current state, without advancing anything
    /// (for the stages of a multi-stage integrator).
    ///
    /// # Errors
    /// What [`RelativeKinematics::validate`] refuses of `kin` ([`Error::NonFinite`] or
    /// [`Error::OutOfRange`] naming its field).
    pub fn wrench(&self, kin: &RelativeKinematics<T>) -> Result<MechanismWrench<T>, Error> {
        kin.validate()?;
        Ok(self.wrench_unchecked(kin))
    }

    fn wrench_unchecked(&self, kin: &RelativeKinematics<T>) -> MechanismWrench<T> {
        let mut w = match self.physics.contact {
            None => MechanismWrench {
                force: laws::raw::contact_force(
                    &kin.perch,
                    &kin.position,
                    &kin.velocity,
                    self.config.contact_stiffness,
                    self.config.contact_damping,
                ),
                torque: Vector3::zeros(),
            },
            Some(gains) => contact::raw::wrench(kin, &gains),
        };
        if let Some(t) = self.pulse_time {
            let shape = laws::raw::release_pulse(t / self.config.reaction_time);
            w.torque += (kin.attitude * self.config.hinge).as_ref()
                * (self.config.net_strip_torque * shape);
        }
        if let Some(g) = self.grip.filter(|g| g.holding) {
            w = w + self.joint(kin, &g);
        }
        w
    }

    /// The held grip's wrench, scaled by the pinch build-up while `Gripped`.
    fn joint(&self, kin: &RelativeKinematics<T>, g: &Grip<T>) -> MechanismWrench<T> {
        let build_up = self.build_up();
        match self.physics.slip {
            None => laws::raw::joint_wrench(kin, &g.point, &self.config.joint, build_up),
            Some(gains) => {
                grip::raw::wrench(kin, &g.point, &self.config.joint, &self.slip_now(gains, g))
            }
        }
    }
}
