//! The studies: `tune`, `pareto`, `robustness`, `faults`, `impact`. Each flies the configuration's
//! scenario with its own seeds (the tuning seeds, or the held-out seeds and further ones).

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use perching_mission::config::Config;
use perching_mission::report::{self, figures};
use perching_mission::study::records::TunedFamily;
use perching_mission::study::shard::{self, Record, ShardSpec, fingerprint};
use perching_mission::study::{self, Conditions, Seeds, Settle, Throughput};
use perching_mission::{Family, Result, Tuning};

use crate::options::{FamilyArgs, Given, ScenarioArgs};

/// What every study takes: the families, the scenario and where the report goes.
#[derive(Args, Debug, Clone)]
pub(crate) struct StudyArgs {
    #[command(flatten)]
    pub(crate) families: FamilyArgs,
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// The seeds the tuning in use was chosen on, e.g. 101-106 (the default); `tune` tunes on
    /// them and the other studies refuse to report on them.
    #[arg(long)]
    pub(crate) tuning_seeds: Option<Seeds>,
    /// Let a study report on tuning seeds.
    #[arg(long)]
    pub(crate) allow_tuning_seeds: bool,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub(crate) out: PathBuf,
}

impl StudyArgs {
    fn apply(&self, config: &mut Config, given: &mut Given) {
        self.families.apply(config, given);
        self.scenario.apply(config, given);
        given.put_clone(
            &mut config.tuning_seeds,
            self.tuning_seeds.as_ref(),
            "tuning_seeds",
            "--tuning-seeds",
        );
        if self.allow_tuning_seeds {
            config.allow_tuning_seeds = true;
        }
    }
}

/// `--shard`, `--shard-count`, `--merge`: a study split over machines and merged back.
#[derive(Args, Debug, Clone)]
pub(crate) struct ShardArgs {
    /// Fly only shard i of n (0-based, e.g. 2/8) and write its record file; or `env`: the
    /// shard of a Slurm job array (SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN of
    /// SLURM_ARRAY_TASK_COUNT) or of a Kubernetes indexed job (JOB_COMPLETION_INDEX of
    /// --shard-count).
    #[arg(long, value_parser = ShardSpec::parse)]
    pub(crate) shard: Option<ShardSpec>,
    /// How many shards, 1 or more, with `--shard env` where the scheduler does not say
    /// (Kubernetes).
    #[arg(long)]
    pub(crate) shard_count: Option<u64>,
    /// Merge these shards' record files into the report instead of flying (the same
    /// configuration and flags as the shards).
    #[arg(long, num_args = 1.., conflicts_with = "shard")]
    pub(crate) merge: Vec<PathBuf>,
}

impl ShardArgs {
    fn active(&self) -> bool {
        self.shard.is_some() || !self.merge.is_empty()
    }
}

/// The outcomes of a study's `total` missions: flown here (`fly` of the whole range), or
/// merged from `--merge`'s record files; `None` when `--shard` flew one shard and wrote its
/// record file instead.
pub(crate) fn sharded<R: Record>(
    args: &ShardArgs,
    out: &Path,
    study: &str,
    config: &Config,
    total: usize,
    fly: impl FnOnce(Range<usize>) -> Result<Vec<R>>,
) -> Result<Option<Vec<R>>> {
    let plan = fingerprint(&format!("{study}\n{}", config.to_toml()?));
    if !args.merge.is_empty() {
        let files = shard::read(&args.merge)?;
        return shard::merge(study, plan, total, &files).map(Some);
    }
    let Some(spec) = args.shard else {
        return fly(0..total).map(Some);
    };
    let this = spec.resolve(args.shard_count, |v| std::env::var(v).ok())?;
    let range = this.range(total as u64);
    let started = Throughput::start();
    let records = fly(range.start as usize..range.end as usize)?;
    let name = this.file_name(study);
    report::write(
        out,
        &name,
        &shard::to_file(study, plan, this, total, &records)?,
    )?;
    println!(
        "{study} shard {this} of {total} missions: {}; records: {}/{name}",
        Throughput::since(started, records.len()),
        out.display()
    );
    Ok(None)
}

