//! The right-hand side of the truth model: the forces and torques on the rigid body and
//! its rotors for one state, and the integration vector it is written in.

use nalgebra::{Quaternion, RealField, SVector, UnitQuaternion, Vector3, Vector4, convert};

use super::Quadrotor;
use crate::integrator::Integrable;
use crate::params::ParasiticDragLaw;
use crate::state::{Frame, RigidBodyState, Wrench};

/// Integration vector: p, v, q (coords i, j, k, w), ω, rotor speeds, energy.
#[derive(Clone, Copy)]
pub(super) struct X<T: RealField + Copy> {
    pub(super) p: Vector3<T>,
    pub(super) v: Vector3<T>,
    pub(super) q: Vector4<T>,
    pub(super) w: Vector3<T>,
    pub(super) r: SVector<T, 4>,
    pub(super) e: T,
}

impl<T: RealField + Copy> Integrable<T> for X<T> {
    fn axpy(&self, h: T, k: &Self) -> Self {
        Self {
            p: self.p + k.p * h,
            v: self.v + k.v * h,
            q: self.q + k.q * h,
            w: self.w + k.w * h,
            r: self.r + k.r * h,
            e: self.e + k.e * h,
        }
    }
}

impl<T: RealField + Copy> Quadrotor<T> {
    /// The state's time derivative for the rotor command `cmd`, the external `load`
    /// (already validated, or used as given by `accelerations`) and the wind.
    ///
    /// The load stays in the frame it was given in (rather than split into a world and a body
    /// part, one of them zero), so each RK4 stage rotates only what is in world axes: a
    /// body-frame load costs no rotation at all. Adding the zero part would not change a bit
    /// of the result (`x + 0 = x` for every `x` but `−0`, whose sign washes out in the next
    /// sum), so the split form and this one integrate to the same states.
    pub(super) fn derivative(
        &self,
        x: &X<T>,
        cmd: &SVector<T, 4>,
        load: &Wrench<T>,
        wind_velocity: &Vector3<T>,
    ) -> X<T> {
        let q = UnitQuaternion::new_normalize(Quaternion::from(x.q));
        let rot = q.to_rotation_matrix();
        let rm = rot.matrix();
        let rt = rm.transpose();
        // Airspeed in body axes.
        let va = rt * (x.v - wind_velocity);
        let speed_sq = x.r.component_mul(&x.r);
        let thrust = self.k_t * speed_sq.sum();
        let parasitic = match self.parasitic_law {
            ParasiticDragLaw::SpeedScaled => -self.parasitic.component_mul(&va) * va.norm(),
            ParasiticDragLaw::PerAxis => {
                -self.parasitic.component_mul(&va.abs()).component_mul(&va)
            }
        };
        // Rotor drag at each hub on the hub's own airspeed (rigid-body velocity of the hub point),
        // so that rotating the vehicle is damped and the hub forces have a moment.
        let (rotor_force, rotor_moment) = self.rotor_drag_wrench(&va, &x.w, &x.r);
        let drag = parasitic + rotor_force;
        // A world-axes load is carried in body axes (R Rᵀ F = F).
        let (ext_body, couple_body) = match load.frame {
            Frame::Body => (load.force, load.torque),
            Frame::World => (rt * load.force, rt * load.torque),
        };
        // `(0, 0, thrust) + drag + ext` and `R·f/m − (0, 0, g)` without their additions of
        // zero, each sum in the same order (the same bits).
        let f_body = Vector3::new(
            drag.x + ext_body.x,
            drag.y + ext_body.y,
            (thrust + drag.z) + ext_body.z,
        );
        let mut acc = rm * f_body * self.inv_mass;
        acc.z -= self.gravity;
        // Body torque: rotors + external couple + lever arm of the external force.
        let rotor_torque = self.mixer.torque_from_squares(&speed_sq);
        let tau = rotor_torque + rotor_moment + couple_body + load.point.cross(&ext_body);
        let w = x.w;
        let jw = self.inertia.component_mul(&w);
        let wdot = (tau - w.cross(&jw)).component_mul(&self.inv_inertia);
        let qdot = half_rate_product(&x.q, &w);
        // Rotor lag: spin-up and spin-down time constants.
        let mut rdot = SVector::<T, 4>::zeros();
        for ((d, &wi), &ci) in rdot.iter_mut().zip(x.r.iter()).zip(cmd.iter()) {
            let err = ci - wi;
            let k = if err > T::zero() {
                self.inv_tau_up
            } else {
                self.inv_tau_down
            };
            *d = err * k;
        }
        let power = self.total_power(&x.r);
        X {
            p: x.v,
            v: acc,
            q: qdot,
            w: wdot,
            r: rdot,
            e: power,
        }
    }
}

