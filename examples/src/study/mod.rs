//! The comparison as an instrument: one tuning protocol for every family ([`tune`](mod@tune)), the
//! trade-off each family spans ([`pareto`](mod@pareto)), where each breaks as the nominal model drifts
//! from the truth ([`robustness`](mod@robustness)), the fault matrix ([`faults`](mod@faults)) and the Monte Carlo
//! [`sweep`]. Every study flies the same [`crate::mission::Mission`] in parallel; this module
//! holds what they share: a mission's [`Sample`], a set's [`Summary`], the [`Job`]s and [`fly`].
//!
//! **The protocol.** Each family has one free parameter per loop, the bandwidth ratio `ρ`
//! (observer `ε = l2/(ρω)`; the PID's derivative filter `ε/l1`). For every family alike, the
//! ratio pair is chosen on a grid, [`RATIO_GRID`]² (position × attitude), by minimising
//! [`cost`] averaged over the [`TUNING_SEEDS`] of the nominal scenario, a pair that fails on
//! any tuning seed being excluded; the result is reported on the disjoint [`HELD_OUT_SEEDS`].

pub mod faults;
pub mod impact;
pub mod pareto;
pub mod robustness;
pub mod sweep;
pub mod tune;

use rayon::prelude::*;

pub use faults::{FAULTS, Fault, FaultCell, faults, faults_report};
pub use impact::{
    IMPACT_OFFSETS, IMPACT_PERCHES, IMPACT_SPEEDS, ImpactCell, PerchCase, impact, impact_csv,
    impact_report,
};
pub use pareto::{ParetoPoint, pareto, pareto_csv, pareto_ratios, pareto_report};
pub use robustness::{
    Cell, ROBUSTNESS_RATIOS, limits, robustness, robustness_csv, robustness_report,
};
pub use tune::{Tuned, evaluate, tune, tune_report};

use crate::error::Result;
use crate::flight::{Family, Tuning};
use crate::mission::{self, MissionResult};
use crate::record::Stat;
use crate::scenario::Scenario;

/// Seeds the protocol tunes on.
pub const TUNING_SEEDS: [u64; 6] = [101, 102, 103, 104, 105, 106];
/// Seeds the tuned families are reported on; never used for tuning.
pub const HELD_OUT_SEEDS: [u64; 8] = [201, 202, 203, 204, 205, 206, 207, 208];
/// The ratio grid of the protocol, per loop.
pub const RATIO_GRID: [f64; 8] = [1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0];
/// Weight of the tilt set-point noise in the cost \[cm per degree\].
pub const NOISE_WEIGHT: f64 = 2.0;
/// Weight of the impact-rejection error in the cost \[cm per degree\].
pub const IMPACT_WEIGHT: f64 = 2.0;

/// What one mission contributes to a study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The seed flown.
    pub seed: u64,
    /// Perched, escaped and landed.
    pub success: bool,
    /// One word: perched, missed, slipped, lost-tracking, tilt, crashed, incomplete.
    pub cause: &'static str,
    /// Mean |e| on the gust axis (world y) over the gust window \[cm\].
    pub gust_error_cm: f64,
    /// Mean |e| over all three axes in the gust window \[cm\].
    pub position_error_cm: f64,
    /// Mean |attitude − set-point frozen at contact| over roll and pitch in the 1 s after a
    /// first-attempt grip \[deg\]; NaN when the first attempt missed.
    pub impact_error_deg: f64,
    /// The same over the quiet window before contact \[deg\].
    pub quiet_error_deg: f64,
    /// Mean |attitude − live set-point| over roll and pitch in the paper-style window around
    /// the contact of whichever attempt gripped \[deg\]; NaN without contact.
    pub contact_error_deg: f64,
    /// The first attempt gripped.
    pub first_attempt: bool,
    /// Noise of the tilt set-point in the gust window \[deg\].
    pub tilt_noise_deg: f64,
    /// Noise of the horizontal force command per unit nominal mass \[m/s²\].
    pub command_noise: f64,
    /// Time the position law or the tilt limit saturated \[s\].
    pub saturated_s: f64,
}

impl Sample {
    /// The study's view of a mission.
    #[must_use]
    pub fn of(result: &MissionResult) -> Self {
        let m = &result.metrics;
        let roll_pitch =
            |s: &Option<[Stat; 3]>| s.map_or(f64::NAN, |a| 0.5 * (a[0].mean_abs + a[1].mean_abs));
        let p = m.position_error_cm;
        Sample {
            seed: result.scenario.seed,
            success: result.outcome.success,
            cause: result.outcome.cause(),
            gust_error_cm: p[1].mean_abs,
            position_error_cm: (p[0].mean_abs + p[1].mean_abs + p[2].mean_abs) / 3.0,
            impact_error_deg: roll_pitch(&m.impact_rejection_deg),
            quiet_error_deg: roll_pitch(&m.quiet_rejection_deg),
            contact_error_deg: if m.contact_time.is_some() {
                roll_pitch(&Some(m.attitude_error_deg))
            } else {
                f64::NAN
            },
            first_attempt: m.first_attempt_gripped,
            tilt_noise_deg: m.tilt_setpoint_noise_deg,
            command_noise: m.command_noise,
            saturated_s: m.position_saturated_s,
        }
    }
}

