//! The tuning protocol: every family searches its own free parameters with the same budget,
//! the same derivative-free [`search`](mod@super::search), the same cost and the same tuning
//! seeds; the result is then evaluated on held-out seeds.
//!
//! The free parameters ([`parameters`]): an observer family has its bandwidth ratio `ρ` per
//! loop (2 parameters); the PID has its derivative filter ratio per loop and its three gains
//! per loop as multiples of the procedure's design (8 parameters). The budget counts parameter
//! vectors evaluated, each flown on every tuning seed, and is the same for every family.

use std::fmt::Write as _;
use std::sync::Mutex;

use rayon::prelude::*;

use super::search::{self, Bounds};
use super::{
    Conditions, IMPACT_WEIGHT, Job, NOISE_WEIGHT, RELATIVE_MARGIN, SUCCESS_MARGIN, Sample, Seeds,
    Summary, Verdict, compare, compare_success, cost, fly, samples_of,
};
use crate::error::{Error, Result};
use crate::flight::{Family, LoopRatios, PidScale, PidScales, Tuning};
use crate::mission;
use crate::scenario::layout;
use crate::stats::Interval;

/// Parameter vectors each family may evaluate, by default.
pub const BUDGET: usize = 48;
/// The range every bandwidth ratio `ρ` is searched over.
pub const RATIO_BOUNDS: Bounds = Bounds { lo: 0.5, hi: 24.0 };
/// The range every PID gain multiple is searched over.
pub const GAIN_BOUNDS: Bounds = Bounds { lo: 0.125, hi: 8.0 };

/// One free parameter of a family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameter {
    /// Its name in reports (`ρ_p`, `kp_a`, …).
    pub name: &'static str,
    /// The range searched.
    pub bounds: Bounds,
}

const fn ratio(name: &'static str) -> Parameter {
    Parameter {
        name,
        bounds: RATIO_BOUNDS,
    }
}

const fn gain(name: &'static str) -> Parameter {
    Parameter {
        name,
        bounds: GAIN_BOUNDS,
    }
}

const OBSERVER_PARAMETERS: [Parameter; 2] = [ratio("ρ_p"), ratio("ρ_a")];
const PID_PARAMETERS: [Parameter; 8] = [
    ratio("ρ_p"),
    ratio("ρ_a"),
    gain("kp_p"),
    gain("ki_p"),
    gain("kd_p"),
    gain("kp_a"),
    gain("ki_a"),
    gain("kd_a"),
];

/// The free parameters of `family`, in the order of its parameter vectors.
#[must_use]
pub fn parameters(family: Family) -> &'static [Parameter] {
    if family == Family::Pid {
        &PID_PARAMETERS
    } else {
        &OBSERVER_PARAMETERS
    }
}

/// `family`'s parameter vector in `tuning`.
#[must_use]
pub fn read(tuning: &Tuning, family: Family) -> Vec<f64> {
    let r = tuning.ratios_of(family);
    let mut v = vec![r.position, r.attitude];
    if family == Family::Pid {
        for s in [tuning.pid.position, tuning.pid.attitude] {
            v.extend([s.kp, s.ki, s.kd]);
        }
    }
    v
}

/// `tuning` with `family`'s parameters set to `values` (missing entries keep their value).
#[must_use]
pub fn apply(tuning: &Tuning, family: Family, values: &[f64]) -> Tuning {
    let mut v = read(tuning, family);
    for (slot, x) in v.iter_mut().zip(values) {
        *slot = *x;
    }
    let mut t = tuning.with_ratios(
        family,
        LoopRatios {
            position: v[0],
            attitude: v[1],
        },
    );
    if family == Family::Pid && v.len() == 8 {
        let scale = |k: usize| PidScale {
            kp: v[k],
            ki: v[k + 1],
            kd: v[k + 2],
        };
        t.pid = PidScales {
            position: scale(2),
            attitude: scale(5),
        };
    }
    t
}

