//! The configuration file: every value is checked by name, the families come back in one
//! order, each once, the ratios reach the right family, files are read with their path in
//! the errors, and any valid configuration survives the TOML round trip bit for bit.

use perching_mission::config::{Config, Ratios};
use perching_mission::flight::{LoopRatios, Tuning};
use perching_mission::{Error, Family};
use proptest::prelude::*;

fn refused_field(config: &Config) -> Option<&'static str> {
    match config.validate() {
        Ok(()) => None,
        Err(Error::Field { field, .. }) => Some(field),
        Err(other) => panic!("{other}"),
    }
}

#[test]
fn each_option_outside_its_range_is_refused_by_its_name() {
    type Edit = fn(&mut Config);
    let cases: [(Edit, &str); 17] = [
        (
            |c| c.ratios.standard_ehgo.attitude = 0.05,
            "ratios.*.attitude",
        ),
        (
            |c| c.ratios.low_power_ehgo.position = 101.0,
            "ratios.*.position",
        ),
        (|c| c.tune.budget = 0, "tune.budget"),
        (|c| c.pareto.points = 65, "pareto.points"),
        (
            |c| c.pareto.seeds = "100-110".parse().unwrap(),
            "pareto.seeds",
        ),
        (|c| c.tune.seeds = c.tuning_seeds.clone(), "tune.seeds"),
        (
            |c| c.robustness.seeds = "106".parse().unwrap(),
            "robustness.seeds",
        ),
        (
            |c| c.faults.seeds = "1-200".parse().unwrap(),
            "faults.seeds",
        ),
        (|c| c.pid_gains.attitude.ki = 0.0, "pid_gains.attitude"),
        (
            |c| c.robustness.mass_ratios = vec![1.0, 0.01],
            "robustness.mass_ratios",
        ),
        (
            |c| c.robustness.inertia_ratios = vec![f64::NAN],
            "robustness.inertia_ratios",
        ),
        (|c| c.pull_test.gauge_speed = 0.0, "pull_test.gauge_speed"),
        (|c| c.pull_test.gauge_speed = 11.0, "pull_test.gauge_speed"),
        (|c| c.pull_test.trials = 0, "pull_test.trials"),
        (|c| c.closure.samples = 0, "closure.samples"),
        (|c| c.controllers.clear(), "controllers"),
        (
            |c| c.scenario.approach_speed = 2.0,
            "scenario.approach_speed",
        ),
    ];
    for (edit, field) in cases {
        let mut c = Config::default();
        edit(&mut c);
        assert_eq!(refused_field(&c), Some(field));
    }
}

#[test]
fn the_bounds_of_each_option_are_accepted() {
    type Edit = fn(&mut Config);
    let cases: [Edit; 10] = [
        |c| c.pareto.points = 2,
        |c| c.pareto.points = 64,
        |c| c.pareto.seeds = "9001-9256".parse().unwrap(),
        |c| c.faults.seeds = "1".parse().unwrap(),
        |c| {
            c.allow_tuning_seeds = true;
            c.robustness.seeds = c.tuning_seeds.clone();
        },
        |c| c.robustness.mass_ratios = vec![0.05, 20.0],
        |c| c.robustness.inertia_ratios = vec![],
        |c| {
            c.ratios.pid = LoopRatios {
                position: 0.1,
                attitude: 100.0,
            }
        },
        |c| c.pull_test.gauge_speed = 10.0,
        |c| c.sweep.seeds = "101-106".parse().unwrap(),
    ];
    for (i, edit) in cases.into_iter().enumerate() {
        let mut c = Config::default();
        edit(&mut c);
        assert_eq!(refused_field(&c), None, "case {i}");
    }
}

#[test]
fn the_families_come_in_the_canonical_order_each_once() {
    let mut c = Config::default();
    assert_eq!(c.families(), Family::EVERY);
    c.controllers = vec![
        Family::LowPowerEhgo,
        Family::Pid,
        Family::LowPowerEhgo,
        Family::CascadedEhgo,
        Family::Pid,
    ];
    assert_eq!(
        c.families(),
        [Family::Pid, Family::CascadedEhgo, Family::LowPowerEhgo]
    );
}

