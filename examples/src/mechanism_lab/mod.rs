//! The paper's mechanism experiments (§V.A, Fig. 4), simulated through `perch-model`'s dynamics:
//!
//! - [`pull_test`]: the static pull test of Fig. 4(a): grip a wooden specimen, pull the body away
//!   with a force gauge at constant speed, record the peak-hold force at detachment; thirteen
//!   diameters 30–90 mm × five trials, a fitted curve, the operational range off the weight line.
//! - [`objects`]: perching on the objects of Fig. 4(b, c): held / slipped / not closed under the
//!   drone's weight, and the margin.
//! - [`closure`]: trigger-to-contact and trigger-to-locked times over the trigger latency,
//!   perch diameter and approach speed ranges, against the paper's "within 100 ms".
//!
//! ```no_run
//! use perching_mission::mechanism_lab::pull_test::{self, PullTestConfig};
//! let study = pull_test::run_study(&PullTestConfig::default(), false)?;
//! println!("operational range {:?} m", study.operational_range);
//! # Ok::<(), perching_mission::Error>(())
//! ```
//!
//! **The test rig.** Every experiment moves one rigid body, the airframe reduced to a point mass
//! (the drone's 2.7 kg) at the mechanism's mount point, with its attitude held (a test stand
//! guides it; the joint's torsion spring then carries no load). The forces on it are the
//! mechanism's wrench ([`perch_model::Mechanism::step`]: impact contact and post-capture joint)
//! plus the experiment's own (a force gauge's string, or gravity and the rotors' thrust).
//! Integration: semi-implicit Euler at [`RIG_STEP`], the mechanism's wrench from the previous
//! step's end (that is what `step` returns). Frames: world z up, the perch along world y through
//! the origin, the body below it; positions are the mount point's, relative to the perch axis.

pub mod closure;
pub mod fit;
pub mod objects;
pub mod plot;
pub mod pull_test;

use nalgebra::{UnitQuaternion, Vector3};
use perch_model::{
    GripCapacity, Mechanism, MechanismParams, Perch, PinchCapstan, RelativeKinematics,
};
use quad_dynamics::SplitMix64;

use crate::error::{Error, Result};

/// The rig's integration step \[s\]. The stiffest loop is the mount point on the Kelvin–Voigt
/// contact (2·10⁴ N/m on 2.7 kg, ω ≈ 86 rad/s) or between the joint and the gauge string
/// (2.5·10⁴ N/m, ω ≈ 96 rad/s): ω·h ≈ 0.02.
pub const RIG_STEP: f64 = 2.0e-4;

/// The reference friction coefficient of the strips' silicone on the paper's wooden specimens
/// \[est\]: the capacity model's β = μθ₀ = 0.8π is calibrated on them (the pull test is on
/// wood), so another material scales β by μ / [`WOOD_FRICTION`]. Silicone rubber on dry planed
/// wood: 0.5 \[est\] (handbook rubber-on-wood values span about 0.4–0.8); only the ratios to this
/// value enter the results.
pub const WOOD_FRICTION: f64 = 0.5;

/// The point-mass body of the rig: mount-point position (relative to the perch axis) and velocity,
/// world frame; attitude held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigBody {
    /// Moving mass \[kg\].
    pub mass: f64,
    /// Mount-point position relative to the perch axis \[m\].
    pub position: Vector3<f64>,
    /// Mount-point velocity \[m/s\].
    pub velocity: Vector3<f64>,
    /// Attitude (body to world), held fixed.
    pub attitude: UnitQuaternion<f64>,
}

