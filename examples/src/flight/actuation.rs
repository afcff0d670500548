//! Flight-control glue shared by the five controller families: from the position loop's
//! force to a collective thrust and an attitude set-point (with a tilt limit), and from the
//! attitude loop's generalised torque through the mixer to rotor commands, with what was
//! actually achieved reported back.

use nalgebra::{Matrix3, SVector, Vector3};
use quad_dynamics::{Allocation, Mixer, ThrustTorque, euler_to_quaternion};

/// The attitude set-point and thrust the position loop's force asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeSetpoint {
    /// Collective thrust to apply \[N\].
    pub thrust: f64,
    /// Desired ZYX Euler angles `[φ, θ, ψ]` \[rad\].
    pub euler: Vector3<f64>,
    /// The tilt limit (or a non-positive vertical force) changed the requested direction.
    pub tilt_limited: bool,
}

/// Turns a desired world force into thrust and attitude.
///
/// The thrust direction is `F/|F|`, limited to `max_tilt` from vertical (keeping the
/// horizontal direction); a force that points down is treated as a request for the minimum
/// thrust, upright. With ZYX angles and FLU body axes, the body z axis is
/// `(cos φ sin θ, −sin φ, cos φ cos θ)` in the yaw frame, hence the formulas below.
#[must_use]
pub fn attitude_from_force(
    force: &Vector3<f64>,
    yaw: f64,
    max_tilt: f64,
    min_thrust: f64,
    max_thrust: f64,
) -> AttitudeSetpoint {
    let mut tilt_limited = false;
    let mut f = *force;
    if !f.iter().all(|v| v.is_finite()) {
        f = Vector3::new(0.0, 0.0, min_thrust);
        tilt_limited = true;
    }
    if f.z < 1e-3 {
        f = Vector3::new(f.x, f.y, 1e-3);
        tilt_limited = true;
    }
    let horizontal = (f.x * f.x + f.y * f.y).sqrt();
    let max_horizontal = f.z * max_tilt.tan();
    if horizontal > max_horizontal {
        let scale = max_horizontal / horizontal;
        f.x *= scale;
        f.y *= scale;
        tilt_limited = true;
    }
    // Into the yaw frame.
    let (s, c) = yaw.sin_cos();
    let fx = c * f.x + s * f.y;
    let fy = -s * f.x + c * f.y;
    let pitch = fx.atan2(f.z);
    let roll = (-fy).atan2((fx * fx + f.z * f.z).sqrt());
    AttitudeSetpoint {
        thrust: f.norm().clamp(min_thrust, max_thrust),
        euler: Vector3::new(roll, pitch, yaw),
        tilt_limited,
    }
}

/// What the actuators did with a request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuation {
    /// Rotor speed commands \[rad/s\].
    pub rotor_command: SVector<f64, 4>,
    /// The generalised torque actually achieved (what the attitude loop is told) \[N·m\].
    pub achieved_generalized_torque: Vector3<f64>,
    /// The collective thrust actually achieved \[N\].
    pub achieved_thrust: f64,
    /// The mixer clipped something.
    pub clipped: bool,
}

/// Allocates thrust and a generalised (Euler-coordinate) torque `τ_η`: the body torque is
/// `τ_b = W⁻ᵀ τ_η` (with `ω = W η̇`, `τ_η = Wᵀ τ_b`), then the mixer, then back.
#[must_use]
pub fn actuate(
    mixer: &Mixer<f64>,
    thrust: f64,
    generalized_torque: &Vector3<f64>,
    euler: &Vector3<f64>,
) -> Actuation {
    let w = quad_dynamics::euler::euler_rate_matrix(euler);
    // W is singular only at θ = ±90°; fall back to the identity there.
    let w_inv_t: Matrix3<f64> = w
        .transpose()
        .try_inverse()
        .unwrap_or_else(Matrix3::identity);
    let body_torque = w_inv_t * generalized_torque;
    let allocation: Allocation<f64> = mixer.allocate(&ThrustTorque::new(thrust, body_torque));
    Actuation {
        rotor_command: allocation.rotor_speed,
        achieved_generalized_torque: w.transpose() * allocation.achieved.torque,
        achieved_thrust: allocation.achieved.thrust,
        clipped: allocation.clipped.any(),
    }
}

/// The world force a thrust produces at the (measured) attitude.
#[must_use]
pub fn thrust_force(thrust: f64, euler: &Vector3<f64>) -> Vector3<f64> {
    euler_to_quaternion(euler) * Vector3::new(0.0, 0.0, thrust)
}

/// The flight computer's model of its four motors: each rotor speed follows its command
/// through the nominal first-order lag, spinning up and down with their own time constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorModel {
    pole_up: f64,
    pole_down: f64,
    /// The modelled rotor speeds \[rad/s\].
    pub speed: SVector<f64, 4>,
}

impl RotorModel {
    /// Time constants `up` and `down` \[s\], updated every `period` \[s\], at rest.
    #[must_use]
    pub fn new(up: f64, down: f64, period: f64) -> Self {
        RotorModel {
            pole_up: (-period / up).exp(),
            pole_down: (-period / down).exp(),
            speed: SVector::zeros(),
        }
    }

    /// Holds `command` for one period.
    pub fn update(&mut self, command: &SVector<f64, 4>) {
        for (w, &c) in self.speed.iter_mut().zip(command.iter()) {
            let pole = if c > *w { self.pole_up } else { self.pole_down };
            *w = c + (*w - c) * pole;
        }
    }
}
