//! The mechanism's physical laws as pure functions: the closure dynamics, the capture test,
//! the Kelvin–Voigt contact, the strips' release pulse and the joint of a held grip.
//!
//! [`Mechanism`](crate::Mechanism) sequences them; they are exposed so that each law can be read
//! and checked against the model in the crate docs without driving the state machine:
//!
//! ```
//! use nalgebra::Vector3;
//! use perch_model::{Perch, laws};
//!
//! // The mount point 1 mm inside a 50 mm bar's surface, moving into it at 0.5 m/s: the bar
//! // pushes it back out (down, −z) with k·depth + c·rate.
//! let bar = Perch::<f64>::horizontal_y(0.050)?;
//! let position = Vector3::new(0.0, 0.0, -0.024);
//! let velocity = Vector3::new(0.0, 0.0, 0.5);
//! let force = laws::contact_force(&bar, &position, &velocity, 2.0e4, 100.0)?;
//! assert!((force - Vector3::new(0.0, 0.0, -(2.0e4 * 0.001 + 100.0 * 0.5))).norm() < 1e-9);
//! # Ok::<(), perch_model::Error>(())
//! ```
//!
//! Frames and signs are those of [`RelativeKinematics`]: world frame, positions and velocities
//! of the mount point relative to a fixed point on the perch axis; forces act on the airframe.
//!
//! # Input ranges
//! Every function checks its inputs and refuses, naming the input, what is NaN or infinite
//! ([`Error::NonFinite`]) or outside the range within which its arithmetic stays finite with
//! margin in `T` ([`Error::OutOfRange`], [`Error::Negative`]); an `Ok` value is always finite.
//! The ranges are those the [`Mechanism`](crate::Mechanism) itself works in:
//!
//! - positions, velocities and angular velocities: each component within ±[`MAX_KINEMATIC`];
//!   attitudes and unit vectors: squared norm within [`ATTITUDE_NORM_TOLERANCE`](crate::ATTITUDE_NORM_TOLERANCE) of 1;
//! - stiffness and damping coefficients `c`: `0 ≤ c` and `c · 4·MAX_KINEMATIC ≤ T::MAX / 1000`
//!   (so `c ≤ 8.5e28` in `f32`), the check the mechanism's constructor makes;
//! - the closure step: `ω_n ∈ (0, MAX_CLOSURE_FREQUENCY]`, `h > 0` with `ω_n·h ≤ 1` (the
//!   mechanism sub-steps at `ω_n·h = 0.05`), `ζ ∈ [0, 10]`, `|s| ≤ MAX_KINEMATIC` and
//!   `|ṡ| ≤ MAX_KINEMATIC·ω_n`;
//! - fractions: finite. The release pulse's `u` is clamped to `[0, 1]` (outside its window
//!   the pulse is zero); the joint's `build_up` must lie in `[0, 1]` and is refused outside.

use nalgebra::{RealField, Unit, UnitQuaternion, Vector3};

use crate::checks::MAX_KINEMATIC;
use crate::checks::{bounded, coefficient_in_range, conv, finite, unit_length};
use crate::error::Error;
use crate::geometry::{MechanismWrench, Perch, RelativeKinematics};
use crate::params::MAX_CLOSURE_FREQUENCY;

/// Component of `p` perpendicular to the unit `axis`.
pub(crate) fn radial<T: RealField + Copy>(p: &Vector3<T>, axis: &Unit<Vector3<T>>) -> Vector3<T> {
    p - axis.as_ref() * axis.dot(p)
}

/// The outward surface normal at the point of the perch nearest to `position`; on the axis
/// itself (no direction), the direction perpendicular to the axis pointing as far down (−z) as
/// possible, so that a drone centred on the bar is pushed down, not sideways.
///
/// # Errors
/// [`Error::NonFinite`] or [`Error::OutOfRange`] naming `axis` (not of unit length) or
/// `position` (a component beyond [`MAX_KINEMATIC`]).
pub fn surface_normal<T: RealField + Copy>(
    axis: &Unit<Vector3<T>>,
    position: &Vector3<T>,
) -> Result<Unit<Vector3<T>>, Error> {
    unit_length(axis.iter(), "axis")?;
    bounded(position, "position")?;
    Ok(raw::surface_normal(axis, position))
}

