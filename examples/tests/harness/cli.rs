//! The command line's refusals and its resolved configuration, without flying: each bad value
//! is refused before any mission, naming the flag (or the file) and the field; each good flag
//! lands in the field it names, in the file's units (`--print-config`).

use std::path::PathBuf;

use crate::run::{mission, text};

fn temp(name: &str) -> PathBuf {
    crate::run::temp_dir("harness-cli", name)
}

/// `args` plus `--print-config` (so that nothing flies if it were accepted) must fail with
/// every needle in stderr.
fn refused(args: &[&str], needles: &[&str]) {
    let mut all = args.to_vec();
    all.push("--print-config");
    let out = mission(&all);
    let stderr = text(&out.stderr);
    assert!(
        !out.status.success(),
        "{args:?} was accepted:\n{}",
        text(&out.stdout)
    );
    assert!(out.stdout.is_empty(), "{args:?} printed a configuration");
    for needle in needles {
        assert!(
            stderr.contains(needle),
            "{args:?}: no `{needle}` in:\n{stderr}"
        );
    }
}

/// The resolved configuration for `args`.
fn printed(args: &[&str]) -> String {
    let mut all = args.to_vec();
    all.push("--print-config");
    let out = mission(&all);
    assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    text(&out.stdout)
}

#[test]
fn a_refused_scenario_value_reads_flag_then_field_value_and_range() {
    let out = mission(&["--approach-offset", "1", "--print-config"]);
    assert_eq!(
        text(&out.stderr).trim_end(),
        "error: --approach-offset 1: scenario.approach_offset = 1 is outside [-0.5, 0.5] m"
    );
    refused(
        &["--turbulence", "11"],
        &["--turbulence 11", "scenario.turbulence", "[0, 10] m/s"],
    );
    refused(
        &["--strip-asymmetry", "-0.1"],
        &["--strip-asymmetry -0.1", "[0, 1]"],
    );
    refused(
        &["--dropout", "2000:1"],
        &["--dropout 2000:1", "scenario.position_dropout"],
    );
    refused(&["--dropout", "1:11"], &["--dropout 1:11", "[0, 10] s"]);
}

#[test]
fn the_perch_and_the_contact_offset_flags_are_in_millimetres() {
    refused(
        &["--perch-diameter", "600"],
        &["--perch-diameter 600 (mm)", "scenario.perch_diameter = 0.6"],
    );
    refused(
        &["--contact-offset", "26"],
        &["--contact-offset 26 (mm)", "reach"],
    );
    let toml = printed(&["--perch-diameter", "60", "--contact-offset", "-20"]);
    assert!(toml.contains("perch_diameter = 0.06\n"), "{toml}");
    assert!(toml.contains("contact_offset = -0.02\n"), "{toml}");
}

#[test]
fn the_study_options_are_refused_by_flag() {
    refused(
        &["pareto", "--seeds", "101-110"],
        &["--seeds 101-110", "pareto.seeds", "shared: 101-106"],
    );
    refused(
        &["pareto", "--seeds", "9-3"],
        &["--seeds", "runs backwards"],
    );
    refused(
        &["pareto", "--points", "65"],
        &["--points 65", "pareto.points", "2–64"],
    );
    refused(&["faults", "--seeds", "106"], &["faults.seeds"]);
    refused(
        &["robustness", "--seeds", "1-200"],
        &["robustness.seeds", "--allow-tuning-seeds"],
    );
    refused(
        &["tune", "--tuning-seeds", "201", "--seeds", "200-202"],
        &["tune.seeds", "shared: 201"],
    );
    refused(
        &["tune", "--budget", "0"],
        &["--budget 0", "tune.budget", "1–4096"],
    );
    refused(
        &["sweep", "--missions", "0"],
        &["--missions 0 --first-seed 1", "sweep.seeds"],
    );
    refused(
        &["robustness", "--inertia-ratios", "1,30"],
        &["robustness.inertia_ratios", "30"],
    );
    refused(&["pull-test", "--trials", "0"], &["pull_test.trials"]);
    refused(
        &["pull-test", "--gauge-speed", "-1"],
        &["pull_test.gauge_speed"],
    );
    refused(&["closure", "--samples", "0"], &["closure.samples"]);
}

#[test]
fn a_bad_ratio_is_refused_naming_the_rho_flag() {
    refused(
        &["--rho", "pid=-4"],
        &["--rho pid=-4:-4", "ratios.*.position"],
    );
    refused(
        &["--rho", "cascaded=3:0"],
        &["--rho cascaded-ehgo=3:0", "ratios.*.attitude"],
    );
    refused(&["--rho", "cascaded=1:x"], &["--rho", "`x`"]);
    refused(&["--rho", "cascaded"], &["--rho", "FAMILY=RHO"]);
}

#[test]
fn zero_threads_is_refused() {
    refused(&["--threads", "0"], &["threads = 0 is outside 1–1024"]);
    refused(
        &["--threads", "5000"],
        &["threads = 5000 is outside 1–1024"],
    );
}

