//! `mission replay` on the sample flight shipped in the `yule_log` crate (found through
//! `cargo metadata`, as the command finds it): each observer tracks the smoothed derivative of
//! the measurement better than the causal finite difference, and within a lag of a stated
//! multiple of ε; the command prints the table with no argument.

use std::path::PathBuf;

use perching_mission::replay::{self, FINITE_DIFFERENCE, Settings, Signal, ulog};

#[path = "common/png.rs"]
mod png;
#[path = "common/run.rs"]
mod run;

/// The lag bound, as a multiple of ε. Measured on the sample flight at the defaults
/// (ε = 70 ms, smoothed derivative over ±200 ms): cascaded 40.5 ms (0.58 ε), standard
/// 33.5 ms (0.48 ε), low-power 63.2 ms (0.90 ε). The cascaded EHGO's velocity stage is a
/// dirty derivative lagging τ1 = ε/l1 = ε/2, plus up to one 5 ms step before a sample is
/// observed; the standard and low-power EHGOs use ν, but on this log the accelerometer does not
/// explain the variations of z (the altitude source pulls it: σ̂ carries them), so their rate
/// estimates lag like their third- and fourth-order filters, the fourth-order one most.
/// 1.25 ε (87.5 ms) leaves 24 ms of margin over the largest.
const LAG_EPSILONS: f64 = 1.25;

fn sample() -> replay::Replay {
    let path = ulog::sample_log().expect("the sample flight is found through cargo metadata");
    let flight = ulog::load(&path).expect("the sample flight parses");
    replay::run(&flight, &Settings::for_signal(Signal::Z)).expect("the sample flight replays")
}

#[test]
fn each_observer_beats_the_finite_difference_against_the_smoothed_derivative_within_its_lag_bound()
{
    let replayed = sample();
    let epsilon = replayed.settings.epsilon;
    let rows = replayed.rows();
    let fd = rows
        .iter()
        .find(|r| r.name == FINITE_DIFFERENCE)
        .expect("the baseline row");
    let observers: Vec<_> = rows
        .iter()
        .filter(|r| r.name != FINITE_DIFFERENCE)
        .collect();
    assert_eq!(observers.len(), 3);
    for row in observers {
        let lag = row
            .smoothed
            .lag
            .expect("a lag against the smoothed derivative");
        println!(
            "{}: RMS {:.4} m/s (finite difference {:.4}), lag {:.1} ms = {:.2} ε",
            row.name,
            row.smoothed.rms,
            fd.smoothed.rms,
            lag.seconds * 1e3,
            lag.seconds / epsilon
        );
        assert!(
            row.smoothed.rms < fd.smoothed.rms,
            "{}: RMS {} against the smoothed derivative, the finite difference's {}",
            row.name,
            row.smoothed.rms,
            fd.smoothed.rms
        );
        assert!(
            !lag.at_bound && lag.seconds.abs() <= LAG_EPSILONS * epsilon,
            "{}: lag {:?} beyond {LAG_EPSILONS} ε = {} s",
            row.name,
            lag,
            LAG_EPSILONS * epsilon
        );
        assert!(row.smoothed.correlation > 0.95, "{row:?}");
    }
    for track in &replayed.tracks {
        assert!(track.refusals.is_empty(), "{:?}", track.refusals);
        assert!(track.observed > 600, "{} samples observed", track.observed);
    }
}

/// A fresh folder under the system temp dir.
fn temp_dir(name: &str) -> PathBuf {
    run::temp_dir("replay", name)
}

#[test]
fn mission_replay_with_no_argument_prints_every_row_and_writes_the_csv_and_figure() {
    // No argument at all: run in a temp folder so that the default `out/replay` lands there.
    let cwd = temp_dir("default");
    let result = run::mission_in(Some(&cwd), &["replay"], &[]);
    let stdout = String::from_utf8_lossy(&result.stdout);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(result.status.success(), "{stdout}\n{stderr}");
    for needle in [
        "sample_log_small.ulg",
        "vs smoothed derivative",
        "vs the EKF's vz",
        "cascaded EHGO",
        "standard EHGO",
        "low-power EHGO",
        FINITE_DIFFERENCE,
        "RMS [m/s]",
        "lag [ms]",
        "The EKF's vz is not the truth",
    ] {
        assert!(stdout.contains(needle), "no `{needle}` in:\n{stdout}");
    }
    // The table rows carry numbers for both references.
    let cascaded = stdout
        .lines()
        .find(|l| l.starts_with("cascaded EHGO "))
        .expect("the cascaded row");
    assert_eq!(cascaded.split_whitespace().count(), 2 + 6, "{cascaded}");
    assert!(
        !stdout.contains("Heartbeat"),
        "the parser's debug print leaked:\n{stdout}"
    );
    let out = cwd.join("out/replay");
    let csv = std::fs::read_to_string(out.join("replay.csv")).expect("the CSV");
    assert!(csv.starts_with("t,measurement_up,nu_up,cascaded_rate,cascaded_disturbance,"));
    assert!(csv.lines().count() > 1000);
    if !stderr.contains("figure skipped") {
        // At the size `replay::plot::replay` states, and not blank: a blank 1100×950 PNG is a
        // few kilobytes, the sample flight's figure about 350 kB.
        let (width, height, bytes) = png::png_shape(&out.join("replay.png"));
        assert_eq!((width, height), (1100, 950));
        assert!(bytes > 100_000, "replay.png looks blank: {bytes} bytes");
    }
    let _ = std::fs::remove_dir_all(&cwd);
}

#[test]
fn a_missing_log_or_a_bad_epsilon_is_refused_clearly() {
    let cwd = temp_dir("refused");
    let replay = |args: &[&str]| {
        let all: Vec<&str> = std::iter::once("replay")
            .chain(args.iter().copied())
            .collect();
        run::mission_in(Some(&cwd), &all, &[])
    };
    let result = replay(&["--ulog", "/nonexistent/flight.ulg"]);
    assert!(!result.status.success());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("/nonexistent/flight.ulg"), "{stderr}");
    let result = replay(&["--epsilon", "-1"]);
    assert!(!result.status.success());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("--epsilon"), "{stderr}");
    // A file that is not a ULog.
    let junk = cwd.join("junk.ulg");
    std::fs::write(&junk, b"not a log").expect("write");
    let result = replay(&["--ulog", junk.to_str().expect("utf-8")]);
    assert!(!result.status.success());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("ULog"), "{stderr}");
    let _ = std::fs::remove_dir_all(&cwd);
}
