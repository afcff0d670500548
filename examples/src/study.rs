//! The comparison as an instrument: one tuning protocol for every family ([`tune`]), the
//! trade-off each family spans ([`pareto`]), and where each breaks as the nominal model drifts
//! from the truth ([`robustness`]). Every study flies the same [`crate::mission::Mission`] in parallel.
//!
//! **The protocol.** Each family has one free parameter per loop, the bandwidth ratio `ρ`
//! (observer `ε = l2/(ρω)`; the PID's derivative filter `ε/l1`). For every family alike, the
//! ratio pair is chosen on a grid, [`RATIO_GRID`]² (position × attitude), by minimising
//! [`cost`] averaged over the [`TUNING_SEEDS`] of the nominal scenario, a pair that fails on
//! any tuning seed being excluded; the result is reported on the disjoint [`HELD_OUT_SEEDS`].

use std::fmt::Write as _;

use rayon::prelude::*;

use crate::controllers::{Family, LoopRatios, Tuning};
use crate::mission::{self, MissionResult};
use crate::output::progress_bar;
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
        let roll_pitch = |s: &Option<[crate::metrics::Stat; 3]>| {
            s.map_or(f64::NAN, |a| 0.5 * (a[0].mean_abs + a[1].mean_abs))
        };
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
fn samples_of(jobs: &[Job], samples: &[Sample], point: usize) -> Vec<Sample> {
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
pub fn fly(jobs: &[Job], progress: bool, what: &str) -> Result<Vec<Sample>, String> {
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

/// What [`tune`] found for one family.
#[derive(Debug, Clone, PartialEq)]
pub struct Tuned {
    /// The family.
    pub family: Family,
    /// The chosen ratios.
    pub ratios: LoopRatios,
    /// Its summary on the tuning seeds.
    pub on_tuning: Summary,
    /// Every grid point's summary on the tuning seeds, (ρ_p, ρ_a, summary).
    pub grid: Vec<(f64, f64, Summary)>,
}

/// The protocol: for each family, the [`RATIO_GRID`]² pair of least mean [`cost`] over
/// `seeds` (normally [`TUNING_SEEDS`]); ties go to the smaller ratios (the quieter design).
///
/// # Errors
/// A mission that could not be set up, or a family with no grid point that succeeds on every
/// tuning seed.
pub fn tune(
    families: &[Family],
    seeds: &[u64],
    conditions: &Conditions,
    base: &Tuning,
    progress: bool,
) -> Result<Vec<Tuned>, String> {
    let mut points = Vec::new();
    for &family in families {
        for &rp in &RATIO_GRID {
            for &ra in &RATIO_GRID {
                points.push((family, rp, ra));
            }
        }
    }
    let jobs: Vec<Job> = points
        .iter()
        .enumerate()
        .flat_map(|(point, &(family, rp, ra))| {
            let tuning = base.with_ratios(
                family,
                LoopRatios {
                    position: rp,
                    attitude: ra,
                },
            );
            seeds.iter().map(move |&seed| Job {
                point,
                family,
                tuning,
                scenario: conditions.scenario(seed),
            })
        })
        .collect();
    let samples = fly(&jobs, progress, "tune")?;
    let mut out = Vec::new();
    for &family in families {
        let mut grid = Vec::new();
        let mut best: Option<(f64, f64, Summary)> = None;
        for (point, &(f, rp, ra)) in points.iter().enumerate() {
            if f != family {
                continue;
            }
            let of_point = samples_of(&jobs, &samples, point);
            let summary = Summary::of(&of_point);
            if summary.cost.is_finite() && best.is_none_or(|b| summary.cost < b.2.cost) {
                best = Some((rp, ra, summary));
            }
            grid.push((rp, ra, summary));
        }
        let (rp, ra, on_tuning) = best.ok_or_else(|| {
            format!("{family}: no ratio pair on the grid succeeds on every tuning seed")
        })?;
        out.push(Tuned {
            family,
            ratios: LoopRatios {
                position: rp,
                attitude: ra,
            },
            on_tuning,
            grid,
        });
    }
    Ok(out)
}

/// The tuned families evaluated on `seeds` (normally [`HELD_OUT_SEEDS`]).
///
/// # Errors
/// A mission that could not be set up.
pub fn evaluate(
    families: &[Family],
    tuning: &Tuning,
    seeds: &[u64],
    conditions: &Conditions,
    progress: bool,
) -> Result<Vec<(Family, Summary)>, String> {
    let jobs: Vec<Job> = families
        .iter()
        .enumerate()
        .flat_map(|(point, &family)| {
            seeds.iter().map(move |&seed| Job {
                point,
                family,
                tuning: *tuning,
                scenario: conditions.scenario(seed),
            })
        })
        .collect();
    let samples = fly(&jobs, progress, "evaluate")?;
    Ok(families
        .iter()
        .enumerate()
        .map(|(point, &family)| {
            let of = samples_of(&jobs, &samples, point);
            (family, Summary::of(&of))
        })
        .collect())
}

/// The text report of a tuning run.
#[must_use]
pub fn tune_report(tuned: &[Tuned], held_out: &[(Family, Summary)]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Tuning protocol: ρ_p, ρ_a ∈ {RATIO_GRID:?}; cost = 3-axis mean |e| in the gust window [cm] + {NOISE_WEIGHT} × tilt set-point noise [deg] + {IMPACT_WEIGHT} × attitude |e| around contact [deg]; success required; tuning seeds {TUNING_SEEDS:?}, held-out seeds {HELD_OUT_SEEDS:?}"
    );
    let _ = writeln!(
        out,
        "{:<14} | {:>5} {:>5} | {:>8} | {:>8} | {:>8} | {:>8} | {:>9} | {:>9} | {:>9} | {:>8} | {:>8} | {:>7}",
        "family",
        "ρ_p",
        "ρ_a",
        "seeds",
        "success",
        "cost",
        "pos [cm]",
        "gust [cm]",
        "noise [°]",
        "contact°",
        "impact°",
        "quiet°",
        "1st att"
    );
    for t in tuned {
        for (label, s) in [
            ("tuning", Some(t.on_tuning)),
            (
                "held-out",
                held_out.iter().find(|(f, _)| *f == t.family).map(|x| x.1),
            ),
        ] {
            let Some(s) = s else { continue };
            let _ = writeln!(
                out,
                "{:<14} | {:>5.1} {:>5.1} | {:>8} | {:>7.0}% | {:>8.2} | {:>8.2} | {:>9.2} | {:>9.3} | {:>9.3} | {:>8.3} | {:>8.3} | {:>6.0}%",
                t.family.to_string(),
                t.ratios.position,
                t.ratios.attitude,
                label,
                100.0 * s.success_rate,
                s.cost,
                s.position_error_cm,
                s.gust_error_cm,
                s.tilt_noise_deg,
                s.contact_error_deg,
                s.impact_error_deg,
                s.quiet_error_deg,
                100.0 * s.first_attempt_rate
            );
        }
    }
    out
}

/// One point of a Pareto scan.
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoPoint {
    /// The family.
    pub family: Family,
    /// The ratio used in both loops.
    pub rho: f64,
    /// The summary over the scan's seeds.
    pub summary: Summary,
}

/// The ratios a Pareto scan of `points` visits: geometric from 1 to 12.
#[must_use]
pub fn pareto_ratios(points: usize) -> Vec<f64> {
    let n = points.max(2);
    (0..n)
        .map(|i| 12f64.powf(i as f64 / (n - 1) as f64))
        .map(|r| (r * 100.0).round() / 100.0)
        .collect()
}

/// For each family, the same ρ in both loops scanned over `ratios`, flown on `seeds`.
///
/// # Errors
/// A mission that could not be set up.
pub fn pareto(
    families: &[Family],
    ratios: &[f64],
    seeds: &[u64],
    conditions: &Conditions,
    base: &Tuning,
    progress: bool,
) -> Result<Vec<ParetoPoint>, String> {
    let points: Vec<(Family, f64)> = families
        .iter()
        .flat_map(|&f| ratios.iter().map(move |&r| (f, r)))
        .collect();
    let jobs: Vec<Job> = points
        .iter()
        .enumerate()
        .flat_map(|(point, &(family, rho))| {
            let tuning = base.with_ratios(family, LoopRatios::both(rho));
            seeds.iter().map(move |&seed| Job {
                point,
                family,
                tuning,
                scenario: conditions.scenario(seed),
            })
        })
        .collect();
    let samples = fly(&jobs, progress, "pareto")?;
    Ok(points
        .iter()
        .enumerate()
        .map(|(point, &(family, rho))| {
            let of = samples_of(&jobs, &samples, point);
            ParetoPoint {
                family,
                rho,
                summary: Summary::of(&of),
            }
        })
        .collect())
}

/// The Pareto scan as CSV.
#[must_use]
pub fn pareto_csv(points: &[ParetoPoint]) -> String {
    let mut out = String::from(
        "family,rho,missions,success_rate,gust_error_cm,position_error_cm,impact_error_deg,quiet_error_deg,tilt_noise_deg,command_noise_mps2\n",
    );
    for p in points {
        let s = &p.summary;
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{}",
            p.family.slug(),
            p.rho,
            s.missions,
            s.success_rate,
            s.gust_error_cm,
            s.position_error_cm,
            s.impact_error_deg,
            s.quiet_error_deg,
            s.tilt_noise_deg,
            s.command_noise
        );
    }
    out
}