/// One RK4 step of length `h` of the strips' closure fraction,
/// `s̈ = ω_n²(1 − s) − 2ζω_n ṡ`, from `(s, ṡ)`; returns `(s, ṡ)` after the step.
///
/// Closed form for checking: from rest at `s = 0`, critically damped (`ζ = 1`),
/// `s(t) = 1 − (1 + ω_n t)e^{−ω_n t}`; RK4's error per step is O((ω_n h)⁵).
///
/// # Errors
/// Naming the input: [`Error::NonFinite`] for NaN or ±∞; [`Error::OutOfRange`] for
/// `natural_frequency` outside `(0, MAX_CLOSURE_FREQUENCY]`, `h` with `ω_n·h > 1` (beyond
/// which RK4 no longer follows the dynamics), `damping` above 10, `s` beyond
/// ±[`MAX_KINEMATIC`] or `rate` beyond ±`MAX_KINEMATIC·ω_n`; [`Error::NonPositive`] for
/// `h ≤ 0`; [`Error::Negative`] for `damping < 0`.
pub fn closure_step<T: RealField + Copy>(
    s: T,
    rate: T,
    h: T,
    natural_frequency: T,
    damping: T,
) -> Result<(T, T), Error> {
    let wn = finite(natural_frequency, "natural_frequency")?;
    if !(wn > T::zero() && wn <= conv(MAX_CLOSURE_FREQUENCY)) {
        return Err(Error::OutOfRange("natural_frequency"));
    }
    if finite(h, "h")? <= T::zero() {
        return Err(Error::NonPositive("h"));
    }
    if wn * h > T::one() {
        return Err(Error::OutOfRange("h"));
    }
    if finite(damping, "damping")? < T::zero() {
        return Err(Error::Negative("damping"));
    }
    if damping > conv(10.0) {
        return Err(Error::OutOfRange("damping"));
    }
    let limit: T = conv(MAX_KINEMATIC);
    if finite(s, "s")?.abs() > limit {
        return Err(Error::OutOfRange("s"));
    }
    if finite(rate, "rate")?.abs() > limit * wn {
        return Err(Error::OutOfRange("rate"));
    }
    Ok(raw::closure_step(s, rate, h, wn, damping))
}

/// Whether strips closing now would wrap the perch: the gap from the mount point to the perch
/// surface is at most `reach`, the perch lies on the strips' side (body +z), and the hinge axis
/// (`hinge`, body frame) is aligned with the perch axis within the misalignment whose cosine is
/// `cos_misalignment`.
///
/// # Errors
/// What [`RelativeKinematics::validate`] refuses; [`Error::NonFinite`] or
/// [`Error::OutOfRange`] for a `hinge` not of unit length, a `reach` beyond ±`MAX_KINEMATIC`
/// or a `cos_misalignment` outside `[−1, 1]`; [`Error::Negative`] for a negative `reach`.
pub fn wraps<T: RealField + Copy>(
    kin: &RelativeKinematics<T>,
    hinge: &Unit<Vector3<T>>,
    reach: T,
    cos_misalignment: T,
) -> Result<bool, Error> {
    kin.validate()?;
    unit_length(hinge.iter(), "hinge")?;
    if finite(reach, "reach")? < T::zero() {
        return Err(Error::Negative("reach"));
    }
    if reach > conv(MAX_KINEMATIC) {
        return Err(Error::OutOfRange("reach"));
    }
    if !(finite(cos_misalignment, "cos_misalignment")?.abs() <= T::one()) {
        return Err(Error::OutOfRange("cos_misalignment"));
    }
    Ok(raw::wraps(kin, hinge, reach, cos_misalignment))
}

