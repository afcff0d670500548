//! The trade-off each family spans: the same ρ in both loops scanned, gust error against
//! command noise.

use std::fmt::Write as _;

use super::{Conditions, Job, Sample, Seeds, Summary, compare, fly, samples_of};
use crate::error::Result;
use crate::flight::{Family, LoopRatios, Tuning};

/// One point of a Pareto scan.
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoPoint {
    /// The family.
    pub family: Family,
    /// The ratio used in both loops.
    pub rho: f64,
    /// The summary over the scan's seeds.
    pub summary: Summary,
    /// Every mission of the point, in seed order.
    pub samples: Vec<Sample>,
}

/// Whether `q` beats `p` on both axes, paired on their seeds: the 95 % intervals of the
/// differences `q − p` in gust-axis error and in tilt set-point noise both lie below zero, and
/// `q` succeeded on every seed.
#[must_use]
pub fn dominates(q: &ParetoPoint, p: &ParetoPoint) -> bool {
    let below = |f: fn(&Sample) -> f64| {
        let d = compare(&q.samples, &p.samples, f).difference;
        d.defined() && d.hi < 0.0
    };
    q.summary.all_succeeded() && below(|s| s.gust_error_cm) && below(|s| s.tilt_noise_deg)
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

/// The points of a Pareto scan, family by family in ratio order, and its missions: every
/// point on every seed, in that order.
#[must_use]
pub fn pareto_plan(
    families: &[Family],
    ratios: &[f64],
    seeds: &[u64],
    conditions: &Conditions,
    base: &Tuning,
) -> (Vec<(Family, f64)>, Vec<Job>) {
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
    (points, jobs)
}

/// The scan's points from the samples of its plan's missions (flown whole or merged from
/// shards).
#[must_use]
pub fn pareto_points(
    points: &[(Family, f64)],
    jobs: &[Job],
    samples: &[Sample],
) -> Vec<ParetoPoint> {
    points
        .iter()
        .enumerate()
        .map(|(point, &(family, rho))| {
            let of = samples_of(jobs, samples, point);
            ParetoPoint {
                family,
                rho,
                summary: Summary::of(&of),
                samples: of,
            }
        })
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
) -> Result<Vec<ParetoPoint>> {
    let (points, jobs) = pareto_plan(families, ratios, seeds, conditions, base);
    let samples = fly(&jobs, progress, "pareto")?;
    Ok(pareto_points(&points, &jobs, &samples))
}

/// The Pareto scan as CSV: per point the missions, the seeds, and every figure with its 95 %
/// interval (`_lo`, `_hi`).
#[must_use]
pub fn pareto_csv(points: &[ParetoPoint], seeds: &Seeds) -> String {
    let mut out = String::from("family,rho,missions,seeds");
    for name in [
        "success_rate",
        "gust_error_cm",
        "position_error_cm",
        "impact_error_deg",
        "quiet_error_deg",
        "tilt_noise_deg",
        "command_noise_mps2",
    ] {
        let _ = write!(out, ",{name},{name}_lo,{name}_hi");
    }
    out.push('\n');
    for p in points {
        let s = &p.summary;
        let _ = write!(
            out,
            "{},{},{},\"{seeds}\"",
            p.family.slug(),
            p.rho,
            s.missions
        );
        for i in [
            s.success,
            s.gust_error_cm,
            s.position_error_cm,
            s.impact_error_deg,
            s.quiet_error_deg,
            s.tilt_noise_deg,
            s.command_noise,
        ] {
            let _ = write!(out, ",{},{},{}", i.estimate, i.lo, i.hi);
        }
        out.push('\n');
    }
    out
}

/// The Pareto scan as a table, every figure with its 95 % interval, the non-dominated points
/// marked `*`: every mission succeeded and no other point [`dominates`] it (beats it on both
/// axes with paired intervals that exclude zero). A point the means alone would dominate but
/// the intervals do not is marked `(*)`: the order is not settled at this N.
#[must_use]
pub fn pareto_report(points: &[ParetoPoint], seeds: &Seeds) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Pareto scan: the same ρ in both loops; {} seeds per point ({seeds}); mean [95 % interval]",
        seeds.len()
    );
    let _ = writeln!(
        out,
        "{:<14} | {:>6} | {:>13} | {:>19} | {:>22} | {:>22} | front",
        "family", "ρ", "success [%]", "gust [cm]", "tilt noise [°]", "impact [°]"
    );
    for p in points {
        let s = &p.summary;
        let dominated = points.iter().any(|q| dominates(q, p));
        let by_means = points.iter().any(|q| {
            q.summary.all_succeeded()
                && q.summary.gust_error_cm.estimate < s.gust_error_cm.estimate
                && q.summary.tilt_noise_deg.estimate < s.tilt_noise_deg.estimate
        });
        let _ = writeln!(
            out,
            "{:<14} | {:>6.2} | {:>13.0} | {:>19.2} | {:>22.3} | {:>22.3} | {}",
            p.family.to_string(),
            p.rho,
            s.success.scaled(100.0),
            s.gust_error_cm,
            s.tilt_noise_deg,
            s.impact_error_deg,
            match (s.all_succeeded(), dominated, by_means) {
                (true, false, false) => "*",
                (true, false, true) => "(*)",
                _ => "",
            }
        );
    }
    let _ = writeln!(
        out,
        "Columns (every error a magnitude; the mean over the point's missions that have it, [95 % interval]):\n  \
         ρ: the bandwidth ratio of both loops; success: perched, hung with the propellers off, escaped and landed [%] (Wilson interval);\n  \
         {};\n  \
         {};\n  \
         impact: mean |attitude − set-point frozen at contact (its mean over the {} s before)|, roll and pitch averaged, over the {} s after a first-attempt grip [°];\n  \
         front: * no other point beats it on gust and tilt noise with paired intervals that exclude 0 (and every mission succeeded); \
         (*) only the means would say it is beaten: not settled at this N; — no mission to measure.",
        super::gust_legend(),
        super::TILT_NOISE_LEGEND,
        crate::record::FREEZE_AVERAGE,
        crate::scenario::layout::REJECTION_WINDOW,
    );
    out
}