/// The Pareto scan as a table, with each family's non-dominated points marked (`*`: no
/// other point of any family has both a smaller gust error and a smaller tilt noise).
#[must_use]
pub fn pareto_report(points: &[ParetoPoint]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<14} | {:>6} | {:>7} | {:>9} | {:>9} | {:>9} | {:>9} | {:>9} | front",
        "family", "ρ", "success", "gust [cm]", "noise [°]", "cmd m/s²", "impact°", "quiet°"
    );
    for p in points {
        let s = &p.summary;
        let dominated = points.iter().any(|q| {
            q.summary.success_rate >= 1.0
                && q.summary.gust_error_cm < s.gust_error_cm
                && q.summary.tilt_noise_deg < s.tilt_noise_deg
        });
        let _ = writeln!(
            out,
            "{:<14} | {:>6.2} | {:>6.0}% | {:>9.2} | {:>9.3} | {:>9.3} | {:>9.3} | {:>9.3} | {}",
            p.family.to_string(),
            p.rho,
            100.0 * s.success_rate,
            s.gust_error_cm,
            s.tilt_noise_deg,
            s.command_noise,
            s.impact_error_deg,
            s.quiet_error_deg,
            if !dominated && s.success_rate >= 1.0 {
                "*"
            } else {
                ""
            }
        );
    }
    out
}

