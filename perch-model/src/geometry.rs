//! The perch, the airframe's kinematics relative to it, and the wrench the mechanism applies.

use nalgebra::{RealField, Unit, UnitQuaternion, Vector3};

use crate::checks::{
    bounded, direction_and_length, kinematic_fault, positive_at_most, unit_length,
    within_kinematic_range,
};
use crate::error::Error;

/// A cylindrical perch (a bar): its diameter and the direction of its axis, world frame.
///
/// Validated on construction; the perch is fixed in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "serde_impls::PerchArgs<T>"))]
pub struct Perch<T: RealField + Copy> {
    diameter: T,
    axis: Unit<Vector3<T>>,
}

impl<T: RealField + Copy> Perch<T> {
    /// A perch of `diameter` \[m\] whose axis points along `axis` (world frame, any finite
    /// length above `1e-6`; it is normalised, its sign does not matter).
    ///
    /// # Errors
    /// [`Error::NonFinite`]`("diameter")`/`("perch_axis")`, [`Error::NonPositive`]`("diameter")`,
    /// [`Error::OutOfRange`]`("diameter")` above [`MAX_DIAMETER`],
    /// [`Error::ZeroVector`]`("perch_axis")`.
    pub fn new(diameter: T, axis: Vector3<T>) -> Result<Self, Error> {
        // A bar of a kilometre is no perch (and 1e305 would give a NaN force).
        positive_at_most(diameter, MAX_DIAMETER, "diameter")?;
        if !axis.iter().all(|x| x.is_finite()) {
            return Err(Error::NonFinite("perch_axis"));
        }
        if axis.amax() == T::zero() {
            return Err(Error::ZeroVector("perch_axis"));
        }
        let (direction, length) = direction_and_length(&axis);
        if length <= nalgebra::convert::<f64, T>(1e-6) {
            return Err(Error::ZeroVector("perch_axis"));
        }
        Ok(Self {
            diameter,
            axis: Unit::new_unchecked(direction),
        })
    }

    /// A horizontal bar along the world y axis (the mission's perch crossing a path along x).
    ///
    /// # Errors
    /// As [`Perch::new`] for the diameter.
    pub fn horizontal_y(diameter: T) -> Result<Self, Error> {
        Self::new(diameter, Vector3::y())
    }

    /// Diameter \[m\].
    pub fn diameter(&self) -> T {
        self.diameter
    }

    /// Unit axis direction, world frame.
    pub fn axis(&self) -> Unit<Vector3<T>> {
        self.axis
    }
}

/// Largest accepted perch diameter \[m\].
pub const MAX_DIAMETER: f64 = 100.0;

/// The airframe's state relative to the perch, as the mechanism needs it.
///
/// Frames: the world frame is any inertial frame in which the perch is at rest (z up for the
/// mission, though nothing here depends on the direction of gravity). `position` is measured from
/// one fixed point on the perch axis, the same point at every call. Build it from the centre-of-mass
/// state with [`crate::Mechanism::kinematics`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RelativeKinematics<T: RealField + Copy> {
    /// The perch.
    pub perch: Perch<T>,
    /// Mount point (the strips' base) relative to a fixed point on the perch axis, world frame
    /// \[m\].
    pub position: Vector3<T>,
    /// Mount-point velocity, world frame \[m/s\].
    pub velocity: Vector3<T>,
    /// Attitude: rotates body-frame vectors into the world frame.
    pub attitude: UnitQuaternion<T>,
    /// Angular velocity, body frame \[rad/s\].
    pub angular_velocity: Vector3<T>,
}

impl<T: RealField + Copy> RelativeKinematics<T> {
    /// Rejects non-finite entries, entries above [`MAX_KINEMATIC`](crate::MAX_KINEMATIC) in magnitude (which would
    /// overflow the forces in `f32`) and an attitude whose squared norm is not within
    /// [`ATTITUDE_NORM_TOLERANCE`](crate::ATTITUDE_NORM_TOLERANCE) of 1; the perch is valid by construction.
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), Error> {
        // The normal path is one test over all thirteen numbers, with one branch; the field
        // to name is looked for only when that test fails.
        let attitude_ok = unit_length(self.attitude.coords.iter(), "attitude").is_ok();
        if within_kinematic_range(&self.position)
            & within_kinematic_range(&self.velocity)
            & attitude_ok
            & within_kinematic_range(&self.angular_velocity)
        {
            Ok(())
        } else {
            Err(self.first_fault())
        }
    }

    /// The first field, in the order position, velocity, attitude, angular velocity, that
    /// [`validate`](Self::validate) refuses (called only when it does refuse one).
    #[cold]
    fn first_fault(&self) -> Error {
        if let Err(e) = bounded(&self.position, "position") {
            return e;
        }
        if let Err(e) = bounded(&self.velocity, "velocity") {
            return e;
        }
        // A finite non-unit quaternion ((1, 1e200, 0, 0) would give a NaN torque).
        if let Err(e) = unit_length(self.attitude.coords.iter(), "attitude") {
            return e;
        }
        kinematic_fault(&self.angular_velocity, "angular_velocity")
    }
}

