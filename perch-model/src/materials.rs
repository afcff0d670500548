//! Perch materials and their friction against the mechanism's silicone-coated strips.
//!
//! One friction coefficient μ per material serves the three places friction enters
//! ([`PerchPhysics`](crate::PerchPhysics)): the contact's tangential friction, the grip's slip
//! torque μ·F(d)·d/2 about the perch axis, and the grip capacity F(d) itself, whose capstan
//! exponent β = μθ₀ scales with μ ([`Material::capacity`]: β = 0.8π · μ/μ_ref, the pinch F_s
//! and d₀ unchanged, μ_ref = [`REFERENCE_FRICTION`] the paper's planed wooden specimens the
//! capacity was calibrated on).
//!
//! | material | μ | range | provenance |
//! |---|---|---|---|
//! | wood, bark (a branch) | 0.60 | 0.5–0.8 | \[est\] rubber on dry wood \[1, 2\]; the spec's "μ ≈ 0.6 silicone on wood" |
//! | planed wood (the pull-test specimens) | 0.50 | 0.4–0.8 | \[est\] the reference μ_ref \[2\] |
//! | construction steel pipe (galvanised) | 0.45 | 0.4–0.6 | \[est\] rubber on dry steel \[1, 2\] |
//! | steel wire rope (lubricated strands) | 0.35 | 0.25–0.45 | \[est\] rubber on oiled steel \[2\]; grooves not modelled |
//! | PVC pipe | 0.40 | 0.3–0.5 | \[est\] rubber on smooth polymer \[2\] |
//! | aluminium tube | 0.45 | 0.4–0.6 | \[est\] rubber on dry metal \[2\] |
//! | cardboard tube | 0.55 | 0.5–0.7 | \[est\] rubber on paper board \[2\] |
//! | PTFE | 0.15 | 0.1–0.2 | \[est\] rubber on PTFE \[2\] |
//!
//! \[1\] `vehicle-perch-mission.md`, "The perch as a body" (μ ≈ 0.6 silicone on wood/steel,
//! itself an estimate). \[2\] General handbook tables of dry rubber-on-X friction (for example
//! the Engineering ToolBox table "Friction and Friction Coefficients"); none is specific to
//! silicone rubber on these surfaces, so every value is marked \[est\]: silicone's dry friction
//! depends strongly on its hardness, the contact pressure and cleanliness (≈ 0.3 to above 1),
//! and bench data should replace the table. The mission's objects study
//! (`examples/src/mechanism_lab/objects.rs`) uses the same values.

use nalgebra::RealField;

use crate::capacity::PinchCapstan;
use crate::checks::finite;
use crate::error::Error;

/// The friction coefficient the paper's capacity model was calibrated with: silicone on the
/// planed wooden pull-test specimens, 0.5 \[est\].
pub const REFERENCE_FRICTION: f64 = 0.5;

/// A perch's material, for its friction against the silicone-coated strips.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Material {
    /// Wood with its bark: a branch. μ = 0.60 \[est\].
    Wood,
    /// Planed wood (the paper's pull-test specimens): the reference, μ = 0.50 \[est\].
    PlanedWood,
    /// Construction steel pipe, galvanised (the paper's rigid perch). μ = 0.45 \[est\].
    SteelPipe,
    /// Steel wire rope, lubricated strands. μ = 0.35 \[est\].
    SteelWireRope,
    /// PVC pipe. μ = 0.40 \[est\].
    Pvc,
    /// Aluminium tube. μ = 0.45 \[est\].
    Aluminium,
    /// Cardboard tube. μ = 0.55 \[est\].
    Cardboard,
    /// PTFE rod. μ = 0.15 \[est\].
    Ptfe,
    /// Another material, with its friction coefficient μ against the strips \[-\], in
    /// (0, 2\].
    Custom(f64),
}

impl Material {
    /// Every tabulated material (without [`Material::Custom`]).
    pub const TABLE: [Material; 8] = [
        Material::Wood,
        Material::PlanedWood,
        Material::SteelPipe,
        Material::SteelWireRope,
        Material::Pvc,
        Material::Aluminium,
        Material::Cardboard,
        Material::Ptfe,
    ];

    /// The friction coefficient μ against the silicone-coated strips \[-\].
    pub fn friction(self) -> f64 {
        self.entry().0
    }

    /// The range the estimate comes from, `(low, high)` \[-\] (a custom μ: `(μ, μ)`).
    pub fn friction_range(self) -> (f64, f64) {
        let (_, lo, hi, _) = self.entry();
        (lo, hi)
    }

    /// Where the friction coefficient comes from (see the [module docs](self) for \[1\], \[2\]).
    pub fn provenance(self) -> &'static str {
        self.entry().3
    }

    /// μ, its range and its provenance.
    fn entry(self) -> (f64, f64, f64, &'static str) {
        match self {
            Material::Wood => (0.60, 0.5, 0.8, "[est] rubber on dry bark [1, 2]"),
            Material::PlanedWood => (0.50, 0.4, 0.8, "[est] planed wood, the reference [2]"),
            Material::SteelPipe => (
                0.45,
                0.4,
                0.6,
                "[est] rubber on dry galvanised steel [1, 2]",
            ),
            Material::SteelWireRope => (
                0.35,
                0.25,
                0.45,
                "[est] rubber on lubricated steel wire [2]; grooves not modelled",
            ),
            Material::Pvc => (0.40, 0.3, 0.5, "[est] rubber on smooth PVC [2]"),
            Material::Aluminium => (0.45, 0.4, 0.6, "[est] rubber on dry aluminium [2]"),
            Material::Cardboard => (0.55, 0.5, 0.7, "[est] rubber on dry cardboard [2]"),
            Material::Ptfe => (0.15, 0.1, 0.2, "[est] rubber on PTFE [2]"),
            Material::Custom(mu) => (mu, mu, mu, "given"),
        }
    }

    /// The factor μ/μ_ref by which the material scales the capstan exponent β of the capacity
    /// model \[-\].
    pub fn capacity_scale(self) -> f64 {
        self.friction() / REFERENCE_FRICTION
    }

    /// The paper's pinch × capstan capacity on this material: β = 0.8π · μ/μ_ref, F_s and d₀
    /// of [`PinchCapstan::paper`] (the pinch, set by the strips' elasticity, does not depend
    /// on friction). [`Material::PlanedWood`] gives [`PinchCapstan::paper`] itself.
    ///
    /// # Errors
    /// What [`Material::validate`] refuses.
    pub fn capacity<T: RealField + Copy>(self) -> Result<PinchCapstan<T>, Error> {
        self.validate()?;
        let paper = PinchCapstan::<f64>::paper();
        PinchCapstan::new(
            paper.stall_force(),
            paper.coil_diameter(),
            paper.beta() * self.capacity_scale(),
        )
    }

    /// Refuses a custom friction coefficient outside (0, 2\].
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`]`("friction")`.
    pub fn validate(self) -> Result<(), Error> {
        let mu = finite(self.friction(), "friction")?;
        if mu > 0.0 && mu <= 2.0 {
            Ok(())
        } else {
            Err(Error::OutOfRange("friction"))
        }
    }
}
