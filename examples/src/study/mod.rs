//! The comparison as an instrument: one tuning protocol for every family ([`tune`](mod@tune)), the
//! trade-off each family spans ([`pareto`](mod@pareto)), where each breaks as the nominal model drifts
//! from the truth ([`robustness`](mod@robustness)), the fault matrix ([`faults`](mod@faults)), the perch
//! impact as a controlled experiment ([`impact`](mod@impact)) and the Monte Carlo [`sweep`]. Every study flies the same [`crate::mission::Mission`] in parallel; this module
//! holds what they share: a mission's [`Sample`], a set's [`Summary`], the [`Job`]s and [`fly`].
//!
//! **The protocol** ([`tune`](mod@tune)). Every family searches its own free parameters (an
//! observer its bandwidth ratio `ρ` per loop; the PID its derivative filter ratio and its three
//! gains per loop) with the same budget of parameter vectors and the same derivative-free
//! [`search`](mod@search), minimising [`cost`] averaged over the tuning seeds ([`TUNING_SEEDS`]
//! by default) of the nominal scenario, a vector that fails on any tuning seed being excluded;
//! the result is reported on held-out seeds, which the configuration keeps disjoint from the
//! tuning seeds.
//!
//! **The statistics.** Every rate carries its Wilson 95 % interval and every mean a seeded
//! bootstrap 95 % interval ([`crate::stats`]); families are compared **paired**, on the same
//! seeds: McNemar with Newcombe's interval of the difference for success, a paired bootstrap
//! of the mean difference for errors. A comparison is *settled* when its interval excludes
//! zero (an order) or lies within the equivalence margin ([`SUCCESS_MARGIN`],
//! [`RELATIVE_MARGIN`]); the studies that add seeds in batches stop when every comparison is.

pub mod faults;
pub mod impact;
pub mod pareto;
pub mod records;
pub mod robustness;
pub mod search;
pub mod seeds;
pub mod shard;
pub mod sweep;
pub mod tune;

use rayon::prelude::*;

pub use faults::{
    FAULTS, Fault, FaultCell, fault_cells, fault_plan, faults, faults_csv, faults_report,
    fly_faults,
};
pub use impact::{
    IMPACT_OFFSETS, IMPACT_PERCHES, IMPACT_SPEEDS, ImpactCell, ImpactJob, PerchCase, fly_impact,
    impact, impact_csv, impact_plan, impact_report,
};
pub use pareto::{
    ParetoPoint, dominates, pareto, pareto_csv, pareto_plan, pareto_points, pareto_ratios,
    pareto_report,
};
pub use robustness::{
    Cell, ROBUSTNESS_RATIOS, Settle, limits, robustness, robustness_cells, robustness_cells_csv,
    robustness_csv, robustness_plan, robustness_report,
};
pub use seeds::Seeds;
pub use tune::{Evaluated, Tuned, evaluate, tune, tune_report};

use crate::error::Result;
use crate::flight::{Family, Tuning};
use crate::mission::{self, MissionResult};
use crate::record::Stat;
use crate::scenario::Scenario;
use crate::stats::{self, Interval, PairedDifference, PairedSuccess};

/// Seeds the protocol tunes on by default.
pub const TUNING_SEEDS: [u64; 6] = [101, 102, 103, 104, 105, 106];
/// Weight of the tilt set-point noise in the cost \[cm per degree\].
pub const NOISE_WEIGHT: f64 = 2.0;
/// Weight of the impact-rejection error in the cost \[cm per degree\].
pub const IMPACT_WEIGHT: f64 = 2.0;
/// Two success rates are equivalent when the 95 % interval of their paired difference lies
/// within ± this.
pub const SUCCESS_MARGIN: f64 = 0.10;
/// Two means are equivalent when the 95 % interval of their paired difference lies within ±
/// this fraction of their mean.
pub const RELATIVE_MARGIN: f64 = 0.10;
/// Seed of every bootstrap (each figure's own stream is derived from it).
pub const BOOTSTRAP_SEED: u64 = 0x5eed_b007;

/// The tables' definition of the gust-axis error (their `gust` column) \[cm\].
pub(crate) fn gust_legend() -> String {
    let (from, to) = crate::scenario::layout::WIND_WINDOW;
    format!(
        "gust: mean |y − y_ref| on the gust axis (world y) over the gust window t ∈ [{from}, {to}) s [cm]"
    )
}

