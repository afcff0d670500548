//! The controller families and the one procedure that tunes them.
//!
//! **The procedure.** Each loop (position, attitude) gets the same nominal closed-loop poles
//! for all families: a double pole at `−ω` (`ζ = 1`), `ω_p` for position and `ω_a` for
//! attitude, giving `kp = ω²`, `kd = 2ω`. The observer families then have **one free parameter
//! per loop, the bandwidth ratio `ρ`**: the observers run at `ε = l2/(ρ·ω)` (the cascaded EHGO
//! with `l1 = 2, l2 = 1`, closed-loop observer damping `ζ = ½√(l1/l2) ≈ 0.71`; the standard EHGO
//! with the binomial `α = (3, 3, 1)` and its filtered estimate `x̂_k|k`). The PID starts from
//! `(s + ω)²(s + ω/4)` and filters its derivative with `τ1 = ε/l1` (the time constant of the
//! cascaded EHGO's velocity stage, whose `x̂2` is exactly that dirty derivative); its free
//! parameters are that filter's `ρ` and its three gains per loop as multiples of the design
//! ([`PidScales`]). The same `ρ` is *not* the same design across families (at one ε the
//! cascaded EHGO's disturbance estimate is about 4× faster and its noise gain an order of
//! magnitude larger), so every family's parameters are chosen by one protocol with one budget
//! (`mission tune`, the `study::tune` module), and [`Tuning::default`] holds what `mission
//! tune` found. Each law is saturated at the same bound `B` per axis, fixed in
//! newtons (newton-metres) by the actuators, whatever the nominal model; the PID's output
//! limits are the saturated laws' ceilings `B(1 + h_s)`, its anti-windup is back-calculation
//! on the applied output. The observers and the laws know a nominal mass and inertia (the
//! paper drone's, times the scenario's nominal ratios), never the true ones.

use quad_dynamics::QuadParams;
use sat_control::tuning;
use serde::{Deserialize, Serialize};

pub use crate::family::Family;

/// A family's free parameters: the observer-to-loop bandwidth ratio `ρ` of each loop
/// (`ε = l2/(ρω)`; for the PID, the derivative filter `ε/l1`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopRatios {
    /// Position loop `ρ_p`.
    pub position: f64,
    /// Attitude loop `ρ_a`.
    pub attitude: f64,
}

impl LoopRatios {
    /// The same ratio in both loops.
    #[must_use]
    pub const fn both(rho: f64) -> Self {
        LoopRatios {
            position: rho,
            attitude: rho,
        }
    }
}

/// The ratios `mission tune` chose on the tuning seeds (the `study::tune` module; the values
/// of its `tune-chosen.csv`, to the bit); the test `tuned_defaults_are_what_the_protocol_finds`
/// re-runs the protocol and compares.
pub const TUNED_RATIOS: [(Family, LoopRatios); 5] = [
    (
        Family::Pid,
        LoopRatios {
            position: 2.324504947356318,
            attitude: 4.01014272704198,
        },
    ),
    (
        Family::StandardEhgo,
        LoopRatios {
            position: 5.996716894310848,
            attitude: 9.197788707745843,
        },
    ),
    (
        Family::CascadedEhgo,
        LoopRatios {
            position: 2.653634496412982,
            attitude: 2.711949935128322,
        },
    ),
    (
        Family::FilteredCascadedEhgo,
        LoopRatios {
            position: 5.606527746150989,
            attitude: 6.727595717510625,
        },
    ),
    (
        Family::LowPowerEhgo,
        LoopRatios {
            position: 7.229594473074675,
            attitude: 2.013920020704608,
        },
    ),
];

/// The PID's gains of one loop as multiples of the procedure's design, the gains
/// [`Tuning::gains`] places at `(s + ω)²(s + aω)`: with the derivative filter's ratio, the
/// PID's free parameters, which `mission tune` searches as it searches the observers' ratios.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidScale {
    /// Multiple of the proportional gain.
    pub kp: f64,
    /// Multiple of the integral gain.
    pub ki: f64,
    /// Multiple of the derivative gain.
    pub kd: f64,
}

impl PidScale {
    /// The procedure's design itself.
    pub const UNIT: PidScale = PidScale {
        kp: 1.0,
        ki: 1.0,
        kd: 1.0,
    };
}

/// The PID's gain multiples, per loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PidScales {
    /// The position loop.
    pub position: PidScale,
    /// The attitude loop.
    pub attitude: PidScale,
}

impl Default for PidScales {
    fn default() -> Self {
        TUNED_PID
    }
}

/// The PID gain multiples `mission tune` chose on the tuning seeds, with [`TUNED_RATIOS`].
pub const TUNED_PID: PidScales = PidScales {
    position: PidScale {
        kp: 1.9679523094543874,
        ki: 2.2054578585959796,
        kd: 0.8560148430029882,
    },
    attitude: PidScale {
        kp: 1.0605763310246172,
        ki: 0.9139165017684809,
        kd: 0.6576988651029197,
    },
};

