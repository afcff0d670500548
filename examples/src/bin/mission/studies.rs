//! The studies: `tune`, `pareto`, `robustness`, `faults`. Each flies the configuration's
//! scenario with its own seeds (the tuning seeds, or the held-out seeds and further ones).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use perching_mission::config::Config;
use perching_mission::report::{self, figures};
use perching_mission::study::{self, Conditions};
use perching_mission::{Result, Tuning};

use crate::options::{FamilyArgs, Given, ScenarioArgs};

/// What every study takes: the families, the scenario and where the report goes.
#[derive(Args, Debug, Clone)]
pub(crate) struct StudyArgs {
    #[command(flatten)]
    pub(crate) families: FamilyArgs,
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub(crate) out: PathBuf,
}

impl StudyArgs {
    fn apply(&self, config: &mut Config, given: &mut Given) {
        self.families.apply(config, given);
        self.scenario.apply(config, given);
    }
}

fn conditions(config: &Config) -> Conditions {
    Conditions {
        base: config.scenario.clone(),
    }
}

/// The held-out seeds, then further seeds past them, never a tuning seed.
fn report_seeds(n: u64) -> Vec<u64> {
    let mut seeds: Vec<u64> = study::HELD_OUT_SEEDS.to_vec();
    let mut next = 1000;
    while (seeds.len() as u64) < n {
        seeds.push(next);
        next += 1;
    }
    seeds.truncate(n as usize);
    seeds
}

/// `mission tune`.
#[derive(Args, Debug, Clone)]
pub(crate) struct TuneArgs {
    #[command(flatten)]
    pub(crate) study: StudyArgs,
}

impl TuneArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        self.study.apply(config, given);
        Ok(())
    }
}

pub(crate) fn exec_tune(args: &TuneArgs, config: &Config) -> Result<()> {
    let out = &args.study.out;
    let families = config.families();
    let started = Instant::now();
    let tuned = study::tune(
        &families,
        &study::TUNING_SEEDS,
        &conditions(config),
        &config.tuning(),
        true,
    )?;
    let tuning = tuned
        .iter()
        .fold(config.tuning(), |t, x| t.with_ratios(x.family, x.ratios));
    let held_out = study::evaluate(
        &families,
        &tuning,
        &study::HELD_OUT_SEEDS,
        &conditions(config),
        true,
    )?;
    let text = study::tune_report(&tuned, &held_out);
    print!("{text}");
    report::write(out, "tune.txt", &text)?;
    println!(
        "{:.1} s; report: {}/tune.txt",
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

/// `mission pareto`.
#[derive(Args, Debug, Clone)]
pub(crate) struct ParetoArgs {
    #[command(flatten)]
    pub(crate) study: StudyArgs,
    /// Ratios per family, geometric from 1 to 12 (default 12).
    #[arg(long)]
    pub(crate) points: Option<u64>,
    /// Seeds per point, the held-out seeds first, then further ones (default 8).
    #[arg(long)]
    pub(crate) seeds: Option<u64>,
}

impl ParetoArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        self.study.apply(config, given);
        let p = &mut config.pareto;
        given.put(&mut p.points, self.points, "pareto.points", "--points");
        given.put(&mut p.seeds, self.seeds, "pareto.seeds", "--seeds");
        Ok(())
    }
}

