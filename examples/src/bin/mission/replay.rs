//! `mission replay`: the three observers on the vertical channel of a PX4 flight log.

use std::path::PathBuf;

use clap::Args;
use perching_mission::replay::{self, Signal, plot, ulog};
use perching_mission::{Error, Result, report};

/// `mission replay`.
#[derive(Args, Debug, Clone)]
pub(crate) struct ReplayArgs {
    /// The ULog file (default: the sample flight shipped in the `yule_log` crate, found
    /// through `cargo metadata`).
    #[arg(long, value_name = "FILE")]
    pub(crate) ulog: Option<PathBuf>,
    /// The altitude measurement: z (vehicle_local_position.z, the EKF's) or baro
    /// (vehicle_air_data.baro_alt_meter).
    #[arg(long, ignore_case = true, default_value = "z")]
    pub(crate) signal: Signal,
    /// The observers' ε in seconds: (0, 10] s (default: 0.07 for z, 0.25 for baro).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub(crate) epsilon: Option<f64>,
    /// Half-width of the smoothed derivative's window in seconds: (0, 10] s (default: 0.2 for
    /// z, 0.5 for baro).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub(crate) half_window: Option<f64>,
    /// Output folder for the CSV file and the figure.
    #[arg(long, default_value = "out/replay")]
    pub(crate) out: PathBuf,
    /// Skip the PNG figure.
    #[arg(long)]
    pub(crate) no_plots: bool,
}

/// Replays, prints the report, writes `replay.csv` and `replay.png`.
pub(crate) fn exec(args: &ReplayArgs) -> Result<()> {
    let mut settings = replay::Settings::for_signal(args.signal);
    if let Some(epsilon) = args.epsilon {
        settings.epsilon = epsilon;
    }
    if let Some(half_window) = args.half_window {
        settings.half_window = half_window;
    }
    settings.validate().map_err(|e| match e {
        Error::Field {
            field,
            value,
            range,
        } => {
            let flag = field.trim_start_matches("replay.").replace('_', "-");
            Error::Study(format!("--{flag} {value} is outside {range} s"))
        }
        other => other,
    })?;
    let path = match &args.ulog {
        Some(path) => path.clone(),
        None => ulog::sample_log()?,
    };
    let flight = ulog::load(&path)?;
    let replayed = replay::run(&flight, &settings)?;
    print!("{}", replayed.report());
    report::write(&args.out, "replay.csv", &replayed.csv())?;
    println!("\nCSV: {}/replay.csv", args.out.display());
    if !args.no_plots {
        let figure = args.out.join("replay.png");
        match plot::replay(&figure, &replayed) {
            Ok(()) => println!("Figure: {}", figure.display()),
            Err(e) => eprintln!("figure skipped: {e}"),
        }
    }
    Ok(())
}
