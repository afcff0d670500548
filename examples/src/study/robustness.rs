//! Where each family breaks as the nominal model drifts from the truth: a grid over m0/m
//! and M0/M with the truth fixed.

use std::fmt::Write as _;

use super::{Conditions, Job, Sample, Summary, Verdict, compare_success, fly, samples_of};
use crate::error::Result;
use crate::flight::{Family, Tuning};
use crate::stats::PairedSuccess;

/// The nominal/true ratios a robustness grid visits, per axis (1 included).
pub const ROBUSTNESS_RATIOS: [f64; 8] = [0.2, 0.4, 0.7, 1.0, 1.5, 2.5, 5.0, 10.0];

/// Which cells add seeds until their family comparisons are settled.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum Settle {
    /// The two axes through the nominal cell (`m0/m = 1` or `M0/M = 1`).
    Axes,
    /// Every cell.
    All,
}

impl std::fmt::Display for Settle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Settle::Axes => "axes",
            Settle::All => "all",
        })
    }
}

impl Settle {
    /// Whether the cell `(m0/m, M0/M)` adds seeds.
    #[must_use]
    pub fn covers(self, mass_ratio: f64, inertia_ratio: f64) -> bool {
        match self {
            Settle::All => true,
            Settle::Axes => mass_ratio == 1.0 || inertia_ratio == 1.0,
        }
    }
}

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

/// The cells of `cells` at `(m, i)`, one per family, in family order.
fn at(cells: &[Cell], m: f64, i: f64) -> Vec<&Cell> {
    cells
        .iter()
        .filter(|c| c.mass_ratio == m && c.inertia_ratio == i)
        .collect()
}

/// Every pair of families at one grid point, success compared on the same seeds.
#[must_use]
pub fn pair_verdicts(at_point: &[&Cell]) -> Vec<(Family, Family, PairedSuccess, Verdict)> {
    let mut out = Vec::new();
    for (k, a) in at_point.iter().enumerate() {
        for b in &at_point[k + 1..] {
            let c = compare_success(&a.samples, &b.samples);
            out.push((a.family, b.family, c, Verdict::of_success(&c)));
        }
    }
    out
}

/// The cells of a robustness grid, family by family, mass ratio by mass ratio, and its
/// missions when every cell flies every seed (one round, as `batch` 0 flies them): every cell
/// on every seed, in that order.
#[must_use]
pub fn robustness_plan(
    families: &[Family],
    mass_ratios: &[f64],
    inertia_ratios: &[f64],
    seeds: &[u64],
    conditions: &Conditions,
    tuning: &Tuning,
) -> (Vec<Cell>, Vec<Job>) {
    let cells = empty_cells(families, mass_ratios, inertia_ratios);
    let jobs = cell_jobs(&cells, &vec![true; cells.len()], seeds, conditions, tuning);
    (cells, jobs)
}

/// The grid's cells from the samples of its plan's missions (flown whole or merged).
#[must_use]
pub fn robustness_cells(mut cells: Vec<Cell>, jobs: &[Job], samples: &[Sample]) -> Vec<Cell> {
    for (point, c) in cells.iter_mut().enumerate() {
        c.samples.extend(samples_of(jobs, samples, point));
        c.summary = Summary::of(&c.samples);
    }
    cells
}

fn empty_cells(families: &[Family], mass_ratios: &[f64], inertia_ratios: &[f64]) -> Vec<Cell> {
    let mut cells = Vec::new();
    for &family in families {
        for &m in mass_ratios {
            for &i in inertia_ratios {
                cells.push(Cell {
                    family,
                    mass_ratio: m,
                    inertia_ratio: i,
                    summary: Summary::of(&[]),
                    samples: Vec::new(),
                });
            }
        }
    }
    cells
}

