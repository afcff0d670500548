//! Airframe parameters and their validation.

use crate::Error;

/// Physical parameters of an X-layout quadrotor, in SI units (f64; converted to the model's scalar
/// once, by [`Quadrotor::new`](crate::Quadrotor::new)).
///
/// Provenance tags follow `vehicle-perch-mission.md` §1: **\[paper\]** from the paper, **\[est\]**
/// first-principles estimate, **\[peer\]** from a named public simulator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadParams {
    /// Mass \[kg\]. Paper drone: 2.7 kg with the 4S 8000 mAh pack \[paper\].
    pub mass: f64,
    /// Gravitational acceleration \[m/s²\] (acts along −z of the world frame). 9.81 \[est\].
    pub gravity: f64,
    /// Diagonal of the inertia tensor about the centre of mass, body axes \[kg·m²\].
    /// Paper drone: 0.0125, 0.0155, 0.021 (±30 %) \[est\] component budget.
    pub inertia: [f64; 3],
    /// Distance from the centre of mass to each rotor hub \[m\] (X layout, rotors on the diagonals
    /// at ±45° from the x axis). Paper drone: 333 mm wheelbase → 0.1665 m \[paper\].
    pub arm_length: f64,
    /// Thrust coefficient k_T, thrust = k_T ω² \[N/(rad/s)²\]. Paper drone: 5.82e-6 (C_T 0.11,
    /// ρ 1.225, 8040 prop) ±15 % \[est\] C_T ρ D⁴/(4π²).
    pub thrust_coefficient: f64,
    /// Yaw-moment (rotor drag torque) coefficient k_Q, torque = k_Q ω² \[N·m/(rad/s)²\]. Paper drone:
    /// 7.7e-8 (k_Q/k_T ≈ 13 mm) \[est\] C_P ρ D⁵/(8π³).
    pub torque_coefficient: f64,
    /// Minimum rotor speed \[rad/s\]. 0 (props may stop, e.g. hanging from the perch) \[est\].
    pub rotor_speed_min: f64,
    /// Maximum rotor speed \[rad/s\]. Paper drone: ≈ 1340 rad/s (≈ 10.4 N per motor at 14.8 V)
    /// \[est\] DC-motor operating point.
    pub rotor_speed_max: f64,
    /// First-order motor time constant when spinning up \[s\]. Paper drone: 40 ms (sweep 20–70 ms)
    /// \[est\]; PX4 Iris uses 12.5 ms \[peer\].
    pub motor_time_constant_up: f64,
    /// First-order motor time constant when spinning down \[s\]. Paper drone: 70 ms (1.5–2× the
    /// spin-up constant) \[est\]; PX4 Iris uses 25 ms \[peer\].
    pub motor_time_constant_down: f64,
    /// Parasitic (body) drag coefficients per body axis, force = −c ∘ |v_a| ∘ v_a on the body-frame
    /// airspeed \[N/(m/s)²\]. Paper drone: 0.027 (x, y), 0.05 (z) \[est\] ½ρC_dA.
    pub parasitic_drag: [f64; 3],
    /// Rotor (blade-flapping / induced) drag coefficient per rotor, force = −c (Σ|ω_i|) v_a,⊥ on the
    /// body-frame airspeed in the rotor plane \[kg/rad\]. 1.75e-4: PX4 Iris `rotorDragCoefficient` \[peer\].
    pub rotor_drag: f64,
    /// Combined motor + ESC efficiency η (electrical power = shaft power / η) \[1\].
    /// Paper drone: 0.75 \[est\] (X2212 at ≈ 60 % load ≈ 0.78, ESC ≈ 0.96).
    pub motor_efficiency: f64,
    /// Electrical power drawn by each motor + ESC regardless of speed (quiescent ESC, idle) \[W\].
    /// Paper drone: 0.5 W \[est\].
    pub idle_power: f64,
    /// Largest integration sub-step \[s\]; a `step(dt)` is split into ⌈dt / max_step⌉ equal RK4 steps.
    /// Default 1 ms \[est\] (motor lag ≥ 20 ms, rigid body rates ≪ 1000 rad/s).
    pub max_step: f64,
    /// Largest accepted external force magnitude \[N\]; a larger or non-finite wrench is dropped
    /// and reported. Default 1e4 N \[est\] (perch impact peaks ≈ 85 N).
    pub max_external_force: f64,
    /// Largest accepted external torque magnitude (including r × F) \[N·m\]. Default 1e3 N·m \[est\].
    pub max_external_torque: f64,
}

