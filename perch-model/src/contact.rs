//! A contact law without a force jump: Hunt–Crossley with regularised Coulomb friction.
//!
//! The mount point's pad pressing into the perch surface by δ > 0 at the rate δ̇ feels the
//! normal force
//!
//! ```text
//! Fₙ = max(0, k δⁿ (1 + α δ̇)),      α = 3(1 − e)/(2 v₀) in Hunt and Crossley's approximation,
//! ```
//!
//! (n = 1 for the silicone-coated strip pad, 1.5 for a Hertz-like contact), zero at δ = 0 for
//! any δ̇, so the force has no step at touch (the Kelvin–Voigt law jumps to c·v₀ there), and it
//! never pulls. The tangential slip velocity v_t of the pad feels regularised Coulomb friction
//! `−μ Fₙ v_t/√(|v_t|² + v_ε²)`, and its spin ωₙ about the contact normal the couple
//! `−μ Fₙ r_s (ωₙ r_s)/√((ωₙ r_s)² + v_ε²)` with r_s the pad's effective friction radius: so an
//! off-axis or sliding touch gives a moment about the centre of mass (the force acts at the
//! mount point) and a spinning one a yaw torque.
//!
//! ```
//! use perch_model::{ContactExponent, HuntCrossley};
//!
//! // The physical default: calibrated so that a 0.3 m/s touch of the 2.7 kg drone on the
//! // rigid perch peaks at 67.5 N with restitution 0.25.
//! let pad = HuntCrossley::paper();
//! assert_eq!(pad.exponent, ContactExponent::Linear);
//! let touch = pad.impact(2.7, 0.3)?;
//! assert!((touch.peak_force - 67.5).abs() < 0.1);
//! assert!((touch.restitution - 0.25).abs() < 1e-3);
//! # Ok::<(), perch_model::Error>(())
//! ```

use nalgebra::RealField;
use num_traits::Float;

use crate::checks::{conv, positive, within};
use crate::error::Error;
use crate::geometry::{MechanismWrench, RelativeKinematics};
use crate::laws::radial;

/// The exponent n of the contact's stiffness term k δⁿ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ContactExponent {
    /// n = 1: a compliant pad (the silicone-coated strips) \[est\].
    Linear,
    /// n = 3/2: Hertz-like (a stiff curved body on a flat).
    Hertz,
}

impl ContactExponent {
    /// The exponent n as a number.
    pub fn value(self) -> f64 {
        match self {
            ContactExponent::Linear => 1.0,
            ContactExponent::Hertz => 1.5,
        }
    }

    /// δⁿ for δ ≥ 0 (δ·√δ for n = 3/2: no transcendental function).
    fn power<T: RealField + Copy>(self, depth: T) -> T {
        match self {
            ContactExponent::Linear => depth,
            ContactExponent::Hertz => depth * depth.sqrt(),
        }
    }
}

/// The Hunt–Crossley contact's parameters (plain data, SI units; see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HuntCrossley {
    /// Stiffness k \[N/mⁿ\], in (0, 1e12].
    pub stiffness: f64,
    /// Exponent n.
    pub exponent: ContactExponent,
    /// Damping factor α \[s/m\], in \[0, 1e3\]: the force is k δⁿ (1 + α δ̇).
    pub damping_factor: f64,
    /// Friction regularisation speed v_ε \[m/s\], in \[1e-6, 10\]: below it the friction grows
    /// smoothly from zero (a viscous contact of μFₙ/v_ε). 0.05 \[est\] (a numerical choice:
    /// the friction's damping μFₙ/v_ε must stay within a fixed-step integrator's reach on the
    /// lightest body in contact, the branch's tip mass).
    pub friction_speed: f64,
    /// Effective friction radius r_s of the pad for the spin couple about the contact normal
    /// \[m\], in \[0, 1\]. 0.005 \[est\] (2/3 of a ≈ 7.5 mm half-width pad).
    pub spin_radius: f64,
}

/// The largest contact stiffness accepted \[N/mⁿ\].
pub const MAX_CONTACT_STIFFNESS: f64 = 1e12;
/// The largest damping factor α accepted \[s/m\].
pub const MAX_DAMPING_FACTOR: f64 = 1e3;

/// The upper end of the bisection for α·v₀ in [`HuntCrossley::calibrated`].
const MAX_NORMALISED_DAMPING: f64 = 100.0;

/// What one normal impact of a point mass on the contact gives (the 1-DoF model, f64).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ImpactFigures {
    /// Largest normal force \[N\].
    pub peak_force: f64,
    /// Coefficient of restitution, rebound speed over touch speed \[-\].
    pub restitution: f64,
    /// Time from touch to separation \[s\].
    pub duration: f64,
}