/// What [`tune`] found for one family.
#[derive(Debug, Clone, PartialEq)]
pub struct Tuned {
    /// The family.
    pub family: Family,
    /// The chosen parameter vector (names in [`parameters`]).
    pub values: Vec<f64>,
    /// Its summary on the tuning seeds.
    pub on_tuning: Summary,
    /// Its missions on the tuning seeds.
    pub on_tuning_samples: Vec<Sample>,
    /// Parameter vectors evaluated (the budget unless the search converged first).
    pub evaluations: usize,
    /// Missions flown: evaluations × tuning seeds.
    pub missions: usize,
    /// Every vector evaluated with its mean cost on the tuning seeds, in order.
    pub trail: Vec<(Vec<f64>, f64)>,
}

impl Tuned {
    /// `base` with this family's parameters.
    #[must_use]
    pub fn apply(&self, base: &Tuning) -> Tuning {
        apply(base, self.family, &self.values)
    }
}

/// The protocol: for each family, [`search::minimise`] over its [`parameters`] with `budget`
/// evaluations, each the mean [`cost`] over `seeds` (normally the tuning seeds; a vector
/// that fails on any of them is infeasible). The families are searched in parallel; each
/// search is deterministic.
///
/// # Errors
/// No seeds, a zero budget, a mission that could not be set up for a reason other than a
/// parameter a library refused, or a family with no feasible vector in its budget.
pub fn tune(
    families: &[Family],
    seeds: &[u64],
    budget: usize,
    conditions: &Conditions,
    base: &Tuning,
    progress: bool,
) -> Result<Vec<Tuned>> {
    if seeds.is_empty() {
        return Err(Error::Study(
            "the tuning protocol needs at least one tuning seed".into(),
        ));
    }
    if budget == 0 {
        return Err(Error::Study(
            "the tuning protocol needs a budget of at least one evaluation".into(),
        ));
    }
    let bar = super::progress_bar(
        (families.len() * budget * seeds.len()) as u64,
        progress,
        "tune: {bar:40} {pos}/{len} missions, {per_sec}, eta {eta}",
    );
    let failure: Mutex<Option<Error>> = Mutex::new(None);
    let out: Vec<Option<Tuned>> = families
        .par_iter()
        .map(|&family| {
            let bounds: Vec<Bounds> = parameters(family).iter().map(|p| p.bounds).collect();
            let mut flown: Vec<(Vec<f64>, Vec<Sample>)> = Vec::new();
            let found = search::minimise(&bounds, budget, |points| {
                let jobs: Vec<(usize, u64)> = (0..points.len())
                    .flat_map(|i| seeds.iter().map(move |&s| (i, s)))
                    .collect();
                let samples: Vec<Option<Sample>> = jobs
                    .par_iter()
                    .map(|&(i, seed)| {
                        let tuning = apply(base, family, &points[i]);
                        let result = mission::run(family, &conditions.scenario(seed), &tuning);
                        bar.inc(1);
                        match result {
                            Ok(r) => Some(Sample::of(&r)),
                            Err(Error::Build { .. }) => None,
                            Err(e) => {
                                if let Ok(mut slot) = failure.lock() {
                                    slot.get_or_insert(e);
                                }
                                None
                            }
                        }
                    })
                    .collect();
                points
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        let of: Option<Vec<Sample>> = jobs
                            .iter()
                            .zip(&samples)
                            .filter(|((j, _), _)| *j == i)
                            .map(|(_, s)| *s)
                            .collect();
                        let Some(of) = of else {
                            return f64::INFINITY;
                        };
                        let c = of.iter().map(cost).sum::<f64>() / of.len() as f64;
                        flown.push((p.clone(), of));
                        c
                    })
                    .collect()
            });
            let on_tuning_samples = flown
                .iter()
                .find(|(p, _)| *p == found.best)
                .map(|(_, s)| s.clone())?;
            found.cost.is_finite().then(|| Tuned {
                family,
                values: found.best.clone(),
                on_tuning: Summary::of(&on_tuning_samples),
                on_tuning_samples,
                evaluations: found.evaluations,
                missions: found.evaluations * seeds.len(),
                trail: found.trail,
            })
        })
        .collect();
    bar.finish_and_clear();
    if let Some(e) = failure.into_inner().ok().flatten() {
        return Err(e);
    }
    families
        .iter()
        .zip(out)
        .map(|(family, t)| {
            t.ok_or_else(|| {
                Error::Study(format!(
                    "{family}: no parameter vector in the budget of {budget} succeeds on every tuning seed"
                ))
            })
        })
        .collect()
}