#[test]
fn the_ratios_reach_their_own_family() {
    let mut c = Config::default();
    for (i, family) in Family::EVERY.into_iter().enumerate() {
        *c.ratios.get_mut(family) = LoopRatios {
            position: 1.0 + i as f64,
            attitude: 10.0 + i as f64,
        };
    }
    let tuning = c.tuning();
    for (i, family) in Family::EVERY.into_iter().enumerate() {
        assert_eq!(
            tuning.ratios_of(family),
            LoopRatios {
                position: 1.0 + i as f64,
                attitude: 10.0 + i as f64,
            },
            "{family}"
        );
    }
    assert_eq!(Ratios::of(&tuning), c.ratios);
    // The rest of the tuning is the default.
    assert_eq!(
        tuning
            .with_ratios(Family::Pid, Tuning::default().ratios_of(Family::Pid))
            .position_bandwidth,
        Tuning::default().position_bandwidth
    );
    assert_eq!(Config::default().tuning(), Tuning::default());
}

#[test]
fn the_families_are_read_by_their_slugs_and_aliases() {
    let c = Config::from_toml(
        "controllers = [\"pid\", \"standard\", \"cascaded\", \"filtered\", \"low-power\"]\n",
    )
    .expect("aliases");
    assert_eq!(c.families(), Family::EVERY);
    let c = Config::from_toml("controllers = [\"filtered-cascaded-ehgo\"]\n").expect("slug");
    assert_eq!(c.families(), [Family::FilteredCascadedEhgo]);
    let text = Config::default().to_toml().expect("toml");
    for family in Family::EVERY {
        assert!(
            text.contains(&format!("\"{}\"", family.slug())),
            "{}",
            family.slug()
        );
    }
}

#[test]
fn a_partial_document_keeps_every_other_default() {
    let c = Config::from_toml("[scenario]\nseed = 9\n[sweep]\nseeds = \"1-3\"\n").expect("valid");
    let mut expected = Config::default();
    expected.scenario.seed = 9;
    expected.sweep.seeds = "1-3".parse().unwrap();
    assert_eq!(c, expected);
    let c = Config::from_toml("[scenario.faults]\ntrigger_delay = 0.1\n").expect("valid");
    assert_eq!(c.scenario.faults.trigger_delay, 0.1);
    assert_eq!(c.scenario.fan_speed, 10.0);
}

#[test]
fn a_fault_and_a_window_read_from_toml() {
    let c = Config::from_toml(
        "[scenario.position_dropout]\nstart = 7.0\nduration = 0.5\n[scenario.faults.rotor_loss]\nstart = 8.0\nrotor = 2\nfraction = 0.5\n",
    )
    .expect("valid");
    let w = c.scenario.position_dropout.expect("a dropout");
    assert_eq!((w.start, w.duration), (7.0, 0.5));
    assert_eq!(c.scenario.faults.rotor_loss.map(|r| r.rotor), Some(2));
    // A window needs both of its fields.
    assert!(matches!(
        Config::from_toml("[scenario.position_dropout]\nstart = 7.0\n"),
        Err(Error::Parse { .. })
    ));
    // An out-of-range rotor in a file is refused by name.
    let e =
        Config::from_toml("[scenario.faults.rotor_loss]\nstart = 8.0\nrotor = 9\nfraction = 0.5\n")
            .expect_err("refused");
    assert!(matches!(
        e,
        Error::Field {
            field: "scenario.faults.rotor_loss.rotor",
            ..
        }
    ));
}

