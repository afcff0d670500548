//! `mission impact`: the perch impact as a controlled experiment. Every family climbs into
//! every perch (the rigid pipe and wooden branches) at every contact offset and approach speed,
//! aimed exactly (`Aim::Exact`), and the study reports what the mechanism delivered (peak
//! force, net impulse, `∫|F|dt`, touch speed, capture gap) and what it cost the attitude in the
//! second after contact, against the quiet second before.

use std::fmt::Write as _;

use rayon::prelude::*;

use super::{Conditions, mean, progress_bar};
use crate::csv::Csv;
use crate::error::Result;
use crate::family::Family;
use crate::flight::Tuning;
use crate::mission::{self, MissionResult};
use crate::record::Stat;
use crate::scenario::{Aim, PerchKind, PerchSpec};
use crate::stats::Interval;

/// One perch of the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerchCase {
    /// Rigid or branch.
    pub kind: PerchKind,
    /// Diameter \[m\].
    pub diameter: f64,
    /// A branch's free length \[m\] (unused on the rigid perch).
    pub length: f64,
}

impl PerchCase {
    /// `rigid 50 mm` or `branch 35 mm × 1.2 m`.
    #[must_use]
    pub fn label(&self) -> String {
        match self.kind {
            PerchKind::Rigid => format!("rigid {:.0} mm", self.diameter * 1e3),
            PerchKind::Branch => {
                format!(
                    "branch {:.0} mm x {:.1} m",
                    self.diameter * 1e3,
                    self.length
                )
            }
        }
    }
}

/// The default perches: the paper's rigid pipe size and three branches of the spec's table
/// (35, 50, 85 mm), the thinnest at two lengths.
pub const IMPACT_PERCHES: [PerchCase; 5] = [
    PerchCase {
        kind: PerchKind::Rigid,
        diameter: 0.050,
        length: 1.2,
    },
    PerchCase {
        kind: PerchKind::Branch,
        diameter: 0.035,
        length: 0.8,
    },
    PerchCase {
        kind: PerchKind::Branch,
        diameter: 0.035,
        length: 1.2,
    },
    PerchCase {
        kind: PerchKind::Branch,
        diameter: 0.050,
        length: 1.5,
    },
    PerchCase {
        kind: PerchKind::Branch,
        diameter: 0.085,
        length: 1.5,
    },
];

/// The default contact offsets off the bar's axis \[m\].
pub const IMPACT_OFFSETS: [f64; 3] = [0.0, 0.010, 0.020];
/// The default approach speeds \[m/s\].
pub const IMPACT_SPEEDS: [f64; 3] = [0.1, 0.25, 0.5];
/// A touch within this fraction of the asked speed is the asked impact.
pub const TOUCH_SPEED_TOLERANCE: f64 = 0.10;

/// One cell: a family into one perch at one offset and speed.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpactCell {
    /// The seed flown (its sensor noise and turbulence).
    pub seed: u64,
    /// The family.
    pub family: Family,
    /// The perch.
    pub perch: PerchCase,
    /// The contact offset asked for \[m\].
    pub offset: f64,
    /// The approach speed asked for \[m/s\].
    pub speed: f64,
    /// The strips held the perch (on any attempt) through the second after contact.
    pub perched: bool,
    /// The first attempt gripped (the impact is comparable).
    pub first_attempt: bool,
    /// Peak force on the airframe in the 150 ms after the first touch \[N\] (NaN: no touch).
    pub peak_force: f64,
    /// Net impulse `|∫F dt|` \[N·s\].
    pub net_impulse: f64,
    /// `∫|F| dt` \[N·s\].
    pub force_integral: f64,
    /// Climb speed at the first touch \[m/s\].
    pub touch_speed: f64,
    /// Mount to perch surface when the strips arrived, first capture \[m\] (NaN: none).
    pub capture_gap: f64,
    /// Roll, pitch, yaw: attitude − set-point frozen at contact, mean |e| over the second
    /// after a first-attempt grip \[deg\] (NaN otherwise).
    pub after_frozen: [f64; 3],
    /// The same over the quiet second before contact \[deg\].
    pub before_frozen: [f64; 3],
    /// Attitude − live set-point, mean |e| over Table I's window around contact \[deg\].
    pub live: [f64; 3],
    /// Closures on air.
    pub misses: u32,
    /// Grips that broke.
    pub slips: u32,
}

