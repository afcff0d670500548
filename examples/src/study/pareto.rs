//! The trade-off each family spans: the same ρ in both loops scanned, gust error against
//! command noise.

use std::fmt::Write as _;

use super::{Conditions, Job, Summary, fly, samples_of};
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
) -> Result<Vec<ParetoPoint>> {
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
