//! The static pull test of the paper's Fig. 4(a), driven through the mechanism's dynamics.
//!
//! **The paper's test.** Thirteen wooden specimens of similar roughness, 30–90 mm at uniform
//! steps, five trials each; the mechanism is fully attached, then a GYJ-F100SS digital force gauge
//! with peak hold pulls at a constant speed and records the largest force before the mechanism
//! comes off. The force–diameter relation is "monomodal asymmetric"; with the 2.7 kg drone's
//! weight it defines the operating range 35–85 mm.
//!
//! **The simulation.** Each trial is a [`RigBody`] (the drone's mass at the mount point, weight
//! tared as on a bench: the gauge reads the pull-out force alone) that the strips grip through
//! the mechanism's own state machine (`trigger()`, closure, contact, pinch build-up), then a
//! gauge string (tension only, stiffness [`PullTestConfig::gauge_stiffness`]) whose far end moves
//! away from the perch at the gauge speed. The joint spring–damper stretches until its force
//! exceeds the capacity and the mechanism slips ([`perch_model::State::Slipped`]); the gauge's
//! peak hold (sampled every rig step) is the trial's result, and it keeps holding for
//! [`POST_DETACH_HOLD`] after the detachment as a real gauge does. Nothing evaluates F(d)
//! directly: the capacity enters only through the mechanism's slip check.
//!
//! **Trial-to-trial variation** (all \[est\], seeded; [`Variation`]): friction (the specimens'
//! roughness), the specimen's turned diameter, the mechanism's alignment on it, and the pull
//! direction. In this model the capacity is isotropic (the slip check compares the joint force's
//! magnitude with F(d)), so the pull direction changes only the transient, not the capacity; the
//! misalignment α makes the strips' plane cut the cylinder in an ellipse (axes d and d/cos α),
//! represented by the circle of equal perimeter.

use nalgebra::{UnitQuaternion, Vector3};
use perch_model::{MechanismParams, Perch, PinchCapstan, SplitLogNormal, State};
use rayon::prelude::*;

use super::{
    RIG_STEP, RigBody, WOOD_FRICTION, fit, item_rng, mean_std, mechanism_for, progress,
    static_capacity, uniform_in,
};
use crate::error::{Error, Result};

mod report;

pub use report::{report, summary_csv, trials_csv};

/// How long the gauge keeps pulling (and its peak hold keeps sampling) after the detachment \[s\].
pub const POST_DETACH_HOLD: f64 = 0.05;

/// The largest gauge travel of a trial before it is declared "no detachment" \[m\].
pub const MAX_TRAVEL: f64 = 0.08;

/// The seeded trial-to-trial variation, every entry \[est\] (the paper states none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variation {
    /// Relative standard deviation of the friction coefficient between trials \[-\]: specimens
    /// "of similar surface roughness", the silicone's state. 0.08 \[est\].
    pub friction_rel_std: f64,
    /// Standard deviation of a specimen's diameter about its nominal value \[m\]: turned wood.
    /// 0.3 mm \[est\].
    pub diameter_std: f64,
    /// Standard deviation of the angle between the strips' hinge and the specimen's axis \[rad\]
    /// (the mechanism is placed on the specimen by hand). 3° \[est\].
    pub misalignment_std: f64,
    /// Standard deviation of the pull direction's angle from the perch normal \[rad\], with a
    /// uniformly random azimuth. 3° \[est\].
    pub pull_angle_std: f64,
}

impl Variation {
    /// The defaults above.
    #[must_use]
    pub fn estimated() -> Self {
        Variation {
            friction_rel_std: 0.08,
            diameter_std: 0.3e-3,
            misalignment_std: 3f64.to_radians(),
            pull_angle_std: 3f64.to_radians(),
        }
    }

    /// No variation: every trial is the nominal one.
    #[must_use]
    pub fn none() -> Self {
        Variation {
            friction_rel_std: 0.0,
            diameter_std: 0.0,
            misalignment_std: 0.0,
            pull_angle_std: 0.0,
        }
    }
}