/// A family flown on held-out seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluated {
    /// The family.
    pub family: Family,
    /// Over the seeds flown.
    pub summary: Summary,
    /// Every mission, in seed order.
    pub samples: Vec<Sample>,
}

/// The pairwise comparisons [`evaluate`] settles, of `a` against `b`: success, and the
/// protocol's cost and the gust-axis error over the seeds both succeeded on.
#[must_use]
pub fn comparisons(a: &Evaluated, b: &Evaluated) -> [(&'static str, Verdict, Interval); 3] {
    let success = compare_success(&a.samples, &b.samples);
    let scale = |x: f64, y: f64| 0.5 * (x + y);
    let figure = |name: &'static str, f: fn(&Sample) -> f64, sa: f64, sb: f64| {
        let both = |s: &Sample| if s.success { f(s) } else { f64::NAN };
        let d = compare(&a.samples, &b.samples, both);
        (
            name,
            Verdict::of_difference(&d, scale(sa, sb)),
            d.difference,
        )
    };
    [
        ("success", Verdict::of_success(&success), success.difference),
        figure(
            "cost",
            cost,
            a.summary.cost_of_successes,
            b.summary.cost_of_successes,
        ),
        figure(
            "gust [cm]",
            |s| s.gust_error_cm,
            a.summary.gust_error_cm.estimate,
            b.summary.gust_error_cm.estimate,
        ),
    ]
}

/// The tuned families flown on `seeds` (normally held-out seeds), `batch` seeds at a time
/// (0: all at once) until every pairwise comparison of [`comparisons`] is settled or the
/// seeds run out (a figure without an interval, fewer than two seeds that both families
/// succeeded on, counts as settled once the success comparison is). Every family flies the
/// same seeds.
///
/// # Errors
/// No seeds, or a mission that could not be set up.
pub fn evaluate(
    families: &[Family],
    tuning: &Tuning,
    seeds: &[u64],
    batch: usize,
    conditions: &Conditions,
    progress: bool,
) -> Result<Vec<Evaluated>> {
    if seeds.is_empty() {
        return Err(Error::Study("an evaluation needs at least one seed".into()));
    }
    let batch = if batch == 0 {
        seeds.len()
    } else {
        batch.min(seeds.len())
    };
    let mut out: Vec<Evaluated> = families
        .iter()
        .map(|&family| Evaluated {
            family,
            summary: Summary::of(&[]),
            samples: Vec::new(),
        })
        .collect();
    let mut flown = 0;
    while flown < seeds.len() {
        let next = &seeds[flown..(flown + batch).min(seeds.len())];
        let jobs: Vec<Job> = families
            .iter()
            .enumerate()
            .flat_map(|(point, &family)| {
                next.iter().map(move |&seed| Job {
                    point,
                    family,
                    tuning: *tuning,
                    scenario: conditions.scenario(seed),
                })
            })
            .collect();
        let samples = fly(&jobs, progress, "evaluate")?;
        for (point, e) in out.iter_mut().enumerate() {
            e.samples.extend(samples_of(&jobs, &samples, point));
            e.summary = Summary::of(&e.samples);
        }
        flown += next.len();
        let settled = out.iter().enumerate().all(|(i, a)| {
            out[i + 1..].iter().all(|b| {
                let c = comparisons(a, b);
                // A figure with fewer than two seeds both succeeded on has no interval: it
                // waits for more seeds only while the success comparison does too.
                let success_settled = c[0].1.settled();
                success_settled && c[1..].iter().all(|x| x.1.settled() || !x.2.defined())
            })
        });
        if settled {
            break;
        }
    }
    Ok(out)
}

