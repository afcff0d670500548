//! The right-hand side of the truth model: the forces and torques on the rigid body and
//! its rotors for one state, and the integration vector it is written in.

use nalgebra::{Quaternion, RealField, SVector, UnitQuaternion, Vector3, Vector4, convert};

use super::Quadrotor;
use crate::integrator::Integrable;
use crate::params::ParasiticDragLaw;
use crate::state::{Frame, RigidBodyState, Wrench};

/// Validated external load, split by where each part enters.
#[derive(Clone, Copy)]
pub(super) struct Load<T: RealField + Copy> {
    pub(super) force_world: Vector3<T>,
    pub(super) force_body: Vector3<T>,
    /// Couple in world axes (rotated per stage).
    pub(super) torque_world: Vector3<T>,
    /// Couple in body axes.
    pub(super) torque_body: Vector3<T>,
    pub(super) point: Vector3<T>,
}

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
    pub(super) fn derivative(
        &self,
        x: &X<T>,
        cmd: &SVector<T, 4>,
        load: &Load<T>,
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
        let ext_body = load.force_body + rt * load.force_world;
        let f_body = Vector3::new(T::zero(), T::zero(), thrust) + drag + ext_body;
        // The world part of the external force is carried in body axes (R Rᵀ F = F).
        let acc = rm * f_body * self.inv_mass - Vector3::new(T::zero(), T::zero(), self.gravity);
        // Body torque: rotors + external couple + lever arm of the external force.
        let rotor_torque = self.mixer.torque_from_squares(&speed_sq);
        let tau = rotor_torque
            + rotor_moment
            + load.torque_body
            + rt * load.torque_world
            + load.point.cross(&ext_body);
        let w = x.w;
        let jw = self.inertia.component_mul(&w);
        let wdot = (tau - w.cross(&jw)).component_mul(&self.inv_inertia);
        // q̇ = ½ q ⊗ (0, ω).
        let qdot =
            (Quaternion::from(x.q) * Quaternion::from_imag(w)).coords * convert::<f64, T>(0.5);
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

pub(super) fn split_load<T: RealField + Copy>(w: &Wrench<T>) -> Load<T> {
    match w.frame {
        Frame::World => Load {
            force_world: w.force,
            force_body: Vector3::zeros(),
            torque_world: w.torque,
            torque_body: Vector3::zeros(),
            point: w.point,
        },
        Frame::Body => Load {
            force_world: Vector3::zeros(),
            force_body: w.force,
            torque_world: Vector3::zeros(),
            torque_body: w.torque,
            point: w.point,
        },
    }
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