impl<T: RealField + Copy> Quadrotor<T> {
    /// Sum of the rotor drag forces (body axes) and of their moments about the centre of mass:
    /// F_i = −|ω_i| (k_d (v_h,x, v_h,y, 0) + k_z (0, 0, v_h,z)) with v_h = v_a + ω × r_i.
    fn rotor_drag_wrench(
        &self,
        airspeed: &Vector3<T>,
        body_rate: &Vector3<T>,
        rotor_speed: &SVector<T, 4>,
    ) -> (Vector3<T>, Vector3<T>) {
        let mut force = Vector3::zeros();
        let mut moment = Vector3::zeros();
        for (hub, &speed) in self.hubs.iter().zip(rotor_speed.iter()) {
            let v_hub = airspeed + body_rate.cross(hub);
            let kd = self.rotor_drag * speed.abs();
            let kz = self.rotor_inflow_drag * speed.abs();
            let f = Vector3::new(-kd * v_hub.x, -kd * v_hub.y, -kz * v_hub.z);
            force += f;
            moment += hub.cross(&f);
        }
        (force, moment)
    }
}

/// `q̇ = ½ q ⊗ (0, ω)` (coordinates i, j, k, w), written out without the four products with
/// the pure quaternion's zero real part that the general product makes; each component sums
/// its remaining terms in the general product's order, so the result has the same bits
/// (up to the sign of an exact zero).
#[inline]
fn half_rate_product<T: RealField + Copy>(q: &Vector4<T>, w: &Vector3<T>) -> Vector4<T> {
    let half = convert::<f64, T>(0.5);
    let (qi, qj, qk, qw) = (q[0], q[1], q[2], q[3]);
    Vector4::new(
        ((qw * w.x + qj * w.z) - qk * w.y) * half,
        ((qw * w.y - qi * w.z) + qk * w.x) * half,
        ((qw * w.z + qi * w.y) - qj * w.x) * half,
        ((-(qi * w.x) - qj * w.y) - qk * w.z) * half,
    )
}

pub(super) fn to_x<T: RealField + Copy>(s: &RigidBodyState<T>) -> X<T> {
    X {
        p: s.position,
        v: s.velocity,
        q: s.attitude.coords,
        w: s.body_rate,
        r: s.rotor_speed,
        e: T::zero(),
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Quaternion, Vector3, Vector4};
    use proptest::prelude::*;

    use super::half_rate_product;

    proptest! {
        /// The written-out `½ q ⊗ (0, ω)` is the general product to the last bit (`==`, which
        /// counts `−0` and `+0` as one), for attitudes off the unit sphere too (an RK4 stage's).
        #[test]
        fn the_rate_product_is_the_general_product(
            q in proptest::array::uniform4(-2.0..2.0f64),
            w in proptest::array::uniform3(-50.0..50.0f64),
        ) {
            let (q, w) = (Vector4::from(q), Vector3::from(w));
            let general = (Quaternion::from(q) * Quaternion::from_imag(w)).coords * 0.5;
            let written = half_rate_product(&q, &w);
            prop_assert_eq!(written, general);
            let single = half_rate_product(&q.cast::<f32>(), &w.cast::<f32>());
            let general = (Quaternion::from(q.cast::<f32>()) * Quaternion::from_imag(w.cast::<f32>()))
                .coords
                * 0.5;
            prop_assert_eq!(single, general);
        }
    }
}