/// The Kelvin–Voigt contact force of the perch surface on the mount point (world frame):
/// `n·max(0, k·depth + c·rate)` while the point is inside the surface (`depth > 0`), with `n`
/// the outward normal ([`surface_normal`]) and `rate = −v·n` the speed of penetration. It never
/// pulls: a point leaving faster than `k·depth/c` feels nothing.
///
/// # Errors
/// Naming the input: `position` or `velocity` non-finite or beyond ±[`MAX_KINEMATIC`];
/// `stiffness` or `damping` non-finite, negative or too large for `T` (see the
/// [module docs](self#input-ranges)).
pub fn contact_force<T: RealField + Copy>(
    perch: &Perch<T>,
    position: &Vector3<T>,
    velocity: &Vector3<T>,
    stiffness: T,
    damping: T,
) -> Result<Vector3<T>, Error> {
    bounded(position, "position")?;
    bounded(velocity, "velocity")?;
    coefficient_in_range(stiffness, "stiffness")?;
    coefficient_in_range(damping, "damping")?;
    Ok(raw::contact_force(
        perch, position, velocity, stiffness, damping,
    ))
}

/// The shape of the strips' release reaction over its duration: `4u(1 − u)` at the fraction
/// `u ∈ [0, 1]` of the reaction time (zero at both ends, one at the middle), and zero outside
/// that window.
///
/// # Errors
/// [`Error::NonFinite`]`("u")` for NaN or ±∞.
pub fn release_pulse<T: RealField + Copy>(u: T) -> Result<T, Error> {
    // Clamped into the window: the parabola is zero at both ends, so this is zero outside.
    let u = finite(u, "u")?.max(T::zero()).min(T::one());
    Ok(raw::release_pulse(u))
}

/// Where a grip holds: captured at contact and fixed while it holds.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GripPoint<T: RealField + Copy> {
    /// The grip point on the perch surface (world frame, relative to the perch axis) \[m\].
    pub anchor: Vector3<T>,
    /// The outward surface normal at the grip point.
    pub normal: Unit<Vector3<T>>,
    /// The perch axis.
    pub axis: Unit<Vector3<T>>,
    /// The airframe's attitude at contact.
    pub attitude: UnitQuaternion<T>,
}

impl<T: RealField + Copy> GripPoint<T> {
    /// Refuses, naming the field, an `anchor` with a component non-finite or beyond
    /// ±[`MAX_KINEMATIC`], and a `normal`, `axis` or `attitude` not of unit length (squared norm
    /// within [`ATTITUDE_NORM_TOLERANCE`](crate::ATTITUDE_NORM_TOLERANCE) of 1).
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), Error> {
        bounded(&self.anchor, "anchor")?;
        unit_length(self.normal.iter(), "normal")?;
        unit_length(self.axis.iter(), "axis")?;
        unit_length(self.attitude.coords.iter(), "attitude")
    }
}

/// The joint's spring and damper coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct JointGains<T: RealField + Copy> {
    /// Translational stiffness \[N/m\].
    pub stiffness: T,
    /// Translational damping \[N·s/m\].
    pub damping: T,
    /// Torsional stiffness about the perch axis \[N·m/rad\].
    pub torsion_stiffness: T,
    /// Torsional damping about the perch axis \[N·m·s/rad\].
    pub torsion_damping: T,
    /// Clamp stiffness about the two axes normal to the perch \[N·m/rad\].
    pub clamp_stiffness: T,
    /// Clamp damping about the two axes normal to the perch \[N·m·s/rad\].
    pub clamp_damping: T,
}

