//! The perching mission from the command line.
//!
//! `mission` flies the paper's experiment with the three controllers side by side, prints the
//! gains, Table I next to the paper's numbers, closure, saturation and energy, and writes CSV
//! traces and the three figures. `mission sweep` runs a Monte Carlo sweep (optionally one shard
//! of it); `mission merge` combines shard files into one report. `mission pull-test`,
//! `mission objects` and `mission closure` run the paper's mechanism experiments (Fig. 4).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use perching_mission::controllers::LoopRatios;
use perching_mission::scenario::{ObserverInput, PositionSensor, TurbulenceModel};
use perching_mission::study::{self, Conditions};
use perching_mission::sweep::{self, Shard};
use perching_mission::{Family, Scenario, Tuning, mechanism_lab, mission, output, plots, report};

#[derive(Parser, Debug)]
#[command(
    name = "mission",
    version,
    about = "The cascaded-EHGO perching mission: PID vs standard EHGO vs cascaded EHGO"
)]
#[command(args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Action>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Subcommand, Debug)]
enum Action {
    /// Fly one scenario with the chosen controllers (the default).
    Run(RunArgs),
    /// Run N randomised missions per controller in parallel (or one shard of them).
    Sweep(SweepArgs),
    /// Merge shard record files into one report.
    Merge(MergeArgs),
    /// Run the tuning protocol on the tuning seeds and report on the held-out seeds.
    Tune(StudyArgs),
    /// Scan each family's bandwidth ratio: gust error against command noise, per family.
    Pareto(ParetoArgs),
    /// Grid over the nominal/true mass and inertia ratios, the truth fixed.
    Robustness(RobustnessArgs),
    /// The fault matrix: every fault x family x seed, with the outcome and whether it ended safe.
    Faults(FaultsArgs),
    /// The static pull test of the paper's Fig. 4(a), simulated through the mechanism.
    PullTest(mechanism_lab::pull_test::PullTestArgs),
    /// Perching on the objects of Fig. 4(b, c): held / slipped / not closed, and the margin.
    Objects(mechanism_lab::objects::ObjectsArgs),
    /// Trigger-to-contact and trigger-to-locked times against the paper's 100 ms.
    Closure(mechanism_lab::closure::ClosureArgs),
}