impl ImpactCell {
    fn of(result: &MissionResult, perch: PerchCase, offset: f64, speed: f64) -> Self {
        let m = &result.metrics;
        let means = |s: Option<[Stat; 3]>| s.map_or([f64::NAN; 3], |a| a.map(|s| s.mean_abs));
        let impact = m.impact;
        ImpactCell {
            seed: result.scenario.seed,
            family: result.family,
            perch,
            offset,
            speed,
            perched: result.metrics.contact_time.is_some() && m.slips == 0,
            first_attempt: m.first_attempt_gripped,
            peak_force: impact.map_or(f64::NAN, |i| i.peak_force),
            net_impulse: impact.map_or(f64::NAN, |i| i.net_impulse),
            force_integral: impact.map_or(f64::NAN, |i| i.force_integral),
            touch_speed: impact.map_or(f64::NAN, |i| i.touch_speed),
            capture_gap: m.capture_gap.unwrap_or(f64::NAN),
            after_frozen: means(m.impact_rejection_deg),
            before_frozen: means(m.quiet_rejection_deg),
            live: if m.contact_time.is_some() {
                m.attitude_error_deg.map(|s| s.mean_abs)
            } else {
                [f64::NAN; 3]
            },
            misses: m.misses,
            slips: m.slips,
        }
    }

    /// The touch speed is within [`TOUCH_SPEED_TOLERANCE`] of the asked speed.
    #[must_use]
    pub fn touch_as_asked(&self) -> bool {
        (self.touch_speed - self.speed).abs() <= TOUCH_SPEED_TOLERANCE * self.speed
    }

    /// The larger of roll and pitch, after and before (frozen set-point) \[deg\].
    #[must_use]
    pub fn tilt_excursion(&self) -> (f64, f64) {
        (
            self.after_frozen[0].max(self.after_frozen[1]),
            self.before_frozen[0].max(self.before_frozen[1]),
        )
    }
}

/// One mission of the impact grid: a family, the perch, the asked offset and speed, and the
/// scenario that flies them.
#[derive(Debug, Clone)]
pub struct ImpactJob {
    /// The family.
    pub family: Family,
    /// The perch.
    pub perch: PerchCase,
    /// The contact offset asked for \[m\].
    pub offset: f64,
    /// The approach speed asked for \[m/s\].
    pub speed: f64,
    /// The scenario (aimed exactly).
    pub scenario: crate::scenario::Scenario,
}

/// The grid's missions: every family × perch × offset × speed × seed, in that order (the
/// seed draws the sensor noise and the turbulence of the conditions), aimed exactly; an
/// offset beyond the mechanism's reach on a perch (half its diameter) is left out.
///
/// # Errors
/// A cell the scenario's ranges refuse.
pub fn impact_plan(
    families: &[Family],
    perches: &[PerchCase],
    offsets: &[f64],
    speeds: &[f64],
    seeds: &[u64],
    conditions: &Conditions,
) -> Result<Vec<ImpactJob>> {
    let mut jobs = Vec::new();
    for &family in families {
        for &perch in perches {
            for &offset in offsets {
                for (&speed, &seed) in speeds
                    .iter()
                    .flat_map(|v| seeds.iter().map(move |seed| (v, seed)))
                {
                    let mut s = conditions.scenario(seed);
                    s.perch_diameter = perch.diameter;
                    s.perch = PerchSpec {
                        kind: perch.kind,
                        length: perch.length,
                        material: s.perch.material,
                    };
                    s.aim = Aim::Exact;
                    s.contact_offset = offset;
                    s.approach_speed = speed;
                    // An offset beyond the reach on this perch is not an impact it can have.
                    if offset.abs() > s.max_contact_offset() {
                        continue;
                    }
                    s.validate()?;
                    jobs.push(ImpactJob {
                        family,
                        perch,
                        offset,
                        speed,
                        scenario: s,
                    });
                }
            }
        }
    }
    Ok(jobs)
}

/// Flies `jobs` (a share of [`impact_plan`]'s) in parallel, each to its spin-down, in order.
///
/// # Errors
/// A mission that could not be set up.
pub fn fly_impact(jobs: &[ImpactJob], tuning: &Tuning, progress: bool) -> Result<Vec<ImpactCell>> {
    let bar = progress_bar(
        jobs.len() as u64,
        progress,
        "impact: {bar:40} {pos}/{len} missions, {per_sec}, eta {eta}",
    );
    let cells = jobs
        .par_iter()
        .map(|j| {
            let r = mission::run_through_impact(j.family, &j.scenario, tuning);
            bar.inc(1);
            r.map(|r| ImpactCell::of(&r, j.perch, j.offset, j.speed))
        })
        .collect::<Result<Vec<_>>>();
    bar.finish_and_clear();
    cells
}