/// A force and a torque.
///
/// As returned by the mechanism: both in the world frame, the force applied at the mount point,
/// the torque a pure couple (so the torque about the centre of mass is
/// `torque + (R · mount_point) × force`, see [`MechanismWrench::to_body_about_com`]).
///
/// `quad_dynamics::Wrench` is the quadrotor model's external wrench (with a frame tag and an
/// application point); this crate does not depend on it. A harness that feeds the mechanism's wrench to
/// the quadrotor model converts it as
///
/// ```text
/// let w = mechanism.wrench(&kinematics)?;                     // perch_model::MechanismWrench
/// let external = quad_dynamics::Wrench::world(w.force, w.torque)
///     .at_point(mechanism.mount_point());                     // the force acts at the mount
/// ```
///
/// `world` because both vectors are in the world frame; `at_point(mount_point_body)` because the
/// force acts at the mount point (given in the body frame), so the model adds its moment about
/// the centre of mass itself; the torque passes unchanged, being a couple. (Equivalently, pass
/// [`MechanismWrench::to_body_about_com`]'s result as a body-frame wrench at the centre of mass.)
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MechanismWrench<T: RealField + Copy> {
    /// Force on the airframe \[N\].
    pub force: Vector3<T>,
    /// Torque (couple) on the airframe \[N·m\].
    pub torque: Vector3<T>,
}

impl<T: RealField + Copy> MechanismWrench<T> {
    /// No force, no torque.
    pub fn zero() -> Self {
        Self {
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
        }
    }

    /// The same wrench moved to the centre of mass and expressed in the body frame: force
    /// Rᵀ F and torque Rᵀ τ + r × Rᵀ F, with `mount_body` r the mount point in the body frame
    /// (what a rigid-body model with body-frame torques wants).
    pub fn to_body_about_com(
        &self,
        attitude: &UnitQuaternion<T>,
        mount_body: &Vector3<T>,
    ) -> MechanismWrench<T> {
        let force = attitude.inverse_transform_vector(&self.force);
        let torque = attitude.inverse_transform_vector(&self.torque) + mount_body.cross(&force);
        MechanismWrench { force, torque }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.force
            .iter()
            .chain(self.torque.iter())
            .all(|x| x.is_finite())
    }
}

impl<T: RealField + Copy> core::ops::Add for MechanismWrench<T> {
    type Output = Self;
    fn add(self, rhs: Self) -> Self {
        Self {
            force: self.force + rhs.force,
            torque: self.torque + rhs.torque,
        }
    }
}

/// Deserialisation of [`Perch`] through [`Perch::new`] (serde's `try_from`): a perch is
/// written as its fields, which are its constructor's arguments (`diameter`, `axis`), and read
/// back through the constructor, so a deserialised perch has passed the same checks (an
/// invalid one is a deserialisation error carrying the constructor's [`Error`] message).
#[cfg(feature = "serde")]
mod serde_impls {
    use nalgebra::{RealField, Vector3};
    use serde::Deserialize;

    use super::Perch;
    use crate::error::Error;

    /// [`Perch::new`]'s arguments.
    #[derive(Debug, Deserialize)]
    #[serde(rename = "Perch", deny_unknown_fields)]
    #[serde(bound(deserialize = "T: RealField + Copy + Deserialize<'de>"))]
    pub struct PerchArgs<T: RealField + Copy> {
        diameter: T,
        axis: Vector3<T>,
    }

    #[doc(hidden)]
    impl<T: RealField + Copy> TryFrom<PerchArgs<T>> for Perch<T> {
        type Error = Error;
        fn try_from(a: PerchArgs<T>) -> Result<Self, Error> {
            Self::new(a.diameter, a.axis)
        }
    }
}