/// The throughput line of a study, or what was merged.
fn flown(args: &ShardArgs, started: (u64, Instant), missions: usize) -> String {
    if args.merge.is_empty() {
        Throughput::since(started, missions).to_string()
    } else {
        format!(
            "{missions} missions merged from {} record files",
            args.merge.len()
        )
    }
}

fn conditions(config: &Config) -> Conditions {
    Conditions {
        base: config.scenario.clone(),
    }
}

/// `mission tune`.
#[derive(Args, Debug, Clone)]
pub(crate) struct TuneArgs {
    #[command(flatten)]
    pub(crate) study: StudyArgs,
    /// Parameter vectors each family evaluates: 1–4096 (default 48).
    #[arg(long)]
    pub(crate) budget: Option<u64>,
    /// The held-out seeds the result is reported on, e.g. 9001-9040,9100 (default 201-240).
    #[arg(long)]
    pub(crate) seeds: Option<Seeds>,
    /// Held-out seeds added per round until every family comparison is settled: 0 or more
    /// (default 8; 0: all at once).
    #[arg(long)]
    pub(crate) batch: Option<u64>,
    #[command(flatten)]
    pub(crate) shards: ShardArgs,
}

impl TuneArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        self.study.apply(config, given);
        let t = &mut config.tune;
        given.put(&mut t.budget, self.budget, "tune.budget", "--budget");
        given.put_clone(&mut t.seeds, self.seeds.as_ref(), "tune.seeds", "--seeds");
        given.put(&mut t.batch, self.batch, "tune.batch", "--batch");
        Ok(())
    }
}

/// Tunes `families` on the tuning seeds, then flies each tuned family on the held-out seeds,
/// `batch` seeds more per settling round (0: all at once).
fn tune_and_evaluate(
    families: &[Family],
    batch: usize,
    config: &Config,
) -> Result<(Vec<study::Tuned>, Vec<study::Evaluated>)> {
    let tuned = study::tune(
        families,
        config.tuning_seeds.as_slice(),
        config.tune.budget as usize,
        &conditions(config),
        &config.tuning(),
        true,
    )?;
    let tuning = tuned.iter().fold(config.tuning(), |t, x| x.apply(&t));
    let seeds = config.tune.seeds.as_slice();
    let held_out = study::evaluate(families, &tuning, seeds, batch, &conditions(config), true)?;
    Ok((tuned, held_out))
}

pub(crate) fn exec_tune(args: &TuneArgs, config: &Config) -> Result<()> {
    let out = &args.study.out;
    let families = config.families();
    let started = Throughput::start();
    let seeds = config.tune.seeds.as_slice();
    let one_round = config.tune.batch == 0 || config.tune.batch as usize >= seeds.len();
    let (tuned, held_out) = if one_round {
        // Every family independent of the others: a shard tunes and evaluates a share of the
        // families, each on every held-out seed.
        let Some(shares) = sharded(&args.shards, out, "tune", config, families.len(), |k| {
            let (tuned, held_out) = tune_and_evaluate(&families[k], 0, config)?;
            Ok(tuned
                .into_iter()
                .zip(held_out)
                .map(|(tuned, e)| TunedFamily {
                    tuned,
                    held_out: e.samples,
                })
                .collect::<Vec<_>>())
        })?
        else {
            return Ok(());
        };
        let held_out: Vec<study::Evaluated> = shares
            .iter()
            .map(|s| study::Evaluated {
                family: s.tuned.family,
                summary: study::Summary::of(&s.held_out),
                samples: s.held_out.clone(),
            })
            .collect();
        (
            shares.into_iter().map(|s| s.tuned).collect::<Vec<_>>(),
            held_out,
        )
    } else if args.shards.active() {
        return Err(perching_mission::Error::field(
            "tune.batch",
            config.tune.batch,
            "0 with --shard or --merge (settling rounds compare the families)",
        ));
    } else {
        tune_and_evaluate(&families, config.tune.batch as usize, config)?
    };
    let text = study::tune_report(&tuned, &held_out, &config.tuning_seeds, seeds);
    print!("{text}");
    report::write(out, "tune.txt", &text)?;
    report::write(
        out,
        "tune-held-out.csv",
        &study::tune::held_out_csv(&held_out),
    )?;
    report::write(out, "tune-chosen.csv", &study::tune::chosen_csv(&tuned))?;
    let missions: usize = tuned.iter().map(|t| t.missions).sum::<usize>()
        + held_out.iter().map(|e| e.samples.len()).sum::<usize>();
    println!(
        "{}; report: {}/tune.txt",
        flown(&args.shards, started, missions),
        out.display()
    );
    Ok(())
}