/// Flies the grid of [`impact_plan`].
///
/// # Errors
/// A mission that could not be set up (a cell the scenario's ranges refuse).
#[allow(clippy::too_many_arguments)]
pub fn impact(
    families: &[Family],
    perches: &[PerchCase],
    offsets: &[f64],
    speeds: &[f64],
    seeds: &[u64],
    conditions: &Conditions,
    tuning: &Tuning,
    progress: bool,
) -> Result<Vec<ImpactCell>> {
    let jobs = impact_plan(families, perches, offsets, speeds, seeds, conditions)?;
    fly_impact(&jobs, tuning, progress)
}

/// Every cell as CSV (the harness's [`Csv`] writer).
#[must_use]
pub fn impact_csv(cells: &[ImpactCell]) -> String {
    let mut csv = Csv::new(&[
        "family",
        "seed",
        "perch",
        "diameter_mm",
        "length_m",
        "offset_mm",
        "speed_m_s",
        "perched",
        "first_attempt",
        "peak_n",
        "net_impulse_n_s",
        "force_integral_n_s",
        "touch_speed_m_s",
        "touch_as_asked",
        "capture_gap_mm",
        "roll_after_deg",
        "pitch_after_deg",
        "yaw_after_deg",
        "roll_before_deg",
        "pitch_before_deg",
        "yaw_before_deg",
        "roll_live_deg",
        "pitch_live_deg",
        "yaw_live_deg",
        "misses",
        "slips",
    ]);
    for c in cells {
        let mut row = vec![
            c.family.slug().to_string(),
            c.seed.to_string(),
            match c.perch.kind {
                PerchKind::Rigid => "rigid",
                PerchKind::Branch => "branch",
            }
            .to_string(),
            format!("{:.1}", c.perch.diameter * 1e3),
            format!("{:.2}", c.perch.length),
            format!("{:.1}", c.offset * 1e3),
            format!("{:.3}", c.speed),
            c.perched.to_string(),
            c.first_attempt.to_string(),
            format!("{:.3}", c.peak_force),
            format!("{:.4}", c.net_impulse),
            format!("{:.4}", c.force_integral),
            format!("{:.4}", c.touch_speed),
            c.touch_as_asked().to_string(),
            format!("{:.2}", c.capture_gap * 1e3),
        ];
        row.extend(
            c.after_frozen
                .iter()
                .chain(&c.before_frozen)
                .chain(&c.live)
                .map(|v| format!("{v:.4}")),
        );
        row.extend([c.misses.to_string(), c.slips.to_string()]);
        csv.row(row);
    }
    csv.finish()
}

