//! The mechanism experiments of the paper's Fig. 4: `pull-test`, `objects`, `closure`.

use std::path::PathBuf;

use clap::Args;
use perch_model::MechanismParams;
use perching_mission::Result;
use perching_mission::config::Config;
use perching_mission::mechanism_lab::closure::{self, ClosureRanges};
use perching_mission::mechanism_lab::pull_test::{self, PullTestConfig, SWEEP_SPEEDS, Variation};
use perching_mission::mechanism_lab::{objects, plot};
use perching_mission::report;

use crate::options::Given;

/// `mission pull-test`.
#[derive(Args, Debug, Clone)]
pub(crate) struct PullTestArgs {
    /// Seed of the trial-to-trial variation: any u64 (default 1).
    #[arg(long)]
    pub(crate) seed: Option<u64>,
    /// Trials per diameter: 1 or more (default 5).
    #[arg(long)]
    pub(crate) trials: Option<u32>,
    /// Gauge speed (mm/s): 0.001–10000 mm/s (default 5).
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) gauge_speed: Option<f64>,
    /// No trial-to-trial variation (every trial nominal).
    #[arg(long)]
    pub(crate) no_variation: bool,
    /// Output folder for the CSV files and the figure.
    #[arg(long, default_value = "out/pull-test")]
    pub(crate) out: PathBuf,
    /// Skip the PNG figure.
    #[arg(long)]
    pub(crate) no_plots: bool,
    /// No progress bar.
    #[arg(long)]
    pub(crate) quiet: bool,
}

impl PullTestArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        let p = &mut config.pull_test;
        given.put(&mut p.seed, self.seed, "pull_test.seed", "--seed");
        given.put(&mut p.trials, self.trials, "pull_test.trials", "--trials");
        if let Some(mm_s) = self.gauge_speed {
            p.gauge_speed = mm_s / 1e3;
            given.set(
                "pull_test.gauge_speed",
                format!("--gauge-speed {mm_s} (mm/s)"),
            );
        }
        p.no_variation |= self.no_variation;
        Ok(())
    }
}

/// Runs the study, prints the report, writes `pull_test_trials.csv`, `pull_test_summary.csv`
/// and `fig4a_pull_test.png`.
pub(crate) fn exec_pull_test(args: &PullTestArgs, config: &Config) -> Result<()> {
    let options = config.pull_test;
    let setup = PullTestConfig {
        seed: options.seed,
        trials: options.trials,
        gauge_speed: options.gauge_speed,
        variation: if options.no_variation {
            Variation::none()
        } else {
            Variation::estimated()
        },
        ..PullTestConfig::default()
    };
    let study = pull_test::run_study(&setup, !args.quiet)?;
    let sweep = pull_test::speed_sweep(&setup, 0.050, &SWEEP_SPEEDS)?;
    print!("{}", pull_test::report(&study, &sweep));
    report::write(
        &args.out,
        "pull_test_trials.csv",
        &pull_test::trials_csv(&study),
    )?;
    report::write(
        &args.out,
        "pull_test_summary.csv",
        &pull_test::summary_csv(&study),
    )?;
    println!(
        "\nCSV: {0}/pull_test_trials.csv, {0}/pull_test_summary.csv",
        args.out.display()
    );
    if !args.no_plots {
        let path = args.out.join("fig4a_pull_test.png");
        match plot::pull_test(&path, &study) {
            Ok(()) => println!("Figure: {}", path.display()),
            Err(e) => eprintln!("figure skipped: {e}"),
        }
    }
    Ok(())
}

/// `mission objects`.
#[derive(Args, Debug, Clone)]
pub(crate) struct ObjectsArgs {
    /// Output folder for the CSV and Markdown table.
    #[arg(long, default_value = "out/objects")]
    pub(crate) out: PathBuf,
}

/// Prints the table and writes `objects.csv` and `objects.md`.
pub(crate) fn exec_objects(args: &ObjectsArgs) -> Result<()> {
    let params = MechanismParams::paper_mechanism();
    let results = objects::run_all(&objects::catalogue(), &params)?;
    let md = objects::table_markdown(&results, params.weight());
    print!("{md}");
    report::write(&args.out, "objects.csv", &objects::table_csv(&results))?;
    report::write(&args.out, "objects.md", &md)?;
    println!(
        "\nCSV: {0}/objects.csv, Markdown: {0}/objects.md",
        args.out.display()
    );
    Ok(())
}

/// `mission closure`.
#[derive(Args, Debug, Clone)]
pub(crate) struct ClosureArgs {
    /// Number of sampled triggers: 1 or more (default 2000).
    #[arg(long)]
    pub(crate) samples: Option<u64>,
    /// Seed of the sampling: any u64 (default 1).
    #[arg(long)]
    pub(crate) seed: Option<u64>,
    /// Also sample the mechanism's ω_n, ζ and pinch time over their plausible ranges.
    #[arg(long)]
    pub(crate) mechanism_ranges: bool,
    /// Output folder for the CSV file and the figure.
    #[arg(long, default_value = "out/closure")]
    pub(crate) out: PathBuf,
    /// Skip the PNG figure.
    #[arg(long)]
    pub(crate) no_plots: bool,
    /// No progress bar.
    #[arg(long)]
    pub(crate) quiet: bool,
}

impl ClosureArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        let c = &mut config.closure;
        given.put(&mut c.samples, self.samples, "closure.samples", "--samples");
        given.put(&mut c.seed, self.seed, "closure.seed", "--seed");
        c.mechanism_ranges |= self.mechanism_ranges;
        Ok(())
    }
}

/// Samples, prints the report, writes `closure_samples.csv` and `closure_times.png`.
pub(crate) fn exec_closure(args: &ClosureArgs, config: &Config) -> Result<()> {
    let options = config.closure;
    let ranges = ClosureRanges {
        mechanism_ranges: options.mechanism_ranges,
        ..ClosureRanges::default()
    };
    let study = closure::run_study(options.samples, options.seed, &ranges, !args.quiet)?;
    print!("{}", closure::report(&study));
    report::write(
        &args.out,
        "closure_samples.csv",
        &closure::samples_csv(&study),
    )?;
    println!("\nCSV: {}/closure_samples.csv", args.out.display());
    if !args.no_plots {
        let path = args.out.join("closure_times.png");
        match plot::closure_times(&path, &study) {
            Ok(()) => println!("Figure: {}", path.display()),
            Err(e) => eprintln!("figure skipped: {e}"),
        }
    }
    Ok(())
}
