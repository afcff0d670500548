//! A grip that can slip about the perch: a torsional spring up to the friction slip torque,
//! Coulomb sliding beyond it, and the strips' bending stiffness about the two normal axes.
//!
//! About the perch axis the wrapped strips hold by friction: the elastic twist θ of the airframe
//! from the grip's reference attitude meets a spring–damper `−(k_t θ + c_t θ̇)`, and the torque
//! transmitted is that, limited to the slip torque `τ_s = μ·F·d/2` (F the grip's current
//! capacity, d the perch's diameter). When the spring's torque would exceed τ_s the strips slide:
//! the grip's reference (its anchor on the surface, its normal and its attitude) rotates about
//! the perch axis by the excess, so that the spring sits at the slip limit, and the work of the
//! Coulomb torque on the slid angle is dissipated (a Jenkins element: spring in series with a
//! Coulomb slider). About the two axes normal to the perch the two thin strips bend
//! (`−(k_b θₙ + c_b θ̇ₙ)`, ≈ 2–5 N·m/rad \[est\]; the `Clamp` joint's default clamp is
//! 30 N·m/rad). The translational part is the joint's of
//! [`laws::joint_wrench`](crate::laws::joint_wrench).

use nalgebra::{Quaternion, RealField, Unit, UnitQuaternion};

use crate::checks::{MAX_KINEMATIC, conv, within};
use crate::error::Error;
use crate::geometry::{MechanismWrench, RelativeKinematics};
use crate::laws::{GripPoint, JointGains};

/// The slipping grip's torsion and bending parameters (plain data; SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SlippingGrip {
    /// Torsional stiffness about the perch axis below the slip torque \[N·m/rad\], in \[0, 1e4\].
    /// 10 \[est\].
    pub torsion_stiffness: f64,
    /// Torsional damping about the perch axis \[N·m·s/rad\], in \[0, 1e3\]. 0.2 \[est\].
    pub torsion_damping: f64,
    /// Bending stiffness of the strips about the two axes normal to the perch \[N·m/rad\], in
    /// \[0, 1e4\]. 3 \[est\] (two 0.1 mm steel strips: 2–5).
    pub bending_stiffness: f64,
    /// Bending damping about the two normal axes \[N·m·s/rad\], in \[0, 1e3\]. 0.1 \[est\].
    pub bending_damping: f64,
}

impl SlippingGrip {
    /// The spec's estimates: 10 N·m/rad and 0.2 N·m·s/rad about the perch axis, 3 N·m/rad and
    /// 0.1 N·m·s/rad about the normal axes (all \[est\]).
    pub fn paper() -> Self {
        Self {
            torsion_stiffness: 10.0,
            torsion_damping: 0.2,
            bending_stiffness: 3.0,
            bending_damping: 0.1,
        }
    }

    /// Checks every field against its range.
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming the field (`grip_torsion_stiffness`,
    /// `grip_torsion_damping`, `grip_bending_stiffness`, `grip_bending_damping`).
    pub fn validate(&self) -> Result<(), Error> {
        self.gains::<f64>().validate()
    }

    /// The coefficients in `T`.
    pub(crate) fn gains<T: RealField + Copy>(&self) -> SlipGains<T> {
        SlipGains {
            torsion_stiffness: conv(self.torsion_stiffness),
            torsion_damping: conv(self.torsion_damping),
            bending_stiffness: conv(self.bending_stiffness),
            bending_damping: conv(self.bending_damping),
        }
    }
}

/// The slipping grip's rotational coefficients in `T` (units and ranges of [`SlippingGrip`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SlipGains<T: RealField + Copy> {
    /// Torsional stiffness \[N·m/rad\].
    pub torsion_stiffness: T,
    /// Torsional damping \[N·m·s/rad\].
    pub torsion_damping: T,
    /// Bending stiffness \[N·m/rad\].
    pub bending_stiffness: T,
    /// Bending damping \[N·m·s/rad\].
    pub bending_damping: T,
}

impl<T: RealField + Copy> SlipGains<T> {
    /// Refuses, naming the field, a coefficient outside the ranges of [`SlippingGrip`].
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), Error> {
        within(self.torsion_stiffness, "grip_torsion_stiffness", 0.0, 1e4)?;
        within(self.torsion_damping, "grip_torsion_damping", 0.0, 1e3)?;
        within(self.bending_stiffness, "grip_bending_stiffness", 0.0, 1e4)?;
        within(self.bending_damping, "grip_bending_damping", 0.0, 1e3)?;
        Ok(())
    }
}

