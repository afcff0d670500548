//! `mission sweep` (randomised missions, whole or one shard) and `mission merge`.

use std::path::PathBuf;

use clap::Args;
use perching_mission::config::Config;
use perching_mission::report;
use perching_mission::study::shard::ShardSpec;
use perching_mission::study::sweep::{self, Shard};
use perching_mission::study::{Seeds, Throughput};
use perching_mission::{Error, Result};

use crate::options::{FamilyArgs, Given};

#[derive(Args, Debug, Clone)]
pub(crate) struct SweepArgs {
    #[command(flatten)]
    pub(crate) families: FamilyArgs,
    /// The seeds, one randomised mission per seed and controller, e.g. 9001-9300 (default
    /// 1-100).
    #[arg(long, conflicts_with_all = ["missions", "first_seed"])]
    pub(crate) seeds: Option<Seeds>,
    /// Missions per controller, 1 or more: the seeds from `--first-seed` on (default 100).
    #[arg(long)]
    pub(crate) missions: Option<u64>,
    /// Seed of the first mission, with `--missions`: any u64 (default 1).
    #[arg(long)]
    pub(crate) first_seed: Option<u64>,
    /// Run only shard i of n (0-based), e.g. 2/8; or `env`: the shard of a Slurm job array
    /// (SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT) or of a
    /// Kubernetes indexed job (JOB_COMPLETION_INDEX of --shard-count).
    #[arg(long, value_parser = ShardSpec::parse)]
    pub(crate) shard: Option<ShardSpec>,
    /// How many shards, 1 or more, with `--shard env` where the scheduler does not say
    /// (Kubernetes).
    #[arg(long)]
    pub(crate) shard_count: Option<u64>,
    /// Output folder for the record file and the report.
    #[arg(long, default_value = "out/sweep")]
    pub(crate) out: PathBuf,
}

impl SweepArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        self.families.apply(config, given);
        let s = &mut config.sweep;
        given.put_clone(&mut s.seeds, self.seeds.as_ref(), "sweep.seeds", "--seeds");
        if self.missions.is_some() || self.first_seed.is_some() {
            let first = self
                .first_seed
                .unwrap_or_else(|| s.seeds.as_slice().first().copied().unwrap_or(1));
            let count = self.missions.unwrap_or(s.seeds.len() as u64);
            given.set(
                "sweep.seeds",
                format!("--missions {count} --first-seed {first}"),
            );
            s.seeds = Seeds::range(first, count).map_err(|e| match e {
                Error::Field { value, range, .. } => Error::Field {
                    field: "sweep.seeds",
                    value,
                    range,
                },
                other => other,
            })?;
        }
        Ok(())
    }
}

pub(crate) fn exec(args: &SweepArgs, config: &Config) -> Result<()> {
    let shard = match args.shard {
        Some(spec) => spec.resolve(args.shard_count, |v| std::env::var(v).ok())?,
        None => Shard::WHOLE,
    };
    let started = Throughput::start();
    let records = sweep::run(
        config.sweep.seeds.as_slice(),
        shard,
        &config.families(),
        &config.tuning(),
        true,
    )?;
    let name = format!("records-{}-of-{}.csv", shard.index, shard.count);
    report::write(&args.out, &name, &sweep::to_file(&records))?;
    let text = sweep::report(&records);
    if shard.count == 1 {
        report::write(&args.out, "report.txt", &text)?;
    }
    print!("{text}");
    println!(
        "{}; records: {}/{}",
        Throughput::since(started, records.len()),
        args.out.display(),
        name
    );
    Ok(())
}

#[derive(Args, Debug, Clone)]
pub(crate) struct MergeArgs {
    /// Shard record files (`records-*.csv`).
    #[arg(required = true)]
    pub(crate) files: Vec<PathBuf>,
    /// Output folder for the merged records and report.
    #[arg(long, default_value = "out/sweep")]
    pub(crate) out: PathBuf,
}

pub(crate) fn exec_merge(args: &MergeArgs) -> Result<()> {
    let texts = args
        .files
        .iter()
        .map(|p| {
            std::fs::read_to_string(p)
                .map(|t| (p.as_path(), t))
                .map_err(|e| Error::io(p, e))
        })
        .collect::<Result<Vec<_>>>()?;
    let records = sweep::merge(&texts)?;
    report::write(&args.out, "records-merged.csv", &sweep::to_file(&records))?;
    let text = sweep::report(&records);
    report::write(&args.out, "report.txt", &text)?;
    print!("{text}");
    Ok(())
}
