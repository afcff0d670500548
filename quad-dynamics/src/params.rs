//! Airframe parameters and their validation.

use crate::Error;

/// How the parasitic (airframe) drag depends on the body-axes airspeed v_a = Rᵀ (v − v_wind).
///
/// Both laws use the same coefficients c = [`QuadParams::parasitic_drag`] and agree when the
/// airspeed is along one body axis; they differ for oblique airspeed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ParasiticDragLaw {
    /// F = −‖v_a‖ · diag(c) · v_a (default). The drag of a bluff body scales with the dynamic
    /// pressure of the whole airspeed; RotorPy's `Multirotor` (and PX4 SIH's body drag) use this
    /// form. For a (3, 4, 0) m/s airspeed it is 5/3 times the x and 5/4 times the y component of
    /// the per-axis law.
    #[default]
    SpeedScaled,
    /// F = −c ∘ |v_a| ∘ v_a, each axis on its own component:
    /// up to √2–√3 smaller than [`SpeedScaled`](Self::SpeedScaled) for oblique airspeed and tilted
    /// toward the dominant axis.
    PerAxis,
}

/// Physical parameters of an X-layout quadrotor, in SI units (f64; converted to the model's scalar
/// once, by [`Quadrotor::new`](crate::Quadrotor::new)).
///
/// Provenance tags follow `vehicle-perch-mission.md` §1: **\[paper\]** from the paper, **\[est\]**
/// first-principles estimate, **\[peer\]** from a named public simulator.
///
/// **Which models these parameterise.** Rotors: thrust k_T ω² along body +z and reaction torque
/// ∓k_Q ω² at hubs on the X diagonals (PX4 Gazebo motor model / RotorPy `Multirotor`, no
/// translational lift, no flapping moment). Motors: first-order lag towards the commanded speed
/// with separate spin-up and spin-down constants (PX4 Gazebo `timeConstantUp/Down`; RotorPy has a
/// single `tau_m`, see [`motor_time_constant_down`](Self::motor_time_constant_down)). Drag: rotor
/// H-force at each hub on the hub's own airspeed ([`rotor_drag`](Self::rotor_drag), optional
/// vertical [`rotor_inflow_drag`](Self::rotor_inflow_drag)) plus parasitic drag at the centre of
/// mass ([`parasitic_drag`](Self::parasitic_drag), law [`ParasiticDragLaw`]). With
/// `motor_time_constant_down = motor_time_constant_up` this is RotorPy 3.0's `Multirotor` with
/// `k_eta = k_T`, `k_m = k_Q`, `k_d = rotor_drag`, `k_z = rotor_inflow_drag`, `c_D = parasitic_drag`,
/// `k_h = k_flap = 0`; `tests/quad_dynamics/rotorpy_golden_traces.rs` replays RotorPy traces to 1e-9 (drag off) and 1e-6
/// (drag on).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
    ///
    /// **A choice the peers cannot express:** RotorPy's `Multirotor` has one motor constant
    /// `tau_m` for both directions, so the paper drone with this default does not match RotorPy
    /// whenever a rotor slows down; set this equal to
    /// [`motor_time_constant_up`](Self::motor_time_constant_up) (40 ms) to compare with it, as
    /// the golden-trace test `tests/quad_dynamics/rotorpy_golden_traces.rs` does.
    pub motor_time_constant_down: f64,
    /// Parasitic (airframe) drag coefficients c per body axis \[N/(m/s)²\], acting at the centre
    /// of mass on the body-frame airspeed v_a by [`parasitic_drag_law`](Self::parasitic_drag_law).
    /// Paper drone: 0.027 (x, y), 0.05 (z) \[est\] ½ρC_dA.
    pub parasitic_drag: [f64; 3],
    /// Which parasitic drag law applies. Paper drone: [`ParasiticDragLaw::SpeedScaled`],
    /// −‖v_a‖ C v_a, as RotorPy's `Multirotor` \[peer\].
    pub parasitic_drag_law: ParasiticDragLaw,
    /// Rotor (blade-flapping / H-force) drag coefficient k_d \[kg/rad\]. Each rotor i feels
    /// F_i = −k_d |ω_i| v_hub,i,⊥ at its hub, where v_hub,i = v_a + ω × r_i is the hub's own
    /// airspeed (body axes) and ⊥ its component in the rotor plane (body x–y); the hub force adds
    /// the moment r_i × F_i. This is PX4's Gazebo motor model (`gazebo_motor_model.cpp`, force
    /// −|ω| k_d v⊥ at each rotor link) and RotorPy's `k_d` term; at hover it gives the yaw damping
    /// 4 k_d ω_h |r|² ≈ 0.021 N·m·s/rad. 1.75e-4: PX4 Iris `rotorDragCoefficient` \[peer\].
    pub rotor_drag: f64,
    /// Rotor induced-inflow (vertical) drag coefficient k_z \[kg/rad\]: F_i,z = −k_z |ω_i| v_hub,i,z
    /// along the rotor axis, at the hub (gives roll/pitch rate damping). RotorPy's `k_z`; PX4's
    /// Gazebo motor model has no such term. Paper drone: 0 \[peer\] (PX4; the Hummingbird preset of
    /// RotorPy has 2.32e-4).
    pub rotor_inflow_drag: f64,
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
            parasitic_drag_law: ParasiticDragLaw::SpeedScaled,
            rotor_drag: 1.75e-4,
            rotor_inflow_drag: 0.0,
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
    /// [`Error::EmptyRange`] when `rotor_speed_min >= rotor_speed_max`. A refusal that involves
    /// two fields (the sub-step against the motor time constants) names the one at fault: the
    /// field which, alone restored to the paper drone's value, makes the parameters valid.
    pub fn validate(&self) -> Result<(), Error> {
        match self.validate_fields() {
            Err(Error::OutOfRange(name)) => Err(Error::OutOfRange(
                self.blame(name, |p| p.validate_fields().is_ok()),
            )),
            other => other,
        }
    }

    /// The field at fault for a refusal of a derived quantity first named `named`: `named`
    /// itself when restoring that field alone to the paper drone's value makes `accepts` pass,
    /// else the first field (in declaration order) whose restoration does, else `named`.
    pub(crate) fn blame(
        &self,
        named: &'static str,
        accepts: impl Fn(&QuadParams) -> bool,
    ) -> &'static str {
        let reference = Self::paper_drone();
        if accepts(&self.with_field_of(named, &reference)) {
            return named;
        }
        FIELDS
            .iter()
            .copied()
            .find(|&name| accepts(&self.with_field_of(name, &reference)))
            .unwrap_or(named)
    }

    fn validate_fields(&self) -> Result<(), Error> {
        // Every numeric field finite, then each as its sign says (the order of the refusals).
        self.for_each_value(|name, v, _| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(Error::NonFinite(name))
            }
        })?;
        self.for_each_value(|name, v, sign| match sign {
            Sign::Positive if v <= 0.0 => Err(Error::NonPositive(name)),
            Sign::NonNegative if v < 0.0 => Err(Error::Negative(name)),
            _ => Ok(()),
        })?;
        if self.rotor_speed_min >= self.rotor_speed_max {
            return Err(Error::EmptyRange("rotor_speed_min"));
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

/// The numeric fields of [`QuadParams`] in declaration order, each with what it must be
/// besides finite (an array field: each element): the one list behind the names its
/// refusals use (`FIELDS`), `with_field_of` and the sign checks of `validate_fields`.
macro_rules! numeric_fields {
    ($($field:ident: $sign:ident),* $(,)?) => {
        /// The numeric fields' names, in declaration order.
        const FIELDS: &[&str] = &[$(stringify!($field)),*];

        impl QuadParams {
            /// These parameters with the field `name` taken from `from` (unchanged for a
            /// name that is not a field).
            fn with_field_of(&self, name: &str, from: &QuadParams) -> QuadParams {
                let mut p = *self;
                match name {
                    $(stringify!($field) => p.$field = from.$field,)*
                    _ => {}
                }
                p
            }

            /// `visit(name, value, sign)` for every numeric value (each element of an array
            /// field), in declaration order, up to the first refusal.
            fn for_each_value(
                &self,
                mut visit: impl FnMut(&'static str, f64, Sign) -> Result<(), Error>,
            ) -> Result<(), Error> {
                $(
                    for &v in Values::values(&self.$field) {
                        visit(stringify!($field), v, Sign::$sign)?;
                    }
                )*
                Ok(())
            }
        }
    };
}

numeric_fields! {
    mass: Positive,
    gravity: Positive,
    inertia: Positive,
    arm_length: Positive,
    thrust_coefficient: Positive,
    torque_coefficient: Positive,
    rotor_speed_min: NonNegative,
    rotor_speed_max: Positive,
    motor_time_constant_up: Positive,
    motor_time_constant_down: Positive,
    parasitic_drag: NonNegative,
    rotor_drag: NonNegative,
    rotor_inflow_drag: NonNegative,
    motor_efficiency: Positive,
    idle_power: NonNegative,
    max_step: Positive,
    max_external_force: Positive,
    max_external_torque: Positive,
}

/// A field's numbers: one for a scalar, each element of an array.
trait Values {
    fn values(&self) -> &[f64];
}

impl Values for f64 {
    fn values(&self) -> &[f64] {
        core::slice::from_ref(self)
    }
}

impl<const K: usize> Values for [f64; K] {
    fn values(&self) -> &[f64] {
        self
    }
}

/// What a parameter must be besides finite.
#[derive(Clone, Copy)]
enum Sign {
    Positive,
    NonNegative,
}

#[cfg(test)]
mod tests {
    use super::{FIELDS, QuadParams};

    /// `with_field_of` takes exactly the named field from the other parameters, for every
    /// field a refusal can blame (the blame relies on it).
    #[test]
    fn with_field_of_takes_each_named_field_and_only_it() {
        let paper = QuadParams::paper_drone();
        let d = |v: f64| v * 1.5 + 1.0;
        let other = QuadParams {
            mass: d(paper.mass),
            gravity: d(paper.gravity),
            inertia: paper.inertia.map(d),
            arm_length: d(paper.arm_length),
            thrust_coefficient: d(paper.thrust_coefficient),
            torque_coefficient: d(paper.torque_coefficient),
            rotor_speed_min: d(paper.rotor_speed_min),
            rotor_speed_max: d(paper.rotor_speed_max),
            motor_time_constant_up: d(paper.motor_time_constant_up),
            motor_time_constant_down: d(paper.motor_time_constant_down),
            parasitic_drag: paper.parasitic_drag.map(d),
            rotor_drag: d(paper.rotor_drag),
            rotor_inflow_drag: d(paper.rotor_inflow_drag),
            motor_efficiency: d(paper.motor_efficiency),
            idle_power: d(paper.idle_power),
            max_step: d(paper.max_step),
            max_external_force: d(paper.max_external_force),
            max_external_torque: d(paper.max_external_torque),
            ..paper
        };
        for &name in FIELDS {
            let taken = paper.with_field_of(name, &other);
            assert_ne!(taken, paper, "{name} was not taken");
            // Taking it back restores the original: nothing else moved.
            assert_eq!(taken.with_field_of(name, &paper), paper, "{name}");
        }
        assert_eq!(paper.with_field_of("no such field", &other), paper);
    }
}