#[derive(Args, Debug, Clone)]
struct StudyArgs {
    /// Controllers, comma separated (pid, standard, cascaded, filtered, low-power).
    #[arg(long, default_value = "pid,standard,cascaded,filtered,low-power", value_delimiter = ',', value_parser = parse_families)]
    controllers: Vec<Family>,
    /// Multiplies every sensor noise.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true, value_parser = noise_scale)]
    noise_scale: f64,
    /// Position sensor: white or lio.
    #[arg(long, default_value = "white", value_parser = parse_position_sensor)]
    position_sensor: PositionSensor,
    /// What the observers are told: commanded or achieved.
    #[arg(long, default_value = "commanded", value_parser = parse_observer_input)]
    observer_input: ObserverInput,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

impl StudyArgs {
    fn conditions(&self) -> Result<Conditions, String> {
        if let Some(threads) = self.threads {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build_global()
                .map_err(|e| e.to_string())?;
        }
        let mut base = Scenario::nominal(0);
        base.noise_scale = self.noise_scale;
        base.position_sensor = self.position_sensor;
        base.observer_input = self.observer_input;
        base.validate()?;
        Ok(Conditions { base })
    }
    fn families(&self) -> Vec<Family> {
        let mut f = self.controllers.clone();
        f.sort();
        f.dedup();
        f
    }
}

#[derive(Args, Debug)]
struct ParetoArgs {
    #[command(flatten)]
    study: StudyArgs,
    /// Ratios per family (geometric from 1 to 12).
    #[arg(long, default_value_t = 12, value_parser = clap::value_parser!(u64).range(2..=64))]
    points: u64,
    /// Seeds per point (the held-out seeds first, then further ones).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u64).range(1..=256))]
    seeds: u64,
}

#[derive(Args, Debug)]
struct RobustnessArgs {
    #[command(flatten)]
    study: StudyArgs,
    /// Seeds per cell.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u64).range(1..=256))]
    seeds: u64,
    /// Nominal/true mass ratios m0/m, comma separated (default 0.2 … 10).
    #[arg(long, value_delimiter = ',', value_parser = positive_ratio)]
    mass_ratios: Vec<f64>,
    /// Nominal/true inertia ratios M0/M, comma separated (default 0.2 … 10).
    #[arg(long, value_delimiter = ',', value_parser = positive_ratio)]
    inertia_ratios: Vec<f64>,
}

#[derive(Args, Debug)]
struct FaultsArgs {
    #[command(flatten)]
    study: StudyArgs,
    /// Seeds per fault and family.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=256))]
    seeds: u64,
}

fn run_faults(args: &FaultsArgs) -> Result<(), String> {
    let conditions = args.study.conditions()?;
    let families = args.study.families();
    let seeds = report_seeds(args.seeds);
    let started = std::time::Instant::now();
    let cells = study::faults(&families, &seeds, &conditions, &Tuning::default(), true)?;
    let text = study::faults_report(&cells, &families);
    print!("{text}");
    output::write(&args.study.out, "faults.txt", &text)?;
    let unsafe_cells = cells.iter().filter(|c| !c.safe || !c.finite).count();
    println!(
        "{} missions in {:.1} s; {} unsafe or non-finite cells; {}/faults.txt",
        cells.len() * seeds.len(),
        started.elapsed().as_secs_f64(),
        unsafe_cells,
        args.study.out.display()
    );
    Ok(())
}

fn noise_scale(text: &str) -> Result<f64, String> {
    let v = finite(text)?;
    if (0.0..=100.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} is outside [0, 100]"))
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

fn run_tune(args: &StudyArgs) -> Result<(), String> {
    let conditions = args.conditions()?;
    let families = args.families();
    let started = std::time::Instant::now();
    let tuned = study::tune(
        &families,
        &study::TUNING_SEEDS,
        &conditions,
        &Tuning::default(),
        true,
    )?;
    let tuning = tuned
        .iter()
        .fold(Tuning::default(), |t, x| t.with_ratios(x.family, x.ratios));
    let held_out = study::evaluate(
        &families,
        &tuning,
        &study::HELD_OUT_SEEDS,
        &conditions,
        true,
    )?;
    let text = study::tune_report(&tuned, &held_out);
    print!("{text}");
    output::write(&args.out, "tune.txt", &text)?;
    println!(
        "{:.1} s; report: {}/tune.txt",
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}

fn run_pareto(args: &ParetoArgs) -> Result<(), String> {
    let conditions = args.study.conditions()?;
    let families = args.study.families();
    let ratios = study::pareto_ratios(args.points as usize);
    let seeds = report_seeds(args.seeds);
    let started = std::time::Instant::now();
    let points = study::pareto(
        &families,
        &ratios,
        &seeds,
        &conditions,
        &Tuning::default(),
        true,
    )?;
    let text = study::pareto_report(&points);
    print!("{text}");
    output::write(&args.study.out, "pareto.csv", &study::pareto_csv(&points))?;
    output::write(&args.study.out, "pareto.txt", &text)?;
    let path = args.study.out.join("pareto.png");
    match plots::pareto(&path, &points) {
        Ok(()) => println!("figure: {}", path.display()),
        Err(e) => eprintln!("figure skipped: {e}"),
    }
    println!(
        "{} missions in {:.1} s; {}/pareto.csv",
        points.len() * seeds.len(),
        started.elapsed().as_secs_f64(),
        args.study.out.display()
    );
    Ok(())
}

fn run_robustness(args: &RobustnessArgs) -> Result<(), String> {
    let conditions = args.study.conditions()?;
    let families = args.study.families();
    let pick = |given: &[f64]| {
        if given.is_empty() {
            study::ROBUSTNESS_RATIOS.to_vec()
        } else {
            given.to_vec()
        }
    };
    let (mass, inertia) = (pick(&args.mass_ratios), pick(&args.inertia_ratios));
    let seeds = report_seeds(args.seeds);
    let tuning = Tuning::default();
    let started = std::time::Instant::now();
    let cells = study::robustness(
        &families,
        &mass,
        &inertia,
        &seeds,
        &conditions,
        &tuning,
        true,
    )?;
    let text = study::robustness_report(&cells, &families, &tuning);
    print!("{text}");
    output::write(
        &args.study.out,
        "robustness.csv",
        &study::robustness_csv(&cells),
    )?;
    output::write(&args.study.out, "robustness.txt", &text)?;
    let path = args.study.out.join("robustness.png");
    match plots::robustness(&path, &cells, &families) {
        Ok(()) => println!("figure: {}", path.display()),
        Err(e) => eprintln!("figure skipped: {e}"),
    }
    println!(
        "{} missions in {:.1} s; {}/robustness.csv",
        cells.len() * seeds.len(),
        started.elapsed().as_secs_f64(),
        args.study.out.display()
    );
    Ok(())
}

#[derive(Args, Debug, Clone)]
struct RunArgs {
    /// Controllers to fly, comma separated: pid, standard, cascaded.
    #[arg(long, default_value = "pid,standard,cascaded", value_delimiter = ',', value_parser = parse_families)]
    controllers: Vec<Family>,
    /// Seed of the sensor noise and the turbulence.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    seed: u64,
    /// Fan speed at the fan exit (m/s).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    fan_speed: f64,
    /// Turbulence standard deviation inside the gust (m/s).
    #[arg(long, default_value_t = 0.6, allow_negative_numbers = true)]
    turbulence: f64,
    /// Perch diameter in mm (the mechanism grips 35–85 mm).
    #[arg(long, default_value_t = 50.0, allow_negative_numbers = true)]
    perch_diameter: f64,
    /// True mass relative to the nominal 2.7 kg, as a fraction (0.1 = 10 % heavier).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    mass_error: f64,
    /// True inertia relative to the nominal, as a fraction.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    inertia_error: f64,
    /// Error of the planned approach point along x, in m (the camera corrects it).
    #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
    approach_offset: f64,
    /// Multiplies every sensor noise.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    noise_scale: f64,
    /// Blank the position sensor: START:DURATION in seconds.
    #[arg(long, value_parser = parse_dropout)]
    dropout: Option<(f64, f64)>,
    /// The controllers' nominal mass over the true one, m0/m (the truth stays the paper's drone).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true, value_parser = positive_ratio)]
    nominal_mass_ratio: f64,
    /// The controllers' nominal inertia over the true one, M0/M.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true, value_parser = positive_ratio)]
    nominal_inertia_ratio: f64,
    /// Override a family's bandwidth ratio rho (eps = l2/(rho w)): FAMILY=RHO or
    /// FAMILY=RHO_POSITION:RHO_ATTITUDE, comma separated (default: the tuned values).
    #[arg(long, value_delimiter = ',', value_parser = parse_rho, allow_negative_numbers = true)]
    rho: Vec<(Family, LoopRatios)>,
    /// What the observers are told the applied input was: commanded (the paper's controller)
    /// or achieved (rotor telemetry).
    #[arg(long, default_value = "commanded", value_parser = parse_observer_input)]
    observer_input: ObserverInput,
    /// Contact point off the bar's axis along x, in mm (within the mechanism's reach).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = finite)]
    contact_offset: f64,
    /// Speed of the final rise into the bar (m/s).
    #[arg(long, default_value_t = 0.25, allow_negative_numbers = true, value_parser = approach_speed)]
    approach_speed: f64,
    /// Asymmetry of the two strips' release reactions, 0 to 1.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true, value_parser = unit_interval)]
    strip_asymmetry: f64,
    /// Position sensor: white (3 mm white noise) or lio (LiDAR fixes at 10 Hz fused with the IMU).
    #[arg(long, default_value = "white", value_parser = parse_position_sensor)]
    position_sensor: PositionSensor,
    /// Turbulence model inside the gust: gauss-markov or dryden (MIL-F-8785C low altitude).
    #[arg(long, default_value = "gauss-markov", value_parser = parse_turbulence_model)]
    turbulence_model: TurbulenceModel,
    /// Output folder for CSV traces and figures.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Skip the PNG figures.
    #[arg(long)]
    no_plots: bool,
}

impl RunArgs {
    /// The scenario these flags describe, validated, with messages naming the flag.
    fn scenario(&self) -> Result<Scenario, String> {
        let mut scenario = Scenario::nominal(self.seed);
        scenario.fan_speed = self.fan_speed;
        scenario.turbulence = self.turbulence;
        scenario.perch_diameter = self.perch_diameter / 1000.0;
        scenario.mass_error = self.mass_error;
        scenario.inertia_error = self.inertia_error;
        scenario.approach_offset = self.approach_offset;
        scenario.noise_scale = self.noise_scale;
        scenario.position_dropout = self.dropout;
        scenario.nominal_mass_ratio = self.nominal_mass_ratio;
        scenario.nominal_inertia_ratio = self.nominal_inertia_ratio;
        scenario.approach_speed = self.approach_speed;
        scenario.strip_asymmetry = self.strip_asymmetry;
        scenario.position_sensor = self.position_sensor;
        scenario.observer_input = self.observer_input;
        scenario.turbulence_model = self.turbulence_model;
        // Everything else first: the reach depends on a valid perch diameter.
        scenario.validate()?;
        scenario.contact_offset = self.contact_offset / 1000.0;
        let reach = scenario.max_contact_offset();
        if scenario.contact_offset.abs() > reach {
            return Err(format!(
                "--contact-offset {} mm is beyond the mechanism's reach on a {} mm perch (at most ±{:.1} mm)",
                self.contact_offset,
                self.perch_diameter,
                reach * 1e3
            ));
        }
        scenario.validate()?;
        Ok(scenario)
    }

    /// The tuning: the tuned defaults with the `--rho` overrides.
    fn tuning(&self) -> Tuning {
        self.rho.iter().fold(Tuning::default(), |t, &(family, r)| {
            t.with_ratios(family, r)
        })
    }
}

fn finite(text: &str) -> Result<f64, String> {
    let v: f64 = text
        .parse()
        .map_err(|_| format!("`{text}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{v} is not finite"))
    }
}

fn positive_ratio(text: &str) -> Result<f64, String> {
    let v = finite(text)?;
    if (0.05..=20.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!(
            "{v} is outside (0, 20]: a ratio must be positive (use 0.05 … 20)"
        ))
    }
}

fn approach_speed(text: &str) -> Result<f64, String> {
    let v = finite(text)?;
    if (0.05..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} m/s is outside [0.05, 1] m/s"))
    }
}

