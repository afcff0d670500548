//! Monte Carlo: N randomised missions per controller, in parallel, shardable over seed ranges
//! so that a batch scheduler can spread a large sweep over machines; the shards merge into the
//! same report as the unsharded run, byte for byte.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use quad_dynamics::SplitMix64;
use rayon::prelude::*;

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::flight::{Family, Tuning};
use crate::mission;
use crate::scenario::{Scenario, layout};
use crate::stats::{self, Interval};

pub use super::shard::Shard;

/// The randomised scenario of one seed: fan 4–12 m/s, turbulence 0.2–1 m/s, perch 35–85 mm,
/// approach offset ±3 cm, true mass −10…+20 % and inertia −20…+30 % off the paper drone, the
/// controllers' nominal model off the truth by m0/m and M0/M in 0.8–1.25 (log-uniform),
/// sensor noise ×0.5–2.
#[must_use]
pub fn scenario_for(seed: u64) -> Scenario {
    let mut rng = SplitMix64::new(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0x5eed);
    let mut uniform = |lo: f64, hi: f64| lo + (hi - lo) * rng.uniform::<f64>();
    let mut s = Scenario::nominal(seed);
    s.fan_speed = uniform(4.0, 12.0);
    s.turbulence = uniform(0.2, 1.0);
    s.perch_diameter = uniform(0.035, 0.085);
    s.approach_offset = uniform(-0.03, 0.03);
    s.mass_error = uniform(-0.1, 0.2);
    s.inertia_error = uniform(-0.2, 0.3);
    s.noise_scale = uniform(0.5, 2.0);
    s.nominal_mass_ratio = uniform(0.8_f64.ln(), 1.25_f64.ln()).exp();
    s.nominal_inertia_ratio = uniform(0.8_f64.ln(), 1.25_f64.ln()).exp();
    s
}

/// The drawn parameters of a sweep record, in the record's column order, with their names.
pub const PARAMETERS: [&str; 9] = [
    "fan_speed",
    "turbulence",
    "perch_mm",
    "approach_offset",
    "mass_error",
    "inertia_error",
    "nominal_mass_ratio",
    "nominal_inertia_ratio",
    "noise_scale",
];

/// One mission's result, as one CSV record (every float printed in Rust's shortest exact
/// form, so records survive a file round trip bit for bit).
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// The seed.
    pub seed: u64,
    /// The family.
    pub family: Family,
    /// Perched, escaped and landed.
    pub success: bool,
    /// Landed under control.
    pub landed: bool,
    /// Crashed.
    pub crashed: bool,
    /// Mean |attitude error| around the impact per axis \[deg\] (NaN without contact).
    pub attitude_deg: [f64; 3],
    /// Mean |position error| under the wind per axis \[cm\].
    pub position_cm: [f64; 3],
    /// Closure time \[ms\] (NaN without contact).
    pub closure_ms: f64,
    /// Energy \[J\].
    pub energy_j: f64,
    /// Time the position law was saturated \[s\].
    pub saturated_s: f64,
    /// Mount to perch surface when the strips arrived, first capture \[mm\] (NaN: none).
    pub capture_gap_mm: f64,
    /// Climb speed at the first touch \[m/s\] (NaN: no touch).
    pub touch_speed: f64,
    /// How it ended: perched, missed, slipped, lost-tracking, tilt, crashed, incomplete.
    pub cause: String,
    /// Every drawn parameter, in [`PARAMETERS`]' order (perch diameter in mm).
    pub drawn: [f64; 9],
}

/// The record file's header line.
pub const HEADER: &str = "seed,controller,success,landed,crashed,att_x_deg,att_y_deg,att_z_deg,pos_x_cm,pos_y_cm,pos_z_cm,closure_ms,energy_j,pos_saturated_s,capture_gap_mm,touch_speed_m_s,cause,fan_speed,turbulence,perch_mm,approach_offset,mass_error,inertia_error,nominal_mass_ratio,nominal_inertia_ratio,noise_scale";

/// Fields per record line.
const FIELDS: usize = 26;

impl Record {
    fn from_result(r: &mission::MissionResult) -> Self {
        let m = &r.metrics;
        Record {
            seed: r.scenario.seed,
            family: r.family,
            success: r.outcome.success,
            landed: r.outcome.landed,
            crashed: r.outcome.crashed,
            attitude_deg: m.attitude_error_deg.map(|s| s.mean_abs),
            position_cm: m.position_error_cm.map(|s| s.mean_abs),
            closure_ms: m.closure_time_ms.unwrap_or(f64::NAN),
            energy_j: m.energy_j,
            saturated_s: m.position_saturated_s,
            capture_gap_mm: m.capture_gap.map_or(f64::NAN, |g| g * 1e3),
            touch_speed: m.impact.map_or(f64::NAN, |i| i.touch_speed),
            cause: r.outcome.cause().to_string(),
            drawn: drawn(&r.scenario),
        }
    }

