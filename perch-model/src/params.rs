//! The mechanism's parameters (plain f64, validated once).

use num_traits::Float;

use crate::checks::{finite, non_negative, open_range, positive};
use crate::error::Error;

/// The paper's all-up mass, 2.7 kg \[paper\].
pub const PAPER_DRONE_MASS: f64 = 2.7;
/// Gravity used for the calibrations, 9.81 m/s².
pub const PAPER_GRAVITY: f64 = 9.81;

/// Parameters of the Venus-flytrap perching mechanism.
///
/// Plain data; [`crate::Mechanism::new`] validates them. The preset
/// [`MechanismParams::paper_mechanism`] is the spec's default set (`vehicle-perch-mission.md` §2);
/// ranges quoted in the field docs are the spec's plausible ranges, not validation limits.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MechanismParams {
    /// Mass of the drone the mechanism carries \[kg\]; the impact's effective mass and the weight
    /// the grip must hold. 2.7 \[paper\].
    pub drone_mass: f64,
    /// Gravitational acceleration \[m/s²\]. 9.81.
    pub gravity: f64,
    /// Servo + command latency from `trigger()` to the strips' release \[s\]. 0.025, range
    /// 0.010–0.040 \[est\]. Must be ≥ 0.
    pub trigger_latency: f64,
    /// Natural frequency ω_n of the closure-fraction dynamics \[rad/s\]. 80, range 60–120 \[est\]
    /// (the steel strip's bending mode gives 61–92).
    pub closure_natural_frequency: f64,
    /// Damping ratio ζ of the closure-fraction dynamics \[-\]. 0.5, range 0.4–0.7 \[est\]; must
    /// lie in (0, 1) (the strips snap closed with an overshoot).
    pub closure_damping: f64,
    /// Natural coil diameter d₀ of the closed strips \[m\]: contact when s ≥ d₀/d. 0.030 95 \[est\]
    /// (from the capacity calibration, [`crate::PinchCapstan::paper`]; the spec rounds to 31.0 mm),
    /// range 0.029–0.032.
    pub coil_diameter: f64,
    /// Time over which the pinch (capacity and joint stiffness) builds after contact \[s\]. 0.015,
    /// range 0.005–0.030 \[est\].
    pub pinch_time: f64,
    /// Capture reach \[m\]: the strips close around the perch only if the gap between the mount
    /// point and the perch surface is at most this when they reach d₀/d. 0.03 \[est\].
    pub capture_reach: f64,
    /// Largest angle between the strips' hinge axis and the perch axis that still captures
    /// \[rad\]. π/4 \[est\]; must lie in (0, π/2].
    pub max_misalignment: f64,
    /// Mount point of the strips' base in the body frame \[m\]. \[0, 0, 0.09\] \[est\] (on top,
    /// above the centre of mass \[paper\]), range 0.06–0.12 m.
    pub mount_point: [f64; 3],
    /// The strips' hinge axis in the body frame (normalised on construction) \[-\]: the strips
    /// close in the plane normal to it and wrap a perch parallel to it. \[0, 1, 0\] \[est\].
    pub strip_hinge_axis: [f64; 3],
    /// Reaction torque of one strip at release \[N·m\]. 0.36 \[est\].
    pub strip_torque: f64,
    /// Asymmetry of the two strips' reactions \[-\], in \[−1, 1\]: the net reaction is
    /// `strip_asymmetry · strip_torque` about the hinge axis. 0.1, range 0–0.3 \[est\].
    pub strip_asymmetry: f64,
    /// Duration of the strips' reaction pulse after release \[s\]. 0.005 \[est\].
    pub strip_reaction_time: f64,
    /// Kelvin–Voigt stiffness of the mount–perch impact \[N/m\]. 2e4, range 1e4–3e4 \[est\].
    pub contact_stiffness: f64,
    /// Coefficient of restitution of the impact \[-\], in ([`MIN_RESTITUTION`], 1); the contact
    /// damping is solved from it. 0.25 \[est\].
    ///
    /// The contact is an underdamped Kelvin–Voigt spring–damper without tension, and such a
    /// contact cannot dissipate more: its restitution falls monotonically with the damping
    /// ratio ζ and tends to e⁻² ≈ 0.1353 as ζ → 1 (past critical damping the force crosses zero
    /// with the mass still moving in, and the model ends the contact there). Values at or below
    /// [`MIN_RESTITUTION`] (e⁻² plus a small margin) are refused rather than silently delivered
    /// as e⁻².
    pub restitution: f64,
    /// Post-capture joint stiffness (mount point to its grip point) \[N/m\]. 5e3 \[est\].
    pub joint_stiffness: f64,
    /// Post-capture joint damping \[N·s/m\]. 50 \[est\]. Must be ≥ 0.
    pub joint_damping: f64,
    /// Joint stiffness about the perch axis \[N·m/rad\]. 10 \[est\]. Must be ≥ 0.
    pub joint_torsion_stiffness: f64,
    /// Joint damping about the perch axis \[N·m·s/rad\]. 0.2 \[est\]. Must be ≥ 0.
    pub joint_torsion_damping: f64,
    /// Joint stiffness about the two axes normal to the perch \[N·m/rad\]: the strips wrapped
    /// round the bar resist yawing and rolling on it (the drone swings about the bar, it does not
    /// spin on it). 30 \[est\] (a ≈ 40 rad/s mode on the yaw inertia). Must be ≥ 0.
    pub joint_clamp_stiffness: f64,
    /// Joint damping about the two axes normal to the perch \[N·m·s/rad\]. 1.0 \[est\]
    /// (ζ ≈ 0.6 on the yaw inertia). Must be ≥ 0.
    pub joint_clamp_damping: f64,
    /// Reel speed of the N20 gear motor \[rad/s\]. π (30 rpm) \[paper\].
    pub reel_speed: f64,
    /// Reel radius \[m\]. 0.0045 \[est\].
    pub reel_radius: f64,
    /// Rope take-up from closed to latched open \[m\]. 0.030 \[est\] (→ ≈ 2.12 s at 30 rpm).
    pub take_up: f64,
}