/// The impact of a unit mass at unit speed on the unit contact `x'' = −max(0, xⁿ(1 + z x'))`
/// (RK4, f64): `(restitution, peak force, duration)`, all dimensionless; `None` if it does not
/// separate within the step budget.
fn unit_impact(z: f64, exponent: ContactExponent) -> Option<(f64, f64, f64)> {
    let force = |x: f64, v: f64| {
        if x > 0.0 {
            Float::max(exponent.power(x) * (1.0 + z * v), 0.0)
        } else {
            0.0
        }
    };
    let h = 2e-4;
    let (mut x, mut v, mut t, mut peak) = (0.0_f64, 1.0_f64, 0.0_f64, 0.0_f64);
    for _ in 0..2_000_000 {
        let a1 = -force(x, v);
        let a2 = -force(x + 0.5 * h * v, v + 0.5 * h * a1);
        let a3 = -force(x + 0.5 * h * (v + 0.5 * h * a1), v + 0.5 * h * a2);
        let a4 = -force(x + h * (v + 0.5 * h * a2), v + h * a3);
        let nx = x + h * (v + h / 6.0 * (a1 + a2 + a3));
        let nv = v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        if nx <= 0.0 {
            // Separation inside the step: interpolate linearly on x.
            let s = x / (x - nx);
            return Some((-(v + s * (nv - v)), peak, t + s * h));
        }
        (x, v, t) = (nx, nv, t + h);
        peak = Float::max(peak, force(x, v));
    }
    None
}

impl HuntCrossley {
    /// The physical default \[est\]: a linear pad (n = 1) calibrated with
    /// [`HuntCrossley::calibrated`] so that a 0.3 m/s touch of the 2.7 kg drone on the rigid
    /// perch peaks at 67.5 N (the middle of the spec's 50–85 N) with restitution 0.25:
    /// k = 1.0970e4 N/m, α = 12.803 s/m (α·v₀ = 3.84; Hunt and Crossley's approximation
    /// 3(1 − e)/(2v₀) = 3.75 s/m would rebound with e ≈ 0.56). The pulse lasts ≈ 59 ms (the
    /// spec's first estimate: 30–50 ms) and transmits (1 + e)·m·v₀ = 1.01 N·s. Slower touches
    /// rebound more (0.1 m/s: e ≈ 0.53, 17 N), faster ones less (0.5 m/s: e ≈ 0.16, 135 N).
    /// Friction regularised at 0.05 m/s, pad friction radius 5 mm.
    pub fn paper() -> Self {
        Self {
            stiffness: 10_969.992_833,
            exponent: ContactExponent::Linear,
            damping_factor: 12.802_686_8,
            friction_speed: 0.05,
            spin_radius: 0.005,
        }
    }

    /// Hunt and Crossley's own damping factor α = 3(1 − e)/(2 v₀) for `stiffness` k,
    /// `exponent` n, the restitution `e` ∈ \[0.05, 0.95\] at the touch speed `touch_speed` v₀
    /// \[m/s\] (the spec's formula; an approximation that holds for e near 1: the restitution it
    /// delivers is reported by [`impact`](Self::impact)). Friction as [`HuntCrossley::paper`].
    ///
    /// # Errors
    /// [`Error::NonFinite`], [`Error::NonPositive`] or [`Error::OutOfRange`] naming the
    /// argument; what [`validate`](Self::validate) refuses of the result.
    pub fn from_restitution(
        stiffness: f64,
        exponent: ContactExponent,
        restitution: f64,
        touch_speed: f64,
    ) -> Result<Self, Error> {
        within(restitution, "restitution", 0.05, 0.95)?;
        positive(touch_speed, "touch_speed")?;
        let hc = Self {
            stiffness,
            exponent,
            damping_factor: 3.0 * (1.0 - restitution) / (2.0 * touch_speed),
            ..Self::paper()
        };
        hc.validate()?;
        Ok(hc)
    }

