//! `mission run` (the default command): one scenario, the chosen families side by side.

use std::path::PathBuf;

use clap::Args;
use perching_mission::config::Config;
use perching_mission::record::trace_csv;
use perching_mission::report::{self, figures, summary, tables};
use perching_mission::{Result, mission};

use crate::options::{FamilyArgs, Given, ScenarioArgs};

#[derive(Args, Debug, Clone)]
pub(crate) struct RunArgs {
    #[command(flatten)]
    pub(crate) families: FamilyArgs,
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// Output folder for CSV traces and figures.
    #[arg(long, default_value = "out")]
    pub(crate) out: PathBuf,
    /// Skip the PNG figures.
    #[arg(long)]
    pub(crate) no_plots: bool,
}

impl RunArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        self.families.apply(config, given);
        self.scenario.apply(config, given);
        Ok(())
    }
}

pub(crate) fn exec(args: &RunArgs, config: &Config) -> Result<()> {
    let scenario = &config.scenario;
    let tuning = config.tuning();
    println!("{}", tables::gains(&tuning));
    println!(
        "Scenario: seed {}, fan {:.1} m/s, turbulence {:.2} m/s, perch {:.0} mm, mass error {:+.0} %, inertia error {:+.0} %, approach offset {:+.3} m, noise ×{}",
        scenario.seed,
        scenario.fan_speed,
        scenario.turbulence,
        scenario.perch_diameter * 1e3,
        scenario.mass_error * 100.0,
        scenario.inertia_error * 100.0,
        scenario.approach_offset,
        scenario.noise_scale
    );
    let results = config
        .families()
        .into_iter()
        .map(|f| mission::run(f, scenario, &tuning))
        .collect::<Result<Vec<_>>>()?;
    println!();
    print!("{}", tables::table_one(&results));
    println!();
    print!("{}", tables::impact_table(&results));
    println!();
    print!("{}", tables::mission_summary(&results));
    for r in &results {
        report::write(
            &args.out,
            &format!("trace-{}.csv", r.family.slug()),
            &trace_csv(&r.trace),
        )?;
    }
    report::write(&args.out, "summary.json", &summary::summary_json(&results))?;
    println!(
        "\nCSV traces: {0}/trace-*.csv; summary: {0}/summary.json",
        args.out.display()
    );
    if !args.no_plots {
        match figures::all(&args.out, &results) {
            Ok(()) => println!(
                "Figures: {0}/fig7_attitude_impact.png, {0}/fig8_position_wind.png, {0}/fig9_trajectory.png",
                args.out.display()
            ),
            Err(e) => eprintln!("figures skipped: {e}"),
        }
    }
    Ok(())
}