fn unit_interval(text: &str) -> Result<f64, String> {
    let v = finite(text)?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} is outside [0, 1]"))
    }
}

fn parse_rho(text: &str) -> Result<(Family, LoopRatios), String> {
    let (family, value) = text
        .split_once('=')
        .ok_or_else(|| format!("`{text}` is not FAMILY=RHO or FAMILY=RHO_P:RHO_A"))?;
    let family = parse_families(family)?;
    let rho = |t: &str| -> Result<f64, String> {
        let v = finite(t)?;
        if (0.1..=100.0).contains(&v) {
            Ok(v)
        } else {
            Err(format!("rho {v} is outside [0.1, 100]"))
        }
    };
    let ratios = match value.split_once(':') {
        Some((p, a)) => LoopRatios {
            position: rho(p)?,
            attitude: rho(a)?,
        },
        None => LoopRatios::both(rho(value)?),
    };
    Ok((family, ratios))
}

fn parse_observer_input(text: &str) -> Result<ObserverInput, String> {
    match text.trim().to_ascii_lowercase().as_str() {
        "commanded" => Ok(ObserverInput::Commanded),
        "achieved" => Ok(ObserverInput::Achieved),
        other => Err(format!("`{other}` is not commanded or achieved")),
    }
}

fn parse_turbulence_model(text: &str) -> Result<TurbulenceModel, String> {
    match text.trim().to_ascii_lowercase().as_str() {
        "gauss-markov" | "gm" => Ok(TurbulenceModel::GaussMarkov),
        "dryden" => Ok(TurbulenceModel::Dryden),
        other => Err(format!("`{other}` is not gauss-markov or dryden")),
    }
}