/// The missions of the `active` cells on `seeds`, cell by cell.
fn cell_jobs(
    cells: &[Cell],
    active: &[bool],
    seeds: &[u64],
    conditions: &Conditions,
    tuning: &Tuning,
) -> Vec<Job> {
    cells
        .iter()
        .enumerate()
        .filter(|(k, _)| active[*k])
        .flat_map(|(point, c)| {
            seeds.iter().map(move |&seed| {
                let mut scenario = conditions.scenario(seed);
                scenario.nominal_mass_ratio = c.mass_ratio;
                scenario.nominal_inertia_ratio = c.inertia_ratio;
                Job {
                    point,
                    family: c.family,
                    tuning: *tuning,
                    scenario,
                }
            })
        })
        .collect()
}

/// Every family × `mass_ratios` × `inertia_ratios`, the truth fixed, flown with the tuned
/// parameters: every cell flies the first `batch` of `seeds` (all of them when `batch` is 0),
/// then the grid points `settle` covers add `batch` seeds per round, every family alike,
/// while any paired success comparison between the families there is not settled and seeds
/// remain.
///
/// # Errors
/// No seeds, or a mission that could not be set up.
#[allow(clippy::too_many_arguments)]
pub fn robustness(
    families: &[Family],
    mass_ratios: &[f64],
    inertia_ratios: &[f64],
    seeds: &[u64],
    batch: usize,
    settle: Settle,
    conditions: &Conditions,
    tuning: &Tuning,
    progress: bool,
) -> Result<Vec<Cell>> {
    if seeds.is_empty() {
        return Err(crate::error::Error::Study(
            "a robustness grid needs at least one seed".into(),
        ));
    }
    let batch = if batch == 0 {
        seeds.len()
    } else {
        batch.min(seeds.len())
    };
    let mut cells = empty_cells(families, mass_ratios, inertia_ratios);
    let mut round = 0;
    loop {
        let from = round * batch;
        if from >= seeds.len() {
            break;
        }
        let next = &seeds[from..(from + batch).min(seeds.len())];
        let active: Vec<bool> = cells
            .iter()
            .map(|c| {
                round == 0
                    || (settle.covers(c.mass_ratio, c.inertia_ratio)
                        && pair_verdicts(&at(&cells, c.mass_ratio, c.inertia_ratio))
                            .iter()
                            .any(|p| !p.3.settled()))
            })
            .collect();
        if !active.iter().any(|a| *a) {
            break;
        }
        let jobs = cell_jobs(&cells, &active, next, conditions, tuning);
        let samples = fly(&jobs, progress, "robustness")?;
        for (point, c) in cells.iter_mut().enumerate().filter(|(k, _)| active[*k]) {
            c.samples.extend(samples_of(&jobs, &samples, point));
            c.summary = Summary::of(&c.samples);
        }
        round += 1;
    }
    Ok(cells)
}

/// The grid's cells as CSV, one line per family and cell: N, successes, the rate with its
/// Wilson interval, and the seeds flown.
#[must_use]
pub fn robustness_cells_csv(cells: &[Cell]) -> String {
    let mut out = String::from(
        "family,mass_ratio,inertia_ratio,missions,successes,success_rate,success_lo,success_hi,gust_error_cm,gust_lo,gust_hi,seeds\n",
    );
    for c in cells {
        let s = &c.summary;
        let seeds =
            super::seeds::written(&c.samples.iter().map(|x| x.seed).collect::<Vec<_>>(), "");
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},\"{seeds}\"",
            c.family.slug(),
            c.mass_ratio,
            c.inertia_ratio,
            s.missions,
            c.samples.iter().filter(|x| x.success).count(),
            s.success.estimate,
            s.success.lo,
            s.success.hi,
            s.gust_error_cm.estimate,
            s.gust_error_cm.lo,
            s.gust_error_cm.hi,
        );
    }
    out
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
    line.into_iter().find(|c| !c.summary.all_succeeded())
}

