//! The `mission` command line: clear errors for bad values, `--help`, and real runs of the
//! mission and of a sharded sweep into a temporary folder.

#[path = "common/run.rs"]
mod run;

use std::path::PathBuf;
use std::process::Output;

use run::{mission, text};

/// A fresh, absent folder under the system temp dir, unique per process and call.
fn temp_out(name: &str) -> PathBuf {
    run::temp_path("cli", name)
}

/// Runs with `args` (plus a temp `--out`), expects a failure whose stderr names the problem.
fn assert_refused(args: &[&str], expected: &[&str]) {
    let out = temp_out("refused");
    let mut all: Vec<&str> = args.to_vec();
    let out_str = out.to_str().expect("utf-8 temp path");
    all.extend(["--out", out_str]);
    let result = mission(&all);
    let stderr = text(&result.stderr);
    assert!(
        !result.status.success(),
        "{args:?} was accepted:\n{}",
        text(&result.stdout)
    );
    for needle in expected {
        assert!(
            stderr.contains(needle),
            "{args:?}: stderr does not mention `{needle}`:\n{stderr}"
        );
    }
    assert!(!out.join("trace-pid.csv").exists(), "{args:?} wrote traces");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn the_comparison_flags_refuse_bad_values_naming_the_flag() {
    assert_refused(&["--nominal-mass-ratio", "0"], &["--nominal-mass-ratio"]);
    assert_refused(&["--nominal-mass-ratio", "-2"], &["--nominal-mass-ratio"]);
    assert_refused(&["--nominal-mass-ratio", "NaN"], &["--nominal-mass-ratio"]);
    assert_refused(
        &["--nominal-inertia-ratio", "inf"],
        &["--nominal-inertia-ratio"],
    );
    assert_refused(&["--contact-offset", "40"], &["--contact-offset", "reach"]);
    assert_refused(&["--contact-offset", "NaN"], &["--contact-offset"]);
    assert_refused(&["--approach-speed", "0"], &["--approach-speed"]);
    assert_refused(&["--strip-asymmetry", "2"], &["--strip-asymmetry"]);
    assert_refused(&["--rho", "cascaded=-1"], &["--rho"]);
    assert_refused(&["--rho", "foo=2"], &["--rho"]);
    assert_refused(&["--observer-input", "telepathy"], &["--observer-input"]);
    assert_refused(&["--position-sensor", "gps"], &["--position-sensor"]);
    assert_refused(&["--turbulence-model", "calm"], &["--turbulence-model"]);
    assert_refused(&["pareto", "--points", "1"], &["--points"]);
    assert_refused(&["robustness", "--mass-ratios", "0"], &["--mass-ratios"]);
}

#[test]
fn bad_values_are_refused_with_a_clear_message() {
    assert_refused(
        &["--perch-diameter", "-5"],
        &["--perch-diameter", "perch_diameter"],
    );
    assert_refused(
        &["--perch-diameter=-5"],
        &["--perch-diameter", "perch_diameter"],
    );
    assert_refused(
        &["--perch-diameter", "0"],
        &["--perch-diameter", "perch_diameter"],
    );
    assert_refused(&["--perch-diameter", "abc"], &["--perch-diameter", "abc"]);
    assert_refused(
        &["--controllers", "foo"],
        &["invalid value 'foo'", "low-power-ehgo"],
    );
    assert_refused(&["--controllers", "pid,foo"], &["foo"]);
    assert_refused(&["--dropout", "x"], &["--dropout", "START:DURATION"]);
    assert_refused(&["--dropout", "1:y"], &["dropout duration", "`y`"]);
    assert_refused(
        &["--dropout", "1:-2"],
        &["--dropout 1:-2", "position_dropout"],
    );
    assert_refused(
        &["--fan-speed", "50"],
        &["--fan-speed", "fan_speed", "[0, 40] m/s"],
    );
    assert_refused(
        &["--fan-speed", "-1"],
        &["--fan-speed", "fan_speed", "[0, 40] m/s"],
    );
    assert_refused(&["--mass-error", "nan"], &["mass_error"]);
    assert_refused(&["--inertia-error", "2"], &["inertia_error"]);
    assert_refused(&["--noise-scale", "inf"], &["noise_scale"]);
    assert_refused(&["--seed", "-1"], &["--seed"]);
    assert_refused(&["sweep", "--shard", "3/2"], &["--shard", "3/2"]);
    assert_refused(&["sweep", "--shard", "x"], &["--shard", "i/n"]);
    assert_refused(&["sweep", "--missions", "0"], &["--missions"]);
    assert_refused(&["sweep", "--controllers", "foo"], &["invalid value 'foo'"]);
    assert_refused(
        &["merge", "/nonexistent/records-0-of-2.csv"],
        &["/nonexistent/records-0-of-2.csv"],
    );
    assert_refused(&["--no-such-option"], &["--no-such-option"]);
}

#[test]
fn help_lists_the_options_and_subcommands() {
    let result = mission(&["--help"]);
    assert!(result.status.success());
    let help = text(&result.stdout);
    for needle in [
        "--controllers",
        "--seed",
        "--fan-speed",
        "--perch-diameter",
        "--mass-error",
        "--inertia-error",
        "--dropout",
        "--out",
        "--no-plots",
        "sweep",
        "merge",
    ] {
        assert!(
            help.contains(needle),
            "--help does not mention {needle}:\n{help}"
        );
    }
    let sweep_help = text(&mission(&["sweep", "--help"]).stdout);
    for needle in ["--missions", "--shard", "--first-seed", "--threads"] {
        assert!(
            sweep_help.contains(needle),
            "sweep --help lacks {needle}:\n{sweep_help}"
        );
    }
}

/// The help line of `flag` in `help` (the flag's own line and its description).
fn flag_line<'h>(help: &'h str, flag: &str) -> &'h str {
    let at = help
        .find(&format!("{flag} "))
        .or_else(|| help.find(&format!("{flag}\n")))
        .unwrap_or_else(|| panic!("no {flag} in:\n{help}"));
    let rest = &help[at..];
    // The description runs to the next flag's line.
    let end = rest[1..].find("\n  -").map_or(rest.len(), |e| e + 1);
    &rest[..end]
}