#[test]
fn the_enumerations_read_by_their_kebab_case_names() {
    use perching_mission::scenario::{ObserverInput, PositionSensor, TurbulenceModel};
    let c = Config::from_toml(
        "[scenario]\nposition_sensor = \"lio\"\nobserver_input = \"achieved\"\nturbulence_model = \"dryden\"\n",
    )
    .expect("valid");
    assert_eq!(c.scenario.position_sensor, PositionSensor::Lio);
    assert_eq!(c.scenario.observer_input, ObserverInput::Achieved);
    assert_eq!(c.scenario.turbulence_model, TurbulenceModel::Dryden);
    assert!(Config::from_toml("[scenario]\nposition_sensor = \"gps\"\n").is_err());
    let text = Config::default().to_toml().expect("toml");
    assert!(
        text.contains("turbulence_model = \"gauss-markov\""),
        "{text}"
    );
}

/// `to_toml` documents a typed error for a seed above `i64::MAX`; whatever it does, what it
/// prints must read back: `--print-config` output is meant for `--config`.
#[test]
fn a_printed_configuration_with_the_largest_seed_reads_back() {
    let mut c = Config::default();
    c.scenario.seed = u64::MAX;
    match c.to_toml() {
        Err(Error::Study(message)) => assert!(message.starts_with("configuration"), "{message}"),
        Ok(text) => assert_eq!(Config::from_toml(&text).expect("reads back"), c),
        Err(other) => panic!("{other}"),
    }
    c.scenario.seed = i64::MAX as u64;
    let text = c.to_toml().expect("toml");
    assert_eq!(Config::from_toml(&text).expect("reads back"), c);
}

#[test]
fn load_names_the_file_in_its_errors() {
    let dir = std::env::temp_dir().join(format!("harness-config-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temp dir");
    let missing = dir.join("missing.toml");
    match Config::load(&missing) {
        Err(Error::Io { path, .. }) => assert_eq!(path, missing),
        other => panic!("{other:?}"),
    }
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[scenario]\nfan_sped = 3\n").expect("written");
    match Config::load(&bad) {
        Err(e @ Error::Parse { .. }) => {
            assert!(e.to_string().starts_with(&bad.display().to_string()), "{e}");
            assert!(e.to_string().contains("fan_sped"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    let good = dir.join("good.toml");
    let mut c = Config::default();
    c.pareto.points = 5;
    std::fs::write(&good, c.to_toml().expect("toml")).expect("written");
    assert_eq!(Config::load(&good).expect("valid"), c);
    // A value out of range loads (a flag may still override it) and is refused by
    // `validate`, as a field error (the CLI adds the file's name).
    std::fs::write(&bad, "[faults]\nseeds = \"101\"\n").expect("written");
    let loaded = Config::load(&bad).expect("parsed");
    assert!(matches!(
        loaded.validate(),
        Err(Error::Field {
            field: "faults.seeds",
            ..
        })
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn a_valid_configuration_survives_the_round_trip_bit_for_bit(
        seed in 0u64..(i64::MAX as u64),
        fan in 0.0f64..=40.0,
        turbulence in 0.0f64..=10.0,
        diameter in 0.035f64..0.085,
        offset in -0.5f64..=0.5,
        rho in 0.1f64..=100.0,
        points in 2u64..=64,
        ratios in prop::collection::vec(0.05f64..=20.0, 0..6),
        families in prop::collection::vec(0usize..5, 1..6),
    ) {
        let mut c = Config::default();
        c.scenario.seed = seed;
        c.scenario.fan_speed = fan;
        c.scenario.turbulence = turbulence;
        c.scenario.perch_diameter = diameter;
        c.scenario.approach_offset = offset;
        c.ratios.cascaded_ehgo.attitude = rho;
        c.pareto.points = points;
        c.robustness.mass_ratios = ratios;
        c.controllers = families.iter().map(|&i| Family::EVERY[i]).collect();
        prop_assert!(c.validate().is_ok());
        let back = Config::from_toml(&c.to_toml().unwrap()).unwrap();
        prop_assert_eq!(back.scenario.fan_speed.to_bits(), fan.to_bits());
        prop_assert_eq!(back.ratios.cascaded_ehgo.attitude.to_bits(), rho.to_bits());
        prop_assert_eq!(&back, &c);
    }
}