/// The pull test's set-up.
#[derive(Debug, Clone, PartialEq)]
pub struct PullTestConfig {
    /// Nominal specimen diameters \[m\]. The paper's thirteen: 30–90 mm in 5 mm steps.
    pub diameters: Vec<f64>,
    /// Trials per diameter. 5 \[paper\].
    pub trials: u32,
    /// Seed of the trial-to-trial variation.
    pub seed: u64,
    /// Speed of the gauge's far end \[m/s\]. 5 mm/s (300 mm/min, a typical test-stand speed)
    /// \[est\]; the paper says "constant" without a value.
    pub gauge_speed: f64,
    /// Stiffness of the gauge, hook and string in series \[N/m\]. 2·10⁴ \[est\].
    pub gauge_stiffness: f64,
    /// Friction coefficient of the specimens (the reference wood, [`WOOD_FRICTION`]).
    pub friction: f64,
    /// The trial-to-trial variation.
    pub variation: Variation,
    /// The mechanism.
    pub params: MechanismParams,
}

impl Default for PullTestConfig {
    fn default() -> Self {
        PullTestConfig {
            diameters: paper_diameters(),
            trials: 5,
            seed: 1,
            gauge_speed: 0.005,
            gauge_stiffness: 2.0e4,
            friction: WOOD_FRICTION,
            variation: Variation::estimated(),
            params: MechanismParams::paper_mechanism(),
        }
    }
}

/// The paper's thirteen specimen diameters, 30, 35, …, 90 mm \[m\].
#[must_use]
pub fn paper_diameters() -> Vec<f64> {
    (0..13).map(|i| 0.030 + 0.005 * f64::from(i)).collect()
}

impl PullTestConfig {
    /// Checks the set-up.
    ///
    /// # Errors
    /// The first bad entry, named.
    pub fn validate(&self) -> Result<()> {
        if self.diameters.is_empty() {
            return Err(Error::field("diameters", "[]", "at least one diameter"));
        }
        if let Some(d) = self
            .diameters
            .iter()
            .find(|d| !(d.is_finite() && **d > 0.005 && **d < 1.0))
        {
            return Err(Error::field("diameters", d, "(0.005, 1) m"));
        }
        if self.trials == 0 {
            return Err(Error::field("trials", self.trials, "[1, ∞)"));
        }
        if !(self.gauge_speed.is_finite() && self.gauge_speed > 0.0 && self.gauge_speed <= 10.0) {
            return Err(Error::field("gauge_speed", self.gauge_speed, "(0, 10] m/s"));
        }
        if !(self.gauge_stiffness.is_finite()
            && self.gauge_stiffness >= 1.0e2
            && self.gauge_stiffness <= 1.0e6)
        {
            return Err(Error::field(
                "gauge_stiffness",
                self.gauge_stiffness,
                "[1e2, 1e6] N/m",
            ));
        }
        if !(self.friction.is_finite() && self.friction > 0.0 && self.friction < 5.0) {
            return Err(Error::field("friction", self.friction, "(0, 5)"));
        }
        let v = &self.variation;
        for (name, x, max) in [
            ("friction_rel_std", v.friction_rel_std, 0.5),
            ("diameter_std", v.diameter_std, 0.005),
            ("misalignment_std", v.misalignment_std, 0.3),
            ("pull_angle_std", v.pull_angle_std, 0.5),
        ] {
            if !(x.is_finite() && (0.0..=max).contains(&x)) {
                return Err(Error::field(name, x, format!("[0, {max}]")));
            }
        }
        self.params
            .validate()
            .map_err(|e| Error::model("mechanism parameters", e))
    }
}

/// One trial's randomised set-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialSetup {
    /// Nominal diameter \[m\].
    pub nominal_diameter: f64,
    /// Trial index within its diameter.
    pub trial: u32,
    /// Friction coefficient.
    pub friction: f64,
    /// The specimen's actual diameter \[m\].
    pub diameter: f64,
    /// Angle between the strips' hinge and the specimen's axis \[rad\].
    pub misalignment: f64,
    /// Pull direction (unit, world), nominally −z (away from the bar, along its normal).
    pub pull_direction: Vector3<f64>,
}

impl TrialSetup {
    /// The nominal trial: no variation.
    #[must_use]
    pub fn nominal(diameter: f64, friction: f64) -> Self {
        TrialSetup {
            nominal_diameter: diameter,
            trial: 0,
            friction,
            diameter,
            misalignment: 0.0,
            pull_direction: -Vector3::z(),
        }
    }