impl MechanismParams {
    /// The paper's mechanism on the paper's 2.7 kg drone (the spec's defaults).
    pub fn paper_mechanism() -> Self {
        Self {
            drone_mass: PAPER_DRONE_MASS,
            gravity: PAPER_GRAVITY,
            trigger_latency: 0.025,
            closure_natural_frequency: 80.0,
            closure_damping: 0.5,
            coil_diameter: 0.030_951_842_935,
            pinch_time: 0.015,
            capture_reach: 0.03,
            max_misalignment: core::f64::consts::FRAC_PI_4,
            mount_point: [0.0, 0.0, 0.09],
            strip_hinge_axis: [0.0, 1.0, 0.0],
            strip_torque: 0.36,
            strip_asymmetry: 0.1,
            strip_reaction_time: 0.005,
            contact_stiffness: 2.0e4,
            restitution: 0.25,
            joint_stiffness: 5.0e3,
            joint_damping: 50.0,
            joint_torsion_stiffness: 10.0,
            joint_torsion_damping: 0.2,
            joint_clamp_stiffness: 30.0,
            joint_clamp_damping: 1.0,
            reel_speed: core::f64::consts::PI,
            reel_radius: 0.0045,
            take_up: 0.030,
        }
    }

    /// The drone's weight m g \[N\].
    pub fn weight(&self) -> f64 {
        self.drone_mass * self.gravity
    }

    /// Time for the reel to open the strips (and to tension them from closed) \[s\]:
    /// take-up / (reel speed · reel radius).
    pub fn reel_time(&self) -> f64 {
        self.take_up / (self.reel_speed * self.reel_radius)
    }

    /// Checks every field.
    ///
    /// # Errors
    /// The first offending field, as [`Error::NonFinite`], [`Error::NonPositive`],
    /// [`Error::Negative`], [`Error::OutOfRange`] or [`Error::ZeroVector`].
    pub fn validate(&self) -> Result<(), Error> {
        positive(self.drone_mass, "drone_mass")?;
        positive(self.gravity, "gravity")?;
        non_negative(self.trigger_latency, "trigger_latency")?;
        positive(self.closure_natural_frequency, "closure_natural_frequency")?;
        if self.closure_natural_frequency > MAX_CLOSURE_FREQUENCY {
            return Err(Error::OutOfRange("closure_natural_frequency"));
        }
        open_range(self.closure_damping, "closure_damping", 0.0, 1.0)?;
        positive(self.coil_diameter, "coil_diameter")?;
        positive(self.pinch_time, "pinch_time")?;
        non_negative(self.capture_reach, "capture_reach")?;
        positive(self.max_misalignment, "max_misalignment")?;
        if self.max_misalignment > core::f64::consts::FRAC_PI_2 {
            return Err(Error::OutOfRange("max_misalignment"));
        }
        for x in self.mount_point {
            finite(x, "mount_point")?;
        }
        for x in self.strip_hinge_axis {
            finite(x, "strip_hinge_axis")?;
        }
        let [hx, hy, hz] = self.strip_hinge_axis;
        if Float::sqrt(hx * hx + hy * hy + hz * hz) < 1e-9 {
            return Err(Error::ZeroVector("strip_hinge_axis"));
        }
        non_negative(self.strip_torque, "strip_torque")?;
        finite(self.strip_asymmetry, "strip_asymmetry")?;
        if Float::abs(self.strip_asymmetry) > 1.0 {
            return Err(Error::OutOfRange("strip_asymmetry"));
        }
        positive(self.strip_reaction_time, "strip_reaction_time")?;
        positive(self.contact_stiffness, "contact_stiffness")?;
        open_range(self.restitution, "restitution", MIN_RESTITUTION, 1.0)?;
        positive(self.joint_stiffness, "joint_stiffness")?;
        non_negative(self.joint_damping, "joint_damping")?;
        non_negative(self.joint_torsion_stiffness, "joint_torsion_stiffness")?;
        non_negative(self.joint_torsion_damping, "joint_torsion_damping")?;
        non_negative(self.joint_clamp_stiffness, "joint_clamp_stiffness")?;
        non_negative(self.joint_clamp_damping, "joint_clamp_damping")?;
        positive(self.reel_speed, "reel_speed")?;
        positive(self.reel_radius, "reel_radius")?;
        positive(self.take_up, "take_up")?;
        finite(self.reel_time(), "reel_time")?;
        Ok(())
    }
}