/// The mean of `figure` over `cells` with its 95 % interval over their seeds: the grid is the
/// design and the seeds the sample, so each seed's mean over its cells is one observation and
/// those are bootstrapped (figure `k`'s own stream); undefined with one seed.
/// The distinct seeds, in order of first appearance.
fn seeds_of(seeds: impl Iterator<Item = u64>) -> Vec<u64> {
    let mut out: Vec<u64> = Vec::new();
    for s in seeds {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

fn over_seeds(cells: &[&ImpactCell], k: u64, figure: impl Fn(&ImpactCell) -> f64) -> Interval {
    let seeds = seeds_of(cells.iter().map(|c| c.seed));
    let per_seed: Vec<f64> = seeds
        .iter()
        .map(|s| mean(cells.iter().filter(|c| c.seed == *s).map(|c| figure(c))))
        .collect();
    crate::stats::bootstrap_mean(&per_seed, super::BOOTSTRAP_SEED ^ k)
}

/// Per family and perch: the tilt excursion after contact against the quiet second before,
/// the mechanism's figures, how many touches came at the asked speed, the largest capture gap,
/// misses and slips; then the touch speed per asked speed.
#[must_use]
pub fn impact_report(cells: &[ImpactCell], families: &[Family]) -> String {
    let mut out = String::new();
    let seeds = seeds_of(cells.iter().map(|c| c.seed));
    let _ = writeln!(
        out,
        "Perch impact, aimed exactly: per family and perch, means over offsets and speeds (the first-attempt grips for the attitude), with 95 % intervals over the {} seeds {} (a seeded bootstrap of the per-seed means; Wilson for the grips)",
        seeds.len(),
        super::seeds::written(&seeds, "—")
    );
    let _ = writeln!(
        out,
        "tilt = max(roll, pitch) of mean |attitude − set-point frozen at contact| [deg], 1 s after contact / quiet 1 s before; live = vs the live set-point over Table I's window"
    );
    let _ = writeln!(
        out,
        "{:<15} | {:<22} | {:>20} | {:>20} | {:>20} | {:>20} | {:>18} | {:>18} | {:>18} | {:>7} | {:>7} | {:>6} | {:>5}",
        "controller",
        "perch",
        "grips [%]",
        "tilt after [°]",
        "tilt before [°]",
        "live [°]",
        "peak [N]",
        "J [N·s]",
        "∫|F|dt [N·s]",
        "v ok",
        "gap max",
        "misses",
        "slips"
    );
    for &family in families {
        let mut perches: Vec<PerchCase> = Vec::new();
        for c in cells.iter().filter(|c| c.family == family) {
            if !perches.contains(&c.perch) {
                perches.push(c.perch);
            }
        }
        for perch in perches {
            let group: Vec<&ImpactCell> = cells
                .iter()
                .filter(|c| c.family == family && c.perch == perch)
                .collect();
            let gripped: Vec<&ImpactCell> =
                group.iter().copied().filter(|c| c.first_attempt).collect();
            let after = over_seeds(&gripped, 1, |c| c.tilt_excursion().0);
            let before = over_seeds(&gripped, 2, |c| c.tilt_excursion().1);
            let live = over_seeds(&gripped, 3, |c| c.live[0].max(c.live[1]));
            let gap = group
                .iter()
                .map(|c| c.capture_gap)
                .filter(|g| g.is_finite())
                .fold(f64::NAN, f64::max);
            let _ = writeln!(
                out,
                "{:<15} | {:<22} | {:>3}/{:<3} {:>12.0} | {:>20.3} | {:>20.3} | {:>20.3} | {:>18.1} | {:>18.3} | {:>18.3} | {:>3}/{:<3} | {:>5.1}mm | {:>6} | {:>5}",
                family.to_string(),
                perch.label(),
                gripped.len(),
                group.len(),
                crate::stats::wilson(gripped.len(), group.len()).scaled(100.0),
                after,
                before,
                live,
                over_seeds(&group, 4, |c| c.peak_force),
                over_seeds(&group, 5, |c| c.net_impulse),
                over_seeds(&group, 6, |c| c.force_integral),
                group.iter().filter(|c| c.touch_as_asked()).count(),
                group.len(),
                gap * 1e3,
                group.iter().map(|c| c.misses).sum::<u32>(),
                group.iter().map(|c| c.slips).sum::<u32>()
            );
        }
    }
    let _ = writeln!(
        out,
        "Columns: grips: first-attempt grips / missions [%] [Wilson]; peak: the largest mechanism force on the airframe in the {:.0} ms after the first touch; \
         J: the net impulse |∫F dt| over those {:.0} ms; ∫|F|dt: push and pull added over them (not an impulse); \
         v ok: missions whose touch speed was within ±{:.0} % of the asked; gap max: the largest mount-to-surface gap when the strips arrived; \
         misses: closures on air; slips: grips that broke.",
        crate::record::IMPACT_PULSE * 1e3,
        crate::record::IMPACT_PULSE * 1e3,
        TOUCH_SPEED_TOLERANCE * 100.0
    );
    let mut speeds: Vec<f64> = Vec::new();
    for c in cells {
        if !speeds.contains(&c.speed) {
            speeds.push(c.speed);
        }
    }
    let _ = writeln!(
        out,
        "\nTouch speed [m/s] per asked speed (mean over perches and offsets with its 95 % interval over seeds; ok: within ±{:.0} % of the asked)",
        TOUCH_SPEED_TOLERANCE * 100.0
    );
    for &family in families {
        let _ = write!(out, "{:<15}", family.to_string());
        for &speed in &speeds {
            let group: Vec<&ImpactCell> = cells
                .iter()
                .filter(|c| c.family == family && c.speed == speed)
                .collect();
            let _ = write!(
                out,
                " | asked {:.2}: {:.3} ({}/{} ok)",
                speed,
                over_seeds(&group, 7, |c| c.touch_speed),
                group.iter().filter(|c| c.touch_as_asked()).count(),
                group.len()
            );
        }
        let _ = writeln!(out);
    }
    out
}
