//! Perch materials and their friction against the mechanism's silicone-coated strips.
//!
//! | material | μ | provenance |
//! |---|---|---|
//! | wood (bark or dry branch) | 0.6 | \[est\] the spec's "μ ≈ 0.6 silicone on wood/steel" |
//! | steel pipe (construction, painted or galvanised) | 0.6 | \[est\] the spec's value for steel |
//! | steel wire rope | 0.5 | \[est\] steel, on the strands' crowns only (the grooves between strands are not modelled) |
//! | PVC pipe | 0.5 | \[est\] a smooth polymer, lower than steel |
//! | aluminium tube | 0.55 | \[est\] between PVC and steel |
//!
//! Every value is an estimate to be replaced by bench data (silicone rubber's dry friction
//! depends strongly on its hardness, the load and cleanliness, from ≈ 0.3 to above 1). The
//! friction coefficient enters the contact's tangential friction and the grip's slip torque
//! μ·F(d)·d/2 ([`PerchPhysics`](crate::PerchPhysics)); the capacity model F(d) itself is not
//! rescaled by it (its capstan exponent β was calibrated on the paper's wooden specimens).

use crate::checks::finite;
use crate::error::Error;

/// A perch's material, for its friction against the silicone-coated strips.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Material {
    /// Wood: bark or a dry branch. μ = 0.6 \[est\].
    Wood,
    /// Construction steel pipe (the paper's rigid perch). μ = 0.6 \[est\].
    SteelPipe,
    /// Steel wire rope. μ = 0.5 \[est\].
    SteelWireRope,
    /// PVC pipe. μ = 0.5 \[est\].
    Pvc,
    /// Aluminium tube. μ = 0.55 \[est\].
    Aluminium,
    /// Another material, with its friction coefficient μ against the strips \[-\], in \[0, 2\].
    Custom(f64),
}

impl Material {
    /// Every tabulated material (without [`Material::Custom`]).
    pub const TABLE: [Material; 5] = [
        Material::Wood,
        Material::SteelPipe,
        Material::SteelWireRope,
        Material::Pvc,
        Material::Aluminium,
    ];

    /// The friction coefficient μ against the silicone-coated strips \[-\].
    pub fn friction(self) -> f64 {
        match self {
            Material::Wood | Material::SteelPipe => 0.6,
            Material::SteelWireRope | Material::Pvc => 0.5,
            Material::Aluminium => 0.55,
            Material::Custom(mu) => mu,
        }
    }

    /// Where the friction coefficient comes from.
    pub fn provenance(self) -> &'static str {
        match self {
            Material::Wood | Material::SteelPipe => {
                "[est] vehicle-perch-mission.md: silicone on wood/steel"
            }
            Material::SteelWireRope => "[est] steel on the strands' crowns; grooves not modelled",
            Material::Pvc => "[est] smooth polymer, below steel",
            Material::Aluminium => "[est] between PVC and steel",
            Material::Custom(_) => "given",
        }
    }

    /// Refuses a custom friction coefficient outside \[0, 2\].
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::OutOfRange`]`("friction")`.
    pub fn validate(self) -> Result<(), Error> {
        let mu = finite(self.friction(), "friction")?;
        if (0.0..=2.0).contains(&mu) {
            Ok(())
        } else {
            Err(Error::OutOfRange("friction"))
        }
    }
}