pub(crate) fn exec_pareto(args: &ParetoArgs, config: &Config) -> Result<()> {
    let out = &args.study.out;
    let ratios = study::pareto_ratios(config.pareto.points as usize);
    let seeds = report_seeds(config.pareto.seeds);
    let started = Instant::now();
    let points = study::pareto(
        &config.families(),
        &ratios,
        &seeds,
        &conditions(config),
        &config.tuning(),
        true,
    )?;
    let text = study::pareto_report(&points);
    print!("{text}");
    report::write(out, "pareto.csv", &study::pareto_csv(&points))?;
    report::write(out, "pareto.txt", &text)?;
    let path = out.join("pareto.png");
    match figures::pareto(&path, &points) {
        Ok(()) => println!("figure: {}", path.display()),
        Err(e) => eprintln!("figure skipped: {e}"),
    }
    println!(
        "{} missions in {:.1} s; {}/pareto.csv",
        points.len() * seeds.len(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

/// `mission robustness`.
#[derive(Args, Debug, Clone)]
pub(crate) struct RobustnessArgs {
    #[command(flatten)]
    pub(crate) study: StudyArgs,
    /// Seeds per cell (default 4).
    #[arg(long)]
    pub(crate) seeds: Option<u64>,
    /// Nominal/true mass ratios m0/m, comma separated (default 0.2 … 10).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub(crate) mass_ratios: Option<Vec<f64>>,
    /// Nominal/true inertia ratios M0/M, comma separated (default 0.2 … 10).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub(crate) inertia_ratios: Option<Vec<f64>>,
}

impl RobustnessArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        self.study.apply(config, given);
        let r = &mut config.robustness;
        given.put(&mut r.seeds, self.seeds, "robustness.seeds", "--seeds");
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
    let seeds = report_seeds(r.seeds);
    let tuning: Tuning = config.tuning();
    let started = Instant::now();
    let cells = study::robustness(
        &families,
        &r.mass_ratios,
        &r.inertia_ratios,
        &seeds,
        &conditions(config),
        &tuning,
        true,
    )?;
    let text = study::robustness_report(&cells, &families, &tuning);
    print!("{text}");
    report::write(out, "robustness.csv", &study::robustness_csv(&cells))?;
    report::write(out, "robustness.txt", &text)?;
    let path = out.join("robustness.png");
    match figures::robustness(&path, &cells, &families) {
        Ok(()) => println!("figure: {}", path.display()),
        Err(e) => eprintln!("figure skipped: {e}"),
    }
    println!(
        "{} missions in {:.1} s; {}/robustness.csv",
        cells.len() * seeds.len(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

/// `mission faults`.
#[derive(Args, Debug, Clone)]
pub(crate) struct FaultsArgs {
    #[command(flatten)]
    pub(crate) study: StudyArgs,
    /// Seeds per fault and family (default 3).
    #[arg(long)]
    pub(crate) seeds: Option<u64>,
}

impl FaultsArgs {
    pub(crate) fn apply(&self, config: &mut Config, given: &mut Given) -> Result<()> {
        self.study.apply(config, given);
        given.put(
            &mut config.faults.seeds,
            self.seeds,
            "faults.seeds",
            "--seeds",
        );
        Ok(())
    }
}

pub(crate) fn exec_faults(args: &FaultsArgs, config: &Config) -> Result<()> {
    let out = &args.study.out;
    let families = config.families();
    let seeds = report_seeds(config.faults.seeds);
    let started = Instant::now();
    let cells = study::faults(
        &families,
        &seeds,
        &conditions(config),
        &config.tuning(),
        true,
    )?;
    let text = study::faults_report(&cells, &families);
    print!("{text}");
    report::write(out, "faults.txt", &text)?;
    let unsafe_cells = cells.iter().filter(|c| !c.safe || !c.finite).count();
    println!(
        "{} missions in {:.1} s; {} unsafe or non-finite cells; {}/faults.txt",
        cells.len() * seeds.len(),
        started.elapsed().as_secs_f64(),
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
    /// Contact offsets off the bar's axis (mm), comma separated (default 0,10,20).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub(crate) offsets: Option<Vec<f64>>,
    /// Approach speeds (m/s), comma separated (default 0.1,0.25,0.5).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub(crate) speeds: Option<Vec<f64>>,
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
        Ok(())
    }
}

/// Flies the grid, prints the report, writes `impact.csv`, `impact.txt` and `impact.png`.
pub(crate) fn exec_impact(args: &ImpactArgs, config: &Config) -> Result<()> {
    let out = &args.study.out;
    let families = config.families();
    let started = Instant::now();
    let cells = study::impact(
        &families,
        &study::IMPACT_PERCHES,
        &config.impact.offsets,
        &config.impact.speeds,
        &conditions(config),
        &config.tuning(),
        true,
    )?;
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
        "{} missions in {:.1} s; {}/impact.csv",
        cells.len(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}
