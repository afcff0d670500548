//! The one tuning procedure: the gains of a loop in closed form, the refusals of bad inputs,
//! the ratios per family and the nominal model the controllers believe in.

use perching_mission::Family;
use perching_mission::flight::{LoopRatios, TUNED_RATIOS, Tuning};
use proptest::prelude::*;

#[test]
fn the_gains_place_a_double_pole_and_the_pid_adds_one_at_a_quarter_bandwidth() {
    let tuning = Tuning::default();
    for (omega, rho) in [(2.0, 3.0), (12.0, 1.0), (0.5, 12.0)] {
        let g = tuning.gains(omega, rho).expect("gains");
        assert_eq!(g.bandwidth, omega);
        // (s + ω)²: kp = ω², kd = 2ω.
        crate::close(g.kp, omega * omega, 1e-12, "kp");
        crate::close(g.kd, 2.0 * omega, 1e-12, "kd");
        // (s + ω)²(s + ω/4) per unit mass: kd = 2.25ω, kp = 1.5ω², ki = ω³/4.
        crate::close(g.pid_kd, 2.25 * omega, 1e-12, "pid kd");
        crate::close(g.pid_kp, 1.5 * omega * omega, 1e-12, "pid kp");
        crate::close(g.pid_ki, 0.25 * omega.powi(3), 1e-12, "pid ki");
        // ε = l2/(ρω).
        crate::close(g.epsilon, tuning.l2 / (rho * omega), 1e-15, "epsilon");
    }
}

#[test]
fn the_integral_pole_follows_the_integral_ratio() {
    let tuning = Tuning {
        integral_ratio: 0.5,
        ..Tuning::default()
    };
    let g = tuning.gains(4.0, 2.0).expect("gains");
    // (s + ω)²(s + ω/2): ki = ω³/2.
    crate::close(g.pid_ki, 32.0, 1e-12, "pid ki");
    crate::close(g.pid_kd, 10.0, 1e-12, "pid kd");
}

#[test]
fn non_positive_or_non_finite_inputs_are_refused() {
    let tuning = Tuning::default();
    for (omega, rho) in [
        (0.0, 1.0),
        (-2.0, 1.0),
        (f64::NAN, 1.0),
        (f64::INFINITY, 1.0),
        (2.0, 0.0),
        (2.0, -1.0),
        (2.0, f64::NAN),
    ] {
        assert!(tuning.gains(omega, rho).is_err(), "ω = {omega}, ρ = {rho}");
    }
    let broken = Tuning {
        l2: 0.0,
        ..Tuning::default()
    };
    assert!(broken.gains(2.0, 1.0).is_err());
}

#[test]
fn the_tuned_ratios_are_listed_in_the_order_of_every_family() {
    let families: Vec<Family> = TUNED_RATIOS.iter().map(|(f, _)| *f).collect();
    assert_eq!(families, Family::EVERY);
    let tuning = Tuning::default();
    for (family, ratios) in TUNED_RATIOS {
        assert_eq!(tuning.ratios_of(family), ratios, "{family}");
        assert_eq!(Family::EVERY[family.index()], family);
    }
}

#[test]
fn with_ratios_changes_one_family_only() {
    let base = Tuning::default();
    let new = LoopRatios {
        position: 7.5,
        attitude: 0.75,
    };
    for family in Family::EVERY {
        let t = base.with_ratios(family, new);
        for other in Family::EVERY {
            let expected = if other == family {
                new
            } else {
                base.ratios_of(other)
            };
            assert_eq!(t.ratios_of(other), expected, "{family} → {other}");
        }
    }
    assert_eq!(
        LoopRatios::both(2.5),
        LoopRatios {
            position: 2.5,
            attitude: 2.5
        }
    );
}

#[test]
fn the_nominal_ratios_scale_the_believed_mass_and_inertia_only() {
    let base = Tuning::default();
    let t = base.with_nominal_ratios(1.5, 0.5);
    crate::close(t.nominal_mass, 1.5 * base.nominal_mass, 1e-12, "mass");
    for i in 0..3 {
        crate::close(
            t.nominal_inertia[i],
            0.5 * base.nominal_inertia[i],
            1e-15,
            "inertia",
        );
    }
    assert_eq!(t.gravity, base.gravity);
    assert_eq!(t.force_bound, base.force_bound);
    assert_eq!(t.ratios, base.ratios);
}

#[test]
fn the_default_is_the_paper_drone_and_the_vertical_bound_exceeds_its_weight() {
    let drone = quad_dynamics::QuadParams::paper_drone();
    let t = Tuning::default();
    assert_eq!(t.nominal_mass, drone.mass);
    assert_eq!(t.nominal_inertia, drone.inertia);
    assert!(t.force_bound[2] > drone.mass * drone.gravity);
    assert!(t.force_bound[0] < t.force_bound[2]);
    assert!(
        t.attitude_bandwidth > t.position_bandwidth,
        "the inner loop is faster"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn a_faster_ratio_gives_a_smaller_epsilon_and_the_same_law(
        omega in 0.1f64..50.0,
        rho in 0.1f64..100.0,
        factor in 1.01f64..10.0,
    ) {
        let t = Tuning::default();
        let slow = t.gains(omega, rho).unwrap();
        let fast = t.gains(omega, rho * factor).unwrap();
        prop_assert!(fast.epsilon < slow.epsilon);
        prop_assert!((slow.epsilon / fast.epsilon - factor).abs() < 1e-9 * factor);
        prop_assert_eq!(slow.kp, fast.kp);
        prop_assert_eq!(slow.pid_ki, fast.pid_ki);
    }
}