/// The robustness report: success-rate grids per family (with the seeds per cell), where each
/// first fails, the grid points on the axes through the nominal cell with every rate's Wilson
/// interval and every pair of families compared on the same seeds, and the points whose
/// comparisons are not settled.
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
            "{family}: successes/missions [Wilson 95 % interval, %], rows m0/m, columns M0/M (truth fixed)"
        );
        let _ = write!(out, "{:>8} |", "m0/m");
        for i in &inertia {
            let _ = write!(out, " {i:>15}");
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
                        let rate = c.summary.success.scaled(100.0);
                        let text = format!(
                            "{}/{} [{:.0},{:.0}]",
                            c.samples.iter().filter(|x| x.success).count(),
                            c.summary.missions,
                            rate.lo,
                            rate.hi
                        );
                        let _ = write!(out, " {text:>15}");
                    }
                    None => {
                        let _ = write!(out, " {:>15}", "—");
                    }
                }
            }
            let _ = writeln!(out);
        }
        for (axis, along_mass) in [("m0/m", true), ("M0/M", false)] {
            for upward in [false, true] {
                let text = match first_failure(cells, family, along_mass, upward) {
                    Some(c) => format!(
                        "{:.2} ({}/{} = {:.0} % success; {})",
                        if along_mass {
                            c.mass_ratio
                        } else {
                            c.inertia_ratio
                        },
                        c.samples.iter().filter(|x| x.success).count(),
                        c.summary.missions,
                        c.summary.success.scaled(100.0),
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
    let _ = writeln!(
        out,
        "\nThe axes through the nominal cell: success [%] with its Wilson 95 % interval, and each pair of families on the same seeds (row − column, percentage points, Newcombe 95 % interval; McNemar p):"
    );
    let mut unsettled = Vec::new();
    let (mut off_axis, mut off_axis_open) = (0, 0);
    for m in &mass {
        for i in &inertia {
            let point = at(cells, *m, *i);
            let verdicts = pair_verdicts(&point);
            let open: Vec<String> = verdicts
                .iter()
                .filter(|v| !v.3.settled())
                .map(|v| {
                    format!(
                        "{}−{} {:.0} pp",
                        v.0.slug(),
                        v.1.slug(),
                        v.2.difference.scaled(100.0)
                    )
                })
                .collect();
            let on_axis = *m == 1.0 || *i == 1.0;
            if !on_axis {
                off_axis += 1;
                off_axis_open += usize::from(!open.is_empty());
            } else if !open.is_empty() {
                unsettled.push(format!(
                    "m0/m {m}, M0/M {i} at N = {}: {}",
                    point.iter().map(|c| c.summary.missions).max().unwrap_or(0),
                    open.join(", ")
                ));
            }
            if !on_axis {
                continue;
            }
            let rates: Vec<String> = point
                .iter()
                .map(|c| {
                    format!(
                        "{} {}/{} {:.0}",
                        c.family.slug(),
                        c.samples.iter().filter(|x| x.success).count(),
                        c.summary.missions,
                        c.summary.success.scaled(100.0)
                    )
                })
                .collect();
            let _ = writeln!(out, "  m0/m {m}, M0/M {i}: {}", rates.join("; "));
            let ordered: Vec<String> = verdicts
                .iter()
                .filter(|v| v.3 == Verdict::Ordered)
                .map(|v| {
                    format!(
                        "{}−{} {:+.0} pp (p = {:.3})",
                        v.0.slug(),
                        v.1.slug(),
                        v.2.difference.scaled(100.0),
                        v.2.p_value
                    )
                })
                .collect();
            if !ordered.is_empty() {
                let _ = writeln!(out, "    ordered: {}", ordered.join("; "));
            }
        }
    }
    if off_axis > 0 {
        let _ = writeln!(
            out,
            "Off the axes: {off_axis_open} of {off_axis} grid points have a pair not settled at their N (`--settle all` adds seeds there too)."
        );
    }
    if unsettled.is_empty() {
        let _ = writeln!(out, "On the axes every pair of families is settled.");
    } else {
        let _ = writeln!(
            out,
            "On the axes, not settled (the interval of the difference neither excludes 0 nor lies within ±{:.0} pp):",
            100.0 * super::SUCCESS_MARGIN
        );
        for u in &unsettled {
            let _ = writeln!(out, "  {u}");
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