/// The tables' definition of the tilt set-point noise (their `tilt noise` column) \[°\].
pub(crate) const TILT_NOISE_LEGEND: &str = "tilt noise: roll and pitch set-point noise in that window, √(Σ Δ² / 2(n − 1)) of successive position-loop set-points, roll and pitch pooled (RMS) [°]";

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
    /// Mean |attitude − set-point frozen at contact| over roll and pitch in the 1 s after the
    /// contact of whichever attempt gripped (the cost's impact term) \[deg\]; NaN without grip.
    pub rejection_error_deg: f64,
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
            rejection_error_deg: roll_pitch(&m.grip_rejection_deg),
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
/// [`NOISE_WEIGHT`] × tilt set-point noise \[deg\] + [`IMPACT_WEIGHT`] × the impact's own
/// response \[deg\]: attitude against the set-point frozen at contact, over the second after
/// the contact of whichever attempt gripped (every successful mission has one), so that the
/// sensor noise the live set-point carries is counted once, by the noise term. A failed
/// mission costs infinity.
#[must_use]
pub fn cost(sample: &Sample) -> f64 {
    let c = sample.position_error_cm
        + NOISE_WEIGHT * sample.tilt_noise_deg
        + IMPACT_WEIGHT * sample.rejection_error_deg;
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

/// Aggregate of a set of samples, every figure with its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Missions.
    pub missions: usize,
    /// Success rate (Wilson interval).
    pub success: Interval,
    /// Mean cost (infinite when any failed).
    pub cost: f64,
    /// Mean cost over the successful missions (NaN when none).
    pub cost_of_successes: f64,
    /// Mean gust-axis error \[cm\].
    pub gust_error_cm: Interval,
    /// Mean 3-axis position error \[cm\].
    pub position_error_cm: Interval,
    /// Mean impact-rejection error (first-attempt grips) \[deg\].
    pub impact_error_deg: Interval,
    /// Mean quiet-window error \[deg\].
    pub quiet_error_deg: Interval,
    /// Mean attitude error around the contact against the live set-point (paper-style
    /// window) \[deg\].
    pub contact_error_deg: Interval,
    /// Mean impact response against the frozen set-point, any gripping attempt (the cost's
    /// impact term) \[deg\].
    pub rejection_error_deg: Interval,
    /// Fraction of missions whose first attempt gripped (Wilson interval).
    pub first_attempt: Interval,
    /// Mean tilt set-point noise \[deg\].
    pub tilt_noise_deg: Interval,
    /// Mean command noise \[m/s²\].
    pub command_noise: Interval,
    /// The most frequent failure cause, if any failed.
    pub main_failure: Option<&'static str>,
}

/// The bootstrap interval of the mean of `figure` over `samples` (figure `k`'s own stream).
fn mean_interval(samples: &[Sample], k: u64, figure: fn(&Sample) -> f64) -> Interval {
    let values: Vec<f64> = samples.iter().map(figure).collect();
    stats::bootstrap_mean(&values, BOOTSTRAP_SEED ^ k)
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
        let count = |f: fn(&Sample) -> bool| samples.iter().filter(|s| f(s)).count();
        Summary {
            missions: samples.len(),
            success: stats::wilson(count(|s| s.success), samples.len()),
            cost: total / n,
            cost_of_successes: mean(samples.iter().filter(|s| s.success).map(cost)),
            gust_error_cm: mean_interval(samples, 1, |s| s.gust_error_cm),
            position_error_cm: mean_interval(samples, 2, |s| s.position_error_cm),
            impact_error_deg: mean_interval(samples, 3, |s| s.impact_error_deg),
            quiet_error_deg: mean_interval(samples, 4, |s| s.quiet_error_deg),
            contact_error_deg: mean_interval(samples, 5, |s| s.contact_error_deg),
            rejection_error_deg: mean_interval(samples, 6, |s| s.rejection_error_deg),
            first_attempt: stats::wilson(count(|s| s.first_attempt), samples.len()),
            tilt_noise_deg: mean_interval(samples, 7, |s| s.tilt_noise_deg),
            command_noise: mean_interval(samples, 8, |s| s.command_noise),
            main_failure: causes.first().map(|c| c.0),
        }
    }

    /// The bootstrap interval of the mean cost over the successful missions of `samples`.
    #[must_use]
    pub fn cost_interval_of_successes(&self, samples: &[Sample]) -> Interval {
        mean_interval(samples, 9, |s| if s.success { cost(s) } else { f64::NAN })
    }

    /// Every mission succeeded.
    #[must_use]
    pub fn all_succeeded(&self) -> bool {
        self.missions > 0 && self.success.estimate >= 1.0
    }
}

