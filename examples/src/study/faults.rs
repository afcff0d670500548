//! The fault matrix: every fault × family × seed, with the outcome and whether it ended
//! safe.

use std::fmt::Write as _;

use rayon::prelude::*;

use super::records::FaultOutcome;
use super::{Conditions, progress_bar};
use crate::error::Result;
use crate::flight::{Family, Tuning};
use crate::mission;
use crate::scenario::{BiasJump, RotorLoss, Scenario, Window};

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
        apply: |s| {
            s.position_dropout = Some(Window {
                start: 7.0,
                duration: 0.05,
            })
        },
    },
    Fault {
        name: "dropout 500 ms",
        apply: |s| {
            s.position_dropout = Some(Window {
                start: 7.0,
                duration: 0.5,
            })
        },
    },
    Fault {
        name: "frozen position 1 s",
        apply: |s| {
            s.faults.frozen_position = Some(Window {
                start: 7.0,
                duration: 1.0,
            })
        },
    },
    Fault {
        name: "bias jump 0.2 m",
        apply: |s| {
            s.faults.position_bias = Some(BiasJump {
                start: 12.0,
                bias: [0.2, -0.2, 0.1],
            });
        },
    },
    Fault {
        name: "gust 40 m/s",
        apply: |s| s.fan_speed = 40.0,
    },
    Fault {
        name: "rotor 0 at 50 %",
        apply: |s| {
            s.faults.rotor_loss = Some(RotorLoss {
                start: 8.0,
                rotor: 0,
                fraction: 0.5,
            });
        },
    },
    Fault {
        name: "trigger +100 ms",
        apply: |s| s.faults.trigger_delay = 0.1,
    },
    Fault {
        name: "dropout in the climb",
        apply: |s| {
            s.position_dropout = Some(Window {
                start: 16.2,
                duration: 0.3,
            })
        },
    },
];

/// One cell of the fault matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultCell {
    /// The fault's name.
    pub fault: &'static str,
    /// The family.
    pub family: Family,
    /// The seeds flown, in order.
    pub seeds: Vec<u64>,
    /// Outcome per seed (perched, missed, slipped, lost-tracking, tilt, crashed, incomplete).
    pub causes: Vec<&'static str>,
    /// Per seed: ended safe (landed, never crashed).
    pub safe_each: Vec<bool>,
    /// Every mission ended safe: perched and landed, or landed after an abort, never crashed.
    pub safe: bool,
    /// Every trace row and every defined metric of every mission was finite.
    pub finite: bool,
}

/// The missions of the fault matrix: every fault × family × seed, in that order (the fault's
/// index in [`FAULTS`], the family, the scenario).
#[must_use]
pub fn fault_plan(
    families: &[Family],
    seeds: &[u64],
    conditions: &Conditions,
) -> Vec<(usize, Family, Scenario)> {
    FAULTS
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
        .collect()
}

/// Flies `jobs` (a share of [`fault_plan`]'s) in parallel, in order.
///
/// # Errors
/// A mission that could not be set up.
pub fn fly_faults(
    jobs: &[(usize, Family, Scenario)],
    tuning: &Tuning,
    progress: bool,
) -> Result<Vec<FaultOutcome>> {
    let bar = progress_bar(
        jobs.len() as u64,
        progress,
        "faults: {bar:40} {pos}/{len} missions, {per_sec}, eta {eta}",
    );
    let results = jobs
        .par_iter()
        .map(|(_, family, scenario)| {
            let r = mission::run(*family, scenario, tuning);
            bar.inc(1);
            r.map(|r| {
                let finite = r.trace.iter().all(|row| {
                    row.position.iter().all(|v| v.is_finite())
                        && row.euler_deg.iter().all(|v| v.is_finite())
                        && row.rotor_command.iter().all(|v| v.is_finite())
                }) && r.metrics.energy_j.is_finite();
                FaultOutcome {
                    seed: r.scenario.seed,
                    cause: r.outcome.cause(),
                    safe: !r.outcome.crashed && r.outcome.landed,
                    finite,
                }
            })
        })
        .collect::<Result<Vec<_>, _>>();
    bar.finish_and_clear();
    results
}

/// The matrix's cells from the outcomes of its plan's missions (flown whole or merged).
#[must_use]
pub fn fault_cells(
    families: &[Family],
    jobs: &[(usize, Family, Scenario)],
    outcomes: &[FaultOutcome],
) -> Vec<FaultCell> {
    let mut cells = Vec::new();
    for (i, fault) in FAULTS.iter().enumerate() {
        for &family in families {
            let of: Vec<&FaultOutcome> = jobs
                .iter()
                .zip(outcomes)
                .filter(|(j, _)| j.0 == i && j.1 == family)
                .map(|(_, o)| o)
                .collect();
            cells.push(FaultCell {
                fault: fault.name,
                family,
                seeds: of.iter().map(|o| o.seed).collect(),
                causes: of.iter().map(|o| o.cause).collect(),
                safe_each: of.iter().map(|o| o.safe).collect(),
                safe: of.iter().all(|o| o.safe),
                finite: of.iter().all(|o| o.finite),
            });
        }
    }
    cells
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
) -> Result<Vec<FaultCell>> {
    let jobs = fault_plan(families, seeds, conditions);
    let outcomes = fly_faults(&jobs, tuning, progress)?;
    Ok(fault_cells(families, &jobs, &outcomes))
}

/// The fault matrix as a table: per fault and family, the outcomes, the success rate with its
/// Wilson 95 % interval, safe end, finite.
#[must_use]
pub fn faults_report(cells: &[FaultCell], families: &[Family], seeds: &[u64]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Fault matrix: {} seeds per fault and family ({}); success [%] with its Wilson 95 % interval",
        seeds.len(),
        super::seeds::written(seeds, "—")
    );
    let _ = write!(out, "{:<22}", "fault");
    for f in families {
        let _ = write!(out, " | {:<44}", f.to_string());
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
            let perched = c.causes.iter().filter(|k| **k == "perched").count();
            let rate = crate::stats::wilson(perched, c.causes.len()).scaled(100.0);
            let cell = format!(
                "{}; {rate:.0}{}{}",
                text.join(", "),
                if c.safe { "; safe" } else { "; UNSAFE" },
                if c.finite { "" } else { "; NaN" }
            );
            let _ = write!(out, " | {cell:<44}");
        }
        let _ = writeln!(out);
    }
    let _ = writeln!(
        out,
        "Cells: the outcomes with their counts (perched, missed, slipped, lost-tracking, tilt, crashed, incomplete); \
         the success rate (perched) [%] [Wilson 95 % interval]; safe: every mission ended landed and never crashed, \
         UNSAFE: at least one crashed or did not land; NaN: a trace row or a metric was not finite."
    );
    out
}

/// The fault matrix as CSV, one line per mission: the fault, the family, the seed, the outcome
/// and whether it ended safe.
#[must_use]
pub fn faults_csv(cells: &[FaultCell]) -> String {
    let mut out = String::from("fault,family,seed,cause,safe\n");
    for c in cells {
        for ((seed, cause), safe) in c.seeds.iter().zip(&c.causes).zip(&c.safe_each) {
            let _ = writeln!(
                out,
                "\"{}\",{},{seed},{cause},{}",
                c.fault,
                c.family.slug(),
                u8::from(*safe)
            );
        }
    }
    out
}
