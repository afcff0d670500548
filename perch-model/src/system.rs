//! The mechanism and the perch as one system, for a simulator that steps the perch's tip
//! together with the vehicle.
//!
//! A [`PerchSystem`] owns a [`Mechanism`], a [`PerchBody`] (rigid or a branch) and the tip's
//! committed [`TipState`]. The simulator integrates the stacked state (vehicle, tip) with its own
//! integrator, and per step of `dt`:
//!
//! 1. at every stage of the integrator, [`PerchSystem::coupling`] with the stage's tip state and
//!    vehicle state gives the wrench on the vehicle and the tip's derivative (the mechanism's
//!    discrete state, its grip, latch and closure, is held over the step);
//! 2. after the step, [`PerchSystem::step`] with `dt` and the integrated tip and vehicle states
//!    advances the mechanism (latency, closure, capture, slip about the perch, overload),
//!    commits the tip state and reports what happened ([`StepReport`]).
//!
//! **Frames, units, signs.** SI units, world frame z up. The world origin of the vehicle's
//! position is the perch tip's rest point: a point on the perch axis (for a branch, where the
//! grip holds, the branch's free length from the trunk) with the perch at rest and the tip
//! undeflected. [`VehicleState`]: centre-of-mass position and velocity (world), attitude
//! (body → world), angular velocity (body). [`Coupling::on_vehicle`]: world frame, the force
//! applied at the mount point, the torque a couple (to the centre of mass in the body frame:
//! [`MechanismWrench::to_body_about_com`] with [`Mechanism::mount_point`]);
//! [`Coupling::tip_force`] and [`Coupling::tip_moment`]: the reaction on the perch tip, world
//! frame, the moment about the tip point. On a rigid perch the tip never moves and the system is
//! the bare [`Mechanism`] exactly (bit for bit: no frame change is applied).

use nalgebra::{RealField, UnitQuaternion, Vector3};

use crate::capacity::{GripCapacity, PinchCapstan};
use crate::error::Error;
use crate::geometry::{MechanismWrench, RelativeKinematics};
use crate::mechanism::Mechanism;
use crate::outcome::CaptureOutcome;
use crate::state::State;
use crate::tip::{PerchBody, TipPose, TipState};

/// The vehicle's rigid-body state as the perch system takes it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct VehicleState<T: RealField + Copy> {
    /// Centre-of-mass position from the perch tip's rest point \[m\] (world frame).
    pub position: Vector3<T>,
    /// Centre-of-mass velocity \[m/s\] (world frame).
    pub velocity: Vector3<T>,
    /// Attitude, body → world.
    pub attitude: UnitQuaternion<T>,
    /// Angular velocity \[rad/s\] (body frame).
    pub angular_velocity: Vector3<T>,
}

/// The mount point's kinematics in the world and in the tip's frame, and the tip's pose.
type Frames<T> = (RelativeKinematics<T>, RelativeKinematics<T>, TipPose<T>);

/// What one evaluation of the coupled system gives (see the [module docs](self) for frames).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Coupling<T: RealField + Copy> {
    /// The wrench on the vehicle: world frame, force \[N\] at the mount point, torque \[N·m\] a
    /// couple.
    pub on_vehicle: MechanismWrench<T>,
    /// The force on the perch tip \[N\] (world frame; the reaction of the contact and grip
    /// forces; zero effect on a rigid perch).
    pub tip_force: Vector3<T>,
    /// The moment on the perch tip about the tip point \[N·m\] (world frame).
    pub tip_moment: Vector3<T>,
    /// The tip state's derivative (zero on a rigid perch), to integrate with the vehicle's.
    pub tip_rate: TipState<T>,
    /// The mount point's kinematics relative to the tip, in the tip's frame: what the
    /// mechanism sees (for a gap or a trace).
    pub relative: RelativeKinematics<T>,
}

/// What happened during one [`PerchSystem::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StepReport<T: RealField + Copy> {
    /// The coupling at the end of the step, after the mechanism's update (the wrench to log;
    /// the next step's first stage recomputes it).
    pub coupling: Coupling<T>,
    /// The mechanism's state at the end of the step.
    pub state: State,
    /// `Some` in the step in which a closure ended: captured (with the gap at arrival) or
    /// missed (closed on air, with the gap and the reason).
    pub closure: Option<CaptureOutcome<T>>,
    /// Whether the grip broke under overload in this step (`→ Slipped`).
    pub slipped: bool,
    /// Whether the opening grip let the vehicle go early in this step (`Opening`).
    pub let_go: bool,
    /// The angle the grip slid about the perch axis in this step \[rad\] (slipping grip only).
    pub slid: T,
}

