//! The perching mission from the command line.
//!
//! `mission` flies the paper's experiment with the controllers side by side, prints the gains,
//! Table I next to the paper's numbers, closure, the perch impact, saturation and energy, and
//! writes CSV traces and the three figures. `mission sweep` runs a Monte Carlo sweep
//! (optionally one shard of it); `mission merge` combines shard files into one report; `tune`,
//! `pareto`, `robustness`, `faults` and `impact` are the studies; `pull-test`, `objects` and `closure` the paper's mechanism
//! experiments (Fig. 4); `replay` runs the observers on a PX4 flight log.
//!
//! Every setting lives in one [`Config`]: `--config FILE.toml` reads one (any command),
//! flags override it, `--print-config` prints the resolved one. One module per command, each
//! with its clap arguments (`apply` onto the configuration) and its `exec`.

mod lab;
mod options;
mod replay;
mod run;
mod studies;
mod sweep;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use perching_mission::Error;
use perching_mission::config::Config;

use options::Given;

#[derive(Parser, Debug)]
#[command(
    name = "mission",
    version,
    about = "The cascaded-EHGO perching mission: PID, standard EHGO, cascaded EHGO, filtered cascaded EHGO and low-power EHGO"
)]
#[command(args_conflicts_with_subcommands = true)]
struct Cli {
    /// Read every setting from this TOML file (see --print-config); flags override it.
    #[arg(long, global = true, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Print the fully resolved configuration (defaults, file and flags) as TOML and exit.
    #[arg(long, global = true)]
    print_config: bool,
    /// Worker threads for the parallel commands: 1–1024 (default: all cores).
    #[arg(long, global = true)]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Option<Action>,
    #[command(flatten)]
    run: run::RunArgs,
}

#[derive(Subcommand, Debug, Clone)]
enum Action {
    /// Fly one scenario with the chosen controllers (the default).
    Run(run::RunArgs),
    /// Run N randomised missions per controller in parallel (or one shard of them).
    Sweep(sweep::SweepArgs),
    /// Merge shard record files into one report.
    Merge(sweep::MergeArgs),
    /// Run the tuning protocol on the tuning seeds and report on the held-out seeds.
    Tune(studies::TuneArgs),
    /// Scan each family's bandwidth ratio: gust error against command noise, per family.
    Pareto(studies::ParetoArgs),
    /// Grid over the nominal/true mass and inertia ratios, the truth fixed.
    Robustness(studies::RobustnessArgs),
    /// The fault matrix: every fault x family x seed, with the outcome and whether it ended safe.
    Faults(studies::FaultsArgs),
    /// The perch impact as a controlled experiment: perch kind x contact offset x approach speed.
    Impact(studies::ImpactArgs),
    /// The static pull test of the paper's Fig. 4(a), simulated through the mechanism.
    PullTest(lab::PullTestArgs),
    /// Perching on the objects of Fig. 4(b, c): held / slipped / not closed, and the margin.
    Objects(lab::ObjectsArgs),
    /// Trigger-to-contact and trigger-to-locked times against the paper's 100 ms.
    Closure(lab::ClosureArgs),
    /// Replay a PX4 flight log: the three EHGOs on its vertical channel against a smoothed
    /// derivative, the EKF's vz and a finite difference.
    Replay(replay::ReplayArgs),
}

impl Action {
    /// Writes the flags given onto `config`.
    fn apply(&self, config: &mut Config, given: &mut Given) -> Result<(), Error> {
        match self {
            Action::Run(a) => a.apply(config, given),
            Action::Sweep(a) => a.apply(config, given),
            Action::Merge(_) | Action::Objects(_) | Action::Replay(_) => Ok(()),
            Action::Tune(a) => a.apply(config, given),
            Action::Pareto(a) => a.apply(config, given),
            Action::Robustness(a) => a.apply(config, given),
            Action::Faults(a) => a.apply(config, given),
            Action::Impact(a) => a.apply(config, given),
            Action::PullTest(a) => a.apply(config, given),
            Action::Closure(a) => a.apply(config, given),
        }
    }

    fn exec(&self, config: &Config) -> Result<(), Error> {
        match self {
            Action::Run(a) => run::exec(a, config),
            Action::Sweep(a) => sweep::exec(a, config),
            Action::Merge(a) => sweep::exec_merge(a),
            Action::Tune(a) => studies::exec_tune(a, config),
            Action::Pareto(a) => studies::exec_pareto(a, config),
            Action::Robustness(a) => studies::exec_robustness(a, config),
            Action::Faults(a) => studies::exec_faults(a, config),
            Action::Impact(a) => studies::exec_impact(a, config),
            Action::PullTest(a) => lab::exec_pull_test(a, config),
            Action::Objects(a) => lab::exec_objects(a),
            Action::Closure(a) => lab::exec_closure(a, config),
            Action::Replay(a) => replay::exec(a),
        }
    }
}

/// The configuration: the file's (or the defaults), then the flags, validated once.
fn resolve(cli: &Cli, action: &Action, given: &mut Given) -> Result<Config, Error> {
    let mut config = match &cli.config {
        Some(path) => {
            given.file(path);
            Config::load(path)?
        }
        None => Config::default(),
    };
    action.apply(&mut config, given)?;
    config.validate()?;
    Ok(config)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let action = cli
        .command
        .clone()
        .unwrap_or_else(|| Action::Run(cli.run.clone()));
    let mut given = Given::default();
    let outcome = options::build_thread_pool(cli.threads)
        .and_then(|()| resolve(&cli, &action, &mut given))
        .and_then(|config| {
            if cli.print_config {
                print!("{}", config.to_toml()?);
                Ok(())
            } else {
                action.exec(&config)
            }
        });
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", given.explain(&e));
            ExitCode::FAILURE
        }
    }
}