    /// Trial `trial` at `diameter`, drawn from the config's seed and variation.
    #[must_use]
    pub fn drawn(config: &PullTestConfig, diameter_index: usize, trial: u32) -> Self {
        let diameter = config.diameters[diameter_index];
        let index = (diameter_index as u64) << 16 | u64::from(trial);
        let mut rng = item_rng(config.seed, 0x9017, index);
        let v = &config.variation;
        let friction = config.friction * (1.0 + v.friction_rel_std * rng.normal::<f64>()).max(0.2);
        let actual = diameter + v.diameter_std * rng.normal::<f64>();
        let misalignment = v.misalignment_std * rng.normal::<f64>();
        let polar = v.pull_angle_std * rng.normal::<f64>();
        let azimuth = uniform_in(&mut rng, 0.0, std::f64::consts::TAU);
        let tilt = UnitQuaternion::from_axis_angle(
            &nalgebra::Unit::new_normalize(Vector3::new(azimuth.cos(), azimuth.sin(), 0.0)),
            polar,
        );
        TrialSetup {
            nominal_diameter: diameter,
            trial,
            friction,
            diameter: actual,
            misalignment,
            pull_direction: tilt * -Vector3::z(),
        }
    }

    /// The diameter the model sees \[m\]: the circle with the perimeter of the ellipse the
    /// strips' plane cuts from the cylinder (axes d and d/cos α; Ramanujan's perimeter).
    #[must_use]
    pub fn effective_diameter(&self) -> f64 {
        let a = 0.5 * self.diameter / self.misalignment.cos().abs().max(0.2);
        let b = 0.5 * self.diameter;
        let h = ((a - b) / (a + b)).powi(2);
        let perimeter =
            std::f64::consts::PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
        perimeter / std::f64::consts::PI
    }
}

/// How a trial ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TrialOutcome {
    /// The strips gripped and the pull broke the grip.
    Detached,
    /// The strips closed without gripping (perch at most d₀ thick, or out of reach).
    NotGripped,
    /// The gauge travelled [`MAX_TRAVEL`] without a detachment.
    NoDetachment,
}

impl TrialOutcome {
    /// Lower-case name for files.
    #[must_use]
    pub fn slug(self) -> &'static str {
        match self {
            TrialOutcome::Detached => "detached",
            TrialOutcome::NotGripped => "not_gripped",
            TrialOutcome::NoDetachment => "no_detachment",
        }
    }
}

/// One trial's measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialResult {
    /// The set-up.
    pub setup: TrialSetup,
    /// Gauge speed \[m/s\].
    pub gauge_speed: f64,
    /// The gauge's peak-hold reading \[N\] (0 when the strips did not grip).
    pub peak_force: f64,
    /// The model's static capacity F(d) for this trial's effective diameter and friction \[N\].
    pub static_capacity: f64,
    /// Time from the start of the pull to the detachment \[s\].
    pub time_to_detach: Option<f64>,
    /// Gauge travel at the detachment \[m\].
    pub travel_at_detach: Option<f64>,
    /// How it ended.
    pub outcome: TrialOutcome,
}

impl TrialResult {
    /// Peak-hold reading over the static capacity (`None` when the capacity is 0).
    #[must_use]
    pub fn peak_over_capacity(&self) -> Option<f64> {
        (self.static_capacity > 0.0).then(|| self.peak_force / self.static_capacity)
    }
}