impl RigBody {
    /// A body of `mass` at rest, level, with its mount point `gap` below the surface of `perch`
    /// (a horizontal bar along y through the origin), rotated by `misalignment` \[rad\] about the
    /// world z axis (the angle between the strips' hinge and the perch axis).
    #[must_use]
    pub fn below(mass: f64, perch: &Perch<f64>, gap: f64, misalignment: f64) -> Self {
        RigBody {
            mass,
            position: Vector3::new(0.0, 0.0, -(0.5 * perch.diameter() + gap)),
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), misalignment),
        }
    }

    /// The kinematics the mechanism needs.
    #[must_use]
    pub fn kinematics(&self, perch: Perch<f64>) -> RelativeKinematics<f64> {
        RelativeKinematics {
            perch,
            position: self.position,
            velocity: self.velocity,
            attitude: self.attitude,
            angular_velocity: Vector3::zeros(),
        }
    }

    /// One semi-implicit Euler step under the total force `force` \[N\].
    pub fn advance(&mut self, force: &Vector3<f64>, dt: f64) {
        self.velocity += force * (dt / self.mass);
        self.position += self.velocity * dt;
    }

    /// Gap between the mount point and the perch surface \[m\] (negative when pressed in).
    #[must_use]
    pub fn gap(&self, perch: &Perch<f64>) -> f64 {
        let axis = perch.axis();
        let radial = self.position - axis.as_ref() * axis.dot(&self.position);
        radial.norm() - 0.5 * perch.diameter()
    }
}

/// The paper's capacity model with the capstan exponent scaled for a friction coefficient `mu`:
/// β = 0.8π · μ / [`WOOD_FRICTION`], same d₀ and F_s (the pinch, set by the strips' elasticity,
/// does not depend on friction; the capstan gain e^{μθ} − 1 does).
///
/// # Errors
/// A non-positive or non-finite `mu`.
pub fn capacity_for_friction(mu: f64) -> Result<PinchCapstan<f64>> {
    if !(mu.is_finite() && mu > 0.0) {
        return Err(Error::field("friction", mu, "(0, ∞)"));
    }
    let paper = PinchCapstan::<f64>::paper();
    PinchCapstan::new(
        paper.stall_force(),
        paper.coil_diameter(),
        paper.beta() * mu / WOOD_FRICTION,
    )
    .map_err(|e| Error::model("grip capacity", e))
}

/// The paper's mechanism with `params` and the capacity for friction `mu`.
///
/// # Errors
/// Invalid parameters or friction.
pub fn mechanism_for(
    params: &MechanismParams,
    mu: f64,
) -> Result<Mechanism<f64, PinchCapstan<f64>>> {
    let capacity = capacity_for_friction(mu)?;
    Mechanism::new(params, capacity).map_err(|e| Error::model("mechanism", e))
}

/// The static capacity F(d) \[N\] of the paper's model on a perch of `diameter` \[m\] at friction
/// `mu` (0 when the friction is invalid).
#[must_use]
pub fn static_capacity(diameter: f64, mu: f64) -> f64 {
    capacity_for_friction(mu).map_or(0.0, |c| c.capacity(diameter))
}

/// A generator for item `index` of an experiment seeded with `seed`: independent of the order
/// and the thread in which items run, so that results are byte-identical for the same seed.
#[must_use]
pub fn item_rng(seed: u64, stream: u64, index: u64) -> SplitMix64 {
    let mut mix = SplitMix64::new(seed ^ stream.wrapping_mul(0xA076_1D64_78BD_642F));
    let base = mix.next_u64();
    SplitMix64::new(base ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// Uniform in (lo, hi).
pub fn uniform_in(rng: &mut SplitMix64, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.uniform::<f64>()
}

/// A progress bar when `show` (and the work is long enough to want one), else a hidden one.
#[must_use]
pub fn progress(len: u64, show: bool, what: &str) -> indicatif::ProgressBar {
    crate::study::progress_bar(
        len,
        show,
        &format!("{{bar:40}} {{pos}}/{{len}} {what}, eta {{eta}}"),
    )
}

/// Mean and sample standard deviation (0 for fewer than two values).
#[must_use]
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (0.0, 0.0);
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (mean, 0.0);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// The `q`-quantile (0–1) of `sorted` values by linear interpolation (0 when empty).
#[must_use]
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let i = pos.floor() as usize;
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + (sorted[j] - sorted[i]) * (pos - i as f64)
}