impl QuadParams {
    /// The paper's 2.7 kg, 333 mm X-layout drone (`vehicle-perch-mission.md` §1).
    #[must_use]
    pub const fn paper_drone() -> Self {
        Self {
            mass: 2.7,
            gravity: 9.81,
            inertia: [0.0125, 0.0155, 0.021],
            arm_length: 0.1665,
            thrust_coefficient: 5.82e-6,
            torque_coefficient: 7.7e-8,
            rotor_speed_min: 0.0,
            rotor_speed_max: 1340.0,
            motor_time_constant_up: 0.040,
            motor_time_constant_down: 0.070,
            parasitic_drag: [0.027, 0.027, 0.05],
            rotor_drag: 1.75e-4,
            motor_efficiency: 0.75,
            idle_power: 0.5,
            max_step: 1e-3,
            max_external_force: 1e4,
            max_external_torque: 1e3,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a NaN or infinite field, [`Error::NonPositive`] for a mass, gravity,
    /// inertia, arm length, coefficient, time constant, efficiency, step or limit that must be
    /// positive, [`Error::Negative`] for a drag, idle power or minimum speed below zero,
    /// [`Error::OutOfRange`] for an efficiency above 1, a sub-step that is not well below the motor
    /// time constants (max_step ≥ τ/2) or an inertia violating the triangle inequality, and
    /// [`Error::WrongOrder`] when `rotor_speed_min >= rotor_speed_max`.
    pub fn validate(&self) -> Result<(), Error> {
        // Every field once, with what it must be besides finite.
        let fields: [(&'static str, f64, Sign); 21] = [
            ("mass", self.mass, Sign::Positive),
            ("gravity", self.gravity, Sign::Positive),
            ("inertia", self.inertia[0], Sign::Positive),
            ("inertia", self.inertia[1], Sign::Positive),
            ("inertia", self.inertia[2], Sign::Positive),
            ("arm_length", self.arm_length, Sign::Positive),
            (
                "thrust_coefficient",
                self.thrust_coefficient,
                Sign::Positive,
            ),
            (
                "torque_coefficient",
                self.torque_coefficient,
                Sign::Positive,
            ),
            ("rotor_speed_min", self.rotor_speed_min, Sign::NonNegative),
            ("rotor_speed_max", self.rotor_speed_max, Sign::Positive),
            (
                "motor_time_constant_up",
                self.motor_time_constant_up,
                Sign::Positive,
            ),
            (
                "motor_time_constant_down",
                self.motor_time_constant_down,
                Sign::Positive,
            ),
            ("parasitic_drag", self.parasitic_drag[0], Sign::NonNegative),
            ("parasitic_drag", self.parasitic_drag[1], Sign::NonNegative),
            ("parasitic_drag", self.parasitic_drag[2], Sign::NonNegative),
            ("rotor_drag", self.rotor_drag, Sign::NonNegative),
            ("motor_efficiency", self.motor_efficiency, Sign::Positive),
            ("idle_power", self.idle_power, Sign::NonNegative),
            ("max_step", self.max_step, Sign::Positive),
            (
                "max_external_force",
                self.max_external_force,
                Sign::Positive,
            ),
            (
                "max_external_torque",
                self.max_external_torque,
                Sign::Positive,
            ),
        ];
        for &(name, v, _) in &fields {
            if !v.is_finite() {
                return Err(Error::NonFinite(name));
            }
        }
        for &(name, v, sign) in &fields {
            match sign {
                Sign::Positive if v <= 0.0 => return Err(Error::NonPositive(name)),
                Sign::NonNegative if v < 0.0 => return Err(Error::Negative(name)),
                _ => {}
            }
        }
        if self.rotor_speed_min >= self.rotor_speed_max {
            return Err(Error::WrongOrder("rotor_speed_min"));
        }
        if self.motor_efficiency > 1.0 {
            return Err(Error::OutOfRange("motor_efficiency"));
        }
        let [a, b, c] = self.inertia;
        if a > b + c || b > a + c || c > a + b {
            return Err(Error::OutOfRange("inertia"));
        }
        let tau_min = self
            .motor_time_constant_up
            .min(self.motor_time_constant_down);
        if self.max_step >= 0.5 * tau_min {
            return Err(Error::OutOfRange("max_step"));
        }
        Ok(())
    }

    /// Rotor speed at which the four rotors together carry the weight, √(m g / (4 k_T)) \[rad/s\]
    /// (paper drone: ≈ 1066.7 rad/s, 6.62 N per rotor). It may exceed `rotor_speed_max` for an
    /// overloaded airframe; [`Quadrotor::hover_rotor_speed`](crate::Quadrotor::hover_rotor_speed)
    /// reports the same value in the model's scalar.
    #[must_use]
    pub fn hover_rotor_speed(&self) -> f64 {
        libm_sqrt(self.mass * self.gravity / (4.0 * self.thrust_coefficient))
    }
}

impl Default for QuadParams {
    fn default() -> Self {
        Self::paper_drone()
    }
}

/// `sqrt` for f64 in `no_std` (through num-traits' libm backend).
pub(crate) fn libm_sqrt(x: f64) -> f64 {
    num_traits::Float::sqrt(x)
}

/// What a parameter must be besides finite.
#[derive(Clone, Copy)]
enum Sign {
    Positive,
    NonNegative,
}