/// Runs one trial through the mechanism's dynamics.
///
/// # Errors
/// An invalid set-up, or a mechanism error (none is expected with a valid one).
pub fn run_trial(
    setup: &TrialSetup,
    gauge_speed: f64,
    gauge_stiffness: f64,
    params: &MechanismParams,
) -> Result<TrialResult> {
    let d_model = setup.effective_diameter();
    let perch = Perch::horizontal_y(d_model).map_err(|e| Error::model("perch", e))?;
    let mut mech = mechanism_for(params, setup.friction)?;
    let capacity = mech.capacity(d_model);
    let dt = RIG_STEP;
    // Attach: the mechanism is placed on the specimen (mount point touching it, at rest) and
    // triggered; the body is held while the strips close and the pinch builds, as on the bench.
    let mut body = RigBody::below(params.drone_mass, &perch, 0.0, setup.misalignment);
    mech.trigger()
        .map_err(|e| Error::model("mechanism trigger", e))?;
    let mut t = 0.0;
    while matches!(mech.state(), State::Triggered | State::Closing) && t < 1.0 {
        mech.step(dt, &body.kinematics(perch))
            .map_err(|e| Error::model("mechanism step", e))?;
        t += dt;
    }
    let not_gripped = TrialResult {
        setup: *setup,
        gauge_speed,
        peak_force: 0.0,
        static_capacity: capacity,
        time_to_detach: None,
        travel_at_detach: None,
        outcome: TrialOutcome::NotGripped,
    };
    if mech.state() != State::Gripped {
        return Ok(not_gripped);
    }
    // "Following complete attachment": wait out the pinch build-up and a settling margin.
    let attach = params.pinch_time + 0.02;
    let mut wrench = mech
        .step(attach, &body.kinematics(perch))
        .map_err(|e| Error::model("mechanism step", e))?;
    // The pull: the string's far end starts where the body is (string just taut) and moves
    // along the pull direction at the gauge speed.
    let u = setup.pull_direction;
    let start = body.position;
    let mut peak: f64 = 0.0;
    let mut pull_time = 0.0;
    let mut detached_at: Option<f64> = None;
    let max_time = MAX_TRAVEL / gauge_speed;
    loop {
        pull_time += dt;
        let far_end = start + u * (gauge_speed * pull_time);
        // The gauge reads the string's tension, the force it applies over this step.
        let stretch = (far_end - body.position).dot(&u);
        let tension = gauge_stiffness * stretch.max(0.0);
        peak = peak.max(tension);
        body.advance(&(wrench.force + u * tension), dt);
        wrench = mech
            .step(dt, &body.kinematics(perch))
            .map_err(|e| Error::model("mechanism step", e))?;
        if detached_at.is_none() && mech.state() == State::Slipped {
            detached_at = Some(pull_time);
        }
        match detached_at {
            Some(t_detach) if pull_time >= t_detach + POST_DETACH_HOLD => break,
            None if pull_time >= max_time => break,
            _ => {}
        }
    }
    Ok(TrialResult {
        setup: *setup,
        gauge_speed,
        peak_force: peak,
        static_capacity: capacity,
        time_to_detach: detached_at,
        travel_at_detach: detached_at.map(|t| t * gauge_speed),
        outcome: if detached_at.is_some() {
            TrialOutcome::Detached
        } else {
            TrialOutcome::NoDetachment
        },
    })
}

/// One diameter's statistics over its trials.
#[derive(Debug, Clone, PartialEq)]
pub struct DiameterSummary {
    /// Nominal diameter \[m\].
    pub diameter: f64,
    /// Mean peak-hold force \[N\].
    pub mean: f64,
    /// Sample standard deviation \[N\].
    pub std: f64,
    /// Smallest and largest trial \[N\].
    pub min: f64,
    /// Largest trial \[N\].
    pub max: f64,
    /// Trials in which the strips gripped.
    pub gripped: usize,
    /// Mean peak over the trial's own static capacity (over gripped trials).
    pub mean_peak_over_capacity: Option<f64>,
    /// The nominal model's static capacity F(d) at the reference friction \[N\].
    pub nominal_capacity: f64,
}

/// The whole study.
#[derive(Debug, Clone)]
pub struct PullStudy {
    /// The set-up.
    pub config: PullTestConfig,
    /// Every trial, by diameter then trial.
    pub trials: Vec<TrialResult>,
    /// Per-diameter statistics.
    pub summaries: Vec<DiameterSummary>,
    /// The split log-normal fitted to every reading (zeros of the trials that did not grip
    /// included).
    pub fit: Option<SplitLogNormal<f64>>,
    /// Where the fit crosses the drone's weight \[m\].
    pub operational_range: Option<(f64, f64)>,
    /// Where the per-diameter means cross the weight (linear interpolation) \[m\].
    pub range_from_means: Option<(f64, f64)>,
    /// The drone's weight \[N\].
    pub weight: f64,
}

/// The readings the fit is made on: (nominal diameter \[m\], peak force \[N\]) of every trial
/// that ended (a detachment, or 0 N where the strips did not grip).
fn fit_points(trials: &[TrialResult]) -> Vec<(f64, f64)> {
    trials
        .iter()
        .filter(|t| in_the_fit(t))
        .map(|t| (t.setup.nominal_diameter, t.peak_force))
        .collect()
}

