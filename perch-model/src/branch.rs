//! A branch as a perch: a round wooden cantilever, its closed-form beam figures (f64,
//! construction time) and their ranges.
//!
//! The branch is clamped at the trunk and free at the grip, a distance `length` L away. Its tip,
//! as the grip sees it, follows the Euler–Bernoulli cantilever: a tip load P and a tip moment M
//! give the deflection and slope
//!
//! ```text
//! δ = P L³/3EI + M L²/2EI,      θ = P L²/2EI + M L/EI,      I = π d⁴/64,
//! ```
//!
//! in each of the two bending planes, the twist T L/GJ (J = π d⁴/32) about the branch's axis,
//! and the lumped tip mass 33/140 of the free length's mass (the Rayleigh mass of the static
//! deflection shape). Values and provenance after `vehicle-perch-mission.md`, "The perch as a
//! body".

use num_traits::Float;

use crate::checks::{finite, non_negative, within};
use crate::error::Error;

/// A round branch as a perch, clamped at the trunk (plain data, SI units; validated by
/// [`Branch::validate`] and by every constructor that takes it).
///
/// The ranges quoted are validation limits, chosen wide enough for any branch a 2.7 kg drone
/// perches on and narrow enough that every derived coefficient is representable in `f32`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Branch {
    /// Diameter d at the grip \[m\], in \[0.005, 0.5\]. The paper's branches: 35–85 mm.
    pub diameter: f64,
    /// Free length L from the trunk (the clamp) to the grip \[m\], in \[0.05, 20\].
    pub length: f64,
    /// Young's modulus E along the grain \[Pa\], in \[1e8, 1e12\]. 10 GPa \[est\] (green
    /// hardwood 8–12 GPa).
    pub youngs_modulus: f64,
    /// Shear modulus G \[Pa\], in \[1e7, 1e12\]. 0.7 GPa \[est\].
    pub shear_modulus: f64,
    /// Density ρ \[kg/m³\], in \[100, 2e4\]. 800 \[est\].
    pub density: f64,
    /// Damping ratio ζ of the tip's bending and torsion modes \[-\], in \[0, 1\]. 0.05 \[est\]
    /// (0.02–0.1).
    pub damping_ratio: f64,
}

/// The lumped tip mass of a cantilever as a fraction of its free length's mass, 33/140.
pub const TIP_MASS_FRACTION: f64 = 33.0 / 140.0;

/// The lumped polar inertia of the twisting branch at its tip as a fraction of the free
/// length's polar inertia about its axis, 1/3 (the Rayleigh inertia of a linear twist).
pub const TIP_POLAR_INERTIA_FRACTION: f64 = 1.0 / 3.0;

impl Branch {
    /// A green-hardwood branch of `diameter` \[m\] and free `length` \[m\] with the spec's
    /// material defaults: E = 10 GPa, G = 0.7 GPa, ρ = 800 kg/m³, ζ = 0.05 (all \[est\]).
    /// Not validated here ([`Branch::validate`]).
    pub fn wooden(diameter: f64, length: f64) -> Self {
        Self {
            diameter,
            length,
            youngs_modulus: 10.0e9,
            shear_modulus: 0.7e9,
            density: 800.0,
            damping_ratio: 0.05,
        }
    }