/// The paper's gust-axis error of its "well-tuned" PID (Table I) \[cm\].
pub const PAPER_PID_GUST_CM: f64 = 9.16;

/// The text report of a tuning run and its held-out evaluation.
#[must_use]
pub fn tune_report(
    tuned: &[Tuned],
    held_out: &[Evaluated],
    tuning_seeds: &Seeds,
    held_out_seeds: &[u64],
) -> String {
    let mut out = String::new();
    let budget = tuned.iter().map(|t| t.evaluations).max().unwrap_or(0);
    let _ = writeln!(
        out,
        "Tuning protocol: every family searches its own parameters with the same budget (parameter vectors × {} tuning seeds {tuning_seeds}), one search (a quarter Halton exploration of the log box, then Nelder–Mead), one cost = 3-axis mean |e| in the gust window [cm] + {NOISE_WEIGHT} × tilt set-point noise [deg] + {IMPACT_WEIGHT} × impact response against the set-point frozen at contact [deg]; success on every tuning seed required. Bounds: ρ ∈ [{}, {}], PID gain multiples ∈ [{}, {}].",
        tuning_seeds.len(),
        RATIO_BOUNDS.lo,
        RATIO_BOUNDS.hi,
        GAIN_BOUNDS.lo,
        GAIN_BOUNDS.hi,
    );
    let _ = writeln!(out, "\nChosen on the tuning seeds (budget {budget}):");
    for t in tuned {
        let values: Vec<String> = parameters(t.family)
            .iter()
            .zip(&t.values)
            .map(|(p, v)| format!("{} = {v:.3}", p.name))
            .collect();
        let _ = writeln!(
            out,
            "  {:<14} {} | evaluated {} vectors, {} missions | tuning cost {:.2}, success {:.0} %",
            t.family.to_string(),
            values.join(", "),
            t.evaluations,
            t.missions,
            t.on_tuning.cost_interval_of_successes(&t.on_tuning_samples),
            t.on_tuning.success.scaled(100.0)
        );
    }
    let n = held_out
        .iter()
        .map(|e| e.summary.missions)
        .max()
        .unwrap_or(0);
    let _ = writeln!(
        out,
        "\nHeld-out seeds ({n} flown of {}: {}), mean with 95 % interval (Wilson for rates, bootstrap for means):",
        held_out_seeds.len(),
        super::seeds::written(&held_out_seeds[..n.min(held_out_seeds.len())], "—")
    );
    let _ = writeln!(
        out,
        "{:<14} | {:>4} | {:>19} | {:>19} | {:>19} | {:>19} | {:>22} | {:>22}",
        "family",
        "N",
        "success [%]",
        "cost (successes)",
        "gust [cm]",
        "pos 3-axis [cm]",
        "tilt noise [°]",
        "impact response [°]"
    );
    for e in held_out {
        let s = &e.summary;
        let _ = writeln!(
            out,
            "{:<14} | {:>4} | {:>19.0} | {:>19.2} | {:>19.2} | {:>19.2} | {:>22.3} | {:>22.3}",
            e.family.to_string(),
            s.missions,
            s.success.scaled(100.0),
            s.cost_interval_of_successes(&e.samples),
            s.gust_error_cm,
            s.position_error_cm,
            s.tilt_noise_deg,
            s.rejection_error_deg,
        );
    }
    let _ = writeln!(
        out,
        "Columns (every error a magnitude, no sign; each mission's figure, then the mean over the missions that have it, [95 % interval]):\n  \
         N: held-out missions flown per family; success: perched, hung with the propellers off, escaped and landed [%];\n  \
         cost (successes): the tuning cost above (cm + {NOISE_WEIGHT} × ° + {IMPACT_WEIGHT} × °, no unit of its own), mean over the successful missions;\n  \
         {}; pos 3-axis: mean |position − reference| over x, y and z in that window, averaged over the axes [cm];\n  \
         {};\n  \
         impact response: mean |attitude − set-point frozen at contact (its mean over the {} s before)|, roll and pitch averaged, over the {} s after contact [°].",
        super::gust_legend(),
        super::TILT_NOISE_LEGEND,
        crate::record::FREEZE_AVERAGE,
        layout::REJECTION_WINDOW,
    );
    let _ = writeln!(
        out,
        "\nPaired differences on the same held-out seeds (row − column; negative cost or gust error: the row is better; positive success: the row is better), 95 % interval, settled = interval excludes 0 (ordered) or lies within ±{:.0} pp / ±{:.0} % (equivalent):",
        100.0 * SUCCESS_MARGIN,
        100.0 * RELATIVE_MARGIN
    );
    for (i, a) in held_out.iter().enumerate() {
        for b in &held_out[i + 1..] {
            let c = comparisons(a, b);
            let text: Vec<String> = c
                .iter()
                .map(|(name, verdict, d)| {
                    if *name == "success" {
                        format!("{name} {:.0} pp ({verdict})", d.scaled(100.0))
                    } else {
                        format!("{name} {d:.2} ({verdict})")
                    }
                })
                .collect();
            let _ = writeln!(
                out,
                "  {} − {}: {}",
                a.family.slug(),
                b.family.slug(),
                text.join("; ")
            );
        }
    }
    let open: Vec<String> = held_out
        .iter()
        .enumerate()
        .flat_map(|(i, a)| {
            held_out[i + 1..].iter().flat_map(move |b| {
                comparisons(a, b)
                    .into_iter()
                    .filter(|c| !c.1.settled() && c.2.defined())
                    .map(move |c| format!("{} − {} {}", a.family.slug(), b.family.slug(), c.0))
            })
        })
        .collect();
    if open.is_empty() {
        let _ = writeln!(out, "Every comparison is settled at N = {n}.");
    } else {
        let _ = writeln!(out, "Not settled at N = {n}: {}.", open.join("; "));
    }
    if let Some(pid) = held_out.iter().find(|e| e.family == Family::Pid) {
        let _ = writeln!(
            out,
            "\nPID gust-axis error on the held-out seeds: {:.2} cm (paper's well-tuned PID: {PAPER_PID_GUST_CM} cm; not tuned toward it).",
            pid.summary.gust_error_cm
        );
    }
    out
}