#[test]
fn the_flags_land_in_the_configuration_fields_they_name() {
    let toml = printed(&[
        "--seed",
        "42",
        "--fan-speed",
        "7.5",
        "--rho",
        "pid=4:2,low-power=5",
        "--observer-input",
        "achieved",
        "--position-sensor",
        "LIO",
        "--turbulence-model",
        "gm",
        "--dropout",
        "7:0.25",
    ]);
    for needle in [
        "seed = 42\n",
        "fan_speed = 7.5\n",
        "[ratios.pid]\nposition = 4.0\nattitude = 2.0\n",
        "[ratios.low_power_ehgo]\nposition = 5.0\nattitude = 5.0\n",
        "observer_input = \"achieved\"\n",
        "position_sensor = \"lio\"\n",
        "turbulence_model = \"gauss-markov\"\n",
        "[scenario.position_dropout]\nstart = 7.0\nduration = 0.25\n",
    ] {
        assert!(toml.contains(needle), "no `{needle}` in:\n{toml}");
    }
    let toml = printed(&["pareto", "--points", "5", "--seeds", "9001-9003,9100"]);
    assert!(
        toml.contains("[pareto]\npoints = 5\nseeds = \"9001-9003,9100\"\n"),
        "{toml}"
    );
    let toml = printed(&["sweep", "--missions", "7", "--first-seed", "100"]);
    assert!(toml.contains("[sweep]\nseeds = \"100-106\"\n"), "{toml}");
    let toml = printed(&["sweep", "--seeds", "5,9"]);
    assert!(toml.contains("[sweep]\nseeds = \"5,9\"\n"), "{toml}");
    let toml = printed(&[
        "tune",
        "--tuning-seeds",
        "1-4",
        "--seeds",
        "9001-9040",
        "--budget",
        "12",
        "--batch",
        "0",
    ]);
    assert!(toml.contains("tuning_seeds = \"1-4\"\n"), "{toml}");
    assert!(
        toml.contains("[tune]\nbudget = 12\nseeds = \"9001-9040\"\nbatch = 0\n"),
        "{toml}"
    );
    let toml = printed(&["robustness", "--batch", "4", "--settle", "all"]);
    assert!(toml.contains("batch = 4\nsettle = \"all\"\n"), "{toml}");
    let toml = printed(&["faults", "--allow-tuning-seeds", "--seeds", "101"]);
    assert!(toml.contains("allow_tuning_seeds = true\n"), "{toml}");
    let toml = printed(&["robustness", "--mass-ratios", "0.5,2"]);
    assert!(toml.contains("mass_ratios = [0.5, 2.0]\n"), "{toml}");
}

#[test]
fn the_controllers_flag_takes_aliases_in_any_case_and_keeps_the_order_given() {
    let toml = printed(&["--controllers", "CASC,std"]);
    assert!(
        toml.starts_with("controllers = [\"cascaded-ehgo\", \"standard-ehgo\"]\n"),
        "{toml}"
    );
    refused(&["--controllers", ""], &["--controllers"]);
}

#[test]
fn a_bad_value_in_the_file_is_refused_naming_the_file_and_a_bad_flag_naming_the_flag() {
    let dir = temp("file-and-flag");
    let file = dir.join("c.toml");
    std::fs::write(&file, "[scenario]\nfan_speed = 400.0\nseed = 3\n").expect("written");
    let path = file.to_str().expect("utf-8");
    refused(&["--config", path], &["c.toml", "scenario.fan_speed = 400"]);
    refused(
        &["--config", path, "--seed", "4"],
        &["c.toml", "scenario.fan_speed = 400"],
    );
    // A good file and a bad flag: the flag is named, not the file.
    std::fs::write(&file, "[scenario]\nfan_speed = 4.0\n").expect("written");
    let out = mission(&["--config", path, "--fan-speed", "50", "--print-config"]);
    let stderr = text(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.starts_with("error: --fan-speed 50: "), "{stderr}");
    let toml = printed(&["--config", path, "--fan-speed", "5"]);
    assert!(toml.contains("fan_speed = 5.0\n"), "{toml}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn merge_refuses_a_file_that_is_not_a_record_file() {
    let dir = temp("merge");
    let not_records = dir.join("notes.csv");
    std::fs::write(&not_records, "hello\n").expect("written");
    let out = mission(&[
        "merge",
        not_records.to_str().expect("utf-8"),
        "--out",
        dir.to_str().expect("utf-8"),
    ]);
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("notes.csv:1: not the record header"),
        "{stderr}"
    );
    let bad = dir.join("records-0-of-1.csv");
    std::fs::write(
        &bad,
        format!("{}\n1,pid,1\n", perching_mission::study::sweep::HEADER),
    )
    .expect("written");
    let out = mission(&[
        "merge",
        bad.to_str().expect("utf-8"),
        "--out",
        dir.to_str().expect("utf-8"),
    ]);
    let stderr = text(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("records-0-of-1.csv:2: expected 26 fields"),
        "{stderr}"
    );
    assert!(
        !dir.join("report.txt").exists(),
        "a refused merge wrote a report"
    );
    refused(&["merge"], &["FILES"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn version_and_subcommand_help_answer_without_flying() {
    let out = mission(&["--version"]);
    assert!(out.status.success());
    assert!(
        text(&out.stdout).starts_with("mission "),
        "{}",
        text(&out.stdout)
    );
    for (command, needle) in [
        ("pull-test", "--gauge-speed"),
        ("closure", "--mechanism-ranges"),
        ("objects", "--out"),
        ("robustness", "--inertia-ratios"),
        ("merge", "FILES"),
    ] {
        let out = mission(&[command, "--help"]);
        assert!(out.status.success(), "{command}");
        assert!(
            text(&out.stdout).contains(needle),
            "{command} --help lacks {needle}"
        );
    }
}