    /// The contact whose 1-DoF impact of a `mass` \[kg\] touching at `touch_speed` \[m/s\]
    /// rebounds with `restitution` e ∈ \[0.05, 0.95\] and peaks at `peak_force` \[N\] (f64,
    /// construction time). The restitution depends only on α·v₀ (and n): α is found by
    /// bisection on a simulated impact; the peak then scales as k^{1/(n+1)}, which gives k in
    /// closed form. Friction as [`HuntCrossley::paper`].
    ///
    /// # Errors
    /// [`Error::NonFinite`], [`Error::NonPositive`] or [`Error::OutOfRange`] naming the
    /// argument; [`Error::NoSolution`]`("hunt_crossley")` when the restitution cannot be
    /// reached; [`Error::OutOfRange`]`("peak_force")` when the stiffness it needs is beyond
    /// [`MAX_CONTACT_STIFFNESS`]; what [`validate`](Self::validate) refuses of the result.
    pub fn calibrated(
        exponent: ContactExponent,
        mass: f64,
        touch_speed: f64,
        restitution: f64,
        peak_force: f64,
    ) -> Result<Self, Error> {
        positive(mass, "mass")?;
        positive(touch_speed, "touch_speed")?;
        within(restitution, "restitution", 0.05, 0.95)?;
        positive(peak_force, "peak_force")?;
        let e_of = |z: f64| unit_impact(z, exponent).map(|(e, _, _)| e);
        let unreachable = Error::NoSolution("hunt_crossley");
        if !(e_of(MAX_NORMALISED_DAMPING).ok_or(unreachable)? < restitution) {
            return Err(unreachable);
        }
        let (mut lo, mut hi) = (0.0, MAX_NORMALISED_DAMPING);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if e_of(mid).ok_or(unreachable)? > restitution {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let z = 0.5 * (lo + hi);
        let (_, unit_peak, _) = unit_impact(z, exponent).ok_or(unreachable)?;
        let energy = mass * touch_speed * touch_speed;
        let n = exponent.value();
        let stiffness = Float::powf(peak_force / (unit_peak * energy), n + 1.0) * energy;
        // (An overflow to ∞ is out of range too.)
        if !(stiffness <= MAX_CONTACT_STIFFNESS) {
            return Err(Error::OutOfRange("peak_force"));
        }
        let hc = Self {
            stiffness,
            exponent,
            damping_factor: z / touch_speed,
            ..Self::paper()
        };
        hc.validate()?;
        Ok(hc)
    }

    /// The 1-DoF impact of a point `mass` \[kg\] touching at `touch_speed` \[m/s\] along the
    /// normal, without friction or gravity (f64, simulated).
    ///
    /// # Errors
    /// What [`validate`](Self::validate) refuses; [`Error::NonFinite`] or
    /// [`Error::NonPositive`] naming `mass` or `touch_speed`; [`Error::NoSolution`] when the
    /// mass does not separate.
    pub fn impact(&self, mass: f64, touch_speed: f64) -> Result<ImpactFigures, Error> {
        self.validate()?;
        positive(mass, "mass")?;
        positive(touch_speed, "touch_speed")?;
        let (e, unit_peak, unit_time) =
            unit_impact(self.damping_factor * touch_speed, self.exponent)
                .ok_or(Error::NoSolution("hunt_crossley"))?;
        // Length scale X with k X^{n+1} = m v₀²; time X/v₀; force m v₀²/X.
        let energy = mass * touch_speed * touch_speed;
        let length = Float::powf(energy / self.stiffness, 1.0 / (self.exponent.value() + 1.0));
        Ok(ImpactFigures {
            peak_force: unit_peak * energy / length,
            restitution: e,
            duration: unit_time * length / touch_speed,
        })
    }

    /// Checks every field against its range.
    ///
    /// # Errors
    /// [`Error::NonFinite`], [`Error::NonPositive`] or [`Error::OutOfRange`] naming the field
    /// (`contact_stiffness`, `damping_factor`, `friction_speed`, `spin_radius`).
    pub fn validate(&self) -> Result<(), Error> {
        positive(self.stiffness, "contact_stiffness")?;
        // The coefficients' ranges are the law's (`ContactGains::validate`); μ = 0 is in its.
        self.gains::<f64>(0.0).validate()
    }

    /// The law's coefficients in `T` with the friction coefficient `friction` μ.
    pub(crate) fn gains<T: RealField + Copy>(&self, friction: f64) -> ContactGains<T> {
        ContactGains {
            stiffness: conv(self.stiffness),
            exponent: self.exponent,
            damping_factor: conv(self.damping_factor),
            friction: conv(friction),
            friction_speed: conv(self.friction_speed),
            spin_radius: conv(self.spin_radius),
        }
    }
}

/// The Hunt–Crossley law's coefficients in `T` (see [`HuntCrossley`] for units and ranges;
/// `friction` μ in \[0, 2\]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ContactGains<T: RealField + Copy> {
    /// Stiffness k \[N/mⁿ\].
    pub stiffness: T,
    /// Exponent n.
    pub exponent: ContactExponent,
    /// Damping factor α \[s/m\].
    pub damping_factor: T,
    /// Friction coefficient μ \[-\].
    pub friction: T,
    /// Friction regularisation speed v_ε \[m/s\].
    pub friction_speed: T,
    /// Effective friction radius of the pad \[m\].
    pub spin_radius: T,
}