/// `mission pareto`.
#[derive(Args, Debug, Clone)]
pub(crate) struct ParetoArgs {
    #[command(flatten)]
    pub(crate) study: StudyArgs,
    /// Ratios per family, geometric from 1 to 12: 2–64 (default 12).
    #[arg(long)]
    pub(crate) points: Option<u64>,
    /// The seeds every point flies, e.g. 9001-9040 (default 201-208).
    #[arg(long)]
    pub(crate) seeds: Option<Seeds>,
    #[command(flatten)]
    pub(crate) shards: ShardArgs,
}

impl ParetoArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        self.study.apply(config, given);
        let p = &mut config.pareto;
        given.put(&mut p.points, self.points, "pareto.points", "--points");
        given.put_clone(&mut p.seeds, self.seeds.as_ref(), "pareto.seeds", "--seeds");
        Ok(())
    }
}

pub(crate) fn exec_pareto(args: &ParetoArgs, config: &Config) -> Result<()> {
    let out = &args.study.out;
    let ratios = study::pareto_ratios(config.pareto.points as usize);
    let seeds = &config.pareto.seeds;
    let started = Throughput::start();
    let (plan, jobs) = study::pareto_plan(
        &config.families(),
        &ratios,
        seeds.as_slice(),
        &conditions(config),
        &config.tuning(),
    );
    let Some(samples) = sharded(&args.shards, out, "pareto", config, jobs.len(), |r| {
        study::fly(&jobs[r], true, "pareto")
    })?
    else {
        return Ok(());
    };
    let points = study::pareto_points(&plan, &jobs, &samples);
    let text = study::pareto_report(&points, seeds);
    print!("{text}");
    report::write(out, "pareto.csv", &study::pareto_csv(&points, seeds))?;
    report::write(out, "pareto.txt", &text)?;
    let path = out.join("pareto.png");
    match figures::pareto(&path, &points) {
        Ok(()) => println!("figure: {}", path.display()),
        Err(e) => eprintln!("figure skipped: {e}"),
    }
    println!(
        "{}; {}/pareto.csv",
        flown(&args.shards, started, points.len() * seeds.len()),
        out.display()
    );
    Ok(())
}

/// `mission robustness`.
#[derive(Args, Debug, Clone)]
pub(crate) struct RobustnessArgs {
    #[command(flatten)]
    pub(crate) study: StudyArgs,
    /// The seeds a cell may fly, in order, e.g. 9001-9040 (default 201-240).
    #[arg(long)]
    pub(crate) seeds: Option<Seeds>,
    /// Seeds every cell flies first and then adds per round until settled: 0 or more (default
    /// 8; 0: all seeds in every cell).
    #[arg(long)]
    pub(crate) batch: Option<u64>,
    /// Which cells add seeds until their family comparisons are settled (default axes).
    #[arg(long)]
    pub(crate) settle: Option<Settle>,
    /// Nominal/true mass ratios m0/m, comma separated, each 0.05–20 (default 0.2 … 10).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub(crate) mass_ratios: Option<Vec<f64>>,
    /// Nominal/true inertia ratios M0/M, comma separated, each 0.05–20 (default 0.2 … 10).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub(crate) inertia_ratios: Option<Vec<f64>>,
    #[command(flatten)]
    pub(crate) shards: ShardArgs,
}

