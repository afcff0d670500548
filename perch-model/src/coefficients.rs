//! The mechanism's parameters converted once to `T`, with the derived coefficients, and the
//! check that `T` can carry them.

use nalgebra::{RealField, Unit, Vector3};
use num_traits::Float;

use crate::checks::{coefficient_in_range, conv, direction_and_length, float_limits, normal};
use crate::error::Error;
use crate::laws::JointGains;
use crate::params::{MechanismParams, contact_damping_ratio};

/// Parameters converted to `T`, with the derived coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Coeffs<T: RealField + Copy> {
    pub(crate) weight: T,
    pub(crate) latency: T,
    pub(crate) wn: T,
    pub(crate) zeta: T,
    pub(crate) coil_diameter: T,
    pub(crate) pinch_time: T,
    pub(crate) reach: T,
    pub(crate) cos_misalignment: T,
    pub(crate) mount: Vector3<T>,
    pub(crate) hinge: Unit<Vector3<T>>,
    pub(crate) net_strip_torque: T,
    pub(crate) reaction_time: T,
    pub(crate) contact_stiffness: T,
    pub(crate) contact_damping: T,
    pub(crate) joint: JointGains<T>,
    pub(crate) reel_time: T,
    pub(crate) closure_substep: T,
}

impl<T: RealField + Copy> Coeffs<T> {
    pub(crate) fn from_params(p: &MechanismParams) -> Self {
        let zeta_c = contact_damping_ratio(p.restitution);
        let contact_damping = 2.0 * zeta_c * Float::sqrt(p.contact_stiffness * p.drone_mass);
        // `validate` refused a non-finite and the zero axis.
        let (h, _) = direction_and_length(&Vector3::from(p.strip_hinge_axis));
        let hinge = Vector3::new(conv(h.x), conv(h.y), conv(h.z));
        let [mx, my, mz] = p.mount_point;
        Coeffs {
            weight: conv(p.weight()),
            latency: conv(p.trigger_latency),
            wn: conv(p.closure_natural_frequency),
            zeta: conv(p.closure_damping),
            coil_diameter: conv(p.coil_diameter),
            pinch_time: conv(p.pinch_time),
            reach: conv(p.capture_reach),
            cos_misalignment: conv(Float::cos(p.max_misalignment)),
            mount: Vector3::new(conv(mx), conv(my), conv(mz)),
            hinge: Unit::new_unchecked(hinge),
            net_strip_torque: conv(p.strip_asymmetry * p.strip_torque),
            reaction_time: conv(p.strip_reaction_time),
            contact_stiffness: conv(p.contact_stiffness),
            contact_damping: conv(contact_damping),
            joint: JointGains {
                stiffness: conv(p.joint_stiffness),
                damping: conv(p.joint_damping),
                torsion_stiffness: conv(p.joint_torsion_stiffness),
                torsion_damping: conv(p.joint_torsion_damping),
                clamp_stiffness: conv(p.joint_clamp_stiffness),
                clamp_damping: conv(p.joint_clamp_damping),
            },
            reel_time: conv(p.reel_time()),
            closure_substep: conv(0.05 / p.closure_natural_frequency),
        }
    }

    /// Every coefficient finite and usable in `T`, and the largest forces of the stated
    /// kinematic ranges finite with margin (a stiffness of 1e39 does not fit an `f32`).
    pub(crate) fn check_representable(&self) -> Result<(), Error> {
        let k = self;
        let (t_max, _) = float_limits::<T>();
        let margin: T = conv(t_max / 1e3);
        let named = [
            ("contact_stiffness", k.contact_stiffness),
            ("restitution", k.contact_damping),
            ("joint_stiffness", k.joint.stiffness),
            ("joint_damping", k.joint.damping),
            ("joint_torsion_stiffness", k.joint.torsion_stiffness),
            ("joint_torsion_damping", k.joint.torsion_damping),
            ("joint_clamp_stiffness", k.joint.clamp_stiffness),
            ("joint_clamp_damping", k.joint.clamp_damping),
        ];
        for (name, v) in named {
            // The parameters are finite and positive in f64 (validated before): a coefficient
            // that is infinite here is one `T` cannot hold, which is a range error.
            coefficient_in_range(v, name).map_err(|_| Error::OutOfRange(name))?;
        }
        let positive = [
            ("closure_natural_frequency", k.wn),
            ("closure_natural_frequency", k.closure_substep),
            ("pinch_time", k.pinch_time),
            ("strip_reaction_time", k.reaction_time),
            ("reel_time", k.reel_time),
            ("drone_mass", k.weight),
            ("coil_diameter", k.coil_diameter),
        ];
        for (name, v) in positive {
            normal(v, name)?;
        }
        let others = [
            ("trigger_latency", k.latency),
            ("capture_reach", k.reach),
            ("strip_torque", k.net_strip_torque),
        ];
        for (name, v) in others {
            if !(v.is_finite() && v.abs() <= margin) {
                return Err(Error::OutOfRange(name));
            }
        }
        // (The hinge is a unit vector by construction, in any `T`.)
        if !k
            .mount
            .iter()
            .all(|x| x.abs() <= conv(crate::MAX_KINEMATIC))
        {
            return Err(Error::OutOfRange("mount_point"));
        }
        Ok(())
    }
}
