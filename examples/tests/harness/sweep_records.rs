//! The Monte Carlo sweep's records: every drawn scenario is valid and within the documented
//! ranges, a record line survives a file round trip, merging reads files with their names and
//! lines in its errors, refuses duplicates and sorts, and the report is a pure function of the
//! records whatever their order.

use std::path::Path;

use perching_mission::study::sweep::{self, HEADER, PARAMETERS, Record};
use perching_mission::{Error, Family};
use proptest::prelude::*;

fn record(seed: u64, family: Family, success: bool) -> Record {
    let s = sweep::scenario_for(seed);
    Record {
        seed,
        family,
        success,
        landed: true,
        crashed: false,
        attitude_deg: [1.5, 0.25, f64::NAN],
        position_cm: [2.0, 3.0, 0.1 + 0.2],
        closure_ms: if success { 61.25 } else { f64::NAN },
        energy_j: 24_321.5,
        saturated_s: 0.0,
        capture_gap_mm: if success { 1.5 } else { f64::NAN },
        touch_speed: 0.25,
        cause: if success { "perched" } else { "missed" }.to_string(),
        drawn: sweep::drawn(&s),
    }
}

fn file(records: &[Record]) -> String {
    sweep::to_file(records)
}

#[test]
fn a_record_line_has_the_headers_fields_and_reads_back_to_the_same_line() {
    let r = record(12, Family::FilteredCascadedEhgo, true);
    let line = r.to_line();
    assert_eq!(line.split(',').count(), HEADER.split(',').count());
    assert!(
        line.starts_with("12,filtered-cascaded-ehgo,1,1,0,1.5,0.25,NaN,"),
        "{line}"
    );
    let back = Record::parse(&line).expect("parses");
    assert_eq!(back.to_line(), line);
    assert_eq!(back.position_cm[2].to_bits(), (0.1_f64 + 0.2).to_bits());
    assert_eq!(back.family, r.family);
    assert_eq!(back.drawn, r.drawn);
    assert_eq!(HEADER.split(',').skip(17).collect::<Vec<_>>(), PARAMETERS);
}

#[test]
fn a_malformed_record_says_what_is_wrong() {
    let good = record(1, Family::Pid, false).to_line();
    let fields: Vec<&str> = good.split(',').collect();
    let with = |i: usize, v: &str| {
        let mut f = fields.clone();
        f[i] = v;
        f.join(",")
    };
    for (line, needle) in [
        (fields[..25].join(","), "expected 26 fields, found 25"),
        (with(0, "x"), "seed `x`"),
        (with(1, "pidd"), "unknown controller `pidd`"),
        (with(2, "2"), "field 3 `2` is not 0 or 1"),
        (with(12, "lots"), "field 13 `lots` is not a number"),
    ] {
        match Record::parse(&line) {
            Err(Error::Parse { message, .. }) => {
                assert!(message.contains(needle), "{message}");
            }
            other => panic!("{line}: {other:?}"),
        }
    }
}

#[test]
fn merge_sorts_the_records_of_every_file_by_seed_then_family() {
    let a = file(&[
        record(3, Family::Pid, true),
        record(1, Family::CascadedEhgo, true),
    ]);
    let b = file(&[record(2, Family::Pid, false), record(1, Family::Pid, true)]);
    let merged = sweep::merge(&[(Path::new("a.csv"), a), (Path::new("b.csv"), b)]).expect("merges");
    let keys: Vec<(u64, Family)> = merged.iter().map(|r| (r.seed, r.family)).collect();
    assert_eq!(
        keys,
        [
            (1, Family::Pid),
            (1, Family::CascadedEhgo),
            (2, Family::Pid),
            (3, Family::Pid)
        ]
    );
}

