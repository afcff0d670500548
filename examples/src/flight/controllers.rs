//! Each family's two loops built through `sat-control`'s one shape: the saturated law with
//! one of `ehgo`'s observers, or the PID with the same poles, bounds and nominal model.

use std::fmt;

use ehgo::{
    CascadedEhgo, CascadedEhgoParams, ChannelObserver, FilteredCascadedEhgo,
    FilteredCascadedEhgoParams, InputGain, LowPowerEhgo, LowPowerEhgoParams, StandardEhgo,
    StandardEhgoParams,
};
use nalgebra::SVector;
use sat_control::{
    AntiWindup, ControlOutput, Controller, LawParams, NominalGain, OutputFeedbackLoop, Pid,
    PidParams, SaturatedLaw, SmoothSat,
};

use super::tuning::{Family, LoopGains, LoopRatios, PidScale, Tuning};
use crate::error::{Error, LibraryError, LoopKind, Result};

/// A 3-channel controller of any family, driven through `sat-control`'s one shape.
pub type Loop = Box<dyn Controller<f64, 3> + Send>;

/// Position and attitude loops of one family.
pub struct FlightController {
    /// The family.
    pub family: Family,
    /// The bandwidth ratios it was built with.
    pub ratios: LoopRatios,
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

impl FlightController {
    /// Builds the family's two loops for the given loop periods \[s\].
    ///
    /// # Errors
    /// [`Error::Build`]: a parameter the libraries refused, with the family and the loop.
    pub fn new(
        family: Family,
        tuning: &Tuning,
        position_period: f64,
        attitude_period: f64,
    ) -> Result<Self> {
        let position = build_loop(family, tuning, LoopKind::Position, position_period)
            .map_err(|e| Error::build(family, LoopKind::Position, e))?;
        let attitude = build_loop(family, tuning, LoopKind::Attitude, attitude_period)
            .map_err(|e| Error::build(family, LoopKind::Attitude, e))?;
        Ok(FlightController {
            family,
            ratios: tuning.ratios_of(family),
            position,
            attitude,
        })
    }
}

/// What either loop is built from, for every family alike.
struct LoopDesign {
    gains: LoopGains,
    /// The law's bound `B` per axis \[N or N·m\].
    bound: [f64; 3],
    /// The law's nominal gain (mass or inertia).
    nominal: NominalGain<3>,
    /// The observers' input gain (the same nominal model).
    input_gain: InputGain<3>,
    /// The per-axis scale of the PID's gains (the nominal mass or principal inertia).
    scale: [f64; 3],
    /// The known acceleration κ (gravity in the position loop).
    kappa: [f64; 3],
    /// The PID's gain multiples of this loop.
    pid: PidScale,
}

impl LoopDesign {
    fn new(tuning: &Tuning, family: Family, kind: LoopKind) -> Result<Self, LibraryError> {
        let ratios = tuning.ratios_of(family);
        Ok(match kind {
            LoopKind::Position => {
                let m0 = tuning.nominal_mass;
                LoopDesign {
                    gains: tuning.gains(tuning.position_bandwidth, ratios.position)?,
                    bound: tuning.force_bound,
                    nominal: NominalGain::Mass([m0; 3]),
                    input_gain: InputGain::NominalMass([m0; 3]),
                    scale: [m0; 3],
                    kappa: [0.0, 0.0, -tuning.gravity],
                    pid: tuning.pid.position,
                }
            }
            LoopKind::Attitude => {
                let rows = tuning.inertia_rows();
                LoopDesign {
                    gains: tuning.gains(tuning.attitude_bandwidth, ratios.attitude)?,
                    bound: tuning.torque_bound,
                    nominal: NominalGain::Inertia(rows),
                    input_gain: InputGain::InverseOf(rows),
                    scale: tuning.nominal_inertia,
                    kappa: [0.0; 3],
                    pid: tuning.pid.attitude,
                }
            }
        })
    }
}

fn build_loop(
    family: Family,
    tuning: &Tuning,
    kind: LoopKind,
    period: f64,
) -> Result<Loop, LibraryError> {
    let d = LoopDesign::new(tuning, family, kind)?;
    if family == Family::Pid {
        return pid(tuning, &d, period);
    }
    let g = &d.gains;
    let mut law_params = LawParams::<3>::uniform(g.kp, g.kd, 1.0, 1.0)
        .with_nominal_gain(d.nominal)
        .with_known_acceleration(d.kappa);
    law_params.bound = d.bound;
    let law = SaturatedLaw::new(&law_params, SmoothSat::new(tuning.overshoot)?)?;
    let cascaded = CascadedEhgoParams::<3>::uniform(tuning.l1, tuning.l2, g.epsilon, period)
        .with_input_gain(d.input_gain);
    let kappa = SVector::<f64, 3>::from(d.kappa);
    match family {
        Family::CascadedEhgo => observed(CascadedEhgo::<f64, 3>::new(&cascaded)?, law, &kappa),
        Family::FilteredCascadedEhgo => {
            let params = FilteredCascadedEhgoParams::new(cascaded, g.epsilon / tuning.l1);
            observed(FilteredCascadedEhgo::<f64, 3>::new(&params)?, law, &kappa)
        }
        Family::LowPowerEhgo => {
            let params =
                LowPowerEhgoParams::<3>::binomial(g.epsilon, period).with_input_gain(d.input_gain);
            observed(LowPowerEhgo::<f64, 3>::new(&params)?, law, &kappa)
        }
        Family::StandardEhgo | Family::Pid => {
            let params = StandardEhgoParams::<3>::binomial(g.epsilon, period)
                .with_filtered_estimate()
                .with_input_gain(d.input_gain);
            observed(StandardEhgo::<f64, 3>::new(&params)?, law, &kappa)
        }
    }
}

/// The saturated law behind `observer`, told the known acceleration `kappa`.
fn observed<O>(
    mut observer: O,
    law: SaturatedLaw<f64, 3, SmoothSat<f64>>,
    kappa: &SVector<f64, 3>,
) -> Result<Loop, LibraryError>
where
    O: ChannelObserver<f64, 3> + Send + 'static,
{
    observer.set_known_acceleration(kappa)?;
    Ok(Box::new(OutputFeedbackLoop::new(observer, law)))
}

/// One PID loop: gains per unit nominal mass (or per-axis nominal inertia) scaled to force
/// (torque) units, derivative filter `τ1 = ε/l1` (the time constant of the cascaded EHGO's
/// velocity stage, so both differentiate the measurement alike), limits `±B(1 + h_s)`,
/// back-calculation with `T_t = √(T_i·T_d)`, the known acceleration `κ` (gravity) as a bias
/// and the reference acceleration as feed-forward.
fn pid(tuning: &Tuning, d: &LoopDesign, period: f64) -> Result<Loop, LibraryError> {
    let scale = d.scale;
    let (kp, ki, kd) = (
        d.gains.pid_kp * d.pid.kp,
        d.gains.pid_ki * d.pid.ki,
        d.gains.pid_kd * d.pid.kd,
    );
    let ceiling = d.bound.map(|b| b * (1.0 + tuning.overshoot));
    let integral_time = kp / ki;
    let derivative_time = kd / kp;
    let mut params = PidParams::<3>::uniform(0.0, 0.0, 0.0, 1.0, period)
        .with_derivative_filter(d.gains.epsilon / tuning.l1)
        .with_anti_windup(AntiWindup::BackCalculation {
            tracking_time: (integral_time * derivative_time).sqrt(),
        })
        .with_limits(ceiling.map(|c| -c), ceiling)
        // The feed-forward of the known acceleration (gravity), clipped into the output limits:
        // with a far too heavy nominal mass it would ask for more than the actuators give.
        .with_bias(core::array::from_fn(|i| {
            (-scale[i] * d.kappa[i]).clamp(-ceiling[i], ceiling[i])
        }))
        .with_feed_forward(scale);
    params.kp = scale.map(|m| m * kp);
    params.ki = scale.map(|m| m * ki);
    params.kd = scale.map(|m| m * kd);
    Ok(Box::new(Pid::<f64, 3>::new(&params)?))
}

/// The command of a loop as a plain vector and a saturation flag.
#[must_use]
pub fn split(command: &ControlOutput<f64, 3>) -> (SVector<f64, 3>, bool) {
    (
        command.u,
        matches!(command.status, sat_control::Status::Saturated),
    )
}