impl Default for MechanismParams {
    fn default() -> Self {
        Self::paper_mechanism()
    }
}

/// The largest accepted closure natural frequency ω_n \[rad/s\]: the closure is sub-stepped at
/// 0.05/ω_n, and one [`crate::Mechanism::step`] of [`crate::MAX_STEP`] must fit in its chunk
/// budget (beyond it, ω_n = 1e300 say, the step time would be dropped silently). The spec's
/// range is 60–120.
pub const MAX_CLOSURE_FREQUENCY: f64 = 2.5e3;

/// The smallest coefficient of restitution (exclusive) the contact model delivers: e⁻² ≈ 0.13534
/// (the limit at critical damping of an underdamped Kelvin–Voigt contact without tension), plus a
/// margin of 6·10⁻⁵ so that the solved damping ratio stays below ≈ 0.9997 and the bisection is
/// well conditioned. See [`MechanismParams::restitution`].
pub const MIN_RESTITUTION: f64 = 0.1354;

/// Damping ratio ζ of a linear Kelvin–Voigt contact without tension (the force is clipped at 0,
/// so the contact ends when the force vanishes) whose coefficient of restitution is `e`.
///
/// For x(t) = (v₀/ω_d) e^{−ζω₀t} sin ω_d t the force k x + c ẋ vanishes at
/// ω_d t_e = atan2(2ζ√(1−ζ²), 2ζ² − 1) (in units of ω₀ = 1), and e = −ẋ(t_e)/v₀; e(ζ) decreases
/// monotonically, so ζ is found by bisection (f64, construction time).
pub(crate) fn contact_damping_ratio(e: f64) -> f64 {
    let mut lo = 0.0;
    let mut hi = 1.0 - 1e-12;
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if restitution_of(mid) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Coefficient of restitution of the no-tension Kelvin–Voigt contact at damping ratio ζ < 1.
///
/// The velocity at the release angle `φ` is `v₀ e^{−ζ t_e} (cos φ − (ζ/ω_d) sin φ)`, and with
/// `cos φ = 2ζ² − 1`, `sin φ = 2ζω_d` the bracket is exactly −1: `e = e^{−ζ t_e}`.
pub(crate) fn restitution_of(zeta: f64) -> f64 {
    let wd = Float::sqrt(1.0 - zeta * zeta);
    let phi = Float::atan2(2.0 * zeta * wd, 2.0 * zeta * zeta - 1.0);
    Float::exp(-zeta * phi / wd)
}

#[cfg(test)]
mod tests {
    use super::{contact_damping_ratio, restitution_of};

    /// The restitution of the no-tension Kelvin–Voigt contact, by simulation: `ẍ = −x − 2ζẋ`
    /// (ω₀ = 1) from `x = 0, ẋ = 1` with RK4 until the force `x + 2ζẋ` reaches zero; the
    /// release velocity is interpolated at the zero crossing.
    fn simulated_restitution(zeta: f64) -> f64 {
        let f = |x: f64, v: f64| (v, -x - 2.0 * zeta * v);
        let (mut x, mut v) = (0.0_f64, 1.0_f64);
        let h = 1e-5;
        let mut force = 2.0 * zeta;
        loop {
            let (k1x, k1v) = f(x, v);
            let (k2x, k2v) = f(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
            let (k3x, k3v) = f(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
            let (k4x, k4v) = f(x + h * k3x, v + h * k3v);
            let (nx, nv) = (
                x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
                v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
            );
            let next = nx + 2.0 * zeta * nv;
            if next <= 0.0 && nv < 0.0 {
                let s = force / (force - next);
                return -(v + s * (nv - v));
            }
            (x, v, force) = (nx, nv, next);
        }
    }

    #[test]
    fn the_restitution_law_matches_a_simulated_contact() {
        for zeta in [0.05, 0.2, 0.4, 0.6] {
            let law = restitution_of(zeta);
            let simulated = simulated_restitution(zeta);
            assert!(
                (law - simulated).abs() < 1e-6,
                "ζ = {zeta}: {law} vs {simulated}"
            );
        }
    }

    #[test]
    fn the_damping_ratio_inverts_the_restitution() {
        for e in [0.2, 0.5, 0.8, 0.95] {
            let zeta = contact_damping_ratio(e);
            assert!(
                (restitution_of(zeta) - e).abs() < 1e-12,
                "e = {e}: ζ = {zeta}"
            );
        }
    }
}