/// The nominal/true ratios a robustness grid visits, per axis (1 included).
pub const ROBUSTNESS_RATIOS: [f64; 8] = [0.2, 0.4, 0.7, 1.0, 1.5, 2.5, 5.0, 10.0];

/// One cell of the robustness grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// The family.
    pub family: Family,
    /// `m0/m`.
    pub mass_ratio: f64,
    /// `M0/M`.
    pub inertia_ratio: f64,
    /// Over the cell's seeds.
    pub summary: Summary,
    /// Every mission of the cell.
    pub samples: Vec<Sample>,
}

/// Every family × `mass_ratios` × `inertia_ratios`, the truth fixed, flown on `seeds` with
/// the tuned ratios.
///
/// # Errors
/// A mission that could not be set up.
pub fn robustness(
    families: &[Family],
    mass_ratios: &[f64],
    inertia_ratios: &[f64],
    seeds: &[u64],
    conditions: &Conditions,
    tuning: &Tuning,
    progress: bool,
) -> Result<Vec<Cell>, String> {
    let mut cells = Vec::new();
    for &family in families {
        for &m in mass_ratios {
            for &i in inertia_ratios {
                cells.push((family, m, i));
            }
        }
    }
    let jobs: Vec<Job> = cells
        .iter()
        .enumerate()
        .flat_map(|(point, &(family, m, i))| {
            seeds.iter().map(move |&seed| {
                let mut scenario = conditions.scenario(seed);
                scenario.nominal_mass_ratio = m;
                scenario.nominal_inertia_ratio = i;
                Job {
                    point,
                    family,
                    tuning: *tuning,
                    scenario,
                }
            })
        })
        .collect();
    let samples = fly(&jobs, progress, "robustness")?;
    Ok(cells
        .iter()
        .enumerate()
        .map(|(point, &(family, m, i))| {
            let of = samples_of(&jobs, &samples, point);
            Cell {
                family,
                mass_ratio: m,
                inertia_ratio: i,
                summary: Summary::of(&of),
                samples: of,
            }
        })
        .collect())
}