impl<T: RealField + Copy> JointGains<T> {
    /// Refuses, naming the field, a gain that is non-finite, negative or too large for `T`
    /// (see the [module docs](self#input-ranges)).
    ///
    /// # Errors
    /// [`Error::NonFinite`], [`Error::Negative`] or [`Error::OutOfRange`] naming the field
    /// (`joint_stiffness`, …, as in [`MechanismParams`](crate::MechanismParams)).
    pub fn validate(&self) -> Result<(), Error> {
        coefficient_in_range(self.stiffness, "joint_stiffness")?;
        coefficient_in_range(self.damping, "joint_damping")?;
        coefficient_in_range(self.torsion_stiffness, "joint_torsion_stiffness")?;
        coefficient_in_range(self.torsion_damping, "joint_torsion_damping")?;
        coefficient_in_range(self.clamp_stiffness, "joint_clamp_stiffness")?;
        coefficient_in_range(self.clamp_damping, "joint_clamp_damping")
    }
}

/// The wrench of a held grip on the airframe (world frame; force at the mount point, torque a
/// couple), scaled by `build_up ∈ [0, 1]` (the pinch build-up after contact):
///
/// - force: `−k·(p − anchor) − c·v`, with the component along the outward normal limited to
///   pulling (≤ 0): the joint pulls the mount point to the bar, the contact pushes it away;
/// - torque: a torsion spring–damper about the perch axis and a clamp spring–damper about the
///   two axes normal to it, on the rotation since contact `θ = 2·sign(w)·q_rel.v` (exact to
///   first order) with `q_rel = q·q_contact⁻¹`, and on the world-frame angular velocity.
///
/// # Errors
/// What [`RelativeKinematics::validate`], [`GripPoint::validate`] and
/// [`JointGains::validate`] refuse, and [`Error::NonFinite`] or [`Error::OutOfRange`] for a
/// `build_up` outside `[0, 1]`.
pub fn joint_wrench<T: RealField + Copy>(
    kin: &RelativeKinematics<T>,
    grip: &GripPoint<T>,
    gains: &JointGains<T>,
    build_up: T,
) -> Result<MechanismWrench<T>, Error> {
    kin.validate()?;
    grip.validate()?;
    gains.validate()?;
    if !(finite(build_up, "build_up")? >= T::zero() && build_up <= T::one()) {
        return Err(Error::OutOfRange("build_up"));
    }
    Ok(raw::joint_wrench(kin, grip, gains, build_up))
}

/// The laws without their input checks, for the [`Mechanism`](crate::Mechanism), which checks
/// its coefficients once at construction and the kinematics at every call.
pub(crate) mod raw {
    use nalgebra::{RealField, Unit, Vector3};

    use super::{GripPoint, JointGains, conv, radial};
    use crate::geometry::{MechanismWrench, Perch, RelativeKinematics};

    fn min<T: RealField + Copy>(a: T, b: T) -> T {
        if a < b { a } else { b }
    }

    pub(crate) fn surface_normal<T: RealField + Copy>(
        axis: &Unit<Vector3<T>>,
        position: &Vector3<T>,
    ) -> Unit<Vector3<T>> {
        let tiny = conv::<T>(1e-9);
        Unit::try_new(radial(position, axis), tiny).unwrap_or_else(|| {
            let tiny = conv::<T>(1e-3);
            Unit::try_new(radial(&-Vector3::z(), axis), tiny)
                .or_else(|| Unit::try_new(radial(&Vector3::x(), axis), tiny))
                .unwrap_or_else(Vector3::x_axis)
        })
    }

    pub(crate) fn closure_step<T: RealField + Copy>(
        s: T,
        rate: T,
        h: T,
        natural_frequency: T,
        damping: T,
    ) -> (T, T) {
        let two: T = conv(2.0);
        let half: T = conv(0.5);
        let six: T = conv(6.0);
        let w2 = natural_frequency * natural_frequency;
        let c = two * damping * natural_frequency;
        let acc = |s: T, v: T| w2 * (T::one() - s) - c * v;
        let (k1s, k1v) = (rate, acc(s, rate));
        let (k2s, k2v) = (
            rate + half * h * k1v,
            acc(s + half * h * k1s, rate + half * h * k1v),
        );
        let (k3s, k3v) = (
            rate + half * h * k2v,
            acc(s + half * h * k2s, rate + half * h * k2v),
        );
        let (k4s, k4v) = (rate + h * k3v, acc(s + h * k3s, rate + h * k3v));
        (
            s + h / six * (k1s + two * k2s + two * k3s + k4s),
            rate + h / six * (k1v + two * k2v + two * k3v + k4v),
        )
    }