    /// The CSV line.
    #[must_use]
    pub fn to_line(&self) -> String {
        let a = self.attitude_deg;
        let p = self.position_cm;
        let mut line = format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.seed,
            self.family.slug(),
            u8::from(self.success),
            u8::from(self.landed),
            u8::from(self.crashed),
            a[0],
            a[1],
            a[2],
            p[0],
            p[1],
            p[2],
            self.closure_ms,
            self.energy_j,
            self.saturated_s,
            self.capture_gap_mm,
            self.touch_speed,
            self.cause
        );
        for v in self.drawn {
            line.push(',');
            line.push_str(&v.to_string());
        }
        line
    }

    /// Parses a CSV line.
    ///
    /// # Errors
    /// [`Error::Parse`] saying what is malformed (without a file name: [`merge`] adds it).
    pub fn parse(line: &str) -> Result<Self> {
        let bad = |message: String| Error::Parse {
            path: PathBuf::from("<record>"),
            line: None,
            message,
        };
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != FIELDS {
            return Err(bad(format!(
                "expected {FIELDS} fields, found {}: `{line}`",
                f.len()
            )));
        }
        let num = |i: usize| {
            f[i].parse::<f64>()
                .map_err(|_| bad(format!("field {} `{}` is not a number", i + 1, f[i])))
        };
        let flag = |i: usize| match f[i] {
            "0" => Ok(false),
            "1" => Ok(true),
            other => Err(bad(format!("field {} `{other}` is not 0 or 1", i + 1))),
        };
        let family = Family::EVERY
            .into_iter()
            .find(|fam| fam.slug() == f[1])
            .ok_or_else(|| bad(format!("unknown controller `{}`", f[1])))?;
        Ok(Record {
            seed: f[0]
                .parse()
                .map_err(|_| bad(format!("seed `{}` is not a number", f[0])))?,
            family,
            success: flag(2)?,
            landed: flag(3)?,
            crashed: flag(4)?,
            attitude_deg: [num(5)?, num(6)?, num(7)?],
            position_cm: [num(8)?, num(9)?, num(10)?],
            closure_ms: num(11)?,
            energy_j: num(12)?,
            saturated_s: num(13)?,
            capture_gap_mm: num(14)?,
            touch_speed: num(15)?,
            cause: f[16].to_string(),
            drawn: [
                num(17)?,
                num(18)?,
                num(19)?,
                num(20)?,
                num(21)?,
                num(22)?,
                num(23)?,
                num(24)?,
                num(25)?,
            ],
        })
    }
}

/// The drawn parameters of `s` as a record holds them: in [`PARAMETERS`]' order, the perch
/// diameter in mm.
pub fn drawn(s: &Scenario) -> [f64; 9] {
    [
        s.fan_speed,
        s.turbulence,
        s.perch_diameter * 1e3,
        s.approach_offset,
        s.mass_error,
        s.inertia_error,
        s.nominal_mass_ratio,
        s.nominal_inertia_ratio,
        s.noise_scale,
    ]
}

/// Runs the missions of `seeds` in the shard's range of them, every family, in parallel.
///
/// # Errors
/// A mission that could not be set up.
pub fn run(
    seeds: &[u64],
    shard: Shard,
    families: &[Family],
    tuning: &Tuning,
    progress: bool,
) -> Result<Vec<Record>> {
    let range = shard.range(seeds.len() as u64);
    let jobs: Vec<(u64, Family)> = seeds[range.start as usize..range.end as usize]
        .iter()
        .flat_map(|&seed| families.iter().map(move |&f| (seed, f)))
        .collect();
    let bar = super::progress_bar(
        jobs.len() as u64,
        progress,
        "{bar:40} {pos}/{len} missions, {per_sec}, eta {eta}",
    );
    let results: Result<Vec<Record>> = jobs
        .par_iter()
        .map(|&(seed, family)| {
            let result =
                mission::run(family, &scenario_for(seed), tuning).map(|r| Record::from_result(&r));
            bar.inc(1);
            result
        })
        .collect();
    bar.finish_and_clear();
    let mut records = results?;
    records.sort_by_key(|r| (r.seed, r.family));
    Ok(records)
}

/// The record file of a shard: header and sorted records.
#[must_use]
pub fn to_file(records: &[Record]) -> String {
    let mut out = String::from(HEADER);
    out.push('\n');
    for r in records {
        out.push_str(&r.to_line());
        out.push('\n');
    }
    out
}

