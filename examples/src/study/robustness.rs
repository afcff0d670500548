//! Where each family breaks as the nominal model drifts from the truth: a grid over m0/m
//! and M0/M with the truth fixed.

use std::fmt::Write as _;

use super::{Conditions, Job, Sample, Summary, fly, samples_of};
use crate::error::Result;
use crate::flight::{Family, Tuning};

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
) -> Result<Vec<Cell>> {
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