/// The slipping grip's rotational law at one instant: its coefficients, the pinch build-up
/// that scales them, and the friction slip torque that limits the torsion.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GripSlip<T: RealField + Copy> {
    /// Torsion and bending coefficients.
    pub gains: SlipGains<T>,
    /// The fraction of the grip built up, in \[0, 1\]: it scales the translational joint and
    /// every rotational stiffness and damping \[-\].
    pub build_up: T,
    /// The friction slip torque `μ·F·d/2`, in \[0, `MAX_KINEMATIC`\] \[N·m\].
    pub slip_torque: T,
}

impl<T: RealField + Copy> GripSlip<T> {
    /// Refuses, naming the field, a coefficient outside the ranges of [`SlippingGrip`], a
    /// `build_up` outside \[0, 1\] or a `slip_torque` outside \[0, `MAX_KINEMATIC`\].
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), Error> {
        self.gains.validate()?;
        within(self.build_up, "build_up", 0.0, 1.0)?;
        within(self.slip_torque, "slip_torque", 0.0, MAX_KINEMATIC)?;
        Ok(())
    }
}

/// The slipping grip's wrench on the airframe (world frame; force at the mount point, torque a
/// couple): the translational joint of [`laws::joint_wrench`](crate::laws::joint_wrench)
/// (`translation`'s stiffness and damping; its torsion and clamp gains are not used) scaled by
/// `slip.build_up`, the torsion `clamp(−(k_t θ + c_t θ̇)·build_up, ±slip_torque)` about the
/// perch axis and the bending `−(k_b θₙ + c_b θ̇ₙ)·build_up` about the normal axes, with θ and
/// θₙ the rotation from the grip's reference attitude (as the joint measures it) and the rates
/// the world-frame angular velocity's components.
///
/// # Errors
/// What [`RelativeKinematics::validate`], [`GripPoint::validate`], [`JointGains::validate`] and
/// [`GripSlip::validate`] refuse.
pub fn slipping_joint_wrench<T: RealField + Copy>(
    kin: &RelativeKinematics<T>,
    grip: &GripPoint<T>,
    translation: &JointGains<T>,
    slip: &GripSlip<T>,
) -> Result<MechanismWrench<T>, Error> {
    kin.validate()?;
    grip.validate()?;
    translation.validate()?;
    slip.validate()?;
    Ok(raw::wrench(kin, grip, translation, slip))
}

/// The angle \[rad\] by which the grip slides about the perch axis now: the elastic twist θ
/// less the slip limit `sign(θ)·slip_torque/(k_t·build_up)` where the spring's torque
/// `k_t·θ·build_up` exceeds `slip_torque`, else 0 (and 0 when `k_t·build_up` is 0: nothing to
/// transmit). Positive about the perch axis as [`GripPoint::axis`] points.
///
/// # Errors
/// What [`RelativeKinematics::validate`], [`GripPoint::validate`] and [`GripSlip::validate`]
/// refuse.
pub fn slip_excess<T: RealField + Copy>(
    kin: &RelativeKinematics<T>,
    grip: &GripPoint<T>,
    slip: &GripSlip<T>,
) -> Result<T, Error> {
    kin.validate()?;
    grip.validate()?;
    slip.validate()?;
    Ok(raw::excess(kin, grip, slip))
}

/// The grip after the strips slide about the perch axis: where the spring's torque
/// `k_t·θ·build_up` exceeds `slip_torque`, the grip point (anchor, normal, reference attitude)
/// turned about the perch axis so that the measured twist θ = 2 sin(φ/2) sits exactly at the
/// slip limit `slip_torque/(k_t·build_up)` (the turn's quaternion from the half-angles' sines
/// and cosines: square roots only), and the angle slid, 2 sin(Δφ/2) \[rad\] (Δφ to third
/// order); otherwise the grip unchanged and 0.
///
/// # Errors
/// As [`slip_excess`].
pub fn slide<T: RealField + Copy>(
    kin: &RelativeKinematics<T>,
    grip: &GripPoint<T>,
    slip: &GripSlip<T>,
) -> Result<(GripPoint<T>, T), Error> {
    kin.validate()?;
    grip.validate()?;
    slip.validate()?;
    Ok(raw::slide(kin, grip, slip))
}

impl<T: RealField + Copy> GripPoint<T> {
    /// The grip point turned about its perch axis (through the axis point) by `angle` \[rad\]:
    /// anchor, normal and reference attitude rotated together by the unit quaternion
    /// `(1, axis·angle/2)` normalised (its angle is 2·atan(angle/2) = angle − angle³/12 + …:
    /// exact to third order, for the small angles one step slides).
    pub fn rotated_about_axis(&self, angle: T) -> Self {
        let half: T = conv(0.5);
        let turn = UnitQuaternion::new_normalize(Quaternion::from_parts(
            T::one(),
            self.axis.into_inner() * (angle * half),
        ));
        self.turned(&turn)
    }