/// Reads and merges record files, each given as its path (for messages) and its text;
/// refuses duplicates.
///
/// # Errors
/// [`Error::Parse`] naming the file and line of a malformed record, or a mission present
/// twice.
pub fn merge(files: &[(&Path, String)]) -> Result<Vec<Record>> {
    let mut all = Vec::new();
    for (path, text) in files {
        let at = |line: Option<usize>, message: String| Error::Parse {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut lines = text.lines();
        if lines.next() != Some(HEADER) {
            return Err(at(Some(1), "not the record header".into()));
        }
        for (n, line) in lines.enumerate().filter(|(_, l)| !l.is_empty()) {
            let record = Record::parse(line).map_err(|e| match e {
                Error::Parse { message, .. } => at(Some(n + 2), message),
                other => other,
            })?;
            all.push(record);
        }
    }
    all.sort_by_key(|r| (r.seed, r.family));
    if let Some(w) = all
        .windows(2)
        .find(|w| (w[0].seed, w[0].family) == (w[1].seed, w[1].family))
    {
        return Err(Error::Study(format!(
            "mission seed {} / {} appears twice (overlapping shards?)",
            w[0].seed, w[0].family
        )));
    }
    Ok(all)
}

/// The bootstrap interval of the mean of `figure` over `rs` (figure `k`'s own stream).
fn mean_of(rs: &[&Record], k: u64, figure: impl Fn(&Record) -> f64) -> Interval {
    let values: Vec<f64> = rs.iter().map(|r| figure(r)).collect();
    stats::bootstrap_mean(&values, super::BOOTSTRAP_SEED ^ k)
}

/// The Wilson interval of the records of `rs` for which `test` holds, in %.
fn rate_of(rs: &[&Record], test: impl Fn(&Record) -> bool) -> Interval {
    stats::wilson(rs.iter().filter(|r| test(r)).count(), rs.len()).scaled(100.0)
}

/// The sweep report: per controller the success, landing and crash rates with their Wilson
/// 95 % intervals and the mean of each per-mission statistic with its bootstrap 95 % interval
/// (across missions); every pair of controllers compared on the seeds both flew; the perch
/// impact; the outcomes by cause; success by quarter of each drawn parameter. A pure
/// function of the records.
#[must_use]
pub fn report(records: &[Record]) -> String {
    let mut by_family: BTreeMap<Family, Vec<&Record>> = BTreeMap::new();
    for r in records {
        by_family.entry(r.family).or_default().push(r);
    }
    // Seed order, so that the bootstrap sees the same sequence whatever the records' order.
    for rs in by_family.values_mut() {
        rs.sort_by_key(|r| r.seed);
    }
    let seeds: std::collections::BTreeSet<u64> = records.iter().map(|r| r.seed).collect();
    let named = super::seeds::written(&seeds.iter().copied().collect::<Vec<_>>(), "none");
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Monte Carlo sweep: {} missions per controller (seeds {named}); rates with Wilson, means (|e| over each mission's window, then across missions) with bootstrap 95 % intervals",
        seeds.len(),
    );
    let _ = writeln!(
        out,
        "{:<14} | {:>15} | {:>15} | {:>13} | {:>19} | {:>19} | {:>19} | {:>19} | {:>19} | {:>19} | {:>19} | {:>19}",
        "controller",
        "success [%]",
        "landed [%]",
        "crashed [%]",
        "att X [deg]",
        "att Y [deg]",
        "att Z [deg]",
        "pos X [cm]",
        "pos Y [cm]",
        "pos Z [cm]",
        "closure [ms]",
        "saturated [s]"
    );
    for (family, rs) in &by_family {
        let _ = write!(
            out,
            "{:<14} | {:>15.0} | {:>15.0} | {:>13.0}",
            family.to_string(),
            rate_of(rs, |r| r.success),
            rate_of(rs, |r| r.landed),
            rate_of(rs, |r| r.crashed)
        );
        for axis in 0..6 {
            let m = mean_of(rs, axis as u64, |r| {
                if axis < 3 {
                    r.attitude_deg[axis]
                } else {
                    r.position_cm[axis - 3]
                }
            });
            let _ = write!(out, " | {m:>19.2}");
        }
        let closure = mean_of(rs, 6, |r| r.closure_ms);
        let sat = mean_of(rs, 7, |r| r.saturated_s);
        let _ = writeln!(out, " | {closure:>19.1} | {sat:>19.2}");
    }
    let (before, after) = layout::IMPACT_WINDOW;
    let _ = writeln!(
        out,
        "Columns (every error a magnitude, no sign; each mission's figure, then the mean over the missions that have it, [95 % interval]):\n  \
         success: perched, hung with the propellers off, escaped and landed; landed: reached the ground under control (after a success or an abort); crashed: hit the ground hard or ended upside down [% of missions];\n  \
         att X/Y/Z: mean |attitude − live set-point| in roll, pitch and yaw (ZYX Euler angles, yaw wrapped) from {before} s before to {after} s after contact, Table I's window (missions without contact left out) [deg];\n  \
         pos X/Y/Z: mean |position − reference| per world axis over the gust window t ∈ [{}, {}) s, the fan blowing along y [cm];\n  \
         closure: trigger command to contact, servo latency included [ms]; saturated: time over the whole mission that the position law saturated or its tilt limit was active [s].",
        layout::WIND_WINDOW.0,
        layout::WIND_WINDOW.1,
    );
    let _ = writeln!(
        out,
        "\nPaired on the same seeds (row − column; success in percentage points, Newcombe 95 % interval, McNemar p; settled = the interval excludes 0 or lies within ±{:.0} pp):",
        100.0 * super::SUCCESS_MARGIN
    );
    let families: Vec<(&Family, &Vec<&Record>)> = by_family.iter().collect();
    for (k, (fa, ra)) in families.iter().enumerate() {
        for (fb, rb) in &families[k + 1..] {
            let (x, y): (Vec<bool>, Vec<bool>) = ra
                .iter()
                .filter_map(|a| {
                    rb.iter()
                        .find(|b| b.seed == a.seed)
                        .map(|b| (a.success, b.success))
                })
                .unzip();
            let c = stats::mcnemar(&x, &y);
            let _ = writeln!(
                out,
                "  {} − {}: {:.1} pp (p = {:.3}; {}, N = {})",
                fa.slug(),
                fb.slug(),
                c.difference.scaled(100.0),
                c.p_value,
                super::Verdict::of_success(&c),
                x.len()
            );
        }
    }
    let _ = writeln!(
        out,
        "\nThe perch impact: capture gap (mount to surface when the strips arrived) and touch speed"
    );
    for (family, rs) in &by_family {
        let gaps: Vec<f64> = rs
            .iter()
            .map(|r| r.capture_gap_mm)
            .filter(|g| g.is_finite())
            .collect();
        let largest = gaps.iter().copied().fold(f64::NAN, f64::max);
        let gap = stats::bootstrap_mean(&gaps, super::BOOTSTRAP_SEED ^ 8);
        let v = mean_of(rs, 9, |r| r.touch_speed);
        let _ = writeln!(
            out,
            "  {:<14} gap mean {gap:.2} mm, largest {largest:.2} mm ({} captures); touch speed mean {v:.3} m/s",
            family.to_string(),
            gaps.len()
        );
    }
    let _ = writeln!(out, "\nOutcomes by cause:");
    for (family, rs) in &by_family {
        let mut causes: BTreeMap<&str, usize> = BTreeMap::new();
        for r in rs {
            *causes.entry(r.cause.as_str()).or_default() += 1;
        }
        let list: Vec<String> = causes.iter().map(|(c, n)| format!("{c} {n}")).collect();
        let _ = writeln!(out, "  {:<14} {}", family.to_string(), list.join(", "));
    }
    let _ = writeln!(
        out,
        "\nSuccess rate [%] by quarter of each drawn parameter's range (low → high), with the quarter's missions and the Wilson 95 % interval:"
    );
    for (k, name) in PARAMETERS.iter().enumerate() {
        let values: Vec<f64> = records.iter().map(|r| r.drawn[k]).collect();
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            continue;
        }
        let bin = |v: f64| (((v - lo) / (hi - lo) * 4.0) as usize).min(3);
        let _ = writeln!(out, "  {name} [{lo:.3} … {hi:.3}]");
        for (family, rs) in &by_family {
            let mut counts = [(0usize, 0usize); 4];
            for r in rs {
                let b = bin(r.drawn[k]);
                counts[b].1 += 1;
                if r.success {
                    counts[b].0 += 1;
                }
            }
            let cells: Vec<String> = counts
                .iter()
                .map(|(ok, n)| {
                    if *n == 0 {
                        "  — ".into()
                    } else {
                        format!("{:>16.0} of {n:<4}", stats::wilson(*ok, *n).scaled(100.0))
                    }
                })
                .collect();
            let _ = writeln!(out, "    {:<22} {}", family.slug(), cells.join(" | "));
        }
        let _ = writeln!(out);
    }
    out
}