    /// Checks every field against its range.
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`] naming the first offending field
    /// (`branch_diameter`, `branch_length`, `youngs_modulus`, `shear_modulus`, `density`,
    /// `damping_ratio`).
    pub fn validate(&self) -> Result<(), Error> {
        within(self.diameter, "branch_diameter", 0.005, 0.5)?;
        within(self.length, "branch_length", 0.05, 20.0)?;
        within(self.youngs_modulus, "youngs_modulus", 1e8, 1e12)?;
        within(self.shear_modulus, "shear_modulus", 1e7, 1e12)?;
        within(self.density, "density", 100.0, 2e4)?;
        within(self.damping_ratio, "damping_ratio", 0.0, 1.0)?;
        Ok(())
    }

    /// The branch's closed-form figures.
    ///
    /// # Errors
    /// What [`Branch::validate`] refuses.
    pub fn figures(&self) -> Result<BranchFigures, Error> {
        self.validate()?;
        let d = self.diameter;
        let l = self.length;
        let d4 = d * d * d * d;
        let second_moment = core::f64::consts::PI * d4 / 64.0;
        let polar_moment = core::f64::consts::PI * d4 / 32.0;
        let ei = self.youngs_modulus * second_moment;
        let area = core::f64::consts::PI * d * d / 4.0;
        Ok(BranchFigures {
            length: l,
            second_moment,
            flexural_rigidity: ei,
            flexibility: [
                [l * l * l / (3.0 * ei), l * l / (2.0 * ei)],
                [l * l / (2.0 * ei), l / ei],
            ],
            torsion_stiffness: self.shear_modulus * polar_moment / l,
            tip_mass: TIP_MASS_FRACTION * self.density * area * l,
            tip_polar_inertia: TIP_POLAR_INERTIA_FRACTION * self.density * polar_moment * l,
            damping_ratio: self.damping_ratio,
        })
    }
}

/// The closed-form figures of a validated [`Branch`] (f64; see the module docs for the
/// formulas). Every value is finite and positive (the damping ratio may be 0).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BranchFigures {
    length: f64,
    second_moment: f64,
    flexural_rigidity: f64,
    flexibility: [[f64; 2]; 2],
    torsion_stiffness: f64,
    tip_mass: f64,
    tip_polar_inertia: f64,
    damping_ratio: f64,
}

impl BranchFigures {
    /// Second moment of area I = π d⁴/64 \[m⁴\].
    pub fn second_moment(&self) -> f64 {
        self.second_moment
    }

    /// Flexural rigidity E·I \[N·m²\].
    pub fn flexural_rigidity(&self) -> f64 {
        self.flexural_rigidity
    }

    /// The tip flexibility matrix in one bending plane \[m/N, 1/N = m/(N·m), 1/(N·m)\]: maps
    /// the tip load P \[N\] and moment M \[N·m\] (the moment turning the tip toward the load's
    /// direction positive) to the tip deflection δ \[m\] and slope θ \[rad\]:
    /// `[[L³/3EI, L²/2EI], [L²/2EI, L/EI]]`. The same in both planes (a round section).
    pub fn flexibility(&self) -> [[f64; 2]; 2] {
        self.flexibility
    }

    /// The tip stiffness matrix, the inverse of [`flexibility`](Self::flexibility) (computed
    /// by inverting it): `EI/L³ · [[12, −6L], [−6L, 4L²]]` \[N/m, N, N·m/rad\].
    pub fn tip_stiffness(&self) -> [[f64; 2]; 2] {
        let [[a, b], [c, d]] = self.flexibility;
        let det = a * d - b * c;
        [[d / det, -b / det], [-c / det, a / det]]
    }

    /// Bending stiffness at the tip under a load with no tip moment, k = 3EI/L³ \[N/m\] (the
    /// inverse of the flexibility's first entry).
    pub fn bending_stiffness(&self) -> f64 {
        1.0 / self.flexibility[0][0]
    }

    /// Torsional stiffness about the branch's axis at the tip, GJ/L \[N·m/rad\].
    pub fn torsion_stiffness(&self) -> f64 {
        self.torsion_stiffness
    }

    /// Lumped tip mass m_eff = 33/140 · ρ (π d²/4) L \[kg\].
    pub fn tip_mass(&self) -> f64 {
        self.tip_mass
    }

    /// Lumped polar inertia of the tip about the branch's axis, 1/3 · ρ (π d⁴/32) L \[kg·m²\]
    /// \[est\] (the branch's own twist, for the tip's torsion mode).
    pub fn tip_polar_inertia(&self) -> f64 {
        self.tip_polar_inertia
    }

    /// Damping ratio ζ of the tip's modes \[-\].
    pub fn damping_ratio(&self) -> f64 {
        self.damping_ratio
    }

    /// Free length L \[m\].
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Natural frequency of the bare tip's bending mode, √(k/m_eff)/2π \[Hz\].
    pub fn natural_frequency(&self) -> f64 {
        Float::sqrt(self.bending_stiffness() / self.tip_mass) / (2.0 * core::f64::consts::PI)
    }

    /// Natural frequency of the bending mode with `attached_mass` \[kg\] rigidly on the tip,
    /// √(k/(m_eff + m))/2π \[Hz\] (the drone hanging from the grip: 2.7 kg).
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::Negative`]`("attached_mass")`.
    pub fn natural_frequency_with(&self, attached_mass: f64) -> Result<f64, Error> {
        non_negative(attached_mass, "attached_mass")?;
        let f = Float::sqrt(self.bending_stiffness() / (self.tip_mass + attached_mass))
            / (2.0 * core::f64::consts::PI);
        Ok(f)
    }

    /// Static tip deflection (sag) under a tip `load` \[N\] with no tip moment, P/k \[m\].
    ///
    /// # Errors
    /// [`Error::NonFinite`]`("load")`.
    pub fn sag(&self, load: f64) -> Result<f64, Error> {
        Ok(self.flexibility[0][0] * finite(load, "load")?)
    }

    /// Static tip slope under a tip `load` \[N\] with no tip moment, P L²/2EI \[rad\].
    ///
    /// # Errors
    /// [`Error::NonFinite`]`("load")`.
    pub fn tip_slope(&self, load: f64) -> Result<f64, Error> {
        Ok(self.flexibility[1][0] * finite(load, "load")?)
    }

    /// The tip's static deflection and slope `(δ, θ)` under a tip `load` \[N\] and `moment`
    /// \[N·m\]: the flexibility matrix applied to `(P, M)`.
    ///
    /// # Errors
    /// [`Error::NonFinite`]`("load")`/`("moment")`.
    pub fn static_tip(&self, load: f64, moment: f64) -> Result<(f64, f64), Error> {
        let p = finite(load, "load")?;
        let m = finite(moment, "moment")?;
        let [[a, b], [c, d]] = self.flexibility;
        Ok((a * p + b * m, c * p + d * m))
    }

    /// Damping of the bending mode, 2ζ√(k·m_eff) \[N·s/m\].
    pub fn bending_damping(&self) -> f64 {
        2.0 * self.damping_ratio * Float::sqrt(self.bending_stiffness() * self.tip_mass)
    }

    /// Damping of the torsion mode, 2ζ√(GJ/L · J_tip) \[N·m·s/rad\].
    pub fn torsion_damping(&self) -> f64 {
        2.0 * self.damping_ratio * Float::sqrt(self.torsion_stiffness * self.tip_polar_inertia)
    }

    /// Natural angular frequency of the bare tip's torsion mode, √(GJ/L / J_tip) \[rad/s\]: the
    /// fastest mode of the tip body (a fixed-step RK4 integration needs a step well below
    /// 2.8 divided by it).
    pub fn torsion_angular_frequency(&self) -> f64 {
        Float::sqrt(self.torsion_stiffness / self.tip_polar_inertia)
    }
}