impl<T: RealField + Copy> ContactGains<T> {
    /// Refuses, naming the field, a coefficient outside the ranges of [`HuntCrossley`] (μ in
    /// \[0, 2\]).
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), Error> {
        within(
            self.stiffness,
            "contact_stiffness",
            0.0,
            MAX_CONTACT_STIFFNESS,
        )?;
        within(
            self.damping_factor,
            "damping_factor",
            0.0,
            MAX_DAMPING_FACTOR,
        )?;
        within(self.friction, "friction", 0.0, 2.0)?;
        within(self.friction_speed, "friction_speed", 1e-6, 10.0)?;
        within(self.spin_radius, "spin_radius", 0.0, 1.0)?;
        Ok(())
    }
}

/// The Hunt–Crossley normal force `max(0, k δⁿ(1 + α δ̇))` \[N\] for a penetration `depth` δ
/// \[m\] and its rate `rate` δ̇ \[m/s\] (positive inward); zero for δ ≤ 0.
///
/// # Errors
/// [`Error::NonFinite`] or [`Error::OutOfRange`] naming `depth` or `rate` (beyond
/// ±[`MAX_KINEMATIC`](crate::MAX_KINEMATIC)) or a coefficient (as [`ContactGains::validate`]).
pub fn hunt_crossley_force<T: RealField + Copy>(
    depth: T,
    rate: T,
    gains: &ContactGains<T>,
) -> Result<T, Error> {
    gains.validate()?;
    within(depth, "depth", -crate::MAX_KINEMATIC, crate::MAX_KINEMATIC)?;
    within(rate, "rate", -crate::MAX_KINEMATIC, crate::MAX_KINEMATIC)?;
    Ok(raw::normal_force(depth, rate, gains))
}

/// The Hunt–Crossley contact's wrench on the airframe (world frame; force at the mount point,
/// torque a couple): the normal force along the outward surface normal, the regularised
/// Coulomb friction against the mount point's tangential velocity, and the spin couple about
/// the normal against the airframe's angular velocity about it.
///
/// # Errors
/// What [`RelativeKinematics::validate`] and [`ContactGains::validate`] refuse.
pub fn hunt_crossley_wrench<T: RealField + Copy>(
    kin: &RelativeKinematics<T>,
    gains: &ContactGains<T>,
) -> Result<MechanismWrench<T>, Error> {
    kin.validate()?;
    gains.validate()?;
    Ok(raw::wrench(kin, gains))
}

/// The laws without their checks, for the [`Mechanism`](crate::Mechanism).
pub(crate) mod raw {
    use nalgebra::{RealField, Vector3};

    use super::{ContactGains, MechanismWrench, RelativeKinematics, conv, radial};

    pub(crate) fn normal_force<T: RealField + Copy>(depth: T, rate: T, g: &ContactGains<T>) -> T {
        if depth > T::zero() {
            let f = g.stiffness * g.exponent.power(depth) * (T::one() + g.damping_factor * rate);
            f.max(T::zero())
        } else {
            T::zero()
        }
    }

    /// `−μ Fₙ u/√(|u|² + v_ε²)` for a slip velocity `u`.
    pub(crate) fn regularised_coulomb<T: RealField + Copy>(
        slip: Vector3<T>,
        normal_force: T,
        g: &ContactGains<T>,
    ) -> Vector3<T> {
        let speed = (slip.norm_squared() + g.friction_speed * g.friction_speed).sqrt();
        -slip * (g.friction * normal_force / speed)
    }

    pub(crate) fn wrench<T: RealField + Copy>(
        kin: &RelativeKinematics<T>,
        g: &ContactGains<T>,
    ) -> MechanismWrench<T> {
        let axis = kin.perch.axis();
        let half: T = conv(0.5);
        let depth = half * kin.perch.diameter() - radial(&kin.position, &axis).norm();
        let n = crate::laws::raw::surface_normal(&axis, &kin.position);
        let along = kin.velocity.dot(&n);
        let fn_ = normal_force(depth, -along, g);
        let slip = kin.velocity - n.as_ref() * along;
        let friction = regularised_coulomb(slip, fn_, g);
        let spin = (kin.attitude * kin.angular_velocity).dot(&n) * g.spin_radius;
        let couple =
            regularised_coulomb(Vector3::new(spin, T::zero(), T::zero()), fn_, g).x * g.spin_radius;
        MechanismWrench {
            force: n.as_ref() * fn_ + friction,
            torque: n.as_ref() * couple,
        }
    }
}