impl RobustnessArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        self.study.apply(config, given);
        let r = &mut config.robustness;
        given.put_clone(
            &mut r.seeds,
            self.seeds.as_ref(),
            "robustness.seeds",
            "--seeds",
        );
        given.put(&mut r.batch, self.batch, "robustness.batch", "--batch");
        given.put(&mut r.settle, self.settle, "robustness.settle", "--settle");
        if let Some(m) = &self.mass_ratios {
            r.mass_ratios.clone_from(m);
            given.set("robustness.mass_ratios", "--mass-ratios".into());
        }
        if let Some(m) = &self.inertia_ratios {
            r.inertia_ratios.clone_from(m);
            given.set("robustness.inertia_ratios", "--inertia-ratios".into());
        }
        Ok(())
    }
}

pub(crate) fn exec_robustness(args: &RobustnessArgs, config: &Config) -> Result<()> {
    let out = &args.study.out;
    let families = config.families();
    let r = &config.robustness;
    let tuning: Tuning = config.tuning();
    let started = Throughput::start();
    let cells = if r.batch == 0 || r.batch as usize >= r.seeds.len() {
        // One round: every cell on every seed, the plan a shard flies a share of.
        let (cells, jobs) = study::robustness_plan(
            &families,
            &r.mass_ratios,
            &r.inertia_ratios,
            r.seeds.as_slice(),
            &conditions(config),
            &tuning,
        );
        let Some(samples) = sharded(&args.shards, out, "robustness", config, jobs.len(), |k| {
            study::fly(&jobs[k], true, "robustness")
        })?
        else {
            return Ok(());
        };
        study::robustness_cells(cells, &jobs, &samples)
    } else if args.shards.active() {
        return Err(perching_mission::Error::field(
            "robustness.batch",
            r.batch,
            "0 with --shard or --merge (settling rounds depend on the merged outcomes)",
        ));
    } else {
        study::robustness(
            &families,
            &r.mass_ratios,
            &r.inertia_ratios,
            r.seeds.as_slice(),
            r.batch as usize,
            r.settle,
            &conditions(config),
            &tuning,
            true,
        )?
    };
    let missions: usize = cells.iter().map(|c| c.samples.len()).sum();
    let mut text = format!(
        "Robustness: seeds {} in batches of {} (settling the {} cells)\n",
        r.seeds, r.batch, r.settle
    );
    text.push_str(&study::robustness_report(&cells, &families, &tuning));
    print!("{text}");
    report::write(out, "robustness.csv", &study::robustness_csv(&cells))?;
    report::write(
        out,
        "robustness-cells.csv",
        &study::robustness_cells_csv(&cells),
    )?;
    report::write(out, "robustness.txt", &text)?;
    let path = out.join("robustness.png");
    match figures::robustness(&path, &cells, &families) {
        Ok(()) => println!("figure: {}", path.display()),
        Err(e) => eprintln!("figure skipped: {e}"),
    }
    println!(
        "{}; {}/robustness.csv",
        flown(&args.shards, started, missions),
        out.display()
    );
    Ok(())
}

/// `mission faults`.
#[derive(Args, Debug, Clone)]
pub(crate) struct FaultsArgs {
    #[command(flatten)]
    pub(crate) study: StudyArgs,
    /// The seeds every fault and family flies, e.g. 9001-9010 (default 201-203).
    #[arg(long)]
    pub(crate) seeds: Option<Seeds>,
    #[command(flatten)]
    pub(crate) shards: ShardArgs,
}