/// A [`Mechanism`] gripping a [`PerchBody`], with the tip's committed state.
///
/// ```
/// use nalgebra::{UnitQuaternion, Vector3};
/// use perch_model::{Branch, Material, PerchKind, PerchSystem, State, TipState, VehicleState};
///
/// // A 35 mm branch, 1.2 m long, along world y; the physical contact, capture and grip on wood.
/// let kind = PerchKind::Branch(Branch::wooden(0.035, 1.2));
/// let mut sys = PerchSystem::<f64>::physical(kind, [0.0, 1.0, 0.0], Material::Wood)?;
/// // The vehicle hovers with its mount point (body [0, 0, 0.09] m) 3 mm under the surface.
/// let mut vehicle = VehicleState {
///     position: Vector3::new(0.0, 0.0, -(0.0175 + 0.003) - 0.09),
///     velocity: Vector3::zeros(),
///     attitude: UnitQuaternion::identity(),
///     angular_velocity: Vector3::zeros(),
/// };
/// sys.mechanism_mut().trigger()?;
/// let (mass, dt) = (2.7, 1e-4);
/// let mut events = Vec::new();
/// for _ in 0..3000 {
///     // One semi-implicit Euler step of the vehicle (translation only, thrust = weight) and
///     // the tip; a simulator uses its RK4 over the stacked state, `coupling` at each stage.
///     let c = sys.coupling(sys.tip(), &vehicle)?;
///     vehicle.velocity += c.on_vehicle.force * (dt / mass);
///     vehicle.position += vehicle.velocity * dt;
///     let mut tip = *sys.tip();
///     tip.deflection_rate += c.tip_rate.deflection_rate * dt;
///     tip.twist_rate += c.tip_rate.twist_rate * dt;
///     tip.deflection += tip.deflection_rate * dt;
///     tip.twist += tip.twist_rate * dt;
///     let report = sys.step(dt, &tip, &vehicle)?;
///     if let Some(outcome) = report.closure {
///         events.push(outcome);
///     }
/// }
/// assert_eq!(sys.mechanism().state(), State::Gripped);
/// // Captured once, 3 mm from the surface (within the 5 mm reach); the anchor is on it.
/// assert_eq!(events.len(), 1);
/// assert!((events[0].gap() - 0.003).abs() < 1e-3);
/// let grip = sys.mechanism().grip_point().ok_or(perch_model::Error::NoSolution("grip"))?;
/// assert!((grip.anchor.norm() - 0.0175).abs() < 1e-9);
/// # Ok::<(), perch_model::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PerchSystem<T: RealField + Copy, C = PinchCapstan<T>> {
    mechanism: Mechanism<T, C>,
    body: PerchBody<T>,
    tip: TipState<T>,
    moment: Vector3<T>,
}

impl<T: RealField + Copy> PerchSystem<T, PinchCapstan<T>> {
    /// The paper's mechanism with the physical contact, capture and grip on `material`
    /// ([`Mechanism::physical`]) gripping a perch of `kind` whose axis points along `axis`
    /// (world; for a branch from the trunk to the tip), tip at rest.
    ///
    /// # Errors
    /// What [`Mechanism::physical`] and [`PerchBody::new`] refuse.
    pub fn physical(
        kind: crate::PerchKind,
        axis: [f64; 3],
        material: crate::Material,
    ) -> Result<Self, Error> {
        Ok(Self::new(
            Mechanism::physical(material)?,
            PerchBody::new(kind, axis)?,
        ))
    }
}

impl<T: RealField + Copy, C: GripCapacity<T>> PerchSystem<T, C> {
    /// The system of `mechanism` (any physics: [`Mechanism::paper`] is the idealised model) and
    /// `body`, tip at rest.
    pub fn new(mechanism: Mechanism<T, C>, body: PerchBody<T>) -> Self {
        Self {
            mechanism,
            body,
            tip: TipState::rest(),
            moment: Vector3::zeros(),
        }
    }

    /// The mechanism (its queries: state, capacity, load, gap, slip angle, …).
    pub fn mechanism(&self) -> &Mechanism<T, C> {
        &self.mechanism
    }

    /// The mechanism, for its commands (`trigger`, `escape`, `tension`, `arm`).
    pub fn mechanism_mut(&mut self) -> &mut Mechanism<T, C> {
        &mut self.mechanism
    }