/// The protocol's cost of one mission: position error \[cm\] (mean |e| over the three axes in
/// the gust window: the gust axis, and the other two, where a poorly damped loop shows) +
/// [`NOISE_WEIGHT`] × tilt
/// set-point noise \[deg\] + [`IMPACT_WEIGHT`] × attitude error around the contact \[deg\]
/// (the paper-style window, whichever attempt gripped: every successful mission has one). A
/// failed mission costs infinity.
#[must_use]
pub fn cost(sample: &Sample) -> f64 {
    let c = sample.position_error_cm
        + NOISE_WEIGHT * sample.tilt_noise_deg
        + IMPACT_WEIGHT * sample.contact_error_deg;
    if sample.success && c.is_finite() {
        c
    } else {
        f64::INFINITY
    }
}

/// Mean of the finite values (NaN when none).
#[must_use]
pub fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values
        .filter(|v| v.is_finite())
        .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { f64::NAN } else { sum / n as f64 }
}

/// Aggregate of a set of samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Missions.
    pub missions: usize,
    /// Fraction that succeeded.
    pub success_rate: f64,
    /// Mean cost (infinite when any failed).
    pub cost: f64,
    /// Mean gust-axis error \[cm\].
    pub gust_error_cm: f64,
    /// Mean 3-axis position error \[cm\].
    pub position_error_cm: f64,
    /// Mean impact-rejection error \[deg\].
    pub impact_error_deg: f64,
    /// Mean quiet-window error \[deg\].
    pub quiet_error_deg: f64,
    /// Mean attitude error around the contact (paper-style window) \[deg\].
    pub contact_error_deg: f64,
    /// Fraction of missions whose first attempt gripped.
    pub first_attempt_rate: f64,
    /// Mean tilt set-point noise \[deg\].
    pub tilt_noise_deg: f64,
    /// Mean command noise \[m/s²\].
    pub command_noise: f64,
    /// The most frequent failure cause, if any failed.
    pub main_failure: Option<&'static str>,
}

impl Summary {
    /// Summarises `samples`.
    #[must_use]
    pub fn of(samples: &[Sample]) -> Self {
        let n = samples.len().max(1) as f64;
        let mut causes: Vec<(&'static str, usize)> = Vec::new();
        for s in samples.iter().filter(|s| !s.success) {
            match causes.iter_mut().find(|(c, _)| *c == s.cause) {
                Some(entry) => entry.1 += 1,
                None => causes.push((s.cause, 1)),
            }
        }
        causes.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
        let total: f64 = samples.iter().map(cost).sum();
        Summary {
            missions: samples.len(),
            success_rate: samples.iter().filter(|s| s.success).count() as f64 / n,
            cost: total / n,
            gust_error_cm: mean(samples.iter().map(|s| s.gust_error_cm)),
            position_error_cm: mean(samples.iter().map(|s| s.position_error_cm)),
            impact_error_deg: mean(samples.iter().map(|s| s.impact_error_deg)),
            quiet_error_deg: mean(samples.iter().map(|s| s.quiet_error_deg)),
            contact_error_deg: mean(samples.iter().map(|s| s.contact_error_deg)),
            first_attempt_rate: samples.iter().filter(|s| s.first_attempt).count() as f64 / n,
            tilt_noise_deg: mean(samples.iter().map(|s| s.tilt_noise_deg)),
            command_noise: mean(samples.iter().map(|s| s.command_noise)),
            main_failure: causes.first().map(|c| c.0),
        }
    }
}

/// One job of a study: a family with its tuning, a scenario.
#[derive(Debug, Clone)]
pub struct Job {
    /// Index of the study point the job belongs to.
    pub point: usize,
    /// The family.
    pub family: Family,
    /// Its tuning.
    pub tuning: Tuning,
    /// The scenario.
    pub scenario: Scenario,
}

/// The samples of study point `point`, in job order.
pub(crate) fn samples_of(jobs: &[Job], samples: &[Sample], point: usize) -> Vec<Sample> {
    jobs.iter()
        .zip(samples)
        .filter(|(j, _)| j.point == point)
        .map(|(_, s)| *s)
        .collect()
}

/// Flies `jobs` in parallel (with a progress bar when `progress`), in job order.
///
/// # Errors
/// A mission that could not be set up.
pub fn fly(jobs: &[Job], progress: bool, what: &str) -> Result<Vec<Sample>> {
    let bar = progress_bar(
        jobs.len() as u64,
        progress,
        &format!("{what}: {{bar:40}} {{pos}}/{{len}} missions, {{per_sec}}, eta {{eta}}"),
    );
    let out = jobs
        .par_iter()
        .map(|job| {
            let result = mission::run(job.family, &job.scenario, &job.tuning);
            bar.inc(1);
            result.map(|r| Sample::of(&r))
        })
        .collect::<Result<Vec<_>, _>>();
    bar.finish_and_clear();
    out
}

/// The conditions a study flies in: the nominal scenario of each seed with these changes.
#[derive(Debug, Clone, PartialEq)]
pub struct Conditions {
    /// The scenario every seed starts from (its seed is replaced).
    pub base: Scenario,
}

impl Conditions {
    /// The scenario of `seed`.
    #[must_use]
    pub fn scenario(&self, seed: u64) -> Scenario {
        let mut s = self.base.clone();
        s.seed = seed;
        s
    }
}

impl Default for Conditions {
    fn default() -> Self {
        Conditions {
            base: Scenario::nominal(0),
        }
    }
}

/// A progress bar of `len` steps drawn with the indicatif `template` when `show`, else a hidden
/// one (every study and the mechanism experiments share it).
#[must_use]
pub fn progress_bar(len: u64, show: bool, template: &str) -> indicatif::ProgressBar {
    let bar = if show {
        indicatif::ProgressBar::new(len)
    } else {
        indicatif::ProgressBar::hidden()
    };
    if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
        bar.set_style(style);
    }
    bar
}