/// The robustness grid as CSV, one line per mission.
#[must_use]
pub fn robustness_csv(cells: &[Cell]) -> String {
    let mut out = String::from(
        "family,mass_ratio,inertia_ratio,seed,success,cause,gust_error_cm,position_error_cm,impact_error_deg,quiet_error_deg,tilt_noise_deg,saturated_s\n",
    );
    for c in cells {
        for s in &c.samples {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                c.family.slug(),
                c.mass_ratio,
                c.inertia_ratio,
                s.seed,
                u8::from(s.success),
                s.cause,
                s.gust_error_cm,
                s.position_error_cm,
                s.impact_error_deg,
                s.quiet_error_deg,
                s.tilt_noise_deg,
                s.saturated_s
            );
        }
    }
    out
}

/// The first ratio, walking away from 1 along one axis (the other at 1), at which the family
/// no longer succeeds on every seed, with the main failure cause.
fn first_failure(cells: &[Cell], family: Family, along_mass: bool, upward: bool) -> Option<&Cell> {
    let mut line: Vec<&Cell> = cells
        .iter()
        .filter(|c| c.family == family)
        .filter(|c| {
            if along_mass {
                c.inertia_ratio == 1.0
            } else {
                c.mass_ratio == 1.0
            }
        })
        .filter(|c| {
            let r = if along_mass {
                c.mass_ratio
            } else {
                c.inertia_ratio
            };
            if upward { r >= 1.0 } else { r <= 1.0 }
        })
        .collect();
    let key = |c: &&Cell| {
        if along_mass {
            c.mass_ratio
        } else {
            c.inertia_ratio
        }
    };
    line.sort_by(|a, b| key(a).total_cmp(&key(b)));
    if !upward {
        line.reverse();
    }
    line.into_iter().find(|c| c.summary.success_rate < 1.0)
}

/// The robustness report: success-rate grids per family and where each first fails.
#[must_use]
pub fn robustness_report(cells: &[Cell], families: &[Family], tuning: &Tuning) -> String {
    let mut out = String::new();
    let mut mass: Vec<f64> = cells.iter().map(|c| c.mass_ratio).collect();
    mass.sort_by(f64::total_cmp);
    mass.dedup();
    let mut inertia: Vec<f64> = cells.iter().map(|c| c.inertia_ratio).collect();
    inertia.sort_by(f64::total_cmp);
    inertia.dedup();
    for &family in families {
        let _ = writeln!(
            out,
            "{family}: success rate [%], rows m0/m, columns M0/M (truth fixed)"
        );
        let _ = write!(out, "{:>8} |", "m0/m");
        for i in &inertia {
            let _ = write!(out, " {i:>5}");
        }
        let _ = writeln!(out);
        for m in &mass {
            let _ = write!(out, "{m:>8} |");
            for i in &inertia {
                let cell = cells
                    .iter()
                    .find(|c| c.family == family && c.mass_ratio == *m && c.inertia_ratio == *i);
                match cell {
                    Some(c) => {
                        let _ = write!(out, " {:>5.0}", 100.0 * c.summary.success_rate);
                    }
                    None => {
                        let _ = write!(out, " {:>5}", "—");
                    }
                }
            }
            let _ = writeln!(out);
        }
        for (axis, along_mass) in [("m0/m", true), ("M0/M", false)] {
            for upward in [false, true] {
                let text = match first_failure(cells, family, along_mass, upward) {
                    Some(c) => format!(
                        "{:.2} ({:.0} % success; {})",
                        if along_mass {
                            c.mass_ratio
                        } else {
                            c.inertia_ratio
                        },
                        100.0 * c.summary.success_rate,
                        c.summary.main_failure.unwrap_or("—")
                    ),
                    None => "none on the grid".into(),
                };
                let _ = writeln!(
                    out,
                    "  first failure {} 1 along {axis}: {text}",
                    if upward { "above" } else { "below" }
                );
            }
        }
    }
    let _ = writeln!(out, "{}", limits(tuning));
    out
}