    /// The perch body.
    pub fn body(&self) -> &PerchBody<T> {
        &self.body
    }

    /// The tip's committed state (at the end of the last [`step`](Self::step)).
    pub fn tip(&self) -> &TipState<T> {
        &self.tip
    }

    /// The tip's pose for its committed state (world frame, from its rest).
    ///
    /// # Errors
    /// None in practice (the committed state was checked); the `Result` is
    /// [`PerchBody::pose`]'s.
    pub fn tip_pose(&self) -> Result<TipPose<T>, Error> {
        self.body.pose(&self.tip, &self.moment)
    }

    /// The coupled system at `tip` and `vehicle` with the mechanism's discrete state held: the
    /// wrench on the vehicle, the reaction on the tip and the tip's derivative. Changes nothing
    /// (call it at every stage of the integrator). The tip's slope takes the moment of the
    /// last committed step (its static share L/4EI·M, ≤ 10⁻³ rad per N·m for the paper's
    /// branches).
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming the offending input (a vehicle
    /// field through [`RelativeKinematics::validate`], `tip_state`, or a load beyond
    /// [`MAX_TIP_LOAD`](crate::MAX_TIP_LOAD)).
    pub fn coupling(
        &self,
        tip: &TipState<T>,
        vehicle: &VehicleState<T>,
    ) -> Result<Coupling<T>, Error> {
        let (world, relative, pose) = self.frames(tip, vehicle)?;
        let wrench = self.mechanism.wrench(&relative)?;
        self.couple(tip, &world, relative, pose, wrench)
    }

    /// The mount point's kinematics in the world (relative to the tip's rest point) and in the
    /// tip's frame, and the tip's pose.
    fn frames(&self, tip: &TipState<T>, v: &VehicleState<T>) -> Result<Frames<T>, Error> {
        let world = self.mechanism.kinematics(
            self.body.perch(),
            v.position,
            v.velocity,
            v.attitude,
            v.angular_velocity,
        );
        world.validate()?;
        let pose = self.body.pose(tip, &self.moment)?;
        let relative = if self.body.is_compliant() {
            pose.relative(&world)?
        } else {
            world
        };
        Ok((world, relative, pose))
    }

    fn couple(
        &self,
        tip: &TipState<T>,
        world: &RelativeKinematics<T>,
        relative: RelativeKinematics<T>,
        pose: TipPose<T>,
        wrench: MechanismWrench<T>,
    ) -> Result<Coupling<T>, Error> {
        let on_vehicle = if self.body.is_compliant() {
            pose.to_world(&wrench)?
        } else {
            wrench
        };
        let (tip_force, tip_moment) = pose.reaction(&on_vehicle, &world.position)?;
        let tip_rate = self.body.derivative(tip, &tip_force, &tip_moment)?;
        Ok(Coupling {
            on_vehicle,
            tip_force,
            tip_moment,
            tip_rate,
            relative,
        })
    }
}

impl<T: RealField + Copy, C: GripCapacity<T> + Clone> PerchSystem<T, C> {
    /// Advances the mechanism by `dt` \[s\] with the integrated `tip` and `vehicle` states at the
    /// end of the step, commits the tip state and reports the step's events. On an error
    /// nothing changes.
    ///
    /// # Errors
    /// As [`coupling`](Self::coupling); what [`Mechanism::step`] refuses of `dt`.
    pub fn step(
        &mut self,
        dt: T,
        tip: &TipState<T>,
        vehicle: &VehicleState<T>,
    ) -> Result<StepReport<T>, Error> {
        let (world, relative, pose) = self.frames(tip, vehicle)?;
        let before = self.mechanism.state();
        let slip_before = self.mechanism.slip_angle();
        let mut mechanism = self.mechanism.clone();
        let wrench = mechanism.step(dt, &relative)?;
        let coupling = self.couple(tip, &world, relative, pose, wrench)?;
        let state = mechanism.state();
        let closing = |s: State| matches!(s, State::Triggered | State::Closing);
        let closure = if closing(before) && !closing(state) {
            mechanism.capture_outcome()
        } else {
            None
        };
        let let_go =
            state == State::Opening && self.mechanism.is_holding() && !mechanism.is_holding();
        let report = StepReport {
            coupling,
            state,
            closure,
            slipped: before != State::Slipped && state == State::Slipped,
            let_go,
            slid: mechanism.slip_angle() - slip_before,
        };
        self.mechanism = mechanism;
        self.tip = *tip;
        self.moment = coupling.tip_moment;
        Ok(report)
    }
}
