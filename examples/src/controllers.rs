//! The three controller families on one structure, tuned by one procedure.
//!
//! **The procedure.** Each loop (position, attitude) gets the same nominal closed-loop poles
//! for all three families: a double pole at `−ω` (`ζ = 1`), `ω_p` for position and `ω_a` for
//! attitude, giving `kp = ω²`, `kd = 2ω`. Both observers get the same `ε = l2/(ρ·ω)`
//! (observer-to-loop bandwidth ratio `ρ`, 3 by default): the cascaded EHGO with `l1 = 2,
//! l2 = 1` (closed-loop observer damping `ζ = ½√(l1/l2) ≈ 0.71`), the standard EHGO with the
//! binomial `α = (3, 3, 1)` and its filtered estimate `x̂_k|k`, so that both observers give the
//! law an estimate that uses the current measurement. The PID places the same double pole and
//! adds an integral pole at `−ω/4`; its derivative is filtered with `τ1 = ε/l1`, the time
//! constant of the cascaded EHGO's velocity stage (whose `x̂2` is exactly that dirty
//! derivative); its output limits are the saturated laws' ceilings `B(1 + h_s)`, its
//! anti-windup is back-calculation on the applied output. Each law is saturated at the same
//! bound `B` per axis; the observers and the laws know the nominal mass 2.7 kg and the nominal
//! inertia, never the true ones.

use std::fmt;

use ehgo::{
    CascadedEhgo, CascadedEhgoParams, InputGain, Observer, StandardEhgo, StandardEhgoParams,
};
use nalgebra::SVector;
use sat_control::{
    Command, Controller, LawParams, NominalGain, OutputFeedbackLoop, Reference, SaturatedLaw,
    SmoothSat, tuning,
};

/// Which controller family flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// Classical PID (the paper's "well-tuned" baseline).
    Pid,
    /// Khalil's extended high-gain observer with the saturated law.
    StandardEhgo,
    /// The paper's cascaded extended high-gain observer with the saturated law.
    CascadedEhgo,
}

impl Family {
    /// All three, in the paper's column order.
    pub const ALL: [Family; 3] = [Family::Pid, Family::StandardEhgo, Family::CascadedEhgo];

    /// A short name for files and columns.
    #[must_use]
    pub fn slug(self) -> &'static str {
        match self {
            Family::Pid => "pid",
            Family::StandardEhgo => "standard-ehgo",
            Family::CascadedEhgo => "cascaded-ehgo",
        }
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Family::Pid => "PID",
            Family::StandardEhgo => "standard EHGO",
            Family::CascadedEhgo => "cascaded EHGO",
        })
    }
}

/// The tuning procedure's inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tuning {
    /// Position loop bandwidth `ω_p` \[rad/s\].
    pub position_bandwidth: f64,
    /// Attitude loop bandwidth `ω_a` \[rad/s\].
    pub attitude_bandwidth: f64,
    /// Observer-to-loop bandwidth ratio `ρ` (`ε = 1/(ρ ω)`).
    pub observer_ratio: f64,
    /// Cascaded EHGO stage gains.
    pub l1: f64,
    /// Cascaded EHGO stage gains.
    pub l2: f64,
    /// PID integral pole as a fraction of `ω`.
    pub integral_ratio: f64,
    /// Smooth-saturation overshoot `h_s`.
    pub overshoot: f64,
    /// Position-law bounds `B` per world axis \[N\].
    pub force_bound: [f64; 3],
    /// Attitude-law bounds `B` per Euler axis \[N·m\].
    pub torque_bound: [f64; 3],
    /// Nominal mass \[kg\].
    pub nominal_mass: f64,
    /// Nominal principal inertia \[kg·m²\].
    pub nominal_inertia: [f64; 3],
    /// Gravity \[m/s²\].
    pub gravity: f64,
}