/// Every numeric flag of every command states its range in `--help`; the scenario's are
/// printed from the rules `Scenario::validate` applies, so they cannot drift.
#[test]
fn every_numeric_flag_states_its_range() {
    use perching_mission::scenario as sc;
    let rule = |r: sc::Range, scale: f64, unit: &str| {
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        let to = if r.lo < 0.0 { " to " } else { "–" };
        format!("{}{to}{}{unit}", r.lo * scale, r.hi * scale)
    };
    let run_help = text(&mission(&["run", "--help"]).stdout);
    for (flag, expected) in [
        ("--fan-speed", rule(sc::FAN_SPEED, 1.0, "m/s")),
        ("--turbulence", rule(sc::TURBULENCE, 1.0, "m/s")),
        ("--perch-diameter", rule(sc::PERCH_DIAMETER, 1e3, "mm")),
        ("--mass-error", rule(sc::MASS_ERROR, 1.0, "")),
        ("--inertia-error", rule(sc::INERTIA_ERROR, 1.0, "")),
        ("--approach-offset", rule(sc::APPROACH_OFFSET, 1.0, "m")),
        ("--noise-scale", rule(sc::NOISE_SCALE, 1.0, "")),
        (
            "--nominal-mass-ratio",
            rule(sc::NOMINAL_MASS_RATIO, 1.0, ""),
        ),
        (
            "--nominal-inertia-ratio",
            rule(sc::NOMINAL_INERTIA_RATIO, 1.0, ""),
        ),
        ("--approach-speed", rule(sc::APPROACH_SPEED, 1.0, "m/s")),
        ("--strip-asymmetry", rule(sc::STRIP_ASYMMETRY, 1.0, "")),
        ("--perch-length", rule(sc::PERCH_LENGTH, 1.0, "m")),
        ("--contact-offset", "±min(perch radius, 30 mm)".to_string()),
        ("--dropout", "duration 0–10 s".to_string()),
        ("--rho", "0.1–100".to_string()),
        ("--threads", "1–1024".to_string()),
    ] {
        let line = flag_line(&run_help, flag);
        assert!(
            line.contains(&expected),
            "run {flag}: `{expected}` not in `{line}`"
        );
    }
    for (command, flag, expected) in [
        ("pull-test", "--trials", "1 or more"),
        ("pull-test", "--gauge-speed", "0.001–10000 mm/s"),
        ("pull-test", "--seed", "any u64"),
        ("closure", "--samples", "1 or more"),
        ("replay", "--epsilon", "(0, 10] s"),
        ("replay", "--half-window", "(0, 10] s"),
        ("tune", "--budget", "1–4096"),
        ("tune", "--batch", "0 or more"),
        ("tune", "--shard-count", "1 or more"),
        ("pareto", "--points", "2–64"),
        ("robustness", "--batch", "0 or more"),
        ("sweep", "--missions", "1 or more"),
        ("sweep", "--first-seed", "any u64"),
        ("sweep", "--shard-count", "1 or more"),
    ] {
        let help = text(&mission(&[command, "--help"]).stdout);
        let line = flag_line(&help, flag);
        assert!(
            line.contains(expected),
            "{command} {flag}: `{expected}` not in `{line}`"
        );
    }
}