#[test]
fn merge_names_the_file_and_the_line_of_a_bad_record() {
    let mut text = file(&[record(1, Family::Pid, true), record(2, Family::Pid, true)]);
    text.push_str("\n3,pid,1\n");
    match sweep::merge(&[(Path::new("out/records-1-of-2.csv"), text)]) {
        Err(e @ Error::Parse { .. }) => {
            let shown = e.to_string();
            // Header on line 1, two records, an empty line, then the bad one on line 5.
            assert!(
                shown.starts_with("out/records-1-of-2.csv:5: expected 26 fields"),
                "{shown}"
            );
        }
        other => panic!("{other:?}"),
    }
    match sweep::merge(&[(Path::new("x.csv"), "seed,controller\n".to_string())]) {
        Err(Error::Parse {
            path,
            line,
            message,
        }) => {
            assert_eq!(path, Path::new("x.csv"));
            assert_eq!(line, Some(1));
            assert!(message.contains("header"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn merge_refuses_a_mission_present_twice() {
    let a = file(&[record(4, Family::LowPowerEhgo, true)]);
    let e = sweep::merge(&[(Path::new("a"), a.clone()), (Path::new("b"), a)]).expect_err("twice");
    assert!(matches!(e, Error::Study(_)));
    assert!(
        e.to_string().contains("seed 4") && e.to_string().contains("twice"),
        "{e}"
    );
    // The same seed for two families is two missions.
    let b = file(&[
        record(4, Family::Pid, true),
        record(4, Family::LowPowerEhgo, true),
    ]);
    assert_eq!(
        sweep::merge(&[(Path::new("b"), b)]).expect("merges").len(),
        2
    );
}

#[test]
fn the_report_is_the_same_for_the_same_records_in_any_order() {
    let records: Vec<Record> = (1..=8)
        .flat_map(|seed| {
            [Family::Pid, Family::CascadedEhgo].map(|f| record(seed, f, seed % 3 != 0))
        })
        .collect();
    let mut shuffled = records.clone();
    shuffled.reverse();
    shuffled.swap(1, 6);
    assert_eq!(sweep::report(&records), sweep::report(&shuffled));
    let text = sweep::report(&records);
    assert!(
        text.starts_with("Monte Carlo sweep: 8 missions per controller (seeds 1-8)"),
        "{text}"
    );
    let pid = text
        .lines()
        .find(|l| l.starts_with("PID "))
        .expect("a PID row");
    // Seeds 3 and 6 missed: 6 of 8, Wilson 40.9–92.9 %.
    assert!(pid.contains("75 [41, 93]"), "{pid}");
    // Both families missed the same seeds: no discordant pair, McNemar p = 1.
    assert!(
        text.contains("pid − cascaded-ehgo: 0.0 [") && text.contains("(p = 1.000;"),
        "{text}"
    );
    assert!(
        text.contains("PID            missed 2, perched 6"),
        "{text}"
    );
    for name in PARAMETERS {
        assert!(text.contains(name), "{name}");
    }
}

#[test]
fn the_report_survives_the_round_trip_through_a_record_file() {
    let records: Vec<Record> = (20..26)
        .map(|s| record(s, Family::StandardEhgo, s % 2 == 0))
        .collect();
    let merged = sweep::merge(&[(Path::new("r"), file(&records))]).expect("merges");
    assert_eq!(sweep::report(&merged), sweep::report(&records));
    assert_eq!(file(&merged), file(&records));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn every_drawn_scenario_is_valid_and_inside_the_documented_ranges(seed in any::<u64>()) {
        let s = sweep::scenario_for(seed);
        prop_assert!(s.validate().is_ok(), "{:?}", s.validate());
        prop_assert_eq!(s.seed, seed);
        prop_assert!((4.0..=12.0).contains(&s.fan_speed));
        prop_assert!((0.2..=1.0).contains(&s.turbulence));
        prop_assert!((0.035..=0.085).contains(&s.perch_diameter));
        prop_assert!(s.approach_offset.abs() <= 0.03);
        prop_assert!((-0.1..=0.2).contains(&s.mass_error));
        prop_assert!((-0.2..=0.3).contains(&s.inertia_error));
        prop_assert!((0.5..=2.0).contains(&s.noise_scale));
        prop_assert!((0.8..=1.25 + 1e-12).contains(&s.nominal_mass_ratio));
        prop_assert!((0.8..=1.25 + 1e-12).contains(&s.nominal_inertia_ratio));
        prop_assert_eq!(sweep::scenario_for(seed), s);
    }

    #[test]
    fn any_record_line_reads_back_to_itself(
        seed in any::<u64>(),
        family in 0usize..5,
        flags in any::<[bool; 3]>(),
        numbers in any::<[f64; 11]>(),
        drawn in any::<[f64; 9]>(),
    ) {
        let r = Record {
            seed,
            family: Family::EVERY[family],
            success: flags[0],
            landed: flags[1],
            crashed: flags[2],
            attitude_deg: [numbers[0], numbers[1], numbers[2]],
            position_cm: [numbers[3], numbers[4], numbers[5]],
            closure_ms: numbers[6],
            energy_j: numbers[7],
            saturated_s: numbers[8],
            capture_gap_mm: numbers[9],
            touch_speed: numbers[10],
            cause: "lost-tracking".to_string(),
            drawn,
        };
        let line = r.to_line();
        let back = Record::parse(&line).unwrap();
        prop_assert_eq!(back.to_line(), line);
    }
}

#[test]
fn a_sweep_record_is_the_mission_of_its_drawn_scenario() {
    let records = sweep::run(
        &[40, 41],
        sweep::Shard { index: 1, count: 2 },
        &[Family::CascadedEhgo],
        &perching_mission::Tuning::default(),
        false,
    )
    .expect("flies");
    // Shard 1 of 2 of two missions is the second: seed 41.
    assert_eq!(records.len(), 1);
    let r = &records[0];
    assert_eq!((r.seed, r.family), (41, Family::CascadedEhgo));
    let flown = perching_mission::mission::run(
        Family::CascadedEhgo,
        &sweep::scenario_for(41),
        &perching_mission::Tuning::default(),
    )
    .expect("flies");
    assert_eq!(r.success, flown.outcome.success);
    assert_eq!(r.cause, flown.outcome.cause());
    assert_eq!(r.energy_j.to_bits(), flown.metrics.energy_j.to_bits());
    let s = sweep::scenario_for(41);
    assert_eq!(r.drawn, sweep::drawn(&s));
    assert_eq!(r.drawn[0], s.fan_speed);
    assert_eq!(r.drawn[2], s.perch_diameter * 1e3);
    assert_eq!(r.drawn[8], s.noise_scale);
}