fn parse_position_sensor(text: &str) -> Result<PositionSensor, String> {
    match text.trim().to_ascii_lowercase().as_str() {
        "white" => Ok(PositionSensor::White),
        "lio" => Ok(PositionSensor::Lio),
        other => Err(format!("`{other}` is not white or lio")),
    }
}

#[derive(Args, Debug)]
struct SweepArgs {
    /// Missions per controller.
    #[arg(long, default_value_t = 100)]
    missions: u64,
    /// Seed of the first mission.
    #[arg(long, default_value_t = 1)]
    first_seed: u64,
    /// Run only shard i of n (0-based), e.g. 2/8.
    #[arg(long, value_parser = Shard::parse)]
    shard: Option<Shard>,
    /// Controllers, comma separated.
    #[arg(long, default_value = "pid,standard,cascaded", value_delimiter = ',', value_parser = parse_families)]
    controllers: Vec<Family>,
    /// Output folder for the record file and the report.
    #[arg(long, default_value = "out/sweep")]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args, Debug)]
struct MergeArgs {
    /// Shard record files (`records-*.csv`).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Output folder for the merged records and report.
    #[arg(long, default_value = "out/sweep")]
    out: PathBuf,
}

fn parse_families(text: &str) -> Result<Family, String> {
    match text.trim().to_ascii_lowercase().as_str() {
        "pid" => Ok(Family::Pid),
        "standard" | "standard-ehgo" | "std" => Ok(Family::StandardEhgo),
        "cascaded" | "cascaded-ehgo" | "casc" => Ok(Family::CascadedEhgo),
        "filtered" | "filtered-cascaded" | "filtered-cascaded-ehgo" => {
            Ok(Family::FilteredCascadedEhgo)
        }
        "low-power" | "low-power-ehgo" | "lowpower" => Ok(Family::LowPowerEhgo),
        other => Err(format!(
            "unknown controller `{other}` (use pid, standard, cascaded, filtered, low-power)"
        )),
    }
}

fn parse_dropout(text: &str) -> Result<(f64, f64), String> {
    let (a, b) = text
        .split_once(':')
        .ok_or("dropout must be START:DURATION")?;
    let start: f64 = a
        .parse()
        .map_err(|_| format!("dropout start `{a}` is not a number"))?;
    let duration: f64 = b
        .parse()
        .map_err(|_| format!("dropout duration `{b}` is not a number"))?;
    Ok((start, duration))
}

fn run_one(args: &RunArgs) -> Result<(), String> {
    let scenario = args.scenario()?;
    let tuning = args.tuning();
    let mut families = args.controllers.clone();
    families.sort();
    families.dedup();
    println!("{}", report::gains(&tuning));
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
    let results: Vec<_> = families
        .iter()
        .map(|&f| mission::run(f, &scenario, &tuning))
        .collect::<Result<_, _>>()?;
    println!();
    print!("{}", report::table_one(&results));
    println!();
    print!("{}", report::impact_table(&results));
    println!();
    print!("{}", report::mission_summary(&results));
    for r in &results {
        output::write(
            &args.out,
            &format!("trace-{}.csv", r.family.slug()),
            &output::trace_csv(&r.trace),
        )?;
    }
    println!("\nCSV traces: {}/trace-*.csv", args.out.display());
    if !args.no_plots {
        match plots::all(&args.out, &results) {
            Ok(()) => println!(
                "Figures: {0}/fig7_attitude_impact.png, {0}/fig8_position_wind.png, {0}/fig9_trajectory.png",
                args.out.display()
            ),
            Err(e) => eprintln!("figures skipped: {e}"),
        }
    }
    Ok(())
}

fn run_sweep(args: &SweepArgs) -> Result<(), String> {
    if args.missions == 0 {
        return Err("--missions must be at least 1".into());
    }
    if let Some(threads) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
            .map_err(|e| e.to_string())?;
    }
    let shard = args.shard.unwrap_or(Shard::WHOLE);
    let mut families = args.controllers.clone();
    families.sort();
    families.dedup();
    let started = std::time::Instant::now();
    let records = sweep::run(
        args.missions,
        args.first_seed,
        shard,
        &families,
        &Tuning::default(),
        true,
    )?;
    let elapsed = started.elapsed().as_secs_f64();
    let name = format!("records-{}-of-{}.csv", shard.index, shard.count);
    output::write(&args.out, &name, &sweep::to_file(&records))?;
    let text = sweep::report(&records);
    if shard.count == 1 {
        output::write(&args.out, "report.txt", &text)?;
    }
    print!("{text}");
    println!(
        "{} missions in {:.2} s ({:.0} missions/s); records: {}/{}",
        records.len(),
        elapsed,
        records.len() as f64 / elapsed,
        args.out.display(),
        name
    );
    Ok(())
}

fn run_merge(args: &MergeArgs) -> Result<(), String> {
    let texts: Vec<String> = args
        .files
        .iter()
        .map(|p| std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display())))
        .collect::<Result<_, _>>()?;
    let records = sweep::merge(&texts)?;
    output::write(&args.out, "records-merged.csv", &sweep::to_file(&records))?;
    let text = sweep::report(&records);
    output::write(&args.out, "report.txt", &text)?;
    print!("{text}");
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match &cli.command {
        None => run_one(&cli.run),
        Some(Action::Run(args)) => run_one(args),
        Some(Action::Sweep(args)) => run_sweep(args),
        Some(Action::Merge(args)) => run_merge(args),
        Some(Action::Tune(args)) => run_tune(args),
        Some(Action::Pareto(args)) => run_pareto(args),
        Some(Action::Robustness(args)) => run_robustness(args),
        Some(Action::Faults(args)) => run_faults(args),
        Some(Action::PullTest(args)) => mechanism_lab::pull_test::run(args),
        Some(Action::Objects(args)) => mechanism_lab::objects::run(args),
        Some(Action::Closure(args)) => mechanism_lab::closure::run(args),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
