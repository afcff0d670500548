//! The choice of physics for the contact, the capture and the grip: the idealised model (the
//! default, what [`Mechanism::new`](crate::Mechanism::new) builds) or the physical one,
//! chosen with [`Mechanism::with_physics`](crate::Mechanism::with_physics) or
//! [`Mechanism::physical`](crate::Mechanism::physical).

use nalgebra::RealField;

use crate::checks::{conv, finite};
use crate::contact::{ContactGains, HuntCrossley};
use crate::error::Error;
use crate::grip::{SlipGains, SlippingGrip};
use crate::materials::Material;

/// The impact contact's law.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ContactLaw {
    /// A Kelvin–Voigt spring–damper (`contact_stiffness` and the damping solved from
    /// `restitution` in [`MechanismParams`](crate::MechanismParams)), without friction; its force
    /// jumps to c·v at touch.
    KelvinVoigt,
    /// Hunt–Crossley with regularised Coulomb friction ([`crate::contact`]); its friction
    /// coefficient is the perch material's.
    HuntCrossley(HuntCrossley),
}

/// Where and from how far the strips capture the perch.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum CaptureRule {
    /// Capture with the surface gap up to
    /// [`MechanismParams::capture_reach`](crate::MechanismParams::capture_reach) (3 cm), the grip
    /// anchored at `max(r, d/2)` from the axis (where the mount point is when it is outside the
    /// surface: in mid-air).
    AtMount,
    /// The strips reach the perch only from close by: capture needs the gap between the mount
    /// point and the perch surface within `reach` \[m\] (in \[0.002, 0.010\]; 5 mm \[est\]) when the
    /// closing strips arrive (otherwise they close on air: `FreeClosed`, a missed perch), and
    /// the anchor is on the surface, d/2 from the axis (the strips pull the base onto it).
    OnSurface {
        /// The reach g_max \[m\].
        reach: f64,
    },
}

/// The held grip's joint about the perch.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum GripJoint {
    /// A torsion spring–damper about the perch axis and the clamp about the normal
    /// axes ([`MechanismParams`](crate::MechanismParams)' `joint_torsion_*`, `joint_clamp_*`).
    Clamp,
    /// The grip that slips about the perch beyond μ·F(d)·d/2 ([`crate::grip`]).
    Slipping(SlippingGrip),
}

/// The physics of the contact, the capture and the grip (plain data; validated by
/// [`PerchPhysics::validate`] and by [`Mechanism::with_physics`](crate::Mechanism::with_physics)).
///
/// [`PerchPhysics::idealised`] is the model [`Mechanism::new`](crate::Mechanism::new) and
/// [`Mechanism::paper`](crate::Mechanism::paper) build; [`PerchPhysics::physical`] is the
/// model of `vehicle-perch-mission.md` ("The perch as a body, the contact and the grip"),
/// which the perching mission flies.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PerchPhysics {
    /// The impact contact.
    pub contact: ContactLaw,
    /// The capture's reach and anchor.
    pub capture: CaptureRule,
    /// The joint about the perch.
    pub grip: GripJoint,
    /// The perch's material (its friction against the strips).
    pub material: Material,
}

/// The spec's default capture reach g_max, 5 mm \[est\].
pub const DEFAULT_CAPTURE_REACH: f64 = 0.005;

impl PerchPhysics {
    /// The idealised model: Kelvin–Voigt contact without friction, capture at the mount within
    /// `MechanismParams::capture_reach`, clamp joint (the material is not used).
    pub fn idealised() -> Self {
        Self {
            contact: ContactLaw::KelvinVoigt,
            capture: CaptureRule::AtMount,
            grip: GripJoint::Clamp,
            material: Material::SteelPipe,
        }
    }

    /// The physical model on a perch of `material`: [`HuntCrossley::paper`],
    /// capture on the surface within [`DEFAULT_CAPTURE_REACH`], [`SlippingGrip::paper`].
    pub fn physical(material: Material) -> Self {
        Self {
            contact: ContactLaw::HuntCrossley(HuntCrossley::paper()),
            capture: CaptureRule::OnSurface {
                reach: DEFAULT_CAPTURE_REACH,
            },
            grip: GripJoint::Slipping(SlippingGrip::paper()),
            material,
        }
    }

    /// Checks every part.
    ///
    /// # Errors
    /// What [`HuntCrossley::validate`], [`SlippingGrip::validate`] and [`Material::validate`]
    /// refuse; [`Error::NonFinite`] or [`Error::OutOfRange`]`("capture_reach")` for a reach
    /// outside \[0.002, 0.010\] m.
    pub fn validate(&self) -> Result<(), Error> {
        if let ContactLaw::HuntCrossley(hc) = self.contact {
            hc.validate()?;
        }
        if let CaptureRule::OnSurface { reach } = self.capture
            && !(finite(reach, "capture_reach")? >= 0.002 && reach <= 0.010)
        {
            return Err(Error::OutOfRange("capture_reach"));
        }
        if let GripJoint::Slipping(grip) = self.grip {
            grip.validate()?;
        }
        self.material.validate()
    }

    /// The coefficients in `T`.
    pub(crate) fn coefficients<T: RealField + Copy>(&self) -> PhysicsCoeffs<T> {
        let friction = self.material.friction();
        PhysicsCoeffs {
            contact: match self.contact {
                ContactLaw::KelvinVoigt => None,
                ContactLaw::HuntCrossley(hc) => Some(hc.gains(friction)),
            },
            surface_reach: match self.capture {
                CaptureRule::AtMount => None,
                CaptureRule::OnSurface { reach } => Some(conv(reach)),
            },
            slip: match self.grip {
                GripJoint::Clamp => None,
                GripJoint::Slipping(grip) => Some(grip.gains()),
            },
            friction: conv(friction),
        }
    }
}

impl Default for PerchPhysics {
    fn default() -> Self {
        Self::idealised()
    }
}

/// [`PerchPhysics`] in `T`: `None` is the idealised model's law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PhysicsCoeffs<T: RealField + Copy> {
    pub(crate) contact: Option<ContactGains<T>>,
    pub(crate) surface_reach: Option<T>,
    pub(crate) slip: Option<SlipGains<T>>,
    pub(crate) friction: T,
}
