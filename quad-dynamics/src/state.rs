//! What the truth model steps: the rigid-body state, the inputs (rotor commands and an external
//! wrench) and the report of one step.

use nalgebra::{RealField, SVector, UnitQuaternion, Vector3};

use crate::checks::finite3;

/// Rigid-body and rotor state of the truth model.
///
/// Frames: world z up (gravity is −g e₃), body x forward, y left, z up (along the thrust).
/// `attitude` rotates body vectors into the world frame (v_world = q · v_body).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RigidBodyState<T: RealField + Copy> {
    /// Centre-of-mass position in the world frame \[m\].
    pub position: Vector3<T>,
    /// Centre-of-mass velocity in the world frame (ground speed) \[m/s\].
    pub velocity: Vector3<T>,
    /// Attitude, body → world.
    pub attitude: UnitQuaternion<T>,
    /// Angular velocity of the body relative to the world, in body axes \[rad/s\].
    pub body_rate: Vector3<T>,
    /// Rotor speeds, numbered as in [`Mixer`](crate::Mixer) \[rad/s\], within the rotor speed limits.
    pub rotor_speed: SVector<T, 4>,
}

impl<T: RealField + Copy> RigidBodyState<T> {
    /// At rest at `position`, level, rotors stopped.
    #[must_use]
    pub fn at_rest(position: Vector3<T>) -> Self {
        Self {
            position,
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            body_rate: Vector3::zeros(),
            rotor_speed: SVector::zeros(),
        }
    }

    /// `true` when every component is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        // `&`, not `&&`: one branch for the seventeen numbers.
        let finite = |ok: bool, x: &T| ok & x.is_finite();
        finite3(&self.position)
            & finite3(&self.velocity)
            & self.attitude.coords.iter().fold(true, finite)
            & finite3(&self.body_rate)
            & self.rotor_speed.iter().fold(true, finite)
    }
}

/// The frame in which a [`Wrench`]'s force and torque are expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Frame {
    /// World axes (z up): a world-fixed direction, e.g. a perch reaction or a tether.
    #[default]
    World,
    /// Body axes: rotates with the airframe.
    Body,
}

/// An external force and couple acting on the airframe (the paper's d_f, d_τ; the perch contact).
///
/// The force acts at `point`, given in **body** axes relative to the centre of mass, so the body
/// torque it adds is `point × F_body`; `torque` is a pure couple added on top. Both `force` and
/// `torque` are expressed in `frame`. Held constant over a [`Quadrotor::step`](crate::Quadrotor::step).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Wrench<T: RealField + Copy> {
    /// Force \[N\], in `frame`.
    pub force: Vector3<T>,
    /// Pure couple \[N·m\], in `frame`.
    pub torque: Vector3<T>,
    /// Frame of `force` and `torque`.
    pub frame: Frame,
    /// Application point of `force`, body axes, relative to the centre of mass \[m\].
    pub point: Vector3<T>,
}

impl<T: RealField + Copy> Wrench<T> {
    /// No external load.
    #[must_use]
    pub fn zero() -> Self {
        Self::world(Vector3::zeros(), Vector3::zeros())
    }

    /// Force and couple in world axes, force at the centre of mass.
    #[must_use]
    pub fn world(force: Vector3<T>, torque: Vector3<T>) -> Self {
        Self {
            force,
            torque,
            frame: Frame::World,
            point: Vector3::zeros(),
        }
    }

    /// Force and couple in body axes, force at the centre of mass.
    #[must_use]
    pub fn body(force: Vector3<T>, torque: Vector3<T>) -> Self {
        Self {
            force,
            torque,
            frame: Frame::Body,
            point: Vector3::zeros(),
        }
    }

    /// The same wrench with its force applied at `point` (body axes, from the centre of mass) \[m\].
    #[must_use]
    pub fn at_point(mut self, point: Vector3<T>) -> Self {
        self.point = point;
        self
    }
}

impl<T: RealField + Copy> Default for Wrench<T> {
    fn default() -> Self {
        Self::zero()
    }
}

/// What the vehicle is given for one step: the rotor speed commands (what an ESC is asked for) and
/// an external wrench. Both are held constant (zero-order hold) over the step.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Inputs<T: RealField + Copy> {
    /// Commanded rotor speeds \[rad/s\]; clamped to the speed limits, a non-finite entry stops
    /// that motor (command = minimum speed). Both are reported in [`StepReport`].
    pub rotor_command: SVector<T, 4>,
    /// External wrench; dropped (and reported) when non-finite or above the configured limits.
    pub external: Wrench<T>,
}

impl<T: RealField + Copy> Inputs<T> {
    /// Rotor commands with no external wrench.
    #[must_use]
    pub fn rotors(rotor_command: SVector<T, 4>) -> Self {
        Self {
            rotor_command,
            external: Wrench::zero(),
        }
    }
}

/// What happened during one [`Quadrotor::step`](crate::Quadrotor::step): the energy drawn and every input that was
/// clamped or rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StepReport<T: RealField + Copy> {
    /// Electrical energy drawn by the four motors over the step \[J\] (∫ Σ P_i dt, integrated by
    /// the same RK4 as the state).
    pub energy: T,
    /// Number of equal RK4 sub-steps taken (0 when `dt` was rejected).
    pub substeps: u32,
    /// Rotor commands that were non-finite (replaced by the minimum speed: motor stopped).
    pub command_nonfinite: [bool; 4],
    /// Finite rotor commands outside \[min, max\] speed that were clamped.
    pub command_clamped: [bool; 4],
    /// The external wrench was non-finite or above the limits and was ignored.
    pub wrench_rejected: bool,
    /// The wind field returned a non-finite velocity, or a component beyond
    /// [`Quadrotor::velocity_limit`](crate::Quadrotor::velocity_limit), at some stage; zero wind was used there.
    pub wind_rejected: bool,
    /// `dt` or `t` was non-finite, `dt` was not positive, or `dt` needed more than
    /// [`MAX_SUBSTEPS`](crate::MAX_SUBSTEPS) sub-steps: the state was returned unchanged.
    pub dt_rejected: bool,
    /// The input state was outside the stated ranges ([`Quadrotor::accepts`](crate::Quadrotor::accepts)), or the
    /// integration produced a non-finite state; the input state was returned unchanged.
    pub state_rejected: bool,
}

impl<T: RealField + Copy> Default for StepReport<T> {
    /// Nothing drawn, no sub-step, nothing clamped or rejected (where every step starts).
    fn default() -> Self {
        Self {
            energy: T::zero(),
            substeps: 0,
            command_nonfinite: [false; 4],
            command_clamped: [false; 4],
            wrench_rejected: false,
            wind_rejected: false,
            dt_rejected: false,
            state_rejected: false,
        }
    }
}

impl<T: RealField + Copy> StepReport<T> {
    /// `true` when nothing was clamped or rejected.
    #[must_use]
    pub fn is_clean(&self) -> bool {
        !(self.command_nonfinite.iter().any(|&b| b)
            || self.command_clamped.iter().any(|&b| b)
            || self.wrench_rejected
            || self.wind_rejected
            || self.dt_rejected
            || self.state_rejected)
    }
}