/// The held-out evaluation as CSV, one line per mission (the seed, the outcome, the cost and
/// its terms); intervals and paired differences follow from these lines and are in the
/// report.
#[must_use]
pub fn held_out_csv(held_out: &[Evaluated]) -> String {
    let mut out = String::from(
        "family,seed,success,cause,cost,position_error_cm,gust_error_cm,tilt_noise_deg,impact_response_deg,contact_error_deg\n",
    );
    for e in held_out {
        for s in &e.samples {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{}",
                e.family.slug(),
                s.seed,
                u8::from(s.success),
                s.cause,
                cost(s),
                s.position_error_cm,
                s.gust_error_cm,
                s.tilt_noise_deg,
                s.rejection_error_deg,
                s.contact_error_deg
            );
        }
    }
    out
}

/// The chosen parameters as CSV, one line per family and parameter, every value to the bit
/// (`{}` prints the shortest decimal that reads back to the same `f64`).
#[must_use]
pub fn chosen_csv(tuned: &[Tuned]) -> String {
    let mut out = String::from("family,parameter,value,evaluations,missions,tuning_cost\n");
    for t in tuned {
        for (p, v) in parameters(t.family).iter().zip(&t.values) {
            let _ = writeln!(
                out,
                "{},{},{v},{},{},{}",
                t.family.slug(),
                p.name,
                t.evaluations,
                t.missions,
                t.on_tuning.cost
            );
        }
    }
    out
}