impl FaultsArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        self.study.apply(config, given);
        given.put_clone(
            &mut config.faults.seeds,
            self.seeds.as_ref(),
            "faults.seeds",
            "--seeds",
        );
        Ok(())
    }
}

pub(crate) fn exec_faults(args: &FaultsArgs, config: &Config) -> Result<()> {
    let out = &args.study.out;
    let families = config.families();
    let seeds = config.faults.seeds.as_slice();
    let started = Throughput::start();
    let jobs = study::fault_plan(&families, seeds, &conditions(config));
    let tuning = config.tuning();
    let Some(outcomes) = sharded(&args.shards, out, "faults", config, jobs.len(), |k| {
        study::fly_faults(&jobs[k], &tuning, true)
    })?
    else {
        return Ok(());
    };
    let cells = study::fault_cells(&families, &jobs, &outcomes);
    let text = study::faults_report(&cells, &families, seeds);
    print!("{text}");
    report::write(out, "faults.txt", &text)?;
    report::write(out, "faults.csv", &study::faults_csv(&cells))?;
    let unsafe_cells = cells.iter().filter(|c| !c.safe || !c.finite).count();
    println!(
        "{}; {} unsafe or non-finite cells; {}/faults.txt",
        flown(&args.shards, started, cells.len() * seeds.len()),
        unsafe_cells,
        out.display()
    );
    Ok(())
}

/// `mission impact`.
#[derive(Args, Debug, Clone)]
pub(crate) struct ImpactArgs {
    #[command(flatten)]
    pub(crate) study: StudyArgs,
    /// Contact offsets off the bar's axis (mm), comma separated, each within ±50 (default
    /// 0,10,20).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub(crate) offsets: Option<Vec<f64>>,
    /// Approach speeds (m/s), comma separated, each 0.05–1 (default 0.1,0.25,0.5).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub(crate) speeds: Option<Vec<f64>>,
    /// The seeds every cell flies, e.g. 9001-9005 (default 201-203).
    #[arg(long)]
    pub(crate) seeds: Option<Seeds>,
    #[command(flatten)]
    pub(crate) shards: ShardArgs,
}

impl ImpactArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        self.study.apply(config, given);
        if let Some(mm) = &self.offsets {
            config.impact.offsets = mm.iter().map(|x| x / 1e3).collect();
            given.set("impact.offsets", "--offsets (mm)".into());
        }
        if let Some(v) = &self.speeds {
            config.impact.speeds.clone_from(v);
            given.set("impact.speeds", "--speeds".into());
        }
        given.put_clone(
            &mut config.impact.seeds,
            self.seeds.as_ref(),
            "impact.seeds",
            "--seeds",
        );
        Ok(())
    }
}

/// Flies the grid, prints the report, writes `impact.csv`, `impact.txt` and `impact.png`.
pub(crate) fn exec_impact(args: &ImpactArgs, config: &Config) -> Result<()> {
    let out = &args.study.out;
    let families = config.families();
    let started = Throughput::start();
    let jobs = study::impact_plan(
        &families,
        &study::IMPACT_PERCHES,
        &config.impact.offsets,
        &config.impact.speeds,
        config.impact.seeds.as_slice(),
        &conditions(config),
    )?;
    let tuning = config.tuning();
    let Some(cells) = sharded(&args.shards, out, "impact", config, jobs.len(), |k| {
        study::fly_impact(&jobs[k], &tuning, true)
    })?
    else {
        return Ok(());
    };
    let text = study::impact_report(&cells, &families);
    print!("{text}");
    report::write(out, "impact.csv", &study::impact_csv(&cells))?;
    report::write(out, "impact.txt", &text)?;
    let path = out.join("impact.png");
    match figures::impact(&path, &cells, &families) {
        Ok(()) => println!("figure: {}", path.display()),
        Err(e) => eprintln!("figure skipped: {e}"),
    }
    println!(
        "{}; {}/impact.csv",
        flown(&args.shards, started, cells.len()),
        out.display()
    );
    Ok(())
}
