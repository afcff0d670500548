//! The tuning protocol: one grid, one cost, one set of tuning seeds for every family, and
//! the evaluation of its result on the held-out seeds.

use std::fmt::Write as _;

use super::{
    Conditions, HELD_OUT_SEEDS, IMPACT_WEIGHT, Job, NOISE_WEIGHT, RATIO_GRID, Summary,
    TUNING_SEEDS, fly, samples_of,
};
use crate::error::{Error, Result};
use crate::flight::{Family, LoopRatios, Tuning};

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

/// The protocol: for each family, the [`RATIO_GRID`]² pair of least mean [`cost`](super::cost) over
/// `seeds` (normally [`TUNING_SEEDS`]); ties go to the smaller ratios (the quieter design).
///
/// # Errors
/// No seeds, a mission that could not be set up, or a family with no grid point that
/// succeeds on every tuning seed.
pub fn tune(
    families: &[Family],
    seeds: &[u64],
    conditions: &Conditions,
    base: &Tuning,
    progress: bool,
) -> Result<Vec<Tuned>> {
    if seeds.is_empty() {
        return Err(crate::error::Error::Study(
            "the tuning protocol needs at least one tuning seed".into(),
        ));
    }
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
            Error::Study(format!(
                "{family}: no ratio pair on the grid succeeds on every tuning seed"
            ))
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
) -> Result<Vec<(Family, Summary)>> {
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