    /// The grip point turned by `turn` (a rotation about its axis).
    pub(crate) fn turned(&self, turn: &UnitQuaternion<T>) -> Self {
        Self {
            anchor: *turn * self.anchor,
            normal: Unit::new_normalize(*turn * self.normal.into_inner()),
            axis: self.axis,
            attitude: UnitQuaternion::new_normalize((*turn * self.attitude).into_inner()),
        }
    }
}

/// The laws without their checks.
pub(crate) mod raw {
    use nalgebra::RealField;

    use nalgebra::{Quaternion, UnitQuaternion};

    use super::{GripPoint, GripSlip, JointGains, MechanismWrench, RelativeKinematics, conv};
    use crate::laws::raw::grip_rotation;

    pub(crate) fn wrench<T: RealField + Copy>(
        kin: &RelativeKinematics<T>,
        grip: &GripPoint<T>,
        translation: &JointGains<T>,
        slip: &GripSlip<T>,
    ) -> MechanismWrench<T> {
        let GripSlip {
            gains,
            build_up,
            slip_torque,
        } = *slip;
        let translational = JointGains {
            stiffness: translation.stiffness,
            damping: translation.damping,
            torsion_stiffness: T::zero(),
            torsion_damping: T::zero(),
            clamp_stiffness: T::zero(),
            clamp_damping: T::zero(),
        };
        let force = crate::laws::raw::joint_wrench(kin, grip, &translational, build_up).force;
        let (theta, theta_normal, rate, rate_normal) = grip_rotation(kin, grip);
        let torsion = (-(gains.torsion_stiffness * theta + gains.torsion_damping * rate)
            * build_up)
            .min(slip_torque)
            .max(-slip_torque);
        let bending = -(theta_normal * gains.bending_stiffness
            + rate_normal * gains.bending_damping)
            * build_up;
        MechanismWrench {
            force,
            torque: grip.axis.as_ref() * torsion + bending,
        }
    }

    /// The twist θ and the slip limit `sign(θ)·slip_torque/(k_t·build_up)` where the spring's
    /// torque exceeds the slip torque; `None` where it does not or nothing is transmitted
    /// (`k_t·build_up` is 0).
    fn beyond_the_limit<T: RealField + Copy>(
        kin: &RelativeKinematics<T>,
        grip: &GripPoint<T>,
        slip: &GripSlip<T>,
    ) -> Option<(T, T)> {
        let spring = slip.gains.torsion_stiffness * slip.build_up;
        let (theta, _, _, _) = grip_rotation(kin, grip);
        // The slip torque is not negative, so a zero spring (or θ = 0) stops here: past this
        // test `spring > 0` and `θ ≠ 0`.
        if (spring * theta).abs() <= slip.slip_torque {
            return None;
        }
        Some((theta, (slip.slip_torque / spring).copysign(theta)))
    }

    pub(crate) fn excess<T: RealField + Copy>(
        kin: &RelativeKinematics<T>,
        grip: &GripPoint<T>,
        slip: &GripSlip<T>,
    ) -> T {
        beyond_the_limit(kin, grip, slip).map_or(T::zero(), |(theta, limit)| theta - limit)
    }

    pub(crate) fn slide<T: RealField + Copy>(
        kin: &RelativeKinematics<T>,
        grip: &GripPoint<T>,
        slip: &GripSlip<T>,
    ) -> (GripPoint<T>, T) {
        let Some((theta, limit)) = beyond_the_limit(kin, grip, slip) else {
            return (*grip, T::zero());
        };
        let half: T = conv(0.5);
        let one = T::one();
        // sin and cos of the half-angles now (φ) and at the limit (φ'), |sin| ≤ 1.
        let s = (theta * half).min(one).max(-one);
        let s_to = (limit * half).min(one).max(-one);
        let c = (one - s * s).max(T::zero()).sqrt();
        let c_to = (one - s_to * s_to).max(T::zero()).sqrt();
        // The turn by φ − φ': cos and sin of its half-angle.
        let w = c * c_to + s * s_to;
        let v = s * c_to - c * s_to;
        let turn =
            UnitQuaternion::new_normalize(Quaternion::from_parts(w, grip.axis.into_inner() * v));
        (grip.turned(&turn), v * conv(2.0))
    }
}