/// Whether the trial's reading is one the fit is made on: every trial but one whose gauge
/// travelled [`MAX_TRAVEL`] without a detachment (its peak is not the grip's capacity).
fn in_the_fit(trial: &TrialResult) -> bool {
    trial.outcome != TrialOutcome::NoDetachment
}

impl PullStudy {
    /// The readings [`PullStudy::fit`] was made on (see [`fit::split_log_normal`]).
    #[must_use]
    pub fn fit_points(&self) -> Vec<(f64, f64)> {
        fit_points(&self.trials)
    }
}

/// Runs every trial (in parallel; the result does not depend on the thread count), fits and
/// reads off the operational range.
///
/// # Errors
/// An invalid config, or a trial's error.
pub fn run_study(config: &PullTestConfig, show_progress: bool) -> Result<PullStudy> {
    config.validate()?;
    let setups: Vec<TrialSetup> = (0..config.diameters.len())
        .flat_map(|i| (0..config.trials).map(move |k| (i, k)))
        .map(|(i, k)| TrialSetup::drawn(config, i, k))
        .collect();
    let bar = progress(setups.len() as u64, show_progress, "pull trials");
    let trials: Vec<TrialResult> = setups
        .par_iter()
        .map(|s| {
            let r = run_trial(
                s,
                config.gauge_speed,
                config.gauge_stiffness,
                &config.params,
            );
            bar.inc(1);
            r
        })
        .collect::<Result<_, _>>()?;
    bar.finish_and_clear();
    let weight = config.params.weight();
    let summaries: Vec<DiameterSummary> = config
        .diameters
        .iter()
        .map(|&d| {
            let here: Vec<&TrialResult> = trials
                .iter()
                .filter(|t| t.setup.nominal_diameter.to_bits() == d.to_bits())
                .collect();
            let peaks: Vec<f64> = here.iter().map(|t| t.peak_force).collect();
            let (mean, std) = mean_std(&peaks);
            let ratios: Vec<f64> = here.iter().filter_map(|t| t.peak_over_capacity()).collect();
            DiameterSummary {
                diameter: d,
                mean,
                std,
                min: peaks.iter().copied().fold(f64::INFINITY, f64::min),
                max: peaks.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                gripped: here
                    .iter()
                    .filter(|t| t.outcome != TrialOutcome::NotGripped)
                    .count(),
                mean_peak_over_capacity: (!ratios.is_empty()).then(|| mean_std(&ratios).0),
                nominal_capacity: static_capacity(d, config.friction),
            }
        })
        .collect();
    // Every reading, zeros included: a specimen the strips cannot pinch reads 0 on the gauge,
    // and it is the only data that bounds the curve's steep side.
    let points = fit_points(&trials);
    let fit = fit::split_log_normal(&points).ok();
    let operational_range = fit
        .as_ref()
        .and_then(|f| fit::crossings(f, f.peak_diameter(), weight, 0.005, 0.5));
    let means: Vec<(f64, f64)> = summaries.iter().map(|s| (s.diameter, s.mean)).collect();
    let range_from_means = fit::crossings_piecewise(&means, weight);
    Ok(PullStudy {
        config: config.clone(),
        trials,
        summaries,
        fit,
        operational_range,
        range_from_means,
        weight,
    })
}

/// The peak-hold force over the static capacity for a nominal trial (no variation) at each gauge
/// speed: where the simulated gauge stops reading the static capacity.
///
/// # Errors
/// A trial's error.
pub fn speed_sweep(
    config: &PullTestConfig,
    diameter: f64,
    speeds: &[f64],
) -> Result<Vec<TrialResult>> {
    speeds
        .par_iter()
        .map(|&v| {
            run_trial(
                &TrialSetup::nominal(diameter, config.friction),
                v,
                config.gauge_stiffness,
                &config.params,
            )
        })
        .collect()
}

/// Gauge speeds of the rate check \[m/s\].
pub const SWEEP_SPEEDS: [f64; 6] = [0.001, 0.005, 0.05, 0.2, 0.5, 2.0];

/// The nominal capacity model (reference friction), for plotting.
#[must_use]
pub fn nominal_model(config: &PullTestConfig) -> Option<PinchCapstan<f64>> {
    super::capacity_for_friction(config.friction).ok()
}