/// The pairs of `a` and `b` flown on the same seed, in `a`'s order.
fn pairs<'a>(a: &'a [Sample], b: &'a [Sample]) -> Vec<(&'a Sample, &'a Sample)> {
    a.iter()
        .filter_map(|x| b.iter().find(|y| y.seed == x.seed).map(|y| (x, y)))
        .collect()
}

/// Success of `a` against `b`, paired on the seeds both flew.
#[must_use]
pub fn compare_success(a: &[Sample], b: &[Sample]) -> PairedSuccess {
    let (x, y): (Vec<bool>, Vec<bool>) = pairs(a, b)
        .into_iter()
        .map(|(p, q)| (p.success, q.success))
        .unzip();
    stats::mcnemar(&x, &y)
}

/// `figure` of `a` minus that of `b`, paired on the seeds both flew (pairs where either is
/// not finite are left out by [`stats::paired_difference`]).
#[must_use]
pub fn compare(a: &[Sample], b: &[Sample], figure: impl Fn(&Sample) -> f64) -> PairedDifference {
    let (x, y): (Vec<f64>, Vec<f64>) = pairs(a, b)
        .into_iter()
        .map(|(p, q)| (figure(p), figure(q)))
        .unzip();
    stats::paired_difference(&x, &y, BOOTSTRAP_SEED)
}

/// What a paired comparison says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The interval of the difference excludes zero: the order is established.
    Ordered,
    /// The interval lies within the equivalence margin: no difference that matters.
    Equivalent,
    /// Neither, at this N.
    NotSettled,
}

impl Verdict {
    /// The verdict on a difference interval with equivalence margin `margin`.
    #[must_use]
    pub fn of(difference: &Interval, margin: f64) -> Self {
        if difference.excludes_zero() {
            Verdict::Ordered
        } else if difference.within(margin) {
            Verdict::Equivalent
        } else {
            Verdict::NotSettled
        }
    }

    /// The verdict on a paired success comparison ([`SUCCESS_MARGIN`]).
    #[must_use]
    pub fn of_success(c: &PairedSuccess) -> Self {
        Verdict::of(&c.difference, SUCCESS_MARGIN)
    }

    /// The verdict on a paired mean difference, the margin [`RELATIVE_MARGIN`] of `scale`.
    #[must_use]
    pub fn of_difference(c: &PairedDifference, scale: f64) -> Self {
        Verdict::of(&c.difference, RELATIVE_MARGIN * scale.abs())
    }

    /// Settled either way.
    #[must_use]
    pub fn settled(self) -> bool {
        self != Verdict::NotSettled
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Ordered => "ordered",
            Verdict::Equivalent => "equivalent",
            Verdict::NotSettled => "not settled",
        })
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

/// How fast a study flew: missions and closed-loop vehicle steps per second, per core.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Throughput {
    /// Missions flown.
    pub missions: usize,
    /// Closed-loop vehicle steps (1 kHz truth steps with the sensors, the flight computer, the
    /// mechanism and the perch) flown.
    pub steps: u64,
    /// Wall time \[s\].
    pub seconds: f64,
    /// Worker threads.
    pub threads: usize,
}

impl Throughput {
    /// Starts a measurement: the steps flown so far and the time.
    #[must_use]
    pub fn start() -> (u64, std::time::Instant) {
        (mission::steps_flown(), std::time::Instant::now())
    }

    /// The throughput since `start` for `missions` missions on rayon's threads.
    #[must_use]
    pub fn since(start: (u64, std::time::Instant), missions: usize) -> Self {
        Throughput {
            missions,
            steps: mission::steps_flown().saturating_sub(start.0),
            seconds: start.1.elapsed().as_secs_f64(),
            threads: rayon::current_num_threads(),
        }
    }
}

impl std::fmt::Display for Throughput {
    /// `N missions in T s: M missions/s, S vehicle-steps/s per core (C threads)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let per_s = |x: f64| {
            if self.seconds > 0.0 {
                x / self.seconds
            } else {
                f64::NAN
            }
        };
        write!(
            f,
            "{} missions in {:.1} s: {:.1} missions/s, {:.0} vehicle-steps/s per core ({} threads)",
            self.missions,
            self.seconds,
            per_s(self.missions as f64),
            per_s(self.steps as f64) / self.threads.max(1) as f64,
            self.threads
        )
    }
}