/// The tuning procedure's inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tuning {
    /// Position loop bandwidth `ω_p` \[rad/s\].
    pub position_bandwidth: f64,
    /// Attitude loop bandwidth `ω_a` \[rad/s\].
    pub attitude_bandwidth: f64,
    /// Observer-to-loop bandwidth ratios `ρ` per family, in [`Family::EVERY`]'s order.
    pub ratios: [LoopRatios; 5],
    /// Cascaded EHGO stage gains.
    pub l1: f64,
    /// Cascaded EHGO stage gains.
    pub l2: f64,
    /// PID integral pole as a fraction of `ω` (of the design the [`PidScales`] multiply).
    pub integral_ratio: f64,
    /// The PID's gains as multiples of the procedure's design, per loop.
    pub pid: PidScales,
    /// Smooth-saturation overshoot `h_s`.
    pub overshoot: f64,
    /// Position-law bounds `B` per world axis \[N\].
    pub force_bound: [f64; 3],
    /// Attitude-law bounds `B` per Euler axis \[N·m\].
    pub torque_bound: [f64; 3],
    /// Nominal mass \[kg\] (the paper drone's; a scenario's nominal ratio scales it).
    pub nominal_mass: f64,
    /// Nominal principal inertia \[kg·m²\] (the paper drone's; scaled likewise).
    pub nominal_inertia: [f64; 3],
    /// Nominal motor time constants, spinning up and down \[s\]: the flight computer's motor
    /// model, through which the commanded rotor speeds reach the observers.
    pub motor_time_constant_up: f64,
    /// See `motor_time_constant_up`.
    pub motor_time_constant_down: f64,
    /// Gravity \[m/s²\].
    pub gravity: f64,
}

impl Default for Tuning {
    fn default() -> Self {
        let drone = QuadParams::paper_drone();
        let m0 = drone.mass;
        let g = drone.gravity;
        Tuning {
            position_bandwidth: 2.0,
            attitude_bandwidth: 12.0,
            ratios: TUNED_RATIOS.map(|(_, r)| r),
            l1: 2.0,
            l2: 1.0,
            integral_ratio: 0.25,
            pid: TUNED_PID,
            overshoot: 0.5,
            // Linear up to 4 m/s² sideways and hover plus 3.5 m/s² vertically (B must exceed
            // hover thrust on z, `observer-math` §3.5 #13); beyond that the mixer clips at the
            // rotors' 41.6 N and the loops are told what was applied.
            force_bound: [m0 * 4.0, m0 * 4.0, m0 * (g + 3.5)],
            torque_bound: [1.2, 1.2, 0.13],
            nominal_mass: m0,
            nominal_inertia: drone.inertia,
            motor_time_constant_up: drone.motor_time_constant_up,
            motor_time_constant_down: drone.motor_time_constant_down,
            gravity: g,
        }
    }
}

/// The gains one loop gets from the procedure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopGains {
    /// Loop bandwidth \[rad/s\].
    pub bandwidth: f64,
    /// Proportional gain of the saturated law \[1/s²\].
    pub kp: f64,
    /// Derivative gain of the saturated law \[1/s\].
    pub kd: f64,
    /// PID proportional gain per unit nominal mass (or inertia) \[1/s²\].
    pub pid_kp: f64,
    /// PID integral gain per unit nominal mass \[1/s³\].
    pub pid_ki: f64,
    /// PID derivative gain per unit nominal mass \[1/s\].
    pub pid_kd: f64,
    /// Observer ε (and the PID derivative filter time constant) \[s\].
    pub epsilon: f64,
}

impl Tuning {
    /// The gains of a loop of bandwidth `omega`, from `sat-control`'s tuning helpers:
    /// `(s + ω)²` for the PD part (`pd_from_bandwidth(ω, 1)`), times `(s + aω)` for the PID
    /// (`pid_from_bandwidth(1, ω, 1, 1/a)`, per unit of nominal mass or inertia),
    /// `ε = l2/(ρω)` (`epsilon_from_bandwidth`).
    ///
    /// # Errors
    /// A non-positive or non-finite tuning input, as `sat-control`'s tuning helpers refuse it.
    pub fn gains(&self, omega: f64, rho: f64) -> Result<LoopGains, sat_control::Error> {
        let pd = tuning::pd_from_bandwidth(omega, 1.0)?;
        let pid = tuning::pid_from_bandwidth(1.0, omega, 1.0, 1.0 / self.integral_ratio)?;
        let epsilon = tuning::epsilon_from_bandwidth(self.l2, rho, omega)?;
        Ok(LoopGains {
            bandwidth: omega,
            kp: pd.kp,
            kd: pd.kd,
            pid_kp: pid.kp,
            pid_ki: pid.ki,
            pid_kd: pid.kd,
            epsilon,
        })
    }

    /// The ratios of `family`.
    #[must_use]
    pub fn ratios_of(&self, family: Family) -> LoopRatios {
        self.ratios[family.index()]
    }

    /// A copy with `family`'s ratios replaced.
    #[must_use]
    pub fn with_ratios(mut self, family: Family, ratios: LoopRatios) -> Self {
        self.ratios[family.index()] = ratios;
        self
    }

    /// A copy with the PID's gain multiples replaced.
    #[must_use]
    pub fn with_pid(mut self, pid: PidScales) -> Self {
        self.pid = pid;
        self
    }

    /// A copy whose nominal model is off the true one by the given ratios (`m0/m`, `M0/M`).
    #[must_use]
    pub fn with_nominal_ratios(mut self, mass_ratio: f64, inertia_ratio: f64) -> Self {
        self.nominal_mass *= mass_ratio;
        self.nominal_inertia = self.nominal_inertia.map(|j| j * inertia_ratio);
        self
    }

    pub(crate) fn inertia_rows(&self) -> [[f64; 3]; 3] {
        let j = self.nominal_inertia;
        [[j[0], 0.0, 0.0], [0.0, j[1], 0.0], [0.0, 0.0, j[2]]]
    }
}