/// The predicted limits on `m0/m` (`observer-math` §3): continuous time, the standard EHGO
/// needs `m0/m < α1α2/α3 = 9` and the cascaded one works for any ratio; sampled, the cascaded
/// one needs `(m0/m)·β2 < 2` with `β2 = 1 − e^{−h l2/ε}` at the tuned ε of each loop.
#[must_use]
pub fn limits(tuning: &Tuning) -> String {
    let r = tuning.ratios_of(Family::CascadedEhgo);
    let beta = |h: f64, omega: f64, rho: f64| {
        let eps = tuning.l2 / (rho * omega);
        1.0 - (-h * tuning.l2 / eps).exp()
    };
    let bp = beta(0.01, tuning.position_bandwidth, r.position);
    let ba = beta(0.002, tuning.attitude_bandwidth, r.attitude);
    format!(
        "predicted limits: standard EHGO m0/m < 9 (continuous time, α = (3,3,1)); cascaded EHGO none in continuous time, sampled (m0/m)·β2 < 2: position loop β2 = {bp:.4} → m0/m < {:.1}, attitude loop β2 = {ba:.4} → M0/M < {:.1}",
        2.0 / bp,
        2.0 / ba
    )
}

/// One fault of the fault matrix: its name and how it changes a scenario.
#[derive(Debug)]
pub struct Fault {
    /// Short name for the table.
    pub name: &'static str,
    /// What it does to the nominal scenario.
    pub apply: fn(&mut Scenario),
}

/// The fault matrix's faults: the mission's failure paths and the sensor, actuator and
/// mechanism faults a perching flight must survive.
pub const FAULTS: [Fault; 11] = [
    Fault {
        name: "none",
        apply: |_| {},
    },
    Fault {
        name: "perch 25 mm (missed)",
        apply: |s| s.perch_diameter = 0.025,
    },
    Fault {
        name: "perch 120 mm (slips)",
        apply: |s| s.perch_diameter = 0.120,
    },
    Fault {
        name: "dropout 50 ms",
        apply: |s| s.position_dropout = Some((7.0, 0.05)),
    },
    Fault {
        name: "dropout 500 ms",
        apply: |s| s.position_dropout = Some((7.0, 0.5)),
    },
    Fault {
        name: "frozen position 1 s",
        apply: |s| s.faults.frozen_position = Some((7.0, 1.0)),
    },
    Fault {
        name: "bias jump 0.2 m",
        apply: |s| s.faults.position_bias = Some((12.0, [0.2, -0.2, 0.1])),
    },
    Fault {
        name: "gust 40 m/s",
        apply: |s| s.fan_speed = 40.0,
    },
    Fault {
        name: "rotor 0 at 50 %",
        apply: |s| s.faults.rotor_loss = Some((8.0, 0, 0.5)),
    },
    Fault {
        name: "trigger +100 ms",
        apply: |s| s.faults.trigger_delay = 0.1,
    },
    Fault {
        name: "dropout in the climb",
        apply: |s| s.position_dropout = Some((16.2, 0.3)),
    },
];

