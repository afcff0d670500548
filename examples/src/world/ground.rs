//! The ground: a stiff, damped contact below z = 0 for the centre of mass, with friction.

use nalgebra::Vector3;
use quad_dynamics::{RigidBodyState, Wrench};

/// A touchdown faster than this \[m/s, downwards\] counts as a crash: almost four times the
/// fastest descent the sequence commands (0.4 m/s in an abort), where a 2.7 kg frame on
/// rigid legs takes damage and its propellers strike.
pub const HARD_TOUCHDOWN_SPEED: f64 = 1.5;

/// Normal stiffness of the ground \[N/m\].
pub(super) const STIFFNESS: f64 = 2.0e4;

/// The ground's wrench on the vehicle (world frame, at the centre of mass).
pub(super) fn ground_wrench(state: &RigidBodyState<f64>) -> Wrench<f64> {
    let z = state.position.z;
    if z >= 0.0 {
        return Wrench::zero();
    }
    let normal = (-STIFFNESS * z - 600.0 * state.velocity.z).max(0.0);
    let friction = Vector3::new(-40.0 * state.velocity.x, -40.0 * state.velocity.y, 0.0);
    let world_rate = state.attitude * state.body_rate;
    Wrench::world(Vector3::new(0.0, 0.0, normal) + friction, -world_rate * 2.0)
}
