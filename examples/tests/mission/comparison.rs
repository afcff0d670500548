//! The comparison's instrument: the tuning protocol, the robustness grid's identity cell,
//! one impact for every family, and the new flags' refusals.

use perching_mission::config::Config;
use perching_mission::flight::{LoopRatios, TUNED_PID, TUNED_RATIOS};
use perching_mission::mission;
use perching_mission::study::{self, Conditions, Settle, TUNING_SEEDS};
use perching_mission::{Family, Scenario, Tuning};

#[test]
fn the_default_held_out_seeds_are_disjoint_from_the_tuning_seeds() {
    let config = Config::default();
    for seeds in [
        &config.tune.seeds,
        &config.pareto.seeds,
        &config.robustness.seeds,
        &config.faults.seeds,
    ] {
        assert!(
            seeds.shared_with(&config.tuning_seeds).is_empty(),
            "{seeds} meets the tuning seeds {}",
            config.tuning_seeds
        );
    }
    assert_eq!(config.tuning_seeds.as_slice(), &TUNING_SEEDS);
}

/// The protocol is deterministic and its result is what `Tuning::default` holds: the search
/// on the tuning seeds with the default budget finds the default parameters of every family,
/// to the bit, whatever the parameters it starts from.
#[test]
fn tuned_defaults_are_what_the_protocol_finds() {
    let conditions = Conditions::default();
    // Start from a tuning far from the defaults: the search must not depend on them.
    let far = study::tune::apply(
        &Tuning::default().with_ratios(Family::CascadedEhgo, LoopRatios::both(20.0)),
        Family::Pid,
        &[1.0; 8],
    );
    let found = study::tune(
        &Family::EVERY,
        &TUNING_SEEDS,
        study::tune::BUDGET,
        &conditions,
        &far,
        false,
    )
    .expect("the protocol runs");
    let defaults = Tuning::default();
    for t in &found {
        assert_eq!(t.evaluations, study::tune::BUDGET, "{}", t.family);
        assert_eq!(t.missions, study::tune::BUDGET * TUNING_SEEDS.len());
        assert_eq!(
            t.values,
            study::tune::read(&defaults, t.family),
            "{}: `mission tune` finds {:?}",
            t.family,
            t.values
        );
    }
    for (family, ratios) in TUNED_RATIOS {
        assert_eq!(defaults.ratios_of(family), ratios);
    }
    assert_eq!(defaults.pid, TUNED_PID);
}

/// A robustness cell at ratio 1 is the nominal mission of that seed, for every family.
#[test]
fn robustness_cells_at_ratio_one_reproduce_the_nominal_mission() {
    let tuning = Tuning::default();
    let seeds = [201];
    let cells = study::robustness(
        &Family::ALL,
        &[1.0],
        &[1.0],
        &seeds,
        0,
        Settle::Axes,
        &Conditions::default(),
        &tuning,
        false,
    )
    .expect("grid runs");
    for cell in &cells {
        let nominal =
            mission::run(cell.family, &Scenario::nominal(seeds[0]), &tuning).expect("mission");
        let direct = study::Sample::of(&nominal);
        let from_grid = cell.samples[0];
        assert_eq!(from_grid.success, direct.success, "{}", cell.family);
        assert_eq!(from_grid.cause, direct.cause);
        assert_eq!(
            from_grid.gust_error_cm.to_bits(),
            direct.gust_error_cm.to_bits(),
            "{}",
            cell.family
        );
        assert_eq!(
            from_grid.tilt_noise_deg.to_bits(),
            direct.tilt_noise_deg.to_bits()
        );
    }
}

/// Flown noise-free with a contact offset and the default 2 cm error of the planned approach
/// point, every family meets the bar at the asked contact point within 1 mm on its first
/// attempt: the alignment centres on the averaged camera estimate and waits for a steady hover
/// (block means of the measured offset) before the final rise, long enough for the slowest
/// tuned loop (the PID's integral tail) to settle, so the impact rows compare one impact.
#[test]
fn every_family_meets_the_asked_contact_point_within_a_millimetre() {
    for offset in [0.0, 0.01] {
        let mut scenario = Scenario::nominal(1);
        scenario.noise_scale = 0.0;
        scenario.turbulence = 0.0;
        assert!(scenario.approach_offset.abs() > 0.01);
        scenario.contact_offset = offset;
        for family in Family::EVERY {
            let r = mission::run(family, &scenario, &Tuning::default()).expect("mission");
            let impact = r.metrics.impact.expect("first-attempt impact");
            let p = impact.contact_point;
            assert!(
                (p[0] - offset).abs() < 1e-3,
                "{family}: contact {:.2} mm off the bar's axis, asked {:.2} mm",
                p[0] * 1e3,
                offset * 1e3
            );
            assert_eq!(r.outcome.attempts, 1, "{family}");
        }
    }
}

#[test]
fn the_loops_fly_a_second_after_contact_and_the_impact_is_measured() {
    let mut scenario = Scenario::nominal(1);
    scenario.approach_speed = 0.5;
    let r = mission::run(Family::StandardEhgo, &scenario, &Tuning::default()).expect("mission");
    let impact = r.metrics.impact.expect("first-attempt impact");
    assert!(
        impact.peak_force > 1.0
            && impact.net_impulse > 0.0
            && impact.net_impulse <= impact.force_integral + 1e-12,
        "{impact:?}"
    );
    let rejection = r.metrics.impact_rejection_deg.expect("rejection window");
    // The rejection window is 1 s of attitude samples at 500 Hz: the loops flew through it.
    assert!(
        (rejection[0].window_s - 1.0).abs() < 0.01,
        "{}",
        rejection[0].window_s
    );
    let quiet = r.metrics.quiet_rejection_deg.expect("quiet window");
    assert_eq!(quiet[0].count, rejection[0].count);
}

#[test]
fn the_scenario_refuses_bad_new_values() {
    let base = Scenario::nominal(1);
    type Change = Box<dyn Fn(&mut Scenario)>;
    let cases: [(&str, Change); 8] = [
        (
            "nominal mass ratio",
            Box::new(|s| s.nominal_mass_ratio = 0.0),
        ),
        (
            "nominal mass ratio",
            Box::new(|s| s.nominal_mass_ratio = f64::NAN),
        ),
        (
            "nominal inertia ratio",
            Box::new(|s| s.nominal_inertia_ratio = -1.0),
        ),
        ("contact offset", Box::new(|s| s.contact_offset = 0.031)),
        (
            "contact offset",
            Box::new(|s| s.contact_offset = f64::INFINITY),
        ),
        ("approach speed", Box::new(|s| s.approach_speed = 0.0)),
        ("strip asymmetry", Box::new(|s| s.strip_asymmetry = 1.5)),
        (
            "strip asymmetry",
            Box::new(|s| s.strip_asymmetry = f64::NAN),
        ),
    ];
    for (name, change) in cases {
        let mut s = base.clone();
        change(&mut s);
        let err = s.validate().expect_err(name);
        assert!(
            matches!(err, perching_mission::Error::Field { field, .. } if field.ends_with(&name.replace(" ", "_"))),
            "{err}"
        );
    }
}
