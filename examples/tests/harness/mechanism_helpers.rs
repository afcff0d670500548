//! The mechanism lab's shared helpers: friction scales the capstan, seeded draws are
//! independent of their order, the rig body moves and measures its gap, and the small
//! statistics the experiments print.

use nalgebra::Vector3;
use perch_model::{GripCapacity, PinchCapstan};
use perching_mission::Error;
use perching_mission::mechanism_lab::{
    self, RigBody, WOOD_FRICTION, capacity_for_friction, fit, item_rng, mean_std, quantile,
    static_capacity, uniform_in,
};
use proptest::prelude::*;

#[test]
fn friction_scales_the_capstan_exponent_and_nothing_else() {
    let paper = PinchCapstan::<f64>::paper();
    let wood = capacity_for_friction(WOOD_FRICTION).expect("valid");
    assert_eq!(wood.beta(), paper.beta());
    let grippy = capacity_for_friction(2.0 * WOOD_FRICTION).expect("valid");
    crate::close(grippy.beta(), 2.0 * paper.beta(), 1e-12, "beta");
    assert_eq!(grippy.stall_force(), paper.stall_force());
    assert_eq!(grippy.coil_diameter(), paper.coil_diameter());
    // More friction holds more on every perch the strips close on.
    for d in [0.035, 0.05, 0.085] {
        assert!(static_capacity(d, 0.8) > static_capacity(d, 0.5), "{d}");
        crate::close(
            static_capacity(d, WOOD_FRICTION),
            paper.capacity(d),
            1e-12,
            "paper",
        );
    }
}

#[test]
fn a_friction_that_is_not_positive_and_finite_is_refused_by_name() {
    for mu in [0.0, -0.5, f64::NAN, f64::INFINITY] {
        match capacity_for_friction(mu) {
            Err(Error::Field { field, .. }) => assert_eq!(field, "friction"),
            other => panic!("μ = {mu}: {other:?}"),
        }
        assert_eq!(static_capacity(0.05, mu), 0.0);
        assert!(
            mechanism_lab::mechanism_for(&perch_model::MechanismParams::paper_mechanism(), mu)
                .is_err()
        );
    }
}

#[test]
fn item_draws_depend_on_seed_stream_and_index_not_on_order() {
    let draw = |seed, stream, index| item_rng(seed, stream, index).next_u64();
    let forward: Vec<u64> = (0..10).map(|i| draw(1, 2, i)).collect();
    let backward: Vec<u64> = (0..10).rev().map(|i| draw(1, 2, i)).collect();
    assert_eq!(forward, backward.into_iter().rev().collect::<Vec<_>>());
    assert_ne!(draw(1, 2, 3), draw(2, 2, 3), "seed");
    assert_ne!(draw(1, 2, 3), draw(1, 3, 3), "stream");
    assert_ne!(draw(1, 2, 3), draw(1, 2, 4), "index");
}

#[test]
fn the_rig_body_starts_below_the_perch_and_closes_the_gap_under_a_push() {
    let perch = perch_model::Perch::horizontal_y(0.05).expect("a perch");
    let mut body = RigBody::below(2.7, &perch, 0.02, 0.0);
    crate::close(body.gap(&perch), 0.02, 1e-12, "gap");
    assert_eq!(body.velocity, Vector3::zeros());
    // 27 N up on 2.7 kg: 10 m/s² for 0.05 s.
    for _ in 0..500 {
        body.advance(&Vector3::new(0.0, 0.0, 27.0), 1e-4);
    }
    crate::close(body.velocity.z, 0.5, 1e-9, "speed");
    crate::close(body.gap(&perch), 0.02 - 0.0125, 1e-4, "gap after the push");
    // Along the bar's axis the gap does not change.
    let mut slid = body;
    slid.position.y += 0.3;
    crate::close(slid.gap(&perch), body.gap(&perch), 1e-12, "along the axis");
    let k = body.kinematics(perch);
    assert_eq!(k.position, body.position);
    let turned = RigBody::below(2.7, &perch, 0.0, 0.3);
    crate::close(turned.attitude.angle(), 0.3, 1e-12, "misalignment");
}

#[test]
fn mean_std_is_the_sample_standard_deviation() {
    assert_eq!(mean_std(&[]), (0.0, 0.0));
    assert_eq!(mean_std(&[4.0]), (4.0, 0.0));
    let (m, s) = mean_std(&[1.0, 2.0, 3.0, 4.0]);
    crate::close(m, 2.5, 0.0, "mean");
    crate::close(s, (5.0_f64 / 3.0).sqrt(), 1e-12, "std (n − 1)");
}

#[test]
fn quantiles_interpolate_between_sorted_values() {
    let v = [1.0, 2.0, 4.0, 8.0];
    assert_eq!(quantile(&v, 0.0), 1.0);
    assert_eq!(quantile(&v, 1.0), 8.0);
    crate::close(quantile(&v, 0.5), 3.0, 1e-12, "median");
    crate::close(quantile(&v, 0.9), 6.8, 1e-12, "90 %");
    assert_eq!(quantile(&v, 2.0), 8.0, "clamped");
    assert_eq!(quantile(&[], 0.5), 0.0);
}

#[test]
fn a_fit_with_too_few_gripped_points_says_how_many_it_got() {
    let points = [
        (0.03, 0.0),
        (0.04, 30.0),
        (0.05, 40.0),
        (0.06, 35.0),
        (0.09, 0.0),
    ];
    match fit::split_log_normal(&points) {
        Err(Error::Study(message)) => {
            assert!(
                message.contains("at least 4 points with a positive force, got 3"),
                "{message}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn crossings_of_a_curve_are_where_it_meets_the_level() {
    let paper = PinchCapstan::<f64>::paper();
    let weight = 2.7 * 9.81;
    let (lo, hi) = fit::crossings(&paper, 0.046, weight, 0.032, 0.2).expect("two crossings");
    crate::close(paper.capacity(lo), weight, 1e-6, "left");
    crate::close(paper.capacity(hi), weight, 1e-6, "right");
    assert!(lo < 0.046 && hi > 0.046);
    // Above the peak: nothing to cross.
    assert!(fit::crossings(&paper, 0.046, 100.0, 0.032, 0.2).is_none());
    // A right bound that does not reach below the level: no right crossing.
    assert!(fit::crossings(&paper, 0.046, weight, 0.032, 0.06).is_none());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn uniform_draws_stay_inside_their_interval(
        seed in any::<u64>(),
        lo in -10.0f64..10.0,
        width in 1e-6f64..10.0,
    ) {
        let mut rng = item_rng(seed, 0, 0);
        for _ in 0..20 {
            let v = uniform_in(&mut rng, lo, lo + width);
            prop_assert!(v >= lo && v <= lo + width);
        }
    }

    #[test]
    fn a_quantile_lies_between_its_neighbours(
        mut values in prop::collection::vec(-100.0f64..100.0, 1..50),
        q in 0.0f64..=1.0,
    ) {
        values.sort_by(f64::total_cmp);
        let x = quantile(&values, q);
        prop_assert!(x >= values[0] - 1e-12 && x <= values[values.len() - 1] + 1e-12);
        prop_assert!(quantile(&values, q * 0.5) <= x + 1e-12);
    }
}