/// `--calm` flies without sensor noise and turbulence (the fan still blows), and says so in
/// the printed configuration.
#[test]
fn calm_turns_off_the_noise_and_the_turbulence() {
    let printed = text(&mission(&["--calm", "--print-config"]).stdout);
    assert!(printed.contains("noise_scale = 0.0"), "{printed}");
    assert!(printed.contains("turbulence = 0.0"), "{printed}");
    assert!(printed.contains("fan_speed = 10.0"), "{printed}");
}

#[test]
fn a_run_prints_table_one_and_writes_the_traces() {
    let out = temp_out("run");
    let result = mission(&[
        "--no-plots",
        "--out",
        out.to_str().expect("utf-8"),
        "--controllers",
        "pid,cascaded",
    ]);
    let stdout = text(&result.stdout);
    assert!(
        result.status.success(),
        "{}\n{}",
        stdout,
        text(&result.stderr)
    );
    for needle in [
        "Tuning:",
        "Table I",
        "X_b angle (deg)",
        "Z_w position (cm)",
        "closure",
        "perched, escaped, landed",
    ] {
        assert!(
            stdout.contains(needle),
            "output lacks `{needle}`:\n{stdout}"
        );
    }
    for slug in ["pid", "cascaded-ehgo"] {
        let csv = std::fs::read_to_string(out.join(format!("trace-{slug}.csv"))).expect("trace");
        assert!(csv.lines().count() > 3000, "{slug}: short trace");
    }
    assert!(
        !out.join("trace-standard-ehgo.csv").exists(),
        "flew a family not asked for"
    );
    assert!(
        !out.join("fig7_attitude_impact.png").exists(),
        "--no-plots wrote figures"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn cli_shards_merge_to_the_unsharded_report() {
    let out = temp_out("sweep");
    let dir = out.to_str().expect("utf-8");
    let sweep = |extra: &[&str]| {
        let mut args = vec![
            "sweep",
            "--missions",
            "3",
            "--controllers",
            "cascaded",
            "--out",
            dir,
        ];
        args.extend(extra);
        let result = mission(&args);
        assert!(
            result.status.success(),
            "{args:?}: {}",
            text(&result.stderr)
        );
    };
    sweep(&[]);
    let whole = std::fs::read_to_string(out.join("report.txt")).expect("report");
    std::fs::remove_file(out.join("report.txt")).expect("remove");
    sweep(&["--shard", "0/2"]);
    sweep(&["--shard", "1/2"]);
    assert!(
        !out.join("report.txt").exists(),
        "a shard wrote the final report"
    );
    let shard_file = |i: u32| {
        out.join(format!("records-{i}-of-2.csv"))
            .to_str()
            .expect("utf-8")
            .to_owned()
    };
    let (a, b) = (shard_file(0), shard_file(1));
    let result = mission(&["merge", &a, &b, "--out", dir]);
    assert!(result.status.success(), "{}", text(&result.stderr));
    let merged = std::fs::read_to_string(out.join("report.txt")).expect("merged report");
    assert_eq!(merged, whole);
    assert_eq!(text(&result.stdout), whole, "merge prints the report");
    let refused = mission(&["merge", &a, &a, "--out", dir]);
    assert!(!refused.status.success());
    assert!(
        text(&refused.stderr).contains("twice"),
        "{}",
        text(&refused.stderr)
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn every_command_that_flies_lists_the_five_families_in_its_help() {
    for command in [
        &["--help"][..],
        &["run", "--help"],
        &["sweep", "--help"],
        &["tune", "--help"],
        &["pareto", "--help"],
        &["robustness", "--help"],
        &["faults", "--help"],
    ] {
        let help = text(&mission(command).stdout);
        for family in [
            "pid",
            "standard-ehgo",
            "cascaded-ehgo",
            "filtered-cascaded-ehgo",
            "low-power-ehgo",
        ] {
            assert!(help.contains(family), "{command:?} does not list {family}");
        }
        assert!(help.contains("--config"), "{command:?} lacks --config");
    }
}

#[test]
fn the_printed_configuration_reads_back_to_the_same_run() {
    let dir = temp_out("config");
    std::fs::create_dir_all(&dir).unwrap();
    let printed = mission(&["--print-config", "--seed", "4", "--controllers", "pid"]);
    assert!(printed.status.success(), "{}", text(&printed.stderr));
    let file = dir.join("a.toml");
    std::fs::write(&file, &printed.stdout).unwrap();
    let toml = text(&printed.stdout);
    assert!(
        toml.contains("seed = 4") && toml.contains("[scenario.rates]"),
        "{toml}"
    );
    // The file read back prints itself.
    let again = mission(&["--config", file.to_str().unwrap(), "--print-config"]);
    assert_eq!(text(&again.stdout), toml);
    // The file and the flags fly the same mission, byte for byte.
    let by_file = dir.join("by-file");
    let by_flags = dir.join("by-flags");
    let a = mission(&[
        "--config",
        file.to_str().unwrap(),
        "--no-plots",
        "--out",
        by_file.to_str().unwrap(),
    ]);
    let b = mission(&[
        "--seed",
        "4",
        "--controllers",
        "pid",
        "--no-plots",
        "--out",
        by_flags.to_str().unwrap(),
    ]);
    assert!(a.status.success() && b.status.success());
    let strip =
        |out: &Output, dir: &PathBuf| text(&out.stdout).replace(dir.to_str().unwrap(), "OUT");
    assert_eq!(strip(&a, &by_file), strip(&b, &by_flags));
    assert_eq!(
        std::fs::read(by_file.join("trace-pid.csv")).unwrap(),
        std::fs::read(by_flags.join("trace-pid.csv")).unwrap()
    );
    // A flag overrides the file.
    let over = mission(&[
        "--config",
        file.to_str().unwrap(),
        "--seed",
        "9",
        "--print-config",
    ]);
    assert!(text(&over.stdout).contains("seed = 9"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_value_in_a_configuration_file_names_the_file_the_field_and_the_range() {
    let dir = temp_out("bad-config");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.toml");
    std::fs::write(&file, "[scenario]\napproach_speed = 3.0\n").unwrap();
    let path = file.to_str().unwrap();
    assert_refused(
        &["--config", path],
        &["bad.toml", "scenario.approach_speed", "3", "[0.05, 1] m/s"],
    );
    std::fs::write(&file, "[scenario]\napproach_sped = 0.3\n").unwrap();
    assert_refused(
        &["--config", path],
        &["bad.toml", "unknown field `approach_sped`"],
    );
    std::fs::write(&file, "[pareto]\nseeds = \"100-101\"\n").unwrap();
    assert_refused(
        &["pareto", "--config", path],
        &["bad.toml", "pareto.seeds", "shared: 101"],
    );
    std::fs::write(&file, "[sweep]\nseeds = \"4-1\"\n").unwrap();
    assert_refused(
        &["sweep", "--config", path],
        &["bad.toml", "runs backwards"],
    );
    assert_refused(
        &["--config", "/nonexistent/a.toml"],
        &["/nonexistent/a.toml"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}