/// One cell of the fault matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultCell {
    /// The fault's name.
    pub fault: &'static str,
    /// The family.
    pub family: Family,
    /// Outcome per seed (perched, missed, slipped, lost-tracking, tilt, crashed, incomplete).
    pub causes: Vec<&'static str>,
    /// Every mission ended safe: perched and landed, or landed after an abort, never crashed.
    pub safe: bool,
    /// Every trace row and every defined metric of every mission was finite.
    pub finite: bool,
}

/// Flies every fault × family × seed.
///
/// # Errors
/// A mission that could not be set up.
pub fn faults(
    families: &[Family],
    seeds: &[u64],
    conditions: &Conditions,
    tuning: &Tuning,
    progress: bool,
) -> Result<Vec<FaultCell>, String> {
    let jobs: Vec<(usize, Family, Scenario)> = FAULTS
        .iter()
        .enumerate()
        .flat_map(|(i, fault)| {
            families.iter().flat_map(move |&family| {
                seeds.iter().map(move |&seed| {
                    let mut s = conditions.scenario(seed);
                    (fault.apply)(&mut s);
                    (i, family, s)
                })
            })
        })
        .collect();
    let bar = progress_bar(
        jobs.len() as u64,
        progress,
        "faults: {bar:40} {pos}/{len} missions, {per_sec}, eta {eta}",
    );
    let results = jobs
        .par_iter()
        .map(|(i, family, scenario)| {
            let r = mission::run(*family, scenario, tuning);
            bar.inc(1);
            r.map(|r| {
                let finite = r.trace.iter().all(|row| {
                    row.position.iter().all(|v| v.is_finite())
                        && row.euler_deg.iter().all(|v| v.is_finite())
                        && row.rotor_command.iter().all(|v| v.is_finite())
                }) && r.metrics.energy_j.is_finite();
                let safe = !r.outcome.crashed && r.outcome.landed;
                (*i, *family, r.outcome.cause(), safe, finite)
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    bar.finish_and_clear();
    let mut cells = Vec::new();
    for (i, fault) in FAULTS.iter().enumerate() {
        for &family in families {
            let of: Vec<_> = results
                .iter()
                .filter(|r| r.0 == i && r.1 == family)
                .collect();
            cells.push(FaultCell {
                fault: fault.name,
                family,
                causes: of.iter().map(|r| r.2).collect(),
                safe: of.iter().all(|r| r.3),
                finite: of.iter().all(|r| r.4),
            });
        }
    }
    Ok(cells)
}

/// The fault matrix as a table: per fault and family, the outcomes, safe end, finite.
#[must_use]
pub fn faults_report(cells: &[FaultCell], families: &[Family]) -> String {
    let mut out = String::new();
    let _ = write!(out, "{:<22}", "fault");
    for f in families {
        let _ = write!(out, " | {:<30}", f.to_string());
    }
    let _ = writeln!(out);
    for fault in FAULTS.iter().map(|f| f.name) {
        let _ = write!(out, "{fault:<22}");
        for &family in families {
            let Some(c) = cells
                .iter()
                .find(|c| c.fault == fault && c.family == family)
            else {
                continue;
            };
            let mut counts: Vec<(&str, usize)> = Vec::new();
            for cause in &c.causes {
                match counts.iter_mut().find(|(k, _)| k == cause) {
                    Some(e) => e.1 += 1,
                    None => counts.push((cause, 1)),
                }
            }
            let text: Vec<String> = counts.iter().map(|(k, n)| format!("{k} {n}")).collect();
            let cell = format!(
                "{}{}{}",
                text.join(", "),
                if c.safe { "; safe" } else { "; UNSAFE" },
                if c.finite { "" } else { "; NaN" }
            );
            let _ = write!(out, " | {cell:<30}");
        }
        let _ = writeln!(out);
    }
    out
}