impl Default for Tuning {
    fn default() -> Self {
        let m0 = 2.7;
        let g = 9.81;
        Tuning {
            position_bandwidth: 2.0,
            attitude_bandwidth: 12.0,
            observer_ratio: 3.0,
            l1: 2.0,
            l2: 1.0,
            integral_ratio: 0.25,
            overshoot: 0.5,
            // Linear up to 4 m/s² sideways and hover plus 3.5 m/s² vertically (B must exceed
            // hover thrust on z, `observer-math` §3.5 #13); beyond that the mixer clips at the
            // rotors' 41.6 N and the loops are told what was applied.
            force_bound: [m0 * 4.0, m0 * 4.0, m0 * (g + 3.5)],
            torque_bound: [1.2, 1.2, 0.13],
            nominal_mass: m0,
            nominal_inertia: [0.0125, 0.0155, 0.021],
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
    /// A non-positive or non-finite tuning input.
    pub fn gains(&self, omega: f64) -> Result<LoopGains, BuildError> {
        let pd = tuning::pd_from_bandwidth(omega, 1.0).map_err(|e| format!("tuning: {e}"))?;
        let pid = tuning::pid_from_bandwidth(1.0, omega, 1.0, 1.0 / self.integral_ratio)
            .map_err(|e| format!("tuning: {e}"))?;
        let epsilon = tuning::epsilon_from_bandwidth(self.l2, self.observer_ratio, omega)
            .map_err(|e| format!("tuning: {e}"))?;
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

    pub(crate) fn inertia_rows(&self) -> [[f64; 3]; 3] {
        let j = self.nominal_inertia;
        [[j[0], 0.0, 0.0], [0.0, j[1], 0.0], [0.0, 0.0, j[2]]]
    }
}

/// A 3-channel controller of any family, driven through `sat-control`'s one shape.
pub type Loop = Box<dyn Controller<f64, 3> + Send>;

/// Position and attitude loops of one family.
pub struct FlightController {
    /// The family.
    pub family: Family,
    /// World-frame position loop: measures position \[m\], commands a force \[N\].
    pub position: Loop,
    /// Attitude loop: measures ZYX Euler angles \[rad\], commands a generalised torque \[N·m\].
    pub attitude: Loop,
}

impl fmt::Debug for FlightController {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FlightController")
            .field("family", &self.family)
            .finish_non_exhaustive()
    }
}

/// Why a controller could not be built.
pub type BuildError = String;

impl FlightController {
    /// Builds the family's two loops for the given loop periods \[s\].
    ///
    /// # Errors
    /// A parameter the libraries refused, with the library's message.
    pub fn new(
        family: Family,
        tuning: &Tuning,
        position_period: f64,
        attitude_period: f64,
    ) -> Result<Self, BuildError> {
        let position = build_loop(family, tuning, true, position_period)?;
        let attitude = build_loop(family, tuning, false, attitude_period)?;
        Ok(FlightController {
            family,
            position,
            attitude,
        })
    }
}

fn build_loop(
    family: Family,
    tuning: &Tuning,
    position: bool,
    period: f64,
) -> Result<Loop, BuildError> {
    let omega = if position {
        tuning.position_bandwidth
    } else {
        tuning.attitude_bandwidth
    };
    let g = tuning.gains(omega)?;
    let (bound, nominal, input_gain, kappa) = if position {
        let m0 = tuning.nominal_mass;
        (
            tuning.force_bound,
            NominalGain::Mass([m0; 3]),
            InputGain::NominalMass([m0; 3]),
            [0.0, 0.0, -tuning.gravity],
        )
    } else {
        let rows = tuning.inertia_rows();
        (
            tuning.torque_bound,
            NominalGain::Inertia(rows),
            InputGain::InverseOf(rows),
            [0.0; 3],
        )
    };
    let err = |e: &dyn fmt::Display| {
        format!(
            "{family} {} loop: {e}",
            if position { "position" } else { "attitude" }
        )
    };
    match family {
        Family::Pid => crate::pid::build(tuning, &g, position, period, bound, kappa),
        Family::StandardEhgo | Family::CascadedEhgo => {
            let mut law_params = LawParams::<3>::uniform(g.kp, g.kd, 1.0, 1.0)
                .with_nominal_gain(nominal)
                .with_known_acceleration(kappa);
            law_params.bound = bound;
            let law = SaturatedLaw::new(
                &law_params,
                SmoothSat::new(tuning.overshoot).map_err(|e| err(&e))?,
            )
            .map_err(|e| err(&e))?;
            let kappa_v = SVector::<f64, 3>::from(kappa);
            if family == Family::CascadedEhgo {
                let params =
                    CascadedEhgoParams::<3>::uniform(tuning.l1, tuning.l2, g.epsilon, period)
                        .with_input_gain(input_gain);
                let mut observer = CascadedEhgo::<f64, 3>::new(&params).map_err(|e| err(&e))?;
                observer
                    .set_known_acceleration(&kappa_v)
                    .map_err(|e| err(&e))?;
                Ok(Box::new(OutputFeedbackLoop::new(observer, law)))
            } else {
                let params = StandardEhgoParams::<3>::binomial(g.epsilon, period)
                    .with_filtered_estimate()
                    .with_input_gain(input_gain);
                let mut observer = StandardEhgo::<f64, 3>::new(&params).map_err(|e| err(&e))?;
                observer
                    .set_known_acceleration(&kappa_v)
                    .map_err(|e| err(&e))?;
                Ok(Box::new(OutputFeedbackLoop::new(observer, law)))
            }
        }
    }
}

/// Convenience for callers that hold plain vectors.
#[must_use]
pub fn reference3(r: &crate::scenario::Reference) -> Reference<f64, 3> {
    Reference::new(r.position, r.velocity, r.acceleration)
}

/// The command of a loop as a plain vector and a saturation flag.
#[must_use]
pub fn split(command: &Command<f64, 3>) -> (SVector<f64, 3>, bool) {
    (
        command.u,
        matches!(command.status, sat_control::Status::Saturated),
    )
}