    pub(crate) fn wraps<T: RealField + Copy>(
        kin: &RelativeKinematics<T>,
        hinge: &Unit<Vector3<T>>,
        reach: T,
        cos_misalignment: T,
    ) -> bool {
        let axis = kin.perch.axis();
        let r = radial(&kin.position, &axis);
        let half: T = conv(0.5);
        let gap = r.norm() - half * kin.perch.diameter();
        let up = kin.attitude * Vector3::z();
        let hinge = kin.attitude * *hinge;
        gap <= reach && r.dot(&up) < T::zero() && hinge.dot(&axis).abs() >= cos_misalignment
    }

    pub(crate) fn contact_force<T: RealField + Copy>(
        perch: &Perch<T>,
        position: &Vector3<T>,
        velocity: &Vector3<T>,
        stiffness: T,
        damping: T,
    ) -> Vector3<T> {
        let axis = perch.axis();
        let half: T = conv(0.5);
        let depth = half * perch.diameter() - radial(position, &axis).norm();
        if depth <= T::zero() {
            return Vector3::zeros();
        }
        let n = surface_normal(&axis, position);
        let rate = -velocity.dot(&n);
        let f = stiffness * depth + damping * rate;
        if f > T::zero() {
            n.as_ref() * f
        } else {
            Vector3::zeros()
        }
    }

    pub(crate) fn release_pulse<T: RealField + Copy>(u: T) -> T {
        let four: T = conv(4.0);
        four * u * (T::one() - u)
    }

    /// The rotation since the grip's reference attitude (`2·sign(w)·q_rel.v`, the small-angle
    /// rotation vector) and the world-frame angular velocity, each split into its component
    /// along the perch axis and the rest: `(θ, θₙ, θ̇, θ̇ₙ)`.
    pub(crate) fn grip_rotation<T: RealField + Copy>(
        kin: &RelativeKinematics<T>,
        grip: &GripPoint<T>,
    ) -> (T, Vector3<T>, T, Vector3<T>) {
        let rel = kin.attitude * grip.attitude.inverse();
        let twice_sign: T = if rel.w < T::zero() {
            conv(-2.0)
        } else {
            conv(2.0)
        };
        let rotation = rel.imag() * twice_sign;
        let omega = kin.attitude * kin.angular_velocity;
        let axis = grip.axis.as_ref();
        let theta = rotation.dot(axis);
        let rate = omega.dot(axis);
        (theta, rotation - axis * theta, rate, omega - axis * rate)
    }

    pub(crate) fn joint_wrench<T: RealField + Copy>(
        kin: &RelativeKinematics<T>,
        grip: &GripPoint<T>,
        gains: &JointGains<T>,
        build_up: T,
    ) -> MechanismWrench<T> {
        let delta = kin.position - grip.anchor;
        let f = -(delta * gains.stiffness) - kin.velocity * gains.damping;
        let along_normal = f.dot(&grip.normal);
        let f = f - grip.normal.as_ref() * (along_normal - min(along_normal, T::zero()));
        let (theta, rotation_normal, rate, rate_normal) = grip_rotation(kin, grip);
        let torsion = -(gains.torsion_stiffness * theta + gains.torsion_damping * rate);
        let clamp = -(rotation_normal * gains.clamp_stiffness + rate_normal * gains.clamp_damping);
        MechanismWrench {
            force: f * build_up,
            torque: (grip.axis.as_ref() * torsion + clamp) * build_up,
        }
    }
}
